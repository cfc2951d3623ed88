//! `TableLearner`: one action value per (message, action), ε-greedy — the reference every
//! classifier system is compared against. It has no generalisation, so it shows what a learner
//! can reach on a task's messages alone: a classifier system that stays below it loses
//! information its own messages carry.
//!
//! Values: sample averages of the rewards (Sutton & Barto 2018, §2.4:
//! Q ← Q + (r − Q)/n) or, with `step_size = α`, the constant-step rule Q ← Q + α(r − Q). With
//! `gamma > 0` the target is one-step Q-learning's r + γ·max_a' Q(s', a') (Watkins 1989), the
//! successor being the next cycle's message; a problem's last cycle (`end_problem`) has the
//! target r. Unvisited pairs are worth `initial_value`; the default, 1, is optimistic for
//! rewards in [-1, 1] (Sutton & Barto 2018, §2.6): every action of a message is tried until it
//! is punished, so the values cover all of them, and the greedy choice among the actions never
//! punished is random. Set it to the largest reward of the task at hand.
//!
//! Action choice: greedy with random tie-breaking; with probability ε a uniformly random
//! action, ε = `epsilon` while learning and exploring, `test_epsilon` when frozen, 0 on exploit
//! cycles (`set_explore(false)`), which also do not update. A frozen table's greedy choice is
//! among the actions it tried (when it tried any): the initial value is an exploration device,
//! not an estimate.

use std::collections::BTreeMap;

use rand::RngExt;
use serde::{Deserialize, Serialize};

use crate::condition::low_mask;
use crate::error::Error;
use crate::learner::{Counters, Learner};
use crate::rng::{self, Rng};

/// Messages up to this many bits index the table directly (a 2^bits array of row numbers).
pub const DIRECT_INDEX_MAX_BITS: usize = 16;
/// Largest action length: the table holds 2^action_len values per visited message.
pub const MAX_ACTION_BITS: usize = 8;

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct TableConfig {
    /// ε while learning (exploration rate of the training phases).
    pub epsilon: f64,
    /// ε when frozen. A frozen reactive policy that always gives a message the same answer can
    /// livelock (aside from an obstacle, back towards the target, aside again); 1% random
    /// answers let it leave (docs/DECISIONS.md T2). 0 = greedy.
    pub test_epsilon: f64,
    /// α of the constant-step rule; absent = sample averages (1/n).
    pub step_size: Option<f64>,
    /// γ, the discount of the successor's value (0: every cycle is its own problem).
    pub gamma: f64,
    /// Q of an unvisited pair (1: optimistic for rewards in [-1, 1]).
    pub initial_value: f64,
}

impl Default for TableConfig {
    fn default() -> Self {
        TableConfig {
            epsilon: 0.1,
            test_epsilon: 0.01,
            step_size: None,
            gamma: 0.0,
            initial_value: 1.0,
        }
    }
}

impl TableConfig {
    pub fn validate(&self) -> Result<(), Error> {
        for (field, v) in [
            ("epsilon", self.epsilon),
            ("test_epsilon", self.test_epsilon),
            ("gamma", self.gamma),
        ] {
            if !(0.0..=1.0).contains(&v) {
                return Err(Error::config(field, v, "a probability in [0, 1]"));
            }
        }
        if let Some(a) = self.step_size
            && !(a > 0.0 && a <= 1.0)
        {
            return Err(Error::config("step_size", a, "a step size in (0, 1]"));
        }
        if !self.initial_value.is_finite() {
            return Err(Error::config(
                "initial_value",
                self.initial_value,
                "a finite number",
            ));
        }
        Ok(())
    }
}

/// Message → row of the value table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
enum RowIndex {
    /// `rows[message]` (u32::MAX = not yet visited).
    Direct(Vec<u32>),
    Sparse(BTreeMap<u64, u32>),
}

const UNSEEN: u32 = u32::MAX;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TableLearner {
    config: TableConfig,
    message_bits: usize,
    actions: usize,
    index: RowIndex,
    /// The message of each row, in order of first visit.
    messages: Vec<u64>,
    /// `values[row * actions + a]`, `visits` likewise.
    values: Vec<f64>,
    visits: Vec<u64>,
    rng: Rng,
    learning: bool,
    explore: bool,
    counters: Counters,
    /// This cycle's (row, action) and its reward so far.
    current: Option<(u32, u32)>,
    reward: Option<f64>,
    /// The previous cycle's (row, action, reward), waiting for its successor (γ > 0).
    pending: Option<(u32, u32, f64)>,
}

