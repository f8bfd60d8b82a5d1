//! The CPU rasteriser: perspective camera, depth buffer, per-vertex normals, key + fill +
//! rim lighting, supersampled anti-aliasing, gradient background.  Deterministic: the same
//! input gives the same pixels on every machine and thread count.

use crate::camera::Camera;
use crate::shade::{camera_lights, shade4, Lights, Points};
use hanim::{Mat4, Vec3, Vec4};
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
            rgba: vec![0; width as usize * height as usize * 4],
        }
    }

    pub fn pixel(&self, x: u32, y: u32) -> [u8; 4] {
        let i = (y as usize * self.width as usize + x as usize) * 4;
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
    /// Texture coordinates and the texture they read (which multiplies the colour).
    pub uvs: Option<&'a [[f32; 2]]>,
    pub texture: Option<&'a avatar::Texture>,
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
    /// Supersampling factor per axis: 1 (none) or 2 (4 samples per pixel); larger values
    /// are taken as 2.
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
///
/// A frame is drawn in three passes, all on the caller's thread:
/// 1. **set-up**: every vertex goes to screen space, every front-facing triangle that
///    reaches the frame gets its barycentric, depth and normal planes and its sample box,
///    and is binned into the screen tiles ([`TILE_PX`] pixels square) it overlaps;
/// 2. **visibility**: per tile, the tile's triangles are rasterised into a tile-sized
///    depth and triangle-id buffer that stays in the CPU's cache, four samples at a time
///    and only over each row's covered span;
/// 3. **shading**: per pixel, a surface that covers all of its samples is shaded once at
///    the pixel centre; an edge pixel shades each of its surfaces once, at the first
///    sample it covers, and blends them by coverage with the background.  Tiles that no
///    triangle reaches are filled with the background directly.
///
/// Consecutive frames of an animation mostly differ where the hands and face move: a tile
/// whose triangles are bit for bit those it had in the previous frame drawn with this
/// `Raster` (same size, style and lights too) gets the previous frame's pixels, which are
/// exactly what drawing it again would give.  [`Raster::reuse_unchanged_tiles`] turns
/// that off.
pub struct Raster {
    /// Copy unchanged tiles from the previous frame (default: on).
    pub reuse_unchanged_tiles: bool,
    screen: Vec<[f32; 4]>,
    /// Per vertex of the mesh being set up: it moved since its last set-up.
    moved: Vec<bool>,
    tris: Vec<Tri>,
    shading: Vec<TriShade>,
    /// Per triangle of `tris`: the index in `prev_tris` it is a copy of (its set-up taken
    /// from the previous frame), or `u32::MAX` (set up this frame, or with vertex colours,
    /// which live outside it).
    from_prev: Vec<u32>,
    meshes: Vec<MeshShade>,
    bins: Vec<Vec<u32>>,
    /// The previous frame: its triangles, bins, what else decides its pixels, and the
    /// pixels.
    prev_tris: Vec<Tri>,
    prev_shading: Vec<TriShade>,
    prev_bins: Vec<Vec<u32>>,
    prev_key: Option<FrameKey>,
    prev_rgba: Vec<u8>,
    /// Per tile: the previous frame's pixels there are plain background.
    prev_empty: Vec<bool>,
    reused: usize,
    /// Triangles whose set-up the last frame took from the one before.
    reused_setups: usize,
    /// Per mesh: what it was last set up from, and its triangles' range in `tris` (this
    /// frame) and `prev_tris`.
    prev_meshes: Vec<MeshCopy>,
    ranges: Vec<(usize, usize)>,
    prev_ranges: Vec<(usize, usize)>,
    prev_setup: Option<SetupKey>,
    acc: Vec<(usize, [f32; 3])>,
    depth: Vec<f32>,
    ids: Vec<u32>,
    /// Per sample row: the background colour (linear).
    bg_samples: Vec<[f32; 3]>,
    /// Per pixel row: the background colour (sRGB bytes).
    bg_pixels: Vec<[u8; 4]>,
}

impl Default for Raster {
    fn default() -> Self {
        Raster {
            reuse_unchanged_tiles: true,
            screen: Vec::new(),
            moved: Vec::new(),
            tris: Vec::new(),
            shading: Vec::new(),
            from_prev: Vec::new(),
            meshes: Vec::new(),
            bins: Vec::new(),
            prev_tris: Vec::new(),
            prev_shading: Vec::new(),
            prev_bins: Vec::new(),
            prev_key: None,
            prev_rgba: Vec::new(),
            prev_empty: Vec::new(),
            reused: 0,
            reused_setups: 0,
            prev_meshes: Vec::new(),
            ranges: Vec::new(),
            prev_ranges: Vec::new(),
            prev_setup: None,
            acc: Vec::new(),
            depth: Vec::new(),
            ids: Vec::new(),
            bg_samples: Vec::new(),
            bg_pixels: Vec::new(),
        }
    }
}

/// Everything besides a tile's triangles that decides its pixels, as bits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct FrameKey {
    size: (u32, u32),
    supersample: u32,
    background: ([u8; 3], [u8; 3]),
    lights: [u32; 25],
}

impl FrameKey {
    fn new(out: &Image, ss: u32, style: &Style, l: &Lights) -> FrameKey {
        let mut lights = [0u32; 25];
        let mut i = 0;
        let mut put = |v: f32| {
            lights[i] = v.to_bits();
            i += 1;
        };
        for (d, h, w) in l.lights {
            for v in [d.x, d.y, d.z, h.x, h.y, h.z, w] {
                put(v);
            }
        }
        put(l.ambient);
        for v in [l.toward_viewer.x, l.toward_viewer.y, l.toward_viewer.z] {
            put(v);
        }
        FrameKey {
            size: (out.width, out.height),
            supersample: ss,
            background: (style.background_top, style.background_bottom),
            lights,
        }
    }
}

impl Tri {
    fn bits(&self) -> [u32; 13] {
        let f = [
            self.e0, self.e1, self.z, self.e0x, self.e0y, self.e1x, self.e1y, self.zx, self.zy,
        ]
        .map(f32::to_bits);
        let [a, b, c, d] = [self.x0, self.y0, self.x1, self.y1].map(|v| v as u32);
        [
            f[0], f[1], f[2], f[3], f[4], f[5], f[6], f[7], f[8], a, b, c, d,
        ]
    }
}

