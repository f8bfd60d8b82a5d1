//! Eyes, upper lids and brows: rigid pieces on the H-Anim face joints.
//!
//! * Eyeballs (white, iris, pupil) turn with `l_/r_eyeball_joint` about their centre.
//! * Each upper lid is a thin spherical shell just outside the eyeball, on
//!   `l_/r_eyelid_joint` (at the eye's centre), cut to the eye's opening in the skin slice
//!   by slice: open, its edge is the rim of the upper lid; turned about +x by
//!   [`LID_CLOSED`] it covers the whole opening down past the lower lid.
//! * Brows lie on the brow ridge, on `l_/r_eyebrow_joint` (placed at the middle of the brow
//!   on the skin); the skin under them is weighted to the same joint, so they move together.

use crate::body::{finger_layout, hand_dir, hand_point, Body, EYE_RADIUS};
use avatar::{Material, Mesh};
use hanim::{Skeleton, SkeletonBuilder, Vec3};

/// The eyelid joint's rotation about x that closes the eye (radians).
pub use avatar::default_avatar::LID_CLOSED;

const EYE_WHITE: [f32; 3] = [0.93, 0.92, 0.89];
const IRIS: [f32; 3] = [0.28, 0.18, 0.10];
const PUPIL: [f32; 3] = [0.03, 0.03, 0.03];
const BROW: [f32; 3] = [0.23, 0.15, 0.10];
const LID: [f32; 3] = [0.74, 0.53, 0.42];

fn mat(c: [f32; 3], shininess: f32, specular: f32) -> Material {
    Material {
        diffuse: c,
        specular: [specular; 3],
        shininess,
        transparency: 0.0,
        double_sided: false,
        texture: None,
    }
}

/// The lid's sphere around the eye's centre, in coordinates that suit a turn about x:
/// `alpha` is the angle out of the eye's median (yz) plane, `phi` the angle about x from
/// straight ahead (+z), positive upward.  The eyelid joint's turn about x by `theta`
/// moves a point from `phi` to `phi - theta` and leaves `alpha` alone.
fn lid_point(c: Vec3, r: f32, alpha: f32, phi: f32) -> (Vec3, Vec3) {
    let d = Vec3::new(
        alpha.sin(),
        alpha.cos() * phi.sin(),
        alpha.cos() * phi.cos(),
    );
    (c + d * r, d)
}

/// The upper lid: a piece of the sphere of radius `r` around the eye's centre `c`, shaped
/// after the eye's opening in the skin.  For each slice `alpha` the opening is found on
/// the sphere itself (where the body's distance field is outside the skin); open, the
/// lid's edge lies at the opening's upper border and the rest of it under the skin above;
/// turned down by [`LID_CLOSED`] it reaches past the opening's lower border, so every
/// ray through the opening meets it.  Where an opening is taller than the turn can cover
/// (only near the corners) the open lid droops over its top.
fn upper_lid(body: &Body, c: Vec3, r: f32) -> (Vec<Vec3>, Vec<Vec3>, Vec<[u32; 3]>) {
    // Slices out to 82° from the median plane; the opening's corners lie beyond the
    // eyeball there (its pink inside shows, not the white).
    let (na, nphi) = (32usize, 24usize);
    let alpha_max = 1.43f32;
    // Margins (radians): the open edge sits a little below the opening's top (a lid
    // margin over the top of the iris), the closed edge well under the lower border, the
    // lid's back well under the skin above.
    let (edge_in, below, behind) = (0.04f32, 0.10f32, 0.15f32);
    // The opening on each slice: the run of angles around straight ahead where the
    // sphere is outside the skin.
    let steps = 720;
    let phi_at = |k: usize| -1.5 + 3.0 * k as f32 / steps as f32;
    let mut bounds: Vec<Option<(f32, f32)>> = (0..=na)
        .map(|i| {
            let alpha = -alpha_max + 2.0 * alpha_max * i as f32 / na as f32;
            let open: Vec<bool> = (0..=steps)
                .map(|k| body.distance(lid_point(c, r, alpha, phi_at(k)).0, None) > -0.0004)
                .collect();
            // The run nearest straight ahead (phi = 0).
            let mid = steps / 2;
            let start = (0..=steps / 2)
                .flat_map(|d| [mid + d, mid - d])
                .find(|&k| open[k])?;
            let (mut lo, mut hi) = (start, start);
            while lo > 0 && open[lo - 1] {
                lo -= 1;
            }
            while hi < steps && open[hi + 1] {
                hi += 1;
            }
            Some((phi_at(lo), phi_at(hi)))
        })
        .collect();
    // Slices without an opening (under the skin) take their neighbours' borders.
    for i in 0..bounds.len() {
        if bounds[i].is_none() {
            let near = (1..bounds.len()).find_map(|d| {
                [i.checked_sub(d), Some(i + d)]
                    .into_iter()
                    .flatten()
                    .find_map(|j| bounds.get(j).copied().flatten())
            });
            bounds[i] = Some(near.unwrap_or((0.0, 0.5)));
        }
    }
    let (mut p, mut nn, mut t) = (Vec::new(), Vec::new(), Vec::new());
    for (i, b) in bounds.iter().enumerate() {
        let (low, up) = b.expect("filled");
        let alpha = -alpha_max + 2.0 * alpha_max * i as f32 / na as f32;
        let edge = (up - edge_in).min(low + LID_CLOSED - below);
        let back = up + LID_CLOSED + behind;
        for k in 0..=nphi {
            let phi = edge + (back - edge) * k as f32 / nphi as f32;
            let (q, d) = lid_point(c, r, alpha, phi);
            p.push(q);
            nn.push(d);
        }
    }
    for i in 0..na {
        for k in 0..nphi {
            let a = (i * (nphi + 1) + k) as u32;
            let b = a + 1;
            let cc = a + (nphi + 1) as u32;
            let d = cc + 1;
            // Outward: alpha grows toward +x, phi toward +y.
            t.push([a, d, b]);
            t.push([a, cc, d]);
        }
    }
    // Wind every triangle outward from the eye.
    for tri in &mut t {
        let (x, y, z) = (p[tri[0] as usize], p[tri[1] as usize], p[tri[2] as usize]);
        if (y - x).cross(z - x).dot(x - c) < 0.0 {
            tri.swap(1, 2);
        }
    }
    (p, nn, t)
}

