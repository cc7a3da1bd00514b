//! The recording of every shipped scene loads in the real Rerun CLI of the
//! crate's version, has the entity tree and timelines users replay, and
//! shows the run's own hidden obstacles.

use armtwin::kinematics::{Arm, Joints};
use armtwin::planning::ArmGeometry;
use armtwin::planning::Solid;
use armtwin::record::{KNOWN_PIECE, Recorder};
use armtwin::report::Level;
use armtwin::scene::{Obstacle, Shape};
use armtwin::vision::calibrate;
use nalgebra::Point3;
use parry3d::math::{Pose, Vector};
use std::collections::HashMap;
use std::path::Path;
use std::process::Command;

/// The CLI, or `None` (a skip) outside CI; in CI its absence fails.
fn cli() -> Option<std::path::PathBuf> {
    crate::util::outside_tool(
        crate::util::rerun_cli(),
        "the `rerun` CLI is missing: `pip install rerun-sdk==0.36.3` (.ci/run does)",
    )
}

fn record(scene: &str, out: &Path) {
    let run = Command::new(env!("CARGO_BIN_EXE_armtwin"))
        .args(["run", scene, "--save"])
        .arg(out)
        .output()
        .expect("the armtwin binary runs");
    // Exit 1 is a scene that expects failure (enclosed): still recorded.
    assert!(
        matches!(run.status.code(), Some(0 | 1)),
        "{scene}: {}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(out.is_file(), "{scene}: no recording at {}", out.display());
}

/// What `rerun rrd print` at `verbosity` (`-vv`: chunk headers, `-vvv`:
/// their data too) says of the recording `rrd`.
fn printed(cli: &Path, rrd: &Path, verbosity: &str) -> String {
    let print = Command::new(cli)
        .args(["rrd", "print", verbosity])
        .arg(rrd)
        .output()
        .unwrap();
    assert!(print.status.success(), "rerun rrd print failed");
    String::from_utf8_lossy(&print.stdout).into_owned()
}

#[test]
fn every_shipped_scene_records_a_verified_rrd() {
    let Some(cli) = cli() else { return };
    let dir = tempfile::tempdir().unwrap();
    let mut checked = 0;
    for entry in std::fs::read_dir("scenes").unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_stem().unwrap().to_string_lossy().to_string();
        // Rejected before any simulation: there is nothing to record.
        if name == "out-of-reach" || path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let out = dir.path().join(format!("{name}.rrd"));
        record(path.to_str().unwrap(), &out);
        let verify = Command::new(&cli)
            .args(["rrd", "verify"])
            .arg(&out)
            .output()
            .unwrap();
        assert!(
            verify.status.success(),
            "{name}: rerun rrd verify: {}{}",
            String::from_utf8_lossy(&verify.stdout),
            String::from_utf8_lossy(&verify.stderr)
        );
        checked += 1;
    }
    assert!(checked >= 6, "checked {checked} scenes");
}

#[test]
fn the_seed_recording_has_the_entity_tree_and_both_timelines() {
    let Some(cli) = cli() else { return };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("seed.rrd");
    record("scenes/seed.toml", &out);
    let text = printed(&cli, &out, "-vv");
    for entity in [
        "/world/table",
        "/world/obstacles/hidden/0",
        "/world/obstacles/known/0",
        "/world/arm/upper_arm",
        "/world/arm/forearm",
        "/world/body",
        "/world/plan",
        "/world/trail",
        "/planner/expanded",
        "/plots/joints/yaw/target",
        "/plots/joints/yaw/actual",
        "/plots/tracking_error_mm",
        "/events",
    ] {
        assert!(text.contains(entity), "no {entity} in the seed recording");
    }
    for timeline in ["index_name: step", "index_name: sim_time"] {
        assert!(text.contains(timeline), "no {timeline}");
    }
}

#[test]
fn a_rendered_scene_records_its_camera() {
    let Some(cli) = cli() else { return };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("rendered.rrd");
    record("scenes/rendered.toml", &out);
    let text = printed(&cli, &out, "-vv");
    for entity in ["/world/camera", "/world/camera/image"] {
        assert!(
            text.contains(entity),
            "no {entity} in the rendered recording"
        );
    }
}

/// A photo's recording carries the PNG file itself (the viewer decodes
/// it), not its pixels: the photo's recording is then well under the
/// size of the pixels alone.
#[test]
fn a_photo_scene_records_its_png_as_it_is() {
    let Some(cli) = cli() else { return };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("photo.rrd");
    record("scenes/photo.toml", &out);
    let text = printed(&cli, &out, "-vv");
    let image = text
        .split("Chunk(")
        .find(|chunk| chunk.contains("entity_path: /camera/image "))
        .expect("no /camera/image chunk in the photo recording");
    assert!(
        image.contains("EncodedImage:blob") && !image.contains("Image:buffer"),
        "/camera/image is not the encoded file:\n{image}"
    );
    let png = image::open("assets/oblique.png").unwrap();
    let pixels = u64::from(png.width()) * u64::from(png.height()) * 3;
    let size = std::fs::metadata(&out).unwrap().len();
    assert!(
        size < pixels * 3 / 4,
        "the photo recording is {size} bytes, its image's pixels {pixels}"
    );
}

