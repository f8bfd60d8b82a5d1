//! Lowering a [`GSign`] into the interface notation: postures become goals for each hand
//! ([`crate::target`]), movements become paths with their durations, repetitions are
//! expanded with their returns, two-handed signs get the other hand's goals (mirrored by the
//! symmetry), and non-manual tiers become turns of the head, neck, spine, shoulders, eyes,
//! lids and brows (or one grouped warning per kind that no joint can show).
//!
//! Durations and sizes are the constants of [`timing`] and [`sizes`] (documented in
//! `docs/sigml.md`); sizes are fractions of the signer's arm length.

use super::gsign::*;
use crate::score::{Action, ActionKind, Block, Node, Turn, TurnMode};
use crate::target::*;
use diag::{Diagnostic, Span};
use hanim::{BodySide, Digits, Face, HandPart, JointId, Location, Quat, Vec3};
use std::collections::BTreeMap;

/// A duration computed in `f32` as the `f64` of its shortest decimal form (0.45 s, not
/// 0.449999988 s), so that the clock and `timeline --json` show the written values.
fn seconds(x: f32) -> f64 {
    format!("{x}").parse().unwrap_or(f64::from(x))
}

/// Default durations, seconds (before manner and speed factors).
pub mod timing {
    /// From rest to the sign's first posture.
    pub const INTO: f32 = 0.45;
    /// From one part of a compound sign to the next part's first posture.
    pub const INTO_NEXT: f32 = 0.35;
    /// A change of posture (`tgt_motion` with `changeposture`).
    pub const POSTURE: f32 = 0.3;
    /// A straight movement (small, normal, big).
    pub const DIRECTED: [f32; 3] = [0.25, 0.3, 0.4];
    /// One full circle.
    pub const CIRCLE: f32 = 0.5;
    /// A wrist movement or finger play.
    pub const OSCILLATION: f32 = 0.8;
    /// The return before a repetition from the start.
    pub const RETURN: f32 = 0.3;
    /// A shift of the base between repetitions.
    pub const BASESHIFT: f32 = 0.2;
    /// The pause after a movement marked `rest`.
    pub const REST: f32 = 0.3;
    /// The hold at the end of the sign, before the return to rest.
    pub const HOLD: f32 = 0.3;
    /// The hold at the end of one part of a compound sign.
    pub const PART_HOLD: f32 = 0.12;
    /// Back to rest after the sign.
    pub const BACK: f32 = 0.5;
    /// Non-manual onset and release.
    pub const NM_RISE: f32 = 0.25;
    /// `fast`: durations divided by this; `slow`, `tense`: multiplied by 2.
    pub const FAST: f32 = 1.5;
    pub const SLOW: f32 = 2.0;
}

/// Sizes, fractions of the arm length (and radians for the wrist).
pub mod sizes {
    /// Straight movements (small, normal, big).
    pub const STRAIGHT: [f32; 3] = [0.115, 0.23, 0.38];
    /// Arc bulge at the middle, as a fraction of the movement's length.
    pub const ARC: [f32; 3] = [0.12, 0.22, 0.38];
    /// Circle radius.
    pub const CIRCLE: [f32; 3] = [0.04, 0.10, 0.19];
    /// Ellipse short axis relative to the long one.
    pub const ELLIPSE: [f32; 3] = [0.75, 0.5, 0.25];
    /// Zigzag and wavy amplitude, and waves per movement.
    pub const WAVE: [f32; 3] = [0.02, 0.035, 0.06];
    pub const WAVES: f32 = 3.0;
    /// Wrist oscillation amplitude (radians) and cycles.
    pub const WRIST: [f32; 3] = [0.2, 0.35, 0.6];
    pub const WRIST_CYCLES: f32 = 3.0;
    /// Finger play cycles.
    pub const FINGER_CYCLES: f32 = 3.0;
    /// Shift of the base between repetitions.
    pub const BASESHIFT: [f32; 3] = [0.06, 0.12, 0.2];
}

fn pick(s: Size, table: [f32; 3]) -> f32 {
    match s {
        Size::Small => table[0],
        Size::Normal => table[1],
        Size::Big => table[2],
    }
}

/// Resolves HamNoSys hand orientation (fingers `ext`, palm letters `palm` relative to the
/// fingers unless `abs`) into body-frame finger and palm-normal vectors.  The palm letters
/// give a roll about the finger axis from palm-down (`d`): `atan2(x, −y)`; the hand is
/// turned from fingers-out, palm-down by the fingers' elevation and bearing.
pub fn orientation(ext: Vec3, palm: Vec3, abs: bool) -> (Vec3, Vec3) {
    let d = ext.normalize_or(Vec3::Z);
    let planar = Vec3::new(palm.x, palm.y, 0.0);
    if abs || planar.length_squared() < 1e-6 || palm.z.abs() > planar.length() {
        let p = palm.normalize_or(Vec3::NEG_Y);
        let pn = p - d * p.dot(d);
        if pn.length() > 0.2 {
            return (d, pn.normalize());
        }
    }
    let horiz = (d.x * d.x + d.z * d.z).sqrt();
    let el = d.y.atan2(horiz);
    let be = if horiz < 1e-5 { 0.0 } else { d.x.atan2(d.z) };
    let th = palm.x.atan2(-palm.y);
    let palm0 = Vec3::new(th.sin(), -th.cos(), 0.0);
    let q = Quat::from_rotation_y(be) * Quat::from_rotation_x(-el);
    let p = q * palm0;
    (d, (p - d * p.dot(d)).normalize_or(Vec3::NEG_Y))
}

#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Sym {
    lr: bool,
    ud: bool,
    oi: bool,
    outofphase: bool,
}

impl Sym {
    fn mirror(&self, v: Vec3) -> Vec3 {
        Vec3::new(
            if self.lr { -v.x } else { v.x },
            if self.ud { -v.y } else { v.y },
            if self.oi { -v.z } else { v.z },
        )
    }
    fn any(&self) -> bool {
        self.lr || self.ud || self.oi
    }
}

#[derive(Clone, Debug)]
struct HandSt {
    shape: ShapeSpec,
    ext: Vec3,
    palm_letters: Vec3,
    palm_abs: bool,
    finger: Vec3,
    palm: Vec3,
}

impl HandSt {
    fn new(hand: Hand) -> HandSt {
        let s = hand.sign();
        // Fingers up and out, palm toward the middle.
        let ext = Vec3::new(0.0, 0.6, 1.0).normalize();
        let palm_letters = Vec3::new(-s, 0.0, 0.0);
        let (finger, palm) = orientation(ext, palm_letters, false);
        HandSt {
            shape: ShapeSpec::base(BaseShape::Flat),
            ext,
            palm_letters,
            palm_abs: false,
            finger,
            palm,
        }
    }
}

/// Which hands a lowering step moves.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Who {
    Dominant,
    Other,
    /// Both: the other hand's goals mirrored by the symmetry (`parallel`: not mirrored).
    Both,
}

struct St {
    dom: Hand,
    sym: Sym,
    /// A two-handed sign.
    both: bool,
    hands: [HandSt; 2],
    active: [bool; 2],
    ever: [bool; 2],
    last_pair: Option<(Option<HandSpot>, Option<HandSpot>)>,
    /// The last location goal of each hand.
    last_goal: [Option<Goal>; 2],
    /// Durations are multiplied by this (the sign's `speed`).
    time_scale: f32,
    /// Lowering the parts of a `par_motion` with a circle or a wrist motion in it: out of
    /// phase, the hand behind is half a cycle behind in that, and a straight movement made
    /// with it goes the same way for both hands (GROEIEN's hands rise as they circle).
    cycling_par: bool,
}

impl St {
    fn other(&self) -> Hand {
        self.dom.other()
    }
    fn hand(&self, h: Hand) -> &HandSt {
        &self.hands[h.index()]
    }
    fn hand_mut(&mut self, h: Hand) -> &mut HandSt {
        &mut self.hands[h.index()]
    }
}

/// Collects warnings, grouping the repeated non-manual ones per kind.
pub struct Lowerer<'a> {
    pub warnings: &'a mut Vec<Diagnostic>,
    pub errors: &'a mut Vec<Diagnostic>,
    groups: BTreeMap<&'static str, (Span, usize, &'static str)>,
    /// Movements lowered for the current sign (repetitions lower their movement again).
    work: usize,
}

/// Most movements one sign may lower to, its repetitions expanded: nested repetitions
/// multiply, and a hostile sign must not take exponential time.
pub const MAX_MOVEMENTS: usize = 256;

/// Longest one sign may last, seconds (a reversed repetition doubles the time of what it
/// repeats).
pub const MAX_SIGN_SECONDS: f32 = 120.0;

impl<'a> Lowerer<'a> {
    pub fn new(warnings: &'a mut Vec<Diagnostic>, errors: &'a mut Vec<Diagnostic>) -> Self {
        Lowerer {
            warnings,
            errors,
            groups: BTreeMap::new(),
            work: 0,
        }
    }

    fn group(&mut self, kind: &'static str, span: Span, what: &'static str) {
        let e = self.groups.entry(kind).or_insert((span, 0, what));
        e.1 += 1;
    }

