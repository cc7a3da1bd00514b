//! The Rapier world of the twin: table, arm multibody with joint motors,
//! the carried body and the hidden obstacles (fixed bodies, or kinematic
//! ones driven along their paths when they move, appear or vanish).
//!
//! The arm is a multibody (reduced coordinates) rooted at a fixed base:
//! yaw, shoulder and elbow joints, then a tool joint whose motor keeps the
//! suction tool pointing straight down. Collision groups decide what counts
//! as a collision: an arm link or the body touching an obstacle, or an arm
//! link touching the table. The body resting on the table, the tool
//! touching the body and the column standing on the table do not count.

use super::mesh_pairs::MeshPairs;
use crate::convert::{to_glam, to_point, vec_to_glam};
use crate::kinematics::Joints;
use crate::planning::ArmGeometry;
use crate::scene::{Obstacle, Scene, Shape, Table};
use nalgebra::{Point3, Vector3};
use rapier3d::prelude::*;
use std::sync::Mutex;

/// Motor stiffness (acceleration-based motors: per unit inertia), with
/// critical damping and velocity feed-forward. At 1e5 this arm lagged up
/// to about 4 mm at the corners of the seed scene's path; 4e5 kept the
/// lag under 2 mm with 4 solver iterations a step, and 1.6e6 does with
/// the default 2, in 0.69x the time (docs/benchmarks.md, "What the
/// physics costs").
const MOTOR_STIFFNESS: f32 = 1.6e6;
/// How near (radians) a joint comes to a limit before its hard stop is
/// on, beyond [`STOP_STEPS`] steps at the joint's speed: a joint's speed
/// changes by far less than that in a step.
const STOP_BAND: f32 = 0.05;
/// Steps' worth of a joint's turning at its current speed that its hard
/// stop is on before a limit.
const STOP_STEPS: f32 = 4.0;
/// The index of a revolute joint's angle among a joint's six coordinates
/// and axes.
const ANG_X: usize = JointAxis::AngX as usize;
/// Link density, kg/m^3 (hollow aluminium tubes, roughly).
pub const LINK_DENSITY: f32 = 1500.0;

const TABLE: Group = Group::GROUP_1;
const LINK: Group = Group::GROUP_2;
const COLUMN: Group = Group::GROUP_3;
const BODY: Group = Group::GROUP_4;
const OBSTACLE: Group = Group::GROUP_5;

fn groups(member: Group, filter: Group) -> InteractionGroups {
    InteractionGroups::new(member, filter, InteractionTestMode::And)
}

/// A collision that counts: which kinds of colliders touched, and when.
#[derive(Debug, Clone, PartialEq)]
pub struct Collision {
    /// What of ours touched (`arm`, `column`, `body`).
    pub ours: &'static str,
    /// What it touched (`obstacle`, `table`).
    pub theirs: &'static str,
    /// Simulated time of the contact's start, seconds.
    pub time_s: f64,
}

/// Watches the collider pairs whose contact would be a collision. Rapier
/// reports a pair as soon as it has speculative contacts (within its
/// prediction distance, which grows with speed), so a report only puts the
/// pair on watch; it counts once its contacts really touch.
#[derive(Default)]
struct CollisionWatch {
    started: Mutex<Vec<Watched>>,
}

/// A pair under watch.
#[derive(Debug, Clone, Copy)]
struct Watched {
    colliders: (ColliderHandle, ColliderHandle),
    ours: &'static str,
    theirs: &'static str,
}

/// Contacts deeper than this (metres of separation or less) are touching.
const TOUCH: f32 = 1e-4;

fn kind(g: Group) -> &'static str {
    if g.contains(TABLE) {
        "table"
    } else if g.contains(OBSTACLE) {
        "obstacle"
    } else if g.contains(BODY) {
        "body"
    } else if g.contains(COLUMN) {
        "column"
    } else {
        "arm"
    }
}

