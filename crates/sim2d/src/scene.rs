//! The static parry geometry of a world, built once from a [`Layout`]: walls and obstacles as one
//! `Compound` for the robot, the same plus the lair for the moving object (which never enters L),
//! and the body discs. All geometric queries of the crate go through here.
//!
//! Sweeps: the disc of radius r swept along a segment touches a shape iff the segment (a ray)
//! touches the shape dilated by r (their Minkowski sum, the body's configuration space). So each
//! body also has a configuration-space `Compound` whose leaves have analytic parry ray casts: a
//! rectangle dilated by r is two cuboids (grown by r in x, in y) plus four corner balls, a disc
//! grows by r, a convex polygon becomes itself (a fan of triangles) plus a capsule of radius r
//! on each edge. One ray cast then answers what a GJK shape cast answers, several times faster;
//! `sweep_reference` keeps the shape cast, and a test checks that both agree.

use crate::geometry::parry::bounding_volume::Aabb;
use crate::geometry::parry::math::Pose;
#[cfg(test)]
use crate::geometry::parry::query::{self, ShapeCastOptions};
use crate::geometry::parry::query::{PointQuery, Ray, RayCast};
#[cfg(test)]
use crate::geometry::parry::shape::Shape;
use crate::geometry::parry::shape::{Ball, Compound, SharedShape};
use crate::geometry::{Real, Vector};
use crate::layout::{Layout, Obstacle, Rect};

/// Most leaves a [`Near`] list holds; beyond it queries fall back to the whole compound.
const NEAR_CAP: usize = 48;

/// Slack of the segment-box test of [`Near::cast`]: far above the rounding of a hit point
/// (about 1e-14 in a 40-unit arena), so a leaf the ray cast would hit is never skipped.
const SEGMENT_MARGIN: Real = 1e-6;

/// Grid spacing of the scan that proves the object has somewhere to (re)spawn.
const SPOT_SCAN_STEP: Real = 0.25;

/// Cell side of [`ClearanceGrid`]: 0.25 keeps its bounds within 0.18 of the clearance, so few
/// sampled points fall in a cell whose bounds straddle a threshold. A power of two, so that
/// `x * (1 / GRID_CELL)` is exactly `x / GRID_CELL`.
const GRID_CELL: Real = 0.25;

/// Slack of [`ClearanceGrid`]'s bounds beyond the rounding of the stored `f32` (which the
/// bounds add as `f32::EPSILON` times the clearance): far above the rounding of a parry distance
/// and of a point's cell (about 1e-14), so a bound never crosses the clearance it bounds.
const GRID_MARGIN: Real = 1e-9;

#[derive(Clone)]
pub(crate) struct Scene {
    /// Walls + obstacles (if enabled): what the robot collides with; clearance and range rays.
    robot_statics: Compound,
    /// The same dilated by the robot radius: move feasibility and look-ahead by ray casts.
    robot_cspace: Compound,
    /// Walls + obstacles + the lair: what the object collides with.
    object_statics: Compound,
    /// The same dilated by the object radius.
    object_cspace: Compound,
    object_ball: Ball,
    lair: Rect,
    arena: [Real; 2],
    /// Bounds of the robot's and the object's clearance per cell, filled in as sampled points
    /// visit the cells (only the avoid-trial set-up asks); a rebuilt scene (obstacles toggled)
    /// starts empty.
    robot_grid: ClearanceGrid,
    object_grid: ClearanceGrid,
    /// The robot's configuration space has only cuboids and balls (no polygon obstacle), whose
    /// parry ray casts nest: a hit within m is a hit within every m' >= m (see
    /// [`Scene::sweeps_nest`]).
    sweeps_nest: bool,
    /// A free object position found by the grid scan: the deterministic last resort of respawns.
    pub fallback_spot: Option<Vector>,
}

/// The clearance (robot's or object's) at the centre q of each square cell of side [`GRID_CELL`] over the
/// arena, each queried on the first visit of its cell (NaN until then; no allocation before the
/// first visit; 100 KB for a 40 x 40 arena). Clearance (the distance to a set) is 1-Lipschitz, so for every p in the cell
/// |clearance(p) - clearance(q)| <= |p - q| <= half the cell's diagonal: two bounds that let a
/// sampler reject most points without a parry query, with the outcome of the query.
#[derive(Clone, Debug, Default)]
struct ClearanceGrid {
    nx: usize,
    ny: usize,
    /// As `f32`: half the memory, so more of the grid stays in cache.
    centre: Vec<f32>,
}

