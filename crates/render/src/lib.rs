//! Headless rendering (Fourie 2006, §4.4): an avatar in a pose → pixels, with our own CPU
//! rasteriser (no GPU or system library: it works on every machine and in CI, and its
//! output is deterministic), and writers for PNG, GIF, PNG sequences, MP4/WebM (through
//! ffmpeg) and contact sheets.
//!
//! The renderer reads only the avatar model and joint transforms; it knows no notation.

mod camera;
mod gif_frame;
mod lzw;
pub mod quantize;
mod raster;
mod shade;
pub mod stream;
pub mod text;
pub mod write;

pub use camera::{
    hand_points, signing_space, Camera, HandsDwelling, DWELLING_POSES, DWELLING_SPEED, PRESETS,
    VIEW_MARGIN,
};
pub use raster::{linear_to_srgb, srgb_to_linear, DrawMesh, Image, Raster, Style};
pub use shade::{camera_lights, Lights};

use avatar::{Avatar, Skinning};
use hanim::{Affine3A, Mat4, Quat, Vec3, Vec4};

/// Per-frame vertex buffers of a posed avatar, reused between frames (one per thread).
#[derive(Default)]
pub struct Posed {
    meshes: Vec<(Vec<Vec3>, Vec<Vec3>)>,
    skins: Vec<(Vec<Vec3>, Vec<Vec3>)>,
    matrices: Vec<Mat4>,
    /// Per joint, the same rigid transform as a unit dual quaternion (real, dual part).
    duals: Vec<(Vec4, Vec4)>,
    /// Every update is of one avatar ([`Posed::for_one_avatar`]): skin vertices none of
    /// whose joints moved since the last update keep their positions.
    one_avatar: bool,
    /// The skinning matrices of the last update, and which joints' changed since.
    prev_matrices: Vec<Mat4>,
    moved: Vec<bool>,
}

/// A rigid transform (rotation `q`, then translation `t`) as a dual quaternion.
fn dual_quat(q: Quat, t: Vec3) -> (Vec4, Vec4) {
    let r = Vec4::from(q);
    // dual = ½ · (t, 0) · q
    let (x, y, z) = (t.x, t.y, t.z);
    let d = Vec4::new(
        0.5 * (x * q.w + y * q.z - z * q.y),
        0.5 * (-x * q.z + y * q.w + z * q.x),
        0.5 * (x * q.y - y * q.x + z * q.w),
        0.5 * (-x * q.x - y * q.y - z * q.z),
    );
    (r, d)
}

/// Applies a blended (not yet normalised) dual quaternion to a point and a normal.
#[inline]
fn apply_dual(real: Vec4, dual: Vec4, p: Vec3, n: Vec3) -> (Vec3, Vec3) {
    let len = real.length();
    if len < 1e-12 {
        return (p, n);
    }
    let (r, d) = (real / len, dual / len);
    let q = Quat::from_vec4(r);
    // translation = 2 · dual · conj(real)
    let (rv, dv) = (Vec3::new(r.x, r.y, r.z), Vec3::new(d.x, d.y, d.z));
    let t = 2.0 * (dv * r.w - rv * d.w + rv.cross(dv));
    (q * p + t, q * n)
}

/// A skin vertex (`p`, normal `n`) blended between its joints' dual quaternions.
#[inline]
fn blend_dual(duals: &[(Vec4, Vec4)], inf: &avatar::Influences, p: Vec3, n: Vec3) -> (Vec3, Vec3) {
    let (mut real, mut dual) = (Vec4::ZERO, Vec4::ZERO);
    let mut pivot = None;
    for &(j, w) in inf {
        if w > 0.0 {
            let (r, d) = duals
                .get(j as usize)
                .copied()
                .unwrap_or((Vec4::W, Vec4::ZERO));
            // The shorter way round: the same hemisphere as the first.
            let first = *pivot.get_or_insert(r);
            let w = if r.dot(first) < 0.0 { -w } else { w };
            real += r * w;
            dual += d * w;
        }
    }
    apply_dual(real, dual, p, n)
}

/// A skin vertex blended linearly between its joints' skinning matrices.
#[inline]
fn blend_linear(matrices: &[Mat4], inf: &avatar::Influences, p: Vec3, n: Vec3) -> (Vec3, Vec3) {
    let mut m = Mat4::ZERO;
    for &(j, w) in inf {
        if w > 0.0 {
            m += matrices.get(j as usize).copied().unwrap_or(Mat4::IDENTITY) * w;
        }
    }
    (m.transform_point3(p), m.transform_vector3(n))
}

/// The colour of a material as linear RGB (materials hold sRGB-style 0–1 values, as
/// VRML/X3D/glTF factors do in practice).
fn linear(c: [f32; 3]) -> [f32; 3] {
    c.map(|x| srgb_to_linear((x.clamp(0.0, 1.0) * 255.0 + 0.5) as u8))
}

impl Posed {
    /// A `Posed` for updates of one avatar only (an animation rendered frame after
    /// frame): a skin vertex none of whose joints moved since the previous update is not
    /// skinned again, which gives the same positions.  Updating it with another avatar
    /// would keep vertices of the first: use [`Posed::default`] where the avatar can
    /// change.
    pub fn for_one_avatar() -> Posed {
        Posed {
            one_avatar: true,
            ..Posed::default()
        }
    }

