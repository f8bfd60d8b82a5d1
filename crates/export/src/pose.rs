//! The `.pose` file format of the sign-language-processing tools (pose-format, spec v0.1):
//! a header with components (name, point format `XYZC`, point names, limbs, colours) and a
//! body (frame rate, frame count and number of people, then every point's position for each
//! frame and person, then every point's confidence), little-endian; the layout is the one
//! the reference reader (PyPI `pose-format`, `PoseBody.read_v0_1`) reads.  Gebaar writes
//! three components — the body, the left hand and the right hand (wrist and finger joints)
//! — with the joints' world positions in metres and confidence 1 for every joint the
//! avatar has.  spec v0.1 stores the frame rate as a whole number: it is rounded.

use crate::Motion;
use hanim::{Affine3A, JointId, Side};

/// The component a joint belongs to: 0 body, 1 left hand, 2 right hand.
fn component_of(id: Option<JointId>) -> usize {
    let Some(id) = id else { return 0 };
    let n = id.name();
    // Wrist (radiocarpal), carpal, metacarpal and finger joints all name the carpus.
    let hand = n.contains("carp");
    match (hand, id.side()) {
        (true, Side::Left) => 1,
        (true, Side::Right) => 2,
        _ => 0,
    }
}

fn push_str(out: &mut Vec<u8>, s: &str) {
    out.extend_from_slice(&(s.len() as u16).to_le_bytes());
    out.extend_from_slice(s.as_bytes());
}

/// The `.pose` bytes of `motion`.  Fails when a count does not fit the format's 16 bits.
pub fn to_pose(motion: &Motion<'_>) -> Result<Vec<u8>, String> {
    let s = motion.skeleton;
    const NAMES: [&str; 3] = ["GEBAAR_BODY", "GEBAAR_LEFT_HAND", "GEBAAR_RIGHT_HAND"];
    let mut members: [Vec<usize>; 3] = Default::default();
    for (i, id) in s.joint_ids().iter().enumerate() {
        members[component_of(*id)].push(i);
    }
    // The wrist heads each hand and also stays in the body, so both can be drawn alone.
    for (c, side) in [(1, "l_radiocarpal"), (2, "r_radiocarpal")] {
        if let Some(w) = s.find(side) {
            members[c].retain(|&j| j != w);
            members[c].insert(0, w);
            if !members[0].contains(&w) {
                members[0].push(w);
            }
        }
    }
    if motion.frames.len() > u16::MAX as usize {
        return Err(format!(
            "{} frames: spec v0.1 holds at most 65535",
            motion.frames.len()
        ));
    }
    let fps = motion.fps.round().clamp(1.0, u16::MAX as f32) as u16;
    let mut out = Vec::new();
    out.extend_from_slice(&0.1f32.to_le_bytes());
    for d in [2000u16, 2000, 2000] {
        // Width, height, depth of the space: 2 m in millimetres.
        out.extend_from_slice(&d.to_le_bytes());
    }
    let comps: Vec<usize> = (0..3).filter(|&c| !members[c].is_empty()).collect();
    out.extend_from_slice(&(comps.len() as u16).to_le_bytes());
    for &c in &comps {
        push_str(&mut out, NAMES[c]);
        push_str(&mut out, "XYZC");
        let pts = &members[c];
        let limbs: Vec<(u16, u16)> = pts
            .iter()
            .enumerate()
            .filter_map(|(k, &j)| {
                let p = s.parent(j)?;
                let pk = pts.iter().position(|&x| x == p)?;
                Some((pk as u16, k as u16))
            })
            .collect();
        for n in [pts.len(), limbs.len(), limbs.len()] {
            out.extend_from_slice(&(n as u16).to_le_bytes());
        }
        for &j in pts {
            push_str(&mut out, s.name(j));
        }
        for (a, b) in &limbs {
            out.extend_from_slice(&a.to_le_bytes());
            out.extend_from_slice(&b.to_le_bytes());
        }
        let colour = [[200u16, 200, 200], [80, 160, 255], [255, 120, 80]][c];
        for _ in &limbs {
            for v in colour {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
    }
    out.extend_from_slice(&fps.to_le_bytes());
    out.extend_from_slice(&(motion.frames.len() as u16).to_le_bytes());
    out.extend_from_slice(&1u16.to_le_bytes()); // one person
    let mut world = vec![Affine3A::IDENTITY; s.len()];
    let order: Vec<usize> = comps
        .iter()
        .flat_map(|&c| members[c].iter().copied())
        .collect();
    for pose in &motion.frames {
        s.world_transforms(pose, &mut world);
        for &j in &order {
            for v in world[j].translation.to_array() {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
    }
    // Confidence follows all positions in v0.1's body layout (frames × people × points).
    for _ in &motion.frames {
        for _ in &order {
            out.extend_from_slice(&1.0f32.to_le_bytes());
        }
    }
    Ok(out)
}
