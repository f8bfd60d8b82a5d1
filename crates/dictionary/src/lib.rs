//! A sign dictionary: finds signs by gloss in a folder of sign files.
//!
//! [`Dictionary::open`] indexes a folder (and its subfolders) of sign files in any
//! notation Gebaar reads — SiGML (`.sigml`, one sign or several in a file) and SignSTEP
//! (`.signstep.xml`, whose named actions are the glosses) — and [`Dictionary::lookup`]
//! finds a sign by the gloss a user writes ([`parse_glosses`], [`parse_gloss_file`]).
//!
//! # What is indexed, and the names
//!
//! Files whose names end in a notation's ending (`.sigml`, `.signstep.xml`, `.signstep`,
//! `.step.xml`) or in `.xml`, optionally gzip-compressed (`.gz`), any case; other files
//! (`README`, `.txt`) are passed over without a word, and so are hidden files and folders
//! (names starting with `.`).  Each file is read through the bounded reader and matched
//! to its notation by [`notation::detect`]; a lister per notation ([`scan::INDEXERS`])
//! names its signs:
//!
//! * **SiGML** — a cheap scan (the XML tokenizer, no parse): every `hamgestural_sign` or
//!   `hns_sign` below `<sigml>` is a sign, named as the SiGML parser names its action: its
//!   `gloss`; without one, the file stem when it is the file's only sign, else `STEM#N`
//!   (the N-th sign); a name met again in the file gets `#2`, `#3`.  A file with
//!   `signing_ref` includes is skipped (its signs' names depend on the included files;
//!   index those).
//! * **SignSTEP** — parsed; every named action of every library is a sign.
//!
//! Each [`Entry`] holds the file's path, the action to play (with its library), the gloss
//! shown to users and the stem written after `@`.  The action is named exactly as the
//! notation's parser names it when the file is parsed under its path as displayed
//! (`entry.path.display()`), so `score.find_action(&entry.action, entry.library.as_deref())`
//! finds it.
//!
//! # Matching
//!
//! Case-insensitively (Unicode lower case, runs of white space as one space).  A gloss
//! written in a file is matched first; only when no file carries the gloss are the other
//! names tried: the action names given to signs without a gloss (the file stem, `STEM#N`,
//! `HUIS#2`) and the stem of every file that holds one sign.  A gloss carried by several
//! signs is [`LookupError::Ambiguous`] unless written `GLOSS@STEM`, where `STEM` is the
//! file name without its notation ending (`OP@OP-2` for `OP-2.sigml`) or, for files in
//! subfolders, the path below the dictionary folder without the ending (`OP@ngt/OP`).
//! A missing gloss comes with up to three near glosses ([`LookupError::Missing`]).
//!
//! # Cache
//!
//! The index is cached in `$XDG_CACHE_HOME/gebaar` (else `$HOME/.cache/gebaar`; see
//! [`Cache`]), never inside the dictionary folder, in one file per folder named after a
//! hash of its canonical path.  Every open walks the folder and looks at each file's size,
//! modification time and inode (a stat walk, no reading); the cache is used only when
//! these, the set of files, the canonical path, the per-file size limit and the format
//! version all match, else the index is rebuilt and the cache rewritten (a temporary file
//! renamed over it, so readers never see half a file).  A cache file that is damaged or
//! cut short is treated as absent.  When no cache folder is writable the dictionary works
//! without one and says so in [`Dictionary::notes`]; it never fails for the cache's sake.
//!
//! # Limits
//!
//! The walk ([`bounded::walk`]) follows symbolic links to files and folders; a link back
//! to a folder that contains it is an error ([`bounded::WalkError::SymlinkLoop`]), a folder
//! reached a second time another way is walked once.  Depth (32 folder levels), directory
//! entries (1,000,000), files (200,000) and their total size (2 GiB) are limited
//! ([`Options::walk`]); exceeding one is a [`DictError::Walk`] naming the limit.  Each file
//! is read through a per-file limit ([`Options::max_file_bytes`], 64 MiB, after gzip
//! decompression too); a larger file is skipped.  At most [`Options::max_signs`] signs
//! (1,000,000) in all.  Files that cannot be read or named (not UTF-8, not well-formed, no
//! signs) are listed in [`Dictionary::skipped`] with the reason; they do not stop the
//! index.

