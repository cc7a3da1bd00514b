//! The batch commands end to end, through the real binary: `check` (exit
//! codes, table, JUnit), `gen` (reproducible, clear of the base, A, B and
//! each other), and `sweep` sharded and merged against the unsharded sweep.

use crate::util::{batch_command, run, without_timing};
use std::path::{Path, PathBuf};

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// `armtwin check DIR --no-record --junit DIR/junit.xml`: exit code,
/// stdout, stderr and the JUnit file's path.
fn check_dir(dir: &Path) -> (i32, String, String, PathBuf) {
    let junit = dir.join("junit.xml");
    let (code, out, err) = run(batch_command()
        .arg("check")
        .arg(dir)
        .arg("--no-record")
        .arg("--junit")
        .arg(&junit));
    (code, out, err, junit)
}

/// The seed scene with `edit` applied to its text, written into `dir`.
fn seed_variant(dir: &Path, file: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let text = std::fs::read_to_string(repo("scenes/seed.toml")).unwrap();
    let edited = edit(text.clone());
    assert_ne!(edited, text, "the edit must change the scene");
    let path = dir.join(file);
    std::fs::write(&path, edited).unwrap();
    path
}

fn testcases(xml: &str) -> Vec<(String, Option<String>, Option<String>)> {
    let doc = roxmltree::Document::parse(xml).expect("the JUnit file is well-formed XML");
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "testsuites");
    root.descendants()
        .filter(|n| n.has_tag_name("testcase"))
        .map(|case| {
            let child = |tag: &str| {
                case.children()
                    .find(|c| c.has_tag_name(tag))
                    .and_then(|c| c.attribute("message"))
                    .map(str::to_string)
            };
            (
                case.attribute("name").unwrap_or_default().to_string(),
                child("failure"),
                child("error"),
            )
        })
        .collect()
}

#[test]
fn check_passes_shipped_scenes_with_junit_and_recordings() {
    let tmp = tempfile::tempdir().unwrap();
    let junit = tmp.path().join("reports/junit.xml");
    let (code, out, err) = run(batch_command()
        .args([
            "check",
            "scenes/seed.toml",
            "scenes/rendered.toml",
            "--jobs",
            "2",
        ])
        .arg("--junit")
        .arg(&junit)
        .arg("--record-dir")
        .arg(tmp.path().join("rec")));
    assert_eq!(code, 0, "stdout:\n{out}\nstderr:\n{err}");
    assert!(
        out.contains("2 scenes: 2 passed, 0 failed, 0 bad input"),
        "{out}"
    );
    let cases = testcases(&std::fs::read_to_string(&junit).unwrap());
    let names: Vec<&str> = cases.iter().map(|c| c.0.as_str()).collect();
    assert_eq!(names, ["seed", "rendered"]);
    assert!(cases.iter().all(|c| c.1.is_none() && c.2.is_none()));
    for name in names {
        let rrd = tmp.path().join(format!("rec/{name}.rrd"));
        assert!(
            std::fs::metadata(&rrd).is_ok_and(|m| m.len() > 0),
            "{rrd:?}"
        );
    }
}

#[test]
fn check_passes_every_shipped_scene() {
    let tmp = tempfile::tempdir().unwrap();
    let junit = tmp.path().join("junit.xml");
    let (code, out, err) = run(batch_command()
        .args(["check", "--no-record", "--junit"])
        .arg(&junit));
    assert_eq!(code, 0, "stdout:\n{out}\nstderr:\n{err}");
    let scenes = std::fs::read_dir(repo("scenes"))
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .is_ok_and(|e| e.path().extension().is_some_and(|x| x == "toml"))
        })
        .count();
    let cases = testcases(&std::fs::read_to_string(&junit).unwrap());
    assert_eq!(cases.len(), scenes, "one test case per scene");
    assert!(cases.iter().all(|c| c.1.is_none() && c.2.is_none()));
}

