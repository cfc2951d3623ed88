//! Scenario set-ups: the world put directly into a situation a training protocol asks for —
//! the robot at a random free spot, a danger episode started or ended, a one-step avoid
//! situation (blocked or not) — each drawn from the world's own random stream. The dynamics
//! stay in `world`; what a schedule does with these situations is the controller's.

use std::sync::LazyLock;

use rand::RngExt;

use crate::error::Error;
use crate::geometry::{DIRECTIONS, Real, Vector, sector, sector_of_bearing};
use crate::scene::Near;
use crate::world::{FAST_EPS, SPAWN_ATTEMPTS, TRIAL_ROBOT_ATTEMPTS, TRIAL_TARGET_ATTEMPTS, World};

impl World {
    /// Put the robot at a random free position, at least
    /// `respawn_min_distance` from the object when it is in the world.
    pub fn place_robot_random(&mut self) {
        let r = self.config.robot_radius;
        for min in [self.config.respawn_min_distance, 0.0] {
            for _ in 0..SPAWN_ATTEMPTS {
                let p = self.uniform_point(r);
                let c = self.scene.clearance(p);
                let far = self.state.carrying || (p - self.state.object).length() >= min;
                if c > r && far {
                    self.place_robot(p, c);
                    return;
                }
            }
        }
        let start = self.config.layout.start_point();
        self.place_robot(start, self.scene.clearance(start));
    }

    /// Start (`on`) or end a danger episode now. Starting one drops a carried
    /// object (it respawns) and makes the object a predator.
    pub fn set_danger(&mut self, on: bool) {
        if on {
            if self.state.carrying {
                self.respawn_object();
            }
            self.start_danger();
        } else {
            self.end_danger();
        }
    }

    /// A one-step avoid situation. `blocked`: robot at a random free position
    /// whose disc is within the look-ahead (1.5) of a wall or obstacle, object (the target) at
    /// distance 3..15 such that d* = sector(T) is blocked. Otherwise: random free position and
    /// target with d* not blocked. No danger, nothing carried.
    ///
    /// Rejection sampling: a robot position, then up to 20 targets (distance uniform in 3..15,
    /// bearing uniform), until one is of the wanted kind and the object fits there; else a new
    /// robot position.
    ///
    /// Speed, with the draws and the outcome of every test unchanged (each test is pure, so
    /// which are skipped or in what order they run does not matter, only that each skip is
    /// implied): the robot's clearance is bounded by the scene's clearance grid, and queried
    /// exactly only when the bounds straddle a threshold or the robot is placed; a direction's
    /// blocked bit is found (two sweeps) only when a target in its sector needs it; a target
    /// whose sector lies wholly outside the arena is rejected before its sine and cosine.
    pub fn setup_avoid_trial(&mut self, blocked: bool) -> Result<(), Error> {
        let r = self.config.robot_radius;
        let look = self.config.blocked_lookahead * self.config.step;
        let gc = self.config.respawn_goal_clearance;
        let [w, h] = self.config.layout.arena;
        let ro = self.config.object_radius;
        for _ in 0..TRIAL_ROBOT_ATTEMPTS {
            let p = self.uniform_point(r);
            // The position is rejected iff its clearance c has c <= r, or c - r > look for a
            // blocked trial. Bounds lo <= c <= hi decide that without c when they can.
            let (lo, hi) = self
                .scene
                .clearance_bounds(p)
                .unwrap_or((0.0, Real::INFINITY));
            if hi <= r || (blocked && lo - r > look) {
                continue;
            }
            let exact = if lo > r && (!blocked || hi - r <= look) {
                None
            } else {
                // A cheap lower bound rejects most of the rest for a blocked trial without the
                // exact query (same outcome).
                if blocked && self.scene.clearance_lower_bound(p) - r > look {
                    continue;
                }
                let c = self.scene.clearance(p);
                if c <= r || (blocked && c - r > look) {
                    continue;
                }
                Some(c)
            };
            let mut dirs = TrialDirections::new(exact.unwrap_or(lo));
            for _ in 0..TRIAL_TARGET_ATTEMPTS {
                let dist = 3.0 + 12.0 * self.rng.random::<Real>();
                let a = std::f64::consts::TAU * self.rng.random::<Real>();
                // d* = sector(T) is the sector of the bearing a (off a boundary).
                let sector_a = sector_of_bearing(a);
                if let Some(d) = sector_a {
                    // No point of the sector (distances 3..15) is inside the arena: the arena
                    // test below fails.
                    if !sector_meets_arena(p, d, [ro, w - ro], [ro, h - ro]) {
                        continue;
                    }
                    if dirs.blocked(self, p, d) != blocked {
                        continue;
                    }
                }
                let t = p + dist * Vector::new(a.sin(), a.cos());
                // The object's disc must be inside the arena (implied by `object_spot_ok`).
                if !(ro < t.x && t.x < w - ro && ro < t.y && t.y < h - ro) {
                    continue;
                }
                // sector(p, t) = sector_a when that is known (geometry's tested identity).
                let d = sector_a.unwrap_or_else(|| sector(p, t));
                if dirs.blocked(self, p, d) != blocked {
                    continue;
                }
                if let Some(oc) = self.trial_object_spot(t, gc) {
                    // The robot's clearance bound is exact whenever it is within the robot's
                    // reach (the world's invariant); a bound beyond it gives the same fast paths.
                    let c = match exact {
                        Some(c) => c,
                        None if lo > self.robot_reach => lo,
                        None => self.scene.clearance(p),
                    };
                    self.place_robot(p, c);
                    self.state.carrying = false;
                    self.end_danger();
                    self.place_object_at(t, oc);
                    return Ok(());
                }
            }
        }
        Err(no_avoid_trial(blocked))
    }

