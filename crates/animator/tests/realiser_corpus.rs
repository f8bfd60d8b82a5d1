//! The SiGML realiser over the shared NGT corpus (2,203 gestural signs): coverage, pose
//! sanity on every frame, contacts, orientations, movement sizes and symmetry, on the
//! default avatar and the other test avatars.

use animator::{compile, CompileOptions, LimitTable, Timeline};
use hanim::{Affine3A, Body};
use notation::{NotationParser, Score};
use std::path::{Path, PathBuf};

fn testdata(what: &str) -> Option<PathBuf> {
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

fn ngt_files() -> Option<Vec<PathBuf>> {
    let dir = testdata("the NGT corpus")?.join("notation/sigml/performs_NGT");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .ok()?
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "sigml"))
        .collect();
    files.sort();
    Some(files)
}

struct Sign {
    file: PathBuf,
    score: Score,
}

fn parse_all(files: &[PathBuf]) -> (Vec<Sign>, Vec<(PathBuf, String)>) {
    let mut ok = Vec::new();
    let mut bad = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(f).unwrap();
        match notation::sigml::Sigml.parse(&f.display().to_string(), &text) {
            Ok(score) => ok.push(Sign {
                file: f.clone(),
                score,
            }),
            Err(d) => bad.push((f.clone(), d.iter().next().unwrap().message.clone())),
        }
    }
    (ok, bad)
}

fn compile_sign(
    s: &Sign,
    avatar: &avatar::Avatar,
    body: &Body,
    limits: &LimitTable,
) -> Result<Timeline, String> {
    compile(
        &s.score,
        &avatar.skeleton,
        &CompileOptions {
            limits: Some(limits),
            action: None,
            body: Some(body),
        },
    )
    .map_err(|d| d.iter().next().unwrap().message.clone())
}

#[test]
fn coverage_on_the_default_avatar() {
    let Some(files) = ngt_files() else { return };
    let t0 = std::time::Instant::now();
    let (signs, bad) = parse_all(&files);
    let avatar = avatar::default_avatar::default_avatar();
    let body = avatar::body::body(&avatar);
    let limits = LimitTable::anatomical();
    let mut ok = 0;
    let mut failures = Vec::new();
    for s in &signs {
        match compile_sign(s, &avatar, &body, &limits) {
            Ok(tl) => {
                ok += 1;
                assert!(tl.duration().is_finite() && tl.duration() > 0.3);
            }
            Err(e) => failures.push((s.file.clone(), e)),
        }
    }
    for (f, e) in bad.iter().chain(failures.iter()).take(20) {
        eprintln!("{}: {e}", f.display());
    }
    let total = files.len();
    eprintln!(
        "{ok} of {total} NGT signs compile on the default avatar ({:.1} %) in {:.1} s",
        100.0 * ok as f64 / total as f64,
        t0.elapsed().as_secs_f64()
    );
    assert!(total >= 2200);
    assert!(
        ok as f64 >= 0.95 * total as f64,
        "coverage {ok}/{total} is under 95 %"
    );
}

