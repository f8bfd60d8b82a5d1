//! GIF's variable-width LZW compression of 8-bit colour indices (GIF89a, appendix F),
//! written for speed: the string table is an open-addressing hash table of 8192 slots
//! (48 kB, in the cache) cleared only when the table fills, and codes are packed into a
//! 64-bit accumulator.  The weezl encoder the `gif` crate uses took 5.7 ms for a 640×480
//! frame on the project's machine, which made it the slowest step of writing a GIF.
//!
//! The code stream follows giflib's encoder: a clear code first, the code width grows
//! after emitting a code when the next free code reaches the width's limit, and a clear
//! code is sent (and the table emptied) instead of assigning code 4095.

/// Hash slots: a power of two, at least twice the 4096 codes so probes stay short.
const SLOTS: usize = 8192;
const EMPTY: u32 = u32::MAX;
const MAX_CODE: u32 = 4095;

/// A reusable encoder (its table is kept between frames).
pub(crate) struct Lzw {
    keys: Box<[u32; SLOTS]>,
    codes: Box<[u16; SLOTS]>,
}

impl Default for Lzw {
    fn default() -> Self {
        Lzw {
            keys: Box::new([EMPTY; SLOTS]),
            codes: Box::new([0; SLOTS]),
        }
    }
}

/// Bits into bytes, least significant bit first.
struct Bits<'a> {
    out: &'a mut Vec<u8>,
    acc: u64,
    n: u32,
}

impl Bits<'_> {
    #[inline(always)]
    fn put(&mut self, code: u32, width: u32) {
        self.acc |= (code as u64) << self.n;
        self.n += width;
        if self.n >= 32 {
            self.out.extend_from_slice(&(self.acc as u32).to_le_bytes());
            self.acc >>= 32;
            self.n -= 32;
        }
    }

    fn finish(mut self) {
        while self.n > 0 {
            self.out.push(self.acc as u8);
            self.acc >>= 8;
            self.n = self.n.saturating_sub(8);
        }
    }
}

#[inline(always)]
fn slot(key: u32) -> usize {
    (key.wrapping_mul(0x9E37_79B1) >> (32 - SLOTS.trailing_zeros())) as usize
}

impl Lzw {
    /// Appends the LZW code stream of `data` (indices below 2^`min_code_size`) to `out`,
    /// without GIF's sub-block framing.  `min_code_size` is 2..=8.
    pub(crate) fn encode(&mut self, data: &[u8], min_code_size: u32, out: &mut Vec<u8>) {
        debug_assert!((2..=8).contains(&min_code_size));
        let clear = 1u32 << min_code_size;
        let eoi = clear + 1;
        let mut bits = Bits { out, acc: 0, n: 0 };
        let mut width = min_code_size + 1;
        let mut next = clear + 2;
        self.keys.fill(EMPTY);
        bits.put(clear, width);
        let Some((&first, rest)) = data.split_first() else {
            bits.put(eoi, width);
            bits.finish();
            return;
        };
        let mut prefix = first as u32;
        for &b in rest {
            let key = (prefix << 8) | b as u32;
            let mut s = slot(key);
            loop {
                let k = self.keys[s];
                if k == key {
                    prefix = self.codes[s] as u32;
                    break;
                }
                if k == EMPTY {
                    // Not in the table: emit the prefix, add prefix + b, start again at b.
                    bits.put(prefix, width);
                    if next >= (1 << width) && width < 12 {
                        width += 1;
                    }
                    if next == MAX_CODE {
                        bits.put(clear, width);
                        self.keys.fill(EMPTY);
                        width = min_code_size + 1;
                        next = clear + 2;
                    } else {
                        self.keys[s] = key;
                        self.codes[s] = next as u16;
                        next += 1;
                    }
                    prefix = b as u32;
                    break;
                }
                s = (s + 1) & (SLOTS - 1);
            }
        }
        bits.put(prefix, width);
        if next >= (1 << width) && width < 12 {
            width += 1;
        }
        bits.put(eoi, width);
        bits.finish();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn decode(data: &[u8], min: u8) -> Vec<u8> {
        let mut d = weezl::decode::Decoder::new(weezl::BitOrder::Lsb, min);
        d.decode(data).expect("a valid LZW stream")
    }

    #[test]
    fn round_trips_through_an_independent_decoder() {
        let mut lzw = Lzw::default();
        let mut cases: Vec<(Vec<u8>, u32)> = vec![
            (vec![], 8),
            (vec![7], 8),
            (vec![1, 1, 1, 1, 1, 1, 1, 1], 2),
            (vec![255; 100_000], 8),
            ((0..=255u8).cycle().take(70_000).collect(), 8),
        ];
        // Pseudo-random data fills the table many times (clear codes, width changes).
        let mut x = 12345u32;
        let noisy: Vec<u8> = (0..300_000)
            .map(|i| {
                x = x.wrapping_mul(1_103_515_245).wrapping_add(12345);
                if i % 7 < 3 {
                    (x >> 24) as u8
                } else {
                    (i / 50 % 256) as u8
                }
            })
            .collect();
        cases.push((noisy, 8));
        cases.push(((0..50_000u32).map(|i| (i * 7 % 16) as u8).collect(), 4));
        for (data, min) in cases {
            let mut out = Vec::new();
            lzw.encode(&data, min, &mut out);
            assert_eq!(decode(&out, min as u8), data, "min code size {min}");
        }
    }
}