#[test]
fn check_fails_on_a_violated_expectation_and_names_it() {
    let tmp = tempfile::tempdir().unwrap();
    seed_variant(tmp.path(), "tight.toml", |t| {
        t.replace("name = \"seed\"", "name = \"seed-tight\"")
            .replace("[expect]\n", "[expect]\nmax_steps = 1\n")
    });
    let (code, out, err, junit) = check_dir(tmp.path());
    assert_eq!(code, 1, "stdout:\n{out}\nstderr:\n{err}");
    let row = out
        .lines()
        .find(|l| l.starts_with("seed-tight "))
        .unwrap_or_else(|| panic!("no row for the scene:\n{out}"));
    assert!(row.contains("FAIL") && row.contains("steps: "), "{row}");
    assert!(
        err.contains("tight.toml: expectation failed: steps: ") && err.contains(" > 1"),
        "{err}"
    );
    let cases = testcases(&std::fs::read_to_string(&junit).unwrap());
    assert_eq!(cases.len(), 1);
    assert_eq!(cases[0].0, "seed-tight");
    let failure = cases[0].1.as_deref().expect("a <failure> element");
    assert!(
        failure.starts_with("steps: ") && failure.ends_with(" > 1"),
        "{failure}"
    );
}

#[test]
fn check_reports_bad_input_and_expected_rejections() {
    // The base moved far from the table: A is out of reach, which `run`
    // rejects as bad input naming task.a.
    let far = |t: String| t.replace("base = [0.19, 0.50, 0.0]", "base = [0.19, 2.50, 0.0]");
    let tmp = tempfile::tempdir().unwrap();
    seed_variant(tmp.path(), "a-expected.toml", |t| {
        far(t)
            .replace("name = \"seed\"", "name = \"a-expected\"")
            .replace("[expect]\n", "[expect]\nerror = \"task.a\"\n")
    });
    seed_variant(tmp.path(), "b-wrong-field.toml", |t| {
        far(t)
            .replace("name = \"seed\"", "name = \"b-wrong-field\"")
            .replace("[expect]\n", "[expect]\nerror = \"task.b\"\n")
    });
    seed_variant(tmp.path(), "c-unexpected.toml", |t| {
        far(t).replace("name = \"seed\"", "name = \"c-unexpected\"")
    });
    std::fs::write(tmp.path().join("d-broken.toml"), "name = [").unwrap();
    let (code, out, err, junit) = check_dir(tmp.path());
    // Bad input outranks failures; every scene still has its row.
    assert_eq!(code, 2, "stdout:\n{out}\nstderr:\n{err}");
    let verdict = |name: &str| {
        out.lines()
            .find(|l| l.starts_with(&format!("{name} ")))
            .unwrap_or_else(|| panic!("no row for {name}:\n{out}"))
            .to_string()
    };
    assert!(verdict("a-expected").contains("pass"), "{out}");
    assert!(verdict("b-wrong-field").contains("FAIL"), "{out}");
    assert!(verdict("c-unexpected").contains("BAD INPUT"), "{out}");
    assert!(verdict("d-broken").contains("BAD INPUT"), "{out}");
    assert!(err.contains("c-unexpected.toml: task.a: "), "{err}");
    assert!(err.contains("d-broken.toml: "), "{err}");
    let cases = testcases(&std::fs::read_to_string(&junit).unwrap());
    let kinds: Vec<(&str, bool, bool)> = cases
        .iter()
        .map(|(n, f, e)| (n.as_str(), f.is_some(), e.is_some()))
        .collect();
    assert_eq!(
        kinds,
        [
            ("a-expected", false, false),
            ("b-wrong-field", true, false),
            ("c-unexpected", false, true),
            ("d-broken", false, true),
        ]
    );
}

/// A box seen from above.
struct Rect {
    c: [f64; 2],
    h: [f64; 2],
    yaw: f64,
}

