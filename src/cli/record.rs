//! Where `run` records to: `--save FILE`, `--connect [URL]`, `--spawn`,
//! `--no-record`, or by default `runs/<scene name>.rrd`. The flags only
//! choose a [`RecordingStream`]; what is recorded is [`Recorder`]'s
//! business.

use armtwin::record::{self, RecordError, Recorder};
use rerun::RecordingStream;
use std::net::{TcpStream, ToSocketAddrs};
use std::path::PathBuf;
use std::time::Duration;

/// Default URL of `--connect` (Rerun's own default).
pub const DEFAULT_CONNECT_URL: &str = "rerun+http://127.0.0.1:9876/proxy";
/// How long a run waits at its end for a live viewer to take the data: a
/// viewer that stops reading must not keep the process alive.
const NETWORK_FLUSH_TIMEOUT: Duration = Duration::from_secs(10);

/// Where a recording goes: built from CLI flags with Rerun's semantics.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct RecordArgs {
    /// Save the recording to this .rrd file (default: runs/<scene name>.rrd).
    #[arg(long, value_name = "FILE.rrd")]
    pub save: Option<PathBuf>,
    /// Stream to a running Rerun viewer (default URL rerun+http://127.0.0.1:9876/proxy).
    #[arg(long, value_name = "URL", num_args = 0..=1, default_missing_value = DEFAULT_CONNECT_URL)]
    pub connect: Option<String>,
    /// Start a Rerun viewer and stream to it.
    #[arg(long)]
    pub spawn: bool,
    /// Record nothing (for benchmarks).
    #[arg(long)]
    pub no_record: bool,
}

/// Why the flags give no recording. Every variant is bad input (exit code
/// 2), and its message is one line naming the flag or the file.
#[derive(Debug, thiserror::Error)]
pub enum SinkError {
    /// `--no-record` together with a sink flag.
    #[error("--no-record conflicts with {flag}: give one of them")]
    NoRecordConflict {
        /// The sink flag given with it.
        flag: &'static str,
    },
    /// More than one sink flag.
    #[error("{} conflict: a recording goes to one place, give only one of them", flags.join(" and "))]
    Conflict {
        /// The sink flags given, in the order of `--help`.
        flags: Vec<&'static str>,
    },
    /// `--connect` could not reach a viewer at this URL.
    #[error("--connect {url}: {source}")]
    Connect {
        /// The URL as used.
        url: String,
        /// What Rerun said.
        source: rerun::RecordingStreamError,
    },
    /// Nothing listens at `--connect`'s address: the run would wait for
    /// a viewer that never takes the recording, and lose it.
    #[error(
        "--connect {url}: no Rerun viewer is listening at {address} ({source}); \
         start one with `rerun`, or give --spawn"
    )]
    NoViewer {
        /// The URL as given.
        url: String,
        /// The host and port it names.
        address: String,
        /// What the connection attempt said.
        source: std::io::Error,
    },
    /// `--spawn` could not start a viewer. Rerun's own message is a page
    /// of install advice; the first line says what happened, and the rest
    /// is ours, in one line.
    #[error(
        "--spawn: cannot start the Rerun viewer ({}); it is the `rerun` program \
         from `pip install rerun-sdk=={}`",
        first_line(source),
        rerun::build_info().version
    )]
    Spawn {
        /// What Rerun said.
        source: rerun::RecordingStreamError,
    },
    /// The recording file could not be opened.
    #[error(transparent)]
    File(#[from] RecordError),
}

impl RecordArgs {
    /// The default recording file of scene `scene_name`: `runs/<name>.rrd`.
    #[must_use]
    pub fn default_path(scene_name: &str) -> PathBuf {
        record::default_path(scene_name)
    }

    /// Opens the sink for scene `scene_name` and hands it to
    /// [`Recorder::new`]; returns the recorder and, for file sinks, the path
    /// (the caller prints it). Creates `runs/` (or the `--save` file's
    /// folder) if needed.
    pub fn open(&self, scene_name: &str) -> Result<(Recorder, Option<PathBuf>), SinkError> {
        let mut flags = Vec::new();
        if self.save.is_some() {
            flags.push("--save");
        }
        if self.connect.is_some() {
            flags.push("--connect");
        }
        if self.spawn {
            flags.push("--spawn");
        }
        if self.no_record {
            if let Some(&flag) = flags.first() {
                return Err(SinkError::NoRecordConflict { flag });
            }
            return Ok((Recorder::disabled(), None));
        }
        if flags.len() > 1 {
            return Err(SinkError::Conflict { flags });
        }
        let live = |stream: RecordingStream| {
            Recorder::new(stream).with_flush_timeout(NETWORK_FLUSH_TIMEOUT)
        };
        if let Some(url) = &self.connect {
            let url = if url.trim().is_empty() {
                DEFAULT_CONNECT_URL
            } else {
                url.as_str()
            };
            // The SDK connects in the background and keeps the data until
            // it gives up; ask first (before a stream exists that would wait
            // for it too), so that a viewer that is not there is one line
            // now rather than a silent wait and a lost recording.
            viewer_listens(url)?;
            let stream = record::stream_builder(scene_name)
                .connect_grpc_opts(url)
                .map_err(|source| SinkError::Connect {
                    url: url.to_string(),
                    source,
                })?;
            return Ok((live(stream), None));
        }
        if self.spawn {
            let stream = record::stream_builder(scene_name)
                .spawn()
                .map_err(|source| SinkError::Spawn { source })?;
            return Ok((live(stream), None));
        }
        let path = self
            .save
            .clone()
            .unwrap_or_else(|| Self::default_path(scene_name));
        let stream = record::file_stream(&path, scene_name)?;
        Ok((Recorder::new(stream), Some(path)))
    }
}

