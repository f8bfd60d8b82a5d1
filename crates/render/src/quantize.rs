//! Colours for GIF: one palette for a whole animation, chosen from the colours the
//! renderer drew, and a fast, exact nearest-colour mapping with optional ordered
//! dithering.
//!
//! * **Histogram**: pixels counted in 2^18 cells (6 bits a channel), each keeping the sum
//!   of its exact colours, so palette colours are true means, not cell centres.
//! * **Palette**: the cells split by variance (Wu-style median cut: the box with the
//!   largest squared error is cut along its widest channel where the two halves' error is
//!   least) into at most 255 boxes, each box's mean a colour; index 255 is left for
//!   transparency.
//! * **Mapping**: every pixel gets its exact nearest palette colour (squared RGB
//!   distance, ties to the lower index).  The search is pruned by a table over the same
//!   cells, filled as cells are met: for a cell, only the colours that can be nearest to
//!   some point in it (those whose least distance to the cell is at most the smallest
//!   greatest distance) are kept — usually one, so most pixels cost a table look-up.
//! * **Ordered dithering** adds an 8×8 Bayer threshold (scaled to the palette's typical
//!   spacing, the same for R, G and B so greys stay grey) before the look-up.  It depends
//!   only on the pixel's place and colour, so pixels that do not change between frames
//!   keep their index and GIF frames can still skip them.

use crate::Image;

/// The palette index left free for transparent pixels.
pub const TRANSPARENT: u8 = 255;
/// The most colours a palette holds (one index is transparency).
pub const MAX_COLOURS: usize = 255;

/// How colours between palette entries are shown.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Dither {
    /// Each pixel the nearest palette colour.
    None,
    /// An 8×8 Bayer pattern: gradients show as fine patterns instead of bands.
    #[default]
    Ordered,
}

const CELLS: usize = 1 << 18;

#[inline(always)]
fn cell(r: u8, g: u8, b: u8) -> usize {
    ((r as usize >> 2) << 12) | ((g as usize >> 2) << 6) | (b as usize >> 2)
}

/// Counts of rendered colours (for [`Palette::from_histogram`]).
pub struct Histogram {
    /// Per cell: pixel count, and the sums of R, G and B.
    bins: Vec<[u64; 4]>,
}

impl Default for Histogram {
    fn default() -> Self {
        Histogram {
            bins: vec![[0; 4]; CELLS],
        }
    }
}

impl Histogram {
    /// Counts every pixel of `img` (alpha is ignored).
    pub fn add(&mut self, img: &Image) {
        // Runs of one colour (backgrounds) are counted at once.
        let mut run = (u32::MAX, 0u64);
        let flush = |bins: &mut [[u64; 4]], (c, n): (u32, u64)| {
            if n > 0 {
                let (r, g, b) = (c as u8, (c >> 8) as u8, (c >> 16) as u8);
                let bin = &mut bins[cell(r, g, b)];
                bin[0] += n;
                bin[1] += n * r as u64;
                bin[2] += n * g as u64;
                bin[3] += n * b as u64;
            }
        };
        for p in img.rgba.chunks_exact(4) {
            let c = u32::from_le_bytes([p[0], p[1], p[2], p[3]]) & 0x00ff_ffff;
            if c == run.0 {
                run.1 += 1;
            } else {
                flush(&mut self.bins, run);
                run = (c, 1);
            }
        }
        flush(&mut self.bins, run);
    }

    /// Adds another histogram's counts.
    pub fn merge(&mut self, other: &Histogram) {
        for (a, b) in self.bins.iter_mut().zip(&other.bins) {
            for k in 0..4 {
                a[k] += b[k];
            }
        }
    }
}

/// A colour cell with its pixels: count and mean colour.
#[derive(Clone, Copy)]
struct Point {
    w: f64,
    c: [f64; 3],
}

/// A box of points being cut: its range in `points`, and its squared error.
struct Boxed {
    lo: usize,
    hi: usize,
    sse: f64,
}

fn stats(points: &[Point]) -> (f64, [f64; 3], [f64; 3]) {
    let (mut w, mut s, mut s2) = (0.0, [0.0; 3], [0.0; 3]);
    for p in points {
        w += p.w;
        for k in 0..3 {
            s[k] += p.w * p.c[k];
            s2[k] += p.w * p.c[k] * p.c[k];
        }
    }
    (w, s, s2)
}