mod cache;
mod gloss;
pub mod scan;

pub use bounded::{WalkError, WalkLimits};
pub use cache::{cache_dir_from, default_cache_dir};
pub use gloss::{parse_gloss_file, parse_glosses, GlossError, GlossErrorKind, GlossRef};

use cache::{FileIndex, FileStat, Unusable};
use scan::SignName;
use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};

/// Where the index cache is kept.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub enum Cache {
    /// `$XDG_CACHE_HOME/gebaar`, else `$HOME/.cache/gebaar` ([`default_cache_dir`]).
    #[default]
    Default,
    /// This folder (created when missing).
    Dir(PathBuf),
    /// No cache: the index is built on every open.
    Off,
}

/// How a dictionary is opened.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Options {
    pub cache: Cache,
    /// Limits of the folder walk.  Default: depth 32, 1,000,000 directory entries,
    /// 200,000 files, 2 GiB in all, hidden files and folders left out.
    pub walk: WalkLimits,
    /// Largest sign file read (after gzip decompression too); larger files are skipped.
    /// Default 64 MiB.
    pub max_file_bytes: u64,
    /// Most signs in the whole dictionary.  Default 1,000,000.
    pub max_signs: usize,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            cache: Cache::Default,
            walk: WalkLimits {
                max_depth: 32,
                max_entries: 1_000_000,
                max_files: 200_000,
                max_total_bytes: 2 << 30,
                include_hidden: false,
            },
            max_file_bytes: 64 << 20,
            max_signs: 1_000_000,
        }
    }
}

/// A sign in the dictionary.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Entry {
    /// The gloss shown to users: as written in the file (trimmed), or the action name when
    /// the file gives none.
    pub gloss: String,
    /// Whether [`Entry::gloss`] is written in the file (not a name made from the stem).
    pub gloss_in_file: bool,
    /// The file: the dictionary folder as given joined with the path below it.
    pub path: PathBuf,
    /// The action to play in the parsed file.
    pub action: String,
    /// The library of the action (SignSTEP); `None` for notations without libraries.
    pub library: Option<String>,
    /// The stem written after `@`: the file name without its notation ending.
    pub stem: String,
    /// The path below the dictionary folder without the ending, `/`-separated (also
    /// accepted after `@`).
    pub rel_stem: String,
    /// The notation ([`notation::NotationParser::name`]).
    pub notation: &'static str,
}

/// A file the index passed over, and why.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Skipped {
    pub path: PathBuf,
    pub reason: String,
}

/// Why a dictionary could not be opened.
#[derive(Debug)]
pub enum DictError {
    /// The folder cannot be reached.
    Io {
        path: PathBuf,
        error: std::io::Error,
    },
    /// The path is not a folder.
    NotAFolder { path: PathBuf },
    /// The walk stopped: a limit, a symbolic-link loop, an unreadable folder.
    Walk { dir: PathBuf, error: WalkError },
    /// More signs than [`Options::max_signs`].
    TooManySigns { dir: PathBuf, limit: usize },
}

impl fmt::Display for DictError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DictError::Io { path, error } => {
                write!(f, "dictionary {}: cannot read: {error}", path.display())
            }
            DictError::NotAFolder { path } => write!(
                f,
                "dictionary {}: is not a folder (give the folder that holds the sign files)",
                path.display()
            ),
            DictError::Walk { dir, error } => {
                write!(f, "dictionary {}: {error}", dir.display())
            }
            DictError::TooManySigns { dir, limit } => write!(
                f,
                "dictionary {}: more than {limit} signs (the limit)",
                dir.display()
            ),
        }
    }
}

