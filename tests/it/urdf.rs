//! `armtwin urdf`: the file it writes is a robot other tools load with the
//! twin's kinematics and shapes. Rapier's own URDF loader builds a
//! multibody whose tool point follows `kinematics` at random
//! configurations; the joints are the scene's; the shapes are the ones the
//! planner and the twin use; Rerun's URDF loader reads it; bad input is
//! one line, exit 2 and no file.

use crate::util::armtwin;
use armtwin::export::urdf::{self as export, JOINTS, LINKS, ROOT, TOOL_JOINT};
use armtwin::kinematics::{Arm, Joints};
use armtwin::planning::{ArmGeometry, PartKind, PartShape};
use armtwin::rng::Rng;
use armtwin::scene::{self, LoadedScene};
use nalgebra::{Isometry3, Point3, Translation3, Unit, UnitQuaternion, Vector3};
use rapier3d::prelude::*;
use rapier3d_urdf::{UrdfLoaderOptions, UrdfMultibodyOptions, UrdfRobot};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Random configurations per scene.
const CONFIGURATIONS: usize = 200;
/// How far the loaded model's tool point may be from `Arm::forward`:
/// Rapier computes in f32, whose rounding at half a metre is about 3e-8 m
/// per operation.
const RAPIER_TOL: f64 = 1e-6;
/// The same through the URDF's joints composed in f64: only rounding.
const F64_TOL: f64 = 1e-12;

/// Every shipped scene that loads (all of them should).
fn scenes() -> Vec<LoadedScene> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir("scenes")
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    paths.sort();
    let loaded: Vec<LoadedScene> = paths.iter().map(|p| scene::load(p).unwrap()).collect();
    assert!(loaded.len() >= 6, "{} scenes", loaded.len());
    loaded
}

