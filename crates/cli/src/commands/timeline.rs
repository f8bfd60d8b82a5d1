//! `gebaar timeline`: when each action starts and ends.

use crate::input::*;
use serde::Serialize;
use std::io::Write;
use std::process::ExitCode;

#[derive(Serialize)]
struct TimelineJson<'a> {
    duration: f64,
    action: String,
    actions: Vec<ActionJson<'a>>,
    /// For a sentence (--gloss): each gloss, when its sign plays.
    #[serde(skip_serializing_if = "Option::is_none")]
    signs: Option<Vec<SignJson>>,
}

#[derive(Serialize)]
struct SignJson {
    gloss: String,
    start: f64,
    end: f64,
    /// A fingerspelled gloss: its letters, each with its time.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    letters: Vec<LetterJson>,
}

#[derive(Serialize)]
struct LetterJson {
    letter: String,
    start: f64,
    end: f64,
}

/// The sentence's glosses: parts of one word (a fingerspelled gloss's letters) together.
fn signs_json(loaded: &Loaded, glosses: &[String]) -> Option<Vec<SignJson>> {
    let timings = loaded.signs.as_ref()?;
    let mut out: Vec<SignJson> = Vec::new();
    let mut last_word = usize::MAX;
    for t in timings {
        let letter = glosses.get(t.word).is_some_and(|g| *g != t.gloss);
        if t.word != last_word {
            out.push(SignJson {
                gloss: glosses
                    .get(t.word)
                    .cloned()
                    .unwrap_or_else(|| t.gloss.clone()),
                start: seconds_json(t.start),
                end: seconds_json(t.end),
                letters: Vec::new(),
            });
            last_word = t.word;
        }
        let s = out.last_mut().expect("pushed");
        s.end = seconds_json(t.end);
        if letter {
            s.letters.push(LetterJson {
                letter: t.gloss.clone(),
                start: seconds_json(t.start),
                end: seconds_json(t.end),
            });
        }
    }
    Some(out)
}

#[derive(Serialize)]
struct ActionJson<'a> {
    joint: Option<&'a str>,
    kind: &'a str,
    /// The hand a goal moves; absent for joint actions.
    #[serde(skip_serializing_if = "Option::is_none")]
    hand: Option<&'a str>,
    start: f64,
    end: f64,
    line: u32,
}

pub(crate) fn run(args: &ScriptArgs) -> Result<ExitCode, Failure> {
    let (loaded, action, _avatar, tl) = compile_script(args)?;
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    if args.json {
        let json = TimelineJson {
            duration: seconds_json(tl.duration()),
            action: played_name(&loaded.score, action),
            actions: tl
                .schedule()
                .iter()
                .map(|s| ActionJson {
                    joint: s.joint.map(|j| j.name()),
                    kind: s.kind,
                    hand: s.hand.map(|h| h.name()),
                    start: seconds_json(s.start),
                    end: seconds_json(s.end),
                    line: s.span.line,
                })
                .collect(),
            signs: signs_json(&loaded, &loaded.glosses),
        };
        write_json(&mut out, &json)?;
    } else {
        let _ = writeln!(
            out,
            "{} plays `{}` for {:.3} s",
            loaded.name,
            played_name(&loaded.score, action),
            tl.duration()
        );
        let _ = writeln!(
            out,
            "{:>9} {:>9}  {:<6} {:<40} line",
            "start", "end", "kind", "joint"
        );
        if let Some(signs) = signs_json(&loaded, &loaded.glosses) {
            let _ = writeln!(out, "{:>9} {:>9}  sign", "start", "end");
            for s in &signs {
                let _ = writeln!(out, "{:>9.3} {:>9.3}  {}", s.start, s.end, s.gloss);
            }
        }
        for s in tl.schedule() {
            let joint = s.joint.map_or("(whole body)", |j| j.name());
            let _ = writeln!(
                out,
                "{:>9.3} {:>9.3}  {:<6} {:<40} {}",
                s.start, s.end, s.kind, joint, s.span.line
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}
