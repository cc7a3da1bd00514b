//! The data a run records at every frame (the arm's parts, the body, the
//! joint plots, the trail), buffered and sent as columns.
//!
//! Logged row by row, these were a dozen `log` calls per frame, and each
//! row went through the SDK's batcher on its own: the recording took as
//! long as the run. Rerun's advice for such time series is `send_columns`
//! with the time columns: here every entity's rows are kept with their
//! `step` and `sim_time` and sent as one chunk per entity once enough have
//! gathered (so that a live viewer still follows a long run), and at the end.

use super::paths;
use rerun::{
    Boxes3D, Capsules3D, Color, FillMode, LineStrips3D, Quaternion, RecordingStream, Scalars,
    TimeColumn, Transform3D,
};
use std::collections::BTreeMap;

/// Rows gathered before they are sent: about a thousand frames. Every
/// send makes a chunk per entity, and the sink's cost (encoding, the
/// file's manifest) grows with the number of chunks, not with their size:
/// at 1024 rows a seed run made 167 chunks and recording doubled the run's
/// CPU time; at this size it makes 82. A live viewer still gets news of a
/// long run several times a second.
const FLUSH_ROWS: usize = 16384;

/// The times of an entity's rows.
#[derive(Debug, Default)]
struct Times {
    steps: Vec<i64>,
    secs: Vec<f64>,
}

impl Times {
    fn push(&mut self, now: (i64, f64)) {
        self.steps.push(now.0);
        self.secs.push(now.1);
    }

    fn columns(&self) -> [TimeColumn; 2] {
        [
            TimeColumn::new_sequence(paths::STEP, self.steps.iter().copied()),
            TimeColumn::new_duration_secs(paths::SIM_TIME, self.secs.iter().copied()),
        ]
    }
}

/// One capsule per row.
#[derive(Debug, Default)]
struct CapsuleRows {
    times: Times,
    lengths: Vec<f32>,
    radii: Vec<f32>,
    translations: Vec<[f32; 3]>,
    quaternions: Vec<Quaternion>,
    colors: Vec<Color>,
}

/// One box per row.
#[derive(Debug, Default)]
struct BoxRows {
    times: Times,
    centers: Vec<[f32; 3]>,
    half_sizes: Vec<[f32; 3]>,
    quaternions: Vec<Quaternion>,
    colors: Vec<Color>,
}

/// One scalar per row.
#[derive(Debug, Default)]
struct ScalarRows {
    times: Times,
    values: Vec<f64>,
}

/// One line strip per row.
#[derive(Debug, Default)]
struct StripRows {
    times: Times,
    strips: Vec<Vec<[f32; 3]>>,
    radius: f32,
    color: Option<Color>,
}

/// A batch of points per row (its style is static).
#[derive(Debug, Default)]
struct PointRows {
    times: Times,
    lengths: Vec<usize>,
    positions: Vec<[f32; 3]>,
}

/// A batch of boxes per row, all of one colour, drawn solid.
#[derive(Debug, Default)]
struct BoxBatchRows {
    times: Times,
    fill: Option<FillMode>,
    lengths: Vec<usize>,
    centers: Vec<[f32; 3]>,
    half_sizes: Vec<[f32; 3]>,
    quaternions: Vec<Quaternion>,
    colors: Vec<Color>,
}

/// One pose per row: an entity's transform.
#[derive(Debug, Default)]
struct TransformRows {
    times: Times,
    translations: Vec<[f32; 3]>,
    quaternions: Vec<Quaternion>,
    scales: Vec<f32>,
}

/// A batch of line strips per row, possibly empty (its style is static).
#[derive(Debug, Default)]
struct StripBatchRows {
    times: Times,
    lengths: Vec<usize>,
    strips: Vec<Vec<[f32; 3]>>,
}

