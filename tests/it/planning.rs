//! Planner correctness on small lattices: optimality against an independent
//! Dijkstra, D* Lite's repairs and MPAA*'s replans (each planner reused
//! across goals) against A* from scratch, sweep safety of every returned edge, and bounded failure on
//! unreachable goals.

use armtwin::kinematics::Joints;
use armtwin::planning::testing::{
    free_state, random_box, small_arm as arm, small_oracle as oracle, small_table as table,
};
use armtwin::planning::{
    ArmGeometry, Astar, CollisionOracle, Discovery, DstarLite, FreeSpaceTables, Goal, KnownWorld,
    Lattice, Mpaa, Outcome, Planner, StateId, path_cost,
};
use armtwin::rng::Rng;
use armtwin::scene::{Obstacle, Shape};

/// `goal` with its free-space table, searched towards `focus`, for the
/// oracle's arm (empty-handed, as the twin makes them).
fn with_table(o: &CollisionOracle, goal: Goal, focus: StateId) -> Goal {
    let table = FreeSpaceTables::new().table(
        o.lattice(),
        &o.empty_geometry(),
        &table(),
        o.margin(),
        goal.states(),
        focus,
    );
    goal.with_free_space(table)
}

/// Dijkstra from the `pathfinding` crate on the same graph, in integer
/// nanometres (it needs an `Ord` cost).
fn dijkstra_cost(o: &mut CollisionOracle, start: StateId, goal: &Goal) -> Option<f64> {
    let lattice = o.lattice().clone();
    let mut buf = Vec::new();
    let result = pathfinding::prelude::dijkstra(
        &start,
        |&s| {
            lattice.neighbors(s, &mut buf);
            buf.iter()
                .filter_map(|&n| {
                    let c = o.edge_cost(s, n);
                    c.is_finite().then(|| (n, (c * 1e9).round() as u64))
                })
                .collect::<Vec<_>>()
        },
        |s| goal.contains(*s),
    );
    result.map(|(_, c)| c as f64 * 1e-9)
}

#[test]
fn astar_dstar_lite_and_mpaa_are_optimal_against_dijkstra() {
    let mut rng = Rng::new(11);
    let mut compared = 0;
    for case in 0..12 {
        let mut o = oracle(case % 2 == 1);
        for _ in 0..(1 + case % 4) {
            let b = random_box(&mut rng);
            o.discover(&Discovery::Box(b));
        }
        let start = free_state(&mut o, &mut rng);
        let goal_states: Vec<StateId> = (0..2).map(|_| free_state(&mut o, &mut rng)).collect();
        let goal = Goal::new(o.lattice(), &goal_states);
        let reference = dijkstra_cost(&mut o, start, &goal);
        let lattice = o.lattice().clone();
        let mut astar = Astar::new(&lattice, goal.clone(), u64::MAX);
        let mut dstar = DstarLite::new(&lattice, goal.clone(), u64::MAX);
        let mut mpaa = Mpaa::new(&lattice, goal.clone(), u64::MAX);
        // Both planners that take the free-space table, with it.
        let tabled = with_table(&o, goal.clone(), start);
        let mut astar_t = Astar::new(&lattice, tabled.clone(), u64::MAX);
        let mut mpaa_t = Mpaa::new(&lattice, tabled, u64::MAX);
        let a = astar.plan(&mut o, start);
        let d = dstar.plan(&mut o, start);
        let m = mpaa.plan(&mut o, start);
        let at = astar_t.plan(&mut o, start);
        let mt = mpaa_t.plan(&mut o, start);
        match reference {
            Some(c) => {
                compared += 1;
                assert_eq!(a.outcome, Outcome::Found, "case {case}");
                assert_eq!(d.outcome, Outcome::Found, "case {case}");
                assert!(
                    (a.cost - c).abs() < 1e-6,
                    "case {case}: A* {} vs Dijkstra {c}",
                    a.cost
                );
                assert!(
                    (d.cost - c).abs() < 1e-6,
                    "case {case}: D* Lite {} vs Dijkstra {c}",
                    d.cost
                );
                assert!(
                    (m.cost - c).abs() < 1e-6,
                    "case {case}: MPAA* {} vs Dijkstra {c}",
                    m.cost
                );
                for (name, p) in [("A* with the table", &at), ("MPAA* with the table", &mt)] {
                    assert_eq!(p.outcome, Outcome::Found, "case {case}: {name}");
                    assert!(
                        (p.cost - c).abs() < 1e-6,
                        "case {case}: {name} {} vs Dijkstra {c}",
                        p.cost
                    );
                }
                for p in [&d, &m, &at, &mt] {
                    assert!((path_cost(&mut o, &p.path) - p.cost).abs() < 1e-9);
                    assert_eq!(p.path.first(), Some(&start));
                    assert!(goal.contains(*p.path.last().unwrap()));
                }
            }
            None => {
                assert_eq!(a.outcome, Outcome::Unreachable, "case {case}");
                assert_eq!(d.outcome, Outcome::Unreachable, "case {case}");
                assert_eq!(m.outcome, Outcome::Unreachable, "case {case}");
                assert_eq!(at.outcome, Outcome::Unreachable, "case {case}");
                assert_eq!(mt.outcome, Outcome::Unreachable, "case {case}");
            }
        }
    }
    assert!(
        compared >= 8,
        "most cases should have a path, got {compared}"
    );
}

