//! Obstacles of every shape and pose: what the perfect proximity sensor
//! lets the planner know of each (docs/scenes.md, "What the planner knows
//! of a surface"), and each shape through the twin.

use armtwin::kinematics::{Arm, Joints};
use armtwin::planning::{ArmGeometry, KnownWorld, Solid};
use armtwin::rng::Rng;
use armtwin::scene::mesh::{self, MeshData};
use armtwin::scene::{self, MeshRef, Obstacle, SensorModel, Shape};
use armtwin::twin::sensor::Sensor;
use armtwin::twin::sensor_noise::Imperfection;
use parry3d::math::Vector;
use std::path::Path;
use std::sync::Arc;

const SEED: &str = include_str!("../../scenes/seed.toml");

/// A closed UV sphere of `radius` with `n` segments around and `n / 2`
/// from pole to pole (`2 n (n / 2 - 1)` triangles).
pub fn uv_sphere(radius: f64, n: usize) -> MeshData {
    let rings = n / 2;
    let mut v = vec![[0.0, 0.0, radius as f32]];
    for i in 1..rings {
        let theta = std::f64::consts::PI * i as f64 / rings as f64;
        for k in 0..n {
            let phi = std::f64::consts::TAU * k as f64 / n as f64;
            v.push([
                (radius * theta.sin() * phi.cos()) as f32,
                (radius * theta.sin() * phi.sin()) as f32,
                (radius * theta.cos()) as f32,
            ]);
        }
    }
    v.push([0.0, 0.0, -radius as f32]);
    let at = |i: usize, k: usize| (1 + (i - 1) * n + k % n) as u64;
    let south = (v.len() - 1) as u64;
    let mut f = Vec::new();
    for k in 0..n {
        f.push([0, at(1, k), at(1, k + 1)]);
        f.push([at(rings - 1, k), south, at(rings - 1, k + 1)]);
    }
    for i in 1..rings - 1 {
        for k in 0..n {
            f.push([at(i, k), at(i + 1, k), at(i + 1, k + 1)]);
            f.push([at(i, k), at(i + 1, k + 1), at(i, k + 1)]);
        }
    }
    mesh::from_triangles(&v, &f, [1.0; 3]).unwrap()
}

/// An open bowl: the lower half of [`uv_sphere`], no lid (not closed).
pub fn bowl(radius: f64, n: usize) -> MeshData {
    let full = uv_sphere(radius, n);
    let faces: Vec<[u64; 3]> = full
        .triangles
        .iter()
        .filter(|t| t.iter().all(|&i| full.vertices[i as usize][2] <= 1e-6))
        .map(|t| t.map(u64::from))
        .collect();
    mesh::from_triangles(&full.vertices, &faces, [1.0; 3]).unwrap()
}

/// The shipped V-block fixture (millimetres), at scale 0.001.
pub fn vblock() -> MeshData {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/meshes/vblock.stl");
    mesh::load(&path, [0.001; 3]).unwrap()
}

fn mesh_shape(name: &str, data: MeshData) -> Shape {
    Shape::Mesh(MeshRef {
        file: name.into(),
        scale: [1.0; 3],
        data: Some(Arc::new(data)),
        resolved: None,
    })
}

/// The shape kinds the bound is stated for, in docs/scenes.md's order.
const KINDS: [&str; 7] = [
    "box",
    "tilted box",
    "cylinder",
    "sphere",
    "capsule",
    "closed mesh",
    "open mesh",
];

/// A random obstacle of `kind` about `center`, 2-8 cm in extent, its yaw
/// and (but for the upright box) its tilt up to 45 degrees drawn.
fn random_obstacle(rng: &mut Rng, kind: &str, center: [f64; 3], meshes: &[Shape]) -> Obstacle {
    let r = |rng: &mut Rng| rng.uniform(0.01, 0.04);
    let shape = match kind {
        "box" | "tilted box" => Shape::Box {
            size: [0, 1, 2].map(|_| rng.uniform(0.02, 0.08)),
        },
        "cylinder" => Shape::Cylinder {
            radius: r(rng),
            height: rng.uniform(0.02, 0.08),
        },
        "sphere" => Shape::Sphere { radius: r(rng) },
        "capsule" => Shape::Capsule {
            radius: rng.uniform(0.01, 0.025),
            height: rng.uniform(0.01, 0.05),
        },
        "closed mesh" => meshes[(rng.next_u64() % 2) as usize].clone(),
        _ => meshes[2].clone(),
    };
    let tilt = if kind == "box" {
        [0.0; 2]
    } else {
        [rng.uniform(-45.0, 45.0), rng.uniform(-45.0, 45.0)]
    };
    Obstacle {
        center: [
            center[0] + rng.uniform(-0.01, 0.01),
            center[1] + rng.uniform(-0.02, 0.02),
            center[2] + rng.uniform(-0.02, 0.02),
        ],
        shape,
        yaw_deg: rng.uniform(0.0, 90.0),
        tilt_deg: tilt,
        ..Obstacle::default()
    }
}

