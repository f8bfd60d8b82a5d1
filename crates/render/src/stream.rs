//! Animations streamed to their file: frames are drawn on several threads into recycled
//! buffers, prepared for the file on those threads too (GIF colour mapping and
//! compression, PNG compression), and written in order by the calling thread.  Memory
//! stays bounded however long the animation (a few frames per thread are in flight),
//! encoding overlaps drawing, and the output is the same on any number of threads.
//!
//! A GIF gets one palette for the whole animation, so colours do not flicker from frame to
//! frame: before the frames are drawn for the file, up to [`PALETTE_SAMPLES`] frames spread
//! over the animation are drawn and their colours counted (on the same threads), and the
//! palette is chosen from those counts.  Each GIF frame then holds only the rectangle that
//! changed since the frame before, with unchanged pixels in it transparent: the thread
//! that encodes frame `i` waits for frame `i − 1`'s palette indices (published as soon as
//! that frame is mapped, before it is compressed), so compression still runs in parallel.
//!
//! What a frame shows is the caller's business (`draw`), so this module knows no
//! notation or timeline.

use crate::gif_frame::{self, GifFrame};
use crate::lzw::Lzw;
use crate::quantize::{Dither, Histogram, Mapper, Palette, MAX_COLOURS, TRANSPARENT};
use crate::write::{atomically, ffmpeg_video, png_bytes, replace, PngCompression};
use crate::Image;
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Condvar, Mutex};

/// How many frames, spread over the animation, a GIF's palette is chosen from.
pub const PALETTE_SAMPLES: usize = 12;

/// Where the frames go.
#[derive(Clone, Copy, Debug)]
pub enum Target<'a> {
    /// An animated, looping GIF with one palette, dithered or not.
    Gif {
        path: &'a Path,
        fps: f32,
        dither: Dither,
    },
    /// MP4 (H.264) or WebM (VP9) by the extension, through ffmpeg.
    Video { path: &'a Path, fps: f32 },
    /// A folder of numbered PNGs (`frame_00000.png`, ...).
    Folder {
        path: &'a Path,
        compression: PngCompression,
    },
    /// Nowhere (for benchmarks, or when only kept frames are wanted).
    Discard,
}

/// How many frames, of what size, on how many threads.
#[derive(Clone, Copy, Debug)]
pub struct Job {
    pub frames: usize,
    pub size: (u32, u32),
    pub threads: usize,
}

/// A frame made ready for its file on a drawing thread.
enum Prepared {
    Gif(GifFrame),
    Png(Vec<u8>),
    /// Video frames as YUV 4:2:0 (what the encoders take), converted here rather than by
    /// ffmpeg (whose conversion runs on one thread, before the encoder).
    Yuv(Vec<u8>),
    None,
}

/// What one drawing thread reports for frame `i`.
type Done = (usize, std::io::Result<Prepared>, Image);

