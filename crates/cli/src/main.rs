//! The `gebaar` command: wires notation parsers, the animator and (later) avatars and
//! renderers together.  No animation logic lives here.

use animator::{compile, CompileOptions, LimitTable, Timeline};
use avatar::Avatar;
use clap::{Args, Parser, Subcommand};
use diag::Diagnostic;
use notation::{NotationParser, Score};
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Largest script file read, in bytes.
const MAX_SCRIPT_BYTES: u64 = 256 << 20;

#[derive(Parser)]
#[command(
    name = "gebaar",
    version,
    about = "Gebaar: a generic signing-avatar animator (sign-language notation in, H-Anim animation out)",
    long_about = "Gebaar turns sign-language notation (SignSTEP) into animation of an H-Anim humanoid.\n\n\
        Diagnostics are printed as FILE:LINE:COL: error|warning: message, followed by the source line.\n\
        Exit status: 0 success, 1 the input has errors (or cannot be read), 2 bad command line."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Parse and compile a script; print its warnings and errors.
    ///
    /// Every action of every library is compiled, so joint-limit warnings are found in all
    /// of them.  Exit 0 when there are no errors, 1 when there are.
    Check(CheckArgs),
    /// Inspect and export avatars.
    Avatar(AvatarArgs),
    /// Render the animation to an image, a folder of PNGs, a GIF, or a video.
    ///
    /// OUT by its ending: `.png` one frame (at --at, default the middle of the animation);
    /// `.gif` an animated, looping GIF; `.mp4` or `.webm` a video through ffmpeg (a clear
    /// error when ffmpeg is not installed); a name ending in `/` or an existing folder, one
    /// numbered PNG per frame.  `--contact-sheet SHEET.png` also writes a grid of frames
    /// with time stamps.  Frames render in parallel; progress shows on a terminal.
    Render(RenderArgs),
    /// Open a window that plays the animation.
    ///
    /// Mouse: left-drag orbits, right- or middle-drag pans, the wheel zooms.  Keys: Space
    /// play/pause, Left/Right step 0.1 s, Home to the start, L loop, + and - speed
    /// (0.25x to 2x), 1-5 camera presets (front, left, right, three-quarter, top), R reload,
    /// W show/hide warnings, Q or Esc quit.  The script and the avatar reload when their
    /// files change; while the last reload failed its error is written in a red panel at
    /// the top (the last good animation keeps playing), and warnings (joint limits,
    /// missing joints) in an amber panel at the bottom; both also show in the title.
    View(ViewArgs),
    /// Print the schedule: when each action starts and ends.
    ///
    /// JSON (--json): {"duration": s, "action": name, "actions": [{"joint": name|null,
    /// "kind": "turn"|"trans"|"hold", "start": s, "end": s, "line": n}, ...]}, joints by
    /// canonical H-Anim 2.0 name, sorted by start then line.  "joint" is null only for a
    /// whole-body hold.
    Timeline(ScriptArgs),
    /// Print sampled local joint rotations and translations.
    ///
    /// JSON (--json): {"fps": N, "duration": s, "frames": [{"t": s, "joints": {name:
    /// {"rotation": [x, y, z, w], "translation": [x, y, z]}}}, ...]}, listing every joint
    /// the script moves.  Rotations are unit quaternions in the parent joint's axes,
    /// relative to the neutral pose; translations are metres from the neutral place.
    /// Frame i is at i/fps seconds, up to the first frame at or after the end.
    Poses(PosesArgs),
    /// Export the animation to glTF 2.0, BVH or a sign-language .pose file.
    ///
    /// OUT by its ending: `.glb` or `.gltf` the avatar (joint nodes with H-Anim names,
    /// meshes, materials, skins) and the animation as keyframed rotation/translation
    /// channels (`.gltf` embeds its buffer); `.bvh` the skeleton hierarchy (offsets from
    /// joint centres, metres) and motion at --fps, ZXY Euler channels in degrees; `.pose`
    /// pose-format v0.1 with the world positions of body and hand joints per frame at
    /// --fps.  The file is written to a temporary name and renamed, so a failed export
    /// leaves no partial file.  JSON (--json) on stdout: {"output": path, "format":
    /// "glb"|"gltf"|"bvh"|"pose", "bytes": n, "frames": n, "joints": n, "duration": s,
    /// "seconds": s}.
    Export(ExportArgs),
}

