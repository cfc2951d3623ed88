//! The world: robot, moving object and their dynamics (DESIGN B1, B2), the task cycle
//! chase -> catch -> approach -> deliver -> respawn and danger episodes. Sensing (detectors,
//! oracle, correct sets, gains) is in [`crate::sensing`], scenario set-ups in
//! [`crate::scenario`].
//!
//! Fast path: the world keeps a lower bound of the robot's clearance (distance from its centre
//! to the nearest wall or obstacle). Clearance is 1-Lipschitz, so after a step of length s the
//! old bound minus s is still a bound; an exact parry distance query is made only when the bound
//! drops below the reach of every test (a move, the blocked look-ahead, the range rays). When it
//! is above, all 8 moves are feasible, nothing is blocked and no ray hits, with no query at all.
//! The object does the same with its own clearance.

use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};

use crate::config::WorldConfig;
use crate::error::Error;
use crate::geometry::{DIRECTIONS, Real, Vector, direction, sector, vector_serde};
use crate::scene::Scene;

/// Safety margin of the clearance fast paths (covers rounding of positions).
pub(crate) const FAST_EPS: Real = 1e-9;
pub(crate) const SPAWN_ATTEMPTS: usize = 10_000;
pub(crate) const TRIAL_ROBOT_ATTEMPTS: usize = 20_000;
pub(crate) const TRIAL_TARGET_ATTEMPTS: usize = 20;

/// The moving object's role (B2).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum ObjectMode {
    #[default]
    Prey,
    Predator,
}

/// How a danger episode ended (B2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum DangerEnd {
    /// The robot stayed in the lair for T_hide consecutive iterations.
    Hidden,
    /// T_danger_max iterations passed.
    Timeout,
    /// The predator reached the robot (a failure; the object respawns as prey).
    Captured,
}

/// What happened in one `update_objects` call.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Events {
    pub caught: bool,
    pub delivered: bool,
    pub respawned: bool,
    pub danger_started: bool,
    pub danger_end: Option<DangerEnd>,
}

impl Events {
    pub const CAUGHT: u16 = 1;
    pub const DELIVERED: u16 = 2;
    pub const RESPAWNED: u16 = 4;
    pub const DANGER_STARTED: u16 = 8;
    pub const HIDDEN: u16 = 16;
    pub const TIMEOUT: u16 = 32;
    pub const CAPTURED: u16 = 64;

    pub fn captured(&self) -> bool {
        self.danger_end == Some(DangerEnd::Captured)
    }

    /// The events as a bit set (the `Events::*` constants), for compact logs.
    pub fn bits(&self) -> u16 {
        let mut b = 0;
        b |= if self.caught { Self::CAUGHT } else { 0 };
        b |= if self.delivered { Self::DELIVERED } else { 0 };
        b |= if self.respawned { Self::RESPAWNED } else { 0 };
        b |= if self.danger_started {
            Self::DANGER_STARTED
        } else {
            0
        };
        b |= match self.danger_end {
            None => 0,
            Some(DangerEnd::Hidden) => Self::HIDDEN,
            Some(DangerEnd::Timeout) => Self::TIMEOUT,
            Some(DangerEnd::Captured) => Self::CAPTURED,
        };
        b
    }
}

/// Result of a robot move.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MoveOutcome {
    /// False: the swept disc would touch a wall or obstacle, the robot stayed (a collision).
    pub feasible: bool,
}

/// Running totals since the last `reset`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct WorldCounters {
    pub catches: u64,
    pub deliveries: u64,
    pub captures: u64,
    pub hides: u64,
    pub timeouts: u64,
    pub danger_episodes: u64,
    pub collisions: u64,
    pub respawns: u64,
}

/// The dynamic state of the world (everything but the config, the rng and the geometry).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WorldState {
    #[serde(with = "vector_serde")]
    pub robot: Vector,
    /// Object position; meaningless while `carrying` (the object is removed).
    #[serde(with = "vector_serde")]
    pub object: Vector,
    /// Prey heading in radians clockwise from north.
    pub object_heading: Real,
    pub mode: ObjectMode,
    pub carrying: bool,
    /// Iterations since the current danger episode started.
    pub danger_iterations: u32,
    /// Consecutive iterations the robot has been in the lair during this danger episode.
    pub hide_iterations: u32,
    /// `update_objects` calls since the last reset.
    pub iteration: u64,
    pub counters: WorldCounters,
}

