//! Files, pipes and standard input read through a byte limit.

use crate::human_bytes;
use std::fmt;
use std::fs::File;
use std::io::{self, Read};
use std::path::Path;

/// How standard input is named in messages.
pub const STDIN_NAME: &str = "<stdin>";

/// Whether `path` means standard input (`-`).
pub fn is_stdin(path: &Path) -> bool {
    path.as_os_str() == "-"
}

/// The name of an input for messages: the path as given, or [`STDIN_NAME`] for `-`.
pub fn display_name(path: &Path) -> String {
    if is_stdin(path) {
        STDIN_NAME.to_string()
    } else {
        path.display().to_string()
    }
}

/// Why an input was not read.
#[derive(Debug)]
pub enum ReadError {
    /// Opening or reading failed (missing file, no permission, I/O error).
    Io(io::Error),
    /// The path names a directory.
    Directory,
    /// A character device, block device or socket (`/dev/zero`, a disk, a terminal): never
    /// opened, since reading it may have effects or never end.
    Device(&'static str),
    /// More bytes than the limit.  `size` is the file system's size when that alone showed
    /// it; `None` when the bytes were counted as they were read (pipes, `/proc`, stdin).
    TooLarge { limit: u64, size: Option<u64> },
    /// Gzip data that does not decompress.
    CorruptGzip(io::Error),
    /// Gzip data that decompresses to more than the limit.
    DecompressesTooLarge { limit: u64 },
    /// Memory for the bytes read so far could not be had.
    OutOfMemory { bytes: u64 },
}

impl fmt::Display for ReadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ReadError::Io(e) => write!(f, "cannot read: {e}"),
            ReadError::Directory => write!(f, "is a directory, not a file"),
            ReadError::Device(kind) => write!(
                f,
                "is a {kind}, not a file; devices are not read (give a file, a pipe or `-` for standard input)"
            ),
            ReadError::TooLarge {
                limit,
                size: Some(size),
            } => write!(
                f,
                "file is {size} bytes, more than the limit of {limit} bytes ({})",
                human_bytes(*limit)
            ),
            ReadError::TooLarge { limit, size: None } => write!(
                f,
                "input is more than the limit of {limit} bytes ({}); reading stopped there",
                human_bytes(*limit)
            ),
            ReadError::CorruptGzip(e) => write!(f, "gzip data is corrupt or truncated: {e}"),
            ReadError::DecompressesTooLarge { limit } => write!(
                f,
                "gzip data decompresses to more than the limit of {limit} bytes ({}); decompression stopped there",
                human_bytes(*limit)
            ),
            ReadError::OutOfMemory { bytes } => write!(
                f,
                "not enough memory to hold {} of input",
                human_bytes(*bytes)
            ),
        }
    }
}

impl std::error::Error for ReadError {}

/// The kind of a special file that is never read, if `meta` is one.
fn device_kind(meta: &std::fs::Metadata) -> Option<&'static str> {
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

/// Reads a whole input: the file at `path`, or standard input when `path` is `-`.  At most
/// `limit` bytes are accepted, counted as they are read; a regular file whose reported size
/// is already over the limit is refused without reading.  See the crate documentation for
/// devices, directories and FIFOs.
pub fn read(path: &Path, limit: u64) -> Result<Vec<u8>, ReadError> {
    if is_stdin(path) {
        return read_stdin(limit);
    }
    // Follow symbolic links, look before opening: opening a device may have effects.
    let meta = std::fs::metadata(path).map_err(ReadError::Io)?;
    if meta.is_dir() {
        return Err(ReadError::Directory);
    }
    if let Some(kind) = device_kind(&meta) {
        return Err(ReadError::Device(kind));
    }
    let file = File::open(path).map_err(ReadError::Io)?;
    // Look again at what was opened (the path may have been swapped in between).
    let meta = file.metadata().map_err(ReadError::Io)?;
    if meta.is_dir() {
        return Err(ReadError::Directory);
    }
    if let Some(kind) = device_kind(&meta) {
        return Err(ReadError::Device(kind));
    }
    let hint = if meta.is_file() {
        if meta.len() > limit {
            return Err(ReadError::TooLarge {
                limit,
                size: Some(meta.len()),
            });
        }
        meta.len()
    } else {
        0
    };
    #[cfg(unix)]
    if meta.is_file() && hint >= SPLIT_FROM_BYTES {
        if let Some(buf) = read_split(&file, hint)? {
            return Ok(buf);
        }
        // The file changed size while it was read: read it again as a stream.
        let mut file = file;
        io::Seek::seek(&mut file, io::SeekFrom::Start(0)).map_err(ReadError::Io)?;
        return read_from(file, limit, hint);
    }
    read_from(file, limit, hint)
}

