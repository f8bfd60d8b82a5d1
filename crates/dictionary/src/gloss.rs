//! Gloss text as users write it: a sentence of glosses on the command line
//! ([`parse_glosses`]) or a file of one gloss a line ([`parse_gloss_file`]).

use std::fmt;

/// A gloss to look up, as written: the gloss, the file stem after `@` when given, and
/// where it was written (1-based line and byte column of its first character).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GlossRef {
    pub gloss: String,
    /// `STEM` of `GLOSS@STEM`: picks one of several files that carry the gloss.
    pub stem: Option<String>,
    pub line: usize,
    pub column: usize,
}

impl GlossRef {
    /// A gloss without a stem, at line 1, column 1.
    pub fn new(gloss: impl Into<String>) -> Self {
        GlossRef {
            gloss: gloss.into(),
            stem: None,
            line: 1,
            column: 1,
        }
    }

    /// The same gloss, looked up only in the file with this stem.
    pub fn with_stem(mut self, stem: impl Into<String>) -> Self {
        self.stem = Some(stem.into());
        self
    }
}

impl fmt::Display for GlossRef {
    /// `GLOSS` or `GLOSS@STEM`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.stem {
            Some(s) => write!(f, "{}@{s}", self.gloss),
            None => write!(f, "{}", self.gloss),
        }
    }
}

/// What is wrong with a piece of gloss text.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum GlossErrorKind {
    /// A `'` or `"` that is never closed.
    UnterminatedQuote(char),
    /// `""` or `''`: a gloss with no characters.
    EmptyGloss,
    /// `@STEM`: nothing before the `@`.
    MissingGloss,
    /// `GLOSS@`: nothing after the `@`.
    MissingStem,
    /// `A@B@C` outside quotes.
    SeveralAts,
    /// A `\` as the last character.
    TrailingBackslash,
}

/// An error in gloss text, at a 1-based line and byte column.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GlossError {
    pub line: usize,
    pub column: usize,
    pub kind: GlossErrorKind,
}

impl fmt::Display for GlossError {
    /// `LINE:COL: message`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}: ", self.line, self.column)?;
        match self.kind {
            GlossErrorKind::UnterminatedQuote(q) => write!(
                f,
                "the quote {q} opened here is never closed; close it with another {q}"
            ),
            GlossErrorKind::EmptyGloss => {
                write!(f, "empty gloss (quotes with nothing between them)")
            }
            GlossErrorKind::MissingGloss => write!(
                f,
                "`@` with no gloss before it; write GLOSS@STEM (STEM is the file name without its extension)"
            ),
            GlossErrorKind::MissingStem => write!(
                f,
                "`@` with no file stem after it; write GLOSS@STEM, or leave the `@` out"
            ),
            GlossErrorKind::SeveralAts => write!(
                f,
                "a second `@` in one gloss; write GLOSS@STEM with one `@`, and quote an `@` that belongs to the gloss ('A@B'@STEM)"
            ),
            GlossErrorKind::TrailingBackslash => write!(
                f,
                "a backslash at the end, with nothing to escape; write \\\\ for a backslash"
            ),
        }
    }
}

impl std::error::Error for GlossError {}

/// 1-based line and byte column of byte offsets met in increasing order.
struct Lines<'a> {
    text: &'a str,
    at: usize,
    line: usize,
    line_start: usize,
}

impl<'a> Lines<'a> {
    fn new(text: &'a str) -> Self {
        Lines {
            text,
            at: 0,
            line: 1,
            line_start: 0,
        }
    }

    fn pos(&mut self, offset: usize) -> (usize, usize) {
        let offset = offset.min(self.text.len());
        if offset < self.at {
            // Not expected (offsets only grow); count again from the start.
            *self = Lines::new(self.text);
        }
        for (i, b) in self.text.as_bytes()[self.at..offset].iter().enumerate() {
            if *b == b'\n' {
                self.line += 1;
                self.line_start = self.at + i + 1;
            }
        }
        self.at = offset;
        (self.line, offset - self.line_start + 1)
    }

    fn error(&mut self, offset: usize, kind: GlossErrorKind) -> GlossError {
        let (line, column) = self.pos(offset);
        GlossError { line, column, kind }
    }
}