/// Draws the job's frames on its threads with `draw(state, i, image)` (each
/// thread's `state` made by `init`, so renderers and pose buffers are reused from frame to
/// frame; a GIF's palette pass hands its states on to the frames' threads), writes them to `target` in order, calls `progress(n)` as frames complete, and
/// returns copies of the frames `keep` asks for (for contact sheets).  For a GIF, `draw`
/// is also called for the palette's sample frames first (see the module's notes).
pub fn animation<S: Send>(
    target: Target<'_>,
    job: Job,
    init: impl Fn() -> S + Sync,
    draw: impl Fn(&mut S, usize, &mut Image) + Sync,
    keep: impl Fn(usize) -> bool + Sync,
    progress: impl Fn(usize) + Sync,
) -> std::io::Result<Vec<(usize, Image)>> {
    let Job {
        frames,
        size,
        threads,
    } = job;
    if frames == 0 {
        return Err(std::io::Error::other("no frames"));
    }
    let gif = matches!(target, Target::Gif { .. });
    if size.0 == 0 || size.1 == 0 || (gif && size.0.max(size.1) > u16::MAX as u32) {
        return Err(std::io::Error::other(format!(
            "cannot write frames of {}x{}",
            size.0, size.1
        )));
    }
    let threads = threads.clamp(1, frames);
    // (The palette's drawing states go on to draw the frames: what they kept of the
    // frames they drew, set-ups and skinned vertices that did not change, is reused.)
    let (palette, samples, states) = match target {
        Target::Gif { .. } => {
            let (p, s, st) = palette_of(frames, size, threads, &init, &draw);
            (Some(p), s, st)
        }
        _ => (None, BTreeMap::new(), Vec::new()),
    };
    let states = Mutex::new(states);
    // The sample frames, already drawn, are written without drawing them again.
    let samples = Mutex::new(samples);
    // Frames in flight: twice the threads, fewer for huge frames (about 512 MB at most,
    // but always one per thread).
    let frame_bytes = (size.0 as usize * size.1 as usize * 4).max(1);
    let window = (2 * threads + 2)
        .min((512 << 20) / frame_bytes)
        .max(threads);
    // The next frame to hand out, and the writer's progress: a thread waits while its
    // frame is `window` or more ahead of the writer, which bounds the frames in flight.
    let next = Mutex::new(0usize);
    let shared = (
        Mutex::new(Progress {
            written: 0,
            stopped: false,
            indices: BTreeMap::new(),
        }),
        Condvar::new(),
    );
    let pool: Mutex<Vec<Image>> = Mutex::new(Vec::new());
    let (tx, rx) = std::sync::mpsc::channel::<Done>();
    let (w, h) = (size.0 as usize, size.1 as usize);
    std::thread::scope(|scope| {
        for _ in 0..threads {
            let tx = tx.clone();
            let (next, shared, pool, samples, states) = (&next, &shared, &pool, &samples, &states);
            let (init, draw, palette) = (&init, &draw, palette.as_ref());
            scope.spawn(move || {
                // A panic in `draw` stops the others and the writer instead of leaving
                // them waiting for this thread's frames.
                let _stop = StopOnPanic(shared);
                let kept_state = states.lock().unwrap_or_else(|p| p.into_inner()).pop();
                let mut state = kept_state.unwrap_or_else(init);
                let mut gif = palette.map(|p| (Mapper::new(p), Lzw::default(), Vec::new()));
                // PNG frames' RGB rows, reused.
                let mut rgb = Vec::new();
                loop {
                    let i = {
                        let mut n = next.lock().unwrap_or_else(|p| p.into_inner());
                        let i = *n;
                        *n += 1;
                        i
                    };
                    if i >= frames {
                        break;
                    }
                    {
                        let (m, cv) = shared;
                        let mut p = m.lock().unwrap_or_else(|p| p.into_inner());
                        while !p.stopped && i >= p.written + window {
                            p = cv.wait(p).unwrap_or_else(|p| p.into_inner());
                        }
                        if p.stopped {
                            break;
                        }
                    }
                    let sample = samples.lock().unwrap_or_else(|p| p.into_inner()).remove(&i);
                    let recycled = pool.lock().unwrap_or_else(|p| p.into_inner()).pop();
                    let mut img = recycled
                        .filter(|im| (im.width, im.height) == size)
                        .unwrap_or_else(|| Image::new(size.0, size.1));
                    match sample {
                        Some(kept) => kept.restore(&mut img),
                        None => draw(&mut state, i, &mut img),
                    }
                    let prepared = match (target, &mut gif) {
                        (Target::Gif { dither, .. }, Some((mapper, lzw, scratch))) => {
                            let mut idx = Vec::new();
                            mapper.map(&img, dither, &mut idx);
                            let idx = Arc::new(idx);
                            let Some(prev) = publish_and_wait(shared, i, &idx) else {
                                break;
                            };
                            let frame = gif_frame::encode(
                                lzw,
                                prev.as_ref().map(|p| p.as_slice()),
                                &idx,
                                (w, h),
                                scratch,
                            );
                            if i > 0 {
                                let (m, _) = shared;
                                m.lock()
                                    .unwrap_or_else(|p| p.into_inner())
                                    .indices
                                    .remove(&(i - 1));
                            }
                            Ok(Prepared::Gif(frame))
                        }
                        (Target::Folder { compression, .. }, _) => {
                            // About what a fast PNG of a rendered frame takes.
                            let mut bytes = Vec::with_capacity(img.rgba.len() / 8);
                            png_bytes(&img, compression, &mut rgb, &mut bytes)
                                .map(|_| Prepared::Png(bytes))
                        }
                        (Target::Video { .. }, _) => {
                            let mut yuv = Vec::new();
                            crate::write::yuv420(&img, &mut yuv);
                            Ok(Prepared::Yuv(yuv))
                        }
                        _ => Ok(Prepared::None),
                    };
                    if tx.send((i, prepared, img)).is_err() {
                        break;
                    }
                }
            });
        }
        drop(tx);
        // A panic here (in `keep`, `progress` or an encoder) stops the drawing threads,
        // so that the scope can join them and pass the panic on.
        let _stop = StopOnPanic(&shared);
        let result = write_in_order(
            target,
            job,
            palette.as_ref(),
            &rx,
            &keep,
            &progress,
            |img| {
                pool.lock().unwrap_or_else(|p| p.into_inner()).push(img);
                let (m, cv) = &shared;
                m.lock().unwrap_or_else(|p| p.into_inner()).written += 1;
                cv.notify_all();
            },
        );
        if result.is_err() {
            // Stop the drawing threads (they may be waiting for the writer).
            stop(&shared);
            while rx.recv().is_ok() {}
        }
        result
    })
}

