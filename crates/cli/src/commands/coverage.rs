//! `gebaar coverage`: which signs of a collection this build can realise on an avatar, and
//! which features stop the others.

use crate::input::*;
use animator::LimitTable;
use clap::Args;
use diag::Diagnostic;
use notation::Score;
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Args)]
pub(crate) struct CoverageArgs {
    /// Sign files and folders (folders are walked for files of the known notations:
    /// `.sigml`, `.signstep.xml`, `.signstep`, `.hns`).
    #[arg(required_unless_present_any = ["hamnosys", "gloss", "gloss_file"])]
    inputs: Vec<PathBuf>,
    /// Also report on this HamNoSys string (code points or ASCII names; one sign a line).
    #[arg(long, value_name = "STRING")]
    hamnosys: Option<String>,
    /// Also report on a sentence: each gloss's sign from --dictionary (or fingerspelled),
    /// and the sentence as a whole.
    #[arg(long, value_name = "GLOSSES")]
    gloss: Option<String>,
    /// Like --gloss, the glosses read from a file, one a line.
    #[arg(long, value_name = "FILE", conflicts_with = "gloss")]
    gloss_file: Option<PathBuf>,
    /// The sign folder --gloss looks glosses up in.
    #[arg(long, value_name = "DIR")]
    dictionary: Option<PathBuf>,
    /// With --gloss: a gloss the dictionary lacks is an error, not fingerspelled.
    #[arg(long)]
    no_fingerspell: bool,
    /// Realise the signs on this avatar.  Default: the embedded avatar.
    #[arg(long)]
    avatar: Option<PathBuf>,
    /// Print JSON instead of a report.
    #[arg(long)]
    json: bool,
    /// Threads that realise the signs (0: one per core).
    #[arg(long, default_value_t = 0)]
    threads: usize,
}

/// A sign read from the inputs: already judged (it could not be read or parsed), or to be
/// realised.
enum Job {
    Done(SignJson),
    Sign {
        file: String,
        gloss: String,
        score: Score,
    },
}

#[derive(Serialize)]
struct ErrorJson {
    line: u32,
    col: u32,
    feature: String,
    message: String,
}

#[derive(Serialize)]
struct SignJson {
    file: String,
    gloss: String,
    ok: bool,
    errors: Vec<ErrorJson>,
}

#[derive(Serialize)]
struct FeatureJson {
    feature: String,
    signs: usize,
}

#[derive(Serialize)]
struct CoverageJson {
    total: usize,
    ok: usize,
    signs: Vec<SignJson>,
    features: Vec<FeatureJson>,
}

/// What stopped a sign: the diagnostic's kind, else the first element it names.
fn feature_of(d: &Diagnostic) -> String {
    if !d.kind.is_empty() {
        return d.kind.to_string();
    }
    if let Some(i) = d.message.find('<') {
        if let Some(j) = d.message[i + 1..].find('>') {
            let name = &d.message[i + 1..i + 1 + j];
            if !name.is_empty() && name.len() < 40 && !name.contains(' ') {
                return name.to_string();
            }
        }
    }
    "error".to_string()
}

fn error_json(d: &Diagnostic) -> ErrorJson {
    ErrorJson {
        line: d.span.map_or(0, |s| s.line),
        col: d.span.map_or(0, |s| s.col),
        feature: feature_of(d),
        message: d.message.clone(),
    }
}

/// The files the inputs name: files as given, folders walked (bounded).
fn read_name(src: &crate::sentence::SentenceSource<'_>) -> String {
    src.gloss_file
        .map(display_name)
        .unwrap_or_else(|| "--gloss".to_string())
}

fn files(inputs: &[PathBuf]) -> Result<Vec<PathBuf>, String> {
    let mut out = Vec::new();
    let mut dirs = Vec::new();
    for p in inputs {
        if p.is_dir() {
            dirs.push(p.clone());
        } else {
            out.push(p.clone());
        }
    }
    if !dirs.is_empty() {
        let exts: Vec<&str> = notation::parsers()
            .iter()
            .flat_map(|p| p.extensions().iter().copied())
            .collect();
        let walked = bounded::walk(&dirs, &bounded::WalkLimits::default(), |p| {
            let n = p
                .file_name()
                .and_then(|n| n.to_str())
                .unwrap_or("")
                .to_ascii_lowercase();
            exts.iter().any(|e| n.ends_with(e))
        })
        .map_err(|e| e.to_string())?;
        out.extend(walked.files.into_iter().map(|e| e.path));
    }
    Ok(out)
}

