//! Reading a sentence (`--gloss`, `--gloss-file`): the glosses, each looked up in the
//! dictionary (`--dictionary`) and read from its file, or fingerspelled with the manual
//! alphabet when the dictionary has no such sign.

use crate::input::{display_name, print_diagnostics, read_text, Failure, FileIncludes};
use diag::Diagnostic;
use dictionary::{Dictionary, LookupError};
use notation::sentence::Part;
use notation::Score;
use std::collections::HashMap;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Where a sentence comes from.
pub(crate) struct SentenceSource<'a> {
    pub(crate) gloss: Option<&'a str>,
    pub(crate) gloss_file: Option<&'a Path>,
    pub(crate) dictionary: Option<&'a Path>,
    pub(crate) fingerspell: bool,
}

/// A sentence read: its parts, and the text and name messages about it refer to.
pub(crate) struct ReadSentence {
    pub(crate) name: String,
    pub(crate) text: String,
    pub(crate) parts: Vec<Part>,
    /// The glosses as written (`GLOSS` or `GLOSS@STEM`), by word.
    pub(crate) glosses: Vec<String>,
    /// Warnings printed while reading (the lookup's and the sign files' own).
    pub(crate) warnings: usize,
}

/// One gloss of a sentence: found in the dictionary, or to be fingerspelled.
pub(crate) enum Item {
    Found {
        word: usize,
        gloss: String,
        path: PathBuf,
        action: String,
        library: Option<String>,
        span: diag::Span,
    },
    Spelled {
        word: usize,
        text: String,
    },
}

/// The glosses of a sentence, each looked up.
pub(crate) struct Looked {
    pub(crate) name: String,
    pub(crate) text: String,
    pub(crate) glosses: Vec<String>,
    pub(crate) items: Vec<Item>,
    /// Warnings printed while looking up (files not indexed, glosses fingerspelled).
    pub(crate) warnings: usize,
}

/// Reads the glosses and looks each up (or checks it can be fingerspelled).
pub(crate) fn look_up(src: &SentenceSource<'_>, out: &mut dyn Write) -> Result<Looked, Failure> {
    let (name, text, glosses) = match (src.gloss, src.gloss_file) {
        (Some(g), _) => {
            let name = "--gloss".to_string();
            match dictionary::parse_glosses(g) {
                Ok(v) => (name, g.to_string(), v),
                Err(e) => {
                    let d = Diagnostic::error(span_at(g, e.line, e.column), gloss_message(&e));
                    print_diagnostics(out, &name, g, [&d]);
                    return Err(Failure);
                }
            }
        }
        (None, Some(path)) => {
            let name = display_name(path);
            let text = match read_text(path) {
                Ok(t) => t,
                Err(d) => {
                    print_diagnostics(out, &name, "", [&d]);
                    return Err(Failure);
                }
            };
            match dictionary::parse_gloss_file(&text) {
                Ok(v) => (name, text, v),
                Err(e) => {
                    let d = Diagnostic::error(span_at(&text, e.line, e.column), gloss_message(&e));
                    print_diagnostics(out, &name, &text, [&d]);
                    return Err(Failure);
                }
            }
        }
        (None, None) => unreachable!("clap requires one of --gloss and --gloss-file"),
    };
    if glosses.is_empty() {
        let d = Diagnostic::error(None, "no glosses: the sentence is empty");
        print_diagnostics(out, &name, &text, [&d]);
        return Err(Failure);
    }
    let mut warnings = 0usize;
    let dict = match src.dictionary {
        None => None,
        Some(dir) => match Dictionary::open(dir, &dictionary::Options::default()) {
            Ok(d) => {
                for n in d.notes() {
                    let _ = writeln!(out, "{}: note: {n}", display_name(dir));
                }
                if !d.skipped().is_empty() {
                    warnings += 1;
                    let _ = writeln!(
                        out,
                        "{}: warning: {} file{} not indexed (first: {}: {})",
                        display_name(dir),
                        d.skipped().len(),
                        if d.skipped().len() == 1 {
                            " is"
                        } else {
                            "s are"
                        },
                        d.skipped()[0].path.display(),
                        d.skipped()[0].reason
                    );
                }
                Some(d)
            }
            Err(e) => {
                let _ = writeln!(out, "{}: error: {e}", display_name(dir));
                return Err(Failure);
            }
        },
    };
    let mut items = Vec::new();
    let mut failed = false;
    for (word, g) in glosses.iter().enumerate() {
        let span = span_at(&text, g.line, g.column);
        let found = dict.as_ref().map(|d| d.lookup(g));
        match found {
            Some(Ok(entry)) => items.push(Item::Found {
                word,
                gloss: g.to_string(),
                path: entry.path.clone(),
                action: entry.action.clone(),
                library: entry.library.clone(),
                span,
            }),
            Some(Err(e @ (LookupError::Ambiguous { .. } | LookupError::NotInFile { .. }))) => {
                let d = Diagnostic::error(span, e.to_string());
                print_diagnostics(out, &name, &text, [&d]);
                failed = true;
            }
            missing => {
                if !src.fingerspell {
                    let msg = match missing {
                        Some(Err(e)) => e.to_string(),
                        _ => format!("no sign `{g}`: no dictionary given (--dictionary DIR)"),
                    };
                    let d = Diagnostic::error(span, msg)
                        .with_help("without --no-fingerspell a missing gloss is fingerspelled");
                    print_diagnostics(out, &name, &text, [&d]);
                    failed = true;
                    continue;
                }
                match notation::fingerspell::spell(&g.gloss) {
                    Ok(_) => {
                        items.push(Item::Spelled {
                            word,
                            text: g.gloss.clone(),
                        });
                        if let Some(Err(e)) = missing {
                            warnings += 1;
                            let d = Diagnostic::warning(span, format!("{e}: fingerspelled"));
                            print_diagnostics(out, &name, &text, [&d]);
                        }
                    }
                    Err(e) => {
                        let why = match missing {
                            Some(Err(l)) => format!("{l}, and it cannot be fingerspelled: {e}"),
                            _ => format!("`{g}` cannot be fingerspelled: {e}"),
                        };
                        let d = Diagnostic::error(span, why);
                        print_diagnostics(out, &name, &text, [&d]);
                        failed = true;
                    }
                }
            }
        }
    }
    if failed {
        return Err(Failure);
    }
    Ok(Looked {
        name,
        text,
        glosses: glosses.iter().map(|g| g.to_string()).collect(),
        items,
        warnings,
    })
}

