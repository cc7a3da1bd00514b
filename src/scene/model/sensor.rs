//! The proximity sensor: what it reports and how imperfectly, and the
//! occupancy map its readings build for the planner.

use serde::{Deserialize, Serialize};

/// What the proximity sensor reports to the planner.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SensorModel {
    /// The source's: whether the next state would touch an obstacle.
    Contact,
    /// Surfaces within range, as voxels.
    Proximity,
    /// A whole box once any of it is within range.
    Object,
}

impl SensorModel {
    /// Every sensor model.
    pub const ALL: [SensorModel; 3] = [
        SensorModel::Contact,
        SensorModel::Proximity,
        SensorModel::Object,
    ];

    /// Its name in scene files, on the command line and in reports (serde
    /// derives the same spelling from the variant names, the command line
    /// takes it from here; a test in `cli::values` holds the three
    /// together).
    pub const fn name(self) -> &'static str {
        match self {
            SensorModel::Contact => "contact",
            SensorModel::Proximity => "proximity",
            SensorModel::Object => "object",
        }
    }
}

impl std::fmt::Display for SensorModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The sensor settings.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SensorSettings {
    /// The sensor model.
    #[serde(default = "default_sensor_model")]
    pub model: SensorModel,
    /// How far beyond the arm's surface the sensor sees.
    #[serde(default = "default_sensor_range")]
    pub range: f64,
    /// Edge of the voxels that seen surface is reported in.
    #[serde(default = "default_voxel")]
    pub voxel: f64,
    /// Standard deviation of the Gaussian displacement of each reported
    /// surface sample, per axis, metres (`proximity` only; 0: exact).
    #[serde(default)]
    pub noise_std: f64,
    /// Probability that a surface sample within range is not reported in
    /// a reading (`proximity` only).
    #[serde(default)]
    pub dropout: f64,
    /// Expected phantom returns per reading, somewhere within range of the
    /// arm (`proximity` only; Poisson distributed).
    #[serde(default)]
    pub false_positive_rate: f64,
    /// Lattice moves between a reading and the planner learning of it
    /// (`proximity` only).
    #[serde(default)]
    pub latency_steps: u32,
    /// Seed of every draw of the imperfections above.
    #[serde(default)]
    pub seed: u64,
    /// Readings per second of simulated time, taken between lattice
    /// states too, during straight moves and while the arm holds still,
    /// besides the reading at each lattice state the arm reaches and at
    /// each motion's start; 0: those only. Unset:
    /// [`DEFAULT_RATE_HZ`] where an obstacle moves, appears or vanishes,
    /// else 0 (a still world changes only where the arm goes).
    #[serde(default)]
    pub rate_hz: Option<f64>,
}

/// The sensor's clock where something moves and `sensor.rate_hz` is
/// unset: a box at 10 cm/s closes 5 mm between two readings, half the
/// default margin.
pub const DEFAULT_RATE_HZ: f64 = 20.0;

impl SensorSettings {
    /// The sensor's clock for a world in which something moves (`moving`)
    /// or not: readings per second of simulated time, 0 for none.
    pub fn rate_hz_for(&self, moving: bool) -> f64 {
        self.rate_hz
            .unwrap_or(if moving { DEFAULT_RATE_HZ } else { 0.0 })
    }
}

impl SensorSettings {
    /// Whether any imperfection is set: otherwise the sensor reports
    /// exactly what is within range, at once.
    pub fn is_imperfect(&self) -> bool {
        self.imperfections().iter().any(|&(_, set)| set)
    }

    /// Each imperfection's field path, and whether it is set.
    pub fn imperfections(&self) -> [(&'static str, bool); 4] {
        [
            ("sensor.noise_std", self.noise_std != 0.0),
            ("sensor.dropout", self.dropout != 0.0),
            (
                "sensor.false_positive_rate",
                self.false_positive_rate != 0.0,
            ),
            ("sensor.latency_steps", self.latency_steps != 0),
        ]
    }
}

fn default_sensor_model() -> SensorModel {
    SensorModel::Proximity
}
fn default_sensor_range() -> f64 {
    0.1
}
fn default_voxel() -> f64 {
    0.01
}

impl Default for SensorSettings {
    fn default() -> Self {
        Self {
            model: default_sensor_model(),
            range: default_sensor_range(),
            voxel: default_voxel(),
            noise_std: 0.0,
            dropout: 0.0,
            false_positive_rate: 0.0,
            latency_steps: 0,
            seed: 0,
            rate_hz: None,
        }
    }
}

/// The occupancy map behind the proximity sensor: per voxel, the log-odds
/// of being occupied, raised by a hit (a reported sample in it) and
/// lowered by a miss (a reading that saw the whole voxel and reported
/// nothing in it). The defaults are OctoMap's.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct OccupancyMapSettings {
    /// Probability of occupancy a hit is evidence for.
    #[serde(default = "default_prob_hit")]
    pub prob_hit: f64,
    /// Probability of occupancy a miss is evidence for.
    #[serde(default = "default_prob_miss")]
    pub prob_miss: f64,
    /// Evidence never falls below this probability, so that a voxel seen
    /// empty many times can still be found occupied.
    #[serde(default = "default_clamp_min")]
    pub clamp_min: f64,
    /// Evidence never rises above this probability, so that a voxel hit
    /// many times can still be freed.
    #[serde(default = "default_clamp_max")]
    pub clamp_max: f64,
    /// A voxel at or above this probability is an obstacle to the planner.
    #[serde(default = "default_occupied")]
    pub occupied: f64,
}

fn default_prob_hit() -> f64 {
    0.7
}
fn default_prob_miss() -> f64 {
    0.4
}
fn default_clamp_min() -> f64 {
    0.12
}
fn default_clamp_max() -> f64 {
    0.97
}
fn default_occupied() -> f64 {
    0.5
}

impl Default for OccupancyMapSettings {
    fn default() -> Self {
        Self {
            prob_hit: default_prob_hit(),
            prob_miss: default_prob_miss(),
            clamp_min: default_clamp_min(),
            clamp_max: default_clamp_max(),
            occupied: default_occupied(),
        }
    }
}
