//! The genetic algorithm of SCS (SPEC B15, `ga.scs`) and its trigger (B14).
//!
//! Per call: nselect = round(proportionselect · N · 0.5) pairs; each mate by roulette on strength
//! (with replacement); one-point crossover on the condition only (site in 1..=ℓ, SCS positions
//! counted from the right, i.e. integer bits ≥ site−1 are exchanged); ternary mutation to one of
//! the other two symbols and action-bit flips, each with pmut; children get the parents' mean
//! strength; each child replaces, by modified De Jong crowding, the most similar of
//! `crowding_factor` candidates, each the weakest of `crowding_subpop` random members.

use rand::RngExt;
use serde::{Deserialize, Serialize};

use crate::condition::{self, Symbol};
use crate::ledger::Ledger;
use crate::rng::Rng;
use crate::store::{ClassifierStore, NewClassifier, Origin};

/// When the GA is called; the steady-state detector of B14 becomes a further variant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum GaTrigger {
    Never,
    /// Every `period` learning cycles (SCS `gaperiod`).
    Period {
        period: u64,
    },
}

impl Default for GaTrigger {
    fn default() -> Self {
        GaTrigger::Period { period: 100 }
    }
}

impl GaTrigger {
    /// Whether the GA runs at the end of the `learning_cycles`-th learning cycle (1-based).
    pub fn fires(&self, learning_cycles: u64) -> bool {
        match *self {
            GaTrigger::Never => false,
            GaTrigger::Period { period } => period > 0 && learning_cycles.is_multiple_of(period),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GaConfig {
    pub trigger: GaTrigger,
    pub proportion_select: f64,
    pub p_mut: f64,
    pub p_cross: f64,
    pub crowding_factor: usize,
    pub crowding_subpop: usize,
}

impl Default for GaConfig {
    /// SCS `ga.dta` values (B22) with the proposed period of 100.
    fn default() -> Self {
        GaConfig {
            trigger: GaTrigger::default(),
            proportion_select: 0.2,
            p_mut: 0.02,
            p_cross: 1.0,
            crowding_factor: 3,
            crowding_subpop: 3,
        }
    }
}

/// Reused buffers for the two children of a mating (no allocation per GA call).
#[derive(Debug, Clone, Default)]
pub(crate) struct GaScratch {
    /// care1, value1, care2, value2, each `words` long.
    words: Vec<u64>,
}

/// What one GA call did (for reports and tests).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct GaStats {
    pub pairs: usize,
    pub crossovers: u64,
    pub mutations: u64,
}

impl GaConfig {
    /// Number of mating pairs per call for a population of `n`.
    pub fn pairs(&self, n: usize) -> usize {
        (self.proportion_select * n as f64 * 0.5).round() as usize
    }

    /// One GA call on `store` at cycle `t`.
    pub(crate) fn run(
        &self,
        store: &mut ClassifierStore,
        rng: &mut Rng,
        t: u64,
        ledger: &mut Ledger,
        scratch: &mut GaScratch,
    ) -> GaStats {
        let n = store.len();
        let w = store.words;
        let len = store.condition_len;
        let mut stats = GaStats {
            pairs: self.pairs(n),
            ..GaStats::default()
        };
        scratch.words.resize(4 * w, 0);
        let mut sum: f64 = store.strength.iter().sum();
        for _ in 0..stats.pairs {
            let mate1 = roulette(&store.strength, sum, rng);
            let mate2 = roulette(&store.strength, sum, rng);
            let site = if rng.random_bool(self.p_cross) {
                stats.crossovers += 1;
                rng.random_range(1..=len)
            } else {
                len + 1
            };
            let (c1, rest) = scratch.words.split_at_mut(w);
            let (v1, rest) = rest.split_at_mut(w);
            let (c2, v2) = rest.split_at_mut(w);
            cross(store, mate1, mate2, site, c1, v1, c2, v2);
            stats.mutations += mutate_condition(len, c1, v1, self.p_mut, rng);
            stats.mutations += mutate_condition(len, c2, v2, self.p_mut, rng);
            let (a1, m1) = mutate_action(store.action[mate1], store.action_len, self.p_mut, rng);
            let (a2, m2) = mutate_action(store.action[mate2], store.action_len, self.p_mut, rng);
            stats.mutations += m1 + m2;
            let inheritance = 0.5 * (store.strength[mate1] + store.strength[mate2]);
            for (c, v, a) in [(&*c1, &*v1, a1), (&*c2, &*v2, a2)] {
                let mort = self.crowding(store, c, v, a, rng);
                let old = store.strength[mort];
                sum += inheritance - old;
                ledger.removed += old;
                ledger.created += inheritance;
                store.replace(
                    mort,
                    &NewClassifier {
                        care: c,
                        value: v,
                        action: a,
                        strength: inheritance,
                        origin: Origin::Ga,
                        birth_t: t,
                    },
                );
            }
        }
        stats
    }

    /// Modified De Jong crowding: the most similar of `crowding_factor` worst-of-subpop picks.
    fn crowding(
        &self,
        store: &ClassifierStore,
        care: &[u64],
        value: &[u64],
        action: u64,
        rng: &mut Rng,
    ) -> usize {
        let mut best = 0;
        let mut best_match = -1i64;
        for _ in 0..self.crowding_factor.max(1) {
            let cand = worst_of(&store.strength, self.crowding_subpop, rng);
            let same = condition::similarity(
                store.condition_len,
                care,
                value,
                store.care(cand),
                store.value(cand),
            );
            let score = i64::from(same) + i64::from(store.action[cand] == action);
            if score > best_match {
                best_match = score;
                best = cand;
            }
        }
        best
    }
}

/// Strength-proportional selection (SCS `select`): the first j with partial sum ≥ u · sum.
fn roulette(strength: &[f64], sum: f64, rng: &mut Rng) -> usize {
    let target = rng.random::<f64>() * sum;
    let mut part = 0.0;
    for (j, &s) in strength.iter().enumerate() {
        part += s;
        if part >= target {
            return j;
        }
    }
    strength.len() - 1
}

/// The weakest of `n` uniformly drawn members (with replacement; SCS `worstofn`).
fn worst_of(strength: &[f64], n: usize, rng: &mut Rng) -> usize {
    let mut worst = rng.random_range(0..strength.len());
    for _ in 1..n {
        let cand = rng.random_range(0..strength.len());
        if strength[worst] > strength[cand] {
            worst = cand;
        }
    }
    worst
}

/// One-point crossover of the conditions of `p1`, `p2` at SCS site `site` (1..=ℓ+1): child1 =
/// p1's bits below integer bit site−1 plus p2's from it on; child2 the converse.
#[allow(clippy::too_many_arguments)]
fn cross(
    store: &ClassifierStore,
    p1: usize,
    p2: usize,
    site: usize,
    c1: &mut [u64],
    v1: &mut [u64],
    c2: &mut [u64],
    v2: &mut [u64],
) {
    let cut = site - 1; // integer bits < cut stay with their own parent
    let (care1, value1, care2, value2) = (
        store.care(p1),
        store.value(p1),
        store.care(p2),
        store.value(p2),
    );
    for k in 0..store.words {
        let lo = k * 64;
        let keep = if cut >= lo + 64 {
            u64::MAX
        } else if cut <= lo {
            0
        } else {
            (1u64 << (cut - lo)) - 1
        };
        c1[k] = (care1[k] & keep) | (care2[k] & !keep);
        v1[k] = (value1[k] & keep) | (value2[k] & !keep);
        c2[k] = (care2[k] & keep) | (care1[k] & !keep);
        v2[k] = (value2[k] & keep) | (value1[k] & !keep);
    }
}

/// Each position, with probability `p`, becomes one of the two other symbols (uniformly).
fn mutate_condition(len: usize, care: &mut [u64], value: &mut [u64], p: f64, rng: &mut Rng) -> u64 {
    if p == 0.0 {
        return 0;
    }
    let mut count = 0;
    for pos in 1..=len {
        if rng.random_bool(p) {
            let other = rng.random_bool(0.5);
            let new = match (condition::symbol_at(len, care, value, pos), other) {
                (Symbol::Zero, false) | (Symbol::Any, true) => Symbol::One,
                (Symbol::Zero, true) | (Symbol::One, false) => Symbol::Any,
                (Symbol::One, true) | (Symbol::Any, false) => Symbol::Zero,
            };
            condition::set_symbol(len, care, value, pos, new);
            count += 1;
        }
    }
    count
}

/// Each action bit flips with probability `p`.
fn mutate_action(action: u64, action_len: usize, p: f64, rng: &mut Rng) -> (u64, u64) {
    if p == 0.0 {
        return (action, 0);
    }
    let mut a = action;
    let mut count = 0;
    for b in 0..action_len {
        if rng.random_bool(p) {
            a ^= 1 << b;
            count += 1;
        }
    }
    (a, count)
}