    /// Emits the grouped warnings (one line per kind).
    pub fn finish(self) {
        for (_, (span, n, what)) in self.groups {
            let times = if n == 1 {
                String::new()
            } else {
                format!(" ({n} in this file; the first is shown)")
            };
            self.warnings
                .push(Diagnostic::warning(span, format!("{what}{times}")));
        }
    }
}

fn action(joint: Option<JointId>, kind: ActionKind, duration: f32, span: Span) -> Node {
    Node::Action(Action {
        joint,
        kind,
        duration: seconds(duration.max(1e-3)),
        span,
    })
}

fn seq(children: Vec<Node>, span: Span) -> Node {
    Node::Seq(Block { children, span })
}

fn par(children: Vec<Node>, span: Span) -> Node {
    Node::Par(Block { children, span })
}

/// Length of a node in seconds.
pub fn duration(n: &Node) -> f32 {
    match n {
        Node::Seq(b) => b.children.iter().map(duration).sum(),
        Node::Par(b) => b.children.iter().map(duration).fold(0.0, f32::max),
        Node::Action(a) => a.duration as f32,
    }
}

/// Scales every duration below `n` (and the look-back of returns) by `f`.
pub fn stretch(n: &mut Node, f: f32) {
    match n {
        Node::Seq(b) | Node::Par(b) => b.children.iter_mut().for_each(|c| stretch(c, f)),
        Node::Action(a) => {
            a.duration = seconds((a.duration * f64::from(f)) as f32);
            if let ActionKind::Reach(r) = &mut a.kind {
                if let Place::Earlier { seconds } = &mut r.place {
                    *seconds *= f;
                }
            }
        }
    }
}

/// A Par whose children all end together (HamNoSys: parallel movements take the time of
/// the longest).
fn par_stretched(mut children: Vec<Node>, span: Span) -> Node {
    let d = children.iter().map(duration).fold(0.0, f32::max);
    for c in &mut children {
        let cd = duration(c);
        if cd > 1e-4 && d > cd * 1.0001 {
            stretch(c, d / cd);
        }
    }
    par(children, span)
}

fn manner_factor(m: &Manner) -> f32 {
    let mut f = 1.0;
    if m.fast {
        f /= timing::FAST;
    }
    if m.slow {
        f *= timing::SLOW;
    }
    if m.tense {
        f *= timing::SLOW;
    }
    if let Some(s) = m.speed {
        f /= s.max(0.05);
    }
    f
}

fn hold(span: Span, d: f32) -> Node {
    action(None, ActionKind::Hold, d, span)
}

/// A "keep still" for one hand (its wrist), so the other hand's movement sets the time.
fn hand_hold(hand: Hand, span: Span, d: f32) -> Node {
    let j = JointId::from_name(&format!("{}wrist", hand.prefix()));
    action(j, ActionKind::Hold, d, span)
}

fn mirror_face(f: Option<Face>) -> Option<Face> {
    f.map(|f| match f {
        Face::Right => Face::Left,
        Face::Left => Face::Right,
        other => other,
    })
}

fn mirror_spot(s: &HandSpot) -> HandSpot {
    HandSpot {
        part: s.part,
        digits: s.digits,
        face: mirror_face(s.face),
        second: s.second.as_ref().map(|x| Box::new(mirror_spot(x))),
    }
}

fn mirror_point(p: &BodyPoint) -> BodyPoint {
    BodyPoint {
        location: p.location,
        side: p.side.map(BodySide::other),
        lateral: p.lateral.map(|l| match l {
            Lateral::At(s) => Lateral::At(s.other()),
            Lateral::Beside(s) => Lateral::Beside(s.other()),
            other => other,
        }),
    }
}

fn lateral(s: Option<BodySideSpec>) -> Option<Lateral> {
    s.map(|s| match s {
        BodySideSpec::At(x) => Lateral::At(x),
        BodySideSpec::Beside(x) => Lateral::Beside(x),
        BodySideSpec::Dorsal => Lateral::Behind,
        BodySideSpec::Front => Lateral::Front,
    })
}

/// A body point from a location and its side attribute: for a bilateral location a
/// left/right side picks that side's one (and `beside` moves outward from it).
fn body_point(location: Location, side: Option<BodySideSpec>) -> BodyPoint {
    if location.is_bilateral() {
        match side {
            Some(BodySideSpec::At(s)) => BodyPoint {
                location,
                side: Some(s),
                lateral: None,
            },
            Some(BodySideSpec::Beside(s)) => BodyPoint {
                location,
                side: Some(s),
                lateral: Some(Lateral::Beside(s)),
            },
            other => BodyPoint {
                location,
                side: None,
                lateral: lateral(other),
            },
        }
    } else {
        BodyPoint {
            location,
            side: None,
            lateral: lateral(side),
        }
    }
}

fn spot(h: &HandLoc) -> HandSpot {
    let (part, digits) = match h.spot {
        HandOrArm::Hand(p) => (
            p,
            if p.is_digit_part() && h.digits.is_empty() {
                Digits::one(2)
            } else {
                h.digits
            },
        ),
        HandOrArm::Arm(_) => (HandPart::WristBack, h.digits),
    };
    let second = h.second.as_ref().and_then(|(s, d, f)| match s {
        HandOrArm::Hand(p) => Some(Box::new(HandSpot {
            part: *p,
            digits: if p.is_digit_part() && d.is_empty() {
                Digits::one(2)
            } else {
                *d
            },
            face: *f,
            second: None,
        })),
        HandOrArm::Arm(_) => None,
    });
    HandSpot {
        part,
        digits,
        face: h.face,
        second,
    }
}

/// What a location posture asks of one hand.
#[derive(Clone, Debug)]
struct Goal {
    place: Place,
    proximity: Proximity,
    effector: Option<HandSpot>,
}

fn body_goal(b: &BodyLoc) -> Goal {
    let place = match b.location {
        None => Place::Neutral,
        Some(l) if l.is_arm() => Place::OtherArm {
            at: body_point(l, b.side),
        },
        Some(l) => Place::Body {
            at: body_point(l, b.side),
            second: b
                .second
                .as_ref()
                .and_then(|(l2, s2)| l2.or(b.location).map(|l2| body_point(l2, *s2))),
        },
    };
    Goal {
        place,
        proximity: b.contact.unwrap_or(Proximity::Default),
        effector: b.effector.as_ref().map(spot),
    }
}

fn hand_goal(h: &HandLoc) -> Goal {
    let place = match h.spot {
        HandOrArm::Arm(l) => Place::OtherArm {
            at: body_point(l, None),
        },
        HandOrArm::Hand(_) => Place::OtherHand { spot: spot(h) },
    };
    Goal {
        place,
        proximity: h.contact.unwrap_or(Proximity::Close),
        effector: h.effector.as_ref().map(|e| spot(e)),
    }
}

fn loc_goal(l: &Loc) -> Goal {
    match l {
        Loc::Body(b) => body_goal(b),
        Loc::Hand(h) => hand_goal(h),
    }
}

/// The other hand's goal in a symmetric sign.
fn mirror_goal(g: &Goal, st: &St) -> Goal {
    let place = match &g.place {
        Place::Body { at, second } => {
            let mut at = mirror_point(at);
            // Both hands at one midline place would collide: each keeps to its side.
            if !at.location.is_bilateral() && at.lateral.is_none() && second.is_none() {
                at.lateral = Some(Lateral::At(st.other()));
            }
            Place::Body {
                at,
                second: second.as_ref().map(mirror_point),
            }
        }
        Place::OtherArm { at } => Place::OtherArm {
            at: mirror_point(at),
        },
        other => other.clone(),
    };
    Goal {
        place,
        proximity: g.proximity,
        effector: g.effector.as_ref().map(mirror_spot),
    }
}

/// The dominant hand's goal in a symmetric sign keeps to its own side at a midline place.
fn own_side(g: &Goal, hand: Hand) -> Goal {
    let mut g = g.clone();
    if let Place::Body { at, second: None } = &mut g.place {
        if !at.location.is_bilateral() && at.lateral.is_none() {
            at.lateral = Some(Lateral::At(hand));
        }
    }
    g
}

fn reach(hand: Hand, g: &Goal, arc: Option<Arc>, halt: bool, d: f32, span: Span) -> Node {
    action(
        None,
        ActionKind::Reach(Box::new(Reach {
            hand,
            place: g.place.clone(),
            proximity: g.proximity,
            effector: g.effector.clone(),
            arc,
            halt,
        })),
        d,
        span,
    )
}