/// The distance from `p` to the box of half extents `h` at `pose` (0 inside).
fn box_distance(p: Vector, h: Vector, pose: &parry3d::math::Pose) -> f32 {
    let local = pose.inverse_transform_point(p);
    (local.abs() - h).max(Vector::ZERO).length()
}

/// How far the perfect sensor's known surface may stand proud of each
/// shape's true surface, metres, in [`KINDS`]' order (docs/scenes.md,
/// "What the planner knows of a surface"), measured over these cases with
/// half a millimetre to spare: the upright box's 1.05 mm; on a slanting or
/// curved face a patch fitted to its points stands about as proud, but a
/// voxel across an edge or a ridge of such a surface keeps the upright
/// box around its points, and plates of those, whose corners stand out by
/// up to about two voxels.
const PROUD: [f32; 7] = [0.0011, 0.0235, 0.0125, 0.008, 0.010, 0.0205, 0.012];

/// The perfect sensor's known surface of every shape, at random poses
/// tilted up to 45 degrees beside the arm: no known solid stands prouder
/// of the true surface than [`PROUD`] states for its shape, and wherever
/// the surface was sensed around it, a point the known solids leave
/// `margin` of room is at least `margin` from the true surface (the margin
/// means what it says, for every shape).
#[test]
fn every_shapes_known_surface_keeps_its_stated_bound() {
    let s = scene::parse(SEED, "seed").unwrap();
    let arm = Arm::from_spec(&s.arm);
    let home = Joints::from_degrees(s.arm.home_deg);
    let g = arm.forward(home);
    let geometry = ArmGeometry::new(&arm, s.arm.tool_length);
    let center = [g.x + 0.07, g.y, g.z];
    let meshes = [
        mesh_shape("sphere.stl", uv_sphere(0.03, 48)),
        mesh_shape("vblock.stl", vblock()),
        mesh_shape("bowl.stl", bowl(0.035, 48)),
    ];
    let margin = 0.01f32;
    let mut rng = Rng::new(35);
    let mut parts = Vec::new();
    geometry.parts(home, &mut parts);
    let mut report = Vec::new();
    let mut failed = false;
    for (kind, bound) in KINDS.iter().zip(PROUD) {
        let (mut proud, mut short, mut checked) = (0.0f32, f32::INFINITY, 0);
        for case in 0..150 {
            let o = random_obstacle(&mut rng, kind, center, &meshes);
            let truth = Solid::from_obstacle(&o);
            let to_truth = |p: Vector| truth.parry_shape().distance_to_point(&truth.pose, p, true);
            let mut sensor = Sensor::new(
                SensorModel::Proximity,
                0.1,
                0.01,
                margin as f64,
                std::slice::from_ref(&o),
                &s.table,
                Imperfection::none(),
                &scene::OccupancyMap::default(),
            );
            let mut known = KnownWorld::new(&s.table);
            if let Some(d) = sensor.sense(&geometry, home).discovery {
                known.add(&d);
            }
            let solids: Vec<_> = known.live_solids().cloned().collect();
            assert!(!solids.is_empty(), "{kind} case {case}: nothing sensed");
            for k in &solids {
                let h = k.half_extents();
                for c in 0..8 {
                    let corner = Vector::new(
                        if c & 1 == 0 { -h.x } else { h.x },
                        if c & 2 == 0 { -h.y } else { h.y },
                        if c & 4 == 0 { -h.z } else { h.z },
                    );
                    proud = proud.max(to_truth(k.pose.transform_point(corner)));
                }
            }
            // Points around it whose nearest surface was all sensed: at
            // least 2 cm inside the sensor's range of the arm.
            let reach = truth.aabb.half_extents() + Vector::splat(0.02);
            for _ in 0..400 {
                let p = truth.aabb.center()
                    + Vector::new(
                        rng.uniform(-1.0, 1.0) as f32,
                        rng.uniform(-1.0, 1.0) as f32,
                        rng.uniform(-1.0, 1.0) as f32,
                    ) * reach;
                let t = to_truth(p);
                let near_arm = parts
                    .iter()
                    .map(|part| part.shape().distance_to_point(&part.pose, p, true))
                    .fold(f32::INFINITY, f32::min);
                if t <= 0.0 || near_arm + t > 0.1 - 0.02 {
                    continue;
                }
                let k = solids
                    .iter()
                    .map(|s| box_distance(p, s.half_extents(), &s.pose))
                    .fold(f32::INFINITY, f32::min);
                checked += 1;
                if k >= margin {
                    short = short.min(t);
                }
            }
        }
        report.push(format!(
            "{kind}: proud {:.2} mm (bound {:.2}), nearest left room {:.2} mm, {checked} points",
            proud * 1e3,
            bound * 1e3,
            short * 1e3
        ));
        failed |= checked < 2500 || proud > bound || short < margin - 1e-5;
    }
    assert!(!failed, "{}", report.join("\n"));
    eprintln!("{}", report.join("\n"));
}
