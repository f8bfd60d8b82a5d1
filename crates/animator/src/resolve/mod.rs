//! Resolving goals into joint rotations (the offline side of the animator, before
//! scheduling: goals become ordinary timed curves, so sampling and everything after it is
//! unchanged).
//!
//! Each hand has three channels built from its goals in time order: its shape (finger
//! rotations), its orientation (relative to the torso) and its location (a wrist position
//! attached to a body part, plus path offsets).  Targets are computed from the posed body
//! at the moment a goal completes: the body site (or the other hand's part), the proximity
//! gap, and the part of the hand that faces it; the wrist is placed so that this part lands
//! on the target.  The channels are then sampled densely; at each sample the arm is solved
//! by analytic IK within the joint limits (the elbow swivel searched when a limit or the
//! body gets in the way; hands pushed out of the body), and the fingers take their shape.
//! The samples become one curve per joint, decimated where linear interpolation is exact
//! enough.

pub mod handshape;
pub mod ik;
pub mod path;
pub mod place;

use crate::limits::{JointLimit, LimitTable};
use crate::timeline::Timeline;
use diag::{Diagnostic, Span};
use handshape::HandRig;
use hanim::body::{Body, HandSite, VolumeBounds};
use hanim::{Affine3A, BodySide, Digits, HandPart, Pose, Quat, Vec3};
use ik::{ArmPose, ArmRig, Frame};
use notation::target::{
    Constellation, HandSpot, Path, PathKind, Place, Proximity, Reach, ShapeSpec, WristMotion,
};
use notation::{Action, ActionKind, KindRef};
use place::Spot;

/// A goal action with its place on the global clock.
pub(crate) struct GoalEvent<'s> {
    pub start: f32,
    pub end: f32,
    pub action: &'s Action,
}

/// A contact the realiser made: at `time` the hand's `effector` should be `gap` metres
/// from `target`.  Each is a point attached to a joint (neutral-pose coordinates) or, where
/// the notation names several parts (the tips of fingers 2 and 3, a spot between two
/// fingers), the mean of their points, as the realiser aims it: see
/// [`ContactCheck::effector_at`].
#[derive(Clone, Debug, PartialEq)]
pub struct ContactCheck {
    pub time: f32,
    pub hand: BodySide,
    pub proximity: Proximity,
    pub effector: Vec<(usize, Vec3)>,
    pub target: Vec<(usize, Vec3)>,
    pub gap: f32,
    pub span: Span,
    /// Between the two hands (a constellation or a reach to the other hand).
    pub two_hands: bool,
    /// Until when the contact is held: the start of the hand's next location or movement
    /// (or of its return to rest); infinite when nothing follows.
    pub until: f32,
    /// The contact made again by a repetition's return to it (a copy of the written
    /// contact's check at the time of the return's arrival).
    pub again: bool,
}

impl ContactCheck {
    /// The effector's point in the pose `world`.
    pub fn effector_at(&self, body: &Body, world: &[Affine3A]) -> Vec3 {
        mean_posed(body, world, &self.effector)
    }

    /// The target's point in the pose `world`.
    pub fn target_at(&self, body: &Body, world: &[Affine3A]) -> Vec3 {
        mean_posed(body, world, &self.target)
    }

    /// The distance between the effector and the target in the pose `world`.
    pub fn distance(&self, body: &Body, world: &[Affine3A]) -> f32 {
        (self.effector_at(body, world) - self.target_at(body, world)).length()
    }
}

/// The mean of joint-carried points in a pose (the origin for none).
fn mean_posed(body: &Body, world: &[Affine3A], points: &[(usize, Vec3)]) -> Vec3 {
    let sum: Vec3 = points.iter().map(|&(j, p)| body.posed(world, j, p)).sum();
    sum / points.len().max(1) as f32
}

/// An orientation the realiser was asked for (body frame), held from `time`.
#[derive(Clone, Debug, PartialEq)]
pub struct OrientCheck {
    pub time: f32,
    pub hand: BodySide,
    pub finger: Vec3,
    pub palm: Vec3,
    pub span: Span,
}

/// A path movement, with its written size on this body (metres).
#[derive(Clone, Debug, PartialEq)]
pub struct PathCheck {
    pub start: f32,
    pub end: f32,
    pub hand: BodySide,
    /// `straight` or `circle`.
    pub kind: &'static str,
    /// Straight: the length; circle: the radius.
    pub size: f32,
    /// Where the written path takes the hand from its start to its end, in the torso's
    /// axes (metres): a straight move's direction times its length (along the chord of
    /// its arc), a circle's chord from its start to its end angle.
    pub chord: Vec3,
    /// It stops abruptly (its progress as [`path::progress`] has it).
    pub halt: bool,
    pub span: Span,
}

/// What the realiser did, for tests and tools.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GoalReport {
    pub contacts: Vec<ContactCheck>,
    pub orientations: Vec<OrientCheck>,
    pub paths: Vec<PathCheck>,
}

/// Curves for joints, the joint turns to list in the schedule, warnings.
pub(crate) struct Resolved {
    /// `(skeleton joint, keys)`, keys increasing in time.
    pub curves: Vec<(usize, Vec<(f32, Quat)>)>,
    /// `(joint, start, end, span)` of the joint turns each goal resolved to.
    pub listing: Vec<(usize, f32, f32, Span)>,
    pub warnings: Vec<Diagnostic>,
    pub report: GoalReport,
}

/// Samples per second of the resolved curves during movement.
pub const RATE: f32 = 60.0;
/// Samples a second of moves in joint space (from and back to rest).
const JOINT_RATE: f32 = 60.0;
/// How long before its contact a hand on its way to a touch counts as touching (seconds):
/// before that it keeps out of the body as a free hand does.
const APPROACH_TOUCH: f32 = 0.2;
/// How long after its contact a touch still holds the hand as touching (seconds).
const LEAVE_TOUCH: f32 = 0.04;
/// Seconds over which a touch's allowance sets in at the start of its approach.
const RAMP_TOUCH: f32 = 0.05;
/// What a radian of the hand's turn missed costs in the swivel search.
const TURN_COST: f32 = 0.5;
/// The same in the pose halfway up from rest (the control point of the move's curve): that
/// pose is never held, and fitting its hand's turn raised the elbow out to the side
/// (DENKEN's, at a swivel of 106° with the hand at the chest on its way up to the
/// forehead), so that the arm swung out on the way.  (Not on the way back to rest: there,
/// solved with the natural elbow, KOPTELEFOON's elbows came down in front of the face.)
const VIA_TURN_COST: f32 = 0.02;
/// How deep (metres) the upper arm's axis may be in the torso or head before the swivel
/// search weighs it: the shoulder's joint centre lies within the torso's volume, and the
/// axis's first half grazes it in many natural poses.
const UPPER_SLACK: f32 = 0.005;
/// How much deeper than allowed keys interpolated halfway between two samples may put a
/// hand in the body before a sample is solved there.
const HALFWAY_SLACK: f32 = 0.0004;
/// How far (metres) beyond its hand's reach from the wrist an arm moved plainly in joint
/// space must be from the body for the keys between two such samples to go unchecked.
const PLAIN_CLEARANCE: f32 = 0.03;
/// The shortest interval between two samples that is subdivided again (seconds).
const HALFWAY_FINEST: f32 = 0.008;
/// How far (metres) a halfway sample's wrist may lie from the middle of the wrists of the
/// two samples either side before it counts as a spike, not a correction: the keys
/// between samples 1/30 s apart bend off their chord by millimetres, a halfway solve that
/// turned the hand another way about a touching part moved the wrist 9 to 12 cm
/// (WOEDEND's hands flicked up for a frame leaving the chest).
const HALFWAY_JUMP: f32 = 0.03;
/// A touching part farther than this off its contact after the arm's solve is solved
/// again with more elbow swivels (metres), and the retry kept if it brings the part
/// RETRY_GAIN nearer.
const RETRY_MISS: f32 = 0.015;
const RETRY_GAIN: f32 = 0.005;
/// Greatest rotation error kept out of decimated curves (radians).
pub const TOLERANCE: f32 = 0.0025;
/// The same for the arm's joints (clavicle to elbow), whose errors the arm's length
/// multiplies: 1 mrad moves the hand about 0.6 mm (at TOLERANCE, 1.5 mm took GEWOON's
/// thumb knuckle into the shoulder between two keys).
pub const ARM_TOLERANCE: f32 = 0.001;

const DEG: f32 = std::f32::consts::PI / 180.0;
/// Hand parts this close in prominence toward a target are equally prominent (metres).
const EFFECTOR_TIE: f32 = 0.002;
/// How far the elbow's swivel relaxes toward the natural one between samples.
const RELAX: f32 = 4.0 * DEG;
/// A solve the joints' limits clamped by so little that the hand turns less than this
/// from the rotation asked (and the wrist misses by under 3 mm) has no fault for the
/// swivel search: searched as one, GEDULD's elbow climbed 2° a sample for a tenth of a
/// millimetre of the wrist's miss, from 37° to 88° over a circle, so that every
/// repetition was made with the elbow out at shoulder height.
const CLAMP_TURN_SEEN: f32 = 1.0 * DEG;
/// Cost of a swivel in a whole-range search, per radian from the previous sample's (a
/// 50° jump costs as much as a 5 mm miss).
const CONTINUITY: f32 = 0.25;
/// How much closer (metres) a touching hand's contact must come, per radian of swivel, for
/// it to change to another branch between samples.
const SWITCH_PER_RAD: f32 = 0.02;
/// Samples without a whole-range swivel scan after one that kept the local branch.
const SCAN_REST: u8 = 2;
/// A free wrist missing its goal by more than this (metres, beyond the arm's reach) is
/// solved again with the swivel's sense reversed.
const FLIP_MISS: f32 = 0.05;
/// An arm whose wrist is this far from the shoulder, of the arm's length, is straight:
/// the swivel hardly moves its elbow.
const STRAIGHT_ARM: f32 = 0.97;
/// How much less (radians, shoulder and elbow together) a straight arm's other swivel
/// sense must turn its joints from the previous sample's to be taken.
const SENSE_TURN: f32 = 30.0 * DEG;
/// How fast (radians a second) a hand leaving a touch, out of the body, is turned back from
/// the turn about its touching part the previous sample gave it.
const UNTURN_RATE: f32 = 360.0 * DEG;
/// An arm joint that turns more than this between two samples may get a sample halfway
/// (when the keys interpolated there put the hand in the body).
const HALFWAY_TURN: f32 = 0.5 * DEG;
/// A circle at the body is turned to pass in front of it when the body's outward direction
/// lies this much (its sine) in the circle's plane.
const CIRCLE_ACROSS: f32 = 0.5;
/// A way between two touches bulges clear of the body when the hand would be this deep in
/// it halfway.
const DEEP_WAY: f32 = 0.02;
/// Touches nearer each other than this are at one place (no way between them to bulge).
const SAME_PLACE: f32 = 0.03;
/// How fast an elbow may move (metres a second): 8 cm a frame at 30 fps.
const ELBOW_RATE: f32 = 2.4;
/// Swivels tried for an elbow that would move faster (a full turn in this many steps).
const ELBOW_SCAN: usize = 72;
/// How much farther from its goal the wrist may be at a swivel tried for the elbow's rate.
const ELBOW_MISS: f32 = 0.01;
/// The written turn of the hand (radians) over the movements made from a touch within
/// which the touch's corrections are carried whole (`Resolver::plan_kept`).
const CARRY_TURN: f32 = 5.0 * DEG;
/// ... and how far (metres) the movements may take the hand into the body from the
/// touch, against its outward direction, for them to be carried.
const CARRY_INTO: f32 = 0.01;
/// How fast the elbow's swivel may turn (radians a second): 20° a frame at 30 fps.
const SWIVEL_RATE: f32 = 600.0 * DEG;
/// A free hand's wrist goal pushed out of the body by more than this (metres) has a way
/// out the next sample keeps (see `arm_with_body`) ...
const PUSH_MIN: f32 = 0.01;
/// ... unless its own push differs from it by less than this, or the kept way needs a push
/// longer by more than this.
const PUSH_SWITCH: f32 = 0.03;
/// How long ago (seconds) the previous sample may be for its push to be kept.
const PUSH_NEAR: f32 = 0.05;
/// How far behind the shoulder (along the torso's forward axis) an elbow may go freely.
const ELBOW_BEHIND: f32 = 0.08;
/// The arm solve's cost of each metre an elbow is farther behind than that.
const BEHIND_COST: f32 = 10.0;
/// A touching part farther than this from its contact, the hand out of the body, turns
/// the hand about it for a wrist goal the arm can take.
const REACH_TURN_MISS: f32 = 0.01;
/// What a radian of the hand's turn from its orientation costs (metres) where the joints
/// are refined together to land a touch.
const REFINE_PER_RAD: f32 = 0.02;
/// How far a touching hand's wrist may be behind the plane of the site it touches (along
/// the site's outward direction) before a turn about the touching part costs for it.
const SITE_BEHIND: f32 = 0.05;
/// How much farther from its contact a touching hand may be at a sample added between two
/// others for keeping to the swivels reachable from both.
const WINDOW_SLIP: f32 = 0.003;
/// A touching hand deeper than its allowance by this is refined out of the body.
const DEEP_TOUCH: f32 = 0.002;
/// How far clear of the body (metres) a way between two places that would pass through
/// it bulges forward.
const BULGE_CLEAR: f32 = 0.01;
/// A free hand moved in joint space deeper in the body than this after the turn that
/// keeps it out is refined out of it.
const FREE_DEEP: f32 = 0.0003;
/// What a metre of a touching hand's depth beyond its allowance costs, in metres of its
/// contact, where it is refined out of the body.
const DEPTH_COST: f32 = 5.0;
/// How long before a touch's time its contact is refined (the approach's last samples,
/// so that the hand does not jump onto the contact at its time).
const REFINE_BEFORE: f32 = 0.05;
/// A hand in front of the shoulders deeper than this in the body was taken there by a
/// movement into it from the front: it leaves the body forward.
const INTO_BODY: f32 = 0.02;
/// How deep a touching hand may be in the body (its surface is only an estimate).
const TOUCH_ALLOWANCE: f32 = 0.002;
/// A touching hand's forearm this deep in the body starts the swivel search again (less
/// is left: at 3 mm WATER's elbow swung out to shoulder height to keep the forearm off the
/// chest while the fingertip touched the chin).
const TOUCH_FOREARM: f32 = 0.015;
/// A touching hand's forearm this deep in the body after the solve swivels the elbow a
/// little, the hand held, to take it out.
const TOUCH_FOREARM_SWIVEL: f32 = 0.003;
/// How far from the natural swivel that swivel may take the elbow.
const TOUCH_SWIVEL_FREE: f32 = 20.0 * DEG;
/// A touching hand's turn about its part at a sample this near (seconds) is one the next
/// sample's turn stays near.
const TURN_NEAR: f32 = 0.1;
/// A contact's turn about its touching part at least this large is one the way to it turns
/// toward (`Resolver::contact_aim`).
const CONTACT_AIM_MIN: f32 = 10.0 * DEG;
/// ... when it brings the touching part this near its contact (metres).
const CONTACT_AIM_MISS: f32 = 0.01;
/// What a turn about the touching part on the way to a contact costs (as depth, metres)
/// per radian between it and the turn of the same size the contact's way (the axis of what
/// is left of the contact's turn).
const AIM_COST: f32 = 0.005;
/// And one that turns the other way round (its axis more than 90° from the contact's),
/// whatever its size: a small turn the other way grows as the hand goes in, until the
/// contact's way takes over at once.
const AIM_AGAINST: f32 = 0.01;

/// A point attached to a joint (neutral-pose coordinates).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Anchor {
    joint: usize,
    p: Vec3,
}

impl Anchor {
    fn world(&self, body: &Body, world: &[Affine3A]) -> Vec3 {
        body.posed(world, self.joint, self.p)
    }
    fn at(body: &Body, world: &[Affine3A], joint: usize, p: Vec3) -> Anchor {
        Anchor {
            joint,
            p: body.skeleton.centres()[joint] + world[joint].inverse().transform_point3(p),
        }
    }
}

#[derive(Clone, Debug)]
// A hand has a few segments: boxing the joint move's poses would buy nothing.
#[allow(clippy::large_enum_variant)]
enum Mode {
    /// The wrist follows the location channel; the arm is solved at each sample.
    Cartesian,
    /// From rest and back to rest: the arm's joints turn from one pose toward a pose
    /// with the hand in front of the body (`via`, solved at the middle of the way, the
    /// control point of the curve `joint_blend` takes) to the next, so that the hands
    /// rise and fall in front of the body (turning straight from rest to the end pose
    /// swings them out to the sides; solving the arm all the way from a straight arm
    /// leaves its swivel and twist undetermined).
    Joint {
        from: [Quat; 4],
        via: [Quat; 4],
        to: [Quat; 4],
        /// Back to rest: the arm stays in `to` after the segment.  Otherwise, after it the
        /// wrist follows its channel (the movements of the sign) with the arm solved.
        settle: bool,
        /// The elbow's swivel in `to` (where the solved arm goes on from).
        to_swivel: Option<f32>,
        /// A touch at the end: where it put the wrist against its target and how it turned
        /// the hand against the rotation asked (see `HandCtx::held`).
        to_held: Option<(Vec3, Quat)>,
        /// The move passes through the body (before it is taken out): sampled densely.
        dense: bool,
    },
}

/// The hand part in contact during a segment and the way out of the body there.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Pivot {
    /// Rig joint index of the part, or `None` for the wrist.
    joint: Option<usize>,
    /// Offset from that joint's neutral centre.
    offset: Vec3,
    /// The target's outward direction, in the torso's axes.
    out: Vec3,
    /// Leaving the contact: the hand turns about the part only while it is in the body
    /// (no contact to keep).
    leaving: bool,
    /// The target is on the body or the other arm (not on the other hand).
    on_body: bool,
}

#[derive(Clone, Debug)]
struct LocSeg {
    t0: f32,
    t1: f32,
    from: Anchor,
    to: Anchor,
    /// Bulge toward this body-frame direction by this many metres at the middle.
    bulge: Option<(Vec3, f32)>,
    halt: bool,
    /// Whether the way may bulge forward farther to pass clear of the body (no arc written).
    may_bulge: bool,
    /// No arc written for the way.
    arc_free: bool,
    touch: bool,
    /// The hand part in contact (rig joint index or `None` for the wrist, offset from that
    /// joint's neutral centre): a hand that would be inside the body turns about it.
    pivot: Option<Pivot>,
    /// The part that touched where the segment begins (the previous segment's pivot): in
    /// the first half of the way the hand turns about it, so that it leaves one contact
    /// before it turns about the next.
    leave: Option<Pivot>,
    /// The movements running when the segment begins go on over it (a repetition's
    /// return within a longer movement made at the same time: VROEGER's circles along a
    /// move forward); its ends then leave their offsets out.
    carry: bool,
    /// `Some(side)`: the place is on that hand, the other one.  From the segment's end on,
    /// that hand's own movements do not carry this hand along (STEKEND's hands part, each
    /// its own way, from a touch; a pair moving together from a touch moved the hand on
    /// the other one twice as far).
    follows: Option<BodySide>,
    /// How the corrections of a touch or a close place are kept over the movements made
    /// there (`Resolver::plan_kept`; `None` where none are made).
    kept: Option<Kept>,
    /// A repetition's return to a touch or close place: the hand goes back to where that
    /// place held it, with its corrections, and the repeated movements keep them as the
    /// first one did.
    source: Option<BackTo>,
    /// The place is an out-of-phase circle's start, moved by the circle's lead away from
    /// the written place on the body (no longer touching it): that place's outward
    /// direction (torso frame), which turns the circle out of the body as its contact
    /// would.
    led: Option<Vec3>,
    /// A touch: the turn (world, against the rotation asked) that the contact's own solve
    /// gives the hand, and the elbow's swivel there, once a sample of the way to it has
    /// asked (`Resolver::contact_aim`; `None` within: no turn over CONTACT_AIM_MIN, or one
    /// that misses the contact).
    aim: std::cell::OnceCell<Option<(Quat, Option<f32>)>>,
    mode: Mode,
}

impl LocSeg {
    /// A `close` place (not a touch) whose corrections its movements carry: it holds the
    /// hand over them as a touch does, and the segment after them leaves from where they
    /// held it.
    fn holds_close(&self) -> bool {
        self.pivot.is_some() && !self.touch && self.kept.is_some()
    }

    /// The segment ends touching: a touch, or a repetition's return to one.
    fn touches(&self) -> bool {
        self.touch || self.source.is_some_and(|b| b.touch)
    }
}

/// Where a repetition's return goes back to ([`LocSeg::source`]).
#[derive(Clone, Copy, Debug)]
struct BackTo {
    /// The touch or close place's location segment.
    loc: usize,
    /// The time it returns to (where the repeated movement began).
    at: f32,
    /// The place is a touch: the hand touches again as it arrives.
    touch: bool,
}

/// How much of a touch's or close place's corrections (its wrist shift, its turn about
/// the touching part) the hand keeps over the movements made there and the hold after
/// them, up to its next location; `first` is the first movement's time span.
#[derive(Clone, Copy, Debug)]
struct Kept {
    first: (f32, f32),
    how: KeptHow,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum KeptHow {
    /// Both, whole: the written orientation stays as it was at the place.
    Whole,
    /// The shift whole, the turn faded over the first movement: the movements turn the
    /// hand (the turn belongs to the orientation it was found for: BLIJ's hands, turning
    /// palm up and back as they leave the shoulders, no longer mirrored each other with it
    /// carried).
    Shift,
    /// Both faded over the first movement: the movements go into the body from the place
    /// (NIEREN's hand, touching below the stomach and moving in, is taken out of the body
    /// on its way anyway).
    Faded,
}

#[derive(Clone, Debug)]
struct ShapeSeg {
    t0: f32,
    t1: f32,
    from: Vec<Quat>,
    to: Vec<Quat>,
}

#[derive(Clone, Copy, Debug)]
struct OrientSeg {
    t0: f32,
    t1: f32,
    from: Quat,
    to: Quat,
    /// The hand rolls the long way round from `from` to `to` (see
    /// [`Resolver::choose_roll_ways`]).
    long: bool,
}

impl OrientSeg {
    /// The rotation at the fraction `e` of the way (eased).
    fn at(&self, e: f32) -> Quat {
        if self.long {
            slerp_long(self.from, self.to, e)
        } else {
            self.from.slerp(self.to, e)
        }
    }
}

/// The rotation the fraction `t` of the way from `a` to `b` the long way round (through
/// more than 180°), where [`Quat::slerp`] takes the short one.
fn slerp_long(a: Quat, b: Quat, t: f32) -> Quat {
    // (The other end than the one `slerp` takes, also for a turn of exactly 180°.)
    let b = if a.dot(b) < 0.0 { b } else { -b };
    let d = a.dot(b).clamp(-1.0, 1.0);
    let theta = d.acos();
    let s = theta.sin();
    if s < 1e-4 {
        return a.slerp(b, t);
    }
    let (wa, wb) = (((1.0 - t) * theta).sin() / s, (t * theta).sin() / s);
    Quat::from_xyzw(
        a.x * wa + b.x * wb,
        a.y * wa + b.y * wb,
        a.z * wa + b.z * wb,
        a.w * wa + b.w * wb,
    )
    .normalize()
}

/// An orientation change of more than this may roll the hand either way round: the way
/// that leaves the hand nearer its orientation on average.
const ROLL_EITHER_WAY: f32 = 120.0 * DEG;
/// One of more than this (and up to ROLL_EITHER_WAY) rolls the long way only where the
/// short way leaves the hand over 45° behind at some sample and the long way at least 20°
/// less (HOREN's finger, 116° from the earlobe to upright, fell 63° behind at the forearm's
/// twist bound, then turned 155° in a frame).  (Chosen by the average from 60° or 90° on,
/// the long way made more flips than it took away: 28 and 18 signs against 15.)
const ROLL_TRIED: f32 = 90.0 * DEG;

#[derive(Clone, Debug)]
struct PathSeg {
    t0: f32,
    t1: f32,
    kind: PathKind,
    phase: f32,
    halt: bool,
}

impl PathSeg {
    /// Where the path has taken the hand at `t` (torso axes; `arm`: the arm's length).
    fn offset_at(&self, t: f32, arm: f32) -> Vec3 {
        path::offset(
            &self.kind,
            self.phase,
            self.halt,
            frac(self.t0, self.t1, t),
            arm,
        )
    }
}

#[derive(Clone, Copy, Debug)]
struct OscSeg {
    t0: f32,
    t1: f32,
    motion: WristMotion,
    amplitude: f32,
    cycles: f32,
    phase: f32,
}

#[derive(Clone, Copy, Debug)]
struct PlaySeg {
    t0: f32,
    t1: f32,
    digits: Digits,
    cycles: f32,
}

struct HandCtx<'b> {
    side: BodySide,
    hand: &'b hanim::body::Hand,
    arm: ArmRig,
    rig: HandRig,
    used: bool,
    clavicle_free: bool,
    shape: Vec<ShapeSeg>,
    orient: Vec<OrientSeg>,
    osc: Vec<OscSeg>,
    play: Vec<PlaySeg>,
    loc: Vec<LocSeg>,
    paths: Vec<PathSeg>,
    /// The hand's circles made out of phase: their start times, kinds and phases (a place
    /// reached as one begins is moved by its lead, [`path::phase_lead`]).
    phase_circles: Vec<(f32, PathKind, f32)>,
    /// The digit rotations of each shape seen, to avoid recomputing.
    shapes: Vec<(ShapeSpec, Vec<Quat>)>,
    /// Collision points: `(rig joint index or None for the wrist, offset from that joint's
    /// neutral centre)`.
    points: Vec<(Option<usize>, Vec3)>,
    /// Per rig joint: the rig index of its parent when that is a rig joint too, and the
    /// parent joint (the previous joint of the same digit, else the wrist; any joints
    /// between them are at rest).
    fk_links: Vec<(Option<usize>, usize)>,
    /// The arm's joints and everything below them, parent first (for partial FK).
    subtree: Vec<u16>,
    /// The swivel chosen at the previous sample (the search starts there).
    last_swivel: std::cell::Cell<Option<f32>>,
    /// How far (torso frame) the previous sample's free hand had its wrist goal moved out
    /// of the body (`None` when it touched, or was not moved).
    last_push: std::cell::Cell<Option<Vec3>>,
    /// The time of the previous sample (how far the swivel may turn from it depends on
    /// how long ago it was).
    last_t: std::cell::Cell<Option<f32>>,
    /// Samples to go before the next whole-range swivel scan while a fault persists (a
    /// scan that kept the branch the local search had found is not repeated at once).
    scan_rest: std::cell::Cell<u8>,
    /// The arm's last solution (clavicle, shoulder, elbow, wrist), and the start of the
    /// return to rest being sampled: the return starts from where the arm is, not from
    /// a pose solved apart while the goals were prepared (which could be on another
    /// branch of the swivel, so that a held posture drifted toward it).
    last_arm: std::cell::Cell<Option<[Quat; 4]>>,
    return_from: std::cell::Cell<Option<(usize, [Quat; 4], bool)>>,
    /// The last body-aware arm solve: everything it read and what it gave (the swivel
    /// too).  A sample whose inputs are all equal to it (a held posture, once the swivel
    /// has settled) takes its result instead of solving again: the same result.
    memo: std::cell::RefCell<Option<ArmMemo>>,
    /// The buffers of the key being checked against the memo (recycled, so that checking
    /// allocates nothing).
    key_scratch: std::cell::RefCell<ArmKey>,
    /// The fingers interpolated for a halfway check (a buffer reused).
    finger_scratch: std::cell::RefCell<Vec<Quat>>,
    /// The digits' forward kinematics for a hand-points miss (a buffer reused).
    fk_scratch: std::cell::RefCell<Vec<(Vec3, Quat)>>,
    /// The hand's points for the last finger rotations they were asked for (a hand shape
    /// is mostly held from sample to sample).
    points_memo: std::cell::RefCell<Option<(Vec<Quat>, std::rc::Rc<ik::HandPoints>)>>,
    /// The last sample solved in a touching segment: its time, where the wrist was against
    /// where it was sent (the contact's corrections, a push out of the body) and how the
    /// hand was turned against the rotation asked (a turn about the touching part, a wrist
    /// limit).  The segment that leaves the touch starts from there (see
    /// `solve_cartesian`).
    held: std::cell::Cell<Option<(f32, Vec3, Quat)>>,
    /// The same as `held` for the last sample at or before a touching segment's contact
    /// (the samples of a movement made from the touch do not change it).
    contact_held: std::cell::Cell<Option<(f32, Vec3, Quat)>>,
    /// Whether the last sample posed the arm as a move in joint space blends it, untouched
    /// (not taken out of the body, not near a touch): keys between two such samples
    /// follow the blend, which was probed out of the body.
    plain_joint: std::cell::Cell<bool>,
    /// While a sample is solved halfway between two others: the swivels reachable from
    /// both at SWIVEL_RATE.  (Solved with the later one's state, the halfway sample went
    /// on from the later swivel: NADEEL's elbow, whose branch changed over a hold, jumped
    /// 35 cm from the earlier sample to the first halfway one.)
    swivel_window: std::cell::Cell<Option<(f32, f32)>>,
}

