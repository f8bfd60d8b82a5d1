//! Whole-command times on the hostile inputs that must end quickly with a clear error
//! (issue 13: target 2 s each, release build): `/dev/zero`, a 2 GB sparse file and a gzip
//! bomb, as script and as avatar, each under a 2 GiB address-space limit; also the
//! warning flood and the long clock of the small hostile set.
//!
//! `cargo bench -p gebaar --bench hostile`

use hostile::{check, run, write_cases, Case, Scale};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

fn main() {
    divan::main();
}

fn cases() -> &'static Vec<Case> {
    static CASES: OnceLock<Vec<Case>> = OnceLock::new();
    CASES.get_or_init(|| {
        let dir: PathBuf =
            std::env::temp_dir().join(format!("gebaar-bench-hostile-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        write_cases(&dir, Scale::Small).unwrap()
    })
}

#[divan::bench(
    args = [
        "dev-zero-check",
        "dev-zero-avatar-info",
        "dev-zero-render-avatar",
        "sparse-2GB-script",
        "sparse-2GB-avatar",
        "sparse-2GB-on-stdin",
        "gzip-bomb-avatar",
        "gzip-bomb-render-avatar",
        "gzip-bomb-script",
        "flood-10000-turns",
        "clock-100000-holds",
    ],
    sample_count = 5,
    sample_size = 1
)]
fn command(name: &str) {
    let exe = Path::new(env!("CARGO_BIN_EXE_gebaar"));
    let case = cases().iter().find(|c| c.name == name).unwrap();
    let o = run(exe, case).unwrap();
    if let Err(e) = check(case, &o) {
        panic!("{e}");
    }
}
