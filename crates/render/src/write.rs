//! Image and video writers.  Every file is written to a temporary name beside it and
//! renamed into place, so a failure leaves no half-written file.

use crate::stream::{self, Job, Target};
use crate::Image;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// A temporary name in the same folder as `path` (so a rename is atomic), made from its
/// file name.
fn beside(path: &Path, name: impl Fn(&str) -> String) -> std::path::PathBuf {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let file = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    dir.join(name(&file))
}

/// Writes through a temporary file, flushes it to disk and renames it into place.
pub fn atomically(
    path: &Path,
    write: impl FnOnce(&mut std::fs::File) -> std::io::Result<()>,
) -> std::io::Result<()> {
    replace(path, true, write)
}

/// Writes through a temporary file and renames it into place; `sync` flushes the file to
/// disk first.  Frames of a PNG folder are not flushed one by one (a flush took 4.5 ms a
/// file on the project's machine, more than drawing and compressing a frame): like any
/// ordinary file they reach the disk when the system writes them back, and a frame
/// appears under its name only once it is completely written.
pub(crate) fn replace(
    path: &Path,
    sync: bool,
    write: impl FnOnce(&mut std::fs::File) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let tmp = beside(path, |name| format!(".{name}.{}.tmp", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        write(&mut f)?;
        if sync {
            f.sync_all()?;
        }
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// How hard PNG files are compressed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PngCompression {
    /// fdeflate with the Paeth filter: about 2 ms for a 640×480 frame, files about 20 %
    /// larger than `Balanced`.
    #[default]
    Fast,
    /// zlib level 6 with the Sub filter: about 12× slower than `Fast`.
    Balanced,
    /// zlib level 9 with the Sub filter: the smallest files, about twice `Balanced`'s time.
    Best,
}

impl PngCompression {
    /// The names the command line takes.
    pub const NAMES: [&'static str; 3] = ["fast", "balanced", "best"];

    /// By name (`fast`, `balanced`, `best`).
    pub fn from_name(name: &str) -> Option<PngCompression> {
        match name {
            "fast" => Some(PngCompression::Fast),
            "balanced" => Some(PngCompression::Balanced),
            "best" => Some(PngCompression::Best),
            _ => None,
        }
    }
}

/// `img` as a PNG: RGB when every pixel is opaque (it decodes to the same RGBA pixels),
/// else RGBA.  `rgb` is scratch for the RGB rows (kept by callers that write many).
pub(crate) fn png_bytes(
    img: &Image,
    compression: PngCompression,
    rgb: &mut Vec<u8>,
    out: &mut impl Write,
) -> std::io::Result<()> {
    let opaque = rgba_to_rgb(&img.rgba, rgb);
    let mut enc = png::Encoder::new(out, img.width, img.height);
    enc.set_depth(png::BitDepth::Eight);
    let (deflate, filter) = match compression {
        PngCompression::Fast => (
            png::DeflateCompression::FdeflateUltraFast,
            png::Filter::Paeth,
        ),
        PngCompression::Balanced => (png::DeflateCompression::Level(6), png::Filter::Sub),
        PngCompression::Best => (png::DeflateCompression::Level(9), png::Filter::Sub),
    };
    enc.set_deflate_compression(deflate);
    enc.set_filter(filter);
    let data: &[u8] = if opaque {
        enc.set_color(png::ColorType::Rgb);
        rgb
    } else {
        enc.set_color(png::ColorType::Rgba);
        &img.rgba
    };
    let mut w = enc.write_header().map_err(std::io::Error::other)?;
    w.write_image_data(data).map_err(std::io::Error::other)?;
    w.finish().map_err(std::io::Error::other)
}

/// RGBA pixels without their alpha, into `rgb` (resized to fit); whether every pixel is
/// opaque (else `rgb` is not to be used).  Four pixels at a time, as words.
fn rgba_to_rgb(rgba: &[u8], rgb: &mut Vec<u8>) -> bool {
    let n = rgba.len() / 4;
    rgb.resize(3 * n, 0);
    let mut alpha = 0xffu8;
    let (src, src_tail) = rgba.split_at(n / 4 * 16);
    let (dst, dst_tail) = rgb.split_at_mut(n / 4 * 12);
    for (d, s) in dst.chunks_exact_mut(12).zip(src.chunks_exact(16)) {
        let w = |k: usize| u32::from_le_bytes([s[4 * k], s[4 * k + 1], s[4 * k + 2], s[4 * k + 3]]);
        let (a, b, c, e) = (w(0), w(1), w(2), w(3));
        alpha &= ((a & b & c & e) >> 24) as u8;
        // Three words of RGB from four of RGBA.
        let x = (a & 0xff_ffff) | (b << 24);
        let y = ((b >> 8) & 0xffff) | (c << 16);
        let z = ((c >> 16) & 0xff) | (e << 8);
        d[0..4].copy_from_slice(&x.to_le_bytes());
        d[4..8].copy_from_slice(&y.to_le_bytes());
        d[8..12].copy_from_slice(&z.to_le_bytes());
    }
    for (d, s) in dst_tail.chunks_exact_mut(3).zip(src_tail.chunks_exact(4)) {
        d.copy_from_slice(&s[..3]);
        alpha &= s[3];
    }
    alpha == 0xff
}

/// One PNG (compressed `Fast`).
pub fn png(path: &Path, img: &Image) -> std::io::Result<()> {
    png_with(path, img, PngCompression::Fast)
}

/// One PNG, compressed as asked.
pub fn png_with(path: &Path, img: &Image, compression: PngCompression) -> std::io::Result<()> {
    atomically(path, |f| {
        let mut w = std::io::BufWriter::new(f);
        png_bytes(img, compression, &mut Vec::new(), &mut w)?;
        w.flush()
    })
}

/// Reads a PNG (RGBA or RGB, 8 bits) back, for reference-image tests.
pub fn read_png(path: &Path) -> std::io::Result<Image> {
    let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path)?));
    let mut reader = dec.read_info().map_err(std::io::Error::other)?;
    let mut buf = vec![0; reader.output_buffer_size().unwrap_or(0)];
    let info = reader.next_frame(&mut buf).map_err(std::io::Error::other)?;
    let (w, h) = (info.width, info.height);
    let rgba = match info.color_type {
        png::ColorType::Rgba => buf[..(w * h * 4) as usize].to_vec(),
        png::ColorType::Rgb => buf[..(w * h * 3) as usize]
            .chunks(3)
            .flat_map(|c| [c[0], c[1], c[2], 255])
            .collect(),
        other => {
            return Err(std::io::Error::other(format!(
                "unsupported PNG colour type {other:?}"
            )))
        }
    };
    Ok(Image {
        width: w,
        height: h,
        rgba,
    })
}

