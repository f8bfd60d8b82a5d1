//! `gebaar avatar info`, `avatar export-default`, and `--avatar` with the articulation check.

use serde_json::Value;
use std::path::PathBuf;
use std::process::{Command, Output};

fn gebaar(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gebaar"))
        .args(args)
        .output()
        .unwrap()
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("gebaar-avatar-cli-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn example(name: &str) -> String {
    format!("{}/../../examples/signs/{name}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn export_default_and_info_json() {
    let out = tmp("default.x3d");
    let o = gebaar(&["avatar", "export-default", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = gebaar(&["avatar", "info", out.to_str().unwrap(), "--json"]);
    assert!(o.status.success());
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["format"], "x3d-xml");
    assert_eq!(v["name"], "gebaar-default");
    assert_eq!(v["hanim_version"], "2.0");
    assert_eq!(v["loa"], 3);
    assert_eq!(v["joints"], 94);
    assert_eq!(v["joint_names"].as_array().unwrap().len(), 94);
    assert_eq!(v["joint_names"][0], "humanoid_root");
    // One skinned surface; eyes, lids and brows are rigid segments.
    assert_eq!(v["skinned"], true);
    assert!((20_000..=60_000).contains(&v["triangles"].as_u64().unwrap()));
    assert_eq!(v["segments"], 6);
    assert_eq!(v["rest_pose"], "neutral");
    assert_eq!(v["textures"], 0);
    assert_eq!(v["limits"], 0);
    assert_eq!(v["warnings"].as_array().unwrap().len(), 0);
    // The embedded avatar describes itself the same way, as "builtin".
    let o = gebaar(&["avatar", "info", "default", "--json"]);
    let d: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(d["format"], "builtin");
    assert_eq!(d["joint_names"], v["joint_names"]);
    assert_eq!(d["triangles"], v["triangles"]);
}

const LOA1: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<X3D profile='Immersive' version='3.3'><Scene>
<HAnimHumanoid name='tiny' version='2.0'>
  <HAnimJoint DEF='r' name='HumanoidRoot' center='0 0.82 0' containerField='skeleton'>
    <HAnimJoint name='r_shoulder' center='-0.19 1.44 -0.03'>
      <HAnimJoint name='r_elbow' center='-0.19 1.14 -0.06'>
        <HAnimJoint name='r_wrist' center='-0.2 0.87 -0.05'/>
      </HAnimJoint>
    </HAnimJoint>
  </HAnimJoint>
  <HAnimJoint USE='r' containerField='joints'/>
</HAnimHumanoid>
</Scene></X3D>
"#;

#[test]
fn check_against_a_low_articulation_avatar_warns_per_missing_joint() {
    let p = tmp("tiny.x3d");
    std::fs::write(&p, LOA1).unwrap();
    let o = gebaar(&[
        "check",
        &example("yes.signstep.xml"),
        "--avatar",
        p.to_str().unwrap(),
    ]);
    let s = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{s}");
    // YES curls the right fingers and nods the head: none of those joints exist.
    assert!(
        s.contains("warning: the avatar has no joint r_metacarpophalangeal_2"),
        "{s}"
    );
    assert!(
        s.contains("warning: the avatar has no joint skullbase"),
        "{s}"
    );
    assert_eq!(
        s.matches("the avatar has no joint r_metacarpophalangeal_2")
            .count(),
        1
    );
    assert!(s.contains("level of articulation is 0"), "{s}");
    // timeline still works; poses only list joints the avatar has.
    let o = gebaar(&[
        "poses",
        &example("yes.signstep.xml"),
        "--fps",
        "5",
        "--json",
        "--avatar",
        p.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let joints = v["frames"][0]["joints"].as_object().unwrap();
    let mut names: Vec<&String> = joints.keys().collect();
    names.sort();
    assert_eq!(names, vec!["r_elbow", "r_radiocarpal", "r_shoulder"]);
}

#[test]
fn bad_avatar_files_fail_with_a_location() {
    let p = tmp("bad.x3d");
    std::fs::write(&p, "<X3D><Scene>\n<HAnimHumanoid>\n<HAnimJoint name='a' center='0 1'>\n</HAnimHumanoid></Scene></X3D>").unwrap();
    let o = gebaar(&["avatar", "info", p.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains(&format!(
            "{}:4:1: error: malformed XML: expected </HAnimJoint>",
            p.display()
        )),
        "{e}"
    );
    let o = gebaar(&["avatar", "info", "/nonexistent.wrl"]);
    assert_eq!(o.status.code(), Some(1));
    let o = gebaar(&[
        "check",
        &example("yes.signstep.xml"),
        "--avatar",
        "/nonexistent.wrl",
    ]);
    assert_eq!(o.status.code(), Some(1));
}
