//! XCS, the accuracy-based classifier system (Wilson 1995; Butz & Wilson 2001, "An algorithmic
//! description of XCS"), on the same bit-mask conditions and match code as the strength-based
//! system, driven through [`crate::Learner`].
//!
//! One cycle, in the paper's order:
//! 1. [`Xcs::step`]: [M] from the population; covering until [M] holds θ_mna actions (each
//!    covering classifier inserted, then deletion if Σ num > N); the prediction array
//!    PA(a) = Σ p·F / Σ F over [M]'s classifiers of action a; the action (explore cycle: with
//!    probability p_explr uniform among PA's actions, else the best; exploit cycle or frozen:
//!    the best, ties broken at random, or any within `exploit_tolerance` of it; frozen, with
//!    probability `frozen_p_explr` a random one); [A] = [M]'s classifiers of that action.
//! 2. [`Xcs::reinforce`]: the reward r of the action (none = 0).
//! 3. [`Xcs::end_cycle`]: on explore cycles while learning, t += 1, then
//!    - γ = 0 (single-step): UPDATE SET [A] with P = r, then the GA in [A];
//!    - γ > 0 (multi-step): [A]_{t−1} (if any) with P = r_{t−1} + γ max PA_t, the GA in it (on
//!      σ_{t−1}); [A] waits for the next cycle as [A]_{t−1}.
//! 4. [`Xcs::end_problem`] (multi-step): the waiting [A] with P = r, the GA in it; the chain
//!    stops. [`Xcs::truncate_problem`] (a step limit cut the problem): the chain stops without
//!    that update.
//!
//! Exploit cycles (`set_explore(false)`) act greedily and cover; in multi-step problems
//! (γ > 0, `exploit_updates`) they update [A]_{t−1} and run action-set subsumption but never
//! the GA, as XCSJava's and xcsf's multi-step loops do (docs/DECISIONS.md G2); single-step
//! exploit cycles learn nothing. t counts explore cycles only. Frozen (`set_learning(false)`): greedy, and nothing changes (no covering:
//! a message no classifier matches gets a uniformly random action). t counts explore cycles.

pub mod compaction;
pub mod config;
pub mod covering;
pub mod deletion;
pub mod ga;
pub mod population;
pub mod subsumption;
pub mod update;

use rand::RngExt;
use serde::{Deserialize, Serialize};

pub use compaction::Compaction;
pub use config::{Crossover, ErrorUpdate, Selection, XcsConfig};
pub use population::{NewMacro, Population};

use crate::condition::{Rule, words_for};
use crate::config::{Algorithm, LcsConfig};
use crate::error::Error;
use crate::learner::{ActedRule, ClassifierLearner, Counters};
use crate::rng::{self, Rng};

/// XCS events beyond [`Counters`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct XcsStats {
    /// Children inserted as new macro-classifiers, or as num + 1 of an identical one.
    pub children_inserted: u64,
    pub children_merged: u64,
    /// Children absorbed by a parent (GA subsumption).
    pub ga_subsumed: u64,
    /// Macro-classifiers absorbed by action-set subsumption.
    pub action_set_subsumed: u64,
    /// Micro-classifiers deleted.
    pub deletions: u64,
}

/// One macro-classifier as the rules listing shows it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct XcsRule {
    /// Row in the population.
    pub index: usize,
    /// `condition:action`.
    pub rule: String,
    /// p, ε, F, κ.
    pub prediction: f64,
    pub error: f64,
    pub fitness: f64,
    pub accuracy: f64,
    pub numerosity: u32,
    pub experience: u64,
    pub action_set_size: f64,
    pub time_stamp: u64,
    /// Non-# positions.
    pub specificity: u32,
}

/// The prediction array: per action Σ p·F and Σ F over [M]; `stamp[a] == epoch` marks the
/// actions present in this cycle's [M] (no clearing of 2^action_len entries per cycle).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct PredictionArray {
    sum_pf: Vec<f64>,
    sum_f: Vec<f64>,
    stamp: Vec<u64>,
    epoch: u64,
    /// The actions present, in order of first appearance in [M].
    present: Vec<u32>,
    /// PA(a) of each present action (same order), formed by `build` for this cycle's choice;
    /// derived, so not part of the state.
    #[serde(skip)]
    values: Vec<f64>,
}