#[derive(Args)]
struct CheckArgs {
    /// The script (SignSTEP .signstep.xml).
    script: PathBuf,
    /// Check the script against this avatar (VRML97 .wrl, X3D .x3d/.x3dv, glTF .gltf/.glb/.vrm):
    /// a warning for every joint the script moves that the avatar lacks.  Default: the
    /// embedded avatar.
    #[arg(long)]
    avatar: Option<PathBuf>,
}

#[derive(Args)]
struct AvatarArgs {
    #[command(subcommand)]
    command: AvatarCommand,
}

#[derive(Subcommand)]
enum AvatarCommand {
    /// Describe an avatar file.
    ///
    /// JSON (--json): {"format": "vrml97"|"x3d-xml"|"x3d-classic"|"gltf"|"builtin", "name": s,
    /// "hanim_version": s, "joints": n, "joint_names": [...], "loa": n, "segments": n,
    /// "skinned": bool, "triangles": n, "sites": n, "limits": n, "warnings": [...]}, joint
    /// names canonical H-Anim 2.0.  FILE may be `default` for the embedded avatar.
    Info {
        file: PathBuf,
        #[arg(long)]
        json: bool,
    },
    /// Write the embedded default avatar as X3D XML with HAnim nodes.
    ExportDefault { out: PathBuf },
}

#[derive(Args)]
struct ScriptArgs {
    /// The script (SignSTEP .signstep.xml).
    script: PathBuf,
    /// Play this named action instead of the script's start action.
    #[arg(long)]
    action: Option<String>,
    /// With --action: look only in this library.
    #[arg(long, requires = "action")]
    library: Option<String>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
    /// Animate this avatar (VRML97, X3D, glTF/VRM).  Default: the embedded avatar.
    #[arg(long)]
    avatar: Option<PathBuf>,
}

#[derive(Args)]
struct ExportArgs {
    #[command(flatten)]
    script: ScriptArgs,
    /// Output file: .glb, .gltf, .bvh or .pose.
    #[arg(short = 'o', long = "output")]
    out: PathBuf,
    /// Frames per second: the BVH and .pose frame rate, and the glTF sampling rate of eased
    /// motion between the script's segment boundaries (0 < N <= 240).
    #[arg(long, default_value_t = 30.0, value_parser = parse_render_fps)]
    fps: f32,
}

#[derive(Args)]
struct RenderArgs {
    #[command(flatten)]
    script: ScriptArgs,
    /// Output file or folder (see above).
    #[arg(short = 'o', long = "output")]
    out: Option<PathBuf>,
    /// Frames per second (0 < N <= 240).
    #[arg(long, default_value_t = 30.0, value_parser = parse_render_fps)]
    fps: f32,
    /// Frame size WIDTHxHEIGHT (16..=8192 each).
    #[arg(long, default_value = "640x480", value_parser = parse_size)]
    size: (u32, u32),
    /// Camera preset: front, left, right, three-quarter or top.
    #[arg(long, default_value = "front")]
    camera: String,
    /// Explicit camera position x,y,z (metres); overrides --camera.
    #[arg(long, value_parser = parse_vec3, requires = "look_at")]
    camera_pos: Option<[f32; 3]>,
    /// Point the explicit camera looks at, x,y,z.
    #[arg(long, value_parser = parse_vec3, requires = "camera_pos")]
    look_at: Option<[f32; 3]>,
    /// Vertical field of view of the camera, degrees (1..=170).
    #[arg(long, value_parser = parse_fov)]
    fov: Option<f32>,
    /// For a single .png: the time in seconds (default: the middle of the animation).
    #[arg(long)]
    at: Option<f32>,
    /// Also write a contact sheet (a grid of frames with time stamps) to this PNG.
    #[arg(long)]
    contact_sheet: Option<PathBuf>,
    /// Rendering threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
}

