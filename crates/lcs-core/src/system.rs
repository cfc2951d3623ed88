//! `ClassifierSystem`: the major cycle of Goldberg's SCS in its exact order (DESIGN B9, B10):
//! match → (no match: no-match path) → auction → taxcollector → clearinghouse → effector;
//! then, after the environment, reinforcement; then GA trigger and advance.
//!
//! The enhancements (B11-B18) plug in at the SCS positions: covering before the auction (its
//! rules bid in the same cycle), the auction rule, the tax rule and the payment rule in steps
//! 1-3, the per-win bookkeeping (ρ, payoff variance, win history, Mutespec, cover-effector)
//! after reinforcement, the GA trigger and DH-E's recent-win window at the end of the cycle.

use rand::RngExt;
use serde::{Deserialize, Serialize};

use crate::auction::{AuctionRule, AuctionScratch, RecentWins};
use crate::condition::{self, Rule, words_for};
use crate::config::LcsConfig;
use crate::covering::{self, CoverCtx, CoverScratch, Covering, WeakMatchOf};
use crate::error::Error;
use crate::ga::{GaScratch, GaStats};
pub use crate::learner::Counters;
use crate::learner::{ActedRule, ClassifierLearner, Learner};
use crate::ledger::Ledger;
use crate::oscillation::{self, Oscillation};
use crate::rng::{self, Rng};
use crate::steady_state::{Observation, SteadyStateDetector, SteadyStateTrace};
use crate::store::{ClassifierStore, NewClassifier, Origin};

/// `old_winner` after `end_problem`: no classifier is paid by the next winner. A value, not a
/// new field, so that the checkpoint format stays as it is.
const NO_OLD_WINNER: usize = usize::MAX;

/// One strength-based classifier as the rules listing shows it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StrengthRule {
    /// Row in the population.
    pub index: usize,
    /// `condition:action`.
    pub rule: String,
    pub strength: f64,
    /// Non-# positions.
    pub specificity: u32,
    pub n_match: u64,
    pub n_win: u64,
    pub n_rew: u64,
    pub n_pun: u64,
}

/// What happened in the current cycle.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct StepRecord {
    /// Index of the classifier that acted.
    pub winner: usize,
    /// Its bid B_w.
    pub bid: f64,
    /// What it paid (when learning): B_w, or min(B_w, B_second) under the necessity auction.
    pub payment: f64,
    /// Its effective bid EB_w (on the fallback path: the one stored from its last auction).
    pub effective_bid: f64,
    /// Its strength after this cycle's updates so far (taxes, payment, reinforcement).
    pub winner_strength: f64,
    /// |M|.
    pub match_set_size: usize,
    /// A covering approach created classifiers this cycle.
    pub covered: bool,
    /// No match (or no positive effective bid): the old winner acted again.
    pub fallback: bool,
    /// Mutespec split this cycle's winner (B17).
    pub mutespec: bool,
    /// The GA ran at the end of this cycle.
    pub ga: bool,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ClassifierSystem {
    #[serde(with = "crate::config::as_json")]
    config: LcsConfig,
    store: ClassifierStore,
    rng: Rng,
    counters: Counters,
    ledger: Ledger,
    last: StepRecord,
    last_ga: GaStats,
    winner: usize,
    old_winner: usize,
    learning: bool,
    /// This cycle's message (win histories record it at reinforcement).
    message: Vec<u64>,
    /// This cycle's reinforcement, the bucket-brigade payment the old winner received and the
    /// winner's B_w/S_w at the auction (steady-state inputs, DH-E window).
    cycle_reward: f64,
    cycle_income: f64,
    cycle_bid_ratio: f64,
    /// Mean bid over this cycle's M (None if M is empty); kept only for the steady-state trigger.
    cycle_mean_bid: Option<f64>,
    /// DH-E's recent-win window (empty unless `subset_priority`).
    recent: RecentWins,
    /// B14 detector (steady-state triggers only).
    steady: Option<SteadyStateDetector>,
    /// This cycle's M (checkpointed: the niche GA at the end of the cycle reads it).
    match_set: Vec<u32>,
    // Scratch (rebuilt on demand after deserialization).
    /// The SCS matchflag per row, 1.0 for members of M, else 0.0 (the tax pass multiplies by it).
    #[serde(skip)]
    match_flag: Vec<f64>,
    #[serde(skip)]
    ga_scratch: GaScratch,
    #[serde(skip)]
    cover_scratch: CoverScratch,
    #[serde(skip)]
    auction_scratch: AuctionScratch,
}

