//! BVH: `HIERARCHY` from the skeleton (offsets from joint centres, in metres, H-Anim joint
//! names), `MOTION` with the root's position and every joint's rotation as Z, X, Y Euler
//! angles in degrees (the common ZXY channel order; R = Rz·Rx·Ry).  The root, and every
//! other joint the animation displaces (SignSTEP `trans`, e.g. eyebrows), carry position
//! channels too: their offset from the parent plus the displacement.

use crate::Motion;
use glam::EulerRot;
use hanim::Vec3;
use std::fmt::Write;

/// The BVH text of `motion`.
pub fn to_bvh(motion: &Motion<'_>) -> String {
    let s = motion.skeleton;
    let displaced: Vec<bool> = (0..s.len())
        .map(|j| {
            motion
                .frames
                .iter()
                .any(|p| p.translations[j] != Vec3::ZERO)
        })
        .collect();
    let mut out = String::new();
    out.push_str("HIERARCHY\n");
    let mut kids: Vec<Vec<usize>> = vec![Vec::new(); s.len()];
    let mut roots = Vec::new();
    for i in 0..s.len() {
        match s.parent(i) {
            Some(p) => kids[p].push(i),
            None => roots.push(i),
        }
    }
    // BVH has one root: extra roots hang from the first with their absolute offset.
    let root = roots.first().copied().unwrap_or(0);
    for &r in roots.iter().skip(1) {
        kids[root].push(r);
    }
    // The BVH offset of each joint: from its parent, the first root from the origin.
    let offs: Vec<Vec3> = (0..s.len())
        .map(|i| {
            if i == root {
                s.centres()[i]
            } else if s.parent(i).is_none() {
                s.centres()[i] - s.centres()[root]
            } else {
                s.offsets()[i]
            }
        })
        .collect();
    let ctx = Ctx {
        s,
        kids: &kids,
        offs: &offs,
        positioned: &(0..s.len())
            .map(|i| i == root || displaced[i])
            .collect::<Vec<_>>(),
        root,
    };
    // Channel order in the motion lines: depth-first, as the hierarchy is written.
    let mut order = Vec::with_capacity(s.len());
    write_joint(&ctx, &mut out, root, 0, &mut order);
    let _ = writeln!(
        out,
        "MOTION\nFrames: {}\nFrame Time: {:.8}",
        motion.frames.len(),
        1.0 / motion.fps
    );
    for pose in &motion.frames {
        let mut first = true;
        for &i in &order {
            let sep = if first { "" } else { " " };
            first = false;
            if ctx.positioned[i] {
                // Position channels replace the offset: the offset plus the move.
                let p = offs[i] + pose.translations[i];
                let _ = write!(out, "{sep}{:.6} {:.6} {:.6} ", p.x, p.y, p.z);
            } else {
                out.push_str(sep);
            }
            let (z, x, y) = pose.rotations[i].to_euler(EulerRot::ZXY);
            let _ = write!(
                out,
                "{:.6} {:.6} {:.6}",
                z.to_degrees(),
                x.to_degrees(),
                y.to_degrees()
            );
        }
        out.push('\n');
    }
    out
}

struct Ctx<'a> {
    s: &'a hanim::Skeleton,
    kids: &'a [Vec<usize>],
    offs: &'a [Vec3],
    positioned: &'a [bool],
    root: usize,
}

fn write_joint(c: &Ctx<'_>, out: &mut String, i: usize, depth: usize, order: &mut Vec<usize>) {
    let pad = "  ".repeat(depth);
    let off = c.offs[i];
    let name: String =
        c.s.name(i)
            .chars()
            .map(|ch| if ch.is_whitespace() { '_' } else { ch })
            .collect();
    let kind = if i == c.root { "ROOT" } else { "JOINT" };
    let _ = writeln!(out, "{pad}{kind} {name}\n{pad}{{");
    let _ = writeln!(out, "{pad}  OFFSET {:.6} {:.6} {:.6}", off.x, off.y, off.z);
    if c.positioned[i] {
        let _ = writeln!(
            out,
            "{pad}  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation"
        );
    } else {
        let _ = writeln!(out, "{pad}  CHANNELS 3 Zrotation Xrotation Yrotation");
    }
    order.push(i);
    if c.kids[i].is_empty() {
        // An end site a little beyond the joint, along its bone from the parent.
        let dir = if i == c.root {
            Vec3::Y
        } else {
            off.normalize_or(Vec3::NEG_Y)
        };
        let end = dir * 0.03;
        let _ = writeln!(
            out,
            "{pad}  End Site\n{pad}  {{\n{pad}    OFFSET {:.6} {:.6} {:.6}\n{pad}  }}",
            end.x, end.y, end.z
        );
    }
    for &k in &c.kids[i] {
        write_joint(c, out, k, depth + 1, order);
    }
    let _ = writeln!(out, "{pad}}}");
}

#[cfg(test)]
mod tests {
    use super::*;
    use hanim::{Quat, Skeleton};

    #[test]
    fn hierarchy_and_channels() {
        let s = Skeleton::canonical(1);
        let mut p = s.neutral_pose();
        p.rotations[s.find("l_elbow").unwrap()] = Quat::from_rotation_x(-0.5);
        let m = Motion {
            skeleton: &s,
            fps: 25.0,
            frames: vec![s.neutral_pose(), p],
        };
        let text = to_bvh(&m);
        assert!(text.starts_with(
            "HIERARCHY\nROOT humanoid_root\n{\n  OFFSET 0.000000 0.824000 0.027700\n"
        ));
        assert_eq!(text.matches("JOINT ").count(), s.len() - 1);
        assert!(text.contains("Frames: 2\nFrame Time: 0.04000000\n"));
        let motion = text.split("Frame Time: 0.04000000\n").nth(1).unwrap();
        let rows: Vec<Vec<f32>> = motion
            .lines()
            .map(|l| l.split(' ').map(|v| v.parse().unwrap()).collect())
            .collect();
        assert_eq!(rows[0].len(), 6 + 3 * (s.len() - 1));
        // The elbow's X rotation is -0.5 rad = -28.6479 degrees in frame 2.
        assert!(rows[1].iter().any(|v| (v + 28.647_89).abs() < 1e-3));
    }
}