#[test]
fn dstar_lite_repairs_match_astar_from_scratch() {
    let lattice = oracle(false).lattice().clone();
    incremental_replans_match_astar_from_scratch(
        &mut DstarLite::new(&lattice, Goal::default(), u64::MAX),
        false,
    );
}

/// MPAA*'s learned heuristic and kept paths give what A* from scratch
/// gives, replan after replan.
#[test]
fn mpaa_replans_match_astar_from_scratch() {
    let lattice = oracle(false).lattice().clone();
    incremental_replans_match_astar_from_scratch(
        &mut Mpaa::new(&lattice, Goal::default(), u64::MAX),
        false,
    );
}

/// The same with the free-space table as MPAA*'s heuristic: costs rise
/// and fall (freed voxels) under a heuristic that is exact in free space.
#[test]
fn mpaa_with_the_free_space_table_replans_as_astar_from_scratch() {
    let lattice = oracle(false).lattice().clone();
    incremental_replans_match_astar_from_scratch(
        &mut Mpaa::new(&lattice, Goal::default(), u64::MAX),
        true,
    );
}

fn incremental_replans_match_astar_from_scratch(dstar: &mut dyn Planner, free_space: bool) {
    let mut rng = Rng::new(23);
    // One planner for all cases, as a run keeps one for all its motions:
    // what it searched for the last goal must not leak into the next.
    for case in 0..6 {
        let mut o = oracle(false);
        let start = free_state(&mut o, &mut rng);
        let g = free_state(&mut o, &mut rng);
        let goal = Goal::new(o.lattice(), &[g]);
        let lattice = o.lattice().clone();
        if free_space {
            dstar.retarget(with_table(&o, goal.clone(), start));
        } else {
            dstar.retarget(goal.clone());
        }
        let mut astar = Astar::new(&lattice, goal.clone(), u64::MAX);
        let mut current = start;
        // Voxels known so far, some of which a later step frees again.
        let mut known_cells: Vec<[i32; 3]> = Vec::new();
        for step in 0..8 {
            let plan = dstar.plan(&mut o, current);
            let fresh = astar.plan(&mut o, current);
            assert_eq!(plan.outcome, fresh.outcome, "case {case} step {step}");
            if fresh.outcome != Outcome::Found {
                break;
            }
            assert!(
                (plan.cost - fresh.cost).abs() < 1e-9,
                "case {case} step {step}: {} {} vs A* {}",
                dstar.name(),
                plan.cost,
                fresh.cost
            );
            // Walk two steps, then reveal something near the path ahead:
            // a box, or voxels of one.
            current = plan.path[plan.path.len().min(3) - 1];
            let ahead = plan.path[(plan.path.len() / 2).max(1).min(plan.path.len() - 1)];
            let p = lattice.gripper(ahead);
            let changed = if step % 3 == 2 && !known_cells.is_empty() {
                // The occupancy map frees every other voxel known: costs fall.
                let freed: Vec<[i32; 3]> = known_cells.iter().copied().step_by(2).collect();
                known_cells.retain(|c| !freed.contains(c));
                o.discover(&Discovery::whole_voxels(0.02, Vec::new(), freed))
            } else if step % 3 == 0 {
                o.discover(&Discovery::Box(Obstacle {
                    center: [
                        p.x + rng.uniform(-0.05, 0.05),
                        p.y + rng.uniform(-0.05, 0.05),
                        p.z,
                    ],
                    shape: Shape::Box {
                        size: [0.06, 0.06, 0.06],
                    },
                    yaw_deg: 0.0,
                    ..Obstacle::default()
                }))
            } else {
                let v = 0.02;
                let k = |x: f64| (x / v).floor() as i32;
                let cells: Vec<[i32; 3]> = (-1..=1)
                    .flat_map(|dx| (-1..=1).map(move |dy| [k(p.x) + dx, k(p.y) + dy, k(p.z)]))
                    .collect();
                known_cells.extend(cells.iter().copied());
                o.discover(&Discovery::whole_voxels(v, cells, Vec::new()))
            };
            dstar.update(&mut o, &changed);
        }
    }
}

