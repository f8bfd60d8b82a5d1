//! Rough volumes of the head, neck and torso: star-shaped radial surfaces measured on the
//! avatar (or estimated from its measures), so a realiser can keep hands and forearms
//! outside the body and tests can measure penetration.

use crate::Skeleton;
use glam::{Affine3A, Quat, Vec3};

/// Directions around the vertical axis at which radii are sampled.
pub const AROUND: usize = 16;
/// Points this far outside a volume's largest radius get that bound as their (negative)
/// depth without the angle lookups.
const FAR: f32 = 0.02;
/// Latitudes of the head's radial surface, from straight down to straight up.
pub const LATITUDES: usize = 9;

/// A torso: horizontal cross-sections stacked along the neutral vertical axis, each a
/// radius per direction around its centre (angle 0 is +z, forward; π/2 is +x, left).
#[derive(Clone, Debug, PartialEq)]
pub struct RadialStack {
    pub joint: usize,
    /// Sections by increasing height: `(centre, radii)`.
    pub sections: Vec<(Vec3, [f32; AROUND])>,
}

/// A head: a radius per direction around a centre.
#[derive(Clone, Debug, PartialEq)]
pub struct RadialBall {
    pub joint: usize,
    pub centre: Vec3,
    /// `radii[lat][around]`, latitude from −90° to +90°.
    pub radii: [[f32; AROUND]; LATITUDES],
}

/// A capsule (the neck).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Capsule {
    pub joint: usize,
    pub a: Vec3,
    pub b: Vec3,
    pub radius: f32,
}

/// The body's volumes.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Volumes {
    pub torso: Option<RadialStack>,
    pub head: Option<RadialBall>,
    pub neck: Option<Capsule>,
}

fn to_neutral(skeleton: &Skeleton, world: &[Affine3A], joint: usize, p: Vec3) -> Vec3 {
    skeleton.centres()[joint] + world[joint].inverse().transform_point3(p)
}

/// Angle around the vertical axis, 0 forward (+z), increasing toward +x.
#[inline]
pub fn around_angle(v: Vec3) -> f32 {
    crate::math::fast_atan2(v.x, v.z)
}

#[inline]
fn interp_around(radii: &[f32; AROUND], angle: f32) -> f32 {
    // Angles come from `around_angle`, in [−π, π]; others are wrapped.
    let mut a = angle * (AROUND as f32 / std::f32::consts::TAU);
    if !(0.0..AROUND as f32).contains(&a) {
        a = a.rem_euclid(AROUND as f32);
    }
    let i = (a as usize).min(AROUND - 1);
    let f = a - i as f32;
    let j = if i + 1 == AROUND { 0 } else { i + 1 };
    radii[i] * (1.0 - f) + radii[j] * f
}

impl RadialStack {
    /// The horizontal direction of entry `around` of a section's radii (0 forward, +z;
    /// increasing toward +x), from a table made once.
    pub fn direction(around: usize) -> Vec3 {
        static DIRS: std::sync::OnceLock<[Vec3; AROUND]> = std::sync::OnceLock::new();
        DIRS.get_or_init(|| {
            std::array::from_fn(|a| {
                let theta = std::f32::consts::TAU * a as f32 / AROUND as f32;
                Vec3::new(theta.sin(), 0.0, theta.cos())
            })
        })[around % AROUND]
    }

    /// The largest radius of any section.
    pub fn max_radius(&self) -> f32 {
        self.sections
            .iter()
            .flat_map(|(_, r)| r.iter())
            .copied()
            .fold(0.0, f32::max)
    }

    /// Signed depth of a neutral-frame point (positive inside).
    pub fn depth_neutral(&self, q: Vec3) -> f32 {
        self.depth_within(q, self.max_radius())
    }

