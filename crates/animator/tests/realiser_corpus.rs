//! The SiGML realiser over the shared NGT corpus (2,203 gestural signs): coverage, pose
//! sanity on every frame, contacts, orientations, movement sizes and symmetry, on the
//! default avatar and the other test avatars.

use animator::{LimitTable, Timeline};
use hanim::{Affine3A, Body};
use notation::{NotationParser, Score};
use std::path::{Path, PathBuf};

mod common;
use common::{ngt_files, testdata};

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
    common::realise(&s.score, &avatar.skeleton, body, limits)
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
    let touch_spans = common::touch_spans(tl);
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
        let touching = common::near_touch(&touch_spans, t);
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
            for (j, p) in common::hand_and_forearm_points(h, sk) {
                let pw = body.posed(&world, j, p);
                let d = body.penetration(&world, pw);
                if d > allowance {
                    return Err(format!("t={t:.3}: a point of the {} hand/forearm (joint {}) is {:.1} cm inside the body{}", h.side.name(), sk.name(j), d * 100.0, if touching { " at a touch" } else { "" }));
                }
            }
        }
    }
    Ok(())
}

struct Vec3A(hanim::Vec3);

/// An elbow that moves farther than this between two frames at 30 fps jumps (4.5 m/s, far
/// beyond what an arm does: these are changes between two branches of the arm's solution).
const ELBOW_JUMP: f32 = 0.15;
/// Signs with an elbow jump on the default avatar today (4; 283 before the swivel search
/// kept continuity between samples, 6 before the back of an arm was found on the arm;
/// NET's, a move into the shoulder top it is close to, since the way after a close
/// place's movements leaves from where they held the hand; since the way to a touch turns
/// the hand into its contact's turn LIMONADE's is gone and HOE_LANG-AM{TIJD} has one, its
/// hand sliding across the chest; docs/sigml.md says what remains), with a little room.
const TODAY_JUMPY: usize = 5;

/// An upper arm whose axis (halfway and three quarters of the way from the shoulder to the
/// elbow, and the elbow) is deeper than this in the torso or head at a frame at 30 fps
/// passes through the body: its skin is some centimetres farther in.
const UPPER_ARM_IN: f32 = 0.01;
/// Signs with an upper arm in the body on the default avatar today (7; 193 before the
/// swivel search weighed the upper arm, 9 before the way to a touch turned the hand into
/// its contact's turn), with a little room.
const TODAY_UPPER: usize = 8;
/// The same on JinLOA4 (21; 226 before) and on the VRM rig (48; 2,065 before its flat
/// backdrop quads were taken out of its body's surface).
const JIN_UPPER: usize = 26;
const VRM_UPPER: usize = 56;

/// A wrist whose velocity changes by more than this (metres a frame) between two frames at
/// 30 fps (the second difference of its positions) snaps: a move that changes direction
/// at speed, or starts or stops at once.
const WRIST_SNAP: f32 = 0.05;
/// Signs with a wrist snap on the default avatar today (117; 1,404 before the moves in
/// joint space, from and back to rest, became curves about their middle pose, 126 before
/// the way to a touch turned the hand into its contact's turn), with room.
const TODAY_SNAPPY: usize = 128;
/// A hand that swings out to the side on its way up from rest by more than this (metres)
/// beyond where it starts and where it arrives winds up like a throw.
const RISE_SWING: f32 = 0.10;
/// Signs with such a swing on the default avatar today (16; 138 before the pose halfway up
/// was solved with a natural elbow, 36 before the forearm's twist was blended apart from
/// the rest of the elbow's rotation on the way up), with room.
const TODAY_SWINGING: usize = 20;

/// A hand whose rotation (in the world) changes by more than this between two frames at
/// 30 fps flips: no wrist turns that fast, and the eye reads it as a jump.
const HAND_FLIP: f32 = std::f32::consts::FRAC_PI_2;
/// Signs with such a flip on the default avatar today (13; 62 before an orientation change
/// of over 120° was let roll the long way round where the forearm's twist range needs it,
/// 18 before a way back to rest whose twist passed 180° was blended apart, 15 before a
/// touch's corrections were carried over a wrist motion made there, 13 before a change of
/// over 90° could roll the long way where the short way leaves the hand far behind, 11
/// before the way to a touch turned the hand into its contact's turn, 9 before a straight
/// arm kept its swivel's sense, 8 before a hand leaving a touch was turned back gradually),
/// with room.
const TODAY_FLIPPING: usize = 8;

/// What one pass over a sign's frames at 30 fps measures of its arms: the largest elbow
/// jump between two frames, the upper arm's deepest point in the body, the largest change
/// of wrist velocity ([`WRIST_SNAP`]), and how far the hands swing out to the side on the
/// way up from rest (the reach that starts at 0) beyond where they start and arrive.
struct FrameMeasures {
    elbow_jump: f32,
    upper_in: f32,
    snap: f32,
    swing: f32,
    /// The largest turn of a hand's world rotation between two frames (radians).
    flip: f32,
}

