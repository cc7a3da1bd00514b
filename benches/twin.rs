//! The twin's speed: a whole seed-scene run, headless and recording; the
//! real-time factor (simulated time over wall time) of every shipped scene
//! headless and recording, with the recording's overhead; and the seed
//! scene with the default planner before and after MPAA* took over from
//! D* Lite.
//!
//!     cargo bench --bench twin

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
            let options = RunOptions {
                planner,
                ..s.2.clone()
            };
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

fn bench(c: &mut Criterion) {
    real_time_factors();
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
