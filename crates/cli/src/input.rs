//! What every command shares: reading scripts and avatars, printing diagnostics, writing
//! JSON and files.  Messages here name no notation.

use animator::{compile, CompileOptions, LimitTable, Timeline};
use avatar::Avatar;
use clap::Args;
use diag::{Diagnostic, Diagnostics};
use hanim::Body;
use notation::{Includes, NotationParser, Score};
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Largest script file read, in bytes.
pub(crate) const MAX_SCRIPT_BYTES: u64 = 256 << 20;

#[derive(Args)]
pub(crate) struct ScriptArgs {
    /// The script: SignSTEP (.signstep.xml) or SiGML (.sigml), or gzip-compressed; `-` for
    /// standard input.
    pub(crate) script: PathBuf,
    /// Play this named action instead of the script's start action.
    #[arg(long)]
    pub(crate) action: Option<String>,
    /// With --action: look only in this library.
    #[arg(long, requires = "action")]
    pub(crate) library: Option<String>,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub(crate) json: bool,
    /// Animate this avatar (VRML97, X3D, glTF/VRM; `-` for standard input).  Default: the
    /// embedded avatar.
    #[arg(long)]
    pub(crate) avatar: Option<PathBuf>,
}

/// The input had errors; they have been printed.
pub(crate) struct Failure;

/// A script file read and parsed, kept with its text for rendering diagnostics.
pub(crate) struct Loaded {
    pub(crate) name: String,
    pub(crate) text: String,
    pub(crate) score: Score,
}

/// How an input is named in messages (`<stdin>` for `-`).
pub(crate) fn display_name(path: &Path) -> String {
    bounded::display_name(path)
}

/// Standard input, read once through the given limit and kept: the viewer reloads its
/// inputs, and standard input cannot be read twice.
fn stdin_bytes(limit: u64) -> Result<Vec<u8>, String> {
    static STDIN: std::sync::OnceLock<Result<Vec<u8>, String>> = std::sync::OnceLock::new();
    let kept =
        STDIN.get_or_init(|| bounded::read(Path::new("-"), limit).map_err(|e| e.to_string()));
    match kept {
        Ok(b) if b.len() as u64 <= limit => Ok(b.clone()),
        Ok(_) => Err(bounded::ReadError::TooLarge { limit, size: None }.to_string()),
        Err(e) => Err(e.clone()),
    }
}

/// Reads an input's bytes through `limit`: a file, a pipe, or standard input for `-`.
/// `Err` is the message for a `FILE: error: ...` line.
pub(crate) fn read_input(path: &Path, limit: u64, what: &str) -> Result<Vec<u8>, String> {
    if bounded::is_stdin(path) {
        stdin_bytes(limit)
    } else {
        bounded::read(path, limit).map_err(|e| match e {
            bounded::ReadError::Directory => format!("is a directory, not {what}"),
            e => e.to_string(),
        })
    }
}

/// Refuses `-` for more than one input of a command: standard input is one stream.
pub(crate) fn one_stdin(paths: &[Option<&Path>]) -> Result<(), Failure> {
    let n = paths
        .iter()
        .flatten()
        .filter(|p| bounded::is_stdin(p))
        .count();
    if n > 1 {
        eprintln!(
            "error: `-` (standard input) can be given for only one input; give the others as files"
        );
        return Err(Failure);
    }
    Ok(())
}

