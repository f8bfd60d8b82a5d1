//! The index cache: where it lives, and its file format.
//!
//! The format is ASCII text, one record a line, fields separated by tabs, every field
//! escaped (`\\` and `\xHH` for control bytes, tabs, newlines and every byte above 0x7F),
//! ending with a checksum line, so that a file cut short or damaged anywhere is noticed
//! and treated as absent:
//!
//! ```text
//! gebaar-dictionary-index<TAB>VERSION
//! dir<TAB>canonical dictionary path
//! max-file-bytes<TAB>N
//! notations<TAB>sigml,signstep                                   the listers of this build
//! files<TAB>N
//! F<TAB>size<TAB>mtime-ns<TAB>inode<TAB>k|h<TAB>relative path     one per file (k kept, h too large)
//! N<TAB>notation<TAB>number of signs                             the file's signs follow…
//! E<TAB>gloss<TAB>action<TAB>library (`-` none, `=NAME`)         …one E line each
//! S<TAB>reason                                                   or: why the file was skipped
//! end<TAB>checksum (FNV-1a 64 of everything before this line, hex)
//! ```

use crate::scan::{self, SignName};
use std::path::{Path, PathBuf};

/// Bumped whenever the format or what a lister reports changes.  (A lister added or
/// removed changes the `notations` line, which invalidates the cache by itself.)
pub(crate) const VERSION: u32 = 1;
const MAGIC: &str = "gebaar-dictionary-index";
/// Largest cache file read.
pub(crate) const MAX_CACHE_BYTES: u64 = 512 << 20;

/// What the stat walk saw of one file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct FileStat {
    /// Relative to the dictionary root.
    pub rel: PathBuf,
    pub len: u64,
    pub mtime_ns: i128,
    pub ino: u64,
    /// Over the per-file size limit: not read.
    pub huge: bool,
}

/// What the index holds of one file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct FileIndex {
    pub stat: FileStat,
    pub result: Result<(&'static str, Vec<SignName>), String>,
}

/// FNV-1a, 64 bits: stable across builds and releases (std's hasher is not promised to be).
pub(crate) fn fnv64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// The cache folder when none is given: `$XDG_CACHE_HOME/gebaar` when that is an absolute
/// path, else `$HOME/.cache/gebaar`.
pub fn default_cache_dir() -> Option<PathBuf> {
    cache_dir_from(std::env::var_os("XDG_CACHE_HOME"), std::env::var_os("HOME"))
}

/// [`default_cache_dir`] from given values of `XDG_CACHE_HOME` and `HOME`.
pub fn cache_dir_from(
    xdg_cache_home: Option<std::ffi::OsString>,
    home: Option<std::ffi::OsString>,
) -> Option<PathBuf> {
    if let Some(x) = xdg_cache_home.map(PathBuf::from) {
        // The XDG base-directory rules: a relative path is ignored.
        if x.is_absolute() {
            return Some(x.join("gebaar"));
        }
    }
    let home = PathBuf::from(home?);
    home.is_absolute()
        .then(|| home.join(".cache").join("gebaar"))
}

/// The cache file of a dictionary in `cache_dir`.
pub(crate) fn cache_file(cache_dir: &Path, root: &Path) -> PathBuf {
    let h = fnv64(&path_bytes(root));
    cache_dir.join(format!("dictionary-{h:016x}.index"))
}

#[cfg(unix)]
pub(crate) fn path_bytes(p: &Path) -> Vec<u8> {
    use std::os::unix::ffi::OsStrExt;
    p.as_os_str().as_bytes().to_vec()
}

#[cfg(not(unix))]
pub(crate) fn path_bytes(p: &Path) -> Vec<u8> {
    p.to_string_lossy().into_owned().into_bytes()
}

#[cfg(unix)]
fn bytes_path(b: Vec<u8>) -> Option<PathBuf> {
    use std::os::unix::ffi::OsStringExt;
    Some(PathBuf::from(std::ffi::OsString::from_vec(b)))
}

#[cfg(not(unix))]
fn bytes_path(b: Vec<u8>) -> Option<PathBuf> {
    String::from_utf8(b).ok().map(PathBuf::from)
}

