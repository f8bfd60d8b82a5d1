//! A .glb read back with the `gltf` crate (an independent reader): the nodes, meshes and
//! skin are where the avatar has them, and the animation channels, interpolated as glTF
//! viewers do, reproduce every sampled pose, including the keys the exporter dropped.

use export::Keyframes;
use hanim::{Pose, Quat, Vec3};

fn motion(a: &avatar::Avatar) -> (Vec<f32>, Vec<Pose>, Vec<usize>) {
    let moved: Vec<usize> = [
        "l_shoulder",
        "l_elbow",
        "r_radiocarpal",
        "r_metacarpophalangeal_2",
        "humanoid_root",
    ]
    .iter()
    .map(|n| a.skeleton.find(n).unwrap())
    .collect();
    let times: Vec<f32> = (0..=90).map(|i| i as f32 / 30.0).collect();
    let frames = times
        .iter()
        .map(|&t| {
            let mut p = a.skeleton.neutral_pose();
            // An eased turn over the first second, a hold, then a long slow turn.
            let e = |x: f32| {
                let x = x.clamp(0.0, 1.0);
                x * x * (3.0 - 2.0 * x)
            };
            p.rotations[moved[0]] = Quat::from_rotation_z(1.2 * e(t));
            p.rotations[moved[1]] = Quat::from_rotation_x(-1.4 * e(t - 1.5));
            p.rotations[moved[2]] = Quat::from_rotation_y(3.0 * e(t / 3.0));
            p.rotations[moved[3]] = Quat::from_rotation_x(-1.5 * e(t * 2.0 - 1.0));
            p.translations[moved[4]] = Vec3::new(0.0, 0.05 * e(t - 1.0), 0.02 * t);
            p
        })
        .collect();
    (times, frames, moved)
}

fn lerp_key(times: &[f32], values: &[Vec<f32>], t: f32) -> Vec<f32> {
    let k = times.partition_point(|&x| x <= t).clamp(1, times.len() - 1);
    let f = ((t - times[k - 1]) / (times[k] - times[k - 1])).clamp(0.0, 1.0);
    values[k - 1]
        .iter()
        .zip(&values[k])
        .map(|(a, b)| a + (b - a) * f)
        .collect()
}

#[test]
fn the_animation_reproduces_every_sample() {
    let a = avatar::default_avatar::default_avatar();
    let (times, frames, moved) = motion(&a);
    let keys = Keyframes {
        name: "test",
        times: times.clone(),
        frames: frames.clone(),
        joints: moved.clone(),
    };
    let glb = export::gltf::to_glb(&a, &keys).unwrap();
    let g = gltf::Gltf::from_slice(&glb).expect("a valid glTF");
    let blob = g.blob.clone().unwrap();
    let doc = &g.document;
    // Joint nodes come first, named and placed as the skeleton.
    for j in 0..a.skeleton.len() {
        let n = doc.nodes().nth(j).unwrap();
        assert_eq!(n.name(), Some(a.skeleton.name(j)));
        let (t, r, _) = n.transform().decomposed();
        assert!((Vec3::from(t) - a.skeleton.offsets()[j]).length() < 1e-6);
        assert_eq!(r, [0.0, 0.0, 0.0, 1.0]);
    }
    let tris: usize = doc
        .meshes()
        .flat_map(|m| m.primitives())
        .map(|p| p.indices().unwrap().count() / 3)
        .sum();
    assert_eq!(tris, a.triangle_count());
    let anim = doc.animations().next().unwrap();
    let mut seen = 0;
    let mut keys_total = 0;
    for ch in anim.channels() {
        let j = ch.target().node().index();
        let r = ch.reader(|_| Some(&blob[..]));
        let input: Vec<f32> = r.read_inputs().unwrap().collect();
        keys_total += input.len();
        assert!(input.windows(2).all(|w| w[0] < w[1]));
        let values: Vec<Vec<f32>> = match r.read_outputs().unwrap() {
            gltf::animation::util::ReadOutputs::Rotations(q) => {
                q.into_f32().map(|v| v.to_vec()).collect()
            }
            gltf::animation::util::ReadOutputs::Translations(t) => t.map(|v| v.to_vec()).collect(),
            _ => panic!("unexpected channel"),
        };
        for (k, &t) in times.iter().enumerate() {
            let v = lerp_key(&input, &values, t);
            match ch.target().property() {
                gltf::animation::Property::Rotation => {
                    let got = Quat::from_slice(&v).normalize();
                    let want = frames[k].rotations[j];
                    let angle = got.angle_between(want);
                    assert!(angle < 2e-3, "joint {j} at {t}: {angle} rad off");
                }
                gltf::animation::Property::Translation => {
                    let want = a.skeleton.offsets()[j] + frames[k].translations[j];
                    let d = (Vec3::from_slice(&v) - want).length();
                    assert!(d < 2e-4, "joint {j} at {t}: {d} m off");
                }
                _ => panic!("unexpected property"),
            }
        }
        seen += 1;
    }
    // Four rotations and the root's translation (it does not turn, so it has no rotation
    // channel); far fewer keys than samples.
    assert_eq!(seen, 5);
    assert!(keys_total < 5 * times.len() * 2 / 3, "{keys_total} keys");
    eprintln!(
        "{keys_total} keys for 5 channels of {} samples",
        times.len()
    );
}

