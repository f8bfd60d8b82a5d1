//! A tool for looking at one sign: `SIGN=path cargo test -p gebaar --test realiser_debug -- --nocapture --ignored`.

use animator::LimitTable;
use notation::NotationParser;

mod common;

#[test]
#[ignore]
fn debug_one_sign() {
    let Ok(path) = std::env::var("SIGN") else {
        return;
    };
    let text = std::fs::read_to_string(&path).unwrap();
    let score = notation::sigml::Sigml.parse(&path, &text).unwrap();
    let avatar = match std::env::var("AVATAR") {
        Ok(p) => {
            avatar::load_path(std::path::Path::new(&p), avatar::Limits::default())
                .map_err(|_| ())
                .unwrap()
                .0
        }
        Err(_) => avatar::default_avatar::default_avatar(),
    };
    // ARMS=k: the arms scaled by k, as the corpus test scales them.
    let avatar = match std::env::var("ARMS")
        .ok()
        .and_then(|k| k.parse::<f32>().ok())
    {
        Some(k) => avatar::proportions::with_arms_scaled(&avatar, k),
        None => avatar,
    };
    let body = avatar::body::body(&avatar);
    let limits = LimitTable::anatomical();
    let tl = common::realise(&score, &avatar.skeleton, &body, &limits).unwrap();
    for w in tl.warnings() {
        eprintln!("warning: {}", w.message);
    }
    let mut pose = avatar.skeleton.neutral_pose();
    let mut world = vec![hanim::Affine3A::IDENTITY; avatar.skeleton.len()];
    for c in &tl.goal_report().contacts {
        tl.sample(f64::from(c.time), &mut pose);
        avatar.skeleton.world_transforms(&pose, &mut world);
        let (e, t) = (c.effector_at(&body, &world), c.target_at(&body, &world));
        eprintln!(
            "contact t={:.3} {:?} {:?} gap {:.3} dist {:.4} eff {} tgt {} (effector joint {})",
            c.time,
            c.hand,
            c.proximity,
            c.gap,
            (e - t).length(),
            e,
            t,
            avatar.skeleton.name(c.effector[0].0)
        );
        // DT=seconds: the distance that far either side of the contact time too.
        if let Some(dt) = std::env::var("DT").ok().and_then(|s| s.parse::<f64>().ok()) {
            for k in [-3.0, -2.0, -1.0, 1.0, 2.0] {
                let t = f64::from(c.time) + k * dt;
                tl.sample(t, &mut pose);
                avatar.skeleton.world_transforms(&pose, &mut world);
                eprintln!("    t={t:.4} dist {:.4}", c.distance(&body, &world));
            }
        }
    }
    for o in &tl.goal_report().orientations {
        eprintln!(
            "orient t={:.3} {:?} finger {} palm {}",
            o.time, o.hand, o.finger, o.palm
        );
    }
    if let Ok(j) = std::env::var("JOINT") {
        let ji = avatar.skeleton.find(&j).unwrap();
        let l = limits
            .get(avatar.skeleton.joint_ids()[ji].unwrap())
            .copied();
        for t in tl.frame_times(30.0) {
            tl.sample(t, &mut pose);
            let q = pose.rotations[ji];
            let q = if q.w < 0.0 { -q } else { q };
            let viol = l
                .and_then(|l| l.clamp(q))
                .map(|(_, v)| {
                    format!(
                        "VIOLATION axis {} {:.1} vs {:.1}",
                        v.axis,
                        v.value.to_degrees(),
                        v.bound.to_degrees()
                    )
                })
                .unwrap_or_default();
            eprintln!("{j} t={t:.3} rv {:.1} {viol}", q.to_scaled_axis() * 57.2958);
        }
    }
    // TRACK=joint: its world position at 30 fps.
    if let Ok(j) = std::env::var("TRACK") {
        let ji = avatar.skeleton.find(&j).unwrap();
        for t in tl.frame_times(30.0) {
            tl.sample(t, &mut pose);
            avatar.skeleton.world_transforms(&pose, &mut world);
            eprintln!("{j} t={t:.3} at {:.3}", world[ji].translation);
        }
    }
    // TURN=joint: how far its world rotation turns between frames at 30 fps (degrees).
    if let Ok(j) = std::env::var("TURN") {
        let ji = avatar.skeleton.find(&j).unwrap();
        let mut last: Option<hanim::Quat> = None;
        for t in tl.frame_times(30.0) {
            tl.sample(t, &mut pose);
            avatar.skeleton.world_transforms(&pose, &mut world);
            let q = hanim::Quat::from_mat3a(&world[ji].matrix3).normalize();
            if let Some(p) = last {
                eprintln!(
                    "{j} t={t:.3} turned {:.1}°",
                    q.angle_between(p).to_degrees()
                );
            }
            last = Some(q);
        }
    }
    // POINTS_AT=t: the right hand's collision points' depths at `t` (tenths of millimetres).
    if let Some(t) = std::env::var("POINTS_AT")
        .ok()
        .and_then(|s| s.parse::<f64>().ok())
    {
        tl.sample(t, &mut pose);
        avatar.skeleton.world_transforms(&pose, &mut world);
        let h = &body.hands[0];
        let d: Vec<f32> = h
            .collision_points()
            .iter()
            .map(|&(j, p)| (body.penetration(&world, body.posed(&world, j, p)) * 1e4).round())
            .collect();
        eprintln!(
            "points at {t}: {:?} wrist {:.4}",
            d, world[h.chain.wrist].translation
        );
        if let Ok(k) = std::env::var("POINT").map(|s| s.parse::<usize>().unwrap()) {
            let (j, p) = h.collision_points()[k];
            let pw = body.posed(&world, j, p);
            let vols = body.volumes.posed(&avatar.skeleton, &world);
            eprintln!(
                "point {k} at {pw:.5} depth {:.5} deepest {:?}",
                body.penetration(&world, pw),
                vols.deepest_in([true; 3], pw)
            );
        }
    }
    // ROTS=joint,joint..: those joints' rotations at 600 fps from ROTS_FROM to ROTS_TO.
    if let Ok(names) = std::env::var("ROTS") {
        let from: f64 = std::env::var("ROTS_FROM")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(0.0);
        let to: f64 = std::env::var("ROTS_TO")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(from + 0.05);
        let mut t = from;
        while t <= to {
            tl.sample(t, &mut pose);
            let v: Vec<String> = names
                .split(',')
                .filter_map(|n| avatar.skeleton.find(n))
                .map(|j| {
                    let q = pose.rotations[j];
                    format!("[{:.4} {:.4} {:.4} {:.4}]", q.x, q.y, q.z, q.w)
                })
                .collect();
            eprintln!("rots t={t:.4} {}", v.join(" "));
            t += 1.0 / 1200.0;
        }
    }
    // DEPTH=fps: each frame's deepest hand and forearm point inside the body, per hand.
    if let Some(fps) = std::env::var("DEPTH")
        .ok()
        .map(|s| s.parse::<f32>().unwrap_or(30.0))
    {
        let sk = &avatar.skeleton;
        for t in tl.frame_times(fps) {
            tl.sample(t, &mut pose);
            sk.world_transforms(&pose, &mut world);
            for h in &body.hands {
                let worst = common::hand_and_forearm_points(h, sk)
                    .iter()
                    .enumerate()
                    .map(|(k, &(j, p))| (k, j, body.penetration(&world, body.posed(&world, j, p))))
                    .fold((0, 0, 0.0f32), |a, b| if b.2 > a.2 { b } else { a });
                if worst.2 > 0.0 {
                    eprintln!(
                        "depth t={t:.3} {:?} point {} ({}) {:.4} wrist {:.4}",
                        h.side,
                        worst.0,
                        sk.name(worst.1),
                        worst.2,
                        world[h.chain.wrist].translation
                    );
                }
            }
        }
    }
    for s in tl.schedule().iter().filter(|s| s.joint.is_none()) {
        eprintln!(
            "{:.3}-{:.3} {} {:?} line {}",
            s.start, s.end, s.kind, s.hand, s.span.line
        );
    }
}

