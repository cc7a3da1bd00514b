//! A planner's "no path" is a verdict users act on: whenever any planner
//! ends a plan `unreachable` (or gives up), an independent exhaustive
//! search on the same knowledge must agree that no path exists. Checked
//! over random layouts from the generator users sweep with, every sensor
//! and every planner.

use armtwin::batch::generate::{self, LayoutFamily, Site, SizeRange};
use armtwin::planning::Outcome;
use armtwin::record::Recorder;
use armtwin::report::RunOutcome;
use armtwin::scene::{self, PlannerKind, SensorModel};
use armtwin::twin::{self, RunOptions};
use armtwin::vision;
use std::path::Path;

const PLANNERS: [PlannerKind; 4] = [
    PlannerKind::Mpaa,
    PlannerKind::Astar,
    PlannerKind::DstarLite,
    PlannerKind::UpAndOver,
];
const SENSORS: [SensorModel; 3] = [
    SensorModel::Proximity,
    SensorModel::Contact,
    SensorModel::Object,
];

/// Runs `layouts` layouts of `count` boxes of `shape` from `seed` with
/// every planner and sensor, checking every verdict; returns how many
/// plans ended without a path (all confirmed).
fn check_verdicts(count: usize, shape: LayoutFamily, seed: u64, layouts: u64) -> usize {
    let loaded = scene::load(Path::new("scenes/seed.toml")).unwrap();
    check_verdicts_in(&loaded, &SENSORS, count, shape, seed, layouts).0
}

/// As [`check_verdicts`] in `loaded` with `sensors`; also returns how many
/// voxels the runs' occupancy maps freed.
fn check_verdicts_in(
    loaded: &scene::LoadedScene,
    sensors: &[SensorModel],
    count: usize,
    shape: LayoutFamily,
    seed: u64,
    layouts: u64,
) -> (usize, u64) {
    let calibration = vision::calibrate(loaded).unwrap();
    let site = Site::of_scene(loaded).unwrap();
    let mut verdicts = 0;
    let mut freed = 0;
    for i in 0..layouts {
        let layout = generate::generate(&site, count, &shape, seed + i).unwrap();
        for planner in PLANNERS {
            for &sensor in sensors {
                let options = RunOptions::from_scene(loaded)
                    .with_planner(planner.into())
                    .with_sensor(sensor)
                    .with_obstacles(layout.obstacles.clone(), None)
                    .with_verify_verdicts(true);
                let Ok(mission) = twin::prepare(loaded, &calibration, &options) else {
                    continue;
                };
                let report = mission.run(Recorder::disabled());
                freed += report.map.as_ref().map_or(0, |m| m.freed);
                for m in &report.motions {
                    for p in m.plans.iter().filter(|p| p.outcome != Outcome::Found) {
                        assert_eq!(
                            p.confirmed,
                            Some(true),
                            "layout seed {} ({count} boxes, {shape:?}), {planner:?} with {sensor:?}: \
                             {} says {:?} but a path exists",
                            seed + i,
                            m.phase,
                            p.outcome
                        );
                        verdicts += 1;
                    }
                }
            }
        }
    }
    (verdicts, freed)
}

/// One box in the way, as the planner benchmark and the sweep draw
/// them; seeds around the one that made D* Lite stop short of a path
/// (157: its key tie with the start was broken by rounding).
/// The README's one-box family: `--obstacles 1 --near-path 0.05 --size
/// 0.06..0.16`.
fn one_box_family() -> LayoutFamily {
    LayoutFamily {
        size: SizeRange {
            min: 0.06,
            max: 0.16,
        },
        near_path: Some(0.05),
        ..LayoutFamily::default()
    }
}

#[test]
fn one_box_verdicts_are_confirmed() {
    let shape = one_box_family();
    check_verdicts(1, shape, 150, 12);
}

/// Two boxes close to each other near the path: some layouts (10145)
/// leave no path at all, and those verdicts are checked too.
#[test]
fn two_box_verdicts_are_confirmed() {
    let shape = LayoutFamily {
        size: SizeRange {
            min: 0.04,
            max: 0.12,
        },
        clearance: 0.02,
        near_path: Some(0.08),
        ..LayoutFamily::default()
    };
    let verdicts = check_verdicts(2, shape, 10_140, 12);
    assert!(verdicts > 0, "some of these layouts leave no path");
}

/// A noisy sensor with phantoms: the occupancy map frees voxels (costs
/// fall), and every planner's verdict still holds on what it knows then.
#[test]
fn verdicts_hold_when_the_map_frees_voxels() {
    let mut loaded = scene::load(Path::new("scenes/seed.toml")).unwrap();
    loaded.scene.sensor.noise_std = 0.01;
    loaded.scene.sensor.false_positive_rate = 1.0;
    loaded.scene.sensor.seed = 5;
    let shape = one_box_family();
    let (_, freed) = check_verdicts_in(&loaded, &[SensorModel::Proximity], 1, shape, 300, 6);
    assert!(freed > 0, "the runs freed no voxel: nothing was checked");
}

/// Under noise a fused surface seen from an arm passing over a box's edge
/// used to turn its normal at every reading, and the seed rule, sent to
/// and fro by a way that kept changing, gave up (one-box layout 384006 at
/// 3.5 mm of noise: 500 moves). The told side now holds while the arm is
/// edge-on, the map settles, and the run places the body.
#[test]
fn a_noisy_map_seen_from_a_moving_arm_settles_and_the_seed_rule_places() {
    let mut loaded = scene::load(Path::new("scenes/seed.toml")).unwrap();
    loaded.scene.sensor.noise_std = 0.003471126;
    let calibration = vision::calibrate(&loaded).unwrap();
    let site = Site::of_scene(&loaded).unwrap();
    let family = one_box_family();
    let layout = generate::generate(&site, 1, &family, 384006).unwrap();
    let options = RunOptions::from_scene(&loaded)
        .with_planner(PlannerKind::UpAndOver.into())
        .with_obstacles(layout.obstacles, None);
    let report = twin::prepare(&loaded, &calibration, &options)
        .unwrap()
        .run(Recorder::disabled());
    assert_eq!(report.collisions, 0, "{report}");
    assert_eq!(report.outcome, RunOutcome::Placed, "{report}");
    // The perfect sensor's run of this layout takes 51 moves, this one 53.
    assert!(report.steps < 80, "{report}");
}