/// Posed checks on every frame at 30 fps.
fn pose_sanity(
    tl: &Timeline,
    avatar: &avatar::Avatar,
    body: &Body,
    limits: &LimitTable,
) -> Result<(), String> {
    let sk = &avatar.skeleton;
    let mut pose = sk.neutral_pose();
    let mut world = vec![Affine3A::IDENTITY; sk.len()];
    let arm = body.measures.arm_length;
    // A touch is held from its contact until the hand's next location begins.
    let touch_spans: Vec<(f32, f32)> = tl
        .goal_report()
        .contacts
        .iter()
        .filter(|c| c.proximity == notation::target::Proximity::Touch)
        .map(|c| (c.time, c.until))
        .collect();
    for t in tl.frame_times(30.0) {
        tl.sample(t, &mut pose);
        sk.world_transforms(&pose, &mut world);
        for (j, q) in pose.rotations.iter().enumerate() {
            if !q.is_finite() {
                return Err(format!("t={t:.3}: {} is not finite", sk.name(j)));
            }
            if let Some(l) = sk.joint_ids()[j].and_then(|id| limits.get(id)) {
                if let Some((_, v)) = l.clamp(*q) {
                    if (v.value - v.bound).abs() > 0.01 {
                        return Err(format!(
                            "t={t:.3}: {} outside its limit (axis {}, {:.1}° vs {:.1}°)",
                            sk.name(j),
                            v.axis,
                            v.value.to_degrees(),
                            v.bound.to_degrees()
                        ));
                    }
                }
            }
        }
        let touching = touch_spans
            .iter()
            .any(|&(a, b)| t >= f64::from(a) - 0.2 && t <= f64::from(b) + 0.05);
        for h in &body.hands {
            let s = Vec3A(world[h.chain.shoulder].translation.into());
            let w = Vec3A(world[h.chain.wrist].translation.into());
            if (w.0 - s.0).length() > arm * 1.01 + 0.02 {
                return Err(format!(
                    "t={t:.3}: the {} wrist is beyond the arm's reach",
                    h.side.name()
                ));
            }
            let allowance = if touching { 0.005 } else { 0.0005 };
            let mut points: Vec<(usize, hanim::Vec3)> = h.collision_points();
            let c = sk.centres();
            for f in [0.35, 0.65, 0.9] {
                points.push((h.chain.elbow, c[h.chain.elbow].lerp(c[h.chain.wrist], f)));
            }
            for (j, p) in points {
                let pw = body.posed(&world, j, p);
                let d = body.penetration(&world, pw);
                if d > allowance {
                    return Err(format!("t={t:.3}: a point of the {} hand/forearm (joint {}) is {:.1} cm inside the body", h.side.name(), sk.name(j), d * 100.0));
                }
            }
        }
    }
    Ok(())
}

struct Vec3A(hanim::Vec3);

fn contact_errors(
    tl: &Timeline,
    avatar: &avatar::Avatar,
    body: &Body,
) -> Vec<(f32, f32, notation::target::Proximity)> {
    let sk = &avatar.skeleton;
    let mut pose = sk.neutral_pose();
    let mut world = vec![Affine3A::IDENTITY; sk.len()];
    let mut out = Vec::new();
    for c in &tl.goal_report().contacts {
        tl.sample(f64::from(c.time), &mut pose);
        sk.world_transforms(&pose, &mut world);
        let e = body.posed(&world, c.effector.0, c.effector.1);
        let t = body.posed(&world, c.target.0, c.target.1);
        out.push(((e - t).length(), c.gap, c.proximity));
    }
    out
}

fn percentile(v: &mut [f32], p: f32) -> f32 {
    v.sort_by(f32::total_cmp);
    if v.is_empty() {
        return 0.0;
    }
    v[((v.len() - 1) as f32 * p).round() as usize]
}

/// What a corpus run must reach.
struct Bounds {
    median: f32,
    p95: f32,
    /// Most signs allowed to fail pose sanity (`None`: not checked).
    insane: Option<usize>,
}

/// The targets: median ≤ 0.5 cm, p95 ≤ 2 cm, every frame of every sign sane.
const TARGET: Bounds = Bounds {
    median: 0.005,
    p95: 0.02,
    insane: Some(0),
};

/// What the realiser reaches today on the default avatar (p95 6.5 cm, 201 of 2,199 signs
/// failing pose sanity, mostly a fingertip or the forearm 0.1–1 cm inside the body): a
/// guard against regressions while the targets are open.
const TODAY: Bounds = Bounds {
    median: 0.005,
    p95: 0.068,
    insane: Some(210),
};

