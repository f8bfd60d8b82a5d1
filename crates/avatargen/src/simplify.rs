//! Mesh simplification by edge collapse with quadric error metrics (Garland & Heckbert
//! 1997), keeping material borders (their edges carry a plane perpendicular to the
//! surface), never flipping a triangle and never collapsing an edge whose ends share more
//! neighbours than its two triangles (which would pinch the surface).

use hanim::Vec3;
use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};

#[derive(Clone, Copy, Default)]
struct Q([f64; 10]);

impl Q {
    fn plane(n: [f64; 3], d: f64, w: f64) -> Q {
        let [a, b, c] = n;
        Q([
            a * a * w,
            a * b * w,
            a * c * w,
            a * d * w,
            b * b * w,
            b * c * w,
            b * d * w,
            c * c * w,
            c * d * w,
            d * d * w,
        ])
    }
    fn add(&mut self, o: &Q) {
        for k in 0..10 {
            self.0[k] += o.0[k];
        }
    }
    fn sum(a: &Q, b: &Q) -> Q {
        let mut q = *a;
        q.add(b);
        q
    }
    fn error(&self, p: [f64; 3]) -> f64 {
        let q = &self.0;
        let [x, y, z] = p;
        q[0] * x * x
            + 2.0 * q[1] * x * y
            + 2.0 * q[2] * x * z
            + 2.0 * q[3] * x
            + q[4] * y * y
            + 2.0 * q[5] * y * z
            + 2.0 * q[6] * y
            + q[7] * z * z
            + 2.0 * q[8] * z
            + q[9]
    }
    fn optimum(&self) -> Option<[f64; 3]> {
        let q = &self.0;
        let m = [[q[0], q[1], q[2]], [q[1], q[4], q[5]], [q[2], q[5], q[7]]];
        let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
        if det.abs() < 1e-18 {
            return None;
        }
        let b = [-q[3], -q[6], -q[8]];
        let solve = |col: usize| {
            let mut mm = m;
            for r in 0..3 {
                mm[r][col] = b[r];
            }
            (mm[0][0] * (mm[1][1] * mm[2][2] - mm[1][2] * mm[2][1])
                - mm[0][1] * (mm[1][0] * mm[2][2] - mm[1][2] * mm[2][0])
                + mm[0][2] * (mm[1][0] * mm[2][1] - mm[1][1] * mm[2][0]))
                / det
        };
        Some([solve(0), solve(1), solve(2)])
    }
}