impl ClearanceGrid {
    /// Bounds (lo, hi) of the distance from `p` to `statics`, whose grid this is (its cell's
    /// centre queried on the cell's first visit); `None` outside the arena `[w, h]`.
    #[inline]
    fn bounds(&mut self, statics: &Compound, [w, h]: [Real; 2], p: Vector) -> Option<(Real, Real)> {
        let (fx, fy) = (p.x * (1.0 / GRID_CELL), p.y * (1.0 / GRID_CELL));
        if !(fx >= 0.0 && fy >= 0.0) {
            return None;
        }
        let (i, j) = (fx as usize, fy as usize);
        if self.centre.is_empty() {
            self.nx = (w / GRID_CELL).ceil() as usize;
            self.ny = (h / GRID_CELL).ceil() as usize;
            self.centre = vec![f32::NAN; self.nx * self.ny];
        }
        if i >= self.nx || j >= self.ny {
            return None;
        }
        let c = &mut self.centre[j * self.nx + i];
        if c.is_nan() {
            let q = Vector::new((i as Real + 0.5) * GRID_CELL, (j as Real + 0.5) * GRID_CELL);
            *c = statics.distance_to_point(&Pose::IDENTITY, q, true) as f32;
        }
        let c = Real::from(*c);
        let slack = std::f64::consts::FRAC_1_SQRT_2 * GRID_CELL
            + GRID_MARGIN
            + Real::from(f32::EPSILON) * c;
        Some((c - slack, c + slack))
    }
}

/// A static item before it becomes parry shapes.
#[derive(Clone, Copy)]
enum Item<'a> {
    /// A wall slab; it reaches far beyond the arena, so growing it by r in both axes is its
    /// exact dilation everywhere a body can be.
    Wall(Rect),
    Obstacle(&'a Obstacle),
}

fn rect_shape(r: &Rect, grow_x: Real, grow_y: Real) -> (Pose, SharedShape) {
    let hx = 0.5 * (r.max[0] - r.min[0]) + grow_x;
    let hy = 0.5 * (r.max[1] - r.min[1]) + grow_y;
    (
        Pose::from_translation(r.centre()),
        SharedShape::cuboid(hx, hy),
    )
}

fn shapes(items: &[Item], out: &mut Vec<(Pose, SharedShape)>) {
    for it in items {
        out.push(match it {
            Item::Wall(r) => rect_shape(r, 0.0, 0.0),
            Item::Obstacle(o) => o.shape(),
        });
    }
}

/// Minkowski sum of each item with a disc of radius `rad`, as leaves with analytic ray casts.
fn dilated(items: &[Item], rad: Real, out: &mut Vec<(Pose, SharedShape)>) {
    for it in items {
        match it {
            Item::Wall(r) => out.push(rect_shape(r, rad, rad)),
            Item::Obstacle(Obstacle::Rect(r)) => {
                out.push(rect_shape(r, rad, 0.0));
                out.push(rect_shape(r, 0.0, rad));
                for x in [r.min[0], r.max[0]] {
                    for y in [r.min[1], r.max[1]] {
                        out.push((Pose::translation(x, y), SharedShape::ball(rad)));
                    }
                }
            }
            Item::Obstacle(Obstacle::Disc { centre, radius }) => out.push((
                Pose::translation(centre[0], centre[1]),
                SharedShape::ball(radius + rad),
            )),
            // P + B_r = P ∪ (each edge + B_r): a point within r of P is in P or within r of
            // its nearest point, which lies on an edge. An edge + B_r is a parry capsule, P a
            // fan of triangles; both have analytic 2-D ray casts. (Not parry's round polygon:
            // its GJK ray cast can miss, e.g. a head-on hit at 0.21, see the tests.)
            Item::Obstacle(o @ Obstacle::Polygon(_)) => {
                let (pose, shape) = o.shape();
                let pts = shape
                    .as_convex_polygon()
                    .expect("a polygon obstacle is a parry convex polygon")
                    .points();
                for (i, &a) in pts.iter().enumerate() {
                    out.push((pose, SharedShape::capsule(a, pts[(i + 1) % pts.len()], rad)));
                }
                for w in pts[1..].windows(2) {
                    out.push((pose, SharedShape::triangle(pts[0], w[0], w[1])));
                }
            }
        }
    }
}

