//! HamNoSys 4 in its token forms: H-SiGML (`<hns_sign>` with `<hamnosys_manual>` holding
//! one empty element per symbol, `<hamflathand/>`), HamNoSys Unicode text (the HamNoSys
//! font's code points) and ASCII symbol names (`hamflathand hamextfingeru …`).  All three
//! become [`parse::Tok`] strings, and one recursive-descent parser ([`parse`]) turns them
//! into the same typed sign ([`GSign`]) the gestural parser produces, so both share one
//! lowering.  [`write`] goes the other way, for `gebaar convert`.

pub mod parse;
pub mod tokens;
pub mod write;

use super::gsign::{GSign, NonManualItem, Tier};
use super::tree::Element;
use diag::{edit_distance, Diagnostic, LineCursor, Span};
use parse::Tok;
use tokens::SYMBOLS;

/// Most symbols in one sign.
pub const MAX_TOKENS: usize = 10_000;

fn closest_name(word: &str) -> Option<&'static str> {
    if word.len() > 64 {
        return None;
    }
    SYMBOLS
        .names()
        .map(|n| (edit_distance(word, n), n))
        .filter(|(d, n)| *d <= (n.len() / 4).max(2))
        .min()
        .map(|(_, n)| n)
}

/// A symbol by its SiGML name (aliases included), with a "did you mean" message.
pub fn token_by_name(name: &str, span: Span) -> Result<Tok, Diagnostic> {
    match SYMBOLS.by_name(name) {
        Some(id) => {
            let s = SYMBOLS.get(id);
            Ok(Tok {
                kind: s.kind,
                name: s.name,
                span,
            })
        }
        None => {
            let hint = closest_name(name)
                .map(|c| format!(" (did you mean <{c}/>?)"))
                .unwrap_or_default();
            Err(Diagnostic::error(
                span,
                format!("<{name}/> is not a HamNoSys 4 symbol{hint}"),
            )
            .with_help("the symbols are listed in docs/hamnosys.md (names as in SiGML: hamflathand, hamextfingeru, …)")
            .with_kind("hamnosys token"))
        }
    }
}

/// The symbols of a `<hamnosys_manual>`.
fn element_tokens(e: &Element<'_>, errors: &mut Vec<Diagnostic>) -> Vec<Tok> {
    let mut out = Vec::new();
    if e.children.len() > MAX_TOKENS {
        errors.push(Diagnostic::error(
            e.span,
            format!(
                "the sign has {} symbols, more than the limit of {MAX_TOKENS}",
                e.children.len()
            ),
        ));
        return out;
    }
    for c in &e.children {
        if let Some(a) = c.attrs.first() {
            errors.push(Diagnostic::error(
                a.name_span,
                format!(
                    "<{}/> takes no attributes; `{}` is not accepted",
                    c.name, a.name
                ),
            ));
            continue;
        }
        if !c.children.is_empty() {
            errors.push(Diagnostic::error(
                c.children[0].span,
                format!("<{}/> is a HamNoSys symbol and holds no elements", c.name),
            ));
            continue;
        }
        match token_by_name(c.name, c.span) {
            Ok(t) => out.push(t),
            Err(d) => errors.push(d),
        }
        if errors.len() > 100 {
            break;
        }
    }
    out
}

/// The tier a `hnm_*` element belongs to, and the gestural element kind it becomes.
pub(crate) fn hnm_kind(name: &str) -> Option<(&'static str, &'static str)> {
    Some(match name {
        "hnm_mouthpicture" => ("mouthing_tier", "mouth_picture"),
        "hnm_mouthgesture" => ("mouthing_tier", "mouth_gesture"),
        "hnm_eyebrows" => ("facialexpr_tier", "eye_brows"),
        "hnm_eyelids" => ("facialexpr_tier", "eye_lids"),
        "hnm_nose" => ("facialexpr_tier", "nose"),
        "hnm_eyegaze" => ("eyegaze_tier", "eye_gaze"),
        "hnm_head" => ("head_tier", "head_movement"),
        "hnm_shoulder" => ("shoulder_tier", "shoulder_movement"),
        "hnm_body" => ("body_tier", "body_movement"),
        "hnm_extra" => ("extra_tier", "extra_movement"),
        _ => return None,
    })
}

/// The `hnm_*` name of a gestural non-manual element kind.
pub fn hnm_name(kind: &str) -> Option<&'static str> {
    Some(match kind {
        "mouth_picture" => "hnm_mouthpicture",
        "mouth_gesture" => "hnm_mouthgesture",
        "eye_brows" => "hnm_eyebrows",
        "eye_lids" => "hnm_eyelids",
        "nose" => "hnm_nose",
        "eye_gaze" => "hnm_eyegaze",
        "head_movement" => "hnm_head",
        "shoulder_movement" => "hnm_shoulder",
        "body_movement" => "hnm_body",
        "extra_movement" => "hnm_extra",
        _ => return None,
    })
}

const HNM_NAMES: &str = "hnm_mouthpicture, hnm_mouthgesture, hnm_eyebrows, hnm_eyelids, hnm_nose, hnm_eyegaze, hnm_head, hnm_shoulder, hnm_body, hnm_extra";

