//! Recording to Rerun: what a run shows in the viewer.
//!
//! A [`Recorder`] writes into a [`RecordingStream`]: one the caller owns
//! ([`Recorder::new`]), a file ([`Recorder::to_file`]) or none at all
//! ([`Recorder::disabled`]). The entity tree it writes is listed in
//! `src/record/paths.rs`, the only file that spells entity paths; the
//! timelines are `step` (lattice moves executed) and `sim_time` (seconds).
//! Logging errors are ignored: a viewer that goes away must not end a run.

mod blueprint;
mod columns;
mod paths;
pub(crate) mod style;

use crate::kinematics::Joints;
use crate::planning::arm_shape::PartShape;
use crate::planning::known_world::KnownSolid;
use crate::planning::{Part, PartKind};
use crate::scene::{Obstacle, Scene};
use crate::vision::{Calibration, POINT_A_COLOR, POINT_B_COLOR, PixelSource};
use columns::{Capsule, Columns, Cuboid};
use nalgebra::{Point2, Point3, UnitQuaternion};
use parry3d::math::{Rot3, Vector};
use rerun::{
    Boxes3D, Clear, Cylinders3D, EncodedImage, FillMode, Image, LineStrips3D, Pinhole, Points2D,
    Points3D, Quaternion, Radius, RecordingStream, RecordingStreamBuilder, SeriesLines,
    SeriesPoints, TextLog, TextLogLevel, Transform3D, ViewCoordinates,
};
use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// Rerun application id of armtwin's own recordings. The viewer applies a
/// recording's layout by application id, so every run shares one.
pub const APPLICATION_ID: &str = "armtwin";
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

/// Folder of the default recordings (`runs/<scene name>.rrd`), for `run`
/// and `check` alike.
pub const RUNS_DIR: &str = "runs";

/// The default recording file of scene `scene_name`: `runs/<name>.rrd`.
pub fn default_path(scene_name: &str) -> std::path::PathBuf {
    let name = if scene_name.trim().is_empty() {
        "recording"
    } else {
        scene_name
    };
    std::path::Path::new(RUNS_DIR).join(format!("{name}.rrd"))
}

pub use crate::error::RecordError;

/// The builder of armtwin's own streams: its application id (so that the
/// layout applies) and the recording's name as the viewer lists it.
pub fn stream_builder(name: &str) -> RecordingStreamBuilder {
    RecordingStreamBuilder::new(APPLICATION_ID).recording_name(name)
}

/// A stream into the `.rrd` file at `path`, named `name`; the file's folder
/// is created if needed, so that `runs/` need not exist beforehand.
pub fn file_stream(path: &Path, name: &str) -> Result<RecordingStream, RecordError> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|source| RecordError::CreateFolder {
            dir: dir.to_path_buf(),
            source,
        })?;
    }
    stream_builder(name)
        .save(path)
        .map_err(|source| RecordError::Save {
            path: path.to_path_buf(),
            source,
        })
}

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
}

impl Inner {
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

