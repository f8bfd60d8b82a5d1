//! What the realiser's corpus test and its debugging tools share: the shared test data,
//! the realiser run as they run it, and the pose-sanity rule's touch windows and body
//! points.
#![allow(dead_code)]

use animator::{compile, CompileOptions, LimitTable, Timeline};
use hanim::Body;
use std::path::PathBuf;

/// The shared test data folder (`GEBAAR_TESTDATA`, else `../shared/testdata`), or `None`
/// with a line saying what is skipped.
pub fn testdata(what: &str) -> Option<PathBuf> {
    let dir = std::env::var_os("GEBAAR_TESTDATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/testdata")
        });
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

/// `score` realised on the avatar of `skeleton` and `body` within `limits` (every action,
/// as the commands play a file).
pub fn realise(
    score: &notation::Score,
    skeleton: &hanim::Skeleton,
    body: &Body,
    limits: &LimitTable,
) -> Result<Timeline, diag::Diagnostics> {
    compile(
        score,
        skeleton,
        &CompileOptions {
            limits: Some(limits),
            action: None,
            body: Some(body),
        },
    )
}

/// The NGT corpus's `.sigml` files, sorted.
pub fn ngt_files() -> Option<Vec<PathBuf>> {
    let dir = testdata("the NGT corpus")?.join("notation/sigml/performs_NGT");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .ok()?
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "sigml"))
        .collect();
    files.sort();
    Some(files)
}

/// When the touches of a timeline hold: from each touch contact until the hand's next
/// location begins.
pub fn touch_spans(tl: &Timeline) -> Vec<(f32, f32)> {
    tl.goal_report()
        .contacts
        .iter()
        .filter(|c| c.proximity == notation::target::Proximity::Touch)
        .map(|c| (c.time, c.until))
        .collect()
}

/// Whether a frame at `t` is near a touch (0.2 s before its contact to 0.05 s after it
/// ends), where a hand may be in the body by a touch's allowance.
pub fn near_touch(spans: &[(f32, f32)], t: f64) -> bool {
    spans
        .iter()
        .any(|&(a, b)| t >= f64::from(a) - 0.2 && t <= f64::from(b) + 0.05)
}

/// The points of a hand and its forearm that must stay out of the body: the hand's
/// collision points and three along the forearm (each joint and neutral position).
pub fn hand_and_forearm_points(
    h: &hanim::body::Hand,
    sk: &hanim::Skeleton,
) -> Vec<(usize, hanim::Vec3)> {
    let c = sk.centres();
    let mut points = h.collision_points();
    for f in [0.35, 0.65, 0.9] {
        points.push((h.chain.elbow, c[h.chain.elbow].lerp(c[h.chain.wrist], f)));
    }
    points
}
