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

/// Where the signs come from: a script file, or a HamNoSys string.
#[derive(Args, Clone)]
pub(crate) struct SourceArgs {
    /// The script: SignSTEP (.signstep.xml), SiGML (.sigml: gestural or HamNoSys-token
    /// form), HamNoSys text (.hns), or gzip-compressed; `-` for standard input.
    #[arg(required_unless_present_any = ["hamnosys", "gloss", "gloss_file"])]
    pub(crate) script: Option<PathBuf>,
    /// Play this HamNoSys string instead of a script: HamNoSys font code points
    /// (U+E000–U+E0F1, as pasted from a dictionary) or ASCII symbol names separated by
    /// spaces or commas (`hamflathand hamextfingeru hampalml hamchest hamtouch`; the `ham`
    /// prefix may be left out).  Several signs: one per line, `GLOSS<TAB>STRING`.
    #[arg(long, value_name = "STRING", conflicts_with = "script")]
    pub(crate) hamnosys: Option<String>,
    /// Play a sentence: glosses separated by spaces (`"HUIS BOOM GAAN@GAAN"`; quotes for
    /// a gloss that contains a space; GLOSS@STEM picks one of several files with that
    /// gloss), each looked up in --dictionary by its gloss (case-insensitive) or its
    /// file's stem.  The hands go from sign to sign without returning to rest; a gloss
    /// the dictionary lacks is fingerspelled (A–Z).  `timeline --json` lists the signs.
    #[arg(long, value_name = "GLOSSES", conflicts_with_all = ["script", "hamnosys"])]
    pub(crate) gloss: Option<String>,
    /// Like --gloss, the glosses read from a file, one a line (`#` comments).
    #[arg(long, value_name = "FILE", conflicts_with_all = ["script", "hamnosys", "gloss"])]
    pub(crate) gloss_file: Option<PathBuf>,
    /// The folder of sign files (any notation) --gloss looks glosses up in; its index is
    /// cached under $XDG_CACHE_HOME/gebaar (never inside the folder).
    #[arg(long, value_name = "DIR")]
    pub(crate) dictionary: Option<PathBuf>,
    /// With --gloss: a gloss the dictionary lacks is an error, not fingerspelled.
    #[arg(long)]
    pub(crate) no_fingerspell: bool,
}

impl SourceArgs {
    /// The file standard input could be (the script or the gloss file).
    pub(crate) fn path(&self) -> Option<&Path> {
        self.script.as_deref().or(self.gloss_file.as_deref())
    }

    /// How the source is named in messages and titles.
    pub(crate) fn display(&self) -> String {
        if let Some(p) = &self.script {
            return display_name(p);
        }
        if self.hamnosys.is_some() {
            return HAMNOSYS_NAME.to_string();
        }
        match &self.gloss_file {
            Some(p) => display_name(p),
            None => "--gloss".to_string(),
        }
    }
}

/// The name messages give a `--hamnosys` string.
pub(crate) const HAMNOSYS_NAME: &str = "--hamnosys";

/// Reads and parses the signs of a source.
pub(crate) fn load_source(src: &SourceArgs, out: &mut dyn Write) -> Result<Loaded, Failure> {
    if let Some(path) = &src.script {
        return load(path, out);
    }
    if src.gloss.is_some() || src.gloss_file.is_some() {
        let read = crate::sentence::read(
            &crate::sentence::SentenceSource {
                gloss: src.gloss.as_deref(),
                gloss_file: src.gloss_file.as_deref(),
                dictionary: src.dictionary.as_deref(),
                fingerspell: !src.no_fingerspell,
            },
            out,
        )?;
        let (score, _) = notation::sentence::compose(&read.parts, None, &read.name);
        return Ok(Loaded {
            name: read.name,
            text: read.text,
            score,
            sentence: Some(read.parts),
            signs: None,
            glosses: read.glosses,
            read_warnings: read.warnings,
        });
    }
    let text = src.hamnosys.clone().unwrap_or_default();
    let name = HAMNOSYS_NAME.to_string();
    if text.trim().is_empty() {
        let d = Diagnostic::error(None, "the HamNoSys string is empty; expected HamNoSys symbols (e.g. `hamflathand hamextfingeru hampalml hamchest`)");
        print_diagnostics(out, &name, &text, [&d]);
        return Err(Failure);
    }
    let parsed = notation::hamnosys::HamNoSys.parse(&name, &text);
    loaded(name, text, parsed, out)
}

