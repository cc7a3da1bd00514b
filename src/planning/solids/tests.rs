use super::distance::{box_box_distance, segment_box_distance};
use super::*;
use crate::rng::Rng;
use parry3d::math::Rot3;
use parry3d::query::PointQuery;
use parry3d::shape::Capsule;

/// The upright box-box distance, over separated, overlapping and
/// crossing pairs, against an independent reference: the nearest of
/// every edge of each box to the other box (two convex boxes are
/// nearest, or meet, at an edge of one of them), by the segment-box
/// distance. Not against parry's cuboid-cuboid queries: `distance`
/// overstates some pairs by centimetres (dimforge/parry#431) and
/// `closest_points` by millimetres.
/// Points on the faces of the box of half extents `h` (centred at the
/// origin): an `(n + 1) x (n + 1)` grid on each face, edges included.
fn face_grid(h: Vector, n: usize) -> Vec<Vector> {
    let mut out = Vec::with_capacity(6 * (n + 1) * (n + 1));
    for axis in 0..3 {
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        for side in [-1.0f32, 1.0] {
            for i in 0..=n {
                for j in 0..=n {
                    let mut p = Vector::ZERO;
                    p[axis] = side * h[axis];
                    p[u] = h[u] * (2.0 * i as f32 / n as f32 - 1.0);
                    p[v] = h[v] * (2.0 * j as f32 / n as f32 - 1.0);
                    out.push(p);
                }
            }
        }
    }
    out
}

/// Boxes of any rotation: the edge-by-edge distance is never above a
/// dense sampling of either box's faces against the other (each
/// sample's distance exact, so the sampled minimum is above the truth
/// by at most a little), and within half a millimetre of it; 0 when a
/// sample of one lies inside the other.
#[test]
fn box_box_distance_is_the_nearest_of_dense_samples() {
    let mut rng = Rng::new(431);
    let mut r = |lo: f64, hi: f64| rng.uniform(lo, hi) as f32;
    let point_box = |p: Vector, h: Vector| (p.abs() - h).max(Vector::ZERO).length();
    let sampled = |ha: Vector, pa: &Pose, hb: Vector, pb: &Pose| {
        let to_b = pb.inv_mul(pa);
        face_grid(ha, 24)
            .into_iter()
            .map(|p| point_box(to_b.transform_point(p), hb))
            .fold(f32::INFINITY, f32::min)
    };
    let (mut apart, mut meeting) = (0, 0);
    for _ in 0..400 {
        let mut random_pose = |spread: f32| {
            let axis = Vector::new(r(-1.0, 1.0), r(-1.0, 1.0), r(-1.0, 1.0));
            let axis = if axis.length() > 1e-3 {
                axis.normalize()
            } else {
                Vector::Z
            };
            Pose::from_parts(
                Vector::new(r(-spread as f64, spread as f64), r(-0.1, 0.1), r(-0.1, 0.1)),
                Rot3::from_axis_angle(axis, r(-3.2, 3.2)),
            )
        };
        let (pa, pb) = (random_pose(0.0), random_pose(0.3));
        let ha = Vector::new(r(0.005, 0.08), r(0.005, 0.08), r(0.005, 0.08));
        let hb = Vector::new(r(0.005, 0.08), r(0.005, 0.08), r(0.005, 0.08));
        let ours = box_box_distance(ha, &pa, hb, &pb);
        let reference = sampled(ha, &pa, hb, &pb).min(sampled(hb, &pb, ha, &pa));
        if reference <= 0.0 {
            meeting += 1;
            assert_eq!(ours, 0.0, "{ha:?} {pa:?} {hb:?} {pb:?}");
        } else {
            apart += 1;
            assert!(
                ours <= reference + 1e-6 && ours >= reference - 5e-4,
                "{ours} against {reference}"
            );
        }
    }
    assert!(
        apart > 100 && meeting > 50,
        "{apart} apart, {meeting} meeting"
    );
}

