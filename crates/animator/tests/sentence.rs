//! A three-sign sentence from the NGT dictionary (HUIS BOOM GAAN): between the signs the
//! hands never pass through the body, no joint leaves its limits, each transition is
//! shorter than a return to rest and a new start would be, and every sign has its place
//! on the clock, in order.

use animator::sentence::{compile_sentence, TRANSITION_MAX};
use animator::{CompileOptions, LimitTable};
use hanim::Affine3A;
use notation::sentence::{duration, strip_rest_return, Part};
use notation::NotationParser;
use std::path::PathBuf;

fn ngt() -> Option<PathBuf> {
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
            "SKIPPED the NGT sentence: {} is missing (set GEBAAR_TESTDATA)",
            dir.display()
        );
        None
    }
}

fn part(dir: &std::path::Path, gloss: &str, word: usize) -> Part {
    let p = dir.join(format!("{gloss}.sigml"));
    let text = std::fs::read_to_string(&p).unwrap();
    let score = notation::sigml::Sigml
        .parse(&p.display().to_string(), &text)
        .unwrap();
    let (li, ai) = score.start;
    Part {
        gloss: gloss.to_string(),
        word,
        body: score.libraries[li].actions[ai].body.clone(),
    }
}

#[test]
fn three_signs_flow_without_passing_through_the_body() {
    let Some(dir) = ngt() else { return };
    let parts: Vec<Part> = ["HUIS", "BOOM", "GAAN"]
        .iter()
        .enumerate()
        .map(|(i, g)| part(&dir, g, i))
        .collect();
    let avatar = avatar::default_avatar::default_avatar();
    let body = avatar::body::body(&avatar);
    let limits = LimitTable::anatomical();
    let opts = CompileOptions {
        limits: Some(&limits),
        action: None,
        body: Some(&body),
    };
    let s = compile_sentence(&parts, "sentence", &avatar.skeleton, &opts).unwrap();
    let tl = &s.timeline;

    // Every sign in order on the clock; the sentence ends at rest after the last.
    assert_eq!(s.timings.len(), 3);
    for (t, g) in s.timings.iter().zip(["HUIS", "BOOM", "GAAN"]) {
        assert_eq!(t.gloss, g);
        assert!(t.end > t.start + 0.3, "{g}: {} – {}", t.start, t.end);
    }
    for w in s.timings.windows(2) {
        assert!(
            (w[1].start - w[0].end).abs() < 1e-9,
            "signs follow each other"
        );
    }
    assert!(
        tl.duration() > s.timings[2].end + 0.3,
        "the last sign returns to rest"
    );

    // Transitions: timed by distance, shorter than going to rest and coming back.
    for i in 1..3 {
        let mut written = parts[i - 1].body.clone();
        let back: f64 = strip_rest_return(&mut written)
            .iter()
            .map(duration)
            .fold(0.0, f64::max);
        let mut first = parts[i].body.clone();
        let into = notation::sentence::approach_mut(&mut first)
            .map(|b| b.children.iter().map(duration).fold(0.0, f64::max))
            .unwrap();
        let via_rest = back + into;
        let t = s.timings[i].approach;
        assert!(
            t <= TRANSITION_MAX + 1e-9 && t < via_rest,
            "transition {i}: {t} s (via rest {via_rest} s)"
        );
        eprintln!(
            "transition into {}: {:.3} s for {:.1} cm (via rest {via_rest:.2} s)",
            s.timings[i].gloss,
            t,
            s.travel[i] * 100.0
        );
    }

    // During the transitions: no hand or forearm point inside the body, and at every
    // frame of the sentence no joint outside its limits.
    let sk = &avatar.skeleton;
    let mut pose = sk.neutral_pose();
    let mut world = vec![Affine3A::IDENTITY; sk.len()];
    let c = sk.centres();
    for t in tl.frame_times(60.0) {
        tl.sample(t, &mut pose);
        sk.world_transforms(&pose, &mut world);
        for (j, q) in pose.rotations.iter().enumerate() {
            assert!(q.is_finite());
            if let Some(l) = sk.joint_ids()[j].and_then(|id| limits.get(id)) {
                if let Some((_, v)) = l.clamp(*q) {
                    assert!(
                        (v.value - v.bound).abs() <= 0.01,
                        "t={t:.3}: {} outside its limit ({:.1}° vs {:.1}°)",
                        sk.name(j),
                        v.value.to_degrees(),
                        v.bound.to_degrees()
                    );
                }
            }
        }
        let in_transition = (1..3).any(|i| {
            let a = s.timings[i].start;
            t >= a && t <= a + s.timings[i].approach
        });
        if !in_transition {
            continue;
        }
        for h in &body.hands {
            let mut points = h.collision_points();
            for f in [0.35, 0.65, 0.9] {
                points.push((h.chain.elbow, c[h.chain.elbow].lerp(c[h.chain.wrist], f)));
            }
            for (j, p) in points {
                let d = body.penetration(&world, body.posed(&world, j, p));
                assert!(
                    d <= 0.001,
                    "t={t:.3}: a point of the {} hand/forearm (joint {}) is {:.1} cm inside the body in a transition",
                    h.side.name(),
                    sk.name(j),
                    d * 100.0
                );
            }
        }
    }
}