    /// [`Self::depth_neutral`] given [`Self::max_radius`] (computed once for many queries).
    #[inline]
    pub fn depth_within(&self, q: Vec3, rmax: f32) -> f32 {
        let s = &self.sections;
        if s.len() < 2 || q.y < s[0].0.y || q.y > s[s.len() - 1].0.y {
            return f32::NEG_INFINITY;
        }
        let k = s.partition_point(|(c, _)| c.y <= q.y).clamp(1, s.len() - 1);
        let (c0, r0) = &s[k - 1];
        let (c1, r1) = &s[k];
        let t = ((q.y - c0.y) / (c1.y - c0.y).max(1e-6)).clamp(0.0, 1.0);
        let c = c0.lerp(*c1, t);
        let v = Vec3::new(q.x - c.x, 0.0, q.z - c.z);
        // Far outside every radius of both sections: no angle needed.  The bound is only
        // returned when it is at least `FAR` outside, so that callers testing near the
        // surface see exact values.
        let len = v.length();
        if rmax - len < -FAR {
            return rmax - len;
        }
        let a = around_angle(v);
        let r = interp_around(r0, a) * (1.0 - t) + interp_around(r1, a) * t;
        r - len
    }

    /// The surface radius at a neutral-frame height and direction (for tests and tools).
    pub fn radius_at(&self, y: f32, angle: f32) -> Option<f32> {
        let s = &self.sections;
        if s.len() < 2 || y < s[0].0.y || y > s[s.len() - 1].0.y {
            return None;
        }
        let k = s.partition_point(|(c, _)| c.y <= y).clamp(1, s.len() - 1);
        let t = ((y - s[k - 1].0.y) / (s[k].0.y - s[k - 1].0.y).max(1e-6)).clamp(0.0, 1.0);
        Some(interp_around(&s[k - 1].1, angle) * (1.0 - t) + interp_around(&s[k].1, angle) * t)
    }
}

impl RadialBall {
    /// Unit direction of sample `(lat, around)`.
    pub fn direction(lat: usize, around: usize) -> Vec3 {
        let phi = -std::f32::consts::FRAC_PI_2
            + std::f32::consts::PI * lat as f32 / (LATITUDES - 1) as f32;
        let theta = std::f32::consts::TAU * around as f32 / AROUND as f32;
        Vec3::new(phi.cos() * theta.sin(), phi.sin(), phi.cos() * theta.cos())
    }

    /// The largest radius in any direction.
    pub fn max_radius(&self) -> f32 {
        self.radii
            .iter()
            .flat_map(|r| r.iter())
            .copied()
            .fold(0.0, f32::max)
    }

    /// Signed depth of a neutral-frame point (positive inside).
    pub fn depth_neutral(&self, q: Vec3) -> f32 {
        self.depth_within(q, self.max_radius())
    }

    /// [`Self::depth_neutral`] given [`Self::max_radius`].
    #[inline]
    pub fn depth_within(&self, q: Vec3, rmax: f32) -> f32 {
        let v = q - self.centre;
        let d = v.length();
        if d < 1e-6 {
            return self.radii[LATITUDES / 2][0];
        }
        if rmax - d < -FAR {
            return rmax - d;
        }
        let phi = (v.y / d).clamp(-1.0, 1.0).asin();
        let la =
            (phi + std::f32::consts::FRAC_PI_2) / std::f32::consts::PI * (LATITUDES - 1) as f32;
        let i = (la.floor() as usize).min(LATITUDES - 2);
        let f = (la - i as f32).clamp(0.0, 1.0);
        let a = around_angle(v);
        let r =
            interp_around(&self.radii[i], a) * (1.0 - f) + interp_around(&self.radii[i + 1], a) * f;
        r - d
    }
}

impl Capsule {
    pub fn depth_neutral(&self, q: Vec3) -> f32 {
        let ab = self.b - self.a;
        let t = ((q - self.a).dot(ab) / ab.length_squared().max(1e-9)).clamp(0.0, 1.0);
        self.radius - (q - (self.a + ab * t)).length()
    }
}

/// The volumes in one pose, ready for many point queries: each volume's inverse joint
/// transform and a bounding sphere that rejects far points cheaply.
#[derive(Clone, Debug)]
pub struct PosedVolumes<'v> {
    v: &'v Volumes,
    /// `(world → neutral, bounding centre (neutral), bounding radius)` per volume: torso,
    /// head, neck.
    frames: [Option<(Affine3A, Vec3, f32)>; 3],
    /// The torso's and the head's largest radii.
    maxr: [f32; 2],
    /// The torso's horizontal box (neutral frame; see `RadialStack::horizontal_box`).
    tbox: [f32; 4],
}