/// A link (a capsule) against a cylinder at any rotation: what the
/// planner reads is never above the distance from points along the
/// link's axis to the cylinder (each exact) less the link's radius, a
/// sampled minimum that is itself at or above the truth.
#[test]
fn cylinder_clearance_never_overstates_the_gap() {
    let mut rng = Rng::new(36);
    let mut r = |lo: f64, hi: f64| rng.uniform(lo, hi) as f32;
    let mut worst = f32::NEG_INFINITY;
    for _ in 0..2000 {
        let axis = Vector::new(r(-1.0, 1.0), r(-1.0, 1.0), r(-1.0, 1.0));
        let axis = if axis.length() > 1e-3 {
            axis.normalize()
        } else {
            Vector::Z
        };
        let (o, radius, height) = random_cylinder(&mut r, true);
        let solid = Solid::from_obstacle(&o);
        let a = Vector::new(r(-0.3, 0.3), r(-0.3, 0.3), r(-0.3, 0.3));
        let b = a + axis * r(0.05, 0.4);
        let link = r(0.005, 0.03);
        let part = Part {
            kind: crate::planning::PartKind::UpperArm,
            shape: PartShape::Capsule(Capsule::new(a, b, link)),
            pose: Pose::IDENTITY,
        };
        let ours = distance(&part, &part.aabb(), &solid, 10.0);
        let to_cylinder = |p: Vector| {
            let local =
                crate::convert::obstacle_pose(&o, o.center, o.yaw_deg).inverse_transform_point(p);
            let radial = (local.x.hypot(local.y) - radius).max(0.0);
            let axial = (local.z.abs() - 0.5 * height).max(0.0);
            radial.hypot(axial)
        };
        let sampled = (0..=2000)
            .map(|k| to_cylinder(a + (b - a) * (k as f32 / 2000.0)))
            .fold(f32::INFINITY, f32::min);
        let reference = (sampled - link).max(0.0);
        worst = worst.max(ours - reference);
        assert!(
            ours <= reference + 1e-5,
            "{ours} above {reference}: {o:?} {a:?} {b:?}"
        );
    }
    assert!(
        worst > -0.002,
        "never within 2 mm of the reference: {worst}"
    );
}

/// A cylinder at the origin of radius 1-8 cm, height 2-20 cm and any
/// yaw, tilted any way when `tilted`, with its radius and height.
fn random_cylinder(r: &mut impl FnMut(f64, f64) -> f32, tilted: bool) -> (Obstacle, f32, f32) {
    let (radius, height) = (r(0.01, 0.08), r(0.02, 0.2));
    let yaw = f64::from(r(-180.0, 180.0));
    let tilt_deg = if tilted {
        [f64::from(r(-90.0, 90.0)), f64::from(r(-90.0, 90.0))]
    } else {
        [0.0; 2]
    };
    let o = Obstacle {
        center: [0.0, 0.0, 0.0],
        shape: ObstacleShape::Cylinder {
            radius: f64::from(radius),
            height: f64::from(height),
        },
        yaw_deg: yaw,
        tilt_deg,
        ..Obstacle::default()
    };
    (o, radius, height)
}

