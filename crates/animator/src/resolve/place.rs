//! Where a place of the notation is on this body, in a pose: body locations with their
//! side offsets and second locations, neutral space, proximity distances.  Distances are
//! fractions of the body's arm length (the constants below, documented in docs/sigml.md),
//! so they scale with the avatar.

use hanim::body::{Body, BodySite};
use hanim::{Affine3A, BodySide, Location, Quat, Vec3};
use notation::target::{BodyPoint, Lateral, Proximity};

/// Proximity gaps from the body, arm lengths: touch, close, no contact written (torso and
/// arms), no contact written (head), arm extended.
pub const TOUCH: f32 = 0.0;
pub const CLOSE: f32 = 0.2;
pub const DEFAULT_TORSO: f32 = 0.35;
pub const DEFAULT_HEAD: f32 = 0.15;
pub const ARM_EXTENDED: f32 = 0.7;
/// Gaps between the hands of a constellation (and a hand reaching the other hand).
pub const PAIR_CLOSE: f32 = 0.08;
pub const PAIR_DEFAULT: f32 = 0.15;
/// Side offsets: "at" and "beside", shoulder widths on the torso and arms, head widths on
/// the head.
pub const AT_TORSO: f32 = 0.25;
pub const BESIDE_TORSO: f32 = 0.6;
pub const AT_HEAD: f32 = 0.3;
pub const BESIDE_HEAD: f32 = 0.7;
/// Neutral space: this far along from chest to stomach, this many shoulder widths to the
/// hand's side, at the default distance.
pub const NEUTRAL_DOWN: f32 = 0.4;
pub const NEUTRAL_SIDE: f32 = 0.18;

/// A point with its outward direction (world) and the joint it moves with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spot {
    pub point: Vec3,
    /// The surface's outward normal there.
    pub normal: Vec3,
    /// The way a hand "close to" or "in front of" it is placed: forward from the body for
    /// most locations, outward from the ears and cheeks, up from the top of the head.
    pub away: Vec3,
    pub joint: usize,
    /// On the head (for default distances).
    pub head: bool,
}

/// The direction (body frame) a hand near `location` keeps its distance along.
pub fn away_from(location: Location, side: Option<BodySide>) -> Vec3 {
    let lat = Vec3::X * side.map_or(0.0, |s| s.sign());
    match location {
        Location::HeadTop => Vec3::Y,
        Location::UnderChin => Vec3::new(0.0, -0.6, 0.8).normalize(),
        Location::Ear | Location::Earlobe => (lat + Vec3::Z * 0.3).normalize_or(Vec3::Z),
        Location::Cheek => (lat + Vec3::Z).normalize_or(Vec3::Z),
        Location::ShoulderTop => (Vec3::Z + Vec3::Y * 0.5).normalize(),
        Location::UpperArm => (lat + Vec3::Z * 0.3).normalize_or(Vec3::Z),
        Location::Elbow => (Vec3::NEG_Z + lat * 0.3).normalize(),
        _ => Vec3::Z,
    }
}

pub fn gap(p: Proximity, head: bool, arm: f32) -> f32 {
    arm * match p {
        Proximity::Touch => TOUCH,
        Proximity::Close => CLOSE,
        Proximity::Default => {
            if head {
                DEFAULT_HEAD
            } else {
                DEFAULT_TORSO
            }
        }
        Proximity::ArmExtended => ARM_EXTENDED,
    }
}

pub fn pair_gap(p: Proximity, arm: f32) -> f32 {
    arm * match p {
        Proximity::Touch => 0.0,
        Proximity::Close => PAIR_CLOSE,
        Proximity::Default => PAIR_DEFAULT,
        Proximity::ArmExtended => ARM_EXTENDED * 0.5,
    }
}

fn torso_rot(body: &Body, world: &[Affine3A]) -> Quat {
    crate::resolve::rot_of(&world[body.torso_joint])
}

fn posed(body: &Body, world: &[Affine3A], s: &BodySite) -> Spot {
    Spot {
        point: body.posed(world, s.joint, s.position),
        normal: body
            .posed_dir(world, s.joint, s.normal)
            .normalize_or(Vec3::Z),
        away: body
            .posed_dir(world, body.torso_joint, away_from(s.location, s.side))
            .normalize_or(Vec3::Z),
        joint: s.joint,
        head: s.location.is_head(),
    }
}