impl TableLearner {
    /// A table for `message_bits`-bit messages (1..=64) and `2^action_bits` actions (1..=8).
    pub fn new(
        config: TableConfig,
        message_bits: usize,
        action_bits: usize,
        seed: u64,
    ) -> Result<Self, Error> {
        config.validate()?;
        if !(1..=64).contains(&message_bits) {
            return Err(Error::config(
                "condition_len",
                message_bits,
                "a message length in 1..=64 for a table learner",
            ));
        }
        if !(1..=MAX_ACTION_BITS).contains(&action_bits) {
            return Err(Error::config(
                "action_len",
                action_bits,
                &format!("an action length in 1..={MAX_ACTION_BITS} for a table learner"),
            ));
        }
        let index = if message_bits <= DIRECT_INDEX_MAX_BITS {
            RowIndex::Direct(vec![UNSEEN; 1 << message_bits])
        } else {
            RowIndex::Sparse(BTreeMap::new())
        };
        Ok(TableLearner {
            config,
            message_bits,
            actions: 1 << action_bits,
            index,
            messages: Vec::new(),
            values: Vec::new(),
            visits: Vec::new(),
            rng: rng::seeded(seed),
            learning: true,
            explore: true,
            counters: Counters::default(),
            current: None,
            reward: None,
            pending: None,
        })
    }

    pub fn config(&self) -> &TableConfig {
        &self.config
    }

    /// Number of actions (2^action_len).
    pub fn actions(&self) -> usize {
        self.actions
    }

    /// Row of `message`, created on first visit.
    fn row(&mut self, message: u64) -> u32 {
        let next = self.messages.len() as u32;
        let slot = match &mut self.index {
            RowIndex::Direct(rows) => &mut rows[message as usize],
            RowIndex::Sparse(map) => map.entry(message).or_insert(UNSEEN),
        };
        if *slot != UNSEEN {
            return *slot;
        }
        *slot = next;
        self.messages.push(message);
        self.values
            .extend(std::iter::repeat_n(self.config.initial_value, self.actions));
        self.visits.extend(std::iter::repeat_n(0, self.actions));
        next
    }

    fn row_values(&self, row: u32) -> &[f64] {
        let r = row as usize * self.actions;
        &self.values[r..r + self.actions]
    }

    /// The greedy action of `row`, ties broken uniformly at random. When frozen, only the
    /// actions tried in learning compete (if any was): the initial value is an exploration
    /// device, not an estimate, so a frozen table acts on what it measured.
    fn greedy(&mut self, row: u32) -> u32 {
        let r = row as usize * self.actions;
        let tried = &self.visits[r..r + self.actions];
        let only_tried = !self.learning && tried.iter().any(|&n| n > 0);
        let q = &self.values[r..r + self.actions];
        let candidate = |a: usize| !only_tried || tried[a] > 0;
        let best = (0..self.actions)
            .filter(|&a| candidate(a))
            .map(|a| q[a])
            .fold(f64::NEG_INFINITY, f64::max);
        let ties = (0..self.actions)
            .filter(|&a| candidate(a) && q[a] == best)
            .count();
        let mut k = if ties > 1 {
            self.rng.random_range(0..ties)
        } else {
            0
        };
        for a in 0..self.actions {
            if candidate(a) && q[a] == best {
                if k == 0 {
                    return a as u32;
                }
                k -= 1;
            }
        }
        unreachable!("a row has a maximum")
    }

    fn update(&mut self, row: u32, action: u32, target: f64) {
        let i = row as usize * self.actions + action as usize;
        self.visits[i] += 1;
        let rate = self.config.step_size.unwrap_or(1.0 / self.visits[i] as f64);
        self.values[i] += rate * (target - self.values[i]);
    }

    fn updating(&self) -> bool {
        self.learning && self.explore
    }

    /// Q(message, action) (`initial_value` if never visited).
    pub fn value(&self, message: u64, action: u64) -> f64 {
        let row = match &self.index {
            RowIndex::Direct(rows) => rows.get(message as usize).copied(),
            RowIndex::Sparse(map) => map.get(&message).copied(),
        };
        match row {
            Some(r) if r != UNSEEN => self.row_values(r)[action as usize],
            _ => self.config.initial_value,
        }
    }

    /// Every visited (message, action, value, updates), messages in order of first visit.
    pub fn entries(&self) -> impl Iterator<Item = (u64, u64, f64, u64)> + '_ {
        self.messages.iter().enumerate().flat_map(move |(r, &m)| {
            (0..self.actions).map(move |a| {
                let i = r * self.actions + a;
                (m, a as u64, self.values[i], self.visits[i])
            })
        })
    }

    /// Messages visited so far.
    pub fn visited(&self) -> usize {
        self.messages.len()
    }
}

