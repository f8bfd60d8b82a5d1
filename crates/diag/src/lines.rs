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
        if chunk.len() <= 256 {
            let (lines, last_nl, ascii) = newlines_short(text, self.pos, offset);
            match last_nl {
                Some(nl) => {
                    self.line = self.line.saturating_add(lines);
                    let tail = &chunk[nl + 1..];
                    self.col = 1 + if ascii {
                        tail.len() as u32
                    } else {
                        count_chars(tail)
                    };
                }
                None => {
                    let n = if ascii {
                        chunk.len() as u32
                    } else {
                        count_chars(chunk)
                    };
                    self.col = self.col.saturating_add(n);
                }
            }
            self.pos = offset;
            return Span::new(offset, self.line, self.col);
        }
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
    if bytes.is_ascii() {
        return bytes.len() as u32;
    }
    bytes.iter().filter(|&&b| (b as i8) >= -0x40).count() as u32
}

const ONES: u64 = 0x0101_0101_0101_0101;
const LOW7: u64 = 0x7f7f_7f7f_7f7f_7f7f;

/// The newlines of a short chunk `text[from..to]` (the usual distance between two spans
/// asked for): their number, the index of the last within the chunk, and whether the chunk
/// is ASCII.  A call of `memchr` costs more than the whole count at these lengths.
fn newlines_short(text: &[u8], from: usize, to: usize) -> (u32, Option<usize>, bool) {
    #[cfg(target_arch = "x86_64")]
    {
        newlines_sse2(text, from, to)
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        newlines_words(&text[from..to])
    }
}

/// [`newlines_short`] sixteen bytes at a time (SSE2, which every x86-64 processor has).
/// The last, partial block is read as the sixteen bytes that end the chunk, the bytes
/// before the chunk masked off, so nothing past the chunk is read; a chunk that ends in
/// the text's first sixteen bytes is counted eight bytes at a time instead.
#[cfg(target_arch = "x86_64")]
fn newlines_sse2(text: &[u8], from: usize, to: usize) -> (u32, Option<usize>, bool) {
    use std::arch::x86_64::{
        __m128i, _mm_cmpeq_epi8, _mm_loadu_si128, _mm_movemask_epi8, _mm_set1_epi8,
    };
    assert!(from <= to && to <= text.len());
    if to < 16 {
        return newlines_words(&text[from..to]);
    }
    let (mut n, mut last, mut high) = (0u32, None, 0u32);
    // The newlines and high bits of the sixteen bytes from `at`, masked by `keep`.
    let mut count = |at: usize, keep: u32| {
        let block = &text[at..at + 16];
        // SAFETY: SSE2 is part of the x86-64 baseline; `block` is sixteen readable bytes
        // and the unaligned load has no alignment requirement.
        let (nl, hi) = unsafe {
            let v = _mm_loadu_si128(block.as_ptr().cast::<__m128i>());
            let nl = _mm_movemask_epi8(_mm_cmpeq_epi8(v, _mm_set1_epi8(b'\n' as i8)));
            (nl as u32 & keep, _mm_movemask_epi8(v) as u32 & keep)
        };
        high |= hi;
        if nl != 0 {
            n += nl.count_ones();
            last = Some(at + 31 - nl.leading_zeros() as usize - from);
        }
    };
    let mut at = from;
    while at + 16 <= to {
        count(at, 0xffff);
        at += 16;
    }
    let rest = to - at;
    if rest > 0 {
        // The block that ends at `to`; its first 16 - rest bytes were counted or are
        // before the chunk.
        count(to - 16, (0xffff << (16 - rest)) & 0xffff);
    }
    (n, last, high == 0)
}

/// [`newlines_short`] eight bytes at a time, on any processor.
fn newlines_words(b: &[u8]) -> (u32, Option<usize>, bool) {
    let (mut n, mut last, mut high) = (0u32, None, 0u64);
    let mut at = 0;
    let mut count = |word: u64, at: usize| {
        high |= word;
        let y = word ^ (ONES * b'\n' as u64);
        // The high bit of each byte of `y` that is zero (exact: no borrows between bytes).
        let zero = !(((y & LOW7) + LOW7) | y | LOW7);
        if zero != 0 {
            n += zero.count_ones();
            last = Some(at + (63 - zero.leading_zeros() as usize) / 8);
        }
    };
    let mut words = b.chunks_exact(8);
    for w in words.by_ref() {
        count(u64::from_le_bytes(w.try_into().unwrap()), at);
        at += 8;
    }
    let rest = words.remainder();
    if !rest.is_empty() {
        // Zero bytes are neither newlines nor non-ASCII.
        let mut w = [0u8; 8];
        w[..rest.len()].copy_from_slice(rest);
        count(u64::from_le_bytes(w), at);
    }
    (n, last, high & (ONES * 0x80) == 0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_and_long_chunks_count_the_same() {
        // Newlines at every distance from word boundaries, some non-ASCII text, and
        // chunks on both sides of the short-chunk limit.
        let mut text = String::new();
        for i in 0..400 {
            text.push_str(&"x".repeat(i % 11));
            if i % 3 == 0 {
                text.push('é');
            }
            text.push('\n');
        }
        let mut slow_line = 1;
        let mut slow_col = 1;
        let mut offsets: Vec<usize> = (0..text.len()).step_by(7).collect();
        offsets.extend((0..text.len()).step_by(301));
        offsets.sort();
        offsets.dedup();
        offsets.retain(|&o| text.is_char_boundary(o));
        let mut t = LineTracker::new(&text);
        let mut prev = 0;
        for &o in &offsets {
            for c in text[prev..o].chars() {
                if c == '\n' {
                    slow_line += 1;
                    slow_col = 1;
                } else {
                    slow_col += 1;
                }
            }
            prev = o;
            assert_eq!(t.span(o), Span::new(o, slow_line, slow_col), "offset {o}");
        }
        let mut jump = LineTracker::new(&text);
        let end = *offsets.last().unwrap();
        assert_eq!(jump.span(end), t.span(end));
    }

    #[test]
    fn short_counts_agree_with_a_plain_count() {
        // Every chunk of up to 40 bytes at every start, newlines and non-ASCII bytes at
        // every distance from the block boundaries.
        let mut text = Vec::new();
        for i in 0..120u32 {
            text.push(match i % 13 {
                0 | 5 => b'\n',
                9 => 0xc3,
                _ => b'a' + (i % 26) as u8,
            });
        }
        for from in 0..text.len() {
            for to in from..=(from + 40).min(text.len()) {
                let chunk = &text[from..to];
                let want = (
                    chunk.iter().filter(|&&b| b == b'\n').count() as u32,
                    chunk.iter().rposition(|&b| b == b'\n'),
                    chunk.is_ascii(),
                );
                assert_eq!(newlines_short(&text, from, to), want, "{from}..{to}");
                assert_eq!(newlines_words(chunk), want, "{from}..{to}");
            }
        }
    }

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
