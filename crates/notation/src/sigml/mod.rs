//! SiGML (Signing Gesture Markup Language, the XML form of HamNoSys 4 used by the eSIGN
//! and Dicta-Sign projects) in its gestural form: `hamgestural_sign` elements with
//! postures (`handconfig`, `location_bodyarm`, `handconstellation`, …) and movements
//! (`directedmotion`, `circularmotion`, `rpt_motion`, …).
//!
//! A file is read into a small element tree ([`tree`]), every element is checked against
//! one table of where it may stand and which values it takes ([`schema`]), the signs are
//! read into their typed form ([`gsign::GSign`]) by one module per group of elements
//! ([`handshape`], [`location`], [`movement`], [`nonmanual`]), and [`lower`] turns each
//! into goals of the interface notation.  Each sign becomes a named action (its gloss); a
//! file of several signs plays them one after another unless one is picked.
//! `signing_ref` elements include other local files, relative to the file that refers to
//! them (never the network), to a bounded depth.

pub mod convert;
pub mod gsign;
pub mod handshape;
pub mod hns;
pub mod location;
pub mod lower;
pub mod movement;
pub mod nonmanual;
pub mod schema;
pub mod tree;
pub mod write_gestural;

use crate::score::{Block, Library, NamedAction, Node, Score};
use crate::{Includes, NotationParser};
use diag::{Diagnostic, Diagnostics, Span};
use gsign::{Flags, GSign, Manual, Posture};
use tree::Element;

/// The SiGML parser.
#[derive(Clone, Copy, Debug, Default)]
pub struct Sigml;

/// Resource limits of the parser.
#[derive(Clone, Copy, Debug)]
pub struct Limits {
    pub max_bytes: usize,
    /// Deepest element nesting (`sigml` is depth 1).
    pub max_depth: usize,
    pub max_elements: usize,
    /// Most signs in one file (with its includes).
    pub max_signs: usize,
    /// How deep `signing_ref` includes may nest.
    pub max_include_depth: usize,
    /// Most diagnostics reported before giving up.
    pub max_diagnostics: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_bytes: 256 << 20,
            max_depth: 64,
            max_elements: 4_000_000,
            max_signs: 200_000,
            max_include_depth: 8,
            max_diagnostics: 100,
        }
    }
}

impl NotationParser for Sigml {
    fn name(&self) -> &'static str {
        "sigml"
    }

    fn extensions(&self) -> &'static [&'static str] {
        &[".sigml"]
    }

    fn recognises(&self, text: &str) -> bool {
        // The root element is <sigml>, after an optional declaration, comments, DOCTYPE.
        let mut t = xml::Tokenizer::new(text);
        for _ in 0..64 {
            match t.next() {
                Some(Ok(xml::Token::Start(s))) => return s.name == "sigml",
                Some(Ok(_)) => continue,
                _ => return false,
            }
        }
        false
    }

    fn parse(&self, source_name: &str, text: &str) -> Result<Score, Diagnostics> {
        self.parse_with(source_name, text, &mut crate::NoIncludes)
    }

    fn parse_with(
        &self,
        source_name: &str,
        text: &str,
        includes: &mut dyn Includes,
    ) -> Result<Score, Diagnostics> {
        parse_with_limits(source_name, text, includes, &Limits::default())
    }
}

/// A sign read from a file, with its name.
pub(crate) struct ReadSign {
    pub(crate) name: String,
    pub(crate) span: Span,
    pub(crate) body: Node,
}

/// Parses with explicit limits.
pub fn parse_with_limits(
    source_name: &str,
    text: &str,
    includes: &mut dyn Includes,
    limits: &Limits,
) -> Result<Score, Diagnostics> {
    let mut errors = Vec::new();
    let mut warnings = Vec::new();
    let mut signs = Vec::new();
    read_file(
        source_name,
        text,
        includes,
        limits,
        0,
        &mut signs,
        &mut errors,
        &mut warnings,
    );
    if errors.len() > limits.max_diagnostics {
        let n = errors.len();
        errors.truncate(limits.max_diagnostics);
        errors.push(Diagnostic::error(
            None,
            format!("{} more errors not shown", n - limits.max_diagnostics),
        ));
    }
    if !errors.is_empty() {
        let mut d = Diagnostics::new();
        for e in errors {
            d.push(e);
        }
        return Err(d);
    }
    if signs.is_empty() {
        return Err(Diagnostics::from(Diagnostic::error(
            Span::new(0, 1, 1),
            "the file has no signs: a SiGML file holds <hamgestural_sign> or <hns_sign> elements (or <signing_ref> to files that do)",
        )));
    }
    Ok(score_from_signs(source_name, "sigml", signs, warnings))
}

