//! `Lcs`: the classifier system an [`LcsConfig`] describes, built by its `algorithm` — the
//! strength-based [`ClassifierSystem`] or [`Xcs`] — behind one type that implements
//! [`Learner`], lists its rules and checkpoints itself. A task or a robot slot holds an `Lcs`
//! and never needs to know which algorithm runs.

use serde::{Deserialize, Serialize};

use crate::config::{Algorithm, LcsConfig};
use crate::error::Error;
use crate::learner::Learner;
use crate::system::{ClassifierSystem, Counters};
use crate::xcs::{Xcs, XcsRule};

/// Both variants are a few kB of inline buffers and headers; boxing would only add a pointer
/// chase per call.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Serialize, Deserialize)]
pub enum Lcs {
    Strength(ClassifierSystem),
    Xcs(Xcs),
}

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

/// The classifier that acted in the last step (see [`Lcs::acted_rule`]), by value: a recorder
/// can keep it per iteration in pre-sized columns without formatting text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ActedRule {
    /// Row in the population at that step.
    pub index: u32,
    /// First word of the condition's care and value masks (a condition of up to 64 bits).
    pub care: u64,
    pub value: u64,
    pub action: u64,
}

/// The rules listing of either algorithm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Rules {
    Strength(Vec<StrengthRule>),
    Xcs(Vec<XcsRule>),
}

