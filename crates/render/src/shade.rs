//! Lighting: three directional lights fixed to the camera (key, fill, rim) plus ambient,
//! with Blinn highlights through Schlick's rational approximation of xᵉ (no `powf`).
//! Four surface points at a time: SSE2 on x86_64, the same arithmetic lane by lane
//! elsewhere.

use crate::camera::Camera;
use hanim::Vec3;

/// Three directional lights in view space (towards the light), with intensities.
const LIGHTS: [([f32; 3], f32); 3] = [
    ([-0.45, 0.55, 0.70], 0.85), // key: upper left, in front
    ([0.60, 0.10, 0.55], 0.35),  // fill: right
    ([0.10, 0.50, -0.85], 0.45), // rim: behind, above
];
const AMBIENT: f32 = 0.22;

/// A highlight fades in over the first 1/`SPECULAR_FADE` of n·l instead of starting at
/// full strength where a light begins to reach the surface: a light from behind (the rim)
/// has its half vector near the surface's normal there, and the cut-off drew a bright
/// patch with a hard edge on the tops of the shoulders.
pub const SPECULAR_FADE: f32 = 5.0;

/// The lights of one frame in world space: direction (towards the light), half vector
/// towards the (constant) view direction, intensity; the view direction; the ambient
/// term.  The GPU viewer shades with the same values.
#[derive(Clone, Copy, Debug)]
pub struct Lights {
    pub lights: [(Vec3, Vec3, f32); 3],
    pub toward_viewer: Vec3,
    pub ambient: f32,
}

/// The lights for a camera: fixed to it, so the avatar is lit alike from every side.
pub fn camera_lights(camera: &Camera) -> Lights {
    let view_inv = camera.view().inverse();
    // The view direction (towards the viewer) for specular highlights: constant over the
    // frame (directional-light shading is then a function of the normal alone).
    let toward_viewer = (camera.eye - camera.target).normalize_or(Vec3::Z);
    Lights {
        // Directions in view space taken to world.
        lights: LIGHTS.map(|(d, i)| {
            let l = view_inv
                .transform_vector3(Vec3::from(d).normalize())
                .normalize();
            (l, (l + toward_viewer).normalize_or_zero(), i)
        }),
        toward_viewer,
        ambient: AMBIENT,
    }
}

/// Four surface points, a lane each: the unnormalised normal with the specular factor,
/// and the linear base colour with the highlight exponent.  Each lane is written as two
/// whole four-float vectors (see [`Points::set`]), so that the four-lane version can load
/// them back at once and transpose them in registers.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Points {
    pub a: [[f32; 4]; 4],
    pub b: [[f32; 4]; 4],
}

impl Points {
    #[inline]
    pub fn set(&mut self, k: usize, n: Vec3, specular: f32, base: [f32; 3], exponent: f32) {
        self.a[k] = [n.x, n.y, n.z, specular];
        self.b[k] = [base[0], base[1], base[2], exponent];
    }

    #[cfg(any(test, not(target_arch = "x86_64")))]
    fn lane(&self, k: usize) -> (Vec3, f32, [f32; 3], f32) {
        let (a, b) = (self.a[k], self.b[k]);
        (Vec3::new(a[0], a[1], a[2]), a[3], [b[0], b[1], b[2]], b[3])
    }
}

/// One point lit (the reference for the four-lane version).
#[cfg(any(test, not(target_arch = "x86_64")))]
#[inline]
pub(crate) fn shade(l: &Lights, n: Vec3, base: [f32; 3], specular: f32, exponent: f32) -> [f32; 3] {
    let len2 = n.length_squared();
    let n = n * if len2 > 0.0 { 1.0 / len2.sqrt() } else { 0.0 };
    let mut diffuse = l.ambient;
    let mut spec = 0.0;
    for &(dir, half, i) in &l.lights {
        let d = n.dot(dir);
        if d > 0.0 {
            diffuse += d * i;
            let x = n.dot(half).max(0.0);
            spec += x / (exponent - exponent * x + x) * i * (d * SPECULAR_FADE).min(1.0);
        }
    }
    let s = spec * specular;
    [
        (base[0] * diffuse + s).min(1.0),
        (base[1] * diffuse + s).min(1.0),
        (base[2] * diffuse + s).min(1.0),
    ]
}

/// Four points lit: red, green and blue, lane by lane.
#[cfg(not(target_arch = "x86_64"))]
pub(crate) fn shade4(l: &Lights, p: &Points) -> [[f32; 4]; 3] {
    let mut out = [[0.0; 4]; 3];
    for k in 0..4 {
        let (n, specular, base, exponent) = p.lane(k);
        let c = shade(l, n, base, specular, exponent);
        for j in 0..3 {
            out[j][k] = c[j];
        }
    }
    out
}

