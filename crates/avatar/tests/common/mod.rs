//! What the avatar crate's integration tests share.

use std::path::PathBuf;

/// The shared test data folder (`GEBAAR_TESTDATA`, else `../shared/testdata` beside the
/// repository), or `None` with a SKIPPED line when it is missing.
pub fn testdata() -> Option<PathBuf> {
    let dir = std::env::var_os("GEBAAR_TESTDATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/testdata")
        });
    if dir.join("MANIFEST.tsv").is_file() {
        Some(dir)
    } else {
        eprintln!(
            "SKIPPED: test data folder {} is missing (set GEBAAR_TESTDATA)",
            dir.display()
        );
        None
    }
}
