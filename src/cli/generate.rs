//! The flags of `armtwin gen`, and the box-shape flags it shares with
//! `sweep`; the layouts themselves are [`armtwin::batch::generate`]'s.

use super::values::parse_clearance;
use armtwin::batch::generate::{self, Aim, LayoutFamily, ShapeKind, Site, SizeRange, SpeedRange};
use armtwin::export::write_result;
use armtwin::scene;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::str::FromStr;

/// Size and spacing of generated boxes (shared by `gen` and `sweep`).
#[derive(clap::Args, Debug, Clone, PartialEq)]
pub struct ShapeArgs {
    /// Each box's extents along x, y and z are drawn from MIN..MAX metres
    /// (a single value: all the same).
    #[arg(long, value_name = "MIN..MAX", default_value = "0.03..0.12", value_parser = SizeRange::from_str)]
    pub size: SizeRange,
    /// Gap in metres that every box keeps, seen from above, from the base
    /// column, from the body at A and at B, and from every other box.
    #[arg(
        long,
        value_name = "METRES",
        default_value_t = 0.03,
        value_parser = parse_clearance,
        allow_hyphen_values = true
    )]
    pub clearance: f64,
    /// Put each box's centre within this distance (seen from above) of the
    /// straight line from A to B, where it is in the way, instead of
    /// anywhere on the table.
    #[arg(long, value_name = "METRES", value_parser = parse_clearance)]
    pub near_path: Option<f64>,
    /// Also this many boxes that move: each crosses the line from A to B,
    /// square to it, at a drawn time (1-8 s) and speed (see
    /// docs/scenes.md, "Generated boxes that move").
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub moving: usize,
    /// The moving boxes' speeds are drawn from MIN..MAX m/s (a single
    /// value: all the same).
    #[arg(
        long,
        value_name = "MIN..MAX",
        default_value = "0.01..0.05",
        value_parser = SpeedRange::from_str,
        allow_hyphen_values = true
    )]
    pub speed: SpeedRange,
    /// What the moving boxes go for: `line` crosses the line from A to B;
    /// `arm` comes at the arm beside A, B or home when it is there, stays
    /// a while and goes back (see docs/scenes.md, "Generated boxes that
    /// move").
    #[arg(long, value_name = "AIM", default_value = "line", value_parser = Aim::from_str)]
    pub aim: Aim,
    /// The static obstacles' shapes, drawn uniformly from this list (box,
    /// cylinder, sphere, capsule, mesh; comma-separated). `--size` bounds
    /// each one's extent.
    #[arg(
        long,
        value_name = "LIST",
        value_delimiter = ',',
        default_value = "box",
        value_parser = ShapeKind::from_str
    )]
    pub shapes: Vec<ShapeKind>,
    /// A mesh file (STL or OBJ) the `mesh` shape draws from; repeat for a
    /// pool. Each is scaled so that its largest extent is drawn from
    /// `--size`.
    #[arg(long = "mesh", value_name = "FILE")]
    pub meshes: Vec<PathBuf>,
    /// Roll and pitch each drawn up to this many degrees either way (0:
    /// upright).
    #[arg(long = "tilt", value_name = "MAX_DEG", default_value_t = 0.0, value_parser = parse_tilt)]
    pub tilt_deg: f64,
}

/// `--tilt`: degrees, 0 to 90.
fn parse_tilt(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("expected degrees, e.g. 30, got {s:?}"))?;
    if (0.0..=90.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!("must be between 0 and 90 degrees, got {v}"))
    }
}

impl ShapeArgs {
    /// The library's layout parameters, with the `--mesh` files read.
    pub fn shape(&self) -> Result<LayoutFamily, super::CommandError> {
        let wants_mesh = self.shapes.contains(&ShapeKind::Mesh);
        if wants_mesh && self.meshes.is_empty() {
            return Err(super::CommandError::flag(
                "--shapes",
                "has mesh, but no --mesh FILE gives one to draw",
            ));
        }
        if !wants_mesh && !self.meshes.is_empty() {
            return Err(super::CommandError::flag(
                "--mesh",
                "given, but --shapes has no mesh to draw it as",
            ));
        }
        let mut meshes = Vec::new();
        for path in &self.meshes {
            let data = scene::mesh::load(path, [1.0; 3])
                .map_err(|message| super::CommandError::flag("--mesh", message))?;
            let file = std::path::absolute(path).unwrap_or_else(|_| path.clone());
            meshes.push(scene::MeshRef {
                file: file.display().to_string(),
                scale: [1.0; 3],
                data: Some(std::sync::Arc::new(data)),
                resolved: Some(file),
            });
        }
        Ok(LayoutFamily {
            size: self.size,
            clearance: self.clearance,
            near_path: self.near_path,
            moving: self.moving,
            speed: self.speed,
            aim: self.aim,
            shapes: self.shapes.clone(),
            meshes,
            tilt_deg: self.tilt_deg,
        })
    }
}

