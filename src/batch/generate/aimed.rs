//! Boxes that move at the arm (`--aim arm`): the hard cases of a world
//! that moves. Each comes straight at one of the places the arm stops
//! at (up to the body at A, up to it at B, below the gripper at home),
//! arrives when the arm is there, stays a while beside it and goes back
//! the way it came.

use super::{LayoutFamily, PASSING_GAP, Site, extents, mm};
use crate::planning::Footprint;
use crate::rng::Rng;
use crate::scene::{self, Obstacle, Shape as ObstacleShape};

/// When the arm is at each place it stops at, seconds: a box aimed there
/// arrives within this window. Measured on the shipped seed scene, whose
/// arm goes down to A from about 1.8 s and grasps at 2.05 s, sets the body
/// down at B at about 5.2 s and is home again from about 7.3 s.
const AT_A: (f64, f64) = (1.6, 2.6);
/// See [`AT_A`].
const AT_B: (f64, f64) = (4.6, 5.8);
/// See [`AT_A`].
const AT_HOME: (f64, f64) = (6.8, 8.0);
/// How far, in metres, a box comes from: its path ends at the nearest
/// place beside its target that keeps the clearance, and starts this much
/// farther out.
const APPROACH: f64 = 0.12;
/// How long it stays beside its target, seconds: drawn from this range.
const DWELL: (f64, f64) = (0.2, 2.0);
/// Steps along the approach at which its stop is looked for, metres.
const STOP_STEP: f64 = 0.005;

/// One box aimed at the arm: a target drawn from A, B and home, a
/// heading it comes from, a speed from `--speed`, an arrival time in the
/// target's window and a stay. Kept only if, all along its path (checked
/// every centimetre), it stays on the table and passes the column, the
/// body's footprints at A and B and the static boxes at [`PASSING_GAP`]
/// or more (not `--clearance`: it comes right up to the arm, and goes
/// again).
pub(super) fn mover(
    rng: &mut Rng,
    site: &Site,
    shape: &LayoutFamily,
    placed: &[Footprint],
) -> Option<Obstacle> {
    let size = extents(rng, shape.size);
    let (target, window) = match (rng.uniform(0.0, 3.0) as usize).min(2) {
        0 => (site.task[0].center, AT_A),
        1 => (site.task[1].center, AT_B),
        _ => (site.home, AT_HOME),
    };
    let heading = rng.uniform(0.0, std::f64::consts::TAU);
    let from = [heading.cos(), heading.sin()];
    let speed = rng.uniform(shape.speed.min, shape.speed.max);
    let arrive = rng.uniform(window.0, window.1);
    let dwell = rng.uniform(DWELL.0, DWELL.1);
    let yaw_deg = rng.uniform(0.0, 90.0).round();
    let at = |d: f64| [mm(target[0] + d * from[0]), mm(target[1] + d * from[1])];
    let fits = |d: f64| {
        let f = Footprint::new(at(d), [0.5 * size[0], 0.5 * size[1]], yaw_deg.to_radians());
        site.admits(&f, placed, PASSING_GAP)
            && site.task.iter().all(|t| {
                // The body stands at B turned by the arm's yaw, not square
                // as at A: keep the gap from any turn of it.
                let turn = t.half[0].hypot(t.half[1]) - t.half[0].min(t.half[1]);
                f.distance(t) >= PASSING_GAP + turn
            })
    };
    let steps = (APPROACH / STOP_STEP).round() as usize;
    let stop = (0..=steps)
        .map(|k| k as f64 * STOP_STEP)
        .find(|&d| fits(d))?;
    let samples = (APPROACH / 0.01).ceil() as usize;
    if !(0..=samples).all(|k| fits(stop + APPROACH * k as f64 / samples as f64)) {
        return None;
    }
    // Before the run starts it stands where its path is at 0 s.
    let travel = APPROACH / speed;
    let (t0, start) = if arrive > travel {
        (arrive - travel, stop + APPROACH)
    } else {
        (0.0, stop + speed * arrive)
    };
    let z = 0.5 * size[2];
    let waypoint = |t: f64, d: f64| {
        let c = at(d);
        scene::Waypoint {
            // `+ 0.0`: a time rounded to -0 is written as 0.
            t: mm(t) + 0.0,
            center: [c[0], c[1], z],
            yaw_deg,
        }
    };
    let leave = arrive + dwell;
    let path = vec![
        waypoint(t0, start),
        waypoint(arrive, stop),
        waypoint(leave, stop),
        waypoint(leave + travel, stop + APPROACH),
    ];
    Some(Obstacle {
        center: path[0].center,
        shape: ObstacleShape::Box { size },
        yaw_deg,
        path,
        ..Obstacle::default()
    })
}
