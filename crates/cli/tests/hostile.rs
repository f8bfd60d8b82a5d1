//! The hostile-input set of `tests/hostile/` at CI size (issue 13): every case's exit code,
//! message and peak memory under a 2 GiB address-space limit, with a 30 s hang guard.
//! The memory-bound cases of the "Must show" are also tests of their own.

mod common;
use hostile::{check, run, write_cases, Case, Scale};
use std::path::Path;
use std::sync::OnceLock;

fn cases() -> &'static (std::path::PathBuf, Vec<Case>) {
    static CASES: OnceLock<(std::path::PathBuf, Vec<Case>)> = OnceLock::new();
    CASES.get_or_init(|| {
        let dir = common::scratch("hostile");
        let cases = write_cases(&dir, Scale::Small).unwrap();
        (dir, cases)
    })
}

fn run_named(names: &[&str]) {
    let exe = Path::new(env!("CARGO_BIN_EXE_gebaar"));
    let mut failures = Vec::new();
    for c in cases()
        .1
        .iter()
        .filter(|c| names.contains(&c.name.as_str()))
    {
        let o = run(exe, c).unwrap();
        eprintln!(
            "{}: exit {:?}, {:.3} s, {} MiB",
            c.name,
            o.code,
            o.wall.as_secs_f64(),
            o.peak_rss_kib / 1024
        );
        if let Err(e) = check(c, &o) {
            failures.push(e);
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

#[test]
fn memory_bound_dev_zero() {
    run_named(&[
        "dev-zero-check",
        "dev-zero-avatar-info",
        "dev-zero-render-avatar",
    ]);
}

#[test]
fn memory_bound_sparse_2gb_file() {
    run_named(&[
        "sparse-2GB-script",
        "sparse-2GB-avatar",
        "sparse-2GB-on-stdin",
    ]);
}

#[test]
fn memory_bound_gzip_bomb() {
    run_named(&[
        "gzip-bomb-avatar",
        "gzip-bomb-render-avatar",
        "gzip-bomb-script",
    ]);
}

/// Every other case of the set.
#[test]
fn the_rest_of_the_hostile_set() {
    let bound = [
        "dev-zero-check",
        "dev-zero-avatar-info",
        "dev-zero-render-avatar",
        "sparse-2GB-script",
        "sparse-2GB-avatar",
        "sparse-2GB-on-stdin",
        "gzip-bomb-avatar",
        "gzip-bomb-render-avatar",
        "gzip-bomb-script",
    ];
    let rest: Vec<&str> = cases()
        .1
        .iter()
        .map(|c| c.name.as_str())
        .filter(|n| !bound.contains(n))
        .collect();
    assert!(rest.len() >= 8, "{rest:?}");
    run_named(&rest);
}
