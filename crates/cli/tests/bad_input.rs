//! The bad-input corpus in `tests/bad-input/`: each `NAME.signstep.xml` has a
//! `NAME.expected` listing what `gebaar check` must print.  A line that starts with
//! `LINE:COL:` must appear as `FILE:LINE:COL: ...` at the start of an output line; any
//! other line must appear somewhere.  Every case must exit with status 1, never panic.

use std::path::{Path, PathBuf};
use std::process::Command;

fn corpus() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/bad-input")
}

fn gebaar() -> Command {
    Command::new(env!("CARGO_BIN_EXE_gebaar"))
}

#[test]
fn every_bad_input_fails_with_its_expected_message() {
    let mut cases: Vec<PathBuf> = std::fs::read_dir(corpus())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.to_string_lossy().ends_with(".signstep.xml"))
        .collect();
    cases.sort();
    assert!(cases.len() >= 30, "corpus has only {} cases", cases.len());
    let mut failures = Vec::new();
    for case in &cases {
        let name = case.to_string_lossy().to_string();
        let expected_path = PathBuf::from(name.replace(".signstep.xml", ".expected"));
        let expected = std::fs::read_to_string(&expected_path)
            .unwrap_or_else(|_| panic!("{} has no .expected file", case.display()));
        let out = gebaar().arg("check").arg(case).output().unwrap();
        let stdout = String::from_utf8_lossy(&out.stdout);
        if out.status.code() != Some(1) {
            failures.push(format!(
                "{}: exit status {:?}\n{stdout}",
                case.display(),
                out.status.code()
            ));
            continue;
        }
        for line in expected.lines().filter(|l| !l.trim().is_empty()) {
            let positional = line.split(':').take(2).all(|p| p.parse::<u32>().is_ok());
            let found = if positional {
                let want = format!("{}:{line}", case.display());
                stdout.lines().any(|l| l.starts_with(&want))
            } else {
                stdout.contains(line)
            };
            if !found {
                failures.push(format!(
                    "{}: expected `{line}` in\n{stdout}",
                    case.display()
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

/// Checks every `NAME.EXT` of a corpus folder against its `NAME.expected`: `check` exits
/// with 1, no panic, and each expected line appears at the start of an output line after
/// the file's name.
fn corpus_fails_as_expected(dir: &Path, ext: &str, at_least: usize) {
    let mut cases: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == ext))
        .collect();
    cases.sort();
    assert!(
        cases.len() >= at_least,
        "corpus has only {} cases",
        cases.len()
    );
    let mut failures = Vec::new();
    for case in &cases {
        let expected = std::fs::read_to_string(case.with_extension("expected"))
            .unwrap_or_else(|_| panic!("{} has no .expected file", case.display()));
        let out = gebaar().arg("check").arg(case).output().unwrap();
        let stdout = String::from_utf8_lossy(&out.stdout);
        let stderr = String::from_utf8_lossy(&out.stderr);
        if out.status.code() != Some(1) || stderr.contains("panicked") {
            failures.push(format!(
                "{}: exit status {:?}\n{stdout}{stderr}",
                case.display(),
                out.status.code()
            ));
            continue;
        }
        for line in expected.lines().filter(|l| !l.trim().is_empty()) {
            let want = format!("{}:{line}", case.display());
            if !stdout.lines().any(|l| l.starts_with(&want)) {
                failures.push(format!(
                    "{}: expected `{line}` in\n{stdout}",
                    case.display()
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

/// The SiGML part of the corpus, `tests/bad-input/sigml/NAME.sigml` with `NAME.expected`
/// (the same rules): unknown elements, values and attributes, a missing attribute, an
/// empty sign, absurd numbers, misplaced elements, broken XML, includes that are URLs or
/// missing, the token form this version does not read.
#[test]
fn every_bad_sigml_fails_with_its_expected_message() {
    corpus_fails_as_expected(&corpus().join("sigml"), "sigml", 12);
}

/// The HamNoSys text part of the corpus, `tests/bad-input/hamnosys/NAME.hns` with
/// `NAME.expected` (the same rules): an unknown symbol, a symbol out of place, unbalanced
/// brackets, an empty sign, a 0-byte file, invalid code points, bytes that are not UTF-8.
#[test]
fn every_bad_hamnosys_text_fails_with_its_expected_message() {
    corpus_fails_as_expected(&corpus().join("hamnosys"), "hns", 8);
}

/// A sign of 100,000 symbols (as text and as H-SiGML): refused at the symbol limit, fast.
#[test]
fn a_hundred_thousand_symbols_are_an_error() {
    let mut text = String::from("X\thamflathand hamextfingeru hampalml");
    for _ in 0..100_000 {
        text.push_str(" hammoveo");
    }
    text.push('\n');
    let p = temp_file("many.hns", text.as_bytes());
    let t0 = std::time::Instant::now();
    let out = gebaar().arg("check").arg(&p).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    assert!(stdout.contains("more than 10000 symbols"), "{stdout}");
    assert!(t0.elapsed().as_secs() < 30);
    let mut x = String::from("<sigml><hns_sign><hamnosys_manual><hamflathand/>");
    for _ in 0..100_000 {
        x.push_str("<hammoveo/>");
    }
    x.push_str("</hamnosys_manual></hns_sign></sigml>");
    let p = temp_file("many.sigml", x.as_bytes());
    let out = gebaar().arg("check").arg(&p).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    assert!(stdout.contains("more than the limit of 10000"), "{stdout}");
}

/// 100,000 nested elements and a file over the script limit: clear errors, no stack
/// overflow, no unbounded read.
#[test]
fn deep_and_huge_sigml_are_errors() {
    let mut s = String::from("<sigml><hamgestural_sign gloss=\"X\"><sign_manual>");
    for _ in 0..100_000 {
        s.push_str("<par_motion>");
    }
    let p = temp_file("deep.sigml", s.as_bytes());
    let out = gebaar().arg("check").arg(&p).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    assert!(stdout.contains("nested more than"), "{stdout}");

    // 257 MiB of a valid-looking file: refused at the 256 MiB limit as it is read.
    let p = std::env::temp_dir().join(format!("gebaar-huge-{}.sigml", std::process::id()));
    {
        use std::io::Write;
        let mut f = std::io::BufWriter::new(std::fs::File::create(&p).unwrap());
        f.write_all(b"<sigml>\n<!-- ").unwrap();
        let chunk = vec![b'x'; 1 << 20];
        for _ in 0..257 {
            f.write_all(&chunk).unwrap();
        }
        f.write_all(b" -->\n</sigml>\n").unwrap();
    }
    let out = gebaar().arg("check").arg(&p).output().unwrap();
    let _ = std::fs::remove_file(&p);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stdout}{stderr}");
    assert!(
        format!("{stdout}{stderr}").contains("256 MiB"),
        "{stdout}{stderr}"
    );
}

fn temp_file(name: &str, contents: &[u8]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gebaar-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, contents).unwrap();
    p
}

#[test]
fn deep_nesting_is_an_error_not_a_stack_overflow() {
    let depth = 100_000;
    let mut s = String::from("<signstep><library><action>");
    s.push_str(&"<seq>".repeat(depth));
    s.push_str(
        r#"<turn part="l_elbow"><rotation axis="x" angle="0.1"/><speed value="fast"/></turn>"#,
    );
    s.push_str(&"</seq>".repeat(depth));
    s.push_str("</action></library></signstep>");
    let p = temp_file("deep.signstep.xml", s.as_bytes());
    let out = gebaar().arg("check").arg(&p).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    assert!(
        stdout.contains(":1:") && stdout.contains("nested more than 128 deep"),
        "{stdout}"
    );
}

#[test]
fn missing_file_is_reported() {
    let out = gebaar()
        .args(["check", "/nonexistent/x.signstep.xml"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let s = String::from_utf8_lossy(&out.stdout);
    assert!(
        s.starts_with("/nonexistent/x.signstep.xml: error: cannot read"),
        "{s}"
    );
}

#[test]
fn many_errors_are_capped() {
    let mut s = String::from("<signstep><library><action><seq>\n");
    for _ in 0..10_000 {
        s.push_str("<turn part=\"nope\"><rotation axis=\"x\" angle=\"1\"/><speed value=\"fast\"/></turn>\n");
    }
    s.push_str("</seq></action></library></signstep>\n");
    let p = temp_file("many.signstep.xml", s.as_bytes());
    let out = gebaar().arg("check").arg(&p).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1));
    // 100 errors kept; the same message at 100 places is printed once with the others listed.
    assert_eq!(stdout.matches(": error: unknown joint").count(), 1);
    assert!(
        stdout.contains(
            "  = note: the same error at 99 more places: 3:13, 4:13, 5:13, 6:13, 7:13 and 94 more"
        ),
        "{stdout}"
    );
    assert!(stdout.contains("too many errors; stopped"));
}