/// The tiers of a `<hamnosys_nonmanual>`: each item on its tier, one after another.
fn nonmanual(e: &Element<'_>, errors: &mut Vec<Diagnostic>) -> Vec<Tier> {
    let mut tiers: Vec<Tier> = Vec::new();
    for c in &e.children {
        let Some((tier, kind)) = hnm_kind(c.name) else {
            errors.push(Diagnostic::error(
                c.span,
                format!(
                    "<{}> cannot stand inside <hamnosys_nonmanual>; accepted there: {HNM_NAMES}",
                    c.name
                ),
            ));
            continue;
        };
        let mut code = None;
        let mut speed = None;
        let mut amount = None;
        for a in &c.attrs {
            match a.name {
                "tag" | "picture" => code = Some(a.value.to_string()),
                "speed" => speed = a.value.trim().parse().ok(),
                "amount" => amount = a.value.trim().parse().ok(),
                _ => errors.push(Diagnostic::error(
                    a.name_span,
                    format!("unknown attribute `{}` on <{}>; accepted: tag (picture for a mouth picture), speed, amount", a.name, c.name),
                )),
            }
        }
        let Some(code) = code else {
            errors.push(Diagnostic::error(
                c.span,
                format!(
                    "<{}> needs its code (attribute `tag`, e.g. `tag=\"RB\"`)",
                    c.name
                ),
            ));
            continue;
        };
        let item = NonManualItem {
            span: c.span,
            kind,
            code,
            amount,
            speed,
        };
        match tiers.iter_mut().find(|t| t.name == tier) {
            Some(t) => t.steps.push(vec![item]),
            None => tiers.push(Tier {
                span: c.span,
                name: tier,
                steps: vec![vec![item]],
            }),
        }
    }
    tiers
}

/// Reads an `<hns_sign>` into the typed sign.
pub fn read_sign(
    e: &Element<'_>,
    errors: &mut Vec<Diagnostic>,
    warnings: &mut Vec<Diagnostic>,
) -> Option<GSign> {
    let before = errors.len();
    let mut manual = None;
    let mut tiers = Vec::new();
    let mut seen_manual = false;
    for c in &e.children {
        match c.name {
            "hamnosys_manual" => {
                if seen_manual {
                    errors.push(Diagnostic::error(
                        c.span,
                        "a sign has one <hamnosys_manual>",
                    ));
                    continue;
                }
                seen_manual = true;
                let toks = element_tokens(c, errors);
                if errors.len() > before {
                    continue;
                }
                // Where the manual part ends: its last symbol (or the element).
                let end = c.children.last().map_or(c.span, |l| l.span);
                manual = parse::parse_manual(&toks, c.span, end, errors, warnings);
            }
            "hamnosys_nonmanual" => tiers.extend(nonmanual(c, errors)),
            other => errors.push(Diagnostic::error(
                c.span,
                format!("<{other}> cannot stand inside <hns_sign>; accepted there: hamnosys_nonmanual, hamnosys_manual"),
            )),
        }
    }
    if errors.len() > before {
        return None;
    }
    if !seen_manual {
        errors.push(Diagnostic::error(
            e.span,
            "<hns_sign> has no <hamnosys_manual>: the sign's HamNoSys symbols go there",
        ));
        return None;
    }
    Some(GSign {
        span: e.span,
        gloss: e
            .value("gloss")
            .map(str::to_string)
            .filter(|g| !g.trim().is_empty()),
        speed: e.value("speed").and_then(|v| v.trim().parse().ok()),
        manual: Some(manual?),
        nonmanual: tiers,
    })
}

/// Splits a HamNoSys string into symbols: HamNoSys font code points, or ASCII symbol names
/// (`hamflathand`, or without the `ham` prefix) separated by spaces or commas.  `base`:
/// where `text` starts in its file (line and column of its first character).
pub fn text_tokens(text: &str, base: Span, errors: &mut Vec<Diagnostic>) -> Vec<Tok> {
    let mut out = Vec::new();
    let mut cursor = LineCursor::new();
    let at = |cursor: &mut LineCursor, off: usize| {
        let s = cursor.span(text, off);
        if s.line == 1 {
            Span::new(base.offset + off, base.line, base.col + s.col - 1)
        } else {
            Span::new(base.offset + off, base.line + s.line - 1, s.col)
        }
    };
    let mut chars = text.char_indices().peekable();
    while let Some((i, c)) = chars.next() {
        if errors.len() > 100 {
            break;
        }
        if out.len() > MAX_TOKENS {
            errors.push(Diagnostic::error(
                at(&mut cursor, i),
                format!("more than {MAX_TOKENS} symbols in one sign"),
            ));
            break;
        }
        if c.is_whitespace() || c == ',' {
            continue;
        }
        if c.is_ascii_alphanumeric() || c == '_' {
            let mut end = i + 1;
            while let Some(&(j, d)) = chars.peek() {
                if d.is_ascii_alphanumeric() || d == '_' {
                    end = j + 1;
                    chars.next();
                } else {
                    break;
                }
            }
            let word = &text[i..end];
            let span = at(&mut cursor, i);
            let full;
            let name = if word.starts_with("ham") {
                word
            } else {
                full = format!("ham{word}");
                &full
            };
            match token_by_name(name, span) {
                Ok(t) => out.push(t),
                Err(mut d) => {
                    d.message = format!(
                        "`{}` is not a HamNoSys 4 symbol name{}",
                        diag::clip(word, 40),
                        closest_name(name)
                            .map(|c| format!(" (did you mean `{c}`?)"))
                            .unwrap_or_default()
                    );
                    errors.push(d);
                }
            }
            continue;
        }
        match SYMBOLS.by_code(c) {
            Some(id) => {
                let s = SYMBOLS.get(id);
                out.push(Tok {
                    kind: s.kind,
                    name: s.name,
                    span: at(&mut cursor, i),
                });
            }
            None => errors.push(
                Diagnostic::error(
                    at(&mut cursor, i),
                    format!(
                        "U+{:04X} `{}` is not a HamNoSys 4 symbol",
                        c as u32,
                        c.escape_debug()
                    ),
                )
                .with_help("HamNoSys text uses the HamNoSys font's code points U+E000–U+E0F1, or the symbols' ASCII names (hamflathand …)")
                .with_kind("hamnosys token"),
            ),
        }
    }
    out
}