impl TriShade {
    /// What its pixels depend on (with flat colours; vertex colours are never reused).
    fn bits(&self) -> [u32; 16] {
        [
            self.n.x,
            self.n.y,
            self.n.z,
            self.nx.x,
            self.nx.y,
            self.nx.z,
            self.ny.x,
            self.ny.y,
            self.ny.z,
            self.origin[0],
            self.origin[1],
            self.colour[0],
            self.colour[1],
            self.colour[2],
            self.specular,
            self.exponent,
        ]
        .map(f32::to_bits)
    }
}

/// Word-by-word equality without a call to `memcmp` (these arrays are short and compared
/// by the thousand per frame).
#[inline]
fn same_words<const N: usize>(a: &[u32; N], b: &[u32; N]) -> bool {
    let mut diff = 0;
    for k in 0..N {
        diff |= a[k] ^ b[k];
    }
    diff == 0
}

/// What set-up depends on besides the mesh: the camera's matrix and the sample grid.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct SetupKey {
    vp: [u32; 16],
    size: (u32, u32),
}

impl SetupKey {
    fn new(vp: &Mat4, w: u32, h: u32) -> SetupKey {
        SetupKey {
            vp: vp.to_cols_array().map(f32::to_bits),
            size: (w, h),
        }
    }
}

/// A copy of what a mesh was last set up from, compared bit for bit (as `u32` words, so
/// that the comparisons are plain memory comparisons).
#[derive(Default)]
struct MeshCopy {
    positions: Vec<u32>,
    normals: Vec<u32>,
    triangles: Vec<u32>,
    double_sided: bool,
    shade: Option<[u32; 6]>,
    /// The vertices in screen space as set up from these positions.
    screen: Vec<[f32; 4]>,
    /// Per triangle: where its set-up triangle is in the last frame's list (`u32::MAX`:
    /// culled).
    slots: Vec<u32>,
}

fn shade_bits(s: &MeshShade) -> [u32; 6] {
    [
        s.colour[0].to_bits(),
        s.colour[1].to_bits(),
        s.colour[2].to_bits(),
        s.specular.to_bits(),
        s.exponent.to_bits(),
        s.vertex_colours as u32,
    ]
}

fn words<T: bytemuck::Pod>(v: &[T]) -> &[u32] {
    bytemuck::cast_slice(v)
}

impl MeshCopy {
    /// The same triangles, shading and vertex count (the vertices may have moved): the
    /// set-up of triangles whose three vertices did not move can be reused.
    fn same_topology(&self, m: &DrawMesh<'_>, s: &MeshShade) -> bool {
        self.shade == Some(shade_bits(s))
            && self.double_sided == m.double_sided
            && self.positions.len() == words(m.positions).len()
            && self.normals.len() == words(m.normals).len()
            && self.screen.len() == m.positions.len()
            && self.slots.len() == m.triangles.len()
            && self.triangles == words(m.triangles)
    }

    /// Whether vertex `v` has the position and normal it had.
    #[inline]
    fn vertex_same(&self, m: &DrawMesh<'_>, v: usize) -> bool {
        let (p, n) = (m.positions[v], m.normals[v]);
        let (pw, nw) = (
            &self.positions[v * 3..v * 3 + 3],
            &self.normals[v * 3..v * 3 + 3],
        );
        p.x.to_bits() == pw[0]
            && p.y.to_bits() == pw[1]
            && p.z.to_bits() == pw[2]
            && n.x.to_bits() == nw[0]
            && n.y.to_bits() == nw[1]
            && n.z.to_bits() == nw[2]
    }

    fn same(&self, m: &DrawMesh<'_>, s: &MeshShade) -> bool {
        self.shade == Some(shade_bits(s))
            && self.double_sided == m.double_sided
            && self.triangles == words(m.triangles)
            && self.positions == words(m.positions)
            && self.normals == words(m.normals)
    }

    fn set(&mut self, m: &DrawMesh<'_>, s: &MeshShade) {
        self.positions.clear();
        self.positions.extend_from_slice(words(m.positions));
        self.normals.clear();
        self.normals.extend_from_slice(words(m.normals));
        self.triangles.clear();
        self.triangles.extend_from_slice(words(m.triangles));
        self.double_sided = m.double_sided;
        self.shade = Some(shade_bits(s));
    }
}

/// The tile size in output pixels.
pub const TILE_PX: u32 = 16;

/// What rasterisation reads of a triangle: the barycentric weights of vertices a and b and
/// the depth at the centre of its box's first sample, with their steps per sample in x
/// and y, and the box (inclusive).
#[derive(Clone, Copy, Debug)]
struct Tri {
    e0: f32,
    e1: f32,
    z: f32,
    e0x: f32,
    e0y: f32,
    e1x: f32,
    e1y: f32,
    zx: f32,
    zy: f32,
    x0: i32,
    y0: i32,
    x1: i32,
    y1: i32,
}

/// What shading reads of a triangle: the perspective-weighted normal (Σ bᵢ·nᵢ/wᵢ, linear
/// in screen space) at the box's first sample with its steps, 1/w at the vertices, and
/// where the triangle came from.
#[derive(Clone, Copy, Debug)]
struct TriShade {
    n: Vec3,
    nx: Vec3,
    ny: Vec3,
    /// The centre of the box's first sample.
    origin: [f32; 2],
    /// The mesh's linear colour (unless it has vertex colours), specular factor and
    /// highlight exponent.
    colour: [f32; 3],
    specular: f32,
    exponent: f32,
    vertex_colours: bool,
    /// Seen from behind (a double-sided mesh): its normals are turned toward the viewer
    /// where they face away, so the side seen is lit as the side it is.
    back: bool,
    inv_w: [f32; 3],
    mesh: u32,
    index: u32,
}

/// Per drawn mesh: linear base colour, specular factor and highlight exponent.
#[derive(Clone, Copy, Debug)]
struct MeshShade {
    colour: [f32; 3],
    vertex_colours: bool,
    specular: f32,
    exponent: f32,
}

/// Samples on an edge (within rounding) belong to both triangles: no cracks.
const EDGE_EPS: f32 = -1e-6;

/// The frame-constant part of shading.
struct Frame<'a, 'm> {
    meshes: &'a [DrawMesh<'m>],
    lights: Lights,
    srgb: &'static [u8; 4096],
}