/// The flags of `armtwin gen`.
#[derive(clap::Args, Debug, Clone)]
pub struct GenArgs {
    /// How many boxes.
    #[arg(long, value_name = "N")]
    pub obstacles: usize,
    /// Seed of the layout: the same seed gives the same file.
    #[arg(long, value_name = "S", default_value_t = 0)]
    pub seed: u64,
    /// Sizes and clearance.
    #[command(flatten)]
    pub shape: ShapeArgs,
    /// The scene whose table, base, A and B the layout is for (default:
    /// the shipped scenes/seed.toml, built in).
    #[arg(long, value_name = "SCENE")]
    pub scene: Option<PathBuf>,
    /// Write the layout here instead of to stdout.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
}

/// `armtwin gen`: writes the layout; returns the exit code.
pub fn main(args: &GenArgs) -> Result<u8, super::CommandError> {
    if let Some(path) = &args.out {
        super::writable("--out", path)?;
    }
    let loaded = match &args.scene {
        Some(path) => scene::load(path)?,
        None => generate::default_scene(),
    };
    let site = Site::of_scene(&loaded)?;
    let shape = args.shape.shape()?;
    let mut layout = generate::generate(&site, args.obstacles, &shape, args.seed)?;
    if let Some(out) = &args.out {
        meshes_relative_to(&mut layout, out);
    }
    let mut text = String::new();
    let _ = writeln!(
        text,
        "# armtwin gen --obstacles {} --seed {} {}{}",
        args.obstacles,
        args.seed,
        shape_flags(&shape),
        args.scene
            .as_ref()
            .map_or(String::new(), |p| format!(" --scene {}", p.display()))
    );
    text.push_str(&generate::to_toml(&layout));
    match &args.out {
        Some(path) => {
            write_result(path, &text)?;
            eprintln!("layout: {}", path.display());
        }
        None => print!("{text}"),
    }
    Ok(0)
}

/// Names each mesh of `layout` relative to the folder of `out`, the
/// layout file, as files name their meshes, so that a folder of layouts
/// and meshes can move as a whole; a mesh on another drive keeps its
/// absolute name.
fn meshes_relative_to(layout: &mut scene::Layout, out: &Path) {
    let Some(folder) = std::path::absolute(out)
        .ok()
        .and_then(|p| p.parent().map(Path::to_path_buf))
    else {
        return;
    };
    for o in &mut layout.obstacles {
        if let scene::Shape::Mesh(m) = &mut o.shape
            && let Some(file) = &m.resolved
            && let Some(relative) = relative_path(file, &folder)
        {
            m.file = relative.display().to_string();
        }
    }
}

/// `path` as seen from `folder` (both absolute), by `..` up to their
/// common part; `None` when they share no root.
fn relative_path(path: &Path, folder: &Path) -> Option<PathBuf> {
    let (a, b): (Vec<_>, Vec<_>) = (path.components().collect(), folder.components().collect());
    let common = a.iter().zip(&b).take_while(|(x, y)| x == y).count();
    if common == 0 {
        return None;
    }
    let mut out: PathBuf = b[common..].iter().map(|_| "..").collect();
    out.extend(&a[common..]);
    Some(out)
}

/// The flags that reproduce boxes of `shape`.
pub fn shape_flags(shape: &LayoutFamily) -> String {
    let mut flags = format!("--size {} --clearance {}", shape.size, shape.clearance);
    if let Some(d) = shape.near_path {
        let _ = write!(flags, " --near-path {d}");
    }
    if shape.moving > 0 {
        let _ = write!(flags, " --moving {} --speed {}", shape.moving, shape.speed);
        if shape.aim != Aim::Line {
            let _ = write!(flags, " --aim {}", shape.aim);
        }
    }
    if shape.shapes != [ShapeKind::Box] {
        let names: Vec<&str> = shape.shapes.iter().map(|k| k.name()).collect();
        let _ = write!(flags, " --shapes {}", names.join(","));
    }
    for m in &shape.meshes {
        let _ = write!(flags, " --mesh {}", m.file);
    }
    if shape.tilt_deg > 0.0 {
        let _ = write!(flags, " --tilt {}", shape.tilt_deg);
    }
    flags
}

#[cfg(test)]
mod tests {
    use super::relative_path;
    use std::path::{Path, PathBuf};

    #[test]
    fn meshes_are_named_from_the_layout_folder() {
        let mesh = Path::new("/work/main/assets/meshes/bunny.stl");
        assert_eq!(
            relative_path(mesh, Path::new("/work/main/layouts")),
            Some(PathBuf::from("../assets/meshes/bunny.stl"))
        );
        assert_eq!(
            relative_path(mesh, Path::new("/work/main/assets/meshes")),
            Some(PathBuf::from("bunny.stl"))
        );
        assert_eq!(
            relative_path(mesh, Path::new("/tmp/x")),
            Some(PathBuf::from("../../work/main/assets/meshes/bunny.stl"))
        );
    }
}
