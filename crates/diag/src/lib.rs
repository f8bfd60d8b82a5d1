//! Source positions and diagnostics.
//!
//! Every parser and loader in Gebaar reports problems as [`Diagnostic`]s that carry a
//! [`Span`] (byte offset, 1-based line and column).  [`Diagnostic::render`] prints them in
//! the `FILE:LINE:COL: error|warning: message` form with a source snippet and a caret, the
//! contract of `gebaar check`.

use std::fmt;

mod lines;
pub use lines::{LineCursor, LineTracker};

/// A position in a source text: byte offset plus 1-based line and column (columns count
/// Unicode scalar values, so a caret lines up under non-ASCII text).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Span {
    pub offset: usize,
    pub line: u32,
    pub col: u32,
}

impl Span {
    pub const fn new(offset: usize, line: u32, col: u32) -> Self {
        Span { offset, line, col }
    }
}

impl fmt::Display for Span {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.line, self.col)
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Severity {
    Warning,
    Error,
}

impl Severity {
    pub fn as_str(self) -> &'static str {
        match self {
            Severity::Warning => "warning",
            Severity::Error => "error",
        }
    }
}

/// One problem found in an input file.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Diagnostic {
    pub severity: Severity,
    /// Where the problem is; `None` when it concerns the file as a whole.
    pub span: Option<Span>,
    pub message: String,
    /// Extra lines printed after the snippet as `= help: ...`.
    pub help: Vec<String>,
}

impl Diagnostic {
    pub fn error(span: impl Into<Option<Span>>, message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Error,
            span: span.into(),
            message: message.into(),
            help: Vec::new(),
        }
    }

    pub fn warning(span: impl Into<Option<Span>>, message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Warning,
            span: span.into(),
            message: message.into(),
            help: Vec::new(),
        }
    }

    pub fn with_help(mut self, help: impl Into<String>) -> Self {
        self.help.push(help.into());
        self
    }

    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }

    /// The first line of the report: `FILE:LINE:COL: error: message`.
    pub fn headline(&self, file: &str) -> String {
        match self.span {
            Some(s) => format!(
                "{file}:{}:{}: {}: {}",
                s.line,
                s.col,
                self.severity.as_str(),
                self.message
            ),
            None => format!("{file}: {}: {}", self.severity.as_str(), self.message),
        }
    }

    /// The full report: headline, the source line with a caret under the column, and help
    /// lines.  `source` is the text the span points into (may be empty when unavailable).
    pub fn render(&self, file: &str, source: &str) -> String {
        let mut out = self.headline(file);
        out.push('\n');
        if let Some(span) = self.span {
            if let Some(line_text) = line_at(source, span.offset) {
                // Keep hostile one-line files from flooding the terminal.
                const MAX: usize = 160;
                let col = span.col.saturating_sub(1) as usize;
                let chars: Vec<char> = line_text.chars().collect();
                let (start, prefix) = if col > MAX / 2 {
                    (col - MAX / 2, "...")
                } else {
                    (0, "")
                };
                let end = (start + MAX).min(chars.len());
                let shown: String = chars[start.min(end)..end].iter().collect();
                let shown = shown.replace('\t', " ");
                let gutter = span.line.to_string();
                let pad = " ".repeat(gutter.len());
                out.push_str(&format!("{pad} |\n{gutter} | {prefix}{shown}\n"));
                let caret_col = col - start + prefix.len();
                out.push_str(&format!("{pad} | {}^\n", " ".repeat(caret_col)));
            }
        }
        for h in &self.help {
            out.push_str(&format!("  = help: {h}\n"));
        }
        out
    }
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.span {
            Some(s) => write!(f, "{}: {}: {}", s, self.severity.as_str(), self.message),
            None => write!(f, "{}: {}", self.severity.as_str(), self.message),
        }
    }
}

/// A list of diagnostics, as returned by a failed parse.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Diagnostics(pub Vec<Diagnostic>);

impl Diagnostics {
    pub fn new() -> Self {
        Diagnostics(Vec::new())
    }
    pub fn push(&mut self, d: Diagnostic) {
        self.0.push(d);
    }
    pub fn has_errors(&self) -> bool {
        self.0.iter().any(Diagnostic::is_error)
    }
    pub fn iter(&self) -> std::slice::Iter<'_, Diagnostic> {
        self.0.iter()
    }
    pub fn len(&self) -> usize {
        self.0.len()
    }
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
    /// Render all, one report after another.
    pub fn render(&self, file: &str, source: &str) -> String {
        self.0.iter().map(|d| d.render(file, source)).collect()
    }
}

impl From<Diagnostic> for Diagnostics {
    fn from(d: Diagnostic) -> Self {
        Diagnostics(vec![d])
    }
}

impl IntoIterator for Diagnostics {
    type Item = Diagnostic;
    type IntoIter = std::vec::IntoIter<Diagnostic>;
    fn into_iter(self) -> Self::IntoIter {
        self.0.into_iter()
    }
}

impl fmt::Display for Diagnostics {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, d) in self.0.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{d}")?;
        }
        Ok(())
    }
}

impl std::error::Error for Diagnostics {}

/// Levenshtein edit distance between two strings (over Unicode scalar values); used for
/// "did you mean" suggestions.
pub fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    let mut cur = vec![0; b.len() + 1];
    for (i, ca) in a.chars().enumerate() {
        cur[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            cur[j + 1] = (prev[j] + usize::from(ca != *cb))
                .min(prev[j + 1] + 1)
                .min(cur[j] + 1);
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[b.len()]
}

/// The text of the line containing `offset` (without its line terminator).
fn line_at(source: &str, offset: usize) -> Option<&str> {
    if source.is_empty() || offset > source.len() {
        return None;
    }
    let bytes = source.as_bytes();
    let start = memchr::memrchr(b'\n', &bytes[..offset]).map_or(0, |p| p + 1);
    let end = memchr::memchr(b'\n', &bytes[offset..]).map_or(source.len(), |p| offset + p);
    let line = source.get(start..end)?;
    Some(line.strip_suffix('\r').unwrap_or(line))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_headline_snippet_and_caret() {
        let src = "<a>\n  <b x=\"1\"/>\n</a>\n";
        let d = Diagnostic::error(Span::new(6, 2, 3), "unknown element <b>").with_help("try <c>");
        let r = d.render("f.xml", src);
        assert_eq!(
            r,
            "f.xml:2:3: error: unknown element <b>\n  |\n2 |   <b x=\"1\"/>\n  |   ^\n  = help: try <c>\n"
        );
    }

    #[test]
    fn edit_distance_basics() {
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("abc", "abc"), 0);
    }

    #[test]
    fn renders_without_span() {
        let d = Diagnostic::warning(None, "empty");
        assert_eq!(d.render("f", ""), "f: warning: empty\n");
    }

    #[test]
    fn long_lines_are_cut_around_the_caret() {
        let src = "x".repeat(10_000);
        let d = Diagnostic::error(Span::new(5000, 1, 5001), "bad");
        let r = d.render("f", &src);
        assert!(r.lines().all(|l| l.len() < 200), "{r}");
        assert!(r.contains("..."));
    }
}
