//! The manual alphabet (`notation::fingerspell`) realised on the default avatar: a word of
//! five letters with five different handshapes shows five different hands, in order, and
//! every letter compiles with no warning.

use animator::{compile, CompileOptions, LimitTable, Timeline};
use hanim::{Body, Quat};
use notation::{Block, Library, NamedAction, Node, Score};

/// A score that plays `actions` one after another.
fn score_of(actions: &[&NamedAction]) -> Score {
    let span = actions[0].span;
    let body = Node::Seq(Block {
        children: actions.iter().map(|a| a.body.clone()).collect(),
        span,
    });
    Score {
        source_name: notation::fingerspell::ALPHABET_NAME.to_string(),
        notation: "sigml",
        world: None,
        libraries: vec![Library {
            name: None,
            actions: vec![NamedAction {
                name: Some("word".to_string()),
                body,
                span,
            }],
            span,
        }],
        start: (0, 0),
        warnings: Vec::new(),
    }
}

fn compile_on(score: &Score, avatar: &avatar::Avatar, body: &Body) -> Timeline {
    let limits = LimitTable::anatomical();
    compile(
        score,
        &avatar.skeleton,
        &CompileOptions {
            limits: Some(&limits),
            action: None,
            body: Some(body),
        },
    )
    .unwrap_or_else(|d| panic!("{:?}", d.iter().map(|d| &d.message).collect::<Vec<_>>()))
}

/// The middles of the whole-body holds, in order: one per letter (its hold before the
/// return to rest).
fn holds(tl: &Timeline) -> Vec<f64> {
    tl.schedule()
        .iter()
        .filter(|s| s.joint.is_none() && s.kind == "hold")
        .map(|s| (s.start + s.end) * 0.5)
        .collect()
}

/// The right hand's digit-joint rotations at `t`.
fn hand_at(tl: &Timeline, avatar: &avatar::Avatar, body: &Body, t: f64) -> Vec<Quat> {
    let mut pose = avatar.skeleton.neutral_pose();
    tl.sample(t, &mut pose);
    body.hands[0]
        .digits
        .iter()
        .flat_map(|d| d.joints.iter().map(|&j| pose.rotations[j]))
        .collect()
}

/// The largest difference of one digit joint between two hands, degrees.
fn largest_difference(a: &[Quat], b: &[Quat]) -> f32 {
    a.iter()
        .zip(b)
        .map(|(x, y)| x.angle_between(*y).to_degrees())
        .fold(0.0, f32::max)
}

#[test]
fn a_five_letter_word_shows_five_distinct_handshapes_in_order() {
    let avatar = avatar::default_avatar::default_avatar();
    let body = avatar::body::body(&avatar);
    // W (three fingers spread), O (all fingers round on the thumb), R (two crossed
    // fingers), L (index and thumb), D (index up, the others on the thumb).
    let word = "WORLD";
    let letters = notation::fingerspell::spell(word).unwrap();
    assert_eq!(letters.len(), 5);
    let tl = compile_on(&score_of(&letters), &avatar, &body);
    let warnings: Vec<&str> = tl.warnings().iter().map(|w| w.message.as_str()).collect();
    assert!(warnings.is_empty(), "{warnings:?}");
    let times = holds(&tl);
    assert_eq!(times.len(), 5, "one hold per letter: {times:?}");
    assert!(times.windows(2).all(|w| w[0] < w[1]));
    let hands: Vec<Vec<Quat>> = times
        .iter()
        .map(|&t| hand_at(&tl, &avatar, &body, t))
        .collect();
    assert!(hands[0].len() >= 10, "the default avatar has finger joints");

    // Each hold shows its own letter: the hand in the word is the letter's hand on its own.
    for (i, l) in letters.iter().enumerate() {
        let alone = compile_on(&score_of(&[l]), &avatar, &body);
        let t = holds(&alone)[0];
        let own = hand_at(&alone, &avatar, &body, t);
        let d = largest_difference(&hands[i], &own);
        eprintln!(
            "{}: hold at {:.2} s, {:.2}° from the letter alone",
            word.as_bytes()[i] as char,
            times[i],
            d
        );
        assert!(
            d < 2.0,
            "letter {i} of {word} is not its own handshape ({d:.1}°)"
        );
    }
    // And the five hands are clearly different from each other: some digit joint differs by
    // more than 20° between any two letters (consecutive ones included).
    for i in 0..5 {
        for j in i + 1..5 {
            let d = largest_difference(&hands[i], &hands[j]);
            eprintln!("{} vs {}: {d:.0}°", &word[i..=i], &word[j..=j]);
            assert!(
                d > 20.0,
                "{} and {} look alike: the largest digit-joint difference is {d:.1}°",
                &word[i..=i],
                &word[j..=j]
            );
        }
    }
    // The hand holds still during each hold (the letter is shown, not passed through).
    for (i, &t) in times.iter().enumerate() {
        let a = hand_at(&tl, &avatar, &body, t - 0.03);
        let b = hand_at(&tl, &avatar, &body, t + 0.03);
        assert!(
            largest_difference(&a, &b) < 1.0,
            "letter {i} moves in its hold"
        );
    }
}