/// Parses a sentence of glosses: glosses separated by white space, as a shell splits
/// words.  `'…'` quotes everything up to the next `'`; `"…"` quotes with `\"` and `\\`
/// as escapes (another backslash stays as it is); outside quotes a backslash makes the
/// next character literal.  One unquoted `@` splits a word into `GLOSS@STEM`.  Errors carry
/// the line and byte column.
pub fn parse_glosses(text: &str) -> Result<Vec<GlossRef>, GlossError> {
    let mut lines = Lines::new(text);
    let mut out = Vec::new();
    let mut chars = text.char_indices().peekable();
    loop {
        while chars.next_if(|(_, c)| c.is_whitespace()).is_some() {}
        let Some(&(start, _)) = chars.peek() else {
            break;
        };
        let mut word = String::new();
        // Byte offset of the unquoted `@` in the text, and where it splits `word`.
        let mut at: Option<(usize, usize)> = None;
        while let Some((i, c)) = chars.next_if(|(_, c)| !c.is_whitespace()) {
            match c {
                '\'' => loop {
                    match chars.next() {
                        None => return Err(lines.error(i, GlossErrorKind::UnterminatedQuote('\''))),
                        Some((_, '\'')) => break,
                        Some((_, ch)) => word.push(ch),
                    }
                },
                '"' => loop {
                    match chars.next() {
                        None => return Err(lines.error(i, GlossErrorKind::UnterminatedQuote('"'))),
                        Some((_, '"')) => break,
                        Some((_, '\\')) => match chars.next() {
                            Some((_, ch @ ('"' | '\\'))) => word.push(ch),
                            Some((_, ch)) => {
                                word.push('\\');
                                word.push(ch);
                            }
                            None => {
                                return Err(lines.error(i, GlossErrorKind::UnterminatedQuote('"')))
                            }
                        },
                        Some((_, ch)) => word.push(ch),
                    }
                },
                '\\' => match chars.next() {
                    Some((_, ch)) => word.push(ch),
                    None => return Err(lines.error(i, GlossErrorKind::TrailingBackslash)),
                },
                '@' => {
                    if at.is_some() {
                        return Err(lines.error(i, GlossErrorKind::SeveralAts));
                    }
                    at = Some((i, word.len()));
                }
                c => word.push(c),
            }
        }
        let (line, column) = lines.pos(start);
        let (gloss, stem) = match at {
            Some((i, split)) => {
                let stem = word.split_off(split);
                if word.is_empty() {
                    return Err(lines.error(start, GlossErrorKind::MissingGloss));
                }
                if stem.is_empty() {
                    return Err(lines.error(i, GlossErrorKind::MissingStem));
                }
                (word, Some(stem))
            }
            None if word.is_empty() => return Err(lines.error(start, GlossErrorKind::EmptyGloss)),
            None => (word, None),
        };
        out.push(GlossRef {
            gloss,
            stem,
            line,
            column,
        });
    }
    Ok(out)
}

