//! How joints the file gets wrong are kept (issue 13, items 3 and 4).

use avatar::{load_path, Limits};
use std::path::PathBuf;

fn corpus(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/bad-avatars")
        .join(name)
}

/// A second joint with an existing name stays a joint of its own, under its DEF name, at
/// the place in the tree the file gives it, with its geometry.
#[test]
fn a_duplicate_joint_name_stays_a_separate_joint_where_the_file_puts_it() {
    let (a, _) = load_path(&corpus("duplicate-joint-names.wrl"), Limits::default())
        .unwrap_or_else(|(d, _)| panic!("{d}"));
    let s = &a.skeleton;
    let left = s.find("l_index1").expect("l_index1");
    let right = s
        .find("hanim_r_index1")
        .expect("the right hand's joint, by its DEF name");
    assert_eq!(s.parent(left), s.find("l_wrist"));
    assert_eq!(s.parent(right), s.find("r_wrist"));
    // Where the file puts it: beside the right wrist (the file's T-pose arms are brought
    // down to the neutral pose on load, so compare with the wrist, not a fixed place).
    let rw = s.centres()[s.find("r_wrist").unwrap()];
    let c = s.centres()[right];
    assert!(
        c.x < 0.0 && (c - rw).length() < 0.15,
        "{c:?} vs r_wrist {rw:?}"
    );
    // Each glove on its own finger joint.
    let on = |j: usize| a.meshes.iter().filter(|m| m.joint == j).count();
    assert_eq!((on(left), on(right)), (1, 1));
    assert_eq!(s.len(), 9);
}

/// Joint placeholders outside the humanoid: not part of the skeleton, and one warning that
/// says so (not that their DEF names are used).
#[test]
fn placeholder_joints_outside_the_humanoid_are_left_out_with_one_line() {
    let (a, _) = load_path(&corpus("placeholder-joints.wrl"), Limits::default())
        .unwrap_or_else(|(d, _)| panic!("{d}"));
    assert_eq!(a.skeleton.len(), 1);
    let w: Vec<&str> = a.warnings.iter().map(|w| w.message.as_str()).collect();
    assert_eq!(
        w,
        ["3 Joint nodes outside the humanoid are not part of its skeleton; left out"]
    );
}

/// Found by the `avatar` fuzz target (issue 13): joints with very long names made the
/// "did you mean" suggestions cost seconds each (edit distance against every H-Anim name),
/// and the warning printed the names whole.  Eight 200 KB names load at once now, listed
/// clipped.
#[test]
fn long_unknown_joint_names_cost_little_and_are_clipped() {
    let mut text = String::from(
        "#VRML V2.0 utf8\nHumanoid { humanoidBody [ Joint { name \"humanoid_root\" children [\n",
    );
    for i in 0..8 {
        text.push_str(&format!(
            "Joint {{ name \"{}{i}\" }}\n",
            "x".repeat(200_000)
        ));
    }
    text.push_str("] } ] }\n");
    let a = avatar::load_str(&text, "long.wrl", Limits::default()).unwrap();
    assert_eq!(a.skeleton.len(), 9);
    let w = a
        .warnings
        .iter()
        .find(|w| w.message.contains("outside the H-Anim vocabulary"))
        .unwrap();
    assert!(w.message.len() < 2000, "{} bytes", w.message.len());
    assert!(
        w.message.contains("... (200001 bytes)"),
        "{}",
        &w.message[..300]
    );
}
