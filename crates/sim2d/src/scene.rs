//! The static parry geometry of a world, built once from a [`Layout`]: walls and obstacles as one
//! `Compound` for the robot, the same plus the lair for the moving object (which never enters L),
//! and the body discs. All geometric queries of the crate go through here.

use crate::geometry::parry::math::Pose;
use crate::geometry::parry::query::{self, PointQuery, Ray, RayCast, ShapeCastOptions};
use crate::geometry::parry::shape::{Ball, Compound, Shape, SharedShape};
use crate::geometry::{Real, Vector};
use crate::layout::{Layout, Rect};

/// Grid spacing of the scan that proves the object has somewhere to (re)spawn.
const SPOT_SCAN_STEP: Real = 0.25;

#[derive(Clone)]
pub(crate) struct Scene {
    /// Walls + obstacles (if enabled): what the robot collides with.
    robot_statics: Compound,
    /// Walls + obstacles + the lair: what the object collides with.
    object_statics: Compound,
    robot_ball: Ball,
    object_ball: Ball,
    lair: Rect,
    /// A free object position found by the grid scan: the deterministic last resort of respawns.
    pub fallback_spot: Option<Vector>,
}

impl std::fmt::Debug for Scene {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Scene")
            .field("robot_shapes", &self.robot_statics.shapes().len())
            .field("object_shapes", &self.object_statics.shapes().len())
            .finish()
    }
}

/// Shape-cast options: an impact within `max` counts; touching while moving away does not.
fn cast_options(max: Real) -> ShapeCastOptions {
    ShapeCastOptions {
        max_time_of_impact: max,
        target_distance: 0.0,
        stop_at_penetration: false,
        compute_impact_geometry_on_penetration: false,
    }
}

impl Scene {
    pub fn new(layout: &Layout, obstacles: bool, robot_radius: Real, object_radius: Real) -> Self {
        let [w, h] = layout.arena;
        // Walls are thick solid slabs just outside the arena, so a ray from inside always ends on
        // one and a disc outside the arena counts as overlapping.
        let t = w.max(h);
        let mut shapes: Vec<(Pose, SharedShape)> = vec![
            (
                Pose::translation(0.5 * w, -0.5 * t),
                SharedShape::cuboid(0.5 * w + t, 0.5 * t),
            ),
            (
                Pose::translation(0.5 * w, h + 0.5 * t),
                SharedShape::cuboid(0.5 * w + t, 0.5 * t),
            ),
            (
                Pose::translation(-0.5 * t, 0.5 * h),
                SharedShape::cuboid(0.5 * t, 0.5 * h + t),
            ),
            (
                Pose::translation(w + 0.5 * t, 0.5 * h),
                SharedShape::cuboid(0.5 * t, 0.5 * h + t),
            ),
        ];
        if obstacles {
            shapes.extend(layout.obstacles.iter().map(|o| o.shape()));
        }
        let robot_statics = Compound::new(shapes.clone());
        let c = layout.lair.centre();
        shapes.push((
            Pose::from_translation(c),
            SharedShape::cuboid(
                0.5 * (layout.lair.max[0] - layout.lair.min[0]),
                0.5 * (layout.lair.max[1] - layout.lair.min[1]),
            ),
        ));
        let object_statics = Compound::new(shapes);
        let mut scene = Scene {
            robot_statics,
            object_statics,
            robot_ball: Ball::new(robot_radius),
            object_ball: Ball::new(object_radius),
            lair: layout.lair,
            fallback_spot: None,
        };
        scene.fallback_spot = scene.find_object_spot(layout, 1.0);
        scene
    }

    /// Distance from the point `p` to the nearest wall or obstacle (0 inside one).
    #[inline]
    pub fn clearance(&self, p: Vector) -> Real {
        self.robot_statics
            .distance_to_point(&Pose::IDENTITY, p, true)
    }

    /// Distance from `p` to the nearest wall, obstacle or the lair (0 inside one).
    #[inline]
    pub fn object_clearance(&self, p: Vector) -> Real {
        self.object_statics
            .distance_to_point(&Pose::IDENTITY, p, true)
    }

    fn cast(statics: &Compound, ball: &Ball, p: Vector, dir: Vector, max: Real) -> bool {
        query::cast_shapes(
            &Pose::from_translation(p),
            dir,
            ball as &dyn Shape,
            &Pose::IDENTITY,
            Vector::ZERO,
            statics,
            cast_options(max),
        )
        .expect("ball against a compound of convex shapes is supported")
        .is_some()
    }