impl Raster {
    /// Draws `meshes` seen by `camera` into `out` (whose size sets the frame size).
    pub fn render(
        &mut self,
        meshes: &[DrawMesh<'_>],
        camera: &Camera,
        style: &Style,
        out: &mut Image,
    ) {
        let ss = style.supersample.clamp(1, 2);
        let (w, h) = (out.width * ss, out.height * ss);
        let aspect = out.width as f32 / out.height.max(1) as f32;
        let vp = camera.projection(aspect) * camera.view();
        let frame = Frame {
            meshes,
            lights: camera_lights(camera),
            srgb: srgb_table(),
        };

        // Background, per sample row (linear) and per pixel row (sRGB).
        let top = style.background_top.map(srgb_to_linear);
        let bottom = style.background_bottom.map(srgb_to_linear);
        self.bg_samples.clear();
        self.bg_samples.extend((0..h).map(|y| {
            let t = y as f32 / (h.max(2) - 1) as f32;
            [0, 1, 2].map(|k| top[k] + (bottom[k] - top[k]) * t)
        }));
        self.bg_pixels.clear();
        for py in 0..out.height as usize {
            let rows = &self.bg_samples[py * ss as usize..(py + 1) * ss as usize];
            let mean = [0, 1, 2].map(|k| rows.iter().map(|r| r[k]).sum::<f32>() / ss as f32);
            let [r, g, b] = mean.map(linear_to_srgb);
            self.bg_pixels.push([r, g, b, 255]);
        }

        self.meshes.clear();
        self.meshes.extend(meshes.iter().map(|m| MeshShade {
            colour: m.colour,
            vertex_colours: m.colors.is_some() || (m.texture.is_some() && m.uvs.is_some()),
            specular: 0.04 + m.specular,
            exponent: 4.0 + m.shininess * 96.0,
        }));

        // Pass 1: set-up and binning.
        let tile = TILE_PX * ss;
        let tile_shift = tile.trailing_zeros();
        let (tiles_x, tiles_y) = (w.div_ceil(tile), h.div_ceil(tile));
        let n_tiles = (tiles_x * tiles_y) as usize;
        self.bins
            .resize_with(n_tiles.max(self.bins.len()), Vec::new);
        for b in &mut self.bins {
            b.clear();
        }
        self.tris.clear();
        self.shading.clear();
        self.from_prev.clear();
        self.reused_setups = 0;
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
        let setup_key = SetupKey::new(&vp, w, h);
        let cache = self.reuse_unchanged_tiles && self.prev_setup == Some(setup_key);
        self.prev_meshes
            .resize_with(meshes.len(), MeshCopy::default);
        self.ranges.clear();
        self.ranges.resize(meshes.len(), (0, 0));
        for &(_, k) in &order {
            let m = &meshes[k];
            let start = self.tris.len();
            if cache && self.prev_meshes[k].same(m, &self.meshes[k]) {
                // Nothing about this mesh changed: last frame's set-up triangles.
                let (a, b) = self.prev_ranges[k];
                self.tris.extend_from_slice(&self.prev_tris[a..b]);
                self.shading.extend_from_slice(&self.prev_shading[a..b]);
                if self.meshes[k].vertex_colours {
                    self.from_prev.resize(self.tris.len(), u32::MAX);
                } else {
                    self.from_prev.extend(a as u32..b as u32);
                }
                for slot in &mut self.prev_meshes[k].slots {
                    if *slot != u32::MAX {
                        *slot = (*slot as usize - a + start) as u32;
                    }
                }
            } else {
                let partial = cache && self.prev_meshes[k].same_topology(m, &self.meshes[k]);
                self.setup_mesh(k, m, &vp, (wf, hf), partial);
                if self.reuse_unchanged_tiles {
                    self.prev_meshes[k].set(m, &self.meshes[k]);
                }
            }
            self.ranges[k] = (start, self.tris.len());
        }
        for (id, tri) in self.tris.iter().enumerate() {
            // Tiles are a power of two wide: shifts, not divisions.
            let (bx0, bx1) = (tri.x0 as u32 >> tile_shift, tri.x1 as u32 >> tile_shift);
            let (by0, by1) = (tri.y0 as u32 >> tile_shift, tri.y1 as u32 >> tile_shift);
            for by in by0..=by1 {
                for bx in bx0..=bx1 {
                    self.bins[(by * tiles_x + bx) as usize].push(id as u32);
                }
            }
        }

        let key = FrameKey::new(out, ss, style, &frame.lights);
        let reuse = self.reuse_unchanged_tiles
            && self.prev_key == Some(key)
            && self.prev_rgba.len() == out.rgba.len();
        // The previous frame's pixels are kept tile by tile: drawn tiles are copied after
        // drawing, background tiles only when the copy is not background already, reused
        // ones are there.  Without reuse this frame, every tile is copied.
        let track = self.reuse_unchanged_tiles;
        if track {
            self.prev_rgba.resize(out.rgba.len(), 0);
            self.prev_empty.resize(n_tiles, false);
            if !reuse {
                self.prev_empty.fill(false);
            }
        }
        self.reused = 0;
        // Passes 2 and 3, tile by tile.
        let layout = Layout::new(ss);
        let slots = layout.row_slots * (TILE_PX / layout.gh as u32 * ss) as usize;
        self.depth.resize(slots, f32::INFINITY);
        self.ids.resize(slots, 0);
        for by in 0..tiles_y {
            for bx in 0..tiles_x {
                let (ox, oy) = (bx * tile, by * tile);
                let (px0, py0) = (bx * TILE_PX, by * TILE_PX);
                let (px1, py1) = (
                    (px0 + TILE_PX).min(out.width),
                    (py0 + TILE_PX).min(out.height),
                );
                let bin = &self.bins[(by * tiles_x + bx) as usize];
                let t = (by * tiles_x + bx) as usize;
                let rows = |py: u32| {
                    let row = py as usize * out.width as usize;
                    (row + px0 as usize) * 4..(row + px1 as usize) * 4
                };
                if bin.is_empty() {
                    for py in py0..py1 {
                        let c = self.bg_pixels[py as usize];
                        for p in out.rgba[rows(py)].chunks_exact_mut(4) {
                            p.copy_from_slice(&c);
                        }
                    }
                    if track && !self.prev_empty[t] {
                        for py in py0..py1 {
                            self.prev_rgba[rows(py)].copy_from_slice(&out.rgba[rows(py)]);
                        }
                        self.prev_empty[t] = true;
                    }
                    continue;
                }
                if reuse && self.unchanged(t) {
                    for py in py0..py1 {
                        let row = py as usize * out.width as usize;
                        let r = (row + px0 as usize) * 4..(row + px1 as usize) * 4;
                        out.rgba[r.clone()].copy_from_slice(&self.prev_rgba[r]);
                    }
                    self.reused += 1;
                    continue;
                }
                self.depth.fill(f32::INFINITY);
                self.ids.fill(0);
                let (tx1, ty1) = ((ox + tile).min(w) as i32 - 1, (oy + tile).min(h) as i32 - 1);
                for &id in bin {
                    rasterise(
                        &self.tris[id as usize],
                        id + 1,
                        (ox as i32, oy as i32, tx1, ty1),
                        &layout,
                        &mut self.depth,
                        &mut self.ids,
                    );
                }
                self.resolve_tile(&frame, &layout, (px0, py0, px1, py1), out);
                if track {
                    for py in py0..py1 {
                        let row = py as usize * out.width as usize;
                        let r = (row + px0 as usize) * 4..(row + px1 as usize) * 4;
                        self.prev_rgba[r.clone()].copy_from_slice(&out.rgba[r]);
                    }
                    self.prev_empty[t] = false;
                }
            }
        }
        // This frame becomes the previous one.
        if self.reuse_unchanged_tiles {
            std::mem::swap(&mut self.tris, &mut self.prev_tris);
            std::mem::swap(&mut self.shading, &mut self.prev_shading);
            std::mem::swap(&mut self.bins, &mut self.prev_bins);
            std::mem::swap(&mut self.ranges, &mut self.prev_ranges);
            self.prev_setup = Some(setup_key);
            self.prev_bins.truncate(n_tiles);
            self.prev_key = Some(key);
        }
    }

    /// How many tiles the last frame copied from the one before.
    pub fn reused_tiles(&self) -> usize {
        self.reused
    }

    /// How many triangles of meshes that moved only in part kept their set-up from the
    /// frame before (their vertices did not move) in the last frame.
    pub fn reused_setups(&self) -> usize {
        self.reused_setups
    }

    /// Whether tile `i` has the same triangles, bit for bit and in the same order, as in
    /// the previous frame (and none with vertex colours, which live outside them).
    fn unchanged(&self, i: usize) -> bool {
        let (Some(now), Some(before)) = (self.bins.get(i), self.prev_bins.get(i)) else {
            return false;
        };
        // (A triangle copied from the one it is compared with is the same, bit for bit.)
        now.len() == before.len()
            && now.iter().zip(before).all(|(&a, &b)| {
                if self.from_prev[a as usize] == b {
                    return true;
                }
                let (a, b) = (a as usize, b as usize);
                let (sa, sb) = (&self.shading[a], &self.prev_shading[b]);
                !sa.vertex_colours
                    && !sb.vertex_colours
                    && same_words(&self.tris[a].bits(), &self.prev_tris[b].bits())
                    && same_words(&sa.bits(), &sb.bits())
            })
    }

    /// Sets up the front-facing triangles of mesh `k` that reach the frame.
    ///
    /// With `partial` (the mesh's last set-up was from the same triangles and shading,
    /// only vertices moved), vertices that did not move keep their screen positions and
    /// triangles none of whose vertices moved keep their set-up (or stay culled): what
    /// setting them up again would give, bit for bit.
    fn setup_mesh(
        &mut self,
        k: usize,
        m: &DrawMesh<'_>,
        vp: &Mat4,
        (wf, hf): (f32, f32),
        partial: bool,
    ) {
        let vp = *vp;
        let to_screen_point = |p: &Vec3| {
            let c = vp * p.extend(1.0);
            // Near plane: vertices behind the camera mark their triangles dropped (the
            // camera frames the avatar from outside; close-ups lose edge triangles).
            if c.w < 1e-3 {
                return [f32::NAN, 0.0, 0.0, 0.0];
            }
            let (x, y, z) = to_screen(c, wf, hf);
            [x, y, z, 1.0 / c.w]
        };
        let mut copy = std::mem::take(&mut self.prev_meshes[k]);
        self.moved.clear();
        self.screen.clear();
        if partial {
            for (v, p) in m.positions.iter().enumerate() {
                let same = copy.vertex_same(m, v);
                self.moved.push(!same);
                self.screen.push(if same {
                    copy.screen[v]
                } else {
                    to_screen_point(p)
                });
            }
        } else {
            self.screen.extend(m.positions.iter().map(to_screen_point));
        }
        // Each triangle's slot is rewritten in place: it reads only its own old slot.
        let track = self.reuse_unchanged_tiles;
        if track {
            copy.slots.resize(m.triangles.len(), u32::MAX);
        } else {
            copy.slots.clear();
        }
        for (ti, t) in m.triangles.iter().enumerate() {
            let (ia, ib, ic) = (t[0] as usize, t[1] as usize, t[2] as usize);
            if partial && !self.moved[ia] && !self.moved[ib] && !self.moved[ic] {
                self.reused_setups += 1;
                let slot = copy.slots[ti];
                if slot != u32::MAX {
                    copy.slots[ti] = self.tris.len() as u32;
                    self.tris.push(self.prev_tris[slot as usize]);
                    self.shading.push(self.prev_shading[slot as usize]);
                    self.from_prev.push(if self.meshes[k].vertex_colours {
                        u32::MAX
                    } else {
                        slot
                    });
                }
                continue;
            }
            // Culled unless set up below.
            if track {
                copy.slots[ti] = u32::MAX;
            }
            let (va, vb, vc) = (self.screen[ia], self.screen[ib], self.screen[ic]);
            if va[0].is_nan() || vb[0].is_nan() || vc[0].is_nan() {
                continue;
            }
            let area = (vb[0] - va[0]) * (vc[1] - va[1]) - (vb[1] - va[1]) * (vc[0] - va[0]);
            // Screen y grows downward: front (counter-clockwise) faces have negative area.
            if area.abs() < 1e-12 || (area > 0.0 && !m.double_sided) {
                continue;
            }
            // The box of sample centres (x + 0.5) the triangle can cover.
            let x0 = ceil_at_least_0(min3(va[0], vb[0], vc[0]) - 0.5);
            let x1 = floor(max3(va[0], vb[0], vc[0]) - 0.5).min(wf - 1.0);
            let y0 = ceil_at_least_0(min3(va[1], vb[1], vc[1]) - 0.5);
            let y1 = floor(max3(va[1], vb[1], vc[1]) - 0.5).min(hf - 1.0);
            if !(x0 <= x1 && y0 <= y1) {
                continue;
            }
            let inv_area = 1.0 / area;
            let (px, py) = (x0 + 0.5, y0 + 0.5);
            let e0 = ((vc[0] - vb[0]) * (py - vb[1]) - (vc[1] - vb[1]) * (px - vb[0])) * inv_area;
            let e1 = ((va[0] - vc[0]) * (py - vc[1]) - (va[1] - vc[1]) * (px - vc[0])) * inv_area;
            let (e0x, e0y) = (-(vc[1] - vb[1]) * inv_area, (vc[0] - vb[0]) * inv_area);
            let (e1x, e1y) = (-(va[1] - vc[1]) * inv_area, (va[0] - vc[0]) * inv_area);
            let (za, zb) = (va[2] - vc[2], vb[2] - vc[2]);
            let tri = Tri {
                e0,
                e1,
                z: vc[2] + e0 * za + e1 * zb,
                e0x,
                e0y,
                e1x,
                e1y,
                zx: e0x * za + e1x * zb,
                zy: e0y * za + e1y * zb,
                x0: x0 as i32,
                y0: y0 as i32,
                x1: x1 as i32,
                y1: y1 as i32,
            };
            let nc = m.normals[ic] * vc[3];
            let (na, nb) = (m.normals[ia] * va[3] - nc, m.normals[ib] * vb[3] - nc);
            let ms = &self.meshes[k];
            self.shading.push(TriShade {
                n: nc + na * e0 + nb * e1,
                nx: na * e0x + nb * e1x,
                ny: na * e0y + nb * e1y,
                origin: [px, py],
                colour: ms.colour,
                specular: ms.specular,
                exponent: ms.exponent,
                vertex_colours: ms.vertex_colours,
                back: area > 0.0,
                inv_w: [va[3], vb[3], vc[3]],
                mesh: k as u32,
                index: ti as u32,
            });
            if track {
                copy.slots[ti] = self.tris.len() as u32;
            }
            self.tris.push(tri);
            self.from_prev.push(u32::MAX);
        }
        if track {
            std::mem::swap(&mut copy.screen, &mut self.screen);
        }
        self.prev_meshes[k] = copy;
    }

    /// What lighting needs of triangle `id` (1-based) at the sample-space point
    /// (`fx`, `fy`), as lane `k` of `p`.
    #[inline]
    fn point(
        &self,
        frame: &Frame<'_, '_>,
        id: u32,
        (fx, fy): (f32, f32),
        p: &mut Points,
        k: usize,
    ) {
        let s = &self.shading[id as usize - 1];
        let (dx, dy) = (fx - s.origin[0], fy - s.origin[1]);
        let mut n = s.n + s.nx * dx + s.ny * dy;
        // Two-sided lighting for triangles seen from behind only: on a front face, a
        // normal that turns away from the viewer (a surface seen at a grazing angle) is lit
        // as it is, so the light does not jump where it crosses the perpendicular.
        if s.back && n.dot(frame.lights.toward_viewer) < 0.0 {
            n = -n;
        }
        let base = if s.vertex_colours {
            let t = &self.tris[id as usize - 1];
            let m = &frame.meshes[s.mesh as usize];
            let tri = m.triangles[s.index as usize];
            let e0 = (t.e0 + t.e0x * dx + t.e0y * dy).max(0.0);
            let e1 = (t.e1 + t.e1x * dx + t.e1y * dy).max(0.0);
            let e2 = (1.0 - e0 - e1).max(0.0);
            let (b0, b1, b2) = (e0 * s.inv_w[0], e1 * s.inv_w[1], e2 * s.inv_w[2]);
            let inv = 1.0 / (b0 + b1 + b2);
            let (ia, ib, ic) = (tri[0] as usize, tri[1] as usize, tri[2] as usize);
            // Vertex colours are given like material colours (sRGB-ish): square to linear.
            let mut c = match m.colors {
                Some(c) => {
                    let (ka, kb, kc) = (c[ia], c[ib], c[ic]);
                    let mix = |k: usize| {
                        (ka[k] * ka[k] * b0 + kb[k] * kb[k] * b1 + kc[k] * kc[k] * b2) * inv
                    };
                    [mix(0), mix(1), mix(2)]
                }
                None => s.colour,
            };
            if let (Some(uv), Some(tex)) = (m.uvs, m.texture) {
                let (ua, ub, uc) = (uv[ia], uv[ib], uv[ic]);
                let st = |k: usize| (ua[k] * b0 + ub[k] * b1 + uc[k] * b2) * inv;
                let texel = tex.sample(st(0), st(1));
                for k in 0..3 {
                    c[k] *= texel[k] * texel[k];
                }
            }
            c
        } else {
            s.colour
        };
        p.set(k, n, s.specular, base, s.exponent);
    }

    /// Shades the pixels (`px0`..`px1`, `py0`..`py1`) of the tile from its depth and id
    /// buffers: background pixels directly, the others lit four at a time — pixels that
    /// one surface covers whole are written at once, edge pixels add up their surfaces'
    /// shares (and the background's) first.
    fn resolve_tile(
        &mut self,
        frame: &Frame<'_, '_>,
        layout: &Layout,
        (px0, py0, px1, py1): (u32, u32, u32, u32),
        out: &mut Image,
    ) {
        let ss = layout.ss;
        // ss is 1 or 2: sample columns and rows by masks and shifts.
        let shift = ss.trailing_zeros();
        let n = (ss * ss) as usize;
        let inv_n = 1.0 / n as f32;
        let half = ss as f32 * 0.5;
        let lut = frame.srgb;
        let mut acc = std::mem::take(&mut self.acc);
        acc.clear();
        let mut whole = Batch::default();
        let mut shares = Batch::default();
        // Surfaces met in one pixel: id, sample count, first sample (one per sample at most).
        let mut found = [(0u32, 0u32, 0u32); 4];
        for py in py0..py1 {
            let (ly, row_out) = (py - py0, py as usize * out.width as usize * 4);
            let row = &self.ids[ly as usize * layout.pixel_row_slots..];
            let bg = self.bg_pixels[py as usize];
            for px in px0..px1 {
                let lx = (px - px0) as usize;
                let at = row_out + px as usize * 4;
                let slots = &row[lx * n..lx * n + n];
                let first = slots[0];
                let uniform = match *slots {
                    [_] => true,
                    [_, b, c, d] => (b == first) & (c == first) & (d == first),
                    _ => slots.iter().all(|&s| s == first),
                };
                if uniform {
                    if first == 0 {
                        out.rgba[at..at + 4].copy_from_slice(&bg);
                    } else {
                        let point = ((px * ss) as f32 + half, (py * ss) as f32 + half);
                        self.point(frame, first, point, &mut whole.points, whole.len);
                        if whole.add(at, 1.0) {
                            whole.write(frame, lut, out);
                        }
                    }
                    continue;
                }
                // An edge pixel: the background's share (at the rows of its own samples)
                // now, each surface's once it is lit — at the first of its samples.
                let mut k = 0;
                for (i, &id) in slots.iter().enumerate() {
                    match found[..k].iter_mut().find(|f| f.0 == id) {
                        Some(f) => f.1 += 1,
                        None => {
                            found[k] = (id, 1, i as u32);
                            k += 1;
                        }
                    }
                }
                let mut c = [0.0f32; 3];
                for (j, &s) in slots.iter().enumerate() {
                    if s == 0 {
                        let b = self.bg_samples[(py * ss + (j as u32 >> shift)) as usize];
                        c = [
                            c[0] + b[0] * inv_n,
                            c[1] + b[1] * inv_n,
                            c[2] + b[2] * inv_n,
                        ];
                    }
                }
                acc.push((at, c));
                for &(id, count, i) in &found[..k] {
                    if id != 0 {
                        let (sx, sy) = (i & (ss - 1), i >> shift);
                        let point = ((px * ss + sx) as f32 + 0.5, (py * ss + sy) as f32 + 0.5);
                        self.point(frame, id, point, &mut shares.points, shares.len);
                        if shares.add(acc.len() - 1, count as f32 * inv_n) {
                            shares.accumulate(frame, &mut acc);
                        }
                    }
                }
            }
        }
        whole.write(frame, lut, out);
        shares.accumulate(frame, &mut acc);
        // Four at a time through the table (as whole pixels are written).
        for chunk in acc.chunks(4) {
            let mut c = [[0.0f32; 4]; 3];
            for (k, (_, a)) in chunk.iter().enumerate() {
                for j in 0..3 {
                    c[j][k] = a[j];
                }
            }
            let lit = srgb_indices(&c);
            for (k, &(at, _)) in chunk.iter().enumerate() {
                let b = |j: usize| lut[lit[j][k] as usize & 4095];
                out.rgba[at..at + 4].copy_from_slice(&[b(0), b(1), b(2), 255]);
            }
        }
        self.acc = acc;
    }
}

/// Up to four points waiting to be lit, with where their results go (a byte offset into
/// the image, or an index into the edge pixels' accumulator) and their weights.
#[derive(Default)]
struct Batch {
    points: Points,
    at: [usize; 4],
    weight: [f32; 4],
    len: usize,
}

impl Batch {
    /// Adds the point just written into lane `len`; true when the batch is full.
    #[inline]
    fn add(&mut self, at: usize, weight: f32) -> bool {
        self.at[self.len] = at;
        self.weight[self.len] = weight;
        self.len += 1;
        self.len == 4
    }

