//! Entity paths and timeline names: the only place in armtwin that spells
//! them, so that the tree users replay (and tests read back) changes in
//! one file or not at all. The roots are a contract: tests and users'
//! scripts read them.
//!
//! | entity | what |
//! |---|---|
//! | `/` | `ViewCoordinates::RIGHT_HAND_Z_UP` (static) |
//! | `world/table` | the table top (static), `world/table/markers` the calibration markers |
//! | `world/task` | A and B where the scene says they are (static), `world/task/estimated` where the camera found them |
//! | `world/obstacles/hidden/N` | hidden obstacle `N` of the run (the scene's, or the layout that replaced them), dim and transparent (static; at every frame for one that moves, appears or vanishes, drawn where it is then and not at all while it is not there) |
//! | `world/obstacles/known/N` | what the planner knows, in pieces of up to `KNOWN_PIECE` boxes; `N` is the index of the piece's first solid; each box coloured by its voxels' mean occupancy probability (pale yellow at the threshold, orange at the upper clamp, in steps: a piece is drawn again when a box's colour changes), a box freed by the occupancy map, or replaced by its voxel's grown patch, gone from then on |
//! | `world/arm/base`, `world/arm/column`, `world/arm/upper_arm`, `world/arm/forearm`, `world/arm/tool` | the arm |
//! | `world/body` | the carried body |
//! | `world/plan` | the current plan (gripper path) |
//! | `world/trail/K` | the executed gripper path, in pieces of `TRAIL_PIECE` points that join up |
//! | `world/sensor` | this step's sensor rays or contacts |
//! | `world/sensor/reported/N`, `world/sensor/phantoms/N` | an imperfect sensor's samples (where noise put them) and phantom returns that made the known batch `N`, as the planner got them |
//! | `world/camera` | pinhole and pose; `world/camera/image` its image, `.../markers` and `.../task` the detected pixels |
//! | `camera/image` | the image and pixels when the scene has no camera model (2D only) |
//! | `planner/expanded` | the states the last search expanded (gripper points) |
//! | `plots/joints/{yaw,shoulder,elbow}/{target,actual}` | joint angles, degrees |
//! | `plots/tracking_error_mm`, `plots/expansions` | scalars |
//! | `plots/separation_mm` | the distance from the arm (and the carried body) to the nearest obstacle that moves, at each frame (only in a world where something moves) |
//! | `events` | text log |
//!
//! Timelines: `step` (lattice moves executed) and `sim_time` (seconds).

pub const ROOT: &str = "/";
pub const TABLE: &str = "world/table";
pub const TABLE_MARKERS: &str = "world/table/markers";
pub const TASK: &str = "world/task";
pub const TASK_ESTIMATED: &str = "world/task/estimated";
pub const ARM_BASE: &str = "world/arm/base";
pub const BODY: &str = "world/body";
pub const PLAN: &str = "world/plan";
pub const SENSOR: &str = "world/sensor";
pub const CAMERA: &str = "world/camera";
pub const CAMERA_IMAGE: &str = "world/camera/image";
/// Where the image goes when there is no camera model to place it in 3D.
pub const IMAGE_2D: &str = "camera/image";
pub const EXPANDED: &str = "planner/expanded";
pub const JOINTS: &str = "plots/joints";
pub const TRACKING_ERROR: &str = "plots/tracking_error_mm";
pub const EXPANSIONS: &str = "plots/expansions";
pub const SEPARATION: &str = "plots/separation_mm";
pub const EVENTS: &str = "events";

/// What the 3D view shows: the world and the planner's states in it.
pub const WORLD_CONTENTS: [&str; 2] = ["world/**", "planner/**"];

/// Timeline: lattice moves executed.
pub const STEP: &str = "step";
/// Timeline: simulated seconds.
pub const SIM_TIME: &str = "sim_time";
/// The timeline of a blueprint store (Rerun's name: the builder logs at 0).
pub const BLUEPRINT_TIME: &str = "blueprint";

/// Where a view's property `archetype` lives in the blueprint store: under
/// the view, named by the archetype's short name (the viewer's convention).
pub fn view_property(view: &rerun::EntityPath, archetype: rerun::ArchetypeName) -> String {
    format!("{view}/{}", archetype.short_name())
}

/// Hidden obstacle `i` of the run.
pub fn hidden(i: usize) -> String {
    format!("world/obstacles/hidden/{i}")
}

/// The piece of known solids whose first solid has index `first`.
pub fn known(first: usize) -> String {
    format!("world/obstacles/known/{first}")
}

/// An imperfect sensor's reported samples behind known batch `first`.
pub fn reported(first: usize) -> String {
    format!("world/sensor/reported/{first}")
}

/// An imperfect sensor's phantom returns behind known batch `first`.
pub fn phantoms(first: usize) -> String {
    format!("world/sensor/phantoms/{first}")
}

/// Arm part `name` (`column`, `upper_arm`, `forearm`, `tool`).
pub fn arm_part(name: &str) -> String {
    format!("world/arm/{name}")
}

/// Piece `k` of the executed gripper trail.
pub fn trail(k: usize) -> String {
    format!("world/trail/{k}")
}

/// The `series` (`target` or `actual`) of joint `joint`.
pub fn joint(joint: &str, series: &str) -> String {
    format!("{JOINTS}/{joint}/{series}")
}

/// The detected marker pixels on the image at `image`.
pub fn image_markers(image: &str) -> String {
    format!("{image}/markers")
}

/// A and B's pixels on the image at `image`.
pub fn image_task(image: &str) -> String {
    format!("{image}/task")
}
