//! Recording to Rerun: what a run shows in the viewer.
//!
//! A [`Recorder`] writes into a [`RecordingStream`]: one the caller owns
//! ([`Recorder::new`]), a file ([`Recorder::to_file`]) or none at all
//! ([`Recorder::disabled`]). The entity tree it writes is listed in
//! `src/record/paths.rs`, the only file that spells entity paths; the
//! timelines are `step` (lattice moves executed) and `sim_time` (seconds).
//! Logging errors are ignored: a viewer that goes away must not end a run.
//!
//! Here: the recorder and what it logs as the run goes. Where a stream
//! goes is `stream.rs`; what is logged once, at the start (the scene, the
//! camera and its calibration), `scene.rs`; the viewer's layout
//! `blueprint.rs`; colours and sizes `style.rs`.

mod blueprint;
mod columns;
mod error;
mod paths;
mod scene;
mod stream;
pub(crate) mod style;

pub use error::RecordError;
pub use stream::{APPLICATION_ID, RUNS_DIR, default_path, file_stream, stream_builder};

use crate::kinematics::Joints;
use crate::planning::Solid;
use crate::planning::arm_shape::PartShape;
use crate::planning::{Part, PartKind};
use crate::report::Level;
use crate::scene::{Obstacle, Scene, Shape};
use crate::vision::{Calibration, POINT_A_COLOR, POINT_B_COLOR, PixelSource};
use columns::{Capsule, Columns, Cuboid};
use nalgebra::{Point2, Point3, UnitQuaternion};
use parry3d::math::{Rot3, Vector};
use rerun::{
    Boxes3D, Capsules3D, Clear, Cylinders3D, Ellipsoids3D, EncodedImage, FillMode, Image,
    LineStrips3D, Mesh3D, Pinhole, Points2D, Points3D, Quaternion, Radius, RecordingStream,
    SeriesLines, SeriesPoints, TextLog, TextLogLevel, Transform3D, ViewCoordinates,
};
use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// Above this many expanded states, `expanded` logs a deterministic subsample.
pub const MAX_EXPANDED_POINTS: usize = 50_000;
/// The trail is logged in pieces of at most this many points, each piece a
/// line strip at `world/trail/K` that starts where the previous one ended, so
/// that logging a step costs O(piece) rather than O(whole trail).
pub const TRAIL_PIECE: usize = 64;

/// Known solids are logged in pieces of at most this many boxes (unless
/// one discovery brings more): see [`Recorder::known`].
pub const KNOWN_PIECE: usize = 512;

/// Trail points closer than this to the previous one are not added (m).
const TRAIL_MIN_STEP: f32 = 5e-4;

/// Writes a run to Rerun. A disabled recorder holds nothing: every method
/// returns at once.
#[derive(Debug)]
pub struct Recorder {
    inner: Option<Inner>,
}

#[derive(Debug)]
struct Inner {
    rec: RecordingStream,
    /// How long `finish` waits for the sink; `None`: until it is done.
    flush_timeout: Option<Duration>,
    trail: Mutex<Trail>,
    known: Mutex<KnownPieces>,
    /// The per-frame rows not sent yet (see `columns.rs`).
    columns: Mutex<Columns>,
    /// Whether `world/sensor` currently shows something (so that an empty
    /// step clears it once, not every step).
    sensor_shown: AtomicBool,
    /// The threads logging the static scene (see [`Recorder::scene`]).
    background: Mutex<Vec<std::thread::JoinHandle<()>>>,
}

impl Inner {
    /// Runs `log` on a thread of its own, with a handle of the stream, for
    /// what has no time and which nothing else logged depends on; where
    /// no thread can be made, here and now.
    fn in_background(&self, log: impl FnOnce(&RecordingStream) + Send + 'static) {
        let rec = self.rec.clone();
        let log = std::sync::Arc::new(Mutex::new(Some(log)));
        let job = std::sync::Arc::clone(&log);
        let spawned = std::thread::Builder::new()
            .name("armtwin-record-static".into())
            .spawn(move || {
                if let Some(log) = job.lock().ok().and_then(|mut l| l.take()) {
                    log(&rec);
                }
            });
        match spawned {
            Ok(handle) => {
                if let Ok(mut background) = self.background.lock() {
                    background.push(handle);
                }
            }
            Err(_) => {
                if let Some(log) = log.lock().ok().and_then(|mut l| l.take()) {
                    log(&self.rec);
                }
            }
        }
    }