impl EventHandler for CollisionWatch {
    fn handle_collision_event(
        &self,
        _bodies: &RigidBodySet,
        colliders: &ColliderSet,
        event: CollisionEvent,
        _pair: Option<&ContactPair>,
    ) {
        let CollisionEvent::Started(h1, h2, _) = event else {
            // A pair that stops touching stays on watch until `settle_watch`
            // drops it; nothing to do here.
            return;
        };
        let (Some(c1), Some(c2)) = (colliders.get(h1), colliders.get(h2)) else {
            return;
        };
        let (g1, g2) = (
            c1.collision_groups().memberships,
            c2.collision_groups().memberships,
        );
        let (ours, theirs) = if g1.intersects(OBSTACLE | TABLE) {
            (g2, g1)
        } else {
            (g1, g2)
        };
        let counts = (theirs.contains(OBSTACLE) && ours.intersects(LINK | COLUMN | BODY))
            || (theirs.contains(TABLE) && ours.contains(LINK));
        if counts && let Ok(mut started) = self.started.lock() {
            started.push(Watched {
                colliders: (h1, h2),
                ours: kind(ours),
                theirs: kind(theirs),
            });
        }
    }

    fn handle_contact_force_event(
        &self,
        _dt: Real,
        _bodies: &RigidBodySet,
        _colliders: &ColliderSet,
        _pair: &ContactPair,
        _total_force_magnitude: Real,
    ) {
    }

    fn handle_soft_body_tear_event(&self, _soft: &SoftBodySet, _event: &SoftBodyTearEvent) {}
}

/// An obstacle with a motion, as a kinematic body.
struct MovingObstacle {
    obstacle: Obstacle,
    body: RigidBodyHandle,
    collider: ColliderHandle,
}

/// Where `o`'s path puts it at simulated time `t`, as a pose.
fn obstacle_pose(o: &Obstacle, t: f64) -> Pose {
    let (center, yaw_deg) = o.placed_at(t);
    crate::convert::obstacle_pose(o, center, yaw_deg)
}

/// The collider of obstacle `o`'s shape, in its own frame; `None` for a
/// mesh whose file was never read (validation keeps those out of a run).
fn obstacle_collider(o: &Obstacle) -> Option<ColliderBuilder> {
    Some(match &o.shape {
        Shape::Box { size } => {
            let h = size.map(|v| (0.5 * v) as f32);
            ColliderBuilder::cuboid(h[0], h[1], h[2])
        }
        Shape::Sphere { radius } => ColliderBuilder::ball(*radius as f32),
        Shape::Capsule { radius, height } => {
            ColliderBuilder::capsule_z(0.5 * *height as f32, *radius as f32)
        }
        // Rapier's cylinders stand along y: turned onto the shape's z.
        Shape::Cylinder { radius, height } => ColliderBuilder::cylinder(
            0.5 * *height as f32,
            *radius as f32,
        )
        .rotation(Vector::new(std::f32::consts::FRAC_PI_2, 0.0, 0.0)),
        Shape::Mesh(m) => {
            let mesh = crate::planning::solids::mesh_solid(m.data.as_ref()?);
            ColliderBuilder::new(SharedShape::new(mesh.trimesh.clone()))
        }
    })
}

/// The twin's physical world.
pub struct TwinWorld {
    world: PhysicsWorld,
    multibody: MultibodyJointHandle,
    /// Multibody link ids of the yaw, shoulder, elbow and tool joints.
    links: [usize; 4],
    tool: RigidBodyHandle,
    body: RigidBodyHandle,
    body_half: Vector3<f64>,
    grasp: Option<ImpulseJointHandle>,
    events: CollisionWatch,
    /// Spares Rapier the contacts of parts far from a mesh obstacle.
    mesh_pairs: MeshPairs,
    /// Pairs on watch, and whether each touches now.
    watched: Vec<(Watched, bool)>,
    collisions: Vec<Collision>,
    steps: u64,
    /// The obstacles that move, appear or vanish (kinematic bodies).
    moving: Vec<MovingObstacle>,
    /// The motors' stiffness: [`MOTOR_STIFFNESS`] times the scene's
    /// `arm.motor_stiffness_scale`.
    stiffness: f32,
    /// Physics steps per simulated second (the scene's `physics.rate_hz`).
    rate_hz: u32,
}

