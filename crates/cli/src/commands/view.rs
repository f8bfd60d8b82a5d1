//! `gebaar view`: the interactive window.

use crate::args::*;
use crate::input::*;
use animator::{LimitTable, Timeline};
use avatar::Avatar;
use clap::Args;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Args)]
pub(crate) struct ViewArgs {
    #[command(flatten)]
    script: ScriptArgs,
    /// Window size WIDTHxHEIGHT.
    #[arg(long, allow_hyphen_values = true, default_value = "800x600", value_parser = parse_size)]
    size: (u32, u32),
    /// For automated tests: save the window's content as PNG after --frames frames and quit.
    #[arg(long)]
    screenshot: Option<PathBuf>,
    /// With --screenshot: how many frames to show first.
    #[arg(
        long,
        allow_hyphen_values = true,
        default_value_t = 5,
        requires = "screenshot"
    )]
    frames: u32,
    /// How to draw: `gpu` (wgpu on any adapter, Mesa's software lavapipe/llvmpipe
    /// included), `cpu` (Gebaar's CPU renderer through softbuffer), or `auto` (wgpu on a
    /// hardware GPU, else the CPU renderer, which is faster than a software GPU).
    /// WGPU_BACKEND=vulkan|gl picks the GPU backend.
    #[arg(long, default_value = "auto", value_parser = parse_renderer)]
    renderer: viewer::Renderer,
    /// Start paused at this time (seconds) instead of playing from the start.
    #[arg(long, allow_hyphen_values = true, value_name = "SECONDS", value_parser = parse_at)]
    at: Option<f32>,
}

pub(crate) fn run(args: ViewArgs) -> Result<ExitCode, Failure> {
    let script = args.script;
    one_stdin(&[script.source.path(), script.avatar.as_deref()])?;
    // Standard input is read once (and kept for reloads); files are watched.
    let mut watch: Vec<PathBuf> = script
        .source
        .path()
        .map(Path::to_path_buf)
        .into_iter()
        .collect();
    if let Some(a) = script.avatar.clone().filter(|p| p.as_os_str() != "default") {
        watch.push(a);
    }
    watch.retain(|p| !bounded::is_stdin(p));
    let title = format!("gebaar view {}", script.source.display());
    let loader: viewer::Loader = Box::new(move || {
        // The same loading as the other commands; its messages become the window's.
        let mut text = Vec::new();
        let mut score_spans = Vec::new();
        let result = (|| -> Result<(Avatar, Timeline), Failure> {
            let mut loaded = load_source(&script.source, &mut text)?;
            score_spans = played_parts(&loaded.score);
            print_diagnostics(
                &mut text,
                &loaded.name,
                &loaded.text,
                loaded.score.warnings.iter(),
            );
            let mut avatar = load_avatar(script.avatar.as_deref(), &mut text)?;
            avatar::figure::add_skeleton_figure(&mut avatar);
            let limits = LimitTable::anatomical();
            let mut body = None;
            let start = loaded.score.start;
            match compile_loaded(&mut loaded, &avatar, &limits, start, &mut body) {
                Ok(tl) => {
                    print_report(
                        &mut text,
                        &loaded.name,
                        &loaded.text,
                        tl.warnings(),
                        tl.more_warnings(),
                    );
                    Ok((avatar, tl))
                }
                Err(e) => {
                    print_diagnostics(&mut text, &loaded.name, &loaded.text, e.iter());
                    Err(Failure)
                }
            }
        })();
        let text = String::from_utf8_lossy(&text).into_owned();
        let headlines: Vec<String> = text
            .lines()
            .filter(|l| l.contains(": warning: ") || l.contains(": error: "))
            .map(str::to_string)
            .collect();
        match result {
            Ok((avatar, timeline)) => {
                eprint!("{text}");
                let spans = sign_spans(&score_spans, timeline.duration() as f32);
                Ok(viewer::Scene {
                    avatar,
                    timeline,
                    messages: headlines,
                    spans,
                })
            }
            Err(Failure) => {
                eprint!("{text}");
                Err(headlines
                    .into_iter()
                    .find(|l| l.contains(": error: "))
                    .unwrap_or(text))
            }
        }
    });
    let opts = viewer::Options {
        title,
        watch,
        size: args.size,
        screenshot: args.screenshot.map(|p| (p, args.frames.max(1))),
        renderer: args.renderer,
        paused_at: args.at,
    };
    match viewer::run(loader, opts) {
        Ok(()) => Ok(ExitCode::SUCCESS),
        Err(e) => {
            eprintln!("error: {e}");
            Err(Failure)
        }
    }
}

/// Duration of a node of the animation queue (seconds).
fn node_duration(n: &notation::Node) -> f32 {
    use notation::Node;
    match n {
        Node::Seq(b) => b.children.iter().map(node_duration).sum(),
        Node::Par(b) => b.children.iter().map(node_duration).fold(0.0, f32::max),
        Node::Action(a) => a.duration as f32,
    }
}

/// The played action's name, and its parts when it is a sequence: (name, start, end).
fn played_parts(score: &notation::Score) -> Vec<(String, f32, f32)> {
    let (l, a) = score.start;
    let Some(action) = score.libraries.get(l).and_then(|l| l.actions.get(a)) else {
        return Vec::new();
    };
    let name = action.name.clone().unwrap_or_else(|| "(unnamed)".into());
    let d = node_duration(&action.body);
    vec![(name, 0.0, d)]
}

fn sign_spans(parts: &[(String, f32, f32)], duration: f32) -> Vec<viewer::SignSpan> {
    parts
        .iter()
        .map(|(n, a, b)| viewer::SignSpan {
            name: n.clone(),
            start: a.min(duration),
            end: b.min(duration),
        })
        .collect()
}
