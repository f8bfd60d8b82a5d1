//! Texture images: PNG and JPEG decoding with bounds, X3D `PixelTexture` images, and the
//! local paths texture URLs may name.
//!
//! An image is at most [`MAX_SIDE`] pixels on a side and [`MAX_PIXELS`] pixels in all, and
//! a file at most [`MAX_FILE_BYTES`]; anything larger, broken or in another format is
//! refused with a message (the loaders turn it into a warning and draw the surface
//! untextured).  URLs are only ever read as local files relative to the avatar's file
//! (`file:` URLs included); network URLs are skipped, never fetched.

use crate::model::Texture;
use std::path::{Path, PathBuf};

/// Largest width or height.
pub const MAX_SIDE: u32 = 8192;
/// Largest number of pixels (64 MiB of RGBA).
pub const MAX_PIXELS: u64 = 16 << 20;
/// Largest image file.
pub const MAX_FILE_BYTES: u64 = 64 << 20;

fn check_size(w: u32, h: u32) -> Result<(), String> {
    if w == 0 || h == 0 {
        return Err(format!("the image is {w}×{h} pixels"));
    }
    if w > MAX_SIDE || h > MAX_SIDE || (w as u64) * (h as u64) > MAX_PIXELS {
        return Err(format!(
            "the image is {w}×{h} pixels, more than the {MAX_SIDE}-pixel side or {} megapixels allowed",
            MAX_PIXELS >> 20
        ));
    }
    Ok(())
}

/// Decodes a PNG or JPEG image (recognised by its first bytes).
pub fn decode(bytes: &[u8], source: &str) -> Result<Texture, String> {
    let (width, height, rgba) = if bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
        decode_png(bytes)?
    } else if bytes.starts_with(&[0xFF, 0xD8, 0xFF]) {
        decode_jpeg(bytes)?
    } else {
        return Err("not a PNG or JPEG image".into());
    };
    Ok(Texture {
        source: source.to_string(),
        width,
        height,
        rgba,
        repeat_s: true,
        repeat_t: true,
    })
}

fn decode_png(bytes: &[u8]) -> Result<(u32, u32, Vec<u8>), String> {
    let limits = png::Limits {
        bytes: (MAX_PIXELS * 4 + (1 << 20)) as usize,
    };
    let mut d = png::Decoder::new_with_limits(std::io::Cursor::new(bytes), limits);
    d.set_transformations(png::Transformations::normalize_to_color8());
    let mut reader = d.read_info().map_err(|e| format!("PNG: {e}"))?;
    let (w, h) = reader.info().size();
    check_size(w, h)?;
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| "PNG: the image is too large".to_string())?;
    let mut buf = vec![0u8; size];
    let info = reader
        .next_frame(&mut buf)
        .map_err(|e| format!("PNG: {e}"))?;
    let buf = &buf[..info.buffer_size()];
    let n = (w as usize) * (h as usize);
    let mut rgba = Vec::with_capacity(n * 4);
    let row = info.line_size;
    for y in 0..h as usize {
        let line = &buf[y * row..];
        for x in 0..w as usize {
            let px = match info.color_type {
                png::ColorType::Grayscale => {
                    let g = line[x];
                    [g, g, g, 255]
                }
                png::ColorType::GrayscaleAlpha => {
                    let g = line[x * 2];
                    [g, g, g, line[x * 2 + 1]]
                }
                png::ColorType::Rgb => [line[x * 3], line[x * 3 + 1], line[x * 3 + 2], 255],
                png::ColorType::Rgba => [
                    line[x * 4],
                    line[x * 4 + 1],
                    line[x * 4 + 2],
                    line[x * 4 + 3],
                ],
                png::ColorType::Indexed => return Err("PNG: palette not expanded".into()),
            };
            rgba.extend_from_slice(&px);
        }
    }
    Ok((w, h, rgba))
}

