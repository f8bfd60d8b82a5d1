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

/// Candidate key times for [`Keyframes`]: every `boundary` (the script's segment starts
/// and ends) and samples at `fps` in between, within `0..=duration`, sorted, without
/// near-duplicates.  The glTF writer then drops the keys interpolation reproduces.
pub fn key_times(duration: f32, fps: f32, boundaries: impl IntoIterator<Item = f32>) -> Vec<f32> {
    let d = duration.max(0.0);
    let n = (d * fps - 1e-4).ceil().max(0.0) as usize;
    let mut times: Vec<f32> = (0..=n).map(|i| (i as f32 / fps).min(d)).collect();
    times.extend(
        boundaries
            .into_iter()
            .filter(|t| t.is_finite())
            .map(|t| t.clamp(0.0, d)),
    );
    times.sort_by(f32::total_cmp);
    times.dedup_by(|a, b| (*a - *b).abs() < 1e-5);
    times
}

#[cfg(test)]
mod tests {
    #[test]
    fn key_times_merge_boundaries_into_the_samples() {
        let t = super::key_times(1.0, 4.0, [0.3, 0.5, 1.0, 2.0]);
        assert_eq!(t, [0.0, 0.25, 0.3, 0.5, 0.75, 1.0]);
    }
}
