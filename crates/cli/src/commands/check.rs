//! `gebaar check`: parse and compile every action; print warnings and errors.

use crate::input::*;
use animator::{compile, CompileOptions, LimitTable};
use clap::Args;
use diag::Diagnostic;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Args)]
pub(crate) struct CheckArgs {
    /// The script (SignSTEP .signstep.xml).
    script: PathBuf,
    /// Check the script against this avatar (VRML97 .wrl, X3D .x3d/.x3dv, glTF .gltf/.glb/.vrm):
    /// a warning for every joint the script moves that the avatar lacks.  Default: the
    /// embedded avatar.
    #[arg(long)]
    avatar: Option<PathBuf>,
}

pub(crate) fn run(args: &CheckArgs) -> Result<ExitCode, Failure> {
    // Buffered: a script with thousands of warnings is not written a line at a time.
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    let loaded = load(&args.script, &mut out)?;
    let score = &loaded.score;
    print_diagnostics(&mut out, &loaded.name, &loaded.text, score.warnings.iter());
    let skeleton = load_avatar(args.avatar.as_deref(), &mut out)?.skeleton;
    let limits = LimitTable::anatomical();
    // Each warning once, in the order found (the same joint-limit warning can come from
    // several actions).
    let mut warnings: Vec<Diagnostic> = Vec::new();
    let mut seen: std::collections::HashSet<Diagnostic> = Default::default();
    let mut actions = 0;
    // The played action's length, from its compilation in the loop.
    let mut played = None;
    for (li, lib) in score.libraries.iter().enumerate() {
        for ai in 0..lib.actions.len() {
            actions += 1;
            let opts = CompileOptions {
                limits: Some(&limits),
                action: Some((li, ai)),
            };
            match compile(score, &skeleton, &opts) {
                Ok(tl) => {
                    if (li, ai) == score.start {
                        played = Some(tl.duration());
                    }
                    for w in tl.warnings() {
                        if seen.insert(w.clone()) {
                            warnings.push(w.clone());
                        }
                    }
                }
                Err(errs) => {
                    print_diagnostics(&mut out, &loaded.name, &loaded.text, errs.iter());
                    let _ = out.flush();
                    return Err(Failure);
                }
            }
        }
    }
    print_diagnostics(&mut out, &loaded.name, &loaded.text, warnings.iter());
    let n_warn = warnings.len() + score.warnings.len();
    let duration = match played {
        Some(d) => d,
        None => compile(
            score,
            &skeleton,
            &CompileOptions {
                limits: Some(&limits),
                action: None,
            },
        )
        .map_err(|_| Failure)?
        .duration(),
    };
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