fn decode_jpeg(bytes: &[u8]) -> Result<(u32, u32, Vec<u8>), String> {
    let mut d = jpeg_decoder::Decoder::new(std::io::Cursor::new(bytes));
    d.set_max_decoding_buffer_size((MAX_PIXELS * 4) as usize);
    d.read_info().map_err(|e| format!("JPEG: {e}"))?;
    let info = d
        .info()
        .ok_or_else(|| "JPEG: no image header".to_string())?;
    let (w, h) = (info.width as u32, info.height as u32);
    check_size(w, h)?;
    let px = d.decode().map_err(|e| format!("JPEG: {e}"))?;
    let n = (w as usize) * (h as usize);
    let mut rgba = Vec::with_capacity(n * 4);
    use jpeg_decoder::PixelFormat::*;
    match info.pixel_format {
        L8 => {
            for &g in px.iter().take(n) {
                rgba.extend_from_slice(&[g, g, g, 255]);
            }
        }
        L16 => {
            for c in px.chunks_exact(2).take(n) {
                rgba.extend_from_slice(&[c[0], c[0], c[0], 255]);
            }
        }
        RGB24 => {
            for c in px.chunks_exact(3).take(n) {
                rgba.extend_from_slice(&[c[0], c[1], c[2], 255]);
            }
        }
        CMYK32 => {
            for c in px.chunks_exact(4).take(n) {
                let k = 255 - c[3] as u32;
                let f = |x: u8| ((255 - x as u32) * k / 255) as u8;
                rgba.extend_from_slice(&[f(c[0]), f(c[1]), f(c[2]), 255]);
            }
        }
    }
    if rgba.len() != n * 4 {
        return Err("JPEG: the image data is short".into());
    }
    Ok((w, h, rgba))
}

/// An X3D `SFImage` (`PixelTexture.image`): width, height, components (1–4), then one
/// integer per pixel, bottom row first.
pub fn pixel_image(values: &[f64]) -> Result<Texture, String> {
    if values.len() < 3 {
        return Err("the image has no width, height and component count".into());
    }
    let (w, h, comp) = (values[0], values[1], values[2]);
    if !(w >= 0.0 && h >= 0.0 && (0.0..=4.0).contains(&comp))
        || w.fract() != 0.0
        || h.fract() != 0.0
    {
        return Err(format!("bad image header {w} {h} {comp}"));
    }
    let (w, h, comp) = (w as u32, h as u32, comp as u32);
    if w == 0 || h == 0 || comp == 0 {
        return Err("the image is empty".into());
    }
    check_size(w, h)?;
    let n = (w as usize) * (h as usize);
    if values.len() < 3 + n {
        return Err(format!(
            "the image has {} pixel values, {w}×{h} needs {n}",
            values.len() - 3
        ));
    }
    let mut rgba = vec![0u8; n * 4];
    for (i, &v) in values[3..3 + n].iter().enumerate() {
        let v = if v.is_finite() && v >= 0.0 {
            v as u32
        } else {
            0
        };
        let b = |k: u32| ((v >> (8 * k)) & 0xFF) as u8;
        let px = match comp {
            1 => [b(0), b(0), b(0), 255],
            2 => [b(1), b(1), b(1), b(0)],
            3 => [b(2), b(1), b(0), 255],
            _ => [b(3), b(2), b(1), b(0)],
        };
        // SFImage rows go bottom to top; ours top to bottom.
        let (x, y) = (i % w as usize, i / w as usize);
        let at = ((h as usize - 1 - y) * w as usize + x) * 4;
        rgba[at..at + 4].copy_from_slice(&px);
    }
    Ok(Texture {
        source: "PixelTexture".into(),
        width: w,
        height: h,
        rgba,
        repeat_s: true,
        repeat_t: true,
    })
}

