//! The ground the conformance check plans on, for a planner author's own
//! tests: a small arm ([`small_arm`]) whose lattice of 5, 5 and 9 degree
//! steps has about 3000 states, its table, an oracle over them, random
//! boxes and free states. Fixtures for tests, not part of a run: they may
//! change with the check.

use super::{ArmGeometry, CollisionOracle, KnownWorld, Lattice, Load, StateId};
use crate::kinematics::{Arm, JointLimits};
use crate::rng::Rng;
use crate::scene::{Obstacle, Shape, Table};
use nalgebra::Point3;

/// The check's arm: a small one, so that a lattice of 5, 5 and 9 degree
/// steps has about 3000 states.
#[must_use]
pub fn small_arm() -> Arm {
    Arm {
        base: Point3::new(0.0, 0.0, 0.0),
        base_yaw: 0.0,
        column: 0.25,
        upper_arm: 0.35,
        forearm: 0.35,
        link_radius: 0.02,
        limits: JointLimits {
            min: [-50f64.to_radians(), 0.0, -130f64.to_radians()],
            max: [50f64.to_radians(), 70f64.to_radians(), -30f64.to_radians()],
        },
    }
}

/// The table under [`small_arm`].
#[must_use]
pub fn small_table() -> Table {
    Table {
        x: [-0.2, 1.0],
        y: [-0.8, 0.8],
        thickness: 0.04,
    }
}

/// The check's oracle: [`small_arm`] on its lattice of about 3000 states,
/// nothing known but [`small_table`], holding a small load or not.
#[must_use]
pub fn small_oracle(load: bool) -> CollisionOracle {
    let arm = small_arm();
    let lattice = Lattice::new(
        &arm,
        [5f64.to_radians(), 5f64.to_radians(), 9f64.to_radians()],
    );
    let geometry = ArmGeometry::new(&arm, 0.05);
    let mut o = CollisionOracle::new(lattice, geometry, KnownWorld::new(&small_table()), 0.01);
    if load {
        o.set_load(Some(Load::centred([0.02, 0.02, 0.02])));
    }
    o
}

/// A box drawn within [`small_arm`]'s reach.
pub fn random_box(rng: &mut Rng) -> Obstacle {
    Obstacle {
        center: [
            rng.uniform(0.25, 0.65),
            rng.uniform(-0.45, 0.45),
            rng.uniform(0.02, 0.3),
        ],
        shape: Shape::Box {
            size: [
                rng.uniform(0.02, 0.12),
                rng.uniform(0.02, 0.2),
                rng.uniform(0.02, 0.25),
            ],
        },
        yaw_deg: rng.uniform(-45.0, 45.0),
        ..Obstacle::default()
    }
}

/// A random state that `o` knows to be free: drawn at random, and where a
/// few draws find none, the first free state from a random one on.
///
/// # Panics
///
/// When no state of the lattice is free.
pub fn free_state(o: &mut CollisionOracle, rng: &mut Rng) -> StateId {
    let n = o.lattice().len() as u64;
    for _ in 0..64 {
        let s = (rng.next_u64() % n) as StateId;
        if o.state_free(s) {
            return s;
        }
    }
    let from = rng.next_u64() % n;
    (0..n)
        .map(|k| ((from + k) % n) as StateId)
        .find(|&s| o.state_free(s))
        .expect("free_state: no state of the lattice is free")
}
