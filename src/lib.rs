//! # armtwin
//!
//! A physics-simulated digital twin of a three-link pick-and-place arm.
//!
//! Data flows one way: a [`scene`] file is validated; [`vision`] turns the
//! camera's view of the calibration markers into a homography and finds the
//! pick point A and the place point B on the table; [`kinematics`] turns
//! them into every joint configuration that reaches them; [`planning`]
//! searches a joint lattice under the free-space assumption, knowing only
//! what the [`twin`]'s sensor has reported of the hidden obstacles, while the
//! twin moves the arm in a Rapier world; [`record`] streams every step to
//! Rerun and [`report`] says what happened; [`export`] writes the scene's
//! arm in other tools' formats (URDF). [`batch`] runs many scenes or
//! layouts at once. The `armtwin` binary's command line (`src/cli/`, not
//! part of the library) parses flags and calls these.
//!
//! `docs/design.md` describes the architecture: the data flow, which file
//! answers which question, and the contracts the README and `docs/` document.

#![warn(missing_docs)]
#![warn(unnameable_types)]

/// `with_` builder methods for an option struct, each setting one field:
/// `$(#[doc] with_name => field: Type;)*` inside its `impl`.
macro_rules! with_setters {
    ($($(#[$doc:meta])* $name:ident => $field:ident: $ty:ty;)*) => {
        $(
            $(#[$doc])*
            #[must_use]
            pub fn $name(mut self, value: $ty) -> Self {
                self.$field = value;
                self
            }
        )*
    };
}

// The code of `docs/custom_planners.md` compiles against the API it
// describes: `cargo test --doc` builds each of its blocks.
#[cfg(doctest)]
#[doc = include_str!("../docs/custom_planners.md")]
mod custom_planners_md {}

pub mod batch;
pub mod build;
pub mod convert;
pub mod export;
pub mod kinematics;
pub mod planning;
pub mod record;
pub mod report;
pub mod rng;
pub mod scene;
pub mod twin;
pub mod vision;
