//! Cameras: presets that frame the signing space, and explicit ones.

use avatar::Avatar;
use hanim::{Mat4, Vec3};

/// A perspective camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub eye: Vec3,
    pub target: Vec3,
    pub up: Vec3,
    /// Vertical field of view, radians.
    pub fov_y: f32,
}

/// The named camera presets (`signing` is the default of `gebaar render` and `view`).
pub const PRESETS: &[&str] = &[
    "signing",
    "signing-3q",
    "front",
    "left",
    "right",
    "three-quarter",
    "top",
];

impl Camera {
    /// World to view (right-handed, looking down -z).
    pub fn view(&self) -> Mat4 {
        let f = (self.target - self.eye).normalize_or(Vec3::NEG_Z);
        let s = f
            .cross(self.up)
            .try_normalize()
            .unwrap_or_else(|| f.any_orthonormal_vector());
        let u = s.cross(f);
        Mat4::from_cols(
            hanim::Vec4::new(s.x, u.x, -f.x, 0.0),
            hanim::Vec4::new(s.y, u.y, -f.y, 0.0),
            hanim::Vec4::new(s.z, u.z, -f.z, 0.0),
            hanim::Vec4::new(-s.dot(self.eye), -u.dot(self.eye), f.dot(self.eye), 1.0),
        )
    }

    /// View to clip space; depth 0 at the near plane, 1 at the far plane.
    pub fn projection(&self, aspect: f32) -> Mat4 {
        // 5 cm to 100 m at signing distance; further out for cameras backed off from a
        // large (or oddly scaled) avatar, so that it is not clipped.
        let d = (self.target - self.eye).length();
        let (near, far) = if d.is_finite() {
            ((0.02 * d).max(0.05), (40.0 * d).max(100.0))
        } else {
            (0.05, 100.0)
        };
        let f = 1.0 / (self.fov_y * 0.5).tan();
        let r = far / (near - far);
        Mat4::from_cols(
            hanim::Vec4::new(f / aspect.max(1e-3), 0.0, 0.0, 0.0),
            hanim::Vec4::new(0.0, f, 0.0, 0.0),
            hanim::Vec4::new(0.0, 0.0, r, -1.0),
            hanim::Vec4::new(0.0, 0.0, r * near, 0.0),
        )
    }

    /// A preset framing the signing space of `avatar`: from the waist to above the head,
    /// and as wide as both arms' reach to the sides, in front of the body.
    /// `left` and `right` are the avatar's left and right side.
    ///
    /// `signing` and `signing-3q` (a slight three-quarter view from the avatar's right)
    /// frame the signer as interpreters are filmed: from above the head to the hips, with
    /// the whole signing space in front of the body, so that the face (hairline to chin)
    /// fills at least a fifth of the frame's height.
    pub fn preset(name: &str, avatar: &Avatar, aspect: f32) -> Option<Camera> {
        if let Some(c) = signing_camera(name, avatar, aspect) {
            return Some(c);
        }
        let (centre, half) = signing_space(avatar);
        let fov_y = 30f32.to_radians();
        // Distance so that the box fits both vertically and horizontally.
        let fit = |half_h: f32, half_w: f32| {
            let d_v = half_h / (fov_y * 0.5).tan();
            let fov_x = 2.0 * ((fov_y * 0.5).tan() * aspect).atan();
            let d_h = half_w / (fov_x * 0.5).tan();
            d_v.max(d_h) * 1.08
        };
        let (dir, up) = match name {
            "front" => (Vec3::Z, Vec3::Y),
            "left" => (Vec3::X, Vec3::Y),
            "right" => (Vec3::NEG_X, Vec3::Y),
            "three-quarter" => (Vec3::new(0.55, 0.12, 0.83).normalize(), Vec3::Y),
            "top" => (Vec3::new(0.0, 0.97, 0.25).normalize(), Vec3::NEG_Z),
            _ => return None,
        };
        let (half_h, half_w) = match name {
            "left" | "right" => (half.y, half.z.max(half.x * 0.6)),
            "top" => (half.z.max(0.3), half.x),
            _ => (half.y, half.x),
        };
        let dist = fit(half_h, half_w) + 0.15;
        let up = if name == "top" { Vec3::NEG_Z } else { up };
        let mut cam = Camera {
            eye: centre + dir * dist,
            target: centre,
            up,
            fov_y,
        };
        // An eye inside the avatar's bounds (a non-humanoid or oddly scaled file, a scene
        // with a floor) sees nothing useful: back off along the same direction until the
        // whole bounding sphere fits the narrower field of view.
        let (lo, hi) = avatar.bounds();
        let margin = (hi - lo) * 0.01;
        let inside = cam.eye.cmpge(lo - margin).all() && cam.eye.cmple(hi + margin).all();
        if inside && (hi - lo).is_finite() {
            let c = (lo + hi) * 0.5;
            let r = ((hi - lo) * 0.5).length().max(1e-3);
            let fov_x = 2.0 * ((fov_y * 0.5).tan() * aspect).atan();
            let half = 0.5 * fov_y.min(fov_x);
            cam.target = c;
            cam.eye = c + dir * (r / half.sin() * 1.05);
        }
        Some(cam)
    }
}

