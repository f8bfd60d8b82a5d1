//! `gebaar convert`: a sign file from one written form to another (gestural SiGML,
//! H-SiGML, HamNoSys text).

use crate::input::*;
use clap::Args;
use diag::Diagnostic;
use notation::sigml::convert::{self, Form};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Args)]
pub(crate) struct ConvertArgs {
    /// The signs: SiGML (gestural or H-SiGML, or gzip-compressed) or HamNoSys text
    /// (.hns); `-` for standard input.
    #[arg(required_unless_present_any = ["hamnosys", "gloss", "gloss_file"])]
    input: Option<PathBuf>,
    /// Convert this HamNoSys string instead of a file (code points or ASCII names; one
    /// sign a line, `GLOSS<TAB>STRING`).
    #[arg(long, value_name = "STRING", conflicts_with = "input")]
    hamnosys: Option<String>,
    /// Convert the signs of a sentence, in order: each gloss's sign from --dictionary
    /// (SiGML or HamNoSys files), a missing gloss fingerspelled (its letters).
    #[arg(long, value_name = "GLOSSES", conflicts_with_all = ["input", "hamnosys"])]
    gloss: Option<String>,
    /// Like --gloss, the glosses read from a file, one a line.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["input", "hamnosys", "gloss"])]
    gloss_file: Option<PathBuf>,
    /// The sign folder --gloss looks glosses up in.
    #[arg(long, value_name = "DIR")]
    dictionary: Option<PathBuf>,
    /// With --gloss: a gloss the dictionary lacks is an error, not fingerspelled.
    #[arg(long)]
    no_fingerspell: bool,
    /// Where to write: a file, or `-` for standard output (which needs --to).
    #[arg(short = 'o', long = "output", value_name = "OUT")]
    out: PathBuf,
    /// The form to write: gestural (SiGML <hamgestural_sign>), hns-sigml (SiGML
    /// <hns_sign>, one element per HamNoSys symbol), hamnosys (HamNoSys text, the
    /// HamNoSys font's code points) or hamnosys-ascii (HamNoSys text, symbol names).
    /// Default: from OUT's ending (.hns: hamnosys); a .sigml OUT needs it.
    #[arg(long, value_name = "FORM", value_parser = parse_form)]
    to: Option<Form>,
}

fn choices() -> String {
    Form::ALL.map(Form::name).join(", ")
}

fn parse_form(s: &str) -> Result<Form, String> {
    Form::from_name(s).ok_or_else(|| format!("unknown form `{s}`; the forms: {}", choices()))
}

/// The form to write, from --to or OUT's ending.
fn target(args: &ConvertArgs) -> Result<Form, String> {
    if let Some(f) = args.to {
        return Ok(f);
    }
    let name = args.out.to_string_lossy().to_ascii_lowercase();
    if bounded::is_stdin(&args.out) {
        return Err(format!(
            "writing to standard output (`-o -`) needs --to FORM; the forms: {}",
            choices()
        ));
    }
    if name.ends_with(".hns") {
        return Ok(Form::HamNoSys);
    }
    if name.ends_with(".sigml") {
        return Err(format!(
            "a .sigml file holds gestural or H-SiGML signs: say which with --to gestural or --to hns-sigml (the forms: {})",
            choices()
        ));
    }
    Err(format!(
        "cannot tell the form to write from `{}`: give --to FORM (the forms: {}), or an OUT ending in .hns",
        display_name(&args.out),
        choices()
    ))
}

