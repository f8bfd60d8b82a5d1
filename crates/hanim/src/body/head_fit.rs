//! Fitting the H-Anim default head to an avatar's head surface.
//!
//! The default feature points of the head (sellion, tragion, infraorbitale, gonion,
//! supramenton, skull vertex) are given on the H-Anim default body. Carried by the
//! skullbase joint and scaled by the body's size they land well only on an avatar whose head
//! sits on its skullbase as the default body's does and is as large relative to its spine.
//! Real avatars differ: JinLOA4 has its skullbase at the base of the skull, 9 cm below its
//! eyes (the default body has it at eye height), and a head three times as wide as the
//! default's scaled by its spine, so the scaled points fell into the neck. When the avatar
//! has head geometry, the head is measured with rays (the top, the lowest point of the
//! chin, the width at the ears, the depth at the sellion, and the eyes' height from the
//! eyeball joints when the skeleton has them), and the default points the file does not
//! give itself are mapped by a per-axis fit of the default head onto it.

use super::{ProbePart, SurfaceProbe};
use glam::Vec3;

/// The default body's head measures (metres, the H-Anim default body).
mod default_head {
    /// Skull vertex height.
    pub const TOP: f32 = 1.7504;
    /// Lowest point of the chin (menton): 2.6 cm below the supramenton.
    pub const CHIN: f32 = 1.515;
    /// The eyeball joints' height.
    pub const EYES: f32 = 1.6332;
    /// Sellion height and depth.
    pub const SELLION_Y: f32 = 1.6316;
    pub const SELLION_Z: f32 = 0.0852;
    /// The back of the head at the sellion's height: a head length (glabella to
    /// opisthocranion) of about 19 cm.
    pub const BACK_Z: f32 = -0.100;
    /// Tragion height and the head's half width and centre there (the tragia lie on the
    /// side of the head).
    pub const EARS_Y: f32 = 1.6348;
    pub const HALF_WIDTH: f32 = 0.0693;
    pub const CENTRE_X: f32 = 0.0047;
}

/// A map from the default body's head onto an avatar's.
#[derive(Clone, Copy, Debug)]
pub(crate) struct HeadFit {
    /// Heights: default → avatar at the chin, (the eyes,) the top.
    ys: [(f32, f32); 3],
    n: usize,
    cx: f32,
    sx: f32,
    cz: f32,
    sz: f32,
}

impl HeadFit {
    /// Measures the head around the head joint centre `skull` (with the body's scale `s`
    /// and the eyeball joints' centres when present). `None` when the head has no geometry
    /// or its measures are implausible for a head of this body.
    pub(crate) fn measure(
        probe: &dyn SurfaceProbe,
        skull: Vec3,
        s: f32,
        eyes: Option<(Vec3, Vec3)>,
    ) -> Option<HeadFit> {
        let cast = |o: Vec3, d: Vec3, max: f32| probe.cast(ProbePart::Head, o, d, max);
        let far = 1.0 * s;
        // The top: rays down over the skull, the highest hit.
        let top = [-0.04f32, 0.0, 0.04, 0.08]
            .iter()
            .filter_map(|dz| {
                let o = Vec3::new(skull.x, skull.y + far, skull.z + dz * s);
                cast(o, Vec3::NEG_Y, 2.0 * far).map(|(d, _)| o.y - d)
            })
            .fold(f32::NEG_INFINITY, f32::max);
        if !top.is_finite() {
            return None;
        }
        // The chin: the lowest of the rays from in front that meet the head, scanning down
        // from the top without a gap.
        let step = 0.005 * s;
        let front_at = |y: f32| {
            let o = Vec3::new(skull.x, y, skull.z + far);
            cast(o, Vec3::NEG_Z, 2.0 * far).map(|(d, _)| o.z - d)
        };
        // A head whose geometry runs on down past where any chin is (a neck or a collar
        // modelled with the skull) has no chin to find: no fit.
        let mut y = top - step;
        let mut chin = None;
        let mut ended = false;
        let mut gap = 0;
        while y > skull.y - 0.3 * s {
            if front_at(y).is_some() {
                chin = Some(y);
                gap = 0;
            } else if chin.is_some() {
                gap += 1;
                if gap > 2 {
                    ended = true;
                    break;
                }
            }
            y -= step;
        }
        if !ended {
            return None;
        }
        let chin = chin?;
        let height = top - chin;
        let default_height = default_head::TOP - default_head::CHIN;
        // A head is a head: between half and four times the scaled default (cartoon heads are
        // large: JinLOA4's is three times as wide).
        if !(height > 0.5 * s * default_height && height < 4.0 * s * default_height) {
            return None;
        }
        let mut ys = [(default_head::CHIN, chin), (0.0, 0.0), (0.0, 0.0)];
        let mut n = 1;
        if let Some((l, r)) = eyes {
            let ey = (l.y + r.y) * 0.5;
            if ey > chin + 0.25 * height && ey < top - 0.2 * height {
                ys[n] = (default_head::EYES, ey);
                n += 1;
            }
        }
        ys[n] = (default_head::TOP, top);
        n += 1;
        let mut fit = HeadFit {
            ys,
            n,
            cx: skull.x,
            sx: s,
            cz: skull.z,
            sz: s,
        };
        // Depth at the sellion's height: front and back.
        let ysel = fit.y(default_head::SELLION_Y);
        let front = front_at(ysel)?;
        let o = Vec3::new(skull.x, ysel, skull.z - far);
        let back = cast(o, Vec3::Z, 2.0 * far).map(|(d, _)| o.z + d)?;
        let depth = front - back;
        let default_depth = default_head::SELLION_Z - default_head::BACK_Z;
        if !(depth > 0.4 * s * default_depth && depth < 4.0 * s * default_depth) {
            return None;
        }
        fit.sz = depth / default_depth;
        fit.cz = front - default_head::SELLION_Z * fit.sz;
        // Width at the ears' height, through the middle of the head's depth.
        let year = fit.y(default_head::EARS_Y);
        let zmid = (front + back) * 0.5;
        let side = |sign: f32| {
            let o = Vec3::new(skull.x + sign * far, year, zmid);
            cast(o, Vec3::X * -sign, 2.0 * far).map(|(d, _)| o.x - sign * d)
        };
        let (l, r) = (side(1.0)?, side(-1.0)?);
        let half = (l - r) * 0.5;
        if !(half > 0.4 * s * default_head::HALF_WIDTH && half < 4.0 * s * default_head::HALF_WIDTH)
        {
            return None;
        }
        fit.sx = half / default_head::HALF_WIDTH;
        fit.cx = (l + r) * 0.5 - default_head::CENTRE_X * fit.sx;
        Some(fit)
    }

