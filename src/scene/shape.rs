//! The shape of an obstacle, as scene and layout files write it: a box, a
//! cylinder, a sphere, a capsule or a triangle mesh from a file.
//!
//! Each shape has its own frame, which the obstacle's `center` and
//! rotation place in the table frame: a box, cylinder, sphere or capsule
//! is centred on its frame's origin, with a cylinder's and a capsule's
//! axis along the frame's z (so an unrotated one stands upright); a mesh
//! is where its file puts it in that frame (its origin at `center`), in
//! the file's units times `scale`.

use super::mesh::MeshData;
use std::path::PathBuf;
use std::sync::Arc;

/// What an obstacle is.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A box of full extents `size` along its own x, y and z.
    Box {
        /// Full extents, metres.
        size: [f64; 3],
    },
    /// A cylinder about its own z: `height` from end face to end face.
    Cylinder {
        /// Radius, metres.
        radius: f64,
        /// Length along the axis, metres.
        height: f64,
    },
    /// A ball.
    Sphere {
        /// Radius, metres.
        radius: f64,
    },
    /// A capsule about its own z: a cylinder of `height` with a half ball
    /// of `radius` on each end face (SDFormat's capsule: `height` is the
    /// distance between the two balls' centres; end to end it is
    /// `height + 2 radius`).
    Capsule {
        /// Radius, metres.
        radius: f64,
        /// Distance between the end balls' centres, metres.
        height: f64,
    },
    /// A triangle mesh from an STL or OBJ file.
    Mesh(MeshRef),
}

impl Default for Shape {
    fn default() -> Self {
        Shape::Box { size: [0.0; 3] }
    }
}

/// A mesh as a scene names it, and its triangles once loaded.
#[derive(Debug, Clone)]
pub struct MeshRef {
    /// The file as written (relative to the scene or layout file).
    pub file: String,
    /// Scale along the file's x, y and z (STL files carry no unit: a CAD
    /// export in millimetres wants 0.001).
    pub scale: [f64; 3],
    /// The triangles, scaled, once [`crate::scene::load`] (or
    /// [`crate::scene::load_meshes`]) has read the file.
    pub data: Option<Arc<MeshData>>,
    /// Where the file was read from.
    pub resolved: Option<PathBuf>,
}

impl PartialEq for MeshRef {
    fn eq(&self, other: &Self) -> bool {
        self.file == other.file
            && self.scale == other.scale
            && match (&self.data, &other.data) {
                (Some(a), Some(b)) => Arc::ptr_eq(a, b) || a == b,
                (None, None) => true,
                _ => false,
            }
    }
}

/// The shape names of the file format, in the order the docs list them.
pub const SHAPE_NAMES: [&str; 5] = ["box", "cylinder", "sphere", "capsule", "mesh"];

impl Shape {
    /// Its name in scene files (`shape = "..."`).
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            Shape::Box { .. } => "box",
            Shape::Cylinder { .. } => "cylinder",
            Shape::Sphere { .. } => "sphere",
            Shape::Capsule { .. } => "capsule",
            Shape::Mesh(_) => "mesh",
        }
    }

    /// The smallest box about its own frame's axes that holds it, as
    /// (lowest, highest) corners in that frame; `None` for a mesh not
    /// loaded yet.
    #[must_use]
    pub fn local_bounds(&self) -> Option<([f64; 3], [f64; 3])> {
        let centred = |h: [f64; 3]| Some((h.map(|v| -v), h));
        match self {
            Shape::Box { size } => centred(size.map(|v| 0.5 * v)),
            Shape::Cylinder { radius, height } => centred([*radius, *radius, 0.5 * height]),
            Shape::Sphere { radius } => centred([*radius; 3]),
            Shape::Capsule { radius, height } => centred([*radius, *radius, 0.5 * height + radius]),
            Shape::Mesh(m) => m.data.as_ref().map(|d| (d.lower, d.upper)),
        }
    }

    /// Its surface area, square metres (a loaded mesh's triangles', 0 for
    /// one not loaded).
    #[must_use]
    pub fn area(&self) -> f64 {
        use std::f64::consts::PI;
        match self {
            Shape::Box { size: [x, y, z] } => 2.0 * (x * y + y * z + z * x),
            Shape::Cylinder { radius, height } => 2.0 * PI * radius * (radius + height),
            Shape::Sphere { radius } => 4.0 * PI * radius * radius,
            Shape::Capsule { radius, height } => 2.0 * PI * radius * (2.0 * radius + height),
            Shape::Mesh(m) => m.data.as_ref().map_or(0.0, |d| d.area),
        }
    }

    /// The loaded mesh, for a mesh shape.
    #[must_use]
    pub fn mesh(&self) -> Option<&Arc<MeshData>> {
        match self {
            Shape::Mesh(m) => m.data.as_ref(),
            _ => None,
        }
    }
}

