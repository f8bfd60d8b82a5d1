//! Converting signs between their written forms: gestural SiGML, H-SiGML (HamNoSys
//! symbols as elements) and HamNoSys text (`.hns`: one sign a line, `GLOSS<TAB>string`).
//!
//! [`read_signs`] reads any of them into typed signs ([`GSign`]), telling the form by
//! the content; [`to_gestural`], [`to_hns_sigml`] and [`to_hamnosys_text`] write them.
//! The gestural form is written exactly (reading it back gives the same signs); the
//! HamNoSys forms say less than the gestural one, and every value they cannot say is
//! written as the nearest one they can, with a warning at its element (see
//! [`super::hns::write`]).  The text form carries the manual part only.

use super::gsign::GSign;
use super::hns;
use super::{read_gsigns, write_gestural, Limits, Sigml};
use crate::{Includes, NoIncludes, NotationParser};
use diag::{Diagnostic, Diagnostics, Span};

/// Most signs (lines) read from one HamNoSys text.
pub const MAX_TEXT_SIGNS: usize = crate::hamnosys::MAX_SIGNS;

/// The forms a sign is written in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Form {
    /// Gestural SiGML (`<hamgestural_sign>`).
    Gestural,
    /// H-SiGML (`<hns_sign>` with one element per HamNoSys symbol).
    HnsSigml,
    /// HamNoSys text in the HamNoSys font's code points.
    HamNoSys,
    /// HamNoSys text in ASCII symbol names (`hamflathand hamextfingeru …`).
    HamNoSysAscii,
}

impl Form {
    pub const ALL: [Form; 4] = [
        Form::Gestural,
        Form::HnsSigml,
        Form::HamNoSys,
        Form::HamNoSysAscii,
    ];

    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Form::Gestural => "gestural",
            Form::HnsSigml => "hns-sigml",
            Form::HamNoSys => "hamnosys",
            Form::HamNoSysAscii => "hamnosys-ascii",
        }
    }

    pub fn from_name(s: &str) -> Option<Form> {
        Form::ALL.into_iter().find(|f| f.name() == s)
    }
}

/// Reads the signs of a file in any of the forms: SiGML (gestural or H-SiGML signs, or
/// both; `signing_ref` includes are not followed) or HamNoSys text.
pub fn read_signs(
    source_name: &str,
    text: &str,
) -> Result<(Vec<GSign>, Vec<Diagnostic>), Diagnostics> {
    read_signs_with(source_name, text, &mut NoIncludes)
}

/// [`read_signs`], following SiGML `signing_ref` includes through `includes`.
pub fn read_signs_with(
    source_name: &str,
    text: &str,
    includes: &mut dyn Includes,
) -> Result<(Vec<GSign>, Vec<Diagnostic>), Diagnostics> {
    if Sigml.recognises(text) {
        return read_gsigns(source_name, text, includes, &Limits::default());
    }
    if looks_like_hamnosys_text(text) || source_name.ends_with(".hns") {
        return read_hamnosys_text(text);
    }
    Err(Diagnostic::error(
        Span::new(0, 1, 1),
        "cannot tell which form this is: expected SiGML (a <sigml> root element, gestural or H-SiGML signs) or HamNoSys text (one sign a line: GLOSS<TAB>HamNoSys symbols)",
    )
    .into())
}

/// Whether a text's first sign line holds HamNoSys code points or begins (after its
/// gloss) with a symbol name (the `.hns` notation's content test).
pub fn looks_like_hamnosys_text(text: &str) -> bool {
    crate::hamnosys::HamNoSys.recognises(text)
}

/// Reads HamNoSys text (`.hns`) with the `.hns` notation's reader.
fn read_hamnosys_text(text: &str) -> Result<(Vec<GSign>, Vec<Diagnostic>), Diagnostics> {
    let mut errors = Vec::new();
    let mut warnings = Vec::new();
    let signs = crate::hamnosys::read_signs(text, &mut errors, &mut warnings);
    if !errors.is_empty() {
        let mut d = Diagnostics::new();
        for e in errors.into_iter().take(101) {
            d.push(e);
        }
        return Err(d);
    }
    if signs.is_empty() {
        return Err(Diagnostic::error(
            Span::new(0, 1, 1),
            "the file has no signs: a HamNoSys text file holds one sign a line (`GLOSS<TAB>HamNoSys`); `#` lines are comments",
        )
        .into());
    }
    Ok((signs, warnings))
}