impl TwinWorld {
    /// Builds the world of `scene`: the arm at joints `home`, the body
    /// resting on the table centred at `body_at` (table x, y), and the
    /// hidden `obstacles`.
    #[must_use]
    pub fn new(
        scene: &Scene,
        geometry: &ArmGeometry,
        home: Joints,
        body_at: [f64; 2],
        obstacles: &[Obstacle],
    ) -> Self {
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::new(0.0, 0.0, -9.81);
        let rate_hz = scene.physics.rate_hz;
        world.integration_parameters.dt = 1.0 / rate_hz as f32;
        // Rapier reuses a pair's contacts until the pair has moved 5 cm
        // relative to each other: the collision watch then reads a stale
        // separation, and a box grazing the held arm went uncounted. Exact
        // contacts every step cost 1.01x a sweep.
        world.integration_parameters.contact_recycling = false;
        world.integration_parameters.num_solver_iterations = scene.physics.solver_iterations;
        world.integration_parameters.num_internal_pgs_iterations = scene.physics.pgs_iterations;

        add_table(&mut world, &scene.table);
        let mut moving = Vec::new();
        for o in obstacles {
            let Some(collider) = obstacle_collider(o) else {
                continue;
            };
            let mut collider = collider
                .collision_groups(groups(OBSTACLE, LINK | COLUMN | BODY))
                .active_events(ActiveEvents::COLLISION_EVENTS);
            if matches!(o.shape, Shape::Mesh(_)) {
                collider = collider.active_hooks(ActiveHooks::FILTER_CONTACT_PAIRS);
            }
            if !o.is_moving() {
                let fixed = if o.tilt_deg == [0.0; 2] {
                    RigidBodyBuilder::fixed()
                        .translation(to_glam(&Point3::from(o.center)))
                        .rotation(Vector::new(0.0, 0.0, o.yaw_deg.to_radians() as f32))
                } else {
                    RigidBodyBuilder::fixed().pose(obstacle_pose(o, 0.0))
                };
                world.insert(fixed, collider);
                continue;
            }
            let (body, collider) = world.insert(
                RigidBodyBuilder::kinematic_position_based().pose(obstacle_pose(o, 0.0)),
                collider.enabled(o.is_present(0.0)),
            );
            moving.push(MovingObstacle {
                obstacle: o.clone(),
                body,
                collider,
            });
        }

        let (multibody, links, tool) = add_arm(&mut world, geometry, home);

        let half = Vector3::from(scene.body.size) * 0.5;
        let volume = (8.0 * half.x * half.y * half.z) as f32;
        let body = world
            .insert(
                RigidBodyBuilder::dynamic()
                    .translation(to_glam(&Point3::new(body_at[0], body_at[1], half.z)))
                    .can_sleep(false),
                ColliderBuilder::cuboid(half.x as f32, half.y as f32, half.z as f32)
                    .density(scene.body.mass as f32 / volume)
                    .friction(scene.body.friction as f32)
                    .collision_groups(groups(BODY, TABLE | LINK | COLUMN | OBSTACLE))
                    .active_events(ActiveEvents::COLLISION_EVENTS),
            )
            .0;

        let mesh_pairs = MeshPairs::new(world.integration_parameters.prediction_distance());
        Self {
            world,
            multibody,
            links,
            tool,
            body,
            body_half: half,
            grasp: None,
            events: CollisionWatch::default(),
            mesh_pairs,
            watched: Vec::new(),
            collisions: Vec::new(),
            steps: 0,
            moving,
            stiffness: MOTOR_STIFFNESS * scene.arm.motor_stiffness_scale as f32,
            rate_hz,
        }
    }

    /// Sets the joint motors' targets: position and velocity (feed-forward)
    /// per joint; the tool joint follows to keep the tool vertical.
    pub fn set_targets(&mut self, q: Joints, qdot: Joints) {
        let targets = [
            (q.yaw, qdot.yaw),
            (q.shoulder, qdot.shoulder),
            (q.elbow, qdot.elbow),
            (-(q.shoulder + q.elbow), -(qdot.shoulder + qdot.elbow)),
        ];
        let damping = 2.0 * self.stiffness.sqrt();
        if let Some((mb, _)) = self.world.multibody_joints.get_mut(self.multibody) {
            for (link, (p, v)) in self.links.iter().zip(targets) {
                if let Some(l) = mb.link_mut(*link) {
                    l.joint.data.set_motor(
                        JointAxis::AngX,
                        p as f32,
                        v as f32,
                        self.stiffness,
                        damping,
                    );
                }
            }
        }
    }

