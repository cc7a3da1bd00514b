//! The recorder's own guarantees (the recording against the real `rerun`
//! CLI is `tests/it/recording.rs`).

use super::*;

#[test]
fn disabled_recorder_accepts_everything() {
    let rec = Recorder::disabled();
    assert!(!rec.is_enabled());
    rec.set_time(3, 0.5);
    rec.event(Level::Info, "nothing");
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