/// Applies the shape fields of a handconfig to a shape.
fn apply_shape(cur: &ShapeSpec, f: &ShapeFields, cfg: &HandConfig) -> ShapeSpec {
    let mut s = if let Some(base) = f.base {
        // A new base handshape: its modifiers are the ones written with it.
        let mut s = ShapeSpec::base(base);
        s.exempt = cfg.exempt.unwrap_or(Digits::NONE);
        s.opposed = cfg.opposed;
        s.contact_pair = cfg.contact_pair;
        s.successive = cfg.successive;
        s.thumb_enclosed = cfg.thumb_enclosed;
        s
    } else {
        let mut s = cur.clone();
        s.between = None;
        if let Some(e) = cfg.exempt {
            s.exempt = e;
        }
        if cfg.opposed.is_some() {
            s.opposed = cfg.opposed;
        }
        if cfg.contact_pair.is_some() {
            s.contact_pair = cfg.contact_pair;
        }
        s.successive |= cfg.successive;
        s.thumb_enclosed |= cfg.thumb_enclosed;
        s
    };
    if f.thumb.is_some() {
        s.thumb = f.thumb;
    }
    if f.main_bend.is_some() {
        s.main_bend = f.main_bend;
    }
    for (d, b) in f.bends.iter().enumerate() {
        if b.is_some() {
            s.bends[d] = *b;
        }
    }
    if f.cee_opening.is_some() {
        s.cee_opening = f.cee_opening;
    }
    if let Some(sp) = f.special {
        s.special = sp;
    }
    s
}

/// Applies a handconfig to a hand's state; returns whether the shape and the orientation
/// changed.
fn apply_config(h: &mut HandSt, cfg: &HandConfig) -> (bool, bool) {
    let mut shape_changed = false;
    if !cfg.shape.is_empty()
        || !cfg.second.is_empty()
        || cfg.exempt.is_some()
        || cfg.contact_pair.is_some()
        || cfg.thumb_enclosed
        || cfg.successive
        || cfg.opposed.is_some()
    {
        let mut s = apply_shape(&h.shape, &cfg.shape, cfg);
        if !cfg.second.is_empty() {
            // Between this shape and the second one (which shares what it does not say).
            let mut base_of_second = s.clone();
            base_of_second.between = None;
            let second = apply_shape(&base_of_second, &cfg.second, cfg);
            s.between = Some(Box::new(second));
        }
        h.shape = s;
        shape_changed = true;
    }
    let mut orient_changed = false;
    if let Some(e) = &cfg.extfidir {
        let mut v = e.v;
        if let Some(e2) = &cfg.second_extfidir {
            let m = v + e2.v;
            if m.length_squared() > 1e-4 {
                v = m.normalize();
            }
        }
        h.ext = v;
        orient_changed = true;
    }
    if let Some(p) = &cfg.palmor {
        let mut v = p.v;
        if let Some(p2) = &cfg.second_palmor {
            let m = v + p2.v;
            if m.length_squared() > 1e-4 {
                v = m.normalize();
            }
        }
        h.palm_letters = v;
        h.palm_abs = cfg.abs_palmor;
        orient_changed = true;
    }
    if orient_changed {
        let (f, p) = orientation(h.ext, h.palm_letters, h.palm_abs);
        h.finger = f;
        h.palm = p;
    }
    (shape_changed, orient_changed)
}

/// The goals a posture list sets, per hand.
#[derive(Default, Debug)]
struct PostureChanges {
    shape: [bool; 2],
    orient: [bool; 2],
    goal: [Option<Goal>; 2],
    pair: Option<(ConstellationSpec, bool)>,
    /// The hands the postures speak of.
    touched: [bool; 2],
}

fn apply_postures(
    postures: &[Posture],
    st: &mut St,
    who: Who,
    initial: bool,
    lw: &mut Lowerer,
) -> PostureChanges {
    let mut ch = PostureChanges::default();
    let dom = st.dom;
    let other = st.other();
    let both = who == Who::Both && st.both;
    let mirror_orient = |st: &mut St| {
        let (f, p) = (st.hand(dom).finger, st.hand(dom).palm);
        let sym = if st.sym.any() { st.sym } else { Sym::default() };
        let o = st.hand_mut(other);
        o.finger = sym.mirror(f);
        o.palm = sym.mirror(p);
        o.ext = o.finger;
    };
    for p in postures {
        match p {
            Posture::Hand(cfg) => {
                let target = if who == Who::Other { other } else { dom };
                let (s, o) = apply_config(st.hand_mut(target), cfg);
                ch.shape[target.index()] |= s;
                ch.orient[target.index()] |= o;
                ch.touched[target.index()] = true;
                if both {
                    if s {
                        let shape = st.hand(dom).shape.clone();
                        st.hand_mut(other).shape = shape;
                        ch.shape[other.index()] = true;
                    }
                    if o {
                        mirror_orient(st);
                        ch.orient[other.index()] = true;
                    }
                    ch.touched[other.index()] = true;
                }
            }
            Posture::SplitHand(a, b) => {
                for (h, cfg) in [(dom, a), (other, b)] {
                    let (s, o) = apply_config(st.hand_mut(h), cfg);
                    ch.shape[h.index()] |= s;
                    ch.orient[h.index()] |= o;
                    ch.touched[h.index()] = true;
                }
            }
            Posture::Loc(l) => {
                let g = loc_goal(l);
                let target = if who == Who::Other { other } else { dom };
                if both {
                    ch.goal[other.index()] = Some(mirror_goal(&g, st));
                    ch.goal[target.index()] = Some(own_side(&g, target));
                    ch.touched[other.index()] = true;
                } else {
                    ch.goal[target.index()] = Some(g);
                }
                ch.touched[target.index()] = true;
            }
            Posture::SplitLoc(a, b) => {
                ch.goal[dom.index()] = Some(loc_goal(a));
                ch.goal[other.index()] = Some(loc_goal(b));
                ch.touched = [true, true];
            }
            Posture::Constellation(c) => {
                ch.pair = Some((c.clone(), initial || (st.both && who == Who::Both)));
                ch.touched = [true, true];
            }
        }
    }
    let _ = lw;
    ch
}

/// Actions for the changes of a posture list, each taking `d` seconds.
fn posture_actions(
    ch: &PostureChanges,
    st: &mut St,
    arc: Option<Arc>,
    halt: bool,
    d: f32,
    span: Span,
) -> Vec<Node> {
    let mut out = Vec::new();
    // A contact written as a hand constellation in a one-handed sign, naming no hand
    // parts: the hand comes into contact with where it is placed.
    let lone = ch.pair.as_ref().is_some_and(|(c, _)| {
        c.dominant.is_none()
            && c.other.is_none()
            && c.at.is_none()
            && st.last_pair.is_none()
            && !st.both
            && !st.ever[st.other().index()]
            && st.last_goal[st.dom.index()].is_some()
    });
    for h in [st.dom, st.other()] {
        let i = h.index();
        if lone && h != st.dom && ch.goal[i].is_none() && !ch.shape[i] && !ch.orient[i] {
            continue;
        }
        if ch.shape[i] {
            out.push(action(
                None,
                ActionKind::HandShape(Box::new(HandShape {
                    hand: h,
                    shape: st.hand(h).shape.clone(),
                })),
                d,
                span,
            ));
        }
        if ch.orient[i] {
            let hs = st.hand(h);
            out.push(action(
                None,
                ActionKind::Orient(Box::new(Orient {
                    hand: h,
                    finger: hs.finger,
                    palm: hs.palm,
                })),
                d,
                span,
            ));
        }
        if let Some(g) = &ch.goal[i] {
            let a = if h == st.dom {
                arc
            } else {
                arc.map(|a| Arc {
                    toward: st.sym.mirror(a.toward),
                    size: a.size,
                })
            };
            out.push(reach(h, g, a, halt, d, span));
            st.last_goal[i] = Some(g.clone());
        }
        if ch.touched[i] && !(lone && h != st.dom) {
            st.active[i] = true;
            st.ever[i] = true;
        }
    }
    if let Some((c, both_move)) = &ch.pair {
        if lone {
            if let Some(g) = st.last_goal[st.dom.index()].clone() {
                let g = Goal {
                    proximity: c.contact.unwrap_or(Proximity::Touch),
                    ..g
                };
                out.push(reach(st.dom, &g, arc, halt, d, span));
                return out;
            }
        }
        let (dspot, ospot) = match (&c.dominant, &c.other) {
            (None, None) => st.last_pair.clone().unwrap_or((None, None)),
            (d, o) => (d.as_ref().map(spot), o.as_ref().map(spot)),
        };
        st.last_pair = Some((dspot.clone(), ospot.clone()));
        let place = c.at.as_ref().map(|b| {
            let g = body_goal(b);
            let (at, second) = match g.place {
                Place::Body { at, second } => (at, second),
                Place::OtherArm { at } => (at, None),
                _ => (
                    BodyPoint {
                        location: Location::Chest,
                        side: None,
                        lateral: None,
                    },
                    None,
                ),
            };
            (at, second, g.proximity)
        });
        out.push(action(
            None,
            ActionKind::Constellation(Box::new(Constellation {
                dominant: st.dom,
                dominant_spot: dspot,
                other_spot: ospot,
                proximity: c.contact.unwrap_or(Proximity::Touch),
                place,
                both_move: *both_move,
            })),
            d,
            span,
        ));
        st.active = [true, true];
        st.ever = [true, true];
    }
    out
}

/// The hands a step moves.
fn hands_of(who: Who, st: &St) -> Vec<(Hand, bool)> {
    // (hand, mirrored)
    match who {
        Who::Dominant => vec![(st.dom, false)],
        Who::Other => vec![(st.other(), false)],
        Who::Both => {
            let mut v = vec![(st.dom, false)];
            if st.both {
                v.push((st.other(), true));
            }
            v
        }
    }
}