/// How far inside the frame's edges (a fraction of its half-height) [`Camera::keep_in_view`]
/// keeps its points.
pub const VIEW_MARGIN: f32 = 0.04;

impl Camera {
    /// This camera, backed off and raised just enough that every one of `points` is in
    /// its frame, at least [`VIEW_MARGIN`] inside the top and side edges (the bottom edge
    /// stays where it is: below the frame are the hands at rest).  The view direction and
    /// field of view are kept; a frame that holds them all already is returned unchanged.
    pub fn keep_in_view(&self, points: &[Vec3], aspect: f32) -> Camera {
        let aspect = if aspect.is_finite() {
            aspect.max(0.05)
        } else {
            1.0
        };
        let points: Vec<Vec3> = points.iter().copied().filter(|p| p.is_finite()).collect();
        let mut cam = *self;
        let tan_v = (self.fov_y * 0.5).tan();
        if points.is_empty() || !(tan_v.is_finite() && tan_v > 0.0) {
            return cam;
        }
        let tan_h = tan_v * aspect;
        // A few rounds: backing off changes how points nearer than the target project.
        for _ in 0..4 {
            let d = (cam.target - cam.eye).length();
            if !(d.is_finite() && d > 1e-6) {
                return cam;
            }
            let f = (cam.target - cam.eye) / d;
            let Some(s) = f.cross(cam.up).try_normalize() else {
                return cam;
            };
            let u = s.cross(f);
            // The frame in the plane through the target, and the points seen in it.
            let (half_h, half_w) = (d * tan_v, d * tan_h);
            let m = 1.0 - VIEW_MARGIN;
            let (mut top, mut side) = (half_h * m, half_w - half_h * VIEW_MARGIN);
            for p in &points {
                let r = *p - cam.eye;
                let z = r.dot(f);
                if z <= 1e-3 {
                    continue;
                }
                let k = d / z;
                top = top.max(r.dot(u) * k);
                side = side.max((r.dot(s) * k).abs());
            }
            let need_top = top / m;
            let need_side = side + half_h * VIEW_MARGIN;
            if need_top <= half_h * (1.0 + 1e-4) && need_side <= half_w * (1.0 + 1e-4) {
                break;
            }
            // The new frame: from the same bottom edge up to the highest point, as wide as
            // the widest, at the frame's aspect.
            let h2 = ((need_top + half_h) * 0.5)
                .max(need_side / aspect)
                .max(half_h);
            let target = cam.target + u * (h2 - half_h);
            let d2 = d * h2 / half_h;
            cam = Camera {
                eye: target - f * d2,
                target,
                ..cam
            };
        }
        cam
    }
}

