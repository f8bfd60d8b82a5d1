//! Every gestural SiGML sign of the shared NGT corpus parses and lowers (the realiser's
//! coverage on avatars is tested in the CLI; this is the notation side alone).

use notation::NotationParser;
use std::path::PathBuf;

fn corpus() -> Option<PathBuf> {
    let dir = std::env::var_os("GEBAAR_TESTDATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/testdata")
        })
        .join("notation/sigml/performs_NGT");
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!(
            "SKIPPED: {} is missing (set GEBAAR_TESTDATA)",
            dir.display()
        );
        None
    }
}

#[test]
fn ngt_corpus_parses() {
    let Some(dir) = corpus() else { return };
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "sigml"))
        .collect();
    files.sort();
    let mut ok = 0;
    let mut failures = std::collections::BTreeMap::<String, Vec<String>>::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        let name = f.display().to_string();
        match notation::sigml::Sigml.parse(&name, &text) {
            Ok(_) => ok += 1,
            Err(d) => {
                let first = d.iter().next().unwrap();
                let key: String = first.message.chars().take(60).collect();
                failures.entry(key).or_default().push(format!(
                    "{}:{}",
                    f.file_name().unwrap().to_string_lossy(),
                    first.span.map_or(0, |s| s.line)
                ));
            }
        }
    }
    for (k, v) in &failures {
        eprintln!("{:5} {k}  e.g. {}", v.len(), v[..v.len().min(3)].join(" "));
    }
    eprintln!("{ok} of {} files parse", files.len());
    assert!(files.len() >= 2200);
    // Four files of the corpus are defective, and say so at the defect.
    let known: std::collections::BTreeSet<&str> = [
        "GEVEN-DI{1_3A}.sigml",
        "TEL_1-GR.sigml",
        "TOT_ZIENS-SQ.sigml",
        "ZIEK.sigml",
    ]
    .into();
    let failed: std::collections::BTreeSet<String> = failures
        .values()
        .flatten()
        .map(|f| f.split(':').next().unwrap().to_string())
        .collect();
    let failed: std::collections::BTreeSet<&str> = failed.iter().map(String::as_str).collect();
    assert_eq!(
        failed, known,
        "the defective files of the corpus, and only they, fail"
    );
    assert_eq!(ok, files.len() - known.len());
}
