//! The surface as triangles: surface nets (one vertex per grid cell the surface crosses,
//! one quad per grid edge it crosses) on a sparse grid — only blocks of cells near the
//! surface are evaluated — with each vertex moved onto the surface.

use crate::body::Body;
use hanim::Vec3;
use std::collections::HashMap;

const B: i32 = 16;
const N: usize = (B + 1) as usize;

/// A block's grid values and the primitives active in it.
type Block = (Vec<f32>, Vec<bool>);

pub struct Raw {
    pub positions: Vec<Vec3>,
    pub triangles: Vec<[u32; 3]>,
}

fn idx(x: i32, y: i32, z: i32) -> usize {
    (x as usize * N + y as usize) * N + z as usize
}

pub fn mesh(body: &Body, h: f32) -> Raw {
    // Blocks whose every grid value is evaluated: where an approximation missed the
    // surface (then the whole thing runs again with them).
    let mut forced: std::collections::HashSet<(i32, i32, i32)> = Default::default();
    let mut fallback = false;
    loop {
        match try_mesh(body, h, &forced, fallback) {
            Ok(raw) => return raw,
            Err(blocks) => {
                let before = forced.len();
                forced.extend(blocks);
                // Once more with the blocks around evaluated exactly, and the few cells
                // still missing made on the spot (one more pass at most).
                let _ = before;
                fallback = true;
            }
        }
    }
}