fn straight(dir: Vec3, len: f32, arc: Option<Arc>, wave: Option<Wave>) -> PathKind {
    PathKind::Straight {
        direction: dir,
        length: len,
        arc,
        wave,
    }
}

fn arc_of(curve: &Option<(Dir, Size)>, dir: Vec3) -> Option<Arc> {
    curve.as_ref().and_then(|(c, s)| {
        let t = c.v - dir * c.v.dot(dir);
        (t.length() > 1e-3).then(|| Arc {
            toward: t.normalize(),
            size: pick(*s, sizes::ARC),
        })
    })
}

fn path_node(hand: Hand, kind: PathKind, phase: f32, halt: bool, d: f32, span: Span) -> Node {
    action(
        None,
        ActionKind::Path(Box::new(Path {
            hand,
            kind,
            phase,
            halt,
        })),
        d,
        span,
    )
}

fn mirror_kind(k: &PathKind, sym: &Sym) -> PathKind {
    let m = |v: Vec3| if sym.any() { sym.mirror(v) } else { v };
    // A mirror image turns a circle the other way round.
    let flips = sym.any() && ((sym.lr as u8 + sym.ud as u8 + sym.oi as u8) % 2 == 1);
    let stir_flips = !flips;
    match k {
        PathKind::Straight {
            direction,
            length,
            arc,
            wave,
        } => PathKind::Straight {
            direction: m(*direction),
            length: *length,
            arc: arc.map(|a| Arc {
                toward: m(a.toward),
                size: a.size,
            }),
            wave: *wave,
        },
        PathKind::Circle {
            axis,
            radius,
            start,
            sweep,
            ellipse,
            start_free,
        } => PathKind::Circle {
            axis: m(*axis),
            radius: *radius,
            start: m(*start),
            sweep: if flips { -*sweep } else { *sweep },
            ellipse: ellipse.map(|(e, r)| (m(e), r)),
            start_free: *start_free,
        },
        PathKind::Wrist {
            motion,
            amplitude,
            cycles,
        } => PathKind::Wrist {
            // A wrist motion is the hand's own (the other hand, a mirror image of this
            // one, making the same one mirrors it, as docs/sigml.md says): a mirror in
            // one plane keeps the stirring's sense, one in two planes, or none (the hands
            // parallel), turns it the other way round.
            motion: match (motion, stir_flips) {
                (WristMotion::StirCw, true) => WristMotion::StirCcw,
                (WristMotion::StirCcw, true) => WristMotion::StirCw,
                (m, _) => *m,
            },
            // Parallel hands (no symmetry) point their fingers and palms the same way and
            // their thumbs opposite ways, so to turn as this hand does in the room the
            // other twists and swings the other way round of its own (and nods, about the
            // thumb side, the same way).
            amplitude: match motion {
                WristMotion::Twisting | WristMotion::Swinging if !sym.any() => -*amplitude,
                _ => *amplitude,
            },
            cycles: *cycles,
        },
        other => other.clone(),
    }
}

/// Where a circle starts, as a unit vector from its centre perpendicular to the axis.
fn circle_start(axis: Vec3, start: &Option<Dir>) -> Vec3 {
    let project = |v: Vec3| {
        let p = v - axis * v.dot(axis);
        (p.length() > 0.2).then(|| p.normalize())
    };
    if let Some(s) = start {
        if let Some(p) = project(s.v) {
            return p;
        }
        // Clock positions of a horizontal circle: up is away from the body.
        let v = Vec3::new(s.v.x, 0.0, s.v.y);
        if let Some(p) = project(v) {
            return p;
        }
    }
    // Default: the hand starts at the bottom of a vertical circle, nearest the body on a
    // horizontal one.
    project(Vec3::NEG_Y)
        .or_else(|| project(Vec3::NEG_Z))
        .unwrap_or(Vec3::X)
}

fn signed_angle(a: Vec3, b: Vec3, axis: Vec3) -> f32 {
    a.cross(b).dot(axis).atan2(a.dot(b))
}

/// Whether a movement circles or moves the wrist back and forth (what "out of phase" puts
/// half a cycle apart), here or in a part of it.
fn cycles(m: &Motion) -> bool {
    match m {
        Motion::Circular { .. } | Motion::Wrist { .. } => true,
        Motion::Par { parts, .. } | Motion::Seq { parts, .. } => parts.iter().any(cycles),
        Motion::Repeat { motion, .. } | Motion::Target { motion, .. } => cycles(motion),
        Motion::Split {
            dominant, other, ..
        } => cycles(dominant) || cycles(other),
        _ => false,
    }
}

