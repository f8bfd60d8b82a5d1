//! Skinned avatars whose joints carry a non-zero rotation (issue 13, item 2): Joe in four
//! files, two whose joints carry an initial pose (a kick) and two at rest, with the same
//! skin coordinates.  The skin's bind pose is the neutral pose of all four, so HELLO moves
//! the same joints to the same places on each.

mod common;
use common::*;

const FILES: [&str; 4] = [
    "JoeHAnimKick1a.x3d",
    "JoeHAnimKick1a.x3dv",
    "JoeDemo5JoeSkin5.x3d",
    "JoeDemo5JoeSkin5.x3dv",
];

/// World positions of the right arm's joints HELLO moves, every frame of HELLO at 10 fps.
fn arm_path(avatar: &std::path::Path) -> Vec<[f64; 3]> {
    let out = gebaar(&[
        "poses",
        &example("hello.signstep.xml"),
        "--avatar",
        path_str(avatar),
        "--fps",
        "10",
        "--world",
        "--json",
    ]);
    let v = json(&out);
    let mut path = Vec::new();
    for f in v["frames"].as_array().unwrap() {
        for j in ["r_shoulder", "r_elbow"] {
            let p = &f["joints"][j]["position"];
            path.push([0, 1, 2].map(|i| p[i].as_f64().unwrap()));
        }
    }
    path
}

#[test]
fn joe_salutes_the_same_whatever_his_files_joint_rotations() {
    let Some(data) = testdata("joe_salutes_the_same_whatever_his_files_joint_rotations") else {
        return;
    };
    let dir = data.join("avatars/x3d/joe");
    let paths: Vec<Vec<[f64; 3]>> = FILES.iter().map(|f| arm_path(&dir.join(f))).collect();
    for (f, p) in FILES.iter().zip(&paths).skip(1) {
        assert_eq!(p.len(), paths[0].len(), "{f}");
        let worst = p
            .iter()
            .zip(&paths[0])
            .map(|(a, b)| (0..3).map(|i| (a[i] - b[i]).abs()).fold(0.0, f64::max))
            .fold(0.0, f64::max);
        assert!(
            worst < 1e-3,
            "{f}: the arm is {worst} m away from {}'s",
            FILES[0]
        );
    }
    // A salute: the right elbow is out to the right at shoulder height, not over the head.
    let elbow = paths[0][paths[0].len() / 2 + 1];
    assert!(
        elbow[0] < -0.2,
        "the right elbow is not out to the right: {elbow:?}"
    );
    assert!((1.2..1.6).contains(&elbow[1]), "{elbow:?}");
}

/// The initial pose is said once, and the avatar info agrees across the twins.
#[test]
fn the_initial_pose_is_reported_and_the_bind_pose_used() {
    let Some(data) = testdata("the_initial_pose_is_reported_and_the_bind_pose_used") else {
        return;
    };
    let dir = data.join("avatars/x3d/joe");
    let info = |f: &str| {
        json(&gebaar(&[
            "avatar",
            "info",
            path_str(&dir.join(f)),
            "--json",
        ]))
    };
    let posed = info("JoeHAnimKick1a.x3d");
    let rest = info("JoeHAnimKick1a.x3dv");
    let warnings: Vec<&str> = posed["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w.as_str().unwrap())
        .collect();
    assert!(
        warnings.iter().any(|w| w.contains(
            "14 joints of this skinned humanoid carry a rotation or translation (an initial pose); the skin's bind pose"
        )),
        "{warnings:?}"
    );
    assert_eq!(posed["joints"], rest["joints"]);
    assert_eq!(posed["triangles"], rest["triangles"]);
}