fn parse_render_fps(s: &str) -> Result<f32, String> {
    let v: f32 = s.parse().map_err(|_| format!("`{s}` is not a number"))?;
    if v.is_finite() && v > 0.0 && v <= 240.0 {
        Ok(v)
    } else {
        Err(format!("fps must be more than 0 and at most 240, not {s}"))
    }
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("expected WIDTHxHEIGHT, like 640x480, not `{s}`"))?;
    let p = |t: &str| {
        t.trim()
            .parse::<u32>()
            .ok()
            .filter(|v| (16..=8192).contains(v))
    };
    match (p(w), p(h)) {
        (Some(w), Some(h)) => Ok((w, h)),
        _ => Err(format!(
            "width and height must be whole numbers from 16 to 8192, not `{s}`"
        )),
    }
}

fn parse_vec3(s: &str) -> Result<[f32; 3], String> {
    let v: Vec<f32> = s
        .split(',')
        .map(|t| t.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("expected x,y,z numbers, not `{s}`"))?;
    match v.as_slice() {
        [x, y, z] if v.iter().all(|c| c.is_finite()) => Ok([*x, *y, *z]),
        _ => Err(format!("expected three finite numbers x,y,z, not `{s}`")),
    }
}

fn parse_fov(s: &str) -> Result<f32, String> {
    let v: f32 = s.parse().map_err(|_| format!("`{s}` is not a number"))?;
    if (1.0..=170.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!(
            "the field of view must be from 1 to 170 degrees, not {s}"
        ))
    }
}

#[derive(Args)]
struct ViewArgs {
    #[command(flatten)]
    script: ScriptArgs,
    /// Window size WIDTHxHEIGHT.
    #[arg(long, default_value = "800x600", value_parser = parse_size)]
    size: (u32, u32),
    /// For automated tests: save the window's content as PNG after --frames frames and quit.
    #[arg(long)]
    screenshot: Option<PathBuf>,
    /// With --screenshot: how many frames to show first.
    #[arg(long, default_value_t = 5, requires = "screenshot")]
    frames: u32,
    /// How to draw: `gpu` (wgpu on any adapter, Mesa's software lavapipe/llvmpipe
    /// included), `cpu` (Gebaar's CPU renderer through softbuffer), or `auto` (wgpu on a
    /// hardware GPU, else the CPU renderer, which is faster than a software GPU).
    /// WGPU_BACKEND=vulkan|gl picks the GPU backend.
    #[arg(long, default_value = "auto", value_parser = parse_renderer)]
    renderer: viewer::Renderer,
    /// Start paused at this time (seconds) instead of playing from the start.
    #[arg(long, value_name = "SECONDS", value_parser = parse_at)]
    at: Option<f32>,
}

fn parse_renderer(s: &str) -> Result<viewer::Renderer, String> {
    s.parse()
}

fn parse_at(s: &str) -> Result<f32, String> {
    match s.parse::<f32>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        _ => Err(format!("expected a time in seconds (0 or more), not `{s}`")),
    }
}

#[derive(Args)]
struct PosesArgs {
    #[command(flatten)]
    script: ScriptArgs,
    /// Frames per second (0 < N <= 1000).
    #[arg(long, value_parser = parse_fps)]
    fps: f32,
    /// Also give each listed joint's world position ("position": [x, y, z], metres, on the
    /// canonical H-Anim skeleton with default joint centres).
    #[arg(long)]
    world: bool,
}

fn parse_fps(s: &str) -> Result<f32, String> {
    let v: f32 = s.parse().map_err(|_| format!("`{s}` is not a number"))?;
    if v.is_finite() && v > 0.0 && v <= 1000.0 {
        Ok(v)
    } else {
        Err(format!("fps must be more than 0 and at most 1000, not {s}"))
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Check(a) => check(&a),
        Command::Avatar(a) => avatar_command(&a),
        Command::Render(a) => render_command(&a),
        Command::View(a) => view_command(a),
        Command::Timeline(a) => timeline(&a),
        Command::Poses(a) => poses(&a),
        Command::Export(a) => export_command(&a),
    };
    match result {
        Ok(code) => code,
        Err(Failure) => ExitCode::from(1),
    }
}

