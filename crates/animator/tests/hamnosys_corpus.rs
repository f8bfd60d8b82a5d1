//! The HamNoSys-token form (H-SiGML, `<hns_sign>`) over the shared Algerian Sign
//! Language corpus (418 signs): at least 95 % compile with no error on the default avatar,
//! the rest fail with line:col messages that name the symbol, and no file panics; every
//! compiled sign samples to finite poses.

use animator::{compile, CompileOptions, LimitTable};
use notation::{NotationParser, Score};
use std::path::PathBuf;

fn alsl_files() -> Option<Vec<PathBuf>> {
    let dir = std::env::var_os("GEBAAR_TESTDATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/testdata")
        })
        .join("notation/sigml/algerian_ALSL");
    if !dir.is_dir() {
        eprintln!(
            "SKIPPED the Algerian H-SiGML corpus: {} is missing (set GEBAAR_TESTDATA)",
            dir.display()
        );
        return None;
    }
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "sigml"))
        .collect();
    files.sort();
    Some(files)
}

#[test]
fn algerian_hns_signs_compile_on_the_default_avatar() {
    let Some(files) = alsl_files() else { return };
    assert_eq!(files.len(), 418, "the corpus has 418 signs");
    let avatar = avatar::default_avatar::default_avatar();
    let body = avatar::body::body(&avatar);
    let limits = LimitTable::anatomical();
    let mut ok = 0;
    let mut failed = Vec::new();
    let mut pose = hanim::Pose::neutral(avatar.skeleton.len());
    for f in &files {
        let name = f.display().to_string();
        let text = std::fs::read_to_string(f).unwrap();
        let score: Score = match notation::sigml::Sigml.parse(&name, &text) {
            Ok(s) => s,
            Err(d) => {
                let e = d.iter().next().unwrap();
                let span = e.span.expect("every H-SiGML error has a line and column");
                assert!(
                    e.message.contains("<ham") || e.message.contains("`ham"),
                    "{name}:{span}: the message names no symbol: {}",
                    e.message
                );
                failed.push(format!("{name}:{span}: {}", e.message));
                continue;
            }
        };
        assert_eq!(score.notation, "sigml");
        match compile(
            &score,
            &avatar.skeleton,
            &CompileOptions {
                limits: Some(&limits),
                action: None,
                body: Some(&body),
            },
        ) {
            Ok(tl) => {
                let d = tl.duration();
                assert!(d > 0.2 && d < 60.0, "{name}: duration {d}");
                for i in 0..=20 {
                    tl.sample(d * i as f64 / 20.0, &mut pose);
                    assert!(
                        pose.rotations.iter().all(|q| q.is_finite()),
                        "{name}: a rotation that is not finite at {} s",
                        d * i as f64 / 20.0
                    );
                }
                ok += 1;
            }
            Err(d) => failed.push(format!(
                "{name}: compile: {}",
                d.iter().next().unwrap().message
            )),
        }
    }
    eprintln!(
        "{ok} of {} Algerian signs compile; failures:\n{}",
        files.len(),
        failed.join("\n")
    );
    assert!(
        ok * 100 >= files.len() * 95,
        "only {ok} of {} compile",
        files.len()
    );
    // Today's figure, so that nothing regresses.
    assert!(ok >= 412, "{ok} of {} compile (412 before)", files.len());
}