    /// Waits for the threads of [`Inner::in_background`].
    fn join_background(&self) {
        let handles = match self.background.lock() {
            Ok(mut background) => std::mem::take(&mut *background),
            Err(_) => return,
        };
        for handle in handles {
            let _ = handle.join();
        }
    }

    /// Adds per-frame rows; sends them once enough have gathered.
    fn push(&self, add: impl FnOnce(&mut Columns)) {
        let Ok(mut columns) = self.columns.lock() else {
            return;
        };
        add(&mut columns);
        if columns.full() {
            let full = columns.take();
            // Never log while holding the lock (the SDK's rayon pool can
            // deadlock on it).
            drop(columns);
            full.send(&self.rec);
        }
    }

    /// Draws `pieces` of the known solids again as `known` holds them now
    /// (taking the lock, so that it is never held while the columns may be
    /// sent).
    fn redraw(&self, known: std::sync::MutexGuard<'_, KnownPieces>, mut pieces: Vec<usize>) {
        if pieces.is_empty() {
            return;
        }
        pieces.sort_unstable();
        pieces.dedup();
        let batches: Vec<(String, Vec<Cuboid>)> = pieces.iter().map(|&k| known.piece(k)).collect();
        drop(known);
        self.push(|cols| {
            for (entity, boxes) in batches {
                cols.cuboid_batch(entity, &boxes, FillMode::Solid);
            }
        });
    }

    /// Sends the rows gathered so far (all of them: the run is over).
    fn send_columns(&self) {
        let pending = match self.columns.lock() {
            Ok(mut columns) => columns.take(),
            Err(_) => return,
        };
        pending.send(&self.rec);
    }
}

/// Every known solid drawn so far, by index (`None` once freed), and the
/// index of each piece's first solid (the last piece is being extended).
#[derive(Debug, Default)]
struct KnownPieces {
    boxes: Vec<Option<Cuboid>>,
    starts: Vec<usize>,
}

impl KnownPieces {
    /// The piece solid `i` is drawn in.
    fn piece_of(&self, i: usize) -> usize {
        self.starts.partition_point(|&s| s <= i) - 1
    }

    /// Piece `k`'s entity and the boxes it shows now.
    fn piece(&self, k: usize) -> (String, Vec<Cuboid>) {
        let end = self.starts.get(k + 1).copied().unwrap_or(self.boxes.len());
        let first = self.starts[k];
        let boxes = self.boxes[first..end].iter().flatten().cloned().collect();
        (paths::known(first), boxes)
    }
}

/// The executed trail: the piece being extended and its index.
#[derive(Debug, Default)]
struct Trail {
    piece: usize,
    points: Vec<[f32; 3]>,
}

impl Recorder {
    /// A recorder that records nothing and costs nothing.
    #[must_use]
    pub fn disabled() -> Self {
        Self { inner: None }
    }

    /// Records into `stream`, which the caller made and may keep a handle
    /// of: a file, a viewer it spawned or connected to, a memory sink.
    ///
    /// A run's data lives on the `step` and `sim_time` timelines only, so
    /// this turns off the stream's wall-clock `log_time` timeline. The
    /// layout is sent with the stream's own application id, so it applies
    /// whatever id the caller chose. [`Recorder::finish`] (which
    /// `Mission::run` calls) waits until the sink has taken everything;
    /// see [`Recorder::with_flush_timeout`] for sinks that may stall.
    #[must_use]
    pub fn new(stream: RecordingStream) -> Self {
        // Only our own timelines: a wall-clock one would only confuse.
        stream.set_log_time_enabled(false);
        let rec = Self {
            inner: Some(Inner {
                rec: stream,
                flush_timeout: None,
                trail: Mutex::new(Trail::default()),
                known: Mutex::new(KnownPieces::default()),
                columns: Mutex::new(Columns::default()),
                sensor_shown: AtomicBool::new(false),
                background: Mutex::new(Vec::new()),
            }),
        };
        rec.set_time(0, 0.0);
        rec
    }