/// The rows a recording draws hidden obstacles with, read back with the
/// real CLI: per row of an entity `/world/obstacles/hidden/N`, its cells
/// by column name (`sim_time`, `Boxes3D:centers`, `Boxes3D:half_sizes`, ...).
fn hidden_rows(cli: &Path, rrd: &Path) -> Vec<HashMap<String, String>> {
    let text = printed(cli, rrd, "-vvv");
    let cells = |line: &str| -> Vec<String> {
        line.split('┆')
            .map(|c| {
                c.trim_matches(|ch: char| ch == '│' || ch.is_whitespace())
                    .to_string()
            })
            .collect()
    };
    let (mut rows, mut in_hidden, mut columns) = (Vec::new(), false, Vec::new());
    for line in text.lines() {
        if line.contains("* entity_path: ") {
            in_hidden = line.contains("/world/obstacles/hidden/");
            columns.clear();
        } else if in_hidden && line.contains("Boxes3D:centers") && columns.is_empty() {
            columns = cells(line);
        } else if in_hidden && line.contains("row_") {
            rows.push(columns.iter().cloned().zip(cells(line)).collect());
        }
    }
    rows
}

/// The numbers of a cell that holds one vector, `[[x, y, z]]`; `None`
/// for an empty batch, `[]`.
fn vector(cell: &str) -> Option<[f64; 3]> {
    let inner = cell.trim_matches(|c| c == '[' || c == ']');
    let v: Vec<f64> = inner
        .split(',')
        .filter(|x| !x.trim().is_empty())
        .map(|x| x.trim().parse().unwrap())
        .collect();
    (!v.is_empty()).then(|| [v[0], v[1], v[2]])
}

/// The boxes a recording draws as hidden obstacles: per row, its centre
/// and half sizes.
fn hidden_boxes(cli: &Path, rrd: &Path) -> Vec<([f64; 3], [f64; 3])> {
    hidden_rows(cli, rrd)
        .iter()
        .map(|row| {
            (
                vector(&row["Boxes3D:centers"]).unwrap(),
                vector(&row["Boxes3D:half_sizes"]).unwrap(),
            )
        })
        .collect()
}

/// Runs `scenes/seed.toml` against `layout`, recording to `out`.
fn record_layout(layout: &Path, out: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_armtwin"))
        .args(["run", "scenes/seed.toml", "--obstacles"])
        .arg(layout)
        .arg("--save")
        .arg(out)
        .output()
        .unwrap()
}

/// A run with `--obstacles` records the layout's boxes as its hidden
/// obstacles, not the scene's own.
#[test]
fn a_layout_run_records_the_layout_boxes() {
    let Some(cli) = cli() else { return };
    let dir = tempfile::tempdir().unwrap();
    let layout = dir.path().join("layout.toml");
    let gen_ = Command::new(env!("CARGO_BIN_EXE_armtwin"))
        .args(["gen", "--obstacles", "3", "--seed", "7", "--out"])
        .arg(&layout)
        .output()
        .unwrap();
    assert!(gen_.status.success());
    let out = dir.path().join("layout.rrd");
    let run = record_layout(&layout, &out);
    assert!(matches!(run.status.code(), Some(0 | 1)));
    let want = armtwin::scene::load_layout(&layout).unwrap().obstacles;
    let got = hidden_boxes(&cli, &out);
    assert_eq!(got.len(), want.len(), "{got:?}");
    for (o, (center, half)) in want.iter().zip(&got) {
        for k in 0..3 {
            assert!(
                (center[k] - o.center[k]).abs() < 1e-6,
                "{center:?} vs {o:?}"
            );
            assert!(
                (half[k] - 0.5 * o.shape.box_size().unwrap()[k]).abs() < 1e-6,
                "{half:?} vs {o:?}"
            );
        }
    }
}