impl Rect {
    fn corners(&self) -> Vec<[f64; 2]> {
        let (s, c) = self.yaw.sin_cos();
        [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)]
            .iter()
            .map(|(sx, sy)| {
                let (x, y) = (sx * self.h[0], sy * self.h[1]);
                [self.c[0] + c * x - s * y, self.c[1] + s * x + c * y]
            })
            .collect()
    }

    /// Points along the outline, for the overlap test.
    fn outline(&self) -> Vec<[f64; 2]> {
        let k = self.corners();
        (0..4)
            .flat_map(|i| {
                let (a, b) = (k[i], k[(i + 1) % 4]);
                (0..100).map(move |j| {
                    let t = j as f64 / 100.0;
                    [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
                })
            })
            .collect()
    }

    fn to_point(&self, p: [f64; 2]) -> f64 {
        let (s, c) = self.yaw.sin_cos();
        let d = [p[0] - self.c[0], p[1] - self.c[1]];
        let l = [c * d[0] + s * d[1], -s * d[0] + c * d[1]];
        let q = [
            (l[0].abs() - self.h[0]).max(0.0),
            (l[1].abs() - self.h[1]).max(0.0),
        ];
        q[0].hypot(q[1])
    }

    fn to_rect(&self, o: &Rect) -> f64 {
        // Disjoint convex shapes: the closest pair has a corner in it; an
        // overlap puts some outline point inside the other.
        let overlap = self.outline().iter().any(|&p| o.to_point(p) == 0.0)
            || o.outline().iter().any(|&p| self.to_point(p) == 0.0);
        if overlap {
            return 0.0;
        }
        let a = self.corners().into_iter().map(|p| o.to_point(p));
        let b = o.corners().into_iter().map(|p| self.to_point(p));
        a.chain(b).fold(f64::INFINITY, f64::min)
    }
}

fn generate(args: &[&str]) -> (i32, String, String) {
    run(batch_command().arg("gen").args(args))
}

#[test]
fn gen_is_reproducible_and_keeps_its_clearances() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("layout.toml");
    let (code, stdout, err) = generate(&["--obstacles", "5", "--seed", "42"]);
    assert_eq!(code, 0, "{err}");
    let (_, again, _) = generate(&["--obstacles", "5", "--seed", "42"]);
    assert_eq!(stdout, again, "same seed, same layout");
    let (_, other, _) = generate(&["--obstacles", "5", "--seed", "43"]);
    assert_ne!(stdout, other, "another seed, another layout");
    let (code, _, err) = generate(&[
        "--obstacles",
        "5",
        "--seed",
        "42",
        "--out",
        file.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), stdout);

    // The seed scene: table x -0.05..0.45, y -0.05..0.60; base (0.19, 0.50),
    // link radius 0.02, reach 0.35 + 0.35; A (0.08, 0.07), B (0.31, 0.20),
    // body 0.04 square.
    let clearance = 0.05;
    let body = |c| Rect {
        c,
        h: [0.02, 0.02],
        yaw: 0.0,
    };
    let (a, b) = (body([0.08, 0.07]), body([0.31, 0.20]));
    let base = [0.19, 0.50];
    for seed in 0..8 {
        let (code, text, err) = generate(&[
            "--obstacles",
            "6",
            "--seed",
            &seed.to_string(),
            "--size",
            "0.02..0.08",
            "--clearance",
            "0.05",
        ]);
        assert_eq!(code, 0, "{err}");
        let layout = armtwin::scene::parse_layout(&text).expect("gen writes the layout format");
        assert_eq!(layout.obstacles.len(), 6);
        let rects: Vec<Rect> = layout
            .obstacles
            .iter()
            .map(|o| {
                let size = o.shape.box_size().unwrap();
                for v in size {
                    assert!((0.02..=0.08).contains(&v), "size {size:?}");
                }
                assert!(
                    (o.center[2] - 0.5 * size[2]).abs() < 1e-12,
                    "stands on the table"
                );
                Rect {
                    c: [o.center[0], o.center[1]],
                    h: [0.5 * size[0], 0.5 * size[1]],
                    yaw: o.yaw_deg.to_radians(),
                }
            })
            .collect();
        let eps = 1e-9;
        for (i, r) in rects.iter().enumerate() {
            for p in r.corners() {
                assert!((-0.05..=0.45).contains(&p[0]) && (-0.05..=0.60).contains(&p[1]));
                assert!((p[0] - base[0]).hypot(p[1] - base[1]) <= 0.70 + eps);
            }
            assert!(
                r.to_point(base) >= 0.02 + clearance - eps,
                "seed {seed}: column"
            );
            assert!(r.to_rect(&a) >= clearance - eps, "seed {seed}: A");
            assert!(r.to_rect(&b) >= clearance - eps, "seed {seed}: B");
            for o in &rects[..i] {
                assert!(r.to_rect(o) >= clearance - eps, "seed {seed}: boxes");
            }
        }
    }
}

