//! Field values from text: numbers separated by whitespace or commas (VRML97, X3D classic
//! and X3D XML agree on that), booleans and strings.  The float parser takes a fast exact
//! path for ordinary decimals and falls back to the standard library for the rest.

use std::fmt;

#[derive(Clone, Debug, PartialEq)]
pub enum ValueError {
    NotANumber(String),
    TooMany(usize),
}

impl fmt::Display for ValueError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ValueError::NotANumber(t) => write!(f, "`{t}` is not a number"),
            ValueError::TooMany(n) => write!(f, "more than {n} values"),
        }
    }
}

#[inline]
fn is_sep(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\n' | b'\r' | b',')
}

/// Splits `text` into number tokens, skipping classic-encoding `#` comments (a VRML MF
/// value may carry comments between its numbers).  The reference for [`scan`], which
/// reads the same tokens faster.
#[cfg(test)]
fn tokens(text: &str) -> impl Iterator<Item = &str> {
    let b = text.as_bytes();
    let mut i = 0;
    std::iter::from_fn(move || {
        loop {
            while i < b.len() && is_sep(b[i]) {
                i += 1;
            }
            if i < b.len() && b[i] == b'#' {
                while i < b.len() && b[i] != b'\n' && b[i] != b'\r' {
                    i += 1;
                }
                continue;
            }
            break;
        }
        if i >= b.len() {
            return None;
        }
        let s = i;
        while i < b.len() && !is_sep(b[i]) && b[i] != b'#' {
            i += 1;
        }
        Some(&text[s..i])
    })
}

/// All numbers in `text`; `[`/`]` brackets are ignored (VRML MF fields).
pub fn floats(text: &str, max: usize) -> Result<Vec<f32>, ValueError> {
    let mut out = Vec::with_capacity(text.len() / 6);
    let mut at = 0;
    while let Some(t) = next_token(text, &mut at) {
        if out.len() >= max {
            return Err(ValueError::TooMany(max));
        }
        out.push(match t {
            Token::Plain {
                neg, mant, frac, ..
            } => plain_f32(neg, mant, frac),
            Token::Other(t) => {
                parse_f32(t).ok_or_else(|| ValueError::NotANumber(t.chars().take(40).collect()))?
            }
        });
    }
    Ok(out)
}

/// All integers in `text` (decimal or VRML `0x` hexadecimal).
pub fn ints(text: &str, max: usize) -> Result<Vec<i32>, ValueError> {
    let mut out = Vec::with_capacity(text.len() / 3);
    let mut at = 0;
    while let Some(t) = next_token(text, &mut at) {
        if out.len() >= max {
            return Err(ValueError::TooMany(max));
        }
        let t = match t {
            Token::Plain {
                neg,
                mant,
                point: false,
                ..
            } if mant <= i32::MAX as u64 => {
                out.push(if neg { -(mant as i32) } else { mant as i32 });
                continue;
            }
            Token::Plain { span, .. } => &text[span.0..span.1],
            Token::Other(t) => t,
        };
        if let Some(v) = fast_int(t) {
            out.push(v);
            continue;
        }
        let v = if let Some(h) = t.strip_prefix("0x").or_else(|| t.strip_prefix("0X")) {
            i64::from_str_radix(h, 16).ok()
        } else {
            t.parse::<i64>().ok()
        };
        match v {
            Some(v) if (i32::MIN as i64..=i32::MAX as i64).contains(&v) => out.push(v as i32),
            _ => return Err(ValueError::NotANumber(t.chars().take(40).collect())),
        }
    }
    Ok(out)
}

/// A number token: a plain decimal already read (`[-]digits[.digits]`, the mantissa below
/// 2^53 and at most 22 decimals), or any other token, brackets stripped, for the general
/// parsers.
enum Token<'a> {
    Plain {
        neg: bool,
        mant: u64,
        frac: u32,
        /// Whether it had a decimal point (`1.` is a float, not an integer).
        point: bool,
        /// Where the token is, brackets stripped.
        span: (usize, usize),
    },
    Other(&'a str),
}