fn frame_measures(tl: &Timeline, avatar: &avatar::Avatar, body: &Body) -> FrameMeasures {
    let sk = &avatar.skeleton;
    let mut pose = sk.neutral_pose();
    let mut world = vec![Affine3A::IDENTITY; sk.len()];
    let rise = tl
        .schedule()
        .iter()
        .filter(|s| s.joint.is_none() && s.kind == "reach" && s.start < 1e-3)
        .map(|s| s.end)
        .fold(0.0f64, f64::max);
    let mut m = FrameMeasures {
        elbow_jump: 0.0,
        upper_in: 0.0,
        snap: 0.0,
        swing: 0.0,
        flip: 0.0,
    };
    let at = |world: &[Affine3A], j: usize| hanim::Vec3::from(world[j].translation);
    // The two frames before this one: elbows and wrists.
    let mut last: Option<([hanim::Vec3; 2], [hanim::Vec3; 2])> = None;
    let mut last_rot: Option<[hanim::Quat; 2]> = None;
    let mut wrist_before: Option<[hanim::Vec3; 2]> = None;
    // The wrists' lateral distances from the body's middle at the frames of the rise.
    let mut out: Vec<[f32; 2]> = Vec::new();
    for t in tl.frame_times(30.0) {
        tl.sample(t, &mut pose);
        sk.world_transforms(&pose, &mut world);
        let e = [0, 1].map(|i| at(&world, body.hands[i].chain.elbow));
        let w = [0, 1].map(|i| at(&world, body.hands[i].chain.wrist));
        let rot = [0, 1].map(|i| {
            hanim::Quat::from_mat3a(&world[body.hands[i].chain.wrist].matrix3).normalize()
        });
        if let Some(lr) = last_rot {
            for i in 0..2 {
                m.flip = m.flip.max(rot[i].angle_between(lr[i]));
            }
        }
        last_rot = Some(rot);
        for h in &body.hands {
            let (s, el) = (at(&world, h.chain.shoulder), at(&world, h.chain.elbow));
            for f in [0.5, 0.75, 1.0] {
                m.upper_in = m.upper_in.max(body.penetration(&world, s.lerp(el, f)));
            }
        }
        if let Some((le, lw)) = last {
            for i in 0..2 {
                m.elbow_jump = m.elbow_jump.max((e[i] - le[i]).length());
                if let Some(b) = wrist_before {
                    m.snap = m.snap.max((w[i] - lw[i] * 2.0 + b[i]).length());
                }
            }
            wrist_before = Some(lw);
        }
        last = Some((e, w));
        if t <= rise + 1e-6 {
            out.push(w.map(|p| p.x.abs()));
        }
    }
    if let (Some(first), Some(end)) = (out.first(), out.last()) {
        for i in 0..2 {
            let far = out.iter().map(|x| x[i]).fold(0.0f32, f32::max);
            m.swing = m.swing.max(far - first[i].max(end[i]));
        }
    }
    m
}

/// A contact's measure: its distance, the gap written, its proximity, whether it is
/// between the hands, its line, and for a contact made again the written one's distance.
type ContactError = (
    f32,
    f32,
    notation::target::Proximity,
    bool,
    u32,
    Option<f32>,
);

