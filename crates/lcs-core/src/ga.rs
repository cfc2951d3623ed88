//! The genetic algorithm of SCS (DESIGN B15, `ga.scs`) and its trigger (B14).
//!
//! Per call: nselect = round(proportionselect · N · 0.5) pairs; each mate by roulette on strength
//! (with replacement); one-point crossover on the condition only (site in 1..=ℓ, SCS positions
//! counted from the right, i.e. integer bits ≥ site−1 are exchanged); ternary mutation to one of
//! the other two symbols and action-bit flips, each with pmut; children get the parents' mean
//! strength; each child replaces, by modified De Jong crowding, the most similar of
//! `crowding_factor` candidates, each the weakest of `crowding_subpop` random members.
//!
//! Niche GA (DESIGN (g), `scope = match_set`): selection and replacement both restricted to the
//! current match set M, as in ZCS/XCS niche GAs. Replacement choice: the same modified De Jong
//! crowding, with the worst-of-subpop candidates drawn from M instead of the whole population,
//! so a niche replaces its own weak members and cannot delete rules of other niches (the GA
//! takeover calibration found). At least one pair per call when |M| ≥ 2; no call when |M| < 2.

use rand::RngExt;
use serde::{Deserialize, Serialize};

use crate::auction::Protect;
use crate::condition::{self, Symbol};
use crate::ledger::Ledger;
use crate::rng::Rng;
use crate::steady_state::{SteadyStateMode, SteadyStateParams};
use crate::store::{ClassifierStore, NewClassifier, Origin};

/// When the GA is called.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum GaTrigger {
    Never {},
    /// Every `period` learning cycles (SCS `gaperiod`).
    Period {
        period: u64,
    },
    /// B14 steady-state detector on total strength and mean bid (see `steady_state`).
    SteadyState {
        #[serde(default = "ss_window")]
        window: usize,
        #[serde(default = "ss_eps_strength")]
        eps_strength: f64,
        #[serde(default = "ss_eps_bid")]
        eps_bid: f64,
        #[serde(default = "ss_t_min")]
        t_min: u64,
        #[serde(default = "ss_t_max")]
        t_max: u64,
    },
    /// B14 `ss_mode = analytic`: the winners' mean strength near the analytic S_ss.
    SteadyStateAnalytic {
        #[serde(default = "ss_window")]
        window: usize,
        #[serde(default = "ss_eps_strength")]
        eps_strength: f64,
        #[serde(default = "ss_eps_bid")]
        eps_bid: f64,
        #[serde(default = "ss_t_min")]
        t_min: u64,
        #[serde(default = "ss_t_max")]
        t_max: u64,
    },
}

fn ss_window() -> usize {
    20
}
fn ss_eps_strength() -> f64 {
    0.01
}
fn ss_eps_bid() -> f64 {
    0.05
}
fn ss_t_min() -> u64 {
    50
}
fn ss_t_max() -> u64 {
    300
}

/// How one-point crossover splits the condition (DESIGN B15), or another operator.
///
/// Every variant exchanges condition positions only; child 1 keeps parent 1's action and
/// child 2 parent 2's, so what matters is which positions stay with their parent's action.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Crossover {
    /// SCS `crossover` in its storage order: site = rnd(1, ℓ); the integer bits below
    /// site − 1, the *rightmost* site − 1 symbols, stay with the parent's action. The leftmost
    /// symbol never does (LEARNING §7): for ℓ = 2, `0#:0` × `1#:1` gives `1#:0` and `0#:1` at
    /// every site.
    ScsSites {},
    /// DESIGN B15 as written: site = rnd(1, ℓ); child 1 = parent 1's positions 1..site−1 (the
    /// *leftmost*, position 1 = leftmost) + parent 2's from the site on. The same draws as
    /// `scs_sites`, mirrored: the rightmost symbol never stays with its parent's action.
    OnePoint {},
    /// Two-point crossover (XCS, Butz & Wilson 2001): x, y uniform in 0..=ℓ, x ≤ y after a
    /// swap; positions x+1..=y are exchanged. Every position stays with its parent's action
    /// with probability ≥ 1/2 and the two ends alike.
    TwoPoint {},
    /// Uniform crossover (Syswerda 1989): each position exchanged with probability 1/2.
    Uniform {},
}

impl Default for Crossover {
    fn default() -> Self {
        Crossover::ScsSites {}
    }
}

/// Strength of a GA child.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ChildStrength {
    /// SCS: the mean of the two parents' strengths.
    ParentsMean {},
    /// `fraction` · the parents' mean (XCS gives children a tenth of the parents' fitness, so
    /// that an untried child does not outbid proven rules at once).
    Fraction { fraction: f64 },
    /// The population's mean strength (CFS-C NwCfStrF = 1, as covering does).
    PopulationMean {},
}

