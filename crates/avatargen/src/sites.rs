//! The H-Anim feature points, on the skin where the H-Anim definition puts them.
//!
//! Each site the H-Anim tables give a default position is kept, on the joint of its
//! segment (its nearest LOA-3 ancestor).  Most are found by casting a ray at the body
//! from the direction an anthropometrist would take the landmark from (the nose bridge
//! from the front, the crown from above, the fingertips along the finger); the rest are
//! the default position carried over to this body by its joint and moved onto the skin.

use crate::body::{
    arm_side, centre, finger_layout, hand_dir, hand_point, model_point, model_turn, unmodel_point,
    Body, EYE_FORWARD,
};
use avatar::Site;
use hanim::tables::{JOINTS, SEGMENTS, SITES};
use hanim::{JointId, Skeleton, Vec3};

fn rule(body: &Body, name: &str) -> Option<Vec3> {
    let (side, base) = match name.strip_prefix("l_") {
        Some(b) => (0usize, b),
        None => match name.strip_prefix("r_") {
            Some(b) => (1, b),
            None => (2, name),
        },
    };
    let s = if side == 1 { -1.0f32 } else { 1.0 };
    let v = |x: f32, y: f32, z: f32| Vec3::new(x * s, y, z);
    let dir = |x: f32, y: f32, z: f32| Vec3::new(x * s, y, z).normalize();
    let cast = |from: Vec3, d: Vec3| body.cast(from, d);
    let proj = |p: Vec3| Some(body.project(p, None));
    // A joint's centre in the neutral pose (an arm's joints are turned out in the pose the
    // skin is modelled in: the rules on the arm turn with it, `arm_cast` and `arm_proj`).
    let j = |n: &str| {
        let full = if side == 2 {
            n.to_string()
        } else {
            format!("{}_{n}", if side == 0 { "l" } else { "r" })
        };
        centre(&full)
    };
    let arm = side.min(1);
    let arm_cast =
        |from: Vec3, d: Vec3| body.cast(model_point(arm, from), model_turn(arm, 1.0) * d);
    let arm_proj = |p: Vec3| Some(body.project(model_point(arm, p), None));
    let eye = body.sides[side.min(1)].eye;
    let digits = finger_layout();
    let tip = |k: usize| {
        let dg = &digits[k];
        let mut p = dg.base;
        for (d, l) in dg.dirs.iter().zip(&dg.lengths) {
            p += *d * *l;
        }
        let hs = side.min(1);
        let d = hand_dir(hs, *dg.dirs.last().unwrap());
        body.cast(hand_point(hs, p) + d * 0.03, -d)
    };
    match base {
        "skull_vertex" => cast(v(0.0, 2.0, -0.006), Vec3::NEG_Y),
        "sellion" => cast(v(0.0, eye.y + 0.002, 0.3), Vec3::NEG_Z),
        "infraorbitale" => cast(v(eye.x.abs(), eye.y - 0.0165, 0.3), Vec3::NEG_Z),
        "tragion" => proj(v(0.0745, 1.628, 0.024)),
        "gonion" => proj(v(0.060, 1.556, 0.008)),
        "supramenton" => cast(v(0.0, 1.543, 0.3), Vec3::NEG_Z),
        "cervicale" => cast(v(0.0, 1.515, -0.3), Vec3::Z),
        "suprasternale" => cast(v(0.0, 1.468, 0.3), Vec3::NEG_Z),
        "substernale" => cast(v(0.0, 1.30, 0.3), Vec3::NEG_Z),
        "clavicle" => cast(v(0.03, 1.478, 0.3), Vec3::NEG_Z),
        "acromion" => cast(v(j("shoulder").x.abs() + 0.012, 2.0, -0.035), Vec3::NEG_Y),
        "axilla_proximal" => proj(v(0.158, 1.345, 0.03)),
        "axilla_distal" => proj(v(0.158, 1.345, -0.09)),
        "spine_2_lower_back" => cast(v(0.0, 1.19, -0.3), Vec3::Z),
        "waist_preferred_posterior" => cast(v(0.0, 1.09, -0.3), Vec3::Z),
        "rib10" => cast(v(0.085, 1.195, 0.3), Vec3::NEG_Z),
        "thelion" => cast(v(0.092, 1.335, 0.3), Vec3::NEG_Z),
        "asis" => cast(v(0.092, 1.0, 0.3), Vec3::NEG_Z),
        "iliocristale" => cast(v(0.3, 1.05, 0.0), dir(-1.0, 0.0, 0.0)),
        "psis" => cast(v(0.075, 1.02, -0.3), Vec3::Z),
        "crotch" => cast(v(0.0, 0.4, 0.01), Vec3::Y),
        "femoral_lateral_epicondyle" => {
            let k = j("knee");
            cast(v(0.4, k.y, k.z), dir(-1.0, 0.0, 0.0))
        }
        "femoral_medial_epicondyle" => {
            let k = j("knee");
            proj(v(k.x.abs() - 0.05, k.y, k.z))
        }
        "knee_crease" => {
            let k = j("knee");
            cast(v(k.x.abs(), k.y, -0.3), Vec3::Z)
        }
        // The elbow's landmarks, found as on the arm hanging in the neutral pose: the
        // rays and points turned with the arm into the pose the skin is modelled in.
        "humeral_lateral_epicondyle" => {
            let e = j("elbow");
            arm_cast(v(0.5, e.y, e.z), dir(-1.0, 0.0, 0.0))
        }
        "humeral_medial_epicondyle" => {
            let e = j("elbow");
            arm_proj(v(e.x.abs() - 0.045, e.y, e.z))
        }
        "olecranon" => {
            let e = j("elbow");
            arm_cast(v(e.x.abs(), e.y - 0.01, -0.3), Vec3::Z)
        }
        "radiale" => {
            let e = j("elbow");
            arm_proj(v(e.x.abs() + 0.03, e.y - 0.012, e.z + 0.02))
        }
        "ulnar_styloid" => proj(hand_point(side.min(1), Vec3::new(0.003, -0.004, -0.030))),
        "radial_styloid" => proj(hand_point(side.min(1), Vec3::new(0.0, -0.004, 0.030))),
        "nuchale" => cast(v(0.0, 1.597, -0.3), Vec3::Z),
        "neck_base" => proj(v(0.062, 1.49, -0.03)),
        "navel" => cast(v(0.0, 1.097, 0.3), Vec3::NEG_Z),
        "dactylion" => tip(2),
        "glabella" => cast(v(0.0, eye.y + 0.017, 0.3), Vec3::NEG_Z),
        // The opening's outer corner (which stayed where it was when the eyeball moved
        // forward).
        "ectocanthus" => proj(v(
            eye.x.abs() + 0.0150,
            eye.y + 0.0012,
            eye.z - EYE_FORWARD + 0.006,
        )),
        "menton" => proj(v(0.0, 1.512, 0.070)),
        "opisthocranion" => cast(v(0.0, 1.672, -0.4), Vec3::Z),
        _ => {
            if let Some(k) = base.strip_prefix("carpal_distal_phalanx_") {
                let k: usize = k.parse().ok()?;
                return tip(k - 1);
            }
            if let Some(k) = base.strip_prefix("tarsal_distal_phalanx_") {
                let k: usize = k.parse().ok()?;
                let ball = j("metatarsophalangeal_2");
                let dx = [-0.022, -0.006, 0.008, 0.020, 0.030][k - 1];
                let dz = [0.0, 0.0, -0.006, -0.014, -0.024][k - 1];
                return cast(v(ball.x.abs() + dx, 0.018, 0.4 + dz), Vec3::NEG_Z)
                    .map(|p| p + Vec3::new(0.0, 0.0, dz));
            }
            None
        }
    }
}

