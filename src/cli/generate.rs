//! The flags of `armtwin gen`, and the box-shape flags it shares with
//! `sweep`; the layouts themselves are [`armtwin::batch::generate`]'s.

use super::values::parse_clearance;
use armtwin::batch::generate::{self, Shape, Site, SizeRange, SpeedRange};
use armtwin::export::write_result;
use armtwin::scene;
use std::fmt::Write as _;
use std::path::PathBuf;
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
}

impl From<&ShapeArgs> for Shape {
    fn from(args: &ShapeArgs) -> Self {
        Shape {
            size: args.size,
            clearance: args.clearance,
            near_path: args.near_path,
            moving: args.moving,
            speed: args.speed,
        }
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
    let shape = Shape::from(&args.shape);
    let layout = generate::generate(&site, args.obstacles, &shape, args.seed)?;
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

/// The flags that reproduce boxes of `shape`.
pub fn shape_flags(shape: &Shape) -> String {
    let mut flags = format!("--size {} --clearance {}", shape.size, shape.clearance);
    if let Some(d) = shape.near_path {
        let _ = write!(flags, " --near-path {d}");
    }
    if shape.moving > 0 {
        let _ = write!(flags, " --moving {} --speed {}", shape.moving, shape.speed);
    }
    flags
}
