//! The twin's speed: a whole seed-scene run, headless and recording; the
//! real-time factor (simulated time over wall time) of every shipped scene
//! headless and recording, with the recording's overhead; what a recording
//! costs before it records a frame, against what the Rerun SDK alone costs
//! for a file of as many chunks; and the seed scene with the default
//! planner before and after MPAA* took over from D* Lite; and, with
//! `ARMTWIN_REFERENCE` set to another build's `armtwin` (e.g. one built in
//! a worktree of an earlier commit), the seed scene's real-time factor of
//! that build beside this one's, whole processes alternating.
//!
//!     cargo bench --bench twin
//!     ARMTWIN_REFERENCE=../old/target/release/armtwin cargo bench --bench twin -- zzz

use armtwin::record::Recorder;
use armtwin::report::RunReport;
use armtwin::scene::{self, LoadedScene, PlannerKind};
use armtwin::twin::{self, RunOptions};
use armtwin::vision::{self, Calibration};
use criterion::{Criterion, criterion_group, criterion_main};
use std::path::Path;
use std::time::Instant;

fn setup(name: &str) -> (LoadedScene, Calibration, RunOptions) {
    let loaded = scene::load(Path::new(&format!("scenes/{name}.toml"))).expect("scene loads");
    let calibration = vision::calibrate(&loaded).expect("calibrates");
    let options = RunOptions::from_scene(&loaded);
    (loaded, calibration, options)
}

fn run(s: &(LoadedScene, Calibration, RunOptions), recorder: Recorder) -> RunReport {
    twin::prepare(&s.0, &s.1, &s.2)
        .expect("valid task")
        .run(recorder)
}

/// Real-time factors over a few runs, printed once so the numbers sit
/// next to criterion's timings: headless and recording, alternating, and
/// the recording's overhead as the median of each pair's ratio (a ratio
/// of neighbours holds when the machine's speed drifts).
fn real_time_factors() {
    let dir = tempfile::tempdir().expect("temp dir");
    for name in shipped_scenes() {
        let s = setup(&name);
        if twin::prepare(&s.0, &s.1, &s.2).is_err() {
            // out-of-reach: bad input by design, nothing to run.
            continue;
        }
        let mut factors = [Vec::new(), Vec::new()];
        let mut ratios = Vec::new();
        for round in 0..ROUNDS {
            let mut wall = [0.0; 2];
            for (k, factor) in factors.iter_mut().enumerate() {
                let t = Instant::now();
                let recorder = if k == 0 {
                    Recorder::disabled()
                } else {
                    let file = dir.path().join(format!("{name}-{round}.rrd"));
                    Recorder::to_file(&file).expect("recording file")
                };
                let report = run(&s, recorder);
                wall[k] = t.elapsed().as_secs_f64();
                factor.push(report.sim_time_s / wall[k]);
            }
            ratios.push(wall[1] / wall[0]);
        }
        let (headless, recording) = (median(&mut factors[0]), median(&mut factors[1]));
        println!(
            "real-time factor {name:>10}: headless {headless:6.1}x  recording {recording:6.1}x  \
             ({:.2} of headless)  recording overhead {:.2}x  (medians of {ROUNDS})",
            recording / headless,
            median(&mut ratios)
        );
    }
}

/// What a seed recording costs whatever the run does, beside a headless
/// seed run (rounds alternating, medians): a file opened and closed with
/// nothing in it; the same with the layout and the static scene (what
/// `Recorder::scene` and `Recorder::calibration` log, before the first
/// frame); and, for reference, the SDK alone writing a file of as many
/// chunks as a seed recording has (65: 40 of one row, as the layout's and
/// the static scene's are, and 25 of 493 rows, as the run's entities'
/// are), each of the simplest kind, so that the floor under the overhead
/// is seen to be the SDK's cost per chunk, not armtwin's.
fn recording_floor() {
    let s = setup("seed");
    let dir = tempfile::tempdir().expect("temp dir");
    let file = dir.path().join("floor.rrd");
    let mut times: [Vec<f64>; 4] = Default::default();
    for _ in 0..ROUNDS {
        let t = Instant::now();
        run(&s, Recorder::disabled());
        times[0].push(t.elapsed().as_secs_f64());

        let t = Instant::now();
        Recorder::to_file(&file).expect("recording file").finish();
        times[1].push(t.elapsed().as_secs_f64());

        let t = Instant::now();
        let recorder = Recorder::to_file(&file).expect("recording file");
        recorder.scene(&s.0.scene, &s.0.scene.obstacles);
        recorder.calibration(&s.1);
        recorder.finish();
        times[2].push(t.elapsed().as_secs_f64());

        let t = Instant::now();
        sdk_file_of_65_chunks(&file);
        times[3].push(t.elapsed().as_secs_f64());
    }
    let [headless, empty, fixed, sdk] = times.map(|mut v| median(&mut v));
    let ms = |t: f64| {
        format!(
            "{:.1} ms ({:.2} of a headless seed run)",
            t * 1e3,
            t / headless
        )
    };
    println!("recording floor:   an empty file {}", ms(empty));
    println!("recording floor:   layout and static scene {}", ms(fixed));
    println!(
        "recording floor:   the Rerun SDK alone, a file of 65 one-component chunks {}  \
         (headless seed run {:.1} ms; medians of {ROUNDS})",
        ms(sdk),
        headless * 1e3
    );
}

