//! `gebaar render`: images, GIFs, PNG folders, videos and contact sheets.

use crate::args::*;
use crate::input::*;
use animator::Timeline;
use avatar::Avatar;
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Args)]
pub(crate) struct RenderArgs {
    #[command(flatten)]
    script: ScriptArgs,
    /// Output file or folder (see above).
    #[arg(short = 'o', long = "output")]
    out: Option<PathBuf>,
    /// Frames per second (0 < N <= 240).
    #[arg(long, allow_hyphen_values = true, default_value_t = 30.0, value_parser = parse_render_fps)]
    fps: f32,
    /// Frame size WIDTHxHEIGHT (16..=8192 each).
    #[arg(long, allow_hyphen_values = true, default_value = "640x480", value_parser = parse_size)]
    size: (u32, u32),
    /// Camera preset: signing (head to hips, the face at least a fifth of the frame),
    /// signing-3q (the same from slightly to the avatar's right), front, left, right,
    /// three-quarter or top (these frame the whole signing space from the waist up).
    #[arg(long, default_value = "signing")]
    camera: String,
    /// How a preset frames the sign: `sign` (the preset's frame, grown up and to the sides
    /// just enough that the hands stay in it over the whole animation, as a hand raised
    /// above the head needs) or `preset` (exactly the preset's frame, the same for every
    /// sign on this avatar: videos of many signs that line up).
    #[arg(long, default_value = "sign", value_parser = ["sign", "preset"], value_name = "sign|preset")]
    framing: String,
    /// Explicit camera position x,y,z (metres); overrides --camera.
    #[arg(long, allow_hyphen_values = true, value_parser = parse_vec3, requires = "look_at")]
    camera_pos: Option<[f32; 3]>,
    /// Point the explicit camera looks at, x,y,z.
    #[arg(long, allow_hyphen_values = true, value_parser = parse_vec3, requires = "camera_pos")]
    look_at: Option<[f32; 3]>,
    /// Vertical field of view of the camera, degrees (1..=170).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_fov)]
    fov: Option<f32>,
    /// For a single .png: the time in seconds (default: the middle of the animation).
    #[arg(long, allow_hyphen_values = true, value_name = "SECONDS", value_parser = parse_at)]
    at: Option<f32>,
    /// Also write a contact sheet (a grid of frames with time stamps) to this PNG.
    #[arg(long)]
    contact_sheet: Option<PathBuf>,
    /// Rendering threads (default: all cores).
    #[arg(long, allow_hyphen_values = true)]
    threads: Option<usize>,
    /// GIF: how colours between the palette's 255 show: `ordered` (an 8x8 Bayer pattern,
    /// smooth gradients) or `none` (each pixel its nearest palette colour).
    #[arg(long, default_value = "ordered", value_parser = parse_dither, value_name = "none|ordered")]
    dither: render::quantize::Dither,
    /// PNG (one frame, a folder, a contact sheet): `fast` (fdeflate), `balanced` (zlib 6)
    /// or `best` (zlib 9; the smallest files, the slowest).
    #[arg(long, default_value = "fast", value_parser = parse_png_compression, value_name = "fast|balanced|best")]
    png_compression: render::write::PngCompression,
}

enum OutKind {
    Png,
    Gif,
    Video,
    Folder,
}

