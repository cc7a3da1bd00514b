//! Semantic checks of a parsed scene: every number finite and within a
//! range that keeps a run finite and its cost bounded, every range ordered,
//! every point where it must be.
//!
//! The ranges are physical (an arm of centimetres to metres, a sensor that
//! sees up to a metre) and each one bounds a cost: link and tool sizes keep
//! the physics' masses and inertias well conditioned, speeds keep the
//! simulated time short, steps keep the lattice in memory, the voxel keeps
//! the sensor's samples and readings few, the resolution keeps rendering
//! cheap. docs/scenes.md, "Sections and fields", lists them all.

use super::error::FieldError;
use super::model::{
    ArmSpec, Camera, CameraModel, Expect, Obstacle, OccupancyMapSettings, Scene, SensorModel,
    SensorSettings, Table, TaskPoint,
};
use super::palette::MARKER_PALETTE;
use super::shape::Shape;

type Check = Result<(), FieldError>;

/// Most states a scene's joint lattice may have: the planners keep several
/// arrays of this length, and state ids are `u32`. The seed lattice has
/// about 1.56 million.
pub const MAX_LATTICE_STATES: u64 = 1 << 24;
/// Most obstacles in a scene or layout: each may cost a replan with the
/// `object` sensor.
pub const MAX_OBSTACLES: usize = 1000;
/// Most surface samples the proximity sensor may take of the obstacles (it
/// samples their surfaces at half a voxel and scans the samples near the
/// arm at every lattice state): about 50 MB, and a few milliseconds a step.
pub const MAX_SENSOR_SAMPLES: f64 = 4_194_304.0;

/// Every coordinate of a position (table, base, obstacles, camera,
/// markers) lies within this distance of the table origin, metres.
const WORLD: f64 = 10.0;
/// Pixel coordinates given directly lie within this many pixels of the
/// image origin.
const PIXELS: f64 = 100_000.0;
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
/// Angles that are not joint limits (base yaw, obstacle yaw), degrees.
const TURN: (f64, f64) = (-360.0, 360.0);
/// Table thickness, metres.
const THICKNESS: (f64, f64) = (0.005, 1.0);
/// Each extent of the body, metres.
const BODY_SIZE: (f64, f64) = (0.005, 0.5);
/// Body mass, kilograms.
const BODY_MASS: (f64, f64) = (0.001, 10.0);
/// Body friction coefficient: 0 (ice) to well past rubber on wood.
const BODY_FRICTION: (f64, f64) = (0.0, 2.0);
/// Factor on the motor stiffness: 0.025 is the softest arm the twin ever
/// had (1e5 per unit inertia, which lagged its plan by about 4 mm with 4
/// solver iterations), and at 4 the motors still hold at 240 Hz steps
/// with 2.
const STIFFNESS_SCALE: (f64, f64) = (0.025, 4.0);
/// Most solver or Gauss-Seidel iterations per physics step.
const MAX_ITERATIONS: usize = 16;
/// Physics steps per simulated second: below 60 the recording's 60 frames
/// a second would skip steps' worth of motion and the motors' lag grows
/// past the margin; above 960 a run costs four times the default's (240)
/// for no measured gain in fidelity.
const RATE_HZ: (u32, u32) = (60, 960);
/// Each extent of an obstacle, metres: a box's sides, a cylinder's or
/// capsule's height, a mesh's bounding box.
const OBSTACLE_SIZE: (f64, f64) = (0.001, 5.0);
/// The radius of a cylinder, sphere or capsule, metres.
const OBSTACLE_RADIUS: (f64, f64) = (0.0005, 2.5);
/// A mesh's scale along each axis.
const MESH_SCALE: (f64, f64) = (1e-6, 1e3);
/// Times of a motion (waypoints, appear, vanish), simulated seconds: a
/// run lasts seconds to minutes, and a day is past any of them.
const TIME: (f64, f64) = (0.0, 86_400.0);
/// Waypoints per moving obstacle: each costs a few bytes and a step of the
/// binary search that finds the segment of a time.
const MAX_WAYPOINTS: usize = 10_000;
/// Approach height above the body, metres.
const APPROACH: (f64, f64) = (0.005, 1.0);
/// Safety margin, metres.
const MARGIN: (f64, f64) = (0.001, 0.1);
/// Longest hold in one motion, simulated seconds.
const MAX_HOLD: (f64, f64) = (0.0, 600.0);
/// Sensor range, metres.
const RANGE: (f64, f64) = (0.01, 1.0);
/// Sensor noise (standard deviation per axis), metres: beyond a voxel or
/// two the reported surface says little, and 10 cm is the longest range
/// most scenes use.
const SENSOR_NOISE: (f64, f64) = (0.0, 0.1);
/// A probability.
const PROBABILITY: (f64, f64) = (0.0, 1.0);
/// Phantom returns per reading: each is a voxel the planner must avoid and
/// a solid its oracle keeps for the rest of the run.
const FALSE_POSITIVES: (f64, f64) = (0.0, 100.0);
/// Sensor latency, lattice moves: a run has a few hundred at most.
const MAX_LATENCY: u32 = 1000;
/// Smallest voxel edge, metres.
const MIN_VOXEL: f64 = 0.002;
/// The voxel is at least the range over this: a reading then spans at most
/// this many voxels outwards from the arm.
const RANGE_VOXELS: f64 = 50.0;
/// Camera focal length, pixels.
const FOCAL: (f64, f64) = (10.0, 100_000.0);
/// Camera image side, pixels: rendering and detection are linear in the
/// pixel count (4096 x 4096 takes seconds and a few hundred MB).
const RESOLUTION: (u32, u32) = (16, 4096);
/// Marker disc radius, metres.
const MARKER_RADIUS: (f64, f64) = (0.001, 0.1);
/// Pixel noise, intensity levels (of 255).
const NOISE: (f64, f64) = (0.0, 100.0);
/// Expansions per plan: past the largest lattice, a search has nothing
/// left to gain from more.
const MAX_EXPANSIONS: u64 = MAX_LATTICE_STATES;
/// Error bounds of `[expect]`, metres.
const EXPECT_ERROR: (f64, f64) = (0.0, 1.0);

