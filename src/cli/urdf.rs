//! `armtwin urdf SCENE [--out FILE] [--with-scene]`: the scene's arm as a
//! URDF robot description ([`armtwin::export::urdf`]).

use armtwin::export::WriteError;
use armtwin::export::{self, urdf};
use armtwin::scene;
use std::io::Write;
use std::path::PathBuf;

/// The flags of `armtwin urdf`.
#[derive(clap::Args, Debug, Clone)]
pub struct UrdfArgs {
    /// The scene file (its arm is described).
    pub scene: PathBuf,
    /// Write the URDF here instead of to stdout.
    #[arg(long, value_name = "FILE.urdf")]
    pub out: Option<PathBuf>,
    /// Add the table and the scene's hidden obstacles as fixed links.
    #[arg(long)]
    pub with_scene: bool,
}

/// `armtwin urdf`: writes the description; returns the exit code.
pub fn main(args: &UrdfArgs) -> Result<u8, super::CommandError> {
    let loaded = scene::load(&args.scene)?;
    let options = urdf::UrdfOptions {
        with_scene: args.with_scene,
    };
    let robot = urdf::robot(&loaded.scene, options);
    let text = urdf::to_string(&robot).map_err(|e| WriteError::Write {
        path: args
            .out
            .clone()
            .unwrap_or_else(|| PathBuf::from("<stdout>")),
        source: Box::new(e),
    })?;
    match &args.out {
        Some(path) => {
            export::write_atomically(path, &text)?;
            eprintln!("urdf: {}", path.display());
        }
        // A closed pipe (`armtwin urdf ... | head`) is the reader's choice.
        None => {
            let _ = std::io::stdout().lock().write_all(text.as_bytes());
        }
    }
    Ok(0)
}
