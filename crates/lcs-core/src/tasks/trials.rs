//! Explore / exploit trials of any [`Learner`] in any [`Environment`], as the field runs its
//! benchmarks (Wilson 1995): explore trials (the learner explores and learns) alternate with
//! exploit trials (`set_explore(false)`: greedy; XCS and the table learner do not learn on
//! them), and the measures are taken on the exploit trials — the fraction of correct actions
//! (the multiplexer) and the number of steps to food (the mazes).
//!
//! A trial: `reset`, then per step `step(message)`, `execute`, `reinforce(reward)`,
//! `end_cycle`, until the problem ends (`end_problem`) or `step_limit` steps were taken
//! (`truncate_problem`: the last state is not terminal, so multi-step learners drop the credit
//! that waits for its successor).

use serde::{Deserialize, Serialize};

use super::Environment;
use crate::learner::Learner;

/// How to run the trials.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Trials {
    /// Explore trials; each is followed by one exploit trial.
    pub explore_trials: u64,
    /// Steps after which a trial is cut (mazes; 1 suffices for single-step tasks).
    pub step_limit: u32,
    /// Exploit trials also freeze the learner (`set_learning(false)`), for learners without an
    /// explore / exploit distinction (the strength-based system would otherwise keep learning
    /// with bid noise on them).
    pub freeze_exploit: bool,
}

impl Default for Trials {
    fn default() -> Self {
        Trials {
            explore_trials: 1_000,
            step_limit: 50,
            freeze_exploit: false,
        }
    }
}

/// Per exploit trial, in order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TrialReport {
    pub explore_trials: u64,
    /// Steps taken (≤ the step limit).
    pub steps: Vec<u32>,
    /// Steps whose action the environment called correct.
    pub correct_steps: Vec<u32>,
    /// Whether the trial ended before the step limit (food found, problem solved).
    pub finished: Vec<bool>,
}

impl TrialReport {
    /// The last `n` exploit trials (all if fewer).
    fn last(&self, n: usize) -> std::ops::Range<usize> {
        self.steps.len().saturating_sub(n)..self.steps.len()
    }

    /// Correct steps / steps over the last `n` exploit trials (single-step tasks: the exploit
    /// accuracy).
    pub fn accuracy_last(&self, n: usize) -> f64 {
        let r = self.last(n);
        let correct: u64 = self.correct_steps[r.clone()]
            .iter()
            .map(|&c| u64::from(c))
            .sum();
        let steps: u64 = self.steps[r].iter().map(|&s| u64::from(s)).sum();
        correct as f64 / steps.max(1) as f64
    }

    /// Mean steps over the last `n` exploit trials (cut trials count the step limit).
    pub fn mean_steps_last(&self, n: usize) -> f64 {
        let r = self.last(n);
        let len = r.len().max(1);
        self.steps[r].iter().map(|&s| f64::from(s)).sum::<f64>() / len as f64
    }

    /// Fraction of the last `n` exploit trials that ended before the step limit.
    pub fn finished_last(&self, n: usize) -> f64 {
        let r = self.last(n);
        let len = r.len().max(1);
        self.finished[r].iter().filter(|&&f| f).count() as f64 / len as f64
    }
}

/// One trial; returns (steps, correct steps, finished).
fn trial<L, E>(learner: &mut L, env: &mut E, step_limit: u32) -> (u32, u32, bool)
where
    L: Learner + ?Sized,
    E: Environment + ?Sized,
{
    env.reset();
    let (mut steps, mut correct) = (0u32, 0u32);
    let mut finished = false;
    while steps < step_limit {
        let action = learner.step(env.message());
        let outcome = env.execute(action);
        learner.reinforce(outcome.reward);
        learner.end_cycle();
        steps += 1;
        correct += u32::from(outcome.correct == Some(true));
        if outcome.terminal {
            finished = true;
            break;
        }
    }
    if finished {
        learner.end_problem();
    } else {
        learner.truncate_problem();
    }
    (steps, correct, finished)
}

/// What one exploit trial measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ExploitTrial {
    /// Steps taken (≤ the step limit).
    pub steps: u32,
    /// Steps whose action the environment called correct.
    pub correct_steps: u32,
    /// Whether the trial ended before the step limit.
    pub finished: bool,
}

/// One explore trial followed by one exploit trial (the field's unit of a benchmark run);
/// returns what the exploit trial measured. Leaves the learner exploring.
pub fn explore_exploit_pair<L, E>(learner: &mut L, env: &mut E, trials: &Trials) -> ExploitTrial
where
    L: Learner + ?Sized,
    E: Environment + ?Sized,
{
    let limit = trials.step_limit.max(1);
    learner.set_explore(true);
    trial(learner, env, limit);
    learner.set_explore(false);
    let was_learning = learner.learning();
    if trials.freeze_exploit {
        learner.set_learning(false);
    }
    let (steps, correct_steps, finished) = trial(learner, env, limit);
    if trials.freeze_exploit {
        learner.set_learning(was_learning);
    }
    learner.set_explore(true);
    ExploitTrial {
        steps,
        correct_steps,
        finished,
    }
}

/// `trials.explore_trials` explore trials, each followed by an exploit trial.
pub fn run_trials<L, E>(learner: &mut L, env: &mut E, trials: &Trials) -> TrialReport
where
    L: Learner + ?Sized,
    E: Environment + ?Sized,
{
    let n = trials.explore_trials as usize;
    let mut report = TrialReport {
        explore_trials: trials.explore_trials,
        steps: Vec::with_capacity(n),
        correct_steps: Vec::with_capacity(n),
        finished: Vec::with_capacity(n),
    };
    for _ in 0..n {
        let e = explore_exploit_pair(learner, env, trials);
        report.steps.push(e.steps);
        report.correct_steps.push(e.correct_steps);
        report.finished.push(e.finished);
    }
    report
}