/// The local file a texture URL names, relative to `base_dir`: `None` for network URLs
/// (never fetched) and data URIs.
pub fn local_path(base_dir: Option<&Path>, url: &str) -> Option<PathBuf> {
    let url = url.trim();
    if url.is_empty() || url.starts_with("data:") {
        return None;
    }
    let path = if let Some(rest) = url.strip_prefix("file://") {
        // file:///abs/path or file://localhost/abs/path
        let rest = rest.strip_prefix("localhost").unwrap_or(rest);
        PathBuf::from(percent_decode(rest))
    } else if let Some(rest) = url.strip_prefix("file:") {
        PathBuf::from(percent_decode(rest))
    } else if url.contains("://") || has_scheme(url) {
        return None;
    } else {
        PathBuf::from(percent_decode(url))
    };
    if path.is_absolute() {
        Some(path)
    } else {
        Some(base_dir.map(|d| d.join(&path)).unwrap_or(path))
    }
}

/// `scheme:` at the start (two letters or more, so that `C:` stays a drive).
fn has_scheme(url: &str) -> bool {
    match url.find(':') {
        Some(k) if k >= 2 => {
            let s = &url[..k];
            s.starts_with(|c: char| c.is_ascii_alphabetic())
                && s.chars()
                    .all(|c| c.is_ascii_alphanumeric() || matches!(c, '+' | '-' | '.'))
        }
        _ => false,
    }
}

fn percent_decode(s: &str) -> String {
    let b = s.as_bytes();
    let hex = |c: u8| (c as char).to_digit(16).map(|d| d as u8);
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' && i + 2 < b.len() {
            if let (Some(h), Some(l)) = (hex(b[i + 1]), hex(b[i + 2])) {
                out.push(h * 16 + l);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Reads a local image file (bounded) and decodes it.
pub fn read(path: &Path) -> Result<Texture, String> {
    use std::io::Read;
    let f = std::fs::File::open(path).map_err(|e| e.to_string())?;
    let mut bytes = Vec::new();
    f.take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| e.to_string())?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(format!("larger than {} MiB", MAX_FILE_BYTES >> 20));
    }
    decode(&bytes, &path.display().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn network_urls_are_never_local_paths() {
        assert_eq!(local_path(None, "https://example.org/a.png"), None);
        assert_eq!(local_path(None, "http://x/a.png"), None);
        assert_eq!(local_path(None, "data:image/png;base64,AAAA"), None);
        assert_eq!(
            local_path(Some(Path::new("/a/b")), "images/Jin.png"),
            Some(PathBuf::from("/a/b/images/Jin.png"))
        );
        assert_eq!(
            local_path(Some(Path::new("/a")), "file:///x/y%20z.png"),
            Some(PathBuf::from("/x/y z.png"))
        );
    }

    #[test]
    fn pixel_images_and_bounds() {
        // 2×1 RGB: red, green (bottom row first; one row).
        let t = pixel_image(&[2.0, 1.0, 3.0, 0xFF0000 as f64, 0x00FF00 as f64]).unwrap();
        assert_eq!(&t.rgba, &[255, 0, 0, 255, 0, 255, 0, 255]);
        assert!(pixel_image(&[2.0, 2.0, 3.0, 1.0]).is_err());
        assert!(pixel_image(&[100000.0, 100000.0, 3.0]).is_err());
        assert!(decode(b"GIF89a", "x").is_err());
        // A PNG header claiming 100000×100000 pixels is refused before any pixel is read.
        let mut png = b"\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR".to_vec();
        png.extend_from_slice(&100_000u32.to_be_bytes());
        png.extend_from_slice(&100_000u32.to_be_bytes());
        png.extend_from_slice(&[8, 2, 0, 0, 0]);
        assert!(decode(&png, "x").is_err());
    }

    #[test]
    fn sampling_is_bilinear_and_wraps() {
        let t = Texture {
            source: String::new(),
            width: 2,
            height: 1,
            rgba: vec![0, 0, 0, 255, 255, 255, 255, 255],
            repeat_s: true,
            repeat_t: true,
        };
        assert!((t.sample(0.5, 0.5)[0] - 0.5).abs() < 1e-6);
        assert!(t.sample(0.25, 0.5)[0] < 0.01);
        assert!(t.sample(0.75, 0.5)[0] > 0.99);
        assert!((t.sample(1.5, 0.5)[0] - 0.5).abs() < 1e-6);
    }
}