#[test]
fn gen_rejects_bad_flags_naming_them() {
    for (args, flag) in [
        (vec!["--obstacles", "2", "--size", "0.1..0.05"], "--size"),
        (vec!["--obstacles", "2", "--size", "big"], "--size"),
        (
            vec!["--obstacles", "2", "--clearance", "-0.1"],
            "--clearance",
        ),
        (vec!["--obstacles", "500", "--size", "0.1"], "--obstacles"),
        (
            vec!["--obstacles", "2", "--scene", "no/such.toml"],
            "no/such.toml",
        ),
    ] {
        let (code, out, err) = generate(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(out.is_empty(), "{args:?} printed {out}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(flag), "{args:?}: {err}");
    }
}

#[test]
fn sharded_sweep_merges_into_the_unsharded_sweep() {
    let tmp = tempfile::tempdir().unwrap();
    let p = |name: &str| tmp.path().join(name);
    let sweep = |extra: &[&str], out: &Path| {
        let mut cmd = batch_command();
        cmd.args([
            "sweep",
            "scenes/seed.toml",
            "--layouts",
            "4",
            "--seed",
            "10",
            "--planner",
            "astar",
            "--planner",
            "seed",
        ])
        .args(extra)
        .arg("--out")
        .arg(out);
        cmd
    };
    let (code, out, err) = run(&mut sweep(
        &["--csv", p("full.csv").to_str().unwrap()],
        &p("full.json"),
    ));
    assert_eq!(code, 0, "stdout:\n{out}\nstderr:\n{err}");
    assert!(out.contains("astar") && out.contains("success"), "{out}");
    let (code, _, err) = run(&mut sweep(&["--shard", "1/2"], &p("s1.json")));
    assert_eq!(code, 0, "{err}");
    // Shard 2 from a Slurm array numbered from 1.
    let (code, _, err) = run(sweep(&[], &p("s2.json"))
        .env("SLURM_ARRAY_TASK_ID", "2")
        .env("SLURM_ARRAY_TASK_MIN", "1")
        .env("SLURM_ARRAY_TASK_COUNT", "2"));
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("shard 2/2 (from SLURM_ARRAY_TASK_ID)"),
        "{err}"
    );

    let (code, _, err) = run(batch_command()
        .arg("merge")
        .arg(p("s2.json"))
        .arg(p("s1.json"))
        .arg("--out")
        .arg(p("merged.json")));
    assert_eq!(code, 0, "{err}");
    let (full, merged) = (
        without_timing(&p("full.json")),
        without_timing(&p("merged.json")),
    );
    assert_eq!(full, merged, "merge must equal the unsharded sweep");

    // The statistics are there, per planner, over the same layouts.
    let stats = full["stats"].as_array().unwrap();
    let planners: Vec<&str> = stats
        .iter()
        .map(|s| s["planner"].as_str().unwrap())
        .collect();
    assert_eq!(planners, ["astar", "seed"]);
    for s in stats {
        assert_eq!(s["runs"], 4);
        assert_eq!(s["collisions"], 0, "{s}");
        for q in ["steps", "replans", "expansions"] {
            let d = &s[q];
            assert!(d["p50"].as_u64() <= d["p95"].as_u64(), "{q}: {d}");
            assert!(d["p95"].as_u64() <= d["max"].as_u64(), "{q}: {d}");
        }
    }
    let csv = std::fs::read_to_string(p("full.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 4 * 2);
    assert!(csv.starts_with("layout,layout_seed,planner,"));
    // Each row's distinct states and its largest plan (after the quoted
    // error text, before the moving obstacles' five columns) are part of
    // its expansions; none for a run that never planned, which names no
    // motion.
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert_eq!(
        header[header.len() - 8..],
        [
            "expanded_states",
            "max_plan_expansions",
            "max_plan_motion",
            "struck",
            "holds",
            "min_separation_m",
            "under_margin_s",
            "retreats"
        ]
    );
    let all = header.iter().position(|h| *h == "expansions").unwrap();
    for line in csv.lines().skip(1) {
        let a: u64 = line.split(',').nth(all).unwrap().parse().unwrap();
        let last: Vec<&str> = line.rsplit(',').take(8).collect();
        // Nothing moves in these layouts: no separation, no hold, no
        // retreat.
        assert_eq!(last[..5], ["0", "", "", "0", "0"], "{line}");
        let (motion, largest, d) = (last[5], last[6].parse::<u64>().unwrap(), last[7]);
        let d: u64 = d.parse().unwrap();
        assert!(d <= a && (d > 0) == (a > 0), "{line}");
        assert!(largest <= a && (largest > 0) == (a > 0), "{line}");
        assert_eq!(motion.is_empty(), a == 0, "{line}");
    }

    // Shards of different sweeps, or an incomplete set, do not merge.
    let (code, _, err) = run(batch_command().arg("merge").arg(p("s1.json")));
    assert_eq!(code, 2);
    assert!(err.contains("missing shard 2/2"), "{err}");
    let (code, _, err) = run(batch_command()
        .arg("merge")
        .arg(p("s1.json"))
        .arg(p("s1.json")));
    assert_eq!(code, 2);
    assert!(err.contains("the shards overlap"), "{err}");
    let mut other: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(p("s1.json")).unwrap()).unwrap();
    other["sweep"]["seed"] = 11.into();
    std::fs::write(p("other.json"), other.to_string()).unwrap();
    let (code, _, err) = run(batch_command()
        .arg("merge")
        .arg(p("other.json"))
        .arg(p("s2.json")));
    assert_eq!(code, 2);
    assert!(err.contains("sweep.seed"), "{err}");
}

/// The `.rrd` files in `dir`, by name.
fn recordings_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map(|entries| {
            entries
                .filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n.ends_with(".rrd"))
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    names
}

/// After a sweep of thousands, the failures are what users replay: only
/// they are recorded, named after the layout and the planner.
#[test]
fn sweep_records_only_its_failures() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("failures");
    // Of the two-box layouts from seed 10144, the second (seed 10145:
    // every goal state at B is within the margin of a box, as the object
    // sensor finds too) leaves no path; the first is placed.
    let (code, _, stderr) = run(batch_command().args([
        "sweep",
        "scenes/seed.toml",
        "--layouts",
        "2",
        "--seed",
        "10144",
        "--obstacles",
        "2",
        "--near-path",
        "0.08",
        "--clearance",
        "0.02",
        "--size",
        "0.04..0.12",
        "--planner",
        "astar,mpaa",
        "--record-failures",
        out.to_str().unwrap(),
    ]));
    assert_eq!(code, 0, "{stderr}");
    assert_eq!(
        recordings_in(&out),
        vec!["seed-1-astar.rrd", "seed-1-mpaa.rrd"],
        "{stderr}"
    );
    assert!(stderr.contains("recorded"), "{stderr}");
    assert!(!stderr.contains("differs"), "{stderr}");
}

/// `check --record-failures` keeps the scenes that did not place the body
/// or failed, and records nothing else (not even into `runs/`).
#[test]
fn check_records_only_what_did_not_place_or_failed() {
    let dir = tempfile::tempdir().unwrap();
    let scenes = dir.path().join("scenes");
    std::fs::create_dir(&scenes).unwrap();
    for name in ["seed", "enclosed"] {
        std::fs::copy(
            repo(&format!("scenes/{name}.toml")),
            scenes.join(format!("{name}.toml")),
        )
        .unwrap();
    }
    let out = dir.path().join("failures");
    let (code, _, stderr) = run(batch_command().current_dir(dir.path()).args([
        "check",
        "scenes",
        "--record-failures",
        "failures",
    ]));
    assert_eq!(code, 0, "{stderr}");
    assert_eq!(recordings_in(&out), vec!["enclosed-mpaa.rrd"], "{stderr}");
    assert!(!dir.path().join("runs").exists(), "{stderr}");
}