/// The input had errors; they have been printed.
struct Failure;

/// A script file read and parsed, kept with its text for rendering diagnostics.
struct Loaded {
    name: String,
    text: String,
    score: Score,
}

fn display_name(path: &Path) -> String {
    path.display().to_string()
}

fn read_text(path: &Path) -> Result<String, Diagnostic> {
    let meta = std::fs::metadata(path)
        .map_err(|e| Diagnostic::error(None, format!("cannot read: {e}")))?;
    if meta.is_dir() {
        return Err(Diagnostic::error(None, "is a directory, not a script"));
    }
    if meta.len() > MAX_SCRIPT_BYTES {
        return Err(Diagnostic::error(
            None,
            format!(
                "file is {} bytes, more than the limit of {MAX_SCRIPT_BYTES} bytes",
                meta.len()
            ),
        ));
    }
    let bytes =
        std::fs::read(path).map_err(|e| Diagnostic::error(None, format!("cannot read: {e}")))?;
    if bytes.starts_with(&[0xFF, 0xFE]) || bytes.starts_with(&[0xFE, 0xFF]) {
        return Err(Diagnostic::error(
            diag::Span::new(0, 1, 1),
            "the file is UTF-16; SignSTEP scripts are read as UTF-8 (save the file as UTF-8)",
        ));
    }
    match String::from_utf8(bytes) {
        Ok(mut s) => {
            if s.starts_with('\u{feff}') {
                s.drain(..3);
            }
            Ok(s)
        }
        Err(e) => {
            let valid = e.utf8_error().valid_up_to();
            let prefix = std::str::from_utf8(&e.as_bytes()[..valid]).unwrap_or("");
            let span = diag::LineTracker::new(prefix).span(valid);
            Err(Diagnostic::error(
                span,
                format!(
                    "the file is not valid UTF-8 (byte {valid}); SignSTEP scripts must be UTF-8"
                ),
            ))
        }
    }
}

fn print_diagnostics<'a>(
    out: &mut dyn Write,
    name: &str,
    text: &str,
    diags: impl IntoIterator<Item = &'a Diagnostic>,
) {
    for d in diags {
        let _ = write!(out, "{}", d.render(name, text));
    }
}

fn load(path: &Path, out: &mut dyn Write) -> Result<Loaded, Failure> {
    let name = display_name(path);
    let text = match read_text(path) {
        Ok(t) => t,
        Err(d) => {
            print_diagnostics(out, &name, "", [&d]);
            return Err(Failure);
        }
    };
    let parser: &dyn NotationParser = match notation::detect(Some(path), &text) {
        Some(p) => p,
        None => {
            let known: Vec<&str> = notation::parsers().iter().map(|p| p.name()).collect();
            let d = Diagnostic::error(
                None,
                format!(
                    "cannot tell which notation this is; known notations: {}",
                    known.join(", ")
                ),
            )
            .with_help("a SignSTEP script's root element is <signstep>");
            print_diagnostics(out, &name, &text, [&d]);
            return Err(Failure);
        }
    };
    match parser.parse(&name, &text) {
        Ok(score) => Ok(Loaded { name, text, score }),
        Err(diags) => {
            print_diagnostics(out, &name, &text, diags.iter());
            Err(Failure)
        }
    }
}