pub(crate) fn run(args: &RenderArgs) -> Result<ExitCode, Failure> {
    use std::io::IsTerminal;
    let out_kind = match &args.out {
        None => None,
        Some(p) => {
            let s = p.to_string_lossy().to_ascii_lowercase();
            Some(if s.ends_with(".png") {
                OutKind::Png
            } else if s.ends_with(".gif") {
                OutKind::Gif
            } else if s.ends_with(".mp4") || s.ends_with(".webm") {
                OutKind::Video
            } else if s.ends_with('/') || p.is_dir() || p.extension().is_none() {
                OutKind::Folder
            } else {
                eprintln!(
                    "{}: error: unknown output type; use .png, .gif, .mp4, .webm or a folder",
                    p.display()
                );
                return Err(Failure);
            })
        }
    };
    if out_kind.is_none() && args.contact_sheet.is_none() {
        eprintln!("error: nothing to write: give -o OUT and/or --contact-sheet SHEET.png");
        return Err(Failure);
    }
    if matches!(out_kind, Some(OutKind::Video)) && !render::write::ffmpeg_available() {
        eprintln!("error: writing video needs ffmpeg, which is not installed (Debian: apt-get install ffmpeg); write .gif or .png instead");
        return Err(Failure);
    }
    let (_loaded, _action, mut avatar, tl) = compile_script(&args.script)?;
    // A file of joints and sites only is drawn as its skeleton (its load said so).
    avatar::figure::add_skeleton_figure(&mut avatar);
    let (w, h) = args.size;
    let aspect = w as f32 / h as f32;
    let explicit = args.camera_pos.is_some() && args.look_at.is_some();
    let mut camera = match (args.camera_pos, args.look_at) {
        (Some(p), Some(t)) => render::Camera {
            eye: p.into(),
            target: t.into(),
            up: hanim::Vec3::Y,
            fov_y: 40f32.to_radians(),
        },
        _ => match render::Camera::preset(&args.camera, &avatar, aspect) {
            Some(c) => c,
            None => {
                eprintln!(
                    "error: unknown camera preset `{}`; presets are {}",
                    args.camera,
                    render::PRESETS.join(", ")
                );
                return Err(Failure);
            }
        },
    };
    if let Some(f) = args.fov {
        camera.fov_y = f.to_radians();
    }
    if !explicit && args.framing == "sign" {
        camera = camera.keep_in_view(&hands_over(&avatar, &tl), aspect);
    }
    let times: Vec<f64> = match out_kind {
        Some(OutKind::Png) => vec![args
            .at
            .map_or(tl.duration() * 0.5, f64::from)
            .clamp(0.0, tl.duration())],
        _ => tl.frame_times(args.fps).collect(),
    };
    let threads = args
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .clamp(1, 64);
    let progress = std::io::stderr().is_terminal();
    // Up to 12 frames, evenly spread, for the contact sheet (from the animation's own
    // frames when there are several, else 12 frames across the sign).
    let sheet_picks: Vec<usize> = if args.contact_sheet.is_some() && times.len() > 1 {
        let n = times.len().min(12);
        (0..n)
            .map(|k| k * (times.len() - 1) / (n - 1).max(1))
            .collect()
    } else {
        Vec::new()
    };
    let mut kept: Vec<(usize, render::Image)> = Vec::new();
    if let (Some(kind), Some(path)) = (&out_kind, &args.out) {
        let name = display_name(path);
        let result = match kind {
            OutKind::Png => render_frames(&avatar, &tl, &camera, &times, (w, h), 1)
                .and_then(|frames| render::write::png_with(path, &frames[0], args.png_compression)),
            _ => {
                let target = match kind {
                    OutKind::Gif => render::stream::Target::Gif {
                        path,
                        fps: args.fps,
                        dither: args.dither,
                    },
                    OutKind::Video => render::stream::Target::Video {
                        path,
                        fps: args.fps,
                    },
                    _ => render::stream::Target::Folder {
                        path,
                        compression: args.png_compression,
                    },
                };
                stream_frames(
                    target,
                    (&avatar, &tl, &camera),
                    &times,
                    (w, h),
                    threads,
                    |i| sheet_picks.contains(&i),
                    progress,
                )
                .map(|k| kept = k)
            }
        };
        if let Err(e) = result {
            eprintln!("{name}: error: cannot write: {e}");
            return Err(Failure);
        }
    }
    if let Some(sheet) = &args.contact_sheet {
        let (sheet_times, sheet_frames): (Vec<f64>, Vec<render::Image>) = if !kept.is_empty() {
            kept.into_iter().map(|(i, img)| (times[i], img)).unzip()
        } else {
            // No animation was written (only the sheet, or one PNG): draw just the sheet's
            // frames — its picks of the animation, or 12 across the sign.
            let t: Vec<f64> = if sheet_picks.is_empty() {
                (0..12).map(|k| tl.duration() * k as f64 / 11.0).collect()
            } else {
                sheet_picks.iter().map(|&i| times[i]).collect()
            };
            match render_frames(&avatar, &tl, &camera, &t, (w, h), threads) {
                Ok(f) => (t, f),
                Err(e) => {
                    eprintln!("{}: error: cannot draw: {e}", display_name(sheet));
                    return Err(Failure);
                }
            }
        };
        let list: Vec<(f32, &render::Image)> = sheet_times
            .iter()
            .map(|&t| t as f32)
            .zip(sheet_frames.iter())
            .collect();
        let cols = if list.len() >= 9 { 4 } else { 3 };
        let img = render::write::contact_sheet(&list, cols);
        if let Err(e) = render::write::png_with(sheet, &img, args.png_compression) {
            eprintln!("{}: error: cannot write: {e}", display_name(sheet));
            return Err(Failure);
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// Where the hands dwell over the whole animation ([`render::HandsDwelling`]), posed at
/// 30 frames a second (at most [`render::DWELLING_POSES`] poses).
fn hands_over(avatar: &Avatar, tl: &Timeline) -> Vec<hanim::Vec3> {
    let sk = &avatar.skeleton;
    let fps = tl.pose_rate(30.0, render::DWELLING_POSES);
    let mut d = render::HandsDwelling::new(sk, 1.0 / fps);
    tl.each_world_pose(sk, fps, |w| d.push(w));
    d.finish()
}

/// Renders the frames at `times` on `threads` threads straight into `target` (bounded
/// memory, encoding on the same threads); returns the frames `keep` asks for.
fn stream_frames(
    target: render::stream::Target<'_>,
    (avatar, tl, camera): (&Avatar, &Timeline, &render::Camera),
    times: &[f64],
    size: (u32, u32),
    threads: usize,
    keep: impl Fn(usize) -> bool + Sync,
    progress: bool,
) -> std::io::Result<Vec<(usize, render::Image)>> {
    let style = render::Style::default();
    let job = render::stream::Job {
        frames: times.len(),
        size,
        threads,
    };
    let kept = render::stream::animation(
        target,
        job,
        || {
            (
                render::Raster::default(),
                // One avatar, frame after frame: only what moved is skinned again.
                render::Posed::for_one_avatar(),
                avatar.skeleton.neutral_pose(),
                vec![hanim::Affine3A::IDENTITY; avatar.skeleton.len()],
            )
        },
        |(raster, posed, pose, world), i, img| {
            tl.sample(times[i], pose);
            avatar.skeleton.world_transforms(pose, world);
            render::render_frame(avatar, world, camera, &style, raster, posed, img);
        },
        keep,
        |n| {
            if progress {
                eprint!("\rrendering frame {n}/{}", times.len());
            }
        },
    );
    if progress {
        eprintln!();
    }
    kept
}

/// Renders the frames at `times` on `threads` threads and keeps them all (a single PNG,
/// contact sheets).
fn render_frames(
    avatar: &Avatar,
    tl: &Timeline,
    camera: &render::Camera,
    times: &[f64],
    size: (u32, u32),
    threads: usize,
) -> std::io::Result<Vec<render::Image>> {
    let target = render::stream::Target::Discard;
    let kept = stream_frames(
        target,
        (avatar, tl, camera),
        times,
        size,
        threads,
        |_| true,
        false,
    )?;
    Ok(kept.into_iter().map(|(_, img)| img).collect())
}
