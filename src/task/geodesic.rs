//! The geodesic judge (docs/DECISIONS.md W2): the correct move is the one that most shortens the
//! path around obstacles to the current target (the object when not carrying, the goal when
//! carrying), not the straight line. It rewrites the correct sets and gains of a [`Sensing`]
//! before any slot acts or is judged, so the `oracle` learner kind under this judge is the
//! planner oracle, and every judgement, reward and metric is path-aware.
//!
//! - Target seen: when the robot's disc can slide straight to the target from the robot and
//!   from every feasible next position, the path is the straight line and the thesis's local
//!   sets stand unchanged.
//! - Otherwise every distance is read off the distance field of sim2d's occupancy grid (one
//!   metric for all 8 moves, so that their gains compare): `gain_target` is the decrease of
//!   the path length, C_target the feasible moves within [`TIE`] of the best.
//! - Avoid (blocked): among the thesis's avoid moves (aside of d*), those that most shorten the
//!   path; when none shortens it (the back of a U), the feasible moves other than d* that
//!   most shorten it.
//! - Escape to the lair (`escape_target = to_lair`): the same towards the lair's centre. Escape
//!   away from the predator stays local (no path to follow).
//!
//! The goal's and the lair's fields are built once per world; the object's when the object has
//! moved since it was last built and the straight line does not serve.

use sim2d::geometry::DIRECTIONS;
use sim2d::navigation::{DistanceField, Grid};
use sim2d::{EscapeTarget, Real, Sensing, Vector, World};

/// Moves whose path gains are within this of the best tie (the octile metric makes exact
/// ties between the two moves beside the path's direction).
pub const TIE: Real = 1e-6;

/// Which judge decides a correct move.
#[derive(
    Clone,
    Copy,
    Debug,
    Default,
    PartialEq,
    Eq,
    Hash,
    serde::Serialize,
    serde::Deserialize,
    schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Judge {
    /// The thesis's: towards the target's straight line (DESIGN B6).
    #[default]
    Local,
    /// Along the shortest path around obstacles (docs/DECISIONS.md W2).
    Geodesic,
}

/// The distance fields of one world (its layout with obstacles on or off).
#[derive(Clone, Debug)]
pub struct Paths {
    obstacles: bool,
    grid: Grid,
    goal: DistanceField,
    lair: DistanceField,
    object: ObjectField,
    /// The descent from the robot, reused by [`Paths::waypoint`].
    chain: Vec<Vector>,
}

/// Cells of the path [`Paths::waypoint`] looks along (0.5 each: longer than any path of the
/// 40 x 40 arena that stays in sight).
const WAYPOINT_CELLS: usize = 256;

impl Paths {
    pub fn new(world: &World) -> Paths {
        let cfg = world.config();
        let grid = Grid::for_robot(&cfg.layout, cfg.obstacles_enabled, cfg.robot_radius);
        Paths {
            obstacles: cfg.obstacles_enabled,
            goal: DistanceField::new(&grid, world.goal()),
            lair: DistanceField::new(&grid, world.lair_centre()),
            object: ObjectField::default(),
            chain: Vec::with_capacity(WAYPOINT_CELLS),
            grid,
        }
    }

    /// Do these fields belong to `world`'s geometry? (Obstacles are toggled between phases.)
    pub fn fits(&self, world: &World) -> bool {
        self.obstacles == world.config().obstacles_enabled
    }

    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// Geodesic distance from the robot to the current target (the object or the goal).
    pub fn distance_to_target(&mut self, world: &World) -> Real {
        let r = world.state().robot;
        let t = world.target();
        if world.segment_clear(r, t) {
            return (t - r).length();
        }
        let carrying = world.state().carrying;
        let step = world.config().step;
        field_for(
            &self.grid,
            &self.goal,
            &mut self.object,
            carrying,
            t,
            r,
            step,
        )
        .distance(&self.grid, r)
    }

