//! Skin weights.
//!
//! A vertex takes its weights from the shapes near it: each shape within a few blend
//! widths of the nearest counts `exp(−Δd / τ)` toward its joint, with τ a third of the
//! nearest shape's thickness (so weights change over a short distance on a finger and a
//! long one on the trunk).  Then rules for the face: below the lips' meeting line the jaw
//! takes the skin (sharply at the lips, gradually over the cheeks and under the chin), and
//! the skin of the brows follows the brow joints.  Weights are smoothed over the mesh
//! (except at the mouth) and the four largest kept.

use crate::body::{Body, PartId};
use crate::face::brow_line;
use crate::sdf::smoothstep;
use avatar::Influences;
use hanim::{Skeleton, Vec3};

/// A brow's line on the skin: points, normals, half widths.
type BrowLine = Vec<(Vec3, Vec3, f32)>;

fn add(list: &mut Vec<(u16, f32)>, j: u16, w: f32) {
    if let Some(e) = list.iter_mut().find(|e| e.0 == j) {
        e.1 += w;
    } else {
        list.push((j, w));
    }
}

fn normalise(list: &mut Vec<(u16, f32)>) {
    list.retain(|e| e.1 > 1e-4);
    let s: f32 = list.iter().map(|e| e.1).sum();
    for e in list.iter_mut() {
        e.1 /= s;
    }
}

/// How much the jaw takes the skin at `p` (0..1).
pub fn jaw_weight(body: &Body, p: Vec3) -> f32 {
    let (sy, half, _) = body.stomion;
    if p.z < -0.02 || p.y > 1.64 || p.y < 1.44 {
        return 0.0;
    }
    let ax = p.x.abs();
    // The line the jaw's skin starts below: the lips' meeting line, rising beyond the
    // mouth corners toward the jaw joint in front of the ear.
    let bow = sy - 0.0012 * (p.x / half).min(1.0).powi(2);
    let line = if ax <= half {
        bow
    } else {
        bow + (ax - half) * 0.8
    };
    let width = if ax <= half - 0.002 {
        0.0007
    } else {
        0.0007 + (ax - (half - 0.002)) * 0.6
    };
    let mut w = smoothstep(line + width, line - width, p.y);
    // Fading toward the ear and down the throat.
    w *= smoothstep(-0.02, 0.03, p.z);
    w *= smoothstep(1.47, 1.525, p.y).max(if p.z > 0.05 { 1.0 } else { 0.0 });
    w
}

pub fn weights(
    body: &Body,
    skeleton: &Skeleton,
    positions: &[Vec3],
    triangles: &[[u32; 3]],
) -> Vec<Influences> {
    let n = positions.len();
    let jaw = skeleton.find("temporomandibular").unwrap() as u16;
    let skull = skeleton.find("skullbase").unwrap() as u16;
    let brows: Vec<(u16, BrowLine)> = ["l_eyebrow_joint", "r_eyebrow_joint"]
        .iter()
        .enumerate()
        .map(|(s, j)| (skeleton.find(j).unwrap() as u16, brow_line(body, s)))
        .collect();
    let parts = body.part_of();
    let mut w: Vec<Vec<(u16, f32)>> = Vec::with_capacity(n);
    let mut fixed = vec![false; n];
    let mut homes = Vec::with_capacity(n);
    for (vi, &p) in positions.iter().enumerate() {
        let ds: Vec<f32> = (0..body.prims.len())
            .map(|i| body.prims[i].shape.distance(p))
            .collect();
        let (imin, dmin) =
            ds.iter().enumerate().fold(
                (0, f32::INFINITY),
                |b, (i, &d)| if d < b.1 { (i, d) } else { b },
            );
        let tau = (body.prims[imin].shape.radius() * 0.33).clamp(0.002, 0.02);
        let mut list = Vec::new();
        let home = parts[imin];
        homes.push(home);
        for (i, &d) in ds.iter().enumerate() {
            let dd = d - dmin;
            if dd < 5.0 * tau {
                let share = body.shares(home, parts[i], p);
                if share > 0.0 {
                    add(
                        &mut list,
                        body.prims[i].joint as u16,
                        share * (-dd / tau).exp(),
                    );
                }
            }
        }
        normalise(&mut list);
        // The face.
        let jw = jaw_weight(body, p);
        if jw > 0.0 {
            let head: f32 = list
                .iter()
                .filter(|e| e.0 == jaw || e.0 == skull)
                .map(|e| e.1)
                .sum();
            if head > 0.5 {
                list.retain(|e| e.0 != jaw && e.0 != skull);
                add(&mut list, jaw, head * jw);
                add(&mut list, skull, head * (1.0 - jw));
                if p.x.abs() < body.stomion.1 + 0.004 && (p.y - body.stomion.0).abs() < 0.01 {
                    fixed[vi] = true;
                }
            }
        } else if list.iter().any(|e| e.0 == jaw) && p.y > body.stomion.0 - 0.002 {
            // Above the lips the jaw has no hold (the upper lip and the cheeks stay).
            let jv: f32 = list.iter().filter(|e| e.0 == jaw).map(|e| e.1).sum();
            list.retain(|e| e.0 != jaw);
            add(&mut list, skull, jv);
        }
        for (bj, line) in &brows {
            let d = line
                .iter()
                .map(|(c, _, _)| (p - *c).length())
                .fold(f32::INFINITY, f32::min);
            if d < 0.02 {
                let b = smoothstep(0.016, 0.005, d);
                let head: f32 = list.iter().filter(|e| e.0 == skull).map(|e| e.1).sum();
                if b > 0.0 && head > 0.0 {
                    list.retain(|e| e.0 != skull);
                    add(&mut list, *bj, head * b);
                    add(&mut list, skull, head * (1.0 - b));
                }
            }
        }
        normalise(&mut list);
        w.push(list);
    }
    // Smoothing over the mesh's edges.
    let mut nb: Vec<Vec<u32>> = vec![Vec::new(); n];
    for t in triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            nb[a as usize].push(b);
            nb[b as usize].push(a);
        }
    }
    for l in &mut nb {
        l.sort_unstable();
        l.dedup();
    }
    for _ in 0..2 {
        let mut next = w.clone();
        for v in 0..n {
            if fixed[v] || nb[v].is_empty() {
                continue;
            }
            let mut list: Vec<(u16, f32)> = w[v].iter().map(|e| (e.0, e.1 * 0.5)).collect();
            let share = 0.5 / nb[v].len() as f32;
            for &u in &nb[v] {
                // Only from vertices of a part that blends with this one here.
                let from = if body.shares(homes[v], homes[u as usize], positions[v]) > 0.0 {
                    &w[u as usize]
                } else {
                    &w[v]
                };
                for e in from {
                    add(&mut list, e.0, e.1 * share);
                }
            }
            normalise(&mut list);
            next[v] = list;
        }
        w = next;
    }
    for side in 0..body.sides.len() {
        armpit(body, side, positions, &homes, &nb, &mut w);
    }
    w.into_iter()
        .map(|mut list| {
            list.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
            list.truncate(4);
            normalise(&mut list);
            let mut out = [(0u16, 0.0f32); 4];
            for (k, e) in list.into_iter().enumerate() {
                out[k] = e;
            }
            out
        })
        .collect()
}