impl PredictionArray {
    fn new(n_actions: usize) -> Self {
        PredictionArray {
            sum_pf: vec![0.0; n_actions],
            sum_f: vec![0.0; n_actions],
            stamp: vec![0; n_actions],
            epoch: 0,
            present: Vec::with_capacity(n_actions),
            values: Vec::with_capacity(n_actions),
        }
    }

    #[inline]
    fn has(&self, a: usize) -> bool {
        self.stamp[a] == self.epoch
    }

    /// Which actions `set` holds (the sums are left stale).
    fn mark(&mut self, pop: &Population, set: &[u32]) {
        self.epoch += 1;
        self.present.clear();
        for &k in set {
            let a = pop.action[k as usize] as usize;
            if self.stamp[a] != self.epoch {
                self.stamp[a] = self.epoch;
                self.present.push(a as u32);
            }
        }
    }

    /// Mark and sum over `set` in one pass, then each present action's PA(a) into `values`.
    /// An action's first term is added to 0.0, as the sums were once zeroed (0.0 + -0.0 is
    /// 0.0: the same bits as before the passes were fused).
    fn build(&mut self, pop: &Population, set: &[u32]) {
        self.epoch += 1;
        self.present.clear();
        let (action, prediction, fitness) = (&pop.action, &pop.prediction, &pop.fitness);
        for &k in set {
            let k = k as usize;
            let a = action[k] as usize;
            let (pf, f) = (prediction[k] * fitness[k], fitness[k]);
            if self.stamp[a] != self.epoch {
                self.stamp[a] = self.epoch;
                self.present.push(a as u32);
                self.sum_pf[a] = 0.0 + pf;
                self.sum_f[a] = 0.0 + f;
            } else {
                self.sum_pf[a] += pf;
                self.sum_f[a] += f;
            }
        }
        self.values.clear();
        for &a in &self.present {
            let a = a as usize;
            let v = if self.sum_f[a] > 0.0 {
                self.sum_pf[a] / self.sum_f[a]
            } else {
                self.sum_pf[a]
            };
            self.values.push(v);
        }
    }

    /// PA(a) of a present action.
    #[inline]
    fn value(&self, a: usize) -> f64 {
        if self.sum_f[a] > 0.0 {
            self.sum_pf[a] / self.sum_f[a]
        } else {
            self.sum_pf[a]
        }
    }

    /// max_a PA(a) over the present actions (0 if none).
    fn max(&self) -> f64 {
        self.values
            .iter()
            .copied()
            .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.max(v))))
            .unwrap_or(0.0)
    }
}