impl RadialStack {
    fn bounds(&self) -> (Vec3, f32) {
        let s = &self.sections;
        if s.is_empty() {
            return (Vec3::ZERO, 0.0);
        }
        let c = (s[0].0 + s[s.len() - 1].0) * 0.5;
        let r = s
            .iter()
            .map(|(sc, radii)| (*sc - c).length() + radii.iter().copied().fold(0.0, f32::max))
            .fold(0.0, f32::max);
        (c, r)
    }
}

impl RadialStack {
    /// A box `[x_min, x_max, z_min, z_max]` (neutral frame) around every point inside the
    /// stack at any height: each section's surface between two sampled directions lies
    /// within the larger of their radii, in that sector; points between sections are
    /// mixtures of the two sections' points in the same direction.
    fn horizontal_box(&self) -> [f32; 4] {
        let mut b = [
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::INFINITY,
            f32::NEG_INFINITY,
        ];
        let step = std::f32::consts::TAU / AROUND as f32;
        for (c, radii) in &self.sections {
            for i in 0..AROUND {
                let r = radii[i].max(radii[(i + 1) % AROUND]);
                let (a0, a1) = (i as f32 * step, (i + 1) as f32 * step);
                // The sector's ends and the axis directions inside it.
                let axes = (0..4)
                    .map(|k| k as f32 * std::f32::consts::FRAC_PI_2)
                    .filter(|&axis| axis > a0 && axis < a1);
                for a in [a0, a1].into_iter().chain(axes) {
                    let (x, z) = (c.x + r * a.sin(), c.z + r * a.cos());
                    b = [b[0].min(x), b[1].max(x), b[2].min(z), b[3].max(z)];
                }
            }
        }
        // Rounding of the interpolation.
        [b[0] - 1e-4, b[1] + 1e-4, b[2] - 1e-4, b[3] + 1e-4]
    }
}

impl RadialBall {
    fn bounds(&self) -> (Vec3, f32) {
        (
            self.centre,
            self.radii.iter().flatten().copied().fold(0.0, f32::max),
        )
    }
}

/// The volumes a ball of points can be inside (torso, head, neck), from
/// [`PosedVolumes::reach`].
pub type Reach = [bool; 3];

impl<'v> PosedVolumes<'v> {
    /// Which volumes any point of the ball of world centre `c` and radius `r` can be
    /// inside: a volume left out has no point of the ball inside it, so the queries of
    /// points of a rigid hand can skip it ([`Self::depth_and_exit_in`]) with the same
    /// results.
    #[inline]
    pub fn reach(&self, c: Vec3, r: f32) -> Reach {
        // Rigid transforms keep distances up to rounding.
        let r = r + 1e-4;
        let torso = match (&self.v.torso, &self.frames[0]) {
            (Some(t), Some((inv, bc, br))) => {
                let q = inv.transform_point3(c);
                let s = &t.sections;
                let b = &self.tbox;
                (q - *bc).length() < br + r
                    && s.len() >= 2
                    && q.y + r >= s[0].0.y
                    && q.y - r <= s[s.len() - 1].0.y
                    && q.x + r >= b[0]
                    && q.x - r <= b[1]
                    && q.z + r >= b[2]
                    && q.z - r <= b[3]
            }
            _ => false,
        };
        let head = match (&self.v.head, &self.frames[1]) {
            (Some(_), Some((inv, bc, br))) => (inv.transform_point3(c) - *bc).length() < br + r,
            _ => false,
        };
        let neck = match (&self.v.neck, &self.frames[2]) {
            (Some(n), Some((inv, _, _))) => n.depth_neutral(inv.transform_point3(c)) > -r,
            _ => false,
        };
        [torso, head, neck]
    }

    /// Signed depth of a world point in the deepest volume, with the outward direction
    /// (world) to leave it, or `None` when outside all.
    pub fn depth_and_exit(
        &self,
        world_rot: impl Fn(usize) -> Quat,
        p: Vec3,
    ) -> Option<(f32, Vec3)> {
        self.depth_and_exit_in([true; 3], world_rot, p)
    }