    /// [`Scene::object_spot_ok`] for a trial's target `t`, its object clearance bounded by the
    /// scene's grid and queried only when the bounds do not decide; returns the clearance to
    /// keep: exact, or a bound beyond the object's reach (the world's invariant: exact within
    /// it), which gives the same fast paths.
    fn trial_object_spot(&mut self, t: Vector, gc: Real) -> Option<Real> {
        let ro = self.config.object_radius;
        let c = match self.scene.object_clearance_bounds(t) {
            Some((_, hi)) if hi <= ro => return None,
            Some((lo, _)) if lo > self.object_reach => lo,
            _ => Some(self.scene.object_clearance(t)).filter(|&c| c > ro)?,
        };
        ((t - self.goal).length() >= gc).then_some(c)
    }

    /// The directions d (bit d) that are blocked (B2) for a robot at `p` whose clearance is
    /// at least `c`: the move is infeasible or its look-ahead sweep hits something.
    #[cfg(test)]
    fn blocked_directions(&self, p: Vector, c: Real) -> u8 {
        let mut dirs = TrialDirections::new(c);
        (0..8u8).fold(0, |m, d| m | u8::from(dirs.blocked(self, p, d)) << d)
    }
}

/// Blocked bits (B2) of the 8 directions at one robot position, each found on first use. The
/// static leaves within reach are gathered once, at the first sweep.
struct TrialDirections {
    /// A lower bound of the robot's clearance (exact or from the grid): beyond a sweep's reach
    /// plus the disc, the sweep cannot hit, so it is skipped (the bound only skips fewer).
    c: Real,
    known: u8,
    bits: u8,
    near: Option<Near>,
}

impl TrialDirections {
    fn new(c: Real) -> TrialDirections {
        TrialDirections {
            c,
            known: 0,
            bits: 0,
            near: None,
        }
    }

    #[inline]
    fn known(&self, d: u8) -> bool {
        self.known >> d & 1 == 1
    }

    /// Is direction d blocked at `p`: the step is infeasible or the look-ahead sweep hits?
    fn blocked(&mut self, w: &World, p: Vector, d: u8) -> bool {
        if !self.known(d) {
            let (r, step) = (w.config.robot_radius, w.config.step);
            let look = w.config.blocked_lookahead * step;
            let reach = look.max(step);
            let c = self.c;
            let b = c <= r + reach + FAST_EPS && {
                let near = self
                    .near
                    .get_or_insert_with(|| w.scene.robot_cspace_near(p, reach));
                let u = DIRECTIONS[d as usize];
                let hits = c <= r + look + FAST_EPS;
                if hits && look >= step && w.scene.sweeps_nest() {
                    // Within step implies within look: blocked iff the look-ahead sweep hits.
                    w.scene.cspace_sweep_hits(near, p, u, look)
                } else {
                    (c <= r + step + FAST_EPS && w.scene.cspace_sweep_hits(near, p, u, step))
                        || (hits && w.scene.cspace_sweep_hits(near, p, u, look))
                }
            };
            self.known |= 1 << d;
            self.bits |= u8::from(b) << d;
        }
        self.bits >> d & 1 == 1
    }
}

