//! The `gebaar` command: wires notation parsers, the animator, avatars, renderers and
//! exporters together.  No animation logic lives here: each subcommand is a module of
//! [`commands`] with its arguments and its `run`; [`input`] holds what they share.

mod args;
mod commands;
mod input;
mod sentence;

use clap::{Parser, Subcommand};
use commands::*;
use input::Failure;
use std::process::ExitCode;
#[derive(Parser)]
#[command(
    name = "gebaar",
    version,
    about = "Gebaar: a generic signing-avatar animator (sign-language notation in, H-Anim animation out)",
    long_about = "Gebaar turns sign-language notation (SignSTEP joint scripts, gestural and HamNoSys SiGML, HamNoSys text, glossed sentences) into animation of any H-Anim humanoid (VRML97, X3D, glTF/VRM avatars, or the embedded signer).\n\n\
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
    Check(check::CheckArgs),
    /// Inspect and export avatars.
    Avatar(avatar::AvatarArgs),
    /// Render the animation to an image, a folder of PNGs, a GIF, or a video.
    ///
    /// OUT by its ending: `.png` one frame (at --at, default the middle of the animation);
    /// `.gif` an animated, looping GIF; `.mp4` or `.webm` a video through ffmpeg (a clear
    /// error when ffmpeg is not installed); a name ending in `/` or an existing folder, one
    /// numbered PNG per frame.  `--contact-sheet SHEET.png` also writes a grid of frames
    /// with time stamps.  Frames render in parallel; progress shows on a terminal.
    Render(render::RenderArgs),
    /// Open a window that plays the animation.
    ///
    /// Mouse: left-drag orbits, right- or middle-drag pans, the wheel zooms.  Keys: Space
    /// play/pause, Left/Right step 0.1 s, Home to the start, L loop, + and - speed
    /// (0.25x to 2x), 1-7 camera presets (signing, signing-3q, front, left, right, three-quarter, top), R reload,
    /// W show/hide warnings, Q or Esc quit.  The script and the avatar reload when their
    /// files change; while the last reload failed its error is written in a red panel at
    /// the top (the last good animation keeps playing), and warnings (joint limits,
    /// missing joints) in an amber panel at the bottom; both also show in the title.
    View(view::ViewArgs),
    /// Print the schedule: when each action starts and ends.
    ///
    /// JSON (--json): {"duration": s, "action": name, "actions": [{"joint": name|null,
    /// "kind": "turn"|"trans"|"hold"|"reach"|"handshape"|"orient"|"path"|"constellation",
    /// "hand": "right"|"left" (goals only), "start": s, "end": s, "line": n}, ...]}, joints
    /// by canonical H-Anim 2.0 name, sorted by start then line.  "joint" is null for a
    /// whole-body hold and for goals (where and how a hand goes, as SiGML writes signs);
    /// the joint turns a goal resolves to on the avatar are listed as ordinary "turn"
    /// actions with the goal's line.  For a sentence (--gloss) also "signs": [{"gloss":
    /// as written, "start": s, "end": s, "letters": [{"letter", "start", "end"}] (a
    /// fingerspelled gloss only)}], from the start of each sign's approach to the end of
    /// its last hold.
    Timeline(input::ScriptArgs),
    /// Print sampled local joint rotations and translations.
    ///
    /// JSON (--json): {"fps": N, "duration": s, "frames": [{"t": s, "joints": {name:
    /// {"rotation": [x, y, z, w], "translation": [x, y, z]}}}, ...]}, listing every joint
    /// the script moves (every joint of the avatar with --all-joints).  Rotations are unit quaternions in the parent joint's axes,
    /// relative to the neutral pose; translations are metres from the neutral place.
    /// Frame i is at i/fps seconds, up to the first frame at or after the end.
    Poses(poses::PosesArgs),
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
    Export(export::ExportArgs),
    /// Report which signs of files or folders can be realised on an avatar.
    ///
    /// For each sign: ok, or the features that stop it with line:col; then the totals and
    /// a table of features by the number of signs they stop.  JSON (--json): {"total": n,
    /// "ok": n, "signs": [{"file", "gloss", "ok", "errors": [{"line", "col", "feature",
    /// "message"}]}], "features": [{"feature", "signs"}]}.  Exit 0 when every sign is ok,
    /// 1 otherwise.
    Coverage(coverage::CoverageArgs),
    /// Convert signs between gestural SiGML, H-SiGML and HamNoSys text.
    ///
    /// IN is read by its content: SiGML (gestural <hamgestural_sign> or H-SiGML <hns_sign>
    /// signs) or HamNoSys text (.hns: one sign a line, GLOSS<TAB>symbols).  The form
    /// written is --to FORM, else OUT's ending: `.hns` HamNoSys text; a `.sigml` OUT and
    /// `-o -` (standard output) need --to.  The forms: gestural, hns-sigml, hamnosys (code
    /// points of the HamNoSys font), hamnosys-ascii (symbol names).
    ///
    /// The gestural form is written exactly.  HamNoSys says less than the gestural form:
    /// what no symbol says (numeric bends and speeds, base shifts, directions between the
    /// arrows, …) is written as the nearest value with a warning at its element, and the
    /// text form leaves out the non-manual tiers (one warning per sign).  Warnings go to
    /// standard error; exit 0 when the signs are written, 1 when the input has errors.
    ///
    /// Examples: `gebaar convert signs.sigml -o signs.hns` (HamNoSys text);
    ///
    /// `gebaar convert signs.hns -o signs.sigml --to gestural`;
    ///
    /// `gebaar convert sign.sigml -o - --to hns-sigml` (H-SiGML on standard output).
    Convert(convert::ConvertArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Check(a) => check::run(&a),
        Command::Avatar(a) => avatar::run(&a),
        Command::Render(a) => render::run(&a),
        Command::View(a) => view::run(a),
        Command::Timeline(a) => timeline::run(&a),
        Command::Poses(a) => poses::run(&a),
        Command::Export(a) => export::run(&a),
        Command::Coverage(a) => coverage::run(&a),
        Command::Convert(a) => convert::run(&a),
    };
    match result {
        Ok(code) => code,
        Err(Failure) => ExitCode::from(1),
    }
}
