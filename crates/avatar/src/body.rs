//! The realiser's view of an avatar: a format-free [`hanim::Body`] built from the
//! avatar's skeleton, its own Site nodes, and ray queries on its neutral-pose surface
//! (so body locations and hand parts lie on this avatar's skin).

use crate::model::Avatar;
use hanim::body::{BodyInput, ProbePart, SurfaceProbe};
use hanim::{Body, BodySide, Skeleton, Vec3};

/// The body of an avatar.
pub fn body(avatar: &Avatar) -> Body {
    let probe = MeshProbe::new(avatar);
    let sites: Vec<(&str, usize, Vec3)> = avatar
        .sites
        .iter()
        .map(|s| (s.name.as_str(), s.joint, s.position))
        .collect();
    Body::build(&BodyInput {
        skeleton: &avatar.skeleton,
        sites: &sites,
        probe: if probe.is_empty() { None } else { Some(&probe) },
    })
}

/// Which probe part a joint's geometry belongs to (`None`: legs and feet, never probed).
pub fn part_of(skeleton: &Skeleton, joint: usize) -> Option<ProbePart> {
    let mut j = Some(joint);
    let mut arm = None;
    while let Some(i) = j {
        if let Some(id) = skeleton.joint_ids()[i] {
            let n = id.name();
            let side = if n.starts_with("l_") {
                Some(BodySide::Left)
            } else if n.starts_with("r_") {
                Some(BodySide::Right)
            } else {
                None
            };
            if n.ends_with("radiocarpal") {
                return side.map(ProbePart::Hand);
            }
            if n.ends_with("_shoulder") || n.ends_with("_elbow") {
                arm = arm.or(side.map(ProbePart::Arm));
            }
            if n.ends_with("_hip") || n.ends_with("_knee") || n.ends_with("_talocrural") {
                return None;
            }
            if n == "skullbase" {
                return Some(ProbePart::Head);
            }
            if n.starts_with("vc") {
                return Some(arm.unwrap_or(ProbePart::Neck));
            }
            if n.ends_with("sternoclavicular")
                || n.ends_with("acromioclavicular")
                || n.starts_with("vt")
                || n.starts_with("vl")
                || n == "sacroiliac"
                || n == "humanoid_root"
            {
                return Some(arm.unwrap_or(ProbePart::Torso));
            }
        }
        j = skeleton.parent(i);
    }
    arm.or(Some(ProbePart::Torso))
}

#[derive(Clone, Copy)]
struct Tri {
    a: Vec3,
    e1: Vec3,
    e2: Vec3,
}

#[derive(Clone, Copy)]
struct Node {
    lo: Vec3,
    hi: Vec3,
    /// Leaf: first triangle and count; inner: left child index (right is left + 1) and 0.
    first: u32,
    count: u32,
}

/// A bounding-volume hierarchy over one part's triangles.
struct Bvh {
    tris: Vec<Tri>,
    nodes: Vec<Node>,
}

impl Bvh {
    fn build(mut tris: Vec<Tri>) -> Bvh {
        let mut nodes = Vec::with_capacity(tris.len() / 2 + 1);
        let bounds = |t: &Tri| {
            let b = t.a + t.e1;
            let c = t.a + t.e2;
            (t.a.min(b).min(c), t.a.max(b).max(c))
        };
        nodes.push(Node {
            lo: Vec3::ZERO,
            hi: Vec3::ZERO,
            first: 0,
            count: tris.len() as u32,
        });
        let mut stack = vec![0usize];
        while let Some(ni) = stack.pop() {
            let (first, count) = (nodes[ni].first as usize, nodes[ni].count as usize);
            let mut lo = Vec3::splat(f32::INFINITY);
            let mut hi = Vec3::splat(f32::NEG_INFINITY);
            let mut clo = Vec3::splat(f32::INFINITY);
            let mut chi = Vec3::splat(f32::NEG_INFINITY);
            for t in &tris[first..first + count] {
                let (a, b) = bounds(t);
                lo = lo.min(a);
                hi = hi.max(b);
                let c = (a + b) * 0.5;
                clo = clo.min(c);
                chi = chi.max(c);
            }
            nodes[ni].lo = lo;
            nodes[ni].hi = hi;
            if count <= 4 {
                continue;
            }
            let ext = chi - clo;
            let axis = if ext.x >= ext.y && ext.x >= ext.z {
                0
            } else if ext.y >= ext.z {
                1
            } else {
                2
            };
            let slice = &mut tris[first..first + count];
            let mid = count / 2;
            slice.select_nth_unstable_by(mid, |p, q| {
                let cp = (bounds(p).0 + bounds(p).1)[axis];
                let cq = (bounds(q).0 + bounds(q).1)[axis];
                cp.total_cmp(&cq)
            });
            let left = nodes.len();
            nodes.push(Node {
                lo,
                hi,
                first: first as u32,
                count: mid as u32,
            });
            nodes.push(Node {
                lo,
                hi,
                first: (first + mid) as u32,
                count: (count - mid) as u32,
            });
            nodes[ni].first = left as u32;
            nodes[ni].count = 0;
            stack.push(left);
            stack.push(left + 1);
        }
        Bvh { tris, nodes }
    }