/// The carried body (turned about the vertical) beside, above and
/// below an upright cylinder: never above a dense sampling of the
/// cylinder's surface against the box (each point's distance exact),
/// and within the sampling's step of it.
#[test]
fn upright_body_to_cylinder_is_exact() {
    let mut rng = Rng::new(35);
    let mut r = |lo: f64, hi: f64| rng.uniform(lo, hi) as f32;
    let mut worst = 0.0f32;
    for _ in 0..400 {
        let (o, radius, height) = random_cylinder(&mut r, false);
        let solid = Solid::from_obstacle(&o);
        let h = Vector::new(r(0.01, 0.05), r(0.01, 0.05), r(0.01, 0.05));
        let pose = Pose::from_parts(
            Vector::new(r(-0.25, 0.25), r(-0.25, 0.25), r(-0.25, 0.25)),
            parry3d::math::Rot3::from_rotation_z(r(-3.2, 3.2)),
        );
        let part = Part {
            kind: crate::planning::PartKind::Body,
            shape: PartShape::Cuboid(Cuboid::new(h)),
            pose,
        };
        let ours = distance(&part, &part.aabb(), &solid, 10.0);
        let to_box = |p: Vector| {
            let p = pose.inverse_transform_point(p);
            segment_box_distance(p, p, h)
        };
        let (hh, mut sampled) = (0.5 * height, f32::INFINITY);
        for k in 0..720 {
            let (s, c) = (k as f32 * std::f32::consts::TAU / 720.0).sin_cos();
            for j in 0..=80 {
                let z = -hh + height * j as f32 / 80.0;
                sampled = sampled.min(to_box(Vector::new(radius * c, radius * s, z)));
            }
            for j in 0..=40 {
                let rho = radius * j as f32 / 40.0;
                for z in [-hh, hh] {
                    sampled = sampled.min(to_box(Vector::new(rho * c, rho * s, z)));
                }
            }
        }
        assert!(
            ours <= sampled + 1e-5,
            "{ours} above {sampled}: {o:?} {pose:?} {h:?}"
        );
        worst = worst.max(sampled - ours);
    }
    assert!(
        worst < 0.002,
        "the body's distance {worst} m under the sampled one"
    );
}

/// A link and the carried body against a mesh (an open one: its
/// surface alone) at any pose: the exact triangle distance is never
/// above a dense sampling of the part's surface against the triangles
/// (each exact), and within a millimetre of it.
#[test]
fn mesh_clearance_is_the_nearest_triangle() {
    use crate::scene::mesh;
    let mut rng = Rng::new(37);
    // A wavy open sheet of 200 triangles.
    let mut v = Vec::new();
    for i in 0..11 {
        for j in 0..11 {
            let (x, y) = (i as f32 * 0.02 - 0.1, j as f32 * 0.02 - 0.1);
            v.push([x, y, 0.02 * (8.0 * x).sin() * (6.0 * y).cos()]);
        }
    }
    let mut f = Vec::new();
    for i in 0..10u64 {
        for j in 0..10u64 {
            let k = i * 11 + j;
            f.push([k, k + 11, k + 12]);
            f.push([k, k + 12, k + 1]);
        }
    }
    let data = std::sync::Arc::new(mesh::from_triangles(&v, &f, [1.0; 3]).unwrap());
    assert!(!data.closed);
    let o = Obstacle {
        shape: ObstacleShape::Mesh(crate::scene::MeshRef {
            file: "sheet".into(),
            scale: [1.0; 3],
            data: Some(data),
            resolved: None,
        }),
        tilt_deg: [25.0, -10.0],
        yaw_deg: 40.0,
        ..Obstacle::default()
    };
    let solid = Solid::from_obstacle(&o);
    let SolidShape::Mesh(m) = &solid.shape else {
        panic!("a mesh");
    };
    let triangles: Vec<_> = (0..m.trimesh.num_triangles() as u32)
        .map(|i| m.trimesh.triangle(i).transformed(&solid.pose))
        .collect();
    let to_triangles = |p: Vector| {
        triangles
            .iter()
            .map(|t| (t.project_local_point(p, true).point - p).length())
            .fold(f32::INFINITY, f32::min)
    };
    let mut r = |lo: f64, hi: f64| rng.uniform(lo, hi) as f32;
    let mut near = 0;
    for case in 0..300 {
        let a = Vector::new(r(-0.15, 0.15), r(-0.15, 0.15), r(-0.08, 0.08));
        let (part, reference) = if case % 2 == 0 {
            let b = a + Vector::new(r(-0.1, 0.1), r(-0.1, 0.1), r(-0.1, 0.1));
            let link = r(0.005, 0.02);
            let part = Part {
                kind: crate::planning::PartKind::Forearm,
                shape: PartShape::Capsule(Capsule::new(a, b, link)),
                pose: Pose::IDENTITY,
            };
            let sampled = (0..=400)
                .map(|k| to_triangles(a + (b - a) * (k as f32 / 400.0)))
                .fold(f32::INFINITY, f32::min);
            (part, (sampled - link).max(0.0))
        } else {
            let h = Vector::new(r(0.01, 0.03), r(0.01, 0.03), r(0.01, 0.03));
            let pose = Pose::from_parts(a, Rot3::from_rotation_z(r(-3.0, 3.0)));
            let part = Part {
                kind: crate::planning::PartKind::Body,
                shape: PartShape::Cuboid(Cuboid::new(h)),
                pose,
            };
            let sampled = face_grid(h, 16)
                .into_iter()
                .map(|p| to_triangles(pose.transform_point(p)))
                .fold(f32::INFINITY, f32::min);
            (part, sampled)
        };
        let ours = distance(&part, &part.aabb(), &solid, 10.0);
        assert!(
            ours <= reference + 1e-5,
            "case {case}: {ours} above {reference}"
        );
        assert!(
            ours >= reference - 0.001 || reference > 0.5,
            "case {case}: {ours} far below {reference}"
        );
        near += usize::from(reference < 0.02);
    }
    assert!(near > 30, "{near} cases near the sheet");
}

