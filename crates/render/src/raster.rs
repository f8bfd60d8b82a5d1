//! The CPU rasteriser: perspective camera, depth buffer, per-vertex normals, key + fill +
//! rim lighting, supersampled anti-aliasing, gradient background.  Deterministic: the same
//! input gives the same pixels on every machine and thread count.

use crate::camera::Camera;
use hanim::{Vec3, Vec4};
use std::sync::OnceLock;

/// An RGBA image, 8 bits per channel, rows top to bottom.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
}

impl Image {
    pub fn new(width: u32, height: u32) -> Self {
        Image {
            width,
            height,
            rgba: vec![0; (width * height * 4) as usize],
        }
    }

    pub fn pixel(&self, x: u32, y: u32) -> [u8; 4] {
        let i = ((y * self.width + x) * 4) as usize;
        [
            self.rgba[i],
            self.rgba[i + 1],
            self.rgba[i + 2],
            self.rgba[i + 3],
        ]
    }
}

/// A triangle mesh ready to draw: world-space positions and normals of the current pose.
#[derive(Clone, Copy, Debug)]
pub struct DrawMesh<'a> {
    pub positions: &'a [Vec3],
    pub normals: &'a [Vec3],
    pub triangles: &'a [[u32; 3]],
    /// Linear RGB.
    pub colour: [f32; 3],
    pub colors: Option<&'a [[f32; 3]]>,
    pub specular: f32,
    pub shininess: f32,
    /// Draw back faces too (otherwise they are culled).
    pub double_sided: bool,
}

/// How a frame looks apart from its content.
#[derive(Clone, Copy, Debug)]
pub struct Style {
    /// Background gradient, top and bottom (sRGB 0–255).
    pub background_top: [u8; 3],
    pub background_bottom: [u8; 3],
    /// Supersampling factor per axis (1 = none, 2 = 4 samples per pixel).
    pub supersample: u32,
}

impl Default for Style {
    fn default() -> Self {
        Style {
            background_top: [232, 236, 240],
            background_bottom: [188, 196, 204],
            supersample: 2,
        }
    }
}

/// Reusable buffers for one rendering thread.
#[derive(Default)]
pub struct Raster {
    w: u32,
    h: u32,
    colour: Vec<[f32; 3]>,
    depth: Vec<f32>,
    normal: Vec<Vec3>,
    material: Vec<u16>,
    /// Per drawn mesh: specular, shininess, flat colour (None: vertex colours).
    materials: Vec<(f32, f32, Option<[f32; 3]>)>,
}

/// Three directional lights in view space (towards the light), with intensities.
const LIGHTS: [([f32; 3], f32); 3] = [
    ([-0.45, 0.55, 0.70], 0.85), // key: upper left, in front
    ([0.60, 0.10, 0.55], 0.35),  // fill: right
    ([0.10, 0.50, -0.85], 0.45), // rim: behind, above
];
const AMBIENT: f32 = 0.22;

impl Raster {
    fn resize(&mut self, w: u32, h: u32) {
        if self.w != w || self.h != h {
            self.w = w;
            self.h = h;
            let n = (w * h) as usize;
            self.colour = vec![[0.0; 3]; n];
            self.depth = vec![f32::INFINITY; n];
            self.normal = vec![Vec3::ZERO; n];
            self.material = vec![0; n];
        }
    }