impl Default for ChildStrength {
    fn default() -> Self {
        ChildStrength::ParentsMean {}
    }
}

/// Which classifiers the GA selects from and replaces.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum GaScope {
    /// The whole population (SCS).
    Population {},
    /// The current match set (niche GA, DESIGN (g)).
    MatchSet {},
    /// Parents from the current match set, replacement by crowding over the whole population
    /// (XCS's niche GA, Wilson 1998: selection in the niche, deletion panmictic). Replacing
    /// within M deletes the niche's own good rule whenever M holds two or three members; here
    /// the weakest of the population go.
    MatchSetParents {},
}

impl Default for GaScope {
    fn default() -> Self {
        GaScope::Population {}
    }
}

impl Default for GaTrigger {
    fn default() -> Self {
        GaTrigger::Period { period: 100 }
    }
}

impl GaTrigger {
    /// B14 steady-state trigger with the DESIGN defaults (W 20, ε_S 0.01, ε_B 0.05, T_min 50,
    /// T_max 300).
    pub fn steady_state() -> Self {
        GaTrigger::SteadyState {
            window: ss_window(),
            eps_strength: ss_eps_strength(),
            eps_bid: ss_eps_bid(),
            t_min: ss_t_min(),
            t_max: ss_t_max(),
        }
    }

    /// The analytic mode of B14 with the DESIGN defaults.
    pub fn steady_state_analytic() -> Self {
        match Self::steady_state() {
            GaTrigger::SteadyState {
                window,
                eps_strength,
                eps_bid,
                t_min,
                t_max,
            } => GaTrigger::SteadyStateAnalytic {
                window,
                eps_strength,
                eps_bid,
                t_min,
                t_max,
            },
            _ => unreachable!(),
        }
    }

    /// Whether the GA runs at the end of the `learning_cycles`-th learning cycle (1-based),
    /// for the clock triggers; the steady-state triggers decide in their detector.
    pub fn fires(&self, learning_cycles: u64) -> bool {
        match *self {
            GaTrigger::Never {}
            | GaTrigger::SteadyState { .. }
            | GaTrigger::SteadyStateAnalytic { .. } => false,
            GaTrigger::Period { period } => period > 0 && learning_cycles.is_multiple_of(period),
        }
    }