fn sse(w: f64, s: &[f64; 3], s2: &[f64; 3]) -> f64 {
    if w <= 0.0 {
        return 0.0;
    }
    (0..3)
        .map(|k| s2[k] - s[k] * s[k] / w)
        .sum::<f64>()
        .max(0.0)
}

/// An animation's palette and what the mapping needs of it.
#[derive(Clone, Debug)]
pub struct Palette {
    /// The colours, `len() <= MAX_COLOURS`.
    pub colours: Vec<[u8; 3]>,
    /// Ordered-dither offsets (8×8), in colour levels.
    dither: [i16; 64],
}

/// The 8×8 Bayer matrix.
const BAYER8: [u8; 64] = [
    0, 32, 8, 40, 2, 34, 10, 42, 48, 16, 56, 24, 50, 18, 58, 26, 12, 44, 4, 36, 14, 46, 6, 38, 60,
    28, 52, 20, 62, 30, 54, 22, 3, 35, 11, 43, 1, 33, 9, 41, 51, 19, 59, 27, 49, 17, 57, 25, 15,
    47, 7, 39, 13, 45, 5, 37, 63, 31, 55, 23, 61, 29, 53, 21,
];

impl Palette {
    /// At most `max` (≤ 255) colours for the counted pixels.
    pub fn from_histogram(h: &Histogram, max: usize) -> Palette {
        let max = max.clamp(1, MAX_COLOURS);
        let mut points: Vec<Point> = h
            .bins
            .iter()
            .filter(|b| b[0] > 0)
            .map(|b| {
                let w = b[0] as f64;
                Point {
                    w,
                    c: [b[1] as f64 / w, b[2] as f64 / w, b[3] as f64 / w],
                }
            })
            .collect();
        let mut boxes = Vec::new();
        if !points.is_empty() {
            let (w, s, s2) = stats(&points);
            boxes.push(Boxed {
                lo: 0,
                hi: points.len(),
                sse: sse(w, &s, &s2),
            });
        }
        while boxes.len() < max {
            // The box with the largest error that can still be cut.
            let Some(bi) = (0..boxes.len())
                .filter(|&i| boxes[i].hi - boxes[i].lo > 1 && boxes[i].sse > 0.0)
                .max_by(|&a, &b| boxes[a].sse.total_cmp(&boxes[b].sse))
            else {
                break;
            };
            let (lo, hi) = (boxes[bi].lo, boxes[bi].hi);
            let Some((cut, left, right)) = best_cut(&mut points[lo..hi]) else {
                boxes[bi].sse = 0.0;
                continue;
            };
            boxes[bi] = Boxed {
                lo,
                hi: lo + cut,
                sse: left,
            };
            boxes.push(Boxed {
                lo: lo + cut,
                hi,
                sse: right,
            });
        }
        // Each box's mean, in a stable order (by colour), so that the same histogram
        // always gives the same file.
        let mut colours: Vec<[u8; 3]> = boxes
            .iter()
            .map(|b| {
                let (w, s, _) = stats(&points[b.lo..b.hi]);
                s.map(|v| (v / w).round().clamp(0.0, 255.0) as u8)
            })
            .collect();
        colours.sort_unstable();
        colours.dedup();
        if colours.is_empty() {
            colours.push([0, 0, 0]);
        }
        Palette::new(colours)
    }

    /// A palette of the given colours (at most 255), for tests and fixed palettes.
    pub fn new(mut colours: Vec<[u8; 3]>) -> Palette {
        colours.truncate(MAX_COLOURS);
        // The dither amplitude: the median distance from a colour to its nearest other
        // colour (what one step between neighbouring colours looks like), as the same
        // offset on R, G and B (a step along the grey diagonal: the distance over √3),
        // at least 1 and at most 16 levels.
        let mut nearest: Vec<f64> = colours
            .iter()
            .enumerate()
            .map(|(i, a)| {
                colours
                    .iter()
                    .enumerate()
                    .filter(|&(j, _)| j != i)
                    .map(|(_, b)| dist(*a, *b) as f64)
                    .fold(f64::MAX, f64::min)
                    .sqrt()
            })
            .filter(|d| d.is_finite())
            .collect();
        nearest.sort_by(f64::total_cmp);
        let step =
            (nearest.get(nearest.len() / 2).copied().unwrap_or(2.0) / 3f64.sqrt()).clamp(1.0, 16.0);
        let dither = BAYER8
            .map(|t| ((t as f64 + 0.5) / 64.0 - 0.5) * step)
            .map(|x| x.round() as i16);
        Palette { colours, dither }
    }