/// Reads a script's text: through [`MAX_SCRIPT_BYTES`] (counted as read, and again after
/// gzip decompression), UTF-8 with or without a byte-order mark.
pub(crate) fn read_text(path: &Path) -> Result<String, Diagnostic> {
    let raw =
        read_input(path, MAX_SCRIPT_BYTES, "a script").map_err(|e| Diagnostic::error(None, e))?;
    let bytes = if bounded::is_gzip(&raw) {
        bounded::gunzip(&raw, MAX_SCRIPT_BYTES)
            .map_err(|e| Diagnostic::error(None, e.to_string()))?
    } else {
        raw
    };
    if bytes.starts_with(&[0xFF, 0xFE]) || bytes.starts_with(&[0xFE, 0xFF]) {
        return Err(Diagnostic::error(
            diag::Span::new(0, 1, 1),
            "the file is UTF-16; SignSTEP scripts are read as UTF-8 (save the file as UTF-8)",
        ));
    }
    if bytes.iter().all(u8::is_ascii_whitespace) {
        return Err(Diagnostic::error(
            None,
            if bytes.is_empty() {
                "the file is empty (0 bytes); expected a script"
            } else {
                "the file is empty (only white space); expected a script"
            },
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

/// Prints diagnostics for a person: identical messages grouped, at most
/// [`diag::MAX_PRINTED`] in full, the rest summarised by kind.
pub(crate) fn print_diagnostics<'a>(
    out: &mut dyn Write,
    name: &str,
    text: &str,
    diags: impl IntoIterator<Item = &'a Diagnostic>,
) {
    print_report(out, name, text, diags, &diag::Overflow::default());
}

/// [`print_diagnostics`] with diagnostics that were only counted (`more`) in the summary.
pub(crate) fn print_report<'a>(
    out: &mut dyn Write,
    name: &str,
    text: &str,
    diags: impl IntoIterator<Item = &'a Diagnostic>,
    more: &diag::Overflow,
) {
    let _ = write!(
        out,
        "{}",
        diag::render_report(name, text, diags, more, diag::MAX_PRINTED)
    );
}

pub(crate) fn load(path: &Path, out: &mut dyn Write) -> Result<Loaded, Failure> {
    let name = display_name(path);
    let text = match read_text(path) {
        Ok(t) => t,
        Err(d) => {
            print_diagnostics(out, &name, "", [&d]);
            return Err(Failure);
        }
    };
    // A compressed script is told by the name it has without `.gz`.
    let plain = path
        .to_str()
        .and_then(|p| p.strip_suffix(".gz"))
        .map_or(path, Path::new);
    let parser: &dyn NotationParser = match notation::detect(Some(plain), &text) {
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
            .with_help(
                "the root element names the notation: <signstep> for SignSTEP, <sigml> for SiGML",
            );
            print_diagnostics(out, &name, &text, [&d]);
            return Err(Failure);
        }
    };
    let mut includes = FileIncludes::new(path);
    match parser.parse_with(&name, &text, &mut includes) {
        Ok(score) => Ok(Loaded { name, text, score }),
        Err(diags) => {
            print_diagnostics(out, &name, &text, diags.iter());
            Err(Failure)
        }
    }
}

pub(crate) fn played_name(score: &Score, (li, ai): (usize, usize)) -> String {
    let lib = &score.libraries[li];
    let a = lib.actions[ai].name.as_deref().unwrap_or("(unnamed)");
    match &lib.name {
        Some(l) => format!("{l}/{a}"),
        None => a.to_string(),
    }
}

/// Loads, picks the action and compiles against the canonical LOA-4 skeleton; warnings go
/// to standard error so that standard output stays clean for JSON.
pub(crate) fn compile_script(
    args: &ScriptArgs,
) -> Result<(Loaded, (usize, usize), Avatar, Timeline), Failure> {
    one_stdin(&[Some(&args.script), args.avatar.as_deref()])?;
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
    let limits = LimitTable::anatomical();
    let mut body = None;
    match compile_for(score, &avatar, &limits, action, &mut body) {
        Ok(tl) => {
            print_report(
                &mut err,
                &loaded.name,
                &loaded.text,
                tl.warnings(),
                tl.more_warnings(),
            );
            Ok((loaded, action, avatar, tl))
        }
        Err(errs) => {
            print_diagnostics(&mut err, &loaded.name, &loaded.text, errs.iter());
            Err(Failure)
        }
    }
}

/// A time for JSON output: the f64 clock rounded to the nanosecond, so that sums of written
/// values print as written (`2.45`, not `2.4499999999999997`).
pub(crate) fn seconds_json(t: f64) -> f64 {
    if t.is_finite() {
        (t * 1e9).round() / 1e9
    } else {
        t
    }
}

pub(crate) fn write_json(out: &mut dyn Write, value: &impl Serialize) -> Result<(), Failure> {
    let mut w = std::io::BufWriter::new(out);
    serde_json::to_writer(&mut w, value).map_err(|e| {
        eprintln!("error: cannot write output: {e}");
        Failure
    })?;
    let _ = writeln!(w);
    w.flush().map_err(|_| Failure)
}

/// The avatar named on the command line, or the embedded one; its warnings are printed.
pub(crate) fn load_avatar(path: Option<&Path>, out: &mut dyn Write) -> Result<Avatar, Failure> {
    let Some(path) = path.filter(|p| p.as_os_str() != "default") else {
        return Ok(avatar::default_avatar::default_avatar());
    };
    let name = display_name(path);
    let loaded = read_avatar(path);
    match loaded {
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

/// Loads an avatar file, or standard input for `-` (its relative URLs resolve against the
/// current folder).
pub(crate) fn read_avatar(
    path: &Path,
) -> Result<(Avatar, avatar::ReadFile), (diag::Diagnostics, Option<avatar::ReadFile>)> {
    if !bounded::is_stdin(path) {
        return avatar::load_path(path, avatar::Limits::default());
    }
    let raw = read_input(path, avatar::MAX_FILE_BYTES, "an avatar file")
        .map_err(|e| (Diagnostic::error(None, e).into(), None))?;
    avatar::load_bytes(
        raw,
        &display_name(path),
        "avatar",
        Some(PathBuf::from(".")),
        avatar::Limits::default(),
    )
}

/// Writes to a temporary file beside `path` and renames it into place, so an interrupted
/// or failed write leaves no half-written file.
pub(crate) fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), Failure> {
    render::write::atomically(path, |f| f.write_all(bytes)).map_err(|e| {
        eprintln!("{}: error: cannot write: {e}", display_name(path));
        Failure
    })
}

/// Compiles one action of a score on an avatar, building the avatar's body (sites,
/// measures) the first time a score with goals needs it.
pub(crate) fn compile_for(
    score: &Score,
    avatar: &Avatar,
    limits: &LimitTable,
    action: (usize, usize),
    body: &mut Option<Body>,
) -> Result<Timeline, Diagnostics> {
    let needs_body = score
        .libraries
        .get(action.0)
        .and_then(|l| l.actions.get(action.1))
        .is_some_and(|a| a.body.has_goals());
    if needs_body && body.is_none() {
        *body = Some(avatar::body::body(avatar));
    }
    let opts = CompileOptions {
        limits: Some(limits),
        action: Some(action),
        body: body.as_ref(),
    };
    compile(score, &avatar.skeleton, &opts)
}

/// Most files one script may include (with their includes).
const MAX_INCLUDES: usize = 1000;

/// Reads files a script includes: local paths relative to the including file, never
/// absolute paths or URLs, each read with the script size limit.
pub(crate) struct FileIncludes {
    dir: PathBuf,
    count: usize,
}

impl FileIncludes {
    pub(crate) fn new(script: &Path) -> Self {
        FileIncludes {
            dir: script.parent().map(Path::to_path_buf).unwrap_or_default(),
            count: 0,
        }
    }
}

impl Includes for FileIncludes {
    fn read(&mut self, from: &str, reference: &str) -> Result<(String, String), String> {
        if reference.contains("://") || reference.starts_with("//") {
            return Err("only local files are included; URLs are never fetched".into());
        }
        let r = Path::new(reference);
        if r.is_absolute() {
            return Err("an included file is named relative to the file that includes it, not by an absolute path".into());
        }
        self.count += 1;
        if self.count > MAX_INCLUDES {
            return Err(format!("more than {MAX_INCLUDES} included files"));
        }
        let base = Path::new(from)
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .map(Path::to_path_buf)
            .unwrap_or_else(|| self.dir.clone());
        let mut path = base.join(r);
        if bounded::is_stdin(&path) {
            path = Path::new(".").join(r); // a file named `-`, not standard input
        }
        let text = read_text(&path).map_err(|d| format!("{}: {}", path.display(), d.message))?;
        Ok((display_name(&path), text))
    }
}