    /// The detector parameters of a steady-state trigger.
    pub fn steady_state_params(&self) -> Option<SteadyStateParams> {
        let (mode, window, eps_strength, eps_bid, t_min, t_max) = match *self {
            GaTrigger::SteadyState {
                window,
                eps_strength,
                eps_bid,
                t_min,
                t_max,
            } => (
                SteadyStateMode::Relative,
                window,
                eps_strength,
                eps_bid,
                t_min,
                t_max,
            ),
            GaTrigger::SteadyStateAnalytic {
                window,
                eps_strength,
                eps_bid,
                t_min,
                t_max,
            } => (
                SteadyStateMode::Analytic,
                window,
                eps_strength,
                eps_bid,
                t_min,
                t_max,
            ),
            _ => return None,
        };
        Some(SteadyStateParams {
            mode,
            window,
            eps_strength,
            eps_bid,
            t_min,
            t_max,
        })
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct GaConfig {
    /// When the GA runs (default: every `period` learning cycles, SCS; the other kinds).
    pub trigger: GaTrigger,
    /// Which classifiers the GA draws parents from and replaces (the kinds).
    pub scope: GaScope,
    /// The crossover operator (default `scs_sites`, SCS).
    pub crossover: Crossover,
    /// Strength of the children (default `parents_mean`, SCS).
    pub child_strength: ChildStrength,
    /// Share of the population replaced per GA call (SCS `proportionselect`):
    /// round(proportion_select · N / 2) mating pairs.
    pub proportion_select: f64,
    /// Probability of mutating each condition position and action bit of a child (SCS `pmutation`).
    pub p_mut: f64,
    /// Probability that a mating pair is crossed (SCS `pcrossover`).
    pub p_cross: f64,
    /// Crowding: a child replaces the most similar of `crowding_factor` candidates (SCS `crowdingfactor`).
    pub crowding_factor: usize,
    /// Crowding: each candidate is the weakest of `crowding_subpop` random members (SCS `crowdingsubpop`).
    pub crowding_subpop: usize,
}

impl Default for GaConfig {
    /// SCS `ga.dta` values (B22) with the proposed period of 100.
    fn default() -> Self {
        GaConfig {
            trigger: GaTrigger::default(),
            scope: GaScope::Population {},
            crossover: Crossover::ScsSites {},
            child_strength: ChildStrength::ParentsMean {},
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

    /// One GA call on `store` at cycle `t`. `match_set` is this cycle's M (used by the niche
    /// scopes); `protect` is DH-E's replacement protection; `s_min` the strength floor.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn run(
        &self,
        store: &mut ClassifierStore,
        match_set: &[u32],
        s_min: f64,
        protect: Option<Protect>,
        rng: &mut Rng,
        t: u64,
        ledger: &mut Ledger,
        scratch: &mut GaScratch,
    ) -> GaStats {
        let w = store.words;
        let len = store.condition_len;
        let pool = match self.scope {
            GaScope::Population {} => None,
            GaScope::MatchSet {} | GaScope::MatchSetParents {} => Some(match_set),
        };
        let replace_pool = match self.scope {
            GaScope::MatchSet {} => pool,
            GaScope::Population {} | GaScope::MatchSetParents {} => None,
        };
        let pairs = match pool {
            None => self.pairs(store.len()),
            Some(m) if m.len() < 2 => 0,
            Some(m) => self.pairs(m.len()).max(1),
        };
        let mut stats = GaStats {
            pairs,
            ..GaStats::default()
        };
        scratch.words.resize(4 * w, 0);
        let mut sum: f64 = match pool {
            None => store.strength.iter().sum(),
            Some(m) => m.iter().map(|&k| store.strength[k as usize]).sum(),
        };
        for _ in 0..stats.pairs {
            let (mate1, mate2) = match pool {
                None => (
                    roulette(&store.strength, sum, rng),
                    roulette(&store.strength, sum, rng),
                ),
                Some(m) => (
                    roulette_among(&store.strength, m, sum, rng),
                    roulette_among(&store.strength, m, sum, rng),
                ),
            };
            let (c1, rest) = scratch.words.split_at_mut(w);
            let (v1, rest) = rest.split_at_mut(w);
            let (c2, v2) = rest.split_at_mut(w);
            let crossing = rng.random_bool(self.p_cross);
            if crossing {
                stats.crossovers += 1;
            }
            match self.crossover {
                Crossover::ScsSites {} | Crossover::OnePoint {} => {
                    let site = if crossing {
                        rng.random_range(1..=len)
                    } else {
                        len + 1
                    };
                    // Integer bit b is position ℓ − b: SCS keeps the bits below site − 1,
                    // B15 the positions below the site, the bits from ℓ − site + 1 up.
                    let keep = if matches!(self.crossover, Crossover::ScsSites {}) {
                        (0, site - 1)
                    } else {
                        (len + 1 - site, len)
                    };
                    cross(store, mate1, mate2, |k| bit_range(k, keep), c1, v1, c2, v2);
                }
                Crossover::TwoPoint {} => {
                    let (x, y) = if crossing {
                        let (x, y) = (rng.random_range(0..=len), rng.random_range(0..=len));
                        (x.min(y), x.max(y))
                    } else {
                        (0, 0)
                    };
                    // Positions x+1..=y are integer bits ℓ − y..ℓ − x − 1: exchanged.
                    let swap = (len - y, len - x);
                    cross(store, mate1, mate2, |k| !bit_range(k, swap), c1, v1, c2, v2);
                }
                Crossover::Uniform {} => {
                    // One random word per condition word, in order; a set bit stays (the bits
                    // beyond ℓ are masked off by the store).
                    let mut uniform = |_k: usize| -> u64 {
                        if crossing {
                            rng.random::<u64>()
                        } else {
                            u64::MAX
                        }
                    };
                    cross_with(store, mate1, mate2, &mut uniform, c1, v1, c2, v2);
                }
            }
            stats.mutations += mutate_condition(len, c1, v1, self.p_mut, rng);
            stats.mutations += mutate_condition(len, c2, v2, self.p_mut, rng);
            let (a1, m1) = mutate_action(store.action[mate1], store.action_len, self.p_mut, rng);
            let (a2, m2) = mutate_action(store.action[mate2], store.action_len, self.p_mut, rng);
            stats.mutations += m1 + m2;
            let parents = 0.5 * (store.strength[mate1] + store.strength[mate2]);
            // A fraction of the parents' mean may fall below the floor S_min: raised to it.
            let inheritance = match self.child_strength {
                ChildStrength::ParentsMean {} => parents,
                ChildStrength::Fraction { fraction } => (fraction * parents).max(s_min),
                ChildStrength::PopulationMean {} => store.total_strength() / store.len() as f64,
            };
            for (c, v, a) in [(&*c1, &*v1, a1), (&*c2, &*v2, a2)] {
                let mort = self.crowding(store, c, v, a, replace_pool, &[], protect, rng);
                let old = store.strength[mort];
                // The parents' pool total, for the next pair's roulette.
                let in_pool = match pool {
                    None => true,
                    Some(m) => m.binary_search(&(mort as u32)).is_ok(),
                };
                if in_pool {
                    sum += inheritance - old;
                }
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
    /// Candidates come from `pool` (all rows if `None`); rows in `exclude` and rows `protect`
    /// shields are redrawn (a bounded number of times, so a fully protected pool still yields
    /// a row).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn crowding(
        &self,
        store: &ClassifierStore,
        care: &[u64],
        value: &[u64],
        action: u64,
        pool: Option<&[u32]>,
        exclude: &[u32],
        protect: Option<Protect>,
        rng: &mut Rng,
    ) -> usize {
        let guarded = !exclude.is_empty() || protect.is_some();
        let draw = |rng: &mut Rng| -> usize {
            let mut pick = || match pool {
                None => rng.random_range(0..store.len()),
                Some(m) => m[rng.random_range(0..m.len())] as usize,
            };
            let mut k = pick();
            if guarded {
                for _ in 0..64 {
                    let shielded = exclude.contains(&(k as u32))
                        || protect.is_some_and(|p| p.protects(store, k));
                    if !shielded {
                        break;
                    }
                    k = pick();
                }
            }
            k
        };
        let mut best = 0;
        let mut best_match = -1i64;
        for _ in 0..self.crowding_factor.max(1) {
            // The weakest of `crowding_subpop` draws (with replacement; SCS `worstofn`).
            let mut cand = draw(rng);
            for _ in 1..self.crowding_subpop {
                let other = draw(rng);
                if store.strength[cand] > store.strength[other] {
                    cand = other;
                }
            }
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

/// Roulette among the rows of `pool` (`sum` = their total strength).
fn roulette_among(strength: &[f64], pool: &[u32], sum: f64, rng: &mut Rng) -> usize {
    let target = rng.random::<f64>() * sum;
    let mut part = 0.0;
    for &k in pool {
        part += strength[k as usize];
        if part >= target {
            return k as usize;
        }
    }
    pool[pool.len() - 1] as usize
}

/// Strength-proportional pick over all rows (covering C's parent); `None` if every strength is
/// 0 (CFS-C excludes S ≤ 0).
pub(crate) fn roulette_positive(strength: &[f64], rng: &mut Rng) -> Option<usize> {
    let sum: f64 = strength.iter().sum();
    if sum <= 0.0 {
        return None;
    }
    let target = rng.random::<f64>() * sum;
    let mut part = 0.0;
    let mut last = None;
    for (j, &s) in strength.iter().enumerate() {
        if s > 0.0 {
            part += s;
            last = Some(j);
            if part >= target {
                return last;
            }
        }
    }
    last
}

/// Mask of the integer bits in `lo..hi` that fall in word `k`.
#[inline]
fn bit_range(k: usize, (lo, hi): (usize, usize)) -> u64 {
    let below = |n: usize| -> u64 {
        let base = k * 64;
        if n >= base + 64 {
            u64::MAX
        } else if n <= base {
            0
        } else {
            (1u64 << (n - base)) - 1
        }
    };
    below(hi) & !below(lo)
}

/// Crossover of the conditions of `p1`, `p2`: `keep(k)` is the mask of word k's bits that stay
/// with their own parent (child 1 = p1's kept bits + p2's others; child 2 the converse).
#[allow(clippy::too_many_arguments)]
fn cross(
    store: &ClassifierStore,
    p1: usize,
    p2: usize,
    keep: impl Fn(usize) -> u64,
    c1: &mut [u64],
    v1: &mut [u64],
    c2: &mut [u64],
    v2: &mut [u64],
) {
    let mut keep = keep;
    cross_with(store, p1, p2, &mut keep, c1, v1, c2, v2);
}

/// [`cross`] with a mask source that may draw random numbers (called once per word, in order).
#[allow(clippy::too_many_arguments)]
fn cross_with(
    store: &ClassifierStore,
    p1: usize,
    p2: usize,
    keep: &mut impl FnMut(usize) -> u64,
    c1: &mut [u64],
    v1: &mut [u64],
    c2: &mut [u64],
    v2: &mut [u64],
) {
    let (care1, value1, care2, value2) = (
        store.care(p1),
        store.value(p1),
        store.care(p2),
        store.value(p2),
    );
    for k in 0..store.words {
        let keep = keep(k);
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