/// A 4x4 transpose: rows in, columns out.
#[cfg(target_arch = "x86_64")]
#[inline]
unsafe fn transpose(
    r0: std::arch::x86_64::__m128,
    r1: std::arch::x86_64::__m128,
    r2: std::arch::x86_64::__m128,
    r3: std::arch::x86_64::__m128,
) -> (
    std::arch::x86_64::__m128,
    std::arch::x86_64::__m128,
    std::arch::x86_64::__m128,
    std::arch::x86_64::__m128,
) {
    use std::arch::x86_64::*;
    let t0 = _mm_unpacklo_ps(r0, r1);
    let t1 = _mm_unpacklo_ps(r2, r3);
    let t2 = _mm_unpackhi_ps(r0, r1);
    let t3 = _mm_unpackhi_ps(r2, r3);
    (
        _mm_movelh_ps(t0, t1),
        _mm_movehl_ps(t1, t0),
        _mm_movelh_ps(t2, t3),
        _mm_movehl_ps(t3, t2),
    )
}

/// Four points lit: red, green and blue, lane by lane.
#[cfg(target_arch = "x86_64")]
pub(crate) fn shade4(l: &Lights, p: &Points) -> [[f32; 4]; 3] {
    use std::arch::x86_64::*;
    // SAFETY: SSE2 is part of the x86_64 baseline; loads and stores are of [f32; 4].
    unsafe {
        let ld = |a: &[f32; 4]| _mm_loadu_ps(a.as_ptr());
        let splat = _mm_set1_ps;
        let dot = |x: __m128, y: __m128, z: __m128, v: Vec3| {
            _mm_add_ps(
                _mm_add_ps(_mm_mul_ps(x, splat(v.x)), _mm_mul_ps(y, splat(v.y))),
                _mm_mul_ps(z, splat(v.z)),
            )
        };
        let zero = _mm_setzero_ps();
        // Lanes to channels: two 4x4 transposes.
        let (mut x, mut y, mut z, specular) =
            transpose(ld(&p.a[0]), ld(&p.a[1]), ld(&p.a[2]), ld(&p.a[3]));
        let (r, g, b, e) = transpose(ld(&p.b[0]), ld(&p.b[1]), ld(&p.b[2]), ld(&p.b[3]));
        let len2 = _mm_add_ps(
            _mm_add_ps(_mm_mul_ps(x, x), _mm_mul_ps(y, y)),
            _mm_mul_ps(z, z),
        );
        let inv = _mm_and_ps(
            _mm_div_ps(splat(1.0), _mm_sqrt_ps(len2)),
            _mm_cmpgt_ps(len2, zero),
        );
        x = _mm_mul_ps(x, inv);
        y = _mm_mul_ps(y, inv);
        z = _mm_mul_ps(z, inv);
        let mut diffuse = splat(l.ambient);
        let mut spec = zero;
        for &(dir, half, i) in &l.lights {
            let d = dot(x, y, z, dir);
            let lit = _mm_cmpgt_ps(d, zero);
            diffuse = _mm_add_ps(diffuse, _mm_and_ps(lit, _mm_mul_ps(d, splat(i))));
            let h = _mm_max_ps(dot(x, y, z, half), zero);
            let s = _mm_div_ps(h, _mm_add_ps(_mm_sub_ps(e, _mm_mul_ps(e, h)), h));
            let fade = _mm_min_ps(_mm_mul_ps(d, splat(SPECULAR_FADE)), splat(1.0));
            spec = _mm_add_ps(
                spec,
                _mm_and_ps(lit, _mm_mul_ps(_mm_mul_ps(s, splat(i)), fade)),
            );
        }
        let s = _mm_mul_ps(spec, specular);
        let mut out = [[0.0f32; 4]; 3];
        for (o, c) in out.iter_mut().zip([r, g, b]) {
            let c = _mm_min_ps(_mm_add_ps(_mm_mul_ps(c, diffuse), s), splat(1.0));
            _mm_storeu_ps(o.as_mut_ptr(), c);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The four-lane version agrees with the one-point version.
    #[test]
    fn four_lanes_agree_with_one() {
        let toward_viewer = Vec3::new(0.1, 0.2, 1.0).normalize();
        let lights = LIGHTS.map(|(d, i)| {
            let d = Vec3::from(d).normalize();
            (d, (d + toward_viewer).normalize(), i)
        });
        let l = Lights {
            lights,
            toward_viewer,
            ambient: AMBIENT,
        };
        let mut seed = 12345u32;
        let mut rnd = || {
            seed = seed.wrapping_mul(1664525).wrapping_add(1013904223);
            (seed >> 8) as f32 / (1u32 << 24) as f32 * 2.0 - 1.0
        };
        for _ in 0..500 {
            let mut p = Points::default();
            for k in 0..4 {
                let n = Vec3::new(rnd() * 3.0, rnd() * 3.0, rnd() * 3.0);
                let base = [rnd().abs(), rnd().abs(), rnd().abs()];
                p.set(k, n, rnd().abs(), base, 4.0 + rnd().abs() * 96.0);
            }
            let four = shade4(&l, &p);
            for k in 0..4 {
                let (n, specular, base, exponent) = p.lane(k);
                let one = shade(&l, n, base, specular, exponent);
                for (o, f) in one.iter().zip(&four) {
                    assert!((o - f[k]).abs() < 1e-5, "{one:?} vs lane {k}");
                }
            }
        }
    }
}
