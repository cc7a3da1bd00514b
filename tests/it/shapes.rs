//! Obstacles of every shape and pose: what the perfect proximity sensor
//! lets the planner know of each (docs/scenes.md, "What the planner knows
//! of a surface"), and each shape through the twin.

use armtwin::kinematics::{Arm, Joints};
use armtwin::planning::{ArmGeometry, KnownWorld, Solid};
use armtwin::rng::Rng;
use armtwin::scene::mesh::{self, MeshData};
use armtwin::scene::{self, MeshRef, Obstacle, SensorModel, Shape};
use armtwin::twin::Imperfection;
use armtwin::twin::Sensor;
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
                &scene::OccupancyMapSettings::default(),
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

/// The obstacle block that replaces the seed scene's wall.
const WALL: &str =
    "[[obstacles]]\ncenter = [0.20, 0.13, 0.06]\nsize = [0.04, 0.16, 0.12]\nyaw_deg = 0.0\n";

/// The seed scene with `obstacles` (TOML) in place of its wall, written to
/// `dir` with `files` beside it.
fn seed_with(dir: &Path, obstacles: &str, files: &[(&str, &[u8])]) -> std::path::PathBuf {
    assert!(SEED.contains(WALL));
    for (name, bytes) in files {
        std::fs::write(dir.join(name), bytes).unwrap();
    }
    let path = dir.join("s.toml");
    std::fs::write(&path, SEED.replacen(WALL, obstacles, 1)).unwrap();
    path
}

/// A binary STL of `triangles`.
fn binary_stl(triangles: &[[[f32; 3]; 3]]) -> Vec<u8> {
    let mut out = vec![b' '; 80];
    out.extend_from_slice(&(triangles.len() as u32).to_le_bytes());
    for t in triangles {
        out.extend_from_slice(&[0u8; 12]);
        for p in t {
            for c in p {
                out.extend_from_slice(&c.to_le_bytes());
            }
        }
        out.extend_from_slice(&[0u8; 2]);
    }
    out
}

/// The bad-input contract: exit 2, one line naming the file and `field`,
/// no panic, nothing on stdout.
fn refused(scene: &Path, field: &str) -> String {
    let out = crate::util::armtwin(&["run", scene.to_str().unwrap(), "--no-record", "--json"]);
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(out.stdout.is_empty(), "{err}");
    assert!(
        !err.contains("panicked") && !err.contains("backtrace"),
        "{err}"
    );
    assert_eq!(err.trim_end().lines().count(), 1, "{err:?}");
    assert!(
        err.contains("s.toml") && err.contains(field),
        "{field}: {err}"
    );
    err
}