fn check(args: &CheckArgs) -> Result<ExitCode, Failure> {
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    let loaded = load(&args.script, &mut out)?;
    let score = &loaded.score;
    print_diagnostics(&mut out, &loaded.name, &loaded.text, score.warnings.iter());
    let skeleton = load_avatar(args.avatar.as_deref(), &mut out)?.skeleton;
    let limits = LimitTable::anatomical();
    let mut warnings: Vec<Diagnostic> = Vec::new();
    let mut actions = 0;
    for (li, lib) in score.libraries.iter().enumerate() {
        for ai in 0..lib.actions.len() {
            actions += 1;
            let opts = CompileOptions {
                limits: Some(&limits),
                action: Some((li, ai)),
            };
            match compile(score, &skeleton, &opts) {
                Ok(tl) => {
                    for w in tl.warnings() {
                        if !warnings.contains(w) {
                            warnings.push(w.clone());
                        }
                    }
                }
                Err(errs) => {
                    print_diagnostics(&mut out, &loaded.name, &loaded.text, errs.iter());
                    return Err(Failure);
                }
            }
        }
    }
    print_diagnostics(&mut out, &loaded.name, &loaded.text, warnings.iter());
    let n_warn = warnings.len() + score.warnings.len();
    let tl = compile(
        score,
        &skeleton,
        &CompileOptions {
            limits: Some(&limits),
            action: None,
        },
    )
    .map_err(|_| Failure)?;
    let _ = writeln!(
        out,
        "{}: ok: {} action{}, plays `{}` ({:.3} s), {} warning{}",
        loaded.name,
        actions,
        if actions == 1 { "" } else { "s" },
        played_name(score, score.start),
        tl.duration(),
        n_warn,
        if n_warn == 1 { "" } else { "s" }
    );
    Ok(ExitCode::SUCCESS)
}

fn played_name(score: &Score, (li, ai): (usize, usize)) -> String {
    let lib = &score.libraries[li];
    let a = lib.actions[ai].name.as_deref().unwrap_or("(unnamed)");
    match &lib.name {
        Some(l) => format!("{l}/{a}"),
        None => a.to_string(),
    }
}

/// Loads, picks the action and compiles against the canonical LOA-4 skeleton; warnings go
/// to standard error so that standard output stays clean for JSON.
fn compile_script(
    args: &ScriptArgs,
) -> Result<(Loaded, (usize, usize), Avatar, Timeline), Failure> {
    let stderr = std::io::stderr();
    let mut err = stderr.lock();
    let loaded = load(&args.script, &mut err)?;
    let score = &loaded.score;
    print_diagnostics(&mut err, &loaded.name, &loaded.text, score.warnings.iter());
    let action = match &args.action {
        None => score.start,
        Some(a) => match score.find_action(a, args.library.as_deref()) {
            Some(found) => found,
            None => {
                let d =
                    Diagnostic::error(None, format!("no action named `{a}`")).with_help(format!(
                        "actions in this script: {}",
                        score.action_names().join(", ")
                    ));
                print_diagnostics(&mut err, &loaded.name, &loaded.text, [&d]);
                return Err(Failure);
            }
        },
    };
    let avatar = load_avatar(args.avatar.as_deref(), &mut err)?;
    let skeleton = &avatar.skeleton;
    let limits = LimitTable::anatomical();
    let opts = CompileOptions {
        limits: Some(&limits),
        action: Some(action),
    };
    match compile(score, skeleton, &opts) {
        Ok(tl) => {
            print_diagnostics(&mut err, &loaded.name, &loaded.text, tl.warnings().iter());
            Ok((loaded, action, avatar, tl))
        }
        Err(errs) => {
            print_diagnostics(&mut err, &loaded.name, &loaded.text, errs.iter());
            Err(Failure)
        }
    }
}

#[derive(Serialize)]
struct TimelineJson<'a> {
    duration: f32,
    action: String,
    actions: Vec<ActionJson<'a>>,
}

#[derive(Serialize)]
struct ActionJson<'a> {
    joint: Option<&'a str>,
    kind: &'a str,
    start: f32,
    end: f32,
    line: u32,
}