/// A file of 40 static one-row chunks and 25 temporal ones of 493 rows on
/// two timelines, through the SDK's own calls only.
fn sdk_file_of_65_chunks(path: &Path) {
    let rec = rerun::RecordingStreamBuilder::new("armtwin-bench")
        .save(path)
        .expect("recording file");
    for e in 0..40 {
        let _ = rec.log_static(
            format!("static/{e}"),
            &rerun::Points3D::new([[e as f32, 0.0, 0.0]]),
        );
    }
    let rows = 493;
    for e in 0..25 {
        let times = [
            rerun::TimeColumn::new_sequence("step", 0..rows),
            rerun::TimeColumn::new_duration_secs("sim_time", (0..rows).map(|i| i as f64 / 60.0)),
        ];
        if let Ok(columns) = rerun::Scalars::update_fields()
            .with_scalars((0..rows).map(|i| i as f64))
            .columns_of_unit_batches()
        {
            let _ = rec.send_columns(format!("frames/{e}"), times, columns);
        }
    }
    let _ = rec.flush_blocking();
}

/// The names of the shipped scenes (`scenes/*.toml`), sorted.
fn shipped_scenes() -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir("scenes")
        .expect("scenes/")
        .filter_map(|e| {
            let path = e.ok()?.path();
            (path.extension()? == "toml").then(|| path.file_stem()?.to_str().map(String::from))?
        })
        .collect();
    names.sort();
    names
}

/// Alternating rounds behind each printed real-time factor.
const ROUNDS: usize = 9;

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The seed scene headless with the default planner before and after it
/// changed (D* Lite, then MPAA*), runs alternating.
fn planner_real_time_factors() {
    let s = setup("seed");
    let planners = [PlannerKind::DstarLite, PlannerKind::Mpaa];
    let mut factors = [Vec::new(), Vec::new()];
    for _ in 0..5 {
        for (k, &planner) in planners.iter().enumerate() {
            let options = s.2.clone().with_planner(planner.into());
            let t = Instant::now();
            let report = twin::prepare(&s.0, &s.1, &options)
                .expect("valid task")
                .run(Recorder::disabled());
            factors[k].push(report.sim_time_s / t.elapsed().as_secs_f64());
        }
    }
    for (planner, f) in planners.iter().zip(factors.iter_mut()) {
        f.sort_by(f64::total_cmp);
        println!(
            "real-time factor       seed: headless {:6.1}x with {planner}  (median of 5)",
            f[2]
        );
    }
}

/// Whole-process pairs behind the reference comparison.
const REFERENCE_PAIRS: usize = 15;

/// The seed scene headless, this build's `armtwin` against the one at
/// `ARMTWIN_REFERENCE`, alternating whole processes: each build's median
/// real-time factor (the run's simulated over its own wall time, from
/// `run --json`) and whole-process wall time, and this build's speed-up
/// as the median of the pairs' ratios.
fn reference_build() {
    let Some(reference) = std::env::var_os("ARMTWIN_REFERENCE") else {
        println!("reference build: set ARMTWIN_REFERENCE to another build's armtwin to compare");
        return;
    };
    let ours = env!("CARGO_BIN_EXE_armtwin");
    // A table cache each: a build ignores and replaces the other's files,
    // so one shared folder would have both build their tables every run.
    let (our_cache, ref_cache) = (
        tempfile::tempdir().expect("temp dir"),
        tempfile::tempdir().expect("temp dir"),
    );
    let once = |exe: &std::ffi::OsStr| -> (f64, f64) {
        let cache = if exe == std::ffi::OsStr::new(ours) {
            &our_cache
        } else {
            &ref_cache
        };
        let t = Instant::now();
        let out = std::process::Command::new(exe)
            .args(["run", "scenes/seed.toml", "--no-record", "--json"])
            .env("ARMTWIN_CACHE", cache.path())
            .output()
            .expect("the build runs");
        let wall = t.elapsed().as_secs_f64();
        let r: serde_json::Value = serde_json::from_slice(&out.stdout).expect("a JSON report");
        let rtf = r["sim_time_s"].as_f64().unwrap() / r["wall_time_s"].as_f64().unwrap();
        (rtf, wall)
    };
    // A first run of each: the page cache, and this build's table cache.
    once(ours.as_ref());
    once(&reference);
    let (mut ref_rtf, mut our_rtf, mut ref_wall, mut our_wall, mut speedup) =
        (vec![], vec![], vec![], vec![], vec![]);
    for _ in 0..REFERENCE_PAIRS {
        let (rr, rw) = once(&reference);
        let (or, ow) = once(ours.as_ref());
        ref_rtf.push(rr);
        our_rtf.push(or);
        ref_wall.push(rw);
        our_wall.push(ow);
        speedup.push(rw / ow);
    }
    println!(
        "reference build: seed headless, {REFERENCE_PAIRS} alternating pairs: real-time factor {:.1}x (reference) against {:.1}x (this build); \
         whole process {:.0} ms against {:.0} ms; this build {:.2}x as fast (median of the pairs' ratios)",
        median(&mut ref_rtf),
        median(&mut our_rtf),
        1e3 * median(&mut ref_wall),
        1e3 * median(&mut our_wall),
        median(&mut speedup)
    );
}

fn bench(c: &mut Criterion) {
    reference_build();
    real_time_factors();
    recording_floor();
    planner_real_time_factors();
    let s = setup("seed");
    let dir = tempfile::tempdir().expect("temp dir");
    let file = dir.path().join("bench.rrd");
    let mut group = c.benchmark_group("seed run");
    group.sample_size(10);
    group.bench_function("headless", |b| b.iter(|| run(&s, Recorder::disabled())));
    group.bench_function("recording", |b| {
        b.iter(|| run(&s, Recorder::to_file(&file).expect("recording file")))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