    /// [`Self::depth_and_exit`] among the volumes `reach` marks.
    #[inline]
    pub fn depth_and_exit_in(
        &self,
        reach: Reach,
        world_rot: impl Fn(usize) -> Quat,
        p: Vec3,
    ) -> Option<(f32, Vec3)> {
        self.deepest_in(reach, p)
            .map(|(d, v)| (d, self.exit_from(v, world_rot, p)))
    }

    /// The depth of a world point in the deepest of the volumes `reach` marks and which
    /// volume that is (0 torso, 1 head, 2 neck), or `None` when outside all: the depth of
    /// [`Self::depth_and_exit_in`] without the direction, for callers that want only the
    /// deepest of many points' directions ([`Self::exit_from`]).
    #[inline]
    pub fn deepest_in(&self, reach: Reach, p: Vec3) -> Option<(f32, Volume)> {
        let mut best: Option<(f32, Volume)> = None;
        if let (true, Some(t), Some((inv, c, r))) = (reach[0], &self.v.torso, &self.frames[0]) {
            let q = inv.transform_point3(p);
            let b = &self.tbox;
            if (q - *c).length_squared() < r * r
                && q.x >= b[0]
                && q.x <= b[1]
                && q.z >= b[2]
                && q.z <= b[3]
            {
                let d = t.depth_within(q, self.maxr[0]);
                if d > 0.0 {
                    best = Some((d, Volume::Torso));
                }
            }
        }
        if let (true, Some(h), Some((inv, c, r))) = (reach[1], &self.v.head, &self.frames[1]) {
            let q = inv.transform_point3(p);
            if (q - *c).length_squared() < r * r {
                let d = h.depth_within(q, self.maxr[1]);
                if d > 0.0 && best.is_none_or(|(b, _)| d > b) {
                    best = Some((d, Volume::Head));
                }
            }
        }
        if let (true, Some(n), Some((inv, _, _))) = (reach[2], &self.v.neck, &self.frames[2]) {
            let d = n.depth_neutral(inv.transform_point3(p));
            if d > 0.0 && best.is_none_or(|(b, _)| d > b) {
                best = Some((d, Volume::Neck));
            }
        }
        best
    }

    /// The outward direction (world) to leave the volume `v` from the world point `p`
    /// inside it by the shortest way.
    pub fn exit_from(&self, v: Volume, world_rot: impl Fn(usize) -> Quat, p: Vec3) -> Vec3 {
        match v {
            Volume::Torso => {
                let (Some(t), Some((inv, _, _))) = (&self.v.torso, &self.frames[0]) else {
                    return Vec3::ZERO;
                };
                let q = inv.transform_point3(p);
                let k = t
                    .sections
                    .partition_point(|(c, _)| c.y <= q.y)
                    .clamp(1, t.sections.len() - 1);
                // The way out of the sections around the point's height, by each of the
                // directions of the around table: the radius there less how far the
                // point already is along it; the shortest wins, refined between its two
                // neighbours.  (Straight out from the axis, a point near the axis had no
                // way out to speak of: KNUFFELBEER's hand, at the sternum inside the
                // chest, was pushed out 17 cm to the left and 21 cm to the right on
                // alternate samples.)
                let ((c0, r0), (c1, r1)) = (&t.sections[k - 1], &t.sections[k]);
                let f = ((q.y - c0.y) / (c1.y - c0.y).max(1e-6)).clamp(0.0, 1.0);
                let c = c0.lerp(*c1, f);
                let (ox, oz) = (q.x - c.x, q.z - c.z);
                let step = std::f32::consts::TAU / AROUND as f32;
                let way = |a: usize| {
                    let d = RadialStack::direction(a);
                    r0[a] + (r1[a] - r0[a]) * f - (ox * d.x + oz * d.z)
                };
                let (mut best, mut at) = (f32::INFINITY, 0usize);
                for a in 0..AROUND {
                    let w = way(a);
                    if w < best {
                        (best, at) = (w, a);
                    }
                }
                let (before, after) = (way((at + AROUND - 1) % AROUND), way((at + 1) % AROUND));
                let curve = before - 2.0 * best + after;
                let shift = if curve > 1e-9 {
                    (0.5 * (before - after) / curve).clamp(-0.5, 0.5)
                } else {
                    0.0
                };
                let th = step * (at as f32 + shift);
                let out = Vec3::new(th.sin(), 0.0, th.cos());
                (world_rot(t.joint) * out).normalize_or_zero()
            }
            Volume::Head => {
                let (Some(h), Some((inv, _, _))) = (&self.v.head, &self.frames[1]) else {
                    return Vec3::ZERO;
                };
                let q = inv.transform_point3(p);
                (world_rot(h.joint) * (q - h.centre).normalize_or(Vec3::Z)).normalize_or_zero()
            }
            Volume::Neck => {
                let (Some(n), Some((inv, _, _))) = (&self.v.neck, &self.frames[2]) else {
                    return Vec3::ZERO;
                };
                let q = inv.transform_point3(p);
                let ab = n.b - n.a;
                let t = ((q - n.a).dot(ab) / ab.length_squared().max(1e-9)).clamp(0.0, 1.0);
                (world_rot(n.joint) * (q - (n.a + ab * t)).normalize_or(Vec3::Z))
                    .normalize_or_zero()
            }
        }
    }

