//! Detectors, the appropriate-behaviour oracle, correct sets and graded gains, all computed on
//! the pre-move state s (DESIGN B3, B4, B6, B7, B13): the raw facts; the controller's task seam
//! turns them into messages.

use serde::{Deserialize, Serialize};

use crate::config::EscapeTarget;
use crate::geometry::{DIRECTIONS, Real, Vector, sector, turn_steps};
use crate::scene::RobotNear;
use crate::world::{FAST_EPS, World};

/// The four behaviours (B3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Behaviour {
    Chase,
    Approach,
    Avoid,
    Escape,
}

impl Behaviour {
    pub const ALL: [Behaviour; 4] = [
        Behaviour::Chase,
        Behaviour::Approach,
        Behaviour::Avoid,
        Behaviour::Escape,
    ];

    pub fn index(self) -> usize {
        self as usize
    }

    pub fn name(self) -> &'static str {
        match self {
            Behaviour::Chase => "chase",
            Behaviour::Approach => "approach",
            Behaviour::Avoid => "avoid",
            Behaviour::Escape => "escape",
        }
    }
}

/// The facts of the pre-move state s that detectors, oracle and reinforcement programs read:
/// what the robot could sense, which moves are feasible, and which are correct for each
/// behaviour. How these facts become a classifier system's message, and how an output is
/// judged, is the controller's business (sim2d knows no bit layout).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sensing {
    /// The robot carries the object: the target T is the goal (approach), else the object
    /// (chase).
    pub carrying: bool,
    /// d* = sector(T), the target-directed move.
    pub target_sector: u8,
    /// B2: the move d* is infeasible or its look-ahead sweep hits a wall or obstacle.
    pub blocked: bool,
    /// Direction of the nearest wall or obstacle among the 8 range rays (lowest d on ties);
    /// `None` when nothing is within the sensor range.
    pub nearest_obstacle: Option<u8>,
    /// The object is a predator.
    pub danger: bool,
    /// In danger, the sector of what the escape is judged against: the predator, or the lair's
    /// centre under `escape_target = to_lair`; 0 without danger.
    pub threat_sector: u8,
    /// beta*(t) of B3.
    pub appropriate: Behaviour,
    /// Bit d set iff the move d is feasible.
    pub feasible: u8,
    /// C_chase = C_approach: feasible moves minimising the distance to T (ties within
    /// tolerance).
    pub correct_target: u8,
    /// C_avoid when blocked (B6); when not blocked, F (no avoiding move is asked for).
    pub correct_avoid: u8,
    /// C_escape in danger (B6); without danger, F. Every correct set is a subset of F: an
    /// infeasible move is never correct.
    pub correct_escape: u8,
    /// B13 gains towards T: decrease of the distance to T; infeasible moves get -s.
    pub gain_target: [Real; 8],
    /// B13 gains of the escape: increase of the distance from the predator (or decrease of the
    /// distance to the lair centre, `to_lair`); infeasible -s; all 0 without danger.
    pub gain_escape: [Real; 8],
}

impl Sensing {
    /// Bit d set iff the move d is infeasible (the complement of [`Sensing::feasible`]).
    pub fn infeasible(&self) -> u8 {
        !self.feasible
    }

    /// Correct set of a behaviour: C_chase = C_approach = C_target, C_avoid, C_escape.
    pub fn correct_set(&self, behaviour: Behaviour) -> u8 {
        match behaviour {
            Behaviour::Chase | Behaviour::Approach => self.correct_target,
            Behaviour::Avoid => self.correct_avoid,
            Behaviour::Escape => self.correct_escape,
        }
    }

    /// Correctness of the executed move for beta*(t) (B7).
    pub fn move_correct(&self, dir: u8) -> bool {
        dir < 8 && self.correct_set(self.appropriate) & (1 << dir) != 0
    }
}

/// Feasible directions whose gain is within `tol` of the best feasible gain.
#[inline]
fn argmax_mask(gains: &[Real; 8], feasible: u8, tol: Real) -> u8 {
    let best = (0..8)
        .filter(|d| feasible >> d & 1 == 1)
        .map(|d| gains[d])
        .fold(Real::NEG_INFINITY, Real::max);
    (0..8u8)
        .filter(|&d| feasible >> d & 1 == 1 && gains[d as usize] >= best - tol)
        .fold(0, |m, d| m | 1 << d)
}

/// Gains of the 8 steps of length `step` from `r`: `sign` * (old distance - new distance) to
/// `t` (sign +1: approach t, -1: move away from t); infeasible moves get -step.
#[inline]
fn step_gains(r: Vector, t: Vector, step: Real, feasible: u8, sign: Real) -> [Real; 8] {
    let d0 = (r - t).length();
    std::array::from_fn(|d| {
        if feasible >> d & 1 == 1 {
            sign * (d0 - (r + step * DIRECTIONS[d] - t).length())
        } else {
            -step
        }
    })
}