    /// One physics step. Moving obstacles are driven to where they are
    /// at the step's end, so that Rapier gives them the velocity of their
    /// path and a touch is a contact like any other; one that is not
    /// there then has its collider off (and still moves along, so that it
    /// does not jump when it appears).
    pub fn step(&mut self) {
        let end = (self.steps + 1) as f64 / f64::from(self.rate_hz);
        for m in &self.moving {
            if let Some(rb) = self.world.bodies.get_mut(m.body) {
                rb.set_next_kinematic_position(obstacle_pose(&m.obstacle, end));
            }
            let present = m.obstacle.is_present(end);
            // `get_mut` marks a collider changed: only when it does change.
            let flips = self
                .world
                .colliders
                .get(m.collider)
                .is_some_and(|c| c.is_enabled() != present);
            if flips && let Some(c) = self.world.colliders.get_mut(m.collider) {
                c.set_enabled(present);
            }
        }
        self.arm_stops_near_limits();
        self.world.step_with_events(&self.mesh_pairs, &self.events);
        self.steps += 1;
        if let Ok(mut started) = self.events.started.lock() {
            for w in started.drain(..) {
                let known = self.watched.iter().any(|(v, _)| v.colliders == w.colliders);
                if !known {
                    self.watched.push((w, false));
                }
            }
        }
        let now = self.time();
        let world = &self.world;
        self.watched.retain_mut(|(w, touching)| {
            let Some(pair) = world.contact_pair(w.colliders.0, w.colliders.1) else {
                // The pair left the narrow phase: it is far apart now.
                return false;
            };
            let touches = min_distance(pair) <= TOUCH;
            if touches && !*touching {
                self.collisions.push(Collision {
                    ours: w.ours,
                    theirs: w.theirs,
                    time_s: now,
                });
            }
            *touching = touches;
            true
        });
    }

    /// Turns each joint's hard stop on only while the joint could reach a
    /// limit within this step. Rapier builds a multibody limit's
    /// constraint at every step whether or not it can act (with zero
    /// impulse bounds inside the range), and a motor's target velocity is
    /// clamped by the limit only when it is within a step of it: away from
    /// its limits a joint moves exactly as with the stop on, and each step
    /// solves four fewer constraint rows (docs/benchmarks.md, "What the
    /// physics costs").
    fn arm_stops_near_limits(&mut self) {
        let dt = self.world.integration_parameters.dt;
        let Some((mb, _)) = self.world.multibody_joints.get_mut(self.multibody) else {
            return;
        };
        let speeds = self.links.map(|link| {
            mb.link(link)
                .map_or(f32::INFINITY, |l| mb.joint_velocity(l).amax())
        });
        for (&link, speed) in self.links.iter().zip(speeds) {
            if let Some(l) = mb.link_mut(link) {
                let at = l.joint.coords()[ANG_X];
                let data = &mut l.joint.data;
                let limit = data.limits[ANG_X];
                let band = STOP_BAND + STOP_STEPS * speed * dt;
                let near = at - limit.min < band || limit.max - at < band;
                data.limit_axes.set(JointAxesMask::ANG_X, near);
            }
        }
    }

    /// Simulated time so far, seconds.
    pub fn time(&self) -> f64 {
        self.steps as f64 / f64::from(self.rate_hz)
    }

    /// The length of one physics step, simulated seconds.
    pub fn dt(&self) -> f64 {
        1.0 / f64::from(self.rate_hz)
    }

    /// Physics steps per simulated second.
    pub fn rate_hz(&self) -> u32 {
        self.rate_hz
    }

    /// The arm's actual joint angles (yaw, shoulder, elbow).
    pub fn joints(&self) -> Joints {
        let Some(mb) = self
            .world
            .multibody_joints
            .get(self.multibody)
            .map(|(m, _)| m)
        else {
            return Joints::new(f64::NAN, f64::NAN, f64::NAN);
        };
        let angle = |i: usize| {
            mb.link(self.links[i])
                .map_or(f64::NAN, |l| l.joint().coords()[3] as f64)
        };
        Joints::new(angle(0), angle(1), angle(2))
    }

    /// The tool tip (the suction cup), table frame.
    pub fn tool_tip(&self, geometry: &ArmGeometry) -> Point3<f64> {
        let rb = &self.world.bodies[self.tool];
        let local = Vector::new(0.0, 0.0, -(geometry.tool_length as f32));
        to_point(rb.position().transform_point(local))
    }

    /// The body's centre and yaw.
    pub fn body_pose(&self) -> (Point3<f64>, f64) {
        let rb = &self.world.bodies[self.body];
        let (axis, angle) = rb.rotation().to_axis_angle();
        (to_point(rb.translation()), (axis.z * angle) as f64)
    }