fn try_mesh(
    body: &Body,
    h: f32,
    forced: &std::collections::HashSet<(i32, i32, i32)>,
    fallback: bool,
) -> Result<Raw, Vec<(i32, i32, i32)>> {
    let (lo, hi) = body.bounds();
    let lo = lo - Vec3::splat(2.0 * h);
    let dims = ((hi - lo) / h).ceil().as_ivec3() + 2;
    let nb = (dims + (B - 1)) / B;
    let half_diag = (B as f32 * h) * 0.5 * 3f32.sqrt();
    let point = |i: i32, j: i32, k: i32| lo + Vec3::new(i as f32, j as f32, k as f32) * h;
    // Values per block near the surface.
    let mut blocks: HashMap<(i32, i32, i32), Block> = HashMap::new();
    let mut order = Vec::new();
    let n_prims = body.prims.len();
    let boxes: Vec<(Vec3, Vec3)> = body.prims.iter().map(|p| p.shape.bounds()).collect();
    for bi in 0..nb.x {
        for bj in 0..nb.y {
            for bk in 0..nb.z {
                let c = point(bi * B, bj * B, bk * B) + Vec3::splat(B as f32 * h * 0.5);
                let mut active = vec![false; n_prims];
                let mut any = false;
                for (i, b) in boxes.iter().enumerate() {
                    // Distance to the shape's box: never more than to the shape.
                    let d = (b.0 - c).max(c - b.1).max(Vec3::ZERO).length();
                    if d < half_diag + 0.07 {
                        active[i] = true;
                        any = true;
                    }
                }
                if !any {
                    continue;
                }
                let force = forced.contains(&(bi, bj, bk));
                let d = body.distance(c, Some(&active));
                if d.abs() > half_diag * 2.0 + 0.01 && !force {
                    continue;
                }
                // Sub-blocks of 4³ cells far from the surface take the value at their
                // centre (the sign is all that matters there); the others are evaluated.
                let mut v = vec![f32::NAN; N * N * N];
                let mut exact = vec![false; N * N * N];
                const S: i32 = 4;
                let sub_half = S as f32 * h * 0.5 * 3f32.sqrt();
                for sx in 0..B / S {
                    for sy in 0..B / S {
                        for sz in 0..B / S {
                            let c = point(bi * B + sx * S, bj * B + sy * S, bk * B + sz * S)
                                + Vec3::splat(S as f32 * h * 0.5);
                            let d = body.distance(c, Some(&active));
                            let far = d.abs() > sub_half * 2.0 + 0.003 && !force;
                            for x in sx * S..=sx * S + S {
                                for y in sy * S..=sy * S + S {
                                    for z in sz * S..=sz * S + S {
                                        let i = idx(x, y, z);
                                        if far {
                                            if v[i].is_nan() {
                                                v[i] = d;
                                            }
                                        } else {
                                            exact[i] = true;
                                        }
                                    }
                                }
                            }
                        }
                    }
                }
                for x in 0..=B {
                    for y in 0..=B {
                        for z in 0..=B {
                            let i = idx(x, y, z);
                            if exact[i] {
                                let p = point(bi * B + x, bj * B + y, bk * B + z);
                                v[i] = body.distance(p, Some(&active));
                            }
                        }
                    }
                }
                let mut sign = false;
                let first = v[0] < 0.0;
                for &x in &v {
                    if (x < 0.0) != first {
                        sign = true;
                        break;
                    }
                }
                if sign {
                    blocks.insert((bi, bj, bk), (v, active));
                    order.push((bi, bj, bk));
                }
            }
        }
    }
    let value = |i: i32, j: i32, k: i32| -> Option<f32> {
        let key = (i.div_euclid(B), j.div_euclid(B), k.div_euclid(B));
        let (v, _) = blocks.get(&key)?;
        Some(v[idx(i.rem_euclid(B), j.rem_euclid(B), k.rem_euclid(B))])
    };
    // Vertices: one per cell with a sign change.
    let mut cell_vertex: HashMap<(i32, i32, i32), u32> = HashMap::new();
    let mut positions = Vec::new();
    const CORNERS: [(i32, i32, i32); 8] = [
        (0, 0, 0),
        (1, 0, 0),
        (0, 1, 0),
        (1, 1, 0),
        (0, 0, 1),
        (1, 0, 1),
        (0, 1, 1),
        (1, 1, 1),
    ];
    const EDGES: [(usize, usize); 12] = [
        (0, 1),
        (2, 3),
        (4, 5),
        (6, 7),
        (0, 2),
        (1, 3),
        (4, 6),
        (5, 7),
        (0, 4),
        (1, 5),
        (2, 6),
        (3, 7),
    ];
    for &(bi, bj, bk) in &order {
        let (v, active) = &blocks[&(bi, bj, bk)];
        for x in 0..B {
            for y in 0..B {
                for z in 0..B {
                    let mut vals = [0f32; 8];
                    let mut inside = 0;
                    for (n, &(dx, dy, dz)) in CORNERS.iter().enumerate() {
                        vals[n] = v[idx(x + dx, y + dy, z + dz)];
                        if vals[n] < 0.0 {
                            inside += 1;
                        }
                    }
                    if inside == 0 || inside == 8 {
                        continue;
                    }
                    let mut sum = Vec3::ZERO;
                    let mut count = 0.0;
                    for &(a, b) in &EDGES {
                        let (va, vb) = (vals[a], vals[b]);
                        if (va < 0.0) != (vb < 0.0) {
                            let t = va / (va - vb);
                            let ca = CORNERS[a];
                            let cb = CORNERS[b];
                            let pa = Vec3::new(ca.0 as f32, ca.1 as f32, ca.2 as f32);
                            let pb = Vec3::new(cb.0 as f32, cb.1 as f32, cb.2 as f32);
                            sum += pa + (pb - pa) * t;
                            count += 1.0;
                        }
                    }
                    let (gi, gj, gk) = (bi * B + x, bj * B + y, bk * B + z);
                    let local = sum / count;
                    let p0 = point(gi, gj, gk) + local * h;
                    // Onto the surface, staying near the cell.
                    let p = body.project(p0, Some(active));
                    let p = if (p - p0).length() < 1.2 * h && p.is_finite() {
                        p
                    } else {
                        p0
                    };
                    cell_vertex.insert((gi, gj, gk), positions.len() as u32);
                    positions.push(p);
                }
            }
        }
    }
    // Quads: one per grid edge with a sign change, between the four cells around it.
    let mut triangles = Vec::new();
    let mut missing = Vec::new();
    for &(bi, bj, bk) in &order {
        let (v, _) = &blocks[&(bi, bj, bk)];
        for x in 0..B {
            for y in 0..B {
                for z in 0..B {
                    let (gi, gj, gk) = (bi * B + x, bj * B + y, bk * B + z);
                    let a = v[idx(x, y, z)];
                    for axis in 0..3 {
                        let b = match axis {
                            0 => v[idx(x + 1, y, z)],
                            1 => v[idx(x, y + 1, z)],
                            _ => v[idx(x, y, z + 1)],
                        };
                        if (a < 0.0) == (b < 0.0) {
                            continue;
                        }
                        let cells = match axis {
                            0 => [
                                (gi, gj - 1, gk - 1),
                                (gi, gj, gk - 1),
                                (gi, gj, gk),
                                (gi, gj - 1, gk),
                            ],
                            1 => [
                                (gi - 1, gj, gk - 1),
                                (gi - 1, gj, gk),
                                (gi, gj, gk),
                                (gi, gj, gk - 1),
                            ],
                            _ => [
                                (gi - 1, gj - 1, gk),
                                (gi, gj - 1, gk),
                                (gi, gj, gk),
                                (gi - 1, gj, gk),
                            ],
                        };
                        let mut q = [0u32; 4];
                        let mut ok = true;
                        for (n, c) in cells.iter().enumerate() {
                            if fallback && !cell_vertex.contains_key(c) {
                                let centre = point(c.0, c.1, c.2) + Vec3::splat(h * 0.5);
                                let p = body.project(centre, None);
                                let p = if (p - centre).length() < h && p.is_finite() {
                                    p
                                } else {
                                    centre
                                };
                                cell_vertex.insert(*c, positions.len() as u32);
                                positions.push(p);
                            }
                            match cell_vertex.get(c) {
                                Some(&vi) => q[n] = vi,
                                None => {
                                    ok = false;
                                    for b in [
                                        (c.0.div_euclid(B), c.1.div_euclid(B), c.2.div_euclid(B)),
                                        (bi, bj, bk),
                                    ] {
                                        missing.push(b);
                                    }
                                }
                            }
                        }
                        if !ok {
                            continue;
                        }
                        if a >= 0.0 {
                            q.reverse();
                        }
                        let p = |i: usize| positions[q[i] as usize];
                        let (d02, d13) = ((p(0) - p(2)).length(), (p(1) - p(3)).length());
                        if d02 <= d13 {
                            triangles.push([q[0], q[1], q[2]]);
                            triangles.push([q[0], q[2], q[3]]);
                        } else {
                            triangles.push([q[1], q[2], q[3]]);
                            triangles.push([q[1], q[3], q[0]]);
                        }
                    }
                }
            }
        }
    }
    let _ = value;
    if !missing.is_empty() {
        missing.sort_unstable();
        missing.dedup();
        return Err(missing);
    }
    fill_holes(body, &mut positions, &mut triangles);
    Ok(Raw {
        positions,
        triangles,
    })
}

