//! `sweep --vary FIELD=MIN..MAX`: a scene field drawn anew for every
//! layout, so that a sweep asks how a plan holds up when the sensor, the
//! body or the motors are not what the scene says.
//!
//! A field is named by its dotted path in the scene file (`sensor.dropout`,
//! `body.mass`, `arm.step_deg[2]`) and found, and set, through the scene's
//! serde representation rather than a list of known fields: any numeric
//! field can be varied, and a field added to the scene later is variable
//! without touching this file. After setting, the scene goes through its
//! normal validation, so a drawn value is held to the same range as a
//! value written in the file.
//!
//! Each draw is keyed by the layout's seed and a hash of the field's path
//! ([`Rng::keyed`]), not taken from a generator advanced in run order: a
//! row is reproducible alone (the same layout seed draws the same values
//! in any sweep that varies the field over the same range), and the same
//! with any `--jobs` and any sharding.

use super::round_trip::quantize;
use crate::batch::{BatchError, Setting};
use crate::rng::Rng;
use crate::scene::{self, FieldError, Scene};
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::collections::BTreeMap;
use std::fmt;

/// A drawn value (or a range's end): whole numbers for integer fields, so
/// that `sensor.latency_steps` reads `3` in rows and CSV, not `3.0`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Drawn {
    /// An integer field's value (the scene's integer fields are unsigned).
    Int(u64),
    /// Any other numeric field's value.
    Float(f64),
}

impl Drawn {
    /// As a plain number, for binning and plotting.
    pub fn as_f64(self) -> f64 {
        match self {
            Drawn::Int(v) => v as f64,
            Drawn::Float(v) => v,
        }
    }

    fn to_json(self) -> Value {
        match self {
            Drawn::Int(v) => Value::from(v),
            // Finite by construction (the range's ends are checked).
            Drawn::Float(v) => serde_json::Number::from_f64(v).map_or(Value::Null, Value::Number),
        }
    }
}

impl fmt::Display for Drawn {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // Rust's shortest round-trip spelling, as the CSV's other numbers.
        match self {
            Drawn::Int(v) => write!(f, "{v}"),
            Drawn::Float(v) => write!(f, "{v}"),
        }
    }
}

/// One `--vary FIELD=MIN..MAX`, resolved against the scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Vary {
    /// The field's dotted path (`sensor.dropout`).
    pub field: String,
    /// The range's low end (inclusive).
    pub min: Drawn,
    /// The range's high end: inclusive for integers; floats are drawn
    /// from `[min, max)` (then rounded to 1e-9). `min == max` is a constant.
    pub max: Drawn,
}

impl fmt::Display for Vary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}={}..{}", self.field, self.min, self.max)
    }
}

/// The values drawn for one layout, by field path.
pub type Values = BTreeMap<String, Drawn>;

/// One `FIELD=MIN..MAX` as written: a field path and an ordered range,
/// not yet checked against a scene ([`resolve`] does that).
#[derive(Debug, Clone, PartialEq)]
pub struct VaryRange {
    /// The field's dotted path (`sensor.dropout`).
    pub field: String,
    /// The range's low end.
    pub min: f64,
    /// The range's high end, at least `min`.
    pub max: f64,
}

impl std::str::FromStr for VaryRange {
    type Err = String;

    /// `FIELD=MIN..MAX`, both ends finite and in order.
    fn from_str(spec: &str) -> Result<Self, String> {
        let (field, range) = spec.split_once('=').ok_or_else(|| {
            format!("expected FIELD=MIN..MAX (e.g. sensor.dropout=0..0.5), got {spec:?}")
        })?;
        let field = field.trim();
        if field.is_empty() {
            return Err(format!("{spec:?}: the field is missing"));
        }
        let (lo, hi) = range.split_once("..").ok_or_else(|| {
            format!("{field}: expected a range MIN..MAX (e.g. 0..0.5), got {range:?}")
        })?;
        let number = |s: &str| -> Result<f64, String> {
            s.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("{field}: expected a finite number, got {s:?}"))
        };
        let (min, max) = (number(lo)?, number(hi)?);
        if min > max {
            return Err(format!(
                "{field}: the range {min}..{max} is empty (MIN must be at most MAX)"
            ));
        }
        Ok(Self {
            field: field.to_string(),
            min,
            max,
        })
    }
}