    /// Half extents of the body.
    pub fn body_half_extents(&self) -> [f64; 3] {
        self.body_half.into()
    }

    /// Grasps the body: a fixed joint (the suction cup) between the tool
    /// and the body as they are now.
    pub fn grasp(&mut self) {
        if self.grasp.is_some() {
            return;
        }
        let tool = *self.world.bodies[self.tool].position();
        let body = *self.world.bodies[self.body].position();
        let joint = FixedJointBuilder::new()
            .local_frame1(tool.inverse() * body)
            .local_frame2(Pose::IDENTITY)
            .contacts_enabled(false);
        self.grasp = Some(self.world.insert_impulse_joint(self.tool, self.body, joint));
    }

    /// Releases the body.
    pub fn release(&mut self) {
        if let Some(h) = self.grasp.take() {
            self.world.remove_impulse_joint(h);
        }
    }

    /// Collisions counted so far.
    pub fn collisions(&self) -> &[Collision] {
        &self.collisions
    }

    /// The least distance now between the arm (its links and column, and
    /// the body while it is carried) and an obstacle that moves and is
    /// present, metres; `None` when no such obstacle is present. Only
    /// pairs whose bounding boxes come within `within` are measured: the
    /// answer is exact below `within`, and infinite when nothing is.
    pub fn moving_separation(&self, within: f64) -> Option<f64> {
        // Most scenes have nothing that moves: nothing to look at per step.
        let theirs: Vec<(&Collider, Aabb)> = self
            .moving
            .iter()
            .filter_map(|m| self.world.colliders.get(m.collider))
            .filter(|c| c.is_enabled())
            .map(|c| (c, c.compute_aabb()))
            .collect();
        if theirs.is_empty() {
            return None;
        }
        let carried = self.grasp.is_some();
        let ours = self.world.colliders.iter().map(|(_, c)| c).filter(|c| {
            let g = c.collision_groups().memberships;
            g.intersects(LINK | COLUMN) || (carried && g.contains(BODY))
        });
        let mut least = f64::INFINITY;
        for c in ours {
            let our_box = c.compute_aabb();
            for (t, their_box) in &theirs {
                let bound = least.min(within) as f32;
                if crate::planning::aabb_gap(&our_box, their_box) >= bound {
                    continue;
                }
                if let Some(d) = shape_distance(c, t) {
                    least = least.min(f64::from(d));
                }
            }
        }
        Some(least)
    }
}

/// The distance between two colliders' shapes: exact for two boxes (the
/// planner's own box distance, since parry's can overstate it), parry's
/// for any other pair; `None` for a pair parry cannot measure (left to the
/// contacts, which count it if it touches).
fn shape_distance(a: &Collider, b: &Collider) -> Option<f32> {
    if let (Some(ca), Some(cb)) = (a.shape().as_cuboid(), b.shape().as_cuboid()) {
        return Some(crate::planning::box_box_distance(
            ca.half_extents,
            a.position(),
            cb.half_extents,
            b.position(),
        ));
    }
    parry3d::query::distance(a.position(), a.shape(), b.position(), b.shape())
        .ok()
        .map(|d| d.distance)
}

/// The smallest separation among a pair's contact points (infinite when it
/// has none).
fn min_distance(pair: &ContactPair) -> f32 {
    match &pair.contacts {
        PairContacts::Rigid(r) => r
            .manifolds
            .iter()
            .flat_map(|m| m.points.iter().map(|p| p.dist))
            .fold(f32::INFINITY, f32::min),
        PairContacts::Soft { .. } => f32::INFINITY,
    }
}

fn add_table(world: &mut PhysicsWorld, table: &Table) {
    let solid = crate::planning::Solid::table(table);
    let h = solid.half_extents();
    world.insert(
        RigidBodyBuilder::fixed().translation(solid.pose.translation),
        ColliderBuilder::cuboid(h.x, h.y, h.z)
            .friction(0.8)
            .collision_groups(groups(TABLE, LINK | BODY)),
    );
}