/// A script parsed from `text` as a [`Loaded`] of one file, or its errors printed.
fn loaded(
    name: String,
    text: String,
    parsed: Result<Score, notation::Diagnostics>,
    out: &mut dyn Write,
) -> Result<Loaded, Failure> {
    match parsed {
        Ok(score) => Ok(Loaded {
            name,
            text,
            score,
            sentence: None,
            signs: None,
            glosses: Vec::new(),
            read_warnings: 0,
        }),
        Err(diags) => {
            print_diagnostics(out, &name, &text, diags.iter());
            Err(Failure)
        }
    }
}

#[derive(Args)]
pub(crate) struct ScriptArgs {
    #[command(flatten)]
    pub(crate) source: SourceArgs,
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
    /// For a sentence: its parts (the start action plays them with co-articulation).
    pub(crate) sentence: Option<Vec<notation::sentence::Part>>,
    /// For a compiled sentence: where each sign plays.
    pub(crate) signs: Option<Vec<notation::sentence::Timing>>,
    /// For a sentence: the glosses as written, by word.
    pub(crate) glosses: Vec<String>,
    /// Warnings already printed while reading that `score.warnings` does not hold (a
    /// sentence's sign files' own), for the counts in summaries.
    pub(crate) read_warnings: usize,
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
            "the file is UTF-16; scripts are read as UTF-8 (save the file as UTF-8)",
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
                format!("the file is not valid UTF-8 (byte {valid}); scripts must be UTF-8"),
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
    let parsed = parser.parse_with(&name, &text, &mut includes);
    loaded(name, text, parsed, out)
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
    one_stdin(&[args.source.path(), args.avatar.as_deref()])?;
    let stderr = std::io::stderr();
    let mut err = stderr.lock();
    let loaded = load_source(&args.source, &mut err)?;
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
    let mut loaded = loaded;
    match compile_loaded(&mut loaded, &avatar, &limits, action, &mut body) {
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
/// Compiles an action of a loaded input; a sentence's start action is composed with
/// co-articulation on the avatar's body (its sign timings are kept in `loaded.signs`).
pub(crate) fn compile_loaded(
    loaded: &mut Loaded,
    avatar: &Avatar,
    limits: &LimitTable,
    action: (usize, usize),
    body: &mut Option<Body>,
) -> Result<Timeline, Diagnostics> {
    let Some(parts) = loaded
        .sentence
        .as_ref()
        .filter(|_| action == loaded.score.start)
    else {
        return compile_for(&loaded.score, avatar, limits, action, body);
    };
    if body.is_none() {
        *body = Some(avatar::body::body(avatar));
    }
    let opts = CompileOptions {
        limits: Some(limits),
        action: None,
        body: body.as_ref(),
    };
    let s = animator::sentence::compile_sentence(parts, &loaded.name, &avatar.skeleton, &opts)?;
    loaded.score = s.score;
    loaded.signs = Some(s.timings);
    Ok(s.timeline)
}

pub(crate) fn compile_for(
    score: &Score,
    avatar: &Avatar,
    limits: &LimitTable,
    action: (usize, usize),
    body: &mut Option<Body>,
) -> Result<Timeline, Diagnostics> {
    if needs_body(score, action) && body.is_none() {
        *body = Some(avatar::body::body(avatar));
    }
    compile_with(score, avatar, limits, action, body.as_ref())
}

/// Whether an action has goals (SiGML targets), which the realiser resolves on the
/// avatar's body.
pub(crate) fn needs_body(score: &Score, (li, ai): (usize, usize)) -> bool {
    score
        .libraries
        .get(li)
        .and_then(|l| l.actions.get(ai))
        .is_some_and(|a| a.body.has_goals())
}

/// Compiles one action against the avatar with the body already made (when it needs one).
pub(crate) fn compile_with(
    score: &Score,
    avatar: &Avatar,
    limits: &LimitTable,
    action: (usize, usize),
    body: Option<&Body>,
) -> Result<Timeline, Diagnostics> {
    let opts = CompileOptions {
        limits: Some(limits),
        action: Some(action),
        body,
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
