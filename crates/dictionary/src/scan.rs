//! What the index reads of each file: its text (bounded) and the names of its signs, one
//! function per notation.
//!
//! A new notation needs only a lister here — `fn(source_name, text) -> Result<Vec<SignName>,
//! String>` naming the signs of a file as that notation's parser names its actions — and
//! one line in [`INDEXERS`].  Files are matched to a lister by [`notation::detect`] (by
//! content, then by file-name ending), so the notation's parser must be in
//! [`notation::parsers`].

use std::path::Path;

/// One sign of a file, as a lister reports it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SignName {
    /// The gloss written in the file, trimmed; empty when the file gives none.
    pub gloss: String,
    /// The name of the sign's action in the parser's score (what the player looks up).
    pub action: String,
    /// The library holding the action (SignSTEP); `None` when the notation has none.
    pub library: Option<String>,
}

/// Lists the signs of a file: `source_name` is the name the file is parsed under (its
/// path as displayed), `text` its contents.  `Err` says why the file cannot be indexed.
pub type Lister = fn(source_name: &str, text: &str) -> Result<Vec<SignName>, String>;

/// A notation the dictionary indexes.
pub struct Indexer {
    /// [`notation::NotationParser::name`] of its parser.
    pub notation: &'static str,
    pub list: Lister,
}

/// Every notation the dictionary indexes.
pub static INDEXERS: &[Indexer] = &[
    Indexer {
        notation: "sigml",
        list: sigml_signs,
    },
    Indexer {
        notation: "signstep",
        list: signstep_signs,
    },
    Indexer {
        notation: "hamnosys",
        list: hamnosys_signs,
    },
];

/// The indexer of a notation, by name.
pub fn indexer(notation: &str) -> Option<&'static Indexer> {
    INDEXERS.iter().find(|i| i.notation == notation)
}

/// Whether a file name is one the index looks at: a file-name ending of a notation Gebaar
/// parses, or `.xml`, optionally followed by `.gz`; case does not matter.
pub(crate) fn is_candidate(path: &Path) -> bool {
    let Some(name) = path.file_name().and_then(|n| n.to_str()) else {
        // Non-UTF-8 names: judge by the extension bytes alone.
        return path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e.eq_ignore_ascii_case("sigml"));
    };
    let lower = name.to_ascii_lowercase();
    let lower = lower.strip_suffix(".gz").unwrap_or(&lower);
    lower.ends_with(".xml")
        || notation::parsers()
            .iter()
            .flat_map(|p| p.extensions())
            .any(|e| lower.ends_with(e) && lower.len() > e.len())
}

/// The stem users write after `@`: the file name without `.gz` and without the longest
/// notation ending (`HUIS.sigml` → `HUIS`, `zin.signstep.xml` → `zin`).
pub(crate) fn user_stem(path: &Path) -> String {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    strip_ending(&name).to_string()
}

/// `name` without `.gz` and its notation ending (case-insensitive), if any is left.
pub(crate) fn strip_ending(name: &str) -> &str {
    let mut rest = name;
    if rest.len() > 3 && rest.is_char_boundary(rest.len() - 3) {
        let (a, b) = rest.split_at(rest.len() - 3);
        if b.eq_ignore_ascii_case(".gz") {
            rest = a;
        }
    }
    let mut best = 0;
    for e in notation::parsers()
        .iter()
        .flat_map(|p| p.extensions())
        .copied()
        .chain([".xml"])
    {
        let n = rest.len();
        if e.len() > best
            && n > e.len()
            && rest.is_char_boundary(n - e.len())
            && rest[n - e.len()..].eq_ignore_ascii_case(e)
        {
            best = e.len();
        }
    }
    &rest[..rest.len() - best]
}

/// Reads a sign file's text as the player reads it: at most `limit` bytes (after gzip
/// decompression too), UTF-8 with or without a byte-order mark.
pub(crate) fn read_text(path: &Path, limit: u64) -> Result<String, String> {
    let raw = bounded::read(path, limit).map_err(|e| e.to_string())?;
    let bytes = if bounded::is_gzip(&raw) {
        bounded::gunzip(&raw, limit).map_err(|e| e.to_string())?
    } else {
        raw
    };
    if bytes.starts_with(&[0xFF, 0xFE]) || bytes.starts_with(&[0xFE, 0xFF]) {
        return Err("the file is UTF-16; sign files are read as UTF-8".to_string());
    }
    match String::from_utf8(bytes) {
        Ok(mut s) => {
            if s.starts_with('\u{feff}') {
                s.drain(..3);
            }
            Ok(s)
        }
        Err(e) => Err(format!(
            "the file is not valid UTF-8 (byte {})",
            e.utf8_error().valid_up_to()
        )),
    }
}