impl HandCtx<'_> {
    /// Whether the hand's shape changes or its fingers play somewhere between `ta` and `tb`.
    fn shape_changes(&self, ta: f32, tb: f32) -> bool {
        let overlaps = |t0: f32, t1: f32| t0 < tb && t1 > ta;
        self.shape
            .iter()
            .any(|s| overlaps(s.t0, s.t1) && s.from != s.to)
            || self.play.iter().any(|p| overlaps(p.t0, p.t1))
    }
}

/// What an arm solve is asked for: the wrist at `target` with the hand turned to
/// `hand_rot`, in the body pose `frame`, kept out of the body (see
/// [`Resolver::arm_with_body`]).
#[derive(Clone, Copy)]
struct ArmAsk<'q> {
    frame: &'q Frame<'q>,
    centres: &'q [Vec3],
    target: Vec3,
    hand_rot: Quat,
    /// The hand's digits as shaped ([`hand_fk`]).
    fk: &'q [(Vec3, Quat)],
    hand_points: &'q ik::HandPoints,
    /// The touch's allowance of depth in the body (`None`: the hand does not touch).
    touch: Option<f32>,
    pivot: Option<Pivot>,
    cont: Continuity,
}

/// What ties an arm solve to the pose before it: how far the elbow's swivel may turn from
/// the previous one (none: as far as the search goes) and the forearm twist a roll past
/// its range stays near (none: the bound nearest the roll); and how the previous sample
/// turned a touching hand about its part, against the rotation asked (none: no such turn
/// just before).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Continuity {
    max_step: Option<f32>,
    twist_near: Option<f32>,
    turn_near: Option<Quat>,
    /// On the way to a touch: the axis (world) of what is left of the turn its contact
    /// takes (`Resolver::contact_aim`); a turn about the touching part about another axis
    /// costs by how far it is from the turn of the same size about this one.
    turn_aim: Option<Vec3>,
    /// Leaving a touch, in the first half of the way, with the previous sample on the way
    /// too: the seconds since that sample, over which a turn about the part that touched
    /// that `turn_near` had is turned back by UNTURN_RATE.
    unturn: Option<f32>,
    /// A sample solved between two others: the swivels it may take, reachable at
    /// SWIVEL_RATE from both (see [`HandCtx::swivel_window`]).
    window: Option<(f32, f32)>,
    /// A touching hand still on its way to the contact (before the touch's own time).
    approach: bool,
    /// A touching hand at its contact's time (or within REFINE_BEFORE before it): where a
    /// contact the solve misses is refined.
    contact: bool,
    /// The previous sample's push of a free hand's wrist goal out of the body (world),
    /// when that sample was a moment ago.
    push_near: Option<Vec3>,
    /// The pose halfway up from rest: its hand's turn weighs less against a natural elbow
    /// (VIA_TURN_COST).
    natural_elbow: bool,
}

/// How a pose solved apart from the samples is solved: a place's own pose, or the pose
/// halfway along a move in joint space (see [`Resolver::solve_via_at`]).
#[derive(Clone, Copy)]
enum Fresh {
    Place,
    Halfway {
        twist_near: Option<f32>,
        natural_elbow: bool,
    },
}

/// What a hand carries from one sample to the next.
#[derive(Clone, Copy)]
struct HandState {
    last_swivel: Option<f32>,
    last_push: Option<Vec3>,
    last_t: Option<f32>,
    scan_rest: u8,
    last_arm: Option<[Quat; 4]>,
    return_from: Option<(usize, [Quat; 4], bool)>,
    held: Option<(f32, Vec3, Quat)>,
    contact_held: Option<(f32, Vec3, Quat)>,
}

/// A remembered arm solve: its inputs, its solution, and the swivel and push state it left.
type ArmMemo = (ArmKey, ArmPose, Option<f32>, u8, Option<Vec3>);

/// Every input of [`Resolver::arm_with_body`] that can change between samples of one hand:
/// the wrist goal and hand rotation, the fingers, the contact state, the previous swivel,
/// and the parts of the pose it reads (the arm's anchor and shoulder, the body volumes'
/// joints, the arm chain's base rotations).
#[derive(Clone, Debug, Default, PartialEq)]
struct ArmKey {
    target: Vec3,
    hand_rot: Quat,
    fingers: Vec<Quat>,
    touch: Option<f32>,
    pivot: Option<Pivot>,
    prev: Option<f32>,
    /// The previous sample's arm (a swivel solved with its sense reversed is judged by
    /// where it puts the elbow against that arm's).
    last_arm: Option<[Quat; 4]>,
    cont: Continuity,
    scan_rest: u8,
    world: [Affine3A; 6],
    local: Vec<Quat>,
}

struct Resolver<'a> {
    body: &'a Body,
    base: &'a Timeline,
    /// The base animation moves nothing: its pose is the neutral one.
    base_still: bool,
    neutral_world: Vec<Affine3A>,
    neutral_pose: Pose,
    limits: Option<&'a LimitTable>,
    /// The body volumes' pose-independent bounds, for posing them at every sample.
    vol_bounds: VolumeBounds,
    hands: [HandCtx<'a>; 2],
    warnings: Vec<Diagnostic>,
    report: GoalReport,
    /// A contact is being solved again out of order ([`Resolver::contact_held_at`]).
    resolving_contact: std::cell::Cell<bool>,
}

/// Each hand's arm solution and finger rotations at a sample (`None`: not moved).
type HandSolutions = [Option<(ArmPose, Vec<Quat>)>; 2];

/// How deep a hand in segment `s` may be in the body at `t` while it touches (`None`: it
/// does not touch).  The allowance sets in over the first RAMP_TOUCH of the approach and
/// goes over the time a touch lasts after it is left: keys interpolated between a sample
/// with the allowance and one without it stay out of the body by as much.
fn touch_allowance(s: &LocSeg, paths: &[PathSeg], t: f32) -> Option<f32> {
    let left = |since: f32| leaving_allowance(t - since);
    // (A repetition's return to a touch touches again.)
    let touch = s.touches();
    // A movement after the touch takes the hand off it (GEBOUW's forearms went 2 cm into
    // the chest moving down from the fingertips' touch above the head, the body kept out
    // of the way of the hand alone): the touch lasts as long after the movement starts as
    // after a next location's.
    if touch && t > s.t1 {
        if let Some(p) = paths.iter().find(|p| p.t0 >= s.t1 - 1e-4 && p.t0 <= t) {
            return left(p.t0);
        }
    }
    if touch && s.t1 - t <= APPROACH_TOUCH {
        let w = ((APPROACH_TOUCH - (s.t1 - t)) / RAMP_TOUCH).clamp(0.0, 1.0);
        Some(TOUCH_ALLOWANCE * w)
    } else if s.leave.is_some() {
        left(s.t0)
    } else {
        None
    }
}

/// A touch's allowance `dt` seconds after the hand began to leave it: it goes over
/// LEAVE_TOUCH (`None` after that).
fn leaving_allowance(dt: f32) -> Option<f32> {
    (dt < LEAVE_TOUCH).then(|| TOUCH_ALLOWANCE * (1.0 - dt / LEAVE_TOUCH).clamp(0.0, 1.0))
}

/// A hand pose (wrist position, hand rotation) and its deepest point's depth in the body
/// and way out.
type DepthSeen = (Vec3, Quat, (f32, Vec3));

/// Eased fraction of a segment at `t`.
fn frac(t0: f32, t1: f32, t: f32) -> f32 {
    if t1 <= t0 {
        1.0
    } else {
        ((t - t0) / (t1 - t0)).clamp(0.0, 1.0)
    }
}

/// Index of the last segment that started at or before `t`.
fn governing<T>(segs: &[T], t: f32, t0: impl Fn(&T) -> f32) -> Option<usize> {
    let n = segs.partition_point(|s| t0(s) <= t);
    n.checked_sub(1)
}

/// The location segment that governs a hand at `t`: the last that started at or before
/// it, except at the very end of a touch, which belongs to the touch (the segment after it
/// starts then too): the contact is solved as a contact at the time it is made, and the
/// segment after starts where that solve held the hand.  (Governed by the next segment,
/// the contact's own time was solved as the start of leaving it, from where the sample
/// before had held the hand: on long arms 3 cm off the cheek at the very time of MAMA's
/// touch.)
fn governing_loc(segs: &[LocSeg], t: f32) -> Option<usize> {
    let i = governing(segs, t, |s| s.t0)?;
    match i.checked_sub(1) {
        Some(p) if segs[p].touches() && (t - segs[p].t1).abs() <= 1e-5 => Some(p),
        _ => Some(i),
    }
}

/// Hand-local forward kinematics of the digits: each rig joint's position and rotation
/// with the wrist at its neutral centre, unrotated.
fn hand_fk(body: &Body, ctx: &HandCtx<'_>, rot: &[Quat]) -> Vec<(Vec3, Quat)> {
    let mut out = Vec::with_capacity(ctx.rig.joints.len());
    hand_fk_into(body, ctx, rot, &mut out);
    out
}

/// [`hand_fk`] into `out` (cleared first).
fn hand_fk_into(body: &Body, ctx: &HandCtx<'_>, rot: &[Quat], out: &mut Vec<(Vec3, Quat)>) {
    let c = body.skeleton.centres();
    out.clear();
    for (i, &(j, _)) in ctx.rig.joints.iter().enumerate() {
        let (link, parent) = ctx.fk_links[i];
        let (pp, pr) = match link {
            Some(k) => out[k],
            None => {
                // A joint between the wrist and this one (midcarpal) stays at rest.
                (c[parent], Quat::IDENTITY)
            }
        };
        let pos = pp + pr * (c[j] - c[parent]);
        out.push((pos, pr * rot[i]));
    }
}

/// Moves a wrist target and hand rotation toward where and as a touch held the hand
/// (`held`: the wrist's offset and the hand's turn against what was planned), by the
/// weight `w` (0–1) eased in and out.
fn held_from(target: &mut Vec3, hand_rot: &mut Quat, (off, turn): (Vec3, Quat), w: f32) {
    let w = path::progress(w, false);
    *target += off * w;
    *hand_rot = (Quat::IDENTITY.slerp(turn, w) * *hand_rot).normalize();
}

/// A point of the hand (rig joint index or `None` for the wrist, offset from its neutral
/// centre) relative to the wrist centre, with the fingers posed as `fk` (from [`hand_fk`]).
fn hand_local(
    body: &Body,
    ctx: &HandCtx<'_>,
    fk: &[(Vec3, Quat)],
    j: Option<usize>,
    off: Vec3,
) -> Vec3 {
    match j {
        Some(i) => fk[i].0 + fk[i].1 * off - body.skeleton.centres()[ctx.hand.chain.wrist],
        None => off,
    }
}

/// The hand's collision points with the fingers posed as `fk`.
fn hand_points_of(body: &Body, ctx: &HandCtx<'_>, fk: &[(Vec3, Quat)]) -> ik::HandPoints {
    ik::HandPoints::new(
        ctx.points
            .iter()
            .map(|&(k, off)| hand_local(body, ctx, fk, k, off))
            .collect(),
    )
}

/// A hand site's position relative to the wrist centre (hand-local, posed fingers) and
/// its normal.
fn site_local(body: &Body, ctx: &HandCtx<'_>, fk: &[(Vec3, Quat)], s: &HandSite) -> (Vec3, Vec3) {
    let c = body.skeleton.centres();
    let wc = c[ctx.hand.chain.wrist];
    match ctx.rig.joints.iter().position(|&(j, _)| j == s.joint) {
        Some(i) => {
            let (p, r) = fk[i];
            (p + r * (s.position - c[s.joint]) - wc, r * s.normal)
        }
        None => (s.position - wc, s.normal),
    }
}

/// The sites a hand spot names (several digits or a "between": all of them, averaged).
fn spot_sites<'h>(hand: &'h hanim::body::Hand, spot: &HandSpot) -> Vec<&'h HandSite> {
    let mut out = Vec::new();
    let digits: Vec<u8> = if spot.part.is_digit_part() {
        let d: Vec<u8> = spot.digits.iter().collect();
        if d.is_empty() {
            vec![2]
        } else {
            d
        }
    } else {
        vec![0]
    };
    for d in digits {
        if let Some(s) = hand.site(spot.part, d, spot.face) {
            out.push(s);
        }
    }
    if let Some(second) = &spot.second {
        out.extend(spot_sites(hand, second));
    }
    out
}

