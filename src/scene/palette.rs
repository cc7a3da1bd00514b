//! The colours of a camera image, a convention shared by whoever draws or
//! reads one: the renderer, the detector, scene validation (how many
//! markers an image can tell apart) and the recording. A leaf module, so
//! that none of them depends on another for it.

/// Colours of the calibration markers: marker `k` (numbered from 1, as users
/// see them) is drawn in `MARKER_PALETTE[k - 1]`, so the detector can tell the
/// markers apart by colour alone.
///
/// Chosen by maximising the smallest angle between any two colours as seen
/// from [`TABLE_COLOR`] (at least about 40 degrees, including the points'
/// colours, grey and the background), with every colour at least 120 levels
/// from the table colour and no channel at 0 or 255, so that noise is not
/// clipped.
pub const MARKER_PALETTE: [[u8; 3]; 8] = [
    [235, 73, 171], // pink
    [26, 199, 71],  // green
    [235, 235, 70], // yellow
    [90, 169, 235], // sky blue
    [180, 84, 235], // violet
    [192, 159, 34], // ochre
    [81, 235, 182], // aquamarine
    [150, 235, 68], // lime
];

/// Colour of pick point A (red), distinct from the palette and from B.
pub const POINT_A_COLOR: [u8; 3] = [202, 41, 58];

/// Colour of place point B (indigo), distinct from the palette and from A.
pub const POINT_B_COLOR: [u8; 3] = [68, 56, 201];

/// Default table colour: light grey-beige, bright enough that every marker
/// colour differs clearly from it.
pub const TABLE_COLOR: [u8; 3] = [190, 185, 170];

/// Default colour beyond the table and above the horizon: dark grey.
pub const BACKGROUND_COLOR: [u8; 3] = [60, 60, 60];
