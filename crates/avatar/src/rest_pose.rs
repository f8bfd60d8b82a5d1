//! Bringing a T- or A-pose avatar (or one whose arms stand out from the body) to the
//! H-Anim neutral pose.
//!
//! H-Anim's neutral pose stands with the arms hanging at the sides, the palms facing the
//! thighs and the fingers straight; scripts are written against it.  Most glTF humanoids
//! and every VRM model are bound in a T- or A-pose instead, where the same script would
//! mean something else.  When an avatar's upper arms are more than
//! [`MIN_ARM_ANGLE`] from vertical, [`normalise`] turns the shoulders so the upper arms
//! hang down (a few degrees out from the body), straightens the elbows and wrists, turns
//! each forearm so the palm faces the thigh, straightens bent fingers, and makes the
//! result the avatar's new neutral geometry: joint centres, meshes, skins and sites all
//! move, and joint frames stay aligned with the humanoid's axes.

use crate::model::{Avatar, RestPose};
use diag::Diagnostic;
use hanim::{Affine3A, Mat4, Quat, SkeletonBuilder, Vec3};

/// Upper arms closer to vertical than this count as hanging down already.  The avatars
/// that stand with their arms down are within 6° of vertical (the default avatar 5.2°,
/// JinLOA4 3.9°, the H-Anim LOA-3 figure 5.6°, joe 3.3°, nancy 5.0°).  The H-Anim 1.1 dork
/// figure holds its upper arms 20° out with the forearms hanging straight down (its
/// elbows bent 20° sideways): left so (at 25°, the bound until 2026-12-25), half of every
/// elbow flexion fell on the elbow's twist and sideways axes, whose limits held the hand a
/// hand's length short of the face (its touch contacts' p95 7.2 cm; 1.6 cm normalised).
pub const MIN_ARM_ANGLE: f32 = 15.0;
/// The hanging arm's angle out from the body, degrees.
const ABDUCTION: f32 = 4.0;

fn arc(from: Vec3, to: Vec3) -> Quat {
    match (from.try_normalize(), to.try_normalize()) {
        (Some(a), Some(b)) => Quat::from_rotation_arc(a, b),
        _ => Quat::IDENTITY,
    }
}

/// The angle (degrees) of each upper arm from hanging straight down, when the avatar has
/// the joints: (left, right).
pub fn arm_angles(a: &Avatar) -> (Option<f32>, Option<f32>) {
    let s = &a.skeleton;
    let angle = |side: &str| {
        let sh = s.find(&format!("{side}_shoulder"))?;
        let el = s.find(&format!("{side}_elbow"))?;
        let d = (s.centres()[el] - s.centres()[sh]).try_normalize()?;
        Some(d.dot(Vec3::NEG_Y).clamp(-1.0, 1.0).acos().to_degrees())
    };
    (angle("l"), angle("r"))
}