impl fmt::Display for VaryRange {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}={}..{}", self.field, self.min, self.max)
    }
}

/// Parses `FIELD=MIN..MAX` specs as the command line gives them; a bad
/// one is one line naming the setting (bad input).
pub fn parse(specs: &[String]) -> Result<Vec<VaryRange>, BatchError> {
    specs
        .iter()
        .map(|s| s.parse().map_err(|m| BatchError::setting(Setting::Vary, m)))
        .collect()
}

/// Checks the specs against `scene`: each names a numeric field once, with
/// a range whose ends both pass the scene's validation. Every error is one
/// line naming the setting and the field (bad input).
pub fn resolve(specs: &[VaryRange], scene: &Scene) -> Result<Vec<Vary>, BatchError> {
    let base = to_json(scene);
    let mut out: Vec<Vary> = Vec::new();
    for spec in specs {
        let bad = |m: String| BatchError::setting(Setting::Vary, m);
        let (field, lo, hi) = (spec.field.as_str(), spec.min, spec.max);
        if out.iter().any(|v| v.field == field) {
            return Err(bad(format!("{field}: is varied twice")));
        }
        let leaf = lookup(&base, field).map_err(|m| bad(format!("{field}: {m}")))?;
        // A field the scene leaves unset (`sensor.rate_hz`) takes a number
        // as a float: what it cannot take, the check of the ends below
        // names.
        let float = match leaf {
            Value::Number(n) => n.is_f64(),
            Value::Null => true,
            _ => {
                return Err(bad(format!(
                    "{field}: is not a numeric field (it is {})",
                    kind(leaf)
                )));
            }
        };
        let (min, max) = if float {
            (Drawn::Float(lo), Drawn::Float(hi))
        } else {
            let whole = |v: f64| -> Result<u64, BatchError> {
                if v.fract() == 0.0 && (0.0..u64::MAX as f64).contains(&v) {
                    Ok(v as u64)
                } else {
                    Err(bad(format!(
                        "{field}: is a whole-number field, so the range's ends must be whole numbers >= 0, got {v}"
                    )))
                }
            };
            (Drawn::Int(whole(lo)?), Drawn::Int(whole(hi)?))
        };
        let vary = Vary {
            field: field.to_string(),
            min,
            max,
        };
        // The field's valid range is an interval for every numeric field,
        // so both ends passing is the check that the whole range does.
        for end in [min, max] {
            let values = Values::from([(vary.field.clone(), end)]);
            apply(scene, &values).map_err(|e| bad(format!("{vary}: {e}")))?;
        }
        out.push(vary);
    }
    Ok(out)
}

/// The values the layout with seed `layout_seed` draws.
pub fn draw(vary: &[Vary], layout_seed: u64) -> Values {
    vary.iter()
        .map(|v| (v.field.clone(), draw_one(v, layout_seed)))
        .collect()
}

fn draw_one(v: &Vary, layout_seed: u64) -> Drawn {
    let mut rng = Rng::keyed(layout_seed, &[path_key(&v.field)]);
    match (v.min, v.max) {
        (Drawn::Int(lo), Drawn::Int(hi)) => {
            let span = hi - lo;
            // Modulo bias is below 2^-40 for any span a scene field has.
            let offset = if span == u64::MAX {
                rng.next_u64()
            } else {
                rng.next_u64() % (span + 1)
            };
            Drawn::Int(lo + offset)
        }
        (lo, hi) => {
            let (lo, hi) = (lo.as_f64(), hi.as_f64());
            if lo == hi {
                return Drawn::Float(lo);
            }
            // Rounded like every other number in a row, so that JSON gives
            // back exactly the value that ran (see `round_trip::quantize`).
            Drawn::Float(quantize(rng.uniform(lo, hi)).clamp(lo, hi))
        }
    }
}

