//! Parses arbitrary bytes as SignSTEP; on success compiles and samples the result, and
//! renders every diagnostic.  Nothing may panic, hang or allocate without bound.  The
//! file read on two threads (split at a place the first two bytes choose) gives exactly
//! what one thread reads.
#![no_main]

use libfuzzer_sys::fuzz_target;
use notation::NotationParser;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let one = notation::signstep::SignStep.parse("fuzz.signstep.xml", text);
    if data.len() >= 2 {
        let from = usize::from(u16::from_le_bytes([data[0], data[1]])) % data.len();
        let limits = notation::signstep::Limits::default();
        if let Some(two) =
            notation::signstep::parse_split_from("fuzz.signstep.xml", text, limits, from)
        {
            assert_eq!(one, two, "split from byte {from}");
        }
    }
    match one {
        Ok(score) => {
            let skeleton = hanim::Skeleton::canonical(2);
            let limits = animator::LimitTable::anatomical();
            for w in &score.warnings {
                let _ = w.render("fuzz", text);
            }
            let opts = animator::CompileOptions {
                limits: Some(&limits),
                action: None,
                body: None,
            };
            if let Ok(tl) = animator::compile(&score, &skeleton, &opts) {
                let mut pose = skeleton.neutral_pose();
                for t in [0.0, tl.duration() * 0.5, tl.duration()] {
                    tl.sample(t, &mut pose);
                    assert!(pose.rotations.iter().all(|q| q.is_finite()));
                }
            }
        }
        Err(diags) => {
            assert!(diags.has_errors());
            let _ = diags.render("fuzz", text);
        }
    }
});
