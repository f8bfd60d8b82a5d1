//! Animator hot paths: compiling the generated 10 MB script, and sampling one pose of the
//! full LOA-4 skeleton.  Run: `cargo bench -p gebaar-animator`.
//! Target for sampling: <= 30 ns per joint, no allocation (tests/no_alloc.rs checks that).

use animator::{compile, CompileOptions, LimitTable};
use hanim::{JointId, Skeleton};
use notation::signstep::{synthetic_script, SignStep};
use notation::{Block, Library, NamedAction, Node, NotationParser, Score};

fn main() {
    divan::main();
}

fn parsed_10mb() -> Score {
    SignStep
        .parse("synthetic", &synthetic_script(10 << 20))
        .unwrap()
}

/// The 10 MB script with all its signs played one after another as a single action.
fn one_long_action(score: &Score) -> Score {
    let children: Vec<Node> = score
        .libraries
        .iter()
        .flat_map(|l| l.actions.iter().map(|a| a.body.clone()))
        .collect();
    let span = score.libraries[0].span;
    Score {
        libraries: vec![Library {
            name: None,
            actions: vec![NamedAction {
                name: Some("all".into()),
                body: Node::Seq(Block { children, span }),
                span,
            }],
            span,
        }],
        start: (0, 0),
        ..score.clone()
    }
}

/// Every action of the 10 MB script compiled, as `gebaar check` does.
#[divan::bench(sample_count = 10)]
fn compile_10mb_every_action(bencher: divan::Bencher) {
    let score = parsed_10mb();
    let skeleton = Skeleton::loa4();
    let limits = LimitTable::anatomical();
    bencher.bench_local(|| {
        let mut n = 0;
        for (li, l) in score.libraries.iter().enumerate() {
            for ai in 0..l.actions.len() {
                let opts = CompileOptions {
                    limits: Some(&limits),
                    action: Some((li, ai)),
                    ..Default::default()
                };
                n += compile(&score, &skeleton, &opts).unwrap().schedule().len();
            }
        }
        n
    });
}

/// The whole 10 MB script as one timeline (89,600 actions).
#[divan::bench(sample_count = 10)]
fn compile_10mb_one_timeline(bencher: divan::Bencher) {
    let score = one_long_action(&parsed_10mb());
    let skeleton = Skeleton::loa4();
    let limits = LimitTable::anatomical();
    let opts = CompileOptions {
        limits: Some(&limits),
        action: None,
        ..Default::default()
    };
    bencher.bench_local(|| compile(&score, &skeleton, &opts).unwrap());
}

/// A script in which every one of the 146 LOA-4 joints turns 20 times (relative and
/// absolute turns, overlapping in `par`s), sampled at a spread of times.
fn every_joint_script() -> String {
    let mut s = String::from("<signstep><library><action><seq>\n");
    for k in 0..20 {
        s.push_str("<par>\n");
        for j in JointId::all() {
            let mode = if k % 5 == 4 {
                r#" mode="absolute""#
            } else {
                ""
            };
            let axis = ["1 0 0", "0 1 0", "0 0 1"][(j.index() + k) % 3];
            let speed = ["fast", "intermedia", "slow"][(j.index() * 7 + k) % 3];
            s.push_str(&format!(
                "<turn part=\"{}\"{mode}><rotation axis=\"{axis}\" angle=\"0.02\"/><speed value=\"{speed}\"/></turn>\n",
                j.name()
            ));
        }
        s.push_str("</par>\n");
    }
    s.push_str("</seq></action></library></signstep>\n");
    s
}

#[divan::bench(counter = divan::counter::ItemsCount::new(146usize))]
fn sample_loa4_pose(bencher: divan::Bencher) {
    let text = every_joint_script();
    let score = SignStep.parse("every-joint", &text).unwrap();
    let skeleton = Skeleton::loa4();
    let tl = compile(&score, &skeleton, &CompileOptions::default()).unwrap();
    assert_eq!(tl.moved_joints().count(), 146);
    let mut pose = skeleton.neutral_pose();
    let mut i = 0u32;
    let d = tl.duration();
    bencher.bench_local(|| {
        // Step through the animation by a prime fraction so every segment state is hit.
        i = i.wrapping_add(1);
        let t = (i % 997) as f64 / 997.0 * d;
        tl.sample(divan::black_box(t), &mut pose);
    });
    divan::black_box(&pose);
}