fn lower_motion(m: &Motion, who: Who, st: &mut St, lw: &mut Lowerer) -> Node {
    lw.work += 1;
    if lw.work > MAX_MOVEMENTS {
        if lw.work == MAX_MOVEMENTS + 1 {
            lw.errors.push(Diagnostic::error(
                m.span(),
                format!("the sign's movements, with their repetitions expanded, are more than {MAX_MOVEMENTS} (repetitions nested in repetitions multiply)"),
            ).with_kind("repetition"));
        }
        return hold(m.span(), 0.01);
    }
    match m {
        Motion::Directed {
            span,
            direction,
            second,
            size,
            curve,
            wave,
            manner,
            target,
        } => {
            let mut dir = direction.v;
            if let Some(s) = second {
                let mm = dir + s.v;
                if mm.length_squared() > 1e-4 {
                    dir = mm.normalize();
                }
            }
            let d = pick(*size, timing::DIRECTED) * manner_factor(manner) * st.time_scale;
            if !target.is_empty() {
                // As a `tgt_motion` around the movement: its manner applies once.
                return lower_target(
                    &Motion::Directed {
                        span: *span,
                        direction: direction.clone(),
                        second: second.clone(),
                        size: *size,
                        curve: curve.clone(),
                        wave: *wave,
                        manner: *manner,
                        target: Vec::new(),
                    },
                    target,
                    &Manner::default(),
                    *span,
                    who,
                    st,
                    lw,
                );
            }
            let len = pick(*size, sizes::STRAIGHT);
            let wave = wave.map(|(zig, s)| Wave {
                zigzag: zig,
                amplitude: pick(s, sizes::WAVE),
                cycles: sizes::WAVES,
            });
            let kind = straight(dir, len, arc_of(curve, dir), wave);
            let nodes: Vec<Node> = hands_of(who, st)
                .into_iter()
                .map(|(h, mirrored)| {
                    let mut k = if mirrored {
                        mirror_kind(&kind, &st.sym)
                    } else {
                        kind.clone()
                    };
                    if mirrored && st.sym.outofphase && !st.cycling_par {
                        if let PathKind::Straight { direction, .. } = &mut k {
                            *direction = -*direction;
                        }
                    }
                    path_node(h, k, 0.0, manner.halt, d, *span)
                })
                .collect();
            with_rest(par(nodes, *span), manner, *span)
        }
        Motion::Circular {
            span,
            axis,
            second,
            size,
            start,
            end,
            extra_turns,
            ellipse,
            manner,
            target,
        } => {
            let mut ax = axis.v;
            if let Some(s) = second {
                let mm = ax + s.v;
                if mm.length_squared() > 1e-4 {
                    ax = mm.normalize();
                }
            }
            let s0 = circle_start(ax, start);
            let mut sweep = std::f32::consts::TAU;
            if let Some(e) = end {
                let e0 = circle_start(ax, &Some(e.clone()));
                let mut a = signed_angle(s0, e0, ax);
                if a <= 1e-3 {
                    a += std::f32::consts::TAU;
                }
                sweep = a;
            }
            sweep += std::f32::consts::TAU * *extra_turns as f32;
            let el = ellipse.as_ref().and_then(|(d, s)| {
                let p = d.v - ax * d.v.dot(ax);
                (p.length() > 0.2).then(|| (p.normalize(), pick(*s, sizes::ELLIPSE)))
            });
            let kind = PathKind::Circle {
                axis: ax,
                radius: pick(*size, sizes::CIRCLE),
                start: s0,
                sweep,
                ellipse: el,
                start_free: start.is_none() && end.is_none(),
            };
            let d = (timing::CIRCLE * (sweep / std::f32::consts::TAU)).max(0.3)
                * manner_factor(manner)
                * st.time_scale;
            let mut nodes: Vec<Node> = hands_of(who, st)
                .into_iter()
                .map(|(h, mirrored)| {
                    let k = if mirrored {
                        mirror_kind(&kind, &st.sym)
                    } else {
                        kind.clone()
                    };
                    let phase = if mirrored && st.sym.outofphase {
                        0.5
                    } else {
                        0.0
                    };
                    path_node(h, k, phase, manner.halt, d, *span)
                })
                .collect();
            if !target.is_empty() {
                let mut ch = apply_postures(target, st, who, false, lw);
                ch.goal = [None, None];
                nodes.extend(posture_actions(&ch, st, None, false, d, *span));
            }
            with_rest(par(nodes, *span), manner, *span)
        }
        Motion::Wrist {
            span,
            motion,
            size,
            manner,
        } => {
            let d = timing::OSCILLATION * manner_factor(manner) * st.time_scale;
            let kind = PathKind::Wrist {
                motion: *motion,
                amplitude: pick(*size, sizes::WRIST),
                cycles: sizes::WRIST_CYCLES,
            };
            let nodes = hands_of(who, st)
                .into_iter()
                .map(|(h, mirrored)| {
                    let k = if mirrored {
                        mirror_kind(&kind, &st.sym)
                    } else {
                        kind.clone()
                    };
                    let phase = if mirrored && (st.sym.outofphase || manner.alternating) {
                        0.5 / sizes::WRIST_CYCLES
                    } else {
                        0.0
                    };
                    path_node(h, k, phase, manner.halt, d, *span)
                })
                .collect();
            with_rest(par(nodes, *span), manner, *span)
        }
        Motion::FingerPlay {
            span,
            digits,
            size: _,
            manner,
        } => {
            let d = timing::OSCILLATION * manner_factor(manner) * st.time_scale;
            let kind = PathKind::FingerPlay {
                digits: digits.unwrap_or(Digits::FINGERS),
                cycles: sizes::FINGER_CYCLES,
            };
            let nodes = hands_of(who, st)
                .into_iter()
                .map(|(h, _)| path_node(h, kind.clone(), 0.0, false, d, *span))
                .collect();
            with_rest(par(nodes, *span), manner, *span)
        }
        Motion::NoMotion { span } => {
            let d = timing::DIRECTED[1] * st.time_scale;
            let nodes = hands_of(who, st)
                .into_iter()
                .map(|(h, _)| hand_hold(h, *span, d))
                .collect();
            par(nodes, *span)
        }
        Motion::ChangePosture { span, manner } => {
            let d = timing::POSTURE * manner_factor(manner) * st.time_scale;
            let nodes = hands_of(who, st)
                .into_iter()
                .map(|(h, _)| hand_hold(h, *span, d))
                .collect();
            par(nodes, *span)
        }
        Motion::Par {
            span,
            parts,
            manner,
        } => {
            let was = st.cycling_par;
            st.cycling_par |= parts.iter().any(cycles);
            let mut children: Vec<Node> =
                parts.iter().map(|p| lower_motion(p, who, st, lw)).collect();
            st.cycling_par = was;
            // A movement made together with a `tgt_motion` that places the hand gives only
            // the manner and the time: the target says where the hand ends (a new location
            // cancels the running movement, as in a target's own movement).
            for i in 0..children.len() {
                if !matches!(parts[i], Motion::Target { .. }) {
                    continue;
                }
                let mut placed = [false; 2];
                placed_hands(&children[i], &mut placed);
                if placed.iter().any(|&p| p) {
                    for (j, c) in children.iter_mut().enumerate() {
                        if j != i && !matches!(parts[j], Motion::Target { .. }) {
                            strip_paths(c, placed);
                        }
                    }
                }
            }
            let mut n = par_stretched(children, *span);
            scale_manner(&mut n, manner);
            n
        }
        Motion::Seq {
            span,
            parts,
            manner,
            ..
        } => {
            let children: Vec<Node> = parts.iter().map(|p| lower_motion(p, who, st, lw)).collect();
            let mut n = seq(children, *span);
            scale_manner(&mut n, manner);
            n
        }
        Motion::Split {
            span,
            dominant,
            other,
            manner,
        } => {
            let a = lower_motion(dominant, Who::Dominant, st, lw);
            let b = lower_motion(other, Who::Other, st, lw);
            st.active = [true, true];
            st.ever = [true, true];
            let mut n = par_stretched(vec![a, b], *span);
            scale_manner(&mut n, manner);
            n
        }
        Motion::Repeat {
            span,
            motion,
            repetition,
            second,
            baseshift,
            manner,
        } => {
            if let (Some(r2), Who::Both, true) = (second, who, st.both) {
                if r2 != repetition {
                    let a = repeat(
                        motion,
                        *repetition,
                        baseshift,
                        *span,
                        Who::Dominant,
                        st,
                        lw,
                        manner,
                    );
                    let b = repeat(motion, *r2, baseshift, *span, Who::Other, st, lw, manner);
                    return par_stretched(vec![a, b], *span);
                }
            }
            repeat(motion, *repetition, baseshift, *span, who, st, lw, manner)
        }
        Motion::Target {
            span,
            motion,
            target,
            manner,
        } => lower_target(motion, target, manner, *span, who, st, lw),
    }
}

fn scale_manner(n: &mut Node, m: &Manner) {
    let f = manner_factor(m);
    if (f - 1.0).abs() > 1e-6 {
        stretch(n, f);
    }
}

fn with_rest(n: Node, m: &Manner, span: Span) -> Node {
    if m.rest {
        seq(vec![n, hold(span, timing::REST)], span)
    } else {
        n
    }
}

/// A return of the hands a step moves to where they were `seconds` ago.
fn back(who: Who, st: &St, seconds: f32, d: f32, span: Span) -> Node {
    let g = Goal {
        place: Place::Earlier { seconds },
        proximity: Proximity::Default,
        effector: None,
    };
    let nodes = hands_of(who, st)
        .into_iter()
        .map(|(h, _)| reach(h, &g, None, false, d, span))
        .collect();
    par(nodes, span)
}

#[allow(clippy::too_many_arguments)]
fn repeat(
    m: &Motion,
    rep: Repetition,
    baseshift: &Option<(Dir, Size)>,
    span: Span,
    who: Who,
    st: &mut St,
    lw: &mut Lowerer,
    manner: &Manner,
) -> Node {
    let once = |st: &mut St, lw: &mut Lowerer| lower_motion(m, who, st, lw);
    let first = once(st, lw);
    let md = duration(&first);
    let ret = timing::RETURN * st.time_scale;
    let shift = |st: &St| -> Option<Node> {
        baseshift.as_ref().map(|(d, s)| {
            let kind = straight(d.v, pick(*s, sizes::BASESHIFT), None, None);
            let nodes = hands_of(who, st)
                .into_iter()
                .map(|(h, mirrored)| {
                    path_node(
                        h,
                        if mirrored {
                            mirror_kind(&kind, &st.sym)
                        } else {
                            kind.clone()
                        },
                        0.0,
                        false,
                        timing::BASESHIFT * st.time_scale,
                        span,
                    )
                })
                .collect();
            par(nodes, span)
        })
    };
    let mut parts = vec![first];
    let executions = match rep {
        Repetition::FromStart | Repetition::Continue | Repetition::Reverse => 2,
        Repetition::FromStartSeveral | Repetition::ContinueSeveral | Repetition::ToFroTo => 3,
    };
    for k in 1..executions {
        match rep {
            Repetition::FromStart | Repetition::FromStartSeveral => {
                parts.push(back(who, st, md, ret, span));
                if let Some(s) = shift(st) {
                    parts.push(s);
                }
                parts.push(once(st, lw));
            }
            Repetition::Continue | Repetition::ContinueSeveral => {
                if let Some(s) = shift(st) {
                    parts.push(s);
                }
                parts.push(once(st, lw));
            }
            Repetition::Reverse | Repetition::ToFroTo => {
                if k % 2 == 1 {
                    // Back along the way it came, in the movement's own time.
                    parts.push(back(who, st, md, md, span));
                } else {
                    parts.push(once(st, lw));
                }
            }
        }
    }
    let mut n = seq(parts, span);
    scale_manner(&mut n, manner);
    n
}

/// Replaces the straight and circular paths of the hands in `placed` by holds of the same
/// time.
/// The hands a lowered node sends to a place (a reach that is not back to rest or to an
/// earlier place, or a constellation).
fn placed_hands(n: &Node, placed: &mut [bool; 2]) {
    match n {
        Node::Seq(b) | Node::Par(b) => b.children.iter().for_each(|c| placed_hands(c, placed)),
        Node::Action(a) => match &a.kind {
            ActionKind::Reach(r) if !matches!(r.place, Place::Rest | Place::Earlier { .. }) => {
                placed[r.hand.index()] = true;
            }
            ActionKind::Constellation(c) => {
                placed[c.dominant.index()] = true;
                if c.both_move {
                    placed[c.dominant.other().index()] = true;
                }
            }
            _ => {}
        },
    }
}

fn strip_paths(n: &mut Node, placed: [bool; 2]) {
    match n {
        Node::Seq(b) | Node::Par(b) => b.children.iter_mut().for_each(|c| strip_paths(c, placed)),
        Node::Action(a) => {
            if let ActionKind::Path(p) = &a.kind {
                if placed[p.hand.index()]
                    && matches!(p.kind, PathKind::Straight { .. } | PathKind::Circle { .. })
                {
                    *n = hand_hold(p.hand, a.span, a.duration as f32);
                }
            }
        }
    }
}

