//! The digital twin: a Rapier world with the hidden obstacles, the sensor
//! that perceives them through parry queries, and the executor that runs
//! the mission (plan -> move -> sense -> replan).

pub mod executor;
mod fusion;
mod mesh_pairs;
pub mod occupancy;
mod options;
mod preflight;
pub mod sensor;
pub mod sensor_noise;
mod surface;
pub mod trajectory;
pub mod world;

pub use executor::{Mission, prepare};
pub use options::RunOptions;
pub use sensor::Sensor;
pub use world::TwinWorld;
