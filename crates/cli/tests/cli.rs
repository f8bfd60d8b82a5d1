//! The command-line contract: subcommands, exit codes, JSON fields.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn gebaar(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gebaar"))
        .args(args)
        .output()
        .unwrap()
}

fn example(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/signs")
        .join(name)
        .display()
        .to_string()
}

fn json(out: &Output) -> Value {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn every_example_passes_check_without_warnings() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/signs");
    let mut n = 0;
    for e in std::fs::read_dir(dir).unwrap() {
        let p: PathBuf = e.unwrap().path();
        let out = gebaar(&["check", p.to_str().unwrap()]);
        let s = String::from_utf8_lossy(&out.stdout);
        assert_eq!(out.status.code(), Some(0), "{s}");
        assert!(s.contains(": ok: ") && s.contains(", 0 warnings"), "{s}");
        n += 1;
    }
    assert!(n >= 8);
}

#[test]
fn timeline_json_contract() {
    let v = json(&gebaar(&[
        "timeline",
        &example("home.signstep.xml"),
        "--json",
    ]));
    let duration = v["duration"].as_f64().unwrap();
    assert!((duration - 3.5).abs() < 1e-6);
    assert_eq!(v["action"], "sasl/home");
    let actions = v["actions"].as_array().unwrap();
    assert!(actions.len() > 10);
    let mut prev = (f64::NEG_INFINITY, 0);
    for a in actions {
        let (start, end, line) = (
            a["start"].as_f64().unwrap(),
            a["end"].as_f64().unwrap(),
            a["line"].as_u64().unwrap(),
        );
        assert!(end > start && end <= duration + 1e-6);
        assert!(["turn", "trans", "hold"].contains(&a["kind"].as_str().unwrap()));
        // Sorted by start, then line.
        assert!((start, line) >= prev, "{a}");
        prev = (start, line);
        if a["kind"] != "hold" {
            let j = a["joint"].as_str().unwrap();
            assert_eq!(
                hanim::JointId::from_name(j).unwrap().name(),
                j,
                "canonical names"
            );
        }
    }
    // l_wrist in the script is reported by its H-Anim 2.0 name.
    assert!(actions.iter().any(|a| a["joint"] == "l_radiocarpal"));
    assert!(actions
        .iter()
        .any(|a| a["kind"] == "hold" && a["joint"].is_null()));
}

