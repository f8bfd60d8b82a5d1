//! Pluggable avatars (Fourie 2006, §3.1, §4.4): any H-Anim humanoid, from any supported file
//! format, loaded into one [`Avatar`] model that nothing downstream needs to know the format
//! of.  Loaders are picked by content (magic bytes, root element), not only by extension;
//! gzip-compressed files are recognised whatever their name.

pub mod body;
pub mod default_avatar;
pub mod figure;
pub mod geometry;
mod gltf_check;
pub mod gltf_loader;
mod model;
mod prefetch;
pub mod proportions;
pub mod rest_pose;
mod scene;
pub mod synthetic;
pub mod texture;
pub mod values;
mod vrml;
pub mod write_x3d;
mod x3d_xml;

pub use model::{
    Avatar, FileLimit, Format, Influences, Material, Mesh, RestPose, Site, Skin, Skinning, Texture,
    Viewpoint,
};
pub use scene::Limits;
pub use x3d_xml::X3dXml;

use diag::{Diagnostic, Diagnostics};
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
    fn load(&self, text: &str, ctx: &LoadContext<'_>) -> Result<Avatar, Diagnostics> {
        self.load_shared(std::sync::Arc::new(text.to_owned()), ctx)
    }
    /// [`AvatarLoader::load`] of a text the loader may keep a share of while it loads
    /// (field values are slices of it): the file's text is not copied.
    fn load_shared(
        &self,
        text: std::sync::Arc<String>,
        ctx: &LoadContext<'_>,
    ) -> Result<Avatar, Diagnostics>;
}

/// Every text loader of this build, in detection order.
pub fn loaders() -> &'static [&'static dyn AvatarLoader] {
    static ALL: [&dyn AvatarLoader; 3] = [&X3dXml, &vrml::VRML97, &vrml::X3D_CLASSIC];
    &ALL
}

/// Largest avatar file read (after decompression), in bytes.  The same limit applies to
/// each file an avatar names (Inline, EXTERNPROTO, glTF buffers) and is counted as the
/// bytes are read and decompressed (see the `bounded` crate), whatever the file system says.
pub const MAX_FILE_BYTES: u64 = 1 << 30;

/// An avatar file read into memory: decompressed and decoded.
pub struct ReadFile {
    pub text: String,
    pub gzip: bool,
}

/// Reads a file's bytes (standard input for `-`) through [`MAX_FILE_BYTES`]; devices are
/// refused, FIFOs and pipes read through the limit.
pub fn read_bytes(path: &Path) -> Result<Vec<u8>, Diagnostic> {
    bounded::read(path, MAX_FILE_BYTES).map_err(|e| match e {
        bounded::ReadError::Directory => {
            Diagnostic::error(None, "is a directory, not an avatar file")
        }
        e => Diagnostic::error(None, e.to_string()),
    })
}

/// Undoes gzip compression (detected by its magic bytes) through [`MAX_FILE_BYTES`].
pub fn gunzip_if_compressed(raw: Vec<u8>) -> Result<(Vec<u8>, bool), Diagnostic> {
    if bounded::is_gzip(&raw) {
        let out = bounded::gunzip(&raw, MAX_FILE_BYTES)
            .map_err(|e| Diagnostic::error(None, e.to_string()))?;
        Ok((out, true))
    } else {
        Ok((raw, false))
    }
}

/// The encoding an XML declaration at the start of `bytes` names, lower-cased.
fn declared_xml_encoding(bytes: &[u8]) -> Option<String> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let head = bytes.strip_prefix(b"<?xml")?;
    let end = memchr::memmem::find(&head[..head.len().min(512)], b"?>")?;
    let decl = std::str::from_utf8(&head[..end]).ok()?;
    let at = decl.find("encoding")?;
    let rest = decl[at + "encoding".len()..]
        .trim_start()
        .strip_prefix('=')?
        .trim_start();
    let quote = rest.chars().next().filter(|c| *c == '"' || *c == '\'')?;
    let value = rest[1..].split(quote).next()?;
    Some(value.trim().to_ascii_lowercase())
}

/// Windows-1252's characters for bytes 0x80..=0x9F (the rest are Latin-1's).
const CP1252_80: [char; 32] = [
    '\u{20AC}', '\u{81}', '\u{201A}', '\u{192}', '\u{201E}', '\u{2026}', '\u{2020}', '\u{2021}',
    '\u{2C6}', '\u{2030}', '\u{160}', '\u{2039}', '\u{152}', '\u{8D}', '\u{17D}', '\u{8F}',
    '\u{90}', '\u{2018}', '\u{2019}', '\u{201C}', '\u{201D}', '\u{2022}', '\u{2013}', '\u{2014}',
    '\u{2DC}', '\u{2122}', '\u{161}', '\u{203A}', '\u{153}', '\u{9D}', '\u{17E}', '\u{178}',
];