fn contact_errors(tl: &Timeline, avatar: &avatar::Avatar, body: &Body) -> Vec<ContactError> {
    let sk = &avatar.skeleton;
    let mut pose = sk.neutral_pose();
    let mut world = vec![Affine3A::IDENTITY; sk.len()];
    let contacts = &tl.goal_report().contacts;
    let mut out: Vec<ContactError> = Vec::new();
    for c in contacts {
        tl.sample(f64::from(c.time), &mut pose);
        sk.world_transforms(&pose, &mut world);
        // A contact made again: with the distance of the written one it copies.
        let written = c.again.then(|| {
            contacts
                .iter()
                .zip(&out)
                .filter(|(w, _)| {
                    !w.again && w.hand == c.hand && w.span == c.span && w.effector == c.effector
                })
                .map(|(_, o)| o.0)
                .next_back()
                .unwrap_or(f32::NAN)
        });
        out.push((
            c.distance(body, &world),
            c.gap,
            c.proximity,
            c.two_hands,
            c.span.line,
            written,
        ));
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
    /// The p95 of the contacts made again by repetitions' returns to them.
    again_p95: f32,
    /// Most signs allowed to fail pose sanity (`None`: not checked).
    insane: Option<usize>,
    /// `close` gaps: median error, arm lengths.
    close: f32,
    /// Most signs allowed an elbow jump ([`ELBOW_JUMP`]; `None`: not checked).
    jumpy: Option<usize>,
    /// Most signs allowed an upper arm in the body ([`UPPER_ARM_IN`]; `None`: not checked).
    upper: Option<usize>,
    /// Most signs allowed a wrist snap ([`WRIST_SNAP`]) and a swing out on the way up
    /// ([`RISE_SWING`]; `None`: not checked).
    snappy: Option<usize>,
    swinging: Option<usize>,
    /// Most signs allowed a hand that flips ([`HAND_FLIP`]; `None`: not checked).
    flipping: Option<usize>,
}

/// The targets (median ≤ 0.5 cm, p95 ≤ 2 cm, every frame of every sign sane) and
/// ours for the elbows (no jump between two frames).
const TARGET: Bounds = Bounds {
    median: 0.005,
    p95: 0.02,
    again_p95: 0.02,
    insane: Some(0),
    close: 0.05,
    jumpy: Some(0),
    upper: Some(0),
    snappy: Some(0),
    swinging: Some(0),
    flipping: Some(0),
};

/// What the realiser reaches today on the default avatar: the contact targets with
/// room to spare (p95 0.56 cm), every frame of every sign sane (the target, held
/// from here on), and a guard against more elbow jumps while ours is open.
const TODAY: Bounds = Bounds {
    median: 0.005,
    p95: 0.01,
    again_p95: 0.02,
    insane: Some(0),
    close: 0.05,
    jumpy: Some(TODAY_JUMPY),
    upper: Some(TODAY_UPPER),
    snappy: Some(TODAY_SNAPPY),
    swinging: Some(TODAY_SWINGING),
    flipping: Some(TODAY_FLIPPING),
};

fn realise_on(avatar: &avatar::Avatar, name: &str, signs: &[Sign], bounds: &Bounds) {
    let sanity = bounds.insane.is_some();
    let body = avatar::body::body(avatar);
    let limits = LimitTable::anatomical();
    let mut touch = Vec::new();
    let (mut touch_again, mut again_off) = (Vec::new(), Vec::new());
    let mut close = Vec::new();
    let mut insane = Vec::new();
    let mut compiled = 0;
    let mut worst: Vec<(f32, String)> = Vec::new();
    let mut jumpy = Vec::new();
    let mut upper = Vec::new();
    let (mut snappy, mut swinging, mut flipping) = (Vec::new(), Vec::new(), Vec::new());
    for s in signs {
        let Ok(tl) = compile_sign(s, avatar, &body, &limits) else {
            continue;
        };
        compiled += 1;
        let m = frame_measures(&tl, avatar, &body);
        let file = || s.file.file_name().unwrap().to_string_lossy().into_owned();
        for (v, over, list) in [
            (m.elbow_jump, ELBOW_JUMP, &mut jumpy),
            (m.upper_in, UPPER_ARM_IN, &mut upper),
            (m.snap, WRIST_SNAP, &mut snappy),
            (m.swing, RISE_SWING, &mut swinging),
            (m.flip, HAND_FLIP, &mut flipping),
        ] {
            if v > over {
                list.push((v, file()));
            }
        }
        if sanity {
            if let Err(e) = pose_sanity(&tl, avatar, &body, &limits) {
                insane.push(format!(
                    "{}: {e}",
                    s.file.file_name().unwrap().to_string_lossy()
                ));
            }
        }
        for (d, gap, p, two, line, again) in contact_errors(&tl, avatar, &body) {
            // A repetition's return to a touch makes it again: measured apart (the
            // written contacts are the figure).
            if let Some(written) = again {
                if (d - written).abs() > 0.01 && std::env::var_os("REALISER_ALL").is_some() {
                    eprintln!(
                        "  again {:.1} cm (written {:.1} cm): {}",
                        d * 100.0,
                        written * 100.0,
                        s.file.display()
                    );
                }
                touch_again.push(d);
                again_off.push((d - written).abs());
                continue;
            }
            if p == notation::target::Proximity::Touch {
                let file = s.file.file_name().unwrap().to_string_lossy();
                let kind = if two { "two hands" } else { "body" };
                worst.push((d, format!("{file}\tline {line}\t{kind}")));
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
    let sanity_said = if sanity {
        format!("{} signs fail pose sanity", insane.len())
    } else {
        "pose sanity not checked".to_string()
    };
    let n_again = touch_again.len();
    let again_med = percentile(&mut touch_again, 0.5);
    let again_p95 = percentile(&mut touch_again, 0.95);
    let off_p95 = percentile(&mut again_off, 0.95);
    eprintln!("{name}: {compiled} signs; {n_touch} touch contacts: median {:.2} cm, p95 {:.2} cm; {n_again} made again by repetitions: median {:.2} cm, p95 {:.2} cm (off the written ones' by p95 {:.2} cm); close gap error median {:.3} arm lengths; {sanity_said}", med * 100.0, p95 * 100.0, again_med * 100.0, again_p95 * 100.0, off_p95 * 100.0, close_med);
    jumpy.sort_by(|a, b| b.0.total_cmp(&a.0));
    eprintln!(
        "{name}: {} signs with an elbow jump over {:.0} cm between frames at 30 fps{}",
        jumpy.len(),
        ELBOW_JUMP * 100.0,
        jumpy
            .iter()
            .take(if std::env::var_os("REALISER_ALL").is_some() {
                usize::MAX
            } else {
                8
            })
            .map(|(j, f)| format!(" {f} {:.1}", j * 100.0))
            .collect::<String>()
    );
    upper.sort_by(|a, b| b.0.total_cmp(&a.0));
    eprintln!(
        "{name}: {} signs with an upper arm over {:.0} cm in the body{}",
        upper.len(),
        UPPER_ARM_IN * 100.0,
        upper
            .iter()
            .take(8)
            .map(|(d, f)| format!(" {f} {:.1}", d * 100.0))
            .collect::<String>()
    );
    for (what, list, bound, unit) in [
        ("a wrist snap", &mut snappy, bounds.snappy, 100.0),
        (
            "a swing out on the way up",
            &mut swinging,
            bounds.swinging,
            100.0,
        ),
        (
            "a hand flipping over 90° in a frame (degrees)",
            &mut flipping,
            bounds.flipping,
            180.0 / std::f32::consts::PI,
        ),
    ] {
        if bound.is_some() {
            list.sort_by(|a, b| b.0.total_cmp(&a.0));
            eprintln!(
                "{name}: {} signs with {what}:{}",
                list.len(),
                list.iter()
                    .take(if std::env::var_os("REALISER_ALL").is_some() {
                        list.len()
                    } else {
                        8
                    })
                    .map(|(d, n)| format!(" {n} {:.1}", d * unit))
                    .collect::<String>()
            );
        }
    }
    let shown = if std::env::var_os("REALISER_ALL").is_some() {
        insane.len()
    } else {
        15
    };
    for e in insane.iter().take(shown) {
        eprintln!("  {e}");
    }
    worst.sort_by(|a, b| b.0.total_cmp(&a.0));
    // REALISER_DUMP=FILE: every touch contact's error and sign, worst first, in FILE.NAME
    // (the avatar's name, letters and digits only) for each avatar.
    if let Some(p) = std::env::var_os("REALISER_DUMP") {
        let text: String = worst
            .iter()
            .map(|(d, f)| format!("{:.2}\t{f}\n", d * 100.0))
            .collect();
        let tag: String = name.chars().filter(|c| c.is_ascii_alphanumeric()).collect();
        let mut p = p;
        p.push(format!(".{tag}"));
        std::fs::write(p, text).unwrap();
    }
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
    // (The contacts made again to the issue's own targets: they land where the written
    // ones did, so what misses there misses again.)
    assert!(n_again > 100, "{name}: only {n_again} contacts made again");
    assert!(
        again_med <= TARGET.median && again_p95 <= bounds.again_p95,
        "{name}: contacts made again by repetitions: median {:.2} cm, p95 {:.2} cm",
        again_med * 100.0,
        again_p95 * 100.0
    );
    assert!(
        close_med < bounds.close,
        "{name}: close gaps off by {close_med} arm lengths (median)"
    );
    for (most, count, what) in [
        (bounds.jumpy, jumpy.len(), "have an elbow jump"),
        (bounds.upper, upper.len(), "have an upper arm in the body"),
        (bounds.snappy, snappy.len(), "have a wrist snap"),
        (
            bounds.swinging,
            swinging.len(),
            "swing a hand out on the way up",
        ),
        (
            bounds.flipping,
            flipping.len(),
            "flip a hand over 90° in a frame",
        ),
        (bounds.insane, insane.len(), "fail pose sanity"),
    ] {
        if let Some(most) = most {
            assert!(
                count <= most,
                "{name}: {count} signs {what} (at most {most} allowed)"
            );
        }
    }
}

#[test]
#[ignore = "open: 4 signs have an elbow jump, 7 an upper arm in the body, 117 a wrist snap, 16 a swing out on the way up and 7 a hand flipping in a frame (our targets 0); the issue's contacts and pose sanity reach theirs (p95 0.56 cm, the contacts made again 1.45 cm; no sign fails)"]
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

/// Contacts on avatars of other proportions (§5.1.2 of the thesis: a sign made on one
/// avatar misses its contacts on another): JinLOA4 (X3D, a cartoon figure with a short
/// neck and large head), the H-Anim 1.1 dork figure (VRML), and a VRM bone rig brought to
/// the neutral pose on load; and pose sanity on JinLOA4 and the VRM rig
/// ([`JIN_INSANE`], [`VRM_INSANE`]).  Floors at today's figures; the targets are the default
/// avatar's (median ≤ 0.5 cm, p95 ≤ 2 cm).
/// Signs failing pose sanity on JinLOA4 today (5: mostly a fingertip 5–15 mm past the
/// touch allowance beside the touching part; 10 before a roll could go the long way round,
/// when APPELMOES's and VUURTOREN's wrists twisted from one bound to the other between two
/// keys) and on the VRM rig (12; 14 before the way to a touch turned the hand into its
/// contact's turn): guards while the default avatar's target (0) is open
/// there.
const JIN_INSANE: usize = 6;
const VRM_INSANE: usize = 13;
/// The same on dork (112; 116 since its arms are brought down on load and its hands reach
/// the face: mostly a finger 0.1–2.5 cm in the body at a touch; 63 before, when they fell
/// short), and its upper arms in the body (14; 83 before).
const DORK_INSANE: usize = 125;
const DORK_UPPER: usize = 17;

#[test]
fn contacts_on_other_avatars_do_not_regress() {
    let Some(files) = ngt_files() else { return };
    let Some(data) = testdata("other avatars") else {
        return;
    };
    let (signs, _) = parse_all(&files);
    for (path, bounds) in [
        (
            "avatars/x3d/jin/JinLOA4.x3d",
            Bounds {
                median: 0.005,
                p95: JIN_P95,
                again_p95: AGAIN_P95,
                insane: Some(JIN_INSANE),
                close: 0.05,
                jumpy: None,
                upper: Some(JIN_UPPER),
                snappy: None,
                swinging: None,
                flipping: None,
            },
        ),
        (
            "avatars/vrml/freewrl_hanim/dork-proto.wrl",
            Bounds {
                median: 0.005,
                p95: DORK_P95,
                again_p95: AGAIN_P95,
                insane: Some(DORK_INSANE),
                close: 0.05,
                jumpy: None,
                upper: Some(DORK_UPPER),
                snappy: None,
                swinging: None,
                flipping: None,
            },
        ),
        (
            "avatars/gltf/vrm_spec_samples/VRMC_materials_mtoon_UV_Animation_Test.vrm",
            Bounds {
                median: 0.005,
                p95: VRM_P95,
                again_p95: AGAIN_P95,
                insane: Some(VRM_INSANE),
                close: 0.05,
                jumpy: None,
                upper: Some(VRM_UPPER),
                snappy: None,
                swinging: None,
                flipping: None,
            },
        ),
    ] {
        let a = load(&data.join(path));
        realise_on(&a, path, &signs, &bounds);
    }
}

/// Today: JinLOA4 median 0.01 cm, p95 0.74 cm (the target; 11.7 cm before its head
/// was fitted: its face sites lay in its neck); the VRM rig median 0.01 cm, p95 1.42 cm
/// (the target too; the sample has no body mesh, so its sites are estimates); dork
/// median 0.00 cm, p95 1.55 cm (the target since its arms, held 20° out with the
/// elbows bent sideways, are brought down on load: 0.18 / 7.2 cm before, its elbows'
/// flexion held by their sideways limits a hand's length from the face).  With the arms
/// scaled to 0.8× and 1.2× (`avatar::proportions::with_arms_scaled`), on each avatar.
/// Today (p95 at ×0.8 / ×1.2): default 0.49 / 0.76 cm, JinLOA4 0.54 / 0.88 cm, VRM 1.14 /
/// 1.72 cm, dork 1.60 / 1.86 cm (3.1 / 9.8 cm before; 1.85 / 2.03 cm before a touch far
/// off its contact was solved again at other elbow swivels; medians ≤ 0.02 cm).  The
/// floors below are the default avatar's and JinLOA4's figures and, for dork and the VRM
/// rig, the target itself; long arms overshoot contacts near the body most (the
/// elbow cannot fold far enough and the body pushes the hand out).
#[test]
fn contacts_with_the_arms_scaled_do_not_regress() {
    let Some(files) = ngt_files() else { return };
    let Some(data) = testdata("other avatars") else {
        return;
    };
    let (signs, _) = parse_all(&files);
    let avatars =
        [
            (
                "default avatar".to_string(),
                avatar::default_avatar::default_avatar(),
                (0.005, SCALED_DEFAULT_P95, 0.05),
            ),
            (
                "JinLOA4".to_string(),
                load(&data.join("avatars/x3d/jin/JinLOA4.x3d")),
                (0.005, SCALED_JIN_P95, 0.05),
            ),
            (
                "dork".to_string(),
                load(&data.join("avatars/vrml/freewrl_hanim/dork-proto.wrl")),
                (0.005, SCALED_DORK_P95, 0.05),
            ),
            (
                "VRM".to_string(),
                load(&data.join(
                    "avatars/gltf/vrm_spec_samples/VRMC_materials_mtoon_UV_Animation_Test.vrm",
                )),
                (0.005, SCALED_VRM_P95, 0.05),
            ),
        ];
    for (name, a, (median, p95, close)) in &avatars {
        for k in [0.8f32, 1.2] {
            let scaled = avatar::proportions::with_arms_scaled(a, k);
            realise_on(
                &scaled,
                &format!("{name}, arms ×{k}"),
                &signs,
                &Bounds {
                    median: *median,
                    p95: *p95,
                    again_p95: AGAIN_P95,
                    insane: None,
                    close: *close,
                    jumpy: None,
                    upper: None,
                    snappy: None,
                    swinging: None,
                    flipping: None,
                },
            );
        }
    }
}

/// Contacts made again by repetitions' returns on the other avatars and with the arms
/// scaled: p95 1.34–2.60 cm today (the VRM rig's arms ×1.2 the most), a guard; the default
/// avatar's (1.45 cm) is held to the target.
const AGAIN_P95: f32 = 0.027;

const SCALED_DEFAULT_P95: f32 = 0.009;
const SCALED_JIN_P95: f32 = 0.0095;
const SCALED_DORK_P95: f32 = 0.02;
const SCALED_VRM_P95: f32 = 0.02;

const JIN_P95: f32 = 0.008;
/// The target itself (1.49 cm today).
const DORK_P95: f32 = 0.02;
/// The target itself (1.40 cm today).
const VRM_P95: f32 = 0.02;

fn load(p: &Path) -> avatar::Avatar {
    avatar::load_path(p, avatar::Limits::default())
        .map_err(|_| ())
        .unwrap()
        .0
}

/// Angle between two directions, degrees.
fn angle_deg(a: hanim::Vec3, b: hanim::Vec3) -> f32 {
    a.normalize_or_zero()
        .dot(b.normalize_or_zero())
        .clamp(-1.0, 1.0)
        .acos()
        .to_degrees()
}

/// Whether a joint's rotation is at (or within a hair of) its limit: turned 2 % further
/// it would be clamped.
fn at_limit(limits: &LimitTable, sk: &hanim::Skeleton, j: usize, q: hanim::Quat) -> bool {
    let Some(l) = sk.joint_ids()[j].and_then(|id| limits.get(id)) else {
        return false;
    };
    let (axis, angle) = q.to_axis_angle();
    let further = hanim::Quat::from_axis_angle(axis, angle * 1.02 + 0.005);
    l.clamp(further).is_some()
}

/// Orientation at each hold: the finger axis (wrist toward the fingers) against the
/// written extended-finger direction, the palm normal against the written palm
/// orientation (made perpendicular to the finger direction, as a hand can only take it),
/// both in the body's frame.  Holds where the elbow or wrist is at a joint limit are
/// counted and reported separately.
#[test]
fn orientations_at_the_holds_follow_the_notation() {
    let Some(files) = ngt_files() else { return };
    let (signs, _) = parse_all(&files);
    let a = avatar::default_avatar::default_avatar();
    let body = avatar::body::body(&a);
    let limits = LimitTable::anatomical();
    let sk = &a.skeleton;
    let (mut finger, mut palm) = (Vec::new(), Vec::new());
    let mut clamped = 0usize;
    let mut turned = 0usize;
    let mut pose = sk.neutral_pose();
    let mut world = vec![Affine3A::IDENTITY; sk.len()];
    for s in &signs {
        let Ok(tl) = compile_sign(s, &a, &body, &limits) else {
            continue;
        };
        let report = tl.goal_report();
        for o in &report.orientations {
            // A hand touching the body or the other hand then may be turned about the part
            // in contact to keep it out of the body: counted apart.
            let contact = report.contacts.iter().any(|c| {
                c.proximity == notation::target::Proximity::Touch && (c.time - o.time).abs() < 1e-3
            });
            pose.reset();
            tl.sample(f64::from(o.time), &mut pose);
            sk.world_transforms(&pose, &mut world);
            let h = body.hand(o.hand);
            let torso = hanim::Quat::from_mat3a(&world[body.torso_joint].matrix3).normalize();
            let to_body =
                |d: hanim::Vec3| torso.inverse() * body.posed_dir(&world, h.chain.wrist, d);
            let f = to_body(h.frame.finger);
            let p = to_body(h.frame.palm);
            let want_f = o.finger.normalize_or_zero();
            let want_p = (o.palm - want_f * o.palm.dot(want_f)).normalize_or_zero();
            if want_f == hanim::Vec3::ZERO || want_p == hanim::Vec3::ZERO {
                continue;
            }
            let (ef, ep) = (angle_deg(f, want_f), angle_deg(p, want_p));
            let limited = [h.chain.elbow, h.chain.wrist]
                .iter()
                .any(|&j| at_limit(&limits, sk, j, pose.rotations[j]));
            if limited && (ef > 15.0 || ep > 20.0) {
                clamped += 1;
                continue;
            }
            if contact && (ef > 15.0 || ep > 20.0) {
                turned += 1;
                if std::env::var_os("REALISER_TURNED").is_some() {
                    eprintln!(
                        "  turned {}: t={:.2} {:?} finger {ef:.0}° palm {ep:.0}°",
                        s.file.file_name().unwrap().to_string_lossy(),
                        o.time,
                        o.hand
                    );
                }
                continue;
            }
            if std::env::var_os("REALISER_ALL").is_some() && (ef > 25.0 || ep > 30.0) {
                eprintln!("  {}: t={:.2} {:?} finger {ef:.0}° palm {ep:.0}° want f {want_f} p {want_p} got f {f} p {p}", s.file.file_name().unwrap().to_string_lossy(), o.time, o.hand);
            }
            finger.push(ef);
            palm.push(ep);
        }
    }
    let n = finger.len();
    let (fm, f95) = (percentile(&mut finger, 0.5), percentile(&mut finger, 0.95));
    let (pm, p95) = (percentile(&mut palm, 0.5), percentile(&mut palm, 0.95));
    eprintln!("orientations: {n} holds; finger axis median {fm:.1}°, p95 {f95:.1}°; palm median {pm:.1}°, p95 {p95:.1}°; {clamped} holds at a joint limit and {turned} turned at a touch (not counted)");
    assert!(n > 1500, "only {n} holds");
    assert!(
        fm <= 10.0 && f95 <= 15.0,
        "finger axis median {fm:.1}°, p95 {f95:.1}°"
    );
    assert!(
        pm <= 15.0 && p95 <= 20.0,
        "palm median {pm:.1}°, p95 {p95:.1}°"
    );
}

/// A wrist's path in the body's frame over `[t0, t1]`, 60 samples a second.
fn wrist_path(
    tl: &Timeline,
    a: &avatar::Avatar,
    body: &Body,
    side: hanim::BodySide,
    t0: f32,
    t1: f32,
) -> Vec<hanim::Vec3> {
    joint_path(tl, a, body, body.hand(side).chain.wrist, t0, t1)
}

/// The outermost joint of `side`'s middle finger (the wrist on a hand without one): a
/// hand's turns show in its path, which the wrist's does not.
fn middle_tip(body: &Body, side: hanim::BodySide) -> usize {
    let h = body.hand(side);
    h.digits[2].joints.last().copied().unwrap_or(h.chain.wrist)
}

/// Whether a sign's hand constellation brings two named parts of the hands together (the
/// right palm to the left fingertip): such a pair is placed as the parts meet, not as
/// mirror images.
fn hands_meet_unlike(text: &str) -> bool {
    text.match_indices("<handconstellation").any(|(i, _)| {
        let rest = &text[i..];
        let open = rest.find('>').map_or(rest.len(), |k| k + 1);
        rest[open..].trim_start().starts_with("<location_hand")
    })
}

/// `joint`'s positions in the torso's frame at 60 samples a second from `t0` to `t1`.
fn joint_path(
    tl: &Timeline,
    a: &avatar::Avatar,
    body: &Body,
    joint: usize,
    t0: f32,
    t1: f32,
) -> Vec<hanim::Vec3> {
    let sk = &a.skeleton;
    let mut pose = sk.neutral_pose();
    let mut world = vec![Affine3A::IDENTITY; sk.len()];
    let n = (((t1 - t0) * 60.0).ceil() as usize).max(2);
    (0..=n)
        .map(|k| {
            let t = t0 + (t1 - t0) * k as f32 / n as f32;
            pose.reset();
            tl.sample(f64::from(t), &mut pose);
            sk.world_transforms(&pose, &mut world);
            let torso = &world[body.torso_joint];
            let w = hanim::Vec3::from(world[joint].translation);
            torso.inverse().transform_point3(w)
        })
        .collect()
}

/// The written way of a move made by the hand as it is at `t0`, carried along `chord`
/// (torso axes): how deep the hand's deepest point would go into the body on it
/// (metres), and how far the wrist's end would be from the shoulder, in arm lengths.
fn written_way(
    tl: &Timeline,
    a: &avatar::Avatar,
    body: &Body,
    side: hanim::BodySide,
    t0: f32,
    chord: hanim::Vec3,
) -> (f32, f32) {
    let sk = &a.skeleton;
    let mut pose = sk.neutral_pose();
    let mut world = vec![Affine3A::IDENTITY; sk.len()];
    tl.sample(f64::from(t0), &mut pose);
    sk.world_transforms(&pose, &mut world);
    let hand = body.hand(side);
    let along = world[body.torso_joint].transform_vector3(chord);
    let points: Vec<hanim::Vec3> = hand
        .collision_points()
        .iter()
        .map(|&(j, p)| body.posed(&world, j, p))
        .collect();
    let mut deepest = 0.0f32;
    for k in 0..=10 {
        let off = along * (k as f32 / 10.0);
        for p in &points {
            deepest = deepest.max(body.penetration(&world, *p + off));
        }
    }
    let wrist = hanim::Vec3::from(world[hand.chain.wrist].translation) + along;
    let shoulder = hanim::Vec3::from(world[hand.chain.shoulder].translation);
    (
        deepest,
        (wrist - shoulder).length() / body.measures.arm_length,
    )
}

/// How far the hand turns (degrees, in the torso's frame) from `t0` to `t1`.
fn hand_turn(
    tl: &Timeline,
    a: &avatar::Avatar,
    body: &Body,
    side: hanim::BodySide,
    t0: f32,
    t1: f32,
) -> f32 {
    let sk = &a.skeleton;
    let mut pose = sk.neutral_pose();
    let mut world = vec![Affine3A::IDENTITY; sk.len()];
    let mut at = |t: f32| {
        pose.reset();
        tl.sample(f64::from(t), &mut pose);
        sk.world_transforms(&pose, &mut world);
        let torso = world[body.torso_joint].to_scale_rotation_translation().1;
        let w = world[body.hand(side).chain.wrist]
            .to_scale_rotation_translation()
            .1;
        (torso.inverse() * w).normalize()
    };
    let (q0, q1) = (at(t0), at(t1));
    q0.angle_between(q1).to_degrees()
}

/// Movement sizes (straight moves against the chord the notation writes, the moves a hand
/// makes over the same time added up; circle radii against the documented fractions of
/// the arm), repetition counts, and mirrored paths of lr-symmetric signs.
#[test]
fn movements_have_their_sizes_repetitions_and_symmetry() {
    let Some(files) = ngt_files() else { return };
    let (signs, _) = parse_all(&files);
    let a = avatar::default_avatar::default_avatar();
    let body = avatar::body::body(&a);
    let limits = LimitTable::anatomical();
    let (mut straight, mut circle) = (Vec::new(), Vec::new());
    // Straight moves outside ±20 %, by what their written way meets: the body (its hand
    // carried along the chord from where the move starts would go 1 cm or more into it),
    // the arm's reach (the wrist's end 0.95 of the arm from the shoulder or farther),
    // another movement of the hand over part of the same time (neither within the
    // other's window), a turn of the hand over
    // the move (more than 15°), none of these.
    let mut missed = [0usize; 5];
    let (mut reps_ok, mut reps_bad) = (0usize, Vec::new());
    let mut mirror = Vec::new();
    // Out-of-phase circles of lr-symmetric signs: how far each hand's circle is from the
    // mirror image of the other's (metres), and the sign.
    let mut phased: Vec<(f32, String)> = Vec::new();
    for s in &signs {
        let Ok(tl) = compile_sign(s, &a, &body, &limits) else {
            continue;
        };
        let report = tl.goal_report();
        for p in &report.paths {
            let path = wrist_path(&tl, &a, &body, p.hand, p.start, p.end);
            match p.kind {
                "straight" => {
                    // Moves of one hand over the same window add up (a diagonal written
                    // as two directions, a straight move under a circle): the hand does
                    // their sum, measured once for the first of them.  So do the moves
                    // made within the window (BOS's hand moving right while it goes down
                    // and up five times: it ends down and right), which are then not
                    // measured on their own (part of the longer move is made over each).
                    let window = |q: &&animator::resolve::PathCheck| {
                        q.hand == p.hand
                            && (q.start - p.start).abs() < 1e-4
                            && (q.end - p.end).abs() < 1e-4
                    };
                    let within = |q: &&animator::resolve::PathCheck| {
                        q.hand == p.hand && q.start >= p.start - 1e-4 && q.end <= p.end + 1e-4
                    };
                    let inside_another = report.paths.iter().any(|q| {
                        q.hand == p.hand
                            && q.start <= p.start + 1e-4
                            && q.end >= p.end - 1e-4
                            && !window(&q)
                    });
                    let first = report
                        .paths
                        .iter()
                        .find(|q| window(q) && q.kind == "straight");
                    if inside_another || !first.is_some_and(|q| std::ptr::eq(q, p)) {
                        continue;
                    }
                    let together: Vec<_> = report.paths.iter().filter(within).collect();
                    let want: hanim::Vec3 = together.iter().map(|q| q.chord).sum();
                    if want.length() < 0.25 * p.size {
                        continue;
                    }
                    let got = (*path.last().unwrap() - path[0]).length();
                    let ratio = got / want.length();
                    straight.push(ratio);
                    if (ratio - 1.0).abs() > 0.2 {
                        let (depth, reach) = written_way(&tl, &a, &body, p.hand, p.start, want);
                        let overlap = report
                            .paths
                            .iter()
                            .filter(|q| {
                                q.hand == p.hand
                                    && q.start < p.end - 1e-4
                                    && q.end > p.start + 1e-4
                                    && !within(q)
                            })
                            .count();
                        let turn = hand_turn(&tl, &a, &body, p.hand, p.start, p.end);
                        let cause = if depth >= 0.01 {
                            0
                        } else if reach >= 0.95 {
                            1
                        } else if overlap > 0 {
                            2
                        } else if turn > 15.0 {
                            3
                        } else {
                            4
                        };
                        missed[cause] += 1;
                        if std::env::var_os("REALISER_ALL").is_none() {
                            continue;
                        }
                        eprintln!(
                            "  straight {ratio:.2}: depth {:.1} reach {reach:.2} overlap {overlap} turn {turn:.0} {} {:.2} {:?} chord {:.1} cm ({} together) line {}",
                            depth * 100.0,
                            s.file.file_name().unwrap().to_string_lossy(),
                            p.start,
                            p.hand,
                            want.length() * 100.0,
                            together.len(),
                            p.span.line,
                        );
                    }
                }
                "circle" => {
                    // Less the straight moves made over the same time, as written (a
                    // circle made moving forward is a helix: KONINGIN's, measured with its
                    // move out, were 1.3 of their radius).
                    let n = path.len() - 1;
                    let path: Vec<hanim::Vec3> = path
                        .iter()
                        .enumerate()
                        .map(|(k, &w)| {
                            let t = p.start + (p.end - p.start) * k as f32 / n as f32;
                            let along: hanim::Vec3 = report
                                .paths
                                .iter()
                                .filter(|q| {
                                    q.kind == "straight"
                                        && q.hand == p.hand
                                        && q.start < p.end - 1e-4
                                        && q.end > p.start + 1e-4
                                })
                                .map(|q| {
                                    let f = ((t - q.start) / (q.end - q.start)).clamp(0.0, 1.0);
                                    q.chord * animator::resolve::path::progress(f, q.halt)
                                })
                                .sum();
                            w - along
                        })
                        .collect();
                    let c = path.iter().copied().sum::<hanim::Vec3>() / path.len() as f32;
                    let r = path.iter().map(|q| (*q - c).length()).sum::<f32>() / path.len() as f32;
                    circle.push(r / p.size);
                    if std::env::var_os("REALISER_ALL").is_some() && (r / p.size - 1.0).abs() > 0.25
                    {
                        eprintln!(
                            "  circle {:.2}: {} {:.2}",
                            r / p.size,
                            s.file.display(),
                            p.start
                        );
                    }
                }
                _ => {}
            }
        }
        // Repetitions: a sign whose rpt_motion holds a single movement.
        let text = std::fs::read_to_string(&s.file).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        for (i, l) in lines.iter().enumerate() {
            let want = if l.contains("<rpt_motion repetition=\"fromstart\">") {
                2
            } else if l.contains("<rpt_motion repetition=\"fromstart_several\">") {
                3
            } else {
                continue;
            };
            let (Some(inner), Some(close)) = (lines.get(i + 1), lines.get(i + 2)) else {
                continue;
            };
            let single = (inner.contains("<directedmotion") || inner.contains("<circularmotion"))
                && inner.trim_end().ends_with("/>")
                && close.contains("</rpt_motion>");
            if !single {
                continue;
            }
            let line = (i + 2) as u32;
            // Either hand's executions (a split motion's second part is the other hand's;
            // two hands moving together start each execution at the same time).
            let mut starts: Vec<f32> = report
                .paths
                .iter()
                .filter(|p| p.span.line == line)
                .map(|p| p.start)
                .collect();
            starts.sort_by(f32::total_cmp);
            starts.dedup_by(|x, y| (*x - *y).abs() < 1e-4);
            if starts.len() == want {
                reps_ok += 1;
            } else {
                reps_bad.push(format!(
                    "{}: {} executions of line {line}, not {want}",
                    s.file.file_name().unwrap().to_string_lossy(),
                    starts.len()
                ));
            }
        }
        // Out of phase: each circle of the right hand and the left hand's made with it
        // are one circle mirrored, the hands half a turn apart on it: every point of the
        // one is near the other's mirrored path (RMS, both ways).
        if text.contains("lr_symm=\"true\"")
            && text.contains("outofphase=\"true\"")
            && text.matches("<sign_manual").count() == 1
            && !text.contains("split_")
            && !text.contains("nondominant")
            && !hands_meet_unlike(&text)
        {
            let paths = &tl.goal_report().paths;
            let mut worst = None::<f32>;
            for p in paths
                .iter()
                .filter(|p| p.kind == "circle" && p.hand == hanim::BodySide::Right)
            {
                let Some(q) = paths.iter().find(|q| {
                    q.kind == "circle"
                        && q.hand == hanim::BodySide::Left
                        && (q.start - p.start).abs() < 1e-4
                }) else {
                    continue;
                };
                let wrist = |side| body.hand(side).chain.wrist;
                let r = joint_path(
                    &tl,
                    &a,
                    &body,
                    wrist(hanim::BodySide::Right),
                    p.start,
                    p.end,
                );
                let l = joint_path(&tl, &a, &body, wrist(hanim::BodySide::Left), q.start, q.end);
                let mirror_of = |v: hanim::Vec3| hanim::Vec3::new(-v.x, v.y, v.z);
                let one_way = |from: &[hanim::Vec3], to: &[hanim::Vec3]| {
                    let ms = from
                        .iter()
                        .map(|&v| {
                            to.iter()
                                .map(|&w| (mirror_of(v) - w).length_squared())
                                .fold(f32::INFINITY, f32::min)
                        })
                        .sum::<f32>()
                        / from.len() as f32;
                    ms.sqrt()
                };
                let d = one_way(&r, &l).max(one_way(&l, &r));
                worst = Some(worst.map_or(d, |w| w.max(d)));
            }
            if let Some(d) = worst {
                phased.push((
                    d,
                    s.file.file_name().unwrap().to_string_lossy().into_owned(),
                ));
            }
        }
        // lr symmetry: both hands moving, in phase, not split.
        if text.contains("lr_symm=\"true\"")
            && text.matches("<sign_manual").count() == 1
            && !text.contains("outofphase")
            && !text.contains("split_")
            && !text.contains("<handconstellation")
            && !text.contains("nondominant")
        {
            let d = tl.duration() as f32;
            // The wrists' paths, and the middle fingers' (the hands' turns: a symmetric
            // nodding made the right wrist flex while the left one extended).
            let rms = |joint: &dyn Fn(hanim::BodySide) -> usize| {
                let r = joint_path(&tl, &a, &body, joint(hanim::BodySide::Right), 0.0, d);
                let l = joint_path(&tl, &a, &body, joint(hanim::BodySide::Left), 0.0, d);
                let ms = r
                    .iter()
                    .zip(&l)
                    .map(|(p, q)| (hanim::Vec3::new(-p.x, p.y, p.z) - *q).length_squared())
                    .sum::<f32>()
                    / r.len() as f32;
                ms.sqrt()
            };
            mirror.push((
                rms(&|side| body.hand(side).chain.wrist).max(rms(&|side| middle_tip(&body, side))),
                s.file.file_name().unwrap().to_string_lossy().into_owned(),
            ));
        }
    }
    let within = |v: &[f32], tol: f32| {
        v.iter().filter(|x| (**x - 1.0).abs() <= tol).count() as f32 / v.len().max(1) as f32
    };
    let (s20, c25) = (within(&straight, 0.2), within(&circle, 0.25));
    let sm = percentile(&mut straight.clone(), 0.5);
    let cm = percentile(&mut circle.clone(), 0.5);
    mirror.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mirrored = mirror.iter().filter(|m| m.0 <= 0.01).count();
    eprintln!(
        "movements: {} straight (median {sm:.2} of the written length, {:.1} % within ±20 %); {} circles (median radius {cm:.2}, {:.1} % within ±25 %); repetitions {reps_ok} right, {} wrong; lr-symmetric {} of {} within 1 cm RMS (wrists and middle fingers)",
        straight.len(),
        s20 * 100.0,
        circle.len(),
        c25 * 100.0,
        reps_bad.len(),
        mirrored,
        mirror.len()
    );
    eprintln!(
        "  straight moves outside ±20 %: {} where the written way goes into the body, {} out of reach, {} under another movement, {} with the hand turning, {} other",
        missed[0], missed[1], missed[2], missed[3], missed[4]
    );
    for r in reps_bad.iter().take(5) {
        eprintln!("  {r}");
    }
    // The worst five; with REALISER_ALL every one over 1 cm.
    let shown = if std::env::var_os("REALISER_ALL").is_some() {
        mirror.len()
    } else {
        5
    };
    for (d, f) in mirror.iter().take(shown).filter(|m| m.0 > 0.01) {
        eprintln!("  mirror {:.1} cm: {f}", d * 100.0);
    }
    phased.sort_by(|a, b| b.0.total_cmp(&a.0));
    let phased_ok = phased.iter().filter(|m| m.0 <= 0.01).count();
    eprintln!(
        "out-of-phase circles: {phased_ok} of {} lr-symmetric signs mirrored within 1 cm RMS",
        phased.len()
    );
    for (d, f) in phased.iter().take(shown).filter(|m| m.0 > 0.01) {
        eprintln!("  out of phase {:.1} cm: {f}", d * 100.0);
    }
    assert!(straight.len() > 500 && circle.len() > 100);
    // Today's figures as the floor (the issue asks for every movement within its
    // tolerance; the rest are moves the body or a joint limit cut short or a turn of the
    // hand lengthened at the wrist: docs/sigml.md).
    // (93.2 % since a repetition's return within a longer movement keeps that movement
    // going, and a hand that touched the other one no longer rides along with the other
    // hand's own movement: 92.2 % before, with parallel moves measured one by one.)
    // (94.5 % since a location held near the body leaves room for the movements made
    // there: VERKIEZING's hands, close to the shoulders, moved in and out by 5 mm of
    // 6.5 cm.)
    // (95.5 % since a touch's corrections are carried over the movements made from it:
    // ONGEHOORZAAM's fingers, held out of the cheek by a turn about the nail, moved out
    // and in by 2 cm of 6.5, every move in planned back into the face.)
    // (96.5 % since a close place's corrections are carried over its movements too, and
    // the moves made within a longer one's window are counted with it: TEST's hands,
    // close together at the chest, moved up 4.3 cm of 6.5.)
    // (97.0 % since a repetition's return to a touch or close place goes back to where the
    // place held the hand, with its corrections.)
    assert!(
        s20 >= 0.965,
        "straight moves within ±20 %: {:.1} %",
        s20 * 100.0
    );
    // (91.4 % since the torso's way out is the shortest one, not straight out from its
    // axis: a circle made against the chest is flattened there, GEDULD's to 0.66 of its
    // radius, where the hand used to be pushed out sideways across the chest.)
    // (95.0 % since a circle made at the body with no start written passes in front of
    // it instead of through it.)
    // (95.9 % since a close place's corrections are carried: ZORGEN's circles at the
    // shoulders, 0.74 of their radius.)
    // (98.5 % since a repetition's return goes back to where the place held the hand:
    // GEDULD's repeated circles, made 3 cm below and in front of where its fist had
    // touched the shoulder, 0.72 of their radius.)
    // (99.1 % since a circle is measured less the straight moves made over its time.)
    assert!(c25 >= 0.99, "circles within ±25 %: {:.1} %", c25 * 100.0);
    // Every repetition has its executions (the target).
    assert!(reps_ok > 200 && reps_bad.is_empty(), "{reps_bad:?}");
    // Out-of-phase circles on one mirrored circle each (18 of 19 today, none before the
    // hand ahead started its circle half a turn along it, 17 before a straight move made
    // with a circle stopped being reversed for the phase: GROEIEN's left hand moved down as
    // its right one moved up; VERKLEDEN's touching right hand is held 1.5 cm out by its
    // touch as the left one passes its shoulder free).
    assert!(
        phased.len() > 15 && phased_ok >= 18,
        "{phased_ok} of {} out-of-phase circles mirrored within 1 cm",
        phased.len()
    );
    // Every lr-symmetric sign mirrored (the target; KOPTELEFOON was the last one
    // out, until both hands' returns to rest were planned from one sample).
    assert!(
        mirror.len() > 100 && mirrored == mirror.len(),
        "{} of {} lr-symmetric signs mirrored within 1 cm",
        mirrored,
        mirror.len()
    );
}