/// Regular files at least this long are read in two halves at once.
#[cfg(unix)]
const SPLIT_FROM_BYTES: u64 = 8 << 20;

/// A regular file of `size` bytes read in two halves, one on a second thread: the copy
/// out of the page cache and the faults of fresh memory it takes are a tenth of a big
/// avatar's load.  `None` when the file turns out shorter or longer than `size`.
#[cfg(unix)]
fn read_split(file: &File, size: u64) -> Result<Option<Vec<u8>>, ReadError> {
    use std::os::unix::fs::FileExt;
    let n = to_usize(size);
    // Whether the memory can be had, asked without aborting; then taken zeroed, so that
    // its pages are first touched by the thread that reads into them (zeroing it here
    // would fault them all in on this one).
    Vec::<u8>::new()
        .try_reserve_exact(n)
        .map_err(|_| ReadError::OutOfMemory { bytes: size })?;
    let mut buf = vec![0u8; n];
    let (a, b) = buf.split_at_mut(n / 2);
    let whole = |part: &mut [u8], at: u64| -> io::Result<bool> {
        match file.read_exact_at(part, at) {
            Ok(()) => Ok(true),
            Err(e) if e.kind() == io::ErrorKind::UnexpectedEof => Ok(false),
            Err(e) => Err(e),
        }
    };
    let (first, second) = std::thread::scope(|s| {
        let Ok(other) = std::thread::Builder::new()
            .name("read".into())
            .spawn_scoped(s, || whole(b, (n / 2) as u64))
        else {
            // No thread to be had: read as a stream.
            return (Ok(false), Ok(false));
        };
        let first = whole(a, 0);
        (first, other.join().unwrap_or(Ok(false)))
    });
    if !(first.map_err(ReadError::Io)? && second.map_err(ReadError::Io)?) {
        return Ok(None);
    }
    let mut probe = [0u8; 1];
    match file.read_at(&mut probe, size) {
        Ok(0) => Ok(Some(buf)),
        Ok(_) => Ok(None),
        Err(e) => Err(ReadError::Io(e)),
    }
}

/// Standard input: when it is a regular file (`< file`), its size decides at once as for a
/// path; a pipe or terminal is counted as read.
fn read_stdin(limit: u64) -> Result<Vec<u8>, ReadError> {
    #[cfg(unix)]
    {
        use std::os::fd::AsFd;
        if let Ok(fd) = io::stdin().as_fd().try_clone_to_owned() {
            let file = File::from(fd);
            if let Ok(meta) = file.metadata() {
                if meta.is_dir() {
                    return Err(ReadError::Directory);
                }
                if let Some(kind) = device_kind(&meta) {
                    // A terminal is read (someone typing); other devices are not.
                    if kind != "character device" || !is_terminal(&file) {
                        return Err(ReadError::Device(kind));
                    }
                }
                if meta.is_file() {
                    if meta.len() > limit {
                        return Err(ReadError::TooLarge {
                            limit,
                            size: Some(meta.len()),
                        });
                    }
                    return read_from(file, limit, meta.len());
                }
            }
        }
    }
    read_from(io::stdin().lock(), limit, 0)
}

#[cfg(unix)]
fn is_terminal(f: &File) -> bool {
    use std::io::IsTerminal;
    f.is_terminal()
}

/// First allocation when the size is unknown.
const FIRST_CHUNK: usize = 64 << 10;

/// Reads `reader` to its end, accepting at most `limit` bytes.  `size_hint` (a regular
/// file's reported size, or 0) sizes the first allocation; the buffer then grows by doubling
/// but never past `limit + 1` bytes, and a failed allocation is an error, not an abort.
pub fn read_from(mut reader: impl Read, limit: u64, size_hint: u64) -> Result<Vec<u8>, ReadError> {
    // One byte past the limit tells "exactly the limit" from "more".
    let cap = limit.saturating_add(1);
    let first = if size_hint > 0 {
        size_hint.saturating_add(1).min(cap)
    } else {
        (FIRST_CHUNK as u64).min(cap)
    };
    let mut buf: Vec<u8> = Vec::new();
    buf.try_reserve_exact(to_usize(first))
        .map_err(|_| ReadError::OutOfMemory { bytes: first })?;
    loop {
        if buf.len() == buf.capacity() {
            let len = buf.len() as u64;
            if len >= cap {
                break;
            }
            let target = len.saturating_mul(2).max(FIRST_CHUNK as u64).min(cap);
            buf.try_reserve_exact(to_usize(target - len))
                .map_err(|_| ReadError::OutOfMemory { bytes: target })?;
        }
        let room = (buf.capacity() - buf.len()) as u64;
        // `take` stops `read_to_end` at the spare capacity, so it never reallocates.
        let n = (&mut reader)
            .take(room)
            .read_to_end(&mut buf)
            .map_err(ReadError::Io)?;
        if (n as u64) < room {
            break; // end of input
        }
    }
    if buf.len() as u64 > limit {
        return Err(ReadError::TooLarge { limit, size: None });
    }
    Ok(buf)
}