/// The library path that `examples/record_into_own_stream.rs` shows, into
/// a memory sink the test owns: the run arrives in the caller's stream, on
/// armtwin's timelines only, with the layout beside it.
#[test]
fn a_callers_own_stream_receives_the_run() {
    use armtwin::record::Recorder;
    use armtwin::twin::{self, RunOptions};
    use armtwin::{scene, vision};
    use rerun::log::{Chunk, LogMsg};
    use std::collections::BTreeSet;

    let loaded = scene::load(Path::new("scenes/seed.toml")).unwrap();
    let calibration = vision::calibrate(&loaded).unwrap();
    let options = RunOptions::from_scene(&loaded);
    let mission = twin::prepare(&loaded, &calibration, &options).unwrap();
    let (stream, storage) = rerun::RecordingStreamBuilder::new("armtwin-test")
        .memory()
        .unwrap();
    let report = mission.run(Recorder::new(stream.clone()));
    assert!(report.reached, "{}", report.outcome);

    let recording = stream.store_info().unwrap().store_id;
    let (mut entities, mut timelines, mut layout) = (BTreeSet::new(), BTreeSet::new(), 0);
    let messages = storage.take();
    assert!(!messages.is_empty());
    for message in &messages {
        let LogMsg::ArrowMsg(store, arrow) = message else {
            continue;
        };
        let chunk = Chunk::from_arrow_msg(arrow).unwrap();
        if *store == recording {
            entities.insert(chunk.entity_path().to_string());
            timelines.extend(chunk.timelines().keys().map(|t| t.to_string()));
        } else if store.kind() == rerun::StoreKind::Blueprint
            && store.application_id() == recording.application_id()
        {
            layout += 1;
        }
    }
    for entity in [
        "/world/table",
        "/world/obstacles/hidden/0",
        "/world/arm/upper_arm",
        "/world/body",
        "/world/trail/0",
        "/plots/joints/yaw/actual",
        "/events",
    ] {
        assert!(entities.contains(entity), "no {entity} in {entities:?}");
    }
    let want: BTreeSet<String> = ["sim_time", "step"].map(String::from).into();
    assert_eq!(timelines, want, "only armtwin's timelines");
    assert!(layout > 0, "no layout for the caller's application id");
}

/// An imperfect sensor's run records what the planner was told (the
/// samples where noise put them, and the phantoms apart) beside the true
/// surface; a perfect sensor's run records neither.
#[test]
fn a_noisy_recording_shows_the_reported_samples_and_the_phantoms() {
    let Some(cli) = cli() else { return };
    let dir = tempfile::tempdir().unwrap();
    let print = |scene: &str| {
        let out = dir.path().join("run.rrd");
        record(scene, &out);
        printed(&cli, &out, "-vv")
    };
    // The fixture with a phantom every ten readings and seed 2: two
    // phantoms land where nothing was seen yet and become occupied.
    let text = std::fs::read_to_string("tests/fixtures/noisy.toml")
        .unwrap()
        .replace("seed = 1\n", "seed = 2\n")
        .replace("false_positive_rate = 0.02 ", "false_positive_rate = 0.1 ");
    let ghosts = dir.path().join("ghosts.toml");
    std::fs::write(&ghosts, text).unwrap();
    let noisy = print(ghosts.to_str().unwrap());
    for entity in [
        "/world/obstacles/hidden/0",
        "/world/obstacles/known/0",
        "/world/sensor/reported/0",
        "/world/sensor/phantoms/",
    ] {
        assert!(noisy.contains(entity), "no {entity} in the noisy recording");
    }
    let seed = print("scenes/seed.toml");
    for entity in ["/world/sensor/reported", "/world/sensor/phantoms"] {
        assert!(
            !seed.contains(entity),
            "{entity} in the perfect sensor's recording"
        );
    }
}

/// A box that moves is drawn where it is at each frame, and not at all
/// once it has vanished: a replay shows what the sensor saw and when.
#[test]
fn a_moving_box_is_recorded_where_it_is_and_gone_once_it_vanished() {
    let Some(cli) = cli() else { return };
    let dir = tempfile::tempdir().unwrap();
    let layout = dir.path().join("slide.toml");
    std::fs::write(
        &layout,
        "[[obstacles]]\nsize = [0.04, 0.16, 0.12]\n\
         path = [{ t = 0.0, center = [0.20, 0.0, 0.06] }, { t = 3.0, center = [0.20, 0.13, 0.06] }]\n\
         vanish = 5.0\n",
    )
    .unwrap();
    let out = dir.path().join("slide.rrd");
    let run = record_layout(&layout, &out);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    // (sim_time, the box's y, if drawn) per row of the entity.
    let mut rows: Vec<(f64, Option<f64>)> = hidden_rows(&cli, &out)
        .iter()
        .map(|row| {
            // ISO 8601 durations: `P0D` at the start, then `PT1.25S`.
            let t = match row["sim_time"].as_str() {
                "P0D" => 0.0,
                d => d
                    .trim_start_matches("PT")
                    .trim_end_matches('S')
                    .parse()
                    .unwrap(),
            };
            (t, vector(&row["Boxes3D:centers"]).map(|c| c[1]))
        })
        .collect();
    assert!(rows.len() > 100, "{} rows", rows.len());
    rows.sort_by(|a, b| a.0.total_cmp(&b.0));
    for &(t, y) in &rows {
        match y {
            Some(y) => {
                assert!(t < 5.0, "drawn at {t} s, after it vanished");
                let want = 0.13 * (t / 3.0).min(1.0);
                assert!(
                    (y - want).abs() < 1e-4,
                    "at {t} s drawn at y {y}, not {want}"
                );
            }
            None => assert!(t >= 5.0, "not drawn at {t} s"),
        }
    }
    assert!(rows.iter().any(|r| r.1.is_none()), "never gone");
}