/// Rows waiting to be sent, per entity (in path order, so that runs send
/// the same chunks in the same order).
#[derive(Debug, Default)]
pub(super) struct Columns {
    /// The time of the rows pushed now: `step` and `sim_time` seconds.
    now: (i64, f64),
    rows: usize,
    capsules: BTreeMap<String, CapsuleRows>,
    boxes: BTreeMap<String, BoxRows>,
    scalars: BTreeMap<String, ScalarRows>,
    strips: BTreeMap<String, StripRows>,
    points: BTreeMap<String, PointRows>,
    strip_batches: BTreeMap<String, StripBatchRows>,
    box_batches: BTreeMap<String, BoxBatchRows>,
    transforms: BTreeMap<String, TransformRows>,
}

/// A capsule: from `translation` along the rotated z axis for `length`.
pub(super) struct Capsule {
    pub length: f32,
    pub radius: f32,
    pub translation: [f32; 3],
    pub quaternion: Quaternion,
    pub color: Color,
}

/// A box.
#[derive(Debug, Clone)]
pub(super) struct Cuboid {
    pub center: [f32; 3],
    pub half_size: [f32; 3],
    pub quaternion: Quaternion,
    pub color: Color,
}

impl Columns {
    /// Sets the time of the rows pushed from now on.
    pub fn set_time(&mut self, step: i64, sim_time_s: f64) {
        self.now = (step, sim_time_s);
    }

    /// Whether enough rows have gathered to send them.
    pub fn full(&self) -> bool {
        self.rows >= FLUSH_ROWS
    }

    /// A capsule at `entity` now.
    pub fn capsule(&mut self, entity: String, c: Capsule) {
        let r = self.capsules.entry(entity).or_default();
        r.times.push(self.now);
        r.lengths.push(c.length);
        r.radii.push(c.radius);
        r.translations.push(c.translation);
        r.quaternions.push(c.quaternion);
        r.colors.push(c.color);
        self.rows += 1;
    }

    /// A box at `entity` now.
    pub fn cuboid(&mut self, entity: String, b: Cuboid) {
        let r = self.boxes.entry(entity).or_default();
        r.times.push(self.now);
        r.centers.push(b.center);
        r.half_sizes.push(b.half_size);
        r.quaternions.push(b.quaternion);
        r.colors.push(b.color);
        self.rows += 1;
    }

    /// `entity`'s transform now: moved to `translation`, turned by
    /// `quaternion` and scaled by `scale` (0: shown as nothing).
    pub fn transform(
        &mut self,
        entity: String,
        translation: [f32; 3],
        quaternion: Quaternion,
        scale: f32,
    ) {
        let r = self.transforms.entry(entity).or_default();
        r.times.push(self.now);
        r.translations.push(translation);
        r.quaternions.push(quaternion);
        r.scales.push(scale);
        self.rows += 1;
    }

    /// A scalar at `entity` now.
    pub fn scalar(&mut self, entity: String, value: f64) {
        let r = self.scalars.entry(entity).or_default();
        r.times.push(self.now);
        r.values.push(value);
        self.rows += 1;
    }

    /// A line strip at `entity` now (replacing the entity's last one).
    pub fn strip(&mut self, entity: String, strip: Vec<[f32; 3]>, radius: f32, color: Color) {
        let r = self.strips.entry(entity).or_default();
        r.times.push(self.now);
        r.strips.push(strip);
        r.radius = radius;
        r.color = Some(color);
        self.rows += 1;
    }

    /// A batch of points at `entity` now (replacing its last batch).
    pub fn points(&mut self, entity: String, positions: Vec<[f32; 3]>) {
        let r = self.points.entry(entity).or_default();
        r.times.push(self.now);
        r.lengths.push(positions.len());
        self.rows += 1 + positions.len() / 64;
        r.positions.extend(positions);
    }

    /// A batch of line strips at `entity` now (replacing its last batch;
    /// an empty one shows nothing).
    pub fn strip_batch(&mut self, entity: String, strips: Vec<Vec<[f32; 3]>>) {
        let r = self.strip_batches.entry(entity).or_default();
        r.times.push(self.now);
        r.lengths.push(strips.len());
        self.rows += 1 + strips.len() / 64;
        r.strips.extend(strips);
    }