#[test]
fn bad_shapes_and_meshes_are_one_line_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = |body: &str| format!("[[obstacles]]\ncenter = [0.2, 0.13, 0.06]\n{body}\n");
    let cases: Vec<(String, &str, &str)> = vec![
        (
            o("shape = \"cone\"\nradius = 0.02"),
            "obstacles[0]",
            "unknown shape",
        ),
        (
            o("shape = \"sphere\"\nsize = [0.1, 0.1, 0.1]"),
            "obstacles[0]",
            "has no `size`",
        ),
        (
            o("shape = \"cylinder\"\nradius = 0.02"),
            "obstacles[0]",
            "missing field `height`",
        ),
        (
            o("shape = \"sphere\"\nradius = 0.0"),
            "obstacles[0].radius",
            "> 0",
        ),
        (
            o("shape = \"capsule\"\nradius = 0.02\nheight = 0.0"),
            "obstacles[0].height",
            "> 0",
        ),
        (
            o("size = [0.1, 0.1, 0.1]\nrotation_deg = [0.0, 10.0, 5.0]\nyaw_deg = 5.0"),
            "obstacles[0]",
            "both given",
        ),
        (
            o("size = [0.1, 0.1, 0.1]\nrotation_deg = [0.0, 1e9, 5.0]"),
            "obstacles[0].rotation_deg[1]",
            "between",
        ),
        (
            o("shape = \"mesh\"\nmesh = \"missing.stl\""),
            "obstacles[0].mesh",
            "missing.stl",
        ),
        (
            o("shape = \"mesh\"\nmesh = \"notes.txt\""),
            "obstacles[0].mesh",
            "not an STL or OBJ",
        ),
        (
            o("shape = \"mesh\"\nmesh = \"empty.stl\""),
            "obstacles[0].mesh",
            "no triangles",
        ),
        (
            o("shape = \"mesh\"\nmesh = \"flat.stl\""),
            "obstacles[0].mesh",
            "degenerate",
        ),
        (
            o("shape = \"mesh\"\nmesh = \"nan.stl\""),
            "obstacles[0].mesh",
            "not finite",
        ),
        (
            o("shape = \"mesh\"\nmesh = \"garbage.stl\""),
            "obstacles[0].mesh",
            "cannot read as a mesh",
        ),
        (
            o("shape = \"mesh\"\nmesh = \"vblock.stl\"\nscale = 0.0"),
            "obstacles[0].scale[0]",
            "> 0",
        ),
        (
            o("shape = \"mesh\"\nmesh = \"vblock.stl\""),
            "obstacles[0].scale",
            "millimetres",
        ),
        (
            o("shape = \"mesh\"\nmesh = \"huge.stl\""),
            "obstacles[0].mesh",
            "at most 200000",
        ),
    ];
    let tri = [[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.1, 0.0]];
    let huge: Vec<[[f32; 3]; 3]> = (0..200_001)
        .map(|i| {
            let x = (i % 1000) as f32 * 1e-4;
            let y = (i / 1000) as f32 * 1e-4;
            [[x, y, 0.0], [x + 1e-4, y, 0.0], [x, y + 1e-4, 0.0]]
        })
        .collect();
    let files: Vec<(&str, Vec<u8>)> = vec![
        ("notes.txt", b"not a mesh".to_vec()),
        ("empty.stl", binary_stl(&[])),
        ("flat.stl", binary_stl(&[[[0.0; 3], [0.1, 0.0, 0.0], [0.2, 0.0, 0.0]]])),
        (
            "nan.stl",
            b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 nan\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid x\n".to_vec(),
        ),
        ("garbage.stl", vec![7u8; 300]),
        ("vblock.stl", std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/meshes/vblock.stl")).unwrap()),
        ("huge.stl", binary_stl(&huge)),
        ("ok.stl", binary_stl(&[tri])),
    ];
    let files: Vec<(&str, &[u8])> = files.iter().map(|(n, b)| (*n, b.as_slice())).collect();
    for (obstacles, field, says) in &cases {
        let scene = seed_with(d, obstacles, &files);
        let err = refused(&scene, field);
        assert!(err.contains(says), "{obstacles}: {err}");
    }
}

#[test]
fn every_shape_reads_and_writes_back_as_written() {
    let dir = tempfile::tempdir().unwrap();
    let stl = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/meshes/vblock.stl");
    let text = format!(
        "[[obstacles]]\ncenter = [0.1, 0.2, 0.03]\nsize = [0.02, 0.04, 0.06]\nyaw_deg = 15.0\n\n\
         [[obstacles]]\ncenter = [0.1, 0.2, 0.05]\nshape = \"cylinder\"\nradius = 0.02\nheight = 0.1\nrotation_deg = [10.0, -5.0, 30.0]\n\n\
         [[obstacles]]\ncenter = [0.2, 0.2, 0.03]\nshape = \"sphere\"\nradius = 0.03\nyaw_deg = 0.0\n\n\
         [[obstacles]]\ncenter = [0.3, 0.2, 0.03]\nshape = \"capsule\"\nradius = 0.01\nheight = 0.04\nyaw_deg = 0.0\n\n\
         [[obstacles]]\ncenter = [0.3, 0.1, 0.0]\nshape = \"mesh\"\nmesh = {:?}\nscale = 0.001\nyaw_deg = 90.0\n",
        stl.display().to_string()
    );
    let layout = scene::parse_layout_in(&text, dir.path()).unwrap();
    let names: Vec<&str> = layout.obstacles.iter().map(|o| o.shape.name()).collect();
    assert_eq!(names, ["box", "cylinder", "sphere", "capsule", "mesh"]);
    assert_eq!(layout.obstacles[1].tilt_deg, [10.0, -5.0]);
    assert_eq!(layout.obstacles[1].yaw_deg, 30.0);
    let data = layout.obstacles[4].shape.mesh().unwrap();
    assert!(data.closed && data.triangles.len() == 24, "{data:?}");
    assert!((data.upper[2] - 0.06).abs() < 1e-6, "{:?}", data.upper);
    let written = armtwin::batch::generate::to_toml(&layout);
    assert_eq!(written, text);
}