/// A corpus file compiled on `avatar`, or `None` when it does not parse or compile (the
/// corpus test counts those).
fn compile_file(
    f: &std::path::Path,
    avatar: &avatar::Avatar,
    body: &hanim::Body,
    limits: &LimitTable,
) -> Option<animator::Timeline> {
    let score = notation::sigml::Sigml
        .parse("x", &std::fs::read_to_string(f).ok()?)
        .ok()?;
    common::realise(&score, &avatar.skeleton, body, limits).ok()
}

/// A digest of the sampled poses of every NGT sign on the default avatar (30 fps), to check
/// that a change meant only to be faster changes no result:
/// `cargo test --release -p gebaar-animator --test realiser_debug -- --ignored digest --nocapture`
/// before and after (`STEP=k` takes every k-th sign).
#[test]
#[ignore]
fn digest_of_the_corpus() {
    use std::hash::Hasher;
    let Some(files) = common::ngt_files() else {
        return;
    };
    let step: usize = std::env::var("STEP")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let avatar = avatar::default_avatar::default_avatar();
    let body = avatar::body::body(&avatar);
    let limits = LimitTable::anatomical();
    let mut all = std::collections::hash_map::DefaultHasher::new();
    let mut n = 0;
    for f in files.iter().step_by(step.max(1)) {
        let Some(tl) = compile_file(f, &avatar, &body, &limits) else {
            continue;
        };
        let mut pose = avatar.skeleton.neutral_pose();
        let frames = (tl.duration() * 30.0).ceil() as usize;
        for k in 0..=frames {
            tl.sample(k as f64 / 30.0, &mut pose);
            for q in &pose.rotations {
                for c in q.to_array() {
                    all.write_u32(c.to_bits());
                }
            }
        }
        n += 1;
    }
    eprintln!("digest of {n} signs: {:016x}", all.finish());
}

