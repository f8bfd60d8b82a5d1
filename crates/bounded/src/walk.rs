//! Directory trees walked within limits, in a deterministic order.

use crate::human_bytes;
use std::fmt;
use std::fs;
use std::io;
use std::path::{Path, PathBuf};

/// Limits of one [`walk`] (all roots together).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct WalkLimits {
    /// Folder levels below a root: a root's own files are at depth 1, the files of its
    /// subfolders at depth 2, and so on.  Also bounds the walk's recursion.
    pub max_depth: usize,
    /// Directory entries looked at, kept or not (bounds the work on a huge folder).
    pub max_entries: u64,
    /// Files kept.
    pub max_files: usize,
    /// Sum of the kept files' sizes, in bytes.
    pub max_total_bytes: u64,
    /// Whether entries whose names start with `.` are walked (`.git`, editor files).
    pub include_hidden: bool,
}

impl Default for WalkLimits {
    /// Depth 32, 1,000,000 entries, 100,000 files, 4 GiB in all, hidden entries left out.
    fn default() -> Self {
        WalkLimits {
            max_depth: 32,
            max_entries: 1_000_000,
            max_files: 100_000,
            max_total_bytes: 4 << 30,
            include_hidden: false,
        }
    }
}

/// A file the walk kept.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Entry {
    /// The root joined with the names walked (symbolic links are not resolved).
    pub path: PathBuf,
    /// Its size when it was listed (read it with [`crate::read`], which counts again).
    pub len: u64,
}

/// Something the walk passed over, with why.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Skipped {
    pub path: PathBuf,
    pub why: &'static str,
}

/// What a walk found.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Walked {
    /// Kept files, in walk order: roots in the order given, each folder's entries sorted by
    /// name (byte order), a folder's contents right after it (depth first).
    pub files: Vec<Entry>,
    /// Devices, FIFOs, sockets, broken symbolic links and folders reached a second time
    /// (through a symbolic link) inside the walked folders.
    pub skipped: Vec<Skipped>,
    /// Sum of `files`' sizes.
    pub total_bytes: u64,
}

/// Why a walk stopped.  Each names the path where it stopped.
#[derive(Debug)]
pub enum WalkError {
    /// A folder could not be listed or an entry looked at.
    Io { path: PathBuf, error: io::Error },
    /// A symbolic link leads to a folder that contains it.
    SymlinkLoop { path: PathBuf, ancestor: PathBuf },
    /// Folders nested deeper than `WalkLimits::max_depth`.
    TooDeep { path: PathBuf, limit: usize },
    /// More directory entries than `WalkLimits::max_entries`.
    TooManyEntries { path: PathBuf, limit: u64 },
    /// More kept files than `WalkLimits::max_files`.
    TooManyFiles { path: PathBuf, limit: usize },
    /// Kept files adding up to more than `WalkLimits::max_total_bytes`.
    TooLarge { path: PathBuf, limit: u64 },
    /// A root that is a device or socket.
    Device { path: PathBuf, kind: &'static str },
}

impl WalkError {
    /// The path the walk stopped at.
    pub fn path(&self) -> &Path {
        match self {
            WalkError::Io { path, .. }
            | WalkError::SymlinkLoop { path, .. }
            | WalkError::TooDeep { path, .. }
            | WalkError::TooManyEntries { path, .. }
            | WalkError::TooManyFiles { path, .. }
            | WalkError::TooLarge { path, .. }
            | WalkError::Device { path, .. } => path,
        }
    }
}

impl fmt::Display for WalkError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let p = self.path().display();
        match self {
            WalkError::Io { error, .. } => write!(f, "{p}: cannot read: {error}"),
            WalkError::SymlinkLoop { ancestor, .. } => write!(
                f,
                "{p}: symbolic-link loop: it leads back to {}, which contains it",
                ancestor.display()
            ),
            WalkError::TooDeep { limit, .. } => {
                write!(f, "{p}: folders nested more than {limit} deep (the limit)")
            }
            WalkError::TooManyEntries { limit, .. } => write!(
                f,
                "{p}: more than {limit} directory entries in the walk (the limit); walk fewer folders"
            ),
            WalkError::TooManyFiles { limit, .. } => {
                write!(f, "{p}: more than {limit} files in the walk (the limit)")
            }
            WalkError::TooLarge { limit, .. } => write!(
                f,
                "{p}: the files add up to more than {limit} bytes ({}, the limit)",
                human_bytes(*limit)
            ),
            WalkError::Device { kind, .. } => write!(f, "{p}: is a {kind}, not a file or folder"),
        }
    }
}

