//! The hostile-avatar corpus in `tests/bad-avatars/`: each file has `FILE.expected` with
//! the first diagnostic `gebaar avatar info` must print (`LINE:COL: error|warning: ...`, or
//! `error: ...` for whole-file problems).  Errors exit 1, warnings 0; nothing panics.

use std::path::{Path, PathBuf};
use std::process::Command;

#[test]
fn every_bad_avatar_gives_its_expected_diagnostic() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/bad-avatars");
    let mut cases: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| !p.to_string_lossy().ends_with(".expected"))
        .collect();
    cases.sort();
    assert!(cases.len() >= 20);
    let mut failures = Vec::new();
    for case in &cases {
        let expected = std::fs::read_to_string(format!("{}.expected", case.display())).unwrap();
        let expected = expected.trim();
        let out = Command::new(env!("CARGO_BIN_EXE_gebaar"))
            .args(["avatar", "info"])
            .arg(case)
            .output()
            .unwrap();
        let all = format!(
            "{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        let want_code = if expected.contains(": error: ") || expected.starts_with("error: ") {
            1
        } else {
            0
        };
        if out.status.code() != Some(want_code) {
            failures.push(format!(
                "{}: exit {:?}, expected {want_code}\n{all}",
                case.display(),
                out.status.code()
            ));
            continue;
        }
        let want = format!(
            "{}:{}{}",
            case.display(),
            if expected.starts_with("error") || expected.starts_with("warning") {
                " "
            } else {
                ""
            },
            expected
        );
        if !all.lines().any(|l| l.starts_with(&want)) {
            failures.push(format!(
                "{}: expected a line starting `{want}` in\n{all}",
                case.display()
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}
