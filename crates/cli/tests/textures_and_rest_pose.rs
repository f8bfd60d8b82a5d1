//! Textures on real avatars, missing textures as one warning, rest-pose normalisation of
//! VRM avatars and of arms held out, and the signing camera's framing.

mod common;
use common::*;

#[test]
fn jin_without_its_images_folder_loads_untextured_with_one_warning() {
    let Some(data) = testdata("jin_without_images") else {
        return;
    };
    let dir = scratch("jin_no_images");
    let src = data.join("avatars/x3d/jin/JinLOA4.x3d");
    let copy = dir.join("JinLOA4.x3d");
    std::fs::copy(&src, &copy).unwrap();
    let j = json(&gebaar(&["avatar", "info", "--json", path_str(&copy)]));
    assert_eq!(j["textures"], 0);
    let warnings: Vec<&str> = j["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|w| w.as_str())
        .filter(|w| w.contains("texture"))
        .collect();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(warnings[0].contains("images/Jin.png"), "{}", warnings[0]);
    assert!(warnings[0].contains("network URL"), "{}", warnings[0]);
    // It still renders (untextured), and the original is textured.
    let png = dir.join("jin.png");
    ok(&gebaar(&[
        "render",
        &example("hello.signstep.xml"),
        "--avatar",
        path_str(&copy),
        "--at",
        "0",
        "--size",
        "64x48",
        "-o",
        path_str(&png),
    ]));
    let j = json(&gebaar(&["avatar", "info", "--json", path_str(&src)]));
    assert_eq!(j["textures"], 1);
    assert_eq!(j["rest_pose"], "neutral");
}

#[test]
fn every_vrm_avatar_stands_in_the_neutral_pose() {
    let Some(data) = testdata("vrm_neutral_pose") else {
        return;
    };
    let mut checked = 0;
    for dir in ["avatars/gltf/vrm_spec_samples"] {
        for e in std::fs::read_dir(data.join(dir)).unwrap() {
            let p = e.unwrap().path();
            if p.extension().and_then(|x| x.to_str()) != Some("vrm") {
                continue;
            }
            let (a, _) = avatar::load_path(&p, avatar::Limits::default())
                .unwrap_or_else(|(d, _)| panic!("{}: {d}", p.display()));
            let (l, r) = avatar::rest_pose::arm_angles(&a);
            let (Some(l), Some(r)) = (l, r) else { continue };
            assert!(
                l < 15.0 && r < 15.0,
                "{}: upper arms {l:.0}° {r:.0}°",
                p.display()
            );
            // At t = 0 of any script the pose is the neutral one: the same skeleton.
            let j = json(&gebaar(&["avatar", "info", "--json", path_str(&p)]));
            assert_eq!(j["rest_pose"], "normalised", "{}", p.display());
            assert!(j["warnings"]
                .as_array()
                .unwrap()
                .iter()
                .any(|w| w.as_str().unwrap().contains("neutral pose")));
            checked += 1;
        }
    }
    assert!(checked >= 3, "{checked} VRM files checked");
}

/// An H-Anim figure whose arms stand out (dork: the upper arms 20° from vertical, the
/// elbows bent 20° sideways) is brought to the neutral pose: arms hanging, elbows
/// straight; figures that hang their arms already are left as they are.
#[test]
fn arms_held_out_are_brought_down_and_hanging_arms_are_left() {
    let Some(data) = testdata("rest_pose_arms_out") else {
        return;
    };
    let dork = data.join("avatars/vrml/freewrl_hanim/dork-proto.wrl");
    let (a, _) = avatar::load_path(&dork, avatar::Limits::default())
        .unwrap_or_else(|(d, _)| panic!("{}: {d}", dork.display()));
    let (Some(l), Some(r)) = avatar::rest_pose::arm_angles(&a) else {
        panic!("dork has both arms");
    };
    assert!(
        l < 6.0 && r < 6.0,
        "upper arms {l:.1}° {r:.1}° from vertical"
    );
    let s = &a.skeleton;
    for side in ["l", "r"] {
        let at = |n: &str| s.centres()[s.find(&format!("{side}_{n}")).unwrap()];
        let (u, f) = (
            at("elbow") - at("shoulder"),
            at("radiocarpal") - at("elbow"),
        );
        let bend = u.angle_between(f).to_degrees();
        assert!(bend < 2.0, "{side} elbow bent {bend:.1}°");
    }
    let j = json(&gebaar(&["avatar", "info", "--json", path_str(&dork)]));
    assert_eq!(j["rest_pose"], "normalised");
    for hanging in [
        "avatars/x3d/jin/JinLOA4.x3d",
        "avatars/x3d/HAnimSpecificationLOA3Illustrated.x3d",
        "avatars/vrml/freewrl_hanim/nancy_h-anim.wrl",
    ] {
        let j = json(&gebaar(&[
            "avatar",
            "info",
            "--json",
            path_str(&data.join(hanging)),
        ]));
        assert_eq!(j["rest_pose"], "neutral", "{hanging}");
    }
}

#[test]
fn the_default_avatar_is_in_the_neutral_pose_with_sites_on_the_skin() {
    let j = json(&gebaar(&["avatar", "info", "--json", "default"]));
    assert_eq!(j["rest_pose"], "neutral");
    assert_eq!(j["sites"], 82);
    assert_eq!(j["format"], "builtin");
}

#[test]
fn the_signing_camera_shows_the_face_at_a_fifth_of_the_frame_or_more() {
    let a = avatar::default_avatar::default_avatar();
    for (w, h) in [(640u32, 480u32), (1280, 720), (480, 480)] {
        for name in ["signing", "signing-3q"] {
            let cam = render::Camera::preset(name, &a, w as f32 / h as f32).unwrap();
            let vp = cam.projection(w as f32 / h as f32) * cam.view();
            let y = |p: hanim::Vec3| {
                let c = vp * p.extend(1.0);
                c.y / c.w
            };
            let site = |n: &str| a.sites.iter().find(|s| s.name == n).unwrap().position;
            // Hairline: the front of the hair above the sellion; chin: the bottom of the
            // jaw below the supramenton.
            let chin = site("supramenton") - hanim::Vec3::new(0.0, 0.025, 0.005);
            let hairline = site("sellion") + hanim::Vec3::new(0.0, 0.07, -0.01);
            let face = (y(hairline) - y(chin)) / 2.0;
            assert!(
                face >= 0.20,
                "{name} {w}x{h}: face {:.1} % of the height",
                face * 100.0
            );
            // Head to hips: the top of the head and the hips are in the frame.
            let top = site("skull_vertex");
            assert!(
                y(top) < 1.0 && y(top) > 0.8,
                "{name}: top of head at {}",
                y(top)
            );
            let hip = a.skeleton.centres()[a.skeleton.find("l_hip").unwrap()];
            assert!(
                y(hip) > -1.05 && y(hip) < -0.8,
                "{name}: hips at {}",
                y(hip)
            );
        }
    }
}

#[test]
fn textures_are_carried_into_gltf_export() {
    let Some(data) = testdata("textures_in_gltf_export") else {
        return;
    };
    let dir = scratch("textures_export");
    let jin = data.join("avatars/x3d/jin/JinLOA4.x3d");
    for out in ["jin.glb", "jin.gltf"] {
        let out = dir.join(out);
        ok(&gebaar(&[
            "export",
            &example("hello.signstep.xml"),
            "--avatar",
            path_str(&jin),
            "-o",
            path_str(&out),
        ]));
        let j = json(&gebaar(&["avatar", "info", "--json", path_str(&out)]));
        assert_eq!(j["textures"], 1, "{}", out.display());
        assert!(j["warnings"].as_array().unwrap().is_empty(), "{j}");
    }
}