/// Leaves of one compound whose bounds meet a box around a point: the only ones a short ray
/// from that point can hit. Fixed capacity, no allocation.
#[derive(Clone, Copy)]
pub(crate) struct Near {
    idx: [u32; NEAR_CAP],
    len: usize,
    overflow: bool,
}

impl Near {
    fn gather(c: &Compound, p: Vector, reach: Real) -> Near {
        let mut near = Near {
            idx: [0; NEAR_CAP],
            len: 0,
            overflow: false,
        };
        let aabb = Aabb::from_half_extents(p, Vector::splat(reach));
        for i in c.bvh().intersect_aabb(&aabb) {
            if near.len == NEAR_CAP {
                near.overflow = true;
                break;
            }
            near.idx[near.len] = i;
            near.len += 1;
        }
        near
    }

    /// First hit of the ray within `max` against the gathered leaves of `c`. A leaf whose box
    /// misses the box of the segment (grown by [`SEGMENT_MARGIN`]) cannot be hit, so it is
    /// skipped without its (dynamically dispatched) ray cast; the others are cast as before.
    #[inline]
    fn cast(&self, c: &Compound, ray: &Ray, max: Real) -> Option<Real> {
        if self.overflow {
            return c.cast_ray(&Pose::IDENTITY, ray, max, true);
        }
        let end = ray.origin + max * ray.dir;
        let lo = ray.origin.min(end) - Vector::splat(SEGMENT_MARGIN);
        let hi = ray.origin.max(end) + Vector::splat(SEGMENT_MARGIN);
        let (shapes, aabbs) = (c.shapes(), c.aabbs());
        self.idx[..self.len]
            .iter()
            .filter(|&&i| {
                let b = &aabbs[i as usize];
                b.mins.x <= hi.x && lo.x <= b.maxs.x && b.mins.y <= hi.y && lo.y <= b.maxs.y
            })
            .filter_map(|&i| {
                let (pose, shape) = &shapes[i as usize];
                shape.cast_ray(pose, ray, max, true)
            })
            .reduce(Real::min)
    }
}

/// The static geometry near the robot, gathered once per sensing (slow path only).
pub(crate) struct RobotNear<'a> {
    scene: &'a Scene,
    cspace: Near,
    statics: Near,
}

impl RobotNear<'_> {
    /// Does the robot disc at `p` swept along the unit vector `u` for `max` touch anything?
    /// `p` must be the point the list was gathered at and `max` within its reach.
    #[inline]
    pub fn sweep_hits(&self, p: Vector, u: Vector, max: Real) -> bool {
        self.cspace
            .cast(&self.scene.robot_cspace, &Ray::new(p, u), max)
            .is_some()
    }

    /// Range ray from `p` along the unit vector `u`, within `max`.
    #[inline]
    pub fn ray(&self, p: Vector, u: Vector, max: Real) -> Option<Real> {
        self.statics
            .cast(&self.scene.robot_statics, &Ray::new(p, u), max)
    }
}

impl std::fmt::Debug for Scene {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Scene")
            .field("robot_shapes", &self.robot_statics.shapes().len())
            .field("object_shapes", &self.object_statics.shapes().len())
            .finish()
    }
}