fn escape(out: &mut String, bytes: &[u8]) {
    for &b in bytes {
        match b {
            b'\\' => out.push_str("\\\\"),
            0x21..=0x7e | b' ' => out.push(b as char),
            _ => {
                const HEX: &[u8; 16] = b"0123456789abcdef";
                out.push('\\');
                out.push('x');
                out.push(HEX[usize::from(b >> 4)] as char);
                out.push(HEX[usize::from(b & 15)] as char);
            }
        }
    }
}

fn unescape(field: &str) -> Option<Vec<u8>> {
    let b = field.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] != b'\\' {
            out.push(b[i]);
            i += 1;
            continue;
        }
        match b.get(i + 1)? {
            b'\\' => {
                out.push(b'\\');
                i += 2;
            }
            b'x' => {
                let hex = field.get(i + 2..i + 4)?;
                out.push(u8::from_str_radix(hex, 16).ok()?);
                i += 4;
            }
            _ => return None,
        }
    }
    Some(out)
}

fn unescape_str(field: &str) -> Option<String> {
    String::from_utf8(unescape(field)?).ok()
}

/// The notations this build indexes, as the cache records them.
fn notations() -> String {
    let names: Vec<&str> = scan::INDEXERS.iter().map(|i| i.notation).collect();
    names.join(",")
}

/// The cache file's text for an index.
pub(crate) fn write_index(root: &Path, max_file_bytes: u64, files: &[FileIndex]) -> String {
    let mut s = String::with_capacity(64 + files.len() * 80);
    s.push_str(&format!("{MAGIC}\t{VERSION}\ndir\t"));
    escape(&mut s, &path_bytes(root));
    s.push_str(&format!(
        "\nmax-file-bytes\t{max_file_bytes}\nnotations\t{}\nfiles\t{}\n",
        notations(),
        files.len()
    ));
    for f in files {
        let st = &f.stat;
        s.push_str(&format!(
            "F\t{}\t{}\t{}\t{}\t",
            st.len,
            st.mtime_ns,
            st.ino,
            if st.huge { 'h' } else { 'k' }
        ));
        escape(&mut s, &path_bytes(&st.rel));
        s.push('\n');
        match &f.result {
            Ok((notation, signs)) => {
                s.push_str(&format!("N\t{notation}\t{}\n", signs.len()));
                for sign in signs {
                    s.push_str("E\t");
                    escape(&mut s, sign.gloss.as_bytes());
                    s.push('\t');
                    escape(&mut s, sign.action.as_bytes());
                    s.push('\t');
                    match &sign.library {
                        None => s.push('-'),
                        Some(l) => {
                            s.push('=');
                            escape(&mut s, l.as_bytes());
                        }
                    }
                    s.push('\n');
                }
            }
            Err(why) => {
                s.push_str("S\t");
                escape(&mut s, why.as_bytes());
                s.push('\n');
            }
        }
    }
    let sum = fnv64(s.as_bytes());
    s.push_str(&format!("end\t{sum:016x}\n"));
    s
}

