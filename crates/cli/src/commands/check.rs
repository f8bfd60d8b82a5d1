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
    /// The script (SignSTEP .signstep.xml, or gzip-compressed), `-` for standard input.
    script: PathBuf,
    /// Check the script against this avatar (VRML97 .wrl, X3D .x3d/.x3dv, glTF .gltf/.glb/.vrm):
    /// a warning for every joint the script moves that the avatar lacks.  Default: the
    /// embedded avatar; `-` reads it from standard input.
    #[arg(long)]
    avatar: Option<PathBuf>,
}

pub(crate) fn run(args: &CheckArgs) -> Result<ExitCode, Failure> {
    one_stdin(&[Some(&args.script), args.avatar.as_deref()])?;
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    let loaded = load(&args.script, &mut out)?;
    let score = &loaded.score;
    print_diagnostics(&mut out, &loaded.name, &loaded.text, score.warnings.iter());
    let skeleton = load_avatar(args.avatar.as_deref(), &mut out)?.skeleton;
    let limits = LimitTable::anatomical();
    let mut warnings: Vec<Diagnostic> = Vec::new();
    let mut seen = std::collections::HashSet::new();
    let mut more = diag::Overflow::default();
    let mut actions = 0;
    for (li, lib) in score.libraries.iter().enumerate() {
        for ai in 0..lib.actions.len() {
            actions += 1;
            let opts = CompileOptions {
                limits: Some(&limits),
                action: Some((li, ai)),
            };
            match compile(score, &skeleton, &opts) {
                Ok(tl) => {
                    for w in tl.warnings() {
                        if seen.insert((w.span, w.message.clone())) {
                            warnings.push(w.clone());
                        }
                    }
                    more.merge(tl.more_warnings());
                }
                Err(errs) => {
                    print_diagnostics(&mut out, &loaded.name, &loaded.text, errs.iter());
                    return Err(Failure);
                }
            }
        }
    }
    print_report(&mut out, &loaded.name, &loaded.text, &warnings, &more);
    let n_warn = warnings.len() + more.total() + score.warnings.len();
    let tl = compile(
        score,
        &skeleton,
        &CompileOptions {
            limits: Some(&limits),
            action: None,
        },
    )
    .map_err(|_| Failure)?;
    let _ = writeln!(
        out,
        "{}: ok: {} action{}, plays `{}` ({:.3} s), {} warning{}",
        loaded.name,
        actions,
        if actions == 1 { "" } else { "s" },
        played_name(score, score.start),
        tl.duration(),
        n_warn,
        if n_warn == 1 { "" } else { "s" }
    );
    Ok(ExitCode::SUCCESS)
}