impl Shape {
    /// How many surface samples the proximity sensor takes of it at
    /// `spacing` (`twin::surface` takes them; this is the count scene
    /// validation bounds before a run).
    #[must_use]
    pub fn sample_count(&self, spacing: f64) -> usize {
        match self {
            Shape::Box { size } => {
                let n = size.map(|e| (e / spacing).ceil().max(1.0) + 1.0);
                (2.0 * (n[0] * n[1] + n[1] * n[2] + n[2] * n[0])) as usize
            }
            _ => {
                let mut n = 0;
                self.for_each_sample(spacing, |_| n += 1);
                n
            }
        }
    }

    /// Calls `f` with points on its surface at most about `spacing` apart,
    /// in its own frame: rings of points for a sphere, cylinder and
    /// capsule; a mesh's vertices, then a grid on each triangle whose
    /// longest edge is longer than `spacing`. Not for a box, whose faces
    /// the sensor samples on a grid of its own.
    pub fn for_each_sample(&self, spacing: f64, mut f: impl FnMut([f64; 3])) {
        use std::f64::consts::{FRAC_PI_2, PI, TAU};
        let intervals = |len: f64| ((len / spacing).ceil() as usize).max(1);
        let ring = |radius: f64, z: f64, least: usize, f: &mut dyn FnMut([f64; 3])| {
            let n = ((TAU * radius / spacing).ceil() as usize).max(least);
            for k in 0..n {
                let phi = TAU * k as f64 / n as f64;
                f([radius * phi.cos(), radius * phi.sin(), z]);
            }
        };
        match self {
            Shape::Box { .. } => {}
            Shape::Sphere { radius: r } => {
                let n = intervals(PI * r);
                for i in 0..=n {
                    let theta = PI * i as f64 / n as f64;
                    ring(r * theta.sin(), r * theta.cos(), 1, &mut f);
                }
            }
            Shape::Cylinder {
                radius: r,
                height: h,
            }
            | Shape::Capsule {
                radius: r,
                height: h,
            } => {
                let rings = intervals(*h);
                for k in 0..=rings {
                    ring(*r, -0.5 * h + h * k as f64 / rings as f64, 3, &mut f);
                }
                if matches!(self, Shape::Cylinder { .. }) {
                    // The end faces: rings inside the side's end rings.
                    let n = intervals(*r);
                    for z in [-0.5 * h, 0.5 * h] {
                        for j in 0..n {
                            ring(r * j as f64 / n as f64, z, 1, &mut f);
                        }
                    }
                } else {
                    // The end balls: rings from the pole to just short of
                    // the side's end ring.
                    let n = intervals(FRAC_PI_2 * r);
                    for side in [-1.0, 1.0] {
                        for i in 0..n {
                            let theta = FRAC_PI_2 * i as f64 / n as f64;
                            let z = side * (0.5 * h + r * theta.cos());
                            ring(r * theta.sin(), z, 1, &mut f);
                        }
                    }
                }
            }
            Shape::Mesh(m) => {
                let Some(d) = &m.data else { return };
                let v = |i: u32| d.vertices[i as usize].map(f64::from);
                let mut used = vec![false; d.vertices.len()];
                for t in &d.triangles {
                    for &i in t {
                        used[i as usize] = true;
                    }
                }
                for (i, _) in used.iter().enumerate().filter(|(_, u)| **u) {
                    f(v(i as u32));
                }
                for t in &d.triangles {
                    let [a, b, c] = t.map(v);
                    let len = |p: [f64; 3], q: [f64; 3]| {
                        ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2))
                            .sqrt()
                    };
                    let n = intervals(len(a, b).max(len(b, c)).max(len(c, a)));
                    for i in 0..=n {
                        for j in 0..=(n - i) {
                            if (i == 0 && j == 0) || i == n || j == n {
                                continue;
                            }
                            let (u, w) = (i as f64 / n as f64, j as f64 / n as f64);
                            f(std::array::from_fn(|k| {
                                a[k] + (b[k] - a[k]) * u + (c[k] - a[k]) * w
                            }));
                        }
                    }
                }
            }
        }
    }
}

impl Shape {
    /// A box's full extents; `None` for any other shape.
    #[must_use]
    pub fn box_size(&self) -> Option<[f64; 3]> {
        match self {
            Shape::Box { size } => Some(*size),
            _ => None,
        }
    }
}