/// Builds the arm at joints zero, joins it up, then moves the joint
/// coordinates to `home`.
fn add_arm(
    world: &mut PhysicsWorld,
    geometry: &ArmGeometry,
    home: Joints,
) -> (MultibodyJointHandle, [usize; 4], RigidBodyHandle) {
    let arm = &geometry.arm;
    let r = arm.link_radius as f32;
    let yaw0 = Vector::new(0.0, 0.0, arm.base_yaw as f32);
    let shoulder = to_glam(&arm.shoulder());
    let forward = vec_to_glam(&Vector3::new(arm.base_yaw.cos(), arm.base_yaw.sin(), 0.0));
    let (b, c) = (arm.upper_arm as f32, arm.forearm as f32);

    let link_groups = groups(LINK, TABLE | BODY | OBSTACLE);
    let base = world.insert_body(
        RigidBodyBuilder::fixed()
            .translation(to_glam(&arm.base))
            .rotation(yaw0),
    );
    let body_at = |at: Vector| {
        RigidBodyBuilder::dynamic()
            .translation(at)
            .rotation(yaw0)
            .can_sleep(false)
    };
    let turret = world
        .insert(
            body_at(shoulder),
            ColliderBuilder::capsule_from_endpoints(
                Vector::new(0.0, 0.0, -(arm.column as f32)),
                Vector::ZERO,
                r,
            )
            .density(LINK_DENSITY)
            .collision_groups(groups(COLUMN, BODY | OBSTACLE))
            .active_events(ActiveEvents::COLLISION_EVENTS),
        )
        .0;
    let capsule_x = |len: f32, radius: f32| {
        ColliderBuilder::capsule_from_endpoints(Vector::ZERO, Vector::new(len, 0.0, 0.0), radius)
            .density(LINK_DENSITY)
            .collision_groups(link_groups)
            .active_events(ActiveEvents::COLLISION_EVENTS)
    };
    let upper = world.insert(body_at(shoulder), capsule_x(b, r)).0;
    let fore = world
        .insert(body_at(shoulder + forward * b), capsule_x(c, r))
        .0;
    let tool_len = geometry.tool_length as f32;
    let tool = world
        .insert(
            body_at(shoulder + forward * (b + c)),
            ColliderBuilder::capsule_from_endpoints(
                Vector::ZERO,
                Vector::new(0.0, 0.0, -tool_len),
                geometry.tool_radius as f32,
            )
            .density(LINK_DENSITY)
            .collision_groups(link_groups)
            .active_events(ActiveEvents::COLLISION_EVENTS),
        )
        .0;

    let deg = |lo: f64, hi: f64| [lo as f32, hi as f32];
    let lim = &arm.limits;
    // Pitch about local -y: a positive angle raises the link's +x end.
    let yaw = RevoluteJointBuilder::new(Vector::Z)
        .local_anchor1(Vector::new(0.0, 0.0, arm.column as f32))
        .local_anchor2(Vector::ZERO)
        .limits(deg(lim.min[0], lim.max[0]));
    let pitch = |anchor: f32, limits: [f32; 2]| {
        RevoluteJointBuilder::new(-Vector::Y)
            .local_anchor1(Vector::new(anchor, 0.0, 0.0))
            .local_anchor2(Vector::ZERO)
            .limits(limits)
    };
    let handle = world
        .insert_multibody_joint(base, turret, yaw)
        .expect("a chain has no cycles");
    world.insert_multibody_joint(turret, upper, pitch(0.0, deg(lim.min[1], lim.max[1])));
    world.insert_multibody_joint(upper, fore, pitch(b, deg(lim.min[2], lim.max[2])));
    // The tool joint is driven to -(shoulder + elbow); its range covers all
    // of that.
    world.insert_multibody_joint(fore, tool, pitch(c, [-10.0, 10.0]));

    let mb_links = {
        let mb = &world.multibody_joints;
        let link_of = |h: RigidBodyHandle| {
            mb.rigid_body_link(h)
                .map(|l| l.id)
                .expect("every arm body is in the multibody")
        };
        [
            link_of(turret),
            link_of(upper),
            link_of(fore),
            link_of(tool),
        ]
    };
    if let Some((mb, _)) = world.multibody_joints.get_mut(handle) {
        // A fixed root becomes zero-DoF once its type is refreshed, so the
        // displacement vector holds exactly the four revolute joints.
        mb.forward_kinematics(&world.bodies, true);
        let disp = [
            home.yaw as f32,
            home.shoulder as f32,
            home.elbow as f32,
            -(home.shoulder + home.elbow) as f32,
        ];
        if mb.ndofs() == disp.len() {
            mb.apply_displacements(&disp);
        }
        mb.forward_kinematics(&world.bodies, false);
        mb.update_rigid_bodies(&mut world.bodies, true);
    }
    (handle, mb_links, tool)
}
