use hanim::{Affine3A, Quat, Skeleton};

fn main() {
    divan::main();
}

/// Forward kinematics of the full LOA-4 skeleton (146 joints).
#[divan::bench]
fn fk_loa4(bencher: divan::Bencher) {
    let s = Skeleton::loa4();
    let mut pose = s.neutral_pose();
    for (i, r) in pose.rotations.iter_mut().enumerate() {
        *r = Quat::from_rotation_y(i as f32 * 0.01);
    }
    let mut out = vec![Affine3A::IDENTITY; s.len()];
    bencher.bench_local(|| {
        s.world_transforms(divan::black_box(&pose), &mut out);
        divan::black_box(&out);
    });
}