impl std::error::Error for DictError {}

/// One sign of several that carry a gloss.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Candidate {
    /// What to write to pick this sign, e.g. `OP@OP-2`.
    pub write: String,
    pub path: PathBuf,
    /// The path below the dictionary folder (shown in messages).
    pub file: PathBuf,
    pub action: String,
}

/// Why a gloss was not found.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum LookupError {
    /// No sign has this gloss or name; up to three near glosses.
    Missing {
        gloss: String,
        suggestions: Vec<String>,
    },
    /// Several signs have this gloss: write `GLOSS@STEM`.
    Ambiguous {
        gloss: String,
        candidates: Vec<Candidate>,
    },
    /// The gloss exists, but not in a file with this stem.
    NotInFile {
        gloss: String,
        stem: String,
        candidates: Vec<Candidate>,
    },
}

/// Candidates shown in a message; the rest are counted.
const SHOWN_CANDIDATES: usize = 8;

fn list_candidates(f: &mut fmt::Formatter<'_>, c: &[Candidate]) -> fmt::Result {
    for (i, c) in c.iter().take(SHOWN_CANDIDATES).enumerate() {
        let sep = if i == 0 { "" } else { ", " };
        write!(f, "{sep}{} ({})", c.write, c.file.display())?;
    }
    if c.len() > SHOWN_CANDIDATES {
        write!(f, " and {} more", c.len() - SHOWN_CANDIDATES)?;
    }
    Ok(())
}

impl fmt::Display for LookupError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LookupError::Missing { gloss, suggestions } => {
                write!(f, "no sign `{gloss}` in the dictionary")?;
                if !suggestions.is_empty() {
                    write!(f, "; did you mean {}?", suggestions.join(", "))?;
                }
                Ok(())
            }
            LookupError::Ambiguous { gloss, candidates } => {
                write!(
                    f,
                    "{} signs have the gloss `{gloss}`; write GLOSS@STEM to pick one: ",
                    candidates.len()
                )?;
                list_candidates(f, candidates)
            }
            LookupError::NotInFile {
                gloss,
                stem,
                candidates,
            } => {
                write!(
                    f,
                    "no sign `{gloss}` in a file named `{stem}`; the gloss is in: "
                )?;
                list_candidates(f, candidates)
            }
        }
    }
}

impl std::error::Error for LookupError {}

/// An indexed folder of sign files.
#[derive(Debug)]
pub struct Dictionary {
    dir: PathBuf,
    root: PathBuf,
    entries: Vec<Entry>,
    files: usize,
    skipped: Vec<Skipped>,
    from_cache: bool,
    cache_path: Option<PathBuf>,
    notes: Vec<String>,
    /// Normalised written gloss → entries.
    by_gloss: HashMap<String, Vec<usize>>,
    /// Normalised other names (stems, action names of unglossed signs) → entries.
    by_name: HashMap<String, Vec<usize>>,
}

/// The form glosses are compared in: lower case, white space runs as one space, trimmed.
pub fn normalise(gloss: &str) -> String {
    // Most glosses are ASCII with single spaces: lower-cased byte by byte.
    if gloss.is_ascii()
        && !gloss.starts_with(' ')
        && !gloss.ends_with(' ')
        && !gloss.contains("  ")
        && !gloss
            .bytes()
            .any(|b| (b as char).is_whitespace() && b != b' ')
    {
        return gloss.to_ascii_lowercase();
    }
    let mut out = String::with_capacity(gloss.len());
    for w in gloss.split_whitespace() {
        if !out.is_empty() {
            out.push(' ');
        }
        for c in w.chars() {
            out.extend(c.to_lowercase());
        }
    }
    out
}