/// Bounding boxes of the target offsets of each sector: distances 3..15 at bearings within
/// 22.5 deg of the direction (corners and, on an axis, the arc's extreme point), grown by 1e-6
/// to cover the rounding of a target point (about 1e-14) and the 1e-9 rad boundary slack of
/// `sector_of_bearing`.
static SECTOR_BOXES: LazyLock<[(Vector, Vector); 8]> = LazyLock::new(|| {
    std::array::from_fn(|d| {
        let deg = 45.0 * d as Real;
        let mut lo = Vector::splat(Real::INFINITY);
        let mut hi = Vector::splat(Real::NEG_INFINITY);
        for b in [deg - 22.5, deg, deg + 22.5] {
            let (s, c) = b.to_radians().sin_cos();
            for rho in [3.0, 15.0] {
                let v = rho * Vector::new(s, c);
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
        (lo - Vector::splat(1e-6), hi + Vector::splat(1e-6))
    })
});

/// Can a target of sector d seen from `p` lie in the open box `xs` x `ys`?
#[inline]
fn sector_meets_arena(p: Vector, d: u8, xs: [Real; 2], ys: [Real; 2]) -> bool {
    let (lo, hi) = SECTOR_BOXES[d as usize];
    p.x + hi.x > xs[0] && p.x + lo.x < xs[1] && p.y + hi.y > ys[0] && p.y + lo.y < ys[1]
}

/// Why an avoid trial could not be set up.
fn no_avoid_trial(blocked: bool) -> Error {
    Error::Unsatisfiable {
        what: if blocked {
            "a blocked avoid trial"
        } else {
            "an unblocked avoid trial"
        },
        message: format!(
            "no robot/target pair found in {TRIAL_ROBOT_ATTEMPTS} robot positions \
             (blocked trials need obstacles; are they enabled?)"
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::WorldConfig;
    use crate::layout::Layout;

    impl World {
        /// The set-up as it was before its speed-ups (every test run, in its first order), kept
        /// to check that the fast one makes the same draws and the same trials.
        fn setup_avoid_trial_reference(&mut self, blocked: bool) -> Result<(), Error> {
            let r = self.config.robot_radius;
            let look = self.config.blocked_lookahead * self.config.step;
            let gc = self.config.respawn_goal_clearance;
            for _ in 0..TRIAL_ROBOT_ATTEMPTS {
                let p = self.uniform_point(r);
                // Most positions are far from everything: a cheap lower bound rejects them for a
                // blocked trial without the exact query (same outcome).
                if blocked && self.scene.clearance_lower_bound(p) - r > look {
                    continue;
                }
                let c = self.scene.clearance(p);
                if c <= r || (blocked && c - r > look) {
                    continue;
                }
                // Which directions are blocked here, found once for all target attempts, and only
                // when a target needs it.
                let mut blocked_mask = None;
                for _ in 0..TRIAL_TARGET_ATTEMPTS {
                    let dist = 3.0 + 12.0 * self.rng.random::<Real>();
                    let a = std::f64::consts::TAU * self.rng.random::<Real>();
                    // The tests are pure, so their order does not change the outcome: cheapest
                    // first. d* = sector(T) is the sector of the bearing a (off a boundary).
                    let mask = *blocked_mask
                        .get_or_insert_with(|| self.blocked_directions_reference(p, c));
                    if sector_of_bearing(a).is_some_and(|d| (mask >> d & 1 == 1) != blocked) {
                        continue;
                    }
                    let t = p + dist * Vector::new(a.sin(), a.cos());
                    // The object's disc must be inside the arena (implied by `object_spot_ok`).
                    let [w, h] = self.config.layout.arena;
                    let ro = self.config.object_radius;
                    if !(ro < t.x && t.x < w - ro && ro < t.y && t.y < h - ro) {
                        continue;
                    }
                    if (mask >> sector(p, t) & 1 == 1) == blocked
                        && self
                            .scene
                            .object_spot_clearance(&self.config.layout, t, gc)
                            .is_some()
                    {
                        self.place_robot(p, c);
                        self.state.carrying = false;
                        self.end_danger();
                        self.place_object(t);
                        return Ok(());
                    }
                }
            }
            Err(no_avoid_trial(blocked))
        }

        /// The directions d (bit d) that are blocked (B2) for a robot at `p` with clearance `c`:
        /// the move is infeasible or its look-ahead sweep hits something. The static leaves within
        /// reach are gathered once for all 16 sweeps.
        fn blocked_directions_reference(&self, p: Vector, c: Real) -> u8 {
            let (r, step) = (self.config.robot_radius, self.config.step);
            let look = self.config.blocked_lookahead * step;
            if c > r + look.max(step) + FAST_EPS {
                return 0;
            }
            let near = self.scene.robot_near(p, look.max(step), 0.0);
            (0..8u8).fold(0, |m, d| {
                let u = DIRECTIONS[d as usize];
                let infeasible = c <= r + step + FAST_EPS && near.sweep_hits(p, u, step);
                let hits = c <= r + look + FAST_EPS && near.sweep_hits(p, u, look);
                if infeasible || hits { m | 1 << d } else { m }
            })
        }
    }

    fn world() -> World {
        World::new(WorldConfig::default(), 11).unwrap()
    }

    #[test]
    fn blocked_directions_agree_with_sensing() {
        let mut w = world();
        let mut blocked_seen = 0;
        let (r, look) = (w.config.robot_radius, w.config.blocked_lookahead);
        for _ in 0..20_000 {
            let p = w.uniform_point(r);
            let c = w.scene.clearance(p);
            // Positions near something, where directions differ.
            if c <= r || c > r + look + 0.5 {
                continue;
            }
            let mask = w.blocked_directions(p, c);
            for d in 0..8u8 {
                // A target 5 units along d makes d* = d.
                let t = p + 5.0 * DIRECTIONS[d as usize];
                w.place_robot(p, c);
                w.state.object = t;
                let s = w.sense();
                assert_eq!(s.target_sector, d);
                assert_eq!(
                    s.blocked,
                    mask >> d & 1 == 1,
                    "p {p:?} d {d} mask {mask:08b}"
                );
                blocked_seen += usize::from(s.blocked);
            }
        }
        assert!(blocked_seen > 1_000, "{blocked_seen}");
    }

    /// The fast set-up draws what the reference draws and poses the same trials, bit for bit:
    /// on the default layout and on one with a disc and a polygon (other parry leaves), with
    /// and without obstacles, blocked and unblocked in a random order.
    #[test]
    fn fast_setup_matches_the_reference() {
        let layout = crate::test_support::mixed_layout();
        let mut blocked_trials = 0;
        for (layout, obstacles, n) in [
            (Layout::default(), true, 30_000),
            (layout, true, 30_000),
            (Layout::default(), false, 3_000),
        ] {
            let cfg = WorldConfig {
                layout,
                obstacles_enabled: obstacles,
                ..WorldConfig::default()
            };
            let mut fast = World::new(cfg.clone(), 7).unwrap();
            let mut reference = World::new(cfg, 7).unwrap();
            for i in 0..n {
                let blocked = obstacles && fast.rng.random_bool(0.5);
                reference.rng = fast.rng.clone();
                let (a, b) = (
                    fast.setup_avoid_trial(blocked),
                    reference.setup_avoid_trial_reference(blocked),
                );
                assert_eq!(a.is_ok(), b.is_ok(), "trial {i}");
                assert_eq!(fast.rng, reference.rng, "draws of trial {i}");
                assert_eq!(fast.state, reference.state, "trial {i}");
                // Each clearance is exact within reach, a bound beyond it.
                let c = reference.object_clearance;
                if c <= fast.object_reach {
                    assert_eq!(fast.object_clearance.to_bits(), c.to_bits(), "trial {i}");
                } else {
                    assert!(fast.object_clearance > fast.object_reach);
                    assert!(fast.object_clearance <= c);
                }
                let c = reference.robot_clearance;
                if c <= fast.robot_reach {
                    assert_eq!(fast.robot_clearance.to_bits(), c.to_bits(), "trial {i}");
                } else {
                    assert!(fast.robot_clearance > fast.robot_reach && fast.robot_clearance <= c);
                }
                assert_eq!(fast.sense(), reference.sense(), "trial {i}");
                blocked_trials += usize::from(fast.sense().blocked);
            }
        }
        assert!(blocked_trials > 25_000, "{blocked_trials}");
    }
}