#[test]
fn every_letter_compiles_on_the_default_avatar_without_warnings() {
    let avatar = avatar::default_avatar::default_avatar();
    let body = avatar::body::body(&avatar);
    let mut pose = avatar.skeleton.neutral_pose();
    let mut world = vec![hanim::Affine3A::IDENTITY; avatar.skeleton.len()];
    let mut palms = Vec::new();
    let mut seen: Vec<(char, Vec<Quat>, Quat)> = Vec::new();
    for c in 'A'..='Z' {
        let l = notation::fingerspell::letter(c).unwrap();
        let tl = compile_on(&score_of(&[l]), &avatar, &body);
        let warnings: Vec<&str> = tl.warnings().iter().map(|w| w.message.as_str()).collect();
        assert!(warnings.is_empty(), "{c}: {warnings:?}");
        // Short, as fingerspelling is: into the letter, its hold, back to rest.
        assert!(tl.duration() < 1.6, "{c} lasts {:.2} s", tl.duration());
        let t = *holds(&tl).last().unwrap();
        tl.sample(t, &mut pose);
        avatar.skeleton.world_transforms(&pose, &mut world);
        let wrist = body.hands[0].chain.wrist;
        palms.push((c, hanim::Vec3::from(world[wrist].translation)));
        let hand = hand_at(&tl, &avatar, &body, t);
        let turn = Quat::from_mat3a(&world[wrist].matrix3).normalize();
        seen.push((c, hand, turn));
    }
    // No two letters are held alike: they differ in the handshape (some digit joint by more
    // than 15°) or in the hand's orientation (by more than 30°), except J, whose hold is
    // where its movement ends, and I (the same hand before the movement).
    for (i, (a, ha, ta)) in seen.iter().enumerate() {
        for (b, hb, tb) in &seen[i + 1..] {
            let shape = largest_difference(ha, hb);
            let turn = ta.angle_between(*tb).to_degrees();
            if shape < 20.0 && turn < 45.0 {
                eprintln!("{a} vs {b}: shape {shape:.0}°, orientation {turn:.0}°");
            }
            assert!(
                shape > 15.0 || turn > 30.0,
                "{a} and {b} are held alike: shape {shape:.1}°, orientation {turn:.1}°"
            );
        }
    }
    // Every letter is made in the same place, in front of the right shoulder: the wrists of
    // the letters without movement lie within a hand's length of each other.
    let still: Vec<_> = palms.iter().filter(|(c, _)| !"JZ".contains(*c)).collect();
    let mean = still.iter().map(|(_, p)| *p).sum::<hanim::Vec3>() / still.len() as f32;
    let shoulder = hanim::Vec3::from(world[body.hands[0].chain.shoulder].translation);
    assert!(
        mean.x < 0.0 && (mean.x - shoulder.x).abs() < 0.1,
        "{mean} vs {shoulder}"
    );
    for (c, p) in &still {
        assert!(
            (*p - mean).length() < body.hands[0].length,
            "{c}'s wrist is {:.3} m from the others'",
            (*p - mean).length()
        );
    }
}