/// Edit distance counting a swap of two neighbouring characters as one edit (optimal
/// string alignment): `HIUS` is one edit from `HUIS`.
fn osa_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let w = b.len() + 1;
    let mut d = vec![0usize; (a.len() + 1) * w];
    for (j, x) in d.iter_mut().take(w).enumerate() {
        *x = j;
    }
    for i in 1..=a.len() {
        d[i * w] = i;
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut v = (d[(i - 1) * w + j] + 1)
                .min(d[i * w + j - 1] + 1)
                .min(d[(i - 1) * w + j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                v = v.min(d[(i - 2) * w + j - 2] + 1);
            }
            d[i * w + j] = v;
        }
    }
    d[a.len() * w + b.len()]
}

fn mtime_ns(m: &std::fs::Metadata) -> i128 {
    match m.modified() {
        Ok(t) => match t.duration_since(std::time::UNIX_EPOCH) {
            Ok(d) => d.as_nanos() as i128,
            Err(e) => -(e.duration().as_nanos() as i128),
        },
        Err(_) => 0,
    }
}

#[cfg(unix)]
fn inode(m: &std::fs::Metadata) -> u64 {
    use std::os::unix::fs::MetadataExt;
    m.ino()
}

#[cfg(not(unix))]
fn inode(_: &std::fs::Metadata) -> u64 {
    0
}

/// What the stat walk found.
struct Walked {
    stats: Vec<FileStat>,
    /// Special files, broken links and unreadable entries with candidate names.
    skipped: Vec<Skipped>,
}

/// Where the cache of `root` would go, or why there is none.
fn cache_location(cache: &Cache, root: &Path) -> Result<Option<PathBuf>, String> {
    let dir = match cache {
        Cache::Off => return Ok(None),
        Cache::Dir(d) => d.clone(),
        Cache::Default => default_cache_dir().ok_or_else(|| {
            "no cache folder: neither XDG_CACHE_HOME nor HOME is set to an absolute path; the index is built on every open".to_string()
        })?,
    };
    let dir = if dir.is_absolute() {
        dir
    } else {
        std::env::current_dir().map(|c| c.join(&dir)).unwrap_or(dir)
    };
    // Never inside the dictionary: resolve the part that exists.
    let mut existing = dir.as_path();
    let mut rest = Vec::new();
    while !existing.exists() {
        match (existing.parent(), existing.file_name()) {
            (Some(p), Some(n)) => {
                rest.push(n.to_os_string());
                existing = p;
            }
            _ => break,
        }
    }
    if let Ok(c) = existing.canonicalize() {
        let mut full = c;
        full.extend(rest.iter().rev());
        if full.starts_with(root) {
            return Err(format!(
                "the cache folder {} is inside the dictionary folder; the index is not cached",
                dir.display()
            ));
        }
    }
    Ok(Some(cache::cache_file(&dir, root)))
}

