//! Sensor profiles: what each slot's message says (DESIGN B4, extended).
//!
//! Every message is written left to right, position 1 = leftmost = the integer's most
//! significant bit (docs/INTERFACES.md "Bit strings").
//!
//! `thesis` (the thesis's 1 + 3 bits, DESIGN B4):
//! - L1 `[t_type | sector of T]`: t_type 1 = the target is the goal (carrying), 0 = the object.
//! - L2 `[blocked | d* if blocked, else the nearest obstacle ray's direction (000 if none)]`.
//! - L3 `[danger | sector of the predator (or the lair, `to_lair`); 000 without danger]`.
//!
//! `feasible`: L2's and L3's 4 bits followed by the 8-bit mask of infeasible one-step moves,
//! position 5 + d set iff the move d (0 N ... 7 NW) is infeasible, so `1000 01100000` reads
//! "blocked towards N; NE and E are walled". The thesis messages do not say which way is free,
//! so at a wall the best move depends on what the message hides: L2's ceiling is about 0.82 and
//! L3's falls to about 0.4 as the escaper gets better (it spends its danger time pinned at
//! walls), and a frozen deterministic answer under an unchanged message is an absorbing state.
//! With the mask both ceilings are about 0.99 (docs/DECISIONS.md T1). `l1_mask` gives L1 the
//! mask too.
//!
//! Coordinators, 2 bits each: `flags` (DESIGN B4) C1 `[o2.flag | o1.flag]`, C2 `[o3.flag | oC1]`;
//! `sensors`: the request bit is the detector's own (C1 `[blocked | o1.flag]`, C2
//! `[danger | oC1]`), so routing no longer depends on how well the low levels learned their
//! flags.

use serde::{Deserialize, Serialize};
use sim2d::Sensing;

use crate::hierarchy::LcsId;
use crate::task::{BASIC_ACTION_BITS, COORDINATOR_ACTION_BITS, Judge, flag_bit};

/// What the basic slots' messages carry.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum SensorProfile {
    /// 4-bit messages (1 + 3), the thesis's.
    #[default]
    Thesis,
    /// L2 and L3 (and L1 with `l1_mask`) add the 8-bit mask of infeasible moves: 12 bits.
    Feasible,
    /// `feasible`'s messages with the sector of T (d*, and blocked and the avoid set with it)
    /// towards the farthest point of the shortest path around obstacles that the robot sees,
    /// the target itself when it is in sight (docs/DECISIONS.md W11).
    Path,
}

impl SensorProfile {
    /// Does d* point along the path (else at the target, the thesis's straight line)?
    pub const fn follows_path(self) -> bool {
        matches!(self, SensorProfile::Path)
    }
}

/// What the coordinators read as their request bit.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum CoordinatorInputs {
    /// The low levels' output flags (o2.flag for C1, o3.flag for C2).
    #[default]
    Flags,
    /// The detectors' own blocked and danger bits.
    Sensors,
}

/// The `task` section of the experiment config.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(default, deny_unknown_fields)]
pub struct TaskConfig {
    pub sensors: SensorProfile,
    /// Under `feasible`, L1's message carries the mask too.
    pub l1_mask: bool,
    pub coordinator_inputs: CoordinatorInputs,
    /// What a correct move is: `local` (the thesis's straight line) or `geodesic` (along the
    /// path around obstacles; with `controller = "oracle"` the planner oracle).
    pub judge: Judge,
}

/// Bits of the infeasible-move mask.
pub const MASK_BITS: usize = 8;

impl TaskConfig {
    /// The thesis's task: 4-bit messages, coordinators reading the flags.
    pub const THESIS: TaskConfig = TaskConfig {
        sensors: SensorProfile::Thesis,
        l1_mask: false,
        coordinator_inputs: CoordinatorInputs::Flags,
        judge: Judge::Local,
    };

    /// Does slot `id`'s message carry the infeasible-move mask?
    pub const fn has_mask(&self, id: LcsId) -> bool {
        matches!(self.sensors, SensorProfile::Feasible | SensorProfile::Path)
            && match id {
                LcsId::L1 => self.l1_mask,
                LcsId::L2 | LcsId::L3 => true,
                LcsId::C1 | LcsId::C2 => false,
            }
    }

    /// Condition length of slot `id` (the width of its message).
    pub const fn message_len(&self, id: LcsId) -> usize {
        if id.is_coordinator() {
            2
        } else if self.has_mask(id) {
            4 + MASK_BITS
        } else {
            4
        }
    }

    /// The message widths slot `id` has under some sensor profile.
    pub const fn message_lens(id: LcsId) -> &'static [usize] {
        if id.is_coordinator() {
            &[2]
        } else {
            &[4, 4 + MASK_BITS]
        }
    }

    /// Action length of slot `id`.
    pub const fn action_len(id: LcsId) -> usize {
        if id.is_coordinator() {
            COORDINATOR_ACTION_BITS
        } else {
            BASIC_ACTION_BITS
        }
    }

    /// The message of basic slot `id` (L1, L2 or L3) on the pre-move state `s`.
    #[inline]
    pub fn basic_message(&self, id: LcsId, s: &Sensing) -> u64 {
        let four = match id {
            LcsId::L1 => (s.carrying as u8) << 3 | s.target_sector,
            LcsId::L2 => {
                let dir = if s.blocked {
                    s.target_sector
                } else {
                    s.nearest_obstacle.unwrap_or(0)
                };
                (s.blocked as u8) << 3 | dir
            }
            LcsId::L3 => (s.danger as u8) << 3 | s.threat_sector,
            LcsId::C1 | LcsId::C2 => unreachable!("coordinators read the low levels"),
        } as u64;
        if self.has_mask(id) {
            four << MASK_BITS | infeasible_mask(s) as u64
        } else {
            four
        }
    }

    /// C1's message: `[request | o1.flag]`, the request being o2's flag or the blocked bit.
    #[inline]
    pub fn c1_message(&self, s: &Sensing, o1: u8, o2: u8) -> u64 {
        let request = match self.coordinator_inputs {
            CoordinatorInputs::Flags => flag_bit(o2),
            CoordinatorInputs::Sensors => s.blocked,
        };
        (request as u64) << 1 | flag_bit(o1) as u64
    }

    /// C2's message: `[request | oC1]`, the request being o3's flag or the danger bit.
    #[inline]
    pub fn c2_message(&self, s: &Sensing, o3: u8, o_c1: bool) -> u64 {
        let request = match self.coordinator_inputs {
            CoordinatorInputs::Flags => flag_bit(o3),
            CoordinatorInputs::Sensors => s.danger,
        };
        (request as u64) << 1 | o_c1 as u64
    }
}