    /// Lights the batch and writes whole pixels into `out`.
    #[inline]
    fn write(&mut self, frame: &Frame<'_, '_>, lut: &[u8; 4096], out: &mut Image) {
        if self.len == 0 {
            return;
        }
        let lit = srgb_indices(&shade4(&frame.lights, &self.points));
        for k in 0..self.len {
            let at = self.at[k];
            let b = |j: usize| lut[lit[j][k] as usize & 4095];
            out.rgba[at..at + 4].copy_from_slice(&[b(0), b(1), b(2), 255]);
        }
        self.len = 0;
    }

    /// Lights the batch and adds the weighted results to the edge pixels' accumulator.
    #[inline]
    fn accumulate(&mut self, frame: &Frame<'_, '_>, acc: &mut [(usize, [f32; 3])]) {
        if self.len == 0 {
            return;
        }
        let lit = shade4(&frame.lights, &self.points);
        for k in 0..self.len {
            let (w, a) = (self.weight[k], &mut acc[self.at[k]].1);
            a[0] += lit[0][k] * w;
            a[1] += lit[1][k] * w;
            a[2] += lit[2][k] * w;
        }
        self.len = 0;
    }
}

/// How a tile's samples are stored: pixel by pixel, each pixel's samples together.  A
/// *group* is four consecutive slots: with 2×2 supersampling one pixel (2 sample columns
/// by 2 rows), without it four pixels of a row (4 columns by 1 row).
#[derive(Clone, Copy, Debug)]
struct Layout {
    ss: u32,
    /// Sample columns and rows of a group.
    gw: i32,
    gh: i32,
    /// Slots per row of groups (= per pixel row).
    row_slots: usize,
    pixel_row_slots: usize,
    /// Sample offsets of the four lanes of a group.
    lanes: [(f32, f32); 4],
}

impl Layout {
    fn new(ss: u32) -> Layout {
        let row_slots = (TILE_PX * ss * ss) as usize;
        if ss == 2 {
            Layout {
                ss,
                gw: 2,
                gh: 2,
                row_slots,
                pixel_row_slots: row_slots,
                lanes: [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)],
            }
        } else {
            Layout {
                ss: 1,
                gw: 4,
                gh: 1,
                row_slots,
                pixel_row_slots: row_slots,
                lanes: [(0.0, 0.0), (1.0, 0.0), (2.0, 0.0), (3.0, 0.0)],
            }
        }
    }
}

