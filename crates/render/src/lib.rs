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

pub use camera::{signing_space, Camera, PRESETS};
pub use raster::{linear_to_srgb, srgb_to_linear, DrawMesh, Image, Raster, Style};
pub use shade::{camera_lights, Lights};

use avatar::Avatar;
use hanim::{Affine3A, Mat4, Vec3};

/// Per-frame vertex buffers of a posed avatar, reused between frames (one per thread).
#[derive(Default)]
pub struct Posed {
    meshes: Vec<(Vec<Vec3>, Vec<Vec3>)>,
    skins: Vec<(Vec<Vec3>, Vec<Vec3>)>,
    matrices: Vec<Mat4>,
}

/// The colour of a material as linear RGB (materials hold sRGB-style 0–1 values, as
/// VRML/X3D/glTF factors do in practice).
fn linear(c: [f32; 3]) -> [f32; 3] {
    c.map(|x| srgb_to_linear((x.clamp(0.0, 1.0) * 255.0 + 0.5) as u8))
}

impl Posed {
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
        for (sk, (p, n)) in avatar.skins.iter().zip(&mut self.skins) {
            p.clear();
            n.clear();
            for ((v, nv), inf) in sk.positions.iter().zip(&sk.normals).zip(&sk.influences) {
                let mut m = Mat4::ZERO;
                for &(j, w) in inf {
                    if w > 0.0 {
                        m += self
                            .matrices
                            .get(j as usize)
                            .copied()
                            .unwrap_or(Mat4::IDENTITY)
                            * w;
                    }
                }
                p.push(m.transform_point3(*v));
                n.push(m.transform_vector3(*nv));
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
                specular: s.material.specular.iter().sum::<f32>() / 3.0,
                shininess: s.material.shininess,
                double_sided: s.material.double_sided,
            });
        }
        out
    }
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
