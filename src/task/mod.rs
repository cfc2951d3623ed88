//! The robot's task as seen by the hierarchy's five slots: how the world's percepts become
//! each slot's message ([`sensors`]), how a slot's output is decoded into a behaviour flag and
//! a move, and how each output is judged and rewarded ([`judge`]).
//!
//! sim2d reports raw facts ([`sim2d::Sensing`]: sectors, the blocked and danger flags, the
//! feasible moves, correct move sets, gains); this module alone knows bit layouts, so a sensor
//! profile or a new output coding is a change here and nowhere else.
//!
//! Outputs: a basic slot (L1, L2, L3) answers 4 bits, `flag << 3 | direction` (DESIGN B4): bit 1
//! (leftmost) is the behaviour flag the coordinators may read, bits 2-4 the move 0 N .. 7 NW.
//! A coordinator answers 1 bit: C1 0 = L1's move, 1 = L2's; C2 0 = C1's choice, 1 = L3's.

pub mod geodesic;
pub mod judge;
pub mod sensors;

pub use geodesic::{Judge, Paths};
pub use judge::{correct, correct_outputs, oracle_output, reward};
pub use sensors::{CoordinatorInputs, SensorProfile, TaskConfig};

/// The pre-move state as `task` senses and judges it, for the experiment and the Gymnasium env
/// alike: `world.sense()`, with d* towards the path's waypoint under the `path` profile and the
/// correct sets along the path under the geodesic judge. `paths` holds the world's distance
/// fields, built on first need and again when the world's geometry changed.
pub fn sense(world: &sim2d::World, paths: &mut Option<Paths>, task: &TaskConfig) -> sim2d::Sensing {
    let follows_path = task.sensors.follows_path();
    if !follows_path && task.judge == Judge::Local {
        return world.sense();
    }
    let paths = match paths {
        Some(p) if p.fits(world) => p,
        slot => slot.insert(Paths::new(world)),
    };
    let mut s = if follows_path {
        world.sense_towards(paths.waypoint(world))
    } else {
        world.sense()
    };
    if task.judge == Judge::Geodesic {
        paths.refine(world, &mut s);
    }
    s
}

/// Bits of a basic slot's output: flag + 3-bit direction.
pub const BASIC_ACTION_BITS: usize = 4;
/// Bits of a coordinator's output.
pub const COORDINATOR_ACTION_BITS: usize = 1;

/// The behaviour flag (bit 1, integer bit 3) of a basic slot's output.
#[inline]
pub const fn flag_bit(output: u8) -> bool {
    output & 0b1000 != 0
}

/// The move (bits 2-4) of a basic slot's output, `0 N` ... `7 NW`.
#[inline]
pub const fn direction(output: u8) -> u8 {
    output & 0b0111
}

/// A basic slot's output from its flag and move.
#[inline]
pub const fn basic_output(flag: bool, dir: u8) -> u8 {
    (flag as u8) << 3 | (dir & 0b0111)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn output_fields_split_flag_and_direction() {
        assert!(flag_bit(0b1011));
        assert!(!flag_bit(0b0111));
        assert_eq!(direction(0b1011), 3);
        assert_eq!(basic_output(true, 3), 0b1011);
        assert_eq!(basic_output(false, 7), 0b0111);
    }
}
