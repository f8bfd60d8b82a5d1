//! Text on frames: a 5×9 pixel font for all printable ASCII (our own glyphs, 7 rows to
//! the baseline and 2 for descenders, from `tools/font5x9.py`), drawn at an integer scale, and panels of wrapped lines — how the
//! viewer shows errors and warnings inside the window.

use crate::Image;

#[path = "font5x9_table.rs"]
mod table;

/// Width of one character cell in font pixels (5 columns and a gap).
pub const CELL_W: u32 = 6;
/// Height of one line in font pixels (9 rows and a gap).
pub const LINE_H: u32 = 10;

/// The degree sign, which joint-limit messages use.
const DEGREE: [u8; 9] = [0x0c, 0x12, 0x12, 0x0c, 0, 0, 0, 0, 0];

/// The glyph rows of `c`: printable ASCII, the degree sign, typographic dashes, quotes and
/// `×` as their ASCII look-alikes; anything else is drawn as `?`.
fn glyph(c: char) -> &'static [u8; 9] {
    let c = match c {
        '°' => return &DEGREE,
        '—' | '–' | '−' => '-',
        '‘' | '’' => '\'',
        '“' | '”' => '"',
        '×' => 'x',
        '→' => '>',
        c => c,
    };
    let code = c as u32;
    let i = if (32..127).contains(&code) {
        code - 32
    } else {
        b'?' as u32 - 32
    };
    &table::GLYPHS[i as usize]
}

/// Draws `text` with its top-left corner at (`x`, `y`), each font pixel `scale` pixels
/// square, clipped to the image.
pub fn draw(img: &mut Image, x: i32, y: i32, scale: u32, colour: [u8; 3], text: &str) {
    let s = scale.max(1) as i32;
    for (k, c) in text.chars().enumerate() {
        let gx = x + k as i32 * CELL_W as i32 * s;
        if gx >= img.width as i32 {
            break;
        }
        for (ry, row) in glyph(c).iter().enumerate() {
            for rx in 0..5 {
                if row & (0x10 >> rx) == 0 {
                    continue;
                }
                for dy in 0..s {
                    for dx in 0..s {
                        let (px, py) = (gx + rx * s + dx, y + ry as i32 * s + dy);
                        if px >= 0 && py >= 0 && (px as u32) < img.width && (py as u32) < img.height
                        {
                            let i = ((py as u32 * img.width + px as u32) * 4) as usize;
                            img.rgba[i..i + 3].copy_from_slice(&colour);
                            img.rgba[i + 3] = 255;
                        }
                    }
                }
            }
        }
    }
}

/// Splits `text` into lines of at most `max` characters, at spaces where it can.
pub fn wrap(text: &str, max: usize) -> Vec<String> {
    let max = max.max(1);
    let mut out = Vec::new();
    for para in text.lines() {
        let mut line = String::new();
        for word in para.split(' ') {
            let mut word: Vec<char> = word.chars().collect();
            while word.len() > max {
                if !line.is_empty() {
                    out.push(std::mem::take(&mut line));
                }
                out.push(word.drain(..max).collect());
            }
            let w: String = word.into_iter().collect();
            let len = line.chars().count();
            if len > 0 && len + 1 + w.chars().count() > max {
                out.push(std::mem::take(&mut line));
            }
            if !line.is_empty() {
                line.push(' ');
            }
            line.push_str(&w);
        }
        out.push(line);
    }
    out
}

/// Where a panel sits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Edge {
    Top,
    Bottom,
}

