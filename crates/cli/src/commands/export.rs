//! `gebaar export`: glTF, BVH and .pose files.

use crate::args::*;
use crate::input::*;
use clap::Args;
use serde::Serialize;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Args)]
pub(crate) struct ExportArgs {
    #[command(flatten)]
    script: ScriptArgs,
    /// Output file: .glb, .gltf, .bvh or .pose.
    #[arg(short = 'o', long = "output")]
    out: PathBuf,
    /// Frames per second: the BVH and .pose frame rate, and the glTF sampling rate of eased
    /// motion between the script's segment boundaries (0 < N <= 240).
    #[arg(long, allow_hyphen_values = true, default_value_t = 30.0, value_parser = parse_render_fps)]
    fps: f32,
}

#[derive(Serialize)]
struct ExportJson {
    output: String,
    format: &'static str,
    bytes: usize,
    frames: usize,
    joints: usize,
    duration: f64,
    seconds: f64,
}

pub(crate) fn run(args: &ExportArgs) -> Result<ExitCode, Failure> {
    let out_name = display_name(&args.out);
    let ext = args
        .out
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let format: &'static str = match ext.as_str() {
        "glb" => "glb",
        "gltf" => "gltf",
        "bvh" => "bvh",
        "pose" => "pose",
        _ => {
            eprintln!("{out_name}: error: unknown export type; use .glb, .gltf, .bvh or .pose");
            return Err(Failure);
        }
    };
    let (loaded, action, avatar, tl) = compile_script(&args.script)?;
    let started = std::time::Instant::now();
    let skeleton = &avatar.skeleton;
    let sample = |times: &[f32]| -> Vec<hanim::Pose> {
        times
            .iter()
            .map(|&t| {
                let mut p = skeleton.neutral_pose();
                tl.sample(f64::from(t), &mut p);
                p
            })
            .collect()
    };
    let fail = |e: String| {
        eprintln!("{out_name}: error: {e}");
        Failure
    };
    let (bytes, frames) = match format {
        "bvh" | "pose" => {
            // BVH and .pose store frames at a rate; their times need no more than f32.
            let times: Vec<f32> = tl.frame_times(args.fps).map(|t| t as f32).collect();
            let motion = export::Motion {
                skeleton,
                fps: args.fps,
                frames: sample(&times),
            };
            if format == "bvh" {
                let text = export::bvh::to_bvh(&motion);
                (text.into_bytes(), times.len())
            } else {
                if args.fps.fract() != 0.0 {
                    eprintln!("{out_name}: warning: .pose v0.1 stores a whole frame rate; {} fps is written as {}", args.fps, args.fps.round().max(1.0));
                }
                (export::pose::to_pose(&motion).map_err(fail)?, times.len())
            }
        }
        _ => {
            // glTF key times are f32 by the format.
            let times = export::key_times(
                tl.duration() as f32,
                args.fps,
                tl.schedule()
                    .iter()
                    .flat_map(|s| [s.start as f32, s.end as f32]),
            );
            let name = loaded.score.libraries[action.0].actions[action.1]
                .name
                .clone()
                .unwrap_or_else(|| "animation".into());
            let keys = export::Keyframes {
                name: &name,
                frames: sample(&times),
                times,
                joints: tl.moved_joints().collect(),
            };
            let bytes = if format == "glb" {
                export::gltf::to_glb(&avatar, &keys)
            } else {
                export::gltf::to_gltf(&avatar, &keys)
            }
            .map_err(fail)?;
            (bytes, keys.times.len())
        }
    };
    write_atomically(&args.out, &bytes)?;
    let seconds = started.elapsed().as_secs_f64();
    if args.script.json {
        let stdout = std::io::stdout();
        write_json(
            &mut stdout.lock(),
            &ExportJson {
                output: args.out.display().to_string(),
                format,
                bytes: bytes.len(),
                frames,
                joints: skeleton.len(),
                duration: seconds_json(tl.duration()),
                seconds,
            },
        )?;
    } else {
        eprintln!(
            "{out_name}: {format}, {} bytes, {frames} frames, {} joints, {:.3} s of animation ({:.1} ms)",
            bytes.len(),
            skeleton.len(),
            tl.duration(),
            seconds * 1e3
        );
    }
    Ok(ExitCode::SUCCESS)
}
