//! Pluggable avatars (Fourie 2006, §3.1, §4.4): any H-Anim humanoid, from any supported file
//! format, loaded into one [`Avatar`] model that nothing downstream needs to know the format
//! of.  Loaders are picked by content (magic bytes, root element), not only by extension;
//! gzip-compressed files are recognised whatever their name.

pub mod default_avatar;
pub mod geometry;
pub mod gltf_loader;
mod model;
mod scene;
pub mod synthetic;
pub mod values;
mod vrml;
pub mod write_x3d;
mod x3d_xml;

pub use model::{Avatar, FileLimit, Format, Influences, Material, Mesh, Site, Skin, Viewpoint};
pub use scene::Limits;
pub use x3d_xml::X3dXml;

use diag::{Diagnostic, Diagnostics};
use std::io::Read;
use std::path::{Path, PathBuf};

/// What a loader gets besides the text.
#[derive(Clone, Debug)]
pub struct LoadContext<'a> {
    /// The file's name, for messages.
    pub source_name: &'a str,
    /// The humanoid's name when the file gives none.
    pub default_name: &'a str,
    /// The folder that relative URLs (Inline, EXTERNPROTO, glTF buffers) resolve against.
    pub base_dir: Option<PathBuf>,
    pub limits: Limits,
}

/// An avatar file format.
pub trait AvatarLoader: Sync {
    fn format(&self) -> Format;
    /// Whether the (decompressed) start of a file looks like this format.
    fn recognises(&self, head: &[u8]) -> bool;
    /// Loads a whole (decompressed, UTF-8) file.
    fn load(&self, text: &str, ctx: &LoadContext<'_>) -> Result<Avatar, Diagnostics>;
}

/// Every text loader of this build, in detection order.
pub fn loaders() -> &'static [&'static dyn AvatarLoader] {
    static ALL: [&dyn AvatarLoader; 3] = [&X3dXml, &vrml::VRML97, &vrml::X3D_CLASSIC];
    &ALL
}

/// Largest avatar file read (after decompression), in bytes.
pub const MAX_FILE_BYTES: u64 = 1 << 30;

/// An avatar file read into memory: decompressed and decoded.
pub struct ReadFile {
    pub text: String,
    pub gzip: bool,
}

/// Reads a file, undoing gzip (detected by magic bytes) and a UTF-8 byte-order mark;
/// Latin-1 text (some old VRML) is converted with a warning.
pub fn read_file(path: &Path, warnings: &mut Vec<Diagnostic>) -> Result<ReadFile, Diagnostic> {
    let meta = std::fs::metadata(path)
        .map_err(|e| Diagnostic::error(None, format!("cannot read: {e}")))?;
    if meta.is_dir() {
        return Err(Diagnostic::error(
            None,
            "is a directory, not an avatar file",
        ));
    }
    if meta.len() > MAX_FILE_BYTES {
        return Err(Diagnostic::error(
            None,
            format!(
                "file is {} bytes, more than the limit of {MAX_FILE_BYTES}",
                meta.len()
            ),
        ));
    }
    let raw =
        std::fs::read(path).map_err(|e| Diagnostic::error(None, format!("cannot read: {e}")))?;
    let (bytes, gzip) = if raw.starts_with(&[0x1f, 0x8b]) {
        let mut out = Vec::new();
        let mut d = flate2::read::MultiGzDecoder::new(&raw[..]).take(MAX_FILE_BYTES + 1);
        d.read_to_end(&mut out).map_err(|e| {
            Diagnostic::error(None, format!("gzip data is corrupt or truncated: {e}"))
        })?;
        if out.len() as u64 > MAX_FILE_BYTES {
            return Err(Diagnostic::error(
                None,
                format!("decompresses to more than {MAX_FILE_BYTES} bytes"),
            ));
        }
        (out, true)
    } else {
        (raw, false)
    };
    if bytes.starts_with(&[0xFF, 0xFE]) || bytes.starts_with(&[0xFE, 0xFF]) {
        return Err(Diagnostic::error(
            diag::Span::new(0, 1, 1),
            "the file is UTF-16; avatar files are read as UTF-8",
        ));
    }
    let text = match String::from_utf8(bytes) {
        Ok(mut s) => {
            if s.starts_with('\u{feff}') {
                s.drain(..3);
            }
            s
        }
        Err(e) => {
            let valid = e.utf8_error().valid_up_to();
            let prefix = std::str::from_utf8(&e.as_bytes()[..valid]).unwrap_or("");
            let span = diag::LineTracker::new(prefix).span(valid);
            warnings.push(Diagnostic::warning(
                span,
                "the file is not valid UTF-8; it is read as Latin-1 (ISO 8859-1)",
            ));
            e.into_bytes().iter().map(|&b| b as char).collect()
        }
    };
    Ok(ReadFile { text, gzip })
}

