//! `ClassifierSystem`: the major cycle of Goldberg's SCS in its exact order (SPEC B9, B10):
//! match → (no match: no-match path) → auction → taxcollector → clearinghouse → effector;
//! then, after the environment, reinforcement; then GA trigger and advance.

use rand::RngExt;
use serde::{Deserialize, Serialize};

use crate::condition::{self, Rule, words_for};
use crate::config::LcsConfig;
use crate::covering::Covering;
use crate::error::Error;
use crate::ga::{GaScratch, GaStats};
use crate::ledger::Ledger;
use crate::rng::{self, Rng};
use crate::store::{ClassifierStore, NewClassifier, Origin};

/// What happened in the current cycle.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct StepRecord {
    /// Index of the classifier that acted.
    pub winner: usize,
    /// Its bid B_w (paid when learning).
    pub bid: f64,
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
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Counters {
    /// Major cycles completed (`end_cycle` calls).
    pub cycles: u64,
    /// Cycles completed with learning on (the GA period counts these).
    pub learning_cycles: u64,
    pub ga_calls: u64,
    pub cover_events: u64,
    pub fallback_events: u64,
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
    // Scratch (rebuilt on demand after deserialization).
    #[serde(skip)]
    match_set: Vec<u32>,
    #[serde(skip)]
    matched: Vec<bool>,
    #[serde(skip)]
    ga_scratch: GaScratch,
}

impl ClassifierSystem {
    /// Population of `config.initial_rules` followed by random classifiers up to
    /// `config.population` (each position # with P#_init, else 0/1 equiprobable; random action;
    /// strength S0).
    pub fn new(config: LcsConfig, seed: u64) -> Result<Self, Error> {
        config.validate()?;
        let mut rng = rng::seeded(seed);
        let (len, alen) = (config.condition_len, config.action_len);
        let mut store = ClassifierStore::new(len, alen, config.population);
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
        Ok(ClassifierSystem {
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
            matched: vec![false; n],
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
        if self.matched.len() != n {
            self.matched.clear();
            self.matched.resize(n, false);
        }
        for &k in &self.match_set {
            self.matched[k as usize] = false;
        }
        self.store.match_into(message, &mut self.match_set);
        let t = self.counters.cycles;
        for &k in &self.match_set {
            let k = k as usize;
            self.matched[k] = true;
            self.store.n_match[k] += 1;
            self.store.last_match_t[k] = t;
        }

        // 1. auction (B9); bid noise only when learning.
        let outcome = self.config.auction.run(
            &mut self.store,
            &self.match_set,
            &mut self.rng,
            self.learning,
        );
        let (winner, fallback) = match outcome {
            Some(o) => (o.winner, false),
            None => match self.config.covering {
                // SCS: "if no match, oldwinner wins again" with its stored bid.
                Covering::None => (self.old_winner, true),
            },
        };
        if fallback {
            self.counters.fallback_events += 1;
        } else {
            self.store.n_win[winner] += 1;
        }
        self.winner = winner;
        let bid = self.store.bid[winner];

        if self.learning {
            let s_min = self.config.strength_min;
            // 2. taxcollector, 3. clearinghouse (B10).
            self.config.tax.collect(
                &mut self.store.strength,
                &self.matched,
                &self.match_set,
                s_min,
                &mut self.ledger,
            );
            self.config.payment.clear(
                &mut self.store.strength,
                winner,
                self.old_winner,
                bid,
                s_min,
                &mut self.ledger,
            );
        }

        self.last = StepRecord {
            winner,
            bid,
            effective_bid: self.store.ebid[winner],
            winner_strength: self.store.strength[winner],
            match_set_size: self.match_set.len(),
            covered: false,
            fallback,
        };
        // 4. effector.
        self.store.action[winner]
    }

    /// Environmental reinforcement of this cycle's winner (SCS `reinforcement`: S_w += reward;
    /// a punishment is a negative reward). Wins rewarded (> 0) / punished (< 0) are counted
    /// even when frozen; strength changes only when learning.
    pub fn reinforce(&mut self, reward: f64) {
        let w = self.winner;
        if reward > 0.0 {
            self.store.n_rew[w] += 1;
        } else if reward < 0.0 {
            self.store.n_pun[w] += 1;
        }
        if self.learning {
            self.store.strength[w] += reward;
            self.ledger.rewards += reward;
            self.ledger
                .floor(&mut self.store.strength[w], self.config.strength_min);
        }
        self.last.winner_strength = self.store.strength[w];
    }

    /// End of the major cycle: the GA trigger (when learning), then `advance`
    /// (oldwinner := winner).
    pub fn end_cycle(&mut self) {
        self.counters.cycles += 1;
        if self.learning {
            self.counters.learning_cycles += 1;
            if self.config.ga.trigger.fires(self.counters.learning_cycles) {
                self.run_ga();
            }
        }
        self.old_winner = self.winner;
    }

    /// Force one GA call now.
    pub fn run_ga(&mut self) {
        self.last_ga = self.config.ga.run(
            &mut self.store,
            &mut self.rng,
            self.counters.cycles,
            &mut self.ledger,
            &mut self.ga_scratch,
        );
        self.counters.ga_calls += 1;
    }

    /// Learning off = frozen (SPEC B9): no bid noise (deterministic argmax, ties to the lowest
    /// index), no taxes, payments, rewards or GA.
    pub fn set_learning(&mut self, on: bool) {
        self.learning = on;
    }

    pub fn learning(&self) -> bool {
        self.learning
    }

    /// Single-step batch (e.g. the multiplexer, driven from Python): per message one step, the
    /// reinforcement `reward` if the action equals `rewarded_action[i]` else `punishment`, and
    /// `end_cycle`. Returns whether each action was correct.
    /// Panics unless `condition_len <= 64` and both slices have the same length.
    pub fn run_single_step(
        &mut self,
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
        assert_eq!(
            self.store.words(),
            1,
            "run_single_step needs condition_len <= 64"
        );
        messages
            .iter()
            .zip(rewarded_action)
            .map(|(&m, &target)| {
                let correct = self.step(&[m]) == target;
                self.reinforce(if correct { reward } else { punishment });
                self.end_cycle();
                correct
            })
            .collect()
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
    pub fn old_winner(&self) -> usize {
        self.old_winner
    }

    /// Whole state (config, population, RNG, counters) as postcard bytes (a checkpoint body).
    pub fn to_bytes(&self) -> Vec<u8> {
        postcard::to_stdvec(self).expect("ClassifierSystem serializes")
    }

    pub fn from_bytes(bytes: &[u8]) -> Result<Self, Error> {
        let mut sys: ClassifierSystem =
            postcard::from_bytes(bytes).map_err(|e| Error::Checkpoint(e.to_string()))?;
        sys.config.validate()?;
        sys.matched = vec![false; sys.store.len()];
        sys.match_set.reserve(sys.store.len());
        Ok(sys)
    }
}