impl std::error::Error for WalkError {}

/// Lists the files under `roots`.  A root that is a file (or a FIFO) is kept as it is; a
/// root that is a folder is walked, following symbolic links, and of the regular files
/// found there those for which `keep(path)` is true are kept.  The limits apply to all
/// roots together; each is a [`WalkError`] naming where the walk stopped.  Nothing is read
/// or opened except folders.
pub fn walk<P: AsRef<Path>>(
    roots: &[P],
    limits: &WalkLimits,
    mut keep: impl FnMut(&Path) -> bool,
) -> Result<Walked, WalkError> {
    walk_with_metadata(roots, limits, |p, _| keep(p))
}

/// [`walk`], with `keep` also given each regular file's metadata as the walk read it (so a
/// caller that needs sizes or times does not ask the file system again).
pub fn walk_with_metadata<P: AsRef<Path>>(
    roots: &[P],
    limits: &WalkLimits,
    mut keep: impl FnMut(&Path, &fs::Metadata) -> bool,
) -> Result<Walked, WalkError> {
    let mut w = Walker {
        limits,
        keep: &mut keep,
        out: Walked::default(),
        entries: 0,
        stack: Vec::new(),
        seen: Default::default(),
    };
    for root in roots {
        let root = root.as_ref();
        let meta = fs::metadata(root).map_err(|error| WalkError::Io {
            path: root.to_path_buf(),
            error,
        })?;
        if meta.is_dir() {
            w.dir(root, &meta, 1)?;
        } else if let Some(kind) = device_kind(&meta) {
            return Err(WalkError::Device {
                path: root.to_path_buf(),
                kind,
            });
        } else {
            w.add(root, &meta)?;
        }
    }
    Ok(w.out)
}

/// Identifies a folder however it was reached.
#[derive(Clone, PartialEq, Eq, Hash)]
enum DirId {
    #[cfg(unix)]
    Inode(u64, u64),
    #[allow(dead_code)]
    Path(PathBuf),
}

fn dir_id(path: &Path, meta: &fs::Metadata) -> DirId {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        let _ = path;
        DirId::Inode(meta.dev(), meta.ino())
    }
    #[cfg(not(unix))]
    {
        let _ = meta;
        DirId::Path(path.canonicalize().unwrap_or_else(|_| path.to_path_buf()))
    }
}

fn device_kind(meta: &fs::Metadata) -> Option<&'static str> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = meta.file_type();
        if t.is_char_device() {
            return Some("character device");
        }
        if t.is_block_device() {
            return Some("block device");
        }
        if t.is_socket() {
            return Some("socket");
        }
    }
    let _ = meta;
    None
}

struct Walker<'a> {
    limits: &'a WalkLimits,
    keep: &'a mut dyn FnMut(&Path, &fs::Metadata) -> bool,
    out: Walked,
    entries: u64,
    /// The folders being walked, outermost first, with their paths.
    stack: Vec<(DirId, PathBuf)>,
    /// Every folder walked so far.
    seen: std::collections::HashSet<DirId>,
}