/// Every frame of every NGT sign on the default avatar (30 fps) checked as the corpus
/// test's pose sanity checks the body: how many frames have a hand or forearm point
/// deeper than allowed (0.05 cm, 0.5 cm near a touch), in how many signs, and the depth
/// beyond the allowance summed over them; `CENSUS_LIST=1` lists each sign's worst frame
/// and the signs with an elbow far behind.
/// `cargo test --release -p gebaar-animator --test realiser_debug -- --ignored census --nocapture`
#[test]
#[ignore]
fn census_of_body_penetration() {
    let Some(files) = common::ngt_files() else {
        return;
    };
    let avatar = avatar::default_avatar::default_avatar();
    let body = avatar::body::body(&avatar);
    let limits = LimitTable::anatomical();
    let sk = &avatar.skeleton;
    let list = std::env::var_os("CENSUS_LIST").is_some();
    let (mut frames_bad, mut signs_bad, mut excess) = ([0usize; 2], [0usize; 2], [0.0f32; 2]);
    // Frames and signs with an elbow over 10 cm behind its shoulder.
    let (mut behind_frames, mut behind_signs) = (0usize, 0usize);
    // Signs whose hand turns more than 90° (in the world) between two frames: a flip of the
    // forearm's twist or of the wrist.
    let mut flip_signs = 0usize;
    // Frames and signs with an upper arm (the elbow, or halfway or three quarters of the
    // way to it from the shoulder) over 1 cm inside the torso or head.
    let (mut upper_frames, mut upper_signs) = (0usize, 0usize);
    for f in &files {
        let Some(tl) = compile_file(f, &avatar, &body, &limits) else {
            continue;
        };
        let spans = common::touch_spans(&tl);
        let mut pose = sk.neutral_pose();
        let mut world = vec![hanim::Affine3A::IDENTITY; sk.len()];
        let mut bad_here = [false; 2];
        let mut behind_here = false;
        let mut upper_here = (0.0f32, 0.0f64);
        let mut worst = (0.0f32, 0.0f64, false);
        let mut last_hand: Option<[hanim::Quat; 2]> = None;
        let mut flip = (0.0f32, 0.0f64);
        for t in tl.frame_times(30.0) {
            tl.sample(t, &mut pose);
            sk.world_transforms(&pose, &mut world);
            let hand_rot = [0, 1].map(|i| {
                hanim::Quat::from_mat3a(&world[body.hands[i].chain.wrist].matrix3).normalize()
            });
            if let Some(l) = last_hand {
                for i in 0..2 {
                    let a = l[i].angle_between(hand_rot[i]);
                    if a > flip.0 {
                        flip = (a, t);
                    }
                }
            }
            last_hand = Some(hand_rot);
            let touching = common::near_touch(&spans, t);
            let allowance = if touching { 0.005 } else { 0.0005 };
            let mut deepest = 0.0f32;
            let fwd = hanim::Quat::from_mat3a(&world[body.torso_joint].matrix3) * hanim::Vec3::Z;
            for h in &body.hands {
                let s = hanim::Vec3::from(world[h.chain.shoulder].translation);
                let e = hanim::Vec3::from(world[h.chain.elbow].translation);
                if (s - e).dot(fwd) > 0.10 {
                    behind_frames += 1;
                    behind_here = true;
                }
                let upper = [0.5f32, 0.75, 1.0]
                    .iter()
                    .map(|&k| body.penetration(&world, s.lerp(e, k)))
                    .fold(0.0f32, f32::max);
                if upper > 0.01 {
                    upper_frames += 1;
                    if upper > upper_here.0 {
                        upper_here = (upper, t);
                    }
                }
                for (j, p) in common::hand_and_forearm_points(h, sk) {
                    deepest = deepest.max(body.penetration(&world, body.posed(&world, j, p)));
                }
            }
            if deepest > allowance {
                let k = usize::from(touching);
                frames_bad[k] += 1;
                bad_here[k] = true;
                excess[k] += deepest - allowance;
                if deepest - allowance > worst.0 {
                    worst = (deepest - allowance, t, touching);
                }
            }
        }
        for k in 0..2 {
            signs_bad[k] += usize::from(bad_here[k]);
        }
        behind_signs += usize::from(behind_here);
        upper_signs += usize::from(upper_here.0 > 0.0);
        if list && upper_here.0 > 0.0 {
            eprintln!(
                "{}\tupper arm {:.1} cm in the body at t={:.3}",
                f.file_name().unwrap().to_string_lossy(),
                upper_here.0 * 100.0,
                upper_here.1
            );
        }
        if flip.0 > std::f32::consts::FRAC_PI_2 {
            flip_signs += 1;
            if list {
                eprintln!(
                    "{}	hand turned {:.0}° in a frame at t={:.3}",
                    f.file_name().unwrap().to_string_lossy(),
                    flip.0.to_degrees(),
                    flip.1
                );
            }
        }
        if list && behind_here {
            eprintln!("{}\telbow behind", f.file_name().unwrap().to_string_lossy());
        }
        if list && worst.0 > 0.0 {
            eprintln!(
                "{}\t{:.2}\tt={:.3}{}",
                f.file_name().unwrap().to_string_lossy(),
                worst.0 * 100.0,
                worst.1,
                if worst.2 { " touch" } else { "" }
            );
        }
    }
    for (k, what) in ["away from touches", "near touches"].iter().enumerate() {
        eprintln!(
            "{what}: {} frames in {} signs over the allowance, {:.1} cm·frames beyond it",
            frames_bad[k],
            signs_bad[k],
            excess[k] * 100.0
        );
    }
    eprintln!(
        "elbow over 10 cm behind its shoulder: {behind_frames} frames in {behind_signs} signs"
    );
    eprintln!("a hand turning over 90° between two frames: {flip_signs} signs");
    eprintln!("an upper arm over 1 cm in the body: {upper_frames} frames in {upper_signs} signs");
}

