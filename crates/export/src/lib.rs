//! Exporters: an animation given as sampled poses of a skeleton, written to open formats.
//!
//! * [`bvh`]: BVH (Biovision hierarchy) — the skeleton as a hierarchy with offsets from the
//!   joint centres (metres, H-Anim names) and one frame of channels per sample.
//! * [`pose`]: the `.pose` format of the sign-language-processing tools (spec v0.1) — world
//!   positions of the body and hand joints per frame, with confidence.
//!
//! * [`gltf`]: glTF 2.0 (`.glb`, `.gltf`) — the avatar (nodes, meshes, materials, skins)
//!   with the animation as keyframed channels.
//!
//! Exporters see only the avatar model, the skeleton and sampled poses: no notation and no
//! input file formats.

pub mod bvh;
pub mod gltf;
pub mod pose;

use hanim::{Pose, Skeleton};

/// An animation sampled at a fixed rate.
pub struct Motion<'a> {
    pub skeleton: &'a Skeleton,
    pub fps: f32,
    /// One pose per frame.
    pub frames: Vec<Pose>,
}

/// An animation as keyframes at chosen times (not necessarily evenly spaced), for formats
/// that interpolate between keys.
pub struct Keyframes<'a> {
    pub name: &'a str,
    /// Strictly increasing, in seconds.
    pub times: Vec<f32>,
    /// One pose per time.
    pub frames: Vec<Pose>,
    /// Skeleton indices of the joints that move (the others keep the neutral pose).
    pub joints: Vec<usize>,
}