    /// The point the robot aims at under `task.target_sector = "path"` (docs/DECISIONS.md
    /// W11): the target itself when the robot's disc can slide straight to it (or obstacles
    /// are off), else the farthest point of the shortest path around obstacles that the robot
    /// sees. The path is the field's steepest descent from the robot; the last point in sight
    /// is found by bisection along it (sight lost once is taken as lost: the descent bends
    /// round the obstacle that hides the rest).
    pub fn waypoint(&mut self, world: &World) -> Vector {
        let r = world.state().robot;
        let t = world.target();
        if !world.config().obstacles_enabled || world.segment_clear(r, t) {
            return t;
        }
        let field = field_for(
            &self.grid,
            &self.goal,
            &mut self.object,
            world.state().carrying,
            t,
            r,
            world.config().step,
        );
        field.descent(&self.grid, r, WAYPOINT_CELLS, &mut self.chain);
        let chain = &self.chain;
        // chain[lo] in sight (or lo = 0: the robot's own cell, the best there is), chain[hi]
        // not.
        let (mut lo, mut hi) = (0, chain.len());
        if hi == 0 {
            return t;
        }
        while hi - lo > 1 {
            let mid = (lo + hi) / 2;
            if world.segment_clear(r, chain[mid]) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        // The robot's own cell says no direction: at least the next one along the path.
        chain[lo.max(1).min(chain.len() - 1)]
    }

    /// The point d* aims at under the `path` profile: `thesis` is the robot's sensing towards
    /// the target (the straight line). In sight (the straight line serves, as the geodesic
    /// judge decides it), the target itself; otherwise a point along the move that most
    /// shortens the path around obstacles among the feasible ones, of the moves tied for best
    /// the one nearest the bearing of the waypoint in sight ([`Paths::waypoint`]), so that d*
    /// is the planner's move and a frozen L1 that moves towards d* follows the path.
    pub fn path_aim(&mut self, world: &World, thesis: &Sensing) -> Vector {
        let t = world.target();
        if !world.config().obstacles_enabled {
            return t;
        }
        let r = world.state().robot;
        let step = world.config().step;
        let Some(gains) = self.path_gains(world, r, t, thesis.feasible, step, Aim::Target) else {
            return t;
        };
        let best = best(&gains, thesis.feasible);
        if best == 0 {
            return t;
        }
        let towards = self.waypoint(world) - r;
        let d = (0..8)
            .filter(|d| best >> d & 1 == 1)
            .max_by(|&a, &b| {
                let (ua, ub) = (DIRECTIONS[a], DIRECTIONS[b]);
                towards.dot(ua).total_cmp(&towards.dot(ub)).then(b.cmp(&a))
            })
            .expect("best is not empty");
        r + step * DIRECTIONS[d]
    }

    /// Rewrite `s`'s correct sets and gains to follow the path (see the module doc). `s` must
    /// be `world.sense()` of the current state.
    pub fn refine(&mut self, world: &World, s: &mut Sensing) {
        if !world.config().obstacles_enabled {
            // A convex arena: the straight line is the path.
            return;
        }
        let step = world.config().step;
        let r = world.state().robot;
        let target = world.target();
        if let Some(gains) = self.path_gains(world, r, target, s.feasible, step, Aim::Target) {
            s.gain_target = gains;
            s.correct_target = best(&gains, s.feasible);
            if s.blocked {
                let aside = s.correct_avoid & !(1 << s.target_sector);
                let best_aside = best(&gains, aside);
                let shortens = (0..8).any(|d| best_aside >> d & 1 == 1 && gains[d] > TIE);
                s.correct_avoid = if shortens {
                    best_aside
                } else {
                    let others = s.feasible & !(1 << s.target_sector);
                    match best(&gains, others) {
                        0 => s.feasible,
                        m => m,
                    }
                };
            }
        }
        if s.danger
            && world.config().escape_target == EscapeTarget::ToLair
            && let Some(gains) =
                self.path_gains(world, r, world.lair_centre(), s.feasible, step, Aim::Lair)
        {
            s.gain_escape = gains;
            s.correct_escape = best(&gains, s.feasible);
        }
    }

    /// Path gains of the 8 moves towards `t` (infeasible: -step), or `None` when the straight
    /// line serves (the robot and every feasible next position see `t`).
    fn path_gains(
        &mut self,
        world: &World,
        r: Vector,
        t: Vector,
        feasible: u8,
        step: Real,
        aim: Aim,
    ) -> Option<[Real; 8]> {
        let seen = world.segment_clear(r, t)
            && (0..8).all(|d| {
                feasible >> d & 1 == 0 || world.segment_clear(r + step * DIRECTIONS[d], t)
            });
        if seen {
            return None;
        }
        let grid = &self.grid;
        let field = match aim {
            Aim::Target => field_for(
                grid,
                &self.goal,
                &mut self.object,
                world.state().carrying,
                t,
                r,
                step,
            ),
            Aim::Lair => &self.lair,
        };
        let d0 = field.distance(grid, r);
        Some(std::array::from_fn(|d| {
            if feasible >> d & 1 == 1 {
                let dn = field.distance(grid, r + step * DIRECTIONS[d]);
                if d0.is_finite() && dn.is_finite() {
                    d0 - dn
                } else if dn.is_finite() {
                    0.0
                } else {
                    -step
                }
            } else {
                -step
            }
        }))
    }
}

/// The object's field and what it was last searched for: the target's bits and the robot's
/// window (cell and reach), all a field depends on. One iteration asks for the same field up
/// to three times (the path profile's aim and waypoint, the judge's refinement).
#[derive(Clone, Debug, Default)]
struct ObjectField {
    field: DistanceField,
    searched: Option<(u64, u64, i64, i64, usize)>,
}

/// The field towards the current target `t`: the goal's while carrying, else the object's,
/// searched from `t` until the cells around the robot at `r` are final (the object moves
/// almost every iteration, so it is searched again whenever it or the robot's cell moved).
fn field_for<'a>(
    grid: &Grid,
    goal: &'a DistanceField,
    object: &'a mut ObjectField,
    carrying: bool,
    t: Vector,
    r: Vector,
    step: Real,
) -> &'a DistanceField {
    if carrying {
        return goal;
    }
    // The cells the robot's moves read must be final: a step and the 2-cell reach of
    // `DistanceField::distance`, with a cell to spare.
    let window = (step / sim2d::navigation::CELL).ceil() as usize + 3;
    let cell = |x: Real| (x / sim2d::navigation::CELL).floor().max(0.0) as i64;
    let key = (t.x.to_bits(), t.y.to_bits(), cell(r.x), cell(r.y), window);
    if object.searched != Some(key) {
        object.field.compute_around(grid, t, Some((r, window)));
        object.searched = Some(key);
    }
    &object.field
}

