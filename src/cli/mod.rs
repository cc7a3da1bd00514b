//! The command layer: what the command line's flags mean, turned into the
//! library's own types. Nothing outside the commands needs this module;
//! a program that uses armtwin as a library makes its own
//! [`rerun::RecordingStream`] and hands it to [`crate::record::Recorder::new`].

pub mod record;
pub mod urdf;