/// Closes the few holes the grid leaves where two surfaces nearly touch: each loop of
/// edges with one triangle gets a fan around a new vertex on the surface.
fn fill_holes(body: &Body, positions: &mut Vec<Vec3>, triangles: &mut Vec<[u32; 3]>) {
    let mut count: HashMap<(u32, u32), i32> = HashMap::new();
    for t in triangles.iter() {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            *count.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    // Directed boundary edges, as the hole must run: opposite to its triangle's.
    let mut next: HashMap<u32, u32> = HashMap::new();
    for t in triangles.iter() {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if count[&(a.min(b), a.max(b))] == 1 {
                next.insert(b, a);
            }
        }
    }
    let mut starts: Vec<u32> = next.keys().copied().collect();
    starts.sort_unstable();
    for s in starts {
        if !next.contains_key(&s) {
            continue;
        }
        let mut lp = vec![s];
        let mut v = s;
        while let Some(&n) = next.get(&v) {
            next.remove(&v);
            if n == s {
                break;
            }
            lp.push(n);
            v = n;
            if lp.len() > 64 {
                break;
            }
        }
        if lp.len() < 3 {
            continue;
        }
        let c = lp.iter().map(|&i| positions[i as usize]).sum::<Vec3>() / lp.len() as f32;
        let ci = positions.len() as u32;
        positions.push(body.project(c, None));
        for k in 0..lp.len() {
            triangles.push([lp[k], lp[(k + 1) % lp.len()], ci]);
        }
    }
}
