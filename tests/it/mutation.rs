//! The shipped scenes with their numbers mutated, each case run whole
//! through the binary (`run FILE --no-record`: calibration, planning,
//! physics), with a time bound: a case may succeed (0), fail its task (1) or
//! be rejected as bad input (2, one line on stderr naming the file, nothing
//! on stdout), and nothing else: no panic, no abort, no hang.
//!
//! The cases are seeded: every numeric field of the scene format that the
//! shipped scenes write (with the seed scene's defaults written out, so that
//! those fields are mutated too) is scaled down (x1e-7, x1e-3, x0.5, set to
//! 0 or negated) once and up (x2, x1e3, x1e7) once, in a scene drawn from
//! those that have the field.

use armtwin::rng::Rng;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Seed of the choice of mutations and scenes.
const SEED: u64 = 11;
/// Longest a case may run.
const TIMEOUT: Duration = Duration::from_secs(60);

const DOWN: &[&str] = &["1e-7", "1e-3", "0.5", "0", "neg"];
const UP: &[&str] = &["2", "1e3", "1e7"];

/// The shipped scenes, as text. The seed scene has the fields it leaves at
/// their defaults written out.
fn scenes() -> Vec<(&'static str, String)> {
    let seed = include_str!("../../scenes/seed.toml");
    let full = seed
        .replacen(
            "home_deg = [0.0, 60.0, -100.0]\n",
            "home_deg = [0.0, 60.0, -100.0]\ntool_length = 0.05\nmax_speed_deg_s = 60.0\nmax_accel_deg_s2 = 180.0\n",
            1,
        )
        .replacen(
            "b = { pixel = [514.4, 145.1], table = [0.31, 0.20] }\n",
            "b = { pixel = [514.4, 145.1], table = [0.31, 0.20] }\napproach_height = 0.06\n",
            1,
        )
        .replacen(
            "[planner]\n",
            "[planner]\nmax_expansions = 2000000\nmargin = 0.01\n",
            1,
        )
        .replacen(
            "max_calibration_error_m = 0.001\n",
            "max_calibration_error_m = 0.001\nmax_placement_error_m = 0.005\nmax_steps = 60\n",
            1,
        );
    let photo = include_str!("../../scenes/photo.toml").replace(
        "\"../assets/oblique.png\"",
        &format!(
            "{:?}",
            concat!(env!("CARGO_MANIFEST_DIR"), "/assets/oblique.png")
        ),
    );
    let workcell = include_str!("../../scenes/workcell.toml").replace(
        "\"../assets/meshes/vblock.stl\"",
        &format!(
            "{:?}",
            concat!(env!("CARGO_MANIFEST_DIR"), "/assets/meshes/vblock.stl")
        ),
    );
    vec![
        ("seed", full),
        (
            "seed-empty",
            include_str!("../../scenes/seed-empty.toml").into(),
        ),
        ("wall", include_str!("../../scenes/wall.toml").into()),
        ("gap", include_str!("../../scenes/gap.toml").into()),
        (
            "enclosed",
            include_str!("../../scenes/enclosed.toml").into(),
        ),
        (
            "out-of-reach",
            include_str!("../../scenes/out-of-reach.toml").into(),
        ),
        (
            "rendered",
            include_str!("../../scenes/rendered.toml").into(),
        ),
        ("oblique", include_str!("../../scenes/oblique.toml").into()),
        ("photo", photo),
        ("workcell", workcell),
    ]
}

/// A number in a scene's text: where it is, and the field it belongs to
/// with obstacle and marker indices left out (`obstacles.size[1]`), so that
/// the same field in another box or scene is the same site.
#[derive(Debug, Clone)]
struct Number {
    start: usize,
    end: usize,
    field: String,
}

/// Every number in the values of `text` (not in strings or comments).
fn numbers(text: &str) -> Vec<Number> {
    let mut out = Vec::new();
    let mut section = String::new();
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        let code = line.split('#').next().unwrap_or("");
        let trimmed = code.trim();
        if trimmed.starts_with('[') {
            section = trimmed.trim_matches(|c| c == '[' || c == ']').to_string();
        } else if let Some(eq) = code.find('=')
            && !code.contains('"')
        {
            let key = code[..eq].trim();
            let field = format!("{section}.{key}");
            out.extend(numbers_in(&code[eq + 1..], offset + eq + 1, &field));
        }
        offset += line.len();
    }
    out
}