/// Reads the glosses and their signs.  Messages go to `out`.
pub(crate) fn read(src: &SentenceSource<'_>, out: &mut dyn Write) -> Result<ReadSentence, Failure> {
    let l = look_up(src, out)?;
    let mut warnings = l.warnings;
    let mut files: HashMap<PathBuf, Score> = HashMap::new();
    let mut parts = Vec::new();
    let mut failed = false;
    for item in &l.items {
        match item {
            Item::Found {
                word,
                gloss,
                path,
                action,
                library,
                span,
            } => {
                let score = match files.get(path) {
                    Some(s) => s,
                    None => match parse_file(path, out) {
                        Some(s) => {
                            warnings += s.warnings.len();
                            files.entry(path.clone()).or_insert(s)
                        }
                        None => {
                            failed = true;
                            continue;
                        }
                    },
                };
                match score.find_action(action, library.as_deref()) {
                    Some((li, ai)) => parts.push(Part {
                        gloss: gloss.clone(),
                        word: *word,
                        body: score.libraries[li].actions[ai].body.clone(),
                    }),
                    None => {
                        let d = stale(gloss, path, action, *span);
                        print_diagnostics(out, &l.name, &l.text, [&d]);
                        failed = true;
                    }
                }
            }
            Item::Spelled { word, text } => {
                for letter in notation::fingerspell::spell(text).unwrap_or_default() {
                    parts.push(Part {
                        gloss: letter.name.clone().unwrap_or_default(),
                        word: *word,
                        body: letter.body.clone(),
                    });
                }
            }
        }
    }
    if failed {
        return Err(Failure);
    }
    Ok(ReadSentence {
        name: l.name,
        text: l.text,
        parts,
        glosses: l.glosses,
        warnings,
    })
}

/// The dictionary's entry names a sign its file no longer has.
pub(crate) fn stale(gloss: &str, path: &Path, action: &str, span: diag::Span) -> Diagnostic {
    Diagnostic::error(
        span,
        format!(
            "the dictionary lists `{gloss}` in {}, but that file has no sign `{action}` now (rebuild the index: the file changed)",
            path.display()
        ),
    )
}

fn parse_file(path: &Path, out: &mut dyn Write) -> Option<Score> {
    let name = display_name(path);
    let text = match read_text(path) {
        Ok(t) => t,
        Err(d) => {
            print_diagnostics(out, &name, "", [&d]);
            return None;
        }
    };
    let plain = path
        .to_str()
        .and_then(|p| p.strip_suffix(".gz"))
        .map_or(path, Path::new);
    let Some(parser) = notation::detect(Some(plain), &text) else {
        let _ = writeln!(out, "{name}: error: not a notation this version reads");
        return None;
    };
    let mut includes = FileIncludes::new(path);
    match parser.parse_with(&name, &text, &mut includes) {
        Ok(score) => {
            print_diagnostics(out, &name, &text, score.warnings.iter());
            Some(score)
        }
        Err(d) => {
            print_diagnostics(out, &name, &text, d.iter());
            None
        }
    }
}

/// A gloss error's message without its `LINE:COL: ` (the diagnostic carries the place).
fn gloss_message(e: &dictionary::GlossError) -> String {
    let m = e.to_string();
    match m.split_once(": ") {
        Some((_, rest)) => rest.to_string(),
        None => m,
    }
}

/// The span of a 1-based line and byte column in `text` (columns in characters).
fn span_at(text: &str, line: usize, column: usize) -> diag::Span {
    let mut offset = 0;
    for (i, l) in text.split_inclusive('\n').enumerate() {
        if i + 1 == line {
            let at = (column.max(1) - 1).min(l.len());
            let mut at = at;
            while !l.is_char_boundary(at) {
                at -= 1;
            }
            let col = l[..at].chars().count() as u32 + 1;
            return diag::Span::new(offset + at, line as u32, col);
        }
        offset += l.len();
    }
    diag::Span::new(text.len(), line as u32, column as u32)
}
