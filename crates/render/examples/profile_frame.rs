//! Renders frames of the default avatar at 640x480 (2x2 supersampling), for profilers:
//! `cargo build --release -p gebaar-render --example profile_frame` and then e.g.
//! `valgrind --tool=callgrind target/release/examples/profile_frame 3` (instruction counts
//! are repeatable where wall-clock timings on a shared machine are not).

use avatar::default_avatar::default_avatar;
use hanim::{Affine3A, Quat};
use render::{render_frame, Camera, Image, Posed, Raster, Style};

fn main() {
    let frames: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(30);
    let a = default_avatar();
    let s = &a.skeleton;
    let cam = Camera::preset("front", &a, 640.0 / 480.0).unwrap();
    let (mut r, mut posed, mut img) = (Raster::default(), Posed::default(), Image::new(640, 480));
    let mut world = vec![Affine3A::IDENTITY; s.len()];
    let start = std::time::Instant::now();
    for i in 0..frames {
        // The same 30 poses whatever the frame count, so counts compare across runs.
        let t = (i % 30) as f32 / 29.0;
        let mut pose = s.neutral_pose();
        for (j, q) in [
            ("r_shoulder", Quat::from_rotation_x(-0.9 * t)),
            ("r_elbow", Quat::from_rotation_x(-1.6 * t)),
            ("l_shoulder", Quat::from_rotation_x(-0.5 * t)),
            ("l_elbow", Quat::from_rotation_x(-1.2 * t)),
        ] {
            pose.rotations[s.find(j).unwrap()] = q;
        }
        s.world_transforms(&pose, &mut world);
        render_frame(
            &a,
            &world,
            &cam,
            &Style::default(),
            &mut r,
            &mut posed,
            &mut img,
        );
    }
    let el = start.elapsed();
    println!(
        "{frames} frames in {:.3} s: {:.2} ms/frame",
        el.as_secs_f64(),
        el.as_secs_f64() * 1e3 / frames as f64
    );
}