impl WorldState {
    /// `danger` of B2: the object is a predator.
    pub fn danger(&self) -> bool {
        self.mode == ObjectMode::Predator
    }

    /// The object's position when it is in the world (not carried).
    pub fn object_position(&self) -> Option<Vector> {
        (!self.carrying).then_some(self.object)
    }
}

/// A checkpoint of a world: config + dynamic state + rng; the parry geometry is rebuilt on load.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct WorldSnapshot {
    pub config: WorldConfig,
    pub state: WorldState,
    pub rng: Xoshiro256PlusPlus,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(into = "WorldSnapshot", try_from = "WorldSnapshot")]
pub struct World {
    pub(crate) config: WorldConfig,
    pub(crate) state: WorldState,
    pub(crate) rng: Xoshiro256PlusPlus,
    pub(crate) scene: Scene,
    /// Lower bound of `scene.clearance(robot)`; exact whenever it is <= `robot_reach`.
    pub(crate) robot_clearance: Real,
    /// Lower bound of `scene.object_clearance(object)`; exact whenever <= `object_reach`.
    pub(crate) object_clearance: Real,
    /// Clearance beyond which no robot test can hit anything: max(r + s, r + lookahead s, range).
    pub(crate) robot_reach: Real,
    pub(crate) object_reach: Real,
    pub(crate) goal: Vector,
    pub(crate) lair_centre: Vector,
}

impl From<World> for WorldSnapshot {
    fn from(w: World) -> Self {
        w.to_state()
    }
}

impl TryFrom<WorldSnapshot> for World {
    type Error = Error;
    fn try_from(s: WorldSnapshot) -> Result<Self, Error> {
        World::from_state(s)
    }
}

impl World {
    /// A world at phase start (robot at R0, object respawned as prey); fails on a bad config.
    pub fn new(config: WorldConfig, seed: u64) -> Result<World, Error> {
        let mut w = Self::build(config, Xoshiro256PlusPlus::seed_from_u64(seed))?;
        w.reset();
        Ok(w)
    }

    fn build(config: WorldConfig, rng: Xoshiro256PlusPlus) -> Result<World, Error> {
        config.validate()?;
        let scene = Scene::new(
            &config.layout,
            config.obstacles_enabled,
            config.robot_radius,
            config.object_radius,
        );
        let r = config.robot_radius;
        let robot_reach = (r + config.step)
            .max(r + config.blocked_lookahead * config.step)
            .max(config.sensor_range)
            + FAST_EPS;
        let object_reach = config.object_radius + config.object_speed + FAST_EPS;
        let start = config.layout.start_point();
        Ok(World {
            goal: config.layout.goal_point(),
            lair_centre: config.layout.lair.centre(),
            state: WorldState {
                robot: start,
                object: start,
                object_heading: 0.0,
                mode: ObjectMode::Prey,
                carrying: false,
                danger_iterations: 0,
                hide_iterations: 0,
                iteration: 0,
                counters: WorldCounters::default(),
            },
            config,
            rng,
            scene,
            robot_clearance: 0.0,
            object_clearance: 0.0,
            robot_reach,
            object_reach,
        })
    }

    /// Checkpoint: config, dynamic state and rng.
    pub fn to_state(&self) -> WorldSnapshot {
        WorldSnapshot {
            config: self.config.clone(),
            state: self.state.clone(),
            rng: self.rng.clone(),
        }
    }

    /// Restore a checkpoint (re-validates the config and rebuilds the parry geometry).
    pub fn from_state(snapshot: WorldSnapshot) -> Result<World, Error> {
        let mut w = Self::build(snapshot.config, snapshot.rng)?;
        w.state = snapshot.state;
        w.refresh_clearances();
        Ok(w)
    }