fn to_usize(n: u64) -> usize {
    usize::try_from(n).unwrap_or(usize::MAX)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("gebaar-bounded-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn reads_up_to_and_including_the_limit() {
        let data = vec![7u8; 1000];
        assert_eq!(read_from(&data[..], 1000, 0).unwrap(), data);
        let e = read_from(&data[..], 999, 0).unwrap_err();
        assert!(
            matches!(
                e,
                ReadError::TooLarge {
                    limit: 999,
                    size: None
                }
            ),
            "{e}"
        );
        assert_eq!(read_from(&b""[..], 0, 0).unwrap(), b"");
    }

    /// A big file is read in two halves; a file that is not the size it was said to be
    /// (grown or shrunk since its size was asked) is not taken from the halves, and
    /// `read` then reads it as a stream.
    #[cfg(unix)]
    #[test]
    fn big_files_are_read_in_halves_and_a_changed_size_is_seen() {
        let d = scratch("split");
        let p = d.join("big");
        let data: Vec<u8> = (0..SPLIT_FROM_BYTES as usize + 12_345)
            .map(|i| (i * 7 % 251) as u8)
            .collect();
        std::fs::write(&p, &data).unwrap();
        assert!(read(&p, u64::MAX).unwrap() == data);
        let f = File::open(&p).unwrap();
        let n = data.len() as u64;
        assert!(read_split(&f, n).unwrap().is_some_and(|b| b == data));
        assert!(read_split(&f, n - 1).unwrap().is_none(), "longer than said");
        assert!(
            read_split(&f, n + 1).unwrap().is_none(),
            "shorter than said"
        );
        // Over the limit by its size: refused before it is read.
        assert!(matches!(
            read(&p, n - 1),
            Err(ReadError::TooLarge { size: Some(_), .. })
        ));
        let _ = std::fs::remove_dir_all(&d);
    }

    /// A reader that never ends stops at the limit, holding at most limit + 1 bytes.
    #[test]
    fn an_endless_reader_stops_at_the_limit() {
        let limit = 5 << 20;
        let e = read_from(io::repeat(0), limit, 0).unwrap_err();
        assert!(
            e.to_string()
                .contains("more than the limit of 5242880 bytes (5 MiB)"),
            "{e}"
        );
    }

    /// A wrong size hint (a /proc file says 0, a growing file says less) changes nothing.
    #[test]
    fn the_size_hint_only_sizes_the_first_allocation() {
        let data: Vec<u8> = (0..300_000u32).map(|i| i as u8).collect();
        assert_eq!(read_from(&data[..], 1 << 20, 10).unwrap(), data);
        assert_eq!(read_from(&data[..], 1 << 20, 1 << 40).unwrap(), data);
    }

    #[cfg(unix)]
    #[test]
    fn devices_and_directories_are_refused_unopened() {
        let e = read(Path::new("/dev/zero"), 1 << 20).unwrap_err();
        assert_eq!(
            e.to_string(),
            "is a character device, not a file; devices are not read (give a file, a pipe or `-` for standard input)"
        );
        let e = read(Path::new("/"), 1 << 20).unwrap_err();
        assert!(matches!(e, ReadError::Directory));
    }

    #[test]
    fn a_sparse_file_over_the_limit_is_refused_by_its_size() {
        let d = scratch("sparse");
        let p = d.join("big");
        let f = File::create(&p).unwrap();
        f.set_len(2_000_000_000).unwrap();
        let e = read(&p, 1 << 20).unwrap_err();
        assert!(
            matches!(
                e,
                ReadError::TooLarge {
                    size: Some(2_000_000_000),
                    ..
                }
            ),
            "{e}"
        );
        std::fs::remove_dir_all(&d).unwrap();
    }

    /// `/proc` files report size 0 and are read through the limit.
    #[cfg(target_os = "linux")]
    #[test]
    fn proc_files_are_read_through_the_limit() {
        let text = read(Path::new("/proc/self/status"), 1 << 20).unwrap();
        assert!(text.starts_with(b"Name:"));
        let e = read(Path::new("/proc/self/status"), 10).unwrap_err();
        assert!(
            matches!(
                e,
                ReadError::TooLarge {
                    limit: 10,
                    size: None
                }
            ),
            "{e}"
        );
    }

    #[test]
    fn missing_files_say_why() {
        let e = read(Path::new("/nonexistent/x"), 10).unwrap_err();
        assert!(e.to_string().starts_with("cannot read: "), "{e}");
        assert_eq!(display_name(Path::new("-")), "<stdin>");
        assert_eq!(display_name(Path::new("a/b")), "a/b");
    }
}