    /// Depth of a world point (0 when outside).
    #[inline]
    pub fn depth(&self, p: Vec3) -> f32 {
        self.deepest_in([true; 3], p).map_or(0.0, |(d, _)| d)
    }
}

/// One of the body's volumes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Volume {
    Torso,
    Head,
    Neck,
}

/// The bounds [`Volumes::posed`] needs, which do not change with the pose: computed once
/// ([`Volumes::bounds`]) for the many poses of one sign ([`Volumes::posed_with`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VolumeBounds {
    /// Bounding sphere (neutral centre, radius) of the torso, head and neck.
    spheres: [Option<(Vec3, f32)>; 3],
    /// The torso's and the head's largest radii.
    maxr: [f32; 2],
    /// The torso's horizontal box.
    tbox: [f32; 4],
}

impl Volumes {
    /// The pose-independent bounds of [`Self::posed_with`].
    pub fn bounds(&self) -> VolumeBounds {
        VolumeBounds {
            spheres: [
                self.torso.as_ref().map(|t| t.bounds()),
                self.head.as_ref().map(|h| h.bounds()),
                self.neck
                    .as_ref()
                    .map(|n| ((n.a + n.b) * 0.5, (n.b - n.a).length() * 0.5 + n.radius)),
            ],
            maxr: [
                self.torso.as_ref().map_or(0.0, |t| t.max_radius()),
                self.head.as_ref().map_or(0.0, |h| h.max_radius()),
            ],
            tbox: self.torso.as_ref().map_or(
                [
                    f32::INFINITY,
                    f32::NEG_INFINITY,
                    f32::INFINITY,
                    f32::NEG_INFINITY,
                ],
                |t| t.horizontal_box(),
            ),
        }
    }