    fn cast(&self, o: Vec3, d: Vec3, max: f32) -> Option<(f32, Vec3)> {
        let inv = Vec3::new(1.0 / d.x, 1.0 / d.y, 1.0 / d.z);
        let mut best = max;
        let mut normal = None;
        let mut stack = [0usize; 64];
        let mut sp = 1;
        while sp > 0 {
            sp -= 1;
            let n = self.nodes[stack[sp]];
            let t0 = (n.lo - o) * inv;
            let t1 = (n.hi - o) * inv;
            let tmin = t0.min(t1).max_element().max(0.0);
            let tmax = t0.max(t1).min_element().min(best);
            if tmin > tmax {
                continue;
            }
            if n.count == 0 {
                if sp + 2 <= stack.len() {
                    stack[sp] = n.first as usize;
                    stack[sp + 1] = n.first as usize + 1;
                    sp += 2;
                }
                continue;
            }
            for t in &self.tris[n.first as usize..(n.first + n.count) as usize] {
                // Möller–Trumbore.
                let p = d.cross(t.e2);
                let det = t.e1.dot(p);
                if det.abs() < 1e-12 {
                    continue;
                }
                let inv_det = 1.0 / det;
                let s = o - t.a;
                let u = s.dot(p) * inv_det;
                if !(0.0..=1.0).contains(&u) {
                    continue;
                }
                let q = s.cross(t.e1);
                let v = d.dot(q) * inv_det;
                if v < 0.0 || u + v > 1.0 {
                    continue;
                }
                let dist = t.e2.dot(q) * inv_det;
                if dist > 1e-6 && dist < best {
                    best = dist;
                    let nrm = t.e1.cross(t.e2).normalize_or_zero();
                    normal = Some(if nrm.dot(d) > 0.0 { -nrm } else { nrm });
                }
            }
        }
        normal.map(|n| (best, n))
    }
}

/// Whether all of a mesh's points lie within a millimetre of one plane: a card, a floor or
/// a backdrop (the VRM sample rig's three quads at z = 0, bound to its root), which is no
/// body's skin however near the spine it lies.  (Taken as the torso's, a ray toward the
/// torso's axis from behind met it and gave the torso lobes that swallowed the upper arms.)
/// (Points that are not finite are left out, as the probe leaves out their triangles; a
/// mesh with no area at all, fewer than three points or all on a line, is flat.  Metres.)
fn flat(points: &[Vec3]) -> bool {
    let finite = || points.iter().copied().filter(|p| p.is_finite());
    let Some(a) = finite().next() else {
        return true;
    };
    let far = finite()
        .max_by(|p, q| {
            (*p - a)
                .length_squared()
                .total_cmp(&(*q - a).length_squared())
        })
        .unwrap_or(a);
    let e1 = far - a;
    let normal = finite()
        .map(|p| e1.cross(p - a))
        .max_by(|m, n| m.length_squared().total_cmp(&n.length_squared()))
        .unwrap_or(Vec3::ZERO)
        .normalize_or_zero();
    if normal == Vec3::ZERO {
        return true;
    }
    finite().all(|p| (p - a).dot(normal).abs() < 1e-3)
}

/// Ray queries on an avatar's neutral-pose meshes and skins, grouped by body part.
pub struct MeshProbe {
    parts: Vec<(ProbePart, Bvh)>,
}