    /// Put `layout` in place of the world's, its geometry rebuilt, keeping the dynamic state
    /// and the random stream (the same world as [`World::from_state`] of a snapshot with the
    /// layout swapped, without re-validating the rest of the config). Follow it with
    /// [`World::reset`]: the robot may stand inside an obstacle of the new layout. A layout
    /// invalid for the world's bodies is refused and the world left as it was.
    pub fn set_layout(&mut self, layout: crate::Layout) -> Result<(), Error> {
        layout.validate(self.config.robot_radius, self.config.object_radius)?;
        self.scene = Scene::new(
            &layout,
            self.config.obstacles_enabled,
            self.config.robot_radius,
            self.config.object_radius,
        );
        self.goal = layout.goal_point();
        self.lair_centre = layout.lair.centre();
        self.config.layout = layout;
        self.refresh_clearances();
        Ok(())
    }

    fn refresh_clearances(&mut self) {
        self.robot_clearance = self.scene.clearance(self.state.robot);
        self.object_clearance = self.scene.object_clearance(self.state.object);
    }

    pub fn config(&self) -> &WorldConfig {
        &self.config
    }

    pub fn state(&self) -> &WorldState {
        &self.state
    }

    pub fn goal(&self) -> Vector {
        self.goal
    }

    pub fn lair_centre(&self) -> Vector {
        self.lair_centre
    }

    /// The navigation target T of B2: the goal while carrying, else the object.
    #[inline]
    pub fn target(&self) -> Vector {
        if self.state.carrying {
            self.goal
        } else {
            self.state.object
        }
    }

    /// Is the robot's centre inside the lair?
    pub fn robot_in_lair(&self) -> bool {
        self.scene.in_lair(self.state.robot)
    }

    /// Exact clearance of the robot (distance from its centre to the nearest wall/obstacle).
    pub fn robot_clearance(&self) -> Real {
        self.scene.clearance(self.state.robot)
    }

    /// Phase start (B19): robot at R0, nothing carried, no danger, counters zero, object
    /// respawned at random as prey.
    pub fn reset(&mut self) {
        self.state.robot = self.config.layout.start_point();
        self.robot_clearance = self.scene.clearance(self.state.robot);
        self.state.carrying = false;
        self.respawn_object();
        self.state.iteration = 0;
        self.state.counters = WorldCounters::default();
    }

    /// Turn obstacles on or off (phases A1/A3 vs the full world); walls stay.
    pub fn set_obstacles_enabled(&mut self, on: bool) {
        if on == self.config.obstacles_enabled {
            return;
        }
        self.config.obstacles_enabled = on;
        self.scene = Scene::new(
            &self.config.layout,
            on,
            self.config.robot_radius,
            self.config.object_radius,
        );
        self.refresh_clearances();
    }

    /// Change the danger probability (phases A1 and B1 use 0).
    pub fn set_p_danger(&mut self, p: Real) -> Result<(), Error> {
        if !(0.0..=1.0).contains(&p) {
            return Err(Error::config("p_danger", p, "a probability in [0, 1]"));
        }
        self.config.p_danger = p;
        Ok(())
    }

    /// Is the step of the robot at `p` (clearance bound `c`) along direction `d` feasible?
    #[inline]
    pub(crate) fn feasible_at(&self, p: Vector, c: Real, d: u8) -> bool {
        c > self.config.robot_radius + self.config.step + FAST_EPS
            || !self
                .scene
                .robot_sweep_hits(p, direction(d), self.config.step)
    }

    /// Effector: execute one robot move in direction `dir` (0..8). An infeasible move leaves
    /// the robot in place and counts a collision. Panics if `dir >= 8`.
    pub fn execute(&mut self, dir: u8) -> MoveOutcome {
        assert!(dir < 8, "direction {dir} out of range 0..8");
        let feasible = self.feasible_at(self.state.robot, self.robot_clearance, dir);
        if feasible {
            self.state.robot += self.config.step * DIRECTIONS[dir as usize];
            self.robot_clearance -= self.config.step;
            if self.robot_clearance <= self.robot_reach {
                self.robot_clearance = self.scene.clearance(self.state.robot);
            }
        } else {
            self.state.counters.collisions += 1;
        }
        MoveOutcome { feasible }
    }

