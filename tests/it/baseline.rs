//! `check --save-baseline` and `check --baseline` through the real binary:
//! a saved baseline passes; an edited one (a count, an outcome, a
//! tolerance) fails the scene naming the field and both values, in the
//! table, on stderr and in JUnit; improvements and new scenes pass and are
//! reported; a bad baseline or save path is exit 2 with one line.

use armtwin::batch::baseline::Baseline;
use armtwin::report::RunOutcome;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Three quick scenes: one placed, one unreachable by design, one
/// rejected by design (no numbers).
const SCENES: [&str; 3] = [
    "scenes/seed.toml",
    "scenes/enclosed.toml",
    "scenes/out-of-reach.toml",
];

struct Run {
    code: i32,
    out: String,
    err: String,
}

fn check(extra: &[&str]) -> Run {
    let out = Command::new(env!("CARGO_BIN_EXE_armtwin"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .arg("check")
        .args(SCENES)
        .args(["--no-record", "--jobs=2"])
        .args(extra)
        .output()
        .expect("the armtwin binary runs");
    Run {
        code: out.status.code().expect("exited"),
        out: String::from_utf8_lossy(&out.stdout).into_owned(),
        err: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A fresh baseline of [`SCENES`] in `dir`, read back.
fn saved(dir: &Path) -> (PathBuf, Baseline) {
    let path = dir.join("baseline.toml");
    let run = check(&["--save-baseline", s(&path)]);
    assert_eq!(run.code, 0, "{}", run.err);
    assert!(
        run.err.contains(&format!("baseline: {}", path.display())),
        "{}",
        run.err
    );
    let baseline = Baseline::read(&path).unwrap();
    (path, baseline)
}

fn write(path: &Path, baseline: &Baseline) {
    std::fs::write(path, baseline.to_toml()).unwrap();
}

fn scene<'a>(b: &'a mut Baseline, name: &str) -> &'a mut armtwin::batch::baseline::SceneNumbers {
    b.scenes.iter_mut().find(|s| s.name == name).unwrap()
}

#[test]
fn a_saved_baseline_holds_every_scene_and_passes() {
    let dir = tempfile::tempdir().unwrap();
    let (path, baseline) = saved(dir.path());
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("[tolerance]"), "{text}");
    assert!(text.contains("steps = 0"), "{text}");
    assert!(text.contains("placement_error_m = 0.0005"), "{text}");
    let names: Vec<&str> = baseline.scenes.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["seed", "enclosed", "out-of-reach"]);
    assert_eq!(baseline.scenes[0].outcome, RunOutcome::Placed);
    assert!(baseline.scenes[0].placement_error_m.is_some());
    assert_eq!(baseline.scenes[1].outcome, RunOutcome::Unreachable);
    assert_eq!(baseline.scenes[2].outcome, RunOutcome::Rejected);
    assert_eq!(baseline.scenes[2].steps, None);

    let junit = dir.path().join("junit.xml");
    let run = check(&["--baseline", s(&path), "--junit", s(&junit)]);
    assert_eq!(run.code, 0, "{}{}", run.out, run.err);
    assert!(
        run.out.contains(&format!(
            "baseline {}: 0 regressed, 0 improved, 0 new, 0 not run",
            path.display()
        )),
        "{}",
        run.out
    );
    let xml = std::fs::read_to_string(&junit).unwrap();
    assert!(xml.contains("failures=\"0\""), "{xml}");
}