fn lower_target(
    motion: &Motion,
    target: &[Posture],
    manner: &Manner,
    span: Span,
    who: Who,
    st: &mut St,
    lw: &mut Lowerer,
) -> Node {
    let ch = apply_postures(target, st, who, false, lw);
    let moves_location = ch.goal.iter().any(Option::is_some) || ch.pair.is_some();
    let f = manner_factor(manner) * st.time_scale;
    match motion {
        // A straight movement to a target: the target says where, the movement how (its
        // arc) and how long.
        Motion::Directed {
            direction,
            curve,
            size,
            manner: mm,
            ..
        } if moves_location => {
            let d = pick(*size, timing::DIRECTED) * manner_factor(mm) * f;
            let arc = arc_of(curve, direction.v);
            let nodes = posture_actions(&ch, st, arc, mm.halt || manner.halt, d, span);
            par(nodes, span)
        }
        Motion::ChangePosture { manner: mm, .. } => {
            let d = timing::POSTURE * manner_factor(mm) * f;
            let mut nodes = posture_actions(&ch, st, None, manner.halt, d, span);
            if nodes.is_empty() {
                nodes.push(hold(span, d));
            }
            par(nodes, span)
        }
        other => {
            let mut path = lower_motion(other, who, st, lw);
            // Where the target places a hand, its straight and circular paths give only
            // the manner and the time: the target says where the hand ends.
            let mut placed = [false; 2];
            for h in [st.dom, st.other()] {
                placed[h.index()] = ch.goal[h.index()].is_some();
            }
            if let Some((_, both_move)) = &ch.pair {
                placed[st.dom.index()] = true;
                placed[st.other().index()] |= *both_move;
            }
            strip_paths(&mut path, placed);
            let d = duration(&path);
            let mut nodes =
                posture_actions(&ch, st, None, manner.halt, d.max(timing::POSTURE * f), span);
            if (f - 1.0).abs() > 1e-6 {
                stretch(&mut path, f);
                for n in &mut nodes {
                    stretch(n, f);
                }
            }
            nodes.push(path);
            par_stretched(nodes, span)
        }
    }
}

/// Lowers one `sign_manual` (a part of a compound when `parts` are nested).
fn lower_manual(m: &Manual, st: &mut St, first: bool, last: bool, lw: &mut Lowerer) -> Node {
    if !m.parts.is_empty() {
        let n = m.parts.len();
        let children: Vec<Node> = m
            .parts
            .iter()
            .enumerate()
            .map(|(i, p)| lower_manual(p, st, first && i == 0, last && i + 1 == n, lw))
            .collect();
        return seq(children, m.span);
    }
    let f = m.flags;
    st.dom = if f.nondominant && !f.both_hands {
        BodySide::Left
    } else {
        BodySide::Right
    };
    st.sym = Sym {
        lr: f.lr_symm,
        ud: f.ud_symm,
        oi: f.oi_symm,
        outofphase: f.outofphase,
    };
    st.both = f.both_hands;
    let holdover = f.holdover && !first;
    // The hands this part uses.
    let mut uses_other = f.both_hands;
    // Postures that involve the other hand (a constellation naming no hand parts and no
    // place, in an otherwise one-handed sign, is a contact with the body).  A location on
    // the other arm does too: the arm is held up in front of the body to be touched, as
    // the other hand is when the dominant one goes to it (BLOEDPRIKKEN's right hand went
    // across the belly to the left forearm hanging at the side, its forearm 9 cm inside).
    let mut scan = |p: &Posture| match p {
        Posture::SplitHand(..) | Posture::SplitLoc(..) | Posture::Loc(Loc::Hand(_)) => true,
        Posture::Loc(Loc::Body(b)) => b.location.is_some_and(|l| l.is_arm()),
        Posture::Constellation(c) => c.dominant.is_some() || c.other.is_some() || c.at.is_some(),
        _ => false,
    };
    let mut in_motions = false;
    fn any_split(m: &Motion, f: &mut dyn FnMut(&Posture) -> bool) -> bool {
        match m {
            Motion::Split { .. } => true,
            Motion::Par { parts, .. } | Motion::Seq { parts, .. } => {
                parts.iter().any(|p| any_split(p, f))
            }
            Motion::Repeat { motion, .. } => any_split(motion, f),
            Motion::Target { motion, target, .. } => {
                target.iter().any(&mut *f) || any_split(motion, f)
            }
            Motion::Directed { target, .. } | Motion::Circular { target, .. } => {
                target.iter().any(&mut *f)
            }
            _ => false,
        }
    }
    for mo in &m.motions {
        in_motions |= any_split(mo, &mut scan);
    }
    uses_other |= m.postures.iter().any(&mut scan) || in_motions;
    st.active = [false, false];
    st.active[st.dom.index()] = true;
    if uses_other {
        st.active[st.other().index()] = true;
    }

    let span = m.span;
    let mut ch = apply_postures(&m.postures, st, Who::Both, true, lw);
    // Hands without a written location go to neutral space (the other hand, when it only
    // holds still for the dominant one, goes there too).
    for h in [st.dom, st.other()] {
        let i = h.index();
        if st.active[i] && ch.goal[i].is_none() && ch.pair.is_none() && !(holdover && h != st.dom) {
            let needs = first || ch.shape[i] || ch.orient[i] || !st.ever[i];
            if needs {
                let g = Goal {
                    place: Place::Neutral,
                    proximity: Proximity::Default,
                    effector: None,
                };
                ch.goal[i] = Some(if uses_other { own_side(&g, h) } else { g });
            }
            ch.touched[i] = true;
        }
        if st.active[i] && !st.ever[i] {
            // A hand's first appearance brings its shape and orientation too.
            ch.shape[i] = true;
            ch.orient[i] = true;
            ch.touched[i] = true;
        }
    }
    if holdover {
        let o = st.other().index();
        ch.shape[o] = false;
        ch.orient[o] = false;
        ch.goal[o] = None;
    }
    let d = if first {
        timing::INTO
    } else {
        timing::INTO_NEXT
    } * st.time_scale;
    let into = posture_actions(&ch, st, None, false, d, span);
    let mut children = vec![par(into, span)];
    for mo in &m.motions {
        children.push(lower_motion(mo, Who::Both, st, lw));
    }
    if last {
        children.push(hold(span, timing::HOLD * st.time_scale));
        let rest = Goal {
            place: Place::Rest,
            proximity: Proximity::Default,
            effector: None,
        };
        let backs: Vec<Node> = [BodySide::Right, BodySide::Left]
            .into_iter()
            .filter(|h| st.ever[h.index()])
            .map(|h| reach(h, &rest, None, false, timing::BACK * st.time_scale, span))
            .collect();
        children.push(par(backs, span));
    } else {
        children.push(hold(span, timing::PART_HOLD * st.time_scale));
    }
    seq(children, span)
}

// ---------------------------------------------------------------------------------------
// Non-manuals

fn joint(name: &str) -> Option<JointId> {
    JointId::from_name(name)
}

fn turn_to(j: &str, q: Quat, d: f32, span: Span) -> Node {
    let (axis, angle) = q.to_axis_angle();
    let axis = if axis.is_finite() && axis.length_squared() > 0.5 {
        axis
    } else {
        Vec3::X
    };
    action(
        joint(j),
        ActionKind::Turn(Turn {
            axis,
            angle,
            mode: TurnMode::Absolute,
        }),
        d,
        span,
    )
}

fn trans(j: &str, v: Vec3, d: f32, span: Span) -> Node {
    action(joint(j), ActionKind::Trans { displacement: v }, d, span)
}

const DEG: f32 = std::f32::consts::PI / 180.0;

/// A held posture of some joints: rise, hold, release.
fn held(turns: &[(&str, Quat)], total: f32, span: Span) -> Node {
    let rise = timing::NM_RISE.min(total * 0.3);
    let hold_d = (total - 2.0 * rise).max(0.01);
    let on: Vec<Node> = turns
        .iter()
        .map(|(j, q)| turn_to(j, *q, rise, span))
        .collect();
    let off: Vec<Node> = turns
        .iter()
        .map(|(j, _)| turn_to(j, Quat::IDENTITY, rise, span))
        .collect();
    seq(
        vec![par(on, span), hold(span, hold_d), par(off, span)],
        span,
    )
}

/// A displacement held and released (brows).
fn held_trans(moves: &[(&str, Vec3)], total: f32, span: Span) -> Node {
    let rise = timing::NM_RISE.min(total * 0.3);
    let hold_d = (total - 2.0 * rise).max(0.01);
    let on: Vec<Node> = moves
        .iter()
        .map(|(j, v)| trans(j, *v, rise, span))
        .collect();
    let off: Vec<Node> = moves
        .iter()
        .map(|(j, v)| trans(j, -*v, rise, span))
        .collect();
    seq(
        vec![par(on, span), hold(span, hold_d), par(off, span)],
        span,
    )
}

/// An oscillation: the joints go to `q` and `-q` alternately, `times` times, then back.
fn oscillate(j: &str, q: Quat, times: usize, total: f32, span: Span) -> Node {
    let n = times * 2 + 1;
    let d = (total / n as f32).clamp(0.08, 0.3);
    let mut v = Vec::new();
    for k in 0..times * 2 {
        let target = if k % 2 == 0 { q } else { q.inverse() };
        v.push(turn_to(j, target, d, span));
    }
    v.push(turn_to(j, Quat::IDENTITY, d, span));
    seq(v, span)
}

