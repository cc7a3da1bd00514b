//! Which build of armtwin is running, for files that must not be read by
//! another build.
//!
//! There are two, for a stated reason: a sweep's rows file is refused on
//! resume unless [`identity`] matches, a hash of the executable's bytes
//! taken once per sweep; the free-space tables' disk cache is read by
//! every `run` process, where hashing the tens of megabytes of the binary
//! would cost more than the table saves, so it keys on [`stamp`] (size
//! and modification time) instead. A false match of the stamp only reuses
//! a table the same source computed; a false match of the identity would
//! mix two builds' rows.

use std::fs::File;
use std::io::Read as _;
use std::path::Path;

/// This build's identity: the crate's version and a hash of the running
/// executable's bytes, so that a rebuilt binary (even of the same
/// version) is told apart from the one that wrote a sweep's rows.
pub fn identity() -> String {
    let version = env!("CARGO_PKG_VERSION");
    let hash = std::env::current_exe()
        .and_then(|exe| file_hash(&exe))
        .map(|h| format!("{h:016x}"))
        .unwrap_or_else(|_| "unknown".into());
    format!("{version}+{hash}")
}

/// FNV-1a over the file's 8-byte words, read a megabyte at a time (an
/// executable is tens of them: a sweep should not hold it in memory).
fn file_hash(path: &Path) -> std::io::Result<u64> {
    let mut file = File::open(path)?;
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut mix = |word: u64| {
        h ^= word;
        h = h.wrapping_mul(0x0100_0000_01b3);
    };
    let mut buf = vec![0u8; 1 << 20];
    loop {
        // Fill the buffer whole (short reads happen), so that words fall on
        // the same boundaries whatever the reads return.
        let mut filled = 0;
        while filled < buf.len() {
            match file.read(&mut buf[filled..])? {
                0 => break,
                n => filled += n,
            }
        }
        let mut words = buf[..filled].chunks_exact(8);
        for w in &mut words {
            mix(u64::from_le_bytes(w.try_into().expect("8 bytes")));
        }
        for &b in words.remainder() {
            mix(u64::from(b));
        }
        if filled < buf.len() {
            return Ok(h);
        }
    }
}

/// A cheap stand-in for [`identity`]: the version, and the running
/// executable's size and modification time (changed by every rebuild),
/// for the free-space tables' disk cache.
pub fn stamp() -> String {
    let version = env!("CARGO_PKG_VERSION");
    let stamp = std::env::current_exe()
        .and_then(std::fs::metadata)
        .map(|m| {
            let modified = m
                .modified()
                .ok()
                .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
                .map_or(0, |d| d.as_nanos());
            format!("{}-{modified}", m.len())
        })
        .unwrap_or_else(|_| "unknown".into());
    format!("{version}+{stamp}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rebuilt_file_hashes_differently_and_the_same_file_alike() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a");
        // Longer than one read, so that the words cross the buffer's end.
        let mut bytes: Vec<u8> = (0..(3 << 20) + 5).map(|i| (i * 7 % 251) as u8).collect();
        std::fs::write(&a, &bytes).unwrap();
        let first = file_hash(&a).unwrap();
        assert_eq!(file_hash(&a).unwrap(), first);
        bytes[(2 << 20) + 3] ^= 1;
        std::fs::write(&a, &bytes).unwrap();
        assert_ne!(file_hash(&a).unwrap(), first);
    }
}
