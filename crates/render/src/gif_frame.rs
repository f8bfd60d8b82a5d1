//! One GIF frame from palette indices: only the rectangle that changed since the previous
//! frame, with the pixels inside it that did not change made transparent (they show the
//! previous frame through, as the frames are kept: GIF disposal "do not dispose").  The
//! first frame is whole.  Decoded and composed in order, the frames give back exactly the
//! index images they were made from.

use crate::lzw::Lzw;
use crate::quantize::TRANSPARENT;

/// An LZW-compressed frame rectangle, ready for the GIF writer.
#[derive(Clone, Debug)]
pub(crate) struct GifFrame {
    pub left: u16,
    pub top: u16,
    pub width: u16,
    pub height: u16,
    /// Whether index [`TRANSPARENT`] marks pixels kept from the previous frame.
    pub transparent: bool,
    /// The minimum code size (8) followed by the LZW code stream.
    pub data: Vec<u8>,
}

/// The first index where `a` and `b` (of one length) differ: eight bytes at a time.
fn first_difference(a: &[u8], b: &[u8]) -> Option<usize> {
    let n = a.len().min(b.len());
    let mut i = 0;
    while i + 8 <= n {
        let x = u64::from_le_bytes(a[i..i + 8].try_into().unwrap());
        let y = u64::from_le_bytes(b[i..i + 8].try_into().unwrap());
        if x != y {
            return Some(i + ((x ^ y).trailing_zeros() / 8) as usize);
        }
        i += 8;
    }
    (i..n).find(|&k| a[k] != b[k])
}

/// The last index where `a` and `b` (of one length) differ: eight bytes at a time.
fn last_difference(a: &[u8], b: &[u8]) -> Option<usize> {
    let n = a.len().min(b.len());
    let mut end = n;
    while end >= 8 {
        let x = u64::from_le_bytes(a[end - 8..end].try_into().unwrap());
        let y = u64::from_le_bytes(b[end - 8..end].try_into().unwrap());
        if x != y {
            return Some(end - 1 - ((x ^ y).leading_zeros() / 8) as usize);
        }
        end -= 8;
    }
    (0..end).rev().find(|&k| a[k] != b[k])
}

/// The smallest rectangle `(x0, y0, x1, y1)` (inclusive) holding every pixel where `a`
/// and `b` (images `w` wide) differ, or `None` when they are the same.
fn changed(a: &[u8], b: &[u8], w: usize) -> Option<(usize, usize, usize, usize)> {
    let rows = a.chunks_exact(w).zip(b.chunks_exact(w));
    let mut found: Option<(usize, usize, usize, usize)> = None;
    for (y, (ra, rb)) in rows.enumerate() {
        if ra == rb {
            continue;
        }
        let (x0, x1) = match found {
            // Only the columns outside the rectangle so far need looking at.
            Some((x0, _, x1, _)) => (
                first_difference(&ra[..x0], &rb[..x0]).unwrap_or(x0),
                last_difference(&ra[x1 + 1..], &rb[x1 + 1..]).map_or(x1, |k| x1 + 1 + k),
            ),
            None => (
                first_difference(ra, rb).unwrap_or(0),
                last_difference(ra, rb).unwrap_or(0),
            ),
        };
        found = Some(match found {
            Some((_, y0, _, _)) => (x0, y0, x1, y),
            None => (x0, y, x1, y),
        });
    }
    found
}

/// Encodes frame `cur` (indices, `w`×`h`) after `prev` (the previous frame's indices, or
/// `None` for the first frame); `scratch` is reused between calls.
pub(crate) fn encode(
    lzw: &mut Lzw,
    prev: Option<&[u8]>,
    cur: &[u8],
    (w, h): (usize, usize),
    scratch: &mut Vec<u8>,
) -> GifFrame {
    debug_assert_eq!(cur.len(), w * h);
    let mut data = vec![8u8];
    let Some(prev) = prev else {
        lzw.encode(cur, 8, &mut data);
        return GifFrame {
            left: 0,
            top: 0,
            width: w as u16,
            height: h as u16,
            transparent: false,
            data,
        };
    };
    let Some((x0, y0, x1, y1)) = changed(prev, cur, w) else {
        // Nothing changed: one transparent pixel keeps the frame's time.
        lzw.encode(&[TRANSPARENT], 8, &mut data);
        return GifFrame {
            left: 0,
            top: 0,
            width: 1,
            height: 1,
            transparent: true,
            data,
        };
    };
    scratch.clear();
    for y in y0..=y1 {
        let (c, p) = (
            &cur[y * w + x0..=y * w + x1],
            &prev[y * w + x0..=y * w + x1],
        );
        scratch.extend(
            c.iter()
                .zip(p)
                .map(|(&c, &p)| if c == p { TRANSPARENT } else { c }),
        );
    }
    lzw.encode(scratch, 8, &mut data);
    GifFrame {
        left: x0 as u16,
        top: y0 as u16,
        width: (x1 - x0 + 1) as u16,
        height: (y1 - y0 + 1) as u16,
        transparent: true,
        data,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The eight-at-a-time searches find what a byte-by-byte one does.
    #[test]
    fn differences_are_found_as_byte_by_byte() {
        let mut seed = 7u32;
        let mut next = || {
            seed = seed.wrapping_mul(1_103_515_245).wrapping_add(12_345);
            seed >> 16
        };
        for _ in 0..2000 {
            let n = (next() % 40) as usize;
            let a: Vec<u8> = (0..n).map(|_| (next() % 3) as u8).collect();
            let mut b = a.clone();
            for _ in 0..(next() % 3) {
                if n > 0 {
                    let k = next() as usize % n;
                    b[k] = b[k].wrapping_add(1 + (next() % 2) as u8);
                }
            }
            let first = (0..n).find(|&k| a[k] != b[k]);
            let last = (0..n).rev().find(|&k| a[k] != b[k]);
            assert_eq!(first_difference(&a, &b), first, "{a:?} {b:?}");
            assert_eq!(last_difference(&a, &b), last, "{a:?} {b:?}");
        }
    }

    #[test]
    fn the_rectangle_is_the_smallest_one_holding_every_change() {
        let (w, h) = (20, 10);
        let a = vec![3u8; w * h];
        assert_eq!(changed(&a, &a, w), None);
        let mut b = a.clone();
        b[2 * w + 5] = 1;
        b[7 * w + 3] = 1;
        b[4 * w + 17] = 1;
        assert_eq!(changed(&a, &b, w), Some((3, 2, 17, 7)));
        let mut c = a.clone();
        c[0] = 9;
        c[w * h - 1] = 9;
        assert_eq!(changed(&a, &c, w), Some((0, 0, w - 1, h - 1)));
    }
}
