//! The global clock over long scripts (issue 13, item 6): times are accumulated in f64, so
//! a million short actions add up to the exact sum of their written durations (f32 sums
//! gave 991.142 s for 10^6 holds of 1 ms).

use animator::{compile, CompileOptions};
use hanim::Skeleton;
use notation::{
    Action, ActionKind, Block, Library, NamedAction, Node, NotationParser, Score, Span,
};

fn hold(d: f64) -> Node {
    Node::Action(Action {
        joint: None,
        kind: ActionKind::Hold,
        duration: d,
        span: Span::new(0, 1, 1),
    })
}

fn score(body: Node) -> Score {
    Score {
        source_name: "clock".into(),
        notation: "test",
        world: None,
        libraries: vec![Library {
            name: None,
            actions: vec![NamedAction {
                name: Some("long".into()),
                body,
                span: Span::new(0, 1, 1),
            }],
            span: Span::new(0, 1, 1),
        }],
        start: (0, 0),
        warnings: Vec::new(),
    }
}

#[test]
fn a_million_holds_of_a_millisecond_last_1000_seconds() {
    let body = Node::Seq(Block {
        children: (0..1_000_000).map(|_| hold(0.001)).collect(),
        span: Span::new(0, 1, 1),
    });
    let tl = compile(
        &score(body),
        &Skeleton::canonical(2),
        &CompileOptions::default(),
    )
    .unwrap();
    assert!(
        (tl.duration() - 1000.0).abs() < 1e-6,
        "duration {} s",
        tl.duration()
    );
    // The last action starts where the exact sum of the others says.
    let last = tl.schedule().last().unwrap();
    assert!((last.start - 999.999).abs() < 1e-6, "{}", last.start);
}

/// The same through the parser: the written `0.001` reaches the clock as written.
#[test]
fn a_long_parsed_script_sums_its_written_times_exactly() {
    let n = 100_000;
    let mut text = String::from("<signstep><library><action name=\"long\"><seq>\n");
    for _ in 0..n {
        text.push_str("<hold><time value=\"0.001\" unit=\"second\"/></hold>\n");
    }
    // Beats at a tempo: 0.3 s per beat, 10^4 fast (half-beat) holds: 1500 s.
    text.push_str("</seq></action></library></signstep>\n");
    let s = notation::signstep::SignStep
        .parse("long.signstep.xml", &text)
        .unwrap();
    let tl = compile(&s, &Skeleton::canonical(2), &CompileOptions::default()).unwrap();
    assert!((tl.duration() - 100.0).abs() < 1e-7, "{}", tl.duration());

    let mut text = String::from(
        "<signstep><head><set_tempo value=\"0.3\"/></head><library><action name=\"t\"><seq>\n",
    );
    for _ in 0..10_000 {
        text.push_str("<hold><speed value=\"fast\"/></hold>\n");
    }
    text.push_str("</seq></action></library></signstep>\n");
    let s = notation::signstep::SignStep
        .parse("tempo.signstep.xml", &text)
        .unwrap();
    let tl = compile(&s, &Skeleton::canonical(2), &CompileOptions::default()).unwrap();
    assert!((tl.duration() - 1500.0).abs() < 1e-7, "{}", tl.duration());
}

/// Sampling late in a long timeline still resolves milliseconds.
#[test]
fn late_samples_resolve_milliseconds() {
    let turn = |d: f64| {
        Node::Action(Action {
            joint: hanim::JointId::from_name("r_elbow"),
            kind: ActionKind::Turn(notation::Turn {
                axis: hanim::Vec3::X,
                angle: -1.0,
                mode: notation::TurnMode::Relative,
            }),
            duration: d,
            span: Span::new(0, 1, 1),
        })
    };
    let body = Node::Seq(Block {
        children: vec![hold(100_000.0 - 0.002), turn(0.002)],
        span: Span::new(0, 1, 1),
    });
    // 100,000 s is more than MAX_DURATION allows one action, but a Score built in code may.
    let tl = compile(
        &score(body),
        &Skeleton::canonical(2),
        &CompileOptions::default(),
    )
    .unwrap();
    let skel = Skeleton::canonical(2);
    let mut pose = skel.neutral_pose();
    tl.sample(100_000.0 - 0.001, &mut pose);
    let angle = pose.rotations[skel.find("r_elbow").unwrap()]
        .to_axis_angle()
        .1;
    // Half way through the 2 ms turn: eased to half the angle.
    assert!((angle - 0.5).abs() < 1e-3, "{angle}");
}