/// Sample frames kept for writing, at most this many bytes of them (else they are drawn
/// again).
const SAMPLES_KEPT: usize = 24 << 20;

/// A palette sample frame kept until it is written: without its alpha channel when it is
/// all opaque (as rendered frames are), a quarter smaller.
enum Kept {
    Rgb(Vec<u8>),
    Rgba(Vec<u8>),
}

/// Opaque alpha in a pixel read as a little-endian word (RGBA in memory).
const OPAQUE: u32 = 0xff00_0000;

impl Kept {
    /// Four pixels at a time as words: four RGBA words become three RGB words.
    fn of(img: &mut Image) -> Kept {
        let rgba = &img.rgba;
        let word = |b: &[u8], k: usize| u32::from_le_bytes(b[4 * k..4 * k + 4].try_into().unwrap());
        let quads = rgba.chunks_exact(16);
        let tail = quads.remainder();
        let opaque = quads
            .clone()
            .all(|q| (word(q, 0) & word(q, 1) & word(q, 2) & word(q, 3)) >= OPAQUE)
            && tail.chunks_exact(4).all(|p| p[3] == 255);
        if !opaque {
            return Kept::Rgba(std::mem::take(&mut img.rgba));
        }
        let mut rgb = Vec::with_capacity(rgba.len() / 4 * 3);
        for q in quads {
            let (p0, p1, p2, p3) = (word(q, 0), word(q, 1), word(q, 2), word(q, 3));
            rgb.extend_from_slice(&((p0 & 0xff_ffff) | (p1 << 24)).to_le_bytes());
            rgb.extend_from_slice(&(((p1 >> 8) & 0xffff) | (p2 << 16)).to_le_bytes());
            rgb.extend_from_slice(&(((p2 >> 16) & 0xff) | (p3 << 8)).to_le_bytes());
        }
        for p in tail.chunks_exact(4) {
            rgb.extend_from_slice(&p[..3]);
        }
        Kept::Rgb(rgb)
    }

    /// The frame again, into `img` (of the frame's size): three RGB words become four
    /// RGBA words.
    fn restore(self, img: &mut Image) {
        match self {
            Kept::Rgb(rgb) => {
                let word = |b: &[u8], k: usize| {
                    u32::from_le_bytes(b[4 * k..4 * k + 4].try_into().unwrap())
                };
                let mut out = img.rgba.chunks_exact_mut(16);
                let mut src = rgb.chunks_exact(12);
                for (o, q) in (&mut out).zip(&mut src) {
                    let (w0, w1, w2) = (word(q, 0), word(q, 1), word(q, 2));
                    let px = [
                        (w0 & 0xff_ffff) | OPAQUE,
                        (w0 >> 24) | ((w1 & 0xffff) << 8) | OPAQUE,
                        (w1 >> 16) | ((w2 & 0xff) << 16) | OPAQUE,
                        (w2 >> 8) | OPAQUE,
                    ];
                    for (d, p) in o.chunks_exact_mut(4).zip(px) {
                        d.copy_from_slice(&p.to_le_bytes());
                    }
                }
                let rest = out.into_remainder();
                for (d, p) in rest
                    .chunks_exact_mut(4)
                    .zip(src.remainder().chunks_exact(3))
                {
                    d.copy_from_slice(&[p[0], p[1], p[2], 255]);
                }
            }
            Kept::Rgba(rgba) => img.rgba = rgba,
        }
    }
}

