//! Bounded reading of untrusted input.
//!
//! Every byte Gebaar reads from outside (scripts, avatar files and the files they name,
//! gzip streams, glTF buffers, folders of scripts) comes through this crate, so that no
//! input can make a command grow without bound, wait on a device forever, or walk a
//! directory tree without end:
//!
//! * [`read`] reads a file, a pipe, a `/proc` file or standard input (the path `-`) through a
//!   byte limit: what is *read* is counted, not what the file system reports, and memory
//!   never grows past the limit (plus one byte).  Character and block devices and sockets
//!   are refused before they are opened; directories are refused.  A named FIFO is opened
//!   as Unix tools open it: the call waits until a writer opens the other end.
//! * [`gunzip`] decompresses gzip data through a limit on the decompressed size without
//!   holding more than [`GUNZIP_HOLD_BYTES`] of a stream that turns out too large, so a
//!   gzip bomb costs time proportional to the limit and almost no memory.
//! * [`walk`] lists the files under a folder in sorted order, following symbolic links,
//!   with limits on depth, entries examined, files kept and their total size, and a clear
//!   error for a symbolic-link loop.
//!
//! Errors are typed ([`ReadError`], [`WalkError`]) and display as one lower-case message
//! without the file name, ready to be wrapped in a `FILE: error: ...` diagnostic.
//!
//! This crate depends on nothing of Gebaar's, so every layer (the avatar loaders, the
//! notation readers, the CLI) may use it.

mod gzip;
mod read;
mod walk;

pub use gzip::{gunzip, is_gzip, GUNZIP_HOLD_BYTES};
pub use read::{display_name, is_stdin, read, read_from, ReadError, STDIN_NAME};
pub use walk::{walk, walk_with_metadata, Entry, Skipped, WalkError, WalkLimits, Walked};

/// A byte count in the largest binary unit it fills exactly or approximately
/// (`256 MiB`, `1 GiB`, `1000 bytes`), for messages.
pub fn human_bytes(n: u64) -> String {
    const UNITS: [(&str, u64); 3] = [("GiB", 1 << 30), ("MiB", 1 << 20), ("KiB", 1 << 10)];
    for (unit, size) in UNITS {
        if n >= size {
            return if n.is_multiple_of(size) {
                format!("{} {unit}", n / size)
            } else {
                format!("{:.1} {unit}", n as f64 / size as f64)
            };
        }
    }
    format!("{n} bytes")
}

#[cfg(test)]
mod tests {
    #[test]
    fn human_bytes_names_whole_units() {
        assert_eq!(super::human_bytes(256 << 20), "256 MiB");
        assert_eq!(super::human_bytes(1 << 30), "1 GiB");
        assert_eq!(super::human_bytes(1000), "1000 bytes");
        assert_eq!(super::human_bytes(1536), "1.5 KiB");
    }
}