/// How far (over the skin) from the armpit's crease its skin blends the trunk's and the
/// arm's weights.
const ARMPIT_BAND: f32 = 0.05;

/// The armpit of `side`.  Below the shoulder the arm's surface meets the trunk's in a
/// crease (the arm hangs against the chest's side) where the shapes' weights would change
/// from one vertex to the next: raising the arm then drags the trunk's side out in a
/// jagged flap.  Here the weights of the skin within [`ARMPIT_BAND`] of the crease, on
/// both sides, are made harmonic (each the mean of its neighbours), with the band's edges
/// held: the trunk's weights at the far edge on the trunk, the arm's at the far edge on
/// the arm, half and half at the crease, so the skin under a raised arm stretches evenly.
/// Only skin that the crease connects is touched: the arm's inside, lower down where it
/// hangs clear of the trunk, is another surface and keeps its own weights.
fn armpit(
    body: &Body,
    side: usize,
    positions: &[Vec3],
    homes: &[PartId],
    nb: &[Vec<u32>],
    w: &mut [Vec<(u16, f32)>],
) {
    let sy = body.sides[side].shoulder_y;
    let arm = PartId::Arm(side as u8);
    // Sides: 0 is the left (+x), 1 the right.
    let out = if side == 0 { 1.0 } else { -1.0 };
    let zone = |v: usize| {
        let p = positions[v];
        (homes[v] == PartId::Core || homes[v] == arm)
            && p.y < sy + 0.03
            && p.y > sy - 0.35
            && p.x * out > 0.05
    };
    // Distances over the skin from the crease (edges between the trunk's and the arm's
    // vertices), Dijkstra's way, up to the band.
    let n = positions.len();
    let mut dist = vec![f32::INFINITY; n];
    let mut heap = std::collections::BinaryHeap::new();
    for v in 0..n {
        if !zone(v) {
            continue;
        }
        for &u in &nb[v] {
            let u = u as usize;
            if zone(u) && homes[u] != homes[v] {
                // The crease runs between them: each is half the edge from it.
                let d = 0.5 * (positions[u] - positions[v]).length();
                if d < dist[v] {
                    dist[v] = d;
                    heap.push(Near(d, v));
                }
            }
        }
    }
    while let Some(Near(d, v)) = heap.pop() {
        if d > dist[v] {
            continue;
        }
        for &u in &nb[v] {
            let u = u as usize;
            // Across the crease only at the crease itself (set above).
            if !zone(u) || homes[u] != homes[v] {
                continue;
            }
            let du = d + (positions[u] - positions[v]).length();
            if du < dist[u] && du < ARMPIT_BAND {
                dist[u] = du;
                heap.push(Near(du, u));
            }
        }
    }
    let band: Vec<usize> = (0..n).filter(|&v| dist[v] < ARMPIT_BAND).collect();
    if band.is_empty() {
        return;
    }
    // Jacobi iterations of the mean of the neighbours; vertices outside the band (the
    // band's edges) keep their weights.  The band is a few dozen edges across at most.
    for _ in 0..150 {
        let next: Vec<Vec<(u16, f32)>> = band
            .iter()
            .map(|&v| {
                let mut list = Vec::new();
                let share = 1.0 / nb[v].len() as f32;
                for &u in &nb[v] {
                    for e in &w[u as usize] {
                        add(&mut list, e.0, e.1 * share);
                    }
                }
                normalise(&mut list);
                list
            })
            .collect();
        for (&v, list) in band.iter().zip(next) {
            w[v] = list;
        }
    }
}

/// A vertex by its distance, nearest first in a `BinaryHeap`.
struct Near(f32, usize);

impl PartialEq for Near {
    fn eq(&self, o: &Near) -> bool {
        self.0.total_cmp(&o.0).is_eq()
    }
}
impl Eq for Near {}
impl PartialOrd for Near {
    fn partial_cmp(&self, o: &Near) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Near {
    fn cmp(&self, o: &Near) -> std::cmp::Ordering {
        o.0.total_cmp(&self.0)
    }
}