#[test]
fn prism_distance_matches_an_edge_by_edge_reference() {
    let mut rng = Rng::new(11);
    let mut r = |lo: f64, hi: f64| rng.uniform(lo, hi) as f32;
    let mut overlapping = 0;
    for _ in 0..5000 {
        let ha = Vector::new(r(0.005, 0.2), r(0.005, 0.2), r(0.005, 0.2));
        let hb = Vector::new(r(0.005, 0.2), r(0.005, 0.2), r(0.005, 0.2));
        let pose = |x: f32, y: f32, z: f32, yaw: f32| {
            Pose::from_parts(
                Vector::new(x, y, z),
                parry3d::math::Rot3::from_rotation_z(yaw),
            )
        };
        let pa = pose(r(-0.3, 0.3), r(-0.3, 0.3), r(-0.3, 0.3), r(-3.2, 3.2));
        let pb = pose(r(-0.3, 0.3), r(-0.3, 0.3), r(-0.3, 0.3), r(-3.2, 3.2));
        let ours = prism_distance(ha, &pa, hb, &pb).expect("upright boxes");
        let edges_to = |h: Vector, p: &Pose, oh: Vector, op: &Pose| {
            let corner = |k: usize| {
                let s = |bit: usize| if k & bit != 0 { 1.0 } else { -1.0 };
                let local = Vector::new(s(1) * h.x, s(2) * h.y, s(4) * h.z);
                op.inverse_transform_point(p.transform_point(local))
            };
            let mut best = f32::INFINITY;
            for k in 0..8 {
                for bit in [1, 2, 4] {
                    if k & bit == 0 {
                        let d = segment_box_distance(corner(k), corner(k | bit), oh);
                        best = best.min(d);
                    }
                }
            }
            best
        };
        let reference = edges_to(ha, &pa, hb, &pb).min(edges_to(hb, &pb, ha, &pa));
        assert!(
            (ours - reference).abs() < 1e-4,
            "ours {ours} vs reference {reference}"
        );
        overlapping += usize::from(reference == 0.0);
    }
    assert!(overlapping > 100, "overlapping pairs are tested too");
    // A tilted box is left to parry.
    let tilted = Pose::from_parts(Vector::ZERO, parry3d::math::Rot3::from_rotation_x(0.3));
    assert!(prism_distance(Vector::ONE, &tilted, Vector::ONE, &Pose::IDENTITY).is_none());
}

