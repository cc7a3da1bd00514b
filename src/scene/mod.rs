//! Scene files: the TOML format, its validation, and errors that name the
//! file and the field.
//!
//! A scene describes one set-up: table, arm, camera and calibration
//! markers, the task (A and B), the carried body, the hidden obstacles, the
//! sensor, the planner and what a run must achieve. See docs/scenes.md for
//! the format; [`Scene`] and the types of its fields document every field.

mod error;
pub mod mesh;
mod model;
pub(crate) mod palette;
mod shape;
mod validate;

pub use error::{FieldError, SceneError};
pub use model::{
    ArmSpec, Body, Camera, CameraModel, DEFAULT_RATE_HZ, Expect, Marker, Obstacle,
    OccupancyMapSettings, Physics, PlannerKind, PlannerSettings, Scene, SensorModel,
    SensorSettings, Table, Task, TaskPoint, Waypoint,
};

pub use shape::{MeshRef, SHAPE_NAMES, Shape};
pub use validate::{
    MAX_LATTICE_STATES, MAX_OBSTACLES, MAX_SENSOR_SAMPLES, imperfections_fit, layout_for,
    sensor_samples, validate,
};

use serde::Deserialize;
use std::path::{Path, PathBuf};

/// Input larger than this is refused before parsing: no scene is near it, and
/// it keeps a mistaken argument (a video, a core dump) from eating memory.
const MAX_FILE_BYTES: usize = 4 << 20;
/// Deeper nesting than this is refused before parsing, so that a hostile file
/// cannot exhaust the parser's stack.
const MAX_NESTING: usize = 64;

/// A scene read from a file, validated, with where it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadedScene {
    /// The scene file as the user named it (used in error messages).
    pub path: PathBuf,
    /// The validated scene; `name` is filled in.
    pub scene: Scene,
}

impl LoadedScene {
    /// Resolves `relative` (e.g. `camera.image`) against the scene file's
    /// folder, so that scenes work from any working directory.
    pub fn resolve(&self, relative: &str) -> PathBuf {
        let p = Path::new(relative);
        if p.is_absolute() {
            return p.to_path_buf();
        }
        self.path.parent().unwrap_or_else(|| Path::new(".")).join(p)
    }

    /// An error about `field` of this scene.
    pub fn error(&self, field: &str, message: impl Into<String>) -> SceneError {
        SceneError::new(&self.path, FieldError::new(field, message))
    }
}

/// Reads, parses and validates the scene at `path`, with its obstacles'
/// meshes read from files named relative to it.
pub fn load(path: &Path) -> Result<LoadedScene, SceneError> {
    let text = read(path)?;
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let scene = parse_in(&text, &stem, folder_of(path)).map_err(|e| SceneError::new(path, e))?;
    Ok(LoadedScene {
        path: path.to_path_buf(),
        scene,
    })
}

/// The folder a file's relative names are resolved in.
fn folder_of(path: &Path) -> &Path {
    path.parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or_else(|| Path::new("."))
}

/// Parses and validates scene text; `default_name` is used when the file
/// has no `name`. Mesh files are named relative to the working folder
/// (see [`parse_in`]).
pub fn parse(text: &str, default_name: &str) -> Result<Scene, FieldError> {
    parse_in(text, default_name, Path::new("."))
}

/// Parses and validates scene text whose mesh files are named relative
/// to `folder`, and reads them.
pub fn parse_in(text: &str, default_name: &str, folder: &Path) -> Result<Scene, FieldError> {
    let mut scene: Scene = deserialize(text)?;
    if scene.name.trim().is_empty() {
        scene.name = default_name.to_string();
    }
    if !scene
        .name
        .chars()
        .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c))
    {
        return Err(FieldError::new(
            "name",
            format!(
                "{:?} may only contain letters, digits, '-', '_' and '.' (it names the recording file)",
                scene.name
            ),
        ));
    }
    load_meshes(&mut scene.obstacles, folder)?;
    validate::validate(&scene)?;
    Ok(scene)
}