/// Which joints stand for the hands of a skeleton: each wrist and every joint below it,
/// and each outermost of those with its parent (the fingertips lie one more bone's length
/// beyond their last joints).  Found once per skeleton, used at every pose.
struct HandJoints {
    joints: Vec<usize>,
    tips: Vec<(usize, usize)>,
}

impl HandJoints {
    fn of(skeleton: &hanim::Skeleton) -> HandJoints {
        let n = skeleton.len();
        let mut has_child = vec![false; n];
        for j in 0..n {
            if let Some(p) = skeleton.parent(j) {
                has_child[p] = true;
            }
        }
        let (mut joints, mut tips) = (Vec::new(), Vec::new());
        for name in ["l_wrist", "r_wrist"] {
            let Some(w) = skeleton.find(name) else {
                continue;
            };
            joints.push(w);
            // Joints are parent-before-child: a joint is below the wrist when its parent is.
            let mut below = vec![false; n];
            below[w] = true;
            for j in w + 1..n {
                if let Some(p) = skeleton.parent(j).filter(|&p| below[p]) {
                    below[j] = true;
                    joints.push(j);
                    if !has_child[j] {
                        tips.push((j, p));
                    }
                }
            }
        }
        HandJoints { joints, tips }
    }

    fn points(&self, world: &[hanim::Affine3A], out: &mut Vec<Vec3>) {
        let at = |j: usize| Vec3::from(world[j].translation);
        out.extend(self.joints.iter().map(|&j| at(j)));
        out.extend(self.tips.iter().map(|&(j, p)| at(j) * 2.0 - at(p)));
    }
}

/// Where the hands are in `world` (one pose of `skeleton`): each wrist and every joint
/// below it, and past each outermost joint one more bone's length (the fingertips lie
/// beyond their last joints), added to `out`.  Nothing for a skeleton without wrists.
pub fn hand_points(skeleton: &hanim::Skeleton, world: &[hanim::Affine3A], out: &mut Vec<Vec3>) {
    HandJoints::of(skeleton).points(world, out);
}

/// The most poses of an animation worth giving [`HandsDwelling`]: a minute at 30 a
/// second (a longer animation is posed sparser).
pub const DWELLING_POSES: usize = 1800;

/// How fast (arm lengths a second) a hand may move at a pose that [`HandsDwelling`]
/// keeps: about 1 m/s, faster than a sign's own movements, slower than the middle of a
/// move into or out of a sign.
pub const DWELLING_SPEED: f32 = 1.8;

/// Where the hands dwell over an animation: the points of the hands ([`hand_points`]) at
/// the poses where both wrists move slower than [`DWELLING_SPEED`] — the holds and the
/// sign's own movements, not the fast middle of a move into or out of the sign (which
/// may leave the frame for a few frames).  What a camera keeps in view
/// ([`Camera::keep_in_view`]).  Poses are given one at a time, `dt` seconds apart
/// ([`HandsDwelling::push`]); only the one before is kept.
pub struct HandsDwelling<'s> {
    skeleton: &'s hanim::Skeleton,
    hands: HandJoints,
    wrists: Vec<usize>,
    /// Metres between two poses a dwelling wrist moves less than.
    limit: f32,
    /// The pose before, and how far its wrists moved from the one before it.
    prev: Option<(Vec<hanim::Affine3A>, f32)>,
    points: Vec<Vec3>,
}