impl Dictionary {
    /// Opens the dictionary in `dir`: from the cache when it is valid, else by indexing
    /// every file (see the crate documentation).
    pub fn open(dir: &Path, opts: &Options) -> Result<Dictionary, DictError> {
        let root = dir.canonicalize().map_err(|error| DictError::Io {
            path: dir.to_path_buf(),
            error,
        })?;
        if !root.is_dir() {
            return Err(DictError::NotAFolder {
                path: dir.to_path_buf(),
            });
        }
        let walked = stat_walk(dir, &root, opts)?;
        let mut notes = Vec::new();
        let cache_path = match cache_location(&opts.cache, &root) {
            Ok(p) => p,
            Err(note) => {
                notes.push(note);
                None
            }
        };
        let mut cached = None;
        if let Some(p) = &cache_path {
            match bounded::read(p, cache::MAX_CACHE_BYTES) {
                Ok(bytes) => {
                    match cache::read_index(&bytes, &root, opts.max_file_bytes, &walked.stats) {
                        Ok(files) => cached = Some(files),
                        Err(Unusable::Stale) => {}
                        Err(Unusable::Corrupt(why)) => notes.push(format!(
                            "the cached index {} is damaged ({why}); rebuilt",
                            p.display()
                        )),
                    }
                }
                Err(bounded::ReadError::Io(e))
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::NotFound | std::io::ErrorKind::NotADirectory
                    ) => {}
                Err(e) => notes.push(format!(
                    "the cached index {} cannot be read ({e}); rebuilt",
                    p.display()
                )),
            }
        }
        let from_cache = cached.is_some();
        let files = match cached {
            Some(f) => f,
            None => {
                let files = index_files(dir, &walked.stats, opts.max_file_bytes);
                if let Some(p) = &cache_path {
                    let text = cache::write_index(&root, opts.max_file_bytes, &files);
                    if text.len() as u64 > cache::MAX_CACHE_BYTES {
                        notes.push(
                            "the index is too large to cache; it is built on every open"
                                .to_string(),
                        );
                    } else if let Err(e) = cache::write_atomic(p, &text) {
                        notes.push(format!(
                            "cannot write the cached index {} ({e}); the index is built on every open",
                            p.display()
                        ));
                    }
                }
                files
            }
        };
        let mut d = Dictionary {
            dir: dir.to_path_buf(),
            root,
            entries: Vec::new(),
            files: 0,
            skipped: walked.skipped,
            from_cache,
            cache_path,
            notes,
            by_gloss: HashMap::new(),
            by_name: HashMap::new(),
        };
        d.fill(files, opts.max_signs)?;
        Ok(d)
    }

    fn fill(&mut self, files: Vec<FileIndex>, max_signs: usize) -> Result<(), DictError> {
        for f in files {
            let path = self.dir.join(&f.stat.rel);
            match f.result {
                Err(reason) => self.skipped.push(Skipped { path, reason }),
                Ok((notation, signs)) => {
                    if self.entries.len() + signs.len() > max_signs {
                        return Err(DictError::TooManySigns {
                            dir: self.dir.clone(),
                            limit: max_signs,
                        });
                    }
                    self.files += 1;
                    let stem = scan::user_stem(&f.stat.rel);
                    // `/`-separated: the walk's relative paths are plain names joined by
                    // the separator, so their text is that already (components otherwise).
                    let rel = match f.stat.rel.to_str() {
                        Some(r)
                            if std::path::MAIN_SEPARATOR == '/'
                                && !r.is_empty()
                                && !r.starts_with('/')
                                && !r.ends_with('/')
                                && !r.contains("//")
                                && !r.split('/').any(|c| c == "." || c == "..") =>
                        {
                            r.to_string()
                        }
                        _ => f
                            .stat
                            .rel
                            .components()
                            .map(|c| c.as_os_str().to_string_lossy())
                            .collect::<Vec<_>>()
                            .join("/"),
                    };
                    let rel_stem = scan::strip_ending(&rel).to_string();
                    let one = signs.len() == 1;
                    let stem_key = if one { Some(normalise(&stem)) } else { None };
                    // The file's strings are moved into its last sign, copied for the others.
                    let (mut path, mut stem, mut rel_stem) =
                        (Some(path), Some(stem), Some(rel_stem));
                    let last = signs.len().saturating_sub(1);
                    for (k, sign) in signs.into_iter().enumerate() {
                        let SignName {
                            gloss,
                            action,
                            library,
                        } = sign;
                        let i = self.entries.len();
                        let in_file = !gloss.is_empty();
                        let gkey = normalise(&gloss);
                        let akey = normalise(&action);
                        let mut names = [Some(akey), stem_key.clone()];
                        if names[0] == names[1] {
                            names[1] = None;
                        }
                        if in_file {
                            self.by_gloss.entry(gkey.clone()).or_default().push(i);
                        }
                        if let [Some(a), Some(b)] = &names {
                            if b < a {
                                names.swap(0, 1);
                            }
                        }
                        for n in names.into_iter().flatten() {
                            if n != gkey || !in_file {
                                self.by_name.entry(n).or_default().push(i);
                            }
                        }
                        fn take<T: Clone + Default>(v: &mut Option<T>, last: bool) -> T {
                            if last {
                                v.take().unwrap_or_default()
                            } else {
                                v.clone().unwrap_or_default()
                            }
                        }
                        self.entries.push(Entry {
                            gloss: if in_file { gloss } else { action.clone() },
                            gloss_in_file: in_file,
                            path: take(&mut path, k == last),
                            action,
                            library,
                            stem: take(&mut stem, k == last),
                            rel_stem: take(&mut rel_stem, k == last),
                            notation,
                        });
                    }
                }
            }
        }
        Ok(())
    }

    /// Finds the sign a gloss names (see the crate documentation for the rules).
    pub fn lookup(&self, g: &GlossRef) -> Result<&Entry, LookupError> {
        let key = normalise(&g.gloss);
        let by_gloss = self.by_gloss.get(&key).map_or(&[][..], Vec::as_slice);
        let by_name = self.by_name.get(&key).map_or(&[][..], Vec::as_slice);
        if by_gloss.is_empty() && by_name.is_empty() {
            return Err(LookupError::Missing {
                gloss: g.gloss.clone(),
                suggestions: self.suggest(&key),
            });
        }
        let first = if by_gloss.is_empty() {
            by_name
        } else {
            by_gloss
        };
        let chosen: Vec<usize> = match &g.stem {
            None => first.to_vec(),
            Some(stem) => {
                let mut c = self.in_stem(first, stem);
                if c.is_empty() && !by_gloss.is_empty() {
                    c = self.in_stem(by_name, stem);
                }
                if c.is_empty() {
                    return Err(LookupError::NotInFile {
                        gloss: g.gloss.clone(),
                        stem: stem.clone(),
                        candidates: self.candidates(first),
                    });
                }
                c
            }
        };
        match chosen[..] {
            [i] => Ok(&self.entries[i]),
            _ => Err(LookupError::Ambiguous {
                gloss: g.gloss.clone(),
                candidates: self.candidates(&chosen),
            }),
        }
    }

    /// Looks every gloss up; all the errors, in order, when any fails.
    pub fn lookup_all(
        &self,
        glosses: &[GlossRef],
    ) -> Result<Vec<&Entry>, Vec<(GlossRef, LookupError)>> {
        let mut found = Vec::with_capacity(glosses.len());
        let mut errors = Vec::new();
        for g in glosses {
            match self.lookup(g) {
                Ok(e) => found.push(e),
                Err(e) => errors.push((g.clone(), e)),
            }
        }
        if errors.is_empty() {
            Ok(found)
        } else {
            Err(errors)
        }
    }

    /// The entries of `among` in a file with this relative stem (`sub/OP`) or, when none
    /// is, this stem (`OP`): compared case-insensitively, exact case preferred when that
    /// leaves several.
    fn in_stem(&self, among: &[usize], stem: &str) -> Vec<usize> {
        let stem = if cfg!(windows) {
            stem.replace('\\', "/")
        } else {
            stem.to_string()
        };
        let stem = scan::strip_ending(&stem);
        let want = normalise(stem);
        let pick = |f: fn(&Entry) -> &str| -> Vec<usize> {
            let c: Vec<usize> = among
                .iter()
                .copied()
                .filter(|&i| normalise(f(&self.entries[i])) == want)
                .collect();
            if c.len() > 1 {
                let exact: Vec<usize> = c
                    .iter()
                    .copied()
                    .filter(|&i| f(&self.entries[i]) == stem)
                    .collect();
                if !exact.is_empty() {
                    return exact;
                }
            }
            c
        };
        let by_rel = pick(|e| &e.rel_stem);
        if by_rel.is_empty() {
            pick(|e| &e.stem)
        } else {
            by_rel
        }
    }

    fn candidates(&self, among: &[usize]) -> Vec<Candidate> {
        let count = |f: &dyn Fn(&Entry) -> &str, v: &str| {
            among.iter().filter(|&&i| f(&self.entries[i]) == v).count()
        };
        among
            .iter()
            .map(|&i| {
                let e = &self.entries[i];
                let at = if count(&|e| &e.stem, &e.stem) == 1 {
                    &e.stem
                } else {
                    &e.rel_stem
                };
                // Two signs of one file with the same gloss: name the action.
                let same_file = among
                    .iter()
                    .filter(|&&j| self.entries[j].path == e.path)
                    .count();
                let g = if same_file > 1 { &e.action } else { &e.gloss };
                Candidate {
                    write: format!("{g}@{at}"),
                    path: e.path.clone(),
                    file: e
                        .path
                        .strip_prefix(&self.dir)
                        .unwrap_or(&e.path)
                        .to_path_buf(),
                    action: e.action.clone(),
                }
            })
            .collect()
    }

    /// Up to three glosses or names nearest to `key` by edit distance (a swap of
    /// neighbours is one edit; at most 1 + a third of its length), nearest first, then
    /// those sharing the longest beginning.
    fn suggest(&self, key: &str) -> Vec<String> {
        let n = key.chars().count();
        let max = 1 + n / 3;
        // (distance, longest common prefix first, name)
        let mut best: Vec<(usize, std::cmp::Reverse<usize>, &str)> = Vec::new();
        for (k, ids) in self.by_gloss.iter().chain(self.by_name.iter()) {
            if k.chars().count().abs_diff(n) > max {
                continue;
            }
            let d = osa_distance(key, k);
            if d > max {
                continue;
            }
            // Shown as written: a gloss as in its file, a name as its entry names it.
            let e = &self.entries[ids[0]];
            let shown = if self.by_gloss.contains_key(k) {
                e.gloss.as_str()
            } else if normalise(&e.action) == *k {
                e.action.as_str()
            } else {
                e.stem.as_str()
            };
            let prefix = key
                .chars()
                .zip(k.chars())
                .take_while(|(a, b)| a == b)
                .count();
            best.push((d, std::cmp::Reverse(prefix), shown));
        }
        best.sort();
        let mut seen = std::collections::HashSet::new();
        best.into_iter()
            .filter(|(_, _, s)| seen.insert(*s))
            .take(3)
            .map(|(_, _, s)| s.to_string())
            .collect()
    }

    /// Every sign, in file order (files sorted by path, signs in file order).
    pub fn entries(&self) -> &[Entry] {
        &self.entries
    }

    /// Number of signs.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Number of files that gave signs.
    pub fn files(&self) -> usize {
        self.files
    }

    /// Files passed over, with why.
    pub fn skipped(&self) -> &[Skipped] {
        &self.skipped
    }

    /// Whether the index came from the cache (nothing was read but the folder listing).
    pub fn from_cache(&self) -> bool {
        self.from_cache
    }

    /// The cache file used or written, if any.
    pub fn cache_path(&self) -> Option<&Path> {
        self.cache_path.as_deref()
    }

    /// Remarks for a person, none of them errors: why there is no cache, a damaged cache
    /// file rebuilt.
    pub fn notes(&self) -> &[String] {
        &self.notes
    }

    /// The folder as given.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The folder's canonical path (what the cache is keyed by).
    pub fn canonical_dir(&self) -> &Path {
        &self.root
    }
}