/// A plain decimal as `f32`, exactly as [`parse_f32`] reads it.
#[inline]
fn plain_f32(neg: bool, mant: u64, frac: u32) -> f32 {
    const POW10: [f64; 23] = [
        1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
        1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
    ];
    let v = (mant as f64 / POW10[frac as usize]) as f32;
    if neg {
        -v
    } else {
        v
    }
}

/// The next number token of `text` from byte `*at` on, in one pass: separators, `#`
/// comments and `[`/`]` around tokens are skipped, and plain decimals (nearly every number
/// in an avatar file) are read on the way, so most numbers cost a few instructions a
/// digit.  Tokens are those of `tokens` (in the tests) with brackets trimmed as
/// [`strip_brackets`] does.
#[inline(always)]
fn next_token<'a>(text: &'a str, at: &mut usize) -> Option<Token<'a>> {
    let b = text.as_bytes();
    let n = b.len();
    let mut i = *at;
    loop {
        // Separators and comments.
        while i < n && is_sep(b[i]) {
            i += 1;
        }
        if i >= n {
            *at = i;
            return None;
        }
        if b[i] == b'#' {
            while i < n && b[i] != b'\n' && b[i] != b'\r' {
                i += 1;
            }
            continue;
        }
        let start = i;
        // The fast path: `[`s, [-] digits [. digits], `]`s, then a separator (brackets
        // that `strip_brackets` would trim the same way).
        let mut j = i;
        while j < n && b[j] == b'[' {
            j += 1;
        }
        let neg = j < n && b[j] == b'-';
        j += neg as usize;
        let number = j - neg as usize;
        let (mut mant, mut frac, mut point) = (0u64, 0u32, false);
        let d0 = j;
        while j < n && b[j].is_ascii_digit() {
            mant = mant.wrapping_mul(10).wrapping_add((b[j] - b'0') as u64);
            j += 1;
        }
        let mut digits = (j - d0) as u32;
        if digits > 0 && j < n && b[j] == b'.' {
            point = true;
            j += 1;
            let f0 = j;
            while j < n && b[j].is_ascii_digit() {
                mant = mant.wrapping_mul(10).wrapping_add((b[j] - b'0') as u64);
                j += 1;
            }
            frac = (j - f0) as u32;
            digits += frac;
        }
        let number_end = j;
        while j < n && b[j] == b']' {
            j += 1;
        }
        let ends = j >= n || is_sep(b[j]) || b[j] == b'#';
        if ends && digits > 0 && digits <= 15 {
            *at = j;
            return Some(Token::Plain {
                neg,
                mant,
                frac,
                point,
                span: (number, number_end),
            });
        }
        // Anything else: the whole token for the general parsers.
        i = start;
        while i < n && !is_sep(b[i]) && b[i] != b'#' {
            i += 1;
        }
        let t = strip_brackets(&text[start..i]);
        if !t.is_empty() {
            *at = i;
            return Some(Token::Other(t));
        }
    }
}

#[inline]
fn strip_brackets(t: &str) -> &str {
    let b = t.as_bytes();
    if !b.is_empty() && (b[0] == b'[' || b[b.len() - 1] == b']') {
        t.trim_matches(|c| c == '[' || c == ']')
    } else {
        t
    }
}

/// A short decimal integer, parsed without the standard library's general machinery.
#[inline]
fn fast_int(t: &str) -> Option<i32> {
    let b = t.as_bytes();
    let (neg, digits) = match b.first()? {
        b'-' => (true, &b[1..]),
        _ => (false, b),
    };
    if digits.is_empty() || digits.len() > 9 {
        return None;
    }
    let mut v: i32 = 0;
    for &d in digits {
        if !d.is_ascii_digit() {
            return None;
        }
        v = v * 10 + (d - b'0') as i32;
    }
    Some(if neg { -v } else { v })
}

/// `TRUE`/`FALSE` (VRML) or `true`/`false` (X3D XML).
pub fn boolean(text: &str) -> Option<bool> {
    match text.trim() {
        "TRUE" | "true" => Some(true),
        "FALSE" | "false" => Some(false),
        _ => None,
    }
}

