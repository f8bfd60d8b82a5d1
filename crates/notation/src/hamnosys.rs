//! HamNoSys text (`.hns`): one sign a line, an optional gloss and a tab before the
//! HamNoSys string, in the HamNoSys font's code points (U+E000–U+E0F1) or as ASCII
//! symbol names (`hamflathand hamextfingeru …`, space- or comma-separated, the `ham`
//! prefix optional).  `#` starts a comment line; blank lines are skipped.  The text form
//! carries the manual part only.
//!
//! Each string is read by the HamNoSys 4 grammar of the SiGML module
//! ([`crate::sigml::hns`]) into the typed sign and lowered like any SiGML sign, so a
//! dictionary line, an `<hns_sign>` and the gestural form of the same sign animate alike.

use crate::sigml::gsign::GSign;
use crate::sigml::hns;
use crate::sigml::{lower, one_sign_score, score_from_signs, ReadSign, SignResult};
use crate::{NotationParser, Score};
use diag::{Diagnostic, Diagnostics, Span};

/// The HamNoSys text parser.
#[derive(Clone, Copy, Debug, Default)]
pub struct HamNoSys;

/// Most signs (lines) in one file.
pub const MAX_SIGNS: usize = 200_000;
/// Largest file, bytes.
pub const MAX_BYTES: usize = 256 << 20;

fn is_hamnosys_char(c: char) -> bool {
    ('\u{E000}'..='\u{E0FF}').contains(&c)
}

/// One line of a `.hns` file: its gloss (if written) and where its string starts.
#[derive(Clone, Debug)]
pub struct Line<'a> {
    pub gloss: Option<&'a str>,
    pub string: &'a str,
    /// Where `string` starts.
    pub span: Span,
    /// Where the line starts.
    pub line_span: Span,
}

/// The sign lines of a file (comments and blank lines left out).
pub fn lines(text: &str) -> impl Iterator<Item = Line<'_>> {
    let mut offset = 0usize;
    text.split_inclusive('\n')
        .enumerate()
        .filter_map(move |(n, raw)| {
            let start = offset;
            offset += raw.len();
            let line = raw.trim_end_matches(['\n', '\r']);
            let body = line.trim_start_matches('\u{feff}');
            let lead = line.len() - body.len();
            if body.trim().is_empty() || body.trim_start().starts_with('#') {
                return None;
            }
            let line_no = n as u32 + 1;
            let (gloss, string, at) = match body.find('\t') {
                Some(t) => (Some(body[..t].trim()), &body[t + 1..], lead + t + 1),
                None => (None, body, lead),
            };
            let col = line[..at].chars().count() as u32 + 1;
            Some(Line {
                gloss: gloss.filter(|g| !g.is_empty()),
                string,
                span: Span::new(start + at, line_no, col),
                line_span: Span::new(start, line_no, 1),
            })
        })
}

/// Reads one HamNoSys string into the typed sign.
pub fn read_string(
    gloss: Option<&str>,
    string: &str,
    span: Span,
    errors: &mut Vec<Diagnostic>,
    warnings: &mut Vec<Diagnostic>,
) -> Option<GSign> {
    let before = errors.len();
    let toks = hns::text_tokens(string, span, errors);
    if errors.len() > before {
        return None;
    }
    let trimmed = string.trim_end();
    let end_col = span.col + trimmed.chars().count() as u32;
    let end = Span::new(
        span.offset + trimmed.len(),
        span.line,
        end_col.max(span.col),
    );
    let manual = hns::parse::parse_manual(&toks, span, end, errors, warnings)?;
    Some(GSign {
        span,
        gloss: gloss.map(str::to_string),
        speed: None,
        manual: Some(manual),
        nonmanual: Vec::new(),
    })
}

/// Reads every sign of a `.hns` text into typed signs (errors collected, up to 100).
pub fn read_signs(
    text: &str,
    errors: &mut Vec<Diagnostic>,
    warnings: &mut Vec<Diagnostic>,
) -> Vec<GSign> {
    let mut out = Vec::new();
    for (i, l) in lines(text).enumerate() {
        if i >= MAX_SIGNS {
            errors.push(Diagnostic::error(
                l.line_span,
                format!("more than {MAX_SIGNS} signs in one file"),
            ));
            break;
        }
        if errors.len() > 100 {
            break;
        }
        if l.string.trim().is_empty() {
            errors.push(Diagnostic::error(
                l.span,
                format!(
                    "the sign `{}` has no HamNoSys string after its tab",
                    l.gloss.unwrap_or("")
                ),
            ));
            continue;
        }
        if let Some(g) = read_string(l.gloss, l.string, l.span, errors, warnings) {
            out.push(g);
        }
    }
    out
}