/// Checks `scene`; the first problem found is returned.
pub fn validate(scene: &Scene) -> Check {
    table(&scene.table)?;
    arm(&scene.arm)?;
    camera(&scene.camera)?;
    let direct = scene.camera.model.is_none() && scene.camera.image.is_none();
    task_point("task.a", &scene.task.a, &scene.table, &scene.camera, direct)?;
    task_point("task.b", &scene.task.b, &scene.table, &scene.camera, direct)?;
    for (i, &v) in scene.body.size.iter().enumerate() {
        within(&format!("body.size[{i}]"), v, BODY_SIZE, "m")?;
    }
    within("body.mass", scene.body.mass, BODY_MASS, "kg")?;
    within("body.friction", scene.body.friction, BODY_FRICTION, "")?;
    obstacles(&scene.obstacles)?;
    paths_on_table(&scene.obstacles, &scene.table)?;
    within(
        "task.approach_height",
        scene.task.approach_height,
        APPROACH,
        "m",
    )?;
    within("planner.margin", scene.planner.margin, MARGIN, "m")?;
    within(
        "planner.max_hold_s",
        scene.planner.max_hold_s,
        MAX_HOLD,
        "s",
    )?;
    sensor(&scene.sensor)?;
    map(&scene.map)?;
    for (field, n) in [
        ("physics.solver_iterations", scene.physics.solver_iterations),
        ("physics.pgs_iterations", scene.physics.pgs_iterations),
    ] {
        if !(1..=MAX_ITERATIONS).contains(&n) {
            return Err(FieldError::new(
                field,
                format!("must be between 1 and {MAX_ITERATIONS}, got {n}"),
            ));
        }
    }
    let rate = scene.physics.rate_hz;
    if !(RATE_HZ.0..=RATE_HZ.1).contains(&rate) {
        return Err(FieldError::new(
            "physics.rate_hz",
            format!(
                "must be between {} and {} Hz, got {rate}",
                RATE_HZ.0, RATE_HZ.1
            ),
        ));
    }
    if let Some(e) = sensor_samples_error(scene.sensor.voxel, &scene.obstacles) {
        return Err(FieldError::new(
            "sensor.voxel",
            format!("must be coarser for this scene's obstacles: {e}"),
        ));
    }
    let n = scene.planner.max_expansions;
    if !(1..=MAX_EXPANSIONS).contains(&n) {
        return Err(FieldError::new(
            "planner.max_expansions",
            format!("must be between 1 and {MAX_EXPANSIONS}, got {n}"),
        ));
    }
    expect(&scene.expect)
}