/// `armtwin urdf SCENE --out DIR/NAME.urdf [--with-scene]`, returning the path.
fn export_file(scene: &Path, dir: &Path, with_scene: bool) -> PathBuf {
    let name = scene.file_stem().unwrap().to_string_lossy();
    let out = dir.join(format!("{name}.urdf"));
    let mut args = vec![
        "urdf",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    if with_scene {
        args.push("--with-scene");
    }
    let run = armtwin(&args);
    assert_eq!(
        run.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(run.stdout.is_empty(), "with --out, nothing on stdout");
    out
}

/// A random configuration within the arm's limits.
fn random_joints(arm: &Arm, rng: &mut Rng) -> Joints {
    let (lo, hi) = (arm.limits.min, arm.limits.max);
    Joints::new(
        rng.uniform(lo[0], hi[0]),
        rng.uniform(lo[1], hi[1]),
        rng.uniform(lo[2], hi[2]),
    )
}

/// The four joint values the twin drives, by URDF joint name.
fn joint_values(q: Joints) -> [(&'static str, f64); 4] {
    [
        (JOINTS[0], q.yaw),
        (JOINTS[1], q.shoulder),
        (JOINTS[2], q.elbow),
        (TOOL_JOINT, export::tool_pitch(q)),
    ]
}

/// The URDF as Rapier's loader builds it: a multibody rooted at the fixed
/// table, with the multibody link of each named joint's child.
struct RapierArm {
    bodies: RigidBodySet,
    multibodies: MultibodyJointSet,
    /// (joint name, its child's multibody link id).
    joints: Vec<(String, MultibodyLinkId)>,
    tool: MultibodyLinkId,
}

impl RapierArm {
    fn load(path: &Path) -> Self {
        let options = UrdfLoaderOptions {
            make_roots_fixed: true,
            ..Default::default()
        };
        let (robot, urdf) = UrdfRobot::from_file(path, options, None).unwrap();
        let names: Vec<String> = robot
            .joints
            .iter()
            .map(|j| urdf.joints[j.urdf_joint_index].name.clone())
            .collect();
        let tool_index = robot
            .links
            .iter()
            .position(|l| urdf.links[l.urdf_link_index].name == "tool")
            .expect("a tool link");
        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();
        let mut multibodies = MultibodyJointSet::new();
        let handles = robot.insert_using_multibody_joints(
            &mut bodies,
            &mut colliders,
            &mut multibodies,
            UrdfMultibodyOptions::JOINTS_ARE_KINEMATIC,
        );
        let link_of =
            |h: RigidBodyHandle| *multibodies.rigid_body_link(h).expect("in the multibody");
        let joints = names
            .into_iter()
            .zip(&handles.joints)
            .map(|(n, h)| (n, link_of(h.link2)))
            .collect();
        let tool = link_of(handles.links[tool_index].body);
        // The multibody learns that its root is fixed (and drops the root's
        // six free coordinates) when it next reads the root body.
        if let Some(mb) = multibodies.get_multibody_mut(tool.multibody) {
            mb.forward_kinematics(&bodies, true);
        }
        Self {
            bodies,
            multibodies,
            joints,
            tool,
        }
    }

    /// Sets the four joints to `q` (and the tool upright), then returns
    /// the tool link's pose, table frame.
    fn tool_pose(&mut self, q: Joints) -> Pose {
        let mb = self
            .multibodies
            .get_multibody_mut(self.tool.multibody)
            .unwrap();
        assert_eq!(mb.ndofs(), 4, "yaw, shoulder, elbow, tool_pitch");
        // Displacements, not positions, are what a multibody takes.
        let mut disp = vec![0.0; mb.ndofs()];
        for (name, value) in joint_values(q) {
            let (_, link) = self
                .joints
                .iter()
                .find(|(n, _)| n == name)
                .unwrap_or_else(|| panic!("no joint {name}"));
            let l = mb.link(link.id).unwrap();
            disp[l.assembly_id()] = value as f32 - l.joint().coords()[3];
        }
        mb.apply_displacements(&disp);
        mb.forward_kinematics(&self.bodies, false);
        *mb.link(self.tool.id).unwrap().local_to_world()
    }
}

fn to_point(v: Vector) -> Point3<f64> {
    Point3::new(v.x.into(), v.y.into(), v.z.into())
}

#[test]
fn rapier_loads_the_urdf_and_its_tool_point_follows_the_kinematics() {
    let dir = tempfile::tempdir().unwrap();
    let mut worst: (f64, String) = (0.0, String::new());
    let mut compared = 0;
    for loaded in scenes() {
        let arm = Arm::from_spec(&loaded.scene.arm);
        let geometry = ArmGeometry::new(&arm, loaded.scene.arm.tool_length);
        let path = export_file(&loaded.path, dir.path(), false);
        let mut model = RapierArm::load(&path);
        let mut rng = Rng::new(14);
        for _ in 0..CONFIGURATIONS {
            let q = random_joints(&arm, &mut rng);
            let pose = model.tool_pose(q);
            let grip = to_point(pose.translation);
            let tip = to_point(pose.transform_point(Vector::new(
                0.0,
                0.0,
                -(geometry.tool_length as f32),
            )));
            for (got, want, what) in [
                (grip, arm.forward(q), "gripper point"),
                (tip, geometry.tool_tip(q), "tool tip"),
            ] {
                let err = (got - want).norm();
                assert!(
                    err < RAPIER_TOL,
                    "{}: {what} at {q:?} off by {err:e} m",
                    loaded.path.display()
                );
                if err > worst.0 {
                    worst = (err, format!("{} {what} at {q:?}", loaded.path.display()));
                }
            }
            compared += 1;
        }
    }
    eprintln!(
        "rapier3d-urdf: {compared} configurations, max mismatch {:.3e} m ({})",
        worst.0, worst.1
    );
}

/// A URDF origin (or joint rotation) as an f64 isometry: `rpy` is
/// fixed-axis roll, pitch, yaw.
fn iso(o: &urdf_rs::Pose) -> Isometry3<f64> {
    let [x, y, z] = o.xyz.0;
    let [r, p, w] = o.rpy.0;
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(r, p, w),
    )
}

/// Every link's pose at joint values `values`, composed from the URDF's
/// own joints in f64: the description, read as any URDF consumer does.
fn link_poses(robot: &urdf_rs::Robot, values: &[(&str, f64)]) -> Vec<(String, Isometry3<f64>)> {
    let mut poses = vec![(ROOT.to_string(), Isometry3::identity())];
    // Parents come before children in the file; loop until all are placed
    // so the test does not depend on that.
    while poses.len() < robot.links.len() {
        let before = poses.len();
        for j in &robot.joints {
            let placed = |n: &str| poses.iter().any(|(m, _)| m == n);
            if placed(&j.child.link) || !placed(&j.parent.link) {
                continue;
            }
            let parent = poses.iter().find(|(m, _)| *m == j.parent.link).unwrap().1;
            let mut motion = Isometry3::identity();
            if j.joint_type == urdf_rs::JointType::Revolute {
                let v = values.iter().find(|(n, _)| *n == j.name).unwrap().1;
                let axis = Unit::new_normalize(Vector3::from(j.axis.xyz.0));
                motion.rotation = UnitQuaternion::from_axis_angle(&axis, v);
            }
            poses.push((j.child.link.clone(), parent * iso(&j.origin) * motion));
        }
        assert!(poses.len() > before, "links not connected to {ROOT}");
    }
    poses
}

/// The capsule a link's collision shapes make: the centres of its two
/// spheres and their radius, table frame.
fn capsule_of(link: &urdf_rs::Link, pose: &Isometry3<f64>) -> (Point3<f64>, Point3<f64>, f64) {
    let mut ends = Vec::new();
    let mut cylinder = None;
    for c in &link.collision {
        match c.geometry {
            urdf_rs::Geometry::Sphere { radius } => {
                ends.push((pose * iso(&c.origin) * Point3::origin(), radius));
            }
            urdf_rs::Geometry::Cylinder { radius, length } => {
                let at = pose * iso(&c.origin);
                let half = at * Vector3::z() * (0.5 * length);
                let mid = at * Point3::origin();
                cylinder = Some((mid - half, mid + half, radius));
            }
            ref g => panic!("{}: unexpected shape {g:?}", link.name),
        }
    }
    assert_eq!(ends.len(), 2, "{}: two end spheres", link.name);
    let (c0, c1, cr) = cylinder.expect("a cylinder");
    let (a, b) = (ends[0].0, ends[1].0);
    // The cylinder spans exactly the spheres' centres, either way round.
    let spans = ((c0 - a).norm() + (c1 - b).norm()).min((c0 - b).norm() + (c1 - a).norm());
    assert!(
        spans < F64_TOL,
        "{}: cylinder off its spheres by {spans:e}",
        link.name
    );
    assert_eq!(ends[0].1, cr, "{}", link.name);
    assert_eq!(ends[1].1, cr, "{}", link.name);
    (a, b, cr)
}

#[test]
fn the_urdf_joints_compose_to_the_kinematics_and_the_twins_shapes() {
    let dir = tempfile::tempdir().unwrap();
    let mut worst = 0.0f64;
    let mut parts = Vec::new();
    for loaded in scenes() {
        let arm = Arm::from_spec(&loaded.scene.arm);
        let geometry = ArmGeometry::new(&arm, loaded.scene.arm.tool_length);
        let path = export_file(&loaded.path, dir.path(), false);
        let robot = urdf_rs::read_file(&path).unwrap();
        let mut rng = Rng::new(41);
        for _ in 0..CONFIGURATIONS {
            let q = random_joints(&arm, &mut rng);
            let poses = link_poses(&robot, &joint_values(q));
            let pose_of = |n: &str| poses.iter().find(|(m, _)| m == n).unwrap().1;
            let grip = pose_of("tool") * Point3::origin();
            let err = (grip - arm.forward(q)).norm();
            assert!(err < F64_TOL, "{q:?}: gripper point off by {err:e} m");
            worst = worst.max(err);

            // Link by link, the capsules the planner checks and the twin
            // simulates ([`ArmGeometry::parts`]).
            geometry.parts(q, &mut parts);
            for (name, kind) in [
                ("column", PartKind::Column),
                ("upper_arm", PartKind::UpperArm),
                ("forearm", PartKind::Forearm),
                ("tool", PartKind::Tool),
            ] {
                let link = robot.links.iter().find(|l| l.name == name).unwrap();
                let (a, b, radius) = capsule_of(link, &pose_of(name));
                let part = parts.iter().find(|p| p.kind == kind).unwrap();
                let PartShape::Capsule(c) = &part.shape else {
                    panic!("{name} is a capsule in the twin");
                };
                let (pa, pb) = (to_point(c.segment.a), to_point(c.segment.b));
                // The twin's capsules are f32.
                let off = ((a - pa).norm()).max((b - pb).norm());
                assert!(off < RAPIER_TOL, "{name} at {q:?}: ends off by {off:e} m");
                assert!((radius - f64::from(c.radius)).abs() < 1e-7, "{name} radius");
                // Visual and collision shapes are the same.
                assert_eq!(link.visual.len(), link.collision.len(), "{name}");
            }
        }
    }
    eprintln!("f64 composition of the URDF joints: max gripper mismatch {worst:.3e} m");
}

#[test]
fn the_joints_are_the_scenes() {
    for loaded in scenes() {
        let spec = &loaded.scene.arm;
        let arm = Arm::from_spec(spec);
        let text = export::to_string(&export::robot(&loaded.scene, Default::default())).unwrap();
        let robot = urdf_rs::read_from_string(&text).unwrap();
        assert_eq!(robot.name, loaded.scene.name);
        let joint = |n: &str| robot.joints.iter().find(|j| j.name == n).unwrap();
        let axes = [[0.0, 0.0, 1.0], [0.0, -1.0, 0.0], [0.0, -1.0, 0.0]];
        let parents = [ROOT, "column", "upper_arm"];
        for (i, name) in JOINTS.iter().enumerate() {
            let j = joint(name);
            assert_eq!(j.joint_type, urdf_rs::JointType::Revolute, "{name}");
            assert_eq!(j.axis.xyz.0, axes[i], "{name}");
            assert_eq!(j.parent.link, parents[i], "{name}");
            assert_eq!(j.child.link, LINKS[i], "{name}");
            assert_eq!(
                [j.limit.lower, j.limit.upper],
                [arm.limits.min[i], arm.limits.max[i]]
            );
            assert_eq!(j.limit.velocity, spec.max_speed_deg_s.to_radians());
        }
        let limits_deg = [
            spec.yaw_limits_deg,
            spec.shoulder_limits_deg,
            spec.elbow_limits_deg,
        ];
        for (name, deg) in JOINTS.iter().zip(limits_deg) {
            let j = joint(name);
            let back = [j.limit.lower.to_degrees(), j.limit.upper.to_degrees()];
            assert!((back[0] - deg[0]).abs() < 1e-9 && (back[1] - deg[1]).abs() < 1e-9);
        }
        // The tool joint covers every value -(shoulder + elbow) takes.
        let tool = joint(TOOL_JOINT);
        let (lo, hi) = (arm.limits.min, arm.limits.max);
        for (s, e) in [
            (lo[1], lo[2]),
            (lo[1], hi[2]),
            (hi[1], lo[2]),
            (hi[1], hi[2]),
        ] {
            let v = export::tool_pitch(Joints::new(0.0, s, e));
            assert!(tool.limit.lower <= v && v <= tool.limit.upper, "{v}");
        }
        // Exactly the arm: the table frame and four moving links.
        let mut names: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
        names.sort();
        let mut want = [ROOT].into_iter().chain(LINKS).collect::<Vec<_>>();
        want.sort();
        assert_eq!(names, want);
    }
}

#[test]
fn with_scene_adds_the_table_and_every_obstacle_as_fixed_links() {
    let loaded = scene::load(Path::new("scenes/wall.toml")).unwrap();
    assert!(!loaded.scene.obstacles.is_empty());
    let options = export::UrdfOptions { with_scene: true };
    let text = export::to_string(&export::robot(&loaded.scene, options)).unwrap();
    let robot = urdf_rs::read_from_string(&text).unwrap();
    let table = robot.links.iter().find(|l| l.name == ROOT).unwrap();
    assert_eq!(table.collision.len(), 1, "the table box");
    for (i, o) in loaded.scene.obstacles.iter().enumerate() {
        let name = format!("obstacle_{i}");
        let link = robot.links.iter().find(|l| l.name == name).unwrap();
        let urdf_rs::Geometry::Box { size } = &link.collision[0].geometry else {
            panic!("{name} is a box");
        };
        assert_eq!(Some(size.0), o.shape.box_size());
        let j = robot.joints.iter().find(|j| j.child.link == name).unwrap();
        assert_eq!(j.joint_type, urdf_rs::JointType::Fixed);
        assert_eq!(j.parent.link, ROOT);
        assert_eq!(j.origin.xyz.0, o.center);
    }
    // Rapier loads the scene version too, and it still has four joints.
    let dir = tempfile::tempdir().unwrap();
    let path = export_file(&loaded.path, dir.path(), true);
    let mut model = RapierArm::load(&path);
    let arm = Arm::from_spec(&loaded.scene.arm);
    let q = Joints::from_degrees(loaded.scene.arm.home_deg);
    let err = (to_point(model.tool_pose(q).translation) - arm.forward(q)).norm();
    assert!(err < RAPIER_TOL, "{err:e}");
}

#[test]
fn without_out_the_urdf_goes_to_stdout() {
    let run = armtwin(&["urdf", "scenes/seed.toml"]);
    assert_eq!(run.status.code(), Some(0));
    let text = String::from_utf8(run.stdout).unwrap();
    assert!(text.starts_with("<?xml"), "{text}");
    let robot = urdf_rs::read_from_string(&text).unwrap();
    assert_eq!(robot.name, "seed");
}

// ---- Rerun's URDF loader ----------------------------------------------

/// The rerun venv's Python, or `None` (a skip) outside CI, as the other
/// recording tests do.
fn rerun_python() -> Option<(PathBuf, PathBuf)> {
    let found = std::env::var_os("RERUN_VENV").and_then(|v| {
        let bin = Path::new(&v).join("bin");
        let (py, cli) = (bin.join("python"), bin.join("rerun"));
        (py.is_file() && cli.is_file()).then_some((py, cli))
    });
    crate::util::outside_tool(
        found,
        "RERUN_VENV is unset: the Rerun loader check needs rerun-sdk==0.36.3's \
         Python (.ci/run sets it up)",
    )
}

/// Loads the URDF with Rerun's own loader, logs it into an .rrd, and
/// prints the tool link's origin for each configuration (one per line of
/// stdin: yaw shoulder elbow tool_pitch) as composed by Rerun's joint
/// transforms.
const RERUN_SCRIPT: &str = r#"
import sys
import numpy as np
import rerun as rr
from rerun.urdf import UrdfTree

urdf, rrd = sys.argv[1], sys.argv[2]
rec = rr.RecordingStream("armtwin_urdf_check")
rec.save(rrd)
# The built-in URDF importer, as `rerun arm.urdf` uses it.
rec.log_file_from_path(urdf)
rec.flush()

tree = UrdfTree.from_file_path(urdf)
joints = {j.child_link: j for j in tree.joints()}

def matrix(joint, value):
    t = joint._inner.compute_transform(value, clamp=False)
    x, y, z, w = t["quaternion_xyzw"]
    m = np.eye(4)
    m[:3, :3] = [
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ]
    m[:3, 3] = t["translation"]
    return m

for line in sys.stdin:
    values = dict(zip(["yaw", "shoulder", "elbow", "tool_pitch"], map(float, line.split())))
    link, m = "tool", np.eye(4)
    while link in joints:
        j = joints[link]
        m = matrix(j, values.get(j.name, 0.0)) @ m
        link = j.parent_link
    print(link, *m[:3, 3])
"#;

#[test]
fn rerun_loads_the_urdf_with_every_link_and_the_same_kinematics() {
    let Some((python, cli)) = rerun_python() else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let loaded = scene::load(Path::new("scenes/seed.toml")).unwrap();
    let urdf = export_file(&loaded.path, dir.path(), true);
    let rrd = dir.path().join("seed.rrd");
    let script = dir.path().join("check.py");
    std::fs::write(&script, RERUN_SCRIPT).unwrap();

    let arm = Arm::from_spec(&loaded.scene.arm);
    let mut rng = Rng::new(36);
    let configs: Vec<Joints> = (0..50).map(|_| random_joints(&arm, &mut rng)).collect();
    let input: String = configs
        .iter()
        .map(|&q| {
            let v = joint_values(q).map(|(_, v)| v.to_string());
            format!("{}\n", v.join(" "))
        })
        .collect();
    let mut child = Command::new(&python)
        .arg(&script)
        .arg(&urdf)
        .arg(&rrd)
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    {
        use std::io::Write;
        let mut stdin = child.stdin.take().unwrap();
        stdin.write_all(input.as_bytes()).unwrap();
    }
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "rerun's loader: {stderr}");
    let lines: Vec<&str> = std::str::from_utf8(&out.stdout).unwrap().lines().collect();
    assert_eq!(lines.len(), configs.len(), "{stderr}");
    let mut worst = 0.0f64;
    for (line, &q) in lines.iter().zip(&configs) {
        let f: Vec<&str> = line.split_whitespace().collect();
        assert_eq!(f[0], ROOT, "the chain ends at the root");
        let p: Vec<f64> = f[1..].iter().map(|v| v.parse().unwrap()).collect();
        let err = (Point3::new(p[0], p[1], p[2]) - arm.forward(q)).norm();
        // Rerun's transforms are f32 too.
        assert!(
            err < RAPIER_TOL,
            "{q:?}: Rerun's tool point off by {err:e} m"
        );
        worst = worst.max(err);
    }
    eprintln!(
        "rerun UrdfTree: {} configurations, max mismatch {worst:.3e} m",
        configs.len()
    );

    let verify = Command::new(&cli)
        .args(["rrd", "verify"])
        .arg(&rrd)
        .output()
        .unwrap();
    assert!(
        verify.status.success(),
        "rerun rrd verify: {}{}",
        String::from_utf8_lossy(&verify.stdout),
        String::from_utf8_lossy(&verify.stderr)
    );
    let print = Command::new(&cli)
        .args(["rrd", "print"])
        .arg(&rrd)
        .output()
        .unwrap();
    assert!(print.status.success());
    let text = String::from_utf8_lossy(&print.stdout);
    // The loader logs each link's shapes under the robot's name.
    for link in [
        "column",
        "upper_arm",
        "forearm",
        "tool",
        "table",
        "obstacle_0",
    ] {
        let entity = format!("/seed/visual_geometries/{link}/visual_0");
        assert!(text.contains(&entity), "no {entity} in:\n{text}");
    }
    for link in ["column", "upper_arm", "forearm", "tool"] {
        for shape in ["cylinder", "sphere"] {
            let entity = format!("/seed/collision_geometries/{shape}/{link}/");
            assert!(text.contains(&entity), "no {entity}* in:\n{text}");
        }
    }
}

/// ROS's reference parser (urdfdom's `check_urdf`, Debian package
/// liburdfdom-tools, which `.ci/run` installs) reads the file and finds
/// the whole tree.
#[test]
fn urdfdom_parses_the_urdf() {
    let Some(check) = crate::util::outside_tool(
        crate::util::on_path("check_urdf"),
        "no check_urdf on PATH: `apt-get install liburdfdom-tools` (.ci/run does)",
    ) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let urdf = export_file(Path::new("scenes/seed.toml"), dir.path(), true);
    let out = Command::new(check).arg(&urdf).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.contains("root Link: table"), "{text}");
    for link in LINKS.iter().chain(&["obstacle_0"]) {
        assert!(text.contains(&format!("):  {link}")), "{link}: {text}");
    }
}

