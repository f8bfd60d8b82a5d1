//! HamNoSys strings: arbitrary text read as a `.hns` file, or (first byte odd) bytes mapped
//! one to one onto the HamNoSys 4 symbols, so that most inputs are symbol strings the
//! grammar has to decide on.  What parses is resolved on a body of the canonical LOA-3
//! skeleton, compiled and sampled; every diagnostic is rendered.  Nothing may panic, hang,
//! allocate without bound or produce NaN.
#![no_main]

use libfuzzer_sys::fuzz_target;
use notation::NotationParser;
use std::sync::OnceLock;

struct Fixture {
    skeleton: hanim::Skeleton,
    body: hanim::Body,
    limits: animator::LimitTable,
}

fn fixture() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        let skeleton = hanim::Skeleton::canonical(3);
        let body = hanim::Body::build(&hanim::body::BodyInput {
            skeleton: &skeleton,
            sites: &[],
            probe: None,
        });
        Fixture { skeleton, body, limits: animator::LimitTable::anatomical() }
    })
}

fuzz_target!(|data: &[u8]| {
    let text = match data.split_first() {
        Some((b, rest)) if b & 1 == 1 => {
            let table = &notation::sigml::hns::tokens::SYMBOLS;
            let n = table.symbols.len();
            let mut s = String::from("X\t");
            for &b in rest {
                if b == b'\n' {
                    s.push_str("\nY\t");
                } else {
                    s.push(table.symbols[b as usize % n].code);
                }
            }
            s
        }
        Some((_, rest)) => match std::str::from_utf8(rest) {
            Ok(t) => t.to_string(),
            Err(_) => return,
        },
        None => return,
    };
    match notation::hamnosys::HamNoSys.parse("fuzz.hns", &text) {
        Ok(score) => {
            let f = fixture();
            for w in &score.warnings {
                let _ = w.render("fuzz", &text);
            }
            let opts = animator::CompileOptions {
                limits: Some(&f.limits),
                action: None,
                body: Some(&f.body),
            };
            match animator::compile(&score, &f.skeleton, &opts) {
                Ok(tl) => {
                    let mut pose = f.skeleton.neutral_pose();
                    for t in [0.0, tl.duration() * 0.5, tl.duration()] {
                        tl.sample(t, &mut pose);
                        assert!(pose.rotations.iter().all(|q| q.is_finite()));
                    }
                }
                Err(d) => {
                    let _ = d.render("fuzz", &text);
                }
            }
        }
        Err(diags) => {
            assert!(diags.has_errors());
            let _ = diags.render("fuzz", &text);
        }
    }
});
