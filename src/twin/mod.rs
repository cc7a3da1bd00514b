//! The digital twin: a Rapier world with the hidden obstacles, the sensor
//! that perceives them through parry queries, and the executor that runs
//! the mission (plan -> move -> sense -> replan).

mod error;
pub(crate) mod executor;
mod fusion;
mod mesh_pairs;
pub(crate) mod occupancy;
mod options;
mod preflight;
pub(crate) mod sensor;
pub(crate) mod sensor_noise;
mod surface;
pub(crate) mod trajectory;
pub(crate) mod world;

pub use error::RunError;
pub use executor::{Mission, prepare};
pub use options::RunOptions;
pub use sensor::{Reading, SensingStats, Sensor};
pub use sensor_noise::{DEAD_ZONE_PAD, Imperfection};
pub use world::{Collision, TwinWorld};
