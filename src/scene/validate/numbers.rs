//! Checks of one number, point or range, shared by every section: each
//! names the field and says what it must be, in the same words everywhere.

use super::Check;
use crate::scene::error::FieldError;

/// Every coordinate of a position (table, base, obstacles, camera,
/// markers) lies within this distance of the table origin, metres.
pub(super) const WORLD: f64 = 10.0;
/// Pixel coordinates given directly lie within this many pixels of the
/// image origin.
const PIXELS: f64 = 100_000.0;
/// Angles that are not joint limits (base yaw, obstacle yaw), degrees.
pub(super) const TURN: (f64, f64) = (-360.0, 360.0);

/// `v` within `[lo, hi]` (`unit` names them in the message). Below a
/// positive `lo`, a value that is not above zero reads "must be > 0", and
/// below a zero `lo` "must be >= 0": the plainest thing to say.
pub(super) fn within(path: &str, v: f64, (lo, hi): (f64, f64), unit: &str) -> Check {
    finite(path, v)?;
    if lo > 0.0 && v <= 0.0 {
        return positive(path, v);
    }
    if lo == 0.0 && v < 0.0 {
        return non_negative(path, v);
    }
    if (lo..=hi).contains(&v) {
        Ok(())
    } else {
        Err(FieldError::new(
            path,
            format!(
                "must be between {lo} and {hi}{}{unit}, got {v}",
                if unit.is_empty() { "" } else { " " }
            ),
        ))
    }
}

pub(super) fn position2(path: &str, v: [f64; 2]) -> Check {
    v.iter()
        .enumerate()
        .try_for_each(|(i, &x)| within(&format!("{path}[{i}]"), x, (-WORLD, WORLD), "m"))
}

pub(super) fn position3(path: &str, v: [f64; 3]) -> Check {
    v.iter()
        .enumerate()
        .try_for_each(|(i, &x)| within(&format!("{path}[{i}]"), x, (-WORLD, WORLD), "m"))
}

pub(super) fn pixel(path: &str, v: [f64; 2]) -> Check {
    v.iter()
        .enumerate()
        .try_for_each(|(i, &x)| within(&format!("{path}[{i}]"), x, (-PIXELS, PIXELS), "px"))
}

pub(super) fn finite(path: &str, v: f64) -> Check {
    if v.is_finite() {
        Ok(())
    } else {
        Err(FieldError::new(
            path,
            format!("must be a finite number, got {v}"),
        ))
    }
}

pub(super) fn finite2(path: &str, v: [f64; 2]) -> Check {
    v.iter()
        .enumerate()
        .try_for_each(|(i, &x)| finite(&format!("{path}[{i}]"), x))
}

pub(super) fn positive(path: &str, v: f64) -> Check {
    finite(path, v)?;
    if v > 0.0 {
        Ok(())
    } else {
        Err(FieldError::new(path, format!("must be > 0, got {v}")))
    }
}

fn non_negative(path: &str, v: f64) -> Check {
    finite(path, v)?;
    if v >= 0.0 {
        Ok(())
    } else {
        Err(FieldError::new(path, format!("must be >= 0, got {v}")))
    }
}

pub(super) fn ordered(path: &str, v: [f64; 2]) -> Check {
    finite2(path, v)?;
    if v[0] < v[1] {
        Ok(())
    } else {
        Err(FieldError::new(
            path,
            format!("lower bound must be below the upper, got {v:?}"),
        ))
    }
}
