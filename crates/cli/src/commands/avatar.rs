//! `gebaar avatar info | sites | export-default`.

use crate::input::*;
use clap::{Args, Subcommand};
use serde::Serialize;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Args)]
pub(crate) struct AvatarArgs {
    #[command(subcommand)]
    command: AvatarCommand,
}

#[derive(Subcommand)]
pub(crate) enum AvatarCommand {
    /// Describe an avatar file.
    ///
    /// JSON (--json): {"format": "vrml97"|"x3d-xml"|"x3d-classic"|"gltf"|"builtin", "name": s,
    /// "hanim_version": s, "joints": n, "joint_names": [...], "loa": n, "segments": n,
    /// "skinned": bool, "triangles": n, "sites": n, "limits": n, "textures": n,
    /// "rest_pose": "neutral"|"normalised", "warnings": [...]}, joint names canonical H-Anim
    /// 2.0; "normalised" means the file's bind pose (a T- or A-pose) was brought to the
    /// H-Anim neutral pose on load.  FILE may be `default` for the embedded avatar,
    /// or `-` for standard input.
    Info {
        file: PathBuf,
        #[arg(long)]
        json: bool,
    },
    /// List the body locations the sign realiser uses on an avatar.
    ///
    /// Every SiGML location (`headtop`, `forehead`, `chin`, `chest`, …; the bilateral ones
    /// as `ear_left`, `ear_right`, …) with its position in the neutral pose (metres) and
    /// where it came from: `file` (a Site node of the file), `hanim-default` (the H-Anim
    /// default feature point, carried by its joint and scaled to the avatar; on a head with
    /// geometry the default head is fitted to it, marked `(head fit)`) or `derived` (from
    /// other sites and joint centres, moved onto the avatar's surface).  JSON
    /// (--json): {"sites": [{"name", "position": [x, y, z], "source", "from"}]}, "from"
    /// naming the H-Anim sites or joints used.  FILE may be `default` or `-`.
    Sites {
        file: PathBuf,
        #[arg(long)]
        json: bool,
    },
    /// Write the embedded default avatar as X3D XML with HAnim nodes.
    ExportDefault { out: PathBuf },
}

#[derive(Serialize)]
struct SiteJson {
    name: String,
    position: [f32; 3],
    source: &'static str,
    from: String,
}

#[derive(Serialize)]
struct SitesJson {
    sites: Vec<SiteJson>,
}

fn sites_command(file: &std::path::Path, json: bool) -> Result<ExitCode, Failure> {
    let a = load_avatar(Some(file), &mut std::io::stderr())?;
    let body = avatar::body::body(&a);
    let sites: Vec<SiteJson> = body
        .sites_sorted()
        .into_iter()
        .map(|s| SiteJson {
            name: match s.side {
                Some(side) => format!("{}_{}", s.location.name(), side.name()),
                None => s.location.name().to_string(),
            },
            position: s.position.to_array(),
            source: s.source.as_str(),
            from: s.from.clone(),
        })
        .collect();
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    if json {
        write_json(&mut out, &SitesJson { sites })?;
    } else {
        let _ = writeln!(
            out,
            "{:<16} {:>24}  {:<13} from",
            "location", "position (m)", "source"
        );
        for s in &sites {
            let p = s.position;
            let _ = writeln!(
                out,
                "{:<16} [{:+.3} {:+.3} {:+.3}]  {:<13} {}",
                s.name, p[0], p[1], p[2], s.source, s.from
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}

#[derive(Serialize)]
struct AvatarInfoJson<'a> {
    format: &'a str,
    name: &'a str,
    hanim_version: &'a str,
    joints: usize,
    joint_names: &'a [String],
    loa: u8,
    segments: usize,
    skinned: bool,
    triangles: usize,
    sites: usize,
    limits: usize,
    textures: usize,
    rest_pose: &'a str,
    warnings: Vec<String>,
}

pub(crate) fn run(args: &AvatarArgs) -> Result<ExitCode, Failure> {
    match &args.command {
        AvatarCommand::Info { file, json } => {
            let name = display_name(file);
            let (a, text) = if file.as_os_str() == "default" {
                (avatar::default_avatar::default_avatar(), String::new())
            } else {
                match read_avatar(file) {
                    Ok((a, f)) => (a, f.text),
                    Err((diags, f)) => {
                        let text = f.map(|f| f.text).unwrap_or_default();
                        print_diagnostics(&mut std::io::stderr(), &name, &text, diags.iter());
                        return Err(Failure);
                    }
                }
            };
            let segments = {
                let mut seen = std::collections::HashSet::new();
                for m in &a.meshes {
                    seen.insert(m.segment.clone().unwrap_or_else(|| format!("#{}", m.joint)));
                }
                seen.len()
            };
            let warnings: Vec<String> = a.warnings.iter().map(|w| w.headline(&name)).collect();
            let stdout = std::io::stdout();
            let mut out = stdout.lock();
            if *json {
                write_json(
                    &mut out,
                    &AvatarInfoJson {
                        format: a.format.as_str(),
                        name: &a.name,
                        hanim_version: &a.hanim_version,
                        joints: a.skeleton.len(),
                        joint_names: a.skeleton.names(),
                        loa: a.loa(),
                        segments,
                        skinned: a.is_skinned(),
                        triangles: a.triangle_count(),
                        sites: a.sites.len(),
                        limits: a.limit_count(),
                        textures: a.textures.len(),
                        rest_pose: a.rest_pose.as_str(),
                        warnings,
                    },
                )?;
            } else {
                let _ = writeln!(
                    out,
                    "{name}: {} avatar `{}`, H-Anim {}",
                    a.format,
                    a.name,
                    if a.hanim_version.is_empty() {
                        "(version not given)"
                    } else {
                        &a.hanim_version
                    }
                );
                let _ = writeln!(out, "  {} joints (LOA {}), {} segments, {} triangles{}, {} sites, {} joints with limits", a.skeleton.len(), a.loa(), segments, a.triangle_count(), if a.is_skinned() { ", skinned" } else { "" }, a.sites.len(), a.limit_count());
                let (lo, hi) = a.bounds();
                let _ = writeln!(
                    out,
                    "  bounds [{:.3} {:.3} {:.3}] .. [{:.3} {:.3} {:.3}] m",
                    lo.x, lo.y, lo.z, hi.x, hi.y, hi.z
                );
                print_diagnostics(&mut out, &name, &text, &a.warnings);
            }
            Ok(ExitCode::SUCCESS)
        }
        AvatarCommand::Sites { file, json } => sites_command(file, *json),
        AvatarCommand::ExportDefault { out } => {
            let text = avatar::write_x3d::to_x3d(&avatar::default_avatar::default_avatar());
            write_atomically(out, text.as_bytes())?;
            Ok(ExitCode::SUCCESS)
        }
    }
}