// ---- Bad input --------------------------------------------------------

/// Exit 2, one line naming `file` and containing `what`, nothing on stdout.
fn assert_bad_input(out: &Output, file: &Path, what: &str) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "exit code; stderr: {stderr}");
    assert!(!stderr.contains("panicked"), "panic: {stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "one line: {stderr:?}");
    let name = file.display().to_string();
    assert!(stderr.contains(&name), "names {name}: {stderr}");
    assert!(stderr.contains(what), "says {what}: {stderr}");
    assert!(out.stdout.is_empty(), "nothing on stdout");
}

/// The folder's entries, to show that a failure left nothing behind.
fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn a_scene_that_cannot_be_loaded_is_one_line_exit_2_and_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let out_path = dir.path().join("arm.urdf");
    let out = out_path.to_str().unwrap();

    let missing = dir.path().join("no-such-scene.toml");
    let run = armtwin(&["urdf", missing.to_str().unwrap(), "--out", out]);
    assert_bad_input(&run, &missing, "cannot read");

    let seed = std::fs::read_to_string("scenes/seed.toml").unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(
        &bad,
        seed.replacen("upper_arm = 0.35", "upper_arm = -0.3", 1),
    )
    .unwrap();
    let run = armtwin(&["urdf", bad.to_str().unwrap(), "--out", out]);
    assert_bad_input(&run, &bad, "arm.upper_arm");

    assert_eq!(
        entries(dir.path()),
        ["bad.toml"],
        "no output, no temporary file"
    );
}