    /// Once at the start: coordinates, table, the run's hidden obstacles
    /// (the scene's, or the layout that replaced them), A and B,
    /// calibration markers, the arm base and the default blueprint.
    pub fn scene(&self, scene: &Scene, obstacles: &[Obstacle]) {
        let Some(inner) = &self.inner else { return };
        // The run may log from another thread than the one that made the
        // recorder, and what is logged without a time becomes static.
        self.set_time(0, 0.0);
        let rec = &inner.rec;
        blueprint::send(rec, scene, obstacles);
        let _ = rec.log_static(paths::ROOT, &ViewCoordinates::RIGHT_HAND_Z_UP());

        let t = &scene.table;
        let center = [
            0.5 * (t.x[0] + t.x[1]),
            0.5 * (t.y[0] + t.y[1]),
            -0.5 * t.thickness,
        ];
        let half = [
            0.5 * (t.x[1] - t.x[0]),
            0.5 * (t.y[1] - t.y[0]),
            0.5 * t.thickness,
        ];
        let _ = rec.log_static(
            paths::TABLE,
            &Boxes3D::from_centers_and_half_sizes([f3(center)], [f3(half)])
                .with_colors([style::TABLE])
                .with_fill_mode(FillMode::Solid),
        );
        let markers = &scene.camera.markers;
        let _ = rec.log_static(
            paths::TABLE_MARKERS,
            &Points3D::new(markers.iter().map(|m| on_table(m.table)))
                .with_radii([style::TABLE_MARKER_RADIUS])
                .with_colors((0..markers.len()).map(style::marker_color))
                .with_labels((1..=markers.len()).map(|i| format!("M{i}")))
                .with_show_labels(false),
        );

        let (a, b) = (scene.task.a.table, scene.task.b.table);
        let (points, labels, colors): (Vec<_>, Vec<_>, Vec<_>) =
            [(a, "A", POINT_A_COLOR), (b, "B", POINT_B_COLOR)]
                .into_iter()
                .filter_map(|(p, l, c)| p.map(|p| (on_table(p), l, style::rgb(c))))
                .collect();
        if !points.is_empty() {
            let _ = rec.log_static(
                paths::TASK,
                &Points3D::new(points)
                    .with_radii([style::TASK_RADIUS])
                    .with_colors(colors)
                    .with_labels(labels)
                    .with_show_labels(true),
            );
        }

        // A moving obstacle is drawn at every frame instead (see
        // [`Recorder::moving_obstacle`]).
        for (i, o) in obstacles.iter().enumerate().filter(|(_, o)| !o.is_moving()) {
            let half = o.size.map(|s| 0.5 * s);
            let _ = rec.log_static(
                paths::hidden(i),
                &Boxes3D::from_centers_and_half_sizes([f3(o.center)], [f3(half)])
                    .with_quaternions([yaw_quaternion(o.yaw_deg.to_radians())])
                    .with_colors([style::HIDDEN])
                    .with_fill_mode(FillMode::TransparentFillMajorWireframe)
                    .with_labels([format!("hidden {i}")])
                    .with_show_labels(false),
            );
        }

        // The base: a flat disc under the column.
        let r = (3.0 * scene.arm.link_radius).max(0.03) as f32;
        let base = scene.arm.base;
        let _ = rec.log_static(
            paths::ARM_BASE,
            &Cylinders3D::from_lengths_and_radii([0.02f32], [r])
                .with_centers([[base[0] as f32, base[1] as f32, base[2] as f32 + 0.01]])
                .with_colors([style::ARM_BASE])
                .with_fill_mode(FillMode::Solid),
        );

        self.series_styles();
    }

    /// Names and colours of the scalar series (static).
    fn series_styles(&self) {
        let Some(inner) = &self.inner else { return };
        let rec = &inner.rec;
        // The expanded states and the sensor rays change at every plan and
        // step and go out in columns (see `columns.rs`); their looks do not.
        let _ = rec.log_static(
            paths::EXPANDED,
            &Points3D::update_fields()
                .with_radii([style::EXPANDED_RADIUS])
                .with_colors([style::EXPANDED]),
        );
        let _ = rec.log_static(
            paths::SENSOR,
            &LineStrips3D::update_fields()
                .with_radii([style::SENSOR_RADIUS])
                .with_colors([style::SENSOR]),
        );
        for (j, name) in JOINT_NAMES.iter().enumerate() {
            let _ = rec.log_static(
                paths::joint(name, "actual"),
                &SeriesLines::new()
                    .with_names([format!("{name} actual")])
                    .with_colors([style::rgb(style::JOINTS[j])])
                    .with_widths([style::JOINT_ACTUAL_WIDTH]),
            );
            let _ = rec.log_static(
                paths::joint(name, "target"),
                &SeriesLines::new()
                    .with_names([format!("{name} target")])
                    .with_colors([style::pale(style::JOINTS[j])])
                    .with_widths([style::JOINT_TARGET_WIDTH]),
            );
        }
        let _ = rec.log_static(
            paths::TRACKING_ERROR,
            &SeriesLines::new()
                .with_names(["tracking error (mm)"])
                .with_colors([style::TRACKING])
                .with_widths([style::TRACKING_WIDTH]),
        );
        let _ = rec.log_static(
            paths::EXPANSIONS,
            &SeriesPoints::new()
                .with_names(["expansions per plan"])
                .with_colors([style::EXPANSIONS])
                .with_marker_sizes([style::EXPANSIONS_MARKER_SIZE]),
        );
    }

