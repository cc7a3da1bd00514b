//! The sensor: its range and voxel, its imperfections and the sensors they
//! apply to, and the occupancy map behind it.

use super::Check;
use super::numbers::{finite, within};
use crate::scene::error::FieldError;
use crate::scene::model::{OccupancyMapSettings, SensorModel, SensorSettings};

/// Sensor range, metres.
const RANGE: (f64, f64) = (0.01, 1.0);
/// Sensor noise (standard deviation per axis), metres: beyond a voxel or
/// two the reported surface says little, and 10 cm is the longest range
/// most scenes use.
const SENSOR_NOISE: (f64, f64) = (0.0, 0.1);
/// A probability.
const PROBABILITY: (f64, f64) = (0.0, 1.0);
/// Phantom returns per reading: each is a voxel the planner must avoid and
/// a solid its oracle keeps for the rest of the run.
const FALSE_POSITIVES: (f64, f64) = (0.0, 100.0);
/// Sensor latency, lattice moves: a run has a few hundred at most.
const MAX_LATENCY: u32 = 1000;
/// Readings per second: 0 (at lattice states only) up to one per physics
/// step at the fastest physics rate a scene may have.
const RATE: (f64, f64) = (0.0, 1000.0);
/// Smallest voxel edge, metres.
const MIN_VOXEL: f64 = 0.002;
/// The voxel is at least the range over this: a reading then spans at most
/// this many voxels outwards from the arm.
const RANGE_VOXELS: f64 = 50.0;

pub(super) fn sensor(s: &SensorSettings) -> Check {
    within("sensor.range", s.range, RANGE, "m")?;
    let least = MIN_VOXEL.max(s.range / RANGE_VOXELS);
    finite("sensor.voxel", s.voxel)?;
    if s.voxel <= 0.0 {
        return Err(FieldError::new(
            "sensor.voxel",
            format!("must be > 0, got {}", s.voxel),
        ));
    }
    if s.voxel < least || s.voxel > s.range {
        return Err(FieldError::new(
            "sensor.voxel",
            format!(
                "must be between {least} and {} m (at least {MIN_VOXEL} m and sensor.range / {RANGE_VOXELS}, at most sensor.range), got {}",
                s.range, s.voxel
            ),
        ));
    }
    within("sensor.noise_std", s.noise_std, SENSOR_NOISE, "m")?;
    within("sensor.dropout", s.dropout, PROBABILITY, "")?;
    within(
        "sensor.false_positive_rate",
        s.false_positive_rate,
        FALSE_POSITIVES,
        "per reading",
    )?;
    if s.latency_steps > MAX_LATENCY {
        return Err(FieldError::new(
            "sensor.latency_steps",
            format!(
                "must be at most {MAX_LATENCY} lattice moves, got {}",
                s.latency_steps
            ),
        ));
    }
    if let Some(rate) = s.rate_hz {
        within("sensor.rate_hz", rate, RATE, "Hz")?;
    }
    imperfections_fit(s, s.model)
}

/// The imperfections model a proximity sensor's returns; the `object` and
/// `contact` sensors report whole boxes and touches, which have no samples
/// to displace or drop, so a set imperfection there is a mistake to name.
/// `model` is the one the run uses (the scene's, or `--sensor`'s).
pub fn imperfections_fit(s: &SensorSettings, model: SensorModel) -> Check {
    if model == SensorModel::Proximity {
        return Ok(());
    }
    match s.imperfections().into_iter().find(|&(_, set)| set) {
        Some((field, _)) => Err(FieldError::new(
            field,
            format!(
                "applies only to the proximity sensor, and this run uses the {model} sensor; remove it or set it to 0"
            ),
        )),
        None => Ok(()),
    }
}

/// The occupancy map: probabilities strictly inside (0, 1), a hit that
/// raises the evidence and a miss that lowers it, and
/// `clamp_min < occupied < clamp_max`, so that evidence can always cross
/// the threshold both ways.
pub(super) fn map(m: &OccupancyMapSettings) -> Check {
    for (path, v) in [
        ("map.prob_hit", m.prob_hit),
        ("map.prob_miss", m.prob_miss),
        ("map.clamp_min", m.clamp_min),
        ("map.clamp_max", m.clamp_max),
        ("map.occupied", m.occupied),
    ] {
        finite(path, v)?;
        if !(v > 0.0 && v < 1.0) {
            return Err(FieldError::new(
                path,
                format!("must be a probability strictly between 0 and 1, got {v}"),
            ));
        }
    }
    if m.prob_hit <= 0.5 {
        return Err(FieldError::new(
            "map.prob_hit",
            format!(
                "must be above 0.5 (a hit must raise the evidence), got {}",
                m.prob_hit
            ),
        ));
    }
    if m.prob_miss >= 0.5 {
        return Err(FieldError::new(
            "map.prob_miss",
            format!(
                "must be below 0.5 (a miss must lower the evidence), got {}",
                m.prob_miss
            ),
        ));
    }
    if m.clamp_min >= m.occupied {
        return Err(FieldError::new(
            "map.clamp_min",
            format!(
                "must be below map.occupied ({}), got {}",
                m.occupied, m.clamp_min
            ),
        ));
    }
    if m.occupied >= m.clamp_max {
        return Err(FieldError::new(
            "map.occupied",
            format!(
                "must be below map.clamp_max ({}), got {}",
                m.clamp_max, m.occupied
            ),
        ));
    }
    Ok(())
}