/// Checks the obstacles of a scene or layout file: their number and each
/// one.
pub fn obstacles(list: &[Obstacle]) -> Check {
    if list.len() > MAX_OBSTACLES {
        return Err(FieldError::new(
            "obstacles",
            format!("must be at most {MAX_OBSTACLES} boxes, got {}", list.len()),
        ));
    }
    for (i, o) in list.iter().enumerate() {
        obstacle(&format!("obstacles[{i}]"), o)?;
    }
    Ok(())
}

/// Checks one obstacle of a scene or layout file. With a path, the
/// waypoints come first: `center` and `yaw_deg` are then copies of the
/// first one's, and a bad number is named where the user wrote it.
pub fn obstacle(path: &str, o: &Obstacle) -> Check {
    if o.path.is_empty() {
        position3(&format!("{path}.center"), o.center)?;
    } else {
        waypoints(path, o)?;
    }
    shape(path, &o.shape)?;
    if o.tilt_deg == [0.0; 2] {
        within(&format!("{path}.yaw_deg"), o.yaw_deg, TURN, "deg")?;
    } else {
        for (i, &v) in [o.tilt_deg[0], o.tilt_deg[1], o.yaw_deg].iter().enumerate() {
            within(&format!("{path}.rotation_deg[{i}]"), v, TURN, "deg")?;
        }
    }
    let appear = o.appear.map(|t| (format!("{path}.appear"), t));
    let vanish = o.vanish.map(|t| (format!("{path}.vanish"), t));
    for (field, t) in appear.iter().chain(&vanish) {
        within(field, *t, TIME, "s")?;
    }
    if let (Some(a), Some((field, v))) = (o.appear, vanish)
        && v <= a
    {
        return Err(FieldError::new(
            field,
            format!("must be after {path}.appear ({a} s), got {v} s"),
        ));
    }
    Ok(())
}