    /// The palette as a GIF colour table of 256 entries (the unused ones black).
    pub fn gif_table(&self) -> Vec<u8> {
        let mut t = vec![0u8; 256 * 3];
        for (i, c) in self.colours.iter().enumerate() {
            t[3 * i..3 * i + 3].copy_from_slice(c);
        }
        t
    }

    /// The index of the palette colour nearest to `c` (ties to the lower index), by
    /// searching every colour: what [`Mapper`] computes faster.
    pub fn nearest(&self, c: [u8; 3]) -> u8 {
        let mut best = (u32::MAX, 0);
        for (i, p) in self.colours.iter().enumerate() {
            let d = dist(c, *p);
            if d < best.0 {
                best = (d, i);
            }
        }
        best.1 as u8
    }
}

#[inline(always)]
fn dist(a: [u8; 3], b: [u8; 3]) -> u32 {
    (0..3)
        .map(|k| {
            let d = a[k] as i32 - b[k] as i32;
            (d * d) as u32
        })
        .sum()
}

/// The best place to cut `points` in two (sorted along the channel with the widest
/// spread): the cut that leaves the least total squared error.  Returns the cut and the
/// two halves' errors.
fn best_cut(points: &mut [Point]) -> Option<(usize, f64, f64)> {
    let mut lo = [f64::MAX; 3];
    let mut hi = [f64::MIN; 3];
    for p in points.iter() {
        for k in 0..3 {
            lo[k] = lo[k].min(p.c[k]);
            hi[k] = hi[k].max(p.c[k]);
        }
    }
    let axis = (0..3).max_by(|&a, &b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b])))?;
    if hi[axis] <= lo[axis] {
        return None;
    }
    points.sort_unstable_by(|a, b| {
        a.c[axis]
            .total_cmp(&b.c[axis])
            .then(a.c[(axis + 1) % 3].total_cmp(&b.c[(axis + 1) % 3]))
            .then(a.c[(axis + 2) % 3].total_cmp(&b.c[(axis + 2) % 3]))
    });
    let (tw, ts, ts2) = stats(points);
    let (mut w, mut s, mut s2) = (0.0, [0.0; 3], [0.0; 3]);
    let mut best: Option<(usize, f64, f64)> = None;
    for i in 0..points.len() - 1 {
        let p = points[i];
        w += p.w;
        for k in 0..3 {
            s[k] += p.w * p.c[k];
            s2[k] += p.w * p.c[k] * p.c[k];
        }
        // Only cut between different values of the axis.
        if points[i + 1].c[axis] == p.c[axis] {
            continue;
        }
        let left = sse(w, &s, &s2);
        let rs = [ts[0] - s[0], ts[1] - s[1], ts[2] - s[2]];
        let rs2 = [ts2[0] - s2[0], ts2[1] - s2[1], ts2[2] - s2[2]];
        let right = sse(tw - w, &rs, &rs2);
        if best.is_none_or(|(_, l, r)| left + right < l + r) {
            best = Some((i + 1, left, right));
        }
    }
    best
}

/// Maps images to palette indices (one per thread: it fills its tables as it meets new
/// colours).
pub struct Mapper<'p> {
    palette: &'p Palette,
    /// Per cell: 0 not yet looked at; `SINGLE | i` when colour `i` is nearest to all of
    /// it; else `block + 1`, a block of the cell's 64 exact colours below.
    cells: Vec<u32>,
    /// Per block: the cell's candidate colours (start and count in `lists`).
    candidates: Vec<(u32, u32)>,
    lists: Vec<u8>,
    /// 64 indices a block (one per exact colour of its cell), [`TRANSPARENT`] until
    /// computed.
    blocks: Vec<u8>,
    /// The last image mapped (its pixels and indices, with its dithering): pixels that
    /// did not change since take their index from it.
    prev: Option<(Vec<u8>, Vec<u8>, u32, Dither)>,
}