/// Parses a gloss file: one gloss a line, taken whole (a gloss may contain spaces) and
/// trimmed; blank lines and lines starting with `#` are skipped.  The last `@` on a line
/// splits it into `GLOSS@STEM`.  Errors carry line and byte column.
pub fn parse_gloss_file(text: &str) -> Result<Vec<GlossRef>, GlossError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut out = Vec::new();
    for (n, raw) in text.split('\n').enumerate() {
        let raw = raw.strip_suffix('\r').unwrap_or(raw);
        let lead = raw.len() - raw.trim_start().len();
        let body = raw.trim();
        if body.is_empty() || body.starts_with('#') {
            continue;
        }
        let line = n + 1;
        // Byte columns from the start of the line (a byte-order mark is not counted).
        let col = |i: usize| i + 1;
        let err = |i: usize, kind| GlossError {
            line,
            column: col(i),
            kind,
        };
        let (gloss, stem) = match body.rfind('@') {
            Some(a) => {
                let gloss = body[..a].trim_end();
                let stem = body[a + 1..].trim_start();
                if gloss.is_empty() {
                    return Err(err(lead, GlossErrorKind::MissingGloss));
                }
                if stem.is_empty() {
                    return Err(err(lead + a, GlossErrorKind::MissingStem));
                }
                (gloss.to_string(), Some(stem.to_string()))
            }
            None => (body.to_string(), None),
        };
        out.push(GlossRef {
            gloss,
            stem,
            line,
            column: col(lead),
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn words(text: &str) -> Vec<String> {
        parse_glosses(text)
            .unwrap()
            .iter()
            .map(ToString::to_string)
            .collect()
    }

    fn err(text: &str) -> (usize, usize, GlossErrorKind) {
        let e = parse_glosses(text).unwrap_err();
        (e.line, e.column, e.kind)
    }

    #[test]
    fn glosses_split_as_a_shell_splits_words() {
        assert_eq!(words("HUIS BOOM  GAAN"), ["HUIS", "BOOM", "GAAN"]);
        assert_eq!(words("  \t\n "), Vec::<String>::new());
        assert_eq!(words("'HET MAAKT' \"NIET UIT\""), ["HET MAAKT", "NIET UIT"]);
        assert_eq!(
            words(r#""a\"b\\c\d" x\ y 'it\'"#),
            [r#"a"b\c\d"#, "x y", "it\\"]
        );
        assert_eq!(words("OP@OP-2 'A@B'@C \\@x"), ["OP@OP-2", "A@B@C", "@x"]);
        let g = parse_glosses("HUIS OP@OP-2").unwrap();
        assert_eq!(
            g[1],
            GlossRef {
                gloss: "OP".into(),
                stem: Some("OP-2".into()),
                line: 1,
                column: 6
            }
        );
        let g = parse_glosses("A\n  é B").unwrap();
        assert_eq!((g[1].line, g[1].column), (2, 3));
        assert_eq!((g[2].line, g[2].column), (2, 6));
        assert_eq!(parse_glosses("'A@B'@C").unwrap()[0].gloss, "A@B");
    }

    #[test]
    fn bad_gloss_text_says_where() {
        assert_eq!(
            err("HUIS 'BOOM"),
            (1, 6, GlossErrorKind::UnterminatedQuote('\''))
        );
        assert_eq!(
            err("x \"a\\\""),
            (1, 3, GlossErrorKind::UnterminatedQuote('"'))
        );
        assert_eq!(err("A ''"), (1, 3, GlossErrorKind::EmptyGloss));
        assert_eq!(err("A @OP"), (1, 3, GlossErrorKind::MissingGloss));
        assert_eq!(err("A OP@"), (1, 5, GlossErrorKind::MissingStem));
        assert_eq!(err("A OP@x@y"), (1, 7, GlossErrorKind::SeveralAts));
        assert_eq!(err("A\nB\\"), (2, 2, GlossErrorKind::TrailingBackslash));
        let e = parse_glosses("HUIS 'BOOM").unwrap_err().to_string();
        assert_eq!(
            e,
            "1:6: the quote ' opened here is never closed; close it with another '"
        );
        assert!(parse_glosses("X@")
            .unwrap_err()
            .to_string()
            .contains("GLOSS@STEM"));
    }

    #[test]
    fn gloss_files_have_one_gloss_a_line() {
        let text = "\u{feff}# a sentence\nHUIS\n\n  HET MAAKT NIET UIT  \r\nOP @ OP-2\n#x\nA@B@C\n";
        let g = parse_gloss_file(text).unwrap();
        let shown: Vec<String> = g.iter().map(ToString::to_string).collect();
        assert_eq!(shown, ["HUIS", "HET MAAKT NIET UIT", "OP@OP-2", "A@B@C"]);
        assert_eq!((g[1].line, g[1].column), (4, 3));
        assert_eq!(g[3].gloss, "A@B");
        let e = parse_gloss_file("HUIS\n  @X\n").unwrap_err();
        assert_eq!(
            (e.line, e.column, e.kind),
            (2, 3, GlossErrorKind::MissingGloss)
        );
        let e = parse_gloss_file("HUIS\nOP @ \n").unwrap_err();
        assert_eq!(
            (e.line, e.column, e.kind),
            (2, 4, GlossErrorKind::MissingStem)
        );
        assert_eq!(parse_gloss_file("").unwrap(), []);
    }
}