fn timeline(args: &ScriptArgs) -> Result<ExitCode, Failure> {
    let (loaded, action, _avatar, tl) = compile_script(args)?;
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    if args.json {
        let json = TimelineJson {
            duration: tl.duration(),
            action: played_name(&loaded.score, action),
            actions: tl
                .schedule()
                .iter()
                .map(|s| ActionJson {
                    joint: s.joint.map(|j| j.name()),
                    kind: s.kind,
                    start: s.start,
                    end: s.end,
                    line: s.span.line,
                })
                .collect(),
        };
        write_json(&mut out, &json)?;
    } else {
        let _ = writeln!(
            out,
            "{} plays `{}` for {:.3} s",
            loaded.name,
            played_name(&loaded.score, action),
            tl.duration()
        );
        let _ = writeln!(
            out,
            "{:>9} {:>9}  {:<6} {:<40} line",
            "start", "end", "kind", "joint"
        );
        for s in tl.schedule() {
            let joint = s.joint.map_or("(whole body)", |j| j.name());
            let _ = writeln!(
                out,
                "{:>9.3} {:>9.3}  {:<6} {:<40} {}",
                s.start, s.end, s.kind, joint, s.span.line
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}

#[derive(Serialize)]
struct PosesJson<'a> {
    fps: f32,
    duration: f32,
    frames: Vec<FrameJson<'a>>,
}

#[derive(Serialize)]
struct FrameJson<'a> {
    t: f32,
    joints: BTreeMap<&'a str, JointJson>,
}

#[derive(Serialize)]
struct JointJson {
    rotation: [f32; 4],
    translation: [f32; 3],
    #[serde(skip_serializing_if = "Option::is_none")]
    position: Option<[f32; 3]>,
}

fn poses(args: &PosesArgs) -> Result<ExitCode, Failure> {
    let (_loaded, _action, avatar, tl) = compile_script(&args.script)?;
    let skeleton = &avatar.skeleton;
    let moved: Vec<usize> = tl.moved_joints().collect();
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
            frames.push(FrameJson { t, joints });
        }
        write_json(
            &mut out,
            &PosesJson {
                fps: args.fps,
                duration: tl.duration(),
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

#[derive(Serialize)]
struct ExportJson {
    output: String,
    format: &'static str,
    bytes: usize,
    frames: usize,
    joints: usize,
    duration: f32,
    seconds: f64,
}

fn export_command(args: &ExportArgs) -> Result<ExitCode, Failure> {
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
                tl.sample(t, &mut p);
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
            let times: Vec<f32> = tl.frame_times(args.fps).collect();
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
            let times = export::key_times(
                tl.duration(),
                args.fps,
                tl.schedule().iter().flat_map(|s| [s.start, s.end]),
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
                duration: tl.duration(),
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

fn write_json(out: &mut dyn Write, value: &impl Serialize) -> Result<(), Failure> {
    let mut w = std::io::BufWriter::new(out);
    serde_json::to_writer(&mut w, value).map_err(|e| {
        eprintln!("error: cannot write output: {e}");
        Failure
    })?;
    let _ = writeln!(w);
    w.flush().map_err(|_| Failure)
}

/// The avatar named on the command line, or the embedded one; its warnings are printed.
fn load_avatar(path: Option<&Path>, out: &mut dyn Write) -> Result<Avatar, Failure> {
    let Some(path) = path.filter(|p| p.as_os_str() != "default") else {
        return Ok(avatar::default_avatar::default_avatar());
    };
    let name = display_name(path);
    match avatar::load_path(path, avatar::Limits::default()) {
        Ok((a, file)) => {
            print_diagnostics(out, &name, &file.text, a.warnings.iter());
            Ok(a)
        }
        Err((diags, file)) => {
            let text = file.map(|f| f.text).unwrap_or_default();
            print_diagnostics(out, &name, &text, diags.iter());
            Err(Failure)
        }
    }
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
    warnings: Vec<String>,
}

fn avatar_command(args: &AvatarArgs) -> Result<ExitCode, Failure> {
    match &args.command {
        AvatarCommand::Info { file, json } => {
            let name = display_name(file);
            let (a, text) = if file.as_os_str() == "default" {
                (avatar::default_avatar::default_avatar(), String::new())
            } else {
                match avatar::load_path(file, avatar::Limits::default()) {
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
                for w in &a.warnings {
                    let _ = write!(out, "{}", w.render(&name, &text));
                }
            }
            Ok(ExitCode::SUCCESS)
        }
        AvatarCommand::ExportDefault { out } => {
            let text = avatar::write_x3d::to_x3d(&avatar::default_avatar::default_avatar());
            write_atomically(out, text.as_bytes())?;
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// Writes to a temporary file beside `path` and renames it into place, so an interrupted
/// or failed write leaves no half-written file.
fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), Failure> {
    render::write::atomically(path, |f| f.write_all(bytes)).map_err(|e| {
        eprintln!("{}: error: cannot write: {e}", display_name(path));
        Failure
    })
}

enum OutKind {
    Png,
    Gif,
    Video,
    Folder,
}

fn render_command(args: &RenderArgs) -> Result<ExitCode, Failure> {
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
    let (_loaded, _action, avatar, tl) = compile_script(&args.script)?;
    let (w, h) = args.size;
    let aspect = w as f32 / h as f32;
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
    let times: Vec<f32> = match out_kind {
        Some(OutKind::Png) => vec![args
            .at
            .unwrap_or(tl.duration() * 0.5)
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
                .and_then(|frames| render::write::png(path, &frames[0])),
            _ => {
                let target = match kind {
                    OutKind::Gif => render::stream::Target::Gif {
                        path,
                        fps: args.fps,
                        speed: 10,
                    },
                    OutKind::Video => render::stream::Target::Video {
                        path,
                        fps: args.fps,
                    },
                    _ => render::stream::Target::Folder { path },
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
        let (sheet_times, sheet_frames): (Vec<f32>, Vec<render::Image>) = if !kept.is_empty() {
            kept.into_iter().map(|(i, img)| (times[i], img)).unzip()
        } else {
            // No animation was written (only the sheet, or one PNG): draw just the sheet's
            // frames — its picks of the animation, or 12 across the sign.
            let t: Vec<f32> = if sheet_picks.is_empty() {
                (0..12).map(|k| tl.duration() * k as f32 / 11.0).collect()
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
            .copied()
            .zip(sheet_frames.iter())
            .collect();
        let cols = if list.len() >= 9 { 4 } else { 3 };
        let img = render::write::contact_sheet(&list, cols);
        if let Err(e) = render::write::png(sheet, &img) {
            eprintln!("{}: error: cannot write: {e}", display_name(sheet));
            return Err(Failure);
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// Renders the frames at `times` on `threads` threads straight into `target` (bounded
/// memory, encoding on the same threads); returns the frames `keep` asks for.
fn stream_frames(
    target: render::stream::Target<'_>,
    (avatar, tl, camera): (&Avatar, &Timeline, &render::Camera),
    times: &[f32],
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
                render::Posed::default(),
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
    times: &[f32],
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

fn view_command(args: ViewArgs) -> Result<ExitCode, Failure> {
    let script = args.script;
    let mut watch = vec![script.script.clone()];
    if let Some(a) = script.avatar.clone().filter(|p| p.as_os_str() != "default") {
        watch.push(a);
    }
    let title = format!("gebaar view {}", display_name(&script.script));
    let loader: viewer::Loader = Box::new(move || {
        // The same loading as the other commands; its messages become the window's.
        let mut text = Vec::new();
        let result = (|| -> Result<(Avatar, Timeline), Failure> {
            let loaded = load(&script.script, &mut text)?;
            print_diagnostics(
                &mut text,
                &loaded.name,
                &loaded.text,
                loaded.score.warnings.iter(),
            );
            let avatar = load_avatar(script.avatar.as_deref(), &mut text)?;
            let limits = LimitTable::anatomical();
            let opts = CompileOptions {
                limits: Some(&limits),
                action: None,
            };
            match compile(&loaded.score, &avatar.skeleton, &opts) {
                Ok(tl) => {
                    print_diagnostics(&mut text, &loaded.name, &loaded.text, tl.warnings().iter());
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
                Ok(viewer::Scene {
                    avatar,
                    timeline,
                    messages: headlines,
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