/// Brings the avatar to the neutral pose if its arms are raised; says whether it did.
pub fn normalise(a: &mut Avatar) -> bool {
    let (l, r) = arm_angles(a);
    let raised = |x: Option<f32>| x.is_some_and(|d| d > MIN_ARM_ANGLE);
    if !raised(l) && !raised(r) {
        return false;
    }
    let s = a.skeleton.clone();
    let n = s.len();
    let c = s.centres().to_vec();
    let find = |name: &str| s.find(name);
    let mut world_rot = vec![Quat::IDENTITY; n];
    let mut local = vec![Quat::IDENTITY; n];
    // World rotation of a joint's parent under the rotations chosen so far.
    let parent_rot =
        |world_rot: &[Quat], j: usize| s.parent(j).map_or(Quat::IDENTITY, |p| world_rot[p]);
    for side in ["l", "r"] {
        let sign = if side == "l" { 1.0 } else { -1.0 };
        let j = |name: &str| find(&format!("{side}_{name}"));
        let (Some(sh), Some(el)) = (j("shoulder"), j("elbow")) else {
            continue;
        };
        let down = Vec3::new(
            sign * ABDUCTION.to_radians().sin(),
            -ABDUCTION.to_radians().cos(),
            0.0,
        );
        // Shoulder: the upper arm down.
        let q = arc(c[el] - c[sh], down);
        let pr = parent_rot(&world_rot, sh);
        world_rot[sh] = q * pr;
        local[sh] = pr.inverse() * world_rot[sh];
        // Propagate to every descendant until it gets its own rotation.
        let wrist = j("radiocarpal");
        // Elbow: the forearm in line with the upper arm.
        if let Some(wr) = wrist {
            let pr = world_rot[sh];
            let fore = pr * (c[wr] - c[el]);
            let q = arc(fore, down);
            world_rot[el] = q * pr;
            local[el] = pr.inverse() * world_rot[el];
            // Wrist: the hand in line with the forearm, then the palm toward the thigh
            // (a turn of the forearm about its own axis, at the elbow).
            let mcp = |k: u8| j(&format!("metacarpophalangeal_{k}"));
            if let (Some(i2), Some(m3), Some(p5)) = (mcp(2), mcp(3), mcp(5)) {
                let pw = world_rot[el];
                let hand = pw * (c[m3] - c[wr]);
                let q_hand = arc(hand, down);
                let hw = q_hand * pw;
                // Palm normal: for the left hand (mid − wrist) × (index − little).
                let across = hw * (c[i2] - c[p5]);
                let along = hw * (c[m3] - c[wr]);
                let palm = if side == "l" {
                    along.cross(across)
                } else {
                    across.cross(along)
                };
                let want = Vec3::new(-sign, 0.0, 0.0);
                let flat = |v: Vec3| (v - down * v.dot(down)).normalize_or_zero();
                let (pf, wf) = (flat(palm), flat(want));
                if pf != Vec3::ZERO {
                    let ang = pf.cross(wf).dot(down).atan2(pf.dot(wf));
                    let twist = Quat::from_axis_angle(down, ang);
                    world_rot[el] = twist * world_rot[el];
                    local[el] = world_rot[sh].inverse() * world_rot[el];
                }
                let pw = world_rot[el];
                let hand = pw * (c[m3] - c[wr]);
                world_rot[wr] = arc(hand, down) * pw;
                local[wr] = pw.inverse() * world_rot[wr];
            }
        }
    }
    // Fingers: each proximal and distal phalanx in line with the one before it.
    for side in ["l", "r"] {
        for k in 2..=5u8 {
            let chain = [
                format!("{side}_metacarpophalangeal_{k}"),
                format!("{side}_carpal_proximal_interphalangeal_{k}"),
                format!("{side}_carpal_distal_interphalangeal_{k}"),
            ];
            let ids: Vec<usize> = chain.iter().filter_map(|nm| find(nm)).collect();
            if ids.len() != 3 {
                continue;
            }
            // World rotations down the hand so far.
            for w in 1..3 {
                let (prev, joint) = (ids[w - 1], ids[w]);
                let child = (0..n).find(|&x| s.parent(x) == Some(joint));
                let Some(child) = child else { break };
                let pr = world_of(&s, &local, prev);
                let before = pr * (c[joint] - c[prev]);
                let seg = pr * (c[child] - c[joint]);
                let q = arc(seg, before);
                // Only real bends (small ones are the hand's own shape).
                if q.angle_between(Quat::IDENTITY) > 10f32.to_radians() {
                    local[joint] = pr.inverse() * q * pr;
                }
            }
        }
    }
    // Pose the geometry.
    let mut pose = s.neutral_pose();
    pose.rotations.copy_from_slice(&local);
    let mut world = vec![Affine3A::IDENTITY; n];
    s.world_transforms(&pose, &mut world);
    let m: Vec<Mat4> = world
        .iter()
        .zip(&c)
        .map(|(w, cj)| Mat4::from(*w) * Mat4::from_translation(-*cj))
        .collect();
    for mesh in &mut a.meshes {
        let t = m.get(mesh.joint).copied().unwrap_or(Mat4::IDENTITY);
        for p in &mut mesh.positions {
            *p = t.transform_point3(*p);
        }
        for v in &mut mesh.normals {
            *v = t.transform_vector3(*v).normalize_or_zero();
        }
    }
    for skin in &mut a.skins {
        for ((p, v), inf) in skin
            .positions
            .iter_mut()
            .zip(&mut skin.normals)
            .zip(&skin.influences)
        {
            let mut t = Mat4::ZERO;
            for &(j, w) in inf {
                if w > 0.0 {
                    t += m.get(j as usize).copied().unwrap_or(Mat4::IDENTITY) * w;
                }
            }
            *p = t.transform_point3(*p);
            *v = t.transform_vector3(*v).normalize_or_zero();
        }
    }
    for site in &mut a.sites {
        let t = m.get(site.joint).copied().unwrap_or(Mat4::IDENTITY);
        site.position = t.transform_point3(site.position);
    }
    let mut b = SkeletonBuilder::new();
    for (j, w) in world.iter().enumerate() {
        let centre = w.transform_point3(Vec3::ZERO);
        b.add(s.name(j), s.parent(j), centre)
            .expect("the same names and parents");
    }
    a.skeleton = b.build();
    a.rest_pose = RestPose::Normalised;
    let fmt = |x: Option<f32>| x.map_or("—".to_string(), |d| format!("{d:.0}°"));
    a.warnings.push(Diagnostic::warning(
        None,
        format!(
            "the avatar is bound with its arms raised (upper arms {} and {} from vertical, left and right): it was brought to the H-Anim neutral pose (arms down, palms toward the thighs, fingers straight), so that scripts mean the same on it as on any avatar",
            fmt(l),
            fmt(r)
        ),
    ));
    true
}

/// World rotation of joint `j` from local rotations.
fn world_of(s: &hanim::Skeleton, local: &[Quat], j: usize) -> Quat {
    let mut q = local[j];
    let mut p = s.parent(j);
    while let Some(x) = p {
        q = local[x] * q;
        p = s.parent(x);
    }
    q
}
