//! `gebaar poses`: sampled joint rotations and translations.

use crate::args::*;
use crate::input::*;
use clap::Args;
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::Write;
use std::process::ExitCode;

#[derive(Args)]
pub(crate) struct PosesArgs {
    #[command(flatten)]
    script: ScriptArgs,
    /// Frames per second (0 < N <= 1000).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_fps)]
    fps: f32,
    /// Also give each listed joint's world position ("position": [x, y, z], metres, on the
    /// avatar's skeleton: the embedded default avatar's unless --avatar).
    #[arg(long)]
    world: bool,
    /// List every joint of the avatar, not only those the script moves (with --world: the
    /// whole posed skeleton).
    #[arg(long)]
    all_joints: bool,
}

#[derive(Serialize)]
struct PosesJson<'a> {
    fps: f32,
    duration: f64,
    frames: Vec<FrameJson<'a>>,
}

#[derive(Serialize)]
struct FrameJson<'a> {
    t: f64,
    joints: BTreeMap<&'a str, JointJson>,
}

#[derive(Serialize)]
struct JointJson {
    rotation: [f32; 4],
    translation: [f32; 3],
    #[serde(skip_serializing_if = "Option::is_none")]
    position: Option<[f32; 3]>,
}

pub(crate) fn run(args: &PosesArgs) -> Result<ExitCode, Failure> {
    let (_loaded, _action, avatar, tl) = compile_script(&args.script)?;
    let skeleton = &avatar.skeleton;
    let moved: Vec<usize> = if args.all_joints {
        (0..skeleton.len()).collect()
    } else {
        tl.moved_joints().collect()
    };
    let mut pose = skeleton.neutral_pose();
    let mut world = vec![hanim::Affine3A::IDENTITY; skeleton.len()];
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    if args.script.json {
        let mut frames = Vec::new();
        for t in tl.frame_times(args.fps) {
            tl.sample(t, &mut pose);
            if args.world {
                skeleton.world_transforms(&pose, &mut world);
            }
            let joints = moved
                .iter()
                .map(|&j| {
                    let r = pose.rotations[j];
                    (
                        skeleton.name(j),
                        JointJson {
                            rotation: r.to_array(),
                            translation: pose.translations[j].to_array(),
                            position: args.world.then(|| world[j].translation.to_array()),
                        },
                    )
                })
                .collect();
            frames.push(FrameJson {
                t: seconds_json(t),
                joints,
            });
        }
        write_json(
            &mut out,
            &PosesJson {
                fps: args.fps,
                duration: seconds_json(tl.duration()),
                frames,
            },
        )?;
    } else {
        for t in tl.frame_times(args.fps) {
            tl.sample(t, &mut pose);
            skeleton.world_transforms(&pose, &mut world);
            let _ = writeln!(out, "t = {t:.4}");
            for &j in &moved {
                let r = pose.rotations[j];
                let tr = pose.translations[j];
                let _ = write!(
                    out,
                    "  {:<36} rotation [{:+.5} {:+.5} {:+.5} {:+.5}]  translation [{:+.4} {:+.4} {:+.4}]",
                    skeleton.name(j),
                    r.x,
                    r.y,
                    r.z,
                    r.w,
                    tr.x,
                    tr.y,
                    tr.z
                );
                if args.world {
                    let p = world[j].translation;
                    let _ = write!(out, "  position [{:+.4} {:+.4} {:+.4}]", p.x, p.y, p.z);
                }
                let _ = writeln!(out);
            }
        }
    }
    let _ = out.flush();
    Ok(ExitCode::SUCCESS)
}
