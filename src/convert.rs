//! The one place that converts between nalgebra (kinematics, vision: f64)
//! and glam (rapier and parry: f32).

use nalgebra::{Point3, Vector3};
use parry3d::math::{Pose, Rot3, Vector};

/// A nalgebra point as a parry/rapier vector.
pub fn to_glam(p: &Point3<f64>) -> Vector {
    Vector::new(p.x as f32, p.y as f32, p.z as f32)
}

/// A nalgebra vector as a parry/rapier vector.
pub fn vec_to_glam(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x as f32, v.y as f32, v.z as f32)
}

/// A parry/rapier vector as a nalgebra point.
pub fn to_point(v: Vector) -> Point3<f64> {
    Point3::new(v.x as f64, v.y as f64, v.z as f64)
}

/// A pose at `center` rotated by `yaw` radians about z.
pub fn yaw_pose(center: &Point3<f64>, yaw: f64) -> Pose {
    Pose::from_parts(to_glam(center), Rot3::from_rotation_z(yaw as f32))
}

/// The pose of obstacle `o` standing at `center` with `yaw_deg` (its own
/// or a waypoint's): yaw about z after its tilt (roll about x, then pitch
/// about y), URDF's `rpy`. An obstacle that is not tilted gets exactly
/// [`yaw_pose`]'s rotation.
pub fn obstacle_pose(o: &crate::scene::Obstacle, center: [f64; 3], yaw_deg: f64) -> Pose {
    let yaw = Rot3::from_rotation_z(yaw_deg.to_radians() as f32);
    let rotation = match o.tilt_deg {
        [0.0, 0.0] => yaw,
        [roll, pitch] => {
            yaw * Rot3::from_rotation_y(pitch.to_radians() as f32)
                * Rot3::from_rotation_x(roll.to_radians() as f32)
        }
    };
    Pose::from_parts(to_glam(&Point3::from(center)), rotation)
}

/// An f64 point of the scene format as a parry/rapier vector.
pub fn array_to_glam(p: [f64; 3]) -> Vector {
    Vector::new(p[0] as f32, p[1] as f32, p[2] as f32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_within_f32_precision() {
        let p = Point3::new(0.123456789, -2.5, 1e-3);
        assert!((to_point(to_glam(&p)) - p).norm() < 1e-6);
        let pose = yaw_pose(&p, std::f64::consts::FRAC_PI_2);
        let x = pose.rotation * Vector::X;
        assert!((x - Vector::Y).length() < 1e-6);
    }
}
