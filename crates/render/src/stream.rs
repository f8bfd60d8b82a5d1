//! Animations streamed to their file: frames are drawn on several threads into recycled
//! buffers, prepared for the file on those threads too (GIF quantisation and compression,
//! PNG compression), and written in order by the calling thread.  Memory stays bounded
//! however long the animation (a few frames per thread are in flight), encoding overlaps
//! drawing, and the output is the same on any number of threads.
//!
//! What a frame shows is the caller's business (`draw`), so this module knows no
//! notation or timeline.

use crate::write::{atomically, ffmpeg_video, png_bytes};
use crate::Image;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::{Condvar, Mutex};

/// Where the frames go.
#[derive(Clone, Copy, Debug)]
pub enum Target<'a> {
    /// An animated, looping GIF; `speed` is the quantiser's (1 best … 30 fastest).
    Gif {
        path: &'a Path,
        fps: f32,
        speed: i32,
    },
    /// MP4 (H.264) or WebM (VP9) by the extension, through ffmpeg.
    Video { path: &'a Path, fps: f32 },
    /// A folder of numbered PNGs (`frame_00000.png`, ...).
    Folder { path: &'a Path },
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
    Gif(gif::Frame<'static>),
    Png(Vec<u8>),
    /// Video takes the pixels as they are.
    Raw,
    None,
}

/// What one drawing thread reports for frame `i`.
type Done = (usize, std::io::Result<Prepared>, Image);

/// Draws the job's frames on its threads with `draw(state, i, image)` (each
/// thread's `state` made by `init`, so renderers and pose buffers are reused from frame to
/// frame), writes them to `target` in order, calls `progress(n)` as frames complete, and
/// returns copies of the frames `keep` asks for (for contact sheets).
pub fn animation<S>(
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
    let threads = threads.clamp(1, frames);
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
        }),
        Condvar::new(),
    );
    let pool: Mutex<Vec<Image>> = Mutex::new(Vec::new());
    let (tx, rx) = std::sync::mpsc::channel::<Done>();
    let delay = |fps: f32| (100.0 / fps).round().max(1.0) as u16;
    let prepare = |img: &Image| -> std::io::Result<Prepared> {
        Ok(match target {
            Target::Gif { fps, speed, .. } => {
                let (w, h) = (img.width as u16, img.height as u16);
                let mut rgba = img.rgba.clone();
                let mut frame = gif::Frame::from_rgba_speed(w, h, &mut rgba, speed.clamp(1, 30));
                frame.delay = delay(fps);
                frame.make_lzw_pre_encoded();
                Prepared::Gif(frame)
            }
            Target::Folder { .. } => {
                let mut bytes = Vec::new();
                png_bytes(img, &mut bytes)?;
                Prepared::Png(bytes)
            }
            Target::Video { .. } => Prepared::Raw,
            Target::Discard => Prepared::None,
        })
    };
    let gif = matches!(target, Target::Gif { .. });
    if size.0 == 0 || size.1 == 0 || (gif && size.0.max(size.1) > u16::MAX as u32) {
        return Err(std::io::Error::other(format!(
            "cannot write frames of {}x{}",
            size.0, size.1
        )));
    }
    std::thread::scope(|scope| {
        for _ in 0..threads {
            let tx = tx.clone();
            let (next, shared, pool) = (&next, &shared, &pool);
            let (init, draw, prepare) = (&init, &draw, &prepare);
            scope.spawn(move || {
                // A panic in `draw` stops the others and the writer instead of leaving
                // them waiting for this thread's frames.
                let _stop = StopOnPanic(shared);
                let mut state = init();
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
                    let recycled = pool.lock().unwrap_or_else(|p| p.into_inner()).pop();
                    let mut img = recycled
                        .filter(|im| (im.width, im.height) == size)
                        .unwrap_or_else(|| Image::new(size.0, size.1));
                    draw(&mut state, i, &mut img);
                    let p = prepare(&img);
                    if tx.send((i, p, img)).is_err() {
                        break;
                    }
                }
            });
        }
        drop(tx);
        // A panic here (in `keep`, `progress` or an encoder) stops the drawing threads,
        // so that the scope can join them and pass the panic on.
        let _stop = StopOnPanic(&shared);
        let result = write_in_order(target, size, frames, &rx, &keep, &progress, |img| {
            pool.lock().unwrap_or_else(|p| p.into_inner()).push(img);
            let (m, cv) = &shared;
            m.lock().unwrap_or_else(|p| p.into_inner()).written += 1;
            cv.notify_all();
        });
        if result.is_err() {
            // Stop the drawing threads (they may be waiting for the writer).
            stop(&shared);
            while rx.recv().is_ok() {}
        }
        result
    })
}

/// The writer's progress as the drawing threads see it.
struct Progress {
    written: usize,
    stopped: bool,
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
    size: (u32, u32),
    frames: usize,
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
        Target::Gif { path, .. } => atomically(path, |f| {
            let mut enc = gif::Encoder::new(
                std::io::BufWriter::new(f),
                size.0 as u16,
                size.1 as u16,
                &[],
            )
            .map_err(std::io::Error::other)?;
            enc.set_repeat(gif::Repeat::Infinite)
                .map_err(std::io::Error::other)?;
            each(&mut |_, p, _| match p {
                Prepared::Gif(frame) => enc
                    .write_lzw_pre_encoded_frame(&frame)
                    .map_err(std::io::Error::other),
                _ => unreachable!("GIF frames are prepared as GIF"),
            })
        })?,
        Target::Folder { path } => {
            std::fs::create_dir_all(path)?;
            each(&mut |n, p, _| match p {
                Prepared::Png(bytes) => {
                    let file: PathBuf = path.join(format!("frame_{n:05}.png"));
                    atomically(&file, |f| f.write_all(&bytes))
                }
                _ => unreachable!("folder frames are prepared as PNG"),
            })?
        }
        Target::Video { path, fps } => {
            let mut video = ffmpeg_video(path, size, fps)?;
            let r = each(&mut |_, _, img| video.frame(img));
            video.finish(r)?
        }
        Target::Discard => each(&mut |_, _, _| Ok(()))?,
    }
    Ok(kept)
}