    /// A batch of boxes drawn with `fill` at `entity` now (replacing its
    /// last batch; an empty one shows nothing).
    pub fn cuboid_batch(&mut self, entity: String, boxes: &[Cuboid], fill: FillMode) {
        let r = self.box_batches.entry(entity).or_default();
        r.times.push(self.now);
        r.fill = Some(fill);
        r.lengths.push(boxes.len());
        self.rows += 1 + boxes.len() / 64;
        for b in boxes {
            r.centers.push(b.center);
            r.half_sizes.push(b.half_size);
            r.quaternions.push(b.quaternion);
            r.colors.push(b.color);
        }
    }

    /// Takes the rows gathered so far, leaving the time as it is.
    pub fn take(&mut self) -> Columns {
        let now = self.now;
        let mut taken = std::mem::take(self);
        self.now = now;
        taken.now = now;
        taken
    }

    /// Sends every entity's rows as one chunk (errors are ignored, as for
    /// every log call: a viewer that goes away must not end a run).
    pub fn send(self, rec: &RecordingStream) {
        for (entity, r) in self.capsules {
            let n = r.lengths.len();
            if let Ok(columns) = Capsules3D::update_fields()
                .with_lengths(r.lengths)
                .with_radii(r.radii)
                .with_translations(r.translations)
                .with_quaternions(r.quaternions)
                .with_colors(r.colors)
                .with_many_fill_mode(vec![FillMode::Solid; n])
                .columns_of_unit_batches()
            {
                let _ = rec.send_columns(entity, r.times.columns(), columns);
            }
        }
        for (entity, r) in self.boxes {
            let n = r.centers.len();
            if let Ok(columns) = Boxes3D::update_fields()
                .with_centers(r.centers)
                .with_half_sizes(r.half_sizes)
                .with_quaternions(r.quaternions)
                .with_colors(r.colors)
                .with_many_fill_mode(vec![FillMode::Solid; n])
                .columns_of_unit_batches()
            {
                let _ = rec.send_columns(entity, r.times.columns(), columns);
            }
        }
        for (entity, r) in self.box_batches {
            let rows = r.lengths.len();
            let instances = Boxes3D::update_fields()
                .with_centers(r.centers)
                .with_half_sizes(r.half_sizes)
                .with_quaternions(r.quaternions)
                .with_colors(r.colors)
                .columns(r.lengths);
            // The fill mode is one value per batch, not one per box.
            let per_row = Boxes3D::update_fields()
                .with_many_fill_mode(vec![r.fill.unwrap_or(FillMode::Solid); rows])
                .columns_of_unit_batches();
            if let (Ok(instances), Ok(per_row)) = (instances, per_row) {
                let _ = rec.send_columns(entity, r.times.columns(), instances.chain(per_row));
            }
        }
        for (entity, r) in self.transforms {
            if let Ok(columns) = Transform3D::update_fields()
                .with_many_translation(r.translations)
                .with_many_quaternion(r.quaternions)
                .with_many_scale(r.scales.into_iter().map(|k| [k; 3]))
                .columns_of_unit_batches()
            {
                let _ = rec.send_columns(entity, r.times.columns(), columns);
            }
        }
        for (entity, r) in self.scalars {
            if let Ok(columns) = Scalars::update_fields()
                .with_scalars(r.values)
                .columns_of_unit_batches()
            {
                let _ = rec.send_columns(entity, r.times.columns(), columns);
            }
        }
        for (entity, r) in self.points {
            if let Ok(columns) = rerun::Points3D::update_fields()
                .with_positions(r.positions)
                .columns(r.lengths)
            {
                let _ = rec.send_columns(entity, r.times.columns(), columns);
            }
        }
        for (entity, r) in self.strip_batches {
            if let Ok(columns) = LineStrips3D::update_fields()
                .with_strips(r.strips)
                .columns(r.lengths)
            {
                let _ = rec.send_columns(entity, r.times.columns(), columns);
            }
        }
        for (entity, r) in self.strips {
            let n = r.strips.len();
            let lengths = vec![1; n];
            if let Ok(columns) = LineStrips3D::update_fields()
                .with_strips(r.strips)
                .with_radii(vec![r.radius; n])
                .with_colors(vec![r.color.unwrap_or(Color::WHITE); n])
                .columns(lengths)
            {
                let _ = rec.send_columns(entity, r.times.columns(), columns);
            }
        }
    }
}