/// The jerkiest wrist of every NGT sign on the default avatar: its largest change of
/// velocity between frames at 30 fps (the second difference of its positions: a swing out
/// and back, or a hard start or stop), how many signs pass each size, and the worst 40;
/// each sign's worst classed by the default timing (docs/sigml.md): in the rise (the first
/// 0.45 s), the return (the last 0.5 s) or the sign.
/// `cargo test --release -p gebaar-animator --test realiser_debug -- --ignored wrist_jerk --nocapture`
#[test]
#[ignore]
fn wrist_jerk_census() {
    let mut all = Vec::new();
    each_default_sign(|name, tl, sk, body, pose, world| {
        let mut last: Option<[hanim::Vec3; 2]> = None;
        let mut last2: Option<[hanim::Vec3; 2]> = None;
        let mut worst = (0.0f32, 0.0f64);
        for t in tl.frame_times(30.0) {
            tl.sample(t, pose);
            sk.world_transforms(pose, world);
            let now =
                [0, 1].map(|k| hanim::Vec3::from(world[body.hands[k].chain.wrist].translation));
            if let (Some(l), Some(l2)) = (last, last2) {
                for k in 0..2 {
                    let d = (now[k] - l[k] * 2.0 + l2[k]).length();
                    if d > worst.0 {
                        worst = (d, t - 1.0 / 30.0);
                    }
                }
            }
            last2 = last;
            last = Some(now);
        }
        let end = tl.duration();
        let at = if worst.1 <= 0.45 {
            "rise"
        } else if worst.1 >= end - 0.5 {
            "return"
        } else {
            "sign"
        };
        all.push((worst.0, worst.1, format!("{} ({at})", name)));
    });
    all.sort_by(|a, b| b.0.total_cmp(&a.0));
    for part in ["rise", "return", "sign"] {
        eprintln!(
            "worst over 5 cm in the {part}: {}",
            all.iter()
                .filter(|a| a.0 > 0.05 && a.2.ends_with(&format!("({part})")))
                .count()
        );
    }
    for cm in [1.0f32, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0] {
        eprintln!(
            "wrist turning by over {cm} cm a frame: {} signs",
            all.iter().filter(|a| a.0 * 100.0 > cm).count()
        );
    }
    for (d, t, n) in all.iter().take(40) {
        eprintln!("{n}\t{:.1} cm at t={t:.3}", d * 100.0);
    }
}