#[test]
fn a_count_or_an_outcome_that_changed_fails_the_scene_naming_field_and_values() {
    let dir = tempfile::tempdir().unwrap();
    let (path, mut baseline) = saved(dir.path());
    let seed = scene(&mut baseline, "seed");
    let now = seed.expansions.unwrap();
    seed.expansions = Some(now - 1);
    scene(&mut baseline, "enclosed").outcome = RunOutcome::Placed;
    write(&path, &baseline);

    let junit = dir.path().join("junit.xml");
    let run = check(&["--baseline", s(&path), "--junit", s(&junit)]);
    assert_eq!(
        run.code, 1,
        "a regression is a failed expectation: {}",
        run.err
    );
    let expansions = format!("expansions: was {}, now {now} (tolerance 0)", now - 1);
    let outcome = "outcome: was placed, now unreachable";
    for (name, change) in [("seed", expansions.as_str()), ("enclosed", outcome)] {
        assert!(
            run.err
                .lines()
                .any(|l| l.contains(&format!("{name}.toml: {name}: regressed"))
                    && l.contains(change)),
            "{name}: {}",
            run.err
        );
        assert!(
            run.out.contains(&format!("{name}: regressed: {change}")),
            "{}",
            run.out
        );
        let row = run
            .out
            .lines()
            .find(|l| l.starts_with(&format!("{name} ")))
            .unwrap();
        assert!(row.contains("FAIL") && row.contains(change), "{row}");
    }
    assert!(run.out.contains("2 regressed"), "{}", run.out);
    assert!(
        run.out.contains("3 scenes: 1 passed, 2 failed"),
        "{}",
        run.out
    );

    let xml = std::fs::read_to_string(&junit).unwrap();
    let doc = roxmltree::Document::parse(&xml).unwrap();
    let failure = |name: &str| {
        doc.descendants()
            .find(|n| n.has_tag_name("testcase") && n.attribute("name") == Some(name))
            .and_then(|c| c.children().find(|n| n.has_tag_name("failure")))
            .and_then(|f| f.attribute("message"))
            .map(str::to_string)
    };
    assert_eq!(failure("seed").unwrap(), format!("baseline: {expansions}"));
    assert_eq!(failure("enclosed").unwrap(), format!("baseline: {outcome}"));
    assert_eq!(failure("out-of-reach"), None);
}

#[test]
fn the_files_tolerances_decide() {
    let dir = tempfile::tempdir().unwrap();
    let (path, mut baseline) = saved(dir.path());
    let seed = scene(&mut baseline, "seed");
    let expansions = seed.expansions.unwrap();
    let placement = seed.placement_error_m.unwrap();
    // Within tolerance: 5 expansions fewer with a tolerance of 10; a
    // placement error of 0 against now's, under the default 0.5 mm.
    assert!(
        (0.0001..0.0005).contains(&placement),
        "the test needs seed's placement error between 0.1 and 0.5 mm, got {placement}"
    );
    seed.expansions = Some(expansions - 5);
    seed.placement_error_m = Some(0.0);
    baseline.tolerance.expansions = 10;
    write(&path, &baseline);
    let run = check(&["--baseline", s(&path)]);
    assert_eq!(run.code, 0, "{}{}", run.out, run.err);
    assert!(run.out.contains("0 regressed, 0 improved"), "{}", run.out);

    // The same move against a tighter tolerance is a regression.
    baseline.tolerance.placement_error_m = 0.0001;
    write(&path, &baseline);
    let run = check(&["--baseline", s(&path)]);
    assert_eq!(run.code, 1, "{}", run.out);
    assert!(
        run.out.contains(&format!(
            "seed: regressed: placement_error_m: was 0, now {placement} (tolerance 0.0001)"
        )),
        "{}",
        run.out
    );
}