/// Reads the mesh file of every mesh obstacle in `obstacles` that has not
/// been read yet, named relative to `folder` (each file and scale read
/// once). The error names the obstacle's `mesh` (or `scale`) field.
pub fn load_meshes(obstacles: &mut [Obstacle], folder: &Path) -> Result<(), FieldError> {
    let mut read: Vec<(PathBuf, [f64; 3], std::sync::Arc<mesh::MeshData>)> = Vec::new();
    for (i, o) in obstacles.iter_mut().enumerate() {
        let Shape::Mesh(m) = &mut o.shape else {
            continue;
        };
        if m.data.is_some() {
            continue;
        }
        validate::mesh_scale(&format!("obstacles[{i}].scale"), m.scale)?;
        let file = Path::new(&m.file);
        let path = if file.is_absolute() {
            file.to_path_buf()
        } else {
            folder.join(file)
        };
        let data = match read.iter().find(|(p, s, _)| *p == path && *s == m.scale) {
            Some((_, _, data)) => data.clone(),
            None => {
                let data = std::sync::Arc::new(
                    mesh::load(&path, m.scale)
                        .map_err(|e| FieldError::new(format!("obstacles[{i}].mesh"), e))?,
                );
                read.push((path.clone(), m.scale, data.clone()));
                data
            }
        };
        m.data = Some(data);
        m.resolved = Some(path);
    }
    Ok(())
}

/// An obstacle layout file: only `[[obstacles]]` entries.
#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct Layout {
    /// The obstacles.
    #[serde(default)]
    pub obstacles: Vec<Obstacle>,
}

/// Reads and validates an obstacle layout file, with its obstacles'
/// meshes read from files named relative to it.
pub fn load_layout(path: &Path) -> Result<Layout, SceneError> {
    let text = read(path)?;
    parse_layout_in(&text, folder_of(path)).map_err(|e| SceneError::new(path, e))
}

/// Parses and validates layout text (mesh files named relative to the
/// working folder).
pub fn parse_layout(text: &str) -> Result<Layout, FieldError> {
    parse_layout_in(text, Path::new("."))
}

/// Parses and validates layout text whose mesh files are named relative
/// to `folder`, and reads them.
pub fn parse_layout_in(text: &str, folder: &Path) -> Result<Layout, FieldError> {
    let mut layout: Layout = deserialize(text)?;
    load_meshes(&mut layout.obstacles, folder)?;
    validate::obstacles(&layout.obstacles)?;
    Ok(layout)
}

fn read(path: &Path) -> Result<String, SceneError> {
    let bytes = std::fs::read(path)
        .map_err(|e| SceneError::new(path, FieldError::new("", format!("cannot read: {e}"))))?;
    if bytes.len() > MAX_FILE_BYTES {
        return Err(SceneError::new(
            path,
            FieldError::new(
                "",
                format!(
                    "is {} bytes; a scene file is at most {MAX_FILE_BYTES}",
                    bytes.len()
                ),
            ),
        ));
    }
    String::from_utf8(bytes)
        .map_err(|e| SceneError::new(path, FieldError::new("", format!("is not UTF-8 text: {e}"))))
}

/// TOML to `T`, with the path of the offending field on failure. Also
/// the reader of check's baselines, which are TOML for the same users.
pub(crate) fn deserialize<T: for<'de> Deserialize<'de>>(text: &str) -> Result<T, FieldError> {
    check_nesting(text)?;
    let de = toml::Deserializer::parse(text).map_err(|e| {
        let mut err = toml_error(text, "", &e);
        err.message = format!("invalid TOML: {}", err.message);
        err
    })?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let path = if path == "." { String::new() } else { path };
        toml_error(text, &path, e.inner())
    })
}

fn toml_error(text: &str, field: &str, e: &toml::de::Error) -> FieldError {
    let message = e.message().trim().replace('\n', "; ");
    let at = e
        .span()
        .map(|s| {
            let before = &text[..s.start.min(text.len())];
            let line = before.matches('\n').count() + 1;
            let col = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
            format!(" (line {line}, column {col})")
        })
        .unwrap_or_default();
    FieldError::new(field, format!("{message}{at}"))
}

/// Rejects bracket nesting deeper than [`MAX_NESTING`], ignoring brackets
/// inside strings and comments. Scenes nest two or three levels.
fn check_nesting(text: &str) -> Result<(), FieldError> {
    let mut depth = 0usize;
    let mut line = 1;
    let mut in_string: Option<char> = None;
    let mut in_comment = false;
    let mut escaped = false;
    for ch in text.chars() {
        if ch == '\n' {
            line += 1;
            in_comment = false;
        }
        if in_comment {
            continue;
        }
        if let Some(q) = in_string {
            if escaped {
                escaped = false;
            } else if ch == '\\' && q == '"' {
                escaped = true;
            } else if ch == q {
                in_string = None;
            }
            continue;
        }
        match ch {
            '#' => in_comment = true,
            '"' | '\'' => in_string = Some(ch),
            '[' | '{' => {
                depth += 1;
                if depth > MAX_NESTING {
                    return Err(FieldError::new(
                        "",
                        format!("nesting deeper than {MAX_NESTING} levels (line {line})"),
                    ));
                }
            }
            ']' | '}' => depth = depth.saturating_sub(1),
            _ => {}
        }
    }
    Ok(())
}