/// Buffers of the discovery operators (rebuilt on demand after deserialization).
#[derive(Debug, Clone, Default)]
struct Scratch {
    cumulative: Vec<f64>,
    kappa: Vec<f64>,
    absorbed: Vec<u32>,
    ga_set: Vec<u32>,
    care: [Vec<u64>; 2],
    value: [Vec<u64>; 2],
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Xcs {
    #[serde(with = "crate::config::as_json")]
    config: LcsConfig,
    /// The XCS parameters of `config.algorithm` (a copy, for the hot paths).
    #[serde(with = "crate::config::as_json")]
    params: XcsConfig,
    population: Population,
    rng: Rng,
    /// t, explore cycles so far (the GA's clock).
    t: u64,
    counters: Counters,
    stats: XcsStats,
    learning: bool,
    explore: bool,
    n_actions: u64,
    theta_mna: usize,
    /// This cycle: σ, [M], [A], the action, PA, whether it learns, and r.
    message: Vec<u64>,
    match_set: Vec<u32>,
    action_set: Vec<u32>,
    action: u64,
    pa: PredictionArray,
    max_pa: f64,
    cycle_learns: bool,
    /// Whether this cycle explores (runs the GA when it learns); an exploit cycle that learns
    /// updates only (`exploit_updates`, multi-step).
    cycle_explores: bool,
    reward: f64,
    /// Multi-step: [A]_{t−1}, σ_{t−1}, r_{t−1}, waiting for this cycle's max PA.
    has_prev: bool,
    prev_set: Vec<u32>,
    prev_message: Vec<u64>,
    prev_reward: f64,
    /// Whether [A]_{t−1} was formed on an explore cycle (its update may run the GA).
    prev_explores: bool,
    /// Learning cycles closed in this problem: an exploit problem of one cycle is single-step
    /// and learns nothing (XCSJava's single-step exploit).
    problem_cycles: u64,
    /// Rows followed through deletions (the GA's parents).
    tracked: [Option<usize>; 2],
    #[serde(skip)]
    scratch: Scratch,
}

impl Xcs {
    /// An XCS from `config` (whose `algorithm` must be `xcs`): the population holds the
    /// `initial_rules` (p = the rule's strength if given, else p_I; ε_I, F_I) and grows by
    /// covering, as in the paper (which starts empty).
    pub fn new(config: LcsConfig, seed: u64) -> Result<Self, Error> {
        config.validate()?;
        let Algorithm::Xcs(params) = config.algorithm else {
            return Err(Error::config(
                "algorithm.kind",
                format!("\"{}\"", config.algorithm.kind()),
                "\"xcs\" for an XCS (build a ClassifierSystem, or lcs_core::Lcs, for the strength-based cycle)",
            ));
        };
        let (len, alen) = (config.condition_len, config.action_len);
        let n = config.population;
        let mut population = Population::new(len, alen, n + 2);
        for (i, text) in config.initial_rules.iter().enumerate() {
            let rule = Rule::parse(i, text, len, alen)?;
            population.push(&NewMacro {
                care: rule.condition.care(),
                value: rule.condition.value(),
                action: rule.action,
                prediction: rule.strength.unwrap_or(params.p_i),
                error: params.epsilon_i,
                fitness: params.f_i,
                time_stamp: 0,
            });
        }
        let n_actions = 1u64 << alen;
        let words = words_for(len);
        Ok(Xcs {
            theta_mna: params.theta_mna_for(alen) as usize,
            params,
            population,
            rng: rng::seeded(seed),
            t: 0,
            counters: Counters::default(),
            stats: XcsStats::default(),
            learning: true,
            explore: true,
            n_actions,
            message: vec![0; words],
            match_set: Vec::with_capacity(n + 2),
            action_set: Vec::with_capacity(n + 2),
            action: 0,
            pa: PredictionArray::new(n_actions as usize),
            max_pa: 0.0,
            cycle_learns: false,
            cycle_explores: false,
            reward: 0.0,
            has_prev: false,
            prev_set: Vec::with_capacity(n + 2),
            prev_message: vec![0; words],
            prev_reward: 0.0,
            prev_explores: false,
            problem_cycles: 0,
            tracked: [None; 2],
            scratch: Scratch::default(),
            config,
        })
    }

    /// An XCS whose population is exactly `rules` (N = the larger of `config.population` and
    /// the number of rules).
    pub fn from_rules(mut config: LcsConfig, rules: &[&str], seed: u64) -> Result<Self, Error> {
        config.population = config.population.max(rules.len());
        config.initial_rules = rules.iter().map(|r| r.to_string()).collect();
        Self::new(config, seed)
    }

    pub fn config(&self) -> &LcsConfig {
        &self.config
    }
    pub fn params(&self) -> &XcsConfig {
        &self.params
    }
    pub fn population(&self) -> &Population {
        &self.population
    }
    /// t, the explore cycles so far.
    pub fn time(&self) -> u64 {
        self.t
    }
    pub fn counters(&self) -> &Counters {
        &self.counters
    }
    pub fn stats(&self) -> &XcsStats {
        &self.stats
    }
    /// This cycle's [M] and [A] (rows).
    pub fn match_set(&self) -> &[u32] {
        &self.match_set
    }
    pub fn action_set(&self) -> &[u32] {
        &self.action_set
    }
    /// PA(a) of this cycle, `None` for an action absent from [M].
    pub fn prediction(&self, action: u64) -> Option<f64> {
        let a = action as usize;
        (a < self.pa.stamp.len() && self.pa.has(a)).then(|| self.pa.value(a))
    }