const SINGLE: u32 = 1 << 31;

impl<'p> Mapper<'p> {
    pub fn new(palette: &'p Palette) -> Mapper<'p> {
        Mapper {
            palette,
            cells: vec![0; CELLS],
            candidates: Vec::new(),
            lists: Vec::new(),
            blocks: Vec::new(),
            prev: None,
        }
    }

    /// The candidates of a cell: the colours that can be nearest to a point in it.
    #[cold]
    #[inline(never)]
    fn fill(&mut self, key: usize) -> u32 {
        let lo = [(key >> 12) << 2, ((key >> 6) & 63) << 2, (key & 63) << 2].map(|v| v as i32);
        let hi = lo.map(|v| v + 3);
        let mut least_max = u32::MAX;
        let mut ranges = [0u32; MAX_COLOURS];
        for (p, range) in self.palette.colours.iter().zip(&mut ranges) {
            let (mut dmin, mut dmax) = (0u32, 0u32);
            for k in 0..3 {
                let v = p[k] as i32;
                let near = if v < lo[k] {
                    lo[k] - v
                } else if v > hi[k] {
                    v - hi[k]
                } else {
                    0
                };
                let far = (v - lo[k]).abs().max((v - hi[k]).abs());
                dmin += (near * near) as u32;
                dmax += (far * far) as u32;
            }
            least_max = least_max.min(dmax);
            *range = dmin;
        }
        let start = self.lists.len();
        let n = self.palette.colours.len();
        self.lists
            .extend((0..n).filter(|&i| ranges[i] <= least_max).map(|i| i as u8));
        let v = if self.lists.len() - start == 1 {
            let i = self.lists[start];
            self.lists.truncate(start);
            SINGLE | i as u32
        } else {
            self.candidates
                .push((start as u32, (self.lists.len() - start) as u32));
            self.blocks.extend([TRANSPARENT; 64]);
            self.candidates.len() as u32
        };
        self.cells[key] = v;
        v
    }

    /// The nearest of block `b`'s candidates to colour `c`.
    #[cold]
    #[inline(never)]
    fn exact(&mut self, b: usize, c: [u8; 3]) -> u8 {
        let (start, n) = self.candidates[b];
        let mut best = (u32::MAX, 0u8);
        for &i in &self.lists[start as usize..(start + n) as usize] {
            let d = dist(c, self.palette.colours[i as usize]);
            if d < best.0 {
                best = (d, i);
            }
        }
        let sub = ((c[0] as usize & 3) << 4) | ((c[1] as usize & 3) << 2) | (c[2] as usize & 3);
        self.blocks[b * 64 + sub] = best.1;
        best.1
    }

    #[inline(always)]
    fn index(&mut self, r: u8, g: u8, b: u8) -> u8 {
        let key = cell(r, g, b);
        let mut v = self.cells[key];
        if v == 0 {
            v = self.fill(key);
        }
        if v & SINGLE != 0 {
            return v as u8;
        }
        let block = (v - 1) as usize;
        let sub = ((r as usize & 3) << 4) | ((g as usize & 3) << 2) | (b as usize & 3);
        let i = self.blocks[block * 64 + sub];
        if i != TRANSPARENT {
            return i;
        }
        self.exact(block, [r, g, b])
    }

    /// `img`'s pixels as palette indices (row by row) into `out`.  Each pixel gets the
    /// same index whatever was mapped before; what was mapped before only makes it faster
    /// (unchanged pixels are copied).
    pub fn map(&mut self, img: &Image, dither: Dither, out: &mut Vec<u8>) {
        // The image before, kept up to date where this one differs from it as the groups
        // are compared (the groups found equal are already there): copying it whole took
        // 1.5 MB a frame at 640×480.
        let mut prev = self.prev.take().filter(|(rgba, _, w, d)| {
            rgba.len() == img.rgba.len() && *w == img.width && *d == dither
        });
        let same = prev
            .as_mut()
            .map(|(rgba, idx, _, _)| (rgba.as_mut_slice(), idx.as_mut_slice()));
        match dither {
            Dither::None => self.map_with::<false>(img, same, out),
            Dither::Ordered => self.map_with::<true>(img, same, out),
        }
        self.prev =
            Some(prev.unwrap_or_else(|| (img.rgba.clone(), out.clone(), img.width, dither)));
    }

    fn map_with<const DITHER: bool>(
        &mut self,
        img: &Image,
        mut prev: Option<(&mut [u8], &mut [u8])>,
        out: &mut Vec<u8>,
    ) {
        let w = img.width as usize;
        let n = img.rgba.len() / 4;
        out.clear();
        out.resize(n, 0);
        if w == 0 {
            return;
        }
        // Eight pixels equal to the same eight of the previous image, or to the eight
        // before them (which had the same dither offsets), copy those indices; a pixel
        // equal to the last one with the same offset gets its index.  Unchanged,
        // background and flat areas cost a comparison.
        let offsets = self.palette.dither;
        for (y, (row, idx)) in img
            .rgba
            .chunks_exact(4 * w)
            .zip(out.chunks_exact_mut(w))
            .enumerate()
        {
            let mut before = prev.as_mut().map(|(rgba, idx)| {
                (
                    &mut rgba[4 * w * y..4 * w * (y + 1)],
                    &mut idx[w * y..w * (y + 1)],
                )
            });
            let o = &offsets[(y & 7) * 8..(y & 7) * 8 + 8];
            let (mut last, mut last_index) = ([u32::MAX; 8], [0u8; 8]);
            let mut x0 = 0;
            while x0 < w {
                let end = (x0 + 8).min(w);
                if end == x0 + 8 {
                    let group = words(&row[4 * x0..4 * x0 + 32]);
                    if let Some((prow, pidx)) = before.as_ref() {
                        if group == words(&prow[4 * x0..4 * x0 + 32]) {
                            let same: [u8; 8] = pidx[x0..x0 + 8].try_into().unwrap();
                            idx[x0..x0 + 8].copy_from_slice(&same);
                            x0 = end;
                            continue;
                        }
                    }
                    if x0 >= 8 && group == words(&row[4 * x0 - 32..4 * x0]) {
                        let same: [u8; 8] = idx[x0 - 8..x0].try_into().unwrap();
                        idx[x0..x0 + 8].copy_from_slice(&same);
                        if let Some((prow, pidx)) = before.as_mut() {
                            prow[4 * x0..4 * end].copy_from_slice(&row[4 * x0..4 * end]);
                            pidx[x0..end].copy_from_slice(&same);
                        }
                        x0 = end;
                        continue;
                    }
                }
                for x in x0..end {
                    let p = &row[4 * x..4 * x + 4];
                    let c = u32::from_le_bytes([p[0], p[1], p[2], p[3]]) & 0x00ff_ffff;
                    let slot = if DITHER { x & 7 } else { 0 };
                    if c == last[slot] {
                        idx[x] = last_index[slot];
                        continue;
                    }
                    let (mut r, mut g, mut b) = (p[0], p[1], p[2]);
                    if DITHER {
                        let d = o[slot];
                        let f = |v: u8| (v as i16 + d).clamp(0, 255) as u8;
                        (r, g, b) = (f(r), f(g), f(b));
                    }
                    let k = self.index(r, g, b);
                    (last[slot], last_index[slot], idx[x]) = (c, k, k);
                }
                if let Some((prow, pidx)) = before.as_mut() {
                    prow[4 * x0..4 * end].copy_from_slice(&row[4 * x0..4 * end]);
                    pidx[x0..end].copy_from_slice(&idx[x0..end]);
                }
                x0 = end;
            }
        }
    }
}

/// 32 bytes (eight pixels) as four words, for comparing without a `memcmp` call.
#[inline(always)]
fn words(b: &[u8]) -> [u64; 4] {
    let w = |k: usize| u64::from_le_bytes(b[8 * k..8 * k + 8].try_into().unwrap());
    [w(0), w(1), w(2), w(3)]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image(w: u32, h: u32, f: impl Fn(u32, u32) -> [u8; 3]) -> Image {
        let mut img = Image::new(w, h);
        for y in 0..h {
            for x in 0..w {
                let i = 4 * (y * w + x) as usize;
                let c = f(x, y);
                img.rgba[i..i + 3].copy_from_slice(&c);
                img.rgba[i + 3] = 255;
            }
        }
        img
    }

    #[test]
    fn few_colours_are_kept_exactly() {
        let cols = [
            [10, 20, 30],
            [200, 10, 10],
            [0, 0, 0],
            [255, 255, 255],
            [90, 91, 92],
        ];
        let img = image(50, 40, |x, y| cols[((x / 7 + y / 5) % 5) as usize]);
        let mut h = Histogram::default();
        h.add(&img);
        let p = Palette::from_histogram(&h, 255);
        let mut sorted = cols.to_vec();
        sorted.sort();
        assert_eq!(p.colours, sorted);
    }

    #[test]
    fn the_table_gives_the_exact_nearest_colour() {
        // A palette from a colourful image, then every 3rd colour of the cube mapped both
        // ways.
        let img = image(256, 256, |x, y| {
            [x as u8, y as u8, ((x * 3 + y * 5) % 256) as u8]
        });
        let mut h = Histogram::default();
        h.add(&img);
        let p = Palette::from_histogram(&h, 255);
        assert_eq!(p.colours.len(), 255);
        let mut m = Mapper::new(&p);
        for r in (0..256).step_by(3) {
            for g in (0..256).step_by(5) {
                for b in (0..256).step_by(7) {
                    let c = [r as u8, g as u8, b as u8];
                    assert_eq!(m.index(c[0], c[1], c[2]), p.nearest(c), "{c:?}");
                }
            }
        }
    }

    /// A mapper that kept the images before maps each image as a fresh one does: the
    /// parts of the image before that it keeps up to date (where an image differs from
    /// the one before) are the parts the next comparison reads.
    #[test]
    fn mapping_after_other_images_is_mapping_afresh() {
        let colour = |x: u32, y: u32, k: u32| {
            [
                (x * 7 + k * 40) as u8,
                (y * 5) as u8,
                ((x / 9 + y / 5 + k) * 30) as u8,
            ]
        };
        // Frames that differ in parts: a block moves, the rest stays (a width that is not
        // a multiple of eight leaves a short group at each row's end).
        let frames: Vec<Image> = (0..5)
            .map(|k| {
                image(61, 23, |x, y| {
                    if (k * 9..k * 9 + 14).contains(&x) && y > 4 {
                        colour(x, y, k + 1)
                    } else {
                        colour(x, y, 0)
                    }
                })
            })
            .collect();
        let mut h = Histogram::default();
        for f in &frames {
            h.add(f);
        }
        let p = Palette::from_histogram(&h, 200);
        for dither in [Dither::None, Dither::Ordered] {
            let mut kept = Mapper::new(&p);
            for f in frames.iter().chain(frames.iter().rev()) {
                let (mut a, mut b) = (Vec::new(), Vec::new());
                kept.map(f, dither, &mut a);
                Mapper::new(&p).map(f, dither, &mut b);
                assert_eq!(a, b, "{dither:?}");
            }
        }
    }

    #[test]
    fn a_grey_gradient_gets_many_greys_and_dithering_keeps_its_mean() {
        // Bands of 8 rows (one Bayer tile high), one grey each.
        let img = image(64, 256, |_, y| [(y / 8 * 8 + 3) as u8; 3]);
        let mut h = Histogram::default();
        h.add(&img);
        let p = Palette::from_histogram(&h, 16);
        assert_eq!(p.colours.len(), 16);
        assert!(p.colours.iter().all(|c| c[0] == c[1] && c[1] == c[2]));
        let mut m = Mapper::new(&p);
        let mut out = Vec::new();
        m.map(&img, Dither::Ordered, &mut out);
        // Each band's mean stays within two levels of its grey, where undithered pixels
        // are a quarter of a palette step (4 of 16 levels) off.
        let (lo, hi) = (p.colours[0][0] as usize, p.colours[15][0] as usize);
        for band in 0..32 {
            let grey = band * 8 + 3;
            if grey < lo || grey > hi {
                continue;
            }
            let px = &out[band * 8 * 64..(band + 1) * 8 * 64];
            let mean = px
                .iter()
                .map(|&i| p.colours[i as usize][0] as f64)
                .sum::<f64>()
                / px.len() as f64;
            assert!((mean - grey as f64).abs() < 2.0, "grey {grey}: {mean}");
        }
    }
}