    /// Moves every vertex of `avatar` to the pose whose joint frames are `world`
    /// (`hanim::Skeleton::world_transforms`): rigid meshes follow their joint, skins blend
    /// their joints linearly.
    pub fn update(&mut self, avatar: &Avatar, world: &[Affine3A]) {
        let centres = avatar.skeleton.centres();
        self.matrices.clear();
        self.matrices.extend(
            world
                .iter()
                .zip(centres)
                .map(|(w, c)| Mat4::from(*w) * Mat4::from_translation(-*c)),
        );
        self.meshes
            .resize_with(avatar.meshes.len(), Default::default);
        for (m, (p, n)) in avatar.meshes.iter().zip(&mut self.meshes) {
            let s = self
                .matrices
                .get(m.joint)
                .copied()
                .unwrap_or(Mat4::IDENTITY);
            p.clear();
            n.clear();
            p.extend(m.positions.iter().map(|v| s.transform_point3(*v)));
            n.extend(m.normals.iter().map(|v| s.transform_vector3(*v)));
        }
        self.skins.resize_with(avatar.skins.len(), Default::default);
        // Which joints moved since the last update (all of them without one).
        let again =
            self.one_avatar
                && self.prev_matrices.len() == self.matrices.len()
                && avatar.skins.iter().zip(&self.skins).all(|(sk, (p, n))| {
                    p.len() == sk.positions.len() && n.len() == sk.normals.len()
                });
        self.moved.clear();
        self.moved.extend(
            self.matrices
                .iter()
                .enumerate()
                .map(|(j, m)| !again || self.prev_matrices[j] != *m),
        );
        if self.one_avatar {
            self.prev_matrices.clone_from(&self.matrices);
        }
        let moved = &self.moved;
        let unmoved = |inf: &[(u16, f32)]| {
            again
                && inf
                    .iter()
                    .all(|&(j, w)| w <= 0.0 || !moved.get(j as usize).copied().unwrap_or(true))
        };
        let dq = avatar.skinning == Skinning::DualQuaternion;
        if dq {
            self.duals.clear();
            self.duals.extend(self.matrices.iter().map(|m| {
                let (_, r, t) = m.to_scale_rotation_translation();
                dual_quat(r.normalize(), t)
            }));
        }
        let (duals, matrices) = (&self.duals, &self.matrices);
        let blend = |inf: &avatar::Influences, v: Vec3, nv: Vec3| {
            if dq {
                blend_dual(duals, inf, v, nv)
            } else {
                blend_linear(matrices, inf, v, nv)
            }
        };
        for (sk, (p, n)) in avatar.skins.iter().zip(&mut self.skins) {
            let vertices = sk.positions.iter().zip(&sk.normals).zip(&sk.influences);
            if again {
                for (k, ((v, nv), inf)) in vertices.enumerate() {
                    if !unmoved(inf) {
                        (p[k], n[k]) = blend(inf, *v, *nv);
                    }
                }
            } else {
                p.clear();
                n.clear();
                for ((v, nv), inf) in vertices {
                    let (pp, nn) = blend(inf, *v, *nv);
                    p.push(pp);
                    n.push(nn);
                }
            }
        }
    }

    /// The posed meshes, ready for [`Raster::render`].
    pub fn draw_list<'a>(&'a self, avatar: &'a Avatar) -> Vec<DrawMesh<'a>> {
        let mut out = Vec::with_capacity(self.meshes.len() + self.skins.len());
        for (m, (p, n)) in avatar.meshes.iter().zip(&self.meshes) {
            out.push(DrawMesh {
                positions: p,
                normals: n,
                triangles: &m.triangles,
                colour: linear(m.material.diffuse),
                colors: m.colors.as_deref(),
                uvs: m.uvs.as_deref(),
                texture: texture_of(avatar, &m.material, m.uvs.as_deref()),
                specular: m.material.specular.iter().sum::<f32>() / 3.0,
                shininess: m.material.shininess,
                double_sided: m.material.double_sided,
            });
        }
        for (s, (p, n)) in avatar.skins.iter().zip(&self.skins) {
            out.push(DrawMesh {
                positions: p,
                normals: n,
                triangles: &s.triangles,
                colour: linear(s.material.diffuse),
                colors: s.colors.as_deref(),
                uvs: s.uvs.as_deref(),
                texture: texture_of(avatar, &s.material, s.uvs.as_deref()),
                specular: s.material.specular.iter().sum::<f32>() / 3.0,
                shininess: s.material.shininess,
                double_sided: s.material.double_sided,
            });
        }
        out
    }
}

/// The texture a material shows, when the mesh has texture coordinates for it.
fn texture_of<'a>(
    avatar: &'a Avatar,
    m: &avatar::Material,
    uvs: Option<&[[f32; 2]]>,
) -> Option<&'a avatar::Texture> {
    uvs?;
    avatar.textures.get(m.texture? as usize)
}

/// Renders one frame of `avatar` in the pose `world` (joint frames) into `out`.
pub fn render_frame(
    avatar: &Avatar,
    world: &[Affine3A],
    camera: &Camera,
    style: &Style,
    raster: &mut Raster,
    posed: &mut Posed,
    out: &mut Image,
) {
    posed.update(avatar, world);
    let list = posed.draw_list(avatar);
    raster.render(&list, camera, style, out);
}
