//! Keeping clear of what moves: readings on the sensor's clock
//! (`sensor.rate_hz`) between lattice states, and the retreat of an arm
//! that something known has come within the margin of.
//!
//! A reading at each lattice state leaves the arm blind for the length
//! of a lattice move, in which a box at 10 cm/s closes 2 cm; a clock
//! reads at a fixed rate of simulated time instead, whatever the arm is
//! doing. Holding still is no defence against a box that comes at the
//! arm: the arm backs away to the clearest state nearby, and carries on
//! from there.

use super::Executor;
use crate::kinematics::Joints;
use crate::planning::{CollisionOracle, Planner, StateId, TableRule};
use crate::report::{Level, Phase};
use crate::twin::trajectory::Follower;

/// Lattice moves around the arm's nearest state that a retreat looks
/// through for a clear state.
const RETREAT_RINGS: usize = 2;
/// Clearance beyond the margin that a retreat is worth no more for: among
/// states this clear, the nearest is taken.
const RETREAT_ROOM: f32 = 0.03;
/// The least clearance a retreat proves it keeps; below it the arm
/// touches what is known, and a retreat need only go away from it.
const MIN_KEEP: f32 = 0.001;
/// Points along a retreat from a touch at which it must be no nearer than
/// at the one before.
const AWAY_SAMPLES: usize = 16;