    pub fn learning(&self) -> bool {
        self.learning
    }
    /// Learning off = frozen: greedy actions, no covering, no updates, no GA (the multi-step
    /// chain is dropped).
    pub fn set_learning(&mut self, on: bool) {
        self.learning = on;
        if !on {
            self.has_prev = false;
            self.problem_cycles = 0;
        }
    }
    pub fn explore(&self) -> bool {
        self.explore
    }
    /// Explore (random actions with probability p_explr, learning) or exploit (greedy, no
    /// learning) cycles from the next step on.
    pub fn set_explore(&mut self, explore: bool) {
        self.explore = explore;
    }

    /// Decide on `message` (`words_for(condition_len)` words; bits beyond the condition are
    /// ignored). Panics if it has the wrong number of words.
    pub fn step(&mut self, message: &[u64]) -> u64 {
        let len = self.config.condition_len;
        self.message.copy_from_slice(message);
        if let Some(last) = self.message.last_mut() {
            *last &= crate::condition::word_mask(len, words_for(len) - 1);
        }
        self.population.ensure_index();
        self.population
            .match_into(&self.message, &mut self.match_set);
        self.reward = 0.0;
        self.pa.build(&self.population, &self.match_set);
        // Covering does nothing (no draw) while [M] holds θ_mna actions: test that on the
        // built PA, and rebuild only after covering.
        if self.learning && self.pa.present.len() < self.theta_mna {
            self.cover();
            self.pa.build(&self.population, &self.match_set);
        }
        self.max_pa = self.pa.max();
        self.cycle_explores = self.learning && self.explore;
        self.cycle_learns = self.cycle_explores
            || (self.learning && self.params.exploit_updates && self.params.gamma > 0.0);
        if !self.cycle_learns {
            self.has_prev = false;
        }
        let random = if self.cycle_explores {
            self.params.p_explr >= 1.0 || self.rng.random::<f64>() < self.params.p_explr
        } else {
            !self.learning
                && self.params.frozen_p_explr > 0.0
                && self.rng.random::<f64>() < self.params.frozen_p_explr
        };
        let action = if self.pa.present.is_empty() {
            self.rng.random_range(0..self.n_actions)
        } else if random {
            let k = self.rng.random_range(0..self.pa.present.len());
            u64::from(self.pa.present[k])
        } else {
            self.best_action()
        };
        self.action = action;
        self.action_set.clear();
        for &k in &self.match_set {
            if self.population.action[k as usize] == action {
                self.action_set.push(k);
            }
        }
        action
    }

    /// argmax PA, or (with `exploit_tolerance`) an action whose PA is within the tolerance of
    /// the best; ties broken uniformly at random.
    fn best_action(&mut self) -> u64 {
        let values = &self.pa.values;
        let best = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let floor = best - self.params.exploit_tolerance;
        let ties = values.iter().filter(|&&v| v >= floor).count();
        let mut pick = if ties > 1 {
            self.rng.random_range(0..ties)
        } else {
            0
        };
        for (&a, &v) in self.pa.present.iter().zip(values) {
            if v >= floor {
                if pick == 0 {
                    return u64::from(a);
                }
                pick -= 1;
            }
        }
        unreachable!("the present actions have a maximum")
    }

    /// Covering until [M] holds θ_mna actions: each new classifier joins [M], then deletion
    /// makes room (it may remove members of [M], which the loop then covers again).
    fn cover(&mut self) {
        let mut covered = false;
        loop {
            self.pa.mark(&self.population, &self.match_set);
            let present = self.pa.present.len();
            if present >= self.theta_mna {
                break;
            }
            let len = self.config.condition_len;
            let words = words_for(len);
            let s = &mut self.scratch;
            s.care[0].resize(words, 0);
            s.value[0].resize(words, 0);
            covering::cover_condition(
                len,
                &self.message,
                self.config.p_general,
                &mut self.rng,
                &mut s.care[0],
                &mut s.value[0],
            );
            let missing = self.n_actions as usize - present;
            let k = self.rng.random_range(0..missing);
            let pa = &self.pa;
            let action = covering::nth_missing(|a| pa.has(a), self.n_actions as usize, k) as u64;
            let row = self.population.push(&NewMacro {
                care: &self.scratch.care[0],
                value: &self.scratch.value[0],
                action,
                prediction: self.params.p_i,
                error: self.params.epsilon_i,
                fitness: self.params.f_i,
                time_stamp: self.t,
            });
            self.match_set.push(row as u32);
            self.counters.covered_classifiers += 1;
            covered = true;
            self.delete_if_full();
        }
        if covered {
            self.counters.cover_events += 1;
        }
    }