impl Learner for TableLearner {
    fn step(&mut self, message: &[u64]) -> u64 {
        let m = message[0] & low_mask(self.message_bits);
        let row = self.row(m);
        // Q-learning: the previous cycle's target uses this message's best value.
        if let Some((prow, pa, r)) = self.pending.take() {
            let best = self
                .row_values(row)
                .iter()
                .copied()
                .fold(f64::NEG_INFINITY, f64::max);
            self.update(prow, pa, r + self.config.gamma * best);
        }
        let epsilon = match (self.learning, self.explore) {
            (false, _) => self.config.test_epsilon,
            (true, true) => self.config.epsilon,
            (true, false) => 0.0,
        };
        let action = if epsilon > 0.0 && self.rng.random_bool(epsilon) {
            self.rng.random_range(0..self.actions as u32)
        } else {
            self.greedy(row)
        };
        self.current = Some((row, action));
        self.reward = None;
        action as u64
    }

    fn reinforce(&mut self, reward: f64) {
        self.reward = Some(reward);
    }

    fn end_cycle(&mut self) {
        self.counters.cycles += 1;
        if self.learning {
            self.counters.learning_cycles += 1;
        }
        let (Some((row, action)), Some(r)) = (self.current.take(), self.reward.take()) else {
            return;
        };
        if !self.updating() {
            return;
        }
        if self.config.gamma > 0.0 {
            self.pending = Some((row, action, r));
        } else {
            self.update(row, action, r);
        }
    }

    fn end_problem(&mut self) {
        if let Some((row, action, r)) = self.pending.take() {
            self.update(row, action, r);
        }
    }

    fn set_learning(&mut self, on: bool) {
        self.learning = on;
        if !on {
            self.pending = None;
        }
    }

    fn learning(&self) -> bool {
        self.learning
    }

    fn set_explore(&mut self, explore: bool) {
        self.explore = explore;
    }

    fn counters(&self) -> Counters {
        self.counters
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn drive(t: &mut TableLearner, message: u64, correct: u64) -> bool {
        let a = t.step(&[message]);
        t.reinforce(if a == correct { 1.0 } else { -1.0 });
        t.end_cycle();
        a == correct
    }

    #[test]
    fn learns_an_identity_and_is_greedy_when_frozen() {
        let mut t = TableLearner::new(TableConfig::default(), 3, 3, 1).unwrap();
        for k in 0..4_000u64 {
            drive(&mut t, k % 8, k % 8);
        }
        t.set_learning(false);
        assert!((0..8).all(|m| drive(&mut t, m, m)), "greedy answers");
        assert_eq!(t.visited(), 8);
        assert!(t.value(3, 3) > 0.99 && t.value(3, 2) < 0.0);
    }

    #[test]
    fn epsilon_explores_at_its_rate() {
        let cfg = TableConfig {
            epsilon: 0.5,
            ..Default::default()
        };
        let mut t = TableLearner::new(cfg, 1, 2, 2).unwrap();
        let mut wrong = 0;
        for k in 0..20_000 {
            if !drive(&mut t, 0, 1) && k > 100 {
                wrong += 1;
            }
        }
        // Wrong with probability ε · 3/4.
        let rate = wrong as f64 / 19_900.0;
        assert!((rate - 0.375).abs() < 0.02, "{rate}");
    }

    #[test]
    fn q_learning_propagates_a_delayed_reward() {
        // A chain 0 -> 1 -> 2 (food): action 1 moves on, action 0 stays; reward only at food.
        let cfg = TableConfig {
            gamma: 0.5,
            step_size: Some(0.5),
            epsilon: 0.3,
            ..Default::default()
        };
        let mut t = TableLearner::new(cfg, 2, 1, 3).unwrap();
        for _ in 0..500 {
            let mut s = 0u64;
            for _ in 0..20 {
                let a = t.step(&[s]);
                s += a;
                t.reinforce(if s == 2 { 1.0 } else { 0.0 });
                t.end_cycle();
                if s == 2 {
                    break;
                }
            }
            t.end_problem();
        }
        assert!((t.value(1, 1) - 1.0).abs() < 0.01, "{}", t.value(1, 1));
        assert!((t.value(0, 1) - 0.5).abs() < 0.02, "{}", t.value(0, 1));
        assert!(t.value(0, 0) < t.value(0, 1));
    }

    #[test]
    fn wide_messages_use_the_sparse_index_and_state_round_trips() {
        let mut t = TableLearner::new(TableConfig::default(), 40, 1, 4).unwrap();
        for k in 0..1_000u64 {
            let m = (k % 5) << 30;
            drive(&mut t, m, (k % 5) & 1);
        }
        assert_eq!(t.visited(), 5);
        let bytes = postcard::to_stdvec(&t).unwrap();
        let back: TableLearner = postcard::from_bytes(&bytes).unwrap();
        assert_eq!(back, t);
    }

    #[test]
    fn bad_configs_name_the_field() {
        let cfg = TableConfig {
            epsilon: 1.5,
            ..Default::default()
        };
        let e = TableLearner::new(cfg, 4, 4, 0).unwrap_err().to_string();
        assert!(e.contains("'epsilon' = 1.5"), "{e}");
        let e = TableLearner::new(TableConfig::default(), 4, 9, 0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("action_len"), "{e}");
    }
}