/// One obstacle of each shape in the seed scene's way, as a layout run by
/// every sensor: each places the body without touching anything, and the
/// object sensor reports each shape as it is (its known solids are the
/// true shapes).
#[test]
fn every_shape_in_the_way_is_avoided_by_every_sensor() {
    let stl = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/meshes/vblock.stl");
    let layouts = [
        "shape = \"cylinder\"\ncenter = [0.20, 0.13, 0.08]\nradius = 0.03\nheight = 0.16\n".to_string(),
        "shape = \"sphere\"\ncenter = [0.20, 0.13, 0.05]\nradius = 0.05\n".into(),
        "shape = \"capsule\"\ncenter = [0.20, 0.13, 0.09]\nradius = 0.025\nheight = 0.13\n".into(),
        "center = [0.20, 0.13, 0.06]\nsize = [0.04, 0.16, 0.12]\nrotation_deg = [20.0, 0.0, 10.0]\n".into(),
        format!(
            "shape = \"mesh\"\nmesh = {:?}\nscale = [0.001, 0.0015, 0.002]\ncenter = [0.20, 0.13, 0.0]\n",
            stl.display().to_string()
        ),
    ];
    let dir = tempfile::tempdir().unwrap();
    for (k, body) in layouts.iter().enumerate() {
        let layout = dir.path().join(format!("l{k}.toml"));
        std::fs::write(&layout, format!("[[obstacles]]\n{body}")).unwrap();
        for sensor in ["proximity", "object", "contact"] {
            let out = crate::util::armtwin(&[
                "run",
                "scenes/seed.toml",
                "--obstacles",
                layout.to_str().unwrap(),
                "--sensor",
                sensor,
                "--no-record",
                "--json",
            ]);
            let err = String::from_utf8_lossy(&out.stderr);
            let report: serde_json::Value = serde_json::from_slice(&out.stdout)
                .unwrap_or_else(|e| panic!("{body} {sensor}: {e}: {err}"));
            assert_eq!(report["outcome"], "placed", "{body} {sensor}: {report}");
            assert_eq!(report["collisions"], 0, "{body} {sensor}");
            if sensor != "contact" {
                assert_eq!(report["discovered_obstacles"], 1, "{body} {sensor}");
            }
        }
    }
}

/// `gen --shapes --tilt --mesh` draws every shape asked for, tilted within
/// the bound, standing on the table, each layout read back as written;
/// without the flags a seed gives the layout it gave before shapes.
#[test]
fn gen_draws_every_shape_asked_for() {
    let stl = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/meshes/vblock.stl");
    let mut seen = std::collections::BTreeSet::new();
    for seed in 0..40 {
        let out = crate::util::armtwin(&[
            "gen",
            "--obstacles",
            "3",
            "--seed",
            &seed.to_string(),
            "--size",
            "0.04..0.1",
            "--shapes",
            "box,cylinder,sphere,capsule,mesh",
            "--mesh",
            stl.to_str().unwrap(),
            "--tilt",
            "30",
        ]);
        let text = String::from_utf8(out.stdout).unwrap();
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let layout = scene::parse_layout(&text).unwrap();
        assert_eq!(
            armtwin::batch::generate::to_toml(&layout),
            text.split_once('\n').unwrap().1
        );
        for o in &layout.obstacles {
            seen.insert(o.shape.name());
            assert!(o.tilt_deg.iter().all(|t| t.abs() <= 30.0), "{o:?}");
            let (lo, hi) = armtwin::planning::tilted_bounds(o);
            let bottom = o.center[2] + lo[2];
            assert!(
                (0.0..=0.0011).contains(&bottom),
                "{o:?}: bottom at {bottom}"
            );
            let extent = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
            assert!(extent <= 0.1 * 1.8, "{o:?}: {extent}");
        }
    }
    assert_eq!(seen.len(), 5, "{seen:?}");
    // The same seed without the new flags: boxes only, as before.
    let plain = crate::util::armtwin(&["gen", "--obstacles", "3", "--seed", "7"]);
    let text = String::from_utf8(plain.stdout).unwrap();
    assert!(
        !text.contains("shape") && !text.contains("rotation_deg"),
        "{text}"
    );
}