impl<'a> Resolver<'a> {
    fn hc(&self, side: BodySide) -> &HandCtx<'a> {
        &self.hands[side.index()]
    }

    fn torso_rot(&self, world: &[Affine3A]) -> Quat {
        crate::resolve::rot_of(&world[self.body.torso_joint])
    }

    /// The digit rotations of a shape on this hand (cached).
    fn shape_pose(&mut self, side: BodySide, shape: &ShapeSpec) -> Vec<Quat> {
        let body = self.body;
        let limits = self.limits;
        let ctx = &mut self.hands[side.index()];
        if let Some((_, v)) = ctx.shapes.iter().find(|(s, _)| s == shape) {
            return v.clone();
        }
        let v = handshape::pose(body, ctx.hand, &ctx.rig, shape, limits);
        ctx.shapes.push((shape.clone(), v.clone()));
        v
    }

    // ----- channel evaluation -----

    fn shape_at(&self, side: BodySide, t: f32) -> Vec<Quat> {
        let ctx = self.hc(side);
        let mut v = match governing(&ctx.shape, t, |s| s.t0) {
            None => ctx.rig.neutral(),
            Some(i) => {
                let s = &ctx.shape[i];
                let e = path::progress(frac(s.t0, s.t1, t), false);
                if e >= 1.0 {
                    // Held (most samples): no slerps.
                    s.to.clone()
                } else {
                    s.from
                        .iter()
                        .zip(&s.to)
                        .map(|(a, b)| a.slerp(*b, e))
                        .collect()
                }
            }
        };
        for p in &ctx.play {
            if t > p.t0 && t < p.t1 {
                let f = frac(p.t0, p.t1, t);
                let env = (f / 0.15).min(1.0) * ((1.0 - f) / 0.15).min(1.0);
                for (i, &(j, d)) in ctx.rig.joints.iter().enumerate() {
                    if !p.digits.contains(d) || d == 1 {
                        continue;
                    }
                    let phase = (d as f32 - 2.0) * 0.22;
                    let wave = 0.5 - 0.5 * (std::f32::consts::TAU * (p.cycles * f - phase)).cos();
                    v[i] *= play_flex(&ctx.rig, i, 0.35 * wave * env);
                    // Within the joint's limit, as the timeline will have it: the hand
                    // is kept out of the body as it is shown (ZOET's playing fingers bent
                    // their metacarpals 30° where the limit holds them to 10°, and the
                    // fingertips the solve kept out of the lips were 9 mm in them).
                    let limit = self
                        .limits
                        .zip(self.body.skeleton.joint_ids()[j])
                        .and_then(|(l, id)| l.get(id));
                    if let Some((c, _)) = limit.and_then(|l| l.clamp(v[i])) {
                        v[i] = c;
                    }
                }
            }
        }
        v
    }

    /// The hand's rotation relative to the torso.
    fn orient_rel_at(&self, side: BodySide, t: f32) -> Quat {
        let ctx = self.hc(side);
        let mut q = match governing(&ctx.orient, t, |s| s.t0) {
            None => Quat::IDENTITY,
            Some(i) => {
                let s = ctx.orient[i];
                s.at(path::progress(frac(s.t0, s.t1, t), false))
            }
        };
        let f = ctx.hand.frame;
        // The left hand's frame is the right's mirror image, so the same turn about its
        // axes goes the other way: flexion on the right, extension on the left.  Its
        // angles are negated, so that a written nodding, swinging, twisting or stirring is
        // the same movement of either hand's wrist, and a symmetric sign's two hands mirror
        // each other (CORONA's fingertips were 14 cm from each other's mirror image).
        let handed = if side == BodySide::Left { -1.0 } else { 1.0 };
        for o in &ctx.osc {
            if t > o.t0 && t < o.t1 {
                q *= path::wrist_turn(
                    o.motion,
                    o.amplitude * handed,
                    o.cycles,
                    o.phase,
                    frac(o.t0, o.t1, t),
                    (f.finger, f.palm, f.radial),
                );
            }
        }
        q.normalize()
    }

    fn wrist_at(&self, side: BodySide, t: f32, world: &[Affine3A]) -> Vec3 {
        let ctx = self.hc(side);
        let body = self.body;
        let Some(i) = governing_loc(&ctx.loc, t) else {
            return Vec3::from(world[ctx.hand.chain.wrist].translation);
        };
        let s = &ctx.loc[i];
        let a = s.from.world(body, world);
        let b = s.to.world(body, world);
        let f = frac(s.t0, s.t1, t);
        let e = path::progress(f, s.halt);
        let mut p = a.lerp(b, e);
        if let Some((dir, size)) = s.bulge {
            p += self.torso_rot(world) * dir * (size * (std::f32::consts::PI * e).sin());
        }
        let rot = self.torso_rot(world);
        let arm = body.measures.arm_length;
        for ps in &ctx.paths {
            if ps.t0 >= s.t0 && ps.t0 <= t {
                p += rot * ps.offset_at(t, arm);
            }
        }
        if s.carry {
            p += rot * self.carried(side, s.t0, t);
        }
        if let Some(o) = s.follows.filter(|_| t > s.t1) {
            for ps in &self.hc(o).paths {
                if ps.t0 >= s.t1 - 1e-4 && ps.t0 <= t {
                    p -= rot * ps.offset_at(t, arm);
                }
            }
        }
        p
    }

    /// The offset at `t` (torso axes) of the movements of `side` that began before `t0`
    /// and run on past it.
    fn carried(&self, side: BodySide, t0: f32, t: f32) -> Vec3 {
        let arm = self.body.measures.arm_length;
        self.hc(side)
            .paths
            .iter()
            .filter(|ps| ps.t0 < t0 - 1e-4 && ps.t1 > t0 + 1e-4)
            .map(|ps| ps.offset_at(t, arm))
            .sum()
    }

    /// How much of the corrections of location segment `gi` (a touch or a close place)
    /// the hand keeps at `t` after it, as `(shift, turn)` weights ([`Kept`]; `None` when
    /// no movements are made there, or once faded ones are gone).
    fn carried_weight(&self, side: BodySide, gi: Option<usize>, t: f32) -> Option<(f32, f32)> {
        let k = self.hc(side).loc[gi?].kept?;
        let (f0, f1) = k.first;
        let within = t <= f1 + 1e-4;
        let w = 1.0 - frac(f0, f1, t);
        match k.how {
            KeptHow::Whole => Some((1.0, 1.0)),
            KeptHow::Shift => Some((1.0, if within { w } else { 0.0 })),
            KeptHow::Faded => within.then_some((w, w)),
        }
    }

    /// For each touch or close place that movements are made at, how its corrections are
    /// kept over them ([`LocSeg::kept`]): planned as the locations and paths are built
    /// (before each goal and at the end), not at every sample.
    fn plan_kept(&mut self) {
        let arm = self.body.measures.arm_length;
        for side in [BodySide::Right, BodySide::Left] {
            let ctx = self.hc(side);
            let kept: Vec<Option<Kept>> = ctx
                .loc
                .iter()
                .map(|s| {
                    if !(s.touch || s.pivot.is_some()) {
                        return None;
                    }
                    let Some(first) = ctx.paths.iter().find(|p| (p.t0 - s.t1).abs() < 1e-4) else {
                        // A wrist motion or finger play made there (no path): the hand
                        // swings or plays about the orientation and place the touch held
                        // it at, both kept whole.  (Solved afresh from the written
                        // orientation at every sample, LEKKER's hand, swinging at the
                        // cheek it touched, turned about its fingertip into and out of the
                        // face and its wrist wandered 14 cm.)
                        let starts = |t0: f32| (t0 - s.t1).abs() < 1e-4;
                        return ctx
                            .osc
                            .iter()
                            .map(|o| (o.t0, o.t1))
                            .chain(ctx.play.iter().map(|p| (p.t0, p.t1)))
                            .find(|&(t0, _)| starts(t0))
                            .map(|first| Kept {
                                first,
                                how: KeptHow::Whole,
                            });
                    };
                    let next = ctx
                        .loc
                        .iter()
                        .map(|l| l.t0)
                        .find(|&t0| t0 > s.t1 + 1e-4)
                        .unwrap_or(f32::INFINITY);
                    let chain = || {
                        ctx.paths
                            .iter()
                            .filter(move |p| p.t0 >= s.t1 - 1e-4 && p.t0 < next - 1e-4)
                    };
                    // Where the movements have taken the hand at each one's end, against
                    // the place's outward direction.
                    let into = s.pivot.is_some_and(|pv| {
                        chain().any(|p| {
                            let off: Vec3 = chain()
                                .filter(|q| q.t0 <= p.t1 - 1e-4)
                                .map(|q| q.offset_at(p.t1, arm))
                                .sum();
                            off.dot(pv.out) < -CARRY_INTO
                        })
                    });
                    let at = self.orient_rel_at(side, s.t1);
                    let still = || {
                        chain().all(|p| {
                            [(p.t0 + p.t1) * 0.5, p.t1].iter().all(|&u| {
                                self.orient_rel_at(side, u).angle_between(at) < CARRY_TURN
                            })
                        })
                    };
                    let how = if into {
                        KeptHow::Faded
                    } else if still() {
                        KeptHow::Whole
                    } else {
                        KeptHow::Shift
                    };
                    Some(Kept {
                        first: (first.t0, first.t1),
                        how,
                    })
                })
                .collect();
            for (s, k) in self.hands[side.index()].loc.iter_mut().zip(kept) {
                s.kept = k;
            }
        }
    }

    /// The arm and finger rotations of a hand at `t` in the body pose `world` (which has
    /// the other hand already placed when this hand depends on it).
    fn solve_hand(
        &self,
        side: BodySide,
        t: f32,
        pose: &Pose,
        world: &[Affine3A],
    ) -> (ArmPose, Vec<Quat>) {
        let ctx = self.hc(side);
        let fingers = self.shape_at(side, t);
        let Some(gi) = governing_loc(&ctx.loc, t) else {
            // Before its first location the arm stays as the base animation has it.
            ctx.plain_joint.set(true);
            let r = |j: Option<usize>| j.map_or(Quat::IDENTITY, |j| pose.rotations[j]);
            let ap = ArmPose {
                clavicle: r(ctx.arm.clavicle),
                shoulder: r(Some(ctx.arm.shoulder)),
                elbow: r(Some(ctx.arm.elbow)),
                wrist: r(Some(ctx.arm.wrist)),
                shoulder_pos: Vec3::ZERO,
                elbow_pos: Vec3::ZERO,
                wrist_pos: Vec3::ZERO,
                hand_rot: Quat::IDENTITY,
                miss: 0.0,
                turn_miss: 0.0,
                clamped: false,
                out_of_reach: 0.0,
            };
            return (ap, fingers);
        };
        if let Mode::Joint {
            from,
            via,
            to,
            settle,
            to_swivel,
            to_held,
            ..
        } = &ctx.loc[gi].mode
        {
            let s = &ctx.loc[gi];
            if t > s.t1 && !settle {
                return self.solve_cartesian(side, t, pose, world, fingers);
            }
            if let Some((off, turn)) = to_held {
                if s.touch {
                    ctx.held.set(Some((s.t1, *off, *turn)));
                }
                ctx.contact_held.set(Some((s.t1, *off, *turn)));
            }
            // The solved arm goes on from the swivel of the pose this move ends in (not from
            // an earlier solve's).
            ctx.last_swivel.set(*to_swivel);
            ctx.scan_rest.set(0);
            let e = path::progress(frac(s.t0, s.t1, t), false);
            // (The way back to rest from where the hand is, and whether its forearm's twist
            // is blended apart: only where the blend of whole rotations would take the twist
            // past ±180°, see `twist_wraps`.)
            let (from, apart) = if *settle {
                match ctx.return_from.get() {
                    Some((seg, f, apart)) if seg == gi => (f, apart),
                    _ => {
                        let f = ctx.last_arm.get().unwrap_or(*from);
                        let apart = self.twist_wraps(ctx, (&f, via, to));
                        ctx.return_from.set(Some((gi, f, apart)));
                        (f, apart)
                    }
                }
            } else {
                (*from, true)
            };
            // Joint-space moves do not see the body: taken out of it where they pass
            // through (the forearm through the hip on the way up, the thumb through the
            // chest on the way down).
            // Near a touch at either end (solved with the body, the touch's allowance
            // kept) a touch's allowance holds, so that the contact is not lost.
            let near_touch = if *settle {
                // (Only from a touch still held: a movement after it took the hand off it,
                // and BLIJ's fingertips, back to rest after eight movements, went 1 mm into
                // the chest within the touch's allowance.)
                let held = gi > 0 && ctx.loc[gi - 1].touch && {
                    let left = ctx.loc[gi - 1].t1;
                    !ctx.paths.iter().any(|p| p.t0 >= left - 1e-4 && p.t0 < s.t0)
                };
                held.then(|| leaving_allowance(t - s.t0)).flatten()
            } else {
                touch_allowance(s, &ctx.paths, t)
            };
            // Within the joints' limits before it is kept out of the body, as the keys
            // will have it (a clamped key moved the hand into the body the keep-out had
            // taken it out of).
            let blend = ik::within_limits(
                &ctx.arm,
                self.limits,
                joint_blend(
                    &from,
                    via,
                    to,
                    e,
                    if apart {
                        self.twist_limited(ctx)
                    } else {
                        [false; 4]
                    },
                ),
            );
            let rots =
                self.keep_out_of_body(ctx, pose, world, &fingers, blend, near_touch.unwrap_or(0.0));
            ctx.plain_joint.set(near_touch.is_none() && rots == blend);
            let ap = ArmPose {
                clavicle: rots[0],
                shoulder: rots[1],
                elbow: rots[2],
                wrist: rots[3],
                shoulder_pos: Vec3::ZERO,
                elbow_pos: Vec3::ZERO,
                wrist_pos: Vec3::ZERO,
                hand_rot: Quat::IDENTITY,
                miss: 0.0,
                turn_miss: 0.0,
                clamped: false,
                out_of_reach: 0.0,
            };
            return (ap, fingers);
        }
        self.solve_cartesian(side, t, pose, world, fingers)
    }

    /// Whether the arms interpolated halfway between two samples' rotations (`was`, `now`:
    /// clavicle, shoulder, elbow and wrist of each used hand in turn) put a hand or forearm
    /// point deeper into the body at `t` than allowed there (a touch's allowance) by
    /// HALFWAY_SLACK.
    /// (At the fraction `f` of the way from `was` to `now`: a half for halfway.)
    fn halfway_inside(
        &self,
        t: f32,
        (was, now): (&[Quat], &[Quat]),
        (fwas, fnow): (&[Quat], &[Quat]),
        f: f32,
    ) -> bool {
        // (A still body is the neutral one, not posed again.)
        let posed;
        let (pose, world) = if self.base_still {
            (&self.neutral_pose, self.neutral_world.as_slice())
        } else {
            posed = self.base_sample(t);
            (&posed.0, posed.1.as_slice())
        };
        let vols = self.volumes_in(world);
        let frame = Frame {
            world,
            local: &pose.rotations,
        };
        self.hands
            .iter()
            .filter(|h| h.used)
            .enumerate()
            .any(|(k, ctx)| {
                // Within the joints' limits, as the timeline will have them (a key is
                // inserted, clamped, where the interpolation leaves a limit: INTERNAAT's
                // wrist at such a key turned the thumb 3 mm into the head where the
                // unclamped interpolation was clear).
                let rots = ik::within_limits(
                    &ctx.arm,
                    self.limits,
                    std::array::from_fn(|i| was[4 * k + i].slerp(now[4 * k + i], f)),
                );
                // The fingers as the keys of the two samples interpolate them (not as
                // planned: the chord of an eased closing runs ahead of it, and DRAMA's ring
                // finger, clear by a hair as planned, was 1.7 mm in the ear as keyed).
                let off = self.hands[..ctx.side.index()]
                    .iter()
                    .filter(|h| h.used)
                    .map(|h| h.rig.joints.len())
                    .sum::<usize>();
                let nf = ctx.rig.joints.len();
                // (A joint held still is as keyed, not slerped: the hand's points are
                // remembered for the fingers they were posed with.)
                let mut fingers = ctx.finger_scratch.take();
                fingers.clear();
                fingers.extend((off..off + nf).map(|i| {
                    if fwas[i] == fnow[i] {
                        fwas[i]
                    } else {
                        fwas[i].slerp(fnow[i], f)
                    }
                }));
                let points = self.hand_points(ctx, &fingers);
                ctx.finger_scratch.replace(fingers);
                let allowed = governing_loc(&ctx.loc, t)
                    .and_then(|gi| touch_allowance(&ctx.loc[gi], &ctx.paths, t))
                    .unwrap_or(0.0);
                self.arm_depth(ctx, &frame, &vols, &rots, &points) > allowed + HALFWAY_SLACK
            })
    }

    /// A halfway sample at `t` (solved into `pose` and `world`) between two samples'
    /// arm rotations `was` and `now` (as for [`Self::halfway_inside`]) whose solve put a
    /// hand's wrist more than HALFWAY_JUMP off the middle of the two samples' wrists: that
    /// arm is keyed as the two samples interpolate it instead, taken out of the body as a
    /// move in joint space is, when that leaves its wrist nearer the middle.
    fn keep_halfway_near(
        &self,
        t: f32,
        (was, now): (&[Quat], &[Quat]),
        pose: &mut Pose,
        world: &mut [Affine3A],
    ) {
        let centres = self.body.skeleton.centres();
        for (k, ctx) in self.hands.iter().filter(|h| h.used).enumerate() {
            let a = &ctx.arm;
            let (mid, solved) = {
                let frame = Frame {
                    world,
                    local: &pose.rotations,
                };
                let wrist = |rots: &[Quat; 4]| {
                    ik::arm_points(a, &frame, centres, rots, ctx.clavicle_free).wrist_pos
                };
                let ends = [was, now].map(|r| wrist(&std::array::from_fn(|i| r[4 * k + i])));
                let solved = [
                    a.clavicle.unwrap_or(a.shoulder),
                    a.shoulder,
                    a.elbow,
                    a.wrist,
                ]
                .map(|j| pose.rotations[j]);
                ((ends[0] + ends[1]) * 0.5, wrist(&solved))
            };
            let off = (solved - mid).length();
            if off <= HALFWAY_JUMP {
                continue;
            }
            let interp = ik::within_limits(
                a,
                self.limits,
                std::array::from_fn(|i| was[4 * k + i].slerp(now[4 * k + i], 0.5)),
            );
            let fingers: Vec<Quat> = ctx
                .rig
                .joints
                .iter()
                .map(|&(j, _)| pose.rotations[j])
                .collect();
            let allowance = governing_loc(&ctx.loc, t)
                .and_then(|gi| touch_allowance(&ctx.loc[gi], &ctx.paths, t))
                .unwrap_or(0.0);
            let rots = self.keep_out_of_body(ctx, pose, world, &fingers, interp, allowance);
            let near = {
                let frame = Frame {
                    world,
                    local: &pose.rotations,
                };
                (ik::arm_points(a, &frame, centres, &rots, ctx.clavicle_free).wrist_pos - mid)
                    .length()
            };
            if std::env::var_os("GEBAAR_DEBUG").is_some() {
                eprintln!(
                    "halfway {:?} t={t:.4}: wrist {off:.3} off the middle, interpolated {near:.3}",
                    ctx.side
                );
            }
            if near >= off {
                continue;
            }
            if let (Some(c), true) = (a.clavicle, ctx.clavicle_free) {
                pose.rotations[c] = rots[0];
            }
            pose.rotations[a.shoulder] = rots[1];
            pose.rotations[a.elbow] = rots[2];
            pose.rotations[a.wrist] = rots[3];
            self.body
                .skeleton
                .update_world_transforms(pose, world, &ctx.subtree);
        }
    }

    /// How deep the deepest hand or forearm point of `ctx`'s arm posed with `rots` (as for
    /// [`ik::arm_points`]) is in the body (0 when it is out).
    fn arm_depth(
        &self,
        ctx: &HandCtx<'_>,
        frame: &Frame<'_>,
        vols: &hanim::body::PosedVolumes<'_>,
        rots: &[Quat; 4],
        points: &ik::HandPoints,
    ) -> f32 {
        let (worst, _) = ik::deepest(
            &ctx.arm,
            frame,
            self.body.skeleton.centres(),
            rots,
            ctx.clavicle_free,
            points,
            vols,
            |j| rot_of(&frame.world[j]),
        );
        worst.map_or(0.0, |w| w.0)
    }

    /// The corrections `side`'s contact at `t` held the hand by (see
    /// [`HandCtx::contact_held`]), solved out of order with the sampling state kept.
    fn contact_held_at(&self, side: BodySide, t: f32) -> Option<(f32, Vec3, Quat)> {
        // (Not again within: the other hand may be returning to a contact of its own.)
        if self.resolving_contact.replace(true) {
            return None;
        }
        let saved = self.save_state();
        let _ = self.sample(t);
        let held = self.hc(side).contact_held.get();
        self.restore_state(saved);
        self.resolving_contact.set(false);
        held.filter(|&(th, ..)| (th - t).abs() <= 0.05)
    }

    /// The hands' sampling state (see [`HandCtx`]), to solve a sample out of order.
    fn save_state(&self) -> [HandState; 2] {
        self.hands.each_ref().map(|h| HandState {
            last_swivel: h.last_swivel.get(),
            last_push: h.last_push.get(),
            last_t: h.last_t.get(),
            scan_rest: h.scan_rest.get(),
            last_arm: h.last_arm.get(),
            return_from: h.return_from.get(),
            held: h.held.get(),
            contact_held: h.contact_held.get(),
        })
    }

    fn restore_state(&self, saved: [HandState; 2]) {
        for (h, s) in self.hands.iter().zip(saved) {
            h.last_swivel.set(s.last_swivel);
            h.last_push.set(s.last_push);
            h.last_t.set(s.last_t);
            h.scan_rest.set(s.scan_rest);
            h.last_arm.set(s.last_arm);
            h.return_from.set(s.return_from);
            h.held.set(s.held);
            h.contact_held.set(s.contact_held);
        }
    }

    /// The body's volumes in the pose `world`.
    fn volumes_in(&self, world: &[Affine3A]) -> hanim::body::PosedVolumes<'a> {
        self.body
            .volumes
            .posed_with(&self.vol_bounds, &self.body.skeleton, world)
    }

    /// The hand's collision points with the fingers posed (wrist-relative, hand frame).
    fn hand_points(&self, ctx: &HandCtx<'_>, fingers: &[Quat]) -> std::rc::Rc<ik::HandPoints> {
        self.hand_points_from(ctx, fingers, None)
    }

    /// [`Self::hand_points`], with the fingers' rotations already posed (`fk`) when at hand.
    fn hand_points_from(
        &self,
        ctx: &HandCtx<'_>,
        fingers: &[Quat],
        fk: Option<&[(Vec3, Quat)]>,
    ) -> std::rc::Rc<ik::HandPoints> {
        if let Some(p) = self.remembered_points(ctx, fingers) {
            return p;
        }
        match fk {
            Some(fk) => self.remember_points(ctx, fingers, fk),
            None => {
                // (The fingers' poses in a buffer the hand keeps: an allocation per miss
                // before.)
                let mut fk = ctx.fk_scratch.take();
                hand_fk_into(self.body, ctx, fingers, &mut fk);
                let p = self.remember_points(ctx, fingers, &fk);
                ctx.fk_scratch.replace(fk);
                p
            }
        }
    }

    /// The hand's points for `fingers` (posed as `fk`), remembered for the next ask.
    fn remember_points(
        &self,
        ctx: &HandCtx<'_>,
        fingers: &[Quat],
        fk: &[(Vec3, Quat)],
    ) -> std::rc::Rc<ik::HandPoints> {
        let mut memo = ctx.points_memo.borrow_mut();
        match &mut *memo {
            Some((f, old)) => {
                f.clear();
                f.extend_from_slice(fingers);
                // The points remembered before are refilled in place where nothing else
                // holds them (an allocation per miss before).
                match std::rc::Rc::get_mut(old) {
                    Some(hp) => hp.refill(
                        ctx.points
                            .iter()
                            .map(|&(k, off)| hand_local(self.body, ctx, fk, k, off)),
                    ),
                    None => *old = std::rc::Rc::new(hand_points_of(self.body, ctx, fk)),
                }
                old.clone()
            }
            None => {
                let p = std::rc::Rc::new(hand_points_of(self.body, ctx, fk));
                *memo = Some((fingers.to_vec(), p.clone()));
                p
            }
        }
    }

    fn remembered_points(
        &self,
        ctx: &HandCtx<'_>,
        fingers: &[Quat],
    ) -> Option<std::rc::Rc<ik::HandPoints>> {
        match &*ctx.points_memo.borrow() {
            Some((f, p)) if f.as_slice() == fingers => Some(p.clone()),
            _ => None,
        }
    }

    /// Whether the move in joint space `from` about `via` to `to`, blended as whole
    /// rotations, takes a joint's twist past ±180° (where its limit's clamp would take it
    /// from one bound to the other: OF's forearms turned through 174° in a frame on their
    /// way back to rest), probed at 32 points.
    fn twist_wraps(
        &self,
        ctx: &HandCtx<'_>,
        (from, via, to): (&[Quat; 4], &[Quat; 4], &[Quat; 4]),
    ) -> bool {
        let Some(limits) = self.limits else {
            return false;
        };
        (0..4).any(|i| {
            let Some(l) = ctx.arm.ids[i]
                .and_then(|id| limits.get(id))
                .filter(|l| l.twist.is_some())
            else {
                return false;
            };
            let mut last: Option<f32> = None;
            (0..=32).any(|k| {
                let e = path::progress(k as f32 / 32.0, false);
                let q = whole_blend((from[i], via[i], to[i]), e);
                let Some(tw) = l.twist_of(q) else {
                    return false;
                };
                let wrapped = last.is_some_and(|p| (tw - p).abs() > std::f32::consts::PI);
                last = Some(tw);
                wrapped
            })
        })
    }

    /// Which of the arm's joints (clavicle, shoulder, elbow, wrist) have a limit that bounds
    /// their twist ([`swing_twist_blend`]).
    fn twist_limited(&self, ctx: &HandCtx<'_>) -> [bool; 4] {
        std::array::from_fn(|i| {
            self.limits
                .zip(ctx.arm.ids[i])
                .and_then(|(l, id)| l.get(id))
                .is_some_and(|l| l.twist.is_some())
        })
    }

    /// An arm posed in joint space (`rots`) with its forearm and hand taken out of the body
    /// ([`ik::keep_out`]).
    fn keep_out_of_body(
        &self,
        ctx: &HandCtx<'_>,
        pose: &Pose,
        world: &[Affine3A],
        fingers: &[Quat],
        rots: [Quat; 4],
        allowance: f32,
    ) -> [Quat; 4] {
        let vols = self.volumes_in(world);
        let frame = Frame {
            world,
            local: &pose.rotations,
        };
        let points = self.hand_points(ctx, fingers);
        self.out_of_body(ctx, &frame, &vols, &points, rots, allowance)
    }

    /// An arm posed in joint space (`rots`) taken out of the body but for `allowance`: the
    /// upper arm turned about the shoulder ([`ik::keep_out`]), then, where that leaves the
    /// hand or forearm deeper, all the arm's joints refined together.
    fn out_of_body(
        &self,
        ctx: &HandCtx<'_>,
        frame: &Frame<'_>,
        vols: &hanim::body::PosedVolumes<'_>,
        points: &ik::HandPoints,
        rots: [Quat; 4],
        allowance: f32,
    ) -> [Quat; 4] {
        let centres = self.body.skeleton.centres();
        let world = frame.world;
        let (rots, within) = ik::keep_out(
            &ctx.arm,
            frame,
            centres,
            rots,
            ctx.clavicle_free,
            self.limits,
            points,
            allowance,
            vols,
            |j| rot_of(&world[j]),
        );
        // Near a touch, a hand the turn about the shoulder leaves deeper than the touch
        // allows has all its arm's joints refined together out of the body, as a solved
        // touching hand has (VOLDAAN's thumb, on its way to the shoulders, 8 mm in them).
        // A free hand the turn leaves in the body (RIJK's fingertip, leaving the shoulder it
        // touched, where turning the upper arm hardly moves it) is refined as well.
        // (Known to be within the allowance: nothing to refine.)
        if within.is_some() {
            return rots;
        }
        let depth = |a: &ik::ArmPoints| ik::deepest_at(a, points, vols).map_or(0.0, |w| w.0);
        let at = ik::arm_points(&ctx.arm, frame, centres, &rots, ctx.clavicle_free);
        let d0 = depth(&at);
        let slack = if allowance > 0.0 {
            DEEP_TOUCH
        } else {
            FREE_DEEP
        };
        if d0 > allowance + slack {
            let score = |a: &ik::ArmPoints| {
                DEPTH_COST * (depth(a) - allowance).max(0.0)
                    + (a.wrist_pos - at.wrist_pos).length()
                    + REFINE_PER_RAD * a.hand_rot.angle_between(at.hand_rot)
            };
            if let Some((refined, a)) = ik::refine_contact(
                &ctx.arm,
                frame,
                centres,
                (self.limits, ctx.clavicle_free),
                rots,
                score,
            ) {
                if depth(&a) + 1e-3 < d0 {
                    return refined;
                }
            }
        }
        rots
    }

    /// Whether a move in joint space over `t0..t1` (from `from` about `via` to `to`)
    /// passes through the body anywhere, probed at the location channel's sample rate
    /// with the body posed as at the middle of the move: such a move is sampled densely,
    /// so that the turns that take it out ([`Self::keep_out_of_body`]) are followed.
    fn joint_move_collides(
        &self,
        side: BodySide,
        (t0, t1): (f32, f32),
        from: &[Quat; 4],
        via: &[Quat; 4],
        to: &[Quat; 4],
    ) -> bool {
        let ctx = self.hc(side);
        let (pose, world) = self.base_sample((t0 + t1) * 0.5);
        let vols = self.volumes_in(&world);
        let frame = Frame {
            world: &world,
            local: &pose.rotations,
        };
        // The hand's points as shaped at both ends of the move (the shapes between are
        // blends of the two), posed once each.
        let ends = [t0, t1].map(|te| self.hand_points(ctx, &self.shape_at(side, te)));
        let n = ((t1 - t0) * RATE * 0.25).ceil().max(1.0) as usize;
        (0..=n).any(|k| {
            let t = t0 + (t1 - t0) * k as f32 / n as f32;
            let e = path::progress(frac(t0, t1, t), false);
            let rots = joint_blend(from, via, to, e, self.twist_limited(ctx));
            ends.iter()
                .any(|points| self.arm_depth(ctx, &frame, &vols, &rots, points) > 0.0)
        })
    }

    /// The arm solved for the wrist channel at `t` (body avoidance, contact turns).
    fn solve_cartesian(
        &self,
        side: BodySide,
        t: f32,
        pose: &Pose,
        world: &[Affine3A],
        fingers: Vec<Quat>,
    ) -> (ArmPose, Vec<Quat>) {
        let ctx = self.hc(side);
        ctx.plain_joint.set(false);
        let frame = Frame {
            world,
            local: &pose.rotations,
        };
        let centres = self.body.skeleton.centres();
        let gi = governing_loc(&ctx.loc, t);
        let seg = gi.map(|i| &ctx.loc[i]);
        let mut target = self.wrist_at(side, t, world);
        let mut hand_rot = self.torso_rot(world) * self.orient_rel_at(side, t);
        // Leaving a touch, the hand starts where and as the touch held it, not where and
        // as the touch was planned (its contact corrections moved the wrist, a turn about
        // the touching part turned the hand): the difference fades over the first half of
        // the way.  (Without it the pose jumped at the segments' boundary, and the contact
        // was lost at the very time it was made.)
        // The touch's last solve is at its own end or later (a hold between the two
        // segments has no samples: the touch ended well before this segment starts).
        // So also after a movement made at the touch (its samples keep the touch's
        // corrections), whether or not the hand still turns about the touching part:
        // AUDICIEN's hand, held out of the ear by 7 cm, was planned back into the head
        // after the hold that followed its movement, and swung behind it.
        // On the way to a touch whose contact turns the hand (about its touching part, out
        // of the body), the hand turns into that turn as the wrist goes (see
        // `Self::contact_aim`; below).
        let aim_here = gi
            .filter(|&i| {
                let s = &ctx.loc[i];
                // (On the body: the other hand, solved at each sample, is not where a
                // solve apart from the samples has it.)
                s.touch
                    && s.pivot.is_some_and(|p| p.on_body)
                    && s.source.is_none()
                    && matches!(s.mode, Mode::Cartesian)
                    && t <= s.t1 + 1e-4
                    && s.t1 - s.t0 > 1e-3
            })
            .and_then(|i| Some((i, self.contact_aim(side, i)?)));
        // A way that leaves a touch for such a touch turns the hand from the turn the
        // first touch held it by to the second's (not back to the rotation planned between
        // them, which a hand written into the body leaves in it: KNOPEN's, buttoning down
        // the chest, was turned about its thumb by 103° at one button; fading that out
        // while the next button's turn came in, it was turned again about the thumb, other
        // ways at each sample, its wrist 14 cm out and back in 3 frames).
        let mut leave_turn: Option<(Vec3, Quat, f32)> = None;
        let before = gi.and_then(|i| i.checked_sub(1)).map(|p| &ctx.loc[p]);
        let touched_until = before.map(|p| p.t1);
        let after_touch = before.is_some_and(|p| p.touch || p.source.is_some() || p.holds_close());
        if let (Some(s), Some((th, off, turn))) = (seg, ctx.held.get()) {
            if (s.leave.is_some() || after_touch)
                && th <= s.t0 + 1e-4
                && th >= touched_until.unwrap_or(s.t0) - 0.05
            {
                let w = (1.0 - frac(s.t0, s.t1, t) * 2.0).clamp(0.0, 1.0);
                if aim_here.is_some() && s.leave.is_some() {
                    leave_turn = Some((off, turn, w));
                } else {
                    held_from(&mut target, &mut hand_rot, (off, turn), w);
                }
            }
        }
        // A movement made from a touch starts where and as the touch held the hand (its
        // contact's corrections, a turn about the touching part): planned from where the
        // touch was planned, HEER's hand, held beside the shoulder by a turn about its
        // fingertip, was sent into the shoulder and pushed out 21 cm above it, then below
        // it, as the movement began.
        // The corrections are carried whole, not faded, over all the movements made there
        // and the hold after them, up to the hand's next location (which starts from where
        // they held the hand, as a leaving touch does), so that the hand moves as written
        // from where it touched (`Self::carried_weight` says how much).  (Faded over the
        // first movement, they were lost to the movements after it: ONGEHOORZAAM's
        // fingers, held 4.8 cm out of the cheek by a turn about the nail, moved out and in
        // by 2 cm of the 6.5 written, every move in planned back into the face.)
        // So after a place `close` to the body or the other hand, whose corrections (a turn
        // about the close part) were kept up at every sample of its movements instead,
        // each for the hand's orientation then: where a limit kept the hand from it, the
        // wrist moved less than written (TEST's hands, close together at the chest, moved
        // up 4.3 cm of 6.5 with the wrist 8° short of its turn).
        let (planned, planned_rot) = (target, hand_rot);
        let mut carried_close = false;
        // Which place's corrections are carried at `t`, at what time of its own, and how
        // much of them: the governing touch or close place's after its contact; or, on a
        // repetition's return to one, that place's.  A return goes back to where the place
        // held the hand (its corrections taken in over the first half of the way, as the
        // leaving hand's hold fades out), and the movement repeated from there keeps them
        // as the first one did.  (Back to where the place was planned, GEDULD's fist
        // repeated its circles 3 cm below and in front of the shoulder it had touched, and
        // the chest flattened them to 0.72 of their size.)
        let carry = seg.and_then(|s| match s.source {
            Some(BackTo { loc, at: back, .. }) => Some(if t <= s.t1 {
                (loc, back, (frac(s.t0, s.t1, t) * 2.0).min(1.0), true)
            } else {
                (loc, back + (t - s.t1), 1.0, true)
            }),
            None if (s.touch || s.pivot.is_some()) && t > s.t1 => Some((gi?, t, 1.0, false)),
            None => None,
        });
        if let Some((si, at, ramp, returning)) = carry {
            let src = &ctx.loc[si];
            // (Sampled in order, the place's contact was the last one solved; planning a
            // return, out of order, it is solved again.)
            let held = ctx
                .contact_held
                .get()
                .filter(|&(th, ..)| (th - src.t1).abs() <= 0.05)
                .or_else(|| {
                    returning
                        .then(|| self.contact_held_at(side, src.t1))
                        .flatten()
                });
            // (Returning where no movement was made at the place: the hand stayed as it
            // touched.)
            let weight = match src.kept {
                None if returning => Some((1.0, 1.0)),
                _ => self.carried_weight(side, Some(si), at),
            };
            if let (Some((_, off, turn)), Some((w_off, w_turn))) = (held, weight) {
                held_from(
                    &mut target,
                    &mut hand_rot,
                    (off, Quat::IDENTITY),
                    w_off * ramp,
                );
                held_from(
                    &mut target,
                    &mut hand_rot,
                    (Vec3::ZERO, turn),
                    w_turn * ramp,
                );
                carried_close = !src.touch;
            }
        }
        // Just after a touch the hand is still at the contact: it leaves as it touched
        // (the forearm is not pushed out of the body in one step, which broke the contact
        // at the first sample and jumped), for as long as a touch lasts after its
        // contact (0.04 s; a quarter of the way before, which let the hand stay in the body
        // by the touch's allowance well after it).
        let touch = seg.and_then(|s| touch_allowance(s, &ctx.paths, t));
        // Leaving a touch, the hand turns about the part that touched: for the first half of
        // the way, or the whole way when the segment has no contact of its own.
        let pivot = seg.and_then(|s| match (s.leave, s.pivot) {
            (Some(l), own) if own.is_none() || frac(s.t0, s.t1, t) < 0.5 => Some(l),
            // (After a close place, with its corrections carried: only where the hand is
            // in the body, as a leaving touch's.)
            (_, own) => own.map(|p| Pivot {
                leaving: p.leaving || carried_close,
                ..p
            }),
        });
        // The way to such a touch: the hand turned about the part that will touch; the
        // solve is asked for the turned rotation and the wrist goal that keeps the part
        // where it was, and what the hand holds (`HandCtx::held`) stays against the place
        // and rotation planned.  (Leaving a touch, from its turn, with the rest of where
        // it held the wrist fading out over the first half of the way.)
        let pre = aim_here.and_then(|(i, (turn, sw))| {
            let s = &ctx.loc[i];
            let e = path::progress(frac(s.t0, s.t1, t), s.halt);
            let pv = s.pivot?;
            let from = leave_turn.map_or(Quat::IDENTITY, |(_, held, _)| held);
            Some((from.slerp(turn, e), pv, turn, sw.map(|sw| (sw, s.t1))))
        });
        let (ask_target, ask_rot) = match pre {
            None => (target, hand_rot),
            Some((p, pv, ..)) => {
                let fk = hand_fk(self.body, ctx, &fingers);
                let pl = hand_local(self.body, ctx, &fk, pv.joint, pv.offset);
                let rot = (p * hand_rot).normalize();
                let mut goal = target + hand_rot * pl - rot * pl;
                if let Some((off, held, w)) = leave_turn {
                    // (What of the held wrist the held turn about the part does not
                    // explain.)
                    let rest = off - (hand_rot * pl - (held * hand_rot).normalize() * pl);
                    goal += rest * path::progress(w, false);
                }
                (goal, rot)
            }
        };
        // (What is left of the contact's turn: the way a turn about the part goes.)
        let aim = pre.and_then(|(p, _, turn, _)| {
            let (axis, angle) = (turn * p.conjugate()).normalize().to_axis_angle();
            (angle > 1.0 * DEG).then_some(axis)
        });
        // (And the elbow's swivel goes where the contact's solve has it, at SWIVEL_RATE
        // at most: the way there, solved from sample to sample, may come on another
        // branch, and the contact's turn then takes the elbow over to the contact's at
        // once.)
        let window = match (
            ctx.swivel_window.get(),
            pre.and_then(|(.., sw)| sw).map(|(sw, t1)| {
                let r = SWIVEL_RATE * (t1 - t).max(0.0);
                (sw - r, sw + r)
            }),
        ) {
            // (Both: where they overlap, else the contact's.)
            (Some((a, b)), Some((c, d))) if a.max(c) <= b.min(d) => Some((a.max(c), b.min(d))),
            (w, None) => w,
            (_, aimed) => aimed,
        };
        let pre = pre.map(|(p, ..)| p);
        // The previous sample's arm: the swivel turns at most SWIVEL_RATE from it, the
        // forearm's roll stays on its side.
        let cont = Continuity {
            max_step: ctx
                .last_t
                .get()
                .filter(|&lt| lt != t)
                .map(|lt| SWIVEL_RATE * (t - lt).abs()),
            twist_near: ctx
                .last_arm
                .get()
                .map(|a| ik::forearm_twist(&ctx.arm, a[2])),
            turn_near: ctx
                .held
                .get()
                .filter(|&(th, ..)| (t - th).abs() <= TURN_NEAR)
                .map(|(.., turn)| pre.map_or(turn, |p| (turn * p.conjugate()).normalize())),
            turn_aim: aim,
            unturn: seg
                .filter(|s| {
                    s.leave.is_some()
                        && frac(s.t0, s.t1, t) < 0.5
                        && ctx
                            .held
                            .get()
                            .is_some_and(|(th, ..)| th > s.t0 + 1e-4 && th < t)
                })
                .and(ctx.last_t.get())
                .filter(|&lt| lt != t)
                .map(|lt| (t - lt).abs()),
            window,
            approach: seg.is_some_and(|s| s.touch && t < s.t1 - 1e-4),
            contact: seg
                .is_some_and(|s| s.touch && (s.t1 - REFINE_BEFORE..=s.t1 + 1e-4).contains(&t)),
            push_near: ctx
                .last_push
                .get()
                .filter(|_| {
                    ctx.last_t
                        .get()
                        .is_some_and(|lt| (t - lt).abs() <= PUSH_NEAR)
                })
                .map(|p| self.torso_rot(world) * p),
            natural_elbow: false,
        };
        let mut key = ctx.key_scratch.take();
        self.fill_arm_key(
            &mut key, ctx, &frame, ask_target, ask_rot, &fingers, touch, pivot, cont,
        );
        let remembered = match &*ctx.memo.borrow() {
            Some((k, ap, sw, rest, push)) if *k == key => Some((*ap, *sw, *rest, *push)),
            _ => None,
        };
        let ap = match remembered {
            Some((ap, sw, rest, push)) => {
                ctx.last_swivel.set(sw);
                ctx.scan_rest.set(rest);
                ctx.last_push.set(push);
                *ctx.key_scratch.borrow_mut() = key;
                ap
            }
            None => {
                let fk = hand_fk(self.body, ctx, &fingers);
                let points = self.hand_points_from(ctx, &fingers, Some(&fk));
                let ap = self.arm_with_body(
                    ctx,
                    ArmAsk {
                        frame: &frame,
                        centres,
                        target: ask_target,
                        hand_rot: ask_rot,
                        fk: &fk,
                        hand_points: &points,
                        touch,
                        pivot,
                        cont,
                    },
                );
                let memo = (
                    key,
                    ap,
                    ctx.last_swivel.get(),
                    ctx.scan_rest.get(),
                    ctx.last_push.get(),
                );
                if let Some(old) = ctx.memo.replace(Some(memo)) {
                    *ctx.key_scratch.borrow_mut() = old.0;
                }
                ap
            }
        };
        // (A close place whose corrections its movements carry holds the hand too: the
        // segment after them leaves from where they held it.  Started from the place as
        // planned, BAKKER's hands, held 3 cm farther apart and forward than planned as they
        // moved out, jumped 4 cm back and inward at each move's end.)
        if let Some(s) = seg.filter(|s| {
            s.touch
                || (s.pivot.is_some() && (t <= s.t1 + 1e-4 || s.holds_close()))
                || s.source.is_some()
        }) {
            // (Against the place and turn planned, before any carried correction.)
            let (target, hand_rot) = if t > s.t1 || s.source.is_some() {
                (planned, planned_rot)
            } else {
                (target, hand_rot)
            };
            let turn = (ap.hand_rot * hand_rot.conjugate()).normalize();
            let held = Some((t, ap.wrist_pos - target, turn));
            // (A return's own from its end on: over the way the hand still leaves from
            // what the movement before it held.)
            if s.touch
                || (s.source.is_some() && t >= s.t1 - 1e-4)
                || (s.holds_close() && t > s.t1 + 1e-4)
            {
                ctx.held.set(held);
            }
            if t <= s.t1 + 1e-4 && s.source.is_none() {
                ctx.contact_held.set(held);
            }
        }
        (ap, fingers)
    }

    /// Writes the inputs of [`Self::arm_with_body`] for `ctx`'s arm into `key` (see
    /// [`ArmKey`]), reusing its buffers.
    #[allow(clippy::too_many_arguments)]
    fn fill_arm_key(
        &self,
        key: &mut ArmKey,
        ctx: &HandCtx<'_>,
        frame: &Frame<'_>,
        target: Vec3,
        hand_rot: Quat,
        fingers: &[Quat],
        touch: Option<f32>,
        pivot: Option<Pivot>,
        cont: Continuity,
    ) {
        let v = &self.body.volumes;
        let anchor = ctx.arm.anchor;
        let joints = [
            anchor,
            ctx.arm.shoulder,
            self.body.torso_joint,
            v.torso.as_ref().map_or(anchor, |t| t.joint),
            v.head.as_ref().map_or(anchor, |h| h.joint),
            v.neck.as_ref().map_or(anchor, |n| n.joint),
        ];
        key.target = target;
        key.hand_rot = hand_rot;
        key.fingers.clear();
        key.fingers.extend_from_slice(fingers);
        key.touch = touch;
        key.pivot = pivot;
        key.prev = ctx.last_swivel.get();
        key.last_arm = ctx.last_arm.get();
        key.cont = cont;
        key.scan_rest = ctx.scan_rest.get();
        key.world = joints.map(|j| frame.world[j]);
        key.local.clear();
        key.local
            .extend(ctx.arm.chain.iter().map(|&j| frame.local[j]));
    }

    /// Arm IK that keeps the hand and forearm out of the body: the natural elbow swivel
    /// first, a search over the swivel when a limit or the body interferes, then the wrist
    /// moved out of the body if the hand would be inside it.
    fn arm_with_body(&self, ctx: &HandCtx<'_>, ask: ArmAsk<'_>) -> ArmPose {
        let solve = |wide| self.arm_with_body_once(ctx, ask, wide);
        let ap = solve(false);
        // A touching part still far off its contact (the hand turned about it could not
        // come out of the body at the elbow swivel it was tried at): solved again with
        // every turn tried at other swivels too, kept where that brings the part nearer
        // and the hand and forearm no deeper.
        let Some(pv) = ask
            .pivot
            .filter(|pv| ask.touch.is_some() && ask.cont.contact && !pv.leaving)
        else {
            return ap;
        };
        let pl = hand_local(self.body, ctx, ask.fk, pv.joint, pv.offset);
        let contact = ask.target + ask.hand_rot * pl;
        let part_miss = |ap: &ArmPose| (contact - (ap.wrist_pos + ap.hand_rot * pl)).length();
        let first = part_miss(&ap);
        if first <= RETRY_MISS {
            return ap;
        }
        let kept = (
            ctx.last_swivel.get(),
            ctx.last_push.get(),
            ctx.scan_rest.get(),
        );
        let again = solve(true);
        let vols = self.volumes_in(ask.frame.world);
        let depth = |ap: &ArmPose| {
            let rots = [ap.clavicle, ap.shoulder, ap.elbow, ap.wrist];
            let d = self.arm_depth(ctx, ask.frame, &vols, &rots, ask.hand_points);
            (d - ask.touch.unwrap_or(0.0)).max(0.0)
        };
        if part_miss(&again) + RETRY_GAIN < first && depth(&again) <= depth(&ap) + 1e-3 {
            return again;
        }
        ctx.last_swivel.set(kept.0);
        ctx.last_push.set(kept.1);
        ctx.scan_rest.set(kept.2);
        ap
    }

    /// [`Self::arm_with_body`]'s one solve; `wide`: a hand turned about its touching part
    /// tries each turn at other elbow swivels too, even where one turn takes it out of the
    /// body at this swivel (the limits may not let the arm take that turn here).
    fn arm_with_body_once(&self, ctx: &HandCtx<'_>, ask: ArmAsk<'_>, wide: bool) -> ArmPose {
        let ArmAsk {
            frame,
            centres,
            target,
            hand_rot,
            fk,
            hand_points,
            touch,
            pivot,
            cont,
        } = ask;
        let body = self.body;
        let rel = ik::relative(&ctx.arm, frame, centres, target);
        let nat = ik::natural_swivel(rel);
        let allowance = touch.unwrap_or(0.0);
        let touch = touch.is_some();
        let vols = self.volumes_in(frame.world);
        let wrot = |j: usize| rot_of(&frame.world[j]);
        let part_of = |pv: &Pivot| hand_local(body, ctx, fk, pv.joint, pv.offset);
        // The hand's points, and the ball around them (hand-local centre, radius): the
        // volumes it cannot reach are skipped for all of them.
        let (locals, ball_c, ball_r) = (
            hand_points.points.as_slice(),
            hand_points.centre,
            hand_points.radius,
        );
        let hand_depth_of = |ap: &ArmPose| -> (f32, Vec3) {
            let mut worst = (0.0f32, Vec3::ZERO);
            let reach = vols.reach(ap.wrist_pos + ap.hand_rot * ball_c, ball_r);
            if reach == [false; 3] {
                return worst;
            }
            // The deepest point's exit direction only.
            let mut deepest = None;
            for l in locals {
                let w = ap.wrist_pos + ap.hand_rot * *l;
                if let Some((d, v)) = vols.deepest_in(reach, w) {
                    if d > worst.0 {
                        worst.0 = d;
                        deepest = Some((v, w));
                    }
                }
            }
            if let Some((v, w)) = deepest {
                worst.1 = vols.exit_from(v, wrot, w);
            }
            worst
        };
        // The last pose measured and its depth: the same solve is often measured twice in a
        // row (before and after the push out of the body finds nothing to do).
        let depth_seen: std::cell::Cell<Option<DepthSeen>> = std::cell::Cell::new(None);
        let hand_depth = |ap: &ArmPose| -> (f32, Vec3) {
            if let Some((w, r, d)) = depth_seen.get() {
                if w == ap.wrist_pos && r == ap.hand_rot {
                    return d;
                }
            }
            let d = hand_depth_of(ap);
            depth_seen.set(Some((ap.wrist_pos, ap.hand_rot, d)));
            d
        };
        // The upper arm's axis deeper than UPPER_SLACK in the torso or head: an elbow drawn in
        // across the chest (WATER's fingers at the lips with the elbow in front of the
        // breastbone, the upper arm 4.7 cm inside the chest; 193 signs had an upper arm over
        // 1 cm in the body).  (The slack keeps out the shoulder's own graze of the torso:
        // weighed from 0 the search moved elsewhere and BROODTROMMEL's fast swing of the
        // hand about a fingertip contact grazed the chin.)
        let upper_depth = |ap: &ArmPose| -> f32 {
            let mut worst = 0.0f32;
            for f in [0.5, 0.75, 1.0] {
                worst = worst.max(vols.depth(ap.shoulder_pos.lerp(ap.elbow_pos, f)));
            }
            (worst - UPPER_SLACK).max(0.0)
        };
        let forearm_depth = |ap: &ArmPose| -> f32 {
            let mut worst = 0.0f32;
            for f in [0.35, 0.65] {
                worst = worst.max(vols.depth(ap.elbow_pos.lerp(ap.wrist_pos, f)));
            }
            worst
        };
        // The same with the point near the wrist too (the three the pose-sanity test
        // checks): what the corrections after the swivel search must leave out of the body.
        // (The search itself weighs the two above: weighing the third there too moves every
        // solve, for no measured gain.)
        let forearm_in = |ap: &ArmPose| -> f32 {
            [0.35, 0.65, 0.9]
                .iter()
                .map(|&f| vols.depth(ap.elbow_pos.lerp(ap.wrist_pos, f)))
                .fold(0.0f32, f32::max)
        };
        // An elbow far behind the shoulder (the arm wrapped behind the back to reach across
        // the body) is no signer's: it costs by how far.
        let s_pos = Vec3::from(frame.world[ctx.arm.shoulder].translation);
        let fwd = rot_of(&frame.world[body.torso_joint]) * Vec3::Z;
        let behind = |ap: &ArmPose| ((s_pos - ap.elbow_pos).dot(fwd) - ELBOW_BEHIND).max(0.0);
        // The wrist's target in front of the shoulders (not at the back or the buttocks),
        // or deep in the body: only a movement into it from the front takes it there (a
        // big movement in from the chest ends behind the shoulders' plane, and its way
        // out through the back took the hand behind the body).
        let in_front = (target - s_pos).dot(fwd) > 0.0 || vols.depth(target) > INTO_BODY;
        let turn_cost = if cont.natural_elbow {
            VIA_TURN_COST
        } else {
            TURN_COST
        };
        let cost = |ap: &ArmPose, swivel: f32| -> f32 {
            ap.miss * 40.0
                + ap.turn_miss * turn_cost
                + ((forearm_depth(ap) + upper_depth(ap)) * 60.0)
                + behind(ap) * BEHIND_COST
                + (swivel - nat).abs() * 0.08
        };
        // The arm solved for the wrist at `goal` with the hand turned to `rot`.
        // Most solves repeat the last wrist goal with another swivel or hand rotation: the
        // goal's swivel-independent part is prepared once.
        let prepared: std::cell::Cell<Option<ik::Reach>> = std::cell::Cell::new(None);
        // Swivels turn the elbow the other way (set only for a free hand, below).
        let mirrored = std::cell::Cell::new(false);
        let solve_with = |goal: Vec3, rot: Quat, sw: f32| {
            let reach = match prepared.get() {
                Some(r) if r.target() == goal => r,
                _ => {
                    let r = ik::prepare(
                        &ctx.arm,
                        frame,
                        centres,
                        goal,
                        self.limits,
                        ctx.clavicle_free,
                    );
                    prepared.set(Some(r));
                    r
                }
            };
            let reach = if mirrored.get() {
                reach.mirrored()
            } else {
                reach
            };
            ik::solve_prepared(
                &ctx.arm,
                frame,
                centres,
                &reach,
                rot,
                sw,
                self.limits,
                cont.twist_near,
            )
        };
        let solve = |goal: Vec3, sw: f32| solve_with(goal, hand_rot, sw);
        // All the arm's joints refined together about `start` for the lowest `judge`
        // (`ik::refine_contact`), the hand's turn measured from `rot`.
        let refine = |start: &ArmPose, judge: &dyn Fn(&ArmPose) -> f32, goal: Vec3, rot: Quat| {
            let posed = |rots: [Quat; 4], a: &ik::ArmPoints| ArmPose {
                clavicle: rots[0],
                shoulder: rots[1],
                elbow: rots[2],
                wrist: rots[3],
                shoulder_pos: a.shoulder_pos,
                elbow_pos: a.elbow_pos,
                wrist_pos: a.wrist_pos,
                hand_rot: a.hand_rot,
                miss: (a.wrist_pos - goal).length(),
                turn_miss: a.hand_rot.angle_between(rot),
                ..*start
            };
            let rots = [start.clavicle, start.shoulder, start.elbow, start.wrist];
            ik::refine_contact(
                &ctx.arm,
                frame,
                centres,
                (self.limits, ctx.clavicle_free),
                rots,
                |a| judge(&posed(rots, a)),
            )
            .map(|(r, a)| posed(r, &a))
        };
        // An elbow moves continuously: start where the previous sample ended, a few degrees
        // nearer the natural swivel when that is as good, and search locally; the whole
        // range only when the local search finds nothing without a fault, each swivel there
        // costing its distance from the previous one.  (Forgetting the previous swivel once
        // it was 30° from the natural one let near-equal branches alternate between
        // samples: the elbow jumped up to 60 cm from one frame to the next.)
        let attempt = |prev: Option<f32>| -> (ArmPose, f32, Vec3, Quat) {
            let mut goal = target;
            let bad = |ap: &ArmPose| {
                ap.clamped
                    || ap.miss > 0.003
                    || forearm_depth(ap) > 0.0
                    || upper_depth(ap) > 0.0
                    || behind(ap) > 0.0
            };
            // The relaxed swivel first: when it has no fault the previous one need not be
            // solved at all.
            let (start, mut best) = match prev {
                Some(p) => {
                    let toward = p + (nat - p).clamp(-RELAX, RELAX);
                    let relaxed = (toward != p).then(|| solve(goal, toward));
                    match relaxed {
                        Some(ap) if !bad(&ap) => (toward, ap),
                        Some(ap) => {
                            let at_p = solve(goal, p);
                            if bad(&at_p) && cost(&ap, toward) < cost(&at_p, p) {
                                (toward, ap)
                            } else {
                                (p, at_p)
                            }
                        }
                        None => (p, solve(goal, p)),
                    }
                }
                None => (nat, solve(goal, nat)),
            };
            let mut best_sw = start;
            if bad(&best) {
                let cont = |sw: f32| prev.map_or(0.0, |p| (sw - p).abs() * CONTINUITY);
                let mut best_cost = cost(&best, best_sw) + cont(best_sw);
                // Takes the swivel `sw` when its solution costs less; whether it did.
                let mut take = |sw: f32, best: &mut ArmPose, best_sw: &mut f32| -> bool {
                    let ap = solve(goal, sw);
                    let c = cost(&ap, sw) + cont(sw);
                    let better = c < best_cost;
                    if better {
                        best_cost = c;
                        *best = ap;
                        *best_sw = sw;
                    }
                    better
                };
                // A clamp that costs the hand less than CLAMP_TURN_SEEN of its turn (and
                // the wrist under 3 mm) is no reason to swivel away from the natural elbow.
                let minor = !touch
                    && best.clamped
                    && best.turn_miss <= CLAMP_TURN_SEEN
                    && best.miss <= 0.003
                    && forearm_depth(&best) <= 0.0
                    && upper_depth(&best) <= 0.0
                    && behind(&best) <= 0.0;
                if prev.is_some() {
                    // Local: step 6° each way while it improves.
                    for dir in [-1.0f32, 1.0] {
                        if minor && dir * (best_sw - nat) >= 0.0 {
                            continue;
                        }
                        let mut sw = best_sw;
                        for _ in 0..4 {
                            sw += dir * 6.0 * DEG;
                            if !(-35.0 * DEG..=120.0 * DEG).contains(&sw)
                                || !take(sw, &mut best, &mut best_sw)
                            {
                                break;
                            }
                        }
                    }
                }
                // A solution that reaches but that the limits clamp (common) gets a coarser
                // whole-range search: in 24° steps instead of 12°, half the solves.
                // While a fault persists from sample to sample, a scan that found no
                // other branch is repeated only every SCAN_REST + 1 samples.
                let rest = ctx.scan_rest.get();
                let resting = prev.is_some() && rest > 0 && bad(&best);
                if resting {
                    ctx.scan_rest.set(rest - 1);
                }
                if !resting && (prev.is_none() || bad(&best)) {
                    let before = best_sw;
                    // (An upper arm in the body alone gets the coarser scan: its way out
                    // is a wide swivel, which the coarse steps find; the figures in
                    // docs/sigml.md were measured so.)
                    let fault = prev.is_none() || best.miss > 0.003 || forearm_depth(&best) > 0.0;
                    let (step, ks) = if fault {
                        (12.0, -4..=9)
                    } else {
                        (24.0, -2..=4)
                    };
                    for k in ks {
                        let sw = nat + k as f32 * step * DEG;
                        if (-35.0 * DEG..=120.0 * DEG).contains(&sw) && sw != start {
                            take(sw, &mut best, &mut best_sw);
                        }
                    }
                    for d in [-6.0, 6.0] {
                        let sw = best_sw + d * DEG;
                        take(sw, &mut best, &mut best_sw);
                    }
                    let kept = (best_sw - before).abs() < 7.0 * DEG;
                    ctx.scan_rest
                        .set(if kept && prev.is_some() { SCAN_REST } else { 0 });
                }
            }
            // A free wrist far from its goal (beyond what its reach explains): the
            // swivel's sense may have flipped since the previous sample (`ik::Reach::mirrored`, a
            // wrist crossing the shoulder's frontal plane), and with the sense reversed the
            // previous swivel keeps the elbow where it was.  (BERG's hand, rising to the
            // top of the head, missed its goal by 46 cm at every swivel the search tries,
            // the elbow thrown behind the back for three frames.)
            // It must put the elbow nearer where the previous sample had it (VERKLEDEN's
            // elbow, behind the shoulder as the hand circled beside it, jumped forward),
            // and the arm no deeper in the body.
            if let (Some(p), false, Some(last)) = (prev, touch, ctx.last_arm.get()) {
                if best.miss > best.out_of_reach + FLIP_MISS {
                    mirrored.set(true);
                    let ap = solve(goal, p);
                    let was = ik::arm_points(&ctx.arm, frame, centres, &last, ctx.clavicle_free)
                        .elbow_pos;
                    if ap.miss + FLIP_MISS < best.miss
                        && (ap.elbow_pos - was).length() < (best.elbow_pos - was).length()
                        && forearm_in(&ap) <= forearm_in(&best) + 1e-4
                        && hand_depth(&ap).0 <= hand_depth(&best).0 + 1e-4
                    {
                        (best, best_sw) = (ap, p);
                    } else {
                        mirrored.set(false);
                    }
                }
            }
            // The hand inside the body while a part of it touches: turn the hand about that
            // part (keeping the contact) until it is out.  The part stays on the point it was
            // sent to: after each solve the wrist goal is corrected by where the part actually
            // is (a wrist held at its limit turns the hand less than asked, which would move
            // the part off its target).
            let mut cur_rot = hand_rot;
            // Leaving a touch, a hand that is out of the body needs no turn about the part
            // that touched; but one the previous sample of the way turned far is turned
            // back over a few samples, not at once, where that keeps it out (PROFESSOR's
            // hooked hand, leaving the neck, was turned 84° about its thumb at one sample
            // and 5° at the next, out of the body either way: it flipped 111° in a frame).
            if let (Some(pv), Some(turn), Some(dt)) = (
                pivot.filter(|pv| pv.leaving && hand_depth(&best).0 <= allowance + 1e-4),
                cont.turn_near,
                cont.unturn,
            ) {
                let angle = turn.angle_between(Quat::IDENTITY);
                let back = UNTURN_RATE * dt;
                if angle > back {
                    let pl = part_of(&pv);
                    let contact = target + hand_rot * pl;
                    let rc =
                        (Quat::IDENTITY.slerp(turn, 1.0 - back / angle) * hand_rot).normalize();
                    let g = contact - rc * pl;
                    let ap = solve_with(g, rc, best_sw);
                    if hand_depth(&ap).0 <= allowance + 1e-4
                        && forearm_in(&ap) <= forearm_in(&best) + 1e-4
                        && ap.miss <= best.miss + 0.005
                    {
                        (best, goal, cur_rot) = (ap, g, rc);
                    }
                }
            }
            let pivot = pivot.filter(|pv| !pv.leaving || hand_depth(&best).0 > allowance + 1e-4);
            if let Some(pv) = pivot {
                let pl = part_of(&pv);
                let contact = target + hand_rot * pl;
                let out = (rot_of(&frame.world[body.torso_joint]) * pv.out).normalize_or(Vec3::Z);
                let rot = hand_rot;
                // The solve that brings the part closest is kept: past the arm's reach,
                // adding the error to the goal again and again sends the goal away (metres)
                // while the hand stays where it is.
                let correct = |best: &mut ArmPose, goal: &mut Vec3, rot: Quat, sw: f32| {
                    let miss = |ap: &ArmPose| contact - (ap.wrist_pos + ap.hand_rot * pl);
                    let (mut ap, mut g) = (*best, *goal);
                    let mut kept = miss(best).length();
                    for _ in 0..3 {
                        let err = miss(&ap);
                        if err.length() < 5e-4 {
                            break;
                        }
                        g += err;
                        ap = solve_with(g, rot, sw);
                        let e = miss(&ap).length();
                        if e < kept {
                            (kept, *best, *goal) = (e, ap, g);
                        }
                    }
                };
                correct(&mut best, &mut goal, rot, best_sw);
                let (depth0, _) = hand_depth(&best);
                if depth0 > allowance + 1e-4 {
                    // Turn the hand, as a rigid body about the part in contact, to the nearest
                    // orientation that takes it out of the body: candidate turns about the
                    // torso's axes and about the axis that swings the wrist outward, a few
                    // degrees at a time; the least deep wins, small turns preferred.
                    // The deepest point of the hand turned to `rot_c`; with `cap`, the search
                    // may stop at the first point deeper than it (a value over `cap`).
                    // The point found deepest last time is measured first: with a cap the
                    // search then mostly ends at it.
                    let hot = std::cell::Cell::new(0usize);
                    let rigid_depth_capped = |rot_c: Quat, cap: f32| -> f32 {
                        let wrist = contact - rot_c * pl;
                        let mut worst = 0.0f32;
                        let reach = vols.reach(wrist + rot_c * ball_c, ball_r);
                        if reach == [false; 3] {
                            return worst;
                        }
                        let first = hot.get().min(locals.len().saturating_sub(1));
                        let order =
                            std::iter::once(first).chain((0..locals.len()).filter(|&k| k != first));
                        for k in order {
                            let p = wrist + rot_c * locals[k];
                            if let Some((d, _)) = vols.deepest_in(reach, p) {
                                if d > worst {
                                    worst = d;
                                    hot.set(k);
                                }
                                if worst > cap {
                                    break;
                                }
                            }
                        }
                        worst
                    };
                    let rigid_depth = |rot_c: Quat| rigid_depth_capped(rot_c, f32::INFINITY);
                    let achieved = best.hand_rot;
                    let torso = rot_of(&frame.world[body.torso_joint]);
                    let lever = best.wrist_pos - contact;
                    let swing = lever.cross(out).normalize_or_zero();
                    let mut axes = vec![swing, -swing];
                    if let Some(ax) = cont.turn_aim {
                        axes.insert(0, ax);
                    }
                    // In mirrored order for the left hand (a turn about +y or +z mirrors to
                    // one about -y or -z), so that where two turns take the hand out equally
                    // both hands of a symmetric sign take the same one (SCHAAP's left hand
                    // ended 13 cm above its right).
                    let m = if ctx.side == BodySide::Left {
                        -1.0
                    } else {
                        1.0
                    };
                    for ax in [Vec3::X, Vec3::Y * m, Vec3::Z * m] {
                        axes.push(torso * ax);
                        axes.push(-(torso * ax));
                    }
                    // A turn far from the one the previous sample took costs half as much
                    // as a turn from the rotation asked: where two turns take the hand out about
                    // equally, the samples do not alternate between them (BOERIN's thumb
                    // passed through the collarbone between two samples turned about
                    // different axes).  The angles alone are a lower bound of a score, as
                    // the search below assumes.
                    let prev_rot = cont.turn_near.map(|turn| (turn * hand_rot).normalize());
                    let away = |rc: Quat| prev_rot.map_or(0.0, |p| 0.005 * rc.angle_between(p));
                    let off_aim = |rc: Quat| {
                        cont.turn_aim.map_or(0.0, |ax| {
                            let turn = (rc * achieved.conjugate()).normalize();
                            let along = Quat::from_axis_angle(ax, rc.angle_between(achieved));
                            let against = if turn.xyz().dot(ax) < 0.0 {
                                AIM_AGAINST
                            } else {
                                0.0
                            };
                            AIM_COST * rc.angle_between((along * achieved).normalize()) + against
                        })
                    };
                    // A turn that puts the wrist behind the touched site (through the body
                    // from it) costs by how far: VUIL's right hand, its fingertip on the
                    // left side of the neck, was turned out of the neck with the wrist 25
                    // cm behind it, and the elbow swung behind the back.
                    let through = |rc: Quat| {
                        if pv.on_body {
                            ((rc * pl).dot(out) - SITE_BEHIND).max(0.0)
                        } else {
                            0.0
                        }
                    };
                    let score = |d: f32, angle: f32, rc: Quat| {
                        (d - allowance).max(0.0)
                            + 0.01 * angle
                            + away(rc)
                            + off_aim(rc)
                            + through(rc)
                    };
                    let mut cands: Vec<(f32, Quat)> = Vec::new();
                    // Up to 60° in steps of 6°; when no turn that small takes the hand out,
                    // on to 120° in steps of 12° (a written orientation that faces the part
                    // away from the site needs a large turn, which the orientation report
                    // counts as turned at a touch).
                    // Only the best four candidates are used: once four are known, a turn
                    // whose angle alone scores no better than the fourth cannot be among
                    // them (nor can larger turns about the same axis), so its depth is
                    // not needed, only, in the first round, whether it takes the hand out
                    // (which decides whether the second round runs); the first point deeper
                    // than the allowance answers that.
                    // The four best scores kept so far, kept up as candidates come.
                    let mut best4 = [f32::INFINITY; 4];
                    // Measures the turn `rc` (`angle` from the achieved rotation) and keeps it
                    // in `cands` unless it cannot be among the best four (then `None`):
                    // deeper than the cap it cannot be either (a score at or over the
                    // fourth's), so the depth search may stop there; such a turn is deeper
                    // than the allowance, so not "out".  Its depth.
                    let consider = |rc: Quat,
                                    angle: f32,
                                    best4: &mut [f32; 4],
                                    cands: &mut Vec<(f32, Quat)>|
                     -> Option<f32> {
                        let cap = if best4[3].is_finite() {
                            // (1e-5 over it: rounding cannot make a kept score.)
                            best4[3] - 0.01 * angle + allowance + 1e-5
                        } else {
                            f32::INFINITY
                        };
                        let d = rigid_depth_capped(rc, cap);
                        if d > cap {
                            return None;
                        }
                        let sc = score(d, angle, rc);
                        if sc < best4[3] {
                            best4[3] = sc;
                            best4.sort_by(f32::total_cmp);
                        }
                        cands.push((sc, rc));
                        Some(d)
                    };
                    let mut out_found = false;
                    // The previous sample's turn, first.
                    if let Some(p) = prev_rot {
                        let angle = p.angle_between(achieved);
                        if angle > 1e-3 {
                            consider(p, angle, &mut best4, &mut cands);
                        }
                    }
                    for (round, (steps, step, from)) in
                        [(10, 6.0, 0.0), (5, 12.0, 60.0)].into_iter().enumerate()
                    {
                        if out_found {
                            break;
                        }
                        for &ax in &axes {
                            if ax.length_squared() < 0.5 {
                                continue;
                            }
                            for k in 1..=steps {
                                let angle = (from + k as f32 * step) * DEG;
                                let rc = (Quat::from_axis_angle(ax, angle) * achieved).normalize();
                                if cands.len() >= 4 && 0.01 * angle >= best4[3] {
                                    if round == 0
                                        && !out_found
                                        && rigid_depth_capped(rc, allowance) <= allowance
                                    {
                                        out_found = true;
                                        break;
                                    }
                                    if round > 0 || out_found {
                                        break;
                                    }
                                    continue;
                                }
                                let Some(d) = consider(rc, angle, &mut best4, &mut cands) else {
                                    continue;
                                };
                                if d <= allowance {
                                    out_found = true;
                                    break;
                                }
                            }
                        }
                    }
                    cands.sort_by(|a, b| a.0.total_cmp(&b.0));
                    // No turn about one axis takes the hand out (a written orientation that
                    // points the fingers into the body, or faces the touching part away
                    // from it, needs a turn about two): a second turn, about each axis
                    // again, from the best single one.
                    if !out_found {
                        if let Some(&(_, base)) = cands.first() {
                            for &ax in &axes {
                                if ax.length_squared() < 0.5 {
                                    continue;
                                }
                                for k in 1..=10 {
                                    let rc = (Quat::from_axis_angle(ax, k as f32 * 6.0 * DEG)
                                        * base)
                                        .normalize();
                                    let angle = (rc * achieved.conjugate()).normalize();
                                    let angle = 2.0 * angle.w.abs().min(1.0).acos();
                                    // As in the first search: only what can be among the
                                    // best four is measured to the end.
                                    if 0.01 * angle >= best4[3] {
                                        continue;
                                    }
                                    let d = consider(rc, angle, &mut best4, &mut cands);
                                    if d.is_some_and(|d| d <= allowance) {
                                        break;
                                    }
                                }
                            }
                            cands.sort_by(|a, b| a.0.total_cmp(&b.0));
                        }
                    }
                    // The best few, solved: limits decide which of them the arm can take.
                    // Each is judged by how deep the hand stays plus how far the part ends up
                    // from its target (an arm that cannot take the turn misses the contact).
                    let judge = |ap: &ArmPose| -> f32 {
                        let miss = (contact - (ap.wrist_pos + ap.hand_rot * pl)).length();
                        (hand_depth(ap).0 - allowance).max(0.0) + miss
                    };
                    let mut pick = (judge(&best), best, goal, rot, best_sw);
                    // Where no single turn took the hand out (or in a wide solve), the
                    // arm may need another elbow swivel to take the turn (the wrist's
                    // limits): a few are tried.
                    let swivels: &[f32] = if out_found && !wide {
                        &[0.0]
                    } else {
                        &[0.0, -20.0 * DEG, 20.0 * DEG, 40.0 * DEG]
                    };
                    'cands: for &(_, rc) in cands.iter().take(4) {
                        for &dsw in swivels {
                            let sw = (best_sw + dsw).clamp(-35.0 * DEG, 120.0 * DEG);
                            let mut g = contact - rc * pl;
                            let mut ap = solve_with(g, rc, sw);
                            correct(&mut ap, &mut g, rc, sw);
                            // Another swivel costs as a change of branch does.
                            let j = judge(&ap) + (sw - best_sw).abs() * SWITCH_PER_RAD;
                            if std::env::var_os("GEBAAR_DEBUG").is_some() {
                                eprintln!(
                                    "  cand rigid {:.4} judged {j:.4} turn {:.0}° clamped {} miss {:.3} sw {:.0}°",
                                    rigid_depth(rc),
                                    ap.turn_miss.to_degrees(),
                                    ap.clamped,
                                    ap.miss,
                                    sw.to_degrees()
                                );
                            }
                            if j + 5e-4 < pick.0 {
                                pick = (j, ap, g, rc, sw);
                                if j <= 1e-3 {
                                    break 'cands;
                                }
                            }
                            // Another swivel only for a turn this one cannot take well.
                            if j <= 0.003 {
                                break;
                            }
                        }
                    }
                    best = pick.1;
                    goal = pick.2;
                    cur_rot = pick.3;
                    best_sw = pick.4;
                    if std::env::var_os("GEBAAR_DEBUG").is_some() {
                        let tr = (torso.conjugate() * (cur_rot * achieved.conjugate())).normalize();
                        let (ax, an) = tr.to_axis_angle();
                        eprintln!(
                            "pivot depth {depth0:.4} -> {:.4} turn {:.0}° about {:.2?} prev {:?}",
                            hand_depth(&best).0,
                            an.to_degrees(),
                            ax,
                            prev_rot.map(|p| p.angle_between(cur_rot).to_degrees())
                        );
                        for (k, l) in locals.iter().enumerate() {
                            let w = best.wrist_pos + best.hand_rot * *l;
                            let d = vols.depth(w);
                            if d > 0.003 {
                                eprintln!("  point {k} {:?} depth {d:.4}", ctx.points[k]);
                            }
                        }
                    }
                }
                // A touching part still off its contact with the hand out of the body: the
                // wrist goal lies where the arm cannot take it (nearer the shoulder than the
                // arm folds to, for a fingertip on the shoulder with the fingers pointing
                // back along the arm; or beyond its reach).  The hand turns about the part,
                // swinging the wrist away from the shoulder or toward it, while that brings
                // the part nearer its contact (small turns preferred).
                let part_miss =
                    |ap: &ArmPose| (contact - (ap.wrist_pos + ap.hand_rot * pl)).length();
                if !pv.leaving && part_miss(&best) > REACH_TURN_MISS {
                    let judge = |ap: &ArmPose| -> f32 {
                        (hand_depth(ap).0 - allowance).max(0.0) + part_miss(ap)
                    };
                    let base = best.hand_rot;
                    let w = contact - base * pl;
                    let axis = (w - contact).cross(w - s_pos).normalize_or_zero();
                    if axis != Vec3::ZERO {
                        const STEP: f32 = 10.0 * DEG;
                        let mut pick = (judge(&best), best, goal, cur_rot);
                        for dir in [1.0f32, -1.0] {
                            for k in 1..=9 {
                                let angle = k as f32 * STEP;
                                let rc =
                                    (Quat::from_axis_angle(axis * dir, angle) * base).normalize();
                                let mut g = contact - rc * pl;
                                let mut ap = solve_with(g, rc, best_sw);
                                correct(&mut ap, &mut g, rc, best_sw);
                                let judged = judge(&ap);
                                let j = judged + 0.01 * angle;
                                if j + 5e-4 < pick.0 {
                                    pick = (j, ap, g, rc);
                                }
                                // A larger turn costs more than it could gain.
                                if judged < 0.01 * STEP {
                                    break;
                                }
                            }
                            if pick.0 < 0.01 * STEP {
                                break;
                            }
                        }
                        (best, goal, cur_rot) = (pick.1, pick.2, pick.3);
                    }
                }
                // Still off: the joints are refined together about the best solve, the hand
                // turning from its orientation where the limits leave no other way.
                if cont.contact && !pv.leaving && part_miss(&best) > REACH_TURN_MISS {
                    let judge = |ap: &ArmPose| -> f32 {
                        (hand_depth(ap).0 - allowance).max(0.0)
                            + part_miss(ap)
                            + REFINE_PER_RAD * ap.hand_rot.angle_between(cur_rot)
                    };
                    if let Some(ap) = refine(&best, &judge, goal, cur_rot) {
                        if std::env::var_os("GEBAAR_DEBUG").is_some() {
                            eprintln!(
                                "  refine miss {:.4} -> {:.4} judged {:.4} -> {:.4} forearm {:.4} -> {:.4} depth {:.4} -> {:.4}",
                                part_miss(&best),
                                part_miss(&ap),
                                judge(&best),
                                judge(&ap),
                                forearm_in(&best),
                                forearm_in(&ap),
                                hand_depth(&best).0,
                                hand_depth(&ap).0
                            );
                        }
                        // Only a refinement that brings the part nearer, the hand no
                        // deeper: taking a hand out of the body is the push's job after.
                        if judge(&ap) + 5e-4 < judge(&best)
                            && part_miss(&ap) + 1e-3 < part_miss(&best)
                            && hand_depth(&ap).0.max(allowance)
                                <= hand_depth(&best).0.max(allowance) + 5e-4
                            && forearm_in(&ap) <= forearm_in(&best) + 1e-4
                            && behind(&ap) <= behind(&best)
                        {
                            best = ap;
                        }
                    }
                }
            }
            // The hand or forearm inside the body: move the wrist out and solve again.
            let forearm_exit = |ap: &ArmPose| -> (f32, Vec3) {
                let mut worst = (0.0f32, Vec3::ZERO);
                for f in [0.35, 0.65, 0.9] {
                    let p = ap.elbow_pos.lerp(ap.wrist_pos, f);
                    if let Some((d, dir)) = vols.depth_and_exit(wrot, p) {
                        if d > worst.0 {
                            worst = (d, dir);
                        }
                    }
                }
                worst
            };
            for _round in 0..3 {
                let (hd, hdir) = hand_depth(&best);
                // A touching hand keeps its contact: the swivel search keeps its forearm
                // out where it can.
                let (fd, fdir) = if touch {
                    (0.0, Vec3::ZERO)
                } else {
                    forearm_exit(&best)
                };
                let (depth, dir, allow) = if fd > hd {
                    (fd, fdir, 0.0)
                } else {
                    (hd, hdir, allowance)
                };
                // A hand in front of the body leaves it forward, sideways or up, never
                // backward: the nearest way out of a point deep in the neck or at the
                // sternum can be through the back, and the hand went behind the neck
                // (GEDULD's circle at the sternal notch: the elbow behind the back).
                // Deep in the body in front of the shoulders, the hand was taken there by a
                // movement into the body from the front (STUDENT's big movement in from the
                // chest): it comes back out of the front, where it went in. The nearest way
                // out led it to the side, out of reach, and then behind the back.
                // (From INTO_BODY deep to twice that the way out turns to the front, so
                // that the hand does not jump between samples either side of a depth.)
                let dir = if in_front {
                    let dir = ik::not_backward(dir, fwd);
                    let w = if touch {
                        0.0
                    } else {
                        ((depth - INTO_BODY) / INTO_BODY).clamp(0.0, 1.0)
                    };
                    (dir * (1.0 - w) + fwd * w).normalize_or(fwd)
                } else {
                    dir
                };
                if depth > allow + 1e-4 && dir.length_squared() > 0.5 {
                    goal += dir * (depth - allow + if touch { 0.0 } else { 0.008 });
                    best = solve_with(goal, cur_rot, best_sw);
                } else {
                    break;
                }
            }
            (best, best_sw, goal, cur_rot)
        };
        let prev = ctx.last_swivel.get();
        let (mut best, mut best_sw, mut goal, mut rot) = attempt(prev);
        // A touching hand whose part ended off its contact (or, without a part, whose wrist
        // had to be moved off its target) starting from the previous sample's swivel: the
        // whole range is scanned too, and the one that keeps the contact better wins (the
        // local search can stay on a branch where the body pushes the hand away, which
        // made the contact slip for a few frames).  It must come closer by more than the
        // elbow's jump would cost (two branches a few millimetres apart alternated, the
        // elbow jumping 40 cm between samples).  The part's distance is what counts, not
        // the wrist goal's: the goal also moves by the contact's own corrections, and
        // judged by it the whole-range branch won where it only looked closer.
        let part = pivot.filter(|pv| !pv.leaving).map(|pv| part_of(&pv));
        let off = |ap: &ArmPose, goal: Vec3| match part {
            Some(pl) => ((target + hand_rot * pl) - (ap.wrist_pos + ap.hand_rot * pl)).length(),
            None => (goal - target).length(),
        };
        // A forearm the touch leaves in the body counts as a miss of the contact (the swivel
        // that kept KLEREN's thumbs on the collarbones put the forearms 4 cm into the chest's
        // sides).
        let off = |ap: &ArmPose, goal: Vec3| off(ap, goal) + forearm_depth(ap);
        if touch && prev.is_some() && off(&best, goal) > 0.02 {
            let alt = attempt(None);
            let jump = (alt.1 - best_sw).abs() * SWITCH_PER_RAD;
            if off(&alt.0, alt.2) + 1e-3 + jump < off(&best, goal) {
                (best, best_sw, goal, rot) = alt;
            }
        }
        // A touch that still misses: the swivel was chosen before the hand turned about its
        // part and before the body pushed it out, so the search is started again from a few
        // swivels across the range, and the one that lands the part nearest wins, its
        // distance from the previous swivel costing three times what a change of branch
        // costs elsewhere (at the cost above, more elbows jumped between frames: 100 -> 108
        // signs).  On an avatar whose shoulders sit near its chin the first branch left a
        // fingertip 30 cm from the lips where another lands it.
        if touch && (off(&best, goal) > 0.02 || forearm_depth(&best) > TOUCH_FOREARM) {
            let jump = |sw: f32| prev.map_or(0.0, |p| (sw - p).abs() * 3.0 * SWITCH_PER_RAD);
            let mut score = off(&best, goal) + jump(best_sw);
            for k in [-1.0f32, 1.0, 2.0, 3.0] {
                let sw = (nat + k * 30.0 * DEG).clamp(-35.0 * DEG, 120.0 * DEG);
                // A start near the swivel found ends where it did; one whose jump alone
                // (less the local search's reach, 24°) costs more than the miss cannot win.
                if (sw - best_sw).abs() < 15.0 * DEG
                    || jump(sw) - jump(prev.unwrap_or(0.0) + 24.0 * DEG) >= score
                {
                    continue;
                }
                let alt = attempt(Some(sw));
                let s = off(&alt.0, alt.2) + jump(alt.1);
                if s + 1e-3 < score {
                    (best, best_sw, goal, rot) = alt;
                    score = s;
                }
                if off(&best, goal) <= 0.005 {
                    break;
                }
            }
        }
        // A touching hand whose forearm is still in the body (the turn about the touching
        // part and its corrections came after the swivel was chosen): the elbow swivels a
        // little about the shoulder–wrist line, which leaves the hand and its contact where
        // they are, to the nearest swivel (up to 24° either way) where the forearm is out
        // (WATER's forearm 7 mm in the chest while the fingertip touched the chin).
        // The swivel the next sample starts from stays the one chosen before this: carried
        // on, the swivel taken to free the forearm sent PLOTSDOOF's later samples onto a
        // branch with the elbow at shoulder height.
        let carried_sw = best_sw;
        if touch && forearm_in(&best) > TOUCH_FOREARM_SWIVEL {
            let base_off = off(&best, goal);
            let hand0 = hand_depth(&best).0;
            let mut pick = (f32::INFINITY, best, best_sw);
            'dirs: for dir in [1.0f32, -1.0] {
                for k in 1..=6 {
                    let dsw = dir * k as f32 * 4.0 * DEG;
                    let sw = best_sw + dsw;
                    // Not far from the natural swivel: a swivel taken at one sample is
                    // where the next starts, and PLOTSDOOF's elbow, swivelled a little
                    // further at each sample, rose to shoulder height beside the ear.
                    if !(-35.0 * DEG..=120.0 * DEG).contains(&sw)
                        || (sw - nat).abs() > (best_sw - nat).abs().max(TOUCH_SWIVEL_FREE)
                    {
                        continue 'dirs;
                    }
                    let ap = solve_with(goal, rot, sw);
                    // The contact kept, the hand no deeper.
                    if off(&ap, goal) > base_off + 1e-3 || hand_depth(&ap).0 > hand0 + 5e-4 {
                        continue 'dirs;
                    }
                    // Only a swivel that takes the forearm out counts: one that only
                    // brought it nearer drifted further at every sample (PLOTSDOOF's elbow
                    // rose to shoulder height while the forearm stayed in the jaw).
                    let fd = forearm_in(&ap);
                    if fd <= TOUCH_FOREARM_SWIVEL {
                        let score = dsw.abs();
                        if score < pick.0 {
                            pick = (score, ap, sw);
                        }
                        continue 'dirs;
                    }
                }
            }
            if std::env::var_os("GEBAAR_DEBUG").is_some() {
                eprintln!(
                    "forearm swivel: nat {:.0} from {:.0} depth {:.4} -> {:?}",
                    nat.to_degrees(),
                    best_sw.to_degrees(),
                    forearm_in(&best),
                    pick.0
                        .is_finite()
                        .then(|| (pick.2.to_degrees(), forearm_in(&pick.1)))
                );
            }
            (_, best, best_sw) = pick;
        }
        // A touching hand still deeper in the body than the touch allows (a part beside
        // the touching one in the cheek, written orientations that cannot be turned out
        // about the touching part): all the arm's joints are refined together to take it
        // out, each centimetre of depth costing DEPTH_COST centimetres of the contact.
        let excess = |ap: &ArmPose| (hand_depth(ap).0 - allowance).max(0.0) + forearm_in(ap);
        if touch && excess(&best) > DEEP_TOUCH {
            let part_off = |ap: &ArmPose| {
                part.map_or(0.0, |pl| {
                    ((target + hand_rot * pl) - (ap.wrist_pos + ap.hand_rot * pl)).length()
                })
            };
            let judge = |ap: &ArmPose| {
                DEPTH_COST * excess(ap)
                    + part_off(ap)
                    + REFINE_PER_RAD * ap.hand_rot.angle_between(rot)
            };
            if let Some(ap) = refine(&best, &judge, goal, rot) {
                if std::env::var_os("GEBAAR_DEBUG").is_some() {
                    eprintln!(
                        "  out refine excess {:.4} -> {:.4} part {:.4} -> {:.4}",
                        excess(&best),
                        excess(&ap),
                        part_off(&best),
                        part_off(&ap)
                    );
                }
                if excess(&ap) + 1e-3 < excess(&best) && behind(&ap) <= behind(&best) {
                    best = ap;
                }
            }
        }
        // A free hand pushed out of the body keeps the way out the previous sample took,
        // where that takes it out with a push not much longer: from one sample to the next
        // the deepest point's nearest way out can change side (down out of the chest, then
        // forward), and the wrist goal jumped 7 cm in 8 ms (VERJAARDAGSFEEST's little
        // finger 2.4 cm in the chest at the frame between the two).
        if let (false, Some(pp)) = (touch, cont.push_near) {
            let push = goal - target;
            if pp.length() > PUSH_MIN
                && push.length() > PUSH_MIN
                && (push - pp).length() > PUSH_SWITCH
            {
                let dir = pp.normalize();
                let mut g = target + pp;
                let mut ap = solve_with(g, rot, best_sw);
                for _ in 0..3 {
                    let d = hand_depth(&ap).0.max(forearm_in(&ap));
                    if d <= 1e-4 {
                        break;
                    }
                    g += dir * (d + 0.008);
                    ap = solve_with(g, rot, best_sw);
                }
                if hand_depth(&ap).0 <= 1e-4
                    && forearm_in(&ap) <= 1e-4
                    && (g - target).length() <= push.length() + PUSH_SWITCH
                    && ap.miss <= best.miss + 1e-3
                {
                    (best, goal) = (ap, g);
                }
            }
        }
        // A free hand's elbow swivels no faster than SWIVEL_RATE: a better branch found far
        // from the previous one is gone to over several samples, not in one (elbows jumped
        // 15 cm and more between two frames in 100 signs; 71 now).  A touching hand may
        // change branch at once: its contact comes first (limited too, the VRM rig's
        // contacts p95 went from 1.8 to 2.0 cm).
        // On its way to a touch a hand is limited too, where the limited swivel keeps it
        // out of the body (elbow jumps on the way to a contact: AUDIOGRAM's two index
        // fingers, brought together from the ears, swung both elbows in by 30 cm in a
        // frame; limited where the hand then stayed in the body, LENEN's fingertip was
        // 1.7 cm in the chest).
        if let (Some(p), Some(m), false) = (prev, cont.max_step, touch && !cont.approach) {
            if (best_sw - p).abs() > m {
                let sw = p + (best_sw - p).clamp(-m, m);
                let ap = solve_with(goal, rot, sw);
                if !touch
                    || (hand_depth(&ap).0 <= allowance + 1e-3
                        && forearm_depth(&ap) <= forearm_depth(&best) + 1e-3)
                {
                    (best, best_sw) = (ap, sw);
                }
            }
        }
        // The swivel's rate does not bound the elbow's where the wrist passes near the
        // shoulder: the swivel turns about the line from the shoulder to the wrist, which
        // then turns fast (SLAGER's fist, brought down from beside the ear, swung the
        // elbow 18 cm in one frame at 18° of swivel).  An elbow that would move faster
        // than ELBOW_RATE from the previous sample's takes, of the swivels no worse for
        // the body and the wrist, the nearest to the one chosen whose elbow keeps to the
        // rate, else the one whose elbow moves least.
        if let (Some(last), Some(m), false) =
            (ctx.last_arm.get(), cont.max_step, touch && !cont.approach)
        {
            let was = ik::arm_points(&ctx.arm, frame, centres, &last, ctx.clavicle_free).elbow_pos;
            let limit = ELBOW_RATE * m / SWIVEL_RATE;
            let step = (best.elbow_pos - was).length();
            if step > limit {
                let (d0, f0) = (hand_depth(&best).0.max(allowance), forearm_in(&best));
                let mut within: Option<(f32, f32, ArmPose)> = None;
                let mut least: Option<(f32, f32, ArmPose)> = None;
                for k in 1..ELBOW_SCAN {
                    let off = (k as f32 / ELBOW_SCAN as f32 - 0.5) * std::f32::consts::TAU;
                    let sw = best_sw + off;
                    let ap = solve_with(goal, rot, sw);
                    if ap.miss > best.miss + ELBOW_MISS
                        || hand_depth(&ap).0 > d0 + 1e-4
                        || forearm_in(&ap) > f0 + 1e-4
                    {
                        continue;
                    }
                    let e = (ap.elbow_pos - was).length();
                    if e <= limit {
                        if within.as_ref().is_none_or(|w| off.abs() < w.0) {
                            within = Some((off.abs(), sw, ap));
                        }
                    } else if least.as_ref().is_none_or(|l| e < l.0) {
                        least = Some((e, sw, ap));
                    }
                }
                match (within, least) {
                    (Some((_, sw, ap)), _) => (best, best_sw) = (ap, sw),
                    (None, Some((e, sw, ap))) if e < step - 0.01 => (best, best_sw) = (ap, sw),
                    _ => {}
                }
            }
        }
        // A sample between two others keeps to the swivels reachable from both.  (Keeping
        // to them only where that puts the hand no deeper in the body was tried: NADEEL's
        // elbow jumped again, and BROODTROMMEL's fingers stayed 2 cm in the chest.)
        if let Some((lo, hi)) = cont.window {
            if !(lo..=hi).contains(&best_sw) {
                let sw = best_sw.clamp(lo, hi);
                let ap = solve_with(goal, rot, sw);
                // A touching hand too, where that keeps it and its forearm out of the
                // body and its contact within WINDOW_SLIP: SCHILDKLIER's hand, sliding
                // from under the chin to the neck, took swivels of 70° and 75° at the
                // samples added between two of 30° and 60°, the elbow 20 cm higher.
                if !touch
                    || (hand_depth(&ap).0 <= hand_depth(&best).0.max(allowance) + 1e-3
                        && forearm_in(&ap) <= forearm_in(&best) + 1e-3
                        && off(&ap, goal) <= off(&best, goal) + WINDOW_SLIP)
                {
                    (best, best_sw) = (ap, sw);
                }
            }
        }
        // An arm (nearly) straight has its elbow on the line from the shoulder to the
        // wrist whatever the swivel, and the swivel's sense is judged by a direction that,
        // for a wrist in the shoulder's frontal plane, points neither out nor in (see
        // `ik::Reach::mirrored`): two samples of a hand held up above the head took the two
        // senses, the upper arm rolled over and the forearm back, and the hand, the same
        // at both, turned 179° between them as the timeline interpolated the joints
        // (SCHIJNEN-CL{ZON}).  A free hand's straight arm is solved with the other sense
        // too, and that one is kept where it turns the shoulder and elbow far less from
        // the previous sample's, no worse for the wrist and the body.
        if let (Some(last), false) = (ctx.last_arm.get(), touch) {
            let reach = ctx.arm.reach();
            if (best.wrist_pos - best.shoulder_pos).length() > STRAIGHT_ARM * reach {
                let turned = |ap: &ArmPose| {
                    ap.shoulder.angle_between(last[1]) + ap.elbow.angle_between(last[2])
                };
                mirrored.set(!mirrored.get());
                let alt = solve_with(goal, rot, best_sw);
                if turned(&alt) + SENSE_TURN < turned(&best)
                    && alt.miss <= best.miss + 0.005
                    && hand_depth(&alt).0 <= hand_depth(&best).0 + 1e-4
                    && forearm_in(&alt) <= forearm_in(&best) + 1e-4
                {
                    best = alt;
                } else {
                    mirrored.set(!mirrored.get());
                }
            }
        }
        // A hand free of the body still in it after all that (its way out blocked by a
        // limit, or pushed out into another part of the body): the upper arm turns about
        // the shoulder to carry its deepest point out, as a move in joint space is kept
        // out (the positions in the pose are then the solve's, not the turned arm's).
        // (And where that leaves it in, all the joints refined together: DRINKEN-CL{HOND}'s
        // hand, held under the chin as its fingers bent, its thumb knuckle 1 mm in it.)
        if !touch && (hand_depth(&best).0 > 1e-4 || forearm_in(&best) > 1e-4) {
            let rots = self.out_of_body(
                ctx,
                frame,
                &vols,
                hand_points,
                [best.clavicle, best.shoulder, best.elbow, best.wrist],
                0.0,
            );
            [best.clavicle, best.shoulder, best.elbow, best.wrist] = rots;
        }
        if std::env::var_os("GEBAAR_DEBUG").is_some()
            && ((goal - target).length() > 0.03
                || best.miss > 0.03
                || std::env::var_os("GEBAAR_ALL_IK").is_some())
        {
            eprintln!("ik {:?}: target {target} goal {goal} pushed {:.3} miss {:.3} turn {:.0}° sw {:.0}° nat {:.0}° forearm {:.3} touch {touch}", ctx.side, (goal - target).length(), best.miss, best.turn_miss.to_degrees(), best_sw.to_degrees(), nat.to_degrees(), forearm_depth(&best));
        }
        ctx.last_swivel
            .set(Some(if touch { carried_sw } else { best_sw }));
        let push = goal - target;
        ctx.last_push.set(
            (!touch && push.length() > PUSH_MIN)
                .then(|| rot_of(&frame.world[body.torso_joint]).inverse() * push),
        );
        best
    }

    /// Samples the whole body at `t`: the base animation, then both hands (a hand that
    /// reaches the other one after it), written into `pose` and `world`.
    fn pose_at(&self, t: f32, pose: &mut Pose, world: &mut [Affine3A]) -> HandSolutions {
        self.base.sample(f64::from(t), pose);
        if self.base_still {
            world.copy_from_slice(&self.neutral_world);
        } else {
            self.body.skeleton.world_transforms(pose, world);
        }
        let mut out = [None, None];
        // A hand anchored to the other hand's joints goes second.
        let depends = |me: &HandCtx, other: &HandCtx| -> bool {
            governing_loc(&me.loc, t).is_some_and(|i| {
                let a = me.loc[i].to.joint;
                let arm_of_other = [
                    other.hand.chain.shoulder,
                    other.hand.chain.elbow,
                    other.hand.chain.wrist,
                ];
                arm_of_other.contains(&a) || other.rig.joints.iter().any(|&(j, _)| j == a)
            })
        };
        let (left_after, right_after) = (
            depends(&self.hands[1], &self.hands[0]),
            depends(&self.hands[0], &self.hands[1]),
        );
        // Each hand placed at the other's (CORONA's left fist at the right thumb, the
        // right hand then moving to the left index finger while the left does not move):
        // the hand whose place was reached first and is held holds its arm as the last
        // sample had it, and goes first.  (Solved each from the other, the right hand
        // reached for the left index finger where the left arm hung at rest, the left
        // followed it, and both hands went down behind the hips.)
        let holder = (left_after && right_after)
            .then(|| {
                let seg = |i: usize| {
                    let ctx = &self.hands[i];
                    governing_loc(&ctx.loc, t).map(|g| &ctx.loc[g])
                };
                let (Some(a), Some(b)) = (seg(0), seg(1)) else {
                    return None;
                };
                // (The hand whose place was reached before the other's began.)
                if a.t1 <= b.t0 && t > a.t1 {
                    Some(0usize)
                } else if b.t1 <= a.t0 && t > b.t1 {
                    Some(1)
                } else {
                    None
                }
            })
            .flatten()
            .filter(|&i| self.hands[i].last_arm.get().is_some());
        let order = match holder {
            Some(i) => [i, 1 - i],
            None if left_after => [0usize, 1],
            None => [1usize, 0],
        };
        for i in order {
            let ctx = &self.hands[i];
            if !ctx.used {
                continue;
            }
            let (ap, fingers) = match (holder, ctx.last_arm.get()) {
                (Some(h), Some(last)) if h == i => {
                    let (frame, centres) = (
                        Frame {
                            world,
                            local: &pose.rotations,
                        },
                        self.body.skeleton.centres(),
                    );
                    let at = ik::arm_points(&ctx.arm, &frame, centres, &last, ctx.clavicle_free);
                    let ap = ArmPose {
                        clavicle: last[0],
                        shoulder: last[1],
                        elbow: last[2],
                        wrist: last[3],
                        shoulder_pos: at.shoulder_pos,
                        elbow_pos: at.elbow_pos,
                        wrist_pos: at.wrist_pos,
                        hand_rot: at.hand_rot,
                        miss: 0.0,
                        turn_miss: 0.0,
                        clamped: false,
                        out_of_reach: 0.0,
                    };
                    (ap, self.shape_at(ctx.side, t))
                }
                _ => self.solve_hand(ctx.side, t, pose, world),
            };
            ctx.last_t.set(Some(t));
            ctx.last_arm
                .set(Some([ap.clavicle, ap.shoulder, ap.elbow, ap.wrist]));
            write_hand(ctx, &ap, &fingers, pose);
            self.body
                .skeleton
                .update_world_transforms(pose, world, &ctx.subtree);
            out[i] = Some((ap, fingers));
        }
        out
    }

    // ----- building the channels -----

    fn orientation_rel(&self, side: BodySide, finger: Vec3, palm: Vec3) -> Quat {
        let f = self.hc(side).hand.frame;
        let from = hanim::Mat3::from_cols(f.finger, f.palm, f.finger.cross(f.palm));
        let palm = (palm - finger * palm.dot(finger)).normalize_or(f.palm);
        let to = hanim::Mat3::from_cols(finger, palm, finger.cross(palm));
        Quat::from_mat3(&(to * from.transpose())).normalize()
    }

    fn push_shape(&mut self, side: BodySide, t0: f32, t1: f32, to: Vec<Quat>) {
        let from = self.shape_at(side, t0);
        let ctx = &mut self.hands[side.index()];
        ctx.shape.push(ShapeSeg { t0, t1, from, to });
        ctx.used = true;
    }

    fn push_orient(&mut self, side: BodySide, t0: f32, t1: f32, to: Quat) {
        let from = self.orient_rel_at_base(side, t0);
        let ctx = &mut self.hands[side.index()];
        ctx.orient.push(OrientSeg {
            t0,
            t1,
            from,
            to,
            long: false,
        });
        ctx.used = true;
    }

    fn orient_rel_at_base(&self, side: BodySide, t: f32) -> Quat {
        let ctx = self.hc(side);
        match governing(&ctx.orient, t, |s| s.t0) {
            None => Quat::IDENTITY,
            Some(i) => {
                let s = ctx.orient[i];
                s.at(path::progress(frac(s.t0, s.t1, t), false))
            }
        }
    }

    /// Pass 3, after the places: an orientation change of more than ROLL_TRIED rolls the
    /// hand the short way round unless the long way keeps the forearm's roll within its
    /// range where the short way does not.  The forearm takes the hand's roll about it up
    /// to the bound of its twist; past it, the hand fell behind its orientation (by 79° in
    /// DOCHTER, its palm turning from right to left) until a sample found the roll at the
    /// other bound, and the forearm turned through 180° between two frames.  Each way is
    /// followed as the samples will be (the arm solved at the natural swivel, its twist
    /// continuous from sample to sample), and the one that leaves the hand nearer its
    /// orientation is kept.
    fn choose_roll_ways(&mut self) {
        for side in [BodySide::Right, BodySide::Left] {
            for i in 0..self.hc(side).orient.len() {
                let s = self.hc(side).orient[i];
                if s.t1 - s.t0 < 1e-3 || s.from.angle_between(s.to) < ROLL_TRIED {
                    continue;
                }
                // (A move in joint space, from or back to rest, turns the joints from one
                // pose to the other: the orientation between is not solved for.)
                let tm = 0.5 * (s.t0 + s.t1);
                let ctx = self.hc(side);
                if governing_loc(&ctx.loc, tm).is_some_and(|g| {
                    matches!(ctx.loc[g].mode, Mode::Joint { .. }) && tm <= ctx.loc[g].t1
                }) {
                    continue;
                }
                // The body and the wrist's target at nine samples of the change, then
                // each way followed over them.
                let samples: Vec<(Pose, Vec<Affine3A>, Vec3)> = (0..=8)
                    .map(|k| {
                        let t = s.t0 + (s.t1 - s.t0) * k as f32 / 8.0;
                        let (pose, world) = self.base_sample(t);
                        let target = self.wrist_at(side, t, &world);
                        (pose, world, target)
                    })
                    .collect();
                let missed = |long: bool| -> (f32, f32) {
                    let ctx = self.hc(side);
                    let seg = OrientSeg { long, ..s };
                    let centres = self.body.skeleton.centres();
                    let mut near: Option<f32> = None;
                    let (mut total, mut worst) = (0.0, 0.0f32);
                    for (k, (pose, world, target)) in samples.iter().enumerate() {
                        let f = k as f32 / 8.0;
                        let frame = Frame {
                            world,
                            local: &pose.rotations,
                        };
                        let hand_rot = self.torso_rot(world) * seg.at(path::progress(f, false));
                        let reach = ik::prepare(
                            &ctx.arm,
                            &frame,
                            centres,
                            *target,
                            self.limits,
                            ctx.clavicle_free,
                        );
                        let nat =
                            ik::natural_swivel(ik::relative(&ctx.arm, &frame, centres, *target));
                        let ap = ik::solve_prepared(
                            &ctx.arm,
                            &frame,
                            centres,
                            &reach,
                            hand_rot,
                            nat,
                            self.limits,
                            near,
                        );
                        near = Some(ik::forearm_twist(&ctx.arm, ap.elbow));
                        total += ap.turn_miss;
                        worst = worst.max(ap.turn_miss);
                    }
                    (total / samples.len() as f32, worst)
                };
                let ((short, short_worst), (long, long_worst)) = (missed(false), missed(true));
                if std::env::var_os("GEBAAR_DEBUG").is_some() {
                    eprintln!(
                        "roll {side:?} {:.3}-{:.3}: {:.0}°, missed the short way {:.0}° (at most {:.0}°), the long way {:.0}° (at most {:.0}°)",
                        s.t0,
                        s.t1,
                        s.from.angle_between(s.to).to_degrees(),
                        short.to_degrees(),
                        short_worst.to_degrees(),
                        long.to_degrees(),
                        long_worst.to_degrees()
                    );
                }
                let wide = s.from.angle_between(s.to) >= ROLL_EITHER_WAY;
                if (wide && long + 5.0 * DEG < short)
                    || (!wide && short_worst > 45.0 * DEG && long_worst + 20.0 * DEG < short_worst)
                {
                    self.hands[side.index()].orient[i].long = true;
                }
            }
        }
    }

    /// Pass 1: shapes and orientations.
    fn build_shape_and_orientation(&mut self, goals: &[GoalEvent<'_>]) {
        for g in goals {
            let (t0, t1) = (g.start, g.end);
            match g.action.kind.view() {
                KindRef::HandShape(h) => {
                    let to = self.shape_pose(h.hand, &h.shape);
                    self.push_shape(h.hand, t0, t1, to);
                }
                KindRef::Orient(o) => {
                    let q = self.orientation_rel(o.hand, o.finger, o.palm);
                    self.push_orient(o.hand, t0, t1, q);
                    self.report.orientations.push(OrientCheck {
                        time: t1,
                        hand: o.hand,
                        finger: o.finger,
                        palm: o.palm,
                        span: g.action.span,
                    });
                }
                KindRef::Reach(Reach {
                    hand,
                    place: Place::Earlier { seconds },
                    ..
                }) => {
                    let back = (t0 - seconds).max(0.0);
                    let shape = self.shape_at(*hand, back);
                    let q = self.orient_rel_at_base(*hand, back);
                    self.push_shape(*hand, t0, t1, shape);
                    self.push_orient(*hand, t0, t1, q);
                }
                KindRef::Reach(Reach {
                    hand,
                    place: Place::Rest,
                    ..
                }) => {
                    let n = self.hc(*hand).rig.neutral();
                    self.push_shape(*hand, t0, t1, n);
                    self.push_orient(*hand, t0, t1, Quat::IDENTITY);
                }
                KindRef::Path(Path {
                    hand,
                    kind:
                        PathKind::Wrist {
                            motion,
                            amplitude,
                            cycles,
                        },
                    phase,
                    ..
                }) => {
                    let ctx = &mut self.hands[hand.index()];
                    ctx.osc.push(OscSeg {
                        t0,
                        t1,
                        motion: *motion,
                        amplitude: *amplitude,
                        cycles: *cycles,
                        phase: *phase,
                    });
                    ctx.used = true;
                }
                KindRef::Path(Path {
                    hand,
                    kind: PathKind::FingerPlay { digits, cycles },
                    ..
                }) => {
                    let ctx = &mut self.hands[hand.index()];
                    ctx.play.push(PlaySeg {
                        t0,
                        t1,
                        digits: *digits,
                        cycles: *cycles,
                    });
                    ctx.used = true;
                }
                _ => {}
            }
        }
    }

    /// A whole-body sample at `t` in fresh buffers.
    fn sample(&self, t: f32) -> (Pose, Vec<Affine3A>, HandSolutions) {
        let mut pose = self.body.skeleton.neutral_pose();
        let mut world = vec![Affine3A::IDENTITY; self.body.skeleton.len()];
        let arms = self.pose_at(t, &mut pose, &mut world);
        (pose, world, arms)
    }

    /// The base animation's pose at `t` (no hands solved): enough for body sites.
    fn base_sample(&self, t: f32) -> (Pose, Vec<Affine3A>) {
        let mut pose = self.body.skeleton.neutral_pose();
        self.base.sample(f64::from(t), &mut pose);
        let world = if self.base_still {
            self.neutral_world.clone()
        } else {
            let mut w = vec![Affine3A::IDENTITY; self.body.skeleton.len()];
            self.body.skeleton.world_transforms(&pose, &mut w);
            w
        };
        (pose, world)
    }

    /// Whether the location of `side` at `t` is attached to the other hand (then the body's
    /// pose needs the other hand solved).
    fn follows_other(&self, side: BodySide, t: f32) -> bool {
        let me = self.hc(side);
        let other = self.hc(side.other());
        governing_loc(&me.loc, t).is_some_and(|i| {
            let seg = &me.loc[i];
            other
                .subtree
                .iter()
                .any(|&j| j as usize == seg.to.joint || j as usize == seg.from.joint)
        })
    }

    /// The world transforms needed to evaluate `side`'s channels at `t`.
    fn world_for(&self, side: BodySide, t: f32) -> Vec<Affine3A> {
        if self.follows_other(side, t) {
            self.sample(t).1
        } else {
            self.base_sample(t).1
        }
    }

    /// The hand's posed sites at `t` relative to its wrist (world axes), for effectors.
    fn effector_candidates(
        &self,
        side: BodySide,
        t: f32,
        world: &[Affine3A],
    ) -> (Vec<(Vec3, Vec3, &'a HandSite)>, Quat) {
        let ctx = self.hc(side);
        let fingers = self.shape_at(side, t);
        let fk = hand_fk(self.body, ctx, &fingers);
        let q = self.torso_rot(world) * self.orient_rel_at(side, t);
        let hand: &'a hanim::body::Hand = ctx.hand;
        let list = hand
            .sites
            .iter()
            .map(|s| {
                let (p, n) = site_local(self.body, ctx, &fk, s);
                (q * p, q * n, s)
            })
            .collect();
        (list, q)
    }

    /// The part of the hand that lands on a target approached along `-normal`: the named
    /// spot, or the hand's most prominent part toward the target.
    fn effector(
        &self,
        side: BodySide,
        t: f32,
        world: &[Affine3A],
        spot: Option<&HandSpot>,
        toward: Vec3,
    ) -> (Vec3, Vec3, Vec<&'a HandSite>) {
        let (cands, _) = self.effector_candidates(side, t, world);
        if let Some(spot) = spot {
            let sites = spot_sites(self.hc(side).hand, spot);
            if !sites.is_empty() {
                let mut p = Vec3::ZERO;
                let mut n = Vec3::ZERO;
                for s in &sites {
                    if let Some((cp, cn, _)) = cands.iter().find(|(_, _, c)| std::ptr::eq(*c, *s)) {
                        p += *cp;
                        n += *cn;
                    }
                }
                let k = sites.len() as f32;
                return (p / k, (n / k).normalize_or(toward), sites);
            }
        }
        // The most prominent part toward the target; palm and pads win close calls.  Parts
        // within EFFECTOR_TIE of the most prominent are a tie, which the first in the
        // hand's list of sites wins: the list is in the same order on both hands, so a
        // symmetric sign's hands land on the same part (WIPPEN's fists, approaching the
        // chest wrist first, landed on their wrists' thumb side and pinky side by a tenth
        // of a millimetre, the left wrist 1.6 cm farther out than the right).
        let mut scores: Vec<(f32, usize)> = Vec::with_capacity(cands.len());
        for (i, (p, _n, s)) in cands.iter().enumerate() {
            let allowed = matches!(
                (s.part, s.face),
                (HandPart::Tip, None)
                    | (HandPart::Pad, None)
                    | (HandPart::Nail, None)
                    | (HandPart::Palm, _)
                    | (HandPart::HandBack, _)
                    | (HandPart::ThumbSide, _)
                    | (HandPart::PinkySide, _)
                    | (HandPart::MidJoint, Some(_))
                    | (HandPart::Base, Some(_))
            );
            if !allowed {
                continue;
            }
            let bonus = match s.part {
                HandPart::Palm | HandPart::HandBack => 0.008,
                HandPart::Pad | HandPart::Nail => 0.004,
                _ => 0.0,
            };
            scores.push((p.dot(toward) + bonus, i));
        }
        let top = scores.iter().map(|s| s.0).fold(f32::NEG_INFINITY, f32::max);
        let best = scores.iter().find(|s| s.0 >= top - EFFECTOR_TIE);
        let (p, n, s) = cands[best.map_or(0, |b| b.1)];
        (p, n, vec![s])
    }

    fn neutral_wrist(&self, side: BodySide) -> Anchor {
        let w = self.hc(side).hand.chain.wrist;
        Anchor {
            joint: w,
            p: self.body.skeleton.centres()[w],
        }
    }

    /// Both hands' arm rotations at `t` as currently resolved (one sample), by side index.
    fn arms_locals_at(&self, t: f32) -> [[Quat; 4]; 2] {
        let (pose, _, _) = self.sample(t);
        self.hands.each_ref().map(|h| {
            let a = &h.arm;
            [
                a.clavicle.map_or(Quat::IDENTITY, |c| pose.rotations[c]),
                pose.rotations[a.shoulder],
                pose.rotations[a.elbow],
                pose.rotations[a.wrist],
            ]
        })
    }

    /// The arm rotations at `t` as currently resolved.
    fn arm_locals_at(&self, side: BodySide, t: f32) -> [Quat; 4] {
        self.arms_locals_at(t)[side.index()]
    }

    /// The pose halfway along a move in joint space: the arm solved for the wrist at
    /// `wrist` (world, in the base pose at `t`) with the hand's orientation and shape at
    /// `t`, its forearm twist near `twist_near`; with `natural_elbow` the hand's turn weighs
    /// little against a natural elbow (VIA_TURN_COST): clavicle, shoulder, elbow, wrist.
    fn solve_via_at(
        &self,
        side: BodySide,
        t: f32,
        wrist: Vec3,
        twist_near: Option<f32>,
        natural_elbow: bool,
    ) -> [Quat; 4] {
        let ap = self.solve_pose_at(
            side,
            t,
            wrist,
            false,
            None,
            Fresh::Halfway {
                twist_near,
                natural_elbow,
            },
        );
        [ap.clavicle, ap.shoulder, ap.elbow, ap.wrist]
    }

    /// The turn (world, against the rotation asked) that touch segment `i`'s contact gives
    /// the hand (about its touching part, to keep it out of the body; a wrist limit), and
    /// the elbow's swivel there, solved at the contact's time apart from the samples, and
    /// kept; `None` where it turns the hand less than CONTACT_AIM_MIN or leaves the part
    /// over CONTACT_AIM_MISS from its contact.  The way to the contact turns the hand into
    /// it as it goes: each sample solved alone, PRIJS's pinch, on its way to the neck with
    /// the fingers written into it, turned out about one axis, then another, then the
    /// contact's, its hand flipping 104° in a frame.
    fn contact_aim(&self, side: BodySide, i: usize) -> Option<(Quat, Option<f32>)> {
        let s = &self.hc(side).loc[i];
        *s.aim.get_or_init(|| {
            let saved = self.save_state();
            let (_, world) = self.base_sample(s.t1);
            let wrist = self.wrist_at(side, s.t1, &world);
            let ap = self.solve_pose_at(side, s.t1, wrist, true, s.pivot, Fresh::Place);
            let swivel = self.hc(side).last_swivel.get();
            self.restore_state(saved);
            let asked = self.torso_rot(&world) * self.orient_rel_at(side, s.t1);
            let turn = (ap.hand_rot * asked.conjugate()).normalize();
            // (Only a turn that lands the part: one that misses its contact is no way to
            // go.)
            let ctx = self.hc(side);
            let pv = s.pivot?;
            let fk = hand_fk(self.body, ctx, &self.shape_at(side, s.t1));
            let pl = hand_local(self.body, ctx, &fk, pv.joint, pv.offset);
            let miss = ((wrist + asked * pl) - (ap.wrist_pos + ap.hand_rot * pl)).length();
            (turn.angle_between(Quat::IDENTITY) > CONTACT_AIM_MIN && miss <= CONTACT_AIM_MISS)
                .then_some((turn, swivel))
        })
    }

    /// The arm solved for the wrist at `wrist` (world, in the base pose at `t`) with the
    /// hand's orientation and shape at `t`, the whole solution (where the wrist ended up,
    /// what missed).  Solved apart from the samples, it keeps no sample's forearm twist:
    /// only a halfway pose's `twist_near`, the twist of the arm a planned move starts from
    /// or goes to.
    fn solve_pose_at(
        &self,
        side: BodySide,
        t: f32,
        wrist: Vec3,
        touch: bool,
        pivot: Option<Pivot>,
        fresh: Fresh,
    ) -> ArmPose {
        let (twist_near, natural_elbow) = match fresh {
            Fresh::Place => (None, false),
            Fresh::Halfway {
                twist_near,
                natural_elbow,
            } => (twist_near, natural_elbow),
        };
        let (pose, world) = self.base_sample(t);
        let ctx = self.hc(side);
        let frame = Frame {
            world: &world,
            local: &pose.rotations,
        };
        let hand_rot = self.torso_rot(&world) * self.orient_rel_at(side, t);
        let fingers = self.shape_at(side, t);
        let fk = hand_fk(self.body, ctx, &fingers);
        let points = self.hand_points_from(ctx, &fingers, Some(&fk));
        self.arm_with_body(
            ctx,
            ArmAsk {
                frame: &frame,
                centres: self.body.skeleton.centres(),
                target: wrist,
                hand_rot,
                fk: &fk,
                hand_points: &points,
                touch: touch.then_some(TOUCH_ALLOWANCE),
                pivot,
                cont: Continuity {
                    max_step: None,
                    twist_near,
                    turn_near: None,
                    turn_aim: None,
                    unturn: None,
                    window: None,
                    approach: false,
                    contact: touch,
                    push_near: None,
                    natural_elbow,
                },
            },
        )
    }

    /// Where the pose halfway between rest (`a`) and a place (`b`) puts the wrist (the
    /// control point the move's curve bends toward, `joint_blend`): halfway up, still near
    /// the rest position's side (so that the forearm comes forward before it turns inward),
    /// and 0.3 of the arm's length in front of the nearer of the two.
    fn via_point(&self, side: BodySide, a: Vec3, b: Vec3, t0: f32, t1: f32) -> Vec3 {
        let (_, world) = self.base_sample((t0 + t1) * 0.5);
        let _ = side;
        let rot = self.torso_rot(&world);
        let o = Vec3::from(world[self.body.torso_joint].translation);
        let (la, lb) = (rot.inverse() * (a - o), rot.inverse() * (b - o));
        let mut v = (la + lb) * 0.5;
        v.x = la.x * 0.75 + lb.x * 0.25;
        v.z = la.z.max(lb.z) + 0.3 * self.body.measures.arm_length;
        o + rot * v
    }

    /// Adds a location segment for `side` from wherever it is at `t0` to the wrist
    /// position `to` (world at `t1`, attached to `joint`).
    #[allow(clippy::too_many_arguments)]
    fn push_loc(
        &mut self,
        side: BodySide,
        t0: f32,
        t1: f32,
        to_world: Vec3,
        joint: usize,
        world_t1: &[Affine3A],
        arc: Option<notation::target::Arc>,
        halt: bool,
        touch: bool,
        pivot: Option<Pivot>,
        carry: bool,
    ) -> bool {
        let body = self.body;
        // An out-of-phase circle made from here: the hand starts it as far along as its
        // phase, away from the written place, so that the two hands' circles are mirror
        // images half a turn apart (started at the place, the circle of the hand ahead lay
        // on the far side of it: VERKLEDEN's left hand circled inside the shoulder it
        // touched, FIETS's hands pedalled 4 cm apart in height).  A return to an earlier
        // place (`carry`) is back where that one's lead took it.
        let out = pivot.filter(|p| p.on_body).map(|p| p.out);
        let lead = (!carry)
            .then(|| {
                self.hc(side)
                    .phase_circles
                    .iter()
                    .find(|(t, ..)| (t - t1).abs() < 1e-4)
            })
            .flatten()
            .map(|(_, kind, phase)| {
                let kind = circle_out_of_body(kind, out);
                self.torso_rot(world_t1) * path::phase_lead(&kind, *phase, body.measures.arm_length)
            });
        let led = lead.and(out);
        let (to_world, touch, pivot) = match lead {
            // With the correction the written place's solve makes (a touch's, or the body
            // pushing the hand out), which that place would carry over its movements:
            // the hand in phase has it, and the circles stay mirror images.
            Some(l) => {
                let at = self
                    .solve_pose_at(side, t1, to_world, touch, pivot, Fresh::Place)
                    .wrist_pos;
                (at + l, false, None)
            }
            None => (to_world, touch, pivot),
        };
        let world0 = self.world_for(side, t0);
        let mut from_world = self.wrist_at(side, t0, &world0);
        if carry {
            from_world -= self.torso_rot(&world0) * self.carried(side, t0, t0);
        }
        let from = Anchor::at(body, &world0, body.torso_joint, from_world);
        let to = Anchor::at(body, world_t1, joint, to_world);
        let dist = (to_world - from_world).length();
        let bulge = match arc {
            Some(a) => Some((a.toward, a.size * dist)),
            None if dist > 0.12 => Some((hanim::Vec3::Z, 0.12 * dist)),
            None => None,
        };
        // From rest the wrist rises along its channel (bulging forward) with the arm solved
        // at each sample, as a signer lifts the hands in front of the body; turning the
        // joints straight to the end pose swung the hands out to the sides.
        let mode = if self.hc(side).loc.is_empty() {
            let from = self.arm_locals_at(side, t0);
            // The end pose first, solved afresh (the whole range of swivels), as the arm
            // would be solved there with nothing before it.
            self.hc(side).last_swivel.set(None);
            let to_ap = self.solve_pose_at(side, t1, to_world, touch, pivot, Fresh::Place);
            let to = [to_ap.clavicle, to_ap.shoulder, to_ap.elbow, to_ap.wrist];
            let to_swivel = self.hc(side).last_swivel.get();
            // Then the pose halfway, its forearm twist on the end pose's side: the move
            // turns the joints from one pose to the next, and a via pose whose twist lay at
            // the other bound rolled the forearm 150° on the way and swung the hand through
            // the chest (HOPEN, INDIVIDU).
            self.hc(side).last_swivel.set(None);
            let via = self.solve_via_at(
                side,
                (t0 + t1) * 0.5,
                self.via_point(side, from_world, to_world, t0, t1),
                Some(ik::forearm_twist(&self.hc(side).arm, to[2])),
                true,
            );
            self.hc(side).last_swivel.set(to_swivel);
            // Where the touch put the wrist and how it turned the hand, against what was
            // asked: the segment after it starts from there (as after a solved touch).
            let to_held = (touch || pivot.is_some()).then(|| {
                let asked = self.torso_rot(world_t1) * self.orient_rel_at(side, t1);
                (
                    to_ap.wrist_pos - to_world,
                    (to_ap.hand_rot * asked.conjugate()).normalize(),
                )
            });
            Mode::Joint {
                from,
                via,
                to,
                to_held,
                to_swivel,
                settle: false,
                dense: self.joint_move_collides(side, (t0, t1), &from, &via, &to),
            }
        } else {
            Mode::Cartesian
        };
        // Leaving a touch: the hand keeps turning about the part that touched while it is
        // still in the body there, instead of being pushed straight out (a jump of
        // centimetres at the first sample after the contact).  A hold between the two
        // keeps the hand at the touch (POSTKANTOOR's hand swept through the chin from the
        // hold's end when the segment after it started as planned, not as touched); a
        // movement between takes it away.
        let hc = self.hc(side);
        let leave = hc
            .loc
            .last()
            .filter(|s| {
                s.touches()
                    && (s.t1 >= t0 - 1e-4
                        || !hc.paths.iter().any(|p| p.t1 > s.t1 + 1e-4 && p.t0 < t0))
            })
            .and_then(|s| s.pivot.or(s.leave))
            .map(|p| Pivot { leaving: true, ..p });
        let o = self.hc(side.other());
        let follows = (joint == o.hand.chain.wrist
            || o.rig.joints.iter().any(|&(j, _)| j == joint))
        .then_some(side.other());
        let ctx = &mut self.hands[side.index()];
        ctx.loc.push(LocSeg {
            t0,
            t1,
            from,
            to,
            bulge,
            halt,
            may_bulge: arc.is_none() && !touch && matches!(mode, Mode::Cartesian),
            arc_free: arc.is_none(),
            touch,
            pivot,
            leave,
            carry,
            follows,
            kept: None,
            source: None,
            led,
            aim: std::cell::OnceCell::new(),
            mode,
        });
        ctx.used = true;
        lead.is_some()
    }

    /// Ways between two places that pass through the body (from the ear down to the chest
    /// past the chin: AUDICIEN's fingertip slid along the face, pushed out 7 cm within
    /// 30 ms) bulge forward as far as the hand needs to pass clear, judged at their
    /// quarters and middle with the movements made on the way.
    fn clear_ways(&mut self) {
        for side in [BodySide::Right, BodySide::Left] {
            for i in 0..self.hc(side).loc.len() {
                let s = &self.hc(side).loc[i];
                // A way from one touch to another on the body (ZAT: the chest to under the
                // chin) bulges too where its middle is deep in the body (not one to or
                // from the other arm or hand, which moves too).
                let o = self.hc(side.other());
                let on_other = |j: usize| {
                    [
                        o.hand.chain.shoulder,
                        o.hand.chain.elbow,
                        o.hand.chain.wrist,
                    ]
                    .contains(&j)
                        || o.rig.joints.iter().any(|&(r, _)| r == j)
                };
                let between_touches = s.touch
                    && i > 0
                    && self.hc(side).loc[i - 1].touch
                    && s.arc_free
                    && matches!(s.mode, Mode::Cartesian)
                    && !on_other(s.to.joint)
                    && !on_other(self.hc(side).loc[i - 1].to.joint);
                if !(s.may_bulge || between_touches) || s.t1 - s.t0 < 1e-3 {
                    continue;
                }
                let (t0, t1, halt) = (s.t0, s.t1, s.halt);
                let base = s.bulge.map_or(0.0, |b| b.1);
                if between_touches {
                    // (Not where the hand stays at one place and changes its shape or
                    // orientation there: RIJK's thumbnail on the shoulder.)
                    let prev_t1 = self.hc(side).loc[i - 1].t1;
                    if let (Some(a), Some(b)) = (
                        self.touch_target(side, prev_t1),
                        self.touch_target(side, t1),
                    ) {
                        if (a - b).length() < SAME_PLACE {
                            continue;
                        }
                    }
                    let t = (t0 + t1) * 0.5;
                    let world = self.world_for(side, t);
                    let fwd = self.torso_rot(&world) * Vec3::Z;
                    let p = self.wrist_at(side, t, &world);
                    if self.clear_distance(&world, &[(side, p, t)], fwd) < DEEP_WAY {
                        continue;
                    }
                }
                let mut need = base;
                // At most half the way's length (a half circle): a short way between two
                // places the hand is pushed out of the body at as it is solved (a
                // repetition's return to where a touch had put the wrist's goal, 5 cm
                // in the chest) would otherwise bulge 40 cm forward, for the planned way's
                // depth that the ends have too.
                let cap = {
                    let world = self.world_for(side, t1);
                    (s.to.world(self.body, &world) - s.from.world(self.body, &world)).length() * 0.5
                };
                for f in [0.25f32, 0.5, 0.75] {
                    let t = t0 + (t1 - t0) * f;
                    let world = self.world_for(side, t);
                    let sin = (std::f32::consts::PI * path::progress(f, halt)).sin();
                    if sin < 0.3 || governing_loc(&self.hc(side).loc, t) != Some(i) {
                        continue;
                    }
                    let fwd = self.torso_rot(&world) * Vec3::Z;
                    let p = self.wrist_at(side, t, &world);
                    let d = self.clear_distance(&world, &[(side, p, t)], fwd);
                    if d > 0.0 {
                        need = need.max(base + (d + BULGE_CLEAR) / sin);
                    }
                }
                let need = need.min(base.max(cap));
                if need > base {
                    if std::env::var_os("GEBAAR_BULGE").is_some() {
                        eprintln!("BULGE {base:.3} -> {need:.3} at {t0:.2}");
                    }
                    // (Between touches: kept where no part of the way goes deeper for it,
                    // judged at tenths.)
                    let depths = |r: &Self| -> Vec<f32> {
                        (1..10)
                            .map(|k| {
                                let t = t0 + (t1 - t0) * k as f32 * 0.1;
                                let world = r.world_for(side, t);
                                let fwd = r.torso_rot(&world) * Vec3::Z;
                                let p = r.wrist_at(side, t, &world);
                                r.clear_distance(&world, &[(side, p, t)], fwd)
                            })
                            .collect()
                    };
                    let before = between_touches.then(|| depths(self));
                    let old = self.hands[side.index()].loc[i].bulge;
                    self.hands[side.index()].loc[i].bulge = Some((hanim::Vec3::Z, need));
                    if let Some(before) = before {
                        let after = depths(self);
                        if after.iter().zip(&before).any(|(a, b)| *a > b + 1e-3) {
                            self.hands[side.index()].loc[i].bulge = old;
                        }
                    }
                }
            }
        }
    }

    /// Where the touch `side` makes at `t` touches (the contact's target in the neutral
    /// pose), if it makes one then.
    fn touch_target(&self, side: BodySide, t: f32) -> Option<Vec3> {
        let c = self
            .report
            .contacts
            .iter()
            .find(|c| c.hand == side && (c.time - t).abs() < 1e-4)?;
        Some(c.target_at(self.body, &self.neutral_world))
    }

    /// How far hands (each `(side, wrist, time)`, with its orientation and shape then)
    /// must move along `away` to be out of the body (0 when they are).
    fn clear_distance(
        &self,
        world: &[Affine3A],
        hands: &[(BodySide, Vec3, f32)],
        away: Vec3,
    ) -> f32 {
        let body = self.body;
        let vols = self.volumes_in(world);
        let centres = body.skeleton.centres();
        let mut pts: Vec<Vec3> = Vec::new();
        for &(side, w, t) in hands {
            let ctx = self.hc(side);
            let fingers = self.shape_at(side, t);
            let fk = hand_fk(body, ctx, &fingers);
            let q = self.torso_rot(world) * self.orient_rel_at(side, t);
            let wc = centres[ctx.hand.chain.wrist];
            for &(k, off) in &ctx.points {
                let l = match k {
                    Some(i) => fk[i].0 + fk[i].1 * off - wc,
                    None => off,
                };
                pts.push(w + q * l);
            }
        }
        let mut d = 0.0;
        for _ in 0..30 {
            let worst = pts
                .iter()
                .map(|p| vols.depth(*p + away * d))
                .fold(0.0, f32::max);
            if worst <= 0.0 {
                break;
            }
            d += worst.max(0.005) + 0.005;
        }
        d
    }

    /// [`Self::clear_distance`] for `hands`, with room for the written movements each makes
    /// there ([`Self::movement_probes`]): out farther by at most as far as those movements
    /// reach.
    fn clear_with_room(
        &self,
        goals: &[GoalEvent<'_>],
        world: &[Affine3A],
        hands: &[(BodySide, Vec3, f32)],
        away: Vec3,
    ) -> f32 {
        let own = self.clear_distance(world, hands, away);
        let mut probes = hands.to_vec();
        let mut reach = 0.0f32;
        for &(side, wrist, t) in hands {
            reach = reach.max(self.movement_probes(goals, side, t, wrist, world, &mut probes));
        }
        if probes.len() == hands.len() {
            return own;
        }
        self.clear_distance(world, &probes, away)
            .min(own + reach)
            .max(own)
    }

    /// `kind`, a circle whose start was not written made from a touch or a place close
    /// to the body at `t0`, turned about its axis so that it starts at its point nearest
    /// the body and passes in front of it; other paths as they are.  (GEDULD's fist,
    /// touching the chest and circling about an axis to the right from the bottom of its
    /// circle, went half its way through the chest: flattened to 0.56 of its radius.)
    fn clear_circle(&self, side: BodySide, kind: &PathKind, t0: f32) -> PathKind {
        let ctx = self.hc(side);
        // (A repetition's circle starts where a return took the hand back to: the place
        // of the first.)
        let mut at = governing_loc(&ctx.loc, t0);
        while let Some(i) = at.filter(|&i| ctx.loc[i].pivot.is_none() && ctx.loc[i].carry) {
            at = i.checked_sub(1);
        }
        let out = at.and_then(|i| {
            let s = &ctx.loc[i];
            s.pivot.filter(|p| p.on_body).map(|p| p.out).or(s.led)
        });
        circle_out_of_body(kind, out)
    }

    /// Where the written movements that follow a location reached at `t1` take the wrist
    /// (placed at `wrist` there): placements `(side, wrist, time)` for
    /// [`Self::clear_distance`], a few along each straight or circular movement of the
    /// hand up to its next location, added to `out`.  Returns how far those movements
    /// reach from the location at most (what moving the location out for them may cost).
    /// (A location held close to the body with a movement toward it left no room for the
    /// movement: VERKIEZING's hands, close to the shoulders, moved in and out by 5 mm of
    /// the 6.5 cm written, and a signer moves the hands out to make it.)
    fn movement_probes(
        &self,
        goals: &[GoalEvent<'_>],
        side: BodySide,
        t1: f32,
        wrist: Vec3,
        world: &[Affine3A],
        out: &mut Vec<(BodySide, Vec3, f32)>,
    ) -> f32 {
        let arm = self.body.measures.arm_length;
        let places_hand = |g: &GoalEvent| match &g.action.kind {
            ActionKind::Reach(r) => r.hand == side,
            ActionKind::Constellation(c) => {
                c.dominant == side || (c.both_move && c.dominant.other() == side)
            }
            _ => false,
        };
        let next = goals
            .iter()
            .filter(|g| g.start >= t1 - 1e-4 && places_hand(g))
            .map(|g| g.start)
            .fold(f32::INFINITY, f32::min);
        let mut moves: Vec<(f32, f32, &Path)> = Vec::new();
        for g in goals {
            if let ActionKind::Path(p) = &g.action.kind {
                if p.hand == side
                    && g.start >= t1 - 1e-4
                    && g.start < next - 1e-4
                    && matches!(p.kind, PathKind::Straight { .. } | PathKind::Circle { .. })
                {
                    moves.push((g.start, g.end, &**p));
                }
            }
        }
        let rot = self.torso_rot(world);
        let mut extent = 0.0f32;
        for &(m0, m1, _) in &moves {
            for k in 1..=4 {
                let t = m0 + (m1 - m0) * k as f32 * 0.25;
                let off: Vec3 = moves
                    .iter()
                    .filter(|(q0, ..)| *q0 <= t + 1e-6)
                    .map(|&(q0, q1, q)| {
                        path::offset(&q.kind, q.phase, q.halt, frac(q0, q1, t), arm)
                    })
                    .sum();
                extent = extent.max(off.length());
                out.push((side, wrist + rot * off, t));
            }
        }
        extent
    }

    /// A hand site as a pivot for contact: its rig joint and offset.
    /// A hand site as a pivot for contact (`out`: the target's outward direction, world,
    /// in the pose `world`).
    fn pivot_of(&self, side: BodySide, site: &HandSite, out: Vec3, world: &[Affine3A]) -> Pivot {
        let ctx = self.hc(side);
        let c = self.body.skeleton.centres();
        let out = rot_of(&world[self.body.torso_joint]).inverse() * out;
        match ctx.rig.joints.iter().position(|&(j, _)| j == site.joint) {
            Some(i) => Pivot {
                joint: Some(i),
                offset: site.position - c[site.joint],
                out,
                leaving: false,
                on_body: false,
            },
            None => Pivot {
                joint: None,
                offset: site.position - c[ctx.hand.chain.wrist],
                out,
                leaving: false,
                on_body: false,
            },
        }
    }

    fn warn_reach(&mut self, side: BodySide, by: f32, what: &str, span: Span) {
        if by > 0.02 {
            let loa = self.body.skeleton.loa();
            let d = Diagnostic::warning(
                span,
                format!("the {} hand cannot reach {what} on this avatar: it is {:.1} cm beyond the arm's reach (avatar LOA {loa}); the hand stops short", side.name(), by * 100.0),
            );
            if !self
                .warnings
                .iter()
                .any(|w| w.span == d.span && w.message == d.message)
            {
                self.warnings.push(d);
            }
        }
    }

    fn place_name(place: &Place) -> String {
        match place {
            Place::Body { at, .. } => at.location.name().to_string(),
            Place::OtherHand { spot } => format!("the other hand's {}", spot.part.name()),
            Place::OtherArm { at } => format!("the other arm's {}", at.location.name()),
            Place::Neutral => "neutral space".into(),
            Place::Earlier { .. } => "its earlier place".into(),
            Place::Rest => "rest".into(),
        }
    }

    /// Pass 2: locations.
    fn build_locations(&mut self, goals: &[GoalEvent<'_>]) {
        let body = self.body;
        let arm = body.measures.arm_length;
        // Goals that go to the other hand come after that hand's goals starting together.
        let depends = |g: &GoalEvent| match &g.action.kind {
            ActionKind::Reach(r) => {
                matches!(r.place, Place::OtherHand { .. } | Place::OtherArm { .. })
            }
            ActionKind::Constellation(c) => !c.both_move,
            _ => false,
        };
        for g in goals {
            if let ActionKind::Path(p) = &g.action.kind {
                if matches!(p.kind, PathKind::Circle { .. }) && p.phase != 0.0 {
                    self.hands[p.hand.index()].phase_circles.push((
                        g.start,
                        p.kind.clone(),
                        p.phase,
                    ));
                }
            }
        }
        let mut order: Vec<&GoalEvent> = goals.iter().collect();
        order.sort_by(|a, b| {
            a.start
                .total_cmp(&b.start)
                .then(depends(a).cmp(&depends(b)))
        });
        // Both hands' arms where returns to rest begin, sampled once for both hands (the
        // second hand's sample, taken after the first hand's return was planned, began
        // from another state: KOPTELEFOON's hands, leaving their touches by the ears
        // together, went back to rest 1.3 cm from mirror images).
        let mut rest_from: Vec<(f32, [[Quat; 4]; 2])> = Vec::new();
        for g in order {
            // How the places so far keep their corrections, for the samples this goal
            // takes (a move starting at a time in a carried chain starts from the pose the
            // timeline has there).
            self.plan_kept();
            let (t0, t1) = (g.start, g.end);
            let span = g.action.span;
            match &g.action.kind {
                ActionKind::Reach(r) => {
                    let side = r.hand;
                    match &r.place {
                        Place::Rest => {
                            let from = match rest_from.iter().find(|(t, _)| (t - t0).abs() < 1e-4) {
                                Some((_, both)) => both[side.index()],
                                None => {
                                    let both = self.arms_locals_at(t0);
                                    rest_from.push((t0, both));
                                    both[side.index()]
                                }
                            };
                            let world0 = self.world_for(side, t0);
                            let fw = self.wrist_at(side, t0, &world0);
                            let a = Anchor::at(body, &world0, body.torso_joint, fw);
                            let wrist = self.hc(side).hand.chain.wrist;
                            let (_, world1) = self.base_sample(t1);
                            let rest_w = Vec3::from(world1[wrist].translation);
                            // The pose halfway down keeps the forearm's twist on the side
                            // the arm leaves from (see `push_loc`).
                            let via = self.solve_via_at(
                                side,
                                (t0 + t1) * 0.5,
                                self.via_point(side, fw, rest_w, t0, t1),
                                Some(ik::forearm_twist(&self.hc(side).arm, from[2])),
                                false,
                            );
                            let dense = self.joint_move_collides(
                                side,
                                (t0, t1),
                                &from,
                                &via,
                                &[Quat::IDENTITY; 4],
                            );
                            let ctx = &mut self.hands[side.index()];
                            ctx.loc.push(LocSeg {
                                t0,
                                t1,
                                from: a,
                                to: Anchor {
                                    joint: wrist,
                                    p: body.skeleton.centres()[wrist],
                                },
                                bulge: None,
                                halt: false,
                                may_bulge: false,
                                arc_free: true,
                                touch: false,
                                pivot: None,
                                leave: None,
                                carry: false,
                                follows: None,
                                kept: None,
                                source: None,
                                led: None,
                                aim: std::cell::OnceCell::new(),
                                mode: Mode::Joint {
                                    from,
                                    via,
                                    to: [Quat::IDENTITY; 4],
                                    to_swivel: None,
                                    to_held: None,
                                    settle: true,
                                    dense,
                                },
                            });
                            ctx.used = true;
                            let _ = self.neutral_wrist(side);
                        }
                        Place::Earlier { seconds } => {
                            let back = (t0 - seconds).max(0.0);
                            // Back to a touch or close place (or to an earlier return to
                            // one): its corrections are taken again.  (The place the hand
                            // was at then: the location reached by then, not one that
                            // starts then.)
                            let ctx = self.hc(side);
                            let at_back = governing(&ctx.loc, back - 1e-3, |s| s.t0)
                                .filter(|&i| ctx.loc[i].t1 <= back + 1e-3);
                            let source = at_back.and_then(|i| {
                                let s = &ctx.loc[i];
                                // (Touching again where no movement took the hand off
                                // the touch before the time it returns to.)
                                let still = !ctx
                                    .paths
                                    .iter()
                                    .any(|p| p.t0 >= s.t1 - 1e-4 && p.t0 < back - 1e-3);
                                match s.source {
                                    Some(src) => Some(BackTo {
                                        touch: src.touch && still,
                                        ..src
                                    }),
                                    None => (s.touch || s.pivot.is_some()).then_some(BackTo {
                                        loc: i,
                                        at: back,
                                        touch: s.touch && still,
                                    }),
                                }
                            });
                            // Touching the body again, the place moves with the part touched
                            // (HERSENEN's fingertips went back to where the top of the head
                            // had been before it moved: 3.5 cm off it); else it stays with
                            // the torso.
                            let other = &self.hc(side.other()).subtree;
                            let joint = source
                                .filter(|b| b.touch)
                                .map(|b| ctx.loc[b.loc].to.joint)
                                .filter(|&j| !other.iter().any(|&o| o as usize == j))
                                .unwrap_or(body.torso_joint);
                            let world_b = self.world_for(side, back);
                            // Back to the same place relative to it, less the movements
                            // that go on over the return.
                            let w = self.wrist_at(side, back, &world_b)
                                - self.torso_rot(&world_b) * self.carried(side, t0, back);
                            let (_, world1) = self.base_sample(t1);
                            let a = Anchor::at(body, &world_b, joint, w);
                            let to_world = a.world(body, &world1);
                            self.push_loc(
                                side, t0, t1, to_world, joint, &world1, r.arc, r.halt, false, None,
                                true,
                            );
                            let ctx = &mut self.hands[side.index()];
                            let n = ctx.loc.len() - 1;
                            ctx.loc[n].source = source;
                            // Touching again, the contact is checked again.
                            if let Some(b) = source.filter(|b| b.touch) {
                                let src_t1 = ctx.loc[b.loc].t1;
                                let again: Vec<ContactCheck> = self
                                    .report
                                    .contacts
                                    .iter()
                                    .filter(|c| c.hand == side && (c.time - src_t1).abs() < 1e-4)
                                    .map(|c| ContactCheck {
                                        time: t1,
                                        again: true,
                                        ..c.clone()
                                    })
                                    .collect();
                                self.report.contacts.extend(again);
                            }
                        }
                        place => {
                            let world1 = if matches!(
                                place,
                                Place::OtherHand { .. } | Place::OtherArm { .. }
                            ) {
                                self.sample(t1).1
                            } else {
                                self.base_sample(t1).1
                            };
                            let other = side.other();
                            let spot: Option<Spot> = match place {
                                Place::Body { at, second } => {
                                    place::body_place(body, &world1, at, second.as_ref(), side)
                                }
                                Place::Neutral => {
                                    Some(place::neutral(body, &world1, side, !self.hc(other).used))
                                }
                                Place::OtherArm { at } => {
                                    let mut at = *at;
                                    at.side = Some(other);
                                    place::body_point(body, &world1, &at, other)
                                }
                                Place::OtherHand { spot } => {
                                    let sites = spot_sites(self.hc(other).hand, spot);
                                    if sites.is_empty() {
                                        None
                                    } else {
                                        let mut p = Vec3::ZERO;
                                        let mut n = Vec3::ZERO;
                                        for s in &sites {
                                            p += body.posed(&world1, s.joint, s.position);
                                            n += body.posed_dir(&world1, s.joint, s.normal);
                                        }
                                        let k = sites.len() as f32;
                                        let normal = (n / k).normalize_or(Vec3::Z);
                                        Some(Spot {
                                            point: p / k,
                                            normal,
                                            away: normal,
                                            joint: sites[0].joint,
                                            head: false,
                                        })
                                    }
                                }
                                _ => None,
                            };
                            let Some(spot) = spot else {
                                self.warnings.push(Diagnostic::warning(
                                    span,
                                    format!(
                                        "{} is not on this avatar; the hand stays where it is",
                                        Self::place_name(place)
                                    ),
                                ));
                                continue;
                            };
                            let two_hands =
                                matches!(place, Place::OtherHand { .. } | Place::OtherArm { .. });
                            let g_m = if two_hands {
                                place::pair_gap(r.proximity, arm)
                            } else {
                                place::gap(r.proximity, spot.head, arm)
                            };
                            let (e, _en, sites) =
                                self.effector(side, t1, &world1, r.effector.as_ref(), -spot.normal);
                            let p = spot.point + spot.away * g_m;
                            let mut wrist = p - e;
                            if !two_hands && r.proximity != Proximity::Touch {
                                // Out of the body, with room for the movements made there.
                                wrist += spot.away
                                    * self.clear_with_room(
                                        goals,
                                        &world1,
                                        &[(side, wrist, t1)],
                                        spot.away,
                                    );
                            }
                            let anchor_joint = spot.joint;
                            // Reach check.
                            let s_pos = Vec3::from(world1[self.hc(side).arm.shoulder].translation);
                            let over = (wrist - s_pos).length() - self.hc(side).arm.reach();
                            self.warn_reach(side, over, &Self::place_name(place), span);
                            let pivot = sites
                                .first()
                                .filter(|_| {
                                    matches!(r.proximity, Proximity::Touch | Proximity::Close)
                                })
                                .map(|s| Pivot {
                                    on_body: !matches!(place, Place::OtherHand { .. }),
                                    ..self.pivot_of(side, s, spot.away, &world1)
                                });
                            let led = self.push_loc(
                                side,
                                t0,
                                t1,
                                wrist,
                                anchor_joint,
                                &world1,
                                r.arc,
                                r.halt,
                                r.proximity == Proximity::Touch,
                                pivot,
                                false,
                            );
                            // (A place moved by an out-of-phase circle's lead is not
                            // reached.)
                            if !led
                                && matches!(r.proximity, Proximity::Touch | Proximity::Close)
                                && !sites.is_empty()
                            {
                                let target_anchor =
                                    Anchor::at(body, &world1, spot.joint, spot.point);
                                self.report.contacts.push(ContactCheck {
                                    time: t1,
                                    hand: side,
                                    proximity: r.proximity,
                                    effector: sites.iter().map(|s| (s.joint, s.position)).collect(),
                                    target: vec![(target_anchor.joint, target_anchor.p)],
                                    gap: g_m,
                                    span,
                                    two_hands,
                                    until: f32::INFINITY,
                                    again: false,
                                });
                            }
                        }
                    }
                }
                ActionKind::Constellation(c) => self.constellation(goals, c, t0, t1, span),
                ActionKind::Path(p) => {
                    // Straight and circular paths move the wrist channel (and are checked
                    // for their size); wrist motions and finger play are oscillations.
                    let checked = match &p.kind {
                        PathKind::Straight { length, .. } => Some(("straight", *length)),
                        PathKind::Circle { radius, .. } => Some(("circle", *radius)),
                        _ => None,
                    };
                    if let Some((kind, size)) = checked {
                        let path_kind = self.clear_circle(p.hand, &p.kind, t0);
                        let ctx = &mut self.hands[p.hand.index()];
                        let seg = PathSeg {
                            t0,
                            t1,
                            kind: path_kind,
                            phase: p.phase,
                            halt: p.halt,
                        };
                        // (The whole path's chord, whatever its duration.)
                        let at = |f: f32| path::offset(&seg.kind, seg.phase, seg.halt, f, arm);
                        let chord = at(1.0) - at(0.0);
                        ctx.paths.push(seg);
                        self.report.paths.push(PathCheck {
                            start: t0,
                            end: t1,
                            hand: p.hand,
                            kind,
                            size: size * arm,
                            chord,
                            halt: p.halt,
                            span,
                        });
                    }
                    self.hands[p.hand.index()].used = true;
                }
                _ => {}
            }
        }
    }

    fn constellation(
        &mut self,
        goals: &[GoalEvent<'_>],
        c: &Constellation,
        t0: f32,
        t1: f32,
        span: Span,
    ) {
        let body = self.body;
        let arm = body.measures.arm_length;
        let dom = c.dominant;
        let other = dom.other();
        // The other hand solved (its parts are what the dominant hand goes to).
        let world1 = if self.hc(other).loc.is_empty() {
            self.base_sample(t1).1
        } else {
            self.sample(t1).1
        };
        let rot = self.torso_rot(&world1);
        // The direction from the other hand's contact toward the dominant one's.
        let n0 = rot * (Vec3::X * dom.sign());
        let mut n = n0;
        let mut picks = None;
        for _ in 0..2 {
            let (ed, end, sd) = self.effector(dom, t1, &world1, c.dominant_spot.as_ref(), -n);
            let (eo, eon, so) = self.effector(other, t1, &world1, c.other_spot.as_ref(), n);
            picks = Some((ed, eo, sd, so));
            // The parts face each other: the separation follows their normals, but the
            // hands keep to their own sides.
            let m = eon - end;
            if m.length() > 0.6 && m.normalize().dot(n0) > -0.2 {
                n = m.normalize();
            } else {
                break;
            }
        }
        let (ed, eo, sd, so) = picks.unwrap();
        let g = place::pair_gap(c.proximity, arm);
        let placed_spot =
            c.place.as_ref().and_then(|(at, second, prox)| {
                // A two-sided location with no side (HUIS: "shouldertop") is each hand's own
                // side, so the pair meets halfway between the two: on the midline.
                let both = (at.location.is_bilateral() && at.side.is_none() && second.is_none())
                    .then(|| notation::target::BodyPoint {
                        side: Some(dom.other()),
                        ..*at
                    });
                let second = second.as_ref().or(both.as_ref());
                place::body_place(body, &world1, at, second, dom).map(|s| (s, *prox))
            });
        let placed_away = placed_spot.map(|(s, _)| s.away);
        let placed = placed_spot.map(|(s, prox)| {
            let d = place::gap(prox, s.head, arm);
            (s.point + s.away * d, s.joint)
        });
        let touch = c.proximity == Proximity::Touch;
        // (A hand moved away from the pair by an out-of-phase circle's lead does not meet
        // the other.)
        let mut led = false;
        if c.both_move || !self.hc(other).used {
            let (centre, joint) = placed.unwrap_or_else(|| {
                let s = place::neutral(body, &world1, dom, true);
                (
                    s.point + s.away * place::gap(Proximity::Default, false, arm),
                    s.joint,
                )
            });
            let wd = centre + n * (g * 0.5) - ed;
            let wo = centre - n * (g * 0.5) - eo;
            // The pair is held in front of the body: move it out of the body if a hand would
            // be inside.
            let away = placed_away.unwrap_or(rot * Vec3::Z);
            // With room for the movements made there, unless the pair touches a body part.
            let pair = [(dom, wd, t1), (other, wo, t1)];
            let shift = if placed_spot.is_some_and(|(_, p)| p == Proximity::Touch) {
                self.clear_distance(&world1, &pair, away)
            } else {
                self.clear_with_room(goals, &world1, &pair, away)
            };
            let (mut wd, mut wo) = (wd + away * shift, wo + away * shift);
            let po = so.first().map(|s| self.pivot_of(other, s, away, &world1));
            let pd = sd.first().map(|s| self.pivot_of(dom, s, away, &world1));
            // The contact between the hands matters more than the pair's place: where one
            // arm cannot take its wrist there (the body, a limit, its reach), both hands
            // move by what that arm missed, so that they still meet.
            if touch {
                let apart = |wd: Vec3, wo: Vec3| {
                    let md = self
                        .solve_pose_at(dom, t1, wd, touch, pd, Fresh::Place)
                        .wrist_pos
                        - wd;
                    let mo = self
                        .solve_pose_at(other, t1, wo, touch, po, Fresh::Place)
                        .wrist_pos
                        - wo;
                    (md, mo)
                };
                let (md, mo) = apart(wd, wo);
                if (md - mo).length() > 0.005 {
                    // Kept only if the hands then come closer together.
                    let s = if md.length() > mo.length() { md } else { mo };
                    let (md2, mo2) = apart(wd + s, wo + s);
                    if (md2 - mo2).length() < (md - mo).length() {
                        wd += s;
                        wo += s;
                    }
                }
            }
            if std::env::var_os("GEBAAR_DEBUG").is_some() {
                eprintln!("pair t1={t1} centre {centre} n {n} ed {ed} eo {eo} wd {wd} wo {wo}");
            }
            for (side, w) in [(dom, wd), (other, wo)] {
                let s_pos = Vec3::from(world1[self.hc(side).arm.shoulder].translation);
                let over = (w - s_pos).length() - self.hc(side).arm.reach();
                self.warn_reach(side, over, "the other hand", span);
            }
            led |= self.push_loc(
                other, t0, t1, wo, joint, &world1, None, false, touch, po, false,
            );
            led |= self.push_loc(
                dom, t0, t1, wd, joint, &world1, None, false, touch, pd, false,
            );
        } else {
            // The other hand stays; the dominant one comes to it.
            let wo = Vec3::from(world1[self.hc(other).hand.chain.wrist].translation);
            let contact = wo + eo;
            let wd = contact + n * g - ed;
            let s_pos = Vec3::from(world1[self.hc(dom).arm.shoulder].translation);
            self.warn_reach(
                dom,
                (wd - s_pos).length() - self.hc(dom).arm.reach(),
                "the other hand",
                span,
            );
            let other_wrist = self.hc(other).hand.chain.wrist;
            let pd = sd
                .first()
                .map(|s| self.pivot_of(dom, s, rot * Vec3::Z, &world1));
            led |= self.push_loc(
                dom,
                t0,
                t1,
                wd,
                other_wrist,
                &world1,
                None,
                false,
                touch,
                pd,
                false,
            );
        }
        if !sd.is_empty() && !so.is_empty() && !led {
            self.report.contacts.push(ContactCheck {
                time: t1,
                hand: dom,
                proximity: c.proximity,
                effector: sd.iter().map(|s| (s.joint, s.position)).collect(),
                target: so.iter().map(|s| (s.joint, s.position)).collect(),
                gap: g,
                span,
                two_hands: true,
                until: f32::INFINITY,
                again: false,
            });
        }
    }
}

/// A circle with no written start turned about its axis so that it starts at its point
/// nearest the body: made from a contact on the body whose outward direction (torso
/// frame) is `out`, it passes in front of the body instead of through it.  (Not a circle
/// in the plane of the surface: that passes along the body whatever its start.)
fn circle_out_of_body(kind: &PathKind, out: Option<Vec3>) -> PathKind {
    let (
        PathKind::Circle {
            axis,
            start_free: true,
            ..
        },
        Some(out),
    ) = (kind, out)
    else {
        return kind.clone();
    };
    let inward = -(out - *axis * out.dot(*axis));
    if inward.length() < CIRCLE_ACROSS {
        return kind.clone();
    }
    let mut k = kind.clone();
    if let PathKind::Circle { start, .. } = &mut k {
        *start = inward.normalize();
    }
    k
}

/// Finger play flexes a joint by `amount` of the knuckle's range.
fn play_flex(rig: &HandRig, i: usize, amount: f32) -> Quat {
    Quat::from_axis_angle(rig.flex_axis(i), amount * handshape::KNUCKLE)
}

/// The arm's rotations at `e` (0–1) of a move in joint space from `from` toward `via` to
/// `to`: a quadratic curve with `via` as its control point, evaluated by slerps (De
/// Casteljau's construction on the sphere of rotations), so that the move turns smoothly
/// from one direction to the other.  (Each half a slerp, the arm changed direction at
/// `via` at its fastest: in 1,092 signs the largest change of wrist velocity between two
/// frames at 30 fps was over 5 cm and on the way up from rest, and the elbow jumped as
/// VORIG's hand came down from over the shoulder; with the curve, 29 and none (over the
/// whole sign, 1,360 signs and 167; `realiser_debug`'s `wrist_jerk` census).  At the middle
/// the curve passes halfway from `via` to the two ends' middle, not through `via`.)
fn joint_blend(
    from: &[Quat; 4],
    via: &[Quat; 4],
    to: &[Quat; 4],
    e: f32,
    twists: [bool; 4],
) -> [Quat; 4] {
    std::array::from_fn(|k| {
        if twists[k] {
            swing_twist_blend((from[k], via[k], to[k]), e)
        } else {
            whole_blend((from[k], via[k], to[k]), e)
        }
    })
}

/// One joint's rotation on [`joint_blend`]'s curve, blended as a whole rotation.
fn whole_blend((a, mut v, mut b): (Quat, Quat, Quat), e: f32) -> Quat {
    if v.dot(a) < 0.0 {
        v = -v;
    }
    if b.dot(v) < 0.0 {
        b = -b;
    }
    a.slerp(v, e).slerp(v.slerp(b, e), e).normalize()
}

/// [`joint_blend`]'s curve for a joint whose limit bounds its twist (the elbow's roll of
/// the forearm): the swings on the curve of rotations, the twist angles on the same curve
/// of numbers.  So the twist goes from the one end's to the other's (both within the
/// range) the way the range allows; blended as whole rotations it could pass ±180°, where
/// the limit's clamp took it from one bound to the other (OF's forearms turned through
/// 174° in a frame on their way back to rest).
fn swing_twist_blend((a, v, b): (Quat, Quat, Quat), e: f32) -> Quat {
    use crate::limits::swing_twist_y;
    let ((sa, ta), (sv, tv), (sb, tb)) = (swing_twist_y(a), swing_twist_y(v), swing_twist_y(b));
    let sv = if sv.dot(sa) < 0.0 { -sv } else { sv };
    let sb = if sb.dot(sv) < 0.0 { -sb } else { sb };
    let swing = sa.slerp(sv, e).slerp(sv.slerp(sb, e), e);
    let twist = (1.0 - e) * (1.0 - e) * ta + 2.0 * e * (1.0 - e) * tv + e * e * tb;
    (swing * Quat::from_rotation_y(twist)).normalize()
}

/// Writes a hand's solved rotations into a pose.
fn write_hand(ctx: &HandCtx<'_>, ap: &ArmPose, fingers: &[Quat], pose: &mut Pose) {
    let a = &ctx.arm;
    if let (Some(c), true) = (a.clavicle, ctx.clavicle_free) {
        pose.rotations[c] = ap.clavicle;
    }
    pose.rotations[a.shoulder] = ap.shoulder;
    pose.rotations[a.elbow] = ap.elbow;
    pose.rotations[a.wrist] = ap.wrist;
    for (i, &(j, _)) in ctx.rig.joints.iter().enumerate() {
        pose.rotations[j] = fingers[i];
    }
}

/// Removes keys that linear interpolation reproduces within `tolerance` (radians; never
/// keys at the times in `keep`, which is sorted).
fn decimate(keys: &[(f32, Quat)], keep: &[f32], tolerance: f32) -> Vec<(f32, Quat)> {
    debug_assert!(keep.windows(2).all(|w| w[0] <= w[1]));
    if keys.len() <= 2 {
        return keys.to_vec();
    }
    let mut out = Vec::with_capacity(keys.len());
    out.push(keys[0]);
    let mut last = 0usize;
    let mut i = 1;
    // Whether every key after `last` and before `i` equals `last`'s rotation.
    let mut same_run = true;
    while i < keys.len() - 1 {
        // `keep` is sorted: only the times near this key's can be within 1e-5 of it.
        let t = keys[i].0;
        let from = keep.partition_point(|&k| k < t - 1e-4);
        let must = keep[from..]
            .iter()
            .take_while(|&&k| k <= t + 1e-4)
            .any(|k| (k - t).abs() < 1e-5);
        // Can we skip from `last` to `i + 1`?
        let (t0, q0) = keys[last];
        let (t1, q1) = keys[i + 1];
        // A run of equal rotations (a held joint) passes without the slerps: an equal key
        // is within rounding of the slerp between equal ends, far inside TOLERANCE.  A
        // whole run of them is known without going over it again (a joint held through a
        // sentence has a thousand keys).
        let run = same_run && keys[i].1 == q0;
        let ok = !must
            && ((run && q1 == q0)
                || keys[last + 1..=i].iter().all(|(t, q)| {
                    if *q == q0 && q0 == q1 {
                        return true;
                    }
                    let f = (t - t0) / (t1 - t0).max(1e-9);
                    q0.slerp(q1, f).angle_between(*q) <= tolerance
                }));
        if ok {
            same_run = run;
        } else {
            out.push(keys[i]);
            last = i;
            same_run = true;
        }
        i += 1;
    }
    out.push(*keys.last().unwrap());
    out
}

/// Keys with clamped ones inserted where the interpolation between two keys (each within
/// `limit`) would leave it: a swing–twist bound is not convex in the quaternions, so a
/// slerp between two rotations at the bound can pass outside it.
/// An arc between two keys longer than this (radians) is probed more finely for where it
/// leaves a joint's limit.
const LONG_ARC: f32 = 0.5;

fn within_limit(keys: &[(f32, Quat)], limit: &JointLimit) -> Vec<(f32, Quat)> {
    fn split(
        a: (f32, Quat),
        b: (f32, Quat),
        limit: &JointLimit,
        depth: u32,
        out: &mut Vec<(f32, Quat)>,
    ) {
        // Equal ends (a held joint): the arc is the one rotation, a key already clamped.
        if depth == 0 || a.1 == b.1 {
            return;
        }
        // Both ends well inside and close together: the arc between them cannot leave the
        // limit (`JointLimit::inner_margin`; every point of it is within half their angle
        // of an end).
        if let (Some(ma), Some(mb)) = (limit.inner_margin(a.1), limit.inner_margin(b.1)) {
            let half = a.1.angle_between(b.1) * 0.5;
            if half <= 0.5 && half * 1.6 < ma.min(mb) {
                return;
            }
        }
        // The worst of three interior points (of seven on a long arc: JinLOA4's wrist,
        // turned 150° between two samples in APPELMOES, left its limit by 70° near one end
        // of the arc, between the probes).
        let mut worst: Option<(f32, f32, Quat)> = None;
        const SHORT: [f32; 3] = [0.25, 0.5, 0.75];
        const LONG: [f32; 7] = [0.125, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875];
        let probes: &[f32] = if a.1.angle_between(b.1) > LONG_ARC {
            &LONG
        } else {
            &SHORT
        };
        for &f in probes {
            let q = a.1.slerp(b.1, f);
            if let Some((c, v)) = limit.clamp(q) {
                let over = (v.value - v.bound).abs();
                if over > 0.002 && worst.is_none_or(|w| over > w.0) {
                    worst = Some((over, f, c));
                }
            }
        }
        if let Some((_, f, c)) = worst {
            let m = (a.0 + (b.0 - a.0) * f, c);
            split(a, m, limit, depth - 1, out);
            out.push(m);
            split(m, b, limit, depth - 1, out);
        }
    }
    let mut out = Vec::with_capacity(keys.len());
    for w in keys.windows(2) {
        out.push(w[0]);
        split(w[0], w[1], limit, 4, &mut out);
    }
    out.extend(keys.last().copied());
    out
}

/// Resolves the goals against `body`, sampling `base` (the animation of everything else)
/// for the body's pose.
/// Builds the resolver: each hand's channels (shape, orientation, location) from its goals,
/// with the targets found on the posed body.
fn prepare<'a>(
    goals: &[GoalEvent<'_>],
    base: &'a Timeline,
    body: &'a Body,
    limits: Option<&'a LimitTable>,
    base_moves: &dyn Fn(usize) -> bool,
) -> Resolver<'a> {
    let mk = |side: BodySide| {
        let hand = body.hand(side);
        let arm = ArmRig::new(body, hand);
        let clavicle_free = arm.clavicle.is_some_and(|c| !base_moves(c));
        HandCtx {
            side,
            hand,
            rig: HandRig::new(body, hand),
            arm,
            used: false,
            clavicle_free,
            shape: Vec::new(),
            orient: Vec::new(),
            osc: Vec::new(),
            play: Vec::new(),
            loc: Vec::new(),
            paths: Vec::new(),
            phase_circles: Vec::new(),
            shapes: Vec::new(),
            points: Vec::new(),
            fk_links: Vec::new(),
            subtree: Vec::new(),
            last_swivel: std::cell::Cell::new(None),
            last_push: std::cell::Cell::new(None),
            last_t: std::cell::Cell::new(None),
            scan_rest: std::cell::Cell::new(0),
            last_arm: std::cell::Cell::new(None),
            return_from: std::cell::Cell::new(None),
            memo: std::cell::RefCell::new(None),
            key_scratch: std::cell::RefCell::new(ArmKey::default()),
            finger_scratch: std::cell::RefCell::new(Vec::new()),
            fk_scratch: std::cell::RefCell::new(Vec::new()),
            points_memo: std::cell::RefCell::new(None),
            held: std::cell::Cell::new(None),
            contact_held: std::cell::Cell::new(None),
            plain_joint: std::cell::Cell::new(false),
            swivel_window: std::cell::Cell::new(None),
        }
    };
    let mut hands = [mk(BodySide::Right), mk(BodySide::Left)];
    let centres = body.skeleton.centres();
    for h in &mut hands {
        let root = h.arm.clavicle.unwrap_or(h.arm.shoulder);
        h.subtree = body.skeleton.subtree(root);
        let wrist = h.hand.chain.wrist;
        let wc = centres[wrist];
        h.fk_links = (0..h.rig.joints.len())
            .map(|i| {
                let parent = body.skeleton.parent(h.rig.joints[i].0).unwrap_or(wrist);
                let link = h.rig.joints[..i].iter().rposition(|&(pj, _)| pj == parent);
                (link, parent)
            })
            .collect();
        let points = h.hand.collision_points();
        h.points = points
            .into_iter()
            .map(
                |(j, p)| match h.rig.joints.iter().position(|&(x, _)| x == j) {
                    Some(i) => (Some(i), p - centres[j]),
                    None => (None, p - wc),
                },
            )
            .collect();
    }
    let mut neutral_world = vec![Affine3A::IDENTITY; body.skeleton.len()];
    body.skeleton
        .world_transforms(&body.skeleton.neutral_pose(), &mut neutral_world);
    let base_still = base.tracks.is_empty();
    let mut r = Resolver {
        body,
        base,
        base_still,
        neutral_world,
        neutral_pose: body.skeleton.neutral_pose(),
        limits,
        vol_bounds: body.volumes.bounds(),
        hands,
        warnings: Vec::new(),
        report: GoalReport::default(),
        resolving_contact: std::cell::Cell::new(false),
    };
    // Hands without finger joints cannot show shapes: say so once.
    for g in goals {
        if let ActionKind::HandShape(h) = &g.action.kind {
            if !r.hc(h.hand).hand.has_fingers
                && !r
                    .warnings
                    .iter()
                    .any(|w| w.message.contains("finger joints"))
            {
                r.warnings.push(Diagnostic::warning(
                    g.action.span,
                    format!("the avatar has no finger joints for the {} hand (H-Anim LOA {}): handshapes are not shown", h.hand.name(), body.skeleton.loa()),
                ));
            }
        }
    }
    r.build_shape_and_orientation(goals);
    r.build_locations(goals);
    r.choose_roll_ways();
    r.plan_kept();
    r.clear_ways();
    // GEBAAR_SEGS=1: each hand's location and path segments, for debugging a sign.
    if std::env::var_os("GEBAAR_SEGS").is_some() {
        for h in &r.hands {
            for s in &h.loc {
                let mode = match &s.mode {
                    Mode::Cartesian => "cartesian".to_string(),
                    Mode::Joint { settle, dense, .. } => {
                        format!("joint (settle {settle}, dense {dense})")
                    }
                };
                eprintln!(
                    "seg {:?} {:.3}-{:.3} touch {} pivot {} leave {} halt {} {mode}",
                    h.side,
                    s.t0,
                    s.t1,
                    s.touch,
                    s.pivot.is_some(),
                    s.leave.is_some(),
                    s.halt
                );
            }
            for p in &h.paths {
                eprintln!("path {:?} {:.3}-{:.3}", h.side, p.t0, p.t1);
            }
        }
    }
    // Each contact is held until its hand's next location or movement begins.
    for c in &mut r.report.contacts {
        let h = &r.hands[c.hand.index()];
        c.until = h
            .loc
            .iter()
            .map(|s| s.t0)
            .chain(h.paths.iter().map(|p| p.t0))
            .filter(|&t0| t0 >= c.time - 1e-4)
            .fold(f32::INFINITY, f32::min);
    }

    r
}

/// The body's pose at each of `times` (world transforms), the goals resolved as for
/// [`resolve`] but solved only at those times (no dense sampling, no limits on keys): a
/// cheap look at where the hands are, e.g. to time a sentence's transitions.
pub(crate) fn probe(
    goals: &[GoalEvent<'_>],
    base: &Timeline,
    body: &Body,
    limits: Option<&LimitTable>,
    base_moves: &dyn Fn(usize) -> bool,
    times: &[f32],
) -> Vec<Vec<Affine3A>> {
    let r = prepare(goals, base, body, limits, base_moves);
    let mut pose = body.skeleton.neutral_pose();
    let mut world = vec![Affine3A::IDENTITY; body.skeleton.len()];
    times
        .iter()
        .map(|&t| {
            r.pose_at(t, &mut pose, &mut world);
            body.skeleton.world_transforms(&pose, &mut world);
            world.clone()
        })
        .collect()
}

/// Resolves the goals against `body`, sampling `base` (the animation of everything else)
/// for the body's pose.
pub(crate) fn resolve(
    goals: &[GoalEvent<'_>],
    base: &Timeline,
    body: &Body,
    limits: Option<&LimitTable>,
    base_moves: &dyn Fn(usize) -> bool,
) -> Resolved {
    let r = prepare(goals, base, body, limits, base_moves);
    // Sample times: every goal boundary, and RATE (half for simple movements) samples a
    // second while goals run.
    let mut times: Vec<f32> = Vec::new();
    let mut boundaries: Vec<f32> = Vec::new();
    for g in goals {
        boundaries.push(g.start);
        boundaries.push(g.end);
        // Oscillations and circles need more samples than straight movements.
        let rate = match g.action.kind.view() {
            KindRef::Path(Path {
                kind: PathKind::Straight { wave: None, .. },
                ..
            })
            | KindRef::Reach(_)
            | KindRef::Constellation(_)
            | KindRef::Orient(_)
            | KindRef::HandShape(_) => RATE * 0.5,
            _ => RATE,
        };
        let n = ((g.end - g.start) * rate).ceil().max(1.0) as usize;
        for k in 0..=n {
            times.push(g.start + (g.end - g.start) * k as f32 / n as f32);
        }
    }
    // Moves in joint space (up from rest, back to rest) that pass through the body are taken
    // out of it sample by sample, by turns that change fast where the raw move passes deep:
    // sampled densely, so that the keys between samples stay out too.
    for ctx in &r.hands {
        for s in ctx
            .loc
            .iter()
            .filter(|s| matches!(s.mode, Mode::Joint { dense: true, .. }))
        {
            let n = ((s.t1 - s.t0) * JOINT_RATE).ceil().max(1.0) as usize;
            times.extend((0..=n).map(|k| s.t0 + (s.t1 - s.t0) * k as f32 / n as f32));
        }
    }
    times.sort_by(f32::total_cmp);
    times.dedup_by(|a, b| (*a - *b).abs() < 1e-4);
    boundaries.sort_by(f32::total_cmp);
    boundaries.dedup_by(|a, b| (*a - *b).abs() < 1e-4);

    let mut pose = body.skeleton.neutral_pose();
    let mut world = vec![Affine3A::IDENTITY; body.skeleton.len()];
    let mut keys: Vec<Vec<(f32, Quat)>> = vec![Vec::new(); body.skeleton.len()];
    let mut driven = vec![false; body.skeleton.len()];
    for ctx in &r.hands {
        if !ctx.used {
            continue;
        }
        if ctx.clavicle_free {
            if let Some(c) = ctx.arm.clavicle {
                driven[c] = true;
            }
        }
        for j in [ctx.arm.shoulder, ctx.arm.elbow, ctx.arm.wrist] {
            driven[j] = true;
        }
        for &(j, _) in &ctx.rig.joints {
            driven[j] = true;
        }
    }
    for h in &r.hands {
        h.last_swivel.set(None);
        h.last_t.set(None);
        h.scan_rest.set(0);
        h.last_arm.set(None);
        h.return_from.set(None);
    }
    // A key for each sample, and room for a few halfway ones.
    for (k, d) in keys.iter_mut().zip(&driven) {
        if *d {
            k.reserve(times.len() + times.len() / 8 + 4);
        }
    }
    // Each driven joint's last solved rotation and its clamped key: a joint held still
    // is not clamped again.
    let mut last: Vec<Option<(Quat, Quat)>> = vec![None; body.skeleton.len()];
    // Where the keys interpolated halfway between two samples put a hand deeper in the
    // body than allowed (the solution changed fast: a push out of the body or a turn about
    // a touching part set in; or the hand slides along the face, and the chord between two
    // poses on its surface cuts into it), a sample halfway too, solved after the later one
    // from its state and that state restored (ALWEER's fingertips 5 cm in the head halfway
    // between two samples that were out of it; NACHT's 2 mm in the cheek).
    let arm_joints: Vec<usize> = r
        .hands
        .iter()
        .filter(|h| h.used)
        .flat_map(|h| {
            [
                h.arm.clavicle.unwrap_or(h.arm.shoulder),
                h.arm.shoulder,
                h.arm.elbow,
                h.arm.wrist,
            ]
        })
        .collect();
    // The used hands' finger joints, in the hands' order; their rotations at the previous
    // sample, and at this one and at the halfway samples after them (buffers reused).
    let finger_joints: Vec<usize> = r
        .hands
        .iter()
        .filter(|h| h.used)
        .flat_map(|h| h.rig.joints.iter().map(|&(j, _)| j))
        .collect();
    let nf = finger_joints.len();
    let mut fingers: Vec<Quat> = Vec::with_capacity(nf * 10);
    let mut was_f: Vec<Quat> = Vec::with_capacity(nf);
    // The arm joints' rotations at the previous sample and at this one (buffers reused).
    let mut prev_t: Option<f32> = None;
    let mut was: Vec<Quat> = Vec::with_capacity(arm_joints.len());
    let mut now: Vec<Quat> = Vec::with_capacity(arm_joints.len());
    let mut push_keys =
        |t: f32, pose: &Pose, keys: &mut Vec<Vec<(f32, Quat)>>, before_last: bool| {
            for (j, d) in driven.iter().enumerate() {
                if *d {
                    let raw = pose.rotations[j];
                    let q = match last[j] {
                        Some((was, key)) if was == raw => key,
                        _ => {
                            let mut q = raw;
                            if let Some(l) = limits
                                .and_then(|l| body.skeleton.joint_ids()[j].and_then(|id| l.get(id)))
                            {
                                if let Some((c, _)) = l.clamp(q) {
                                    q = c;
                                }
                            }
                            last[j] = Some((raw, q));
                            q
                        }
                    };
                    if before_last {
                        // In time order among the keys solved after it.
                        let n = keys[j].partition_point(|k| k.0 < t);
                        keys[j].insert(n, (t, q));
                    } else {
                        keys[j].push((t, q));
                    }
                }
            }
        };
    // Whether the previous sample posed every arm as a plain move in joint space.
    let mut was_plain = false;
    // Each used hand's swivel after the previous sample and after this one.
    let swivels = |r: &Resolver<'_>| {
        let mut out = [None; 2];
        for (k, h) in r.hands.iter().filter(|h| h.used).enumerate() {
            out[k] = h.last_swivel.get();
        }
        out
    };
    let mut sw_was = [None; 2];
    let debug = std::env::var_os("GEBAAR_DEBUG").is_some();
    for &t in &times {
        if debug {
            eprintln!("sample t={t:.4}");
        }
        r.pose_at(t, &mut pose, &mut world);
        let sw_now = swivels(&r);
        push_keys(t, &pose, &mut keys, false);
        // (And clear of the body by a margin: a thumb whose shape changes on the way can
        // graze the head between two samples that were out of it.)
        let plain = r.hands.iter().any(|h| h.used && h.plain_joint.get()) && {
            let vols = r.volumes_in(&world);
            let reach = body.measures.hand_length * 1.2 + PLAIN_CLEARANCE;
            r.hands.iter().filter(|h| h.used).all(|h| {
                h.plain_joint.get()
                    && vols.reach(Vec3::from(world[h.arm.wrist].translation), reach) == [false; 3]
            })
        };
        now.clear();
        now.extend(arm_joints.iter().map(|&j| pose.rotations[j]));
        fingers.clear();
        fingers.extend_from_slice(&was_f);
        fingers.extend(finger_joints.iter().map(|&j| pose.rotations[j]));
        if let Some(pt) = prev_t {
            // (An arm held still between the two is as solved.)
            // The halves of a subdivided interval are checked again, down to intervals of
            // HALFWAY_FINEST (BOERIN's thumb: 1.4 cm in the collarbone between the
            // halfway sample and the later one).
            // (Two arms of four joints at most: fixed buffers.)
            let n = arm_joints.len();
            debug_assert!(n <= 8);
            type Swivels = [Option<f32>; 2];
            let mut pending = [(
                [Quat::IDENTITY; 8],
                [Quat::IDENTITY; 8],
                0.0f32,
                0.0f32,
                Swivels::default(),
                Swivels::default(),
                (0usize, 0usize),
            ); 8];
            let mut held = 0usize;
            let mut a = [Quat::IDENTITY; 8];
            let mut b = [Quat::IDENTITY; 8];
            a[..n].copy_from_slice(&was);
            b[..n].copy_from_slice(&now);
            // (Samples at the full rate are checked too where the fingers change shape or
            // play: BLOEDNEUS's playing little finger dipped 1.5 mm into the chest between
            // two samples 1/60 s apart, out of it at both.)
            let fingers_move = || {
                r.hands
                    .iter()
                    .filter(|h| h.used)
                    .any(|h| h.shape_changes(pt, t))
            };
            if (t - pt > 1.5 / RATE || fingers_move()) && !(plain && was_plain) {
                pending[0] = (a, b, pt, t, sw_was, sw_now, (0, nf));
                held = 1;
            }
            let pt_span = t - pt;
            while held > 0 {
                held -= 1;
                let (a, b, ta, tb, swa, swb, (fa, fb)) = pending[held];
                let split = tb - ta < pt_span - 1e-6;
                // (Or the fingers change shape or play between the two: a finger closing
                // beside the head sweeps through it between two samples it is out of at,
                // DRAMA's ring finger 1.7 mm in the ear as the flat hand closes leaving it.)
                let turned = a[..n]
                    .iter()
                    .zip(&b[..n])
                    .any(|(x, y)| x.angle_between(*y) > HALFWAY_TURN)
                    || r.hands
                        .iter()
                        .filter(|h| h.used)
                        .any(|h| h.shape_changes(ta, tb));
                let m = 0.5 * (ta + tb);
                // On the way to a touch the hand comes within millimetres of the body, and
                // the interpolation between two samples can dip into it away from their
                // middle (SCHOONDOCHTER's fingertip 6 mm in the shoulder a third of the
                // way): there the quarters are checked too.
                let (fwas, fnow) = (&fingers[fa..fa + nf], &fingers[fb..fb + nf]);
                let inside = |f: f32| {
                    r.halfway_inside(ta + (tb - ta) * f, (&a[..n], &b[..n]), (fwas, fnow), f)
                };
                let approach = || {
                    r.hands.iter().filter(|h| h.used).any(|h| {
                        h.loc
                            .iter()
                            .any(|s| s.touches() && tb > s.t1 - APPROACH_TOUCH && ta < s.t1)
                    })
                };
                // So across a hold between two parts (NADEEL's ring finger, 0.8 mm in the
                // chest at three quarters of the 0.12 s between one part's end and the
                // next one's start, out of it halfway).
                // And between the samples a dip split found: the dip may lie off the new
                // halves' middles (LAND's little finger base, 1.2 mm in the shoulder a
                // third of the way between a halfway sample and the next, leaving a touch).
                let long = tb - ta > 3.0 / RATE || split;
                if !(turned
                    && (inside(0.5) || ((long || approach()) && (inside(0.25) || inside(0.75)))))
                {
                    continue;
                }
                let saved = r.save_state();
                for (k, h) in r.hands.iter().filter(|h| h.used).enumerate() {
                    let window = match (swa[k], swb[k]) {
                        (Some(sa), Some(sb)) => {
                            let lo = (sa - SWIVEL_RATE * (m - ta)).max(sb - SWIVEL_RATE * (tb - m));
                            let hi = (sa + SWIVEL_RATE * (m - ta)).min(sb + SWIVEL_RATE * (tb - m));
                            // (Both at the full rate: a single swivel, to rounding.)
                            // Ends too far apart for the rate (a touching hand may change
                            // branch at once): between the two.
                            Some(if lo <= hi + 1e-3 {
                                (lo.min(hi), hi.max(lo))
                            } else {
                                (sa.min(sb), sa.max(sb))
                            })
                        }
                        _ => None,
                    };
                    h.swivel_window.set(window);
                }
                if debug {
                    eprintln!("sample t={m:.4} (halfway)");
                }
                r.pose_at(m, &mut pose, &mut world);
                r.keep_halfway_near(m, (&a[..n], &b[..n]), &mut pose, &mut world);
                let swm = swivels(&r);
                for h in &r.hands {
                    h.swivel_window.set(None);
                }
                push_keys(m, &pose, &mut keys, true);
                r.restore_state(saved);
                if 0.5 * (tb - ta) > HALFWAY_FINEST && held + 2 <= pending.len() {
                    let mut c = [Quat::IDENTITY; 8];
                    for (k, &j) in arm_joints.iter().enumerate() {
                        c[k] = pose.rotations[j];
                    }
                    let fc = fingers.len();
                    fingers.extend(finger_joints.iter().map(|&j| pose.rotations[j]));
                    pending[held] = (a, c, ta, m, swa, swm, (fa, fc));
                    pending[held + 1] = (c, b, m, tb, swm, swb, (fc, fb));
                    held += 2;
                }
            }
        }
        std::mem::swap(&mut was, &mut now);
        let now_at = was_f.len();
        was_f.clear();
        was_f.extend_from_slice(&fingers[now_at..now_at + nf]);
        prev_t = Some(t);
        was_plain = plain;
        sw_was = sw_now;
    }
    let arm_proper: Vec<usize> = r
        .hands
        .iter()
        .flat_map(|h| {
            [
                h.arm.clavicle.unwrap_or(h.arm.shoulder),
                h.arm.shoulder,
                h.arm.elbow,
            ]
        })
        .collect();
    let mut curves = Vec::new();
    for (j, k) in keys.into_iter().enumerate() {
        if !k.is_empty() {
            let tolerance = if arm_proper.contains(&j) {
                ARM_TOLERANCE
            } else {
                TOLERANCE
            };
            let mut k = decimate(&k, &boundaries, tolerance);
            if let Some(l) =
                limits.and_then(|l| body.skeleton.joint_ids()[j].and_then(|id| l.get(id)))
            {
                k = within_limit(&k, l);
            }
            curves.push((j, k));
        }
    }

    // The listing: the joints each goal drives.
    let mut listing = Vec::new();
    for g in goals {
        let Some(side) = g.action.kind.hand() else {
            continue;
        };
        let ctx = r.hc(side);
        let mut js: Vec<usize> = Vec::new();
        match g.action.kind.view() {
            KindRef::HandShape(_)
            | KindRef::Path(Path {
                kind: PathKind::FingerPlay { .. },
                ..
            }) => js.extend(ctx.rig.joints.iter().map(|&(j, _)| j)),
            KindRef::Orient(_)
            | KindRef::Path(Path {
                kind: PathKind::Wrist { .. },
                ..
            }) => js.extend([ctx.arm.elbow, ctx.arm.wrist]),
            KindRef::Constellation(_) => {
                for s in [BodySide::Right, BodySide::Left] {
                    let c = r.hc(s);
                    js.extend(c.arm.clavicle.filter(|_| c.clavicle_free));
                    js.extend([c.arm.shoulder, c.arm.elbow, c.arm.wrist]);
                }
            }
            _ => {
                js.extend(ctx.arm.clavicle.filter(|_| ctx.clavicle_free));
                js.extend([ctx.arm.shoulder, ctx.arm.elbow, ctx.arm.wrist]);
            }
        }
        for j in js {
            listing.push((j, g.start, g.end, g.action.span));
        }
    }
    Resolved {
        curves,
        listing,
        warnings: r.warnings,
        report: r.report,
    }
}

/// The rotation of a rigid transform.
#[inline]
pub(crate) fn rot_of(a: &Affine3A) -> Quat {
    Quat::from_mat3a(&a.matrix3).normalize()
}

#[cfg(test)]
mod debug_tests {
    use super::*;
    use crate::{compile, CompileOptions};
    use hanim::body::BodyInput;
    use notation::NotationParser;

    #[test]
    fn first_reach_turns_the_arm_from_rest() {
        let text = r#"<sigml><hamgestural_sign gloss="X"><sign_manual>
            <handconfig handshape="fist" thumbpos="out"/><handconfig extfidir="uo"/><handconfig palmor="d"/>
            <location_bodyarm location="shoulders" second_location="shoulders" side="right_at"/>
            </sign_manual></hamgestural_sign></sigml>"#;
        let score = notation::sigml::Sigml.parse("x", text).unwrap();
        let sk = hanim::Skeleton::canonical(3);
        let body = Body::build(&BodyInput {
            skeleton: &sk,
            sites: &[],
            probe: None,
        });
        let limits = LimitTable::anatomical();
        let tl = compile(
            &score,
            &sk,
            &CompileOptions {
                limits: Some(&limits),
                action: None,
                body: Some(&body),
            },
        )
        .unwrap();
        let el = sk.find("r_elbow").unwrap();
        let mut pose = sk.neutral_pose();
        let mut prev = Quat::IDENTITY;
        for k in 0..=15 {
            let t = 0.45 * k as f32 / 15.0;
            tl.sample(f64::from(t), &mut pose);
            let q = pose.rotations[el];
            if std::env::var_os("GEBAAR_DEBUG").is_some() {
                eprintln!(
                    "t={t:.2} elbow {:?} step {:.0}°",
                    q.to_scaled_axis() * 57.3,
                    q.angle_between(prev).to_degrees()
                );
            }
            assert!(
                q.angle_between(prev) < 25f32.to_radians(),
                "t={t}: the elbow jumps {:.0}°",
                q.angle_between(prev).to_degrees()
            );
            prev = q;
        }
    }
}