    /// The camera: pinhole and pose at `world/camera` with its image and the
    /// detected pixels; without a camera model the image and pixels go to
    /// the 2D entity `camera/image`. The reprojection error is an event.
    pub fn calibration(&self, calibration: &Calibration) {
        let Some(inner) = &self.inner else { return };
        let rec = &inner.rec;
        let image_path = if let Some(camera) = &calibration.camera {
            let p = camera.position();
            let q = UnitQuaternion::from_rotation_matrix(&camera.rotation());
            let c = q.coords; // i, j, k, w
            let _ = rec.log_static(
                paths::CAMERA,
                &Transform3D::from_translation_rotation(
                    [p.x as f32, p.y as f32, p.z as f32],
                    Quaternion::from_xyzw([c.x as f32, c.y as f32, c.z as f32, c.w as f32]),
                ),
            );
            let f = camera.focal_px() as f32;
            let _ = rec.log_static(
                paths::CAMERA,
                &Pinhole::from_focal_length_and_resolution(
                    [f, f],
                    [camera.width() as f32, camera.height() as f32],
                )
                .with_camera_xyz(rerun::components::ViewCoordinates::RDF)
                .with_image_plane_distance(style::IMAGE_PLANE_M)
                .with_color(style::CAMERA),
            );
            paths::CAMERA_IMAGE
        } else {
            paths::IMAGE_2D
        };
        if let Some(image) = &calibration.image {
            let _ = match png_file(&calibration.source, image) {
                // The file as it is: half the size of its pixels, and
                // nothing to encode.
                Some(png) => rec.log_static(image_path, &png),
                None => rec.log_static(
                    image_path,
                    &Image::from_rgb24(image.as_raw().clone(), [image.width(), image.height()]),
                ),
            };
        }
        let markers = &calibration.marker_pixels;
        let _ = rec.log_static(
            paths::image_markers(image_path),
            &Points2D::new(markers.iter().map(pixel))
                .with_radii([Radius::new_ui_points(style::PIXEL_RADIUS_UI)])
                .with_colors([style::PIXEL])
                .with_labels((1..=markers.len()).map(|i| format!("M{i}")))
                .with_show_labels(true),
        );
        let _ = rec.log_static(
            paths::image_task(image_path),
            &Points2D::new([pixel(&calibration.a.pixel), pixel(&calibration.b.pixel)])
                .with_radii([Radius::new_ui_points(style::PIXEL_RADIUS_UI + 1.0)])
                .with_colors([style::rgb(POINT_A_COLOR), style::rgb(POINT_B_COLOR)])
                .with_labels(["A", "B"])
                .with_show_labels(true),
        );

        // Where the camera puts A and B on the table; labelled only when
        // the scene gives no truth to label.
        let est = [calibration.a.table, calibration.b.table].map(|p| on_table([p.x, p.y]));
        let mut estimated = Points3D::new(est)
            .with_radii([style::ESTIMATE_RADIUS])
            .with_colors([style::ESTIMATE]);
        if calibration.a.truth.is_none() || calibration.b.truth.is_none() {
            estimated = estimated
                .with_labels(["A (camera)", "B (camera)"])
                .with_show_labels(true);
        }
        let _ = rec.log_static(paths::TASK_ESTIMATED, &estimated);

        let mut text = format!(
            "calibration: rms reprojection error {:.3} mm over {} markers",
            calibration.rms_reprojection_m * 1e3,
            markers.len()
        );
        if let Some(e) = calibration.error_m() {
            text.push_str(&format!("; A/B error {:.3} mm", e * 1e3));
        }
        self.event("INFO", &text);
        // The static part of the recording is complete (the run logs it
        // first): hand it to the sink now, so that it is encoded while the
        // run goes on, not in the wait at the end.
        let _ = rec.flush_async();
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
    /// `world/obstacles/hidden/<i>`: where it is now (centre, yaw in
    /// radians), or nothing while it is not there.
    pub fn moving_obstacle(
        &self,
        i: usize,
        at: Option<(Point3<f64>, f64)>,
        half_extents: [f64; 3],
    ) {
        let Some(inner) = &self.inner else { return };
        let boxes: Vec<Cuboid> = at
            .map(|(center, yaw)| Cuboid {
                center: p3(&center),
                half_size: f3(half_extents),
                quaternion: yaw_quaternion(yaw),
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
    /// solid; see [`style::known`]).
    ///
    /// The known solids are drawn in pieces of up to [`KNOWN_PIECE`]: each
    /// discovery logs the whole piece it extends (entity `K`, the index of
    /// the piece's first solid), so that a run's discoveries make a chunk
    /// or a few rather than an entity each, and a row never repeats more
    /// than a piece.
    pub fn known(&self, first_index: usize, solids: &[KnownSolid], probability: &[f64]) {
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
                    half_size: s.cuboid.half_extents.to_array(),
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
    /// [`style::known`]) changed is drawn again, from now on.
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

    /// A text log entry at `events`; `level` is "INFO", "WARN" or "ERROR".
    pub fn event(&self, level: &str, text: &str) {
        let Some(inner) = &self.inner else { return };
        let _ = inner.rec.log(
            paths::EVENTS,
            &TextLog::new(text).with_level(TextLogLevel::from(level)),
        );
    }
}

/// The camera image file the markers were found in, as it is, when it is
/// a PNG of the image's size (the viewer decodes it to the pixels the
/// markers were found in; the file is the one `calibrate` just read). A
/// JPEG is logged by its pixels instead: an orientation tag could turn it
/// in a viewer, away from where the markers were found.
fn png_file(source: &PixelSource, image: &image::RgbImage) -> Option<EncodedImage> {
    let PixelSource::Image(path) = source else {
        return None;
    };
    let bytes = std::fs::read(path).ok()?;
    let reader = image::ImageReader::with_format(
        std::io::Cursor::new(bytes.as_slice()),
        image::ImageFormat::Png,
    );
    let size = reader.into_dimensions().ok()?;
    (size == image.dimensions()).then(|| EncodedImage::from_file_contents(bytes))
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::Arm;
    use crate::planning::ArmGeometry;
    use crate::scene::Obstacle;
    use crate::vision::calibrate;
    use parry3d::math::Pose;
    use parry3d::shape::{Cuboid, Shape};
    use std::process::Command;

    fn lerp(a: Joints, b: Joints, t: f64) -> Joints {
        Joints {
            yaw: a.yaw + t * (b.yaw - a.yaw),
            shoulder: a.shoulder + t * (b.shoulder - a.shoulder),
            elbow: a.elbow + t * (b.elbow - a.elbow),
        }
    }

    /// A short synthetic mission on the shipped `rendered` scene, calling
    /// every method.
    fn write_synthetic(path: &Path) {
        let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/rendered.toml");
        let mut loaded = crate::scene::load(&file).expect("the shipped scene loads");
        loaded.scene.obstacles.push(Obstacle {
            center: [0.30, 0.36, 0.05],
            size: [0.06, 0.06, 0.10],
            yaw_deg: 30.0,
            ..Obstacle::default()
        });
        let scene = &loaded.scene;
        let calibration = calibrate(&loaded).expect("the shipped scene calibrates");

        let rec = Recorder::to_file(path).expect("can record into the temp dir");
        assert!(rec.is_enabled());
        rec.scene(scene, &scene.obstacles);
        rec.calibration(&calibration);
        rec.event("INFO", "phase: to A");

        let arm = Arm::from_spec(&scene.arm);
        let geometry = ArmGeometry::new(&arm, 0.05);
        let home = Joints::from_degrees(scene.arm.home_deg);
        let a = scene.task.a.table.expect("A is given");
        let above_a = Point3::new(a[0], a[1], 0.04 + 0.05 + 0.04);
        let goal = arm
            .inverse(above_a)
            .solutions
            .into_iter()
            .find(|q| q.shoulder > 0.0)
            .expect("A is reachable");

        let n = 60;
        let plan: Vec<Point3<f64>> = (0..=n)
            .map(|i| arm.forward(lerp(home, goal, i as f64 / n as f64)))
            .collect();
        rec.plan(&plan);
        // Many expanded states (above the subsampling threshold).
        let expanded: Vec<Point3<f64>> = (0..60_000)
            .map(|i| {
                let t = i as f64 / 60_000.0;
                let q = lerp(home, goal, t);
                let mut p = arm.forward(q);
                p.z += 0.03 * (t * 200.0).sin();
                p
            })
            .collect();
        rec.expanded(&expanded);
        rec.event("INFO", "plan: cost 0.412 m, 60000 expansions");

        let obstacle = &scene.obstacles[0];
        let mut parts = Vec::new();
        let mut known_count = 0;
        for i in 0..=n {
            let t = i as f64 / n as f64;
            rec.set_time(i as u64, 0.05 * i as f64);
            let target = lerp(home, goal, t);
            let actual = lerp(home, goal, (t - 0.01).max(0.0));
            geometry.parts(actual, &mut parts);
            rec.arm(&parts);
            rec.joints(target, actual, 0.001 * (1.0 - t));
            let grip = arm.forward(actual);
            rec.trail(grip);
            rec.body(
                Point3::new(a[0], a[1], 0.02),
                0.2,
                scene.body.size.map(|s| 0.5 * s),
            );
            if i % 20 == 10 {
                // A few voxels of the hidden obstacle's face become known;
                // the last discovery is big enough to start a new piece.
                let voxel = 0.01f32;
                let count = if i + 20 > n { KNOWN_PIECE } else { 20 };
                let solids: Vec<KnownSolid> = (0..count)
                    .map(|k| {
                        let c = Vector::new(
                            (obstacle.center[0] - 0.5 * obstacle.size[0]) as f32,
                            obstacle.center[1] as f32 - 0.05 + voxel * (k % 10) as f32,
                            0.01 + voxel * (k / 10 + known_count / 20) as f32,
                        );
                        let cuboid = Cuboid::new(Vector::splat(0.5 * voxel));
                        let pose = Pose::from_translation(c);
                        let aabb = cuboid.compute_aabb(&pose);
                        KnownSolid { cuboid, pose, aabb }
                    })
                    .collect();
                rec.known(known_count, &solids, &vec![0.7; solids.len()]);
                known_count += solids.len();
                let c = &obstacle.center;
                rec.sensor(&[(grip, Point3::new(c[0] - 0.03, c[1], c[2]))]);
                rec.event("WARN", "obstacle found: 20 voxels; replanning");
            } else {
                rec.sensor(&[]);
            }
        }
        rec.event("INFO", "grasp");
        rec.event("ERROR", "verdict: synthetic run (not a real mission)");
        rec.finish();
    }

    #[test]
    fn synthetic_recording_loads_in_the_rerun_cli() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("synthetic.rrd");
        write_synthetic(&file);
        assert!(std::fs::metadata(&file).unwrap().len() > 0);
        if let Some(keep) = std::env::var_os("ARMTWIN_KEEP_RRD") {
            std::fs::copy(&file, keep).unwrap();
        }

        let Some(cli) = crate::cli::record::rerun_cli() else {
            let msg = format!(
                "the `rerun` CLI was not found (neither $RERUN_VENV/bin/rerun nor on PATH); \
                 install it with `pip install rerun-sdk=={}`",
                rerun::build_info().version
            );
            if std::env::var_os("CI").is_some() {
                panic!("{msg}");
            }
            eprintln!("note: skipping the Rerun CLI check: {msg}");
            return;
        };
        let verify = Command::new(&cli)
            .args(["rrd", "verify"])
            .arg(&file)
            .output()
            .unwrap();
        assert!(
            verify.status.success(),
            "rerun rrd verify failed:\n{}\n{}",
            String::from_utf8_lossy(&verify.stdout),
            String::from_utf8_lossy(&verify.stderr)
        );
        let print = Command::new(&cli)
            // `-vv`: chunk headers, which name the timelines (index columns).
            .args(["rrd", "print", "-vv"])
            .arg(&file)
            .output()
            .unwrap();
        assert!(print.status.success(), "rerun rrd print failed");
        let out = String::from_utf8_lossy(&print.stdout);
        for needle in [
            "world/table",
            "world/task",
            "world/arm/column",
            "world/arm/upper_arm",
            "world/arm/forearm",
            "world/arm/tool",
            "world/body",
            "world/obstacles/hidden/0",
            "world/obstacles/hidden/1",
            "world/obstacles/known/0",
            // The big last discovery (see `write_synthetic`) starts a piece.
            "world/obstacles/known/40",
            "world/plan",
            "world/trail",
            "world/sensor",
            "world/camera",
            "world/camera/image",
            "planner/expanded",
            "plots/joints/yaw/target",
            "plots/joints/elbow/actual",
            "plots/tracking_error_mm",
            "plots/expansions",
            "events",
            "index_name: step",
            "index_name: sim_time",
        ] {
            assert!(
                out.contains(needle),
                "`rerun rrd print -vv` does not mention {needle}; it begins:\n{}",
                out.chars().take(4000).collect::<String>()
            );
        }
        // The second discovery extends the first piece: no entity of its own.
        assert!(
            !out.contains("world/obstacles/known/20 "),
            "the second discovery made an entity of its own"
        );
    }

    #[test]
    fn disabled_recorder_accepts_everything() {
        let rec = Recorder::disabled();
        assert!(!rec.is_enabled());
        rec.set_time(3, 0.5);
        rec.event("INFO", "nothing");
        rec.trail(Point3::origin());
        rec.plan(&[Point3::origin(), Point3::new(1.0, 0.0, 0.0)]);
        rec.expanded(&[Point3::origin()]);
        rec.sensor(&[]);
        rec.known(0, &[], &[]);
        rec.freed(&[0]);
        rec.arm(&[]);
        rec.finish();
    }

    #[test]
    fn unwritable_file_is_an_error() {
        let dir = tempfile::tempdir().unwrap();
        // A folder where the file should be.
        let err = Recorder::to_file(dir.path()).unwrap_err();
        assert!(matches!(err, RecordError::Save { .. }), "{err:?}");
        let text = err.to_string();
        assert!(text.contains(&dir.path().display().to_string()), "{text}");
    }

    #[test]
    fn expanded_is_subsampled_deterministically() {
        let n = 120_001usize;
        let stride = n.div_ceil(MAX_EXPANDED_POINTS).max(1);
        let kept = (0..n).step_by(stride).count();
        assert!(kept <= MAX_EXPANDED_POINTS && kept > MAX_EXPANDED_POINTS / 2);
        assert_eq!(10usize.div_ceil(MAX_EXPANDED_POINTS).max(1), 1);
    }
}