/// The score of a file's signs: one named action per sign (its gloss; the file's stem
/// for a lone sign without one, `stem#N` in a file of several; repeated names get `#N`),
/// and, for several signs, the action [`ALL_SIGNS`] that plays them in order (the start).
pub(crate) fn score_from_signs(
    source_name: &str,
    notation: &'static str,
    signs: Vec<ReadSign>,
    warnings: Vec<Diagnostic>,
) -> Score {
    let stem = std::path::Path::new(source_name)
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("sign")
        .to_string();
    let stem = stem.strip_suffix(".sigml").unwrap_or(&stem).to_string();
    let mut actions = Vec::new();
    let mut seen = std::collections::HashMap::<String, usize>::new();
    for (i, s) in signs.iter().enumerate() {
        let base = if s.name.is_empty() {
            if signs.len() == 1 {
                stem.clone()
            } else {
                format!("{stem}#{}", i + 1)
            }
        } else {
            s.name.clone()
        };
        let n = seen.entry(base.clone()).or_insert(0);
        *n += 1;
        let name = if *n > 1 { format!("{base}#{n}") } else { base };
        actions.push(NamedAction {
            name: Some(name),
            body: s.body.clone(),
            span: s.span,
        });
    }
    let mut start = (0, 0);
    if signs.len() > 1 {
        // The whole file, one sign after another.
        let all = Node::Seq(Block {
            children: signs.into_iter().map(|s| s.body).collect(),
            span: Span::new(0, 1, 1),
        });
        actions.push(NamedAction {
            name: Some(ALL_SIGNS.to_string()),
            body: all,
            span: Span::new(0, 1, 1),
        });
        start = (0, actions.len() - 1);
    }
    Score {
        source_name: source_name.to_string(),
        notation,
        world: None,
        libraries: vec![Library {
            name: None,
            actions,
            span: Span::new(0, 1, 1),
        }],
        start,
        warnings,
    }
}

/// The name of the action that plays every sign of a file in order.
pub const ALL_SIGNS: &str = "(all signs)";

#[allow(clippy::too_many_arguments)]
fn read_file(
    name: &str,
    text: &str,
    includes: &mut dyn Includes,
    limits: &Limits,
    depth: usize,
    signs: &mut Vec<ReadSign>,
    errors: &mut Vec<Diagnostic>,
    warnings: &mut Vec<Diagnostic>,
) {
    let root = match checked_root(text, limits) {
        Ok(r) => r,
        Err(e) => {
            errors.extend(e);
            return;
        }
    };
    let mut lw = lower::Lowerer::new(warnings, errors);
    for e in &root.children {
        if lw.errors.len() > limits.max_diagnostics {
            break;
        }
        match e.name {
            "signing_ref" => include(
                e,
                name,
                includes,
                limits,
                depth,
                lw.errors,
                lw.warnings,
                &mut |n, t, inc, errs, warns| {
                    read_file(n, t, inc, limits, depth + 1, signs, errs, warns)
                },
            ),
            _ => {
                if signs.len() >= limits.max_signs {
                    lw.errors.push(Diagnostic::error(
                        e.span,
                        format!("more than {} signs in one file", limits.max_signs),
                    ));
                    break;
                }
                let g = if e.name == "hns_sign" {
                    hns::read_sign(e, lw.errors, lw.warnings)
                } else {
                    read_sign(e, lw.errors)
                };
                if let Some(g) = g {
                    let before = lw.errors.len();
                    if let Some(body) = lower::lower_sign(&g, &mut lw) {
                        if lw.errors.len() == before {
                            signs.push(ReadSign {
                                name: g.gloss.clone().unwrap_or_default(),
                                span: g.span,
                                body,
                            });
                        }
                    }
                }
            }
        }
    }
    lw.finish();
}

