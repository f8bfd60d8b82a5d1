//! A format-free description of a humanoid body for the realiser of sign-language
//! notation: the skeleton, the body locations a notation names (chin, chest, …) found on
//! this body, each hand's joints, frame and touchable parts, its measures (arm length,
//! shoulder width, head and hand size) and rough volumes of head, neck and torso (so paths
//! can stay outside the body and tests can check they do).
//!
//! The avatar crate builds a `Body` from an avatar ([`Body::build`] with the file's own
//! sites and a [`SurfaceProbe`] on its meshes); without either, everything is derived from
//! the joint centres and the H-Anim default feature points.  All positions are in the
//! neutral pose, humanoid coordinates (metres, +x the humanoid's left, +y up, +z forward),
//! each attached to a skeleton joint: a point `p` attached to joint `j` is at
//! `world[j].transform_point3(p - centres[j])` in a posed skeleton.

mod build;
mod head_fit;
mod vocab;
mod volume;

pub use build::{BodyInput, ProbePart, SurfaceProbe};
pub use vocab::{BodySide, Digits, Face, HandPart, Location};
pub use volume::{PosedVolumes, RadialBall, RadialStack, Volume, VolumeBounds, Volumes, AROUND};

use crate::Skeleton;
use glam::{Affine3A, Vec3};

/// Where a site's position comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SiteSource {
    /// A Site node of the avatar file.
    File,
    /// The H-Anim default feature point, carried by its joint and scaled to the avatar.
    HanimDefault,
    /// Derived from other sites, joint centres and the avatar's surface.
    Derived,
}

impl SiteSource {
    /// The name used by `gebaar avatar sites --json`.
    pub fn as_str(self) -> &'static str {
        match self {
            SiteSource::File => "file",
            SiteSource::HanimDefault => "hanim-default",
            SiteSource::Derived => "derived",
        }
    }
}

/// A body location found on this body.
#[derive(Clone, Debug, PartialEq)]
pub struct BodySite {
    pub location: Location,
    /// `None` on the midline; the side for bilateral locations (ears, cheeks, arms, …).
    pub side: Option<BodySide>,
    /// Skeleton joint it moves with.
    pub joint: usize,
    /// Neutral-pose position, on the body's surface where the surface is known.
    pub position: Vec3,
    /// Outward unit direction: a hand "close to" the site is this way from it.
    pub normal: Vec3,
    pub source: SiteSource,
    /// The H-Anim sites or joints it was found from.
    pub from: String,
}

/// The joints of one arm, shoulder girdle to wrist.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmChain {
    pub clavicle: Option<usize>,
    pub shoulder: usize,
    pub elbow: usize,
    pub wrist: usize,
}

/// One digit of a hand (1 thumb … 5 little finger).
#[derive(Clone, Debug, PartialEq)]
pub struct DigitChain {
    /// Its joints from the wrist outward (the H-Anim ones the skeleton has; for fingers
    /// carpometacarpal, metacarpophalangeal, proximal and distal interphalangeal; for the
    /// thumb carpometacarpal, metacarpophalangeal, interphalangeal).
    pub joints: Vec<usize>,
    /// Neutral joint centres of `joints`, then the tip.
    pub points: Vec<Vec3>,
    /// Half the digit's thickness.
    pub radius: f32,
}

/// The neutral-pose axes of a hand.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HandFrame {
    /// From the wrist toward the fingers (unit).
    pub finger: Vec3,
    /// Out of the palm (unit, perpendicular to `finger`).
    pub palm: Vec3,
    /// Toward the thumb edge (unit; `finger`, `palm`, `radial` are orthonormal).
    pub radial: Vec3,
}

/// A touchable part of a hand, found on this body.
#[derive(Clone, Debug, PartialEq)]
pub struct HandSite {
    pub part: HandPart,
    /// 1–5 for digit parts, 0 for whole-hand parts.
    pub digit: u8,
    /// The face; `None` is the part's default face.
    pub face: Option<Face>,
    pub joint: usize,
    pub position: Vec3,
    pub normal: Vec3,
}

/// One hand with its arm.
#[derive(Clone, Debug, PartialEq)]
pub struct Hand {
    pub side: BodySide,
    pub chain: ArmChain,
    /// Digits 1–5 (index 0 is the thumb).
    pub digits: [DigitChain; 5],
    pub frame: HandFrame,
    pub sites: Vec<HandSite>,
    /// Wrist to the tip of the middle finger.
    pub length: f32,
    /// Across the knuckles.
    pub width: f32,
    /// Whether the skeleton has finger joints (handshapes can be shown).
    pub has_fingers: bool,
}