#[test]
fn every_edge_of_every_path_is_clear_when_checked_densely() {
    let mut rng = Rng::new(37);
    let mut edges = 0;
    for case in 0..24 {
        let mut o = oracle(case % 2 == 0);
        let start = free_state(&mut o, &mut rng);
        let g = free_state(&mut o, &mut rng);
        // A box right across the straight line, so that the path must
        // hug it, and a few more at random.
        let (pa, pb) = (o.lattice().gripper(start), o.lattice().gripper(g));
        let mid = nalgebra::center(&pa, &pb);
        let mut boxes = vec![Obstacle {
            center: [mid.x, mid.y, mid.z],
            shape: Shape::Box {
                size: [0.06, 0.06, 0.06],
            },
            yaw_deg: rng.uniform(0.0, 90.0),
            ..Obstacle::default()
        }];
        boxes.extend((0..2).map(|_| random_box(&mut rng)));
        for b in &boxes {
            o.discover(&Discovery::Box(b.clone()));
        }
        if !o.state_free(start) || !o.state_free(g) {
            continue;
        }
        let goal = Goal::new(o.lattice(), &[g]);
        let lattice = o.lattice().clone();
        let plan = DstarLite::new(&lattice, goal, u64::MAX).plan(&mut o, start);
        if plan.outcome != Outcome::Found {
            continue;
        }
        let geometry = o.geometry().clone();
        let solids = o.world().solids().to_vec();
        let mut parts = Vec::new();
        for w in plan.path.windows(2) {
            edges += 1;
            let (a, b) = (
                lattice.joints(w[0]).to_array(),
                lattice.joints(w[1]).to_array(),
            );
            let span = (0..3).map(|i| (b[i] - a[i]).abs()).fold(0.0, f64::max);
            let n = (span / 0.1f64.to_radians()).ceil() as usize;
            for k in 0..=n {
                let t = k as f64 / n as f64;
                let q = Joints::from_array(std::array::from_fn(|i| a[i] + t * (b[i] - a[i])));
                geometry.parts(q, &mut parts);
                for part in &parts {
                    for s in &solids {
                        let d = parry3d::query::distance(
                            &part.pose,
                            part.shape(),
                            &s.pose,
                            s.cuboid().unwrap(),
                        )
                        .unwrap()
                        .distance;
                        assert!(
                            d >= 0.01 - 1e-4,
                            "case {case}: {:?} {d} m from an obstacle at t = {t}",
                            part.kind
                        );
                    }
                    if part.kind != armtwin::planning::PartKind::Column {
                        assert!(
                            part.aabb().mins.z >= 0.01 - 1e-4,
                            "case {case}: {:?} below the table",
                            part.kind
                        );
                    }
                }
            }
        }
    }
    assert!(edges > 50, "checked {edges} edges");
}