/// Linear colours of four points (channel by channel) to indices into the sRGB table.
#[cfg(target_arch = "x86_64")]
#[inline]
fn srgb_indices(c: &[[f32; 4]; 3]) -> [[u32; 4]; 3] {
    use std::arch::x86_64::*;
    let mut out = [[0u32; 4]; 3];
    // SAFETY: SSE2 is part of the x86_64 baseline; loads and stores are of four lanes.
    unsafe {
        for (o, ch) in out.iter_mut().zip(c) {
            // Clamped to 0–1 first (max/min also turn NaN into 0), then rounded.
            let x = _mm_min_ps(
                _mm_max_ps(_mm_loadu_ps(ch.as_ptr()), _mm_setzero_ps()),
                _mm_set1_ps(1.0),
            );
            let i = _mm_cvttps_epi32(_mm_add_ps(
                _mm_mul_ps(x, _mm_set1_ps(4095.0)),
                _mm_set1_ps(0.5),
            ));
            _mm_storeu_si128(o.as_mut_ptr() as *mut __m128i, i);
        }
    }
    out
}

/// Linear colours of four points (channel by channel) to indices into the sRGB table.
#[cfg(not(target_arch = "x86_64"))]
#[inline]
fn srgb_indices(c: &[[f32; 4]; 3]) -> [[u32; 4]; 3] {
    // Saturating casts: negative and NaN go to 0.
    c.map(|ch| ch.map(|x| ((x * 4095.0 + 0.5) as u32).min(4095)))
}

