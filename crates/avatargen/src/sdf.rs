//! Signed distance primitives and blends (metres; negative inside).
//!
//! The shapes are the textbook ones: tapered capsules (a segment with a radius varying
//! linearly along it, optionally flattened across one direction) and ellipsoids (the usual
//! first-order approximation of their distance).  Blends: `smin` is the polynomial smooth
//! minimum (it rounds the junction of two surfaces over a width `k`), `smax` its dual for
//! carving.

use hanim::Vec3;

/// A primitive shape.
#[derive(Clone, Copy, Debug)]
pub enum Shape {
    /// Segment `a`–`b`, radius `ra` at `a` to `rb` at `b`; the cross-section is squashed by
    /// `flat` (< 1 flattens) along `across` (a unit vector perpendicular to the segment).
    Capsule {
        a: Vec3,
        b: Vec3,
        ra: f32,
        rb: f32,
        across: Vec3,
        flat: f32,
    },
    /// Centre and semi-axes along the unit axes `ax`, `ay`, `az` (orthonormal).
    Ellipsoid {
        c: Vec3,
        r: Vec3,
        ax: Vec3,
        ay: Vec3,
        az: Vec3,
    },
}

impl Shape {
    pub fn capsule(a: Vec3, b: Vec3, ra: f32, rb: f32) -> Shape {
        let d = (b - a).normalize_or(Vec3::Y);
        Shape::Capsule {
            a,
            b,
            ra,
            rb,
            across: d.any_orthonormal_vector(),
            flat: 1.0,
        }
    }

    /// A capsule flattened to `flat` of its radius along `across` (made perpendicular to
    /// the segment here).
    pub fn flat_capsule(a: Vec3, b: Vec3, ra: f32, rb: f32, across: Vec3, flat: f32) -> Shape {
        let d = (b - a).normalize_or(Vec3::Y);
        let across = (across - d * across.dot(d)).normalize_or(d.any_orthonormal_vector());
        Shape::Capsule {
            a,
            b,
            ra,
            rb,
            across,
            flat,
        }
    }

    pub fn ellipsoid(c: Vec3, r: Vec3) -> Shape {
        Shape::Ellipsoid {
            c,
            r,
            ax: Vec3::X,
            ay: Vec3::Y,
            az: Vec3::Z,
        }
    }

    /// An ellipsoid whose `r.y` axis points along `up` and `r.z` axis as near `fwd` as
    /// perpendicularity allows.
    pub fn oriented_ellipsoid(c: Vec3, r: Vec3, up: Vec3, fwd: Vec3) -> Shape {
        let ay = up.normalize();
        let az = (fwd - ay * fwd.dot(ay)).normalize();
        let ax = ay.cross(az);
        Shape::Ellipsoid { c, r, ax, ay, az }
    }

    #[inline]
    pub fn distance(&self, p: Vec3) -> f32 {
        match *self {
            Shape::Capsule {
                a,
                b,
                ra,
                rb,
                across,
                flat,
            } => {
                let ba = b - a;
                let pa = p - a;
                let l2 = ba.length_squared().max(1e-12);
                let t = (pa.dot(ba) / l2).clamp(0.0, 1.0);
                let q = pa - ba * t;
                let r = ra + (rb - ra) * t;
                if flat == 1.0 {
                    q.length() - r
                } else {
                    let u = q.dot(across);
                    let rest = q - across * u;
                    let q2 = rest + across * (u / flat);
                    (q2.length() - r) * flat
                }
            }
            Shape::Ellipsoid { c, r, ax, ay, az } => {
                let d = p - c;
                let l = Vec3::new(d.dot(ax), d.dot(ay), d.dot(az));
                let k0 = (l / r).length();
                let k1 = (l / (r * r)).length();
                if k1 < 1e-9 {
                    -r.min_element()
                } else {
                    k0 * (k0 - 1.0) / k1
                }
            }
        }
    }

    /// A box that contains the shape.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        match *self {
            Shape::Capsule { a, b, ra, rb, .. } => {
                let r = ra.max(rb);
                (a.min(b) - Vec3::splat(r), a.max(b) + Vec3::splat(r))
            }
            Shape::Ellipsoid { c, r, .. } => {
                let m = r.max_element();
                (c - Vec3::splat(m), c + Vec3::splat(m))
            }
        }
    }

    /// A rough size (for blending widths).
    pub fn radius(&self) -> f32 {
        match *self {
            Shape::Capsule { ra, rb, flat, .. } => ra.max(rb) * flat.max(0.5),
            Shape::Ellipsoid { r, .. } => r.min_element(),
        }
    }
}

/// Polynomial smooth minimum with blend width `k` (the plain minimum for `k` ≤ 0).
#[inline]
pub fn smin(a: f32, b: f32, k: f32) -> f32 {
    if k <= 0.0 {
        return a.min(b);
    }
    let h = (k - (a - b).abs()).max(0.0) / k;
    a.min(b) - h * h * k * 0.25
}

/// Smooth maximum (carving with `smax(a, -b, k)`).
#[inline]
pub fn smax(a: f32, b: f32, k: f32) -> f32 {
    -smin(-a, -b, k)
}

/// 1 below `e0`, 0 above `e1`, smooth in between (works for `e0 > e1` too).
#[inline]
pub fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}
