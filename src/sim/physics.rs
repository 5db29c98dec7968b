//! The rapier2d world, top-down: static walls and furniture, kinematic
//! obstacles that can come and go, and each robot as one dynamic body with
//! its URDF's mass, inertia and footprint (robot 0 first; a fleet's others
//! after it, each colliding with the rest). No gravity in the plane: the
//! wheels' weight enters through the traction model (`drive`).

use rapier2d::prelude::*;
use std::collections::BTreeMap;

use crate::base::error::{Error, Result};
use crate::base::pose::Pose2;
use crate::base::shapes::{Rect, Shape};
use crate::robot::RobotModel;
use crate::sim::config::PhysicsConfig;

/// Friction between the robot's shell and walls or obstacles.
const SHELL_FRICTION: f32 = 0.3;

/// One robot's body and footprint collider.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotBody {
    /// The dynamic body.
    pub body: RigidBodyHandle,
    /// Its footprint.
    pub collider: ColliderHandle,
}

/// What a robot touches now.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Contact {
    /// Whether it touches anything.
    pub touching: bool,
    /// The deepest overlap, m (0 when not touching).
    pub depth: f64,
    /// Whether one of the things it touches is another robot.
    pub robot: bool,
}

/// The physics state of a run.
pub struct Physics {
    /// All rapier state.
    pub world: PhysicsWorld,
    /// Every robot's body, robot 0 first.
    robots: Vec<RobotBody>,
    /// Kinematic obstacles by name (sorted, so iteration is deterministic).
    obstacles: BTreeMap<String, RigidBodyHandle>,
}

/// A rapier collider for a planar shape, placed in the body it is attached to.
pub fn collider_for(shape: &Shape) -> Option<ColliderBuilder> {
    match shape {
        Shape::Rect(r) => Some(rect_collider(r)),
        Shape::Circle { cx, cy, radius } => Some(
            ColliderBuilder::ball(*radius as f32).translation(Vector::new(*cx as f32, *cy as f32)),
        ),
        Shape::Polygon(points) => {
            let pts: Vec<Vector> = points
                .iter()
                .map(|&(x, y)| Vector::new(x as f32, y as f32))
                .collect();
            ColliderBuilder::convex_hull(&pts)
        }
    }
}

fn rect_collider(r: &Rect) -> ColliderBuilder {
    ColliderBuilder::cuboid(r.half_x as f32, r.half_y as f32).position(Pose::new(
        Vector::new(r.cx as f32, r.cy as f32),
        r.yaw as f32,
    ))
}

impl Physics {
    /// Builds the world's solids and the robot at `start`.
    pub fn new(
        shapes: &[Shape],
        robot: &RobotModel,
        start: Pose2,
        config: &PhysicsConfig,
    ) -> Result<Physics> {
        let mut world = PhysicsWorld {
            gravity: Vector::ZERO,
            ..PhysicsWorld::default()
        };
        world.integration_parameters.dt = (1.0 / config.rate) as f32;
        world.integration_parameters.num_solver_iterations = config.solver_iterations.max(1);
        // Our lengths are a robot's, not a game's: tolerances of 0.5 mm, not 5 mm.
        world.integration_parameters.length_unit = 0.1;
        let statics = world.bodies.insert(RigidBodyBuilder::fixed());
        for (i, shape) in shapes.iter().enumerate() {
            let collider = collider_for(shape).ok_or_else(|| {
                Error::Request(format!("shape {i} is degenerate and cannot collide"))
            })?;
            world.colliders.insert_with_parent(
                collider.friction(SHELL_FRICTION),
                statics,
                &mut world.bodies,
            );
        }
        let mut physics = Physics {
            world,
            robots: Vec::new(),
            obstacles: BTreeMap::new(),
        };
        physics.add_robot(robot, start);
        Ok(physics)
    }

    /// Adds a robot at `start` (its footprint, mass and inertia from
    /// `robot`); returns its index.
    pub fn add_robot(&mut self, robot: &RobotModel, start: Pose2) -> usize {
        let fp = &robot.footprint;
        let (com_x, com_y) = robot.center_of_mass;
        let body = RigidBodyBuilder::dynamic()
            .pose(Pose::new(
                Vector::new(start.x as f32, start.y as f32),
                start.yaw as f32,
            ))
            .can_sleep(false)
            .ccd_enabled(true);
        let collider = ColliderBuilder::cuboid(
            ((fp.max_x - fp.min_x) / 2.0) as f32,
            ((fp.max_y - fp.min_y) / 2.0) as f32,
        )
        .translation(Vector::new(
            ((fp.max_x + fp.min_x) / 2.0) as f32,
            ((fp.max_y + fp.min_y) / 2.0) as f32,
        ))
        .friction(SHELL_FRICTION)
        .density(0.0)
        .mass_properties(MassProperties::new(
            Vector::new(com_x as f32, com_y as f32),
            robot.mass as f32,
            robot.yaw_inertia as f32,
        ));
        let (body, collider) = self.world.insert(body, collider);
        self.robots.push(RobotBody { body, collider });
        self.robots.len() - 1
    }

    /// The robots' bodies, robot 0 first.
    pub fn robots(&self) -> &[RobotBody] {
        &self.robots
    }

    /// Robot `i`'s `base_footprint` pose in the map frame.
    pub fn robot_pose(&self, i: usize) -> Pose2 {
        let p = self.world.bodies[self.robots[i].body].position();
        Pose2::new(
            p.translation.x as f64,
            p.translation.y as f64,
            p.rotation.angle() as f64,
        )
    }