/// Rasterises `t` into the tile whose first sample is (`ox`, `oy`) and last (`tx1`, `ty1`):
/// samples inside it and nearer than what is there take its depth and `id`.
///
/// Samples are visited a group of four at a time (see [`Layout`]), row of groups by row
/// of groups; samples of a group outside the triangle's box are outside the triangle
/// too, and the edge tests reject them.  On wide boxes each row visits only the groups of
/// the span where all three edge functions are non-negative on one of its sample rows.
#[inline]
fn rasterise(
    t: &Tri,
    id: u32,
    (ox, oy, tx1, ty1): (i32, i32, i32, i32),
    layout: &Layout,
    depth: &mut [f32],
    ids: &mut [u32],
) {
    let (xs, xe) = (t.x0.max(ox), t.x1.min(tx1));
    let (ys, ye) = (t.y0.max(oy), t.y1.min(ty1));
    if xs > xe || ys > ye {
        return;
    }
    let (gw, gh) = (layout.gw, layout.gh);
    // Groups are a power of two wide and high: shifts, not divisions (all non-negative).
    let (sw, sh) = (gw.trailing_zeros(), gh.trailing_zeros());
    let (g_first, g_last) = ((xs - ox) >> sw, (xe - ox) >> sw);
    let (r_first, r_last) = ((ys - oy) >> sh, (ye - oy) >> sh);
    // e0, e1 and z at the first sample of group 0 of the first row, stepped per row.
    let (x0, y0) = (ox + g_first * gw, oy + r_first * gh);
    let (dx, dy) = ((x0 - t.x0) as f32, (y0 - t.y0) as f32);
    let mut r = [
        t.e0 + t.e0x * dx + t.e0y * dy,
        t.e1 + t.e1x * dx + t.e1y * dy,
        t.z + t.zx * dx + t.zy * dy,
    ];
    let steps = Steps::new(layout, [t.e0x, t.e1x, t.zx], [t.e0y, t.e1y, t.zy]);
    let ghf = gh as f32;
    let row_step = [t.e0y * ghf, t.e1y * ghf, t.zy * ghf];
    let spans = (xe - xs >= 8).then(|| Spans::new(t, xs, xe, y0));
    let mut y = y0;
    for gr in r_first..=r_last {
        let (mut g0, mut g1) = (g_first, g_last);
        if let Some(sp) = &spans {
            // The union of the spans of the group row's sample rows inside the box.
            let (ya, yb) = (y.max(ys), (y + gh - 1).min(ye));
            let (mut xl, mut xr) = (i32::MAX, i32::MIN);
            for yy in ya..=yb {
                if let Some((l, h)) = sp.at(yy) {
                    xl = xl.min(l);
                    xr = xr.max(h);
                }
            }
            if xl > xr {
                r = [r[0] + row_step[0], r[1] + row_step[1], r[2] + row_step[2]];
                y += gh;
                continue;
            }
            g0 = (xl - ox) >> sw;
            g1 = (xr - ox) >> sw;
        }
        let row = gr as usize * layout.row_slots;
        let span = row + g0 as usize * 4..row + (g1 as usize + 1) * 4;
        steps.row(
            r,
            (g0 - g_first) as usize,
            id,
            &mut depth[span.clone()],
            &mut ids[span],
        );
        r = [r[0] + row_step[0], r[1] + row_step[1], r[2] + row_step[2]];
        y += gh;
    }
}