    /// The reward of this cycle's action.
    pub fn reinforce(&mut self, reward: f64) {
        self.reward = reward;
    }

    /// End of the cycle: the updates and the GA of an explore cycle (module docs).
    pub fn end_cycle(&mut self) {
        self.counters.cycles += 1;
        if !self.cycle_learns {
            return;
        }
        self.cycle_learns = false;
        self.problem_cycles += 1;
        if self.cycle_explores {
            self.counters.learning_cycles += 1;
            self.t += 1;
        }
        if self.params.gamma == 0.0 {
            self.learn(SetId::Action, self.reward, self.cycle_explores);
            return;
        }
        if self.has_prev {
            let target = self.prev_reward + self.params.gamma * self.max_pa;
            self.learn(SetId::Prev, target, self.prev_explores);
        }
        std::mem::swap(&mut self.prev_set, &mut self.action_set);
        self.action_set.clear();
        self.prev_message.copy_from_slice(&self.message);
        self.prev_reward = self.reward;
        self.prev_explores = self.cycle_explores;
        self.has_prev = true;
    }

    /// The problem ended with the cycle just closed: the waiting [A] learns P = r.
    pub fn end_problem(&mut self) {
        if self.has_prev {
            self.has_prev = false;
            if self.prev_explores || self.problem_cycles > 1 {
                let target = self.prev_reward;
                self.learn(SetId::Prev, target, self.prev_explores);
            }
            self.prev_set.clear();
        }
        self.problem_cycles = 0;
    }

    /// The problem was cut off (step limit): the waiting [A] gets no update (its successor's
    /// value is unknown, and the last state is not terminal); the chain stops.
    pub fn truncate_problem(&mut self) {
        self.has_prev = false;
        self.prev_set.clear();
        self.problem_cycles = 0;
    }

    /// UPDATE SET, action-set subsumption and (if `ga`: the set was formed on an explore
    /// cycle) the GA for [A] (`Action`, σ = this cycle's message) or [A]_{t−1} (`Prev`, σ_{t−1}).
    fn learn(&mut self, which: SetId, target: f64, ga: bool) {
        {
            let set = match which {
                SetId::Action => &self.action_set,
                SetId::Prev => &self.prev_set,
            };
            if set.is_empty() {
                return;
            }
            update::update_set(
                &mut self.population,
                set,
                target,
                &self.params,
                &mut self.scratch.kappa,
            );
        }
        if self.params.do_action_set_subsumption {
            self.action_set_subsumption(which);
        }
        if ga {
            self.run_ga(which);
        }
    }

    fn set(&self, which: SetId) -> &[u32] {
        match which {
            SetId::Action => &self.action_set,
            SetId::Prev => &self.prev_set,
        }
    }

    fn action_set_subsumption(&mut self, which: SetId) {
        let mut absorbed = std::mem::take(&mut self.scratch.absorbed);
        let set = match which {
            SetId::Action => &self.action_set,
            SetId::Prev => &self.prev_set,
        };
        let subsumer = subsumption::action_set_subsumer(
            &self.population,
            set,
            &self.params,
            &mut self.rng,
            &mut absorbed,
        );
        if let Some(b) = subsumer {
            self.tracked[0] = Some(b);
            // Descending rows: each removal moves only a row that is not still to be removed.
            for &k in &absorbed {
                let k = k as usize;
                let num = self.population.numerosity[k];
                let b = self.tracked[0].expect("the subsumer is never absorbed");
                self.population.numerosity[b] += num;
                self.population.numerosity_sum += u64::from(num);
                self.remove_row(k);
                self.stats.action_set_subsumed += 1;
            }
            self.tracked[0] = None;
        }
        self.scratch.absorbed = absorbed;
    }