impl Rules {
    pub fn len(&self) -> usize {
        match self {
            Rules::Strength(r) => r.len(),
            Rules::Xcs(r) => r.len(),
        }
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// First byte of [`Lcs::to_bytes`]: which algorithm the rest encodes.
const TAG_STRENGTH: u8 = 0;
const TAG_XCS: u8 = 1;

impl Lcs {
    /// The system `config.algorithm` names (random initial population for the strength-based
    /// cycle, `initial_rules` and covering for XCS).
    pub fn new(config: LcsConfig, seed: u64) -> Result<Self, Error> {
        match config.algorithm {
            Algorithm::Strength {} => ClassifierSystem::new(config, seed).map(Lcs::Strength),
            Algorithm::Xcs(_) => Xcs::new(config, seed).map(Lcs::Xcs),
        }
    }

    /// A population of exactly `rules` (`cond:action [strength]`; XCS reads the number as the
    /// initial prediction).
    pub fn from_rules(config: LcsConfig, rules: &[&str], seed: u64) -> Result<Self, Error> {
        match config.algorithm {
            Algorithm::Strength {} => {
                ClassifierSystem::from_rules(config, rules, seed).map(Lcs::Strength)
            }
            Algorithm::Xcs(_) => Xcs::from_rules(config, rules, seed).map(Lcs::Xcs),
        }
    }

    pub fn config(&self) -> &LcsConfig {
        match self {
            Lcs::Strength(s) => s.config(),
            Lcs::Xcs(x) => x.config(),
        }
    }

    /// The strength-based system, if that is what runs.
    pub fn as_strength(&self) -> Option<&ClassifierSystem> {
        match self {
            Lcs::Strength(s) => Some(s),
            Lcs::Xcs(_) => None,
        }
    }

    pub fn as_xcs(&self) -> Option<&Xcs> {
        match self {
            Lcs::Xcs(x) => Some(x),
            Lcs::Strength(_) => None,
        }
    }

    /// Number of (macro-)classifiers.
    pub fn len(&self) -> usize {
        match self {
            Lcs::Strength(s) => s.store().len(),
            Lcs::Xcs(x) => x.population().len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub fn rules(&self) -> Rules {
        match self {
            Lcs::Strength(s) => {
                let st = s.store();
                Rules::Strength(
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
                        .collect(),
                )
            }
            Lcs::Xcs(x) => Rules::Xcs(x.rules()),
        }
    }

    /// The classifier that acted in the last `step`: the auction's winner of the strength-based
    /// cycle (the old winner on its fallback path); in XCS the member of the action set [A]
    /// with the largest fitness, the largest weight in PA(a) = Σ p·F / Σ F (Butz & Wilson 2001,
    /// sec. 3.3); ties to the first member of [A]. `None` when [A] is empty (XCS then acts at
    /// random) or the condition is longer than 64 bits; meaningless before the first step.
    /// Read it after `step` and before `end_cycle` (XCS moves [A] away at the end of a cycle).
    pub fn acted_rule(&self) -> Option<ActedRule> {
        let (index, care, value, action) = match self {
            Lcs::Strength(s) => {
                let st = s.store();
                let w = s.winner();
                if st.words() != 1 || w >= st.len() {
                    return None;
                }
                (w, st.care(w)[0], st.value(w)[0], st.action(w))
            }
            Lcs::Xcs(x) => {
                let pop = x.population();
                if pop.words() != 1 {
                    return None;
                }
                let f = pop.fitnesses();
                let best = x.action_set().iter().map(|&k| k as usize).fold(
                    None,
                    |b: Option<usize>, k| match b {
                        Some(b) if f[b] >= f[k] => Some(b),
                        _ => Some(k),
                    },
                )?;
                (
                    best,
                    pop.care(best)[0],
                    pop.value(best)[0],
                    pop.actions()[best],
                )
            }
        };
        Some(ActedRule {
            index: index as u32,
            care,
            value,
            action,
        })
    }

    /// Single-step batch (see [`ClassifierSystem::run_single_step`] and
    /// [`Xcs::run_single_step`]).
    pub fn run_single_step(
        &mut self,
        messages: &[u64],
        rewarded_action: &[u64],
        reward: f64,
        punishment: f64,
    ) -> Vec<bool> {
        match self {
            Lcs::Strength(s) => s.run_single_step(messages, rewarded_action, reward, punishment),
            Lcs::Xcs(x) => x.run_single_step(messages, rewarded_action, reward, punishment),
        }
    }

    /// Whole state as bytes: one tag byte (0 strength, 1 XCS), then the system's own
    /// `to_bytes`.
    pub fn to_bytes(&self) -> Vec<u8> {
        let (tag, body) = match self {
            Lcs::Strength(s) => (TAG_STRENGTH, s.to_bytes()),
            Lcs::Xcs(x) => (TAG_XCS, x.to_bytes()),
        };
        let mut out = Vec::with_capacity(body.len() + 1);
        out.push(tag);
        out.extend_from_slice(&body);
        out
    }

    pub fn from_bytes(bytes: &[u8]) -> Result<Self, Error> {
        match bytes.split_first() {
            Some((&TAG_STRENGTH, body)) => ClassifierSystem::from_bytes(body).map(Lcs::Strength),
            Some((&TAG_XCS, body)) => Xcs::from_bytes(body).map(Lcs::Xcs),
            Some((tag, _)) => Err(Error::Checkpoint(format!(
                "unknown classifier-system tag {tag} (0 strength, 1 XCS)"
            ))),
            None => Err(Error::Checkpoint("empty classifier-system state".into())),
        }
    }
}

impl Learner for Lcs {
    #[inline]
    fn step(&mut self, message: &[u64]) -> u64 {
        match self {
            Lcs::Strength(s) => s.step(message),
            Lcs::Xcs(x) => x.step(message),
        }
    }
    #[inline]
    fn reinforce(&mut self, reward: f64) {
        match self {
            Lcs::Strength(s) => s.reinforce(reward),
            Lcs::Xcs(x) => x.reinforce(reward),
        }
    }
    #[inline]
    fn end_cycle(&mut self) {
        match self {
            Lcs::Strength(s) => s.end_cycle(),
            Lcs::Xcs(x) => x.end_cycle(),
        }
    }
    fn end_problem(&mut self) {
        match self {
            Lcs::Strength(s) => Learner::end_problem(s),
            Lcs::Xcs(x) => x.end_problem(),
        }
    }
    fn truncate_problem(&mut self) {
        match self {
            Lcs::Strength(s) => Learner::truncate_problem(s),
            Lcs::Xcs(x) => x.truncate_problem(),
        }
    }
    fn set_learning(&mut self, on: bool) {
        match self {
            Lcs::Strength(s) => s.set_learning(on),
            Lcs::Xcs(x) => x.set_learning(on),
        }
    }
    fn learning(&self) -> bool {
        match self {
            Lcs::Strength(s) => s.learning(),
            Lcs::Xcs(x) => x.learning(),
        }
    }
    fn set_explore(&mut self, explore: bool) {
        match self {
            Lcs::Strength(s) => Learner::set_explore(s, explore),
            Lcs::Xcs(x) => x.set_explore(explore),
        }
    }
    fn counters(&self) -> Counters {
        match self {
            Lcs::Strength(s) => *s.counters(),
            Lcs::Xcs(x) => *x.counters(),
        }
    }
}
