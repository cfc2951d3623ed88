//! The contract every learner of lcs-core offers the task that drives it: one decision per
//! cycle, its reinforcement, the end of the cycle. The strength-based [`crate::ClassifierSystem`], the
//! accuracy-based XCS and the reference [`crate::table::TableLearner`] implement it, so a task
//! (the multiplexer, a maze, a slot of the robot's hierarchy) drives any of them unchanged.
//!
//! One cycle, in this order:
//! 1. [`Learner::step`] on the cycle's message returns the action;
//! 2. the task executes it and calls [`Learner::reinforce`] with the reward it earned (at most
//!    once per cycle; a cycle without reinforcement is legal);
//! 3. [`Learner::end_cycle`] closes the cycle (discovery, advance);
//! 4. after the last cycle of a problem (a maze trial reaching food, an episode ending),
//!    [`Learner::end_problem`]: multi-step learners stop their credit chain there; a problem
//!    cut off by a step limit ends with [`Learner::truncate_problem`] instead.
//!
//! Learning off ([`Learner::set_learning`]) freezes the learner: it acts, nothing in it changes
//! but its counters. [`Learner::set_explore`] tells learners with explore / exploit trials
//! (XCS, the table) which kind the next cycles are; learners without them ignore it.

use serde::{Deserialize, Serialize};

use crate::config::LcsConfig;
use crate::error::Error;

/// What every learner counts (the strength-based system fills all of them; XCS and the table
/// the ones that apply).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Counters {
    /// Major cycles completed (`end_cycle` calls).
    pub cycles: u64,
    /// Cycles completed with learning on (the GA period counts these).
    pub learning_cycles: u64,
    pub ga_calls: u64,
    /// Covering events (approaches A-D: cycles that covered; cover-effector: punished wins
    /// that were copied).
    pub cover_events: u64,
    /// Classifiers created by covering (k per event under approach D).
    pub covered_classifiers: u64,
    pub fallback_events: u64,
    /// Mutespec events (B17).
    pub mutespec_events: u64,
}

pub trait Learner {
    /// Decide on `message` (`words_for(condition_len)` words); returns the action.
    fn step(&mut self, message: &[u64]) -> u64;
    /// The reward of this cycle's action.
    fn reinforce(&mut self, reward: f64);
    /// End of the cycle.
    fn end_cycle(&mut self);
    /// The problem ended with the cycle just closed (multi-step credit stops here).
    fn end_problem(&mut self) {}
    /// The problem was cut off (a step limit) instead of ending: a multi-step learner drops
    /// the credit waiting for the next state rather than treat the last state as terminal
    /// (Gymnasium's `truncated`). Default: [`Learner::end_problem`].
    fn truncate_problem(&mut self) {
        self.end_problem()
    }
    /// Learning on, or frozen.
    fn set_learning(&mut self, on: bool);
    fn learning(&self) -> bool;
    /// Explore (true) or exploit (false) in the next cycles; ignored by learners without
    /// explore trials.
    fn set_explore(&mut self, _explore: bool) {}
    /// Cycles, GA calls, covering and fallback events so far.
    fn counters(&self) -> Counters;
}

/// A batch of one-step problems (a single-step task such as the multiplexer): for each message,
/// one cycle of `learner` rewarded with `reward` if its output equals the rewarded action, else
/// `punishment`, then the end of its problem. Returns whether each output was correct. Messages
/// are one word each (conditions of up to 64 bits). Panics unless both slices have the same
/// length.
pub fn run_single_step<L: Learner + ?Sized>(
    learner: &mut L,
    messages: &[u64],
    rewarded_action: &[u64],
    reward: f64,
    punishment: f64,
) -> Vec<bool> {
    assert_eq!(
        messages.len(),
        rewarded_action.len(),
        "run_single_step: {} messages but {} rewarded actions",
        messages.len(),
        rewarded_action.len()
    );
    messages
        .iter()
        .zip(rewarded_action)
        .map(|(&m, &target)| {
            let correct = learner.step(&[m]) == target;
            learner.reinforce(if correct { reward } else { punishment });
            learner.end_cycle();
            learner.end_problem();
            correct
        })
        .collect()
}

/// The classifier that acted in the last step (see [`crate::Lcs::acted_rule`]), by value: a
/// recorder can keep it per iteration in pre-sized columns without formatting text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ActedRule {
    /// Row in the population at that step.
    pub index: u32,
    /// First word of the condition's care and value masks (a condition of up to 64 bits).
    pub care: u64,
    pub value: u64,
    pub action: u64,
}

/// A classifier system that an [`LcsConfig`] builds and [`crate::Lcs`] holds: each learner of
/// the list (`learner_list.rs`) implements it, and `Lcs`'s match arms delegate to it.
pub trait ClassifierLearner: Learner + Sized {
    /// One classifier as the rules listing shows it (a variant of [`crate::Rules`]).
    type Row;
    /// The learner `config` describes (its `algorithm` names this learner).
    fn new(config: LcsConfig, seed: u64) -> Result<Self, Error>;
    /// A population of exactly `rules` (`cond:action [strength]`).
    fn from_rules(config: LcsConfig, rules: &[&str], seed: u64) -> Result<Self, Error>;
    fn config(&self) -> &LcsConfig;
    /// Number of (macro-)classifiers.
    fn len(&self) -> usize;
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    fn rules(&self) -> Vec<Self::Row>;
    /// The classifier that acted in the last `step` (see [`crate::Lcs::acted_rule`]).
    fn acted_rule(&self) -> Option<ActedRule>;
    /// [`run_single_step`] on this learner; panics unless `condition_len <= 64` (one word per
    /// message). The only batch path: no learner has a faster one (docs/DECISIONS.md R10).
    fn run_single_step(
        &mut self,
        messages: &[u64],
        rewarded_action: &[u64],
        reward: f64,
        punishment: f64,
    ) -> Vec<bool> {
        assert!(
            self.config().condition_len <= 64,
            "run_single_step needs condition_len <= 64"
        );
        run_single_step(self, messages, rewarded_action, reward, punishment)
    }
    /// Whole state (a checkpoint body, without [`crate::Lcs`]'s tag byte).
    fn to_bytes(&self) -> Vec<u8>;
    fn from_bytes(bytes: &[u8]) -> Result<Self, Error>;
}