#[derive(Clone, Copy)]
enum Aim {
    Target,
    Lair,
}

/// The moves of `allowed` whose gain is within [`TIE`] of the best among them.
fn best(gains: &[Real; 8], allowed: u8) -> u8 {
    let top = (0..8)
        .filter(|d| allowed >> d & 1 == 1)
        .map(|d| gains[d])
        .fold(Real::NEG_INFINITY, Real::max);
    (0..8u8)
        .filter(|&d| allowed >> d & 1 == 1 && gains[d as usize] >= top - TIE)
        .fold(0, |m, d| m | 1 << d)
}

#[cfg(test)]
mod tests {
    use super::*;
    use sim2d::{Layout, WorldConfig};

    fn world(layout: &str) -> World {
        let text = std::fs::read_to_string(format!(
            "{}/layouts/{layout}.toml",
            env!("CARGO_MANIFEST_DIR")
        ))
        .unwrap();
        let cfg = WorldConfig {
            layout: Layout::from_toml_str(&text).unwrap(),
            p_danger: 0.0,
            ..Default::default()
        };
        World::new(cfg, 3).unwrap()
    }

    #[test]
    fn in_the_open_the_geodesic_judge_is_the_local_one() {
        let mut w = World::new(WorldConfig::default(), 1).unwrap();
        w.place(Vector::new(20.0, 20.0), Vector::new(24.0, 22.0))
            .unwrap();
        let mut paths = Paths::new(&w);
        let local = w.sense();
        let mut s = local;
        paths.refine(&w, &mut s);
        assert_eq!(s, local);
    }

    /// The U-trap, carrying, the robot under the U's closed back and the goal due north beyond
    /// it: the world, its fields and the thesis's sensing (blocked towards north).
    fn under_the_back_of_the_u() -> (World, Paths, Sensing) {
        let mut w = world("u_trap");
        w.place(Vector::new(20.5, 27.5), Vector::new(5.0, 5.0))
            .unwrap();
        w.set_carrying(true);
        let paths = Paths::new(&w);
        let local = w.sense();
        assert!(local.blocked, "north is the back of the U");
        (w, paths, local)
    }

    #[test]
    fn in_the_open_the_path_profile_senses_as_the_thesis() {
        let mut w = World::new(WorldConfig::default(), 1).unwrap();
        w.place(Vector::new(20.0, 20.0), Vector::new(24.0, 22.0))
            .unwrap();
        let mut paths = Paths::new(&w);
        assert_eq!(paths.waypoint(&w), w.target());
        assert_eq!(paths.path_aim(&w, &w.sense()), w.target());
    }

    #[test]
    fn in_the_u_trap_the_path_profile_points_out_of_the_mouth() {
        let (w, mut paths, local) = under_the_back_of_the_u();
        let waypoint = paths.waypoint(&w);
        assert_ne!(waypoint, w.target());
        assert!(
            w.segment_clear(w.state().robot, waypoint),
            "the waypoint is in sight"
        );
        let before = paths.distance_to_target(&w);
        // The waypoint lies on the path: nearer the goal along it than the robot is.
        let mut there = w.clone();
        there.place(waypoint, Vector::new(5.0, 5.0)).unwrap();
        there.set_carrying(true);
        assert!(paths.distance_to_target(&there) < before - 1.0);
        // d* is the planner's move: feasible, and it shortens the path as much as any move.
        let s = w.sense_towards(paths.path_aim(&w, &local));
        assert_ne!(s.target_sector, local.target_sector);
        assert!(s.feasible >> s.target_sector & 1 == 1, "{s:?}");
        let mut s_geodesic = s;
        paths.refine(&w, &mut s_geodesic);
        assert!(
            s_geodesic.correct_target >> s.target_sector & 1 == 1,
            "{s_geodesic:?}"
        );
        assert!(s_geodesic.gain_target[s.target_sector as usize] > 0.0);
    }

    #[test]
    fn in_the_u_trap_the_avoid_moves_shorten_the_path() {
        let (w, mut paths, local) = under_the_back_of_the_u();
        let mut s = local;
        paths.refine(&w, &mut s);
        // The path leaves by the U's mouth: every correct avoid move shortens it.
        assert_ne!(s.correct_avoid, 0);
        for d in 0..8 {
            if s.correct_avoid >> d & 1 == 1 {
                assert!(s.gain_target[d] > 0.0, "move {d}: {:?}", s.gain_target);
            }
        }
        assert!(paths.distance_to_target(&w) > 20.0);
    }
}