#[cfg(test)]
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
        let mut items = vec![
            Item::Wall(Rect::new([-t, -t], [w + t, 0.0])),
            Item::Wall(Rect::new([-t, h], [w + t, h + t])),
            Item::Wall(Rect::new([-t, -t], [0.0, h + t])),
            Item::Wall(Rect::new([w, -t], [w + t, h + t])),
        ];
        if obstacles {
            items.extend(layout.obstacles.iter().map(Item::Obstacle));
        }
        let lair = Obstacle::Rect(layout.lair);
        let compound = |items: &[Item], rad: Option<Real>| {
            let mut v = Vec::new();
            match rad {
                None => shapes(items, &mut v),
                Some(r) => dilated(items, r, &mut v),
            }
            Compound::new(v)
        };
        let robot_statics = compound(&items, None);
        let robot_cspace = compound(&items, Some(robot_radius));
        items.push(Item::Obstacle(&lair));
        let object_statics = compound(&items, None);
        let object_cspace = compound(&items, Some(object_radius));
        let mut scene = Scene {
            robot_statics,
            robot_cspace,
            object_statics,
            object_cspace,
            object_ball: Ball::new(object_radius),
            lair: layout.lair,
            arena: layout.arena,
            robot_grid: ClearanceGrid::default(),
            object_grid: ClearanceGrid::default(),
            sweeps_nest: !obstacles
                || !layout
                    .obstacles
                    .iter()
                    .any(|o| matches!(o, Obstacle::Polygon(_))),
            fallback_spot: None,
        };
        scene.fallback_spot = scene.find_object_spot(layout, 1.0);
        scene
    }

    /// Gather the leaves near the robot at `p` that sweeps of length <= `sweep` and range rays
    /// of length <= `range` can hit.
    pub fn robot_near(&self, p: Vector, sweep: Real, range: Real) -> RobotNear<'_> {
        RobotNear {
            scene: self,
            cspace: Near::gather(&self.robot_cspace, p, sweep),
            statics: Near::gather(&self.robot_statics, p, range),
        }
    }

    /// Gather the leaves of the robot's configuration space near `p` that sweeps of length
    /// <= `sweep` can hit (the sweeps of [`Scene::cspace_sweep_hits`]).
    pub fn robot_cspace_near(&self, p: Vector, sweep: Real) -> Near {
        Near::gather(&self.robot_cspace, p, sweep)
    }

    /// Does a robot sweep that hits within `m` hit within every `m' >= m` from the same point
    /// along the same direction? True when the configuration space is cuboids and balls: parry
    /// casts a ray on a cuboid by slab clipping of [0, max] (a larger max only widens it) and on
    /// a ball finds the time of impact regardless of max, then keeps it if <= max; a [`Near`]
    /// list casts on every leaf whose box meets the segment's, and the longer segment's box
    /// holds the shorter's. (Not claimed for a polygon's capsules and triangles: a polygon
    /// layout keeps the general path.)
    #[inline]
    pub fn sweeps_nest(&self) -> bool {
        self.sweeps_nest
    }

    /// [`RobotNear::sweep_hits`] on a list of [`Scene::robot_cspace_near`].
    #[inline]
    pub fn cspace_sweep_hits(&self, near: &Near, p: Vector, u: Vector, max: Real) -> bool {
        near.cast(&self.robot_cspace, &Ray::new(p, u), max)
            .is_some()
    }

    /// A lower bound of [`Scene::clearance`]: the distance from `p` to the nearest bounding box
    /// of a wall or obstacle (each shape lies inside its box), without a BVH query.
    #[inline]
    pub fn clearance_lower_bound(&self, p: Vector) -> Real {
        self.robot_statics
            .aabbs()
            .iter()
            .map(|b| b.distance_to_local_point(p, true))
            .fold(Real::INFINITY, Real::min)
    }

    /// Bounds (lo, hi) with lo <= [`Scene::clearance`]`(p)` <= hi, from the robot's clearance
    /// grid; `None` outside the arena.
    #[inline]
    pub fn clearance_bounds(&mut self, p: Vector) -> Option<(Real, Real)> {
        self.robot_grid.bounds(&self.robot_statics, self.arena, p)
    }

    /// Bounds of [`Scene::object_clearance`]`(p)`, from the object's clearance grid.
    #[inline]
    pub fn object_clearance_bounds(&mut self, p: Vector) -> Option<(Real, Real)> {
        self.object_grid.bounds(&self.object_statics, self.arena, p)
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

    #[cfg(test)]
    /// The parry shape cast of a body disc against static shapes (reference for the
    /// configuration-space ray casts): time of impact within `max`, if any.
    fn sweep_reference(
        statics: &Compound,
        ball: &Ball,
        p: Vector,
        u: Vector,
        max: Real,
    ) -> Option<Real> {
        query::cast_shapes(
            &Pose::from_translation(p),
            u,
            ball as &dyn Shape,
            &Pose::IDENTITY,
            Vector::ZERO,
            statics,
            cast_options(max),
        )
        .expect("ball against a compound of convex shapes is supported")
        .map(|hit| hit.time_of_impact)
    }

    /// Does the robot disc at `p`, swept along the unit vector `u` for `max`, touch a wall or
    /// an obstacle? (A ray cast in the robot's configuration space.)
    #[inline]
    pub fn robot_sweep_hits(&self, p: Vector, u: Vector, max: Real) -> bool {
        self.robot_cspace
            .cast_ray(&Pose::IDENTITY, &Ray::new(p, u), max, true)
            .is_some()
    }

    /// The same for the object disc, against walls, obstacles and the lair.
    #[inline]
    pub fn object_sweep_hits(&self, p: Vector, u: Vector, max: Real) -> bool {
        self.object_cspace
            .cast_ray(&Pose::IDENTITY, &Ray::new(p, u), max, true)
            .is_some()
    }

    /// Is `p` inside the lair rectangle (boundary included)?
    #[inline]
    pub fn in_lair(&self, p: Vector) -> bool {
        self.lair.contains(p)
    }

    /// Is `p` a valid object position: disc clear of walls, obstacles and the lair, and at least
    /// `goal_clearance` from the goal?
    #[inline]
    pub fn object_spot_ok(&self, layout: &Layout, p: Vector, goal_clearance: Real) -> bool {
        self.object_spot_clearance(layout, p, goal_clearance)
            .is_some()
    }

    /// [`Scene::object_spot_ok`] that hands back the object clearance it measured, so that
    /// placing the object there need not query it again (the same query on the same point).
    #[inline]
    pub fn object_spot_clearance(
        &self,
        layout: &Layout,
        p: Vector,
        goal_clearance: Real,
    ) -> Option<Real> {
        let c = self.object_clearance(p);
        (c > self.object_ball.radius && (p - layout.goal_point()).length() >= goal_clearance)
            .then_some(c)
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

    /// Configuration-space ray casts agree with parry's shape casts of the disc (up to the
    /// about 1e-5 precision of GJK's time of impact; the analytic ray casts are exact), for every
    /// obstacle kind and the walls.
    #[test]
    fn cspace_rays_agree_with_shape_casts() {
        let layout = crate::test_support::mixed_layout();
        let s = Scene::new(&layout, true, 0.35, 0.35);
        let mut rand = crate::test_support::uniform(0x9E37_79B9_7F4A_7C15);
        let (mut hits, mut n) = (0, 0);
        while n < 20_000 {
            let p = Vector::new(40.0 * rand(), 40.0 * rand());
            if s.clearance(p) <= 0.35 + 1e-6 {
                continue;
            }
            n += 1;
            let a = std::f64::consts::TAU * rand();
            let u = Vector::new(a.sin(), a.cos());
            let max = 0.2 + 2.0 * rand();
            let reference = Scene::sweep_reference(&s.robot_statics, &Ball::new(0.35), p, u, max);
            let ray = s
                .robot_cspace
                .cast_ray(&Pose::IDENTITY, &Ray::new(p, u), max, true);
            let near = s.robot_near(p, max, max);
            assert_eq!(
                near.sweep_hits(p, u, max),
                ray.is_some(),
                "near list at {p:?}"
            );
            // The near list (with its segment-box filter) finds exactly the compound's first
            // hit of a range ray.
            let range = s
                .robot_statics
                .cast_ray(&Pose::IDENTITY, &Ray::new(p, u), max, true);
            assert_eq!(
                near.ray(p, u, max).map(f64::to_bits),
                range.map(f64::to_bits),
                "range ray at {p:?} along {u:?}"
            );
            match (reference, ray) {
                (Some(a), Some(b)) => {
                    hits += 1;
                    assert!((a - b).abs() < 1e-5, "toi {a} vs {b} at {p:?} along {u:?}");
                }
                (None, None) => {}
                (a, b) => {
                    let t = a.or(b).unwrap();
                    assert!(
                        t > max - 1e-6,
                        "only one hit ({a:?}, {b:?}) at {p:?} along {u:?}"
                    );
                }
            }
        }
        assert!(
            hits > 1000,
            "the sample must hit often enough to mean something: {hits}"
        );
    }

    /// The triangle and move of a proptest failure (properties.proptest-regressions): the disc
    /// 0.56 from the triangle's west edge, moving SE almost head-on into it, touches it after
    /// 0.214. Parry's round-polygon ray cast (GJK) reported no hit, and the robot walked in.
    #[test]
    fn polygon_cspace_catches_a_head_on_sweep() {
        let layout = Layout {
            arena: [30.0, 30.0],
            start: [5.0, 5.0],
            goal: [27.0, 27.0],
            lair: Rect::new([1.0, 26.0], [4.0, 29.0]),
            obstacles: vec![Obstacle::Polygon(vec![
                [20.6372386091493, 12.075815881487221],
                [23.604327038828814, 12.075815881487221],
                [22.120782823989057, 14.301132203746857],
            ])],
        };
        let s = Scene::new(&layout, true, 0.35, 0.35);
        let p = Vector::new(20.739518858652495, 13.238970759602338);
        let u = DIRECTIONS[3];
        assert!((s.clearance(p) - 0.5601).abs() < 1e-4);
        let toi = s
            .robot_cspace
            .cast_ray(&Pose::IDENTITY, &Ray::new(p, u), 1.0, true)
            .expect("the sweep SE hits the triangle");
        let reference = Scene::sweep_reference(&s.robot_statics, &Ball::new(0.35), p, u, 1.0)
            .expect("the shape cast hits too");
        assert!((toi - reference).abs() < 1e-5, "{toi} vs {reference}");
        assert!((s.clearance(p + toi * u) - 0.35).abs() < 1e-9);
        assert!(s.robot_sweep_hits(p, u, 1.0));
        assert!(s.robot_near(p, 1.5, 2.0).sweep_hits(p, u, 1.0));
        assert!(!s.robot_sweep_hits(p, u, toi - 1e-6));
        assert!(
            s.object_sweep_hits(p, u, 1.0),
            "the object's cspace is built the same way"
        );
    }

    /// Polygon sweeps against the definition: the disc swept along [p, p + max u] touches the
    /// polygon iff that segment comes within r of it (parry's segment-polygon distance), for
    /// random triangles of the property test's kind and random sweeps near them.
    #[test]
    fn polygon_sweeps_hit_iff_the_segment_comes_within_the_radius() {
        use crate::geometry::parry::query;
        use crate::geometry::parry::shape::Segment;
        let mut rand = crate::test_support::uniform(0x2545_F491_4F6C_DD1D);
        let (mut hits, mut n) = (0, 0);
        for _ in 0..200 {
            let (x0, y0, k) = (3.0 + 22.0 * rand(), 3.0 + 22.0 * rand(), 0.5 + 2.5 * rand());
            let tri = Obstacle::Polygon(vec![[x0, y0], [x0 + 2.0 * k, y0], [x0 + k, y0 + 1.5 * k]]);
            let layout = Layout {
                arena: [30.0, 30.0],
                start: [0.5, 0.5],
                goal: [29.5, 29.5],
                lair: Rect::new([0.1, 29.0], [0.2, 29.1]),
                obstacles: vec![tri.clone()],
            };
            let s = Scene::new(&layout, true, 0.35, 0.35);
            let (pose, shape) = tri.shape();
            for _ in 0..500 {
                let c = Vector::new(x0 + k, y0 + 0.5 * k);
                let p = c + Vector::new(4.0 * k * (rand() - 0.5), 4.0 * k * (rand() - 0.5));
                if s.clearance(p) <= 0.35 + 1e-6 {
                    continue;
                }
                let a = std::f64::consts::TAU * rand();
                let u = Vector::new(a.sin(), a.cos());
                let max = 0.2 + 2.0 * rand();
                let end = p + max * u;
                // Clear of the walls at both ends is clear of them all along (a convex arena).
                if !(0.36..=29.64).contains(&end.x) || !(0.36..=29.64).contains(&end.y) {
                    continue;
                }
                let seg = Segment::new(p, end);
                let d = query::distance(&Pose::IDENTITY, &seg, &pose, &*shape)
                    .unwrap()
                    .distance;
                if (d - 0.35).abs() < 1e-6 {
                    continue;
                }
                n += 1;
                let expected = d < 0.35;
                assert_eq!(
                    s.robot_sweep_hits(p, u, max),
                    expected,
                    "sweep from {p:?} along {u:?} for {max}, distance {d}"
                );
                hits += usize::from(expected);
            }
        }
        assert!(n > 50_000 && hits > 5_000, "{n} sweeps, {hits} hits");
    }

    #[test]
    fn sweeps_and_rays_hit_what_is_in_the_way() {
        let s = scene();
        let p = Vector::new(7.0, 10.0); // 1.0 west of O1: the disc edge is 0.65 away
        assert!(s.robot_sweep_hits(p, DIRECTIONS[2], 1.0), "east into O1");
        assert!(!s.robot_sweep_hits(p, DIRECTIONS[2], 0.6));
        assert!(!s.robot_sweep_hits(p, DIRECTIONS[6], 1.0), "west is free");
        let near = s.robot_near(p, 1.5, 2.0);
        assert!(near.sweep_hits(p, DIRECTIONS[2], 1.0));
        assert!(!near.sweep_hits(p, DIRECTIONS[6], 1.0));
        let d = near.ray(p, DIRECTIONS[2], 2.0).unwrap();
        assert!((d - 1.0).abs() < 1e-9, "ray east hits O1 at 1.0, got {d}");
        assert_eq!(near.ray(p, DIRECTIONS[6], 2.0), None);
    }
}