impl Hand {
    /// A part of this hand; `digit` is ignored for whole-hand parts, `face` `None` gives
    /// the part's usual face.
    pub fn site(&self, part: HandPart, digit: u8, face: Option<Face>) -> Option<&HandSite> {
        let digit = if part.is_digit_part() { digit } else { 0 };
        self.sites
            .iter()
            .find(|s| s.part == part && s.digit == digit && s.face == face)
            .or_else(|| {
                self.sites
                    .iter()
                    .find(|s| s.part == part && s.digit == digit && s.face.is_none())
            })
    }

    /// Points on the hand and forearm used for collision checks: `(joint, neutral point)`.
    pub fn collision_points(&self) -> Vec<(usize, Vec3)> {
        let mut out = Vec::new();
        for s in &self.sites {
            let keep = match s.part {
                HandPart::Tip | HandPart::Nail | HandPart::Pad => s.face.is_none(),
                HandPart::MidJoint | HandPart::Base => {
                    matches!(s.face, Some(Face::Dorsal) | Some(Face::Palmar))
                }
                HandPart::Palm
                | HandPart::HandBack
                | HandPart::ThumbSide
                | HandPart::PinkySide
                | HandPart::WristBack
                | HandPart::WristPulse => true,
                HandPart::ThumbBall => false,
            };
            if keep {
                out.push((s.joint, s.position));
            }
        }
        out
    }

    /// Unit vector of a face of this hand in its neutral frame.
    pub fn face_dir(&self, face: Face) -> Vec3 {
        let f = &self.frame;
        match face {
            Face::Palmar => f.palm,
            Face::Dorsal => -f.palm,
            // Palm down: on the right hand the right edge is the little-finger edge.
            Face::Right => match self.side {
                BodySide::Right => -f.radial,
                BodySide::Left => f.radial,
            },
            Face::Left => match self.side {
                BodySide::Right => f.radial,
                BodySide::Left => -f.radial,
            },
        }
    }
}

/// Sizes of this body, metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measures {
    /// Upper arm plus forearm (mean of both arms): the unit of movement sizes and
    /// proximities.
    pub arm_length: f32,
    pub upper_arm: f32,
    pub forearm: f32,
    /// Between the shoulder joints.
    pub shoulder_width: f32,
    /// Top of the head to the chin.
    pub head_height: f32,
    /// Between the ears.
    pub head_width: f32,
    pub hand_length: f32,
    /// Top of the head above the lowest joint (roughly the standing height).
    pub stature: f32,
}

/// The body the realiser works on.
#[derive(Clone, Debug)]
pub struct Body {
    pub skeleton: Skeleton,
    pub sites: Vec<BodySite>,
    /// Right hand at index 0, left hand at index 1 ([`BodySide::index`]).
    pub hands: [Hand; 2],
    pub measures: Measures,
    pub volumes: Volumes,
    /// The joint the signing space moves with (the upper torso).
    pub torso_joint: usize,
    /// The joint the head moves with.
    pub head_joint: usize,
}

impl Body {
    /// A body location: the midline site, or for bilateral locations the one on `side`
    /// (falling back to the other side's mirror image when only one exists).
    pub fn site(&self, location: Location, side: Option<BodySide>) -> Option<&BodySite> {
        if location.is_bilateral() {
            let side = side.unwrap_or(BodySide::Right);
            self.sites
                .iter()
                .find(|s| s.location == location && s.side == Some(side))
        } else {
            self.sites
                .iter()
                .find(|s| s.location == location && s.side.is_none())
        }
    }

    pub fn hand(&self, side: BodySide) -> &Hand {
        &self.hands[side.index()]
    }

    /// A neutral-pose point attached to `joint`, in the pose whose joint transforms are
    /// `world`.
    #[inline]
    pub fn posed(&self, world: &[Affine3A], joint: usize, neutral: Vec3) -> Vec3 {
        let c = self.skeleton.centres()[joint];
        world[joint].transform_point3(neutral - c)
    }

    /// A neutral-pose direction carried by `joint` in the pose `world`.
    #[inline]
    pub fn posed_dir(&self, world: &[Affine3A], joint: usize, neutral: Vec3) -> Vec3 {
        world[joint].transform_vector3(neutral)
    }

    /// How deep the world point `p` is inside the head, neck or torso in the pose `world`
    /// (metres; zero or less when outside).
    pub fn penetration(&self, world: &[Affine3A], p: Vec3) -> f32 {
        self.volumes.depth(&self.skeleton, world, p)
    }

    /// Every site, midline and bilateral, in a stable order (for listings).
    pub fn sites_sorted(&self) -> Vec<&BodySite> {
        let mut v: Vec<&BodySite> = self.sites.iter().collect();
        v.sort_by_key(|s| (s.location, s.side));
        v
    }
}