    /// RUN GA in the set if it is due (Butz & Wilson 2001): time stamps := t; two parents;
    /// children copy them (num 1, exp 0, F = the parent's F/num); with χ crossover, the
    /// children's p, ε, F the parents' means; F × 0.1; niche mutation on σ; each child is
    /// absorbed by a parent that subsumes it, or inserted; deletion after each child.
    fn run_ga(&mut self, which: SetId) {
        if !self.params.do_ga
            || !ga::due(
                &self.population,
                self.set(which),
                self.t,
                self.params.theta_ga,
            )
        {
            return;
        }
        self.counters.ga_calls += 1;
        let mut set = std::mem::take(&mut self.scratch.ga_set);
        set.clear();
        set.extend_from_slice(self.set(which));
        for &k in &set {
            self.population.time_stamp[k as usize] = self.t;
        }
        let sel = self.params.selection;
        let parents = [
            ga::select(&self.population, &set, sel, &mut self.rng),
            ga::select(&self.population, &set, sel, &mut self.rng),
        ];
        self.scratch.ga_set = set;
        let len = self.config.condition_len;
        let words = words_for(len);
        let pop = &self.population;
        let s = &mut self.scratch;
        let mut actions = [0u64; 2];
        let mut values = [(0.0, 0.0, 0.0); 2];
        let mut sizes = [1.0; 2];
        for (c, &p) in parents.iter().enumerate() {
            s.care[c].clear();
            s.care[c].extend_from_slice(pop.care(p));
            s.value[c].clear();
            s.value[c].extend_from_slice(pop.value(p));
            actions[c] = pop.action[p];
            if self.params.inherit_action_set_size {
                sizes[c] = pop.action_set_size[p];
            }
            values[c] = (
                pop.prediction[p],
                pop.error[p],
                pop.fitness[p] / f64::from(pop.numerosity[p]),
            );
        }
        if self.rng.random::<f64>() < self.params.chi {
            let [c0, c1] = &mut s.care;
            let [v0, v1] = &mut s.value;
            ga::crossover(
                self.params.crossover,
                len,
                &mut self.rng,
                (c0, v0),
                (c1, v1),
            );
            let mean = (
                (values[0].0 + values[1].0) / 2.0,
                (values[0].1 + values[1].1) / 2.0,
                (values[0].2 + values[1].2) / 2.0,
            );
            values = [mean, mean];
        }
        let message: &[u64] = match which {
            SetId::Action => &self.message,
            SetId::Prev => &self.prev_message,
        };
        for ((care, value), action) in s.care.iter_mut().zip(&mut s.value).zip(&mut actions) {
            ga::mutate(
                len,
                self.params.mu,
                self.params.mu_action.unwrap_or(self.params.mu),
                message,
                self.n_actions,
                &mut self.rng,
                &mut care[..words],
                &mut value[..words],
                action,
            );
        }
        self.tracked = [Some(parents[0]), Some(parents[1])];
        for (c, (&action, &(p, e, f))) in actions.iter().zip(&values).enumerate() {
            self.insert_child(c, action, p, e, f * 0.1, sizes[c]);
            self.delete_if_full();
        }
        self.tracked = [None; 2];
    }

    /// GA subsumption by a parent (the first that subsumes), else insertion: an identical
    /// classifier gets num + 1, or the child becomes a new row.
    fn insert_child(&mut self, c: usize, action: u64, p: f64, e: f64, f: f64, size: f64) {
        let s = &self.scratch;
        let (care, value) = (&s.care[c], &s.value[c]);
        if self.params.do_ga_subsumption {
            for parent in self.tracked.into_iter().flatten() {
                if subsumption::does_subsume(
                    &self.population,
                    parent,
                    care,
                    value,
                    action,
                    &self.params,
                ) {
                    self.population.numerosity[parent] += 1;
                    self.population.numerosity_sum += 1;
                    self.stats.ga_subsumed += 1;
                    return;
                }
            }
        }
        if let Some(k) = self.population.find_identical(care, value, action) {
            self.population.numerosity[k] += 1;
            self.population.numerosity_sum += 1;
            self.stats.children_merged += 1;
            return;
        }
        let row = self.population.push(&NewMacro {
            care,
            value,
            action,
            prediction: p,
            error: e,
            fitness: f,
            time_stamp: self.t,
        });
        self.population.action_set_size[row] = size;
        self.stats.children_inserted += 1;
    }

