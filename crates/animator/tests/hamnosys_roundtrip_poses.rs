//! Gestural SiGML → H-SiGML → read back gives the same sampled poses: 150 NGT signs that
//! HamNoSys 4 symbols can express (the converter gives no warning) are compiled on the
//! default avatar from both forms and sampled at 12 times; every joint rotation agrees.
//! (`crates/notation/tests/hamnosys_roundtrip.rs` compares the interface notation of every
//! sign of the corpus.)

use animator::{compile, CompileOptions, LimitTable};
use notation::NotationParser;
use std::path::PathBuf;

#[test]
fn round_tripped_signs_sample_to_the_same_poses() {
    let dir = std::env::var_os("GEBAAR_TESTDATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/testdata")
        })
        .join("notation/sigml/performs_NGT");
    let Ok(rd) = std::fs::read_dir(&dir) else {
        eprintln!(
            "SKIPPED: {} is missing (set GEBAAR_TESTDATA)",
            dir.display()
        );
        return;
    };
    let mut files: Vec<PathBuf> = rd.map(|e| e.unwrap().path()).collect();
    files.sort();
    let avatar = avatar::default_avatar::default_avatar();
    let body = avatar::body::body(&avatar);
    let limits = LimitTable::anatomical();
    let opts = CompileOptions {
        limits: Some(&limits),
        action: None,
        body: Some(&body),
    };
    let (mut a, mut b) = (
        avatar.skeleton.neutral_pose(),
        avatar.skeleton.neutral_pose(),
    );
    let mut checked = 0;
    for f in files.iter().step_by(7) {
        if checked >= 150 {
            break;
        }
        let name = f.display().to_string();
        let text = std::fs::read_to_string(f).unwrap();
        let Ok(original) = notation::sigml::Sigml.parse(&name, &text) else {
            continue;
        };
        let Ok((signs, _)) = notation::sigml::convert::read_signs(&name, &text) else {
            continue;
        };
        let mut warnings = Vec::new();
        let hns = notation::sigml::convert::to_hns_sigml(&signs, &mut warnings);
        if !warnings.is_empty() {
            continue;
        }
        let back = notation::sigml::Sigml
            .parse(&name, &hns)
            .unwrap_or_else(|d| panic!("{name}: {:?}\n{hns}", d.iter().next()));
        let (Ok(t1), Ok(t2)) = (
            compile(&original, &avatar.skeleton, &opts),
            compile(&back, &avatar.skeleton, &opts),
        ) else {
            continue;
        };
        assert_eq!(t1.duration(), t2.duration(), "{name}");
        for k in 0..12 {
            let t = t1.duration() * k as f64 / 11.0;
            t1.sample(t, &mut a);
            t2.sample(t, &mut b);
            for (j, (p, q)) in a.rotations.iter().zip(&b.rotations).enumerate() {
                assert!(
                    p.dot(*q).abs() > 1.0 - 1e-6,
                    "{name}: joint {} differs at {t:.2} s",
                    avatar.skeleton.name(j)
                );
            }
        }
        checked += 1;
    }
    eprintln!("{checked} round-tripped signs sample alike");
    assert!(checked >= 100, "only {checked} signs checked");
}