/// How far each NGT sign's hands swing out to the side on their way up from rest (the
/// reach that starts at 0), beyond where they start and where they arrive, on the default
/// avatar.
/// `cargo test --release -p gebaar-animator --test realiser_debug -- --ignored rise_swing --nocapture`
#[test]
#[ignore]
fn rise_swing_census() {
    let mut all = Vec::new();
    each_default_sign(|name, tl, sk, body, pose, world| {
        let rise = tl
            .schedule()
            .iter()
            .filter(|s| s.joint.is_none() && s.kind == "reach" && s.start < 1e-3)
            .map(|s| s.end as f32)
            .fold(0.0f32, f32::max);
        if rise <= 0.0 {
            return;
        }
        let n = (rise * 60.0).ceil() as usize;
        let xs: Vec<[f32; 2]> = (0..=n)
            .map(|k| {
                tl.sample(f64::from(rise * k as f32 / n as f32), pose);
                sk.world_transforms(pose, world);
                [0, 1].map(|h| world[body.hands[h].chain.wrist].translation.x.abs())
            })
            .collect();
        let mut worst = 0.0f32;
        for h in 0..2 {
            let ends = xs[0][h].max(xs[n][h]);
            let far = xs.iter().map(|x| x[h]).fold(0.0f32, f32::max);
            worst = worst.max(far - ends);
        }
        all.push((worst, name.to_owned()));
    });
    all.sort_by(|a, b| b.0.total_cmp(&a.0));
    for cm in [2.0f32, 5.0, 10.0, 15.0, 20.0] {
        eprintln!(
            "out to the side over {cm} cm on the way up: {} of {} signs",
            all.iter().filter(|a| a.0 * 100.0 > cm).count(),
            all.len()
        );
    }
    for (d, n) in all.iter().take(25) {
        eprintln!("{n}\t{:.1} cm", d * 100.0);
    }
}

