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
