//! A short, deterministic fuzz run for CI (the long runs use `cargo fuzz`, see
//! docs/fuzzing.md): mutated example and bad-input scripts are parsed, compiled and
//! sampled; nothing may panic, and every failure must carry an error.

use animator::{compile, CompileOptions, LimitTable};
use hanim::Skeleton;
use notation::signstep::SignStep;
use notation::NotationParser;
use std::path::Path;

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

const FRAGMENTS: &[&str] = &[
    "<",
    ">",
    "/>",
    "</",
    "<seq>",
    "</seq>",
    "<par>",
    "</par>",
    "<turn part=\"l_elbow\">",
    "</turn>",
    "<rotation axis=\"1 0 0\" angle=\"3\"/>",
    "<speed value=\"fast\"/>",
    "<time value=\"1e30\" unit=\"beat\"/>",
    "&amp;",
    "&#0;",
    "&#x110000;",
    "&lol;",
    "<!--",
    "-->",
    "<![CDATA[",
    "]]>",
    "\"",
    "'",
    "=",
    "NaN",
    "-0",
    "1e-45",
    "<set_tempo value=\"0.001\"/>",
    "<hold/>",
    "mode=\"absolute\"",
    "\u{feff}",
    "é",
    "\r\n",
    "<!DOCTYPE x [",
];

/// The example signs (good) and the bad-input corpus.
fn inputs() -> (Vec<String>, Vec<String>) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let read = |dir: &str| -> Vec<String> {
        std::fs::read_dir(root.join(dir))
            .unwrap()
            .filter_map(|e| std::fs::read_to_string(e.unwrap().path()).ok())
            .collect()
    };
    (read("examples/signs"), read("tests/bad-input"))
}

const VALUES: &[&str] = &[
    "0",
    "-3.5",
    "1e9",
    "6.3",
    "-6.2",
    "x",
    "-y",
    "0 0 0",
    "1 1 1",
    "l_wrist",
    "r_index4",
    "HumanoidRoot",
    "beat",
    "minute",
    "slow",
    "very_fast",
    "absolute",
    "0.001",
    "1e-30",
    "inf",
    "",
    " 1 ",
    "skullbase",
];

/// Replaces one attribute value with another plausible or hostile value, keeping the
/// document well-formed so that the semantic checks are exercised too.
fn mutate_value(rng: &mut Rng, text: &str) -> String {
    let quotes: Vec<usize> = text.match_indices('"').map(|(i, _)| i).collect();
    if quotes.len() < 2 {
        return text.to_string();
    }
    let k = rng.below(quotes.len() / 2) * 2;
    let (a, b) = (quotes[k] + 1, quotes[k + 1]);
    format!(
        "{}{}{}",
        &text[..a],
        VALUES[rng.below(VALUES.len())],
        &text[b..]
    )
}

fn mutate(rng: &mut Rng, text: &str) -> String {
    if rng.below(2) == 0 {
        let mut t = text.to_string();
        for _ in 0..1 + rng.below(3) {
            t = mutate_value(rng, &t);
        }
        return t;
    }
    let mut s: Vec<u8> = text.as_bytes().to_vec();
    for _ in 0..1 + rng.below(2) {
        let at = rng.below(s.len() + 1);
        match rng.below(5) {
            0 => {
                let f = FRAGMENTS[rng.below(FRAGMENTS.len())];
                s.splice(at..at, f.bytes());
            }
            1 => {
                let end = (at + rng.below(40)).min(s.len());
                s.drain(at..end);
            }
            2 => s.truncate(at),
            3 => {
                let from = rng.below(s.len().max(1));
                let end = (from + rng.below(200)).min(s.len());
                let chunk: Vec<u8> = s[from..end].to_vec();
                s.splice(at..at, chunk);
            }
            _ => {
                if at < s.len() {
                    let pool = b"<>/=\"' \n&;#x0123456789.-";
                    s[at] = pool[rng.below(pool.len())];
                }
            }
        }
    }
    String::from_utf8_lossy(&s).into_owned()
}

#[test]
fn mutated_scripts_never_panic() {
    let (good, bad) = inputs();
    let skeleton = Skeleton::canonical(2);
    let limits = LimitTable::anatomical();
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let (mut ok, mut failed, mut split) = (0, 0, 0);
    for i in 0..4000 {
        // Mostly good scripts, so that mutants get past the parser into the animator.
        let base = if i % 4 == 3 {
            &bad[i % bad.len()]
        } else {
            &good[i % good.len()]
        };
        let text = mutate(&mut rng, base);
        let one = SignStep.parse("m.signstep.xml", &text);
        // Read on two threads, split from a place the mutant's number chooses: the same.
        let from = (i * 7919) % text.len().max(1);
        let parse_limits = notation::signstep::Limits::default();
        if let Some(two) =
            notation::signstep::parse_split_from("m.signstep.xml", &text, parse_limits, from)
        {
            split += 1;
            assert_eq!(one, two, "mutant {i} split from byte {from}:\n{text}");
        }
        match one {
            Ok(score) => {
                ok += 1;
                let opts = CompileOptions {
                    limits: Some(&limits),
                    action: None,
                    ..Default::default()
                };
                let tl = compile(&score, &skeleton, &opts).unwrap();
                let mut pose = skeleton.neutral_pose();
                for t in [0.0, tl.duration() / 3.0, tl.duration()] {
                    tl.sample(t, &mut pose);
                    assert!(pose
                        .rotations
                        .iter()
                        .all(|q| q.is_finite() && (q.length() - 1.0).abs() < 1e-3));
                }
            }
            Err(d) => {
                failed += 1;
                assert!(d.has_errors(), "a failed parse without an error: {d:?}");
                for e in d.iter() {
                    let r = e.render("m", &text);
                    assert!(r.starts_with("m:"), "{r}");
                }
            }
        }
    }
    // Both outcomes are exercised.
    eprintln!("ok {ok}, failed {failed}, {split} read on two threads as well");
    assert!(ok > 150 && failed > 1000, "ok {ok}, failed {failed}");
    assert!(split > 1000, "{split} read on two threads");
}