/// The file's root element, its size and every gestural element checked (the
/// `<hns_sign>` symbols are checked by their reader).
fn checked_root<'a>(text: &'a str, limits: &Limits) -> Result<Element<'a>, Vec<Diagnostic>> {
    if text.len() > limits.max_bytes {
        return Err(vec![Diagnostic::error(
            None,
            format!(
                "the file is {} bytes, more than the limit of {} bytes",
                text.len(),
                limits.max_bytes
            ),
        )]);
    }
    let root = tree::parse(text, limits).map_err(|e| vec![e])?;
    if root.name != "sigml" {
        return Err(vec![Diagnostic::error(
            root.span,
            format!(
                "the root element is <{}>; a SiGML file's root element is <sigml>",
                root.name
            ),
        )]);
    }
    let mut schema_errors = Vec::new();
    walk_gestural(&root, &mut |e| {
        if schema_errors.len() <= limits.max_diagnostics {
            schema::check(e, &mut schema_errors);
        }
    });
    if schema_errors.is_empty() {
        Ok(root)
    } else {
        Err(schema_errors)
    }
}

/// Reads an included file: `(name, text, includes, errors, warnings)`.
type ReadIncluded<'r> =
    dyn FnMut(&str, &str, &mut dyn Includes, &mut Vec<Diagnostic>, &mut Vec<Diagnostic>) + 'r;

/// Follows a `<signing_ref>`: reads the included file through `includes` and gives it to
/// `read` (its own errors and warnings); what it reports is said again at the reference,
/// naming the place in the included file.
#[allow(clippy::too_many_arguments)]
fn include(
    e: &Element<'_>,
    name: &str,
    includes: &mut dyn Includes,
    limits: &Limits,
    depth: usize,
    errors: &mut Vec<Diagnostic>,
    warnings: &mut Vec<Diagnostic>,
    read: &mut ReadIncluded<'_>,
) {
    let Some(r) = e.value("ref").or_else(|| e.value("href")) else {
        errors.push(Diagnostic::error(
            e.span,
            "<signing_ref> needs the file it refers to (attribute `ref`)",
        ));
        return;
    };
    if depth >= limits.max_include_depth {
        errors.push(Diagnostic::error(
            e.span,
            format!(
                "signing_ref includes nest more than {} deep (a file that includes itself?)",
                limits.max_include_depth
            ),
        ));
        return;
    }
    let r = match e.value("base") {
        Some(b) if !b.is_empty() => format!("{}/{}", b.trim_end_matches('/'), r),
        _ => r.to_string(),
    };
    match includes.read(name, &r) {
        Ok((inc_name, inc_text)) => {
            let mut inc_errors = Vec::new();
            let mut inc_warnings = Vec::new();
            read(
                &inc_name,
                &inc_text,
                includes,
                &mut inc_errors,
                &mut inc_warnings,
            );
            for d in inc_errors.into_iter().chain(inc_warnings) {
                let at = d
                    .span
                    .map(|s| format!("{inc_name}:{}:{}", s.line, s.col))
                    .unwrap_or(inc_name.clone());
                let m = format!("in {at} (included here): {}", d.message);
                let is_error = d.is_error();
                let mut nd = if is_error {
                    Diagnostic::error(e.span, m)
                } else {
                    Diagnostic::warning(e.span, m)
                };
                nd.help = d.help;
                if is_error {
                    errors.push(nd);
                } else {
                    warnings.push(nd);
                }
            }
        }
        Err(msg) => errors.push(Diagnostic::error(
            e.attr("ref")
                .or_else(|| e.attr("href"))
                .map_or(e.span, |a| a.value_span),
            format!("cannot include `{r}`: {msg}"),
        )),
    }
}

/// Visits the elements of the gestural form: an `<hns_sign>`'s symbols are checked by
/// the HamNoSys reader instead.
fn walk_gestural<'a>(root: &Element<'a>, f: &mut impl FnMut(&Element<'a>)) {
    let mut stack = vec![root];
    while let Some(e) = stack.pop() {
        f(e);
        if e.name != "hns_sign" {
            stack.extend(e.children.iter().rev());
        }
    }
}

