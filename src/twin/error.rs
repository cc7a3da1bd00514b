//! Why a run could not start.

use crate::scene::SceneError;

/// Why [`prepare`](super::prepare) could not make a run of a scene: the
/// scene is unusable for it (a point out of reach, a sensor too coarse for
/// its obstacles, a layout that does not fit). New kinds may be added: a
/// match on it needs a catch-all arm.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RunError {
    /// The scene, its layout or a setting of the run is unusable, as its
    /// one line says (file and field): bad input.
    #[error(transparent)]
    Input(#[from] SceneError),
}

impl RunError {
    /// Whether the input is at fault: every kind so far is.
    #[must_use]
    pub fn is_bad_input(&self) -> bool {
        matches!(self, RunError::Input(_))
    }
}