impl Executor<'_> {
    /// Whether this physics step is one the sensor's clock reads at.
    pub(super) fn clock_due(&self) -> bool {
        self.cell
            .clock
            .is_some_and(|every| self.stats.ticks.is_multiple_of(every))
    }

    /// A reading if the clock is due at this step; whether it found
    /// anything new.
    pub(super) fn clocked_sense(&mut self, planner: &mut dyn Planner) -> bool {
        self.clock_due() && self.sense(planner)
    }

    /// Whether something known has come within the margin of the arm
    /// where its motors now hold it, in a world where things move (in a
    /// still one the arm only stands where the margin was kept).
    pub(super) fn endangered(&mut self) -> bool {
        if !self.cell.changing {
            return false;
        }
        let q = self.cell.target;
        let margin = self.cell.oracle.margin() as f32;
        self.cell
            .oracle
            .uncounted(|oracle| oracle.obstacle_clearance_at(q) < margin)
    }

    /// Moves the arm from where it is to the clearest free lattice state
    /// within [`RETREAT_RINGS`] moves of its nearest one (the nearest of
    /// those at least [`RETREAT_ROOM`] beyond the margin), by a straight
    /// move that keeps at least half the clearance it starts with; returns
    /// that state, or `None` (the arm stays) when none can be reached so.
    /// The executor's question, not the planner's: uncounted, unkept.
    pub(super) fn retreat(&mut self, phase: Phase) -> Option<StateId> {
        let here = self.cell.target;
        let lattice = &self.cell.lattice;
        let margin = self.cell.oracle.margin() as f32;
        let nearest = lattice.nearest(here)?;
        let mut around = vec![nearest];
        let mut ring = vec![nearest];
        let mut next = Vec::new();
        let mut buffer = Vec::new();
        for _ in 0..RETREAT_RINGS {
            for &s in &ring {
                lattice.neighbors(s, &mut buffer);
                for &n in &buffer {
                    if !around.contains(&n) {
                        around.push(n);
                        next.push(n);
                    }
                }
            }
            std::mem::swap(&mut ring, &mut next);
            next.clear();
        }
        let chosen = self.cell.oracle.uncounted(|oracle| {
            let keep = 0.5 * oracle.clearance_at(here).min(margin);
            let mut scored: Vec<(f32, f64, StateId)> = Vec::new();
            for &s in &around {
                if oracle.state_free_unkept(s) {
                    let room = oracle
                        .clearance_at(lattice.joints(s))
                        .min(margin + RETREAT_ROOM);
                    scored.push((room, lattice.joints(s).distance(here), s));
                }
            }
            // Clearest first, then nearest; the state's index breaks ties
            // so that the same run retreats the same way.
            scored.sort_by(|a, b| {
                b.0.total_cmp(&a.0)
                    .then(a.1.total_cmp(&b.1))
                    .then(a.2.cmp(&b.2))
            });
            scored
                .into_iter()
                .map(|(_, _, s)| s)
                .find(|&s| moves_away(oracle, &[here, lattice.joints(s)], TableRule::Include, keep))
        });
        let Some(s) = chosen else {
            self.event(
                Level::Warn,
                &format!("{phase}: an obstacle came within the margin and no clear state nearby can be reached"),
            );
            return None;
        };
        let to = self.cell.lattice.joints(s);
        self.back_along(phase, &[here, to]);
        Some(s)
    }

    /// Holds the motors' target still for up to `seconds`, reading on the
    /// clock; stops early when a reading finds the arm endangered.
    /// Returns the time held.
    pub(super) fn settle_watching(&mut self, planner: &mut dyn Planner, seconds: f64) -> f64 {
        self.settle_until(seconds, |ex| ex.clocked_sense(planner) && ex.endangered())
    }

    /// Follows the straight move through `points`, reading on the clock:
    /// returns `Some(here)` with the arm stopped where a reading found the
    /// rest of the move no longer clear, `None` once it got to the end.
    pub(super) fn follow_watching(
        &mut self,
        planner: &mut dyn Planner,
        points: &[Joints],
        table: TableRule,
    ) -> Option<Vec<Joints>> {
        if self.cell.clock.is_none() {
            self.follow(points);
            return None;
        }
        let mut f = Follower::new(points, self.cell.max_speed, self.cell.max_accel, 0.0);
        while !f.done() {
            self.tick(&mut f);
            if !self.clocked_sense(planner) {
                continue;
            }
            let here = self.cell.target;
            let mut rest = vec![here];
            rest.extend_from_slice(&points[(f.reached() + 1).min(points.len())..]);
            if !self.known_clear(&rest, table) {
                self.cell
                    .world
                    .set_targets(here, Joints::new(0.0, 0.0, 0.0));
                return Some(rest);
            }
        }
        None
    }

    /// Backs the arm along `back` (where it is, then the points of the
    /// move it came by, latest first) when that keeps at least half the
    /// clearance it has (from a touch: when it goes away); returns whether
    /// it did. A straight move on or off the lattice has no lattice
    /// state to back away to but the one it started from.
    pub(super) fn back_off(&mut self, phase: Phase, back: &[Joints]) -> bool {
        let here = self.cell.target;
        let margin = self.cell.oracle.margin() as f32;
        let clear = self.cell.oracle.uncounted(|oracle| {
            let keep = 0.5 * oracle.clearance_at(here).min(margin);
            moves_away(oracle, back, TableRule::Ignore, keep)
        });
        if clear {
            self.back_along(phase, back);
        }
        clear
    }

    /// Counts, tells and makes a retreat through `points`.
    fn back_along(&mut self, phase: Phase, points: &[Joints]) {
        self.stats.retreats += 1;
        self.event(
            Level::Warn,
            &format!("{phase}: an obstacle came within the margin: backing away"),
        );
        self.follow(points);
    }
}

/// Whether the straight moves through `points` back the arm away from what
/// is known: each keeps `keep` from it, or, where the arm touches it
/// already (`keep` under [`MIN_KEEP`]: a map's voxel may stand where the
/// arm is, and no clearance is left to prove), the whole move only goes
/// away from it.
fn moves_away(
    oracle: &mut CollisionOracle,
    points: &[Joints],
    table: TableRule,
    keep: f32,
) -> bool {
    let (Some(&from), Some(&to)) = (points.first(), points.last()) else {
        return false;
    };
    if keep < MIN_KEEP {
        return goes_away(oracle, from, to);
    }
    points
        .windows(2)
        .all(|w| w[0].distance(w[1]) == 0.0 || oracle.motion_keeps(w[0], w[1], table, keep))
}

/// Whether the straight move `from -> to` is never nearer what is known
/// than at the point before, at [`AWAY_SAMPLES`] points along it.
fn goes_away(oracle: &mut CollisionOracle, from: Joints, to: Joints) -> bool {
    let mut last = 0.0;
    (1..=AWAY_SAMPLES).all(|k| {
        let c = oracle.clearance_at(from.lerp(to, k as f64 / AWAY_SAMPLES as f64));
        let away = c >= last;
        last = c;
        away
    })
}