    /// The object's turn (B2): delivery, catch / capture, object motion, danger onset and the
    /// end of a danger episode (hidden, timeout, captured).
    pub fn update_objects(&mut self) -> Events {
        self.state.iteration += 1;
        let mut ev = Events::default();
        if self.state.carrying {
            if (self.state.robot - self.goal).length() <= self.config.deliver_radius {
                self.state.carrying = false;
                self.state.counters.deliveries += 1;
                ev.delivered = true;
                self.respawn_object();
                ev.respawned = true;
            }
            return ev;
        }
        // Contact is checked both after the robot's move and after the object's.
        if self.resolve_contact(&mut ev) {
            return ev;
        }
        self.move_object();
        if self.resolve_contact(&mut ev) {
            return ev;
        }
        match self.state.mode {
            ObjectMode::Prey => {
                if self.config.p_danger > 0.0 && self.rng.random_bool(self.config.p_danger) {
                    self.start_danger();
                    ev.danger_started = true;
                }
            }
            ObjectMode::Predator => {
                self.state.danger_iterations += 1;
                if self.scene.in_lair(self.state.robot) {
                    self.state.hide_iterations += 1;
                } else {
                    self.state.hide_iterations = 0;
                }
                if self.state.hide_iterations >= self.config.t_hide {
                    self.end_danger();
                    self.state.counters.hides += 1;
                    ev.danger_end = Some(DangerEnd::Hidden);
                } else if self.state.danger_iterations >= self.config.t_danger_max {
                    self.end_danger();
                    self.state.counters.timeouts += 1;
                    ev.danger_end = Some(DangerEnd::Timeout);
                }
            }
        }
        ev
    }

    /// Catch (prey) or capture (predator) when |R - O| <= catch radius.
    fn resolve_contact(&mut self, ev: &mut Events) -> bool {
        if (self.state.robot - self.state.object).length() > self.config.catch_radius {
            return false;
        }
        match self.state.mode {
            ObjectMode::Prey => {
                self.state.carrying = true;
                self.state.counters.catches += 1;
                ev.caught = true;
            }
            ObjectMode::Predator => {
                self.state.counters.captures += 1;
                ev.danger_end = Some(DangerEnd::Captured);
                self.respawn_object();
                ev.respawned = true;
            }
        }
        true
    }

    pub(crate) fn start_danger(&mut self) {
        self.state.mode = ObjectMode::Predator;
        self.state.danger_iterations = 0;
        self.state.hide_iterations = 0;
        self.state.counters.danger_episodes += 1;
    }

    pub(crate) fn end_danger(&mut self) {
        self.state.mode = ObjectMode::Prey;
        self.state.danger_iterations = 0;
        self.state.hide_iterations = 0;
    }

    /// Can the object at its position move `len` along the unit vector `u`?
    fn object_can_move(&self, u: Vector, len: Real) -> bool {
        self.object_clearance > self.config.object_radius + len + FAST_EPS
            || !self.scene.object_sweep_hits(self.state.object, u, len)
    }

    fn move_object_by(&mut self, u: Vector, len: Real) {
        self.state.object += len * u;
        self.object_clearance -= len;
        if self.object_clearance <= self.object_reach {
            self.object_clearance = self.scene.object_clearance(self.state.object);
        }
    }

