//! Gzip decompression through a limit on the decompressed size.

use crate::read::{read_from, ReadError};
use flate2::read::MultiGzDecoder;
use std::io::Read;

/// Whether `bytes` start with the gzip magic number.
pub fn is_gzip(bytes: &[u8]) -> bool {
    bytes.starts_with(&[0x1f, 0x8b])
}

/// The most decompressed bytes [`gunzip`] holds before it knows the stream's size: a longer
/// stream is first counted without being kept, then decompressed again into a buffer of its
/// exact size (or refused, if it is over the limit).
pub const GUNZIP_HOLD_BYTES: u64 = 64 << 20;

/// Decompresses gzip data (every member, as `gzip -d` does) and returns at most `limit`
/// bytes.  A stream that decompresses to more is refused as soon as the count passes the
/// limit, having held at most `min(limit, GUNZIP_HOLD_BYTES) + 1` bytes of it; a legitimate
/// stream longer than [`GUNZIP_HOLD_BYTES`] is decompressed twice (once to count).
pub fn gunzip(data: &[u8], limit: u64) -> Result<Vec<u8>, ReadError> {
    gunzip_holding(data, limit, GUNZIP_HOLD_BYTES)
}

fn gunzip_holding(data: &[u8], limit: u64, hold: u64) -> Result<Vec<u8>, ReadError> {
    let hold = limit.min(hold);
    let mut dec = MultiGzDecoder::new(data);
    match read_from(&mut dec, hold, 0) {
        Ok(bytes) => return Ok(bytes),
        Err(ReadError::TooLarge { .. }) if hold == limit => {
            return Err(ReadError::DecompressesTooLarge { limit })
        }
        Err(ReadError::TooLarge { .. }) => {}
        Err(ReadError::Io(e)) => return Err(ReadError::CorruptGzip(e)),
        Err(e) => return Err(e),
    }
    // Longer than what is held: count the rest without keeping it.
    let mut total = hold + 1;
    let mut chunk = vec![0u8; 256 << 10];
    loop {
        let n = dec.read(&mut chunk).map_err(ReadError::CorruptGzip)?;
        if n == 0 {
            break;
        }
        total += n as u64;
        if total > limit {
            return Err(ReadError::DecompressesTooLarge { limit });
        }
    }
    drop(chunk);
    // It fits: decompress again into a buffer of exactly its size.
    let mut out = Vec::new();
    out.try_reserve_exact(usize::try_from(total).unwrap_or(usize::MAX))
        .map_err(|_| ReadError::OutOfMemory { bytes: total })?;
    MultiGzDecoder::new(data)
        .take(total)
        .read_to_end(&mut out)
        .map_err(ReadError::CorruptGzip)?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use flate2::write::GzEncoder;
    use std::io::Write;

    fn gz(data: &[u8]) -> Vec<u8> {
        let mut e = GzEncoder::new(Vec::new(), flate2::Compression::fast());
        e.write_all(data).unwrap();
        e.finish().unwrap()
    }

    #[test]
    fn small_streams_round_trip() {
        let data = b"#VRML V2.0 utf8\nGroup {}\n".repeat(100);
        let z = gz(&data);
        assert!(is_gzip(&z));
        assert_eq!(gunzip(&z, 1 << 20).unwrap(), data);
        assert_eq!(gunzip(&z, data.len() as u64).unwrap(), data);
        let e = gunzip(&z, data.len() as u64 - 1).unwrap_err();
        assert!(matches!(e, ReadError::DecompressesTooLarge { .. }), "{e}");
    }

    #[test]
    fn several_members_are_all_read() {
        let mut z = gz(b"one ");
        z.extend(gz(b"two"));
        assert_eq!(gunzip(&z, 100).unwrap(), b"one two");
    }

    #[test]
    fn corrupt_data_says_so() {
        let mut z = gz(&[b'x'; 10_000]);
        z.truncate(z.len() / 2);
        let e = gunzip(&z, 1 << 20).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("gzip data is corrupt or truncated"),
            "{e}"
        );
    }

    /// A stream longer than what is held is counted, then decompressed again, exactly.
    #[test]
    fn streams_longer_than_the_hold_are_read_in_two_passes() {
        let hold = 100_000;
        let data: Vec<u8> = (0..hold + 12_345).map(|i| (i % 251) as u8).collect();
        let z = gz(&data);
        assert_eq!(gunzip_holding(&z, hold * 2, hold).unwrap(), data);
        assert_eq!(gunzip_holding(&z, hold + 12_345, hold).unwrap(), data);
        let e = gunzip_holding(&z, hold + 12_344, hold).unwrap_err();
        assert!(matches!(e, ReadError::DecompressesTooLarge { .. }), "{e}");
    }
}