    /// The avatar height of a default-body height: piecewise linear through the anchors,
    /// extended beyond them with the nearest piece's slope.
    fn y(&self, y: f32) -> f32 {
        let a = &self.ys[..self.n];
        let i = if a.len() < 3 || y < a[1].0 { 0 } else { 1 };
        let (d0, v0) = a[i];
        let (d1, v1) = a[(i + 1).min(a.len() - 1)];
        if (d1 - d0).abs() < 1e-6 {
            return v0;
        }
        v0 + (y - d0) * (v1 - v0) / (d1 - d0)
    }

    /// The avatar point of a point of the default body's head.
    pub(crate) fn map(&self, p: Vec3) -> Vec3 {
        Vec3::new(
            self.cx + p.x * self.sx,
            self.y(p.y),
            self.cz + p.z * self.sz,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A head that is an ellipsoid.
    struct Ellipsoid {
        centre: Vec3,
        radii: Vec3,
    }

    impl SurfaceProbe for Ellipsoid {
        fn cast(&self, part: ProbePart, o: Vec3, d: Vec3, max: f32) -> Option<(f32, Vec3)> {
            if part != ProbePart::Head {
                return None;
            }
            let oc = (o - self.centre) / self.radii;
            let dd = d / self.radii;
            let a = dd.dot(dd);
            let b = 2.0 * oc.dot(dd);
            let c = oc.dot(oc) - 1.0;
            let disc = b * b - 4.0 * a * c;
            if disc < 0.0 {
                return None;
            }
            let t = (-b - disc.sqrt()) / (2.0 * a);
            (t > 0.0 && t <= max).then(|| (t, -d))
        }
    }

    #[test]
    fn a_head_twice_the_size_maps_the_default_points_onto_it() {
        // The default head as an ellipsoid, and one twice as large a metre lower.
        let def = Ellipsoid {
            centre: Vec3::new(
                default_head::CENTRE_X,
                (default_head::TOP + default_head::CHIN) * 0.5,
                (default_head::SELLION_Z + default_head::BACK_Z) * 0.5,
            ),
            radii: Vec3::new(
                default_head::HALF_WIDTH,
                (default_head::TOP - default_head::CHIN) * 0.5,
                (default_head::SELLION_Z - default_head::BACK_Z) * 0.5,
            ),
        };
        let big = Ellipsoid {
            centre: def.centre * Vec3::new(1.0, 0.0, 1.0) + Vec3::Y * (def.centre.y - 1.0),
            radii: def.radii * 2.0,
        };
        let skull = big.centre - Vec3::Y * 0.05;
        let fit = HeadFit::measure(&big, skull, 1.0, None).expect("a head");
        // The top and the chin land within the scan step, and a point on the default
        // head's front lands on the big head's front.
        let top = fit.map(Vec3::new(0.0, default_head::TOP, 0.0)).y;
        assert!((top - (big.centre.y + big.radii.y)).abs() < 0.012, "{top}");
        let chin = fit.map(Vec3::new(0.0, default_head::CHIN, 0.0)).y;
        assert!(
            (chin - (big.centre.y - big.radii.y)).abs() < 0.012,
            "{chin}"
        );
        let ear = fit.map(Vec3::new(
            default_head::CENTRE_X + default_head::HALF_WIDTH,
            def.centre.y,
            def.centre.z,
        ));
        assert!(
            (ear - (big.centre + Vec3::X * big.radii.x)).length() < 0.02,
            "{ear}"
        );
        // A head that runs on down into the body (its neck modelled with it): no fit.
        let tall = Ellipsoid {
            centre: big.centre - Vec3::Y * 0.4,
            radii: big.radii + Vec3::Y * 0.6,
        };
        assert!(HeadFit::measure(&tall, skull, 1.0, None).is_none());
        // Nothing to measure: no fit.
        let none = Ellipsoid {
            centre: Vec3::splat(100.0),
            radii: Vec3::splat(0.1),
        };
        assert!(HeadFit::measure(&none, skull, 1.0, None).is_none());
    }
}