/// Real objects' meshes that this project did not make (ASCII and binary
/// STL, open and closed, up to 69,451 triangles) read as what they are,
/// and a layout of each in the way is placed by both sensors with no
/// collision.
#[test]
fn real_objects_meshes_read_and_are_avoided() {
    let assets = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/meshes");
    for (name, triangles, closed) in [
        ("teapot", 6320, false),
        ("spot", 5856, true),
        ("bunny", 69451, false),
    ] {
        let stl = assets.join(format!("{name}.stl"));
        let data = scene::mesh::load(&stl, [1.0; 3]).unwrap();
        assert_eq!(
            (data.triangles.len(), data.closed),
            (triangles, closed),
            "{name}"
        );
        let dir = tempfile::tempdir().unwrap();
        let layout = dir.path().join("layout.toml");
        let out = crate::util::armtwin(&[
            "gen",
            "--obstacles",
            "1",
            "--near-path",
            "0.05",
            "--size",
            "0.12..0.16",
            "--shapes",
            "mesh",
            "--mesh",
            stl.to_str().unwrap(),
            "--tilt",
            "30",
            "--seed",
            "35",
            "--out",
            layout.to_str().unwrap(),
        ]);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        for sensor in ["proximity", "object"] {
            let out = crate::util::armtwin(&[
                "run",
                "scenes/seed.toml",
                "--obstacles",
                layout.to_str().unwrap(),
                "--sensor",
                sensor,
                "--json",
                "--no-record",
            ]);
            let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
            assert_eq!(report["outcome"], "placed", "{name} {sensor}");
            assert_eq!(report["collisions"], 0, "{name} {sensor}");
            assert_eq!(report["discovered_obstacles"], 1, "{name} {sensor}");
        }
    }
}