/// FNV-1a of the path: stable across versions and machines, so a field's
/// draws never depend on what else is varied.
fn path_key(path: &str) -> u64 {
    crate::rng::fnv1a(path.as_bytes())
}

/// `scene` with `values` set at their paths, validated as a scene file is.
pub fn apply(scene: &Scene, values: &Values) -> Result<Scene, FieldError> {
    if values.is_empty() {
        return Ok(scene.clone());
    }
    let mut json = to_json(scene);
    for (path, v) in values {
        let slot = lookup_mut(&mut json, path).map_err(|m| FieldError::new(path, m))?;
        *slot = v.to_json();
    }
    let varied: Scene = serde_json::from_value(json).map_err(|e| {
        // The only way back in to fail is a value the field's type cannot
        // hold (a u32 past 2^32); name the varied fields.
        let fields: Vec<&str> = values.keys().map(String::as_str).collect();
        FieldError::new(fields.join(", "), e.to_string())
    })?;
    scene::validate(&varied)?;
    Ok(varied)
}

fn to_json(scene: &Scene) -> Value {
    // A scene is plain data: serialising it cannot fail.
    serde_json::to_value(scene).expect("a scene serialises")
}

/// The path's segments: `arm.step_deg[2]` is `arm`, `step_deg`, index 2.
fn segments(path: &str) -> Result<Vec<Segment<'_>>, String> {
    let mut out = Vec::new();
    for part in path.split('.') {
        let (name, mut rest) = part.split_at(part.find('[').unwrap_or(part.len()));
        if name.is_empty() {
            return Err("is not a field path (e.g. sensor.dropout or body.size[0])".into());
        }
        out.push(Segment::Key(name));
        while !rest.is_empty() {
            let index = rest
                .strip_prefix('[')
                .and_then(|r| r.split_once(']'))
                .and_then(|(i, r)| i.parse::<usize>().ok().map(|i| (i, r)));
            let Some((i, r)) = index else {
                return Err("is not a field path (e.g. sensor.dropout or body.size[0])".into());
            };
            out.push(Segment::Index(i));
            rest = r;
        }
    }
    Ok(out)
}

enum Segment<'a> {
    Key(&'a str),
    Index(usize),
}

fn lookup<'v>(root: &'v Value, path: &str) -> Result<&'v Value, String> {
    let mut at = root;
    for s in segments(path)? {
        at = match s {
            Segment::Key(k) => at.as_object().and_then(|m| m.get(k)),
            Segment::Index(i) => at.as_array().and_then(|a| a.get(i)),
        }
        .ok_or_else(|| "is not a field of the scene".to_string())?;
    }
    Ok(at)
}