    /// Records into the `.rrd` file at `path` (its folder is created if
    /// needed), named after the file.
    pub fn to_file(path: &Path) -> Result<Self, RecordError> {
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "recording".to_string());
        file_stream(path, &name).map(Self::new)
    }

    /// Bounds how long [`Recorder::finish`] waits for the sink: a live
    /// viewer that stops reading must not hold up the end of a run.
    #[must_use]
    pub fn with_flush_timeout(mut self, timeout: Duration) -> Self {
        if let Some(inner) = &mut self.inner {
            inner.flush_timeout = Some(timeout);
        }
        self
    }

    /// Whether anything is recorded.
    pub fn is_enabled(&self) -> bool {
        self.inner.is_some()
    }

    /// Flush and let go of the stream (so that a file is complete when the
    /// last handle of it is dropped, at the latest when the process exits).
    pub fn finish(self) {
        if let Some(inner) = self.inner {
            inner.join_background();
            inner.send_columns();
            let _ = match inner.flush_timeout {
                None => inner.rec.flush_blocking(),
                Some(timeout) => inner.rec.flush_with_timeout(timeout),
            };

            // Dropping the last handle closes the file (and writes its footer).
        }
    }

    /// Sets the time of everything logged after this call from this thread
    /// (Rerun keeps the time per thread): `step` (lattice moves executed
    /// so far) and `sim_time` (seconds).
    pub fn set_time(&self, step: u64, sim_time_s: f64) {
        let Some(inner) = &self.inner else { return };
        let step = i64::try_from(step).unwrap_or(i64::MAX);
        inner.rec.set_time_sequence(paths::STEP, step);
        if sim_time_s.is_finite() {
            inner.rec.set_duration_secs(paths::SIM_TIME, sim_time_s);
            if let Ok(mut columns) = inner.columns.lock() {
                columns.set_time(step, sim_time_s);
            }
        }
    }

    /// The arm's solid parts now, as capsules at `world/arm/<kind>`; the
    /// body part is left to [`Recorder::body`].
    pub fn arm(&self, parts: &[Part]) {
        let Some(inner) = &self.inner else { return };
        for part in parts {
            let (name, color) = match part.kind {
                PartKind::Column => ("column", style::ARM_LINK),
                PartKind::UpperArm => ("upper_arm", style::ARM_LINK),
                PartKind::Forearm => ("forearm", style::ARM_LINK),
                PartKind::Tool => ("tool", style::ARM_TOOL),
                PartKind::Body => continue,
            };
            let entity = paths::arm_part(name);
            match &part.shape {
                PartShape::Capsule(c) => {
                    let a = part.pose.transform_point(c.segment.a);
                    let b = part.pose.transform_point(c.segment.b);
                    let d = b - a;
                    let length = d.length();
                    let rot = if length > 1e-9 {
                        Rot3::from_rotation_arc(Vector::Z, d / length)
                    } else {
                        Rot3::IDENTITY
                    };
                    inner.push(|cols| {
                        cols.capsule(
                            entity,
                            Capsule {
                                length,
                                radius: c.radius,
                                translation: a.to_array(),
                                quaternion: Quaternion::from_xyzw(rot.to_array()),
                                color,
                            },
                        )
                    });
                }
                PartShape::Cuboid(c) => {
                    inner.push(|cols| {
                        cols.cuboid(
                            entity,
                            Cuboid {
                                center: part.pose.translation.to_array(),
                                half_size: c.half_extents.to_array(),
                                quaternion: Quaternion::from_xyzw(part.pose.rotation.to_array()),
                                color,
                            },
                        )
                    });
                }
            }
        }
    }

    /// The carried body: a box at `world/body`.
    pub fn body(&self, center: Point3<f64>, yaw: f64, half_extents: [f64; 3]) {
        let Some(inner) = &self.inner else { return };
        inner.push(|cols| {
            cols.cuboid(
                paths::BODY.to_string(),
                Cuboid {
                    center: p3(&center),
                    half_size: f3(half_extents),
                    quaternion: yaw_quaternion(yaw),
                    color: style::BODY,
                },
            )
        });
    }

    /// Hidden obstacle `i`, one that moves, appears or vanishes, at
    /// `world/obstacles/hidden/<i>`: where it is now (centre and yaw in
    /// degrees), or nothing while it is not there. A box is drawn where it
    /// is; another shape (drawn once, in its own frame) is moved there,
    /// and shrunk to nothing while it is not there.
    pub fn moving_obstacle(&self, i: usize, o: &Obstacle, at: Option<([f64; 3], f64)>) {
        let Some(inner) = &self.inner else { return };
        if let Shape::Box { size } = &o.shape {
            let half = size.map(|s| 0.5 * s);
            let boxes: Vec<Cuboid> = at
                .map(|(center, yaw_deg)| Cuboid {
                    center: f3(center),
                    half_size: f3(half),
                    quaternion: obstacle_quaternion(o, yaw_deg),
                    color: style::HIDDEN,
                })
                .into_iter()
                .collect();
            inner.push(|cols| {
                cols.cuboid_batch(
                    paths::hidden(i),
                    &boxes,
                    FillMode::TransparentFillMajorWireframe,
                )
            });
            return;
        }
        let (center, yaw_deg, scale) = match at {
            Some((center, yaw_deg)) => (center, yaw_deg, 1.0),
            None => (o.center, o.yaw_deg, 0.0),
        };
        let quaternion = obstacle_quaternion(o, yaw_deg);
        inner.push(|cols| cols.transform(paths::hidden(i), f3(center), quaternion, scale));
    }

    /// Joint targets and actual angles (degrees) at
    /// `plots/joints/<joint>/{target,actual}`, and the tracking error (mm).
    pub fn joints(&self, target: Joints, actual: Joints, tracking_error_m: f64) {
        let Some(inner) = &self.inner else { return };
        let t = [target.yaw, target.shoulder, target.elbow];
        let a = [actual.yaw, actual.shoulder, actual.elbow];
        inner.push(|cols| {
            for (j, name) in JOINT_NAMES.iter().enumerate() {
                cols.scalar(paths::joint(name, "target"), t[j].to_degrees());
                cols.scalar(paths::joint(name, "actual"), a[j].to_degrees());
            }
            cols.scalar(paths::TRACKING_ERROR.to_string(), tracking_error_m * 1e3);
        });
    }

    /// The distance (mm) from the arm and the carried body to the nearest
    /// obstacle that moves, at `plots/separation_mm`.
    pub fn separation(&self, distance_m: f64) {
        let Some(inner) = &self.inner else { return };
        inner.push(|cols| cols.scalar(paths::SEPARATION.to_string(), distance_m * 1e3));
    }

    /// The current plan as a line strip of gripper points at `world/plan`
    /// (replacing the previous plan; an empty plan clears it).
    pub fn plan(&self, gripper_points: &[Point3<f64>]) {
        let Some(inner) = &self.inner else { return };
        let strip: Vec<[f32; 3]> = gripper_points.iter().map(p3).collect();
        let _ = if strip.len() < 2 {
            inner.rec.log(paths::PLAN, &Clear::flat())
        } else {
            inner.rec.log(
                paths::PLAN,
                &LineStrips3D::new([strip])
                    .with_radii([style::PLAN_RADIUS])
                    .with_colors([style::PLAN]),
            )
        };
    }

    /// Appends a point to the executed gripper trail (`world/trail/K`).
    pub fn trail(&self, gripper: Point3<f64>) {
        let Some(inner) = &self.inner else { return };
        let p = p3(&gripper);
        let Ok(mut trail) = inner.trail.lock() else {
            return;
        };
        if let Some(last) = trail.points.last() {
            let d2: f32 = (0..3).map(|i| (p[i] - last[i]).powi(2)).sum();
            if d2 < TRAIL_MIN_STEP * TRAIL_MIN_STEP {
                return;
            }
        }
        if trail.points.len() >= TRAIL_PIECE {
            // The piece is full (and logged): the next one starts where it ends.
            let last = *trail.points.last().expect("a full piece has points");
            trail.piece += 1;
            trail.points.clear();
            trail.points.push(last);
        }
        trail.points.push(p);
        let entity = paths::trail(trail.piece);
        let strip = trail.points.clone();
        drop(trail);
        inner.push(|cols| cols.strip(entity, strip, style::TRAIL_RADIUS, style::TRAIL));
    }

    /// The states the last search expanded, as gripper points at
    /// `planner/expanded` (a deterministic subsample above
    /// [`MAX_EXPANDED_POINTS`]), and their number at `plots/expansions`.
    pub fn expanded(&self, gripper_points: &[Point3<f64>]) {
        let Some(inner) = &self.inner else { return };
        let n = gripper_points.len();
        let stride = n.div_ceil(MAX_EXPANDED_POINTS).max(1);
        let points: Vec<[f32; 3]> = gripper_points.iter().step_by(stride).map(p3).collect();
        inner.push(|cols| {
            cols.points(paths::EXPANDED.to_string(), points);
            cols.scalar(paths::EXPANSIONS.to_string(), n as f64);
        });
    }

    /// Newly known obstacles `solids`, the first of which has index
    /// `first_index` in the full list, at `world/obstacles/known/<K>`, each
    /// coloured by its occupancy probability in `probability` (one per
    /// solid; see `style::known`).
    ///
    /// The known solids are drawn in pieces of up to [`KNOWN_PIECE`]: each
    /// discovery logs the whole piece it extends (entity `K`, the index of
    /// the piece's first solid), so that a run's discoveries make a chunk
    /// or a few rather than an entity each, and a row never repeats more
    /// than a piece.
    pub fn known(&self, first_index: usize, solids: &[Solid], probability: &[f64]) {
        let Some(inner) = &self.inner else { return };
        if solids.is_empty() {
            return;
        }
        let Ok(mut known) = inner.known.lock() else {
            return;
        };
        let extends = known
            .starts
            .last()
            .is_some_and(|&s| known.boxes.len() - s + solids.len() <= KNOWN_PIECE);
        if !extends {
            known.starts.push(first_index);
        }
        known.boxes.resize(first_index, None);
        known
            .boxes
            .extend(solids.iter().zip(probability).map(|(s, &p)| {
                Some(Cuboid {
                    center: s.pose.translation.to_array(),
                    half_size: s.half_extents().to_array(),
                    quaternion: Quaternion::from_xyzw(s.pose.rotation.to_array()),
                    color: style::known(p),
                })
            }));
        let (entity, boxes) = known.piece(known.starts.len() - 1);
        // Never hold a lock of ours while the columns may be sent.
        drop(known);
        inner.push(|cols| cols.cuboid_batch(entity, &boxes, FillMode::Solid));
    }

    /// The occupancy probability of known solids now, as `(index,
    /// probability)`: each piece with a box whose colour (in steps of
    /// `style::known`) changed is drawn again, from now on.
    pub fn recolor(&self, probabilities: &[(usize, f64)]) {
        let Some(inner) = &self.inner else { return };
        let Ok(mut known) = inner.known.lock() else {
            return;
        };
        let mut pieces: Vec<usize> = Vec::new();
        for &(i, p) in probabilities {
            let color = style::known(p);
            if let Some(Some(b)) = known.boxes.get_mut(i)
                && b.color != color
            {
                b.color = color;
                pieces.push(known.piece_of(i));
            }
        }
        inner.redraw(known, pieces);
    }

    /// Known solids `indices` were freed by the occupancy map: each piece
    /// that drew one is drawn again without it, from now on.
    pub fn freed(&self, indices: &[usize]) {
        let Some(inner) = &self.inner else { return };
        let Ok(mut known) = inner.known.lock() else {
            return;
        };
        let mut pieces: Vec<usize> = Vec::new();
        for &i in indices {
            if let Some(slot) = known.boxes.get_mut(i)
                && slot.take().is_some()
            {
                pieces.push(known.piece_of(i));
            }
        }
        inner.redraw(known, pieces);
    }

    /// An imperfect sensor's `reported` samples and `phantoms` behind the
    /// known batch `first_index`, at `world/sensor/reported/<first_index>`
    /// and `world/sensor/phantoms/<first_index>`: what the planner was told,
    /// beside the true surface. One `log` per discovery (tens a run, not
    /// one a frame, and only with an imperfect sensor).
    pub fn reported(&self, first_index: usize, reported: &[Point3<f64>], phantoms: &[Point3<f64>]) {
        let Some(inner) = &self.inner else { return };
        for (entity, points, color) in [
            (paths::reported(first_index), reported, style::REPORTED),
            (paths::phantoms(first_index), phantoms, style::PHANTOM),
        ] {
            if points.is_empty() {
                continue;
            }
            let _ = inner.rec.log(
                entity,
                &Points3D::new(points.iter().map(p3))
                    .with_radii([style::REPORTED_RADIUS])
                    .with_colors([color]),
            );
        }
    }

    /// What the sensor did this step: segments (from, to) at `world/sensor`,
    /// cleared when empty.
    pub fn sensor(&self, segments: &[(Point3<f64>, Point3<f64>)]) {
        let Some(inner) = &self.inner else { return };
        if segments.is_empty() {
            if inner.sensor_shown.swap(false, Ordering::Relaxed) {
                // An empty batch shows nothing from now on.
                inner.push(|cols| cols.strip_batch(paths::SENSOR.to_string(), Vec::new()));
            }
            return;
        }
        inner.sensor_shown.store(true, Ordering::Relaxed);
        let strips = segments.iter().map(|(a, b)| vec![p3(a), p3(b)]).collect();
        inner.push(|cols| cols.strip_batch(paths::SENSOR.to_string(), strips));
    }

    /// A text log entry at `events`.
    pub fn event(&self, level: Level, text: &str) {
        let Some(inner) = &self.inner else { return };
        let _ = inner.rec.log(
            paths::EVENTS,
            &TextLog::new(text).with_level(TextLogLevel::from(level.name())),
        );
    }
}

