//! The skin made a mirror image of itself across the midline (x = 0).
//!
//! The body's distance field and skeleton are symmetric, but meshing and simplification
//! are not: the simplifier collapses edges in cost order over the whole surface, so the
//! two sides come out with different triangles (before this pass, of 8,048 vertices only
//! 742 had a partner within 1 mm across the midline). A skin that is not its own mirror
//! image deforms differently on the two sides and gives the realiser's body volumes two
//! different shoulders, so a symmetric sign lands differently with each hand.
//!
//! So the signer's right half (x ≤ 0, the dominant hand's side) is kept, cut exactly
//! along the midline, and mirrored: vertices within [`SNAP`] of the midline move onto it
//! (so the cut leaves no slivers there), triangles crossing it are clipped, and the
//! vertices on it are shared by both halves, which keeps the surface closed.

use avatar::Influences;
use hanim::{Skeleton, Vec3};
use std::collections::HashMap;

/// Vertices nearer the midline than this are put on it.
pub const SNAP: f32 = 0.0015;

/// A mesh whose left half mirrors its right half.
pub struct Mirrored {
    pub positions: Vec<Vec3>,
    pub triangles: Vec<[u32; 3]>,
    pub mats: Vec<u8>,
    /// Each vertex's mirror image (itself on the midline).
    pub partner: Vec<u32>,
}

/// The right half of the mesh (x ≤ 0), cut along x = 0, and its mirror image.
pub fn mirror_right_half(positions: &[Vec3], triangles: &[[u32; 3]], mats: &[u8]) -> Mirrored {
    let pos: Vec<Vec3> = positions
        .iter()
        .map(|&p| {
            if p.x.abs() < SNAP {
                Vec3::new(0.0, p.y, p.z)
            } else {
                p
            }
        })
        .collect();
    let side = |v: u32| -> i8 {
        let x = pos[v as usize].x;
        if x < 0.0 {
            -1
        } else if x > 0.0 {
            1
        } else {
            0
        }
    };
    // The half's vertices: old index (or a cut edge) → new index.
    let mut out_pos: Vec<Vec3> = Vec::new();
    let mut kept: HashMap<u32, u32> = HashMap::new();
    let mut cuts: HashMap<(u32, u32), u32> = HashMap::new();
    let mut keep = |v: u32, out_pos: &mut Vec<Vec3>| -> u32 {
        *kept.entry(v).or_insert_with(|| {
            out_pos.push(pos[v as usize]);
            out_pos.len() as u32 - 1
        })
    };
    let mut half_tris: Vec<[u32; 3]> = Vec::new();
    let mut half_mats: Vec<u8> = Vec::new();
    for (t, tri) in triangles.iter().enumerate() {
        let s = tri.map(side);
        if s.iter().all(|&x| x >= 0) {
            // On the left, or lying in the midline (its mirror image would be itself).
            continue;
        }
        // The polygon left of the cut: the triangle's corners on the right or on the
        // midline, and where its edges cross the midline.
        let mut poly: Vec<u32> = Vec::with_capacity(4);
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            let (sa, sb) = (s[k], s[(k + 1) % 3]);
            if sa <= 0 {
                poly.push(keep(a, &mut out_pos));
            }
            if sa * sb < 0 {
                let key = (a.min(b), a.max(b));
                let c = *cuts.entry(key).or_insert_with(|| {
                    let (pa, pb) = (pos[a as usize], pos[b as usize]);
                    let u = pa.x / (pa.x - pb.x);
                    let mut p = pa + (pb - pa) * u;
                    p.x = 0.0;
                    out_pos.push(p);
                    out_pos.len() as u32 - 1
                });
                poly.push(c);
            }
        }
        // A triangle, or a quad cut along its shorter diagonal.
        match poly.len() {
            3 => {
                half_tris.push([poly[0], poly[1], poly[2]]);
                half_mats.push(mats[t]);
            }
            4 => {
                let d = |i: usize, j: usize| {
                    (out_pos[poly[i] as usize] - out_pos[poly[j] as usize]).length_squared()
                };
                let (a, b) = if d(0, 2) <= d(1, 3) {
                    ([0, 1, 2], [0, 2, 3])
                } else {
                    ([0, 1, 3], [1, 2, 3])
                };
                for q in [a, b] {
                    half_tris.push(q.map(|i| poly[i]));
                    half_mats.push(mats[t]);
                }
            }
            _ => unreachable!("a triangle cut by a plane has three or four corners"),
        }
    }
    // Mirror: vertices off the midline get a partner; triangles are mirrored and wound
    // the other way round so they still face out.
    let n = out_pos.len();
    let mut positions = out_pos;
    let mut partner: Vec<u32> = (0..n as u32).collect();
    for v in 0..n {
        let p = positions[v];
        if p.x != 0.0 {
            partner[v] = positions.len() as u32;
            positions.push(Vec3::new(-p.x, p.y, p.z));
        }
    }
    for v in 0..n {
        if partner[v] as usize != v {
            partner.push(v as u32);
        }
    }
    let mirrored: Vec<[u32; 3]> = half_tris
        .iter()
        .map(|t| t.map(|v| partner[v as usize]))
        .map(|[a, b, c]| [a, c, b])
        .collect();
    let mut tris = half_tris;
    tris.extend(mirrored);
    let mut mats = half_mats;
    mats.extend_from_within(..);
    Mirrored {
        positions,
        triangles: tris,
        mats,
        partner,
    }
}

