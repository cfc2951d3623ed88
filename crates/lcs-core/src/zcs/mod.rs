//! ZCS (Wilson 1994) as a stub: a learner of the list (`learner_list.rs`) that delegates every
//! call to the strength-based [`ClassifierSystem`] built from the same config, so a ZCS slot
//! runs exactly what a `strength` slot runs (docs/DECISIONS.md R8). It shows what adding a
//! learner takes: this folder and one line in the list. ZCS's own cycle (the implicit bucket
//! brigade over action sets, its GA) would replace the delegation here.

pub mod config;

use serde::{Deserialize, Serialize};

pub use config::ZcsConfig;

use crate::config::{Algorithm, LcsConfig};
use crate::error::Error;
use crate::learner::{ActedRule, ClassifierLearner, Counters, Learner};
use crate::system::{ClassifierSystem, StrengthRule};

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Zcs {
    /// The config as given (`algorithm.kind = "zcs"`); the inner system holds it with
    /// `kind = "strength"`.
    #[serde(with = "crate::config::as_json")]
    config: LcsConfig,
    inner: ClassifierSystem,
}

impl Zcs {
    /// The strength-based system this stub delegates to.
    pub fn inner(&self) -> &ClassifierSystem {
        &self.inner
    }

    /// See [`Zcs::inner`] (a forced GA call from Python, `run_ga`).
    pub fn inner_mut(&mut self) -> &mut ClassifierSystem {
        &mut self.inner
    }

    /// `config` with the algorithm the inner system is built with; refuses any other
    /// algorithm than ZCS.
    fn strength_config(config: &LcsConfig) -> Result<LcsConfig, Error> {
        if !matches!(config.algorithm, Algorithm::Zcs(_)) {
            return Err(Error::config(
                "algorithm.kind",
                format!("\"{}\"", config.algorithm.kind()),
                "\"zcs\" for a Zcs",
            ));
        }
        Ok(LcsConfig {
            algorithm: Algorithm::Strength {},
            ..config.clone()
        })
    }
}

impl ClassifierLearner for Zcs {
    type Row = StrengthRule;
    fn new(config: LcsConfig, seed: u64) -> Result<Self, Error> {
        let inner = ClassifierSystem::new(Self::strength_config(&config)?, seed)?;
        Ok(Zcs { config, inner })
    }
    fn from_rules(config: LcsConfig, rules: &[&str], seed: u64) -> Result<Self, Error> {
        let inner = ClassifierSystem::from_rules(Self::strength_config(&config)?, rules, seed)?;
        Ok(Zcs { config, inner })
    }
    fn config(&self) -> &LcsConfig {
        &self.config
    }
    fn len(&self) -> usize {
        ClassifierLearner::len(&self.inner)
    }
    fn rules(&self) -> Vec<StrengthRule> {
        ClassifierLearner::rules(&self.inner)
    }
    fn acted_rule(&self) -> Option<ActedRule> {
        ClassifierLearner::acted_rule(&self.inner)
    }
    /// The config (JSON, a postcard string), then the inner system's own bytes.
    fn to_bytes(&self) -> Vec<u8> {
        let mut out = postcard::to_stdvec(&self.config.to_json()).expect("a string serializes");
        out.extend_from_slice(&self.inner.to_bytes());
        out
    }
    fn from_bytes(bytes: &[u8]) -> Result<Self, Error> {
        let (json, rest): (String, &[u8]) =
            postcard::take_from_bytes(bytes).map_err(|e| Error::Checkpoint(e.to_string()))?;
        let config: LcsConfig =
            serde_json::from_str(&json).map_err(|e| Error::Checkpoint(e.to_string()))?;
        let inner = ClassifierSystem::from_bytes(rest)?;
        if inner.config() != &Self::strength_config(&config)? {
            return Err(Error::Checkpoint(
                "ZCS state: the inner system's config differs from the ZCS config".into(),
            ));
        }
        Ok(Zcs { config, inner })
    }
}

impl Learner for Zcs {
    #[inline]
    fn step(&mut self, message: &[u64]) -> u64 {
        Learner::step(&mut self.inner, message)
    }
    #[inline]
    fn reinforce(&mut self, reward: f64) {
        Learner::reinforce(&mut self.inner, reward)
    }
    #[inline]
    fn end_cycle(&mut self) {
        Learner::end_cycle(&mut self.inner)
    }
    fn end_problem(&mut self) {
        Learner::end_problem(&mut self.inner)
    }
    fn truncate_problem(&mut self) {
        Learner::truncate_problem(&mut self.inner)
    }
    fn set_learning(&mut self, on: bool) {
        Learner::set_learning(&mut self.inner, on)
    }
    fn learning(&self) -> bool {
        Learner::learning(&self.inner)
    }
    fn set_explore(&mut self, explore: bool) {
        Learner::set_explore(&mut self.inner, explore)
    }
    fn counters(&self) -> Counters {
        Learner::counters(&self.inner)
    }
}
