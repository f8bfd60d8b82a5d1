//! The SiGML issue's command-line contracts: `coverage`, `avatar sites`, `timeline --json`
//! for goals, `poses --world --all-joints`.  The signs are written here.

mod common;
use common::*;
use serde_json::Value;

const GOOD: &str = r#"<?xml version="1.0" encoding="utf-8"?>
<sigml>
  <hamgestural_sign gloss="CHIN_TAP">
    <sign_manual>
      <handconfig handshape="finger2" thumbpos="across"/>
      <handconfig extfidir="u" palmor="l"/>
      <location_bodyarm contact="touch" location="chin">
        <location_hand digits="2" location="tip"/>
      </location_bodyarm>
      <directedmotion direction="o" size="small"/>
    </sign_manual>
  </hamgestural_sign>
</sigml>
"#;

const BAD: &str = r#"<sigml>
  <hamgestural_sign gloss="WRONG">
    <sign_manual>
      <handconfig handshape="flatt"/>
    </sign_manual>
  </hamgestural_sign>
  <hamgestural_sign gloss="ALSO_FINE">
    <sign_manual>
      <handconfig handshape="flat"/>
      <handconfig extfidir="o" palmor="d"/>
    </sign_manual>
  </hamgestural_sign>
</sigml>
"#;

fn json(o: &std::process::Output) -> Value {
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| {
        panic!(
            "{e}: {}{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        )
    })
}

fn write(dir: &std::path::Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

#[test]
fn coverage_reports_each_sign_and_the_features_that_stop_them() {
    let dir = scratch("sigml_coverage");
    let good = write(&dir, "good.sigml", GOOD);
    let _bad = write(&dir, "bad.sigml", BAD);
    // A folder with one bad sign: exit 1, JSON with every field.
    let o = gebaar(&["coverage", dir.to_str().unwrap(), "--json"]);
    assert_eq!(o.status.code(), Some(1));
    let j = json(&o);
    assert_eq!(j["total"], 3);
    assert_eq!(j["ok"], 2);
    let signs = j["signs"].as_array().unwrap();
    let wrong = signs.iter().find(|s| s["gloss"] == "WRONG").unwrap();
    assert_eq!(wrong["ok"], false);
    assert!(wrong["file"].as_str().unwrap().ends_with("bad.sigml"));
    let e = &wrong["errors"][0];
    assert_eq!((e["line"].as_u64(), e["col"].as_u64()), (Some(4), Some(30)));
    assert_eq!(e["feature"], "handshape");
    assert!(e["message"].as_str().unwrap().contains("flatt"));
    let fine = signs.iter().find(|s| s["gloss"] == "ALSO_FINE").unwrap();
    assert_eq!(fine["ok"], true);
    assert!(fine["errors"].as_array().unwrap().is_empty());
    assert_eq!(j["features"][0]["feature"], "handshape");
    assert_eq!(j["features"][0]["signs"], 1);
    // Only good signs: exit 0, and the text report says so.
    let o = gebaar(&["coverage", &good]);
    assert_eq!(o.status.code(), Some(0));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("1 of 1 signs realised"), "{text}");
}

#[test]
fn avatar_sites_lists_every_location_with_its_source() {
    let o = gebaar(&["avatar", "sites", "default", "--json"]);
    assert!(o.status.success());
    let j = json(&o);
    let sites = j["sites"].as_array().unwrap();
    // Every body location of SiGML (bilateral ones on both sides) is on this avatar.
    for loc in [
        "headtop",
        "head",
        "forehead",
        "eyebrows",
        "eyes",
        "nose",
        "nostrils",
        "ear",
        "earlobe",
        "cheek",
        "lips",
        "tongue",
        "teeth",
        "chin",
        "underchin",
        "neck",
        "shouldertop",
        "shoulders",
        "chest",
        "stomach",
        "belowstomach",
        "upperarm",
        "elbow",
        "elbowinside",
        "lowerarm",
    ] {
        let has = |n: &str| sites.iter().any(|s| s["name"] == n);
        assert!(
            has(loc) || (has(&format!("{loc}_left")) && has(&format!("{loc}_right"))),
            "{loc} missing"
        );
    }
    for name in [
        "chin",
        "forehead",
        "chest",
        "ear_left",
        "ear_right",
        "shoulders",
    ] {
        let s = sites
            .iter()
            .find(|s| s["name"] == name)
            .unwrap_or_else(|| panic!("no {name}"));
        let p = s["position"].as_array().unwrap();
        assert_eq!(p.len(), 3);
        assert!(["file", "hanim-default", "derived"].contains(&s["source"].as_str().unwrap()));
        assert!(!s["from"].as_str().unwrap().is_empty());
    }
    // The chin is below the forehead and in front of the ears.
    let y = |n: &str, k: usize| {
        sites.iter().find(|s| s["name"] == n).unwrap()["position"][k]
            .as_f64()
            .unwrap()
    };
    assert!(y("chin", 1) < y("forehead", 1));
    assert!(y("chin", 2) > y("ear_left", 2));
}

#[test]
fn timeline_json_lists_goals_with_their_hand_and_the_turns_they_resolve_to() {
    let dir = scratch("sigml_timeline");
    let good = write(&dir, "good.sigml", GOOD);
    let o = gebaar(&["timeline", &good, "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j = json(&o);
    let actions = j["actions"].as_array().unwrap();
    for kind in ["reach", "handshape", "orient", "path"] {
        let a = actions
            .iter()
            .find(|a| a["kind"] == kind)
            .unwrap_or_else(|| panic!("no {kind}"));
        assert!(a["joint"].is_null());
        assert_eq!(a["hand"], "right");
    }
    // The joints the goals turn, as ordinary actions.
    assert!(actions
        .iter()
        .any(|a| a["kind"] == "turn" && a["joint"] == "r_elbow"));
    assert!(actions
        .iter()
        .any(|a| a["kind"] == "turn" && a["joint"] == "r_carpal_distal_interphalangeal_2"));
}

#[test]
fn poses_world_all_joints_lists_the_whole_skeleton() {
    let dir = scratch("sigml_poses");
    let good = write(&dir, "good.sigml", GOOD);
    let info = json(&gebaar(&["avatar", "info", "--json", "default"]));
    let n = info["joint_names"].as_array().unwrap().len();
    let o = gebaar(&[
        "poses",
        &good,
        "--fps",
        "10",
        "--world",
        "--all-joints",
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j = json(&o);
    let text = j.to_string();
    // Every joint of the avatar appears, even those the sign does not move (the toes).
    for name in info["joint_names"].as_array().unwrap() {
        assert!(
            text.contains(&format!("\"{}\"", name.as_str().unwrap())),
            "{name}"
        );
    }
    assert!(n > 80);
}