#[derive(PartialEq)]
struct Cand {
    cost: f64,
    u: u32,
    v: u32,
    su: u32,
    sv: u32,
}
impl Eq for Cand {}
impl PartialOrd for Cand {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Cand {
    fn cmp(&self, o: &Self) -> Ordering {
        // Smallest cost first; ties in a fixed order (deterministic output).
        o.cost
            .total_cmp(&self.cost)
            .then_with(|| o.u.cmp(&self.u))
            .then_with(|| o.v.cmp(&self.v))
    }
}

fn f64v(p: Vec3) -> [f64; 3] {
    [p.x as f64, p.y as f64, p.z as f64]
}

/// Simplifies to at most `target` triangles.  `importance` scales the error per vertex
/// (more keeps more detail there); `mats` is each triangle's material.
pub fn simplify(
    positions: &mut Vec<Vec3>,
    triangles: &mut Vec<[u32; 3]>,
    mats: &mut Vec<u8>,
    importance: &dyn Fn(Vec3) -> f64,
    target: usize,
) {
    let nv = positions.len();
    let mut pos: Vec<[f64; 3]> = positions.iter().map(|p| f64v(*p)).collect();
    let mut tris = triangles.clone();
    let mut alive = vec![true; tris.len()];
    let mut vt: Vec<Vec<u32>> = vec![Vec::new(); nv];
    for (t, tri) in tris.iter().enumerate() {
        for &v in tri {
            vt[v as usize].push(t as u32);
        }
    }
    let mut q = vec![Q::default(); nv];
    let normal = |p: &[[f64; 3]], t: &[u32; 3]| -> ([f64; 3], f64) {
        let (a, b, c) = (p[t[0] as usize], p[t[1] as usize], p[t[2] as usize]);
        let e1 = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let e2 = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        let n = [
            e1[1] * e2[2] - e1[2] * e2[1],
            e1[2] * e2[0] - e1[0] * e2[2],
            e1[0] * e2[1] - e1[1] * e2[0],
        ];
        let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        if l < 1e-30 {
            ([0.0; 3], 0.0)
        } else {
            ([n[0] / l, n[1] / l, n[2] / l], l * 0.5)
        }
    };
    let weight: Vec<f64> = positions.iter().map(|p| importance(*p)).collect();
    for tri in &tris {
        let (n, area) = normal(&pos, tri);
        let a = pos[tri[0] as usize];
        let d = -(n[0] * a[0] + n[1] * a[1] + n[2] * a[2]);
        for &v in tri {
            q[v as usize].add(&Q::plane(n, d, area * weight[v as usize]));
        }
    }
    // Edges: their triangles, for borders and locking.
    let mut edges: HashMap<(u32, u32), Vec<u32>> = HashMap::new();
    for (t, tri) in tris.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            edges
                .entry((a.min(b), a.max(b)))
                .or_default()
                .push(t as u32);
        }
    }
    let mut locked = vec![false; nv];
    let mut edge_list: Vec<(u32, u32)> = edges.keys().copied().collect();
    edge_list.sort_unstable();
    for &(a, b) in &edge_list {
        let ts = &edges[&(a, b)];
        if ts.len() != 2 {
            locked[a as usize] = true;
            locked[b as usize] = true;
            continue;
        }
        let (t0, t1) = (ts[0] as usize, ts[1] as usize);
        if mats[t0] != mats[t1] {
            // A plane through the edge, perpendicular to the surface.
            let (pa, pb) = (pos[a as usize], pos[b as usize]);
            let e = [pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]];
            let (n0, _) = normal(&pos, &tris[t0]);
            let (n1, _) = normal(&pos, &tris[t1]);
            let n = [n0[0] + n1[0], n0[1] + n1[1], n0[2] + n1[2]];
            let c = [
                e[1] * n[2] - e[2] * n[1],
                e[2] * n[0] - e[0] * n[2],
                e[0] * n[1] - e[1] * n[0],
            ];
            let l = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
            if l > 1e-30 {
                let c = [c[0] / l, c[1] / l, c[2] / l];
                let d = -(c[0] * pa[0] + c[1] * pa[1] + c[2] * pa[2]);
                let len2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
                let w = 20.0 * len2 * weight[a as usize].max(weight[b as usize]);
                let bq = Q::plane(c, d, w);
                q[a as usize].add(&bq);
                q[b as usize].add(&bq);
            }
        }
    }
    drop(edges);
    let mut stamp = vec![0u32; nv];
    let mut heap = BinaryHeap::new();
    let best = |q: &[Q], pos: &[[f64; 3]], u: u32, v: u32| -> (f64, [f64; 3]) {
        let qq = Q::sum(&q[u as usize], &q[v as usize]);
        let (pu, pv) = (pos[u as usize], pos[v as usize]);
        let mid = [
            (pu[0] + pv[0]) * 0.5,
            (pu[1] + pv[1]) * 0.5,
            (pu[2] + pv[2]) * 0.5,
        ];
        let mut cands = vec![pu, pv, mid];
        if let Some(o) = qq.optimum() {
            // Only near the edge (a far optimum means an ill-conditioned quadric).
            let len = ((pu[0] - pv[0]).powi(2) + (pu[1] - pv[1]).powi(2) + (pu[2] - pv[2]).powi(2))
                .sqrt();
            let dm = ((o[0] - mid[0]).powi(2) + (o[1] - mid[1]).powi(2) + (o[2] - mid[2]).powi(2))
                .sqrt();
            if dm < len {
                cands.push(o);
            }
        }
        let mut b = (f64::INFINITY, mid);
        for c in cands {
            let e = qq.error(c).max(0.0);
            if e < b.0 {
                b = (e, c);
            }
        }
        b
    };
    for &(a, b) in &edge_list {
        if locked[a as usize] || locked[b as usize] {
            continue;
        }
        let (cost, _) = best(&q, &pos, a, b);
        heap.push(Cand {
            cost,
            u: a,
            v: b,
            su: 0,
            sv: 0,
        });
    }
    let mut n_alive = tris.len();
    let mut nb_u: Vec<u32> = Vec::new();
    let mut nb_v: Vec<u32> = Vec::new();
    while n_alive > target {
        let Some(c) = heap.pop() else { break };
        let (u, v) = (c.u, c.v);
        if stamp[u as usize] != c.su || stamp[v as usize] != c.sv {
            continue;
        }
        if vt[u as usize].is_empty() || vt[v as usize].is_empty() {
            continue;
        }
        // Link condition: the ends share exactly the two opposite vertices.
        let collect = |x: u32, out: &mut Vec<u32>, vt: &[Vec<u32>], tris: &[[u32; 3]]| {
            out.clear();
            for &t in &vt[x as usize] {
                for &w in &tris[t as usize] {
                    if w != x {
                        out.push(w);
                    }
                }
            }
            out.sort_unstable();
            out.dedup();
        };
        collect(u, &mut nb_u, &vt, &tris);
        collect(v, &mut nb_v, &vt, &tris);
        if nb_u.binary_search(&v).is_err() {
            continue;
        }
        let shared = nb_u
            .iter()
            .filter(|w| nb_v.binary_search(w).is_ok())
            .count();
        let on_edge = vt[u as usize]
            .iter()
            .filter(|&&t| tris[t as usize].contains(&v))
            .count();
        if shared != 2 || on_edge != 2 {
            continue;
        }
        let (_, target_p) = best(&q, &pos, u, v);
        // No flipped or needle triangles.
        let mut ok = true;
        for &x in &[u, v] {
            for &t in &vt[x as usize] {
                let tri = tris[t as usize];
                if tri.contains(&u) && tri.contains(&v) {
                    continue;
                }
                let (n_old, _) = normal(&pos, &tri);
                let mut p2 = [
                    pos[tri[0] as usize],
                    pos[tri[1] as usize],
                    pos[tri[2] as usize],
                ];
                for k in 0..3 {
                    if tri[k] == x {
                        p2[k] = target_p;
                    }
                }
                let (n_new, area) = normal(&p2, &[0, 1, 2]);
                let dot = n_old[0] * n_new[0] + n_old[1] * n_new[1] + n_old[2] * n_new[2];
                // Quality: area against the longest edge squared.
                let l = |a: [f64; 3], b: [f64; 3]| {
                    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)
                };
                let lmax = l(p2[0], p2[1]).max(l(p2[1], p2[2])).max(l(p2[2], p2[0]));
                if dot < 0.5 || area < 0.08 * lmax {
                    ok = false;
                    break;
                }
            }
            if !ok {
                break;
            }
        }
        if !ok {
            continue;
        }
        // Collapse v into u.
        pos[u as usize] = target_p;
        let qv = q[v as usize];
        q[u as usize].add(&qv);
        let vts = std::mem::take(&mut vt[v as usize]);
        for t in vts {
            let tri = &mut tris[t as usize];
            if !alive[t as usize] {
                continue;
            }
            if tri.contains(&u) {
                alive[t as usize] = false;
                n_alive -= 1;
                for &w in tri.iter() {
                    if w != v {
                        vt[w as usize].retain(|&x| x != t);
                    }
                }
            } else {
                for w in tri.iter_mut() {
                    if *w == v {
                        *w = u;
                    }
                }
                vt[u as usize].push(t);
            }
        }
        locked[u as usize] |= locked[v as usize];
        stamp[u as usize] += 1;
        stamp[v as usize] += 1;
        collect(u, &mut nb_u, &vt, &tris);
        if !locked[u as usize] {
            for &w in &nb_u {
                if locked[w as usize] {
                    continue;
                }
                let (a, b) = (u.min(w), u.max(w));
                let (cost, _) = best(&q, &pos, a, b);
                heap.push(Cand {
                    cost,
                    u: a,
                    v: b,
                    su: stamp[a as usize],
                    sv: stamp[b as usize],
                });
            }
        }
    }
    // Compact.
    let mut map = vec![u32::MAX; nv];
    let mut new_pos = Vec::new();
    let mut new_tris = Vec::new();
    let mut new_mats = Vec::new();
    for (t, tri) in tris.iter().enumerate() {
        if !alive[t] {
            continue;
        }
        let mut out = [0u32; 3];
        for k in 0..3 {
            let v = tri[k] as usize;
            if map[v] == u32::MAX {
                map[v] = new_pos.len() as u32;
                let p = pos[v];
                new_pos.push(Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32));
            }
            out[k] = map[v];
        }
        new_tris.push(out);
        new_mats.push(mats[t]);
    }
    *positions = new_pos;
    *triangles = new_tris;
    *mats = new_mats;
}

/// Merges vertices at exactly the same position and drops the triangles that then have
/// two corners in one vertex (slivers of no area, which left the welded surface with an
/// edge from a point to itself).
pub fn weld_coincident(
    positions: &mut Vec<Vec3>,
    triangles: &mut Vec<[u32; 3]>,
    mats: &mut Vec<u8>,
) {
    let mut first: HashMap<[u32; 3], u32> = HashMap::new();
    let mut map: Vec<u32> = Vec::with_capacity(positions.len());
    let mut kept: Vec<Vec3> = Vec::with_capacity(positions.len());
    for p in positions.iter() {
        let n = kept.len() as u32;
        let id = *first.entry(p.to_array().map(f32::to_bits)).or_insert(n);
        if id == n {
            kept.push(*p);
        }
        map.push(id);
    }
    let mut tris = Vec::with_capacity(triangles.len());
    let mut ms = Vec::with_capacity(triangles.len());
    for (t, m) in triangles.iter().zip(mats.iter()) {
        let t = t.map(|v| map[v as usize]);
        if t[0] != t[1] && t[1] != t[2] && t[2] != t[0] {
            tris.push(t);
            ms.push(*m);
        }
    }
    *positions = kept;
    *triangles = tris;
    *mats = ms;
}