/// The joints in plot order.
const JOINT_NAMES: [&str; 3] = ["yaw", "shoulder", "elbow"];

fn f3(v: [f64; 3]) -> [f32; 3] {
    v.map(|x| x as f32)
}

fn p3(p: &Point3<f64>) -> [f32; 3] {
    [p.x as f32, p.y as f32, p.z as f32]
}

/// A table point `[x, y]` on the table top (slightly above, to stay visible).
fn on_table(p: [f64; 2]) -> [f32; 3] {
    [p[0] as f32, p[1] as f32, 0.001]
}

fn pixel(p: &Point2<f64>) -> [f32; 2] {
    [p.x as f32, p.y as f32]
}

/// The rotation by `yaw` radians about z.
fn yaw_quaternion(yaw: f64) -> Quaternion {
    let (s, c) = (0.5 * yaw).sin_cos();
    Quaternion::from_xyzw([0.0, 0.0, s as f32, c as f32])
}

/// Obstacle `o`'s rotation with `yaw_deg` (its own, or a waypoint's): the
/// yaw alone as [`yaw_quaternion`] makes it when it is not tilted.
fn obstacle_quaternion(o: &Obstacle, yaw_deg: f64) -> Quaternion {
    if o.tilt_deg == [0.0; 2] {
        return yaw_quaternion(yaw_deg.to_radians());
    }
    let pose = crate::convert::obstacle_pose(o, o.center, yaw_deg);
    Quaternion::from_xyzw(pose.rotation.to_array())
}

#[cfg(test)]
mod tests;
