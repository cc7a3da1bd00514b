//! The command layer: what the command line's flags mean, turned into the
//! library's own types, and what each command prints. No module outside
//! this one (and `main.rs`) knows of clap; a program that uses armtwin as
//! a library builds the option structs itself and makes its own
//! [`rerun::RecordingStream`] for [`crate::record::Recorder::new`].

pub mod check;
pub mod generate;
pub mod merge;
pub mod record;
pub mod sweep;
pub mod values;