/// The stem the SiGML parser names unnamed signs after (exactly as
/// `notation::sigml::parse_with_limits` computes it from the source name).
fn sigml_parser_stem(source_name: &str) -> String {
    let stem = Path::new(source_name)
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("sign");
    stem.strip_suffix(".sigml").unwrap_or(stem).to_string()
}

/// SiGML: a cheap scan, not a parse.  The signs are the `hamgestural_sign` and `hns_sign`
/// elements below the root `sigml`; each is named as the SiGML parser names its action:
/// its `gloss`, or for a sign without one the file stem (one sign in the file) or
/// `STEM#N` (the N-th sign of several); a name met again gets `#2`, `#3`, ….  A file with
/// `signing_ref` includes is not indexed: its signs are named after the included files'
/// contents (index the included files themselves).
pub fn sigml_signs(source_name: &str, text: &str) -> Result<Vec<SignName>, String> {
    let mut tok = xml::Tokenizer::new(text);
    let mut lines = diag::LineCursor::new();
    let mut depth = 0usize;
    let mut glosses: Vec<String> = Vec::new();
    while let Some(t) = tok.next() {
        let t = t.map_err(|e| format!("{}: {}", lines.span(text, e.offset), e.message))?;
        match t {
            xml::Token::Start(st) => {
                if depth == 0 && st.name != "sigml" {
                    return Err(format!(
                        "the root element is <{}>; a SiGML file's root element is <sigml>",
                        st.name
                    ));
                }
                if depth == 1 {
                    match st.name {
                        "hamgestural_sign" | "hns_sign" => {
                            let mut gloss = String::new();
                            for a in st.attrs() {
                                if a.name == "gloss" {
                                    gloss = a
                                        .value()
                                        .map_err(|e| {
                                            format!("{}: {}", lines.span(text, e.offset), e.message)
                                        })?
                                        .into_owned();
                                }
                            }
                            glosses.push(gloss);
                        }
                        "signing_ref" => {
                            return Err(format!(
                                "{}: the file includes other files (<signing_ref>); it is not indexed, index the files it includes",
                                lines.span(text, st.offset)
                            ));
                        }
                        _ => {}
                    }
                }
                if !st.empty {
                    depth += 1;
                }
            }
            xml::Token::End { .. } => depth = depth.saturating_sub(1),
            _ => {}
        }
    }
    if glosses.is_empty() {
        return Err(
            "the file has no signs (<hamgestural_sign> elements below <sigml>)".to_string(),
        );
    }
    Ok(name_signs(source_name, glosses))
}

/// The action names the SiGML and HamNoSys parsers give a file's signs: the gloss, the
/// stem for a lone sign without one, `stem#N` among several; repeated names get `#N`.
fn name_signs(source_name: &str, glosses: Vec<String>) -> Vec<SignName> {
    let stem = sigml_parser_stem(source_name);
    let several = glosses.len() > 1;
    let mut seen = std::collections::HashMap::<String, usize>::new();
    let mut out = Vec::with_capacity(glosses.len());
    for (i, g) in glosses.into_iter().enumerate() {
        let written = !g.trim().is_empty();
        let base = if written {
            g.clone()
        } else if several {
            format!("{stem}#{}", i + 1)
        } else {
            stem.clone()
        };
        let n = seen.entry(base.clone()).or_insert(0);
        *n += 1;
        let action = if *n > 1 { format!("{base}#{n}") } else { base };
        out.push(SignName {
            gloss: if written {
                g.trim().to_string()
            } else {
                String::new()
            },
            action,
            library: None,
        });
    }
    out
}

/// HamNoSys text (`.hns`): one sign a line, its gloss before a tab.
pub fn hamnosys_signs(source_name: &str, text: &str) -> Result<Vec<SignName>, String> {
    let glosses: Vec<String> = notation::hamnosys::lines(text)
        .filter(|l| !l.string.trim().is_empty())
        .map(|l| l.gloss.unwrap_or("").to_string())
        .collect();
    if glosses.is_empty() {
        return Err("the file has no signs (one `GLOSS<TAB>HamNoSys` a line)".to_string());
    }
    Ok(name_signs(source_name, glosses))
}