impl ClassifierSystem {
    /// Population of `config.initial_rules` followed by random classifiers up to
    /// `config.population` (each position # with P#_init, else 0/1 equiprobable; random action;
    /// strength S0).
    pub fn new(config: LcsConfig, seed: u64) -> Result<Self, Error> {
        config.validate()?;
        if !matches!(config.algorithm, crate::config::Algorithm::Strength {}) {
            return Err(Error::config(
                "algorithm.kind",
                format!("\"{}\"", config.algorithm.kind()),
                "\"strength\" for a ClassifierSystem (build an Xcs, or lcs_core::Lcs, for XCS)",
            ));
        }
        let mut rng = rng::seeded(seed);
        let (len, alen) = (config.condition_len, config.action_len);
        let mut store = ClassifierStore::new(len, alen, config.population);
        let window = config.oscillation.history_window();
        if window > 0 {
            store.enable_history(window);
        }
        for (i, text) in config.initial_rules.iter().enumerate() {
            let rule = Rule::parse(i, text, len, alen)?;
            let strength = rule.strength.unwrap_or(config.initial_strength);
            store.push(&NewClassifier {
                care: rule.condition.care(),
                value: rule.condition.value(),
                action: rule.action,
                strength,
                origin: Origin::Initial,
                birth_t: 0,
            });
        }
        let mut care = vec![0u64; words_for(len)];
        let mut value = vec![0u64; words_for(len)];
        while store.len() < config.population {
            care.fill(0);
            value.fill(0);
            for pos in 1..=len {
                let sym = if rng.random_bool(config.p_general) {
                    condition::Symbol::Any
                } else if rng.random_bool(0.5) {
                    condition::Symbol::One
                } else {
                    condition::Symbol::Zero
                };
                condition::set_symbol(len, &mut care, &mut value, pos, sym);
            }
            let action = rng.random::<u64>() & condition::low_mask(alen);
            store.push(&NewClassifier {
                care: &care,
                value: &value,
                action,
                strength: config.initial_strength,
                origin: Origin::Initial,
                birth_t: 0,
            });
        }
        let ledger = Ledger {
            initial: store.total_strength(),
            ..Ledger::default()
        };
        let n = store.len();
        let recent = RecentWins::new(config.auction.rule.recent_window());
        let steady = config
            .ga
            .trigger
            .steady_state_params()
            .map(|p| SteadyStateDetector::new(p, config.tax.bid_tax + config.tax.life_tax));
        Ok(ClassifierSystem {
            message: vec![0; words_for(len)],
            cycle_reward: 0.0,
            cycle_income: 0.0,
            cycle_bid_ratio: 0.0,
            cycle_mean_bid: None,
            recent,
            steady,
            cover_scratch: CoverScratch::default(),
            auction_scratch: AuctionScratch::default(),
            config,
            store,
            rng,
            counters: Counters::default(),
            ledger,
            last: StepRecord::default(),
            last_ga: GaStats::default(),
            winner: 0,
            old_winner: 0,
            learning: true,
            match_set: Vec::with_capacity(n),
            match_flag: vec![0.0; n],
            ga_scratch: GaScratch::default(),
        })
    }

    /// Population exactly from rule strings `cond:action [strength]` (N = number of rules).
    pub fn from_rules(mut config: LcsConfig, rules: &[&str], seed: u64) -> Result<Self, Error> {
        for (i, text) in rules.iter().enumerate() {
            Rule::parse(i, text, config.condition_len, config.action_len)?;
        }
        config.population = rules.len();
        config.initial_rules = rules.iter().map(|r| r.to_string()).collect();
        Self::new(config, seed)
    }