/// The palette of an animation: up to [`PALETTE_SAMPLES`] frames spread over it are drawn
/// on `threads` threads and their colours counted.  Returns the sample frames too, by
/// index, when they fit in [`SAMPLES_KEPT`], and the threads' drawing states.
fn palette_of<S: Send>(
    frames: usize,
    size: (u32, u32),
    threads: usize,
    init: &(impl Fn() -> S + Sync),
    draw: &(impl Fn(&mut S, usize, &mut Image) + Sync),
) -> (Palette, BTreeMap<usize, Kept>, Vec<S>) {
    let n = frames.min(PALETTE_SAMPLES);
    let picks: Vec<usize> = (0..n)
        .map(|k| if n > 1 { k * (frames - 1) / (n - 1) } else { 0 })
        .collect();
    let keep = n * size.0 as usize * size.1 as usize * 4 <= SAMPLES_KEPT;
    let next = Mutex::new(0usize);
    let counts = Mutex::new((Histogram::default(), BTreeMap::new()));
    let states = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads.min(n))
            .map(|_| {
                let (next, counts, picks) = (&next, &counts, &picks);
                scope.spawn(move || {
                    let mut state = init();
                    let mut img = Image::new(size.0, size.1);
                    loop {
                        let k = {
                            let mut k = next.lock().unwrap_or_else(|p| p.into_inner());
                            *k += 1;
                            *k - 1
                        };
                        let Some(&i) = picks.get(k) else { break };
                        draw(&mut state, i, &mut img);
                        let mut c = counts.lock().unwrap_or_else(|p| p.into_inner());
                        c.0.add(&img);
                        if keep {
                            let kept = Kept::of(&mut img);
                            if img.rgba.is_empty() {
                                img = Image::new(size.0, size.1);
                            }
                            c.1.insert(i, kept);
                        }
                    }
                    state
                })
            })
            .collect();
        // A panic in `draw` goes on as it would from the scope.
        handles
            .into_iter()
            .map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
            .collect::<Vec<S>>()
    });
    let (counts, kept) = counts.into_inner().unwrap_or_else(|p| p.into_inner());
    (Palette::from_histogram(&counts, MAX_COLOURS), kept, states)
}

/// Publishes frame `i`'s palette indices and waits for frame `i − 1`'s (which the GIF
/// frame is encoded against): `Some(None)` for the first frame, `None` when the
/// animation was stopped.
#[allow(clippy::type_complexity)]
fn publish_and_wait(
    (m, cv): &(Mutex<Progress>, Condvar),
    i: usize,
    idx: &Arc<Vec<u8>>,
) -> Option<Option<Arc<Vec<u8>>>> {
    let mut p = m.lock().unwrap_or_else(|p| p.into_inner());
    p.indices.insert(i, idx.clone());
    cv.notify_all();
    if i == 0 {
        return Some(None);
    }
    loop {
        if p.stopped {
            return None;
        }
        if let Some(prev) = p.indices.get(&(i - 1)) {
            return Some(Some(prev.clone()));
        }
        p = cv.wait(p).unwrap_or_else(|p| p.into_inner());
    }
}

/// The writer's progress as the drawing threads see it, and the GIF frames' palette
/// indices that a later frame still needs.
struct Progress {
    written: usize,
    stopped: bool,
    indices: BTreeMap<usize, Arc<Vec<u8>>>,
}

/// Stops every thread: set under the lock, so that no thread can miss the wake-up
/// between checking and waiting.
fn stop((m, cv): &(Mutex<Progress>, Condvar)) {
    m.lock().unwrap_or_else(|p| p.into_inner()).stopped = true;
    cv.notify_all();
}

/// Calls [`stop`] when dropped while its thread panics.
struct StopOnPanic<'a>(&'a (Mutex<Progress>, Condvar));

impl Drop for StopOnPanic<'_> {
    fn drop(&mut self) {
        if std::thread::panicking() {
            stop(self.0);
        }
    }
}