#[test]
fn poses_json_contract() {
    let v = json(&gebaar(&[
        "poses",
        &example("home.signstep.xml"),
        "--fps",
        "10",
        "--json",
    ]));
    assert_eq!(v["fps"].as_f64().unwrap(), 10.0);
    let frames = v["frames"].as_array().unwrap();
    assert_eq!(frames.len(), 36);
    assert_eq!(frames[0]["t"].as_f64().unwrap(), 0.0);
    assert!((frames[35]["t"].as_f64().unwrap() - 3.5).abs() < 1e-6);
    let joints = frames[8]["joints"].as_object().unwrap();
    let mut names: Vec<&str> = joints.keys().map(String::as_str).collect();
    names.sort();
    assert_eq!(
        names,
        vec![
            "l_elbow",
            "l_radiocarpal",
            "l_shoulder",
            "r_elbow",
            "r_radiocarpal",
            "r_shoulder"
        ]
    );
    for (_, j) in joints {
        let r: Vec<f64> = j["rotation"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        assert_eq!(r.len(), 4);
        assert!((r.iter().map(|x| x * x).sum::<f64>() - 1.0).abs() < 1e-5);
        assert_eq!(j["translation"].as_array().unwrap().len(), 3);
        assert!(j.get("position").is_none());
    }
    // At 0.8 s the elbow is bent -1.5 rad about x.
    let e = &joints["l_elbow"]["rotation"];
    let x = e[0].as_f64().unwrap();
    let w = e[3].as_f64().unwrap();
    assert!((2.0 * x.atan2(w) + 1.5).abs() < 1e-4, "{e}");
    // --world adds positions.
    let v = json(&gebaar(&[
        "poses",
        &example("home.signstep.xml"),
        "--fps",
        "2",
        "--json",
        "--world",
    ]));
    let p = &v["frames"][0]["joints"]["l_shoulder"]["position"];
    // The default avatar's own shoulder centre.
    let a = avatar::default_avatar::default_avatar();
    let c = a.skeleton.centres()[a.skeleton.find("l_shoulder").unwrap()];
    assert!((p[0].as_f64().unwrap() - c.x as f64).abs() < 1e-4, "{p}");
}

#[test]
fn action_selection() {
    let text = r#"<signstep><library name="lib">
<action name="one"><turn part="l_elbow"><rotation axis="x" angle="-0.5"/><speed value="fast"/></turn></action>
<action name="two"><turn part="r_elbow"><rotation axis="x" angle="-0.5"/><speed value="slow"/></turn></action>
</library></signstep>"#;
    let dir = std::env::temp_dir().join(format!("gebaar-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("two.signstep.xml");
    std::fs::write(&p, text).unwrap();
    let p = p.to_str().unwrap();
    let v = json(&gebaar(&["timeline", p, "--json"]));
    assert_eq!(v["action"], "lib/one");
    let v = json(&gebaar(&["timeline", p, "--json", "--action", "two"]));
    assert_eq!(v["action"], "lib/two");
    assert_eq!(v["duration"].as_f64().unwrap(), 2.0);
    let out = gebaar(&["timeline", p, "--action", "three"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("no action named `three`") && err.contains("lib/one, lib/two"),
        "{err}"
    );
}

#[test]
fn limit_warnings_go_to_stderr_with_file_line_col() {
    let text = "<signstep><library><action>\n<turn part=\"skullbase\"><rotation axis=\"y\" angle=\"2.5\"/><speed value=\"fast\"/></turn>\n</action></library></signstep>\n";
    let dir = std::env::temp_dir().join(format!("gebaar-cli-w-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("w.signstep.xml");
    std::fs::write(&p, text).unwrap();
    let p = p.to_str().unwrap();
    let out = gebaar(&["check", p]);
    assert_eq!(out.status.code(), Some(0));
    let s = String::from_utf8_lossy(&out.stdout);
    assert!(
        s.contains(&format!(
            "{p}:2:1: warning: skullbase turned past its upper limit about y"
        )),
        "{s}"
    );
    assert!(s.contains("1 warning"), "{s}");
    let out = gebaar(&["timeline", p, "--json"]);
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains(": warning: skullbase"));
    let _: Value = serde_json::from_slice(&out.stdout).unwrap();
}

#[test]
fn bad_command_lines_exit_2() {
    assert_eq!(
        gebaar(&["poses", &example("home.signstep.xml"), "--fps", "0"])
            .status
            .code(),
        Some(2)
    );
    assert_eq!(
        gebaar(&["poses", &example("home.signstep.xml"), "--fps", "NaN"])
            .status
            .code(),
        Some(2)
    );
    assert_eq!(gebaar(&["frobnicate"]).status.code(), Some(2));
    let help = gebaar(&["timeline", "--help"]);
    let help = String::from_utf8_lossy(&help.stdout)
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    assert!(help.contains(r#""kind": "turn"|"trans"|"hold""#), "{help}");
}

/// `check` compiles a script's actions on all cores and reports them in the script's
/// order: 300 actions, every seventh turning the elbow past its limit (each by its own
/// amount), give 43 warnings, each naming its own action's line, in increasing order.
#[test]
fn check_reports_many_actions_in_order() {
    let mut script =
        String::from("<signstep>\n  <head><start action=\"a0\"/></head>\n  <library name=\"l\">\n");
    let mut lines = Vec::new();
    for k in 0..300 {
        // Each past the limit by its own amount, so no two warnings read alike.
        let angle = if k % 7 == 3 {
            format!("{:.3}", 2.8 + k as f32 / 1000.0)
        } else {
            "0.1".to_string()
        };
        if k % 7 == 3 {
            // The turn is on the line after the action's opening line.
            lines.push(script.lines().count() + 2);
        }
        script.push_str(&format!(
            "    <action name=\"a{k}\">\n      <turn part=\"r_elbow\"><rotation axis=\"x\" angle=\"-{angle}\"/><speed value=\"fast\"/></turn>\n    </action>\n"
        ));
    }
    script.push_str("  </library>\n</signstep>\n");
    let dir = std::env::temp_dir().join(format!("gebaar-check-order-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("many.signstep.xml");
    std::fs::write(&path, &script).unwrap();
    let out = gebaar(&["check", path.to_str().unwrap()]);
    let s = String::from_utf8_lossy(&out.stdout).to_string();
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(out.status.code(), Some(0), "{s}");
    assert!(
        s.contains("ok: 300 actions") && s.contains(", 43 warnings"),
        "{s}"
    );
    let name = path.display().to_string();
    let reported: Vec<usize> = s
        .lines()
        .filter_map(|l| l.strip_prefix(&format!("{name}:")))
        .filter(|l| l.contains("warning"))
        .filter_map(|l| l.split(':').next()?.parse().ok())
        .collect();
    assert_eq!(reported, lines, "{s}");
}