impl MeshProbe {
    pub fn new(avatar: &Avatar) -> MeshProbe {
        let sk = &avatar.skeleton;
        let mut by_part: Vec<(ProbePart, Vec<Tri>)> = Vec::new();
        let mut push = |part: Option<ProbePart>, a: Vec3, b: Vec3, c: Vec3| {
            let Some(part) = part else { return };
            if !(a.is_finite() && b.is_finite() && c.is_finite()) {
                return;
            }
            let tri = Tri {
                a,
                e1: b - a,
                e2: c - a,
            };
            match by_part.iter_mut().find(|(p, _)| *p == part) {
                Some((_, v)) => v.push(tri),
                None => by_part.push((part, vec![tri])),
            }
        };
        let part_cache: Vec<Option<ProbePart>> = (0..sk.len()).map(|j| part_of(sk, j)).collect();
        for m in &avatar.meshes {
            if flat(&m.positions) {
                continue;
            }
            let part = part_cache.get(m.joint).copied().flatten();
            for t in &m.triangles {
                let p = |i: u32| m.positions.get(i as usize).copied().unwrap_or(Vec3::NAN);
                push(part, p(t[0]), p(t[1]), p(t[2]));
            }
        }
        for s in avatar.skins.iter().filter(|s| !flat(&s.positions)) {
            for t in &s.triangles {
                let inf = s.influences.get(t[0] as usize);
                let joint = inf
                    .map(|i| {
                        i.iter()
                            .max_by(|a, b| a.1.total_cmp(&b.1))
                            .map_or(0, |x| x.0 as usize)
                    })
                    .unwrap_or(0);
                let part = part_cache.get(joint).copied().flatten();
                let p = |i: u32| s.positions.get(i as usize).copied().unwrap_or(Vec3::NAN);
                push(part, p(t[0]), p(t[1]), p(t[2]));
            }
        }
        MeshProbe {
            parts: by_part
                .into_iter()
                .map(|(p, t)| (p, Bvh::build(t)))
                .collect(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.parts.is_empty()
    }
}

impl SurfaceProbe for MeshProbe {
    fn cast(&self, part: ProbePart, origin: Vec3, dir: Vec3, max: f32) -> Option<(f32, Vec3)> {
        let (_, bvh) = self.parts.iter().find(|(p, _)| *p == part)?;
        bvh.cast(origin, dir, max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_card_is_flat_and_a_body_is_not() {
        let card = [
            Vec3::new(-0.2, 0.0, 0.0),
            Vec3::new(0.2, 0.0, 0.0),
            Vec3::new(0.2, 0.4, 0.0),
            Vec3::new(-0.2, 0.4, 0.0),
        ];
        assert!(flat(&card));
        // Tilted, the same.
        let q = hanim::Quat::from_rotation_x(0.7) * hanim::Quat::from_rotation_y(0.3);
        assert!(flat(&card.map(|p| q * p + Vec3::new(1.0, 2.0, 3.0))));
        let mut bent = card;
        bent[2].z = 0.01;
        assert!(!flat(&bent));
        // A point that is not finite does not make a body flat, nor a card not flat.
        let mut spoilt = bent.to_vec();
        spoilt.push(Vec3::NAN);
        assert!(!flat(&spoilt));
        assert!(flat(&[
            card[0],
            Vec3::splat(f32::INFINITY),
            card[1],
            card[2]
        ]));
        assert!(flat(&[]) && flat(&card[..2]));
        let avatar = crate::default_avatar::default_avatar();
        assert!(avatar.skins.iter().all(|s| !flat(&s.positions)));
        // The pupils are discs on the eyeballs; every other part has depth.
        for m in avatar.meshes.iter().filter(|m| flat(&m.positions)) {
            let joint = avatar.skeleton.name(m.joint);
            assert!(joint.ends_with("eyeball_joint"), "{joint}'s mesh is flat");
        }
    }

    #[test]
    fn default_avatar_body_sits_on_its_skin() {
        let a = crate::default_avatar::default_avatar();
        let probe = MeshProbe::new(&a);
        // A ray from in front of the face hits the head.
        let hit = probe.cast(ProbePart::Head, Vec3::new(0.0, 1.6, 0.5), Vec3::NEG_Z, 1.0);
        assert!(hit.is_some());
        let b = body(&a);
        let chin = b.site(hanim::Location::Chin, None).unwrap();
        assert_ne!(chin.source, hanim::body::SiteSource::HanimDefault);
        assert!(b.hands[0].has_fingers);
    }

    /// The default avatar is symmetric, and so are its head volume and its torso: a midline
    /// site a hair off the midline once clipped one side only (the head 5 cm and the chest
    /// 2 cm narrower on one side), and the two hands of a symmetric sign took different
    /// ways.  The top section, at the shoulders, met the skin 6 cm apart on the two sides
    /// (its triangles fall to the torso or the arms differently by side) until a symmetric
    /// skeleton's torso was made symmetric (`hanim::body`).
    #[test]
    fn default_avatar_head_and_chest_are_symmetric() {
        use hanim::body::AROUND;
        let a = crate::default_avatar::default_avatar();
        let b = body(&a);
        let mirror_gap = |r: &[f32; AROUND]| {
            (1..AROUND / 2)
                .map(|k| (r[k] - r[AROUND - k]).abs())
                .fold(0.0f32, f32::max)
        };
        let head = b.volumes.head.as_ref().unwrap();
        assert!(head.centre.x.abs() < 1e-4);
        for (i, r) in head.radii.iter().enumerate() {
            assert!(
                mirror_gap(r) < 1e-3,
                "head latitude {i}: {:.4} m",
                mirror_gap(r)
            );
        }
        let torso = b.volumes.torso.as_ref().unwrap();
        let n = torso.sections.len();
        for (c, r) in &torso.sections[..n] {
            assert!(c.x.abs() < 1e-4);
            assert!(
                mirror_gap(r) < 1e-3,
                "torso at {:.3} m: {:.4} m",
                c.y,
                mirror_gap(r)
            );
        }
    }
}
