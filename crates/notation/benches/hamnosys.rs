//! HamNoSys token parsing: the 418 Algerian H-SiGML signs of the shared corpus
//! ($GEBAAR_TESTDATA, default ../shared/testdata) read as one HamNoSys text (ASCII names,
//! and code points), symbols only (the grammar, no lowering), and whole (lowered into the
//! interface notation); and the H-SiGML files as SiGML.
//!
//! Run: `cargo bench -p gebaar-notation --bench hamnosys`.

use notation::sigml::hns::tokens::SYMBOLS;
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
        .join("notation/sigml/algerian_ALSL");
    let mut files: Vec<PathBuf> = match std::fs::read_dir(&dir) {
        Ok(d) => d
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "sigml"))
            .collect(),
        Err(_) => {
            eprintln!(
                "SKIPPED: {} is missing (set GEBAAR_TESTDATA)",
                dir.display()
            );
            return Vec::new();
        }
    };
    files.sort();
    files
        .iter()
        .map(|f| std::fs::read_to_string(f).unwrap())
        .collect()
}

/// The manual symbols of each sign, by name.
fn symbol_lines(files: &[String]) -> Vec<Vec<String>> {
    files
        .iter()
        .map(|t| {
            let m = t
                .split("<hamnosys_manual>")
                .nth(1)
                .and_then(|m| m.split("</hamnosys_manual>").next())
                .unwrap_or("");
            m.split('<')
                .filter_map(|e| e.split("/>").next())
                .map(str::trim)
                .filter(|n| n.starts_with("ham"))
                .map(str::to_string)
                .collect()
        })
        .collect()
}

fn text(names: bool) -> (String, usize) {
    let lines = symbol_lines(&corpus());
    let mut s = String::new();
    let mut n = 0;
    for (i, l) in lines.iter().enumerate() {
        s.push_str(&format!("S{i}\t"));
        for x in l {
            n += 1;
            if names {
                s.push_str(x);
                s.push(' ');
            } else if let Some(id) = SYMBOLS.by_name(x) {
                s.push(SYMBOLS.get(id).code);
            }
        }
        s.push('\n');
    }
    (s, n)
}

#[divan::bench(args = [true, false], sample_count = 20)]
fn grammar_only(bencher: divan::Bencher, names: bool) {
    let (t, n) = text(names);
    bencher
        .counter(divan::counter::ItemsCount::new(n))
        .bench_local(|| {
            let mut errors = Vec::new();
            let mut warnings = Vec::new();
            notation::hamnosys::read_signs(divan::black_box(&t), &mut errors, &mut warnings).len()
        });
}

#[divan::bench(sample_count = 20)]
fn text_lowered(bencher: divan::Bencher) {
    let (t, n) = text(true);
    bencher
        .counter(divan::counter::ItemsCount::new(n))
        .bench_local(|| {
            // Errors in the few signs the grammar refuses end the parse: keep the good lines.
            let good: String = t
                .lines()
                .filter(|l| {
                    let mut e = Vec::new();
                    let mut w = Vec::new();
                    notation::hamnosys::read_signs(l, &mut e, &mut w);
                    e.is_empty()
                })
                .map(|l| format!("{l}\n"))
                .collect();
            notation::hamnosys::HamNoSys
                .parse("alsl.hns", divan::black_box(&good))
                .map(|s| s.libraries.len())
                .unwrap_or(0)
        });
}

#[divan::bench(sample_count = 10)]
fn h_sigml_files(bencher: divan::Bencher) {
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