/// Loads an avatar file of any supported format.  Errors carry spans into the file's
/// (decompressed) text; `read_file` gives that text for rendering them.
pub fn load_path(
    path: &Path,
    limits: Limits,
) -> Result<(Avatar, ReadFile), (Diagnostics, Option<ReadFile>)> {
    let mut warnings = Vec::new();
    // glTF is binary (GLB) or JSON: detected from the first bytes, read as bytes.
    let mut head = [0u8; 4096];
    let head_len = std::fs::File::open(path)
        .and_then(|mut f| f.read(&mut head))
        .unwrap_or(0);
    if gltf_loader::recognises(&head[..head_len]) {
        let fail = |m: String| (Diagnostics::from(Diagnostic::error(None, m)), None);
        let meta = std::fs::metadata(path).map_err(|e| fail(format!("cannot read: {e}")))?;
        if meta.len() > MAX_FILE_BYTES {
            return Err(fail(format!(
                "file is {} bytes, more than the limit of {MAX_FILE_BYTES}",
                meta.len()
            )));
        }
        let bytes = std::fs::read(path).map_err(|e| fail(format!("cannot read: {e}")))?;
        let stem = path
            .file_name()
            .and_then(|n| n.to_str())
            .map(|n| n.split('.').next().unwrap_or(n).to_string())
            .unwrap_or_default();
        let a = gltf_loader::load(&bytes, &path.display().to_string(), &stem, path.parent())
            .map_err(|d| (d, None))?;
        return Ok((
            a,
            ReadFile {
                text: String::new(),
                gzip: false,
            },
        ));
    }
    let file = read_file(path, &mut warnings).map_err(|d| (Diagnostics::from(d), None))?;
    let name = path.display().to_string();
    let stem = path
        .file_name()
        .and_then(|n| n.to_str())
        .map(|n| n.split('.').next().unwrap_or(n).to_string())
        .unwrap_or_default();
    let ctx = LoadContext {
        source_name: &name,
        default_name: &stem,
        base_dir: path.parent().map(Path::to_path_buf),
        limits,
    };
    let head = file.text.as_bytes();
    let mut loader = loaders().iter().copied().find(|l| l.recognises(head));
    if loader.is_none() {
        // No header: fall back on the file name, and say so.
        let lower = name.to_ascii_lowercase();
        let by_ext =
            if lower.ends_with(".wrl") || lower.ends_with(".wrl.gz") || lower.ends_with(".wrz") {
                Some((&vrml::VRML97 as &dyn AvatarLoader, "VRML97"))
            } else if lower.ends_with(".x3dv")
                || lower.ends_with(".x3dvz")
                || lower.ends_with(".x3dv.gz")
            {
                Some((&vrml::X3D_CLASSIC as &dyn AvatarLoader, "X3D classic"))
            } else {
                None
            };
        if let Some((l, what)) = by_ext {
            warnings.push(Diagnostic::warning(
                diag::Span::new(0, 1, 1),
                format!("the file has no {what} header line; read as {what} because of its name"),
            ));
            loader = Some(l);
        }
    }
    let Some(loader) = loader else {
        let d = Diagnostic::error(
            None,
            "not a recognised avatar format (expected VRML97, X3D XML, X3D classic or glTF)",
        );
        return Err((d.into(), Some(file)));
    };
    match loader.load(&file.text, &ctx) {
        Ok(mut a) => {
            warnings.append(&mut a.warnings);
            a.warnings = warnings;
            Ok((a, file))
        }
        Err(mut d) => {
            d.0.extend(warnings);
            Err((d, Some(file)))
        }
    }
}

/// Loads an avatar from text already in memory (no Inline or EXTERNPROTO files are read),
/// picking the format by content.
pub fn load_str(text: &str, source_name: &str, limits: Limits) -> Result<Avatar, Diagnostics> {
    let ctx = LoadContext {
        source_name,
        default_name: "avatar",
        base_dir: None,
        limits,
    };
    let loader = loaders()
        .iter()
        .copied()
        .find(|l| l.recognises(text.as_bytes()))
        .ok_or_else(|| {
            Diagnostics::from(Diagnostic::error(None, "not a recognised avatar format"))
        })?;
    loader.load(text, &ctx)
}

/// A local file named by a URL, relative to `base_dir`; `None` for remote URLs (never
/// fetched) and missing files.
pub(crate) fn local_file(base_dir: Option<&Path>, url: &str) -> Option<PathBuf> {
    if url.contains("://") && !url.starts_with("file://") {
        return None;
    }
    let p = url.strip_prefix("file://").unwrap_or(url);
    let p = p.split('#').next().unwrap_or(p);
    let p = Path::new(p);
    let full = if p.is_absolute() {
        p.to_path_buf()
    } else {
        base_dir?.join(p)
    };
    full.is_file().then_some(full)
}

/// Reads an Inline'd file (VRML97, X3D classic or X3D XML, by content) into the scene's
/// current node, which the caller opened for it.  `Err` says why it was not (its text is a
/// warning for the caller); then nothing of the file is kept.
pub(crate) fn inline_file(
    scene: &mut scene::Scene,
    path: &Path,
    stack: &mut Vec<PathBuf>,
) -> Result<(), String> {
    let canon = path.canonicalize().unwrap_or_else(|_| path.to_path_buf());
    if stack.contains(&canon) {
        return Err("the file includes itself; not followed".into());
    }
    if stack.len() > 16 {
        return Err("Inlines nested more than 16 deep; not followed".into());
    }
    let mut warnings = Vec::new();
    let file = read_file(path, &mut warnings).map_err(|d| d.message)?;
    let name = path.display().to_string();
    let base = path.parent().map(Path::to_path_buf);
    let head = file.text.as_bytes();
    let depth = scene.depth();
    stack.push(canon);
    scene.enter_file(&name);
    let result = if X3dXml.recognises(head) {
        x3d_xml::feed(scene, &file.text, base.as_deref(), stack)
    } else if vrml::VRML97.recognises(head) || vrml::X3D_CLASSIC.recognises(head) {
        vrml::feed(scene, &file.text, &name, base, stack)
    } else {
        Err(Diagnostic::error(None, "not a VRML97 or X3D file"))
    };
    scene.leave_file();
    stack.pop();
    match result {
        Ok(()) => Ok(()),
        Err(d) => {
            scene.discard_to(depth);
            Err(match d.span {
                Some(s) => format!("{name}:{}:{}: {}", s.line, s.col, d.message),
                None => d.message,
            })
        }
    }
}