/// Where a triangle covers a sample row, as bounds in samples that are linear in the row:
/// each edge function is non-negative right (or left) of a bound that moves by a fixed
/// amount per row.  The bounds are widened by a sample against rounding (the lane tests
/// decide).
struct Spans {
    xs: i32,
    xe: i32,
    y0: i32,
    /// Lower bounds (edges rising to the right) and upper bounds: value at row `y0` (in
    /// samples from `xs`) and change per row.
    lower: [(f32, f32); 3],
    upper: [(f32, f32); 3],
    n_lower: usize,
    n_upper: usize,
    /// Edges parallel to the rows: value at row `y0` and change per row; a row where one
    /// is negative is empty.
    flat: [(f32, f32); 3],
    n_flat: usize,
}

impl Spans {
    fn new(t: &Tri, xs: i32, xe: i32, y0: i32) -> Spans {
        let (dx, dy) = ((xs - t.x0) as f32, (y0 - t.y0) as f32);
        let v0 = t.e0 + t.e0x * dx + t.e0y * dy;
        let v1 = t.e1 + t.e1x * dx + t.e1y * dy;
        let edges = [
            (v0, t.e0x, t.e0y),
            (v1, t.e1x, t.e1y),
            (1.0 - v0 - v1, -(t.e0x + t.e1x), -(t.e0y + t.e1y)),
        ];
        let mut sp = Spans {
            xs,
            xe,
            y0,
            lower: [(0.0, 0.0); 3],
            upper: [(0.0, 0.0); 3],
            n_lower: 0,
            n_upper: 0,
            flat: [(0.0, 0.0); 3],
            n_flat: 0,
        };
        for (v, sx, sy) in edges {
            if sx == 0.0 {
                sp.flat[sp.n_flat] = (v, sy);
                sp.n_flat += 1;
                continue;
            }
            // v + sx·d + sy·row >= EPS  ⇔  d >= (EPS - v - sy·row) / sx  (sx > 0).
            let inv = 1.0 / sx;
            let b = ((EDGE_EPS - v) * inv, -sy * inv);
            if sx > 0.0 {
                sp.lower[sp.n_lower] = b;
                sp.n_lower += 1;
            } else {
                sp.upper[sp.n_upper] = b;
                sp.n_upper += 1;
            }
        }
        sp
    }

    /// The first and last sample of row `y` that may be covered, or `None`.
    #[inline]
    fn at(&self, y: i32) -> Option<(i32, i32)> {
        let row = (y - self.y0) as f32;
        for &(v, d) in &self.flat[..self.n_flat] {
            if v + d * row < EDGE_EPS {
                return None;
            }
        }
        let (mut lo, mut hi) = (0.0f32, (self.xe - self.xs) as f32);
        for &(b, d) in &self.lower[..self.n_lower] {
            let x = b + d * row;
            if x > lo {
                lo = x;
            }
        }
        for &(b, d) in &self.upper[..self.n_upper] {
            let x = b + d * row;
            if x < hi {
                hi = x;
            }
        }
        if lo > hi + 1.0 {
            return None;
        }
        // Truncation, widened by one sample, bounds the span from outside; saturating
        // casts keep huge or NaN bounds in range.
        let l = self.xs + (lo as i32 - 1).clamp(0, self.xe - self.xs);
        let h = self.xs + (hi as i32 + 1).min(self.xe - self.xs);
        (l <= h).then_some((l, h))
    }
}

