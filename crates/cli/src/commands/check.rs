//! `gebaar check`: parse and compile every action; print warnings and errors.

use crate::input::*;
use animator::LimitTable;
use clap::Args;
use diag::Diagnostic;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Args)]
pub(crate) struct CheckArgs {
    #[command(flatten)]
    source: SourceArgs,
    /// Check the script against this avatar (VRML97 .wrl, X3D .x3d/.x3dv, glTF .gltf/.glb/.vrm):
    /// a warning for every joint the script moves that the avatar lacks.  Default: the
    /// embedded avatar; `-` reads it from standard input.
    #[arg(long)]
    avatar: Option<PathBuf>,
}

pub(crate) fn run(args: &CheckArgs) -> Result<ExitCode, Failure> {
    one_stdin(&[args.source.path(), args.avatar.as_deref()])?;
    // Buffered: a script with thousands of warnings is not written a line at a time.
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    let mut loaded = load_source(&args.source, &mut out)?;
    print_diagnostics(
        &mut out,
        &loaded.name,
        &loaded.text,
        loaded.score.warnings.iter(),
    );
    let avatar = load_avatar(args.avatar.as_deref(), &mut out)?;
    let limits = LimitTable::anatomical();
    let mut body = None;
    // A sentence plays with its transitions measured on the avatar.
    let mut sentence = None;
    if loaded.sentence.is_some() {
        let start = loaded.score.start;
        sentence = Some(compile_loaded(
            &mut loaded,
            &avatar,
            &limits,
            start,
            &mut body,
        ));
    }
    let score = &loaded.score;
    let mut warnings: Vec<Diagnostic> = Vec::new();
    // Each warning once per place: (place, hash of the message) → the kept warnings with
    // it (their messages compared), so that messages are neither copied nor hashed twice.
    let mut seen: std::collections::HashMap<(Option<diag::Span>, u64), Vec<usize>> =
        std::collections::HashMap::new();
    let mut more = diag::Overflow::default();
    let mut actions = 0;
    let mut failed = false;
    let mut durations = std::collections::HashMap::new();
    let mut total = 0.0f64;
    for (li, lib) in score.libraries.iter().enumerate() {
        for (ai, a) in lib.actions.iter().enumerate() {
            if a.name.as_deref() == Some(notation::sigml::ALL_SIGNS) {
                // The whole file in order: its parts are compiled one by one.
                continue;
            }
            actions += 1;
            let mine = if (li, ai) == score.start {
                sentence.take()
            } else {
                None
            };
            let compiled = match mine {
                Some(r) => r,
                None => compile_for(score, &avatar, &limits, (li, ai), &mut body),
            };
            match compiled {
                Ok(mut tl) => {
                    durations.insert((li, ai), tl.duration());
                    total += tl.duration();
                    for w in tl.take_warnings() {
                        use std::hash::{Hash, Hasher};
                        let mut h = std::collections::hash_map::DefaultHasher::new();
                        w.message.hash(&mut h);
                        let kept = seen.entry((w.span, h.finish())).or_default();
                        if !kept.iter().any(|&k| warnings[k].message == w.message) {
                            kept.push(warnings.len());
                            warnings.push(w);
                        }
                    }
                    more.merge(tl.more_warnings());
                }
                Err(errs) => {
                    print_diagnostics(&mut out, &loaded.name, &loaded.text, errs.iter());
                    failed = true;
                }
            }
        }
    }
    print_report(&mut out, &loaded.name, &loaded.text, &warnings, &more);
    if failed {
        return Err(Failure);
    }
    let n_warn = warnings.len() + more.total() + score.warnings.len() + loaded.read_warnings;
    let duration = durations.get(&score.start).copied().unwrap_or(total);
    let _ = writeln!(
        out,
        "{}: ok: {} action{}, plays `{}` ({:.3} s), {} warning{}",
        loaded.name,
        actions,
        if actions == 1 { "" } else { "s" },
        played_name(score, score.start),
        duration,
        n_warn,
        if n_warn == 1 { "" } else { "s" }
    );
    let _ = out.flush();
    Ok(ExitCode::SUCCESS)
}
