//! Points on the true surface of each hidden obstacle, which the
//! proximity sensor returns when they are within its range: a grid on each
//! face of a box, rings on a sphere, cylinder or capsule, and a mesh's
//! vertices and a grid on each of its larger triangles
//! ([`Shape::for_each_sample`]).

use crate::convert::{array_to_glam, obstacle_pose};
use crate::planning::Solid;
use crate::scene::{Obstacle, Shape};
use parry3d::math::Vector;

/// Points on the surface of `o` standing at `center` with `yaw_deg`, at
/// most about `spacing` apart, table frame.
#[must_use]
pub fn surface_samples(o: &Obstacle, spacing: f64) -> Vec<Vector> {
    if let Shape::Box { .. } = o.shape {
        return box_samples(&Solid::from_obstacle(o), spacing);
    }
    let pose = obstacle_pose(o, o.center, o.yaw_deg);
    let mut out = Vec::with_capacity(o.shape.sample_count(spacing));
    o.shape.for_each_sample(spacing, |p| {
        out.push(pose.transform_point(array_to_glam(p)))
    });
    out
}

/// Points on the surface of a box, at most `spacing` apart: each face on a
/// grid, its edges included.
fn box_samples(solid: &Solid, spacing: f64) -> Vec<Vector> {
    let h = solid.half_extents();
    let n = |len: f32| ((2.0 * len as f64 / spacing).ceil() as usize).max(1);
    let steps = [n(h.x), n(h.y), n(h.z)];
    let coord = |axis: usize, k: usize| -h[axis] + 2.0 * h[axis] * k as f32 / steps[axis] as f32;
    let mut out = Vec::new();
    for axis in 0..3 {
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        for side in [-1.0f32, 1.0] {
            for i in 0..=steps[u] {
                for j in 0..=steps[v] {
                    let mut local = Vector::ZERO;
                    local[axis] = side * h[axis];
                    local[u] = coord(u, i);
                    local[v] = coord(v, j);
                    out.push(solid.pose.transform_point(local));
                }
            }
        }
    }
    out
}
