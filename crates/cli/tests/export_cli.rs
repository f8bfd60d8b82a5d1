//! `gebaar export`: every example sign to .glb, .gltf, .bvh and .pose on the default avatar
//! (and on JinLOA4 when the test data is there); the glTF files through the Khronos
//! glTF-Validator, the BVH and .pose files through independent readers (`bvhio`,
//! `pose-format`), the .glb loaded back with the same joint names; bad arguments and
//! unwritable paths leave no file behind.
//!
//! The external checkers are optional on a developer's machine (a line says SKIPPED) and
//! required where `GEBAAR_REQUIRE_EXPORT_CHECKERS=1` (`.ci/run` sets it and installs them).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn gebaar(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gebaar"))
        .args(args)
        .output()
        .unwrap()
}

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("gebaar-export-cli-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn ok(o: &Output) -> String {
    assert!(
        o.status.success(),
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn examples() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(repo().join("examples/signs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.to_string_lossy().ends_with(".signstep.xml"))
        .collect();
    v.sort();
    assert!(v.len() >= 8);
    v
}

fn required() -> bool {
    std::env::var_os("GEBAAR_REQUIRE_EXPORT_CHECKERS").is_some_and(|v| v == "1")
}

/// Runs an external checker; exit 3 (or a missing interpreter) means it is not installed.
fn external(program: &str, args: &[&Path]) -> bool {
    let o = match Command::new(program).args(args).output() {
        Ok(o) => o,
        Err(e) => {
            assert!(!required(), "{program} is required but cannot run: {e}");
            eprintln!("SKIPPED: {program} is not installed");
            return false;
        }
    };
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    if o.status.code() == Some(3) {
        assert!(!required(), "{program} checker is required: {text}");
        eprintln!("{}", text.trim());
        return false;
    }
    assert!(o.status.success(), "{program} {args:?} failed:\n{text}");
    eprintln!("{}", text.trim());
    true
}

/// `avatar info --json` of an avatar: its joint names and number of sites.
fn joints_and_sites(avatar: &str) -> (Vec<String>, u64) {
    let v: serde_json::Value =
        serde_json::from_str(&ok(&gebaar(&["avatar", "info", avatar, "--json"]))).unwrap();
    let names = v["joint_names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap().to_string())
        .collect();
    (names, v["sites"].as_u64().unwrap())
}

fn export_all(avatar: &str, tag: &str) {
    let reference = joints_and_sites(avatar);
    let mut gltfs = Vec::new();
    for script in examples() {
        let s = script.to_str().unwrap();
        let stem = script
            .file_name()
            .unwrap()
            .to_string_lossy()
            .replace(".signstep.xml", "");
        let out = |ext: &str| tmp(&format!("{tag}-{stem}.{ext}"));
        for ext in ["glb", "gltf", "bvh", "pose"] {
            let o = out(ext);
            let json = ok(&gebaar(&[
                "export",
                s,
                "--avatar",
                avatar,
                "-o",
                o.to_str().unwrap(),
                "--json",
            ]));
            let v: serde_json::Value = serde_json::from_str(&json).unwrap();
            assert_eq!(v["format"], ext);
            assert_eq!(
                v["bytes"].as_u64().unwrap(),
                std::fs::metadata(&o).unwrap().len()
            );
        }
        // Round trip: the .glb loads back as an avatar with the same joints and sites.
        let glb = out("glb");
        assert_eq!(joints_and_sites(glb.to_str().unwrap()), reference, "{stem}");
        gltfs.push(glb);
        gltfs.push(out("gltf"));
        // BVH and .pose against our own world positions at 30 fps.
        let poses = out("poses.json");
        let o = gebaar(&[
            "poses", s, "--avatar", avatar, "--fps", "30", "--json", "--world",
        ]);
        std::fs::write(&poses, ok(&o)).unwrap();
        let checker = repo().join("tests/tools/check_exports.py");
        external("python3", &[&checker, &poses, &out("bvh"), &out("pose")]);
    }
    let validator = repo().join("tests/tools/validate_gltf.js");
    let mut args: Vec<&Path> = vec![&validator];
    args.extend(gltfs.iter().map(|p| p.as_path()));
    external("node", &args);
}

#[test]
fn every_example_on_the_default_avatar() {
    export_all("default", "default");
}

#[test]
fn every_example_on_jin_loa4() {
    let dir = std::env::var_os("GEBAAR_TESTDATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| repo().join("../shared/testdata"));
    let jin = dir.join("avatars/x3d/jin/JinLOA4.x3d");
    if !jin.is_file() {
        eprintln!(
            "SKIPPED: {} is missing (set GEBAAR_TESTDATA)",
            jin.display()
        );
        return;
    }
    export_all(jin.to_str().unwrap(), "jin");
}

#[test]
fn bad_output_leaves_no_file() {
    let home = repo().join("examples/signs/home.signstep.xml");
    let home = home.to_str().unwrap();
    let o = gebaar(&["export", home, "-o", tmp("x.obj").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("use .glb, .gltf, .bvh or .pose"));
    assert!(!tmp("x.obj").exists());
    // A folder that does not exist: a clear error, nothing written.
    let missing = tmp("no/such/dir/home.glb");
    let o = gebaar(&["export", home, "-o", missing.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("cannot write"), "{err}");
    // A script error: exit 1 and no output.
    let bad = repo().join("tests/bad-input");
    let first_bad = std::fs::read_dir(&bad)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.to_string_lossy().ends_with(".xml"))
        .unwrap();
    let out = tmp("bad.glb");
    let o = gebaar(&[
        "export",
        first_bad.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(!out.exists());
    // No temporary files are left beside this test's outputs (the other tests of this
    // file write into the same folder at the same time, through temporaries of their own).
    let leftovers: Vec<_> = std::fs::read_dir(tmp("x").parent().unwrap())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp") && (n.starts_with(".x.obj.") || n.starts_with(".bad.glb.")))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn an_exported_glb_renders_like_the_original() {
    // The .glb as --avatar: same skeleton, geometry and materials, so the same pixels up
    // to rounding (vertex positions pass through f32 joint-relative coordinates).
    let home = repo().join("examples/signs/home.signstep.xml");
    let home = home.to_str().unwrap();
    let glb = tmp("roundtrip.glb");
    ok(&gebaar(&["export", home, "-o", glb.to_str().unwrap()]));
    let a = tmp("original.png");
    let b = tmp("roundtrip.png");
    for (avatar, out) in [("default", &a), (glb.to_str().unwrap(), &b)] {
        ok(&gebaar(&[
            "render",
            home,
            "--avatar",
            avatar,
            "-o",
            out.to_str().unwrap(),
            "--size",
            "160x120",
            "--at",
            "1.2",
        ]));
    }
    let a = render::write::read_png(&a).unwrap();
    let b = render::write::read_png(&b).unwrap();
    let differ = a
        .rgba
        .chunks(4)
        .zip(b.rgba.chunks(4))
        .filter(|(p, q)| p.iter().zip(q.iter()).any(|(x, y)| x.abs_diff(*y) > 8))
        .count();
    eprintln!("{differ} of {} pixels differ", a.rgba.len() / 4);
    assert!(differ * 1000 < a.rgba.len() / 4, "{differ} pixels differ");
}