/// Signs whose elbow rises more than 10 cm above its shoulder at some frame (30 fps) on the
/// default avatar, with the hand's height then: an elbow raised over the shoulder for a hand
/// below the top of the head is seldom a signer's.
/// `cargo test --release -p gebaar-animator --test realiser_debug -- --ignored raised_elbow --nocapture`
#[test]
#[ignore]
fn raised_elbow_census() {
    let mut all = Vec::new();
    each_default_sign(|name, tl, sk, body, pose, world| {
        let mut worst = (0.0f32, 0.0f64, 0.0f32);
        for t in tl.frame_times(30.0) {
            tl.sample(t, pose);
            sk.world_transforms(pose, world);
            for h in &body.hands {
                let y = |j: usize| world[j].translation.y;
                let up = y(h.chain.elbow) - y(h.chain.shoulder);
                if up > worst.0 {
                    worst = (up, t, y(h.chain.wrist) - y(h.chain.shoulder));
                }
            }
        }
        if worst.0 > 0.10 {
            all.push((worst, name.to_owned()));
        }
    });
    all.sort_by(|a, b| b.0 .0.total_cmp(&a.0 .0));
    eprintln!("elbow over 10 cm above the shoulder: {} signs", all.len());
    eprintln!(
        "  of which the wrist below the elbow then: {}",
        all.iter().filter(|a| a.0 .2 < a.0 .0).count()
    );
    for ((up, t, wrist), n) in all.iter().take(30) {
        eprintln!(
            "{n}\t{:.1} cm up at t={t:.3}, wrist {:.1} cm over the shoulder",
            up * 100.0,
            wrist * 100.0
        );
    }
}

/// Every NGT sign that compiles on the default avatar: `each(name, timeline, skeleton, body,
/// pose, world)`, with a pose and world transforms to sample into (nothing when the corpus
/// is missing).
fn each_default_sign(
    mut each: impl FnMut(
        &str,
        &animator::Timeline,
        &hanim::Skeleton,
        &hanim::Body,
        &mut hanim::Pose,
        &mut [hanim::Affine3A],
    ),
) {
    let Some(files) = common::ngt_files() else {
        return;
    };
    let avatar = avatar::default_avatar::default_avatar();
    let body = avatar::body::body(&avatar);
    let limits = LimitTable::anatomical();
    let sk = &avatar.skeleton;
    let mut pose = sk.neutral_pose();
    let mut world = vec![hanim::Affine3A::IDENTITY; sk.len()];
    for f in &files {
        let Some(tl) = compile_file(f, &avatar, &body, &limits) else {
            continue;
        };
        let name = f.file_name().unwrap().to_string_lossy();
        each(&name, &tl, sk, &body, &mut pose, &mut world);
    }
}

/// Each sign's highest elbow against its shoulder (cm, either hand) over its frames at
/// 30 fps, a line a sign, for comparing two builds.
#[test]
#[ignore]
fn elbow_height_census() {
    each_default_sign(|name, tl, sk, body, pose, world| {
        let mut worst = f32::MIN;
        for t in tl.frame_times(30.0) {
            tl.sample(t, pose);
            sk.world_transforms(pose, world);
            for h in &body.hands {
                let y = |j: usize| world[j].translation.y;
                worst = worst.max(y(h.chain.elbow) - y(h.chain.shoulder));
            }
        }
        eprintln!("elbow\t{name}\t{:.1}", worst * 100.0);
    });
}
