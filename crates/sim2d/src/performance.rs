//! Correct-move tallies (SPEC A5, B7): per active behaviour beta(t) (chase, approach, avoid,
//! escape), pooled "chase&approach" (L1), and global. A move counts as correct when the executed
//! direction is in the correct set of the appropriate behaviour beta*(t)
//! ([`crate::Sensing::move_correct`]); it is tallied under the behaviour that was active.

use serde::{Deserialize, Serialize};

use crate::sensing::Behaviour;

/// correct / total.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Tally {
    pub correct: u64,
    pub total: u64,
}

impl Tally {
    pub fn add(&mut self, correct: bool) {
        self.total += 1;
        self.correct += correct as u64;
    }

    /// correct / total; NaN while empty (no moves means no performance, not 0).
    pub fn rate(&self) -> f64 {
        if self.total == 0 {
            f64::NAN
        } else {
            self.correct as f64 / self.total as f64
        }
    }

    pub fn merged(self, other: Tally) -> Tally {
        Tally {
            correct: self.correct + other.correct,
            total: self.total + other.total,
        }
    }
}

/// Cumulative performance since the start of a phase.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Performance {
    /// Indexed by [`Behaviour::index`].
    pub by_behaviour: [Tally; 4],
}

impl Performance {
    /// Record one move made under the active behaviour `active`.
    pub fn record(&mut self, active: Behaviour, correct: bool) {
        self.by_behaviour[active.index()].add(correct);
    }

    pub fn behaviour(&self, b: Behaviour) -> Tally {
        self.by_behaviour[b.index()]
    }

    /// "Chasing and approaching": the pooled L1 counts.
    pub fn chase_approach(&self) -> Tally {
        self.behaviour(Behaviour::Chase)
            .merged(self.behaviour(Behaviour::Approach))
    }

    /// P_global = all correct moves / all moves.
    pub fn global(&self) -> Tally {
        self.by_behaviour
            .iter()
            .fold(Tally::default(), |a, t| a.merged(*t))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The thesis's worked example: 6 chase moves of which 5 correct, 8 escape moves of which 4
    /// correct => chase 5/6, escape 4/8, global 9/14 (the thesis prints 11/14 in error).
    #[test]
    fn thesis_worked_example_gives_9_of_14() {
        let mut p = Performance::default();
        let chase = [true, true, false, true, true, true];
        let escape = [true, false, false, true, false, true, true, false];
        // Interleaved, as a run would produce them.
        for i in 0..8 {
            if i < chase.len() {
                p.record(Behaviour::Chase, chase[i]);
            }
            p.record(Behaviour::Escape, escape[i]);
        }
        assert_eq!(
            p.behaviour(Behaviour::Chase),
            Tally {
                correct: 5,
                total: 6
            }
        );
        assert_eq!(
            p.behaviour(Behaviour::Escape),
            Tally {
                correct: 4,
                total: 8
            }
        );
        assert_eq!(
            p.global(),
            Tally {
                correct: 9,
                total: 14
            }
        );
        assert!((p.global().rate() - 9.0 / 14.0).abs() < 1e-15);
        assert_eq!(
            p.chase_approach(),
            Tally {
                correct: 5,
                total: 6
            }
        );
        assert!(p.behaviour(Behaviour::Avoid).rate().is_nan());
    }

    #[test]
    fn chase_and_approach_pool() {
        let mut p = Performance::default();
        p.record(Behaviour::Chase, true);
        p.record(Behaviour::Approach, false);
        p.record(Behaviour::Approach, true);
        assert_eq!(
            p.chase_approach(),
            Tally {
                correct: 2,
                total: 3
            }
        );
        assert_eq!(p.global().total, 3);
    }
}