    /// Draws `meshes` seen by `camera` into `out` (whose size sets the frame size).
    pub fn render(
        &mut self,
        meshes: &[DrawMesh<'_>],
        camera: &Camera,
        style: &Style,
        out: &mut Image,
    ) {
        let ss = style.supersample.clamp(1, 4);
        let (w, h) = (out.width * ss, out.height * ss);
        self.resize(w, h);
        let top = style.background_top.map(srgb_to_linear);
        let bottom = style.background_bottom.map(srgb_to_linear);
        self.depth.fill(f32::INFINITY);
        let aspect = out.width as f32 / out.height.max(1) as f32;
        let view = camera.view();
        let proj = camera.projection(aspect);
        let vp = proj * view;
        let lights: Vec<(Vec3, f32)> = LIGHTS
            .iter()
            .map(|(d, i)| {
                // Lights are fixed to the camera: directions in view space taken to world.
                let dv = Vec3::from(*d).normalize();
                (view.inverse().transform_vector3(dv).normalize(), *i)
            })
            .collect();
        // The view direction (towards the viewer) for specular highlights: constant over the
        // frame (directional-light shading is then a function of the normal alone).
        let toward_viewer = (camera.eye - camera.target).normalize_or(Vec3::Z);
        let lights: Vec<(Vec3, Vec3, f32)> = lights
            .iter()
            .map(|&(l, i)| (l, (l + toward_viewer).normalize_or_zero(), i))
            .collect();
        // Nearer meshes first, so that hidden samples fail the depth test early.
        let mut order: Vec<(f32, usize)> = meshes
            .iter()
            .enumerate()
            .map(|(k, m)| {
                let c = m.positions.first().copied().unwrap_or(Vec3::ZERO);
                ((c - camera.eye).length_squared(), k)
            })
            .collect();
        order.sort_by(|a, b| a.0.total_cmp(&b.0));
        let (wf, hf) = (w as f32, h as f32);
        // Per vertex: screen x, y, depth and 1/w (NaN x when behind the near plane).
        let mut screen: Vec<[f32; 4]> = Vec::new();
        // Deferred shading: the raster pass stores each sample's normal and base colour;
        // every sample is shaded once afterwards, however often it was overdrawn.
        // Only the material ids need clearing: normals and colours are read where an id
        // says a triangle was drawn.
        self.material.fill(0);
        self.materials.clear();
        for &(_, k) in &order {
            let m = &meshes[k];
            self.materials.push((
                m.specular,
                m.shininess,
                if m.colors.is_some() {
                    None
                } else {
                    Some(m.colour)
                },
            ));
            let vertex_colours = m.colors.is_some();
            let mat_id = self.materials.len().min(u16::MAX as usize) as u16; // 0 = background
            screen.clear();
            screen.extend(m.positions.iter().map(|p| {
                let c = vp * p.extend(1.0);
                // Near plane: vertices behind the camera mark their triangles dropped (the
                // camera frames the avatar from outside; close-ups lose edge triangles).
                if c.w < 1e-3 {
                    return [f32::NAN, 0.0, 0.0, 0.0];
                }
                let (x, y, z) = to_screen(c, wf, hf);
                [x, y, z, 1.0 / c.w]
            }));
            for t in m.triangles {
                let (ia, ib, ic) = (t[0] as usize, t[1] as usize, t[2] as usize);
                let (va, vb, vc) = (screen[ia], screen[ib], screen[ic]);
                if va[0].is_nan() || vb[0].is_nan() || vc[0].is_nan() {
                    continue;
                }
                let (sa, sb, sc) = (
                    (va[0], va[1], va[2]),
                    (vb[0], vb[1], vb[2]),
                    (vc[0], vc[1], vc[2]),
                );
                let area = (sb.0 - sa.0) * (sc.1 - sa.1) - (sb.1 - sa.1) * (sc.0 - sa.0);
                // Screen y grows downward: front (counter-clockwise) faces have negative area.
                if area.abs() < 1e-12 || (area > 0.0 && !m.double_sided) {
                    continue;
                }
                let minx = sa.0.min(sb.0).min(sc.0).floor().max(0.0) as i32;
                let maxx = sa.0.max(sb.0).max(sc.0).ceil().min(wf - 1.0) as i32;
                let miny = sa.1.min(sb.1).min(sc.1).floor().max(0.0) as i32;
                let maxy = sa.1.max(sb.1).max(sc.1).ceil().min(hf - 1.0) as i32;
                if minx > maxx || miny > maxy {
                    continue;
                }
                let inv_area = 1.0 / area;
                let (na, nb, nc) = (m.normals[ia], m.normals[ib], m.normals[ic]);
                // Vertex colours are given like material colours (sRGB-ish): square to linear.
                let col = |i: usize| m.colors.map_or(m.colour, |c| c[i].map(|x| x * x));
                let (ka, kb, kc) = (col(ia), col(ib), col(ic));
                // Perspective-correct interpolation weights use 1/w.
                let (wa, wb, wc) = (va[3], vb[3], vc[3]);
                // Edge functions, stepped incrementally along each row.
                let (dx0, dy0) = (-(sc.1 - sb.1) * inv_area, (sc.0 - sb.0) * inv_area);
                let (dx1, dy1) = (-(sa.1 - sc.1) * inv_area, (sa.0 - sc.0) * inv_area);
                let (x0, y0) = (minx as f32 + 0.5, miny as f32 + 0.5);
                let mut row0 =
                    ((sc.0 - sb.0) * (y0 - sb.1) - (sc.1 - sb.1) * (x0 - sb.0)) * inv_area;
                let mut row1 =
                    ((sa.0 - sc.0) * (y0 - sc.1) - (sa.1 - sc.1) * (x0 - sc.0)) * inv_area;
                for y in miny..=maxy {
                    let row = (y as u32 * w) as usize;
                    let (mut e0, mut e1) = (row0, row1);
                    for x in minx..=maxx {
                        let e2 = 1.0 - e0 - e1;
                        if e0 >= 0.0 && e1 >= 0.0 && e2 >= 0.0 {
                            let z = e0 * sa.2 + e1 * sb.2 + e2 * sc.2;
                            let idx = row + x as usize;
                            if z < self.depth[idx] {
                                self.depth[idx] = z;
                                let (b0, b1, b2) = (e0 * wa, e1 * wb, e2 * wc);
                                let inv = 1.0 / (b0 + b1 + b2);
                                let (b0, b1, b2) = (b0 * inv, b1 * inv, b2 * inv);
                                self.normal[idx] = na * b0 + nb * b1 + nc * b2;
                                if vertex_colours {
                                    self.colour[idx] =
                                        [0, 1, 2].map(|k| ka[k] * b0 + kb[k] * b1 + kc[k] * b2);
                                }
                                self.material[idx] = mat_id;
                            }
                        }
                        e0 += dx0;
                        e1 += dx1;
                    }
                    row0 += dy0;
                    row1 += dy1;
                }
            }
        }
        // Resolve: per pixel, the samples that hit one surface are shaded once with their
        // mean normal and colour (samples of other surfaces are shaded on their own), then
        // blended with the background by coverage, and converted to sRGB.
        let n = (ss * ss) as f32;
        let bg_rows: Vec<[f32; 3]> = (0..h)
            .map(|y| {
                let t = y as f32 / (h.max(2) - 1) as f32;
                [0, 1, 2].map(|k| top[k] + (bottom[k] - top[k]) * t)
            })
            .collect();
        for y in 0..out.height {
            for x in 0..out.width {
                let mut acc = [0.0f32; 3];
                let first = ((y * ss) * w + x * ss) as usize;
                let mat0 = self.material[first];
                let mut uniform = true;
                for sy in 0..ss {
                    for sx in 0..ss {
                        uniform &=
                            self.material[((y * ss + sy) * w + x * ss + sx) as usize] == mat0;
                    }
                }
                if uniform && mat0 != 0 {
                    let (specular, shininess, flat) = self.materials[mat0 as usize - 1];
                    let (mut nsum, mut csum) = (Vec3::ZERO, [0.0f32; 3]);
                    for sy in 0..ss {
                        for sx in 0..ss {
                            let idx = ((y * ss + sy) * w + x * ss + sx) as usize;
                            nsum += self.normal[idx].normalize_or_zero();
                            let c = flat.unwrap_or(self.colour[idx]);
                            csum = [csum[0] + c[0], csum[1] + c[1], csum[2] + c[2]];
                        }
                    }
                    let mut nrm = nsum.normalize_or_zero();
                    if nrm.dot(toward_viewer) < 0.0 {
                        nrm = -nrm;
                    }
                    acc = shade(
                        csum.map(|c| c / n),
                        nrm,
                        toward_viewer,
                        &lights,
                        specular,
                        shininess,
                    );
                } else {
                    for sy in 0..ss {
                        let srow = y * ss + sy;
                        for sx in 0..ss {
                            let idx = (srow * w + x * ss + sx) as usize;
                            let mat = self.material[idx];
                            let c = if mat == 0 {
                                bg_rows[srow as usize]
                            } else {
                                let (specular, shininess, flat) = self.materials[mat as usize - 1];
                                let mut nrm = self.normal[idx].normalize_or_zero();
                                // Two-sided: a normal facing away lights as the other side.
                                if nrm.dot(toward_viewer) < 0.0 {
                                    nrm = -nrm;
                                }
                                shade(
                                    flat.unwrap_or(self.colour[idx]),
                                    nrm,
                                    toward_viewer,
                                    &lights,
                                    specular,
                                    shininess,
                                )
                            };
                            acc = [acc[0] + c[0] / n, acc[1] + c[1] / n, acc[2] + c[2] / n];
                        }
                    }
                }
                let i = ((y * out.width + x) * 4) as usize;
                out.rgba[i] = linear_to_srgb(acc[0]);
                out.rgba[i + 1] = linear_to_srgb(acc[1]);
                out.rgba[i + 2] = linear_to_srgb(acc[2]);
                out.rgba[i + 3] = 255;
            }
        }
    }
}

#[inline]
fn to_screen(c: Vec4, w: f32, h: f32) -> (f32, f32, f32) {
    let inv = 1.0 / c.w;
    (
        (c.x * inv * 0.5 + 0.5) * w,
        (0.5 - c.y * inv * 0.5) * h,
        c.z * inv,
    )
}

#[inline]
fn shade(
    base: [f32; 3],
    n: Vec3,
    _v: Vec3,
    lights: &[(Vec3, Vec3, f32)],
    specular: f32,
    shininess: f32,
) -> [f32; 3] {
    let mut diffuse = AMBIENT;
    let mut spec = 0.0;
    let exponent = 4.0 + shininess * 96.0;
    // Lights: direction, half vector towards the (constant) view direction, intensity.
    for &(l, hvec, i) in lights {
        let d = n.dot(l);
        if d > 0.0 {
            diffuse += d * i;
            // Schlick's rational approximation of x^e: no powf per pixel.
            let x = n.dot(hvec).max(0.0);
            spec += x / (exponent - exponent * x + x) * i;
        }
    }
    let s = spec * (0.04 + specular);
    [0, 1, 2].map(|k| (base[k] * diffuse + s).min(1.0))
}

/// sRGB byte to linear.
pub fn srgb_to_linear(c: u8) -> f32 {
    let c = c as f32 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Linear to sRGB byte (a 4096-entry table).
pub fn linear_to_srgb(c: f32) -> u8 {
    static LUT: OnceLock<[u8; 4096]> = OnceLock::new();
    let lut = LUT.get_or_init(|| {
        let mut t = [0u8; 4096];
        for (i, v) in t.iter_mut().enumerate() {
            let c = i as f32 / 4095.0;
            let s = if c <= 0.0031308 {
                c * 12.92
            } else {
                1.055 * c.powf(1.0 / 2.4) - 0.055
            };
            *v = (s * 255.0 + 0.5) as u8;
        }
        t
    });
    lut[(c.clamp(0.0, 1.0) * 4095.0 + 0.5) as usize]
}