    /// DELETE FROM POPULATION: one micro-classifier if Σ num > N.
    fn delete_if_full(&mut self) {
        if self.population.numerosity_sum <= self.config.population as u64 {
            return;
        }
        let k = deletion::choose_victim(
            &self.population,
            &self.params,
            &mut self.rng,
            &mut self.scratch.cumulative,
        );
        self.stats.deletions += 1;
        if self.population.numerosity[k] > 1 {
            self.population.numerosity[k] -= 1;
            self.population.numerosity_sum -= 1;
        } else {
            self.remove_row(k);
        }
    }

    /// Remove row `k` from the population and from every set that refers to rows; the row
    /// that moves into `k` is renamed there.
    fn remove_row(&mut self, k: usize) {
        let moved = self.population.remove(k);
        let (k32, moved32) = (k as u32, moved.map(|m| m as u32));
        for set in [
            &mut self.match_set,
            &mut self.action_set,
            &mut self.prev_set,
        ] {
            if let Some(at) = set.iter().position(|&r| r == k32) {
                set.remove(at);
            }
            if let Some(m) = moved32
                && let Some(at) = set.iter().position(|&r| r == m)
            {
                set[at] = k32;
            }
        }
        for t in &mut self.tracked {
            if *t == Some(k) {
                *t = None;
            } else if moved.is_some() && *t == moved {
                *t = Some(k);
            }
        }
    }

    /// The population as rows (condition:action, p, ε, F, κ, num, exp, as, ts).
    pub fn rules(&self) -> Vec<XcsRule> {
        let pop = &self.population;
        (0..pop.len())
            .map(|i| XcsRule {
                index: i,
                rule: pop.rule_string(i),
                prediction: pop.prediction[i],
                error: pop.error[i],
                fitness: pop.fitness[i],
                accuracy: update::accuracy(pop.error[i], &self.params),
                numerosity: pop.numerosity[i],
                experience: pop.experience[i],
                action_set_size: pop.action_set_size[i],
                time_stamp: pop.time_stamp[i],
                specificity: self.config.condition_len as u32 - pop.generality[i],
            })
            .collect()
    }

    /// This XCS with only the rules that carry its decisions on `visits` (message words,
    /// visits; docs/DECISIONS.md G5), and what the compaction kept. The sets of the cycle in
    /// progress are emptied; the parameters of the kept rules are unchanged.
    pub fn compacted(&self, visits: &[(Vec<u64>, u64)]) -> (Xcs, Compaction) {
        let found = compaction::compact(&self.population, visits);
        let mut out = self.clone();
        out.match_set.clear();
        out.action_set.clear();
        out.prev_set.clear();
        out.has_prev = false;
        let mut keep = vec![false; self.population.len()];
        for &k in &found.kept {
            keep[k] = true;
        }
        // Descending: a swap-remove moves the last row, which is kept or already removed.
        // `origin` follows the same swaps, so it names each remaining row's original row.
        let mut found = found;
        let mut origin: Vec<usize> = (0..keep.len()).collect();
        for k in (0..keep.len()).rev() {
            if !keep[k] {
                out.remove_row(k);
                origin.swap_remove(k);
            }
        }
        found.origin = origin;
        (out, found)
    }

    /// Whole state (config, population, sets, RNG, counters) as postcard bytes.
    pub fn to_bytes(&self) -> Vec<u8> {
        postcard::to_stdvec(self).expect("Xcs serializes")
    }

    pub fn from_bytes(bytes: &[u8]) -> Result<Self, Error> {
        let x: Xcs = postcard::from_bytes(bytes).map_err(|e| Error::Checkpoint(e.to_string()))?;
        x.check()
            .map_err(|e| Error::Checkpoint(format!("XCS state: {e}")))?;
        Ok(x)
    }