    pub fn config(&self) -> &LcsConfig {
        &self.config
    }

    /// One performance-system step on `message` (`words_for(condition_len)` words; bits beyond
    /// the condition length are ignored). Returns the acting classifier's action.
    /// Panics if `message` has the wrong number of words.
    pub fn step(&mut self, message: &[u64]) -> u64 {
        let n = self.store.len();
        if self.match_flag.len() != n {
            self.match_flag.clear();
            self.match_flag.resize(n, 0.0);
        }
        // Columns bound to locals (and cut to N) so that the loops keep them in registers.
        let flags = &mut self.match_flag[..n];
        for &k in &self.match_set {
            flags[k as usize] = 0.0;
        }
        self.store.ensure_exact_index();
        self.store.match_into(message, &mut self.match_set);
        self.message.copy_from_slice(message);
        let t = self.counters.cycles;
        let (flags, n_match, last_match_t) = (
            &mut self.match_flag[..n],
            &mut self.store.n_match[..n],
            &mut self.store.last_match_t[..n],
        );
        for &k in &self.match_set {
            let k = k as usize;
            flags[k] = 1.0;
            n_match[k] += 1;
            last_match_t[k] = t;
        }
        self.cycle_reward = 0.0;
        self.cycle_income = 0.0;

        // Covering (B16): M = ∅, or the optional ZCS trigger Σ_M S < φ · mean S.
        let mut covered = false;
        if self.config.covering.covers_no_match() {
            // The weak-match trigger is a learning mechanism: off in a frozen LCS.
            let weak = self.learning
                && self.config.covering.weak_match().is_some_and(|(phi, of)| {
                    let sum_m: f64 = self
                        .match_set
                        .iter()
                        .map(|&k| self.store.strength[k as usize])
                        .sum();
                    match of {
                        WeakMatchOf::PopulationMean => {
                            sum_m * (n as f64) < phi * self.ledger.expected_total()
                        }
                        WeakMatchOf::InitialStrength => sum_m < phi * self.config.initial_strength,
                    }
                });
            if self.match_set.is_empty() || weak {
                self.cover_now(t);
                covered = true;
            }
        }

        // 1. auction (B9, B18); bid noise only when learning.
        let outcome = self.config.auction.run_with(
            &mut self.store,
            &self.match_set,
            &mut self.rng,
            self.learning,
            &mut self.auction_scratch,
        );
        // The previous cycle's winner (`old_winner`, or `winner` once `end_problem` cut the
        // chain: end_cycle made them equal).
        let previous = self.old_winner_in_chain().unwrap_or(self.winner);
        let (winner, payment, fallback) = match outcome {
            Some(o) => (o.winner, o.payment, false),
            // SCS: "if no match, oldwinner wins again" with its stored bid.
            None => (previous, self.store.bid[previous], true),
        };
        if fallback {
            self.counters.fallback_events += 1;
        } else {
            self.store.n_win[winner] += 1;
        }
        self.winner = winner;
        let bid = self.store.bid[winner];
        if self.steady.is_some() {
            let s = self.store.strength[winner];
            self.cycle_bid_ratio = if s > 0.0 { bid / s } else { 0.0 };
            self.cycle_mean_bid = (!self.match_set.is_empty()).then(|| {
                let sum: f64 = self
                    .match_set
                    .iter()
                    .map(|&k| self.store.bid[k as usize])
                    .sum();
                sum / self.match_set.len() as f64
            });
        }

        if self.learning {
            let s_min = self.config.strength_min;
            // 2. taxcollector, 3. clearinghouse (B10, B11, B12).
            self.config.tax.collect(
                &mut self.store,
                &self.match_flag,
                &self.match_set,
                t,
                s_min,
                &mut self.ledger,
            );
            let old_winner = self.old_winner_in_chain();
            self.cycle_income = self.config.payment.clear(
                &mut self.store.strength,
                &self.store.last_sign,
                winner,
                old_winner,
                payment,
                s_min,
                &mut self.ledger,
            );
        }

        self.last = StepRecord {
            winner,
            bid,
            payment: if self.learning { payment } else { 0.0 },
            effective_bid: self.store.ebid[winner],
            winner_strength: self.store.strength[winner],
            match_set_size: self.match_set.len(),
            covered,
            fallback,
            mutespec: false,
            ga: false,
        };
        // 4. effector.
        self.store.action[winner]
    }

