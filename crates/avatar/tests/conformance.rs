//! Every avatar in `../shared/testdata/avatars/` (see its MANIFEST.tsv) loads, or fails
//! exactly as documented here.  Joint and site counts are the independent counts the
//! manifest records; triangle counts of X3D XML files are counted here from the files'
//! `coordIndex` attributes, independently of the loader.

mod common;
use avatar::{load_path, Avatar, Format, Limits};
use common::testdata;
use std::path::{Path, PathBuf};

enum Expect {
    /// Loads: format, joints, LOA, sites, joints with limits, skinned.
    Loads {
        format: Format,
        joints: usize,
        loa: u8,
        sites: usize,
        limits: usize,
        skinned: bool,
        warning: Option<&'static str>,
    },
    /// Fails with this message.
    Fails(&'static str),
}

use Expect::*;

const fn ok(format: Format, joints: usize, loa: u8, sites: usize) -> Expect {
    Loads {
        format,
        joints,
        loa,
        sites,
        limits: 0,
        skinned: false,
        warning: None,
    }
}

fn expectations() -> Vec<(&'static str, Expect)> {
    use Format::*;
    vec![
        // dork names its root `hanim_HumanoidRoot` (its DEF prefix in the name field): read
        // as HumanoidRoot with a warning, which completes LOA 1.
        ("vrml/freewrl_hanim/dork-proto.wrl", ok(Vrml97, 41, 1, 1)),
        (
            "vrml/freewrl_hanim/dork-extern.wrl",
            Loads { format: Vrml97, joints: 41, loa: 1, sites: 1, limits: 0, skinned: false, warning: Some("EXTERNPROTO Joint: none of \"http://www.cs.tamu.edu/people/mmiller/hanim/proto/hanim-proto.wrl#Joint\" could be found; read as the H-Anim node of that name") },
        ),
        (
            "vrml/freewrl_hanim/joe_1.1.wrl",
            Loads { format: Vrml97, joints: 77, loa: 1, sites: 0, limits: 77, skinned: false, warning: Some("Inline \"BParts/lod0/joe_hip.wrl\" could not be loaded") },
        ),
        ("vrml/freewrl_hanim/nancy_h-anim.wrl", ok(Vrml97, 17, 0, 0)),
        ("vrml/freewrl_hanim/recoil.wrl", Fails("no humanoid in the file")),
        ("vrml/jin_hybrid/JinLOA4_new_graal.wrl", ok(Vrml97, 146, 4, 0)),
        ("vrml/jin_hybrid/Jin_LOA4_V2SingleMesh_new_graal.wrl", Fails("the humanoid has no joints")),
        ("vrml/openhrp3_robots/openhrp3_sample.wrl", Loads { format: Vrml97, joints: 30, loa: 0, sites: 0, limits: 0, skinned: false, warning: Some("30 joints have names outside the H-Anim vocabulary") }),
        ("vrml/openhrp3_robots/openhrp3_sample1.wrl", Loads { format: Vrml97, joints: 30, loa: 0, sites: 0, limits: 14, skinned: false, warning: None }),
        ("vrml/openhrp3_robots/openhrp3_sample_special_joint_robot.wrl", ok(Vrml97, 24, 0, 0)),
        ("vrml/xj3d_parsetest/DiamondManLOA-0.wrl", ok(Vrml97, 17, 0, 11)),
        ("vrml/xj3d_parsetest/NancyPrototypes.wrl", ok(Vrml97, 17, 0, 0)),
        ("x3d/HAnimSpecificationLOA3Illustrated.x3d", ok(X3dXml, 94, 3, 109)),
        ("x3d/HAnimSpecificationLOA3Invisible.x3d", ok(X3dXml, 94, 3, 109)),
        ("x3d/animation_fragments/HAnimUtilityKit_Animations.x3dv", Fails("no humanoid in the file")),
        ("x3d/animation_fragments/JointCoordinateAxes.x3dv", Fails("no humanoid in the file")),
        ("x3d/jin/JinLOA4.x3d", ok(X3dXml, 146, 4, 0)),
        ("x3d/jin/JinLOA4.scaled1.x3dv", Loads { format: X3dClassic, joints: 146, loa: 4, sites: 0, limits: 146, skinned: false, warning: None }),
        ("x3d/jin/RigidJin.x3d", Fails("no humanoid in the file")),
        ("x3d/jin/Jin_LOA4-V2SingleMesh.x3d", Fails("the humanoid has no joints")),
        ("x3d/joe/JoeDemo5JoeSkin5.x3d", Loads { format: X3dXml, joints: 89, loa: 1, sites: 1, limits: 0, skinned: true, warning: Some("1 joint has a name outside the H-Anim vocabulary, which scripts cannot name: `l_metatarsal_2`") }),
        ("x3d/joe/JoeDemo5JoeSkin5.x3dv", Loads { format: X3dClassic, joints: 89, loa: 1, sites: 1, limits: 0, skinned: true, warning: None }),
        ("x3d/joe/JoeHAnimKick1a.x3d", Loads { format: X3dXml, joints: 89, loa: 2, sites: 1, limits: 0, skinned: true, warning: Some("Inline \"JointCoordinateAxes.x3dv\" could not be loaded") }),
        ("x3d/joe/JoeHAnimKick1a.x3dv", Loads { format: X3dClassic, joints: 89, loa: 2, sites: 1, limits: 0, skinned: true, warning: None }),
        ("gltf/CesiumMan_khronos/CesiumMan.glb", Loads { format: Gltf, joints: 19, loa: 0, sites: 0, limits: 0, skinned: true, warning: Some("19 of 19 joints could not be identified as H-Anim joints") }),
        ("gltf/SimpleSkin_khronos/SimpleSkin.gltf", Loads { format: Gltf, joints: 2, loa: 0, sites: 0, limits: 0, skinned: true, warning: Some("2 of 2 joints could not be identified") }),
        ("gltf/Alien_quaternius/Alien_Scolitex.gltf", Loads { format: Gltf, joints: 33, loa: 0, sites: 0, limits: 0, skinned: true, warning: Some("33 of 33 joints could not be identified") }),
        ("gltf/Fox_khronos/Fox.gltf", Loads { format: Gltf, joints: 24, loa: 0, sites: 0, limits: 0, skinned: true, warning: Some("24 of 24 joints could not be identified") }),
        ("gltf/vrm_spec_samples/VRMC_materials_mtoon_UV_Animation_Test.vrm", ok(Gltf, 53, 0, 0)),
        ("gltf/vrm_spec_samples/VRMC_vrm_expressions_isBinary_Overridden.vrm", ok(Gltf, 22, 0, 0)),
        ("gltf/vrm_spec_samples/VRMC_vrm_expressions_isBinary_Overrides.vrm", ok(Gltf, 22, 0, 0)),
        ("x3d/joe/JoeNoSkinDBonesStdAnims.x3dv", Loads { format: X3dClassic, joints: 89, loa: 2, sites: 1, limits: 0, skinned: false, warning: Some("joint name `r _knee` has stray spaces; read as r_knee") }),
    ]
}

/// Triangles of every IndexedFaceSet inside the HAnimHumanoid of an X3D XML file, counted
/// from the text: a face of n corners is n - 2 triangles.
fn count_triangles_x3d_xml(text: &str) -> usize {
    let end = text.find("</HAnimHumanoid>").unwrap_or(text.len());
    let mut total = 0;
    let mut rest = &text[..end];
    while let Some(i) = rest.find("<IndexedFaceSet") {
        rest = &rest[i + 1..];
        let tag_end = rest.find('>').unwrap_or(rest.len());
        let tag = &rest[..tag_end];
        let Some(a) = tag.find("coordIndex=") else {
            continue;
        };
        let q = tag.as_bytes()[a + 11] as char;
        let body = &tag[a + 12..];
        let body = &body[..body.find(q).unwrap()];
        let mut n = 0;
        for t in body
            .split(|c: char| c.is_whitespace() || c == ',')
            .filter(|t| !t.is_empty())
            .chain(["-1"])
        {
            if t.parse::<i64>().unwrap() < 0 {
                if n >= 3 {
                    total += n - 2;
                }
                n = 0;
            } else {
                n += 1;
            }
        }
    }
    total
}

fn check_model(a: &Avatar, file: &str) {
    for m in &a.meshes {
        assert!(m.joint < a.skeleton.len(), "{file}");
        assert_eq!(m.positions.len(), m.normals.len(), "{file}");
        assert!(
            m.triangles
                .iter()
                .flatten()
                .all(|&i| (i as usize) < m.positions.len()),
            "{file}"
        );
    }
    for s in &a.skins {
        assert_eq!(s.positions.len(), s.influences.len(), "{file}");
        for inf in &s.influences {
            let w: f32 = inf.iter().map(|x| x.1).sum();
            assert!((w - 1.0).abs() < 1e-4, "{file}: weights sum to {w}");
            assert!(inf.iter().all(|x| (x.0 as usize) < a.skeleton.len()));
        }
    }
    for (i, &p) in a.skeleton.parents().iter().enumerate() {
        assert!(
            p == u16::MAX || (p as usize) < i,
            "{file}: parent after child"
        );
    }
}

#[test]
fn every_test_avatar_loads_or_fails_as_documented() {
    let Some(dir) = testdata() else { return };
    let avatars = dir.join("avatars");
    let mut failures = Vec::new();
    let list = expectations();
    // Every VRML/X3D file in the folder has an expectation.
    for sub in ["vrml", "x3d", "gltf"] {
        for f in walk(&avatars.join(sub)) {
            let rel = f
                .strip_prefix(&avatars)
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/");
            let is_scene = [".wrl", ".x3d", ".x3dv", ".gltf", ".glb", ".vrm"]
                .iter()
                .any(|e| rel.ends_with(e));
            if is_scene && !list.iter().any(|(p, _)| *p == rel) {
                failures.push(format!("{rel}: no expectation in this test"));
            }
        }
    }
    for (rel, expect) in list {
        let path = avatars.join(rel);
        let result = load_path(&path, Limits::default());
        match (expect, result) {
            (Fails(msg), Err((d, _))) => {
                if !d.to_string().contains(msg) {
                    failures.push(format!("{rel}: expected failure `{msg}`, got: {d}"));
                }
            }
            (Fails(msg), Ok(_)) => {
                failures.push(format!("{rel}: expected failure `{msg}`, but it loaded"))
            }
            (Loads { .. }, Err((d, _))) => {
                failures.push(format!("{rel}: expected to load, got: {d}"))
            }
            (
                Loads {
                    format,
                    joints,
                    loa,
                    sites,
                    limits,
                    skinned,
                    warning,
                },
                Ok((a, file)),
            ) => {
                let got = (
                    a.format,
                    a.skeleton.len(),
                    a.loa(),
                    a.sites.len(),
                    a.limit_count(),
                    a.is_skinned(),
                );
                let want = (format, joints, loa, sites, limits, skinned);
                if got != want {
                    failures.push(format!("{rel}: (format, joints, loa, sites, limits, skinned) = {got:?}, expected {want:?}"));
                }
                if let Some(w) = warning {
                    if !a.warnings.iter().any(|d| d.message.contains(w)) {
                        failures.push(format!(
                            "{rel}: no warning containing `{w}`; warnings: {:?}",
                            a.warnings.iter().map(|d| &d.message).collect::<Vec<_>>()
                        ));
                    }
                }
                if format == Format::X3dXml {
                    let expected = count_triangles_x3d_xml(&file.text);
                    if a.triangle_count() < expected
                        || (expected > 0
                            && a.triangle_count() != expected
                            && !rel.contains("HAnimSpecification"))
                    {
                        failures.push(format!(
                            "{rel}: {} triangles, the file's face sets have {expected}",
                            a.triangle_count()
                        ));
                    }
                }
                check_model(&a, rel);
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The three encodings of JinLOA4 give the same avatar.
#[test]
fn jin_in_three_encodings_agrees() {
    let Some(dir) = testdata() else { return };
    let load = |p: &str| {
        load_path(&dir.join("avatars").join(p), Limits::default())
            .unwrap_or_else(|(d, _)| panic!("{p}: {d}"))
            .0
    };
    let xml = load("x3d/jin/JinLOA4.x3d");
    let classic = load("x3d/jin/JinLOA4.scaled1.x3dv");
    let vrml = load("vrml/jin_hybrid/JinLOA4_new_graal.wrl");
    for other in [&classic, &vrml] {
        assert_eq!(other.skeleton.names(), xml.skeleton.names());
        assert_eq!(other.triangle_count(), xml.triangle_count());
        for (a, b) in other.skeleton.centres().iter().zip(xml.skeleton.centres()) {
            assert!((*a - *b).length() < 1e-3, "{a} vs {b}");
        }
    }
}

fn walk(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    if let Ok(rd) = std::fs::read_dir(dir) {
        for e in rd.flatten() {
            let p = e.path();
            if p.is_dir() {
                out.extend(walk(&p));
            } else {
                out.push(p);
            }
        }
    }
    out
}

/// VRM humanoid bones become H-Anim joints, fingers included.
#[test]
fn vrm_bones_map_to_h_anim_names() {
    let Some(dir) = testdata() else { return };
    let (a, _) = load_path(
        &dir.join("avatars/gltf/vrm_spec_samples/VRMC_materials_mtoon_UV_Animation_Test.vrm"),
        Limits::default(),
    )
    .unwrap_or_else(|(d, _)| panic!("{d}"));
    for j in [
        "humanoid_root",
        "skullbase",
        "l_shoulder",
        "r_elbow",
        "l_radiocarpal",
        "l_carpometacarpal_1",
        "r_carpal_distal_interphalangeal_5",
        "l_talocrural",
    ] {
        assert!(
            a.skeleton.find(j).is_some(),
            "{j} missing: {:?}",
            a.skeleton.names()
        );
    }
    assert!(
        a.warnings
            .iter()
            .all(|w| !w.message.contains("could not be identified")),
        "{:?}",
        a.warnings
    );
    // The left arm is on the avatar's left (+x), the head above the hips.
    let c = |n: &str| a.skeleton.centres()[a.skeleton.find(n).unwrap()];
    assert!(c("l_shoulder").x > c("r_shoulder").x);
    assert!(c("skullbase").y > c("humanoid_root").y);
}