impl<'s> HandsDwelling<'s> {
    pub fn new(skeleton: &'s hanim::Skeleton, dt: f32) -> HandsDwelling<'s> {
        let wrists = ["l_wrist", "r_wrist"]
            .iter()
            .filter_map(|n| skeleton.find(n))
            .collect();
        let arm = skeleton
            .find("r_shoulder")
            .zip(skeleton.find("r_wrist"))
            .map_or(0.6, |(a, b)| {
                (skeleton.centres()[a] - skeleton.centres()[b]).length()
            })
            .max(0.05);
        let dt = if dt.is_finite() {
            dt.max(1e-3)
        } else {
            1.0 / 30.0
        };
        HandsDwelling {
            skeleton,
            hands: HandJoints::of(skeleton),
            wrists,
            limit: DWELLING_SPEED * arm * dt,
            prev: None,
            points: Vec::new(),
        }
    }

    /// The next pose (world transforms of the skeleton; others are skipped).
    pub fn push(&mut self, world: &[hanim::Affine3A]) {
        if world.len() != self.skeleton.len() {
            return;
        }
        let at = |w: &[hanim::Affine3A], j: usize| Vec3::from(w[j].translation);
        let step = match &self.prev {
            Some((p, _)) => self
                .wrists
                .iter()
                .map(|&j| at(p, j).distance(at(world, j)))
                .fold(0.0f32, f32::max),
            None => 0.0,
        };
        // The pose before is decided now that both its steps are known.
        if let Some((p, before)) = &self.prev {
            if before.max(step) < self.limit {
                self.hands.points(p, &mut self.points);
            }
        }
        match &mut self.prev {
            Some((p, before)) => {
                p.copy_from_slice(world);
                *before = step;
            }
            None => self.prev = Some((world.to_vec(), 0.0)),
        }
    }

    /// The points of the dwelling poses.
    pub fn finish(mut self) -> Vec<Vec3> {
        if let Some((p, before)) = self.prev.take() {
            if before < self.limit {
                self.hands.points(&p, &mut self.points);
            }
        }
        self.points
    }
}

/// Centre and half-extent of the signing space.
pub fn signing_space(avatar: &Avatar) -> (Vec3, Vec3) {
    let s = &avatar.skeleton;
    let (lo, hi) = avatar.bounds();
    let c = |n: &str| s.find(n).map(|i| s.centres()[i]);
    let top = hi.y + 0.04;
    let waist = c("sacroiliac")
        .or(c("humanoid_root"))
        .map_or(lo.y + (hi.y - lo.y) * 0.5, |p| p.y - 0.05);
    // Arm reach: shoulder to wrist (to fingertips, roughly) on either side.
    let reach = match (c("l_shoulder"), c("l_wrist")) {
        // Signing rarely stretches the arms straight out to the side.
        (Some(sh), Some(w)) => sh.x.abs() + (sh - w).length() * 0.6,
        _ => (hi.x - lo.x) * 0.5,
    };
    let centre = Vec3::new(
        (lo.x + hi.x) * 0.5,
        (top + waist) * 0.5,
        (lo.z + hi.z) * 0.5 + 0.1,
    );
    let half = Vec3::new(
        reach.max(0.3),
        ((top - waist) * 0.5).max(0.3),
        ((hi.z - lo.z) * 0.5 + 0.25).max(0.3),
    );
    (centre, half)
}

/// The `signing` and `signing-3q` cameras.
fn signing_camera(name: &str, avatar: &Avatar, aspect: f32) -> Option<Camera> {
    let dir = match name {
        "signing" => Vec3::new(0.0, 0.04, 1.0).normalize(),
        // About 22° toward the avatar's right (its dominant hand for most signers).
        "signing-3q" => Vec3::new(-0.37, 0.04, 0.93).normalize(),
        _ => return None,
    };
    let s = &avatar.skeleton;
    let (lo, hi) = avatar.bounds();
    let c = |n: &str| s.find(n).map(|i| s.centres()[i]);
    let height = (hi.y - lo.y).max(0.1);
    // Top of the head (the highest geometry, or where a head of H-Anim proportions ends),
    // and the hips.
    let top = hi.y;
    let hips = c("l_hip")
        .zip(c("r_hip"))
        .map(|(l, r)| (l.y + r.y) * 0.5)
        .or(c("sacroiliac").map(|p| p.y))
        .unwrap_or(lo.y + height * 0.53);
    let y0 = hips - height * 0.015;
    let y1 = top + height * 0.02;
    let half_h = ((y1 - y0) * 0.5).max(0.05);
    // Width: both hands' reach in front of the chest (elbows bent), with a margin.
    let half_w = match (c("l_shoulder"), c("r_shoulder")) {
        (Some(l), Some(r)) => ((l.x - r.x).abs() * 0.5 + (height * 0.15)).max(half_h * 0.6),
        _ => (hi.x - lo.x) * 0.35,
    };
    let mid_x = match (c("l_shoulder"), c("r_shoulder")) {
        (Some(l), Some(r)) => (l.x + r.x) * 0.5,
        _ => (lo.x + hi.x) * 0.5,
    };
    // The plane the frame is fitted in: the front of the chest, where the hands sign.
    let front = c("skullbase").map_or(hi.z, |p| p.z + height * 0.05);
    let centre = Vec3::new(mid_x, (y0 + y1) * 0.5, front);
    let fov_y = 24f32.to_radians();
    let t = (fov_y * 0.5).tan();
    let d_v = half_h / t;
    let d_h = half_w / (t * aspect.max(0.1));
    let dist = d_v.max(d_h);
    Some(Camera {
        eye: centre + dir * dist,
        target: centre,
        up: Vec3::Y,
        fov_y,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn avatar(box_size: f32) -> Avatar {
        let text = format!(
            "#VRML V2.0 utf8\nDEF h Humanoid {{ name \"h\" humanoidBody [ DEF r Joint {{ name \"humanoid_root\" center 0 0.9 0 children [ Shape {{ geometry Box {{ size {box_size} {box_size} {box_size} }} }} ] }} ] }}\n"
        );
        avatar::load_str(&text, "t.wrl", avatar::Limits::default()).unwrap()
    }

    fn inside(a: &Avatar, p: Vec3) -> bool {
        let (lo, hi) = a.bounds();
        p.cmpge(lo).all() && p.cmple(hi).all()
    }

    fn ndc(c: &Camera, p: Vec3, aspect: f32) -> (f32, f32) {
        let q = c.projection(aspect) * c.view() * hanim::Vec4::from((p, 1.0));
        (q.x / q.w, q.y / q.w)
    }

    /// A frame that holds its points already is kept as it is; one they leave grows just
    /// enough to hold them, inside the margin, with its bottom edge where it was.
    #[test]
    fn keep_in_view_grows_the_frame_up_and_out_only_as_needed() {
        let aspect = 4.0 / 3.0;
        let cam = Camera {
            eye: Vec3::new(0.0, 1.3, 2.5),
            target: Vec3::new(0.0, 1.3, 0.1),
            up: Vec3::Y,
            fov_y: 24f32.to_radians(),
        };
        let inside = [Vec3::new(0.1, 1.4, 0.3), Vec3::new(-0.2, 1.0, 0.2)];
        assert_eq!(cam.keep_in_view(&inside, aspect), cam);
        assert_eq!(cam.keep_in_view(&[], aspect), cam);
        // A hand above the head, one far out to the side, one below the frame (at rest),
        // and one behind the camera (ignored).
        let points = [
            Vec3::new(-0.1, 2.05, 0.05),
            Vec3::new(0.75, 1.5, 0.3),
            Vec3::new(0.2, 0.2, 0.1),
            Vec3::new(0.0, 1.3, 3.0),
            Vec3::new(f32::NAN, 0.0, 0.0),
        ];
        let grown = cam.keep_in_view(&points, aspect);
        assert_eq!(grown.fov_y, cam.fov_y);
        let dir = |c: &Camera| (c.target - c.eye).normalize();
        assert!(dir(&grown).abs_diff_eq(dir(&cam), 1e-5));
        for p in &points[..2] {
            let (x, y) = ndc(&grown, *p, aspect);
            assert!(y <= 1.0 - VIEW_MARGIN + 1e-3, "{p}: {y}");
            assert!(x.abs() <= 1.0 - VIEW_MARGIN / aspect + 1e-2, "{p}: {x}");
        }
        // Snug: the highest point is near the top edge, not far below it.
        let (_, y) = ndc(&grown, points[0], aspect);
        assert!(y > 0.85, "{y}");
        // The bottom edge in the target's plane stays where it was.
        let d = (cam.target - cam.eye).length();
        let bottom = cam.target - Vec3::Y * d * (cam.fov_y * 0.5).tan();
        let (_, yb) = ndc(&grown, bottom, aspect);
        assert!((yb + 1.0).abs() < 1e-3, "{yb}");
    }

    /// The hands' points: each wrist, the joints below it and one bone past each
    /// outermost joint.
    #[test]
    fn hand_points_reach_past_the_last_finger_joints() {
        let a = avatar::default_avatar::default_avatar();
        let sk = &a.skeleton;
        let mut world = vec![hanim::Affine3A::IDENTITY; sk.len()];
        sk.world_transforms(&sk.neutral_pose(), &mut world);
        let mut pts = Vec::new();
        hand_points(sk, &world, &mut pts);
        let tip = sk.find("r_carpal_distal_interphalangeal_3").unwrap();
        let wrist = sk.find("r_wrist").unwrap();
        let at = |j: usize| Vec3::from(world[j].translation);
        assert!(pts.contains(&at(wrist)) && pts.contains(&at(tip)));
        // Some point lies beyond the middle finger's last joint, away from the wrist.
        let reach = (at(tip) - at(wrist)).length();
        assert!(pts.iter().any(|p| (*p - at(wrist)).length() > reach + 0.01));
        // Nothing from a skeleton without wrists.
        let b = avatar(0.5);
        let mut w = vec![hanim::Affine3A::IDENTITY; b.skeleton.len()];
        b.skeleton
            .world_transforms(&b.skeleton.neutral_pose(), &mut w);
        let mut none = Vec::new();
        hand_points(&b.skeleton, &w, &mut none);
        assert!(none.is_empty());
    }

    /// Poses where a wrist moves fast are left out; held ones are kept, the first and
    /// last included.
    #[test]
    fn hands_dwelling_leaves_out_the_fast_poses() {
        let a = avatar::default_avatar::default_avatar();
        let sk = &a.skeleton;
        let mut pose = sk.neutral_pose();
        let mut world = vec![hanim::Affine3A::IDENTITY; sk.len()];
        let shoulder = sk.find("r_shoulder").unwrap();
        let per_pose = {
            let mut w = Vec::new();
            sk.world_transforms(&pose, &mut world);
            hand_points(sk, &world, &mut w);
            w.len()
        };
        // Held, then swung up fast over three poses, then held high.
        let angles = [0.0f32, 0.0, 0.0, 1.0, 2.0, 3.0, 3.0, 3.0];
        let mut d = HandsDwelling::new(sk, 1.0 / 30.0);
        for a in angles {
            pose.rotations[shoulder] = hanim::Quat::from_rotation_z(a);
            sk.world_transforms(&pose, &mut world);
            d.push(&world);
        }
        d.push(&world[..3]);
        let pts = d.finish();
        // Poses 0, 1 (held), 6, 7 (held high); 2 and 5 are next to a fast step.
        assert_eq!(pts.len(), 4 * per_pose);
    }

    /// A camera that would stand inside the avatar's bounds backs off to frame them all.
    #[test]
    fn presets_back_off_from_inside_the_bounds() {
        let small = avatar(0.5);
        for name in PRESETS {
            let c = Camera::preset(name, &small, 4.0 / 3.0).unwrap();
            assert!(!inside(&small, c.eye), "{name}");
        }
        // 40 m across: every preset's signing-space eye would be inside.
        let big = avatar(40.0);
        for name in PRESETS {
            let c = Camera::preset(name, &big, 4.0 / 3.0).unwrap();
            assert!(!inside(&big, c.eye), "{name}: {:?}", c.eye);
            let (lo, hi) = big.bounds();
            let r = ((hi - lo) * 0.5).length();
            assert!((c.eye - c.target).length() > r, "{name}");
            // Not clipped by the far plane either.
            let clip = c.projection(4.0 / 3.0) * c.view() * hanim::Vec4::from((lo, 1.0));
            assert!(clip.z / clip.w <= 1.0, "{name}: {clip:?}");
        }
    }
}