    /// One covering event for this cycle's message; the new rows join M (they match it).
    fn cover_now(&mut self, t: u64) {
        let mut ctx = CoverCtx {
            store: &mut self.store,
            ga: &self.config.ga,
            protect: self.config.auction.rule.protection(),
            rng: &mut self.rng,
            ledger: &mut self.ledger,
            scratch: &mut self.cover_scratch,
            t,
        };
        covering::cover(&self.config.covering, &mut ctx, &self.message);
        self.counters.cover_events += 1;
        for &r in &self.cover_scratch.created {
            self.counters.covered_classifiers += 1;
            let k = r as usize;
            debug_assert!(self.store.matches(k, &self.message));
            self.store.n_match[k] = 1;
            self.store.last_match_t[k] = t;
            // A replaced member of M (weak-match trigger) is already listed.
            if self.match_flag[k] == 0.0 {
                self.match_flag[k] = 1.0;
                let at = self.match_set.partition_point(|&m| m < r);
                self.match_set.insert(at, r);
            }
        }
    }

    /// Environmental reinforcement of this cycle's winner (SCS `reinforcement`: S_w += reward;
    /// a punishment is a negative reward). Wins rewarded (> 0) / punished (< 0) and the sign of
    /// the last reinforcement are recorded even when frozen; strength changes, ρ, payoff
    /// variance, win history and Mutespec only when learning. The cover-effector ablation fires
    /// on a punished win in either mode.
    pub fn reinforce(&mut self, reward: f64) {
        let w = self.winner;
        let sign = if reward > 0.0 {
            self.store.n_rew[w] += 1;
            1
        } else if reward < 0.0 {
            self.store.n_pun[w] += 1;
            -1
        } else {
            0
        };
        self.store.last_sign[w] = sign;
        self.cycle_reward = reward;
        if self.learning {
            self.store.strength[w] += reward;
            self.ledger.rewards += reward;
            self.ledger
                .floor(&mut self.store.strength[w], self.config.strength_min);
            if !self.last.fallback {
                self.learn_from_win(w, reward, sign);
            }
        }
        if matches!(self.config.covering, Covering::CoverEffector {}) && reward < 0.0 {
            let t = self.counters.cycles;
            let mut ctx = CoverCtx {
                store: &mut self.store,
                ga: &self.config.ga,
                protect: self.config.auction.rule.protection(),
                rng: &mut self.rng,
                ledger: &mut self.ledger,
                scratch: &mut self.cover_scratch,
                t,
            };
            covering::cover_effector(&mut ctx, w, &self.message);
            self.counters.cover_events += 1;
            self.counters.covered_classifiers += 1;
        }
        self.last.winner_strength = self.store.strength[w];
    }

    /// The per-win bookkeeping of the strategies that need it.
    fn learn_from_win(&mut self, w: usize, reward: f64, sign: i8) {
        self.config.tax.record_win(&mut self.store, w, reward);
        if let AuctionRule::VarianceSensitive { beta_v, .. } = self.config.auction.rule {
            // DH-D: Var ← (1 − β_v)·Var + β_v·(payoff − B_w)², payoff = this cycle's reward.
            let surprise = reward - self.last.bid;
            let v = &mut self.store.variance[w];
            *v = (1.0 - beta_v) * *v + beta_v * surprise * surprise;
        }
        if let Oscillation::Mutespec {
            n_min,
            theta,
            repair,
            ..
        } = self.config.oscillation
        {
            self.store.push_history(w, &self.message, sign);
            if oscillation::oscillates(&self.store, w, n_min, theta) {
                oscillation::mutespec(
                    &mut self.store,
                    w,
                    repair,
                    &self.config.ga,
                    self.config.auction.rule.protection(),
                    &mut self.rng,
                    self.counters.cycles,
                    &mut self.ledger,
                );
                self.counters.mutespec_events += 1;
                self.last.mutespec = true;
            }
        }
    }