/// The first string of a field: the first `"quoted"` string (with `\"` and `\\` escapes)
/// when `quoted` or when the text starts with a quote, else the trimmed text.
pub fn string(text: &str, quoted: bool) -> String {
    let t = text.trim();
    if !(quoted || t.starts_with('"')) {
        return t.to_string();
    }
    strings(t).into_iter().next().unwrap_or_default()
}

/// All `"quoted"` strings of an MFString.
pub fn strings(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut chars = text.chars();
    while let Some(c) = chars.next() {
        if c != '"' {
            continue;
        }
        let mut s = String::new();
        while let Some(c) = chars.next() {
            match c {
                '\\' => {
                    if let Some(n) = chars.next() {
                        s.push(n);
                    }
                }
                '"' => break,
                _ => s.push(c),
            }
        }
        out.push(s);
    }
    out
}

/// Parses a decimal float: an exact fast path (Clinger) for up to 19 significant digits and
/// small exponents, the standard library otherwise.
pub fn parse_f32(t: &str) -> Option<f32> {
    let b = t.as_bytes();
    let mut i = 0;
    let neg = match b.first() {
        Some(b'-') => {
            i = 1;
            true
        }
        Some(b'+') => {
            i = 1;
            false
        }
        _ => false,
    };
    let mut mant: u64 = 0;
    let mut digits = 0u32;
    let mut exp: i32 = 0;
    let start = i;
    while i < b.len() && b[i].is_ascii_digit() {
        if digits < 19 {
            mant = mant * 10 + (b[i] - b'0') as u64;
            if mant != 0 {
                digits += 1;
            }
        } else {
            exp += 1;
        }
        i += 1;
    }
    let int_digits = i - start;
    let mut frac_digits = 0;
    if i < b.len() && b[i] == b'.' {
        i += 1;
        while i < b.len() && b[i].is_ascii_digit() {
            if digits < 19 {
                mant = mant * 10 + (b[i] - b'0') as u64;
                if mant != 0 {
                    digits += 1;
                }
                exp -= 1;
            }
            i += 1;
            frac_digits += 1;
        }
    }
    if int_digits + frac_digits == 0 {
        return slow(t);
    }
    if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
        i += 1;
        let mut eneg = false;
        if i < b.len() && (b[i] == b'-' || b[i] == b'+') {
            eneg = b[i] == b'-';
            i += 1;
        }
        let es = i;
        let mut e: i32 = 0;
        while i < b.len() && b[i].is_ascii_digit() {
            e = e.saturating_mul(10).saturating_add((b[i] - b'0') as i32);
            i += 1;
        }
        if i == es {
            return slow(t);
        }
        exp = exp.saturating_add(if eneg { -e } else { e });
    }
    if i != b.len() {
        return slow(t);
    }
    if mant < (1u64 << 53) && (-22..=22).contains(&exp) {
        const POW10: [f64; 23] = [
            1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
            1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
        ];
        let m = mant as f64;
        let v = if exp >= 0 {
            m * POW10[exp as usize]
        } else {
            m / POW10[(-exp) as usize]
        };
        let v = v as f32;
        return Some(if neg { -v } else { v });
    }
    slow(t)
}

