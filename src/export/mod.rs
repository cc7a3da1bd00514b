//! The twin's models in the formats other robotics tools read. Each
//! exporter takes the library's own plain structs (a validated
//! [`Scene`](crate::scene::Scene)) and returns text; the command layer
//! decides where it goes, through [`write_atomically`].
//!
//! | module | what |
//! |---|---|
//! | [`urdf`] | the arm as a URDF robot description (ROS, MoveIt, Gazebo, Rerun) |

pub mod urdf;

use crate::error::Error;
use std::io::Write;
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};

/// Writes `text` to `path` so that the file is either whole or not there:
/// the text goes to a hidden file beside it, which is renamed over `path`
/// only once it is complete. A reader (or a CI step) that finds the file
/// can trust it, and a failure leaves no truncated export behind.
///
/// A path that cannot be written is bad input (exit code 2): the user
/// named it, and the one line says which file and why.
pub fn write_atomically(path: &Path, text: &str) -> Result<(), Error> {
    let bad = |what: &'static str, e: std::io::Error| Error::Output {
        path: path.to_path_buf(),
        what,
        source: Box::new(e),
    };
    let Some(name) = path.file_name() else {
        return Err(bad("cannot write", std::io::ErrorKind::InvalidInput.into()));
    };
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty());
    if let Some(dir) = dir {
        std::fs::create_dir_all(dir).map_err(|e| bad("cannot create its folder", e))?;
    }
    // Beside the target, not in the system's temporary folder: a rename is
    // only atomic within one file system. The process id and a counter keep
    // concurrent writers (a batch job's shards) from sharing a name.
    static NEXT: AtomicU64 = AtomicU64::new(0);
    let temp = dir.unwrap_or(Path::new(".")).join(format!(
        ".{}.{}.{}.tmp",
        name.to_string_lossy(),
        std::process::id(),
        NEXT.fetch_add(1, Ordering::Relaxed)
    ));
    let written = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&temp)
        .and_then(|mut f| {
            f.write_all(text.as_bytes())?;
            f.sync_all()
        })
        .and_then(|()| std::fs::rename(&temp, path));
    written.map_err(|e| {
        let _ = std::fs::remove_file(&temp);
        bad("cannot write", e)
    })
}
