//! Contacts with mesh obstacles only where they can be.
//!
//! Rapier makes a pair's contacts from every triangle of a mesh whose box
//! meets the other collider's box. A slanting link's box holds much of a
//! mesh near it, so with a scanned object of tens of thousands of
//! triangles the narrow phase ran a convex query per triangle at every
//! step, most of a run's time, though the link was centimetres away and
//! no contact came of it. This hook asks first how far the part is from
//! the mesh's surface (the planner's exact query, which searches the
//! mesh's own tree by the distance to each node) and spares Rapier the
//! pair when it is farther than any contact Rapier makes. A pair within
//! that distance is handed on as Rapier would have it, so contacts,
//! collisions and the physics are the same as without the hook.

use crate::planning::PartShape;
use crate::planning::solids::surface_distance;
use rapier3d::prelude::*;

/// The hook, for the colliders of mesh obstacles
/// (`ActiveHooks::FILTER_CONTACT_PAIRS`).
pub struct MeshPairs {
    /// Past this distance between a part and a mesh's surface, Rapier
    /// would make no contact point.
    beyond: f32,
}

impl MeshPairs {
    /// For a world whose contacts reach `prediction_distance` (the
    /// integration parameters' `prediction_distance()`).
    pub fn new(prediction_distance: f32) -> Self {
        // A centimetre more than Rapier reaches: the hook's query is exact
        // to a micrometre, so the slack only spares it a doubt.
        Self {
            beyond: prediction_distance + 0.01,
        }
    }
}

impl PhysicsHooks for MeshPairs {
    fn filter_contact_pair(&self, context: &PairFilterContext) -> Option<SolverFlags> {
        let as_rapier_would = Some(SolverFlags::default());
        let (Some(c1), Some(c2)) = (
            context.colliders.get(context.collider1),
            context.colliders.get(context.collider2),
        ) else {
            return as_rapier_would;
        };
        let (mesh, part) = match (c1.shape().as_trimesh(), c2.shape().as_trimesh()) {
            (Some(m), None) => ((m, c1), c2),
            (None, Some(m)) => ((m, c2), c1),
            _ => return as_rapier_would,
        };
        let shape = if let Some(c) = part.shape().as_capsule() {
            PartShape::Capsule(*c)
        } else if let Some(c) = part.shape().as_cuboid() {
            PartShape::Cuboid(*c)
        } else {
            return as_rapier_would;
        };
        let d = surface_distance(
            &shape,
            part.position(),
            mesh.0,
            mesh.1.position(),
            self.beyond,
        );
        (d < self.beyond).then(SolverFlags::default)
    }
}
