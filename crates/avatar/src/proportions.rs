//! Avatars of other proportions made from a given one: the arms (shoulder down, hands
//! included) scaled about the shoulders.  The SiGML realiser is tested on them (a sign
//! written once must make its contacts on long- and short-armed signers alike).

use crate::Avatar;
use hanim::{Skeleton, SkeletonBuilder, Vec3};

/// `avatar` with both arms scaled by `k` about their shoulder centres: the joint centres
/// below each shoulder, the meshes those joints carry, skin vertices in proportion to
/// their arm weights, and the sites on the arms and hands.  The rest is unchanged.
pub fn with_arms_scaled(avatar: &Avatar, k: f32) -> Avatar {
    let sk = &avatar.skeleton;
    // For each joint, the shoulder it hangs from (or none).
    let mut shoulder_of: Vec<Option<usize>> = vec![None; sk.len()];
    for j in 0..sk.len() {
        let name = sk.name(j);
        if name == "l_shoulder" || name == "r_shoulder" {
            shoulder_of[j] = Some(j);
        } else if let Some(p) = sk.parent(j) {
            shoulder_of[j] = shoulder_of[p];
        }
    }
    let c = sk.centres();
    let scaled = |j: usize, p: Vec3| -> Vec3 {
        match shoulder_of[j] {
            Some(s) => c[s] + (p - c[s]) * k,
            None => p,
        }
    };
    let mut b = SkeletonBuilder::new();
    for (j, &centre) in c.iter().enumerate() {
        // Names are unique and parents come first in the source skeleton.
        b.add(sk.name(j), sk.parent(j), scaled(j, centre))
            .expect("a valid skeleton stays valid");
    }
    let skeleton: Skeleton = b.build();
    let mut out = avatar.clone();
    for m in &mut out.meshes {
        for p in &mut m.positions {
            *p = scaled(m.joint, *p);
        }
    }
    for s in &mut out.skins {
        for (p, inf) in s.positions.iter_mut().zip(&s.influences) {
            let mut q = Vec3::ZERO;
            let mut total = 0.0;
            for &(j, w) in inf {
                if w > 0.0 && (j as usize) < sk.len() {
                    q += scaled(j as usize, *p) * w;
                    total += w;
                }
            }
            if total > 0.0 {
                *p = q / total;
            }
        }
    }
    for s in &mut out.sites {
        s.position = scaled(s.joint, s.position);
    }
    out.skeleton = skeleton;
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arms_grow_and_the_rest_stays() {
        let a = crate::default_avatar::default_avatar();
        let b = with_arms_scaled(&a, 1.2);
        let (sa, sb) = (&a.skeleton, &b.skeleton);
        let len = |s: &Skeleton, from: &str, to: &str| {
            (s.centres()[s.find(from).unwrap()] - s.centres()[s.find(to).unwrap()]).length()
        };
        let arm_a = len(sa, "r_shoulder", "r_wrist");
        let arm_b = len(sb, "r_shoulder", "r_wrist");
        assert!((arm_b / arm_a - 1.2).abs() < 1e-4);
        assert_eq!(
            len(sa, "skullbase", "sacroiliac"),
            len(sb, "skullbase", "sacroiliac")
        );
        assert_eq!(sa.len(), sb.len());
    }
}