/// The numbers of one value (`0.1`, `[1, 2]`, `{ table = [1, 2] }`).
fn numbers_in(value: &str, base: usize, field: &str) -> Vec<Number> {
    let bytes = value.as_bytes();
    let mut out = Vec::new();
    // Inline tables name their keys; arrays count their elements.
    let (mut key, mut index) = (String::new(), 0);
    let mut i = 0;
    while i < bytes.len() {
        let c = bytes[i] as char;
        if c.is_ascii_alphabetic() {
            let s = i;
            while i < bytes.len() && (bytes[i] as char).is_ascii_alphanumeric() {
                i += 1;
            }
            key = value[s..i].to_string();
            index = 0;
            continue;
        }
        let number_start = c.is_ascii_digit()
            || (c == '-' && bytes.get(i + 1).is_some_and(|b| b.is_ascii_digit()));
        if number_start {
            let s = i;
            i += 1;
            while i < bytes.len()
                && matches!(bytes[i] as char, '0'..='9' | '.' | 'e' | 'E' | '-' | '+')
            {
                i += 1;
            }
            let inner = if key.is_empty() {
                String::new()
            } else {
                format!(".{key}")
            };
            let array = value[..s].contains('[');
            let suffix = if array {
                format!("[{index}]")
            } else {
                String::new()
            };
            out.push(Number {
                start: base + s,
                end: base + i,
                field: format!("{field}{inner}{suffix}"),
            });
            index += 1;
            continue;
        }
        if c == ']' {
            index = 0;
        }
        i += 1;
    }
    out
}

/// `token` mutated by `how`: a factor, `0` or `neg`. Integers stay
/// integers (rounded, saturated), so that the case tests the value and not
/// only the type.
fn mutate(token: &str, how: &str) -> String {
    let integer = !token.contains(['.', 'e', 'E']);
    let v: f64 = token.parse().expect("a number");
    let r = match how {
        "neg" => -v,
        "0" => 0.0,
        factor => v * factor.parse::<f64>().expect("a factor"),
    };
    if integer {
        format!(
            "{}",
            r.round().clamp(i64::MIN as f64, i64::MAX as f64) as i64
        )
    } else {
        format!("{r:?}")
    }
}

/// One run of the binary on a mutated scene.
struct Case {
    label: String,
    text: String,
}

/// The seeded cases: for every field, one mutation down and one up, each
/// in a scene (and occurrence) drawn from those that have the field.
fn cases() -> Vec<Case> {
    let scenes = scenes();
    let mut sites: Vec<(String, Vec<(usize, Number)>)> = Vec::new();
    for (s, (_, text)) in scenes.iter().enumerate() {
        for n in numbers(text) {
            match sites.iter_mut().find(|(f, _)| *f == n.field) {
                Some((_, at)) => at.push((s, n)),
                None => sites.push((n.field.clone(), vec![(s, n)])),
            }
        }
    }
    let mut rng = Rng::new(SEED);
    let mut pick = |n: usize| (rng.next_u64() % n as u64) as usize;
    let mut out = Vec::new();
    for (field, at) in &sites {
        for group in [DOWN, UP] {
            // Draw again where the mutation changes nothing (0 times 2).
            for _ in 0..20 {
                let how = group[pick(group.len())];
                let (s, n) = &at[pick(at.len())];
                let (name, text) = &scenes[*s];
                let token = &text[n.start..n.end];
                let new = mutate(token, how);
                if new.parse::<f64>() != token.parse::<f64>() {
                    out.push(Case {
                        label: format!("{name}: {field} = {token} -> {new} ({how})"),
                        text: format!("{}{new}{}", &text[..n.start], &text[n.end..]),
                    });
                    break;
                }
            }
        }
    }
    // The failures this test was written for, whatever the draw.
    let seed = &scenes[0].1;
    for (from, to) in [
        ("link_radius = 0.02", "link_radius = 0.0000001"),
        ("voxel = 0.01", "voxel = 0.0000001"),
        (
            "step_deg = [2.0, 2.0, 3.4]",
            "step_deg = [0.001, 0.001, 0.001]",
        ),
    ] {
        out.push(Case {
            label: format!("seed: {from} -> {to}"),
            text: seed.replacen(from, to, 1),
        });
    }
    out
}