/// A site found on the skin in the modelling pose, carried into the neutral pose by its
/// joint (the arms' turn undone about their shoulder).
fn neutral(skeleton: &Skeleton, joint: usize, p: Vec3) -> Vec3 {
    match arm_side(skeleton, joint) {
        Some(s) => unmodel_point(s, 1.0, p),
        None => p,
    }
}

/// Every H-Anim site with a default position, on the skin.
pub fn place(body: &Body, skeleton: &Skeleton) -> Vec<Site> {
    let mut out = Vec::new();
    for s in SITES.iter() {
        let (Some(p), Some(seg)) = (s.position, SEGMENTS.iter().find(|g| g.name == s.segment))
        else {
            continue;
        };
        let joint_name = JOINTS[seg.joint as usize].name;
        let mut id = JointId::from_name(joint_name);
        while let Some(j) = id {
            if skeleton.find(j.name()).is_some() {
                break;
            }
            id = j.parent();
        }
        let Some(joint) = id.and_then(|j| skeleton.find(j.name())) else {
            continue;
        };
        let position = rule(body, s.name).unwrap_or_else(|| {
            // The default position, carried by its joint.
            let jn = skeleton.name(joint);
            let def = JOINTS
                .iter()
                .find(|x| x.name == jn)
                .map(|x| Vec3::from(x.centre))
                .unwrap_or(Vec3::ZERO);
            let at = skeleton.centres()[joint] + (Vec3::from(p) - def);
            body.project(
                match arm_side(skeleton, joint) {
                    Some(s) => model_point(s, at),
                    None => at,
                },
                None,
            )
        });
        let position = neutral(skeleton, joint, position);
        out.push(Site {
            name: s.name.to_string(),
            joint,
            position,
        });
    }
    // Feature points H-Anim names without a default position that signing needs (the
    // forehead, the eye corners, the chin, the back of the head).
    for name in EXTRA {
        let s = SITES
            .iter()
            .find(|s| s.name == *name)
            .expect("an H-Anim site");
        let seg = SEGMENTS
            .iter()
            .find(|g| g.name == s.segment)
            .expect("its segment");
        let mut id = JointId::from_name(JOINTS[seg.joint as usize].name);
        while let Some(j) = id {
            if skeleton.find(j.name()).is_some() {
                break;
            }
            id = j.parent();
        }
        let joint = id.and_then(|j| skeleton.find(j.name())).expect("a joint");
        let position = neutral(
            skeleton,
            joint,
            rule(body, name).expect("a rule for every extra site"),
        );
        out.push(Site {
            name: name.to_string(),
            joint,
            position,
        });
    }
    out
}

/// Sites added to the H-Anim defaults.
pub const EXTRA: &[&str] = &[
    "glabella",
    "l_ectocanthus",
    "r_ectocanthus",
    "menton",
    "opisthocranion",
];