/// The infeasible moves as message bits: position k (k = 0 N ... 7 NW) of the mask field is
/// integer bit 7 - k, so the field reads N first.
#[inline]
pub fn infeasible_mask(s: &Sensing) -> u8 {
    s.infeasible().reverse_bits()
}

#[cfg(test)]
mod tests {
    use super::*;
    use sim2d::{Vector, World, WorldConfig};

    const N: u8 = 0;
    const E: u8 = 2;
    const S: u8 = 4;
    const W: u8 = 6;

    fn v(x: f64, y: f64) -> Vector {
        Vector::new(x, y)
    }

    fn world() -> World {
        let c = WorldConfig {
            p_danger: 0.0,
            ..Default::default()
        };
        World::new(c, 7).unwrap()
    }

    fn feasible() -> TaskConfig {
        TaskConfig {
            sensors: SensorProfile::Feasible,
            ..TaskConfig::THESIS
        }
    }

    #[test]
    fn thesis_messages_are_flag_then_sector() {
        let mut w = world();
        // Chase: the object east of the robot, nothing near.
        w.place(v(20.0, 5.5), v(26.0, 5.5)).unwrap();
        let s = w.sense();
        let t = TaskConfig::THESIS;
        assert_eq!(t.basic_message(LcsId::L1, &s), E as u64);
        assert_eq!(
            t.basic_message(LcsId::L2, &s),
            0,
            "nothing within range: 000"
        );
        assert_eq!(t.basic_message(LcsId::L3, &s), 0);
        w.set_carrying(true);
        let s = w.sense();
        assert_eq!(t.basic_message(LcsId::L1, &s) >> 3, 1, "t_type = approach");
    }

    #[test]
    fn l2_reads_the_blocked_direction_or_the_nearest_wall() {
        let mut w = world();
        // South of O2 [18, 29] x [12, 15]; the target due north beyond it.
        w.place(v(23.5, 11.0), v(23.5, 20.0)).unwrap();
        let s = w.sense();
        assert!(s.blocked);
        assert_eq!(
            TaskConfig::THESIS.basic_message(LcsId::L2, &s),
            0b1000 | N as u64
        );
        // Near the south wall, target north, not blocked: the wall's ray.
        w.place(v(20.5, 1.0), v(20.5, 9.0)).unwrap();
        let s = w.sense();
        assert!(!s.blocked);
        assert_eq!(TaskConfig::THESIS.basic_message(LcsId::L2, &s), S as u64);
    }

    #[test]
    fn the_feasible_profile_appends_the_infeasible_moves_north_first() {
        let mut w = world();
        // 0.5 west of O1's west face: NE, E, SE infeasible.
        w.place(v(7.5, 13.5), v(2.0, 13.5)).unwrap();
        let s = w.sense();
        let m = feasible().basic_message(LcsId::L2, &s);
        assert_eq!(feasible().message_len(LcsId::L2), 12);
        // Positions 5..12 = N NE E SE S SW W NW: 0 1 1 1 0 0 0 0.
        assert_eq!(m & 0xFF, 0b0111_0000);
        assert_eq!(m >> 8, TaskConfig::THESIS.basic_message(LcsId::L2, &s));
        assert_eq!(feasible().message_len(LcsId::L1), 4, "L1 without l1_mask");
        let with_l1 = TaskConfig {
            l1_mask: true,
            ..feasible()
        };
        assert_eq!(with_l1.basic_message(LcsId::L1, &s) & 0xFF, 0b0111_0000);
        assert_eq!(with_l1.message_len(LcsId::L1), 12);
        assert_eq!(with_l1.message_len(LcsId::C1), 2);
        let _ = W;
    }

    #[test]
    fn coordinators_read_flags_or_the_sensors() {
        let mut w = world();
        w.place(v(23.5, 11.0), v(23.5, 20.0)).unwrap();
        let s = w.sense();
        assert!(s.blocked);
        let t = TaskConfig::THESIS;
        // o1 = 1xxx (approach flag), o2 = 0xxx: C1 reads [0, 1] under flags.
        assert_eq!(t.c1_message(&s, 0b1010, 0b0111), 0b01);
        assert_eq!(t.c1_message(&s, 0b0010, 0b1111), 0b10);
        assert_eq!(t.c2_message(&s, 0b1000, false), 0b10);
        assert_eq!(t.c2_message(&s, 0b0000, true), 0b01);
        let sensed = TaskConfig {
            coordinator_inputs: CoordinatorInputs::Sensors,
            ..t
        };
        assert_eq!(
            sensed.c1_message(&s, 0b0010, 0b0111),
            0b10,
            "blocked, whatever o2 says"
        );
        assert_eq!(
            sensed.c2_message(&s, 0b1000, true),
            0b01,
            "no danger, whatever o3 says"
        );
    }
}