/// The steps of e0, e1 and z within a group of four samples and from group to group.
struct Steps {
    /// Offsets of the four samples of a group.
    lanes: [[f32; 4]; 3],
    /// From one group to the next.
    group: [f32; 3],
}

impl Steps {
    fn new(layout: &Layout, x: [f32; 3], y: [f32; 3]) -> Steps {
        let l = &layout.lanes;
        let lane = |k: usize| {
            [
                l[0].0 * x[k] + l[0].1 * y[k],
                l[1].0 * x[k] + l[1].1 * y[k],
                l[2].0 * x[k] + l[2].1 * y[k],
                l[3].0 * x[k] + l[3].1 * y[k],
            ]
        };
        let gw = layout.gw as f32;
        Steps {
            lanes: [lane(0), lane(1), lane(2)],
            group: [gw * x[0], gw * x[1], gw * x[2]],
        }
    }

    /// One row over `depth.len() / 4` groups starting at group `g0`; `start` holds e0, e1
    /// and z at the first sample of group 0.
    #[cfg(target_arch = "x86_64")]
    #[inline]
    fn row(&self, start: [f32; 3], g0: usize, id: u32, depth: &mut [f32], ids: &mut [u32]) {
        use std::arch::x86_64::*;
        assert!(depth.len() == ids.len() && depth.len().is_multiple_of(4));
        let g = g0 as f32;
        // SAFETY: SSE2 is part of the x86_64 baseline; every load and store is of four
        // elements inside `depth` and `ids` (same length, a multiple of four).
        unsafe {
            let ld = |a: &[f32; 4]| _mm_loadu_ps(a.as_ptr());
            let at = |k: usize| {
                _mm_add_ps(
                    _mm_set1_ps(start[k] + g * self.group[k]),
                    ld(&self.lanes[k]),
                )
            };
            let (mut e0, mut e1, mut z) = (at(0), at(1), at(2));
            let (s0, s1, sz) = (
                _mm_set1_ps(self.group[0]),
                _mm_set1_ps(self.group[1]),
                _mm_set1_ps(self.group[2]),
            );
            let (one, eps, idv) = (
                _mm_set1_ps(1.0),
                _mm_set1_ps(EDGE_EPS),
                _mm_castsi128_ps(_mm_set1_epi32(id as i32)),
            );
            let (dp, qp) = (depth.as_mut_ptr(), ids.as_mut_ptr() as *mut f32);
            let mut i = 0;
            while i < depth.len() {
                let e2 = _mm_sub_ps(_mm_sub_ps(one, e0), e1);
                let dv = _mm_loadu_ps(dp.add(i));
                let inside = _mm_and_ps(
                    _mm_and_ps(_mm_cmpge_ps(e0, eps), _mm_cmpge_ps(e1, eps)),
                    _mm_and_ps(_mm_cmpge_ps(e2, eps), _mm_cmplt_ps(z, dv)),
                );
                let nd = _mm_or_ps(_mm_and_ps(inside, z), _mm_andnot_ps(inside, dv));
                _mm_storeu_ps(dp.add(i), nd);
                let qv = _mm_loadu_ps(qp.add(i));
                let nq = _mm_or_ps(_mm_and_ps(inside, idv), _mm_andnot_ps(inside, qv));
                _mm_storeu_ps(qp.add(i), nq);
                e0 = _mm_add_ps(e0, s0);
                e1 = _mm_add_ps(e1, s1);
                z = _mm_add_ps(z, sz);
                i += 4;
            }
        }
    }

    /// [`Steps::row`] without SIMD, for other targets.
    #[cfg(not(target_arch = "x86_64"))]
    #[inline]
    fn row(&self, start: [f32; 3], g0: usize, id: u32, depth: &mut [f32], ids: &mut [u32]) {
        let g = g0 as f32;
        let mut v = [0, 1, 2].map(|k| start[k] + g * self.group[k]);
        for (d, q) in depth.chunks_exact_mut(4).zip(ids.chunks_exact_mut(4)) {
            for k in 0..4 {
                let a = v[0] + self.lanes[0][k];
                let b = v[1] + self.lanes[1][k];
                let zz = v[2] + self.lanes[2][k];
                let hit = a >= EDGE_EPS && b >= EDGE_EPS && 1.0 - a - b >= EDGE_EPS && zz < d[k];
                if hit {
                    d[k] = zz;
                    q[k] = id;
                }
            }
            for k in 0..3 {
                v[k] += self.group[k];
            }
        }
    }
}

#[inline]
fn min3(a: f32, b: f32, c: f32) -> f32 {
    let m = if a < b { a } else { b };
    if m < c {
        m
    } else {
        c
    }
}

#[inline]
fn max3(a: f32, b: f32, c: f32) -> f32 {
    let m = if a > b { a } else { b };
    if m > c {
        m
    } else {
        c
    }
}

/// ⌈x⌉, and 0 for negative x (SSE2 has no rounding instruction; `ceil` is a libm call).
/// The frame's coordinates are far below 2²⁴, where this is exact.
#[inline]
fn ceil_at_least_0(x: f32) -> f32 {
    if x.is_nan() || x <= 0.0 {
        return 0.0;
    }
    let t = (x as i32) as f32;
    if t < x {
        t + 1.0
    } else {
        t
    }
}

/// ⌊x⌋ for |x| below 2³¹ (the callers clamp the result to the frame).
#[inline]
fn floor(x: f32) -> f32 {
    let t = (x.clamp(-2.0e9, 2.0e9) as i32) as f32;
    if t > x {
        t - 1.0
    } else {
        t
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

/// sRGB byte to linear.
pub fn srgb_to_linear(c: u8) -> f32 {
    let c = c as f32 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Linear to sRGB: a 4096-entry table over 0–1.
fn srgb_table() -> &'static [u8; 4096] {
    static LUT: OnceLock<[u8; 4096]> = OnceLock::new();
    LUT.get_or_init(|| {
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
    })
}

/// Linear to sRGB byte.
pub fn linear_to_srgb(c: f32) -> u8 {
    srgb_table()[(c.clamp(0.0, 1.0) * 4095.0 + 0.5) as usize]
}