/// Reads a posture element.
pub(crate) fn read_posture(e: &Element<'_>, errors: &mut Vec<Diagnostic>) -> Option<Posture> {
    Some(match e.name {
        "handconfig" => Posture::Hand(handshape::read(e)),
        "split_handconfig" => {
            let v: Vec<_> = e.children.iter().map(handshape::read).collect();
            if v.len() != 2 {
                errors.push(Diagnostic::error(e.span, format!("<split_handconfig> needs two <handconfig> (the dominant hand's, then the other's), not {}", v.len())));
                return None;
            }
            Posture::SplitHand(v[0].clone(), v[1].clone())
        }
        "location_bodyarm" | "location_hand" => {
            if e.name == "location_bodyarm" && e.value("location").is_none() {
                errors.push(Diagnostic::error(
                    e.span,
                    "<location_bodyarm> needs a location (attribute `location`, e.g. `location=\"chin\"`); leave the element out for neutral space",
                ));
                return None;
            }
            Posture::Loc(location::loc(e))
        }
        "split_location" => {
            let v: Vec<_> = e.children.iter().map(location::loc).collect();
            if v.len() != 2 {
                errors.push(Diagnostic::error(e.span, format!("<split_location> needs two locations (the dominant hand's, then the other's), not {}", v.len())));
                return None;
            }
            Posture::SplitLoc(v[0].clone(), v[1].clone())
        }
        "handconstellation" => {
            let hands = e
                .children
                .iter()
                .filter(|c| c.name == "location_hand")
                .count();
            if hands == 1 || hands > 2 {
                errors.push(Diagnostic::error(e.span, format!("<handconstellation> names the touching parts of both hands (two <location_hand>) or none, not {hands}")));
                return None;
            }
            Posture::Constellation(location::constellation(e))
        }
        _ => return None,
    })
}

fn read_manual(e: &Element<'_>, errors: &mut Vec<Diagnostic>) -> Option<Manual> {
    let flags = Flags {
        both_hands: e.flag("both_hands"),
        lr_symm: e.flag("lr_symm"),
        ud_symm: e.flag("ud_symm"),
        oi_symm: e.flag("oi_symm"),
        outofphase: e.flag("outofphase"),
        nondominant: e.flag("nondominant"),
        holdover: e.flag("holdover"),
    };
    let mut m = Manual {
        span: e.span,
        flags,
        parts: Vec::new(),
        postures: Vec::new(),
        motions: Vec::new(),
    };
    let nested = e.children.iter().any(|c| c.name == "sign_manual");
    if nested {
        if let Some(c) = e.children.iter().find(|c| c.name != "sign_manual") {
            errors.push(Diagnostic::error(c.span, format!("<{}> stands beside nested <sign_manual> parts; a <sign_manual> holds either parts or postures and movements", c.name)));
            return None;
        }
        for c in &e.children {
            let mut part = read_manual(c, errors)?;
            // Flags of the whole apply to parts that set none of their own.
            if part.flags == Flags::default() {
                part.flags = flags;
            }
            m.parts.push(part);
        }
        return Some(m);
    }
    let mut seen_motion = false;
    for c in &e.children {
        if schema::is_posture(c.name) {
            if seen_motion {
                errors.push(
                    Diagnostic::error(c.span, format!("<{}> comes after a movement; a sign's postures come before its first movement", c.name))
                        .with_help("to change posture during the sign, use <tgt_motion> with <changeposture/> and the new posture"),
                );
                return None;
            }
            m.postures.push(read_posture(c, errors)?);
        } else {
            seen_motion = true;
            m.motions.push(movement::read(c, errors)?);
        }
    }
    if m.postures.is_empty() && m.motions.is_empty() {
        errors.push(Diagnostic::error(
            e.span,
            "<sign_manual> is empty: it needs a handshape (<handconfig>) and usually a location",
        ));
        return None;
    }
    Some(m)
}

