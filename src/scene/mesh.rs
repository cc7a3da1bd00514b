//! Triangle meshes of obstacles, read from STL (binary or ASCII) and OBJ
//! files with the `mesh-loader` crate, checked and made ready for the
//! twin: duplicate vertices merged, degenerate triangles dropped, and a
//! closed mesh turned outward so that its inside is known.

use rustc_hash::FxHashMap;
use std::collections::hash_map::Entry;
use std::path::Path;

/// Most triangles a mesh may have (after degenerate ones are dropped):
/// scanned and CAD objects have tens of thousands; every query against a
/// mesh walks a tree over them, and the sensor samples each.
pub const MAX_MESH_TRIANGLES: usize = 200_000;
/// A mesh file larger than this is refused before it is read (an ASCII
/// STL of [`MAX_MESH_TRIANGLES`] is about 50 MB).
pub const MAX_MESH_BYTES: u64 = 128 << 20;

/// A loaded mesh: its triangles, scaled into metres, in the shape's frame.
#[derive(Debug, Clone)]
pub struct MeshData {
    /// Distinct vertices, scaled.
    pub vertices: Vec<[f32; 3]>,
    /// The same vertices in the file's units, and the scale applied to
    /// them: a mesh drawn at another scale is [`MeshData::rescaled`] from
    /// these, exactly as the file read at that scale would be.
    pub raw: std::sync::Arc<Vec<[f32; 3]>>,
    /// The scale along x, y and z.
    pub scale: [f64; 3],
    /// Triangles as indices into `vertices`, none of zero area; for a
    /// closed mesh, each wound counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
    /// Whether the mesh is closed: every edge shared by exactly two
    /// triangles that cross it in opposite directions. A closed mesh is a
    /// solid (its inside is an obstacle too); an open one is a surface.
    pub closed: bool,
    /// Lowest corner of its bounding box, shape frame.
    pub lower: [f64; 3],
    /// Highest corner of its bounding box, shape frame.
    pub upper: [f64; 3],
    /// Area of its triangles, square metres.
    pub area: f64,
    /// What the planner builds of it once (its query tree), kept with it
    /// so that every solid of this mesh shares one.
    pub(crate) built: std::sync::OnceLock<std::sync::Arc<dyn std::any::Any + Send + Sync>>,
}

impl PartialEq for MeshData {
    fn eq(&self, other: &Self) -> bool {
        self.vertices == other.vertices
            && self.triangles == other.triangles
            && self.closed == other.closed
    }
}

/// Reads the mesh file `path` scaled by `scale` along the file's axes.
/// The error is one line, to follow the field it is about.
pub fn load(path: &Path, scale: [f64; 3]) -> Result<MeshData, String> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    if ext != "stl" && ext != "obj" {
        return Err(format!(
            "{}: not an STL or OBJ file (the name must end in .stl or .obj)",
            path.display()
        ));
    }
    let bytes = std::fs::metadata(path)
        .map_err(|e| format!("{}: cannot read: {e}", path.display()))?
        .len();
    if bytes > MAX_MESH_BYTES {
        return Err(format!(
            "{}: is {bytes} bytes; a mesh file is at most {MAX_MESH_BYTES}",
            path.display()
        ));
    }
    let loader = mesh_loader::Loader::default()
        .merge_meshes(true)
        .stl_parse_color(false);
    let scene = loader
        .load(path)
        .map_err(|e| format!("{}: cannot read as a mesh: {e}", path.display()))?;
    let mut vertices = Vec::new();
    let mut faces = Vec::new();
    for mesh in scene.meshes {
        let base = vertices.len() as u64;
        for f in &mesh.faces {
            if f.iter().any(|&i| i as usize >= mesh.vertices.len()) {
                return Err(format!(
                    "{}: a face names a vertex the file does not have",
                    path.display()
                ));
            }
            faces.push(f.map(|i| base + u64::from(i)));
        }
        vertices.extend(mesh.vertices);
    }
    from_triangles(&vertices, &faces, scale).map_err(|e| format!("{}: {e}", path.display()))
}