fn nonmanual_item(it: &NonManualItem, total: f32, lw: &mut Lowerer) -> Option<Node> {
    let s = it.span;
    let amt = it.amount.unwrap_or(1.0).clamp(0.0, 3.0);
    let a = |deg: f32| deg * DEG * amt;
    let rx = |deg: f32| Quat::from_rotation_x(a(deg));
    let ry = |deg: f32| Quat::from_rotation_y(a(deg));
    let rz = |deg: f32| Quat::from_rotation_z(a(deg));
    let code = it.code.as_str();
    match it.kind {
        "head_movement" => Some(match code {
            "NO" => oscillate("skullbase", rx(12.0), 2, total, s),
            "SH" => oscillate("skullbase", ry(16.0), 3, total, s),
            "ND" => held(&[("skullbase", rx(14.0))], total.min(0.8), s),
            "NU" => held(&[("skullbase", rx(-12.0))], total.min(0.8), s),
            "SL" => held(&[("skullbase", ry(25.0))], total, s),
            "SR" => held(&[("skullbase", ry(-25.0))], total, s),
            "TL" => held(&[("skullbase", rz(-14.0))], total, s),
            "TR" => held(&[("skullbase", rz(14.0))], total, s),
            "NF" => held(&[("skullbase", rx(14.0))], total, s),
            "NB" => held(&[("skullbase", rx(-14.0))], total, s),
            "PF" => held(&[("vc4", rx(10.0)), ("skullbase", rx(-10.0))], total, s),
            "PB" => held(&[("vc4", rx(-8.0)), ("skullbase", rx(8.0))], total, s),
            _ => {
                lw.group("head-LI", s, "head movement `LI` (linked to the eye gaze) is not shown: the gaze has no target to follow");
                return None;
            }
        }),
        "shoulder_movement" => {
            let raise = |side: &str, deg: f32| {
                let sign = if side == "l" { 1.0 } else { -1.0 };
                (
                    if side == "l" {
                        "l_sternoclavicular"
                    } else {
                        "r_sternoclavicular"
                    },
                    rz(deg * sign),
                )
            };
            let hunch = |side: &str, deg: f32| {
                let sign = if side == "l" { -1.0 } else { 1.0 };
                (
                    if side == "l" {
                        "l_sternoclavicular"
                    } else {
                        "r_sternoclavicular"
                    },
                    ry(deg * sign),
                )
            };
            Some(match code {
                "UL" => held(&[raise("l", 14.0)], total, s),
                "UR" => held(&[raise("r", 14.0)], total, s),
                "UB" => held(&[raise("l", 14.0), raise("r", 14.0)], total, s),
                "HL" => held(&[hunch("l", 12.0)], total, s),
                "HR" => held(&[hunch("r", 12.0)], total, s),
                "HB" => held(&[hunch("l", 12.0), hunch("r", 12.0)], total, s),
                "SL" => held(&[raise("l", 16.0)], total.min(0.7), s),
                "SR" => held(&[raise("r", 16.0)], total.min(0.7), s),
                "SB" => held(&[raise("l", 16.0), raise("r", 16.0)], total.min(0.7), s),
                // Head codes written on the shoulder tier: shown as the head movement.
                "ND" | "NU" | "PB" | "PF" => {
                    lw.group(
                        "shoulder-head",
                        s,
                        "a head-movement code on a shoulder movement is shown as the head movement",
                    );
                    return nonmanual_item(
                        &NonManualItem {
                            kind: "head_movement",
                            ..it.clone()
                        },
                        total,
                        lw,
                    );
                }
                _ => return None,
            })
        }
        "body_movement" => Some(match code {
            "RL" => held(&[("vl1", ry(8.0)), ("vt6", ry(8.0))], total, s),
            "RR" => held(&[("vl1", ry(-8.0)), ("vt6", ry(-8.0))], total, s),
            "TL" => held(&[("vl1", rz(-5.0)), ("vt6", rz(-5.0))], total, s),
            "TR" => held(&[("vl1", rz(5.0)), ("vt6", rz(5.0))], total, s),
            "TF" => held(&[("vl1", rx(6.0)), ("vt6", rx(6.0))], total, s),
            "TB" => held(&[("vl1", rx(-5.0)), ("vt6", rx(-5.0))], total, s),
            "RD" => held(&[("vt6", rx(6.0)), ("vt1", rx(4.0))], total, s),
            "SI" => held(&[("vt6", rx(-4.0))], total, s),
            "HE" => held(&[("vt6", rx(-3.0)), ("vt1", rx(-3.0))], total.min(0.8), s),
            // Straight: upright, as the body already is.
            _ => return None,
        }),
        "eye_gaze" => {
            let (x, y) = match code {
                "UP" => (-14.0, 0.0),
                "DN" | "HD" | "HI" | "HC" => (16.0, 0.0),
                "LE" => (0.0, 20.0),
                "RI" => (0.0, -20.0),
                "LU" => (-10.0, 15.0),
                "LD" => (12.0, 15.0),
                "RU" => (-10.0, -15.0),
                "RD" => (12.0, -15.0),
                "RO" => (-16.0, 0.0),
                // At the addressee, far, unfocused: straight ahead.
                _ => return None,
            };
            let q = Quat::from_rotation_y(y * DEG * amt) * Quat::from_rotation_x(x * DEG * amt);
            Some(held(
                &[("l_eyeball_joint", q), ("r_eyeball_joint", q)],
                total,
                s,
            ))
        }
        "eye_lids" => {
            let (deg, l, r) = match code {
                "WB" => (-8.0, true, true),
                "WL" => (-8.0, true, false),
                "WR" => (-8.0, false, true),
                "SB" => (25.0, true, true),
                "SL" => (25.0, true, false),
                "SR" => (25.0, false, true),
                "CB" | "TB" => (55.0, true, true),
                "CL" | "TL" => (55.0, true, false),
                "CR" | "TR" => (55.0, false, true),
                _ => {
                    // BB: a blink.
                    let q = rx(55.0);
                    return Some(seq(
                        vec![
                            par(
                                vec![
                                    turn_to("l_eyelid_joint", q, 0.08, s),
                                    turn_to("r_eyelid_joint", q, 0.08, s),
                                ],
                                s,
                            ),
                            par(
                                vec![
                                    turn_to("l_eyelid_joint", Quat::IDENTITY, 0.1, s),
                                    turn_to("r_eyelid_joint", Quat::IDENTITY, 0.1, s),
                                ],
                                s,
                            ),
                        ],
                        s,
                    ));
                }
            };
            let q = rx(deg);
            let mut v = Vec::new();
            if l {
                v.push(("l_eyelid_joint", q));
            }
            if r {
                v.push(("r_eyelid_joint", q));
            }
            Some(held(&v, total, s))
        }
        "eye_brows" => {
            let up = Vec3::Y * 0.007 * amt;
            let down = Vec3::NEG_Y * 0.004 * amt;
            Some(match code {
                "RB" => held_trans(
                    &[("l_eyebrow_joint", up), ("r_eyebrow_joint", up)],
                    total,
                    s,
                ),
                "RL" => held_trans(&[("l_eyebrow_joint", up)], total, s),
                "RR" => held_trans(&[("r_eyebrow_joint", up)], total, s),
                "FU" => held_trans(
                    &[
                        ("l_eyebrow_joint", down + Vec3::NEG_X * 0.003 * amt),
                        ("r_eyebrow_joint", down + Vec3::X * 0.003 * amt),
                    ],
                    total,
                    s,
                ),
                _ => held_trans(
                    &[("l_eyebrow_joint", down), ("r_eyebrow_joint", down)],
                    total,
                    s,
                ),
            })
        }
        "mouth_picture" => {
            lw.group(
                "mouth_picture",
                s,
                "mouth pictures (mouthing) are not shown: H-Anim has no lip or tongue joints",
            );
            None
        }
        "mouth_gesture" => {
            lw.group(
                "mouth_gesture",
                s,
                "mouth gestures are not shown: H-Anim has no lip, cheek or tongue joints",
            );
            None
        }
        "nose" => {
            lw.group(
                "nose",
                s,
                "nose movements are not shown: H-Anim has no nose joints",
            );
            None
        }
        _ => {
            lw.group("extra", s, "extra non-manual movements are not shown");
            None
        }
    }
}

fn lower_nonmanual(tiers: &[Tier], total: f32, span: Span, lw: &mut Lowerer) -> Option<Node> {
    let mut out = Vec::new();
    for t in tiers {
        if t.steps.is_empty() {
            continue;
        }
        let each = (total / t.steps.len() as f32).max(0.2);
        let mut steps = Vec::new();
        for step in &t.steps {
            let items: Vec<Node> = step
                .iter()
                .filter_map(|i| {
                    let d = each / i.speed.unwrap_or(1.0).clamp(0.2, 5.0).max(1.0);
                    nonmanual_item(i, d.min(each), lw)
                })
                .collect();
            if items.is_empty() {
                steps.push(hold(t.span, each));
            } else {
                steps.push(par_stretched(items, t.span));
            }
        }
        out.push(seq(steps, t.span));
    }
    if out.is_empty() {
        None
    } else {
        Some(par(out, span))
    }
}

