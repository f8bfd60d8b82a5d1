//! Sentences on a body: the signs composed with co-articulation
//! ([`notation::sentence`]), each transition timed from how far the hands travel.
//!
//! The sentence is composed with the written approaches and compiled once; at each
//! boundary the wrists are measured where one sign ends and where the next one's approach
//! arrives; each approach then takes [`transition_seconds`] of the distance (eased as
//! every reach is), and the sentence is composed and compiled again.  Transitions are
//! shorter than a return to rest and a new start would be ([`TRANSITION_MAX`] against the
//! written return and approach).

use crate::{compile, probe_world, CompileOptions, Timeline};
use diag::Diagnostics;
use hanim::{Affine3A, BodySide, Skeleton};
use notation::sentence::{compose, Part, Timing};
use notation::Score;

/// Shortest and longest transition between two signs, seconds.
pub const TRANSITION_MIN: f64 = 0.2;
pub const TRANSITION_MAX: f64 = 0.6;
/// A transition's time at rest distance 0, and the wrist speed it adds time at (m/s).
pub const TRANSITION_BASE: f64 = 0.15;
pub const TRANSITION_SPEED: f64 = 1.4;

/// Seconds for a transition in which a wrist travels `metres`.
pub fn transition_seconds(metres: f64) -> f64 {
    let t = (TRANSITION_BASE + metres.max(0.0) / TRANSITION_SPEED)
        .clamp(TRANSITION_MIN, TRANSITION_MAX);
    // Whole milliseconds, so that the clock shows round times.
    (t * 1000.0).round() / 1000.0
}

/// A compiled sentence.
pub struct Sentence {
    pub score: Score,
    pub timeline: Timeline,
    /// Where each part plays.
    pub timings: Vec<Timing>,
    /// How far the wrists travel into each part (metres, the farther hand; 0 for the first).
    pub travel: Vec<f64>,
}

/// Composes and compiles a sentence on `options.body` (required: the transitions are
/// measured on it).
pub fn compile_sentence(
    parts: &[Part],
    source_name: &str,
    skeleton: &Skeleton,
    options: &CompileOptions<'_>,
) -> Result<Sentence, Diagnostics> {
    let (score, timings) = compose(parts, None, source_name);
    let opts = CompileOptions {
        action: None,
        ..*options
    };
    let mut travel = vec![0.0; parts.len()];
    let mut transitions = vec![0.0; parts.len()];
    if let Some(body) = options.body {
        // Where the wrists are when each sign ends and when the next one's approach
        // arrives, with the written approaches: the goals solved at those times only.
        let mut times = Vec::with_capacity(2 * parts.len());
        for t in &timings[1..] {
            times.push(t.start);
            times.push(t.start + t.approach);
        }
        let worlds = probe_world(&score, skeleton, &opts, &times)?;
        let wrist = |w: &[Affine3A], s: BodySide| -> hanim::Vec3 {
            w[body.hand(s).chain.wrist].translation.into()
        };
        for i in 1..parts.len() {
            let (a, b) = (&worlds[2 * (i - 1)], &worlds[2 * (i - 1) + 1]);
            let d = [BodySide::Right, BodySide::Left]
                .map(|s| wrist(a, s).distance(wrist(b, s)))
                .into_iter()
                .fold(0.0f32, f32::max) as f64;
            travel[i] = d;
            transitions[i] = transition_seconds(d);
        }
    } else {
        transitions.iter_mut().skip(1).for_each(|t| *t = f64::NAN);
    }
    let (score, timings) = compose(parts, Some(&transitions), source_name);
    let timeline = compile(&score, skeleton, &opts)?;
    Ok(Sentence {
        score,
        timeline,
        timings,
        travel,
    })
}