fn read_sign(e: &Element<'_>, errors: &mut Vec<Diagnostic>) -> Option<GSign> {
    let manuals: Vec<&Element> = e
        .children
        .iter()
        .filter(|c| c.name == "sign_manual")
        .collect();
    if manuals.len() > 1 {
        errors.push(Diagnostic::error(
            manuals[1].span,
            "a sign has one <sign_manual> (nest parts of a compound inside it)",
        ));
        return None;
    }
    let manual = match manuals.first() {
        Some(m) => Some(read_manual(m, errors)?),
        None => None,
    };
    let nonmanual = e
        .children
        .iter()
        .filter(|c| c.name == "sign_nonmanual")
        .flat_map(|c| nonmanual::read(c))
        .collect();
    Some(GSign {
        span: e.span,
        gloss: e
            .value("gloss")
            .map(str::to_string)
            .filter(|g| !g.trim().is_empty()),
        speed: e.value("speed").and_then(|v| v.trim().parse().ok()),
        manual,
        nonmanual,
    })
}

/// The typed signs of a file, not lowered (for conversion): the tree and schema checks of
/// [`parse_with_limits`], then each `<hamgestural_sign>` or `<hns_sign>` read into its
/// [`GSign`]; `signing_ref` includes are followed.  The warnings are the readers' (the
/// HamNoSys grammar's); any error is the `Err`.
pub fn read_gsigns(
    source_name: &str,
    text: &str,
    includes: &mut dyn Includes,
    limits: &Limits,
) -> Result<(Vec<GSign>, Vec<Diagnostic>), Diagnostics> {
    let mut errors = Vec::new();
    let mut warnings = Vec::new();
    let mut signs = Vec::new();
    gsigns_of(
        source_name,
        text,
        includes,
        limits,
        0,
        &mut signs,
        &mut errors,
        &mut warnings,
    );
    if !errors.is_empty() {
        let n = errors.len();
        let mut d = Diagnostics::new();
        for e in errors.into_iter().take(limits.max_diagnostics) {
            d.push(e);
        }
        if n > limits.max_diagnostics {
            d.push(Diagnostic::error(
                None,
                format!("{} more errors not shown", n - limits.max_diagnostics),
            ));
        }
        return Err(d);
    }
    if signs.is_empty() {
        return Err(Diagnostics::from(Diagnostic::error(
            Span::new(0, 1, 1),
            "the file has no signs: a SiGML file holds <hamgestural_sign> or <hns_sign> elements (or <signing_ref> to files that do)",
        )));
    }
    Ok((signs, warnings))
}

#[allow(clippy::too_many_arguments)]
fn gsigns_of(
    name: &str,
    text: &str,
    includes: &mut dyn Includes,
    limits: &Limits,
    depth: usize,
    signs: &mut Vec<GSign>,
    errors: &mut Vec<Diagnostic>,
    warnings: &mut Vec<Diagnostic>,
) {
    let root = match checked_root(text, limits) {
        Ok(r) => r,
        Err(e) => {
            errors.extend(e);
            return;
        }
    };
    for e in &root.children {
        if errors.len() > limits.max_diagnostics {
            break;
        }
        if e.name == "signing_ref" {
            include(
                e,
                name,
                includes,
                limits,
                depth,
                errors,
                warnings,
                &mut |n, t, inc, errs, warns| {
                    gsigns_of(n, t, inc, limits, depth + 1, signs, errs, warns)
                },
            );
            continue;
        }
        if signs.len() >= limits.max_signs {
            errors.push(Diagnostic::error(
                e.span,
                format!("more than {} signs in one file", limits.max_signs),
            ));
            break;
        }
        let g = if e.name == "hns_sign" {
            hns::read_sign(e, errors, warnings)
        } else {
            read_sign(e, errors)
        };
        if let Some(g) = g {
            signs.push(g);
        }
    }
}

/// The score of one sign read on its own (for coverage reports).
pub(crate) fn one_sign_score(
    source_name: &str,
    notation: &'static str,
    name: &str,
    body: Node,
    span: Span,
    warnings: Vec<Diagnostic>,
) -> Score {
    Score {
        source_name: source_name.to_string(),
        notation,
        world: None,
        libraries: vec![Library {
            name: None,
            actions: vec![NamedAction {
                name: Some(name.to_string()),
                body,
                span,
            }],
            span,
        }],
        start: (0, 0),
        warnings,
    }
}

