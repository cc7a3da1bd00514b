//! The twin's models in the formats other robotics tools read. Each
//! exporter takes the library's own plain structs (a validated
//! [`Scene`](crate::scene::Scene)) and returns text; the command layer
//! decides where it goes, through [`write_atomically`].
//!
//! | module | what |
//! |---|---|
//! | [`urdf`] | the arm as a URDF robot description (ROS, MoveIt, Gazebo, Rerun) |

pub mod urdf;

use std::io::Write;
use std::path::Path;
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};

/// Why an output file could not be written. Its message names the path.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum WriteError {
    /// An output file could not be written.
    #[error("{}: cannot write: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// An output file the user named cannot be written where they asked
    /// (`urdf --out`, ...): bad input, since the path is what to fix.
    #[error("{}: {what}: {source}", path.display())]
    Output {
        /// The file.
        path: PathBuf,
        /// What could not be done ("cannot write", "cannot create its folder").
        what: &'static str,
        /// What went wrong.
        source: Box<dyn std::error::Error + Send + Sync>,
    },
}

impl WriteError {
    /// Whether the path the caller gave is at fault ([`WriteError::Output`]),
    /// as opposed to a write failing on a good path.
    #[must_use]
    pub fn is_bad_input(&self) -> bool {
        matches!(self, WriteError::Output { .. })
    }
}

/// Writes `contents` to `path` so that the file is either whole or not
/// there: the bytes go to a hidden file beside it, which is renamed over
/// `path` only once it is complete. A reader (or a CI step) that finds the
/// file can trust it, and a failure leaves no truncated export behind.
///
/// A path that cannot be written is bad input (exit code 2): the user
/// named it, and the one line says which file and why.
pub fn write_atomically(path: &Path, contents: impl AsRef<[u8]>) -> Result<(), WriteError> {
    write_whole(path, contents.as_ref()).map_err(|failure| {
        let (what, e) = match failure {
            Failure::Folder(e) => ("cannot create its folder", e),
            Failure::File(e) => ("cannot write", e),
        };
        WriteError::Output {
            path: path.to_path_buf(),
            what,
            source: Box::new(e),
        }
    })
}

/// Writes a batch's result to `path` as [`write_atomically`] does, after
/// the work is done. Its path was checked before the work began
/// ([`check_writable`]), so a failure here is good input that could not
/// be finished (a full disk, a folder removed meanwhile): exit code 1.
pub fn write_result(path: &Path, contents: impl AsRef<[u8]>) -> Result<(), WriteError> {
    // `WriteError::Write` says "cannot write" itself.
    write_whole(path, contents.as_ref()).map_err(|failure| WriteError::Write {
        path: path.to_path_buf(),
        source: match failure {
            Failure::Folder(e) => format!("cannot create its folder: {e}").into(),
            Failure::File(e) => Box::new(e),
        },
    })
}

/// `image` as the bytes of a PNG file, for the writes above (which then
/// write it whole or not at all).
pub fn png(image: &image::RgbImage) -> Result<Vec<u8>, image::ImageError> {
    let mut png = std::io::Cursor::new(Vec::new());
    image.write_to(&mut png, image::ImageFormat::Png)?;
    Ok(png.into_inner())
}

/// Checks, before a batch starts, that `path` can be written: its folder
/// is made if needed, and a file can be created there. A path that cannot
/// is bad input ([`WriteError::Output`]), found before a long sweep is spent
/// rather than after.
pub fn check_writable(path: &Path) -> Result<(), WriteError> {
    let bad = |what: &'static str, e: &dyn std::fmt::Display| WriteError::Output {
        path: path.to_path_buf(),
        what,
        source: e.to_string().into(),
    };
    if path.file_name().is_none() || path.is_dir() {
        return Err(bad("cannot write", &"it is a folder, not a file"));
    }
    let dir = folder_of(path);
    std::fs::create_dir_all(dir).map_err(|e| bad("cannot create its folder", &e))?;
    let probe = temp_beside(path);
    std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)
        .map_err(|e| bad("cannot write", &e))?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