pub(crate) fn run(args: &CoverageArgs) -> Result<ExitCode, Failure> {
    let stderr = std::io::stderr();
    let avatar = load_avatar(args.avatar.as_deref(), &mut stderr.lock())?;
    let list = match files(&args.inputs) {
        Ok(l) => l,
        Err(e) => {
            eprintln!("error: {e}");
            return Err(Failure);
        }
    };
    let limits = LimitTable::anatomical();
    let mut jobs: Vec<Job> = Vec::new();
    for path in &list {
        let name = display_name(path);
        let text = match read_text(path) {
            Ok(t) => t,
            Err(d) => {
                jobs.push(Job::Done(SignJson {
                    file: name.clone(),
                    gloss: String::new(),
                    ok: false,
                    errors: vec![error_json(&d.with_kind("file"))],
                }));
                continue;
            }
        };
        let Some(parser) = notation::detect(Some(path), &text) else {
            let d =
                Diagnostic::error(None, "cannot tell which notation this is").with_kind("notation");
            jobs.push(Job::Done(SignJson {
                file: name.clone(),
                gloss: String::new(),
                ok: false,
                errors: vec![error_json(&d)],
            }));
            continue;
        };
        let mut includes = FileIncludes::new(path);
        if parser.name() == "sigml" || parser.name() == "hamnosys" {
            // Each sign on its own, so one defective sign does not hide the others.
            let signs = if parser.name() == "sigml" {
                notation::sigml::parse_signs(
                    &name,
                    &text,
                    &mut includes,
                    &notation::sigml::Limits::default(),
                )
            } else {
                notation::hamnosys::parse_signs(&name, &text)
            };
            match signs {
                Ok(list) => {
                    for s in list {
                        match s.result {
                            Ok(score) => jobs.push(Job::Sign {
                                file: s.source,
                                gloss: s.name,
                                score,
                            }),
                            Err(errs) => jobs.push(Job::Done(SignJson {
                                file: s.source,
                                gloss: s.name,
                                ok: false,
                                errors: errs.iter().map(error_json).collect(),
                            })),
                        }
                    }
                }
                Err(d) => jobs.push(Job::Done(SignJson {
                    file: name.clone(),
                    gloss: String::new(),
                    ok: false,
                    errors: d.iter().map(error_json).collect(),
                })),
            }
        } else {
            match parser.parse_with(&name, &text, &mut includes) {
                Ok(score) => {
                    let gloss = score.played().name.clone().unwrap_or_default();
                    jobs.push(Job::Sign {
                        file: name.clone(),
                        gloss,
                        score,
                    });
                }
                Err(d) => jobs.push(Job::Done(SignJson {
                    file: name.clone(),
                    gloss: String::new(),
                    ok: false,
                    errors: d.iter().map(error_json).collect(),
                })),
            }
        }
    }
    if let Some(h) = &args.hamnosys {
        match notation::hamnosys::parse_signs(HAMNOSYS_NAME, h) {
            Ok(list) => {
                for s in list {
                    jobs.push(match s.result {
                        Ok(score) => Job::Sign {
                            file: s.source,
                            gloss: s.name,
                            score,
                        },
                        Err(errs) => Job::Done(SignJson {
                            file: s.source,
                            gloss: s.name,
                            ok: false,
                            errors: errs.iter().map(error_json).collect(),
                        }),
                    });
                }
            }
            Err(d) => jobs.push(Job::Done(SignJson {
                file: HAMNOSYS_NAME.to_string(),
                gloss: String::new(),
                ok: false,
                errors: d.iter().map(error_json).collect(),
            })),
        }
    }
    if args.gloss.is_some() || args.gloss_file.is_some() {
        let src = crate::sentence::SentenceSource {
            gloss: args.gloss.as_deref(),
            gloss_file: args.gloss_file.as_deref(),
            dictionary: args.dictionary.as_deref(),
            fingerspell: !args.no_fingerspell,
        };
        match crate::sentence::read(&src, &mut stderr.lock()) {
            Ok(read) => {
                let (mut score, _) = notation::sentence::compose(&read.parts, None, &read.name);
                for (i, a) in score.libraries[0].actions.iter().enumerate() {
                    if i + 1 == score.libraries[0].actions.len() {
                        break;
                    }
                    let mut one = score.clone();
                    one.libraries[0].actions = vec![a.clone()];
                    one.start = (0, 0);
                    jobs.push(Job::Sign {
                        file: read.name.clone(),
                        gloss: a.name.clone().unwrap_or_default(),
                        score: one,
                    });
                }
                let whole = score.libraries[0].actions.pop().expect("the sentence");
                score.libraries[0].actions = vec![whole];
                score.start = (0, 0);
                jobs.push(Job::Sign {
                    file: read.name.clone(),
                    gloss: notation::sentence::SENTENCE.to_string(),
                    score,
                });
            }
            Err(Failure) => jobs.push(Job::Done(SignJson {
                file: read_name(&src),
                gloss: String::new(),
                ok: false,
                errors: vec![error_json(
                    &Diagnostic::error(
                        None,
                        "the sentence cannot be read (the messages above say why)",
                    )
                    .with_kind("sentence"),
                )],
            })),
        }
    }
    // The body once, when a sign has goals; then the signs realised on all threads.
    let needs_body = jobs.iter().any(|j| match j {
        Job::Sign { score, .. } => score
            .libraries
            .iter()
            .any(|l| l.actions.iter().any(|a| a.body.has_goals())),
        Job::Done(_) => false,
    });
    let body = needs_body.then(|| avatar::body::body(&avatar));
    let compile_one = |file: &str, gloss: &str, score: &Score| -> SignJson {
        let mut errors = Vec::new();
        for (li, lib) in score.libraries.iter().enumerate() {
            for (ai, a) in lib.actions.iter().enumerate() {
                if a.name.as_deref() == Some(notation::sigml::ALL_SIGNS) {
                    continue;
                }
                let opts = animator::CompileOptions {
                    limits: Some(&limits),
                    action: Some((li, ai)),
                    body: body.as_ref(),
                };
                if let Err(d) = animator::compile(score, &avatar.skeleton, &opts) {
                    errors.extend(d.iter().map(error_json));
                }
            }
        }
        SignJson {
            file: file.to_string(),
            gloss: gloss.to_string(),
            ok: errors.is_empty(),
            errors,
        }
    };
    let threads = match args.threads {
        0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
        n => n,
    }
    .clamp(1, jobs.len().max(1));
    let next = std::sync::atomic::AtomicUsize::new(0);
    let mut done: Vec<(usize, SignJson)> = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..threads)
            .map(|_| {
                scope.spawn(|| {
                    let mut out = Vec::new();
                    loop {
                        let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        let Some(job) = jobs.get(i) else { break };
                        if let Job::Sign { file, gloss, score } = job {
                            out.push((i, compile_one(file, gloss, score)));
                        }
                    }
                    out
                })
            })
            .collect();
        workers
            .into_iter()
            .flat_map(|w| w.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
            .collect()
    });
    done.sort_by_key(|(i, _)| *i);
    let mut done = done.into_iter().peekable();
    let mut signs: Vec<SignJson> = Vec::with_capacity(jobs.len());
    for (i, job) in jobs.into_iter().enumerate() {
        match job {
            Job::Done(s) => signs.push(s),
            Job::Sign { .. } => {
                if let Some((_, s)) = done.next_if(|(k, _)| *k == i) {
                    signs.push(s);
                }
            }
        }
    }
    let total = signs.len();
    let ok = signs.iter().filter(|s| s.ok).count();
    let mut by_feature: BTreeMap<String, usize> = BTreeMap::new();
    for s in &signs {
        let mut seen: Vec<&str> = s.errors.iter().map(|e| e.feature.as_str()).collect();
        seen.sort_unstable();
        seen.dedup();
        for f in seen {
            *by_feature.entry(f.to_string()).or_default() += 1;
        }
    }
    let mut features: Vec<FeatureJson> = by_feature
        .into_iter()
        .map(|(feature, signs)| FeatureJson { feature, signs })
        .collect();
    features.sort_by(|a, b| b.signs.cmp(&a.signs).then(a.feature.cmp(&b.feature)));
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    if args.json {
        write_json(
            &mut out,
            &CoverageJson {
                total,
                ok,
                signs,
                features,
            },
        )?;
    } else {
        for s in &signs {
            let gloss = if s.gloss.is_empty() {
                String::new()
            } else {
                format!(" {}", s.gloss)
            };
            if s.ok {
                let _ = writeln!(out, "{}:{gloss}: ok", s.file);
            }
            for e in &s.errors {
                let _ = writeln!(
                    out,
                    "{}:{}:{}:{gloss}: {}: {}",
                    s.file, e.line, e.col, e.feature, e.message
                );
            }
        }
        let pct = if total == 0 {
            0.0
        } else {
            100.0 * ok as f64 / total as f64
        };
        let _ = writeln!(out, "\n{ok} of {total} signs realised ({pct:.1} %)");
        if !features.is_empty() {
            let _ = writeln!(out, "\nfeatures that stop signs:\n{:>6}  feature", "signs");
            for f in &features {
                let _ = writeln!(out, "{:>6}  {}", f.signs, f.feature);
            }
        }
    }
    Ok(if ok == total {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