/// The names the parsers give a file's signs (their actions): the gloss; for a sign
/// without one the file's stem (a lone sign) or `stem#N`; a repeated name gets `#N`.
pub fn sign_names(source_name: &str, signs: &[GSign]) -> Vec<String> {
    let stem = std::path::Path::new(source_name)
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("sign");
    let stem = stem.strip_suffix(".sigml").unwrap_or(stem);
    let mut seen = std::collections::HashMap::<String, usize>::new();
    signs
        .iter()
        .enumerate()
        .map(|(i, g)| {
            let base = match &g.gloss {
                Some(g) => g.clone(),
                None if signs.len() == 1 => stem.to_string(),
                None => format!("{stem}#{}", i + 1),
            };
            let n = seen.entry(base.clone()).or_insert(0);
            *n += 1;
            if *n > 1 {
                format!("{base}#{n}")
            } else {
                base
            }
        })
        .collect()
}

/// The signs as a gestural SiGML document (exact: it reads back to the same signs).
pub fn to_gestural(signs: &[GSign]) -> String {
    write_gestural::document(signs)
}

/// The signs as an H-SiGML document; what HamNoSys cannot say is warned.
pub fn to_hns_sigml(signs: &[GSign], warnings: &mut Vec<Diagnostic>) -> String {
    hns::write::hns_document(signs, warnings)
}

/// The signs as HamNoSys text in code points, one a line (`GLOSS<TAB>string`, the gloss
/// and tab left out when there is none).  The text carries the manual part only: the
/// non-manual tiers (and the sign's speed) of a sign are dropped with one warning.
pub fn to_hamnosys_text(signs: &[GSign], warnings: &mut Vec<Diagnostic>) -> String {
    text_form(signs, warnings, false)
}

/// [`to_hamnosys_text`] with the symbols as ASCII names separated by spaces.
pub fn to_hamnosys_ascii(signs: &[GSign], warnings: &mut Vec<Diagnostic>) -> String {
    text_form(signs, warnings, true)
}

/// The signs in the given form.
pub fn write(signs: &[GSign], form: Form, warnings: &mut Vec<Diagnostic>) -> String {
    match form {
        Form::Gestural => to_gestural(signs),
        Form::HnsSigml => to_hns_sigml(signs, warnings),
        Form::HamNoSys => to_hamnosys_text(signs, warnings),
        Form::HamNoSysAscii => to_hamnosys_ascii(signs, warnings),
    }
}

fn text_form(signs: &[GSign], warnings: &mut Vec<Diagnostic>, ascii: bool) -> String {
    let mut out = String::new();
    for g in signs {
        let mut dropped = Vec::new();
        if g.nonmanual.iter().any(|t| !t.steps.is_empty()) {
            dropped.push("its non-manual tiers");
        }
        if g.speed.is_some() {
            dropped.push("its speed");
        }
        if !dropped.is_empty() {
            warnings.push(
                Diagnostic::warning(
                    g.span,
                    format!(
                        "the text form carries the manual part only: {} left out",
                        dropped.join(" and ")
                    ),
                )
                .with_kind(hns::write::WARNING_KIND),
            );
        }
        let toks = hns::write::sign_tokens(g, warnings);
        if toks.is_empty() {
            warnings.push(
                Diagnostic::warning(
                    g.span,
                    "a sign with no manual part has no HamNoSys text; left out",
                )
                .with_kind(hns::write::WARNING_KIND),
            );
            continue;
        }
        if let Some(gl) = &g.gloss {
            let mut clean: String = gl
                .chars()
                .map(|c| if c.is_control() { ' ' } else { c })
                .collect::<String>()
                .trim()
                .to_string();
            if clean.starts_with('#') {
                clean.insert(0, '_');
            }
            if clean != *gl {
                warnings.push(
                    Diagnostic::warning(
                        g.span,
                        format!(
                            "the gloss `{}` is written `{clean}` (a text line's gloss holds no tabs or line breaks, and does not begin with `#`)",
                            diag::clip(gl, 40)
                        ),
                    )
                    .with_kind(hns::write::WARNING_KIND),
                );
            }
            if !clean.is_empty() {
                out.push_str(&clean);
                out.push('\t');
            }
        }
        if ascii {
            out.push_str(&hns::write::ascii_names(&toks));
        } else {
            out.push_str(&hns::write::code_points(&toks));
        }
        out.push('\n');
    }
    out
}