pub(crate) fn run(args: &ConvertArgs) -> Result<ExitCode, Failure> {
    let stderr = std::io::stderr();
    let mut err = stderr.lock();
    let form = match target(args) {
        Ok(f) => f,
        Err(m) => {
            // A command-line error, as clap's are.
            let _ = writeln!(err, "error: {m}");
            return Ok(ExitCode::from(2));
        }
    };
    let (name, text, signs, mut warnings) = read_input_signs(args, &mut err)?;
    let mut conversion: Vec<Diagnostic> = Vec::new();
    let out = convert::write(&signs, form, &mut conversion);
    if args.gloss.is_some() || args.gloss_file.is_some() {
        // The signs come from several files: their places would point into the gloss text.
        for w in &mut conversion {
            w.span = None;
        }
    }
    warnings.extend(conversion);
    print_diagnostics(&mut err, &name, &text, warnings.iter());
    write_out(&args.out, out.as_bytes())?;
    if !bounded::is_stdin(&args.out) {
        let _ = writeln!(
            err,
            "{name}: {} sign{} written to {} ({})",
            signs.len(),
            if signs.len() == 1 { "" } else { "s" },
            display_name(&args.out),
            form.name()
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// The name and text messages refer to, the typed signs, and the warnings of reading them.
type InputSigns = (
    String,
    String,
    Vec<notation::sigml::gsign::GSign>,
    Vec<Diagnostic>,
);

/// The typed signs to convert, with the name and text messages refer to.
fn read_input_signs(args: &ConvertArgs, err: &mut dyn Write) -> Result<InputSigns, Failure> {
    if let Some(h) = &args.hamnosys {
        let name = HAMNOSYS_NAME.to_string();
        return match convert::read_signs("--hamnosys.hns", h) {
            Ok((s, w)) => Ok((name, h.clone(), s, w)),
            Err(diags) => {
                print_diagnostics(err, &name, h, diags.iter());
                Err(Failure)
            }
        };
    }
    if args.gloss.is_some() || args.gloss_file.is_some() {
        return sentence_signs(args, err);
    }
    let input = args.input.as_deref().expect("clap requires an input");
    let name = display_name(input);
    let text = match read_text(input) {
        Ok(t) => t,
        Err(d) => {
            print_diagnostics(err, &name, "", [&d]);
            return Err(Failure);
        }
    };
    // A compressed file is told by the name it has without `.gz`.
    let plain = input
        .to_str()
        .and_then(|p| p.strip_suffix(".gz"))
        .unwrap_or(&name)
        .to_string();
    let mut includes = FileIncludes::new(input);
    match convert::read_signs_with(&plain, &text, &mut includes) {
        Ok((s, w)) => Ok((name, text, s, w)),
        Err(diags) => {
            print_diagnostics(err, &name, &text, diags.iter());
            Err(Failure)
        }
    }
}

/// A sentence's signs, each read from its dictionary file (or the alphabet's letters).
fn sentence_signs(args: &ConvertArgs, err: &mut dyn Write) -> Result<InputSigns, Failure> {
    use crate::sentence::{look_up, stale, Item, SentenceSource};
    let l = look_up(
        &SentenceSource {
            gloss: args.gloss.as_deref(),
            gloss_file: args.gloss_file.as_deref(),
            dictionary: args.dictionary.as_deref(),
            fingerspell: !args.no_fingerspell,
        },
        err,
    )?;
    let alphabet = convert::read_signs(
        notation::fingerspell::ALPHABET_NAME,
        notation::fingerspell::ALPHABET_SOURCE,
    )
    .map(|(s, _)| s)
    .unwrap_or_default();
    let mut signs = Vec::new();
    let mut warnings = Vec::new();
    let mut failed = false;
    for item in &l.items {
        match item {
            Item::Found {
                gloss,
                path,
                action,
                span,
                ..
            } => {
                let fname = display_name(path);
                let text = match read_text(path) {
                    Ok(t) => t,
                    Err(d) => {
                        print_diagnostics(err, &fname, "", [&d]);
                        failed = true;
                        continue;
                    }
                };
                let mut includes = FileIncludes::new(path);
                match convert::read_signs_with(&fname, &text, &mut includes) {
                    Ok((s, w)) => {
                        print_diagnostics(err, &fname, &text, w.iter());
                        let names = convert::sign_names(&fname, &s);
                        match names.iter().position(|n| n == action) {
                            Some(i) => signs.push(s[i].clone()),
                            None => {
                                let d = stale(gloss, path, action, *span);
                                print_diagnostics(err, &l.name, &l.text, [&d]);
                                failed = true;
                            }
                        }
                    }
                    Err(d) => {
                        let e = Diagnostic::error(
                            *span,
                            format!("`{gloss}` is in {fname}, which cannot be converted (only SiGML and HamNoSys text can)"),
                        );
                        print_diagnostics(err, &fname, &text, d.iter().take(1));
                        print_diagnostics(err, &l.name, &l.text, [&e]);
                        failed = true;
                    }
                }
            }
            Item::Spelled { text, .. } => {
                for c in text.chars() {
                    let up = c.to_ascii_uppercase().to_string();
                    if let Some(g) = alphabet
                        .iter()
                        .find(|g| g.gloss.as_deref() == Some(up.as_str()))
                    {
                        signs.push(g.clone());
                    }
                }
                warnings.push(Diagnostic::warning(
                    None,
                    format!("`{text}` is fingerspelled: its letters are written as signs"),
                ));
            }
        }
    }
    if failed {
        return Err(Failure);
    }
    Ok((l.name, l.text, signs, warnings))
}

fn write_out(path: &Path, bytes: &[u8]) -> Result<(), Failure> {
    if bounded::is_stdin(path) {
        let mut o = std::io::stdout().lock();
        return o.write_all(bytes).and_then(|_| o.flush()).map_err(|e| {
            eprintln!("error: cannot write to standard output: {e}");
            Failure
        });
    }
    write_atomically(path, bytes)
}
