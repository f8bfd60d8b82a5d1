//! The avatar model: one normalised, trusted description of a humanoid that everything
//! downstream reads.  Loaders resolve every format quirk; nothing here knows a file format.
//!
//! All geometry is in humanoid coordinates of the neutral pose (metres, +y up, +z forward,
//! +x to the humanoid's left), with the file's transforms baked in.  A rigid mesh hangs from
//! one joint: a vertex `p` is drawn at `world[joint].transform_point3(p - centre[joint])`.

use diag::Diagnostic;
use hanim::{Quat, Skeleton, Vec3};
use std::fmt;

/// The file format an avatar came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Vrml97,
    X3dXml,
    X3dClassic,
    Gltf,
    /// Gebaar's embedded default avatar.
    Builtin,
}

impl Format {
    /// The name used by `gebaar avatar info --json`.
    pub fn as_str(self) -> &'static str {
        match self {
            Format::Vrml97 => "vrml97",
            Format::X3dXml => "x3d-xml",
            Format::X3dClassic => "x3d-classic",
            Format::Gltf => "gltf",
            Format::Builtin => "builtin",
        }
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Surface appearance of a mesh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    pub diffuse: [f32; 3],
    pub specular: [f32; 3],
    pub shininess: f32,
    pub transparency: f32,
    /// Both faces of each triangle are visible (VRML/X3D `solid FALSE`, glTF
    /// `doubleSided`); otherwise back faces may be culled.
    pub double_sided: bool,
    /// Index into [`Avatar::textures`] of the image that colours the surface (multiplied
    /// by `diffuse`), read through the mesh's texture coordinates.
    pub texture: Option<u32>,
}

impl Default for Material {
    /// VRML97/X3D Material defaults.
    fn default() -> Self {
        Material {
            diffuse: [0.8, 0.8, 0.8],
            specular: [0.0, 0.0, 0.0],
            shininess: 0.2,
            transparency: 0.0,
            double_sided: false,
            texture: None,
        }
    }
}

/// A decoded texture image: sRGB RGBA, 8 bits a channel, rows top to bottom (the image's
/// first row is `t` = 1).
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    /// Where it came from (a file name, or a description of embedded data).
    pub source: String,
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
    /// Texture coordinates outside 0–1 repeat (otherwise they are clamped).
    pub repeat_s: bool,
    pub repeat_t: bool,
}

impl Texture {
    /// The colour at texture coordinates (`s`, `t`), bilinearly filtered, as sRGB 0–1.
    pub fn sample(&self, s: f32, t: f32) -> [f32; 4] {
        let (w, h) = (self.width.max(1) as usize, self.height.max(1) as usize);
        if self.rgba.len() < w * h * 4 {
            return [1.0; 4];
        }
        let wrap = |x: f32, n: usize, repeat: bool| -> f32 {
            let x = if x.is_finite() { x } else { 0.0 };
            let x = if repeat {
                x - x.floor()
            } else {
                x.clamp(0.0, 1.0)
            };
            x * n as f32 - 0.5
        };
        let fx = wrap(s, w, self.repeat_s);
        // t = 1 is the first row.
        let fy = wrap(1.0 - t, h, self.repeat_t);
        let (x0, y0) = (fx.floor(), fy.floor());
        let (ax, ay) = (fx - x0, fy - y0);
        let idx = |x: f32, n: usize, repeat: bool| -> usize {
            let i = x as i64;
            if repeat {
                i.rem_euclid(n as i64) as usize
            } else {
                i.clamp(0, n as i64 - 1) as usize
            }
        };
        let (xa, xb) = (idx(x0, w, self.repeat_s), idx(x0 + 1.0, w, self.repeat_s));
        let (ya, yb) = (idx(y0, h, self.repeat_t), idx(y0 + 1.0, h, self.repeat_t));
        let px = |x: usize, y: usize, c: usize| self.rgba[(y * w + x) * 4 + c] as f32 / 255.0;
        let mut out = [0.0; 4];
        for (c, o) in out.iter_mut().enumerate() {
            let top = px(xa, ya, c) * (1.0 - ax) + px(xb, ya, c) * ax;
            let bottom = px(xa, yb, c) * (1.0 - ax) + px(xb, yb, c) * ax;
            *o = top * (1.0 - ay) + bottom * ay;
        }
        out
    }
}

/// Whether the avatar's geometry came in the H-Anim neutral pose or was brought to it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RestPose {
    /// The file's bind pose is the neutral pose.
    Neutral,
    /// The file's bind pose (a T- or A-pose) was turned into the neutral pose on load.
    Normalised,
}

impl RestPose {
    pub fn as_str(self) -> &'static str {
        match self {
            RestPose::Neutral => "neutral",
            RestPose::Normalised => "normalised",
        }
    }
}