/// One sign of a file read on its own (for coverage reports): its name, where it starts,
/// and its score (one action) or the errors that stop it.
#[derive(Debug)]
pub struct SignResult {
    /// The file the sign is in (an included file's name for signs of `signing_ref`s).
    pub source: String,
    pub name: String,
    pub span: Span,
    pub result: Result<Score, Vec<Diagnostic>>,
}

/// Reads every sign of a file separately, so one defective sign does not hide the others.
/// Errors that concern the whole file (not well-formed XML, not SiGML) are the `Err`.
pub fn parse_signs(
    source_name: &str,
    text: &str,
    includes: &mut dyn Includes,
    limits: &Limits,
) -> Result<Vec<SignResult>, Diagnostics> {
    let mut out = Vec::new();
    signs_of(source_name, text, includes, limits, 0, &mut out)?;
    Ok(out)
}

fn signs_of(
    source_name: &str,
    text: &str,
    includes: &mut dyn Includes,
    limits: &Limits,
    depth: usize,
    out: &mut Vec<SignResult>,
) -> Result<(), Diagnostics> {
    if text.len() > limits.max_bytes {
        return Err(Diagnostic::error(
            None,
            format!(
                "the file is {} bytes, more than the limit of {} bytes",
                text.len(),
                limits.max_bytes
            ),
        )
        .into());
    }
    let root = tree::parse(text, limits).map_err(Diagnostics::from)?;
    if root.name != "sigml" {
        return Err(Diagnostic::error(
            root.span,
            format!(
                "the root element is <{}>; a SiGML file's root element is <sigml>",
                root.name
            ),
        )
        .into());
    }
    let mut root_errors = Vec::new();
    schema::check(&root, &mut root_errors);
    if let Some(e) = root_errors.into_iter().next() {
        return Err(e.into());
    }
    let stem = std::path::Path::new(source_name)
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("sign")
        .to_string();
    for (i, e) in root.children.iter().enumerate() {
        if out.len() >= limits.max_signs {
            return Err(Diagnostic::error(
                e.span,
                format!("more than {} signs in one file", limits.max_signs),
            )
            .into());
        }
        match e.name {
            "signing_ref" => {
                let Some(r) = e.value("ref").or_else(|| e.value("href")) else {
                    continue;
                };
                if depth >= limits.max_include_depth {
                    continue;
                }
                if let Ok((n, t)) = includes.read(source_name, r) {
                    if let Err(d) = signs_of(&n, &t, includes, limits, depth + 1, out) {
                        out.push(SignResult {
                            source: n,
                            name: r.to_string(),
                            span: e.span,
                            result: Err(d.iter().cloned().collect()),
                        });
                    }
                }
            }
            _ => {
                let name = e
                    .value("gloss")
                    .map(str::to_string)
                    .filter(|g| !g.trim().is_empty())
                    .unwrap_or_else(|| format!("{stem}#{}", i + 1));
                let mut errors = Vec::new();
                walk_gestural(e, &mut |x| {
                    if errors.len() <= limits.max_diagnostics {
                        schema::check(x, &mut errors);
                    }
                });
                let mut warnings = Vec::new();
                let mut body = None;
                if errors.is_empty() {
                    let g = if e.name == "hns_sign" {
                        hns::read_sign(e, &mut errors, &mut warnings)
                    } else {
                        read_sign(e, &mut errors)
                    };
                    if let Some(g) = g {
                        let mut lw = lower::Lowerer::new(&mut warnings, &mut errors);
                        body = lower::lower_sign(&g, &mut lw);
                        lw.finish();
                    }
                }
                let result = match (errors.is_empty(), body) {
                    (true, Some(body)) => Ok(one_sign_score(
                        source_name,
                        "sigml",
                        &name,
                        body,
                        e.span,
                        warnings,
                    )),
                    _ => Err(errors),
                };
                out.push(SignResult {
                    source: source_name.to_string(),
                    name,
                    span: e.span,
                    result,
                });
            }
        }
    }
    Ok(())
}
