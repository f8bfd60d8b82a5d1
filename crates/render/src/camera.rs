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