/// A layout that `gen --out` writes names its meshes from its own folder,
/// so that the folder moves with its meshes and still reads.
#[test]
fn gen_names_meshes_from_the_layout_folder() {
    let dir = tempfile::tempdir().unwrap();
    let study = dir.path().join("study");
    std::fs::create_dir_all(study.join("meshes")).unwrap();
    std::fs::create_dir_all(study.join("layouts")).unwrap();
    let stl = study.join("meshes/vblock.stl");
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/meshes/vblock.stl"),
        &stl,
    )
    .unwrap();
    let layout = study.join("layouts/one.toml");
    let out = crate::util::armtwin(&[
        "gen",
        "--obstacles",
        "1",
        "--shapes",
        "mesh",
        "--mesh",
        stl.to_str().unwrap(),
        "--out",
        layout.to_str().unwrap(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&layout).unwrap();
    assert!(text.contains("mesh = \"../meshes/vblock.stl\""), "{text}");
    let moved = dir.path().join("moved");
    std::fs::rename(&study, &moved).unwrap();
    let read = scene::load_layout(&moved.join("layouts/one.toml")).unwrap();
    assert!(matches!(&read.obstacles[0].shape, scene::Shape::Mesh(m) if m.data.is_some()));
}

/// `urdf --with-scene` writes each shape as itself (a capsule as a
/// cylinder and two spheres, a mesh as its file at its scale), at the
/// obstacle's rotation.
#[test]
fn the_urdf_has_every_shape_as_itself() {
    let loaded = scene::load(Path::new("scenes/workcell.toml")).unwrap();
    let options = armtwin::export::urdf::UrdfOptions { with_scene: true };
    let text =
        armtwin::export::urdf::to_string(&armtwin::export::urdf::robot(&loaded.scene, options))
            .unwrap();
    let robot = urdf_rs::read_from_string(&text).unwrap();
    let link = |i: usize| {
        let name = format!("obstacle_{i}");
        let l = robot.links.iter().find(|l| l.name == name).unwrap();
        let j = robot.joints.iter().find(|j| j.child.link == name).unwrap();
        (l.collision.clone(), j.origin.clone())
    };
    let (c, _) = link(0);
    assert!(
        matches!(c[0].geometry, urdf_rs::Geometry::Cylinder { radius, length } if radius == 0.035 && length == 0.20),
        "{c:?}"
    );
    let (c, origin) = link(1);
    assert!(
        matches!(c[0].geometry, urdf_rs::Geometry::Box { .. }),
        "{c:?}"
    );
    let rpy = origin.rpy.0;
    assert!(
        (rpy[0] - 25f64.to_radians()).abs() < 1e-12 && rpy[1] == 0.0,
        "{rpy:?}"
    );
    assert!((rpy[2] - 30f64.to_radians()).abs() < 1e-12, "{rpy:?}");
    let (c, _) = link(2);
    let urdf_rs::Geometry::Mesh { filename, scale } = &c[0].geometry else {
        panic!("{c:?}");
    };
    assert!(
        Path::new(filename).is_absolute() && Path::new(filename).is_file(),
        "{filename}"
    );
    assert_eq!(scale.as_ref().map(|s| s.0), Some([0.001; 3]));
}

/// A shape of each kind crossing the way as `scenes/crossing.toml`'s box
/// does (its path, a tilt): every sensor's run ends without a collision,
/// and the recording of each is one Rerun verifies.
#[test]
fn every_shape_moves() {
    let crossing = include_str!("../../scenes/crossing.toml");
    let from = "size = [0.05, 0.05, 0.12]\n";
    assert!(crossing.contains(from));
    let stl = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/meshes/vblock.stl");
    let shapes = [
        "shape = \"cylinder\"\nradius = 0.025\nheight = 0.12\nrotation_deg = [10.0, 0.0, 0.0]\n"
            .to_string(),
        "shape = \"sphere\"\nradius = 0.04\n".into(),
        "shape = \"capsule\"\nradius = 0.025\nheight = 0.07\n".into(),
        format!(
            "shape = \"mesh\"\nmesh = {:?}\nscale = 0.0008\n",
            stl.display().to_string()
        ),
    ];
    let dir = tempfile::tempdir().unwrap();
    let rerun = crate::util::outside_tool(
        crate::util::rerun_cli(),
        "the rerun CLI (pip install rerun-sdk of the pinned version; RERUN_VENV)",
    );
    for (k, shape) in shapes.iter().enumerate() {
        let scene = dir.path().join(format!("moving{k}.toml"));
        std::fs::write(&scene, crossing.replacen(from, shape, 1)).unwrap();
        for sensor in ["proximity", "object"] {
            let rrd = dir.path().join(format!("moving{k}-{sensor}.rrd"));
            let out = crate::util::armtwin(&[
                "run",
                scene.to_str().unwrap(),
                "--sensor",
                sensor,
                "--save",
                rrd.to_str().unwrap(),
                "--json",
            ]);
            let err = String::from_utf8_lossy(&out.stderr);
            let report: serde_json::Value = serde_json::from_slice(&out.stdout)
                .unwrap_or_else(|e| panic!("{shape} {sensor}: {e}: {err}"));
            assert_eq!(report["collisions"], 0, "{shape} {sensor}: {report}");
            assert_eq!(
                report["discovered_obstacles"], 1,
                "{shape} {sensor}: {report}"
            );
            if let Some(cli) = &rerun {
                let verify = std::process::Command::new(cli)
                    .args(["rrd", "verify"])
                    .arg(&rrd)
                    .output()
                    .unwrap();
                assert!(
                    verify.status.success(),
                    "{}",
                    String::from_utf8_lossy(&verify.stderr)
                );
            }
        }
    }
}