/// Draws `text`, wrapped to the image width, on a filled band along `edge` (at most
/// `max_lines` lines; a last line says how many more there are).  Returns the band height.
pub fn panel(
    img: &mut Image,
    edge: Edge,
    background: [u8; 3],
    colour: [u8; 3],
    text: &str,
    max_lines: usize,
) -> u32 {
    // Large enough to read at arm's length: 2× on frames 640 wide and up.
    let scale = if img.width >= 640 { 2 } else { 1 };
    let pad = 4 * scale;
    let cols = ((img.width.saturating_sub(2 * pad)) / (CELL_W * scale)).max(1) as usize;
    let mut lines = wrap(text, cols);
    if lines.len() > max_lines.max(1) {
        let more = lines.len() - (max_lines.max(1) - 1);
        lines.truncate(max_lines.max(1) - 1);
        lines.push(format!("... ({more} more lines)"));
    }
    let h = (lines.len() as u32 * LINE_H * scale + 2 * pad).min(img.height);
    let y0 = match edge {
        Edge::Top => 0,
        Edge::Bottom => img.height - h,
    };
    for y in y0..y0 + h {
        for x in 0..img.width {
            let i = ((y * img.width + x) * 4) as usize;
            img.rgba[i..i + 3].copy_from_slice(&background);
            img.rgba[i + 3] = 255;
        }
    }
    for (k, l) in lines.iter().enumerate() {
        let y = y0 + pad + k as u32 * LINE_H * scale;
        draw(img, pad as i32, y as i32, scale, colour, l);
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    fn blank(w: u32, h: u32) -> Image {
        Image {
            width: w,
            height: h,
            rgba: vec![0; (w * h * 4) as usize],
        }
    }

    fn lit(img: &Image, x: u32, y: u32) -> bool {
        img.rgba[((y * img.width + x) * 4) as usize] > 0
    }

    #[test]
    fn glyphs_are_drawn_where_their_bits_are() {
        let mut img = blank(20, 10);
        draw(&mut img, 0, 0, 1, [255, 255, 255], "L");
        // L: the left column all lit, the bottom row all lit, nothing else.
        let on: Vec<(u32, u32)> = (0..10)
            .flat_map(|y| (0..20).map(move |x| (x, y)))
            .filter(|&(x, y)| lit(&img, x, y))
            .collect();
        let want: Vec<(u32, u32)> = (0..7)
            .map(|y| (0, y))
            .chain((1..5).map(|x| (x, 6)))
            .collect();
        let mut want = want;
        want.sort_by_key(|&(x, y)| (y, x));
        assert_eq!(on, want);
        // Scaled and clipped without panicking.
        draw(&mut img, 15, 5, 3, [255, 0, 0], "W~é");
        draw(&mut img, -40, -40, 2, [255, 0, 0], "off the edge");
    }

    #[test]
    fn every_printable_character_has_a_distinct_glyph() {
        let mut seen = std::collections::HashMap::new();
        for c in '!'..='~' {
            let g = glyph(c);
            assert!(g.iter().any(|r| *r != 0), "{c} is blank");
            if let Some(other) = seen.insert(*g, c) {
                panic!("{c} and {other} look the same");
            }
        }
        assert_eq!(glyph('é'), glyph('?'));
        assert_eq!(glyph('—'), glyph('-'));
        assert_ne!(glyph('°'), glyph('?'));
    }

    #[test]
    fn wrapping_breaks_at_spaces_and_splits_long_words() {
        assert_eq!(
            wrap("error: no joint named l_elbw here", 12),
            ["error: no", "joint named", "l_elbw here"]
        );
        assert_eq!(wrap("abcdefghij", 4), ["abcd", "efgh", "ij"]);
        assert_eq!(wrap("a\nb", 10), ["a", "b"]);
    }

    #[test]
    fn panels_fill_their_band_and_say_what_was_left_out() {
        let mut img = blank(120, 200);
        let text = (0..30)
            .map(|i| format!("line {i}"))
            .collect::<Vec<_>>()
            .join("\n");
        let h = panel(
            &mut img,
            Edge::Bottom,
            [200, 30, 30],
            [255, 255, 255],
            &text,
            4,
        );
        assert_eq!(h, 4 * LINE_H + 8);
        assert_eq!(&img.rgba[((199 * 120) * 4) as usize..][..3], &[200, 30, 30]);
        assert_eq!(img.rgba[0], 0, "nothing drawn above the band");
    }
}