/// An obstacle's shape: each size, radius and height within range, and a
/// mesh read (see [`crate::scene::load_meshes`]) and of a size that fits.
fn shape(path: &str, shape: &Shape) -> Check {
    match shape {
        Shape::Box { size } => {
            for (i, &v) in size.iter().enumerate() {
                within(&format!("{path}.size[{i}]"), v, OBSTACLE_SIZE, "m")?;
            }
        }
        Shape::Cylinder { radius, height } | Shape::Capsule { radius, height } => {
            within(&format!("{path}.radius"), *radius, OBSTACLE_RADIUS, "m")?;
            within(&format!("{path}.height"), *height, OBSTACLE_SIZE, "m")?;
        }
        Shape::Sphere { radius } => {
            within(&format!("{path}.radius"), *radius, OBSTACLE_RADIUS, "m")?;
        }
        Shape::Mesh(m) => {
            mesh_scale(&format!("{path}.scale"), m.scale)?;
            let Some(data) = &m.data else {
                return Err(FieldError::new(
                    format!("{path}.mesh"),
                    format!("{}: not read (scene::load_meshes reads mesh files)", m.file),
                ));
            };
            let extent = (0..3)
                .map(|k| data.upper[k] - data.lower[k])
                .fold(0.0, f64::max);
            if extent > OBSTACLE_SIZE.1 {
                return Err(FieldError::new(
                    format!("{path}.scale"),
                    format!(
                        "makes {} {extent:.3} m across, at most {} m (a file in millimetres wants scale = 0.001)",
                        m.file, OBSTACLE_SIZE.1
                    ),
                ));
            }
            let far = data
                .lower
                .iter()
                .chain(&data.upper)
                .fold(0.0f64, |a, &v| a.max(v.abs()));
            if far > WORLD {
                return Err(FieldError::new(
                    format!("{path}.mesh"),
                    format!(
                        "{} reaches {far:.3} m from its origin, which `center` places: at most {WORLD} m",
                        m.file
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// A mesh's `scale`: each factor within [`MESH_SCALE`].
pub(crate) fn mesh_scale(path: &str, scale: [f64; 3]) -> Check {
    for (i, &v) in scale.iter().enumerate() {
        within(&format!("{path}[{i}]"), v, MESH_SCALE, "")?;
    }
    Ok(())
}

/// A path's waypoints: each finite and in the world, times at or after 0
/// and strictly increasing (so that every segment has a duration to
/// interpolate over), and the obstacle's own pose the first waypoint's.
fn waypoints(path: &str, o: &Obstacle) -> Check {
    if o.path.len() > MAX_WAYPOINTS {
        return Err(FieldError::new(
            format!("{path}.path"),
            format!(
                "must have at most {MAX_WAYPOINTS} waypoints, got {}",
                o.path.len()
            ),
        ));
    }
    for (k, w) in o.path.iter().enumerate() {
        let at = format!("{path}.path[{k}]");
        within(&format!("{at}.t"), w.t, TIME, "s")?;
        if k > 0 && w.t <= o.path[k - 1].t {
            return Err(FieldError::new(
                format!("{at}.t"),
                format!(
                    "must be after {path}.path[{}].t ({} s): waypoints go in time order, got {} s",
                    k - 1,
                    o.path[k - 1].t,
                    w.t
                ),
            ));
        }
        position3(&format!("{at}.center"), w.center)?;
        within(&format!("{at}.yaw_deg"), w.yaw_deg, TURN, "deg")?;
    }
    let first = o.path[0];
    if o.center != first.center {
        return Err(FieldError::new(
            format!("{path}.center"),
            format!(
                "must be {path}.path[0].center ({:?}) or left out, got {:?}",
                first.center, o.center
            ),
        ));
    }
    if o.yaw_deg != first.yaw_deg {
        return Err(FieldError::new(
            format!("{path}.yaw_deg"),
            format!(
                "must be {path}.path[0].yaw_deg ({}) or left out, got {}",
                first.yaw_deg, o.yaw_deg
            ),
        ));
    }
    Ok(())
}

/// Moving obstacles stay over `table`: every waypoint's centre within its
/// x and y extents (the table is convex, so the segments between them are
/// too). Where a static box stands is not checked here.
fn paths_on_table(list: &[Obstacle], t: &Table) -> Check {
    for (i, o) in list.iter().enumerate() {
        for (k, w) in o.path.iter().enumerate() {
            let [x, y, _] = w.center;
            if x < t.x[0] || x > t.x[1] || y < t.y[0] || y > t.y[1] {
                return Err(FieldError::new(
                    format!("obstacles[{i}].path[{k}].center"),
                    format!(
                        "{:?} is outside the table (x {} .. {}, y {} .. {}): a path stays over the table",
                        w.center, t.x[0], t.x[1], t.y[0], t.y[1]
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// Checks a layout's obstacles against the scene they replace the
/// obstacles of: moving ones' paths over the scene's table, and the
/// proximity sensor's samples of their surfaces at the scene's voxel
/// bounded. The error names a field of the layout file (`obstacles`, or
/// a waypoint's centre).
pub fn layout_for(scene: &Scene, list: &[Obstacle]) -> Check {
    paths_on_table(list, &scene.table)?;
    match sensor_samples_error(scene.sensor.voxel, list) {
        Some(e) => Err(FieldError::new(
            "obstacles",
            format!("too much surface for the scene's sensor.voxel: {e}"),
        )),
        None => Ok(()),
    }
}

/// How many surface samples the proximity sensor takes of `obstacles` with
/// voxels of `voxel`: each shape's surface sampled at most half a voxel
/// apart, as `twin::surface` does (a box's faces on a grid, edges
/// included; see [`Shape::sample_count`]).
pub fn sensor_samples(voxel: f64, obstacles: &[Obstacle]) -> f64 {
    let spacing = 0.5 * voxel;
    obstacles
        .iter()
        .map(|o| o.shape.sample_count(spacing) as f64)
        .sum()
}

/// The reason `obstacles` are too much surface for `voxel`, if they are.
fn sensor_samples_error(voxel: f64, obstacles: &[Obstacle]) -> Option<String> {
    let n = sensor_samples(voxel, obstacles);
    (n > MAX_SENSOR_SAMPLES).then(|| {
        format!(
            "at {voxel} m the obstacles' surfaces take {n:.0} sensor samples, at most {MAX_SENSOR_SAMPLES:.0}; use a coarser voxel or fewer, smaller obstacles"
        )
    })
}

fn sensor(s: &SensorSettings) -> Check {
    within("sensor.range", s.range, RANGE, "m")?;
    let least = MIN_VOXEL.max(s.range / RANGE_VOXELS);
    finite("sensor.voxel", s.voxel)?;
    if s.voxel <= 0.0 {
        return Err(FieldError::new(
            "sensor.voxel",
            format!("must be > 0, got {}", s.voxel),
        ));
    }
    if s.voxel < least || s.voxel > s.range {
        return Err(FieldError::new(
            "sensor.voxel",
            format!(
                "must be between {least} and {} m (at least {MIN_VOXEL} m and sensor.range / {RANGE_VOXELS}, at most sensor.range), got {}",
                s.range, s.voxel
            ),
        ));
    }
    within("sensor.noise_std", s.noise_std, SENSOR_NOISE, "m")?;
    within("sensor.dropout", s.dropout, PROBABILITY, "")?;
    within(
        "sensor.false_positive_rate",
        s.false_positive_rate,
        FALSE_POSITIVES,
        "per reading",
    )?;
    if s.latency_steps > MAX_LATENCY {
        return Err(FieldError::new(
            "sensor.latency_steps",
            format!(
                "must be at most {MAX_LATENCY} lattice moves, got {}",
                s.latency_steps
            ),
        ));
    }
    imperfections_fit(s, s.model)
}

/// The imperfections model a proximity sensor's returns; the `object` and
/// `contact` sensors report whole boxes and touches, which have no samples
/// to displace or drop, so a set imperfection there is a mistake to name.
/// `model` is the one the run uses (the scene's, or `--sensor`'s).
pub fn imperfections_fit(s: &SensorSettings, model: SensorModel) -> Check {
    if model == SensorModel::Proximity {
        return Ok(());
    }
    match s.imperfections().into_iter().find(|&(_, set)| set) {
        Some((field, _)) => Err(FieldError::new(
            field,
            format!(
                "applies only to the proximity sensor, and this run uses the {model} sensor; remove it or set it to 0"
            ),
        )),
        None => Ok(()),
    }
}

fn table(t: &Table) -> Check {
    ordered("table.x", t.x)?;
    ordered("table.y", t.y)?;
    for (path, v) in [("table.x", t.x), ("table.y", t.y)] {
        for (i, &x) in v.iter().enumerate() {
            within(&format!("{path}[{i}]"), x, (-WORLD, WORLD), "m")?;
        }
    }
    within("table.thickness", t.thickness, THICKNESS, "m")
}

fn arm(a: &ArmSpec) -> Check {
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

fn camera(c: &Camera) -> Check {
    if c.markers.len() < 4 {
        return Err(FieldError::new(
            "camera.markers",
            format!(
                "need at least 4 calibration markers, got {}",
                c.markers.len()
            ),
        ));
    }
    let with_pixels = c.markers.iter().filter(|m| m.pixel.is_some()).count();
    let from_image = c.model.is_some() || c.image.is_some();
    if c.model.is_some() && c.image.is_some() {
        return Err(FieldError::new(
            "camera.image",
            "give either camera.model (render an image) or camera.image (load one), not both",
        ));
    }
    for (i, m) in c.markers.iter().enumerate() {
        let path = format!("camera.markers[{i}]");
        position2(&format!("{path}.table"), m.table)?;
        match (m.pixel, from_image) {
            (Some(_), true) => {
                return Err(FieldError::new(
                    format!("{path}.pixel"),
                    "pixels are detected in the camera image; remove the pixel or the camera.model/camera.image",
                ));
            }
            (None, false) => {
                let hint = if with_pixels > 0 {
                    "missing; give a pixel for every marker"
                } else {
                    "missing; give each marker's pixel, or a camera.model or camera.image to find them in"
                };
                return Err(FieldError::new(format!("{path}.pixel"), hint));
            }
            (Some(p), false) => pixel(&format!("{path}.pixel"), p)?,
            (None, true) => {}
        }
    }
    if from_image && c.markers.len() > MARKER_PALETTE.len() {
        return Err(FieldError::new(
            "camera.markers",
            format!(
                "at most {} markers can be told apart by colour in an image, got {}",
                MARKER_PALETTE.len(),
                c.markers.len()
            ),
        ));
    }
    if let Some(model) = &c.model {
        camera_model(model)?;
    }
    if let Some(image) = &c.image
        && image.trim().is_empty()
    {
        return Err(FieldError::new("camera.image", "must name a PNG file"));
    }
    Ok(())
}

fn camera_model(m: &CameraModel) -> Check {
    position3("camera.model.position", m.position)?;
    position3("camera.model.look_at", m.look_at)?;
    if m.position[2] <= 0.0 {
        return Err(FieldError::new(
            "camera.model.position",
            format!(
                "the camera must be above the table (z > 0), got z = {}",
                m.position[2]
            ),
        ));
    }
    let d: f64 = (0..3)
        .map(|i| (m.position[i] - m.look_at[i]).powi(2))
        .sum::<f64>()
        .sqrt();
    if d < 1e-6 {
        return Err(FieldError::new(
            "camera.model.look_at",
            "must differ from camera.model.position",
        ));
    }
    within("camera.model.focal_px", m.focal_px, FOCAL, "px")?;
    let (lo, hi) = RESOLUTION;
    for (i, &r) in m.resolution.iter().enumerate() {
        if !(lo..=hi).contains(&r) {
            return Err(FieldError::new(
                format!("camera.model.resolution[{i}]"),
                format!("must be between {lo} and {hi} pixels, got {r}"),
            ));
        }
    }
    within(
        "camera.model.marker_radius",
        m.marker_radius,
        MARKER_RADIUS,
        "m",
    )?;
    within("camera.model.noise_std", m.noise_std, NOISE, "levels")
}

fn task_point(path: &str, p: &TaskPoint, t: &Table, c: &Camera, direct: bool) -> Check {
    if let Some(px) = p.pixel {
        pixel(&format!("{path}.pixel"), px)?;
        if !direct {
            return Err(FieldError::new(
                format!("{path}.pixel"),
                "pixels are detected in the camera image; remove the pixel or the camera.model/camera.image",
            ));
        }
    }
    match (p.table, p.pixel) {
        (None, None) if c.image.is_none() => {
            let need = if direct {
                "`table`, `pixel` or both"
            } else {
                "`table`"
            };
            return Err(FieldError::new(path, format!("missing: give {need}")));
        }
        (None, _) if c.model.is_some() => {
            return Err(FieldError::new(
                format!("{path}.table"),
                "missing: a rendered camera image needs the true table position to draw",
            ));
        }
        _ => {}
    }
    if let Some(xy) = p.table {
        let tp = format!("{path}.table");
        finite2(&tp, xy)?;
        if xy[0] < t.x[0] || xy[0] > t.x[1] || xy[1] < t.y[0] || xy[1] > t.y[1] {
            return Err(FieldError::new(
                tp,
                format!(
                    "{xy:?} is outside the table (x {} .. {}, y {} .. {})",
                    t.x[0], t.x[1], t.y[0], t.y[1]
                ),
            ));
        }
    }
    Ok(())
}

fn expect(e: &Expect) -> Check {
    if let Some(v) = e.max_placement_error_m {
        within("expect.max_placement_error_m", v, EXPECT_ERROR, "m")?;
    }
    if let Some(v) = e.max_calibration_error_m {
        within("expect.max_calibration_error_m", v, EXPECT_ERROR, "m")?;
    }
    Ok(())
}

/// The occupancy map: probabilities strictly inside (0, 1), a hit that
/// raises the evidence and a miss that lowers it, and
/// `clamp_min < occupied < clamp_max`, so that evidence can always cross
/// the threshold both ways.
fn map(m: &OccupancyMapSettings) -> Check {
    for (path, v) in [
        ("map.prob_hit", m.prob_hit),
        ("map.prob_miss", m.prob_miss),
        ("map.clamp_min", m.clamp_min),
        ("map.clamp_max", m.clamp_max),
        ("map.occupied", m.occupied),
    ] {
        finite(path, v)?;
        if !(v > 0.0 && v < 1.0) {
            return Err(FieldError::new(
                path,
                format!("must be a probability strictly between 0 and 1, got {v}"),
            ));
        }
    }
    if m.prob_hit <= 0.5 {
        return Err(FieldError::new(
            "map.prob_hit",
            format!(
                "must be above 0.5 (a hit must raise the evidence), got {}",
                m.prob_hit
            ),
        ));
    }
    if m.prob_miss >= 0.5 {
        return Err(FieldError::new(
            "map.prob_miss",
            format!(
                "must be below 0.5 (a miss must lower the evidence), got {}",
                m.prob_miss
            ),
        ));
    }
    if m.clamp_min >= m.occupied {
        return Err(FieldError::new(
            "map.clamp_min",
            format!(
                "must be below map.occupied ({}), got {}",
                m.occupied, m.clamp_min
            ),
        ));
    }
    if m.occupied >= m.clamp_max {
        return Err(FieldError::new(
            "map.occupied",
            format!(
                "must be below map.clamp_max ({}), got {}",
                m.clamp_max, m.occupied
            ),
        ));
    }
    Ok(())
}

/// `v` within `[lo, hi]` (`unit` names them in the message). Below a
/// positive `lo`, a value that is not above zero reads "must be > 0", and
/// below a zero `lo` "must be >= 0": the plainest thing to say.
fn within(path: &str, v: f64, (lo, hi): (f64, f64), unit: &str) -> Check {
    finite(path, v)?;
    if lo > 0.0 && v <= 0.0 {
        return positive(path, v);
    }
    if lo == 0.0 && v < 0.0 {
        return non_negative(path, v);
    }
    if (lo..=hi).contains(&v) {
        Ok(())
    } else {
        Err(FieldError::new(
            path,
            format!(
                "must be between {lo} and {hi}{}{unit}, got {v}",
                if unit.is_empty() { "" } else { " " }
            ),
        ))
    }
}

fn position2(path: &str, v: [f64; 2]) -> Check {
    v.iter()
        .enumerate()
        .try_for_each(|(i, &x)| within(&format!("{path}[{i}]"), x, (-WORLD, WORLD), "m"))
}

fn position3(path: &str, v: [f64; 3]) -> Check {
    v.iter()
        .enumerate()
        .try_for_each(|(i, &x)| within(&format!("{path}[{i}]"), x, (-WORLD, WORLD), "m"))
}

fn pixel(path: &str, v: [f64; 2]) -> Check {
    v.iter()
        .enumerate()
        .try_for_each(|(i, &x)| within(&format!("{path}[{i}]"), x, (-PIXELS, PIXELS), "px"))
}

fn finite(path: &str, v: f64) -> Check {
    if v.is_finite() {
        Ok(())
    } else {
        Err(FieldError::new(
            path,
            format!("must be a finite number, got {v}"),
        ))
    }
}

fn finite2(path: &str, v: [f64; 2]) -> Check {
    v.iter()
        .enumerate()
        .try_for_each(|(i, &x)| finite(&format!("{path}[{i}]"), x))
}

fn positive(path: &str, v: f64) -> Check {
    finite(path, v)?;
    if v > 0.0 {
        Ok(())
    } else {
        Err(FieldError::new(path, format!("must be > 0, got {v}")))
    }
}

fn non_negative(path: &str, v: f64) -> Check {
    finite(path, v)?;
    if v >= 0.0 {
        Ok(())
    } else {
        Err(FieldError::new(path, format!("must be >= 0, got {v}")))
    }
}

fn ordered(path: &str, v: [f64; 2]) -> Check {
    finite2(path, v)?;
    if v[0] < v[1] {
        Ok(())
    } else {
        Err(FieldError::new(
            path,
            format!("lower bound must be below the upper, got {v:?}"),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::Arm;
    use crate::planning::Lattice;
    use crate::scene::Waypoint;

    const SEED: &str = include_str!("../../scenes/seed.toml");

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

    #[test]
    fn sensor_samples_count_each_face_with_its_edges() {
        let cube = Obstacle {
            center: [0.0; 3],
            shape: Shape::Box { size: [0.1; 3] },
            yaw_deg: 0.0,
            ..Obstacle::default()
        };
        // 0.1 m at 5 mm spacing: 20 intervals, 21 samples along each edge.
        assert_eq!(sensor_samples(0.01, &[cube]), 6.0 * 21.0 * 21.0);
    }

    /// A box crossing the seed table, over its first waypoint's pose.
    fn crossing() -> Obstacle {
        let path = vec![
            Waypoint {
                t: 0.0,
                center: [0.1, 0.3, 0.04],
                yaw_deg: 0.0,
            },
            Waypoint {
                t: 2.0,
                center: [0.3, 0.3, 0.04],
                yaw_deg: 45.0,
            },
            Waypoint {
                t: 4.0,
                center: [0.3, 0.1, 0.04],
                yaw_deg: 45.0,
            },
        ];
        Obstacle {
            center: path[0].center,
            shape: Shape::Box {
                size: [0.04, 0.04, 0.08],
            },
            yaw_deg: 0.0,
            tilt_deg: [0.0; 2],
            path,
            appear: Some(1.0),
            vanish: Some(9.0),
        }
    }

    /// The field `o` is rejected at, as obstacle 0 of a layout.
    fn rejected(o: Obstacle) -> FieldError {
        obstacles(&[o]).expect_err("rejected")
    }

    #[test]
    fn a_valid_motion_passes() {
        assert_eq!(obstacles(&[crossing()]), Ok(()));
        let mut scene = crate::scene::parse(SEED, "seed").unwrap();
        scene.obstacles.push(crossing());
        assert_eq!(validate(&scene), Ok(()));
        assert_eq!(layout_for(&scene, &[crossing()]), Ok(()));
    }

    #[test]
    fn waypoints_out_of_time_order_name_the_later_time() {
        let mut o = crossing();
        o.path[2].t = 1.5;
        let e = rejected(o.clone());
        assert_eq!(e.field, "obstacles[0].path[2].t", "{e}");
        assert!(e.message.contains("time order"), "{e}");
        // Two waypoints at one time are out of order too: a jump.
        o.path[2].t = 2.0;
        assert_eq!(rejected(o).field, "obstacles[0].path[2].t");
    }

    #[test]
    fn negative_and_non_finite_times_are_named() {
        let mut o = crossing();
        o.path[0].t = -1.0;
        let e = rejected(o);
        assert_eq!(e.field, "obstacles[0].path[0].t");
        assert_eq!(e.message, "must be >= 0, got -1");
        let mut o = crossing();
        o.path[1].t = f64::INFINITY;
        assert_eq!(rejected(o).field, "obstacles[0].path[1].t");
        let mut o = crossing();
        o.appear = Some(-0.5);
        assert_eq!(rejected(o).field, "obstacles[0].appear");
        let mut o = crossing();
        o.appear = None;
        o.vanish = Some(f64::NAN);
        let e = rejected(o);
        assert_eq!(e.field, "obstacles[0].vanish");
        assert!(e.message.contains("finite"), "{e}");
    }

    #[test]
    fn a_vanish_not_after_the_appear_is_named() {
        for vanish in [1.0, 0.5] {
            let mut o = crossing();
            o.vanish = Some(vanish);
            let e = rejected(o);
            assert_eq!(e.field, "obstacles[0].vanish", "{e}");
            assert!(e.message.contains("after obstacles[0].appear"), "{e}");
        }
        // Either alone is fine.
        let mut o = crossing();
        o.appear = None;
        o.vanish = Some(0.5);
        assert_eq!(obstacles(&[o]), Ok(()));
    }

    #[test]
    fn non_finite_waypoints_are_named_where_written() {
        let mut o = crossing();
        o.path[0].center[1] = f64::NAN;
        o.center = o.path[0].center;
        assert_eq!(rejected(o).field, "obstacles[0].path[0].center[1]");
        let mut o = crossing();
        o.path[1].yaw_deg = f64::NEG_INFINITY;
        assert_eq!(rejected(o).field, "obstacles[0].path[1].yaw_deg");
        let mut o = crossing();
        o.path[2].center[0] = 11.0;
        assert_eq!(rejected(o).field, "obstacles[0].path[2].center[0]");
    }

    #[test]
    fn a_pose_that_is_not_the_first_waypoints_is_named() {
        let mut o = crossing();
        o.center[0] += 0.01;
        let e = rejected(o);
        assert_eq!(e.field, "obstacles[0].center");
        assert!(e.message.contains("left out"), "{e}");
        let mut o = crossing();
        o.yaw_deg = 3.0;
        assert_eq!(rejected(o).field, "obstacles[0].yaw_deg");
    }

    #[test]
    fn a_path_off_the_table_is_named_in_the_scene_and_for_a_layout() {
        let mut scene = crate::scene::parse(SEED, "seed").unwrap();
        let mut o = crossing();
        // The seed table's x runs to 0.45.
        o.path[1].center[0] = 0.46;
        scene.obstacles.push(o.clone());
        let e = validate(&scene).unwrap_err();
        let i = scene.obstacles.len() - 1;
        assert_eq!(e.field, format!("obstacles[{i}].path[1].center"), "{e}");
        assert!(e.message.contains("outside the table"), "{e}");
        // A layout has no table of its own: the scene's holds it.
        assert_eq!(obstacles(&[o.clone()]), Ok(()));
        let e = layout_for(&scene, &[crossing(), o]).unwrap_err();
        assert_eq!(e.field, "obstacles[1].path[1].center", "{e}");
    }

    #[test]
    fn too_many_waypoints_are_named() {
        let mut o = crossing();
        o.path = (0..=MAX_WAYPOINTS)
            .map(|k| Waypoint {
                t: k as f64,
                ..o.path[0]
            })
            .collect();
        assert_eq!(rejected(o).field, "obstacles[0].path");
    }
}
