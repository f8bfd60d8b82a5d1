//! Fast approximations of the few transcendental functions the realiser calls per sample
//! (libm's `atan2` was an eighth of its time).

use glam::{Quat, Vec3};

/// `y.atan2(x)` within 2e-5 rad (a minimax polynomial on the first octant): the volumes
/// look radii up by angle in sectors of 11°, where this error moves a surface by microns,
/// and the exact function was an eighth of the realiser's time.
#[inline]
pub fn fast_atan2(y: f32, x: f32) -> f32 {
    use std::f32::consts::{FRAC_PI_2, PI};
    let (ax, ay) = (x.abs(), y.abs());
    let (lo, hi) = if ax < ay { (ax, ay) } else { (ay, ax) };
    if hi == 0.0 {
        return if x.is_sign_negative() {
            PI.copysign(y)
        } else {
            0.0f32.copysign(y)
        };
    }
    let t = lo / hi;
    let t2 = t * t;
    let mut a = t
        * (0.999_977_26
            + t2 * (-0.332_623_47
                + t2 * (0.193_543_46
                    + t2 * (-0.116_432_87 + t2 * (0.052_653_32 + t2 * -0.011_721_2)))));
    if ay > ax {
        a = FRAC_PI_2 - a;
    }
    if x < 0.0 {
        a = PI - a;
    }
    if y < 0.0 {
        -a
    } else {
        a
    }
}

/// `q.to_scaled_axis()` (the rotation vector) with [`fast_atan2`]: within 4e-5 rad of the
/// exact angle, for the joint limits that split every solved rotation.
#[inline]
pub fn fast_scaled_axis(q: Quat) -> Vec3 {
    let q = if q.w < 0.0 { -q } else { q };
    let v = Vec3::new(q.x, q.y, q.z);
    let len = v.length();
    if len < 1e-7 {
        return v * 2.0;
    }
    v * (2.0 * fast_atan2(len, q.w) / len)
}

#[cfg(test)]
mod tests {
    #[test]
    fn fast_atan2_is_close_everywhere() {
        let mut worst = 0.0f32;
        for i in 0..3600 {
            let a = i as f32 * std::f32::consts::TAU / 3600.0;
            for r in [1e-3f32, 0.3, 7.0] {
                let (y, x) = (a.sin() * r, a.cos() * r);
                let d = (super::fast_atan2(y, x) - y.atan2(x)).abs();
                // The same angle either side of ±π.
                worst = worst.max(d.min((d - std::f32::consts::TAU).abs()));
            }
        }
        assert!(worst < 2e-5, "{worst}");
        assert_eq!(super::fast_atan2(0.0, 1.0), 0.0);
        assert!((super::fast_atan2(0.0, -1.0) - std::f32::consts::PI).abs() < 1e-6);
        assert!((super::fast_atan2(1.0, 0.0) - std::f32::consts::FRAC_PI_2).abs() < 1e-5);
        assert!((super::fast_atan2(-1.0, 0.0) + std::f32::consts::FRAC_PI_2).abs() < 1e-5);
        // Rotation vectors, against glam's.
        for i in 0..2000 {
            let a = i as f32 * 0.0031 - 3.1;
            let axis = glam::Vec3::new((i as f32).sin(), (i as f32 * 0.7).cos(), 0.5).normalize();
            let q = glam::Quat::from_axis_angle(axis, a);
            let d = (super::fast_scaled_axis(q) - q.to_scaled_axis()).length();
            assert!(d < 4e-5, "{a} {d}");
        }
        assert_eq!(
            super::fast_scaled_axis(glam::Quat::IDENTITY),
            glam::Vec3::ZERO
        );
    }
}