impl Walker<'_> {
    fn add(&mut self, path: &Path, meta: &fs::Metadata) -> Result<(), WalkError> {
        if self.out.files.len() >= self.limits.max_files {
            return Err(WalkError::TooManyFiles {
                path: path.to_path_buf(),
                limit: self.limits.max_files,
            });
        }
        let len = if meta.is_file() { meta.len() } else { 0 };
        self.out.total_bytes = self.out.total_bytes.saturating_add(len);
        if self.out.total_bytes > self.limits.max_total_bytes {
            return Err(WalkError::TooLarge {
                path: path.to_path_buf(),
                limit: self.limits.max_total_bytes,
            });
        }
        self.out.files.push(Entry {
            path: path.to_path_buf(),
            len,
        });
        Ok(())
    }

    fn dir(&mut self, path: &Path, meta: &fs::Metadata, depth: usize) -> Result<(), WalkError> {
        if depth > self.limits.max_depth {
            return Err(WalkError::TooDeep {
                path: path.to_path_buf(),
                limit: self.limits.max_depth,
            });
        }
        let id = dir_id(path, meta);
        if let Some((_, ancestor)) = self.stack.iter().find(|(d, _)| *d == id) {
            return Err(WalkError::SymlinkLoop {
                path: path.to_path_buf(),
                ancestor: ancestor.clone(),
            });
        }
        if !self.seen.insert(id.clone()) {
            self.out.skipped.push(Skipped {
                path: path.to_path_buf(),
                why: "folder already walked (reached again through a symbolic link)",
            });
            return Ok(());
        }
        let io_err = |error| WalkError::Io {
            path: path.to_path_buf(),
            error,
        };
        let mut names = Vec::new();
        for e in fs::read_dir(path).map_err(io_err)? {
            let e = e.map_err(io_err)?;
            self.entries += 1;
            if self.entries > self.limits.max_entries {
                return Err(WalkError::TooManyEntries {
                    path: path.to_path_buf(),
                    limit: self.limits.max_entries,
                });
            }
            let name = e.file_name();
            if !self.limits.include_hidden && name.as_encoded_bytes().starts_with(b".") {
                continue;
            }
            names.push((name, e));
        }
        names.sort_unstable_by(|a, b| a.0.as_encoded_bytes().cmp(b.0.as_encoded_bytes()));
        self.stack.push((id, path.to_path_buf()));
        for (name, entry) in names {
            let child = path.join(&name);
            // An entry that is not a symbolic link is asked about relative to its open
            // folder (no walk of the whole path again); a link is followed by its path.
            let direct = entry
                .file_type()
                .ok()
                .filter(|t| !t.is_symlink())
                .and_then(|_| entry.metadata().ok());
            let meta = match direct.map_or_else(|| fs::metadata(&child), Ok) {
                Ok(m) => m,
                Err(error) => {
                    if fs::symlink_metadata(&child).is_ok_and(|m| m.file_type().is_symlink()) {
                        self.out.skipped.push(Skipped {
                            path: child,
                            why: "broken symbolic link",
                        });
                        continue;
                    }
                    return Err(WalkError::Io { path: child, error });
                }
            };
            if meta.is_dir() {
                self.dir(&child, &meta, depth + 1)?;
            } else if meta.is_file() {
                if (self.keep)(&child, &meta) {
                    self.add(&child, &meta)?;
                }
            } else {
                let why = match device_kind(&meta) {
                    Some("character device") => "character device",
                    Some("block device") => "block device",
                    Some(_) => "socket",
                    None => "FIFO or other special file",
                };
                self.out.skipped.push(Skipped { path: child, why });
            }
        }
        self.stack.pop();
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("gebaar-walk-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    fn names(w: &Walked, base: &Path) -> Vec<String> {
        w.files
            .iter()
            .map(|e| e.path.strip_prefix(base).unwrap().display().to_string())
            .collect()
    }

    fn tree(d: &Path) {
        for f in [
            "b/2.txt",
            "b/1.txt",
            "a.txt",
            "c/d/e.txt",
            "c/skip.bin",
            ".hidden/x.txt",
        ] {
            let p = d.join(f);
            fs::create_dir_all(p.parent().unwrap()).unwrap();
            fs::write(&p, f).unwrap();
        }
    }

    #[test]
    fn files_come_sorted_depth_first_and_filtered() {
        let d = scratch("order");
        tree(&d);
        let txt = |p: &Path| p.extension().is_some_and(|e| e == "txt");
        let w = walk(&[&d], &WalkLimits::default(), txt).unwrap();
        assert_eq!(names(&w, &d), ["a.txt", "b/1.txt", "b/2.txt", "c/d/e.txt"]);
        assert_eq!(w.total_bytes, 5 + 7 + 7 + 9);
        let hidden = WalkLimits {
            include_hidden: true,
            ..WalkLimits::default()
        };
        let w = walk(&[&d], &hidden, txt).unwrap();
        assert_eq!(names(&w, &d)[0], ".hidden/x.txt");
        // A file root is kept whatever the filter says.
        let w = walk(&[d.join("c/skip.bin")], &WalkLimits::default(), txt).unwrap();
        assert_eq!(w.files.len(), 1);
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn each_limit_is_a_clear_error() {
        let d = scratch("limits");
        tree(&d);
        let all = |_: &Path| true;
        let lim = |f: fn(&mut WalkLimits)| {
            let mut l = WalkLimits::default();
            f(&mut l);
            l
        };
        let e = walk(&[&d], &lim(|l| l.max_files = 3), all).unwrap_err();
        assert!(matches!(e, WalkError::TooManyFiles { limit: 3, .. }), "{e}");
        assert!(
            e.to_string()
                .ends_with("more than 3 files in the walk (the limit)"),
            "{e}"
        );
        let e = walk(&[&d], &lim(|l| l.max_total_bytes = 10), all).unwrap_err();
        assert!(
            e.to_string().contains("add up to more than 10 bytes"),
            "{e}"
        );
        let e = walk(&[&d], &lim(|l| l.max_depth = 2), all).unwrap_err();
        assert!(matches!(e, WalkError::TooDeep { limit: 2, .. }), "{e}");
        assert_eq!(e.path(), d.join("c/d"));
        let e = walk(&[&d], &lim(|l| l.max_entries = 4), all).unwrap_err();
        assert!(
            matches!(e, WalkError::TooManyEntries { limit: 4, .. }),
            "{e}"
        );
        let e = walk(&[d.join("nope")], &WalkLimits::default(), all).unwrap_err();
        assert!(e.to_string().contains("nope: cannot read: "), "{e}");
        fs::remove_dir_all(&d).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn symlink_loops_stop_and_repeats_are_skipped() {
        use std::os::unix::fs::symlink;
        let d = scratch("loops");
        tree(&d);
        symlink(&d, d.join("c/d/up")).unwrap();
        let e = walk(&[&d], &WalkLimits::default(), |_| true).unwrap_err();
        assert!(matches!(e, WalkError::SymlinkLoop { .. }), "{e}");
        assert_eq!(
            e.to_string(),
            format!(
                "{}: symbolic-link loop: it leads back to {}, which contains it",
                d.join("c/d/up").display(),
                d.display()
            )
        );
        fs::remove_file(d.join("c/d/up")).unwrap();
        // A folder reached twice without a loop is walked once; broken links and FIFOs are
        // passed over with a reason.
        symlink(d.join("b"), d.join("c/b2")).unwrap();
        symlink(d.join("missing"), d.join("c/broken")).unwrap();
        let fifo = std::process::Command::new("mkfifo")
            .arg(d.join("c/fifo"))
            .status()
            .is_ok_and(|s| s.success());
        let w = walk(&[&d], &WalkLimits::default(), |_| true).unwrap();
        assert_eq!(
            names(&w, &d),
            ["a.txt", "b/1.txt", "b/2.txt", "c/d/e.txt", "c/skip.bin"]
        );
        let why: Vec<_> = w.skipped.iter().map(|s| s.why).collect();
        let mut want = vec![
            "folder already walked (reached again through a symbolic link)",
            "broken symbolic link",
        ];
        if fifo {
            want.push("FIFO or other special file");
        }
        assert_eq!(why, want);
        fs::remove_dir_all(&d).unwrap();
    }

    /// Many links to the same folders (a "symlink bomb" that would list 2^depth paths)
    /// walk each folder once.
    #[cfg(unix)]
    #[test]
    fn a_symlink_bomb_walks_each_folder_once() {
        use std::os::unix::fs::symlink;
        let d = scratch("bomb");
        let mut prev = d.join("l0");
        fs::create_dir_all(&prev).unwrap();
        fs::write(prev.join("f.txt"), "x").unwrap();
        for i in 1..30 {
            let dir = d.join(format!("l{i}"));
            fs::create_dir_all(&dir).unwrap();
            symlink(&prev, dir.join("a")).unwrap();
            symlink(&prev, dir.join("b")).unwrap();
            prev = dir;
        }
        let w = walk(&[&prev], &WalkLimits::default(), |_| true).unwrap();
        assert_eq!(w.files.len(), 1);
        fs::remove_dir_all(&d).unwrap();
    }
}
