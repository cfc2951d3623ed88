//! Detectors, the appropriate-behaviour oracle, correct sets and graded gains, all computed on
//! the pre-move state s (SPEC B3, B4, B6, B7, B13).
//!
//! Messages are 4-bit values, bit 1 (the flag, leftmost) = the MSB: `flag << 3 | direction`.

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

/// The three basic LCSs whose outputs the world can judge.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum BasicLcs {
    L1,
    L2,
    L3,
}

/// Everything the controller needs about the pre-move state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sensing {
    /// L1 input: t_type (0 chase, 1 approach) << 3 | sector of the target T.
    pub m1: u8,
    /// L2 input: blocked << 3 | (d* if blocked, else the nearest ray hit's direction or 0).
    pub m2: u8,
    /// L3 input: danger << 3 | sector of the predator (or of the lair centre, `to_lair`);
    /// 0 without danger.
    pub m3: u8,
    pub blocked: bool,
    pub danger: bool,
    pub carrying: bool,
    /// beta*(t) of B3.
    pub appropriate: Behaviour,
    /// d* = sector(T), the target-directed move.
    pub d_star: u8,
    /// Bit d set iff the move d is feasible.
    pub feasible: u8,
    /// C_L1: feasible moves minimising the distance to T (ties within tolerance).
    pub correct_l1: u8,
    /// C_L2 when blocked (B6); when not blocked L2's direction is ignored and this is F.
    pub correct_l2: u8,
    /// C_L3 in danger (B6); without danger L3's direction is ignored and this is F. Every
    /// correct set is a subset of F: an infeasible move is never correct.
    pub correct_l3: u8,
    /// B13 gains: decrease of the distance to T; infeasible moves get -s.
    pub gain_l1: [Real; 8],
    /// Same target as L1 (B13).
    pub gain_l2: [Real; 8],
    /// Increase of the distance from the predator (or decrease of the distance to the lair
    /// centre, `to_lair`); infeasible -s; all 0 without danger.
    pub gain_l3: [Real; 8],
}

impl Sensing {
    /// The 12-bit environmental message m1 << 8 | m2 << 4 | m3 (B4).
    pub fn message(&self) -> u16 {
        (self.m1 as u16) << 8 | (self.m2 as u16) << 4 | self.m3 as u16
    }

    /// Correctness of a 4-bit LCS output (flag << 3 | direction) for L1/L2/L3 (B6).
    /// `l1_flag_required`: L1 must also set its flag to t_type.
    pub fn lcs_correct(&self, lcs: BasicLcs, output: u8, l1_flag_required: bool) -> bool {
        let flag = output >> 3 & 1 == 1;
        let dir_bit = 1u8 << (output & 7);
        match lcs {
            BasicLcs::L1 => {
                self.correct_l1 & dir_bit != 0 && (!l1_flag_required || flag == self.carrying)
            }
            BasicLcs::L2 => {
                flag == self.blocked && (!self.blocked || self.correct_l2 & dir_bit != 0)
            }
            BasicLcs::L3 => flag == self.danger && (!self.danger || self.correct_l3 & dir_bit != 0),
        }
    }

    /// Correct set of a behaviour: C_chase = C_approach = C_L1, C_avoid = C_L2, C_escape = C_L3.
    pub fn correct_set(&self, behaviour: Behaviour) -> u8 {
        match behaviour {
            Behaviour::Chase | Behaviour::Approach => self.correct_l1,
            Behaviour::Avoid => self.correct_l2,
            Behaviour::Escape => self.correct_l3,
        }
    }

    /// Correctness of the executed move for beta*(t) (B7).
    pub fn move_correct(&self, dir: u8) -> bool {
        dir < 8 && self.correct_set(self.appropriate) & (1 << dir) != 0
    }

    /// Gains of an LCS (B13).
    pub fn gains(&self, lcs: BasicLcs) -> &[Real; 8] {
        match lcs {
            BasicLcs::L1 => &self.gain_l1,
            BasicLcs::L2 => &self.gain_l2,
            BasicLcs::L3 => &self.gain_l3,
        }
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
    pub fn sense(&self) -> Sensing {
        let cfg = &self.config;
        let st = &self.state;
        let (r, c, step) = (st.robot, self.robot_clearance, cfg.step);
        let tol = cfg.tie_tolerance;
        let target = self.target();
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
        let l2_dir = match &near {
            Some(n) if !blocked && c <= cfg.sensor_range => nearest_ray_hit(n, r, cfg.sensor_range),
            _ if blocked => d_star,
            _ => 0,
        };

        let gain_l1 = step_gains(r, target, step, feasible, 1.0);
        let correct_l1 = argmax_mask(&gain_l1, feasible, tol);
        let correct_l2 = if blocked {
            avoid_set(d_star, feasible, lookahead_hits)
        } else {
            feasible
        };
        let (m3_dir, gain_l3, correct_l3) = if danger {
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
            m1: (carrying as u8) << 3 | d_star,
            m2: (blocked as u8) << 3 | l2_dir,
            m3: (danger as u8) << 3 | m3_dir,
            blocked,
            danger,
            carrying,
            appropriate,
            d_star,
            feasible,
            correct_l1,
            correct_l2,
            correct_l3,
            gain_l1,
            gain_l2: gain_l1,
            gain_l3,
        }
    }
}

/// Direction of the nearest wall/obstacle among the 8 range rays (lowest d on ties), 0 if none.
fn nearest_ray_hit(near: &RobotNear, r: Vector, range: Real) -> u8 {
    let mut best: Option<(Real, u8)> = None;
    for (d, u) in DIRECTIONS.iter().enumerate() {
        if let Some(t) = near.ray(r, *u, range)
            && best.is_none_or(|(bt, _)| t < bt)
        {
            best = Some((t, d as u8));
        }
    }
    best.map_or(0, |(_, d)| d)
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
