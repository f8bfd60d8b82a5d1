//! The hostile-avatar corpus in `tests/bad-avatars/`: each file has `FILE.expected` whose
//! lines say what `gebaar avatar info` must print: a diagnostic (`LINE:COL: error|warning:
//! ...`, or `error: ...` for whole-file problems) that must start an output line, `+TEXT`
//! that must appear somewhere, or `!TEXT` that must appear nowhere.  Any expected error
//! means exit 1, else 0; nothing panics.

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
        let lines: Vec<&str> = expected
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .collect();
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
        let diagnostic = |l: &&&str| !l.starts_with('!') && !l.starts_with('+');
        let want_code = if lines
            .iter()
            .filter(diagnostic)
            .any(|l| l.contains(": error: ") || l.starts_with("error: "))
        {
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
        for line in &lines {
            if let Some(absent) = line.strip_prefix('!') {
                if all.contains(absent) {
                    failures.push(format!(
                        "{}: `{absent}` must not be printed, but is in\n{all}",
                        case.display()
                    ));
                }
                continue;
            }
            if let Some(present) = line.strip_prefix('+') {
                if !all.contains(present) {
                    failures.push(format!(
                        "{}: expected `{present}` in\n{all}",
                        case.display()
                    ));
                }
                continue;
            }
            let want = format!(
                "{}:{}{}",
                case.display(),
                if line.starts_with("error") || line.starts_with("warning") {
                    " "
                } else {
                    ""
                },
                line
            );
            if !all.lines().any(|l| l.starts_with(&want)) {
                failures.push(format!(
                    "{}: expected a line starting `{want}` in\n{all}",
                    case.display()
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}
