//! Source positions and diagnostics.
//!
//! Every parser and loader in Gebaar reports problems as [`Diagnostic`]s that carry a
//! [`Span`] (byte offset, 1-based line and column).  [`Diagnostic::render`] prints them in
//! the `FILE:LINE:COL: error|warning: message` form with a source snippet and a caret, the
//! contract of `gebaar check`.

use std::fmt;

mod fixed;
mod lines;
pub use fixed::Fixed;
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
    /// A short name for the kind of problem (`"joint limit"`), used to summarise
    /// diagnostics past a printing cap; empty when unclassified.
    pub kind: &'static str,
}

impl Diagnostic {
    pub fn error(span: impl Into<Option<Span>>, message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Error,
            span: span.into(),
            message: message.into(),
            help: Vec::new(),
            kind: "",
        }
    }

    pub fn warning(span: impl Into<Option<Span>>, message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Warning,
            span: span.into(),
            message: message.into(),
            help: Vec::new(),
            kind: "",
        }
    }

    pub fn with_help(mut self, help: impl Into<String>) -> Self {
        self.help.push(help.into());
        self
    }

    /// Classifies the diagnostic (see [`Diagnostic::kind`]).
    pub fn with_kind(mut self, kind: &'static str) -> Self {
        self.kind = kind;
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
            if let Some((prefix, shown, caret_col)) = snippet(source, span.offset) {
                let gutter = span.line.to_string();
                let pad = " ".repeat(gutter.len());
                out.push_str(&format!("{pad} |\n{gutter} | {prefix}{shown}\n"));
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

/// `text` for a message: whole when at most `max` characters, else its first `max`
/// characters and how long it was (a hostile 1 MB name must not flood the terminal).
pub fn clip(text: &str, max: usize) -> std::borrow::Cow<'_, str> {
    match text.char_indices().nth(max) {
        None => std::borrow::Cow::Borrowed(text),
        Some((end, _)) => {
            std::borrow::Cow::Owned(format!("{}... ({} bytes)", &text[..end], text.len()))
        }
    }
}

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

/// Characters of a snippet line shown around the caret.
const SNIPPET_CHARS: usize = 160;

/// The part of the line containing `offset` to show: a `...` prefix when the line starts
/// further left, at most [`SNIPPET_CHARS`] characters with tabs as spaces, and the caret's
/// column in the shown text.  Only a few hundred bytes around `offset` are looked at, so
/// rendering costs the same on a one-line 100 MB file as on a short line.
fn snippet(source: &str, offset: usize) -> Option<(&'static str, String, usize)> {
    if source.is_empty() || offset > source.len() || !source.is_char_boundary(offset) {
        return None;
    }
    let bytes = source.as_bytes();
    // Back to the line start, or to at most SNIPPET_CHARS / 2 characters before.
    let window = SNIPPET_CHARS / 2 * 4;
    let lo = offset.saturating_sub(window);
    let line_start = memchr::memrchr(b'\n', &bytes[lo..offset]).map(|p| lo + p + 1);
    let mut start = line_start.unwrap_or(lo);
    while !source.is_char_boundary(start) {
        start += 1;
    }
    // Byte positions of the characters between there and the caret.
    let before: Vec<usize> = source[start..offset]
        .char_indices()
        .map(|(i, _)| start + i)
        .collect();
    const HALF: usize = SNIPPET_CHARS / 2;
    let (start, prefix) = if before.len() > HALF || (line_start.is_none() && start > 0) {
        let keep = before.len().min(HALF);
        let from = if keep == 0 {
            offset
        } else {
            before[before.len() - keep]
        };
        (from, "...")
    } else {
        (start, "")
    };
    let hi = (offset + SNIPPET_CHARS * 4).min(source.len());
    let end = memchr::memchr(b'\n', &bytes[offset..hi]).map_or(hi, |p| offset + p);
    let mut end = end;
    while !source.is_char_boundary(end) {
        end -= 1;
    }
    let line = &source[start..end];
    let line = line.strip_suffix('\r').unwrap_or(line);
    let shown: String = line
        .chars()
        .take(SNIPPET_CHARS)
        .map(|c| if c == '\t' { ' ' } else { c })
        .collect();
    let caret = source[start..offset].chars().count();
    Some((prefix, shown, caret + prefix.len()))
}

/// Diagnostics past a cap, counted by [`Diagnostic::kind`] instead of kept.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Overflow {
    counts: Vec<(&'static str, usize)>,
}

impl Overflow {
    /// Counts one more diagnostic of `kind`.
    pub fn add(&mut self, kind: &'static str) {
        self.add_n(kind, 1);
    }

    pub fn add_n(&mut self, kind: &'static str, n: usize) {
        if n == 0 {
            return;
        }
        match self.counts.iter_mut().find(|(k, _)| *k == kind) {
            Some((_, c)) => *c += n,
            None => self.counts.push((kind, n)),
        }
    }

    /// Adds another overflow's counts.
    pub fn merge(&mut self, other: &Overflow) {
        for &(k, n) in &other.counts {
            self.add_n(k, n);
        }
    }

    pub fn total(&self) -> usize {
        self.counts.iter().map(|c| c.1).sum()
    }

    pub fn is_empty(&self) -> bool {
        self.counts.is_empty()
    }

    /// `(kind, count)` in the order the kinds were first seen.
    pub fn iter(&self) -> impl Iterator<Item = (&'static str, usize)> + '_ {
        self.counts.iter().copied()
    }
}

/// A list of diagnostics that keeps the first `cap` and counts the rest by kind, so that a
/// hostile input with millions of problems costs neither memory nor the time to format
/// messages nobody reads.
#[derive(Clone, Debug, PartialEq)]
pub struct Capped {
    pub kept: Vec<Diagnostic>,
    pub overflow: Overflow,
    pub cap: usize,
}

impl Capped {
    pub fn new(cap: usize) -> Self {
        Capped {
            kept: Vec::new(),
            overflow: Overflow::default(),
            cap,
        }
    }

    /// Keeps `make()` while under the cap, else only counts `kind` (`make` is not called).
    pub fn push_with(&mut self, kind: &'static str, make: impl FnOnce() -> Diagnostic) {
        if self.kept.len() < self.cap {
            self.kept.push(make().with_kind(kind));
        } else {
            self.overflow.add(kind);
        }
    }

    pub fn push(&mut self, d: Diagnostic) {
        if self.kept.len() < self.cap {
            self.kept.push(d);
        } else {
            self.overflow.add(d.kind);
        }
    }

    /// Everything pushed, kept or counted.
    pub fn total(&self) -> usize {
        self.kept.len() + self.overflow.total()
    }
}

/// Diagnostics each kept once per place: a second one with the same place and message
/// (several actions of a script can warn about the same place) is dropped.
/// Messages are hashed with a fast keyed hash (foldhash, seeded per process) and compared
/// on a hash match, so a file with many warnings at one place stays linear.
#[derive(Debug, Default)]
pub struct Unique {
    kept: Vec<Diagnostic>,
    /// (place, hash of the message) → the indices in `kept` with it.
    seen: std::collections::HashMap<(Option<Span>, u64), Vec<usize>, foldhash::fast::RandomState>,
    hasher: foldhash::fast::RandomState,
}

impl Unique {
    /// Keeps `d` unless one with its place and message is kept already.
    pub fn push(&mut self, d: Diagnostic) {
        use std::hash::BuildHasher;
        let h = self.hasher.hash_one(d.message.as_str());
        let kept = self.seen.entry((d.span, h)).or_default();
        if !kept.iter().any(|&k| self.kept[k].message == d.message) {
            kept.push(self.kept.len());
            self.kept.push(d);
        }
    }

    /// The kept diagnostics, in the order they were first pushed.
    pub fn into_vec(self) -> Vec<Diagnostic> {
        self.kept
    }
}

/// Diagnostics printed in full by [`render_report`] before the rest are summarised.
pub const MAX_PRINTED: usize = 100;

/// Renders diagnostics for a person: the same message at several places is printed once,
/// with a note listing the other places; at most `cap` are printed in full; the rest, and
/// `more` (diagnostics already only counted), are summarised by kind in a final `note:`
/// line.
pub fn render_report<'a>(
    file: &str,
    source: &str,
    diags: impl IntoIterator<Item = &'a Diagnostic>,
    more: &Overflow,
    cap: usize,
) -> String {
    use std::collections::HashMap;
    let diags: Vec<&Diagnostic> = diags.into_iter().collect();
    // Group identical messages (severity, message, help) under their first occurrence.
    let mut first: HashMap<(Severity, &str, &[String]), usize, foldhash::fast::RandomState> =
        HashMap::default();
    let mut groups: Vec<(&Diagnostic, Vec<Span>)> = Vec::new();
    for d in &diags {
        let key = (d.severity, d.message.as_str(), d.help.as_slice());
        match first.get(&key) {
            Some(&g) => {
                if let Some(s) = d.span {
                    groups[g].1.push(s);
                } else {
                    groups[g].1.push(Span::default());
                }
            }
            None => {
                first.insert(key, groups.len());
                groups.push((d, Vec::new()));
            }
        }
    }
    let mut out = String::new();
    let mut rest = more.clone();
    let mut not_shown = 0usize;
    for (i, (d, others)) in groups.iter().enumerate() {
        if i >= cap {
            rest.add_n(d.kind, 1 + others.len());
            not_shown += 1 + others.len();
            continue;
        }
        out.push_str(&d.render(file, source));
        if !others.is_empty() {
            const LISTED: usize = 5;
            let places: Vec<String> = others
                .iter()
                .take(LISTED)
                .map(|s| {
                    if s.line == 0 {
                        "the whole file".to_string()
                    } else {
                        format!("{}:{}", s.line, s.col)
                    }
                })
                .collect();
            let tail = if others.len() > LISTED {
                format!(" and {} more", others.len() - LISTED)
            } else {
                String::new()
            };
            out.push_str(&format!(
                "  = note: the same {} at {} more place{}: {}{tail}\n",
                d.severity.as_str(),
                others.len(),
                if others.len() == 1 { "" } else { "s" },
                places.join(", ")
            ));
        }
    }
    not_shown += more.total();
    if not_shown > 0 {
        let kinds: Vec<String> = rest
            .iter()
            .map(|(k, n)| format!("{n} {}", if k.is_empty() { "other" } else { k }))
            .collect();
        out.push_str(&format!(
            "{file}: note: {not_shown} more diagnostic{} not shown ({})\n",
            if not_shown == 1 { "" } else { "s" },
            kinds.join(", ")
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unique_keeps_each_message_once_per_place() {
        let at = |o| Some(Span::new(o, 1, o as u32 + 1));
        let mut u = Unique::default();
        u.push(Diagnostic::warning(at(3), "too far"));
        u.push(Diagnostic::warning(at(3), "too far"));
        u.push(Diagnostic::warning(at(3), "too near"));
        u.push(Diagnostic::warning(at(4), "too far"));
        u.push(Diagnostic::warning(None, "too far"));
        u.push(Diagnostic::warning(None, "too far"));
        let kept: Vec<_> = u
            .into_vec()
            .into_iter()
            .map(|d| (d.span.map(|s| s.offset), d.message))
            .collect();
        let want = [
            (Some(3), "too far"),
            (Some(3), "too near"),
            (Some(4), "too far"),
            (None, "too far"),
        ];
        assert_eq!(kept.len(), want.len());
        for ((o, m), (wo, wm)) in kept.iter().zip(want) {
            assert_eq!((*o, m.as_str()), (wo, wm));
        }
    }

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
    fn long_text_is_clipped_for_messages() {
        assert_eq!(clip("l_elbow", 64), "l_elbow");
        assert_eq!(clip(&"é".repeat(100), 3), "ééé... (200 bytes)");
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
    fn snippets_look_only_near_the_caret() {
        // A 10 MB single line: each render looks at a few hundred bytes around the caret.
        let src = "ab".repeat(5 << 20);
        let t0 = std::time::Instant::now();
        for i in 0..2000 {
            let d = Diagnostic::warning(Span::new(i * 5000, 1, (i * 5000 + 1) as u32), "w");
            let r = d.render("f", &src);
            assert!(r.contains("...") || i == 0, "{r}");
        }
        assert!(t0.elapsed().as_secs() < 5, "{:?}", t0.elapsed());
        // Multi-byte characters: the caret counts characters.
        let src = "éé\nxxé<bad>";
        let d = Diagnostic::error(Span::new(src.find('<').unwrap(), 2, 4), "here");
        assert_eq!(
            d.render("f", src),
            "f:2:4: error: here\n  |\n2 | xxé<bad>\n  |    ^\n"
        );
    }

    #[test]
    fn identical_messages_are_grouped_and_floods_summarised() {
        let src = "a\nb\nc\nd\n";
        let mut ds = vec![
            Diagnostic::warning(Span::new(0, 1, 1), "Viewpoint has a zero axis"),
            Diagnostic::warning(Span::new(2, 2, 1), "other"),
        ];
        for (o, l) in [(4, 3), (6, 4)] {
            ds.push(Diagnostic::warning(
                Span::new(o, l, 1),
                "Viewpoint has a zero axis",
            ));
        }
        let r = render_report("f", src, &ds, &Overflow::default(), MAX_PRINTED);
        assert_eq!(r.matches("zero axis").count(), 1, "{r}");
        assert!(
            r.contains("  = note: the same warning at 2 more places: 3:1, 4:1\n"),
            "{r}"
        );
        // Past the cap: counted by kind, with what was only counted before.
        let many: Vec<Diagnostic> = (0..250)
            .map(|i| Diagnostic::warning(None, format!("w{i}")).with_kind("joint limit"))
            .collect();
        let mut more = Overflow::default();
        more.add_n("joint limit", 1000);
        more.add("missing joint");
        let r = render_report("f", "", &many, &more, MAX_PRINTED);
        assert_eq!(r.lines().filter(|l| l.contains(": warning: ")).count(), 100);
        assert!(
            r.ends_with(
                "f: note: 1151 more diagnostics not shown (1150 joint limit, 1 missing joint)\n"
            ),
            "{r}"
        );
    }

    #[test]
    fn capped_lists_count_without_formatting() {
        let mut c = Capped::new(2);
        let mut made = 0;
        for _ in 0..10 {
            c.push_with("k", || {
                made += 1;
                Diagnostic::warning(None, "x")
            });
        }
        assert_eq!(
            (c.kept.len(), c.overflow.total(), c.total(), made),
            (2, 8, 10, 2)
        );
        assert_eq!(c.kept[0].kind, "k");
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