    /// Places a kinematic obstacle (replacing one of the same name).
    pub fn place_obstacle(&mut self, name: &str, shape: &Shape, pose: Pose2) -> Result<()> {
        self.remove_obstacle(name);
        let collider = collider_for(shape)
            .ok_or_else(|| Error::Request(format!("obstacle {name}: degenerate shape")))?;
        let body = RigidBodyBuilder::kinematic_position_based().pose(Pose::new(
            Vector::new(pose.x as f32, pose.y as f32),
            pose.yaw as f32,
        ));
        let (handle, _) = self.world.insert(body, collider.friction(SHELL_FRICTION));
        self.obstacles.insert(name.to_string(), handle);
        Ok(())
    }

    /// Moves a kinematic obstacle to `pose` over the next step.
    pub fn move_obstacle(&mut self, name: &str, pose: Pose2) -> Result<()> {
        let handle = *self
            .obstacles
            .get(name)
            .ok_or_else(|| Error::Request(format!("no obstacle named {name} to move")))?;
        self.world.bodies[handle].set_next_kinematic_position(Pose::new(
            Vector::new(pose.x as f32, pose.y as f32),
            pose.yaw as f32,
        ));
        Ok(())
    }

    /// Removes a kinematic obstacle; returns whether there was one.
    pub fn remove_obstacle(&mut self, name: &str) -> bool {
        match self.obstacles.remove(name) {
            Some(handle) => {
                self.world.remove_body(handle);
                true
            }
            None => false,
        }
    }

    /// Casts a ray from (x, y) at `angle` (world frame) up to `max_range`,
    /// ignoring the robot's own body: the distance to the first surface hit,
    /// m, and the cosine of the angle between the ray and that surface's
    /// normal (1 head-on, towards 0 at grazing incidence).
    pub fn cast_ray(
        &self,
        from: usize,
        (x, y): (f64, f64),
        angle: f64,
        max_range: f64,
    ) -> Option<(f64, f64)> {
        let (s, c) = angle.sin_cos();
        let ray = Ray::new(
            Vector::new(x as f32, y as f32),
            Vector::new(c as f32, s as f32),
        );
        self.world
            .cast_ray_and_get_normal(
                &ray,
                max_range as f32,
                true,
                QueryFilter::default().exclude_rigid_body(self.robots[from].body),
            )
            .map(|(_, hit)| {
                let facing = -(hit.normal.x * ray.dir.x + hit.normal.y * ray.dir.y);
                (hit.time_of_impact as f64, (facing as f64).clamp(0.0, 1.0))
            })
    }

    /// What robot `i` touches now: walls, obstacles or other robots.
    pub fn robot_contact(&self, i: usize) -> Contact {
        let own = self.robots[i].collider;
        let mut contact = Contact::default();
        for pair in self.world.narrow_phase.contact_pairs_with(own) {
            // Touching as the solver sees it: it keeps resting contacts a hair
            // apart, so a zero distance would miss them.
            if let PairContacts::Rigid(contacts) = &pair.contacts
                && contacts.has_any_active_contact()
            {
                contact.touching = true;
                let other = if pair.collider1 == own {
                    pair.collider2
                } else {
                    pair.collider1
                };
                contact.robot |= self.robots.iter().any(|r| r.collider == other);
                for point in contacts.manifolds.iter().flat_map(|m| m.points.iter()) {
                    contact.depth = contact.depth.max(-point.dist as f64);
                }
            }
        }
        contact
    }

    /// Whether robot `i`'s footprint overlaps a wall, an obstacle or
    /// another robot (a start pose whose point is free can still put a
    /// corner in a wall).
    pub fn footprint_overlaps(&self, i: usize) -> bool {
        let own = self.robots[i].collider;
        let robot = &self.world.colliders[own];
        self.world.colliders.iter().any(|(handle, other)| {
            handle != own
                && rapier2d::parry::query::intersection_test(
                    robot.position(),
                    robot.shape(),
                    other.position(),
                    other.shape(),
                )
                .is_ok_and(|hit| hit.intersecting)
        })
    }

    /// The distance between robots `i` and `j`'s footprints, m (0 when
    /// they touch).
    pub fn separation(&self, i: usize, j: usize) -> f64 {
        let (a, b) = (
            &self.world.colliders[self.robots[i].collider],
            &self.world.colliders[self.robots[j].collider],
        );
        rapier2d::parry::query::distance(a.position(), a.shape(), b.position(), b.shape())
            .map_or(0.0, |d| d.distance as f64)
    }

    /// The distance from robot `i`'s footprint to the nearest wall or
    /// obstacle (0 when touching; other robots are not walls), looking no
    /// further than `max_range`.
    pub fn clearance(&self, i: usize, max_range: f64) -> f64 {
        let own = self.robots[i].collider;
        let robot = &self.world.colliders[own];
        let mut nearest = max_range;
        for (handle, other) in self.world.colliders.iter() {
            if self.robots.iter().any(|r| r.collider == handle) {
                continue;
            }
            let gap =
                (robot.compute_aabb().center() - other.compute_aabb().center()).length() as f64;
            let reach = (robot.compute_aabb().half_extents().length()
                + other.compute_aabb().half_extents().length()) as f64;
            if gap - reach > nearest {
                continue;
            }
            if let Ok(d) = rapier2d::parry::query::distance(
                robot.position(),
                robot.shape(),
                other.position(),
                other.shape(),
            ) {
                nearest = nearest.min(d.distance as f64);
            }
        }
        nearest
    }
}