/// A mesh from raw vertices (file units) and faces, scaled; what [`load`]
/// does once the file is read.
pub fn from_triangles(
    vertices: &[[f32; 3]],
    faces: &[[u64; 3]],
    scale: [f64; 3],
) -> Result<MeshData, String> {
    if faces.is_empty() {
        return Err("has no triangles".into());
    }
    if let Some(k) = vertices
        .iter()
        .position(|v| v.iter().any(|c| !c.is_finite()))
    {
        return Err(format!("vertex {} is not finite: {:?}", k + 1, vertices[k]));
    }
    // Distinct vertices, by their coordinates' bits in the file's units
    // (so that any scale merges the same ones).
    let mut index: FxHashMap<[u32; 3], u32> = FxHashMap::default();
    let mut raw: Vec<[f32; 3]> = Vec::new();
    let mut remap = Vec::with_capacity(vertices.len());
    for v in vertices {
        let key = v.map(|c| if c == 0.0 { 0 } else { c.to_bits() });
        let id = match index.entry(key) {
            Entry::Occupied(e) => *e.get(),
            Entry::Vacant(e) => {
                raw.push(*v);
                *e.insert(raw.len() as u32 - 1)
            }
        };
        remap.push(id);
    }
    let merged = scaled(&raw, scale);
    let mut triangles: Vec<[u32; 3]> = Vec::with_capacity(faces.len());
    let mut area = 0.0;
    for f in faces {
        let t = f.map(|i| remap[i as usize]);
        let a = triangle_area(&merged, t);
        if a > 0.0 {
            triangles.push(t);
            area += a;
        }
    }
    if triangles.is_empty() {
        return Err(format!(
            "is degenerate: none of its {} triangles has an area",
            faces.len()
        ));
    }
    if triangles.len() > MAX_MESH_TRIANGLES {
        return Err(format!(
            "has {} triangles, at most {MAX_MESH_TRIANGLES}; simplify it (a mesh decimator keeps its shape in far fewer)",
            triangles.len()
        ));
    }
    let mut lower = [f64::INFINITY; 3];
    let mut upper = [f64::NEG_INFINITY; 3];
    for t in &triangles {
        for &i in t {
            for k in 0..3 {
                let c = f64::from(merged[i as usize][k]);
                lower[k] = lower[k].min(c);
                upper[k] = upper[k].max(c);
            }
        }
    }
    let closed = is_closed(&triangles);
    if closed && signed_volume(&merged, &triangles) < 0.0 {
        for t in &mut triangles {
            t.swap(1, 2);
        }
    }
    // Vertices that only degenerate triangles used stay: harmless.
    Ok(MeshData {
        vertices: merged,
        raw: std::sync::Arc::new(raw),
        scale,
        triangles,
        closed,
        lower,
        upper,
        area,
        built: std::sync::OnceLock::new(),
    })
}

/// `raw` times `scale`, as loading applies it.
fn scaled(raw: &[[f32; 3]], scale: [f64; 3]) -> Vec<[f32; 3]> {
    raw.iter()
        .map(|v| std::array::from_fn(|i| (f64::from(v[i]) * scale[i]) as f32))
        .collect()
}

impl MeshData {
    /// An FNV-1a hash of its vertices (in the file's units), scale and
    /// triangles, as 16 hex digits.
    #[must_use]
    pub fn fingerprint(&self) -> String {
        let mut bytes: Vec<u8> =
            Vec::with_capacity(12 * self.raw.len() + 12 * self.triangles.len());
        for v in self.raw.iter() {
            for c in v {
                bytes.extend_from_slice(&c.to_le_bytes());
            }
        }
        for k in self.scale {
            bytes.extend_from_slice(&k.to_le_bytes());
        }
        for t in &self.triangles {
            for i in t {
                bytes.extend_from_slice(&i.to_le_bytes());
            }
        }
        format!("{:016x}", crate::rng::fnv1a(&bytes))
    }