fn cap(
    c: Vec3,
    r: f32,
    polar: f32,
    rings: usize,
    segs: usize,
) -> (Vec<Vec3>, Vec<Vec3>, Vec<[u32; 3]>) {
    let (mut p, mut nn, mut t) = (vec![c + Vec3::Z * r], vec![Vec3::Z], Vec::new());
    for i in 1..=rings {
        let th = polar * i as f32 / rings as f32;
        for j in 0..segs {
            let a = std::f32::consts::TAU * j as f32 / segs as f32;
            let d = Vec3::new(th.sin() * a.cos(), th.sin() * a.sin(), th.cos());
            p.push(c + d * r);
            nn.push(d);
        }
    }
    for j in 0..segs {
        let (a, b) = (1 + j as u32, 1 + ((j + 1) % segs) as u32);
        t.push([0, a, b]);
    }
    for i in 1..rings {
        for j in 0..segs {
            let a = (1 + (i - 1) * segs + j) as u32;
            let b = (1 + (i - 1) * segs + (j + 1) % segs) as u32;
            let c2 = a + segs as u32;
            let d = b + segs as u32;
            t.push([a, c2, d]);
            t.push([a, d, b]);
        }
    }
    (p, nn, t)
}

/// The brow's centre line on the skin (inner to outer end), with half widths.
pub fn brow_line(body: &Body, side: usize) -> Vec<(Vec3, Vec3, f32)> {
    let s = if side == 0 { 1.0 } else { -1.0 };
    let eye = body.sides[side].eye;
    let n = 14;
    (0..=n)
        .filter_map(|i| {
            let t = i as f32 / n as f32;
            let x = 0.013 + 0.040 * t;
            let y = eye.y + 0.0150 + 0.0055 * (std::f32::consts::PI * (t * 0.85 + 0.1)).sin()
                - 0.004 * t * t;
            let hit = body.cast(Vec3::new(x * s, y, 0.25), Vec3::NEG_Z)?;
            let nrm = body.gradient(hit, None);
            let half = 0.0018 * (1.0 - t) + 0.0007 * t;
            Some((hit, nrm, half))
        })
        .collect()
}

/// The skeleton with the brow joints moved onto the middle of the brows.
pub fn skeleton_with_face(body: &Body) -> Skeleton {
    let sk = &body.skeleton;
    let mut b = SkeletonBuilder::new();
    for i in 0..sk.len() {
        let name = sk.name(i);
        let mut c = sk.centres()[i];
        for (side, pre) in [(0usize, "l_"), (1, "r_")] {
            if name == format!("{pre}eyebrow_joint") {
                let line = brow_line(body, side);
                c = line[line.len() / 2].0;
            }
        }
        b.add(name, sk.parent(i), c).expect("same skeleton");
    }
    b.build()
}