/// The folder `path` goes in (`.` for a bare file name).
fn folder_of(path: &Path) -> &Path {
    path.parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
}

/// A hidden file name beside `path`, not in the system's temporary folder:
/// a rename is only atomic within one file system. The process id and a
/// counter keep concurrent writers (a batch job's shards) from sharing a
/// name.
fn temp_beside(path: &Path) -> std::path::PathBuf {
    static NEXT: AtomicU64 = AtomicU64::new(0);
    let name = path.file_name().unwrap_or_default().to_string_lossy();
    folder_of(path).join(format!(
        ".{name}.{}.{}.tmp",
        std::process::id(),
        NEXT.fetch_add(1, Ordering::Relaxed)
    ))
}

/// What the atomic write could not do.
enum Failure {
    /// Make the file's folder.
    Folder(std::io::Error),
    /// Write the file.
    File(std::io::Error),
}

/// [`write_result`] for contents made as they are written: `write` gets
/// the (buffered) file, so that a long sweep's result is never held whole.
pub fn write_result_with(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), WriteError> {
    write_whole_with(path, write).map_err(|failure| WriteError::Write {
        path: path.to_path_buf(),
        source: match failure {
            Failure::Folder(e) => format!("cannot create its folder: {e}").into(),
            Failure::File(e) => Box::new(e),
        },
    })
}

/// The atomic write.
fn write_whole(path: &Path, contents: &[u8]) -> Result<(), Failure> {
    write_whole_with(path, |f| f.write_all(contents))
}

/// The atomic write, of what `write` writes.
fn write_whole_with(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), Failure> {
    if path.file_name().is_none() {
        return Err(Failure::File(std::io::ErrorKind::InvalidInput.into()));
    }
    std::fs::create_dir_all(folder_of(path)).map_err(Failure::Folder)?;
    let temp = temp_beside(path);
    let written = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&temp)
        .and_then(|f| {
            let mut buffered = std::io::BufWriter::new(f);
            write(&mut buffered)?;
            buffered
                .into_inner()
                .map_err(std::io::IntoInnerError::into_error)?
                .sync_all()
        })
        .and_then(|()| std::fs::rename(&temp, path));
    written.map_err(|e| {
        let _ = std::fs::remove_file(&temp);
        Failure::File(e)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_path_that_cannot_be_written_is_the_inputs_fault_before_the_work_and_the_jobs_after() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("a-file");
        std::fs::write(&file, "not a folder").unwrap();
        let under = file.join("out.json");

        let before = check_writable(&under).unwrap_err();
        assert!(before.is_bad_input(), "{before}");
        let text = before.to_string();
        assert!(text.starts_with(&format!("{}: cannot create its folder: ", under.display())));

        assert!(write_atomically(&under, "x").unwrap_err().is_bad_input());
        let after = write_result(&under, "x").unwrap_err();
        assert!(!after.is_bad_input());
        let text = after.to_string();
        assert!(text.contains("cannot create its folder"), "{text}");
        assert_eq!(text.matches("cannot write").count(), 1, "{text}");

        // The file itself cannot be written: a folder stands where it goes.
        let folder = dir.path().join("a-folder");
        std::fs::create_dir(&folder).unwrap();
        let text = write_result(&folder, "x").unwrap_err().to_string();
        assert_eq!(text.matches("cannot write").count(), 1, "{text}");

        // A folder is not a file.
        assert!(check_writable(dir.path()).is_err());
    }

    #[test]
    fn a_writable_path_is_checked_without_a_trace_and_written_whole() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("new/folder/out.csv");
        check_writable(&path).unwrap();
        assert!(!path.exists(), "the check writes no file");
        write_result(&path, "a,b\n").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "a,b\n");
        let names: Vec<_> = std::fs::read_dir(path.parent().unwrap())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, ["out.csv"], "no temporary file is left");
    }
}