/// Decodes a (decompressed) file: UTF-8 with or without a byte-order mark; Latin-1 or
/// Windows-1252 when an XML declaration says so (silently); other text that is not UTF-8
/// as Latin-1, with a warning.  UTF-16 and empty files are errors.
pub fn decode_text(
    bytes: Vec<u8>,
    gzip: bool,
    warnings: &mut Vec<Diagnostic>,
) -> Result<ReadFile, Diagnostic> {
    if bytes.starts_with(&[0xFF, 0xFE]) || bytes.starts_with(&[0xFE, 0xFF]) {
        return Err(Diagnostic::error(
            diag::Span::new(0, 1, 1),
            "the file is UTF-16; avatar files are read as UTF-8",
        ));
    }
    if bytes.iter().all(u8::is_ascii_whitespace) {
        let what = if bytes.is_empty() {
            "the file is empty (0 bytes)"
        } else {
            "the file is empty (only white space)"
        };
        return Err(Diagnostic::error(
            None,
            format!("{what}; expected an avatar (VRML97, X3D or glTF)"),
        ));
    }
    let declared = declared_xml_encoding(&bytes);
    let text = match declared.as_deref() {
        Some("iso-8859-1" | "iso8859-1" | "iso_8859-1" | "latin1" | "latin-1" | "l1") => {
            bytes.iter().map(|&b| b as char).collect()
        }
        Some("windows-1252" | "cp1252") => bytes
            .iter()
            .map(|&b| match b {
                0x80..=0x9F => CP1252_80[(b - 0x80) as usize],
                _ => b as char,
            })
            .collect(),
        _ => match String::from_utf8(bytes) {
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
        },
    };
    Ok(ReadFile { text, gzip })
}

/// Reads a file through the limits, undoing gzip (detected by magic bytes) and a UTF-8
/// byte-order mark; see [`decode_text`] for other encodings.
pub fn read_file(path: &Path, warnings: &mut Vec<Diagnostic>) -> Result<ReadFile, Diagnostic> {
    let (bytes, gzip) = gunzip_if_compressed(read_bytes(path)?)?;
    decode_text(bytes, gzip, warnings)
}

/// Loads an avatar file of any supported format (standard input for `-`, whose relative
/// URLs resolve against the current folder).  Errors carry spans into the file's
/// (decompressed) text; `read_file` gives that text for rendering them.
pub fn load_path(
    path: &Path,
    limits: Limits,
) -> Result<(Avatar, ReadFile), (Diagnostics, Option<ReadFile>)> {
    let raw = read_bytes(path).map_err(|d| (Diagnostics::from(d), None))?;
    let name = bounded::display_name(path);
    let stem = path
        .file_name()
        .and_then(|n| n.to_str())
        .filter(|_| !bounded::is_stdin(path))
        .map(|n| n.split('.').next().unwrap_or(n).to_string())
        .unwrap_or_else(|| "avatar".to_string());
    let base_dir = if bounded::is_stdin(path) {
        Some(PathBuf::from("."))
    } else {
        path.parent().map(Path::to_path_buf)
    };
    load_bytes(raw, &name, &stem, base_dir, limits)
}

/// Loads an avatar from a file's bytes already read (compressed or not, any format).
/// `name` is used in messages and to pick a classic encoding for a file without its header
/// line; `default_name` names a humanoid that has no name; relative URLs resolve against
/// `base_dir`.
pub fn load_bytes(
    raw: Vec<u8>,
    name: &str,
    default_name: &str,
    base_dir: Option<PathBuf>,
    limits: Limits,
) -> Result<(Avatar, ReadFile), (Diagnostics, Option<ReadFile>)> {
    let mut warnings = Vec::new();
    let (bytes, gzip) = gunzip_if_compressed(raw).map_err(|d| (Diagnostics::from(d), None))?;
    // glTF is binary (GLB) or JSON: detected from the first bytes, read as bytes.
    if gltf_loader::recognises(&bytes[..bytes.len().min(4096)]) {
        let mut a = gltf_loader::load(&bytes, name, default_name, base_dir.as_deref())
            .map_err(|d| (d, None))?;
        note_no_geometry(&mut a);
        rest_pose::normalise(&mut a);
        return Ok((
            a,
            ReadFile {
                text: String::new(),
                gzip,
            },
        ));
    }
    let file = decode_text(bytes, gzip, &mut warnings).map_err(|d| (Diagnostics::from(d), None))?;
    let ctx = LoadContext {
        source_name: name,
        default_name,
        base_dir,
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
    // The text is lent to the loader and taken back (the scene holding shares of it is
    // gone when the loader returns): a 57 MB avatar is not copied once more.
    let ReadFile { text, gzip } = file;
    let shared = std::sync::Arc::new(text);
    let loaded = loader.load_shared(shared.clone(), &ctx);
    let file = ReadFile {
        text: std::sync::Arc::try_unwrap(shared).unwrap_or_else(|rc| (*rc).clone()),
        gzip,
    };
    match loaded {
        Ok(mut a) => {
            rest_pose::normalise(&mut a);
            warnings.append(&mut a.warnings);
            a.warnings = warnings;
            note_no_geometry(&mut a);
            Ok((a, file))
        }
        Err(mut d) => {
            d.0.extend(warnings);
            Err((d, Some(file)))
        }
    }
}

/// Says when an avatar has nothing to draw (only joints and sites).
fn note_no_geometry(a: &mut Avatar) {
    if figure::has_no_geometry(a) {
        a.warnings.push(Diagnostic::warning(
            None,
            format!(
                "the file has no geometry, only a skeleton ({} joint{}, {} site{}); renderings draw the skeleton as joints and bones",
                a.skeleton.len(),
                if a.skeleton.len() == 1 { "" } else { "s" },
                a.sites.len(),
                if a.sites.len() == 1 { "" } else { "s" },
            ),
        ));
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
    let mut a = loader.load(text, &ctx)?;
    note_no_geometry(&mut a);
    rest_pose::normalise(&mut a);
    Ok(a)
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
        x3d_xml::feed(
            scene,
            std::sync::Arc::new(file.text),
            base.as_deref(),
            stack,
        )
    } else if vrml::VRML97.recognises(head) || vrml::X3D_CLASSIC.recognises(head) {
        vrml::feed(scene, std::sync::Arc::new(file.text), &name, base, stack)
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