/// What went wrong with a case, if anything; and how long it took.
fn run(dir: &Path, i: usize, case: &Case) -> (Option<String>, Duration) {
    let path: PathBuf = dir.join(format!("case-{i}.toml"));
    std::fs::write(&path, &case.text).unwrap();
    let (out, err) = (
        dir.join(format!("case-{i}.out")),
        dir.join(format!("case-{i}.err")),
    );
    let started = Instant::now();
    let mut child = Command::new(env!("CARGO_BIN_EXE_armtwin"))
        .args(["run", path.to_str().unwrap(), "--no-record"])
        .env_remove("ARMTWIN_TRACE")
        .stdin(Stdio::null())
        .stdout(File::create(&out).unwrap())
        .stderr(File::create(&err).unwrap())
        .spawn()
        .expect("the armtwin binary runs");
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if started.elapsed() > TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            return (
                Some(format!("still running after {} s", TIMEOUT.as_secs())),
                started.elapsed(),
            );
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    let took = started.elapsed();
    let stdout = std::fs::read_to_string(&out).unwrap_or_default();
    let stderr = std::fs::read_to_string(&err).unwrap_or_default();
    let last = stderr.trim_end().lines().last().unwrap_or("").to_string();
    let problem = match status.code() {
        _ if stderr.contains("panicked") => Some(format!("panicked: {last}")),
        None => Some(format!("killed by a signal ({status}): {last}")),
        Some(0 | 1) => None,
        Some(2) if stderr.trim_end().lines().count() != 1 => {
            Some(format!("exit 2 with more than one line: {stderr:?}"))
        }
        Some(2) if !stdout.is_empty() => Some(format!("exit 2 with output: {stdout:?}")),
        Some(2) if !stderr.contains(path.to_str().unwrap()) => {
            Some(format!("exit 2 without naming the file: {last}"))
        }
        Some(2) => None,
        Some(code) => Some(format!("exit {code}: {last}")),
    };
    (problem, took)
}

#[test]
fn mutated_scenes_run_whole_without_a_panic_an_abort_or_a_hang() {
    let cases = cases();
    assert!(cases.len() >= 100, "only {} cases", cases.len());
    let dir = tempfile::tempdir().unwrap();
    let next = Mutex::new(0usize);
    let results = Mutex::new(Vec::new());
    let workers = std::thread::available_parallelism().map_or(2, |n| n.get().min(4));
    let started = Instant::now();
    std::thread::scope(|s| {
        for _ in 0..workers {
            s.spawn(|| {
                loop {
                    let i = {
                        let mut n = next.lock().unwrap();
                        *n += 1;
                        *n - 1
                    };
                    let Some(case) = cases.get(i) else { break };
                    let (problem, took) = run(dir.path(), i, case);
                    results.lock().unwrap().push((i, problem, took));
                }
            });
        }
    });
    let mut results = results.into_inner().unwrap();
    results.sort_by_key(|r| std::cmp::Reverse(r.2));
    eprintln!(
        "{} cases in {:.1} s on {workers} workers; slowest:",
        cases.len(),
        started.elapsed().as_secs_f64()
    );
    for (i, _, took) in results.iter().take(5) {
        eprintln!("  {:6.2} s  {}", took.as_secs_f64(), cases[*i].label);
    }
    let failures: Vec<String> = results
        .iter()
        .filter_map(|(i, p, _)| p.as_ref().map(|p| format!("{}: {p}", cases[*i].label)))
        .collect();
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
}

/// The seed scene with its defaults written out is the seed scene, apart
/// from two more expectations (which its run meets).
#[test]
fn the_written_out_defaults_change_nothing() {
    let full = armtwin::scene::parse(&scenes()[0].1, "seed").unwrap();
    let mut seed = armtwin::scene::parse(include_str!("../../scenes/seed.toml"), "seed").unwrap();
    seed.expect.max_placement_error_m = Some(0.005);
    seed.expect.max_steps = Some(60);
    assert_eq!(full, seed);
}

#[test]
fn every_field_is_a_site() {
    let cases = cases();
    for field in [
        "arm.link_radius",
        "arm.step_deg[2]",
        "arm.max_speed_deg_s",
        "sensor.voxel",
        "task.b.pixel[1]",
        "task.approach_height",
        "camera.model.resolution[0]",
        "camera.markers.table[1]",
        "obstacles.size[2]",
        "obstacles.radius",
        "obstacles.height",
        "obstacles.scale",
        "obstacles.rotation_deg[0]",
        "planner.max_expansions",
        "expect.max_placement_error_m",
    ] {
        let n = cases
            .iter()
            .filter(|c| c.label.contains(&format!(": {field} = ")))
            .count();
        assert!(n >= 1, "{field} is never mutated");
    }
}
