//! Export of a 3.5 s, 30 fps animation of every joint of the default avatar (106 frames,
//! about the size of the example signs) to each format.  Run: `cargo bench -p gebaar-export`.

use export::{Keyframes, Motion};
use hanim::{Pose, Quat, Vec3};

fn main() {
    divan::main();
}

fn frames() -> (avatar::Avatar, Vec<f32>, Vec<Pose>) {
    let a = avatar::default_avatar::default_avatar();
    let n = a.skeleton.len();
    let times: Vec<f32> = (0..106).map(|i| i as f32 / 30.0).collect();
    let frames = times
        .iter()
        .map(|&t| {
            let mut p = a.skeleton.neutral_pose();
            for j in 0..n {
                let phase = t * 2.0 + j as f32 * 0.37;
                p.rotations[j] = Quat::from_euler(
                    glam::EulerRot::XYZ,
                    phase.sin() * 0.4,
                    phase.cos() * 0.2,
                    0.0,
                );
            }
            p.translations[0] = Vec3::new(0.0, (t * 3.0).sin() * 0.01, 0.0);
            p
        })
        .collect();
    (a, times, frames)
}

#[divan::bench]
fn glb(bencher: divan::Bencher) {
    let (a, times, frames) = frames();
    let keys = Keyframes {
        name: "bench",
        times,
        frames,
        joints: (0..a.skeleton.len()).collect(),
    };
    bencher.bench(|| export::gltf::to_glb(&a, &keys).unwrap().len());
}

#[divan::bench]
fn bvh(bencher: divan::Bencher) {
    let (a, _, frames) = frames();
    let m = Motion {
        skeleton: &a.skeleton,
        fps: 30.0,
        frames,
    };
    bencher.bench(|| export::bvh::to_bvh(&m).len());
}

#[divan::bench]
fn pose(bencher: divan::Bencher) {
    let (a, _, frames) = frames();
    let m = Motion {
        skeleton: &a.skeleton,
        fps: 30.0,
        frames,
    };
    bencher.bench(|| export::pose::to_pose(&m).unwrap().len());
}