    /// The volumes in the pose `world`, for many queries.
    pub fn posed<'v>(&'v self, skeleton: &Skeleton, world: &[Affine3A]) -> PosedVolumes<'v> {
        self.posed_with(&self.bounds(), skeleton, world)
    }

    /// [`Self::posed`] with bounds computed before by [`Self::bounds`] of these volumes.
    pub fn posed_with<'v>(
        &'v self,
        bounds: &VolumeBounds,
        skeleton: &Skeleton,
        world: &[Affine3A],
    ) -> PosedVolumes<'v> {
        let frame = |joint: usize| -> Affine3A {
            // neutral = c + inverse(world) · p
            let inv = world[joint].inverse();
            Affine3A::from_translation(skeleton.centres()[joint]) * inv
        };
        let joints = [
            self.torso.as_ref().map(|t| t.joint),
            self.head.as_ref().map(|h| h.joint),
            self.neck.as_ref().map(|n| n.joint),
        ];
        let frames = std::array::from_fn(|i| match (joints[i], bounds.spheres[i]) {
            (Some(j), Some((c, r))) => Some((frame(j), c, r)),
            _ => None,
        });
        PosedVolumes {
            v: self,
            frames,
            maxr: bounds.maxr,
            tbox: bounds.tbox,
        }
    }

    /// How deep the world point `p` is inside any volume in the pose `world` (0 when
    /// outside all of them).
    pub fn depth(&self, skeleton: &Skeleton, world: &[Affine3A], p: Vec3) -> f32 {
        let mut d = 0.0f32;
        if let Some(t) = &self.torso {
            d = d.max(t.depth_neutral(to_neutral(skeleton, world, t.joint, p)));
        }
        if let Some(h) = &self.head {
            d = d.max(h.depth_neutral(to_neutral(skeleton, world, h.joint, p)));
        }
        if let Some(n) = &self.neck {
            d = d.max(n.depth_neutral(to_neutral(skeleton, world, n.joint, p)));
        }
        d
    }

    /// Like [`Volumes::depth`], and the outward direction (world) to leave the deepest
    /// volume by the shortest way, when `p` is inside one.
    pub fn depth_and_exit(
        &self,
        skeleton: &Skeleton,
        world: &[Affine3A],
        p: Vec3,
    ) -> Option<(f32, Vec3)> {
        let mut best: Option<(f32, Vec3)> = None;
        let mut consider = |depth: f32, out_neutral: Vec3, joint: usize| {
            if depth > 0.0 && best.is_none_or(|(d, _)| depth > d) {
                let dir = world[joint]
                    .transform_vector3(out_neutral)
                    .normalize_or_zero();
                best = Some((depth, dir));
            }
        };
        if let Some(t) = &self.torso {
            let q = to_neutral(skeleton, world, t.joint, p);
            let d = t.depth_neutral(q);
            if d > 0.0 {
                let k = t
                    .sections
                    .partition_point(|(c, _)| c.y <= q.y)
                    .clamp(1, t.sections.len() - 1);
                let c = t.sections[k].0;
                let out = Vec3::new(q.x - c.x, 0.0, q.z - c.z).normalize_or(Vec3::Z);
                consider(d, out, t.joint);
            }
        }
        if let Some(h) = &self.head {
            let q = to_neutral(skeleton, world, h.joint, p);
            let d = h.depth_neutral(q);
            consider(d, (q - h.centre).normalize_or(Vec3::Z), h.joint);
        }
        if let Some(n) = &self.neck {
            let q = to_neutral(skeleton, world, n.joint, p);
            let d = n.depth_neutral(q);
            let ab = n.b - n.a;
            let t = ((q - n.a).dot(ab) / ab.length_squared().max(1e-9)).clamp(0.0, 1.0);
            consider(d, (q - (n.a + ab * t)).normalize_or(Vec3::Z), n.joint);
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use crate::body::{Body, BodyInput};
    use crate::{Affine3A, Skeleton, Vec3};

    /// The way out of the torso is the shortest: forward from a point near its axis (the
    /// torso is shallower front to back than it is wide), sideways from a point near its
    /// side, and the same on both sides of a symmetric body.
    #[test]
    fn the_torso_is_left_by_the_shortest_way() {
        let sk = Skeleton::canonical(2);
        let body = Body::build(&BodyInput {
            skeleton: &sk,
            sites: &[],
            probe: None,
        });
        let mut world = vec![Affine3A::IDENTITY; sk.len()];
        sk.world_transforms(&sk.neutral_pose(), &mut world);
        let posed = body.volumes.posed(&sk, &world);
        let t = body.volumes.torso.as_ref().unwrap();
        let (c, r) = t.sections[t.sections.len() / 2];
        let up = |_: usize| crate::Quat::IDENTITY;
        let exit = |p: Vec3| posed.depth_and_exit(up, p).map(|(_, d)| d);
        // Near the axis, a hair to either side: forward both times (straight out from the
        // axis it was left, then right).
        for dx in [-0.002, 0.002] {
            let d = exit(c + Vec3::new(dx, 0.0, 0.0)).unwrap();
            assert!(d.z > 0.95, "{d}");
        }
        // Near the left side (+x), sideways, and mirrored on the right.
        let side = r[crate::body::AROUND / 4] * 0.9;
        let l = exit(c + Vec3::new(side, 0.0, 0.0)).unwrap();
        let rt = exit(c + Vec3::new(-side, 0.0, 0.0)).unwrap();
        assert!(l.x > 0.9 && rt.x < -0.9, "{l} {rt}");
        assert!((l.x + rt.x).abs() < 1e-4 && (l.z - rt.z).abs() < 1e-4);
    }
}