/// Whether `p` (in the modelling pose) is on a fingernail (the back of a distal phalanx,
/// near its end).
pub fn on_nail(body: &Body, p: Vec3) -> Option<bool> {
    static DIGITS: std::sync::OnceLock<Vec<crate::body::Digit>> = std::sync::OnceLock::new();
    let digits = DIGITS.get_or_init(finger_layout);
    for side in 0..2 {
        let wrist = crate::body::model_point(
            side,
            body.skeleton.centres()[body.skeleton.find(if side == 0 {
                "l_radiocarpal"
            } else {
                "r_radiocarpal"
            })?],
        );
        if (p - wrist).length() > 0.22 {
            continue;
        }
        for (k, dg) in digits.iter().enumerate() {
            let mut q = dg.base;
            for s in 0..dg.dirs.len() - 1 {
                q += dg.dirs[s] * dg.lengths[s];
            }
            let last = dg.dirs.len() - 1;
            let a = hand_point(side, q);
            let dir = hand_dir(side, dg.dirs[last]);
            let len = dg.lengths[last];
            let t = (p - a).dot(dir);
            if t < len * 0.42 || t > len - 0.0035 {
                continue;
            }
            let radial = p - a - dir * t;
            let r = dg.radii[last + 1].max(0.005);
            if radial.length() > r * 1.6 {
                continue;
            }
            // The back of the finger: the dorsal side (the thumb's nail faces away
            // from the palm and a little toward the index).
            let back = if k == 0 {
                hand_dir(side, Vec3::new(0.35, 0.0, 1.0).normalize())
            } else {
                hand_dir(side, Vec3::X)
            };
            let back = (back - dir * back.dot(dir)).normalize();
            let c = radial.normalize_or_zero().dot(back);
            return Some(c > 0.55);
        }
    }
    Some(false)
}

/// Eyes, lids and brows.
pub fn pieces(body: &Body, skeleton: &Skeleton) -> Vec<Mesh> {
    let mut out = Vec::new();
    let mut add = |joint: &str,
                   (positions, normals, triangles): (Vec<Vec3>, Vec<Vec3>, Vec<[u32; 3]>),
                   material: Material,
                   segment: &str| {
        out.push(Mesh {
            joint: skeleton.find(joint).expect("face joint"),
            segment: Some(segment.to_string()),
            positions,
            normals,
            colors: None,
            uvs: None,
            triangles,
            material,
        });
    };
    for (side, pre) in [(0usize, "l"), (1, "r")] {
        let eye = body.sides[side].eye;
        let r = EYE_RADIUS;
        let ball = format!("{pre}_eyeball_joint");
        let seg = format!("{pre}_eyeball");
        add(
            &ball,
            cap(eye, r, std::f32::consts::PI * 0.999, 12, 20),
            mat(EYE_WHITE, 0.7, 0.3),
            &seg,
        );
        add(
            &ball,
            cap(eye, r + 0.0003, 0.50, 4, 20),
            mat(IRIS, 0.8, 0.3),
            &seg,
        );
        add(
            &ball,
            cap(eye, r + 0.0006, 0.20, 2, 14),
            mat(PUPIL, 0.9, 0.5),
            &seg,
        );
        // Upper lid.
        add(
            &format!("{pre}_eyelid_joint"),
            upper_lid(body, eye, r + 0.0010),
            mat(LID, 0.1, 0.0),
            &format!("{pre}_eyelid"),
        );
        // Brow: a thin strip on the skin, 0.4–1.4 mm proud of it.
        let line = brow_line(body, side);
        let (mut p, mut n, mut t) = (Vec::new(), Vec::new(), Vec::new());
        for (i, &(c, nrm, half)) in line.iter().enumerate() {
            let along = if i + 1 < line.len() {
                line[i + 1].0 - c
            } else {
                c - line[i - 1].0
            }
            .normalize();
            let up = nrm.cross(along).normalize() * if side == 0 { 1.0 } else { -1.0 };
            let up = if up.y < 0.0 { -up } else { up };
            for (h, off) in [
                (-half, 0.0004),
                (half, 0.0004),
                (half, 0.0014),
                (-half, 0.0014),
            ] {
                p.push(c + up * h + nrm * off);
                n.push(if off > 0.001 { nrm } else { -nrm });
            }
        }
        let rows = line.len() as u32;
        for i in 0..rows - 1 {
            let a = i * 4;
            let b = a + 4;
            // Outer face (2,3), top (1,2), bottom (3,0), inner (0,1).
            for (x, y) in [(3u32, 2u32), (2, 1), (0, 3), (1, 0)] {
                t.push([a + x, b + x, b + y]);
                t.push([a + x, b + y, a + y]);
            }
        }
        // End caps.
        let last = (rows - 1) * 4;
        t.push([0, 1, 2]);
        t.push([0, 2, 3]);
        t.push([last, last + 2, last + 1]);
        t.push([last, last + 3, last + 2]);
        // Orient every triangle outward from the strip's middle line.
        for tri in &mut t {
            let c = (p[tri[0] as usize] + p[tri[1] as usize] + p[tri[2] as usize]) / 3.0;
            let nn = (p[tri[1] as usize] - p[tri[0] as usize])
                .cross(p[tri[2] as usize] - p[tri[0] as usize]);
            let i = (tri[0] / 4) as usize;
            let mid = line[i].0 + line[i].1 * 0.0009;
            if nn.dot(c - mid) < 0.0 {
                tri.swap(1, 2);
            }
        }

        add(
            &format!("{pre}_eyebrow_joint"),
            (p, n, t),
            mat(BROW, 0.1, 0.05),
            &format!("{pre}_eyebrow"),
        );
    }
    out
}
