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
    // Every action but the whole-file one, in order; compiled on all cores (each on its
    // own), reported in order, so the report is the same on any number of threads.
    let list: Vec<(usize, usize)> = score
        .libraries
        .iter()
        .enumerate()
        .flat_map(|(li, lib)| {
            lib.actions
                .iter()
                .enumerate()
                .filter(|(_, a)| a.name.as_deref() != Some(notation::sigml::ALL_SIGNS))
                .map(move |(ai, _)| (li, ai))
        })
        .collect();
    // The body the realiser measures on, made once if any action needs it.
    if body.is_none() && list.iter().any(|&at| needs_body(score, at)) {
        body = Some(avatar::body::body(&avatar));
    }
    let mut compiled = compile_all(score, &avatar, &limits, &list, &body);
    if let Some(at) = list.iter().position(|&a| a == score.start) {
        if let Some(r) = sentence.take() {
            compiled[at] = Compiled::of(r);
        }
    }
    // Each warning once per place.
    let mut warnings = diag::Unique::default();
    let mut more = diag::Overflow::default();
    let actions = list.len();
    let mut failed = false;
    let mut durations = std::collections::HashMap::new();
    let mut total = 0.0f64;
    for (&at, c) in list.iter().zip(compiled) {
        match c {
            Compiled::Ok {
                duration,
                warnings: ws,
                more: m,
            } => {
                durations.insert(at, duration);
                total += duration;
                for w in ws {
                    warnings.push(w);
                }
                more.merge(&m);
            }
            Compiled::Failed(errs) => {
                print_diagnostics(&mut out, &loaded.name, &loaded.text, errs.iter());
                failed = true;
            }
        }
    }
    let warnings = warnings.into_vec();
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
    drop(out);
    // The process ends when this returns, and its memory goes back with it: the script's
    // text and tree, the avatar and the warnings are not freed one allocation at a time.
    std::mem::forget((loaded, warnings, avatar, body));
    Ok(ExitCode::SUCCESS)
}

/// What `check` keeps of one action's compile: its duration and warnings, or its errors.
enum Compiled {
    Ok {
        duration: f64,
        warnings: Vec<Diagnostic>,
        more: diag::Overflow,
    },
    Failed(diag::Diagnostics),
}

impl Compiled {
    fn of(r: Result<animator::Timeline, diag::Diagnostics>) -> Compiled {
        match r {
            Ok(mut tl) => Compiled::Ok {
                duration: tl.duration(),
                warnings: tl.take_warnings(),
                more: tl.more_warnings().clone(),
            },
            Err(e) => Compiled::Failed(e),
        }
    }
}

/// Actions fewer than this are compiled on the calling thread alone.
const PARALLEL_FROM: usize = 64;

/// Compiles the actions of `list` on the machine's cores, results in `list`'s order.
fn compile_all(
    score: &notation::Score,
    avatar: &avatar::Avatar,
    limits: &LimitTable,
    list: &[(usize, usize)],
    body: &Option<hanim::Body>,
) -> Vec<Compiled> {
    // The body is made beforehand when any action needs it.
    let one =
        |at: (usize, usize)| Compiled::of(compile_with(score, avatar, limits, at, body.as_ref()));
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(8);
    if threads < 2 || list.len() < PARALLEL_FROM {
        return list.iter().map(|&at| one(at)).collect();
    }
    // Actions handed out in small batches in order; each thread keeps (index, result).
    const BATCH: usize = 16;
    let next = std::sync::atomic::AtomicUsize::new(0);
    let mut parts: Vec<Vec<(usize, Compiled)>> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|_| {
                scope.spawn(|| {
                    let mut mine = Vec::new();
                    loop {
                        let from = next.fetch_add(BATCH, std::sync::atomic::Ordering::Relaxed);
                        if from >= list.len() {
                            break;
                        }
                        for (k, &at) in list.iter().enumerate().skip(from).take(BATCH) {
                            mine.push((k, one(at)));
                        }
                    }
                    mine
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)))
            .collect()
    });
    let mut out: Vec<Option<Compiled>> = (0..list.len()).map(|_| None).collect();
    for part in &mut parts {
        for (k, c) in part.drain(..) {
            out[k] = Some(c);
        }
    }
    out.into_iter()
        .map(|c| c.unwrap_or_else(|| unreachable!("every action is compiled")))
        .collect()
}
