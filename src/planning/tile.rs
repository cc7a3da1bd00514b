//! A tile of the sensor's voxels and the few boxes the planner knows for
//! it: the patches of the tile's voxels, merged wherever one box stays as
//! close to the surface as the patches it replaces. A clearance query
//! costs about what the number of boxes near the arm does, and a face
//! seen through 1 cm voxels is otherwise a box per voxel.

use super::patch::box_at;
use super::solids::{Solid, prism_distance};
use parry3d::math::Vector;

/// A tile's edge, in voxels. Merging never crosses a tile, so a change
/// to a voxel remakes the boxes of one tile only.
pub const TILE: i32 = 4;

/// How much thicker (in its thinnest half extent, metres) a merged box
/// may be than the thicker of the two it replaces: float rounding and the
/// yaw's last bin, no more.
const THICKER: f32 = 1e-4;

/// How much more volume a merged box may hold than the two it replaces:
/// the strip between two patches of one face, not a voxel neither saw.
const FILL: f32 = 1.6;

/// How far apart (radians) two patches' yaws may be for them to merge:
/// two bins of the yaw's vote (see [`yaw_of`](super::patch::yaw_of)).
const SAME_YAW: f32 = 2.0 * std::f32::consts::FRAC_PI_2 / 900.0;

/// The tile voxel `cell` is in.
pub fn tile_of(cell: [i32; 3]) -> [i32; 3] {
    cell.map(|k| k.div_euclid(TILE))
}

/// The voxels of `tile`, in the order merging takes them.
pub fn cells_of(tile: [i32; 3]) -> impl Iterator<Item = [i32; 3]> {
    let base = tile.map(|k| k * TILE);
    (0..TILE).flat_map(move |i| {
        (0..TILE).flat_map(move |j| (0..TILE).map(move |k| [base[0] + i, base[1] + j, base[2] + k]))
    })
}

/// One voxel's patch, as merging takes it.
#[derive(Debug, Clone, Copy)]
pub struct VoxelPatch<'a> {
    /// The voxel.
    pub cell: [i32; 3],
    /// The sensed points in it.
    pub points: &'a [Vector],
    /// The yaw its patch was made at.
    pub yaw: f32,
    /// Its patch.
    pub solid: &'a Solid,
}

/// A box the planner knows for a tile, and the voxels it stands for.
#[derive(Debug, Clone)]
pub struct Plate {
    /// The box.
    pub solid: Solid,
    /// The voxels, in the order merging took them.
    pub cells: Vec<[i32; 3]>,
    yaw: f32,
    points: Vec<Vector>,
}

impl Plate {
    fn of(p: &VoxelPatch) -> Self {
        Self {
            solid: p.solid.clone(),
            cells: vec![p.cell],
            yaw: p.yaw,
            points: p.points.to_vec(),
        }
    }
}

/// The patches of one tile merged: each patch in turn joins the first
/// box it merges with (see [`join`]), again until none takes it. The same
/// patches in the same order give the same boxes.
pub fn merge(patches: &[VoxelPatch], cover: f32, gap: f32) -> Vec<Plate> {
    let mut plates: Vec<Plate> = Vec::new();
    for p in patches {
        let mut plate = Plate::of(p);
        while let Some((i, joined)) = plates
            .iter()
            .enumerate()
            .find_map(|(i, q)| join(q, &plate, cover, gap).map(|j| (i, j)))
        {
            plates.remove(i);
            plate = joined;
        }
        plates.push(plate);
    }
    plates
}