#[test]
fn a_goal_behind_a_wall_is_unreachable_in_bounded_time() {
    let mut o = oracle(false);
    // A slab across the +y half, from 0.1 m off the base axis outwards:
    // the arm cannot fold inside 0.1 m within these limits, so no motion
    // from negative to positive yaw gets past it.
    o.discover(&Discovery::Box(Obstacle {
        center: [0.6, 0.0, 0.5],
        shape: Shape::Box {
            size: [1.0, 0.02, 2.0],
        },
        yaw_deg: 0.0,
        ..Obstacle::default()
    }));
    let lattice = o.lattice().clone();
    let d = lattice.dims();
    let start = lattice.id([1, d[1] / 2, d[2] / 2]);
    let goal_state = lattice.id([d[0] - 2, d[1] / 2, d[2] / 2]);
    assert!(o.state_free(start) && o.state_free(goal_state));
    let goal = Goal::new(&lattice, &[goal_state]);
    for mut planner in [
        Box::new(Astar::new(&lattice, goal.clone(), u64::MAX)) as Box<dyn Planner>,
        Box::new(DstarLite::new(&lattice, goal.clone(), u64::MAX)),
        Box::new(Mpaa::new(&lattice, goal.clone(), u64::MAX)),
    ] {
        let plan = planner.plan(&mut o, start);
        assert_eq!(plan.outcome, Outcome::Unreachable, "{}", planner.name());
        assert!(
            plan.expansions <= lattice.len() as u64,
            "{}: {}",
            planner.name(),
            plan.expansions
        );
    }
    // With an expansion limit, it gives up instead.
    let plan = Astar::new(&lattice, goal, 100).plan(&mut o, start);
    assert_eq!(plan.outcome, Outcome::GaveUp);
    assert_eq!(plan.expansions, 100);
}

/// A discovery that wrecks most of the search (a big box across the path
/// right after the first plan) is answered by a fresh search, not a repair;
/// the result is the same optimum as A*'s.
#[test]
fn dstar_lite_restarts_when_a_repair_would_cost_more() {
    let mut rng = Rng::new(5);
    let mut restarted = 0;
    for _ in 0..6 {
        let mut o = oracle(false);
        let start = free_state(&mut o, &mut rng);
        let g = free_state(&mut o, &mut rng);
        let goal = Goal::new(o.lattice(), &[g]);
        let lattice = o.lattice().clone();
        let mut dstar = DstarLite::new(&lattice, goal.clone(), u64::MAX);
        let first = dstar.plan(&mut o, start);
        if first.outcome != Outcome::Found || first.path.len() < 6 {
            continue;
        }
        let p = lattice.gripper(first.path[first.path.len() / 2]);
        let changes = o.discover(&Discovery::Box(Obstacle {
            center: [p.x, p.y, p.z],
            shape: Shape::Box {
                size: [0.25, 0.25, 0.25],
            },
            yaw_deg: 0.0,
            ..Obstacle::default()
        }));
        dstar.update(&mut o, &changes);
        let repaired = dstar.plan(&mut o, start);
        let fresh = Astar::new(&lattice, goal, u64::MAX).plan(&mut o, start);
        assert_eq!(repaired.outcome, fresh.outcome);
        if fresh.outcome == Outcome::Found {
            assert!((repaired.cost - fresh.cost).abs() < 1e-9);
        }
        restarted += dstar.restarts();
    }
    assert!(restarted >= 1, "no big discovery triggered a fresh search");
}

