//! The arm: its sizes, speeds and joint limits, and the size of the lattice
//! its steps make, which every planner keeps in memory.

use super::Check;
use super::numbers::{TURN, finite, ordered, position3, positive, within};
use crate::scene::error::FieldError;
use crate::scene::model::ArmSpec;

/// Most states a scene's joint lattice may have: the planners keep several
/// arrays of this length, and state ids are `u32`. The seed lattice has
/// about 1.56 million.
pub const MAX_LATTICE_STATES: u64 = 1 << 24;
/// Link lengths (column, upper arm, forearm), metres.
const LINK_LENGTH: (f64, f64) = (0.02, 2.0);
/// Link radius, metres: thinner links (and the tool, 0.6 of it) are too
/// light for the physics' joint motors, which then diverge.
const LINK_RADIUS: (f64, f64) = (0.005, 0.2);
/// Suction tool length, metres.
const TOOL_LENGTH: (f64, f64) = (0.005, 0.5);
/// Joint speed limit, degrees per second: the simulated time of a run is
/// about proportional to its inverse.
const MAX_SPEED: (f64, f64) = (5.0, 720.0);
/// Joint acceleration limit, degrees per second squared.
const MAX_ACCEL: (f64, f64) = (10.0, 7200.0);
/// Factor on the motor stiffness: 0.025 is the softest arm the twin ever
/// had (1e5 per unit inertia, which lagged its plan by about 4 mm with 4
/// solver iterations), and at 4 the motors still hold at 240 Hz steps
/// with 2.
const STIFFNESS_SCALE: (f64, f64) = (0.025, 4.0);

pub(super) fn arm(a: &ArmSpec) -> Check {
    position3("arm.base", a.base)?;
    within("arm.base_yaw_deg", a.base_yaw_deg, TURN, "deg")?;
    within("arm.column", a.column, LINK_LENGTH, "m")?;
    within("arm.upper_arm", a.upper_arm, LINK_LENGTH, "m")?;
    within("arm.forearm", a.forearm, LINK_LENGTH, "m")?;
    within("arm.link_radius", a.link_radius, LINK_RADIUS, "m")?;
    within("arm.tool_length", a.tool_length, TOOL_LENGTH, "m")?;
    within("arm.max_speed_deg_s", a.max_speed_deg_s, MAX_SPEED, "deg/s")?;
    within(
        "arm.max_accel_deg_s2",
        a.max_accel_deg_s2,
        MAX_ACCEL,
        "deg/s^2",
    )?;
    within(
        "arm.motor_stiffness_scale",
        a.motor_stiffness_scale,
        STIFFNESS_SCALE,
        "",
    )?;
    let limits = [
        ("arm.yaw_limits_deg", a.yaw_limits_deg),
        ("arm.shoulder_limits_deg", a.shoulder_limits_deg),
        ("arm.elbow_limits_deg", a.elbow_limits_deg),
    ];
    for (i, (path, range)) in limits.into_iter().enumerate() {
        ordered(path, range)?;
        if range[0] < -720.0 || range[1] > 720.0 {
            return Err(FieldError::new(
                path,
                format!("must lie within [-720, 720] degrees, got {range:?}"),
            ));
        }
        let step = a.step_deg[i];
        let step_path = format!("arm.step_deg[{i}]");
        positive(&step_path, step)?;
        if step > range[1] - range[0] {
            return Err(FieldError::new(
                step_path,
                format!(
                    "step {step} deg is larger than the joint's range {:?} deg",
                    range
                ),
            ));
        }
        let home = a.home_deg[i];
        let home_path = format!("arm.home_deg[{i}]");
        finite(&home_path, home)?;
        if home < range[0] || home > range[1] {
            return Err(FieldError::new(
                home_path,
                format!("{home} deg is outside the joint limits {range:?}"),
            ));
        }
    }
    lattice_size(a)
}

/// Grid points per joint of the lattice `Lattice::new` makes of `a`
/// (computed the same way, in radians), as floats: a step far too fine
/// must not overflow.
fn lattice_points(a: &ArmSpec) -> [f64; 3] {
    let limits = [a.yaw_limits_deg, a.shoulder_limits_deg, a.elbow_limits_deg];
    std::array::from_fn(|i| {
        let span = limits[i][1].to_radians() - limits[i][0].to_radians();
        (span / a.step_deg[i].to_radians() + 1e-9).floor() + 1.0
    })
}

fn lattice_size(a: &ArmSpec) -> Check {
    let points = lattice_points(a);
    let states: f64 = points.iter().product();
    if states <= MAX_LATTICE_STATES as f64 {
        return Ok(());
    }
    // Exact while the counts fit (u128 holds three factors below 1e12).
    let count = if points.iter().all(|&p| p < 1e12) {
        points
            .iter()
            .map(|&p| p as u128)
            .product::<u128>()
            .to_string()
    } else {
        format!("{states:.3e}")
    };
    let per_joint = points.map(|p| {
        if p < 1e12 {
            format!("{p:.0}")
        } else {
            format!("{p:.3e}")
        }
    });
    Err(FieldError::new(
        "arm.step_deg",
        format!(
            "must make a lattice of at most {MAX_LATTICE_STATES} states, got {count} ({} points per joint); use coarser steps",
            per_joint.join(" x ")
        ),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::Arm;
    use crate::planning::Lattice;

    const SEED: &str = include_str!("../../../scenes/seed.toml");

    #[test]
    fn lattice_points_count_as_the_lattice_does() {
        let mut spec = crate::scene::parse(SEED, "seed").unwrap().arm;
        for steps in [
            [2.0, 2.0, 3.4],
            [1.0, 1.0, 1.7],
            [7.0, 3.3, 0.9],
            [360.0, 180.0, 320.0],
        ] {
            spec.step_deg = steps;
            let lattice = Lattice::new(&Arm::from_spec(&spec), steps.map(f64::to_radians));
            let dims = lattice.dims().map(|d| d as f64);
            assert_eq!(lattice_points(&spec), dims, "{steps:?}");
        }
        spec.step_deg = [2.0, 2.0, 3.4];
        let states: f64 = lattice_points(&spec).iter().product();
        assert_eq!(states, 181.0 * 91.0 * 95.0);
        assert!(states < MAX_LATTICE_STATES as f64 / 10.0);
    }
}
