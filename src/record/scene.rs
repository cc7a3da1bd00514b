//! What a recording shows once, at its start: the table, the arm's base,
//! the hidden obstacles, the camera and its calibration, and the plots'
//! series styles.

use super::*;

impl Recorder {
    /// Once at the start: coordinates, table, the run's hidden obstacles
    /// (the scene's, or the layout that replaced them), A and B,
    /// calibration markers, the arm base and the default blueprint.
    ///
    /// Logged on a thread of its own while the run goes on (it has no
    /// time, and nothing the run logs depends on it); [`Recorder::finish`]
    /// waits for it.
    pub fn scene(&self, scene: &Scene, obstacles: &[Obstacle]) {
        let Some(inner) = &self.inner else { return };
        // The run may log from another thread than the one that made the
        // recorder, and what is logged without a time becomes static.
        self.set_time(0, 0.0);
        let (scene, obstacles) = (scene.clone(), obstacles.to_vec());
        inner.in_background(move |rec| log_scene(rec, &scene, &obstacles));
    }

    /// The camera: pinhole and pose at `world/camera` with its image and the
    /// detected pixels; without a camera model the image and pixels go to
    /// the 2D entity `camera/image`. The reprojection error is an event.
    /// Like [`Recorder::scene`], logged on a thread of its own.
    pub fn calibration(&self, calibration: &Calibration) {
        let Some(inner) = &self.inner else { return };
        let markers = calibration.marker_pixels.len();
        let mut text = format!(
            "calibration: rms reprojection error {:.3} mm over {markers} markers",
            calibration.rms_reprojection_m * 1e3,
        );
        if let Some(e) = calibration.error_m() {
            text.push_str(&format!("; A/B error {:.3} mm", e * 1e3));
        }
        self.event(Level::Info, &text);
        let calibration = calibration.clone();
        inner.in_background(move |rec| log_calibration(rec, &calibration));
    }
}

/// What [`Recorder::scene`] logs.
fn log_scene(rec: &RecordingStream, scene: &Scene, obstacles: &[Obstacle]) {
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

    // A moving box is drawn at every frame instead, and a moving shape of
    // another kind is moved at every frame (see
    // [`Recorder::moving_obstacle`]).
    for (i, o) in obstacles.iter().enumerate() {
        if let Shape::Box { size } = &o.shape {
            if o.is_moving() {
                continue;
            }
            let half = size.map(|s| 0.5 * s);
            let _ = rec.log_static(
                paths::hidden(i),
                &Boxes3D::from_centers_and_half_sizes([f3(o.center)], [f3(half)])
                    .with_quaternions([obstacle_quaternion(o, o.yaw_deg)])
                    .with_colors([style::HIDDEN])
                    .with_fill_mode(FillMode::TransparentFillMajorWireframe)
                    .with_labels([format!("hidden {i}")])
                    .with_show_labels(false),
            );
            continue;
        }
        log_shape(rec, &paths::hidden(i), &o.shape, &format!("hidden {i}"));
        if !o.is_moving() {
            let _ = rec.log_static(
                paths::hidden(i),
                &Transform3D::from_translation(f3(o.center))
                    .with_quaternion(obstacle_quaternion(o, o.yaw_deg)),
            );
        }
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

    log_series_styles(rec);
}

/// Names and colours of the scalar series (static).
fn log_series_styles(rec: &RecordingStream) {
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

/// The static part of what [`Recorder::calibration`] logs.
fn log_calibration(rec: &RecordingStream, calibration: &Calibration) {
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
    // Hand it to the sink now, so that it is encoded while the run
    // goes on, not in the wait at the end.
    let _ = rec.flush_async();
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

/// A shape other than a box, in its own frame, at `entity` (static); its
/// pose is the entity's transform.
fn log_shape(rec: &RecordingStream, entity: &str, shape: &Shape, label: &str) {
    let fill = FillMode::TransparentFillMajorWireframe;
    let _ = match shape {
        Shape::Box { .. } => Ok(()),
        Shape::Sphere { radius } => rec.log_static(
            entity,
            &Ellipsoids3D::from_centers_and_radii([[0.0f32; 3]], [*radius as f32])
                .with_colors([style::HIDDEN])
                .with_fill_mode(fill)
                .with_labels([label])
                .with_show_labels(false),
        ),
        Shape::Cylinder { radius, height } => rec.log_static(
            entity,
            &Cylinders3D::from_lengths_and_radii([*height as f32], [*radius as f32])
                .with_centers([[0.0f32; 3]])
                .with_colors([style::HIDDEN])
                .with_fill_mode(fill)
                .with_labels([label])
                .with_show_labels(false),
        ),
        // Rerun's capsule runs from its translation along z.
        Shape::Capsule { radius, height } => rec.log_static(
            entity,
            &Capsules3D::from_lengths_and_radii([*height as f32], [*radius as f32])
                .with_translations([[0.0, 0.0, -0.5 * *height as f32]])
                .with_colors([style::HIDDEN])
                .with_fill_mode(fill)
                .with_labels([label])
                .with_show_labels(false),
        ),
        Shape::Mesh(m) => match &m.data {
            Some(d) => rec.log_static(
                entity,
                &Mesh3D::new(d.vertices.iter().copied())
                    .with_triangle_indices(d.triangles.iter().copied())
                    .with_albedo_factor(style::HIDDEN.0),
            ),
            None => Ok(()),
        },
    };
}