#[test]
fn improvements_and_new_scenes_pass_and_are_reported() {
    let dir = tempfile::tempdir().unwrap();
    let (path, mut baseline) = saved(dir.path());
    let seed = scene(&mut baseline, "seed");
    let steps = seed.steps.unwrap();
    seed.steps = Some(steps + 3);
    baseline.scenes.retain(|s| s.name != "enclosed");
    let mut gone = baseline.scenes[0].clone();
    gone.name = "gone".into();
    gone.file = "scenes/gone.toml".into();
    baseline.scenes.push(gone);
    write(&path, &baseline);

    let junit = dir.path().join("junit.xml");
    let run = check(&["--baseline", s(&path), "--junit", s(&junit)]);
    assert_eq!(run.code, 0, "{}{}", run.out, run.err);
    let improved = format!("steps: was {}, now {steps} (tolerance 0)", steps + 3);
    assert!(
        run.out.contains(&format!("seed: improved: {improved}")),
        "{}",
        run.out
    );
    assert!(
        run.out.contains("enclosed: new: not in the baseline"),
        "{}",
        run.out
    );
    assert!(
        run.out
            .contains("gone: not run: in the baseline, not in this run (not a failure)"),
        "{}",
        run.out
    );
    assert!(
        run.out
            .contains("0 regressed, 1 improved, 1 new, 1 not run"),
        "{}",
        run.out
    );

    let xml = std::fs::read_to_string(&junit).unwrap();
    let doc = roxmltree::Document::parse(&xml).unwrap();
    let case = |name: &str| {
        doc.descendants()
            .find(|n| n.has_tag_name("testcase") && n.attribute("name") == Some(name))
            .unwrap_or_else(|| panic!("no test case {name}: {xml}"))
    };
    let system_out = |name: &str| {
        case(name)
            .children()
            .find(|n| n.has_tag_name("system-out"))
            .and_then(|n| n.text())
            .unwrap_or_default()
            .to_string()
    };
    assert!(
        system_out("seed").contains(&format!("baseline: improved: {improved}")),
        "{xml}"
    );
    assert!(system_out("enclosed").contains("baseline: new"), "{xml}");
    let skipped = case("gone").children().find(|n| n.has_tag_name("skipped"));
    assert!(skipped.is_some(), "{xml}");
    assert!(xml.contains("failures=\"0\""), "{xml}");
}

#[test]
fn a_bad_baseline_or_save_path_is_one_line_and_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.toml");
    let head = "armtwin_version = \"0.1.0\"\n";
    let cases: [(&str, &str); 8] = [
        ("", "armtwin_version"),
        ("x = [", "invalid TOML"),
        ("[tolerance]\nsteps = -1\n", "tolerance.steps"),
        (
            "[tolerance]\nplacement_error_m = -0.001\n",
            "tolerance.placement_error_m",
        ),
        ("[tolerance]\nstep = 1\n", "unknown field `step`"),
        (
            "[[scenes]]\nname = \"seed\"\noutcome = \"plced\"\n",
            "scenes[0].outcome",
        ),
        (
            "[[scenes]]\nname = \"seed\"\noutcome = \"placed\"\nsteps = \"3\"\n",
            "scenes[0].steps",
        ),
        (
            "[[scenes]]\nname = \"a\"\noutcome = \"placed\"\n[[scenes]]\nname = \"a\"\noutcome = \"placed\"\n",
            "scenes[1].name",
        ),
    ];
    for (body, field) in cases {
        let text = if body.is_empty() {
            String::new()
        } else {
            format!("{head}{body}")
        };
        std::fs::write(&path, &text).unwrap();
        let run = check(&["--baseline", s(&path)]);
        assert_eq!(run.code, 2, "{text}: {}", run.err);
        let lines: Vec<&str> = run.err.lines().collect();
        assert_eq!(lines.len(), 1, "{text}: {}", run.err);
        assert!(
            lines[0].starts_with(&format!("armtwin: {}: ", path.display()))
                && lines[0].contains(field),
            "{text}: {}",
            lines[0]
        );
        assert!(run.out.is_empty(), "nothing runs: {}", run.out);
    }
    let missing = dir.path().join("missing.toml");
    let run = check(&["--baseline", s(&missing)]);
    assert_eq!(run.code, 2);
    assert!(
        run.err
            .starts_with(&format!("armtwin: {}: cannot read", missing.display())),
        "{}",
        run.err
    );

    let blocker = dir.path().join("file");
    std::fs::write(&blocker, "not a folder").unwrap();
    let save = blocker.join("baseline.toml");
    let run = check(&["--save-baseline", s(&save)]);
    assert_eq!(run.code, 2, "{}", run.err);
    let lines: Vec<&str> = run
        .err
        .lines()
        .filter(|l| l.starts_with("armtwin:"))
        .collect();
    assert_eq!(lines.len(), 1, "{}", run.err);
    assert!(lines[0].contains(s(&save)), "{}", run.err);
    assert!(!save.exists());
}