/// SignSTEP: the named actions of every library (parsed by the SignSTEP parser); the
/// action name is the gloss.  An action name met again in the same library is listed once
/// (the player finds the first).
pub fn signstep_signs(source_name: &str, text: &str) -> Result<Vec<SignName>, String> {
    use notation::NotationParser;
    let score = notation::signstep::SignStep
        .parse(source_name, text)
        .map_err(|d| match d.iter().find(|d| d.is_error()) {
            Some(e) => e.to_string(),
            None => "the script does not parse".to_string(),
        })?;
    let mut out: Vec<SignName> = Vec::new();
    let mut seen = std::collections::HashSet::new();
    for lib in &score.libraries {
        for a in &lib.actions {
            let Some(name) = &a.name else { continue };
            if name.trim().is_empty() || !seen.insert((lib.name.clone(), name.clone())) {
                continue;
            }
            out.push(SignName {
                gloss: name.trim().to_string(),
                action: name.clone(),
                library: lib.name.clone(),
            });
        }
    }
    if out.is_empty() {
        return Err("the script has no named actions (<action name=\"…\">) to look up".to_string());
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(v: &[SignName]) -> Vec<(&str, &str)> {
        v.iter()
            .map(|s| (s.gloss.as_str(), s.action.as_str()))
            .collect()
    }

    const SIGN: &str = "<sign_manual><handconfig handshape=\"flat\"/></sign_manual>";

    #[test]
    fn sigml_names_agree_with_the_parser() {
        use notation::NotationParser;
        let text = format!(
            "<?xml version=\"1.0\"?><sigml><hamgestural_sign gloss=\"HUIS\">{SIGN}</hamgestural_sign>\
             <hamgestural_sign>{SIGN}</hamgestural_sign>\
             <hamgestural_sign gloss=\" \">{SIGN}</hamgestural_sign>\
             <hamgestural_sign gloss=\"HUIS\">{SIGN}</hamgestural_sign>\
             <hamgestural_sign gloss=\"A&amp;B\">{SIGN}</hamgestural_sign></sigml>"
        );
        let source = "dir/woorden.sigml";
        let listed = sigml_signs(source, &text).unwrap();
        assert_eq!(
            names(&listed),
            [
                ("HUIS", "HUIS"),
                ("", "woorden#2"),
                ("", "woorden#3"),
                ("HUIS", "HUIS#2"),
                ("A&B", "A&B")
            ]
        );
        let score = notation::sigml::Sigml.parse(source, &text).unwrap();
        for s in &listed {
            assert!(score.find_action(&s.action, None).is_some(), "{}", s.action);
        }
        // One sign without a gloss: the file stem.
        let one = format!("<sigml><hamgestural_sign>{SIGN}</hamgestural_sign></sigml>");
        let listed = sigml_signs("x/7.sigml.gz", &one).unwrap();
        assert_eq!(names(&listed), [("", "7")]);
        let score = notation::sigml::Sigml.parse("x/7.sigml.gz", &one).unwrap();
        assert!(score.find_action("7", None).is_some());
    }

    #[test]
    fn sigml_files_that_cannot_be_indexed_say_why() {
        let e = sigml_signs("a.sigml", "<sigml><hamgestural_sign></sigml>").unwrap_err();
        assert!(e.starts_with("1:"), "{e}");
        let e = sigml_signs("a.sigml", "<sigml></sigml>").unwrap_err();
        assert!(e.contains("no signs"), "{e}");
        let e =
            sigml_signs("a.sigml", "<sigml>\n<signing_ref ref=\"b.sigml\"/></sigml>").unwrap_err();
        assert!(e.starts_with("2:1: the file includes other files"), "{e}");
        let e = sigml_signs("a.sigml", "<other/>").unwrap_err();
        assert!(e.contains("root element is <other>"), "{e}");
    }

    #[test]
    fn endings_and_stems() {
        assert!(is_candidate(Path::new("a/HUIS.sigml")));
        assert!(is_candidate(Path::new("a/HUIS.SiGML.gz")));
        assert!(is_candidate(Path::new("zin.signstep.xml")));
        assert!(is_candidate(Path::new("zin.xml")));
        assert!(!is_candidate(Path::new("_glossesDictionary.txt")));
        assert!(!is_candidate(Path::new(".sigml")));
        assert_eq!(user_stem(Path::new("d/HUIS.sigml")), "HUIS");
        assert_eq!(user_stem(Path::new("d/zin.signstep.xml")), "zin");
        assert_eq!(user_stem(Path::new("d/zin.Step.XML.gz")), "zin");
        assert_eq!(user_stem(Path::new("d/a.b.sigml")), "a.b");
        assert_eq!(strip_ending("é.sigml"), "é");
    }
}