    /// End of the major cycle: the GA trigger (when learning), then `advance`
    /// (oldwinner := winner).
    pub fn end_cycle(&mut self) {
        self.counters.cycles += 1;
        let winner = (!self.last.fallback).then_some(self.winner);
        self.recent
            .record(&mut self.store, winner, self.cycle_reward > 0.0);
        if self.learning {
            self.counters.learning_cycles += 1;
            let t = self.counters.learning_cycles;
            let fire = match &mut self.steady {
                Some(detector) => detector.observe(
                    t,
                    &Observation {
                        total_strength: self.ledger.expected_total(),
                        mean_bid: self.cycle_mean_bid,
                        winner_strength: self.store.strength[self.winner],
                        receipt: self.cycle_reward + self.cycle_income,
                        bid_ratio: self.cycle_bid_ratio,
                    },
                ),
                None => self.config.ga.trigger.fires(t),
            };
            if fire {
                self.run_ga();
            }
        }
        self.old_winner = self.winner;
    }

    /// The problem ended with the cycle just closed: unless `payment.across_problems`, the
    /// next winner pays its bid to nobody (the bucket brigade chain stops, ZCS-style).
    pub fn end_problem(&mut self) {
        if !self.config.payment.across_problems {
            self.old_winner = NO_OLD_WINNER;
        }
    }

    /// The old winner that the bucket brigade pays, `None` at the start of a problem.
    #[inline]
    fn old_winner_in_chain(&self) -> Option<usize> {
        (self.old_winner != NO_OLD_WINNER).then_some(self.old_winner)
    }

    /// Force one GA call now (the steady-state windows restart after it).
    pub fn run_ga(&mut self) {
        self.last_ga = self.config.ga.run(
            &mut self.store,
            &self.match_set,
            self.config.strength_min,
            self.config.auction.rule.protection(),
            &mut self.rng,
            self.counters.cycles,
            &mut self.ledger,
            &mut self.ga_scratch,
        );
        self.counters.ga_calls += 1;
        self.last.ga = true;
        if let Some(detector) = &mut self.steady {
            detector.ga_called(self.counters.learning_cycles);
        }
    }

    /// The B14 detector's state after the last learning cycle (steady-state triggers only).
    pub fn steady_state(&self) -> Option<&SteadyStateTrace> {
        self.steady.as_ref().map(|d| d.trace())
    }

    /// Learning off = frozen (DESIGN B9): no bid noise (deterministic argmax, ties to the lowest
    /// index), no taxes, payments, rewards, GA or Mutespec. Covering stays active.
    pub fn set_learning(&mut self, on: bool) {
        self.learning = on;
    }

    pub fn learning(&self) -> bool {
        self.learning
    }

    /// This cycle's record.
    pub fn last(&self) -> &StepRecord {
        &self.last
    }
    pub fn counters(&self) -> &Counters {
        &self.counters
    }
    /// The strength flows since construction.
    pub fn ledger(&self) -> &Ledger {
        &self.ledger
    }
    /// What the last GA call did.
    pub fn last_ga(&self) -> &GaStats {
        &self.last_ga
    }
    pub fn total_strength(&self) -> f64 {
        self.store.total_strength()
    }
    pub fn store(&self) -> &ClassifierStore {
        &self.store
    }
    pub fn rule_string(&self, i: usize) -> String {
        self.store.rule_string(i)
    }
    /// This cycle's match set (ascending indices).
    pub fn match_set(&self) -> &[u32] {
        &self.match_set
    }
    pub fn winner(&self) -> usize {
        self.winner
    }
    /// The previous cycle's winner (the bucket brigade pays it unless a problem ended).
    pub fn old_winner(&self) -> usize {
        self.old_winner_in_chain().unwrap_or(self.winner)
    }