/// How skins blend their joints.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Skinning {
    /// Linear blend skinning (H-Anim, glTF).
    Linear,
    /// Dual-quaternion skinning (keeps the volume of twisted wrists and elbows).
    DualQuaternion,
}

/// A triangle mesh rigidly attached to one joint.
#[derive(Clone, Debug, PartialEq)]
pub struct Mesh {
    /// Skeleton index of the joint it moves with.
    pub joint: usize,
    /// The H-Anim segment it belongs to, when it has one.
    pub segment: Option<String>,
    pub positions: Vec<Vec3>,
    /// One unit normal per position.
    pub normals: Vec<Vec3>,
    /// Per-vertex colours, when the file gives them (they replace the diffuse colour).
    pub colors: Option<Vec<[f32; 3]>>,
    /// Texture coordinates (s, t), one per position, when the mesh is textured.
    pub uvs: Option<Vec<[f32; 2]>>,
    /// Counter-clockwise triangles (front faces).
    pub triangles: Vec<[u32; 3]>,
    pub material: Material,
}

/// Up to four joint influences of one skin vertex: `(skeleton index, weight)`, weights
/// summing to 1.
pub type Influences = [(u16, f32); 4];

/// A skinned mesh: vertices blended between joints.
#[derive(Clone, Debug, PartialEq)]
pub struct Skin {
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
    pub colors: Option<Vec<[f32; 3]>>,
    /// Texture coordinates, one per position, when the skin is textured.
    pub uvs: Option<Vec<[f32; 2]>>,
    pub triangles: Vec<[u32; 3]>,
    pub material: Material,
    /// One entry per position.
    pub influences: Vec<Influences>,
}

/// A site (feature point or attachment point).
#[derive(Clone, Debug, PartialEq)]
pub struct Site {
    pub name: String,
    /// Skeleton index of the joint it moves with.
    pub joint: usize,
    pub position: Vec3,
}

/// A camera the file defines.
#[derive(Clone, Debug, PartialEq)]
pub struct Viewpoint {
    pub name: String,
    pub position: Vec3,
    pub orientation: Quat,
    /// Vertical field of view in radians.
    pub field_of_view: f32,
}

/// Joint limits the file gives (H-Anim `llimit`/`ulimit`/`limitOrientation`), radians per
/// local axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FileLimit {
    pub lower: Vec3,
    pub upper: Vec3,
    pub orientation: Quat,
}

/// A loaded humanoid.
#[derive(Clone, Debug)]
pub struct Avatar {
    /// The humanoid's name (`HAnimHumanoid name`, or the file name).
    pub name: String,
    /// H-Anim version the file declares ("1.0", "1.1", "2.0"), or "" when it says none.
    pub hanim_version: String,
    pub format: Format,
    /// Skeleton with canonical H-Anim 2.0 names where the joints have H-Anim names.
    pub skeleton: Skeleton,
    /// Limits per skeleton joint, when the file has them.
    pub limits: Vec<Option<FileLimit>>,
    pub meshes: Vec<Mesh>,
    pub skins: Vec<Skin>,
    pub sites: Vec<Site>,
    pub viewpoints: Vec<Viewpoint>,
    /// Texture images, referred to by [`Material::texture`].
    pub textures: Vec<Texture>,
    /// Whether the file was in the neutral pose or was brought to it.
    pub rest_pose: RestPose,
    pub skinning: Skinning,
    /// What the loader noticed (unknown nodes, unresolved Inlines, ...).
    pub warnings: Vec<Diagnostic>,
}

impl Avatar {
    /// Highest H-Anim level of articulation whose every joint the avatar has.
    pub fn loa(&self) -> u8 {
        self.skeleton.loa()
    }

    pub fn triangle_count(&self) -> usize {
        self.meshes.iter().map(|m| m.triangles.len()).sum::<usize>()
            + self.skins.iter().map(|s| s.triangles.len()).sum::<usize>()
    }

    pub fn is_skinned(&self) -> bool {
        !self.skins.is_empty()
    }

    pub fn limit_count(&self) -> usize {
        self.limits.iter().filter(|l| l.is_some()).count()
    }

    /// Axis-aligned bounds of all geometry in the neutral pose (the joint centres when the
    /// avatar has no geometry).
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        let points = self
            .meshes
            .iter()
            .flat_map(|m| m.positions.iter())
            .chain(self.skins.iter().flat_map(|s| s.positions.iter()));
        let mut any = false;
        for p in points {
            lo = lo.min(*p);
            hi = hi.max(*p);
            any = true;
        }
        if !any {
            for c in self.skeleton.centres() {
                lo = lo.min(*c);
                hi = hi.max(*c);
            }
        }
        (lo, hi)
    }
}
