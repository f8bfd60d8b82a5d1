//! The SiGML realiser: resolving and compiling signs of the NGT corpus on the default
//! avatar (per sign, one core), and sampling a resolved sign.

use animator::{compile, CompileOptions, LimitTable};
use notation::NotationParser;
use std::path::PathBuf;

fn main() {
    divan::main();
}

fn signs(n: usize) -> Vec<notation::Score> {
    let dir = std::env::var_os("GEBAAR_TESTDATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/testdata")
        })
        .join("notation/sigml/performs_NGT");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("the NGT corpus (GEBAAR_TESTDATA)")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "sigml"))
        .collect();
    files.sort();
    let step = (files.len() / n).max(1);
    files
        .iter()
        .step_by(step)
        .filter_map(|f| {
            notation::sigml::Sigml
                .parse("x", &std::fs::read_to_string(f).unwrap())
                .ok()
        })
        .take(n)
        .collect()
}

/// Resolve + compile of 100 signs spread over the corpus (divide by 100 for per sign).
#[divan::bench(sample_count = 10)]
fn resolve_100_signs(bencher: divan::Bencher) {
    let scores = signs(100);
    let avatar = avatar::default_avatar::default_avatar();
    let body = avatar::body::body(&avatar);
    let limits = LimitTable::anatomical();
    bencher.bench_local(|| {
        for s in &scores {
            let tl = compile(
                s,
                &avatar.skeleton,
                &CompileOptions {
                    limits: Some(&limits),
                    action: None,
                    body: Some(&body),
                },
            )
            .unwrap();
            divan::black_box(tl);
        }
    });
}

/// Building the default avatar's body (sites on its surface, volumes).
#[divan::bench(sample_count = 10)]
fn body_of_default_avatar(bencher: divan::Bencher) {
    let avatar = avatar::default_avatar::default_avatar();
    bencher.bench_local(|| divan::black_box(avatar::body::body(&avatar)));
}

/// One frame of a resolved two-handed sign.
#[divan::bench]
fn sample_resolved_frame(bencher: divan::Bencher) {
    let scores = signs(100);
    let avatar = avatar::default_avatar::default_avatar();
    let body = avatar::body::body(&avatar);
    let limits = LimitTable::anatomical();
    let tl = compile(
        &scores[5],
        &avatar.skeleton,
        &CompileOptions {
            limits: Some(&limits),
            action: None,
            body: Some(&body),
        },
    )
    .unwrap();
    let mut pose = avatar.skeleton.neutral_pose();
    let mut i = 0u32;
    bencher.bench_local(|| {
        i = (i + 1) % 60;
        tl.sample(tl.duration() * i as f64 / 60.0, &mut pose);
        divan::black_box(&pose);
    });
}

/// The whole NGT corpus resolved and compiled on the default avatar, on two threads (the
/// issue's "≤ 2 s on two cores"; signs that do not parse are left out, as in `signs`).
#[divan::bench(sample_count = 3)]
fn corpus_on_two_threads(bencher: divan::Bencher) {
    let scores = signs(usize::MAX);
    let avatar = avatar::default_avatar::default_avatar();
    let body = avatar::body::body(&avatar);
    let limits = LimitTable::anatomical();
    let opts = CompileOptions {
        limits: Some(&limits),
        action: None,
        body: Some(&body),
    };
    bencher.bench_local(|| {
        let half = scores.len().div_ceil(2);
        std::thread::scope(|s| {
            for part in scores.chunks(half.max(1)) {
                let (sk, opts) = (&avatar.skeleton, &opts);
                s.spawn(move || {
                    for sc in part {
                        divan::black_box(compile(sc, sk, opts).ok());
                    }
                });
            }
        });
    });
}
