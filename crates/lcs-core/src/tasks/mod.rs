//! Tasks for any [`crate::Learner`]: the [`Environment`] seam, the Boolean multiplexer, the grid
//! mazes of the animat literature, and an explore / exploit trial runner with the field's
//! measures (exploit accuracy, steps to food).
//!
//! An environment poses problems: [`Environment::reset`] starts one, [`Environment::message`]
//! is what the learner senses, [`Environment::execute`] performs its action and says what it
//! earned, whether the problem is over and, where the task knows it, whether the action was
//! correct. The learner never sees which environment it is in (in the spirit of hosford42/xcs's
//! `Scenario` and Gymnasium's `Env`).

pub mod benchmarks;
pub mod maze;
pub mod multiplexer;
pub mod trials;

pub use maze::{Maze, MazeName};
pub use multiplexer::{Multiplexer, multiplexer, multiplexer_output};
pub use trials::{ExploitTrial, TrialReport, Trials, explore_exploit_pair, run_trials};

/// What one action earned.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    pub reward: f64,
    /// The problem ended with this action (the multiplexer: always; a maze: food).
    pub terminal: bool,
    /// Whether the action was a correct one, if the task knows (the multiplexer: the right
    /// output; a maze: a move on a shortest path to food).
    pub correct: Option<bool>,
}

pub trait Environment {
    /// Bits of each message (the learner's `condition_len`).
    fn message_len(&self) -> usize;
    /// Bits of each action (the learner's `action_len`); actions are `0..2^action_len`.
    fn action_len(&self) -> usize;
    /// The largest reward one action can earn (XCS scales ε0 and p_I by it).
    fn max_reward(&self) -> f64;
    /// Start a new problem.
    fn reset(&mut self);
    /// The current message (`words_for(message_len)` words).
    fn message(&self) -> &[u64];
    /// Perform `action` (`< 2^action_len`).
    fn execute(&mut self, action: u64) -> Outcome;
}