#[test]
fn several_skeleton_roots_share_one_parent() {
    let mut b = hanim::SkeletonBuilder::new();
    let r = b
        .add("humanoid_root", None, Vec3::new(0.0, 1.0, 0.0))
        .unwrap();
    b.add("l_hip", Some(r), Vec3::new(0.1, 0.9, 0.0)).unwrap();
    b.add("skullbase", None, Vec3::new(0.0, 1.6, 0.0)).unwrap();
    let skeleton = b.build();
    let tri = vec![[0u32, 1, 2]];
    let a = avatar::Avatar {
        name: "two roots".into(),
        hanim_version: String::new(),
        format: avatar::Format::Builtin,
        limits: vec![None; skeleton.len()],
        meshes: Vec::new(),
        skins: vec![avatar::Skin {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            normals: vec![Vec3::Z; 3],
            colors: None,
            uvs: None,
            triangles: tri,
            material: avatar::Material::default(),
            influences: vec![
                [(0, 0.5), (2, 0.5), (0, 0.0), (0, 0.0)],
                [(1, 1.0), (1, 1.0), (0, 0.0), (0, 0.0)],
                [(2, 2.0), (0, 0.0), (0, 0.0), (0, 0.0)],
            ],
        }],
        sites: Vec::new(),
        viewpoints: Vec::new(),
        textures: Vec::new(),
        rest_pose: avatar::RestPose::Neutral,
        skinning: avatar::Skinning::Linear,
        warnings: Vec::new(),
        skeleton,
    };
    let keys = Keyframes {
        name: "none",
        times: vec![0.0],
        frames: vec![a.skeleton.neutral_pose()],
        joints: Vec::new(),
    };
    let glb = export::gltf::to_glb(&a, &keys).unwrap();
    let g = gltf::Gltf::from_slice(&glb).unwrap();
    let scene = g.document.default_scene().unwrap();
    let top: Vec<_> = scene
        .nodes()
        .map(|n| n.name().unwrap_or("").to_string())
        .collect();
    assert_eq!(top, ["humanoid", "skin_0"]);
    let skin = g.document.skins().next().unwrap();
    assert_eq!(skin.skeleton().unwrap().name(), Some("humanoid"));
    // Weights merged per joint and renormalised: vertex 1 is all l_hip, vertex 2 all skullbase.
    let blob = g.blob.clone().unwrap();
    let prim = g
        .document
        .meshes()
        .next()
        .unwrap()
        .primitives()
        .next()
        .unwrap();
    let r = prim.reader(|_| Some(&blob[..]));
    let w: Vec<[f32; 4]> = r.read_weights(0).unwrap().into_f32().collect();
    let j: Vec<[u16; 4]> = r.read_joints(0).unwrap().into_u16().collect();
    assert_eq!(
        w,
        [
            [0.5, 0.5, 0.0, 0.0],
            [1.0, 0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0, 0.0]
        ]
    );
    assert_eq!(j, [[0, 2, 0, 0], [1, 0, 0, 0], [2, 0, 0, 0]]);
}

/// An avatar made for dual-quaternion blending (the default signer) reads back as one:
/// the skin's `extras` says so, and Gebaar's loader honours it; linear stays linear.
#[test]
fn the_skinning_method_survives_a_round_trip() {
    let anim = Keyframes {
        name: "neutral",
        times: Vec::new(),
        frames: Vec::new(),
        joints: Vec::new(),
    };
    let mut a = avatar::default_avatar::default_avatar();
    for mode in [avatar::Skinning::DualQuaternion, avatar::Skinning::Linear] {
        a.skinning = mode;
        let glb = export::gltf::to_glb(&a, &anim).unwrap();
        let (b, _) = avatar::load_bytes(glb, "x.glb", "x", None, avatar::Limits::default())
            .ok()
            .unwrap();
        assert_eq!(b.skinning, mode);
    }
}