    /// Does the robot disc at `p`, swept along the unit vector `dir` for `max`, touch a wall or
    /// an obstacle (parry shape cast / time of impact)?
    #[inline]
    pub fn robot_sweep_hits(&self, p: Vector, dir: Vector, max: Real) -> bool {
        Self::cast(&self.robot_statics, &self.robot_ball, p, dir, max)
    }

    /// The same for the object disc, against walls, obstacles and the lair.
    #[inline]
    pub fn object_sweep_hits(&self, p: Vector, dir: Vector, max: Real) -> bool {
        Self::cast(&self.object_statics, &self.object_ball, p, dir, max)
    }

    /// Range sensor: distance along the unit vector `dir` from `p` to the first wall or
    /// obstacle, if within `max`.
    #[inline]
    pub fn ray(&self, p: Vector, dir: Vector, max: Real) -> Option<Real> {
        self.robot_statics
            .cast_ray(&Pose::IDENTITY, &Ray::new(p, dir), max, true)
    }

    /// Is `p` inside the lair rectangle (boundary included)?
    #[inline]
    pub fn in_lair(&self, p: Vector) -> bool {
        self.lair.contains(p)
    }

    /// Is `p` a valid object position: disc clear of walls, obstacles and the lair, and at least
    /// `goal_clearance` from the goal?
    pub fn object_spot_ok(&self, layout: &Layout, p: Vector, goal_clearance: Real) -> bool {
        self.object_clearance(p) > self.object_ball.radius
            && (p - layout.goal_point()).length() >= goal_clearance
    }

    /// First free object position of a grid scan, row by row from the south-west corner.
    pub fn find_object_spot(&self, layout: &Layout, goal_clearance: Real) -> Option<Vector> {
        let [w, h] = layout.arena;
        let r = self.object_ball.radius;
        let (nx, ny) = (
            ((w - 2.0 * r) / SPOT_SCAN_STEP).floor().max(0.0) as usize,
            ((h - 2.0 * r) / SPOT_SCAN_STEP).floor().max(0.0) as usize,
        );
        (0..=ny)
            .flat_map(|j| (0..=nx).map(move |i| (i, j)))
            .map(|(i, j)| {
                Vector::new(
                    r + 1e-6 + i as Real * SPOT_SCAN_STEP,
                    r + 1e-6 + j as Real * SPOT_SCAN_STEP,
                )
            })
            .find(|&p| self.object_spot_ok(layout, p, goal_clearance))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::DIRECTIONS;

    fn scene() -> Scene {
        Scene::new(&Layout::default(), true, 0.35, 0.35)
    }

    #[test]
    fn clearance_measures_distance_to_walls_and_obstacles() {
        let s = scene();
        assert!((s.clearance(Vector::new(20.5, 3.5)) - 3.5).abs() < 1e-9);
        assert!(
            (s.clearance(Vector::new(7.0, 10.0)) - 1.0).abs() < 1e-9,
            "west of O1"
        );
        assert_eq!(s.clearance(Vector::new(9.0, 10.0)), 0.0, "inside O1");
        assert_eq!(
            s.clearance(Vector::new(-1.0, 10.0)),
            0.0,
            "outside the arena"
        );
        // The lair is an obstacle for the object only.
        let p = Vector::new(3.5, 36.5);
        assert!(s.clearance(p) > 1.0);
        assert_eq!(s.object_clearance(p), 0.0);
        assert!(s.in_lair(p));
    }

    #[test]
    fn sweeps_and_rays_hit_what_is_in_the_way() {
        let s = scene();
        let p = Vector::new(7.0, 10.0); // 1.0 west of O1: the disc edge is 0.65 away
        assert!(s.robot_sweep_hits(p, DIRECTIONS[2], 1.0), "east into O1");
        assert!(!s.robot_sweep_hits(p, DIRECTIONS[2], 0.6));
        assert!(!s.robot_sweep_hits(p, DIRECTIONS[6], 1.0), "west is free");
        let d = s.ray(p, DIRECTIONS[2], 2.0).unwrap();
        assert!((d - 1.0).abs() < 1e-9, "ray east hits O1 at 1.0, got {d}");
        assert_eq!(s.ray(p, DIRECTIONS[6], 2.0), None);
    }
}