fn slow(t: &str) -> Option<f32> {
    // Forms like "+.5", "5.", "1e400", "nan", "inf"; the caller decides about non-finite.
    t.parse::<f32>().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The one-pass scanner reads exactly what splitting into tokens and parsing each did.
    #[test]
    fn the_scanner_reads_what_the_tokens_say() {
        let reference_floats = |text: &str| -> Result<Vec<f32>, ValueError> {
            let mut out = Vec::new();
            for t in tokens(text) {
                let t = strip_brackets(t);
                if !t.is_empty() {
                    out.push(parse_f32(t).ok_or_else(|| ValueError::NotANumber(t.into()))?);
                }
            }
            Ok(out)
        };
        let pieces = [
            "0",
            "-0",
            "1.",
            "12.5",
            "-3.25",
            "[1",
            "2]",
            "[",
            "]",
            "[[4.5]]",
            "1e3",
            "-.5",
            "+2",
            "0x1F",
            "7#c\n",
            "# note\n",
            "2147483647",
            "-2147483648",
            "2147483648",
            "123456789012345678",
            "0.000000000000000000000001",
            "1.5.2",
            "abc",
            ",",
            " ",
            "\t",
            "\n",
            "9]8",
            "]3[",
        ];
        let mut x = 1u64;
        for _ in 0..3000 {
            let mut text = String::new();
            for _ in 0..(x % 7) {
                x = x
                    .wrapping_mul(6_364_136_223_846_793_005)
                    .wrapping_add(1442695040888963407);
                text.push_str(pieces[(x >> 33) as usize % pieces.len()]);
                if x & 4 != 0 {
                    text.push(' ');
                }
            }
            x = x.wrapping_add(3);
            let got =
                floats(&text, 1000).map(|v| v.iter().map(|f| f.to_bits()).collect::<Vec<_>>());
            let want =
                reference_floats(&text).map(|v| v.iter().map(|f| f.to_bits()).collect::<Vec<_>>());
            assert_eq!(
                got.is_ok(),
                want.is_ok(),
                "floats of {text:?}: {got:?} vs {want:?}"
            );
            if let (Ok(g), Ok(w)) = (&got, &want) {
                assert_eq!(g, w, "floats of {text:?}");
            }
            let ints_ref = |text: &str| -> Option<Vec<i32>> {
                let mut out = Vec::new();
                for t in tokens(text) {
                    let t = strip_brackets(t);
                    if t.is_empty() {
                        continue;
                    }
                    let v = if let Some(h) = t.strip_prefix("0x").or_else(|| t.strip_prefix("0X")) {
                        i64::from_str_radix(h, 16).ok()
                    } else {
                        t.parse::<i64>().ok()
                    }?;
                    out.push(i32::try_from(v).ok()?);
                }
                Some(out)
            };
            assert_eq!(ints(&text, 1000).ok(), ints_ref(&text), "ints of {text:?}");
        }
    }

    #[test]
    fn comments_between_numbers() {
        assert_eq!(
            floats("[ 1 2 3 #0 skull_tip\n 4 5 6 # x\r\n ]", 10).unwrap(),
            vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
        );
    }

    #[test]
    fn floats_in_all_separators_and_forms() {
        let v = floats("[ 1, -2.5e1\t.5  5. +3 1e-3,\n0.0001234 ]", 100).unwrap();
        assert_eq!(v, vec![1.0, -25.0, 0.5, 5.0, 3.0, 0.001, 0.0001234]);
        assert!(floats("1 2 x", 100).is_err());
        assert_eq!(floats("1 2 3", 2), Err(ValueError::TooMany(2)));
        let nan = floats("nan NaN inf", 10).unwrap();
        assert!(nan[0].is_nan() && nan[2].is_infinite());
    }

    #[test]
    fn fast_path_matches_the_standard_library() {
        let mut x: u64 = 0x1234_5678_9abc_def1;
        for _ in 0..20_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let m = (x % 2_000_000_000) as i64 - 1_000_000_000;
            let e = ((x >> 40) % 12) as i32 - 8;
            let s = format!("{}e{}", m as f64 / 1e4, e);
            let ours = parse_f32(&s).unwrap();
            let std = s.parse::<f32>().unwrap();
            assert!(
                (ours - std).abs() <= std.abs() * 1.2e-7,
                "{s}: {ours} vs {std}"
            );
        }
    }

    #[test]
    fn ints_and_strings() {
        assert_eq!(ints("0 1 2 -1, 0x10", 10).unwrap(), vec![0, 1, 2, -1, 16]);
        assert!(ints("1.5", 10).is_err());
        assert!(ints("99999999999", 10).is_err());
        assert_eq!(
            strings(r#""a b" "c\"d" "#),
            vec!["a b".to_string(), "c\"d".to_string()]
        );
        assert_eq!(string(r#""x""#, true), "x");
        assert_eq!(string(" raw text ", false), "raw text");
        assert_eq!(boolean(" TRUE "), Some(true));
        assert_eq!(boolean("false"), Some(false));
        assert_eq!(boolean("yes"), None);
    }
}
