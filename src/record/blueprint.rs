//! The default layout that comes with every recording, so that a replay
//! opens on what matters instead of the viewer's guess.

use super::paths;
use rerun::RecordingStream;
use rerun::blueprint::components::PanelState;
use rerun::blueprint::{
    Blueprint, BlueprintActivation, BlueprintPanel, ContainerLike, Horizontal, SelectionPanel,
    Spatial2DView, Spatial3DView, TextLogView, TimePanel, TimeSeriesView, Vertical,
};

/// Sends the default layout and makes it the active and the default one
/// (so that the viewer's reset comes back to it).
pub fn send(rec: &RecordingStream, has_camera_model: bool) {
    let _ = layout(has_camera_model).send(
        rec,
        BlueprintActivation {
            make_active: true,
            make_default: true,
        },
    );
}

/// The 3D world large on the left; the camera, the joint plots, tracking
/// error and expansions, and the events on the right.
fn layout(has_camera_model: bool) -> Blueprint {
    let world = Spatial3DView::new("World")
        .with_origin(paths::ROOT)
        .with_contents(paths::WORLD_CONTENTS);
    let camera = Spatial2DView::new("Camera").with_origin(if has_camera_model {
        paths::CAMERA
    } else {
        paths::IMAGE_2D
    });
    let joints = TimeSeriesView::new("Joints (deg): target vs actual").with_origin(paths::JOINTS);
    let tracking = TimeSeriesView::new("Tracking error (mm)").with_origin(paths::TRACKING_ERROR);
    let expansions = TimeSeriesView::new("Expansions per plan").with_origin(paths::EXPANSIONS);
    let events = TextLogView::new("Events").with_origin(paths::EVENTS);
    let right = Vertical::new([
        ContainerLike::from(camera),
        joints.into(),
        Horizontal::new([tracking.into(), expansions.into()]).into(),
        events.into(),
    ])
    .with_row_shares([3.0, 2.0, 1.6, 1.6]);
    Blueprint::new(Horizontal::new([world.into(), right.into()]).with_column_shares([3.0, 2.0]))
        .with_blueprint_panel(BlueprintPanel::from_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::from_state(PanelState::Collapsed))
        .with_time_panel(
            TimePanel::new()
                .with_timeline(paths::SIM_TIME)
                .with_state(PanelState::Collapsed),
        )
}