/// Each joint's mirror image: `l_x` ↔ `r_x`, the midline joints themselves.
pub fn joint_mirror(skeleton: &Skeleton) -> Vec<u16> {
    (0..skeleton.len())
        .map(|i| {
            let name = skeleton.name(i);
            let other = if let Some(r) = name.strip_prefix("l_") {
                format!("r_{r}")
            } else if let Some(r) = name.strip_prefix("r_") {
                format!("l_{r}")
            } else {
                return i as u16;
            };
            skeleton.find(&other).unwrap_or(i) as u16
        })
        .collect()
}

/// Makes the weights as symmetric as the mesh: a left vertex takes its right partner's
/// weights on the mirrored joints, and a vertex on the midline the mean of its own and
/// their mirror image (the four largest kept).
pub fn mirror_weights(
    skeleton: &Skeleton,
    positions: &[Vec3],
    partner: &[u32],
    influences: &mut [Influences],
) {
    let mirror = joint_mirror(skeleton);
    let flip = |inf: &Influences| -> Influences {
        inf.map(|(j, w)| {
            if w > 0.0 {
                (mirror[j as usize], w)
            } else {
                (j, w)
            }
        })
    };
    for v in 0..positions.len() {
        let m = partner[v] as usize;
        if positions[v].x > 0.0 {
            influences[v] = flip(&influences[m]);
        } else if m == v {
            let mut list: Vec<(u16, f32)> = Vec::with_capacity(8);
            for (j, w) in influences[v].iter().chain(flip(&influences[v]).iter()) {
                if *w <= 0.0 {
                    continue;
                }
                match list.iter_mut().find(|e| e.0 == *j) {
                    Some(e) => e.1 += w * 0.5,
                    None => list.push((*j, w * 0.5)),
                }
            }
            // Largest first; a mirrored pair of equal weights stays together by index.
            list.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
            // A mirrored pair is kept or dropped together.
            let cut = if list.len() > 4 && list[3].1 == list[4].1 {
                3
            } else {
                4
            };
            list.truncate(cut);
            let sum: f32 = list.iter().map(|e| e.1).sum();
            let mut out = [(0u16, 0.0f32); 4];
            for (k, e) in list.into_iter().enumerate() {
                out[k] = (e.0, e.1 / sum);
            }
            influences[v] = out;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A closed octahedron off-centre across the midline: cut and mirrored, it stays
    /// closed, every vertex has its mirror, and the cut edge's vertex is shared.
    #[test]
    fn a_closed_surface_stays_closed_and_mirrored() {
        let c = Vec3::new(0.01, 0.0, 0.0);
        let p: Vec<Vec3> = [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z]
            .iter()
            .map(|&d| c + d * 0.05)
            .collect();
        let t = vec![
            [0, 2, 4],
            [2, 1, 4],
            [1, 3, 4],
            [3, 0, 4],
            [2, 0, 5],
            [1, 2, 5],
            [3, 1, 5],
            [0, 3, 5],
        ];
        let m = mirror_right_half(&p, &t, &[0; 8]);
        let mut edges: HashMap<(u32, u32), i32> = HashMap::new();
        for tri in &m.triangles {
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                *edges.entry((a.min(b), a.max(b))).or_default() += if a < b { 1 } else { -1 };
            }
        }
        assert!(edges.values().all(|&n| n == 0), "open edges: {edges:?}");
        for (v, &q) in m.partner.iter().enumerate() {
            let (a, b) = (m.positions[v], m.positions[q as usize]);
            assert_eq!(a, Vec3::new(-b.x, b.y, b.z));
            assert_eq!(m.partner[q as usize] as usize, v);
        }
        // The four equator vertices at y, −y, z, −z sit at x = 0.01: not within the snap,
        // so every face crosses the cut; the cut vertices lie on x = 0.
        assert!(m.positions.iter().any(|p| p.x == 0.0));
        assert!(m.positions.iter().all(|p| p.x.abs() <= 0.05 - 0.01 + 1e-6));
    }
}