/// A body point for `hand` (bilateral locations default to the hand's own side), posed.
pub fn body_point(body: &Body, world: &[Affine3A], p: &BodyPoint, hand: BodySide) -> Option<Spot> {
    let side = if p.location.is_bilateral() {
        Some(p.side.unwrap_or(hand))
    } else {
        None
    };
    let site = body.site(p.location, side)?;
    let mut s = posed(body, world, site);
    let m = &body.measures;
    let rot = torso_rot(body, world);
    let (at, beside) = if p.location.is_head() {
        (AT_HEAD * m.head_width, BESIDE_HEAD * m.head_width)
    } else {
        (AT_TORSO * m.shoulder_width, BESIDE_TORSO * m.shoulder_width)
    };
    match p.lateral {
        Some(Lateral::At(side)) if !p.location.is_bilateral() => {
            s.point += rot * (Vec3::X * side.sign() * at)
        }
        Some(Lateral::Beside(side)) => {
            let outward = rot * (Vec3::X * side.sign());
            let extra = if p.location.is_bilateral() {
                beside - at
            } else {
                beside
            };
            s.point += outward * extra;
            if p.location.is_head() || p.location.is_bilateral() {
                s.normal = (s.normal + outward).normalize();
                s.away = (s.away + outward).normalize();
            }
        }
        // The back (dorsal side) of an arm: where its sites are already, on the outside of
        // the upper arm and the forearm's back (taken through the arm's middle like the
        // torso's back, it lay 20 cm behind a forearm held across the chest, and JEUK's
        // hand reached in behind it).
        Some(Lateral::Behind) if p.location.is_arm() => {}
        Some(Lateral::Behind) => {
            // The back of the body part: through its middle to the other side.
            let fwd = rot * Vec3::Z;
            let depth = if p.location.is_head() {
                m.head_width * 1.2
            } else {
                m.shoulder_width * 0.55
            };
            s.point -= fwd * depth;
            s.normal = (s.normal - fwd * 2.0 * s.normal.dot(fwd)).normalize_or(-fwd);
            s.away = (s.away - fwd * 2.0 * s.away.dot(fwd)).normalize_or(-fwd);
        }
        Some(Lateral::Front) => s.point += s.normal * 0.04 * m.arm_length,
        _ => {}
    }
    Some(s)
}

/// A body place: one point, or half way between two.
pub fn body_place(
    body: &Body,
    world: &[Affine3A],
    at: &BodyPoint,
    second: Option<&BodyPoint>,
    hand: BodySide,
) -> Option<Spot> {
    let a = body_point(body, world, at, hand)?;
    match second.and_then(|b| body_point(body, world, b, hand)) {
        Some(b) => Some(Spot {
            // Halfway between two points of a convex surface is inside it: the midpoint is
            // moved out onto the body's surface.
            point: onto_surface(body, world, (a.point + b.point) * 0.5),
            normal: (a.normal + b.normal).normalize_or(a.normal),
            away: (a.away + b.away).normalize_or(a.away),
            joint: a.joint,
            head: a.head && b.head,
        }),
        None => Some(a),
    }
}

/// `p` moved out of the body's volumes (a few steps: the exit directions are local).
fn onto_surface(body: &Body, world: &[Affine3A], mut p: Vec3) -> Vec3 {
    let vols = body.volumes.posed(&body.skeleton, world);
    let rot = |j: usize| super::rot_of(&world[j]);
    for _ in 0..4 {
        match vols.depth_and_exit(rot, p) {
            Some((d, dir)) if d > 1e-4 && dir.length_squared() > 0.5 => p += dir * d,
            _ => break,
        }
    }
    p
}

/// Neutral signing space for `hand` (`centred`: on the midline), posed.
pub fn neutral(body: &Body, world: &[Affine3A], hand: BodySide, centred: bool) -> Spot {
    let rot = torso_rot(body, world);
    let m = &body.measures;
    let chest = body
        .site(Location::Chest, None)
        .map(|s| posed(body, world, s));
    let stomach = body
        .site(Location::Stomach, None)
        .map(|s| posed(body, world, s));
    let (p, j) = match (chest, stomach) {
        (Some(c), Some(s)) => (c.point.lerp(s.point, NEUTRAL_DOWN), c.joint),
        (Some(c), None) => (c.point, c.joint),
        _ => (
            Vec3::from(world[body.torso_joint].translation) + rot * Vec3::new(0.0, 0.0, 0.12),
            body.torso_joint,
        ),
    };
    let side = if centred {
        0.0
    } else {
        NEUTRAL_SIDE * m.shoulder_width * hand.sign()
    };
    Spot {
        point: p + rot * Vec3::new(side, 0.0, 0.0),
        normal: rot * Vec3::Z,
        away: rot * Vec3::Z,
        joint: j,
        head: false,
    }
}