fn lookup_mut<'v>(root: &'v mut Value, path: &str) -> Result<&'v mut Value, String> {
    let mut at = root;
    for s in segments(path)? {
        at = match s {
            Segment::Key(k) => at.as_object_mut().and_then(|m| m.get_mut(k)),
            Segment::Index(i) => at.as_array_mut().and_then(|a| a.get_mut(i)),
        }
        .ok_or_else(|| "is not a field of the scene".to_string())?;
    }
    Ok(at)
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "unset in this scene",
        Value::Bool(_) => "a boolean",
        Value::String(_) => "text",
        Value::Array(_) => "a list: name one element, e.g. body.size[0]",
        Value::Object(_) => "a section",
        Value::Number(_) => "a number",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SEED: &str = include_str!("../../scenes/seed.toml");

    fn scene() -> Scene {
        crate::scene::parse(SEED, "seed").unwrap()
    }

    fn specs(s: &[&str]) -> Vec<VaryRange> {
        s.iter().map(|s| s.parse().unwrap()).collect()
    }

    /// What a sweep does with the command line's specs.
    fn parse_and_resolve(s: &[&str]) -> Result<Vec<Vary>, BatchError> {
        let written: Vec<String> = s.iter().map(|s| s.to_string()).collect();
        resolve(&parse(&written)?, &scene())
    }

    #[test]
    fn draws_are_reproducible_within_range_and_typed() {
        let vary = resolve(
            &specs(&[
                "sensor.dropout=0.1..0.6",
                "sensor.latency_steps=1..3",
                "body.size[2]=0.03..0.05",
            ]),
            &scene(),
        )
        .unwrap();
        let mut latencies = std::collections::BTreeSet::new();
        for seed in 0..200 {
            let a = draw(&vary, seed);
            assert_eq!(a, draw(&vary, seed));
            // A field draws the same whatever else is varied.
            assert_eq!(
                a["sensor.dropout"],
                draw(&vary[..1], seed)["sensor.dropout"]
            );
            let d = a["sensor.dropout"].as_f64();
            assert!((0.1..=0.6).contains(&d), "{d}");
            let Drawn::Int(l) = a["sensor.latency_steps"] else {
                panic!("latency must draw integers: {a:?}")
            };
            latencies.insert(l);
            let varied = apply(&scene(), &a).unwrap();
            assert_eq!(varied.sensor.dropout, d);
            assert_eq!(varied.sensor.latency_steps as u64, l);
            assert_eq!(varied.body.size[2], a["body.size[2]"].as_f64());
        }
        assert_eq!(latencies.into_iter().collect::<Vec<_>>(), [1, 2, 3]);
        assert_ne!(draw(&vary, 0), draw(&vary, 1));
    }

    #[test]
    fn an_unset_field_can_be_varied() {
        let vary = resolve(&specs(&["sensor.rate_hz=0..40"]), &scene()).unwrap();
        let values = draw(&vary, 3);
        let Drawn::Float(rate) = values["sensor.rate_hz"] else {
            panic!("{values:?}");
        };
        assert_eq!(apply(&scene(), &values).unwrap().sensor.rate_hz, Some(rate));
        let e = resolve(&specs(&["sensor.rate_hz=0..2000"]), &scene()).unwrap_err();
        assert!(
            e.to_string()
                .contains("sensor.rate_hz: must be between 0 and 1000"),
            "{e}"
        );
    }

    #[test]
    fn a_constant_range_is_that_value_and_no_vary_changes_nothing() {
        let vary = resolve(&specs(&["planner.margin=0.02..0.02"]), &scene()).unwrap();
        assert_eq!(draw(&vary, 9)["planner.margin"], Drawn::Float(0.02));
        assert_eq!(apply(&scene(), &Values::new()).unwrap(), scene());
    }

    #[test]
    fn bad_specs_name_the_flag_and_field() {
        for (spec, says) in [
            (
                "sensor.dropout=0..2",
                "sensor.dropout: must be between 0 and 1",
            ),
            ("sensor.dropout=0.5..0.1", "is empty"),
            ("sensor.nope=0..1", "sensor.nope: is not a field"),
            ("sensor.model=0..1", "sensor.model: is not a numeric field"),
            ("body.size=0..1", "a list"),
            ("sensor.dropout", "expected FIELD=MIN..MAX"),
            ("sensor.dropout=0.5", "expected a range"),
            ("sensor.dropout=a..1", "expected a finite number"),
            ("sensor.latency_steps=0.5..2", "whole numbers"),
            ("=0..1", "the field is missing"),
        ] {
            let e = parse_and_resolve(&[spec]).unwrap_err().to_string();
            assert!(e.starts_with("vary: "), "{spec}: {e}");
            assert!(e.contains(says), "{spec}: {e}");
            assert_eq!(e.lines().count(), 1, "{spec}: {e}");
        }
        let twice = specs(&["planner.margin=0.01..0.02", "planner.margin=0.01..0.03"]);
        assert!(resolve(&twice, &scene()).is_err());
    }
}