/// A goal walled in on every side (the states two steps around it
/// removed, as the contact sensor removes them) while it and its
/// neighbours stay free: MPAA* proves it unreachable from the goal's small
/// side, where A* exhausts everything the start can reach.
#[test]
fn mpaa_proves_a_walled_in_goal_unreachable_from_its_side() {
    let arm = arm();
    let lattice = Lattice::new(
        &arm,
        [2f64.to_radians(), 2f64.to_radians(), 3f64.to_radians()],
    );
    let geometry = ArmGeometry::new(&arm, 0.05);
    let mut o = CollisionOracle::new(lattice.clone(), geometry, KnownWorld::new(&table()), 0.01);
    let d = lattice.dims();
    let c = [d[0] / 2, d[1] / 2, d[2] / 2];
    let goal_state = lattice.id(c);
    let around = |r: usize| {
        let mut out = Vec::new();
        for x in c[0] - r..=c[0] + r {
            for y in c[1] - r..=c[1] + r {
                for z in c[2] - r..=c[2] + r {
                    let ring = [x.abs_diff(c[0]), y.abs_diff(c[1]), z.abs_diff(c[2])];
                    if ring.into_iter().max() == Some(r) {
                        out.push(lattice.id([x, y, z]));
                    }
                }
            }
        }
        out
    };
    for s in around(2) {
        o.block(s);
    }
    assert!(o.state_free(goal_state) && around(1).into_iter().all(|s| o.state_free(s)));
    let start = lattice.id([2, d[1] / 2, d[2] / 2]);
    assert!(o.state_free(start));
    let goal = Goal::new(&lattice, &[goal_state]);
    let a = Astar::new(&lattice, goal.clone(), u64::MAX).plan(&mut o, start);
    let m = Mpaa::new(&lattice, goal, u64::MAX).plan(&mut o, start);
    assert_eq!(a.outcome, Outcome::Unreachable);
    assert_eq!(m.outcome, Outcome::Unreachable);
    assert!(
        m.expansions * 10 < a.expansions,
        "MPAA* {} against A* {} expansions",
        m.expansions,
        a.expansions
    );
}

/// Freeing voxels leaves the oracle exactly where one that was never told
/// of them stands: the same clearances, the same free states and edges,
/// for the empty and the loaded arm alike, whatever had been asked before.
#[test]
fn freed_voxels_leave_the_oracle_as_if_never_seen() {
    let mut rng = Rng::new(41);
    let mut unblocked = 0;
    let v = 0.02;
    let k = |x: f64| (x / v).floor() as i32;
    for case in 0..12 {
        let mut freed = oracle(case % 2 == 1);
        let mut fresh = oracle(case % 2 == 1);
        // A slab of voxels in front of the arm, asked about from all around.
        let (x, y, z) = (k(rng.uniform(0.3, 0.5)), k(rng.uniform(-0.2, 0.2)), k(0.1));
        let cells: Vec<[i32; 3]> = (0..4)
            .flat_map(|dx| {
                (0..5).flat_map(move |dy| (0..3).map(move |dz| [x + dx, y + dy, z + dz]))
            })
            .collect();
        freed.discover(&Discovery::whole_voxels(v, cells.clone(), Vec::new()));
        let states: Vec<StateId> = (0..400)
            .map(|_| (rng.next_u64() % freed.lattice().len() as u64) as StateId)
            .collect();
        let mut neighbors = Vec::new();
        for &s in &states {
            freed.lattice().neighbors(s, &mut neighbors);
            for &n in &neighbors {
                freed.edge_free(s, n);
            }
        }
        // Free the far half of the slab and every third voxel of the rest.
        let gone: Vec<[i32; 3]> = cells
            .iter()
            .enumerate()
            .filter(|(i, c)| c[0] >= x + 2 || i % 3 == 0)
            .map(|(_, c)| *c)
            .collect();
        let kept: Vec<[i32; 3]> = cells
            .iter()
            .copied()
            .filter(|c| !gone.contains(c))
            .collect();
        let changes = freed.discover(&Discovery::whole_voxels(v, Vec::new(), gone));
        assert!(changes.iter().all(|c| c.is_decrease()), "case {case}");
        unblocked += changes.len();
        fresh.discover(&Discovery::whole_voxels(v, kept, Vec::new()));
        let mut compared = 0;
        for &s in &states {
            assert_eq!(
                freed.state_free(s),
                fresh.state_free(s),
                "case {case} state {s}"
            );
            let (a, b) = (freed.clearance(s), fresh.clearance(s));
            assert!((a - b).abs() < 1e-5, "case {case} state {s}: {a} vs {b}");
            freed.lattice().neighbors(s, &mut neighbors);
            for &n in &neighbors {
                assert_eq!(
                    freed.edge_free(s, n),
                    fresh.edge_free(s, n),
                    "case {case} edge {s}-{n}"
                );
                compared += 1;
            }
        }
        assert!(compared > 1000, "case {case}: {compared} edges");
    }
    assert!(unblocked > 0, "no edge was unblocked: nothing was checked");
}