/// Frames already in memory through [`stream::animation`] (one writer for each format):
/// frame `i` is copied into the drawing buffer.
fn from_memory(target: Target<'_>, frames: &[Image], threads: usize) -> std::io::Result<()> {
    let Some(first) = frames.first() else {
        return Err(std::io::Error::other("no frames"));
    };
    let size = (first.width, first.height);
    if frames.iter().any(|f| (f.width, f.height) != size) {
        return Err(std::io::Error::other("frames of different sizes"));
    }
    let job = Job {
        frames: frames.len(),
        size,
        threads,
    };
    let copy = |_: &mut (), i: usize, img: &mut Image| img.rgba.copy_from_slice(&frames[i].rgba);
    stream::animation(target, job, || (), copy, |_| false, |_| {}).map(|_| ())
}

/// A folder of numbered PNGs (`frame_00000.png`, ...).
pub fn png_sequence(
    dir: &Path,
    frames: &[Image],
    compression: PngCompression,
) -> std::io::Result<Vec<PathBuf>> {
    from_memory(
        Target::Folder {
            path: dir,
            compression,
        },
        frames,
        1,
    )?;
    Ok((0..frames.len())
        .map(|i| dir.join(format!("frame_{i:05}.png")))
        .collect())
}

/// An animated, looping GIF at `fps` with one palette for all frames (see
/// [`stream`]).  Frames are mapped to the palette and LZW-compressed on `threads` threads
/// and written in order: the file is the same whatever the thread count.
pub fn gif(
    path: &Path,
    frames: &[Image],
    fps: f32,
    dither: crate::quantize::Dither,
    threads: usize,
) -> std::io::Result<()> {
    from_memory(Target::Gif { path, fps, dither }, frames, threads)
}