/// The writer's side: frames from `rx` in index order into `target`; `recycle` takes
/// each frame's buffer back once it is written.
fn write_in_order(
    target: Target<'_>,
    Job { frames, size, .. }: Job,
    palette: Option<&Palette>,
    rx: &std::sync::mpsc::Receiver<Done>,
    keep: &(impl Fn(usize) -> bool + Sync),
    progress: &(impl Fn(usize) + Sync),
    mut recycle: impl FnMut(Image),
) -> std::io::Result<Vec<(usize, Image)>> {
    let mut kept = Vec::new();
    let mut pending: std::collections::BTreeMap<usize, (std::io::Result<Prepared>, Image)> =
        Default::default();
    let mut each = |out: &mut dyn FnMut(usize, Prepared, &Image) -> std::io::Result<()>| {
        for n in 0..frames {
            let (p, img) = loop {
                if let Some(done) = pending.remove(&n) {
                    break done;
                }
                match rx.recv() {
                    Ok((i, p, img)) => {
                        pending.insert(i, (p, img));
                    }
                    Err(_) => return Err(std::io::Error::other("a drawing thread stopped")),
                }
            };
            out(n, p?, &img)?;
            if keep(n) {
                kept.push((n, img.clone()));
            }
            recycle(img);
            progress(n + 1);
        }
        Ok(())
    };
    match target {
        Target::Gif { path, fps, .. } => atomically(path, |f| {
            let table = palette
                .map(Palette::gif_table)
                .unwrap_or_else(|| vec![0; 768]);
            let mut enc = gif::Encoder::new(
                std::io::BufWriter::new(f),
                size.0 as u16,
                size.1 as u16,
                &table,
            )
            .map_err(std::io::Error::other)?;
            enc.set_repeat(gif::Repeat::Infinite)
                .map_err(std::io::Error::other)?;
            let delay = (100.0 / fps).round().max(1.0) as u16;
            each(&mut |_, p, _| match p {
                Prepared::Gif(g) => {
                    let frame = gif::Frame {
                        left: g.left,
                        top: g.top,
                        width: g.width,
                        height: g.height,
                        delay,
                        dispose: gif::DisposalMethod::Keep,
                        transparent: g.transparent.then_some(TRANSPARENT),
                        buffer: std::borrow::Cow::Owned(g.data),
                        ..gif::Frame::default()
                    };
                    enc.write_lzw_pre_encoded_frame(&frame)
                        .map_err(std::io::Error::other)
                }
                _ => unreachable!("GIF frames are prepared as GIF"),
            })?;
            enc.into_inner().map_err(std::io::Error::other)?.flush()
        })?,
        Target::Folder { path, .. } => {
            std::fs::create_dir_all(path)?;
            each(&mut |n, p, _| match p {
                Prepared::Png(bytes) => {
                    let file: PathBuf = path.join(format!("frame_{n:05}.png"));
                    replace(&file, false, |f| f.write_all(&bytes))
                }
                _ => unreachable!("folder frames are prepared as PNG"),
            })?
        }
        Target::Video { path, fps } => {
            let mut video = ffmpeg_video(path, size, fps)?;
            let r = each(&mut |_, p, _| match p {
                Prepared::Yuv(yuv) => video.frame(&yuv),
                _ => unreachable!("video frames are prepared as YUV"),
            });
            video.finish(r)?
        }
        Target::Discard => each(&mut |_, _, _| Ok(()))?,
    }
    Ok(kept)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A kept sample comes back as it was, opaque (stored without alpha) or not.
    #[test]
    fn kept_samples_come_back_unchanged() {
        // Sizes with and without a part of four pixels left over; every pixel opaque, all
        // translucent, or one translucent (in a group of four or in the rest).
        for (w, h) in [(5, 3), (1, 1), (4, 2), (7, 1), (9, 2)] {
            let n = (w * h) as usize;
            for odd in [None, Some(usize::MAX), Some(0), Some(n - 1), Some(n / 2)] {
                let mut img = Image::new(w, h);
                for (k, b) in img.rgba.iter_mut().enumerate() {
                    let translucent = match odd {
                        None => false,
                        Some(usize::MAX) => true,
                        Some(p) => k / 4 == p,
                    };
                    *b = if k % 4 == 3 {
                        if translucent {
                            7
                        } else {
                            255
                        }
                    } else {
                        (k * 37 % 251) as u8
                    };
                }
                let want = img.clone();
                let kept = Kept::of(&mut img);
                assert_eq!(
                    matches!(kept, Kept::Rgb(_)),
                    odd.is_none(),
                    "{w}x{h} {odd:?}"
                );
                let mut back = Image::new(w, h);
                kept.restore(&mut back);
                assert_eq!(back, want, "{w}x{h} {odd:?}");
            }
        }
    }
}