impl NotationParser for HamNoSys {
    fn name(&self) -> &'static str {
        "hamnosys"
    }

    fn extensions(&self) -> &'static [&'static str] {
        &[".hns"]
    }

    fn recognises(&self, text: &str) -> bool {
        // The first sign line holds HamNoSys code points, or starts (after its gloss)
        // with a symbol name.
        let mut cut = text.len().min(64 << 10);
        while !text.is_char_boundary(cut) {
            cut -= 1;
        }
        let Some(l) = lines(&text[..cut]).next() else {
            return false;
        };
        let s = l.string.trim_start();
        if s.starts_with('<') {
            return false;
        }
        s.chars().any(is_hamnosys_char)
            || s.split([' ', ','])
                .next()
                .is_some_and(|w| w.starts_with("ham") && hns::tokens::SYMBOLS.by_name(w).is_some())
    }

    fn parse(&self, source_name: &str, text: &str) -> Result<Score, Diagnostics> {
        too_large(text)?;
        let mut errors = Vec::new();
        let mut warnings = Vec::new();
        let signs = read_signs(text, &mut errors, &mut warnings);
        let mut read = Vec::new();
        {
            let mut lw = lower::Lowerer::new(&mut warnings, &mut errors);
            for g in &signs {
                if let Some(body) = lower::lower_sign(g, &mut lw) {
                    read.push(ReadSign {
                        name: g.gloss.clone().unwrap_or_default(),
                        span: g.span,
                        body,
                    });
                }
            }
            lw.finish();
        }
        if !errors.is_empty() {
            let mut d = Diagnostics::new();
            let n = errors.len();
            for e in errors.into_iter().take(100) {
                d.push(e);
            }
            if n > 100 {
                d.push(Diagnostic::error(
                    None,
                    format!("{} more errors not shown", n - 100),
                ));
            }
            return Err(d);
        }
        if read.is_empty() {
            return Err(Diagnostic::error(
                Span::new(0, 1, 1),
                "the file has no signs: a HamNoSys text file holds one sign a line (`GLOSS<TAB>HamNoSys`); `#` lines are comments",
            )
            .into());
        }
        let mut score = score_from_signs(source_name, "hamnosys", read, warnings);
        score.notation = "hamnosys";
        Ok(score)
    }
}

fn too_large(text: &str) -> Result<(), Diagnostics> {
    if text.len() > MAX_BYTES {
        return Err(Diagnostic::error(
            None,
            format!(
                "the file is {} bytes, more than the limit of {MAX_BYTES} bytes",
                text.len()
            ),
        )
        .into());
    }
    Ok(())
}

/// Reads every sign (line) of a file on its own, so one defective sign does not hide the
/// others (for coverage reports); a sign is named as in the file's score.
pub fn parse_signs(source_name: &str, text: &str) -> Result<Vec<SignResult>, Diagnostics> {
    too_large(text)?;
    let all: Vec<Line> = lines(text).collect();
    if all.len() > MAX_SIGNS {
        return Err(Diagnostic::error(
            all[MAX_SIGNS].line_span,
            format!("more than {MAX_SIGNS} signs in one file"),
        )
        .into());
    }
    let stem = std::path::Path::new(source_name)
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("sign")
        .to_string();
    let mut out = Vec::new();
    let mut seen = std::collections::HashMap::<String, usize>::new();
    for (i, l) in all.iter().enumerate() {
        let base = match l.gloss {
            Some(g) => g.to_string(),
            None if all.len() == 1 => stem.clone(),
            None => format!("{stem}#{}", i + 1),
        };
        let n = seen.entry(base.clone()).or_insert(0);
        *n += 1;
        let name = if *n > 1 { format!("{base}#{n}") } else { base };
        let mut errors = Vec::new();
        let mut warnings = Vec::new();
        let mut body = None;
        if l.string.trim().is_empty() {
            errors.push(Diagnostic::error(
                l.span,
                format!("the sign `{name}` has no HamNoSys string after its tab"),
            ));
        } else if let Some(g) = read_string(l.gloss, l.string, l.span, &mut errors, &mut warnings) {
            let mut lw = lower::Lowerer::new(&mut warnings, &mut errors);
            body = lower::lower_sign(&g, &mut lw);
            lw.finish();
        }
        let result = match (errors.is_empty(), body) {
            (true, Some(body)) => Ok(one_sign_score(
                source_name,
                "hamnosys",
                &name,
                body,
                l.line_span,
                warnings,
            )),
            _ => Err(errors),
        };
        out.push(SignResult {
            source: source_name.to_string(),
            name,
            span: l.line_span,
            result,
        });
    }
    Ok(out)
}