/// Whether `ffmpeg` can be run.
pub fn ffmpeg_available() -> bool {
    Command::new("ffmpeg")
        .arg("-version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// MP4 (H.264) or WebM (VP9) through ffmpeg, frames piped as YUV 4:2:0.
pub fn video(path: &Path, frames: &[Image], fps: f32) -> std::io::Result<()> {
    from_memory(Target::Video { path, fps }, frames, 1)
}

/// `img` as YUV 4:2:0 for video, cropped to even width and height: the Y plane, then
/// Cb and Cr (each 2×2 block's mean colour), BT.601 limited range — the conversion ffmpeg
/// makes by default for `rgba` to `yuv420p`.
pub(crate) fn yuv420(img: &Image, out: &mut Vec<u8>) {
    let (w, h) = (img.width as usize & !1, img.height as usize & !1);
    let stride = img.width as usize * 4;
    out.clear();
    out.resize(w * h * 3 / 2, 0);
    let (y_plane, chroma) = out.split_at_mut(w * h);
    let (cb_plane, cr_plane) = chroma.split_at_mut(w * h / 4);
    // 16-bit fixed-point BT.601 coefficients (×65536).
    let luma = |r: i32, g: i32, b: i32| {
        ((16829 * r + 33039 * g + 6416 * b + (16 << 16) + 32768) >> 16) as u8
    };
    for cy in 0..h / 2 {
        let rows = [
            &img.rgba[(2 * cy) * stride..(2 * cy) * stride + 4 * w],
            &img.rgba[(2 * cy + 1) * stride..(2 * cy + 1) * stride + 4 * w],
        ];
        for (k, row) in rows.iter().enumerate() {
            let ys = &mut y_plane[(2 * cy + k) * w..(2 * cy + k + 1) * w];
            for (y, p) in ys.iter_mut().zip(row.chunks_exact(4)) {
                *y = luma(p[0] as i32, p[1] as i32, p[2] as i32);
            }
        }
        let cbs = &mut cb_plane[cy * w / 2..(cy + 1) * w / 2];
        let crs = &mut cr_plane[cy * w / 2..(cy + 1) * w / 2];
        for (cx, (cb, cr)) in cbs.iter_mut().zip(crs.iter_mut()).enumerate() {
            let (a, b) = (&rows[0][8 * cx..8 * cx + 8], &rows[1][8 * cx..8 * cx + 8]);
            let sum = |k: usize| a[k] as i32 + a[k + 4] as i32 + b[k] as i32 + b[k + 4] as i32;
            let (r, g, bl) = (sum(0), sum(1), sum(2));
            // Sums of four: the shift is 18 bits.
            *cb = ((-9714 * r - 19071 * g + 28784 * bl + (128 << 18) + (1 << 17)) >> 18) as u8;
            *cr = ((28784 * r - 24103 * g - 4681 * bl + (128 << 18) + (1 << 17)) >> 18) as u8;
        }
    }
}

/// An ffmpeg process encoding YUV 4:2:0 frames into a temporary file beside the video.
pub(crate) struct Video {
    child: std::process::Child,
    stdin: Option<std::process::ChildStdin>,
    tmp: PathBuf,
    path: PathBuf,
    frame_bytes: usize,
}

/// Starts ffmpeg for a video of `size` (cropped to even sides) at `fps`: H.264 in MP4
/// (x264 `veryfast`, CRF 20) or VP9 in WebM (libvpx real-time mode at speed 6, CRF 28:
/// the same PSNR as its default two-pass-quality mode at CRF 32, in a tenth of the time)
/// by the extension, on two encoder threads (a fixed number, so the file is the same on
/// every machine), written to a temporary name and renamed into place by
/// [`Video::finish`].
pub(crate) fn ffmpeg_video(path: &Path, size: (u32, u32), fps: f32) -> std::io::Result<Video> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let codec: &[&str] = match ext.as_str() {
        "webm" => &[
            "-c:v",
            "libvpx-vp9",
            "-b:v",
            "0",
            "-crf",
            "28",
            "-deadline",
            "realtime",
            "-cpu-used",
            "6",
            "-row-mt",
            "1",
        ],
        _ => &["-c:v", "libx264", "-preset", "veryfast", "-crf", "20"],
    };
    // The extension stays last: ffmpeg picks the container by it.
    let tmp = beside(path, |name| format!(".{}.{name}", std::process::id()));
    let (w, h) = (size.0 & !1, size.1 & !1);
    let mut child = Command::new("ffmpeg")
        .args([
            "-y",
            "-loglevel",
            "error",
            "-f",
            "rawvideo",
            "-pix_fmt",
            "yuv420p",
            "-s",
            &format!("{w}x{h}"),
            "-r",
            &fps.to_string(),
            "-i",
            "-",
        ])
        .args(codec)
        .args([
            "-pix_fmt",
            "yuv420p",
            "-threads",
            "2",
            "-fflags",
            "+bitexact",
            "-flags:v",
            "+bitexact",
            "-map_metadata",
            "-1",
            "-f",
            if ext == "webm" { "webm" } else { "mp4" },
        ])
        .arg(&tmp)
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()?;
    let stdin = child.stdin.take();
    Ok(Video {
        child,
        stdin,
        tmp,
        path: path.to_path_buf(),
        frame_bytes: w as usize * h as usize * 3 / 2,
    })
}

impl Video {
    /// Sends one frame (YUV 4:2:0 of the video's size, from [`yuv420`]) to ffmpeg.
    pub(crate) fn frame(&mut self, yuv: &[u8]) -> std::io::Result<()> {
        if yuv.len() != self.frame_bytes {
            return Err(std::io::Error::other("frames of different sizes"));
        }
        match &mut self.stdin {
            Some(s) => s.write_all(yuv),
            None => Err(std::io::Error::other("ffmpeg's input is closed")),
        }
    }

    /// Ends the input, waits for ffmpeg, and renames the video into place — unless
    /// `sent` (the result of sending the frames) or ffmpeg failed, when the temporary
    /// file is removed and the error returned.
    pub(crate) fn finish(mut self, sent: std::io::Result<()>) -> std::io::Result<()> {
        drop(self.stdin.take());
        let out = self.child.wait_with_output()?;
        if !out.status.success() || sent.is_err() {
            let _ = std::fs::remove_file(&self.tmp);
            let msg = String::from_utf8_lossy(&out.stderr).trim().to_string();
            return Err(match sent {
                Err(e) if msg.is_empty() => e,
                _ => std::io::Error::other(format!("ffmpeg failed: {msg}")),
            });
        }
        std::fs::rename(&self.tmp, &self.path)
    }
}

/// A grid of frames with time stamps, for review and documents.
pub fn contact_sheet(frames: &[(f32, &Image)], columns: u32) -> Image {
    let Some((_, first)) = frames.first() else {
        return Image::new(1, 1);
    };
    let (fw, fh) = (first.width, first.height);
    let cols = columns.clamp(1, frames.len() as u32);
    let rows = (frames.len() as u32).div_ceil(cols);
    let gap = 4;
    let (w, h) = (cols * fw + (cols + 1) * gap, rows * fh + (rows + 1) * gap);
    let mut sheet = Image::new(w, h);
    for px in sheet.rgba.chunks_mut(4) {
        px.copy_from_slice(&[40, 44, 52, 255]);
    }
    let scale = (fw / 240).max(1);
    for (k, (t, img)) in frames.iter().enumerate() {
        let (c, r) = (k as u32 % cols, k as u32 / cols);
        let (x0, y0) = (gap + c * (fw + gap), gap + r * (fh + gap));
        for y in 0..fh.min(img.height) {
            let src = (y * img.width * 4) as usize;
            let dst = (((y0 + y) * w + x0) * 4) as usize;
            let n = (fw.min(img.width) * 4) as usize;
            sheet.rgba[dst..dst + n].copy_from_slice(&img.rgba[src..src + n]);
        }
        let label = format!("{t:.2}s");
        let (lx, ly) = (x0 + 2 * scale, y0 + 2 * scale);
        // A dark box behind the label.
        let lw = (label.len() as u32 * crate::text::CELL_W + 1) * scale;
        for y in ly.saturating_sub(scale)..(ly + 8 * scale).min(h) {
            for x in lx.saturating_sub(scale)..(lx + lw).min(w) {
                let i = ((y * w + x) * 4) as usize;
                sheet.rgba[i..i + 3].copy_from_slice(&[20, 20, 24]);
            }
        }
        crate::text::draw(
            &mut sheet,
            lx as i32,
            ly as i32,
            scale,
            [250, 250, 250],
            &label,
        );
    }
    sheet
}

#[cfg(test)]
mod tests {
    /// The word-wise RGBA-to-RGB copy equals the pixel-wise one, for every length
    /// (remainders of the four-pixel groups) and with a transparent pixel anywhere.
    #[test]
    fn rgb_rows_are_the_pixels_without_alpha() {
        let mut seed = 7u32;
        for n in 0..40usize {
            let mut rgba: Vec<u8> = (0..4 * n)
                .map(|_| {
                    seed = seed.wrapping_mul(1664525).wrapping_add(1013904223);
                    (seed >> 24) as u8
                })
                .collect();
            for p in rgba.chunks_exact_mut(4) {
                p[3] = 255;
            }
            let want: Vec<u8> = rgba
                .chunks_exact(4)
                .flat_map(|p| [p[0], p[1], p[2]])
                .collect();
            let mut rgb = vec![9; 5];
            assert!(super::rgba_to_rgb(&rgba, &mut rgb), "{n} opaque pixels");
            assert_eq!(rgb, want, "{n} pixels");
            for k in 0..n {
                let mut t = rgba.clone();
                t[4 * k + 3] = 254;
                assert!(
                    !super::rgba_to_rgb(&t, &mut rgb),
                    "pixel {k} of {n} not opaque"
                );
            }
        }
    }

    use super::*;

    /// Parallel GIF encoding writes the same file as one thread, and it reads back with
    /// every frame.
    #[test]
    fn gif_is_the_same_on_any_number_of_threads() {
        let frames: Vec<Image> = (0..7u8)
            .map(|k| {
                let mut img = Image::new(40, 30);
                for (i, px) in img.rgba.chunks_exact_mut(4).enumerate() {
                    px.copy_from_slice(&[(i as u8).wrapping_mul(k), k * 30, 200 - k, 255]);
                }
                img
            })
            .collect();
        let dir = std::env::temp_dir();
        let id = std::process::id();
        let (one, many) = (
            dir.join(format!("gebaar-gif-1-{id}.gif")),
            dir.join(format!("gebaar-gif-3-{id}.gif")),
        );
        let d = crate::quantize::Dither::Ordered;
        gif(&one, &frames, 10.0, d, 1).unwrap();
        gif(&many, &frames, 10.0, d, 3).unwrap();
        let (a, b) = (std::fs::read(&one).unwrap(), std::fs::read(&many).unwrap());
        assert!(a == b, "the files differ");
        let mut opts = ::gif::DecodeOptions::new();
        opts.set_color_output(::gif::ColorOutput::RGBA);
        let mut dec = opts.read_info(std::io::Cursor::new(&a)).unwrap();
        let mut n = 0;
        while dec.read_next_frame().unwrap().is_some() {
            n += 1;
        }
        assert_eq!(n, frames.len());
        let _ = std::fs::remove_file(one);
        let _ = std::fs::remove_file(many);
    }

    #[test]
    fn a_failed_write_leaves_the_old_file_and_no_temporary() {
        let dir = std::env::temp_dir().join(format!("gebaar-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("out.bin");
        std::fs::write(&path, b"old").unwrap();
        // A writer that fails half-way, as a full disk does (ENOSPC).
        let r = atomically(&path, |f| {
            f.write_all(b"half")?;
            Err(std::io::Error::from_raw_os_error(28))
        });
        assert!(r.is_err());
        assert_eq!(std::fs::read(&path).unwrap(), b"old");
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 1, "{names:?}");
        atomically(&path, |f| f.write_all(b"new")).unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"new");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
