//! A 3×5 pixel font for the time stamps of contact sheets: digits, `.`, `s`, `:`.

const GLYPHS: &[(char, [u8; 5])] = &[
    ('0', [0b111, 0b101, 0b101, 0b101, 0b111]),
    ('1', [0b010, 0b110, 0b010, 0b010, 0b111]),
    ('2', [0b111, 0b001, 0b111, 0b100, 0b111]),
    ('3', [0b111, 0b001, 0b111, 0b001, 0b111]),
    ('4', [0b101, 0b101, 0b111, 0b001, 0b001]),
    ('5', [0b111, 0b100, 0b111, 0b001, 0b111]),
    ('6', [0b111, 0b100, 0b111, 0b101, 0b111]),
    ('7', [0b111, 0b001, 0b010, 0b010, 0b010]),
    ('8', [0b111, 0b101, 0b111, 0b101, 0b111]),
    ('9', [0b111, 0b101, 0b111, 0b001, 0b111]),
    ('.', [0b000, 0b000, 0b000, 0b000, 0b010]),
    (':', [0b000, 0b010, 0b000, 0b010, 0b000]),
    ('s', [0b000, 0b111, 0b100, 0b011, 0b111]),
    (' ', [0; 5]),
];

/// Draws `text` at (`x`, `y`) into an RGBA buffer `width` wide, each font pixel `scale`
/// pixels square, in `colour`.  Unknown characters are skipped.
#[allow(clippy::too_many_arguments)]
pub fn draw_text(
    rgba: &mut [u8],
    width: u32,
    height: u32,
    x: u32,
    y: u32,
    scale: u32,
    colour: [u8; 3],
    text: &str,
) {
    let mut cx = x;
    for ch in text.chars() {
        let Some((_, rows)) = GLYPHS.iter().find(|(c, _)| *c == ch) else {
            continue;
        };
        for (ry, row) in rows.iter().enumerate() {
            for rx in 0..3 {
                if row & (0b100 >> rx) == 0 {
                    continue;
                }
                for dy in 0..scale {
                    for dx in 0..scale {
                        let (px, py) = (cx + rx * scale + dx, y + ry as u32 * scale + dy);
                        if px < width && py < height {
                            let i = ((py * width + px) * 4) as usize;
                            rgba[i..i + 3].copy_from_slice(&colour);
                            rgba[i + 3] = 255;
                        }
                    }
                }
            }
        }
        cx += 4 * scale;
    }
}