/// The first line of `error`'s message, without its closing full stop.
fn first_line(error: &dyn std::fmt::Display) -> String {
    let text = error.to_string();
    let line = text
        .lines()
        .map(str::trim)
        .find(|l| !l.is_empty())
        .unwrap_or("");
    line.trim_end_matches('.').to_string()
}

/// How long `--connect` waits for a viewer to answer before it is taken
/// to be absent.
const CONNECT_CHECK_TIMEOUT: Duration = Duration::from_secs(2);

/// Whether something accepts connections at the address of the viewer
/// URL `url`; a URL that is not one is left to the SDK to refuse.
fn viewer_listens(url: &str) -> Result<(), SinkError> {
    let Ok(proxy) = url.parse::<rerun::external::re_uri::ProxyUri>() else {
        // Not a proxy URL the SDK would have taken: nothing to ask.
        return Ok(());
    };
    let origin = &proxy.origin;
    let address = format!("{}:{}", origin.format_host(), origin.port);
    let no_viewer = |source| SinkError::NoViewer {
        url: url.to_string(),
        address: address.clone(),
        source,
    };
    let mut last = std::io::Error::from(std::io::ErrorKind::AddrNotAvailable);
    for addr in address.to_socket_addrs().map_err(no_viewer)? {
        match TcpStream::connect_timeout(&addr, CONNECT_CHECK_TIMEOUT) {
            Ok(_) => return Ok(()),
            Err(e) => last = e,
        }
    }
    Err(no_viewer(last))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    #[test]
    fn flags_choose_one_sink() {
        let no = RecordArgs {
            no_record: true,
            ..Default::default()
        };
        let (rec, path) = no.open("x").unwrap();
        assert!(!rec.is_enabled() && path.is_none());

        let both = RecordArgs {
            no_record: true,
            save: Some("a.rrd".into()),
            ..Default::default()
        };
        let err = both.open("x").unwrap_err().to_string();
        assert!(
            err.contains("--no-record") && err.contains("--save"),
            "{err}"
        );

        let two = RecordArgs {
            save: Some("a.rrd".into()),
            spawn: true,
            ..Default::default()
        };
        let err = two.open("x").unwrap_err().to_string();
        assert!(err.contains("--save") && err.contains("--spawn"), "{err}");

        let bad = RecordArgs {
            connect: Some("http://not-a-rerun-url".into()),
            ..Default::default()
        };
        let err = bad.open("x").unwrap_err();
        assert!(matches!(err, SinkError::Connect { .. }), "{err:?}");
        assert!(err.to_string().contains("--connect"), "{err}");

        assert_eq!(
            RecordArgs::default_path("seed"),
            Path::new("runs").join("seed.rrd")
        );
    }

    #[test]
    fn a_page_of_advice_becomes_its_first_line() {
        let advice = "Failed to find Rerun Viewer executable in PATH.\n\n    You can install it:\n    * via pip\n";
        assert_eq!(
            first_line(&advice),
            "Failed to find Rerun Viewer executable in PATH"
        );
    }

    #[test]
    fn connect_asks_whether_a_viewer_listens() {
        let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        let port = listener.local_addr().unwrap().port();
        let url = format!("rerun+http://127.0.0.1:{port}/proxy");
        viewer_listens(&url).expect("something listens");

        drop(listener);
        let err = viewer_listens(&url).unwrap_err();
        assert!(matches!(err, SinkError::NoViewer { .. }), "{err:?}");
        let text = err.to_string();
        assert!(
            text.starts_with("--connect ") && text.contains(&format!("127.0.0.1:{port}")),
            "{text}"
        );
    }

    #[test]
    fn save_creates_the_folder_and_returns_the_path() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("deeper/runs/s.rrd");
        let args = RecordArgs {
            save: Some(file.clone()),
            ..Default::default()
        };
        let (rec, path) = args.open("s").unwrap();
        assert_eq!(path.as_deref(), Some(file.as_path()));
        rec.event(armtwin::report::Level::Info, "hello");
        rec.finish();
        assert!(file.is_file());
    }
}
