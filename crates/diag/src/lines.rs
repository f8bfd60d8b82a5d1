//! Incremental byte-offset → line/column conversion.

use crate::Span;

/// The state of an incremental offset → line/column conversion, kept apart from the text
/// so that it can live beside a text it does not borrow.  Offsets asked in increasing
/// order cost time linear in the text overall, whatever their number (a hostile one-line
/// file cannot make it quadratic); an offset before the previous one restarts the count.
#[derive(Clone, Copy, Debug)]
pub struct LineCursor {
    pos: usize,
    line: u32,
    col: u32,
}

impl Default for LineCursor {
    fn default() -> Self {
        LineCursor {
            pos: 0,
            line: 1,
            col: 1,
        }
    }
}

impl LineCursor {
    pub fn new() -> Self {
        Self::default()
    }

    /// The span of byte `offset` of `text` (clamped to its length).  Always pass the same
    /// text to one cursor.
    pub fn span(&mut self, text: &str, offset: usize) -> Span {
        let text = text.as_bytes();
        let offset = offset.min(text.len());
        if offset < self.pos {
            *self = LineCursor::default();
        }
        let chunk = &text[self.pos..offset];
        let mut last_nl = None;
        let mut lines = 0u32;
        for i in memchr::memchr_iter(b'\n', chunk) {
            lines += 1;
            last_nl = Some(i);
        }
        match last_nl {
            Some(nl) => {
                self.line = self.line.saturating_add(lines);
                self.col = 1 + count_chars(&chunk[nl + 1..]);
            }
            None => self.col = self.col.saturating_add(count_chars(chunk)),
        }
        self.pos = offset;
        Span::new(offset, self.line, self.col)
    }
}

/// A [`LineCursor`] bound to its text.
#[derive(Clone, Debug)]
pub struct LineTracker<'a> {
    text: &'a str,
    cursor: LineCursor,
}

impl<'a> LineTracker<'a> {
    pub fn new(text: &'a str) -> Self {
        LineTracker {
            text,
            cursor: LineCursor::new(),
        }
    }

    /// The span of byte `offset` (clamped to the text length).
    pub fn span(&mut self, offset: usize) -> Span {
        self.cursor.span(self.text, offset)
    }
}

/// Number of UTF-8 scalar values in `bytes` (continuation bytes are not counted).
fn count_chars(bytes: &[u8]) -> u32 {
    bytes.iter().filter(|&&b| (b as i8) >= -0x40).count() as u32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_and_columns() {
        let text = "ab\ncdé\nf";
        let mut t = LineTracker::new(text);
        assert_eq!(t.span(0), Span::new(0, 1, 1));
        assert_eq!(t.span(1), Span::new(1, 1, 2));
        assert_eq!(t.span(3), Span::new(3, 2, 1));
        // 'é' is two bytes; 'f' is at line 3 col 1, the newline after é at col 4.
        assert_eq!(t.span(7), Span::new(7, 2, 4));
        assert_eq!(t.span(8), Span::new(8, 3, 1));
        // Going backwards restarts.
        assert_eq!(t.span(4), Span::new(4, 2, 2));
        // Clamped.
        assert_eq!(t.span(100).offset, text.len());
    }
}