#[test]
fn an_out_path_that_cannot_be_written_is_one_line_exit_2_and_no_file() {
    let dir = tempfile::tempdir().unwrap();
    // A folder where the file should go.
    let folder = dir.path().join("taken");
    std::fs::create_dir(&folder).unwrap();
    let run = armtwin(&[
        "urdf",
        "scenes/seed.toml",
        "--out",
        folder.to_str().unwrap(),
    ]);
    assert_bad_input(&run, &folder, "cannot write");
    assert!(entries(&folder).is_empty(), "{:?}", entries(&folder));

    // A file where its folder should be.
    let file = dir.path().join("plain");
    std::fs::write(&file, "not a folder").unwrap();
    let under = file.join("arm.urdf");
    let run = armtwin(&["urdf", "scenes/seed.toml", "--out", under.to_str().unwrap()]);
    assert_bad_input(&run, &under, "cannot");

    assert_eq!(
        entries(dir.path()),
        ["plain", "taken"],
        "no temporary file left"
    );
}

#[test]
fn a_good_export_replaces_the_old_file_whole() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("nested").join("arm.urdf");
    std::fs::create_dir_all(out.parent().unwrap()).unwrap();
    std::fs::write(&out, "stale").unwrap();
    let run = armtwin(&["urdf", "scenes/seed.toml", "--out", out.to_str().unwrap()]);
    assert_eq!(run.status.code(), Some(0));
    let text = std::fs::read_to_string(&out).unwrap();
    urdf_rs::read_from_string(&text).unwrap();
    assert_eq!(entries(out.parent().unwrap()), ["arm.urdf"]);
}