/// The free-space table against Dijkstra on the table-only lattice: exact
/// where a search from the focus can need it (`f = cost + bound to the
/// focus` within 1.5 times the focus's cost), a lower bound everywhere,
/// consistent on every free edge, and the same whatever order it is asked
/// in (so a sweep's threads may share it).
#[test]
fn the_free_space_table_is_exact_near_the_way_and_a_consistent_bound_beyond() {
    let mut rng = Rng::new(5);
    let mut o = oracle(false);
    let lattice = o.lattice().clone();
    let n = lattice.len() as StateId;
    let mut exact_checked = 0;
    for case in 0..4 {
        let focus = free_state(&mut o, &mut rng);
        let g = free_state(&mut o, &mut rng);
        let goal = Goal::new(&lattice, &[g]);
        let mut buf = Vec::new();
        let reference = pathfinding::prelude::dijkstra_all(&g, |&s| {
            lattice.neighbors(s, &mut buf);
            buf.iter()
                .filter_map(|&t| {
                    let c = o.edge_cost(s, t);
                    c.is_finite().then(|| (t, (c * 1e12).round() as u64))
                })
                .collect::<Vec<_>>()
        });
        let truth = |s: StateId| match reference.get(&s) {
            _ if s == g => 0.0,
            Some(&(_, c)) => c as f64 * 1e-12,
            None => f64::INFINITY,
        };
        let Some(limit) = reference.get(&focus).map(|&(_, c)| 1.5 * c as f64 * 1e-12) else {
            continue;
        };
        let forward = with_table(&o, goal.clone(), focus);
        let backward = with_table(&o, goal.clone(), focus);
        let values: Vec<f64> = (0..n).map(|s| forward.cost_to_go(&lattice, s)).collect();
        for s in (0..n).rev() {
            assert_eq!(
                backward.cost_to_go(&lattice, s).to_bits(),
                values[s as usize].to_bits(),
                "case {case}: state {s} answered differently when asked in another order"
            );
        }
        for s in 0..n {
            if !o.state_free(s) {
                continue;
            }
            let (t, d) = (values[s as usize], truth(s));
            assert!(
                t <= d + 1e-9,
                "case {case}: state {s}: {t} above the free cost {d}"
            );
            if d + lattice.cost_lower_bound(s, focus) < limit - 1e-9 {
                assert!(
                    (t - d).abs() < 1e-9,
                    "case {case}: state {s}: {t} not exact ({d})"
                );
                exact_checked += 1;
            }
            lattice.neighbors(s, &mut buf);
            for &u in &buf {
                let c = o.edge_cost(s, u);
                if c.is_finite() {
                    let tu = values[u as usize];
                    assert!(
                        t <= c + tu + 1e-9,
                        "case {case}: edge {s}-{u}: {t} > {c} + {tu}"
                    );
                }
            }
        }
    }
    assert!(
        exact_checked > 100,
        "only {exact_checked} states checked exact"
    );
}

/// The fixture that draws a free state finds the only one left, and ends
/// (with a panic naming itself) when none is: it used to draw for ever.
#[test]
fn free_state_finds_the_last_free_state_and_ends_when_none_is() {
    let mut o = oracle(false);
    let n = o.lattice().len() as StateId;
    let keep = (n / 3..n).find(|&s| o.state_free(s)).expect("a free state");
    for s in (0..n).filter(|&s| s != keep) {
        let _ = o.block(s);
    }
    let mut rng = Rng::new(1);
    assert_eq!(free_state(&mut o, &mut rng), keep);
    let _ = o.block(keep);
    let none = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        free_state(&mut o, &mut rng)
    }));
    let message = none.expect_err("no state is free");
    let text = (message.downcast_ref::<String>().cloned())
        .or_else(|| message.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_default();
    assert!(text.contains("no state of the lattice is free"), "{text}");
}