    /// The same mesh at `scale` (of the file's units), as reading the file
    /// at that scale gives it; an error if the scale leaves it no area.
    pub fn rescaled(&self, scale: [f64; 3]) -> Result<MeshData, String> {
        let faces: Vec<[u64; 3]> = self.triangles.iter().map(|t| t.map(u64::from)).collect();
        from_triangles(&self.raw, &faces, scale)
    }
}

fn triangle_area(v: &[[f32; 3]], t: [u32; 3]) -> f64 {
    let p = t.map(|i| v[i as usize].map(f64::from));
    let (u, w) = (sub(p[1], p[0]), sub(p[2], p[0]));
    let c = cross(u, w);
    0.5 * (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt()
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Every directed edge once, and its reverse once: a closed, consistently
/// wound, edge-manifold surface.
fn is_closed(triangles: &[[u32; 3]]) -> bool {
    let mut edges: FxHashMap<(u32, u32), u32> = FxHashMap::default();
    for t in triangles {
        for k in 0..3 {
            *edges.entry((t[k], t[(k + 1) % 3])).or_default() += 1;
        }
    }
    edges
        .iter()
        .all(|(&(a, b), &n)| n == 1 && edges.get(&(b, a)) == Some(&1))
}

/// The volume the triangles enclose, positive when they are wound
/// counter-clockwise seen from outside.
fn signed_volume(v: &[[f32; 3]], triangles: &[[u32; 3]]) -> f64 {
    triangles
        .iter()
        .map(|t| {
            let p = t.map(|i| v[i as usize].map(f64::from));
            let c = cross(p[1], p[2]);
            (p[0][0] * c[0] + p[0][1] * c[1] + p[0][2] * c[2]) / 6.0
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit cube's 12 triangles, wound `outward` or inward.
    fn cube(outward: bool) -> (Vec<[f32; 3]>, Vec<[u64; 3]>) {
        let v: Vec<[f32; 3]> = (0..8)
            .map(|i| [(i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32])
            .collect();
        let quads = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        let mut f = Vec::new();
        for q in quads {
            f.push([q[0], q[1], q[2]]);
            f.push([q[0], q[2], q[3]]);
        }
        if !outward {
            f.iter_mut().for_each(|t| t.swap(1, 2));
        }
        (v, f)
    }

    #[test]
    fn a_closed_mesh_is_known_closed_and_turned_outward() {
        for outward in [true, false] {
            let (v, f) = cube(outward);
            let m = from_triangles(&v, &f, [0.1; 3]).unwrap();
            assert!(m.closed);
            assert!((signed_volume(&m.vertices, &m.triangles) - 1e-3).abs() < 1e-9 * 1e2);
            assert!((m.area - 0.06).abs() < 1e-7, "{}", m.area);
            assert_eq!((m.lower, m.upper[0]), ([0.0; 3], 0.1f32 as f64));
        }
    }

    #[test]
    fn an_open_mesh_is_a_surface_and_degenerate_ones_are_refused() {
        let (v, mut f) = cube(true);
        f.pop();
        assert!(!from_triangles(&v, &f, [1.0; 3]).unwrap().closed);
        let flat = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]];
        let e = from_triangles(&flat, &[[0, 1, 2]], [1.0; 3]).unwrap_err();
        assert!(e.contains("degenerate"), "{e}");
        assert!(
            from_triangles(&flat, &[], [1.0; 3])
                .unwrap_err()
                .contains("no triangles")
        );
        let nan = [[0.0, 0.0, f32::NAN], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let e = from_triangles(&nan, &[[0, 1, 2]], [1.0; 3]).unwrap_err();
        assert!(e.contains("vertex 1 is not finite"), "{e}");
    }
}