    /// Check the state's invariants (a decoded checkpoint, tests): the config, the
    /// population's columns and Σ num ≤ N + 2, the sets' rows, the buffers' sizes.
    pub fn check(&self) -> Result<(), String> {
        self.config.validate().map_err(|e| e.to_string())?;
        if self.config.algorithm != Algorithm::Xcs(self.params) {
            return Err("params differ from config.algorithm".into());
        }
        self.population.check()?;
        let words = words_for(self.config.condition_len);
        if self.population.condition_len != self.config.condition_len
            || self.population.action_len != self.config.action_len
            || self.message.len() != words
            || self.prev_message.len() != words
        {
            return Err("lengths differ from the config".into());
        }
        if self.population.numerosity_sum > self.config.population as u64 + 2 {
            return Err(format!(
                "Σ num = {} exceeds N = {}",
                self.population.numerosity_sum, self.config.population
            ));
        }
        let n = self.population.len() as u32;
        for (name, set) in [
            ("[M]", &self.match_set),
            ("[A]", &self.action_set),
            ("[A]_-1", &self.prev_set),
        ] {
            if set.iter().any(|&k| k >= n) {
                return Err(format!("{name} refers to a row beyond the population"));
            }
        }
        let na = self.n_actions as usize;
        if self.pa.sum_pf.len() != na || self.pa.sum_f.len() != na || self.pa.stamp.len() != na {
            return Err("prediction array of the wrong size".into());
        }
        Ok(())
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum SetId {
    Action,
    Prev,
}

impl crate::learner::Learner for Xcs {
    #[inline]
    fn step(&mut self, message: &[u64]) -> u64 {
        Xcs::step(self, message)
    }
    #[inline]
    fn reinforce(&mut self, reward: f64) {
        Xcs::reinforce(self, reward)
    }
    #[inline]
    fn end_cycle(&mut self) {
        Xcs::end_cycle(self)
    }
    fn end_problem(&mut self) {
        Xcs::end_problem(self)
    }
    fn truncate_problem(&mut self) {
        Xcs::truncate_problem(self)
    }
    fn set_learning(&mut self, on: bool) {
        Xcs::set_learning(self, on)
    }
    fn learning(&self) -> bool {
        Xcs::learning(self)
    }
    fn set_explore(&mut self, explore: bool) {
        Xcs::set_explore(self, explore)
    }
    fn counters(&self) -> Counters {
        self.counters
    }
}

impl ClassifierLearner for Xcs {
    type Row = XcsRule;
    fn new(config: LcsConfig, seed: u64) -> Result<Self, Error> {
        Xcs::new(config, seed)
    }
    fn from_rules(config: LcsConfig, rules: &[&str], seed: u64) -> Result<Self, Error> {
        Xcs::from_rules(config, rules, seed)
    }
    fn config(&self) -> &LcsConfig {
        Xcs::config(self)
    }
    fn len(&self) -> usize {
        self.population.len()
    }
    fn rules(&self) -> Vec<XcsRule> {
        Xcs::rules(self)
    }
    /// The member of [A] with the largest fitness, the largest weight in PA(a) = Σ p·F / Σ F
    /// (Butz & Wilson 2001, sec. 3.3); ties to the first member of [A]; `None` when [A] is
    /// empty (XCS then acts at random).
    fn acted_rule(&self) -> Option<ActedRule> {
        let pop = &self.population;
        if pop.words() != 1 {
            return None;
        }
        let f = pop.fitnesses();
        let best = self.action_set.iter().map(|&k| k as usize).fold(
            None,
            |b: Option<usize>, k| match b {
                Some(b) if f[b] >= f[k] => Some(b),
                _ => Some(k),
            },
        )?;
        Some(ActedRule {
            index: best as u32,
            care: pop.care(best)[0],
            value: pop.value(best)[0],
            action: pop.actions()[best],
        })
    }
    fn to_bytes(&self) -> Vec<u8> {
        Xcs::to_bytes(self)
    }
    fn from_bytes(bytes: &[u8]) -> Result<Self, Error> {
        Xcs::from_bytes(bytes)
    }
}

#[cfg(test)]
mod tests;
