//! Fixed-point formatting of the numbers in messages: what `format!("{x:.3}")` writes,
//! written without the exact-decimal machinery of the standard formatter (a tenth of the
//! work: a script with thousands of joint-limit warnings spent a tenth of `gebaar check`
//! formatting their numbers).

use std::fmt;

/// `self.0` with `self.1` digits after the point (at most 3; more are taken as 3),
/// written exactly as `format!("{:.N$}", self.0)` writes it.
///
/// Why it is exact: an `f32` times 10ⁿ (n ≤ 3) needs at most 24 + 10 bits of mantissa, so
/// the product in `f64` is the exact value; rounding that to an integer with ties to even
/// is what the standard formatter does with the exact decimal expansion.  The sign of
/// negative numbers that round to zero is kept, as the standard formatter keeps it.
/// Values too large for the integer path, infinities and NaN go to the standard formatter.
#[derive(Clone, Copy, Debug)]
pub struct Fixed(pub f32, pub u8);

impl fmt::Display for Fixed {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let d = self.1.min(3) as usize;
        let v = self.0;
        let x = v as f64 * [1.0, 10.0, 100.0, 1000.0][d];
        if !x.is_finite() || x.abs() >= 1e18 {
            return write!(f, "{v:.d$}");
        }
        let n = x.abs().round_ties_even() as u64;
        // Sign, up to 19 integer digits, the point, 3 decimals.
        let mut buf = [0u8; 24];
        let mut at = buf.len();
        let mut rest = n;
        for k in 0.. {
            if k == d && d > 0 {
                at -= 1;
                buf[at] = b'.';
            }
            at -= 1;
            buf[at] = b'0' + (rest % 10) as u8;
            rest /= 10;
            if rest == 0 && k >= d {
                break;
            }
        }
        if v.is_sign_negative() {
            at -= 1;
            buf[at] = b'-';
        }
        // Only ASCII digits, the point and the sign were written.
        f.write_str(std::str::from_utf8(&buf[at..]).unwrap_or_default())
    }
}

#[cfg(test)]
mod tests {
    use super::Fixed;

    fn check(v: f32) {
        for d in 0..=3u8 {
            let ours = Fixed(v, d).to_string();
            let std = format!("{v:.*}", d as usize);
            assert_eq!(ours, std, "{v:e} ({:#x}) with {d} decimals", v.to_bits());
        }
    }

    /// Every 9,973rd bit pattern of all 2³² (both signs, subnormals, huge values,
    /// infinities and NaNs among them).
    #[test]
    fn agrees_with_the_standard_formatter_over_the_bit_patterns() {
        let mut bits = 0u64;
        while bits <= u32::MAX as u64 {
            check(f32::from_bits(bits as u32));
            bits += 9_973;
        }
        for v in [
            0.0f32,
            -0.0,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            f32::MAX,
            f32::MIN,
        ] {
            check(v);
        }
    }

    /// Values around the numbers messages show (angles in radians and degrees, seconds),
    /// densely, ties included: k/2000 is an exact tie at 3 decimals where representable.
    #[test]
    fn agrees_with_the_standard_formatter_on_message_numbers_and_ties() {
        for k in -400_000i32..=400_000 {
            let v = k as f32 / 2000.0;
            check(v);
            check(f32::from_bits(v.to_bits().wrapping_add(1)));
            check(f32::from_bits(v.to_bits().wrapping_sub(1)));
        }
        for v in [
            0.0625f32, 0.125, 0.375, 2.5, 0.25, -0.0625, -0.0004, -0.0005, 999.9995,
        ] {
            check(v);
        }
    }
}