    /// Prey: heading turns by U[-turn, turn]; a move that would collide draws a new heading and
    /// waits this iteration. Predator: straight at the robot, else the feasible compass
    /// direction nearest that bearing, else stay. The object never enters the lair.
    fn move_object(&mut self) {
        let speed = self.config.object_speed;
        match self.state.mode {
            ObjectMode::Prey => {
                let turn = self.config.prey_turn_deg.to_radians();
                let h = self.state.object_heading + turn * (2.0 * self.rng.random::<Real>() - 1.0);
                let h = h.rem_euclid(std::f64::consts::TAU);
                let (s, c) = h.sin_cos();
                let u = Vector::new(s, c);
                if self.object_can_move(u, speed) {
                    self.state.object_heading = h;
                    self.move_object_by(u, speed);
                } else {
                    self.state.object_heading = std::f64::consts::TAU * self.rng.random::<Real>();
                }
            }
            ObjectMode::Predator => {
                let to = self.state.robot - self.state.object;
                let dist = to.length();
                if dist == 0.0 {
                    return;
                }
                let u = to / dist;
                let len = speed.min(dist);
                if self.object_can_move(u, len) {
                    self.move_object_by(u, len);
                    return;
                }
                // Compass directions from the nearest to that bearing to the farthest.
                let s = sector(self.state.object, self.state.robot);
                for k in [0u8, 1, 7, 2, 6, 3, 5, 4] {
                    let d = (s + k) & 7;
                    let u = DIRECTIONS[d as usize];
                    if self.object_can_move(u, len) {
                        self.move_object_by(u, len);
                        return;
                    }
                }
            }
        }
    }

    pub(crate) fn uniform_point(&mut self, margin: Real) -> Vector {
        let [w, h] = self.config.layout.arena;
        let x = margin + (w - 2.0 * margin) * self.rng.random::<Real>();
        let y = margin + (h - 2.0 * margin) * self.rng.random::<Real>();
        Vector::new(x, y)
    }

    /// A random free object position (B2): disc clear of walls, obstacles and the lair, at
    /// least `respawn_goal_clearance` from G and `min_robot` from the robot; the robot-distance
    /// condition is dropped if rejection sampling fails, then the scan's spot is used.
    /// Returns the spot and its object clearance.
    fn sample_object_spot(&mut self, min_robot: Real) -> (Vector, Real) {
        let r = self.config.object_radius;
        let gc = self.config.respawn_goal_clearance;
        for min in [min_robot, 0.0] {
            for _ in 0..SPAWN_ATTEMPTS {
                let p = self.uniform_point(r);
                if (p - self.state.robot).length() >= min
                    && let Some(c) = self.scene.object_spot_clearance(&self.config.layout, p, gc)
                {
                    return (p, c);
                }
            }
        }
        let p = self
            .scene
            .fallback_spot
            .expect("layout validation guarantees a free object spot");
        (p, self.scene.object_clearance(p))
    }

    pub(crate) fn place_object(&mut self, p: Vector) {
        self.place_object_at(p, self.scene.object_clearance(p));
    }

    /// Place the object at `p` whose object clearance `clearance` is already known.
    pub(crate) fn place_object_at(&mut self, p: Vector, clearance: Real) {
        self.state.object = p;
        self.object_clearance = clearance;
    }

    /// Respawn O as prey (B2) at a random free position >= respawn_min_distance from R.
    pub(crate) fn respawn_object(&mut self) {
        let (p, c) = self.sample_object_spot(self.config.respawn_min_distance);
        self.place_object_at(p, c);
        self.state.object_heading = std::f64::consts::TAU * self.rng.random::<Real>();
        self.state.carrying = false;
        self.end_danger();
        self.state.counters.respawns += 1;
    }

    pub(crate) fn place_robot(&mut self, p: Vector, clearance: Real) {
        self.state.robot = p;
        self.robot_clearance = clearance;
    }

    /// Place robot and object directly (tests, scripted scenarios). Fails if the robot disc
    /// overlaps a wall or obstacle.
    pub fn place(&mut self, robot: Vector, object: Vector) -> Result<(), Error> {
        let c = self.scene.clearance(robot);
        if c <= self.config.robot_radius {
            return Err(Error::config(
                "robot position",
                format!("({}, {})", robot.x, robot.y),
                "a position whose disc is clear of walls and obstacles",
            ));
        }
        self.place_robot(robot, c);
        self.place_object(object);
        Ok(())
    }

    /// Set `carrying` directly (tests, scripted scenarios); carrying ends any danger.
    pub fn set_carrying(&mut self, carrying: bool) {
        self.state.carrying = carrying;
        if carrying {
            self.end_danger();
        }
    }
}