/// The broad phase prunes only what cannot be nearer: the clearance
/// through the BVH equals the nearest of all solids, one by one, for a
/// loaded arm among voxels and turned boxes.
#[test]
fn bvh_clearance_equals_the_nearest_solid_checked_one_by_one() {
    use crate::kinematics::Joints;
    let geometry = crate::planning::arm_shape::tests::geometry();
    let mut rng = Rng::new(5);
    let mut parts = Vec::new();
    let mut near = 0;
    for _ in 0..300 {
        let n = 20 + (rng.uniform(0.0, 150.0) as usize);
        let solids: Vec<Solid> = (0..n)
            .map(|k| {
                let mut r = |lo: f64, hi: f64| rng.uniform(lo, hi) as f32;
                let at = Vector::new(r(-0.7, 0.7), r(-0.7, 0.7), r(0.0, 0.9));
                if k % 10 == 0 {
                    let half = Vector::new(r(0.01, 0.1), r(0.01, 0.1), r(0.01, 0.1));
                    let turn = parry3d::math::Rot3::from_rotation_z(r(-3.0, 3.0));
                    Solid::new(half, Pose::from_parts(at, turn))
                } else {
                    Solid::new(Vector::splat(0.005), Pose::from_translation(at))
                }
            })
            .collect();
        let set = SolidSet::of(&solids);
        let q = Joints::new(
            rng.uniform(-3.0, 3.0),
            rng.uniform(-0.5, 2.5),
            rng.uniform(-2.5, 2.5),
        );
        geometry.parts(q, &mut parts);
        let cap = 0.3;
        let fast = set.clearance(&parts, cap, TableRule::Ignore);
        let each = set.clearance_to(&parts, 0..n, cap);
        assert_eq!(fast, each, "q {q:?}, {n} solids");
        if each < 0.05 {
            near += 1;
        }
    }
    assert!(near > 30, "only {near} cases near a solid");
}

/// The segment-box distance never exceeds the true distance (nor
/// parry's GJK answer) and is within the sampling error of the true
/// one, found here by dense sampling of the segment (an upper bound).
#[test]
fn segment_box_distance_is_exact_and_never_above_the_truth() {
    let mut rng = Rng::new(9);
    let mut r = |lo: f64, hi: f64| rng.uniform(lo, hi) as f32;
    let mut touching = 0;
    for k in 0..3000 {
        let h = Vector::new(r(0.005, 0.2), r(0.005, 0.2), r(0.005, 0.2));
        let a = Vector::new(r(-0.5, 0.5), r(-0.5, 0.5), r(-0.5, 0.5));
        // Every third segment runs parallel to an axis, as links over
        // voxels often nearly do.
        let b = match k % 3 {
            0 => Vector::new(a.x, a.y, r(-0.5, 0.5)),
            _ => Vector::new(r(-0.5, 0.5), r(-0.5, 0.5), r(-0.5, 0.5)),
        };
        let ours = segment_box_distance(a, b, h);
        let sampled = (0..=20_000)
            .map(|k| {
                let p = a + (b - a) * (k as f32 / 20_000.0);
                (p.abs() - h).max(Vector::ZERO).length()
            })
            .fold(f32::INFINITY, f32::min);
        let seg = Capsule::new(a, b, 0.0);
        let parry =
            parry3d::query::distance(&Pose::IDENTITY, &seg, &Pose::IDENTITY, &Cuboid::new(h))
                .unwrap()
                .distance;
        assert!(ours <= sampled + 1e-6, "ours {ours} > sampled {sampled}");
        assert!(ours <= parry + 1e-6, "ours {ours} > parry {parry}");
        // Sampling every 1/20000 of a segment up to 1.7 m long
        // overshoots the minimum by at most 85 um.
        assert!(sampled - ours < 9e-5, "ours {ours} vs sampled {sampled}");
        if sampled == 0.0 {
            touching += 1;
            assert_eq!(ours, 0.0);
        }
    }
    assert!(touching > 100, "only {touching} segments touch their box");
}