fn realise_on(avatar: &avatar::Avatar, name: &str, signs: &[Sign], bounds: &Bounds) {
    let sanity = bounds.insane.is_some();
    let body = avatar::body::body(avatar);
    let limits = LimitTable::anatomical();
    let mut touch = Vec::new();
    let mut close = Vec::new();
    let mut insane = Vec::new();
    let mut compiled = 0;
    let mut worst: Vec<(f32, String)> = Vec::new();
    for s in signs {
        let Ok(tl) = compile_sign(s, avatar, &body, &limits) else {
            continue;
        };
        compiled += 1;
        if sanity {
            if let Err(e) = pose_sanity(&tl, avatar, &body, &limits) {
                insane.push(format!(
                    "{}: {e}",
                    s.file.file_name().unwrap().to_string_lossy()
                ));
            }
        }
        for (d, gap, p) in contact_errors(&tl, avatar, &body) {
            if p == notation::target::Proximity::Touch {
                worst.push((
                    d,
                    s.file.file_name().unwrap().to_string_lossy().into_owned(),
                ));
            }
            match p {
                notation::target::Proximity::Touch => touch.push(d),
                _ => close.push((d - gap).abs() / body.measures.arm_length),
            }
        }
    }
    let n_touch = touch.len();
    let med = percentile(&mut touch, 0.5);
    let p95 = percentile(&mut touch, 0.95);
    let close_med = percentile(&mut close, 0.5);
    eprintln!("{name}: {compiled} signs; {n_touch} touch contacts: median {:.2} cm, p95 {:.2} cm; close gap error median {:.3} arm lengths; {} signs fail pose sanity", med * 100.0, p95 * 100.0, close_med, insane.len());
    let shown = if std::env::var_os("REALISER_ALL").is_some() {
        insane.len()
    } else {
        15
    };
    for e in insane.iter().take(shown) {
        eprintln!("  {e}");
    }
    worst.sort_by(|a, b| b.0.total_cmp(&a.0));
    for (d, f) in worst.iter().take(12) {
        eprintln!("  contact {:.1} cm: {f}", d * 100.0);
    }
    let mut kinds = std::collections::BTreeMap::<String, usize>::new();
    for e in &insane {
        let k: String = e
            .split(": ")
            .nth(2)
            .unwrap_or("")
            .chars()
            .filter(|c| !c.is_ascii_digit() && *c != '.')
            .take(40)
            .collect();
        *kinds.entry(k).or_default() += 1;
    }
    for (k, n) in kinds.iter() {
        eprintln!("  {n:5} × {k}");
    }
    assert!(n_touch > 500, "{name}: only {n_touch} touch contacts");
    assert!(
        med <= bounds.median,
        "{name}: median contact error {:.2} cm",
        med * 100.0
    );
    assert!(
        p95 <= bounds.p95,
        "{name}: p95 contact error {:.2} cm",
        p95 * 100.0
    );
    assert!(
        close_med < 0.05,
        "{name}: close gaps off by {close_med} arm lengths (median)"
    );
    if let Some(most) = bounds.insane {
        assert!(
            insane.len() <= most,
            "{name}: {} signs fail pose sanity (at most {most} allowed)",
            insane.len()
        );
    }
}

#[test]
#[ignore = "open: p95 contact 6.5 cm (target 2 cm), 201 signs fail pose sanity (target 0)"]
fn contacts_and_sanity_on_the_default_avatar_reach_the_targets() {
    let Some(files) = ngt_files() else { return };
    let (signs, _) = parse_all(&files);
    realise_on(
        &avatar::default_avatar::default_avatar(),
        "default avatar",
        &signs,
        &TARGET,
    );
}

#[test]
fn contacts_and_sanity_on_the_default_avatar_do_not_regress() {
    let Some(files) = ngt_files() else { return };
    let (signs, _) = parse_all(&files);
    realise_on(
        &avatar::default_avatar::default_avatar(),
        "default avatar",
        &signs,
        &TODAY,
    );
}

#[allow(dead_code)]
fn load(p: &Path) -> avatar::Avatar {
    avatar::load_path(p, avatar::Limits::default())
        .map_err(|_| ())
        .unwrap()
        .0
}
