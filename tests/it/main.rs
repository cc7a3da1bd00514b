//! armtwin's integration tests, one binary (as ripgrep's `tests/` are):
//! the library and the release binary are linked once, not once per file.
//! Each module is one area; what several of them need (the binary, the
//! shipped scenes, the outside tools) is in `util.rs`.

mod bad_input;
mod baseline;
mod batch;
mod calibrate;
mod custom;
mod docs;
mod moving;
mod mutation;
mod ompl;
mod planning;
mod recording;
mod resume;
mod scene_fuzz;
mod sensing;
mod shapes;
mod twin;
mod urdf;
mod util;
mod vary;
mod verdicts;