/// The box around both plates' points, if it is one the planner may know
/// in place of the two: they are at most `gap` apart, it is no thicker
/// than the thicker of them (a face's plate stays a plate, and points of
/// two surfaces facing each other stay apart), and it fills little more
/// than they do. Only plates at one yaw merge;
/// tried at both plates' yaws, the smaller box wins.
fn join(a: &Plate, b: &Plate, cover: f32, gap: f32) -> Option<Plate> {
    let apart = prism_distance(
        a.solid.half_extents(),
        &a.solid.pose,
        b.solid.half_extents(),
        &b.solid.pose,
    )?;
    // At another yaw than a face's own, the box around points of the face
    // stands out of it by a part of its length.
    let turn = (a.yaw - b.yaw).abs();
    if apart > gap || turn.min(std::f32::consts::FRAC_PI_2 - turn) > SAME_YAW {
        return None;
    }
    let thinnest = |s: &Solid| s.half_extents().min_element();
    let volume = |s: &Solid| s.half_extents().element_product();
    let thickest = thinnest(&a.solid).max(thinnest(&b.solid)) + THICKER;
    let room = FILL * (volume(&a.solid) + volume(&b.solid));
    let points: Vec<Vector> = a.points.iter().chain(&b.points).copied().collect();
    let mut best: Option<(Solid, f32)> = None;
    for yaw in [a.yaw, b.yaw] {
        let solid = box_at(&points, yaw, cover);
        let v = volume(&solid);
        if thinnest(&solid) <= thickest && v <= room && best.as_ref().is_none_or(|(_, w)| v < *w) {
            best = Some((solid, yaw));
        }
    }
    best.map(|(solid, yaw)| Plate {
        solid,
        cells: a.cells.iter().chain(&b.cells).copied().collect(),
        yaw,
        points,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planning::patch::covers;

    const COVER: f32 = 0.0006;
    const VOXEL: f32 = 0.01;

    /// Patches of points on a grid of `s` (as a perfect sensor samples a
    /// face), one per voxel they fall in, at yaw 0.
    fn patches_of(points: &[Vector]) -> Vec<([i32; 3], Vec<Vector>, Solid)> {
        let mut cells: Vec<([i32; 3], Vec<Vector>)> = Vec::new();
        for p in points {
            let cell = p.to_array().map(|v| (v / VOXEL).floor() as i32);
            match cells.iter_mut().find(|(c, _)| *c == cell) {
                Some((_, list)) => list.push(*p),
                None => cells.push((cell, vec![*p])),
            }
        }
        cells.sort_by_key(|(c, _)| *c);
        cells
            .into_iter()
            .map(|(c, pts)| {
                let solid = box_at(&pts, 0.0, COVER);
                (c, pts, solid)
            })
            .collect()
    }

    fn merged(patches: &[([i32; 3], Vec<Vector>, Solid)], cover: f32) -> Vec<Plate> {
        let input: Vec<VoxelPatch> = patches
            .iter()
            .map(|(cell, points, solid)| VoxelPatch {
                cell: *cell,
                points,
                yaw: 0.0,
                solid,
            })
            .collect();
        merge(&input, cover, 0.5 * VOXEL)
    }

    /// A face's grid of points at x = `x`, over 4 cm by 4 cm.
    fn face(x: f32) -> Vec<Vector> {
        (0..8)
            .flat_map(|j| {
                (0..8).map(move |k| {
                    Vector::new(x, 0.0025 + 0.005 * j as f32, 0.0025 + 0.005 * k as f32)
                })
            })
            .collect()
    }

    #[test]
    fn a_faces_patches_merge_into_one_plate_as_thin_as_they_were() {
        let patches = patches_of(&face(0.0055));
        assert_eq!(patches.len(), 16);
        let plates = merged(&patches, COVER);
        assert_eq!(plates.len(), 1);
        let plate = &plates[0];
        assert_eq!(plate.cells.len(), 16);
        assert!((plate.solid.half_extents().x - COVER).abs() < 1e-6);
        assert!(patches.iter().all(|(_, _, s)| covers(&plate.solid, s)));
    }

    #[test]
    fn faces_of_two_boxes_across_a_gap_stay_apart() {
        // Two faces 4 mm apart, in two columns of voxels: the box around
        // both would fill the gap between the boxes.
        let mut points = face(0.008);
        points.extend(face(0.012));
        let plates = merged(&patches_of(&points), COVER);
        for plate in &plates {
            assert!(plate.solid.half_extents().x < 0.001, "{plate:?}");
        }
    }

    #[test]
    fn voxels_touching_at_an_edge_do_not_claim_the_two_beside_them() {
        let centre = |c: [i32; 3]| Vector::from_array(c.map(|k| (k as f32 + 0.5) * VOXEL));
        let whole = |c: [i32; 3]| (c, vec![centre(c)], box_at(&[centre(c)], 0.0, 0.5 * VOXEL));
        let diagonal = [whole([0, 0, 0]), whole([1, 1, 0])];
        assert_eq!(merged(&diagonal, 0.5 * VOXEL).len(), 2);
        let row = [whole([0, 0, 0]), whole([1, 0, 0])];
        assert_eq!(merged(&row, 0.5 * VOXEL).len(), 1);
    }
}