/// Lowers a sign.  Errors are pushed to the lowerer; `None` when the sign has nothing to
/// play.
pub fn lower_sign(sign: &GSign, lw: &mut Lowerer) -> Option<Node> {
    let span = sign.span;
    lw.work = 0;
    let time_scale = 1.0 / sign.speed.unwrap_or(1.0).clamp(0.05, 20.0);
    let mut st = St {
        dom: BodySide::Right,
        sym: Sym::default(),
        both: false,
        hands: [HandSt::new(BodySide::Right), HandSt::new(BodySide::Left)],
        active: [false, false],
        ever: [false, false],
        last_pair: None,
        last_goal: [None, None],
        time_scale,
        cycling_par: false,
    };
    let manual = sign
        .manual
        .as_ref()
        .map(|m| lower_manual(m, &mut st, true, true, lw));
    let total = manual.as_ref().map(duration).unwrap_or(1.0);
    if total > MAX_SIGN_SECONDS {
        lw.errors.push(
            Diagnostic::error(
                span,
                format!("the sign lasts {total:.0} s with its repetitions, more than {MAX_SIGN_SECONDS:.0} s (repetitions nested in repetitions multiply)"),
            )
            .with_kind("repetition"),
        );
        return None;
    }
    let nm = lower_nonmanual(
        &sign.nonmanual,
        (total - timing::BACK * time_scale).max(0.4),
        span,
        lw,
    );
    match (manual, nm) {
        (Some(m), Some(n)) => Some(par(vec![m, n], span)),
        (Some(m), None) => Some(m),
        (None, Some(n)) => Some(n),
        (None, None) => {
            lw.errors.push(Diagnostic::error(
                span,
                "the sign is empty: it has no <sign_manual> and no non-manual tier to play",
            ));
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kinds(n: &Node, out: &mut Vec<String>) {
        match n {
            Node::Seq(b) | Node::Par(b) => b.children.iter().for_each(|c| kinds(c, out)),
            Node::Action(a) => out.push(match &a.kind {
                ActionKind::Path(p) => format!("path {:?}", p.hand),
                ActionKind::Reach(r) => format!("reach {:?}", r.hand),
                k => format!("{k:?}")
                    .split([' ', '('])
                    .next()
                    .unwrap()
                    .to_string(),
            }),
        }
    }

    /// A one-part sign with `flags` on its `sign_manual`: a flat hand, fingers up and palm
    /// left, at the chest, then `manual`.
    fn parsed(flags: &str, manual: &str) -> crate::Score {
        let text = format!(
            "<sigml><hamgestural_sign gloss=\"T\"><sign_manual {flags}>\
             <handconfig handshape=\"flat\"/><handconfig extfidir=\"u\" palmor=\"l\"/>\
             <location_bodyarm location=\"chest\"/>{manual}</sign_manual></hamgestural_sign></sigml>"
        );
        crate::NotationParser::parse(&crate::sigml::Sigml, "t.sigml", &text).unwrap()
    }

    fn lowered(manual: &str) -> Vec<String> {
        let score = parsed("", manual);
        let mut out = Vec::new();
        for a in &score.libraries[0].actions {
            kinds(&a.body, &mut out);
        }
        out
    }

    #[test]
    fn a_movement_made_with_a_target_gives_only_its_manner() {
        // Alone, the movement is a path of the right hand.
        let alone = lowered("<directedmotion direction=\"u\"/>");
        assert!(alone.iter().any(|k| k == "path Right"), "{alone:?}");
        // Made together with a tgt_motion that places the hand, the target says where the
        // hand ends: no path; reaches to the chest, the chin and back to rest.
        let with = lowered(
            "<par_motion><directedmotion direction=\"u\"/><tgt_motion><changeposture/>\
             <location_bodyarm location=\"chin\" contact=\"touch\"/></tgt_motion></par_motion>",
        );
        assert!(!with.iter().any(|k| k.starts_with("path")), "{with:?}");
        assert_eq!(
            with.iter().filter(|k| *k == "reach Right").count(),
            3,
            "{with:?}"
        );
        // A target that places no hand (a change of handshape only) leaves the path.
        let shape = lowered(
            "<par_motion><directedmotion direction=\"u\"/><tgt_motion><changeposture/>\
             <handconfig handshape=\"fist\"/></tgt_motion></par_motion>",
        );
        assert!(shape.iter().any(|k| k == "path Right"), "{shape:?}");
    }

    /// The straight directions of each hand's paths in a both-hands, lr-symmetric,
    /// out-of-phase sign with `motion`.
    fn out_of_phase_straights(motion: &str) -> Vec<(Hand, Vec3)> {
        let score = parsed(
            "both_hands=\"true\" lr_symm=\"true\" outofphase=\"true\"",
            motion,
        );
        fn walk(n: &Node, out: &mut Vec<(Hand, Vec3)>) {
            match n {
                Node::Seq(b) | Node::Par(b) => b.children.iter().for_each(|c| walk(c, out)),
                Node::Action(a) => {
                    if let ActionKind::Path(p) = &a.kind {
                        if let PathKind::Straight { direction, .. } = &p.kind {
                            out.push((p.hand, *direction));
                        }
                    }
                }
            }
        }
        let mut out = Vec::new();
        for a in &score.libraries[0].actions {
            walk(&a.body, &mut out);
        }
        out
    }

    /// Out of phase, a straight movement alone goes the other way for the hand behind
    /// (the hands alternate); made together with a circle, which the phase puts half a turn
    /// apart, it goes the same way for both (GROEIEN's hands rise as they circle).
    #[test]
    fn out_of_phase_reverses_a_straight_move_only_without_a_cycle() {
        let alone = out_of_phase_straights("<directedmotion direction=\"u\"/>");
        assert_eq!(alone.len(), 2, "{alone:?}");
        assert!(alone[0].1.dot(alone[1].1) < -0.99, "{alone:?}");
        let with = out_of_phase_straights(
            "<par_motion><directedmotion direction=\"u\"/>\
             <circularmotion axis=\"r\"/></par_motion>",
        );
        assert_eq!(with.len(), 2, "{with:?}");
        assert!(with[0].1.dot(with[1].1) > 0.99, "{with:?}");
    }

    /// A one-handed sign placing the hand on the other arm raises that arm in front of
    /// the body (to neutral space, and back to rest at the end), as it does the other hand
    /// when the dominant one goes to it; a location on the body leaves it at rest.
    #[test]
    fn a_location_on_the_other_arm_brings_that_arm_up() {
        let on_arm = lowered(
            "<tgt_motion><changeposture/>\
             <location_bodyarm location=\"lowerarm\" contact=\"touch\"/></tgt_motion>",
        );
        assert_eq!(
            on_arm.iter().filter(|k| *k == "reach Left").count(),
            2,
            "{on_arm:?}"
        );
        let on_body = lowered(
            "<tgt_motion><changeposture/>\
             <location_bodyarm location=\"chin\" contact=\"touch\"/></tgt_motion>",
        );
        assert!(!on_body.iter().any(|k| k == "reach Left"), "{on_body:?}");
    }

    fn letters(s: &str) -> Vec3 {
        Dir::parse(s).unwrap().v
    }

    #[test]
    fn orientation_follows_hamnosys() {
        // Fingers out, palm down.
        let (f, p) = orientation(letters("o"), letters("d"), false);
        assert!(
            f.abs_diff_eq(Vec3::Z, 1e-5) && p.abs_diff_eq(Vec3::NEG_Y, 1e-5),
            "{f} {p}"
        );
        // Fingers out, palm left.
        let (_, p) = orientation(letters("o"), letters("l"), false);
        assert!(p.abs_diff_eq(Vec3::X, 1e-5), "{p}");
        // Fingers up, palm down: the palm faces away from the body.
        let (f, p) = orientation(letters("u"), letters("d"), false);
        assert!(
            f.abs_diff_eq(Vec3::Y, 1e-5) && p.abs_diff_eq(Vec3::Z, 1e-5),
            "{f} {p}"
        );
        // Fingers up, palm left.
        let (_, p) = orientation(letters("u"), letters("l"), false);
        assert!(p.abs_diff_eq(Vec3::X, 1e-5), "{p}");
        // Fingers left, palm down stays down.
        let (_, p) = orientation(letters("l"), letters("d"), false);
        assert!(p.abs_diff_eq(Vec3::NEG_Y, 1e-5), "{p}");
        // Absolute palm orientation.
        let (_, p) = orientation(letters("u"), letters("i"), true);
        assert!(p.abs_diff_eq(Vec3::NEG_Z, 1e-5), "{p}");
        // Always perpendicular unit vectors.
        for e in ["uo", "dl", "ir", "uol"] {
            for q in ["u", "dr", "l", "ul"] {
                let (f, p) = orientation(letters(e), letters(q), false);
                assert!(
                    (f.length() - 1.0).abs() < 1e-4
                        && (p.length() - 1.0).abs() < 1e-4
                        && f.dot(p).abs() < 1e-4
                );
            }
        }
    }
}
