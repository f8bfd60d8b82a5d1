//! Incremental byte-offset → line/column conversion.

use crate::Span;

/// Converts increasing byte offsets into [`Span`]s in time linear in the text length
/// overall, whatever the number of queries (a hostile one-line file cannot make it
/// quadratic).  Queries for an offset before the previous one restart from the beginning.
#[derive(Clone, Debug)]
pub struct LineTracker<'a> {
    text: &'a [u8],
    pos: usize,
    line: u32,
    col: u32,
}

impl<'a> LineTracker<'a> {
    pub fn new(text: &'a str) -> Self {
        LineTracker {
            text: text.as_bytes(),
            pos: 0,
            line: 1,
            col: 1,
        }
    }

    /// The span of byte `offset` (clamped to the text length).
    pub fn span(&mut self, offset: usize) -> Span {
        let offset = offset.min(self.text.len());
        if offset < self.pos {
            self.pos = 0;
            self.line = 1;
            self.col = 1;
        }
        let chunk = &self.text[self.pos..offset];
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
