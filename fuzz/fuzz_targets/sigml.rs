//! Parses arbitrary bytes as SiGML (gestural); on success resolves every sign against a
//! body of the canonical LOA-3 skeleton, compiles and samples it, and renders every
//! diagnostic.  Nothing may panic, hang, allocate without bound or produce NaN.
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
    let Ok(text) = std::str::from_utf8(data) else { return };
    match notation::sigml::Sigml.parse("fuzz.sigml", text) {
        Ok(score) => {
            let f = fixture();
            for w in &score.warnings {
                let _ = w.render("fuzz", text);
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
                    let _ = d.render("fuzz", text);
                }
            }
        }
        Err(diags) => {
            assert!(diags.has_errors());
            let _ = diags.render("fuzz", text);
        }
    }
});
