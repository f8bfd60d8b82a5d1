//! Gestural SiGML parsing: the 2,203 NGT signs of the shared corpus ($GEBAAR_TESTDATA,
//! default ../shared/testdata), each file read as SiGML (XML tree, schema check, typed sign,
//! lowering into the interface notation), MB/s over the files' bytes.
//!
//! Run: `cargo bench -p gebaar-notation --bench sigml`.

use notation::NotationParser;
use std::path::PathBuf;

fn main() {
    divan::main();
}

fn corpus() -> Vec<String> {
    let dir = std::env::var_os("GEBAAR_TESTDATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/testdata")
        })
        .join("notation/sigml/performs_NGT");
    let Ok(entries) = std::fs::read_dir(&dir) else {
        eprintln!(
            "SKIPPED: {} is missing (set GEBAAR_TESTDATA)",
            dir.display()
        );
        return Vec::new();
    };
    let mut files: Vec<PathBuf> = entries
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "sigml"))
        .collect();
    files.sort();
    files
        .iter()
        .map(|f| std::fs::read_to_string(f).unwrap())
        .collect()
}

/// Every NGT file parsed (the ones that have errors too: their errors are the result).
#[divan::bench(sample_count = 10)]
fn ngt_gestural_files(bencher: divan::Bencher) {
    let files = corpus();
    let bytes: usize = files.iter().map(String::len).sum();
    bencher
        .counter(divan::counter::BytesCount::new(bytes))
        .bench_local(|| {
            files
                .iter()
                .filter(|t| {
                    notation::sigml::Sigml
                        .parse("x.sigml", divan::black_box(t))
                        .is_ok()
                })
                .count()
        });
}