impl World {
    /// Sense the pre-move state s: messages, blocked, oracle, correct sets and gains.
    #[inline]
    pub fn sense(&self) -> Sensing {
        self.sense_towards(self.target())
    }

    /// [`World::sense`] with the sector of T (d*), blocked, the avoid set and the target's
    /// gains and correct set measured towards `aim` instead of the target itself: a waypoint
    /// the robot sees on its path to the target (the caller's choice; `sense` passes the
    /// target, the thesis's straight line).
    pub fn sense_towards(&self, aim: Vector) -> Sensing {
        let cfg = &self.config;
        let st = &self.state;
        let (r, c, step) = (st.robot, self.robot_clearance, cfg.step);
        let tol = cfg.tie_tolerance;
        let target = aim;
        let carrying = st.carrying;
        let danger = st.danger();

        // Slow path only: gather the static leaves within reach once, then every sweep and
        // ray below is tested against those few leaves.
        let look = cfg.blocked_lookahead * step;
        let near = (c <= self.robot_reach)
            .then(|| self.scene.robot_near(r, look.max(step), cfg.sensor_range));
        let hits = |d: u8, len: Real| {
            near.as_ref()
                .is_some_and(|n| n.sweep_hits(r, DIRECTIONS[d as usize], len))
        };
        let lookahead_hits = |d: u8| c <= cfg.robot_radius + look + FAST_EPS && hits(d, look);

        let feasible = if c > cfg.robot_radius + step + FAST_EPS {
            0xFF
        } else {
            (0..8u8).fold(0, |m, d| if hits(d, step) { m } else { m | 1 << d })
        };

        let d_star = sector(r, target);
        let blocked = feasible >> d_star & 1 == 0 || lookahead_hits(d_star);
        let nearest_obstacle = match &near {
            Some(n) if c <= cfg.sensor_range => nearest_ray_hit(n, r, cfg.sensor_range),
            _ => None,
        };

        let gain_target = step_gains(r, target, step, feasible, 1.0);
        let correct_target = argmax_mask(&gain_target, feasible, tol);
        let correct_avoid = if blocked {
            avoid_set(d_star, feasible, lookahead_hits)
        } else {
            feasible
        };
        let (threat_sector, gain_escape, correct_escape) = if danger {
            let (dir, gains) = match cfg.escape_target {
                EscapeTarget::AwayFromPredator => (
                    sector(r, st.object),
                    step_gains(r, st.object, step, feasible, -1.0),
                ),
                EscapeTarget::ToLair => (
                    sector(r, self.lair_centre),
                    step_gains(r, self.lair_centre, step, feasible, 1.0),
                ),
            };
            (dir, gains, argmax_mask(&gains, feasible, tol))
        } else {
            (0, [0.0; 8], feasible)
        };

        let appropriate = if danger {
            Behaviour::Escape
        } else if blocked {
            Behaviour::Avoid
        } else if carrying {
            Behaviour::Approach
        } else {
            Behaviour::Chase
        };

        Sensing {
            carrying,
            target_sector: d_star,
            blocked,
            nearest_obstacle,
            danger,
            threat_sector,
            appropriate,
            feasible,
            correct_target,
            correct_avoid,
            correct_escape,
            gain_target,
            gain_escape,
        }
    }
}

/// Direction of the nearest wall/obstacle among the 8 range rays (lowest d on ties).
fn nearest_ray_hit(near: &RobotNear, r: Vector, range: Real) -> Option<u8> {
    let mut best: Option<(Real, u8)> = None;
    for (d, u) in DIRECTIONS.iter().enumerate() {
        if let Some(t) = near.ray(r, *u, range)
            && best.is_none_or(|(bt, _)| t < bt)
        {
            best = Some((t, d as u8));
        }
    }
    best.map(|(_, d)| d)
}

/// C_L2 when blocked (B6): feasible d != d* at most 90 deg from d* whose look-ahead is free;
/// if none, drop the look-ahead; if none, F minus d*; if none, F.
fn avoid_set(d_star: u8, feasible: u8, lookahead_hits: impl Fn(u8) -> bool) -> u8 {
    let aside = (0..8u8)
        .filter(|&d| feasible >> d & 1 == 1 && matches!(turn_steps(d, d_star), 1 | 2))
        .fold(0u8, |m, d| m | 1 << d);
    let clear = (0..8u8)
        .filter(|&d| aside >> d & 1 == 1 && !lookahead_hits(d))
        .fold(0u8, |m, d| m | 1 << d);
    [clear, aside, feasible & !(1 << d_star), feasible]
        .into_iter()
        .find(|&m| m != 0)
        .unwrap_or(0)
}