/// Why a cache file was not used.
#[derive(Debug, PartialEq, Eq)]
pub(crate) enum Unusable {
    /// Written for other files, another folder, limit or format version: rebuilt quietly.
    Stale,
    /// Not a cache file of this format, or damaged.
    Corrupt(&'static str),
}

/// Reads a cache file's bytes back into the index, if it was written for `root`,
/// `max_file_bytes` and exactly the files `stats` (same order).  Never panics on any
/// input; whatever does not fit the format is [`Unusable::Corrupt`].
/// The `N` tab-separated fields of `line`, when it has exactly that many.
fn fields<const N: usize>(line: &str) -> Option<[&str; N]> {
    let mut it = line.split('\t');
    let mut out = [""; N];
    for f in &mut out {
        *f = it.next()?;
    }
    it.next().is_none().then_some(out)
}

pub(crate) fn read_index(
    bytes: &[u8],
    root: &Path,
    max_file_bytes: u64,
    stats: &[FileStat],
) -> Result<Vec<FileIndex>, Unusable> {
    use Unusable::{Corrupt, Stale};
    let text = std::str::from_utf8(bytes).map_err(|_| Corrupt("not ASCII text"))?;
    let body = text
        .strip_suffix('\n')
        .ok_or(Corrupt("cut short (no last line)"))?;
    let end = body.rfind('\n').ok_or(Corrupt("cut short"))?;
    let (content, last) = (&text[..end + 1], &body[end + 1..]);
    let mut lines = content.lines();
    let magic = lines.next().ok_or(Corrupt("empty"))?;
    let (m, v) = magic.split_once('\t').ok_or(Corrupt("no header"))?;
    if m != MAGIC {
        return Err(Corrupt("not a dictionary index"));
    }
    if v != VERSION.to_string() {
        return Err(Stale);
    }
    let sum = last
        .strip_prefix("end\t")
        .ok_or(Corrupt("cut short (no end line)"))?;
    if u64::from_str_radix(sum, 16).ok() != Some(fnv64(content.as_bytes())) {
        return Err(Corrupt("checksum does not match"));
    }
    let field = |line: Option<&str>, key: &str| -> Result<String, Unusable> {
        let line = line.ok_or(Corrupt("header cut short"))?;
        let (k, v) = line.split_once('\t').ok_or(Corrupt("bad header line"))?;
        if k != key {
            return Err(Corrupt("bad header line"));
        }
        Ok(v.to_string())
    };
    let dir = field(lines.next(), "dir")?;
    if unescape(&dir).ok_or(Corrupt("bad escape"))? != path_bytes(root) {
        return Err(Stale);
    }
    if field(lines.next(), "max-file-bytes")? != max_file_bytes.to_string() {
        return Err(Stale);
    }
    if field(lines.next(), "notations")? != notations() {
        return Err(Stale);
    }
    let n: usize = field(lines.next(), "files")?
        .parse()
        .map_err(|_| Corrupt("bad file count"))?;
    if n != stats.len() {
        return Err(Stale);
    }
    let mut out: Vec<FileIndex> = Vec::with_capacity(n);
    let mut lines = lines.peekable();
    for want in stats {
        let line = lines.next().ok_or(Corrupt("fewer files than announced"))?;
        let Some([tag, len, mtime, ino, kind, rel]) = fields::<6>(line) else {
            return Err(Corrupt("bad file line"));
        };
        if tag != "F" {
            return Err(Corrupt("bad file line"));
        }
        let stat = FileStat {
            rel: bytes_path(unescape(rel).ok_or(Corrupt("bad escape"))?)
                .ok_or(Corrupt("bad path"))?,
            len: len.parse().map_err(|_| Corrupt("bad size"))?,
            mtime_ns: mtime.parse().map_err(|_| Corrupt("bad time"))?,
            ino: ino.parse().map_err(|_| Corrupt("bad inode"))?,
            huge: match kind {
                "h" => true,
                "k" => false,
                _ => return Err(Corrupt("bad file kind")),
            },
        };
        if stat != *want {
            return Err(Stale);
        }
        let line = lines.next().ok_or(Corrupt("file without its signs"))?;
        let result = if let Some(why) = line.strip_prefix("S\t") {
            Err(unescape_str(why).ok_or(Corrupt("bad escape"))?)
        } else {
            let Some(["N", notation, count]) = fields::<3>(line) else {
                return Err(Corrupt("bad signs line"));
            };
            let notation = scan::indexer(notation)
                .ok_or(Corrupt("unknown notation"))?
                .notation;
            let count: usize = count.parse().map_err(|_| Corrupt("bad sign count"))?;
            // Bounded by the file's length: every sign takes a line.
            let mut signs = Vec::with_capacity(count.min(bytes.len() / 4));
            for _ in 0..count {
                let line = lines.next().ok_or(Corrupt("fewer signs than announced"))?;
                let Some(["E", gloss, action, library]) = fields::<4>(line) else {
                    return Err(Corrupt("bad sign line"));
                };
                let library = match library.as_bytes().first() {
                    Some(b'-') if library.len() == 1 => None,
                    Some(b'=') => Some(unescape_str(&library[1..]).ok_or(Corrupt("bad escape"))?),
                    _ => return Err(Corrupt("bad library field")),
                };
                signs.push(SignName {
                    gloss: unescape_str(gloss).ok_or(Corrupt("bad escape"))?,
                    action: unescape_str(action).ok_or(Corrupt("bad escape"))?,
                    library,
                });
            }
            Ok((notation, signs))
        };
        out.push(FileIndex { stat, result });
    }
    if lines.next().is_some() {
        return Err(Corrupt("more lines than announced"));
    }
    Ok(out)
}

/// Writes `text` to `path` atomically: a temporary file in the same folder, then a rename.
pub(crate) fn write_atomic(path: &Path, text: &str) -> std::io::Result<()> {
    use std::io::Write;
    static COUNTER: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let dir = path.parent().unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir)?;
    let n = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.subsec_nanos());
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.{}.{n}.{nanos}.tmp", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(text.as_bytes())?;
        f.flush()?;
        drop(f);
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> (PathBuf, Vec<FileIndex>) {
        let root = PathBuf::from("/d/wörter");
        let files = vec![
            FileIndex {
                stat: FileStat {
                    rel: "a/HUIS.sigml".into(),
                    len: 10,
                    mtime_ns: -5,
                    ino: 7,
                    huge: false,
                },
                result: Ok((
                    "sigml",
                    vec![SignName {
                        gloss: "HU\tIS é\\".into(),
                        action: "HU\tIS é\\".into(),
                        library: None,
                    }],
                )),
            },
            FileIndex {
                stat: FileStat {
                    rel: "zin.signstep.xml".into(),
                    len: 99,
                    mtime_ns: 1_700_000_000_123_456_789,
                    ino: 8,
                    huge: false,
                },
                result: Ok((
                    "signstep",
                    vec![SignName {
                        gloss: "GAAN".into(),
                        action: "GAAN".into(),
                        library: Some("lib\n1".into()),
                    }],
                )),
            },
            FileIndex {
                stat: FileStat {
                    rel: "big.sigml".into(),
                    len: 1 << 40,
                    mtime_ns: 0,
                    ino: 9,
                    huge: true,
                },
                result: Err("too large".into()),
            },
        ];
        (root, files)
    }

    #[test]
    fn an_index_reads_back_as_written() {
        let (root, files) = sample();
        let text = write_index(&root, 100, &files);
        assert!(text.is_ascii());
        let stats: Vec<FileStat> = files.iter().map(|f| f.stat.clone()).collect();
        assert_eq!(
            read_index(text.as_bytes(), &root, 100, &stats).unwrap(),
            files
        );
        assert_eq!(
            read_index(text.as_bytes(), &root, 101, &stats).unwrap_err(),
            Unusable::Stale
        );
        assert_eq!(
            read_index(text.as_bytes(), Path::new("/other"), 100, &stats).unwrap_err(),
            Unusable::Stale
        );
        let mut touched = stats.clone();
        touched[1].mtime_ns += 1;
        assert_eq!(
            read_index(text.as_bytes(), &root, 100, &touched).unwrap_err(),
            Unusable::Stale
        );
        assert_eq!(
            read_index(text.as_bytes(), &root, 100, &stats[..2]).unwrap_err(),
            Unusable::Stale
        );
    }

    /// Every truncation and every single-byte change is refused, never a panic.
    #[test]
    fn damaged_files_are_refused() {
        let (root, files) = sample();
        let text = write_index(&root, 100, &files);
        let stats: Vec<FileStat> = files.iter().map(|f| f.stat.clone()).collect();
        let b = text.as_bytes();
        for cut in 0..b.len() {
            assert!(
                read_index(&b[..cut], &root, 100, &stats).is_err(),
                "cut {cut}"
            );
        }
        for i in 0..b.len() {
            for x in [0u8, b'\t', b'\n', b'\\', 0xff, b'9'] {
                let mut d = b.to_vec();
                if d[i] == x {
                    continue;
                }
                d[i] = x;
                assert!(
                    read_index(&d, &root, 100, &stats).is_err(),
                    "byte {i} = {x}"
                );
            }
        }
    }

    #[test]
    fn the_cache_folder_follows_xdg() {
        let d =
            |x: Option<&str>, h: Option<&str>| cache_dir_from(x.map(Into::into), h.map(Into::into));
        assert_eq!(d(Some("/x"), Some("/h")), Some(PathBuf::from("/x/gebaar")));
        assert_eq!(
            d(Some("rel"), Some("/h")),
            Some(PathBuf::from("/h/.cache/gebaar"))
        );
        assert_eq!(d(None, Some("/h")), Some(PathBuf::from("/h/.cache/gebaar")));
        assert_eq!(d(Some(""), None), None);
        assert_eq!(d(None, Some("")), None);
    }
}