/// The values of the scalar entity `entity` in the recording `rrd`.
fn scalars(cli: &Path, rrd: &Path, entity: &str) -> Vec<f64> {
    let text = printed(cli, rrd, "-vvv");
    let (mut values, mut inside) = (Vec::new(), false);
    for line in text.lines() {
        if line.contains("* entity_path: ") {
            inside = line.trim_matches(|c: char| c == '│' || c.is_whitespace())
                == format!("* entity_path: {entity}");
        } else if inside && line.contains("row_") {
            let cell = line.split('┆').nth(3).unwrap_or("");
            let cell = cell.trim_matches(|c: char| c == '│' || c.is_whitespace());
            values.extend(vector_of(cell));
        }
    }
    values
}

/// The numbers of a cell that holds one list, `[1.5, 2]`.
fn vector_of(cell: &str) -> Vec<f64> {
    cell.trim_matches(|c| c == '[' || c == ']')
        .split(',')
        .filter(|x| !x.trim().is_empty())
        .map(|x| x.trim().parse().unwrap())
        .collect()
}

/// Where something moves, the recording plots its distance from the arm
/// in a view of its own, and never nearer than the report says it came
/// (the report measures every physics step, the plot every frame);
/// where nothing moves there is no such plot.
#[test]
fn a_moving_box_recording_plots_its_separation_from_the_arm() {
    let Some(cli) = cli() else { return };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("crossing.rrd");
    let run = Command::new(env!("CARGO_BIN_EXE_armtwin"))
        .args(["run", "scenes/crossing.toml", "--json", "--save"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    let least = report["min_separation_m"].as_f64().unwrap() * 1e3;
    let plotted = scalars(&cli, &out, "/plots/separation_mm");
    assert!(plotted.len() > 100, "{} values", plotted.len());
    let nearest = plotted.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(
        nearest >= least - 1e-6 && nearest < least + 2.0,
        "plotted {nearest} mm, reported {least} mm"
    );
    assert!(printed(&cli, &out, "-vvv").contains("Separation (mm)"));
    let seed = dir.path().join("seed.rrd");
    record("scenes/seed.toml", &seed);
    let text = printed(&cli, &seed, "-vvv");
    assert!(!text.contains("/plots/separation_mm") && !text.contains("Separation (mm)"));
}

/// The recorder's every method, called by a short synthetic mission,
/// gives a recording the real CLI verifies and whose entity tree it lists.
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
    let mut loaded = armtwin::scene::load(&file).expect("the shipped scene loads");
    loaded.scene.obstacles.push(Obstacle {
        center: [0.30, 0.36, 0.05],
        shape: Shape::Box {
            size: [0.06, 0.06, 0.10],
        },
        yaw_deg: 30.0,
        ..Obstacle::default()
    });
    let scene = &loaded.scene;
    let calibration = calibrate(&loaded).expect("the shipped scene calibrates");

    let rec = Recorder::to_file(path).expect("can record into the temp dir");
    assert!(rec.is_enabled());
    rec.scene(scene, &scene.obstacles);
    rec.calibration(&calibration);
    rec.event(Level::Info, "phase: to A");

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
    rec.event(Level::Info, "plan: cost 0.412 m, 60000 expansions");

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
            let solids: Vec<Solid> = (0..count)
                .map(|k| {
                    let c = Vector::new(
                        (obstacle.center[0] - 0.5 * obstacle.shape.box_size().unwrap()[0]) as f32,
                        obstacle.center[1] as f32 - 0.05 + voxel * (k % 10) as f32,
                        0.01 + voxel * (k / 10 + known_count / 20) as f32,
                    );
                    Solid::new(Vector::splat(0.5 * voxel), Pose::from_translation(c))
                })
                .collect();
            rec.known(known_count, &solids, &vec![0.7; solids.len()]);
            known_count += solids.len();
            let c = &obstacle.center;
            rec.sensor(&[(grip, Point3::new(c[0] - 0.03, c[1], c[2]))]);
            rec.event(Level::Warn, "obstacle found: 20 voxels; replanning");
        } else {
            rec.sensor(&[]);
        }
    }
    rec.event(Level::Info, "grasp");
    rec.event(Level::Error, "verdict: synthetic run (not a real mission)");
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

    let Some(cli) = cli() else { return };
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