    /// Whole state (config, population, RNG, counters) as postcard bytes (a checkpoint body).
    pub fn to_bytes(&self) -> Vec<u8> {
        postcard::to_stdvec(self).expect("ClassifierSystem serializes")
    }

    pub fn from_bytes(bytes: &[u8]) -> Result<Self, Error> {
        let mut sys: ClassifierSystem =
            postcard::from_bytes(bytes).map_err(|e| Error::Checkpoint(e.to_string()))?;
        sys.config.validate()?;
        sys.store.rebuild_match_index();
        sys.match_flag = vec![0.0; sys.store.len()];
        for &k in &sys.match_set {
            match sys.match_flag.get_mut(k as usize) {
                Some(m) => *m = 1.0,
                None => return Err(Error::Checkpoint(format!("match set row {k} out of range"))),
            }
        }
        sys.match_set.reserve(sys.store.len());
        if sys.message.len() != sys.store.words() {
            return Err(Error::Checkpoint(format!(
                "message buffer of {} words, conditions need {}",
                sys.message.len(),
                sys.store.words()
            )));
        }
        Ok(sys)
    }
}

impl Learner for ClassifierSystem {
    #[inline]
    fn step(&mut self, message: &[u64]) -> u64 {
        ClassifierSystem::step(self, message)
    }
    #[inline]
    fn reinforce(&mut self, reward: f64) {
        ClassifierSystem::reinforce(self, reward)
    }
    #[inline]
    fn end_cycle(&mut self) {
        ClassifierSystem::end_cycle(self)
    }
    fn end_problem(&mut self) {
        ClassifierSystem::end_problem(self)
    }
    fn set_learning(&mut self, on: bool) {
        ClassifierSystem::set_learning(self, on)
    }
    fn learning(&self) -> bool {
        ClassifierSystem::learning(self)
    }
    fn counters(&self) -> Counters {
        *ClassifierSystem::counters(self)
    }
}

impl ClassifierLearner for ClassifierSystem {
    type Row = StrengthRule;
    fn new(config: LcsConfig, seed: u64) -> Result<Self, Error> {
        ClassifierSystem::new(config, seed)
    }
    fn from_rules(config: LcsConfig, rules: &[&str], seed: u64) -> Result<Self, Error> {
        ClassifierSystem::from_rules(config, rules, seed)
    }
    fn config(&self) -> &LcsConfig {
        ClassifierSystem::config(self)
    }
    fn len(&self) -> usize {
        self.store.len()
    }
    fn rules(&self) -> Vec<StrengthRule> {
        let st = &self.store;
        (0..st.len())
            .map(|i| StrengthRule {
                index: i,
                rule: st.rule_string(i),
                strength: st.strengths()[i],
                specificity: st.specificities()[i],
                n_match: st.n_match()[i],
                n_win: st.n_win()[i],
                n_rew: st.n_rew()[i],
                n_pun: st.n_pun()[i],
            })
            .collect()
    }
    /// The auction's winner (the old winner on the fallback path).
    fn acted_rule(&self) -> Option<ActedRule> {
        let (st, w) = (&self.store, self.winner);
        if st.words() != 1 || w >= st.len() {
            return None;
        }
        Some(ActedRule {
            index: w as u32,
            care: st.care(w)[0],
            value: st.value(w)[0],
            action: st.action(w),
        })
    }
    fn to_bytes(&self) -> Vec<u8> {
        ClassifierSystem::to_bytes(self)
    }
    fn from_bytes(bytes: &[u8]) -> Result<Self, Error> {
        ClassifierSystem::from_bytes(bytes)
    }
}
