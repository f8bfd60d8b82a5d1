//! What the CLI tests share: running the binary, paths to the repository, the examples and
//! the third-party test data, scratch folders.  Use it from a test file with `mod common;`.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs `gebaar` with `args`.
pub fn gebaar(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gebaar"))
        .args(args)
        .output()
        .unwrap()
}

/// A `gebaar` command to configure (stdin, env) before running.
pub fn gebaar_cmd() -> Command {
    Command::new(env!("CARGO_BIN_EXE_gebaar"))
}

/// The repository root.
pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A file under `examples/signs/`.
pub fn example(name: &str) -> String {
    repo()
        .join("examples/signs")
        .join(name)
        .display()
        .to_string()
}

/// The shared third-party test data (`GEBAAR_TESTDATA`, default `../shared/testdata`), or
/// `None` after printing a SKIPPED line naming the test when it is missing.
pub fn testdata(what: &str) -> Option<PathBuf> {
    let dir = std::env::var_os("GEBAAR_TESTDATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| repo().join("../shared/testdata"));
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!(
            "SKIPPED {what}: test data folder {} is missing (set GEBAAR_TESTDATA)",
            dir.display()
        );
        None
    }
}

/// A fresh scratch folder for one test.
pub fn scratch(test: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("gebaar-cli-{test}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Standard output of a run that must succeed (panics with both streams otherwise).
pub fn ok(o: &Output) -> String {
    assert!(
        o.status.success(),
        "exit {:?}\nstdout:\n{}\nstderr:\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Standard output of a successful run, parsed as JSON.
pub fn json(o: &Output) -> serde_json::Value {
    let s = ok(o);
    serde_json::from_str(&s).unwrap_or_else(|e| panic!("not JSON ({e}): {s}"))
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

pub fn path_str(p: &Path) -> &str {
    p.to_str().unwrap()
}