/// Walks the folder, stat-ing each candidate file (size, modification time, inode).
fn stat_walk(dir: &Path, root: &Path, opts: &Options) -> Result<Walked, DictError> {
    let mut stats = Vec::new();
    let mut skipped = Vec::new();
    // The walk joins names onto the root: its bytes and a separator come first (the
    // component-wise strip_prefix is the fallback).
    let root_bytes = root.as_os_str().as_encoded_bytes();
    let rel_of = |p: &Path| -> PathBuf {
        let b = p.as_os_str().as_encoded_bytes();
        match b.strip_prefix(root_bytes) {
            Some([b'/', rest @ ..]) if !rest.is_empty() => match std::str::from_utf8(rest) {
                Ok(r) => PathBuf::from(r),
                Err(_) => p.strip_prefix(root).unwrap_or(p).to_path_buf(),
            },
            _ => p.strip_prefix(root).unwrap_or(p).to_path_buf(),
        }
    };
    let walked = bounded::walk_with_metadata(&[root], &opts.walk, |p, m| {
        if !scan::is_candidate(p) {
            return false;
        }
        let huge = m.len() > opts.max_file_bytes;
        stats.push(FileStat {
            rel: rel_of(p),
            len: m.len(),
            mtime_ns: mtime_ns(m),
            ino: inode(m),
            huge,
        });
        // A file too large to read does not count towards the walk's total.
        !huge
    })
    .map_err(|error| DictError::Walk {
        dir: dir.to_path_buf(),
        error,
    })?;
    for s in walked.skipped {
        if scan::is_candidate(&s.path) {
            skipped.push(Skipped {
                path: dir.join(rel_of(&s.path)),
                reason: s.why.to_string(),
            });
        }
    }
    Ok(Walked { stats, skipped })
}

/// Reads and names every file (in parallel over the available cores), in walk order.
fn index_files(dir: &Path, stats: &[FileStat], max_file_bytes: u64) -> Vec<FileIndex> {
    let one = |st: &FileStat| FileIndex {
        stat: st.clone(),
        result: index_file(&dir.join(&st.rel), st, max_file_bytes),
    };
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(8);
    if threads <= 1 || stats.len() < 64 {
        return stats.iter().map(one).collect();
    }
    let chunk = stats.len().div_ceil(threads);
    std::thread::scope(|s| {
        let handles: Vec<_> = stats
            .chunks(chunk)
            .map(|c| s.spawn(move || c.iter().map(one).collect::<Vec<_>>()))
            .collect();
        handles
            .into_iter()
            .flat_map(|h| match h.join() {
                Ok(v) => v,
                Err(p) => std::panic::resume_unwind(p),
            })
            .collect()
    })
}

fn index_file(
    path: &Path,
    st: &FileStat,
    max_file_bytes: u64,
) -> Result<(&'static str, Vec<SignName>), String> {
    if st.huge {
        return Err(format!(
            "the file is {} bytes, more than the limit of {} per sign file",
            st.len,
            bounded::human_bytes(max_file_bytes)
        ));
    }
    let text = scan::read_text(path, max_file_bytes)?;
    let parser = notation::detect(Some(path), &text)
        .ok_or_else(|| "not a notation Gebaar reads (SiGML, SignSTEP)".to_string())?;
    let ix = scan::indexer(parser.name()).ok_or_else(|| {
        format!(
            "{} files cannot be looked up in a dictionary yet",
            parser.name()
        )
    })?;
    let source_name = path.display().to_string();
    let names = (ix.list)(&source_name, &text)?;
    Ok((ix.notation, names))
}

#[cfg(test)]
mod tests {
    /// The ASCII shortcut of `normalise` gives what the general rule gives.
    #[test]
    fn normalising_ascii_takes_the_same_words() {
        fn general(g: &str) -> String {
            let words: Vec<String> = g.split_whitespace().map(|w| w.to_lowercase()).collect();
            words.join(" ")
        }
        for g in [
            "HUIS",
            "Goede Morgen",
            " HUIS",
            "HUIS ",
            "A  B",
            "A\tB",
            "A\x0bB",
            "A\nB",
            "OMGAAN-AM{MET}",
            "",
            " ",
            "ÉÉN",
            "Straße",
        ] {
            assert_eq!(super::normalise(g), general(g), "{g:?}");
        }
    }

    #[test]
    fn swaps_are_one_edit() {
        use super::osa_distance as d;
        assert_eq!(d("hius", "huis"), 1);
        assert_eq!(d("huis", "huis"), 0);
        assert_eq!(d("", "abc"), 3);
        assert_eq!(d("kitten", "sitting"), 3);
        assert_eq!(d("ca", "abc"), 3);
        assert_eq!(d("é", "e"), 1);
    }
}
