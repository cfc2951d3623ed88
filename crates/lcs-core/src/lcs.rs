//! `Lcs`: the classifier system an [`LcsConfig`] describes, built by its `algorithm` — one of
//! the learners of the list (`learner_list.rs`: the strength-based [`ClassifierSystem`],
//! [`Xcs`], ...) — behind one type that implements [`Learner`], lists its rules and
//! checkpoints itself. A task or a robot slot holds an `Lcs` and never needs to know which
//! algorithm runs. Every match arm here is generated from the list and delegates to the
//! learner's [`ClassifierLearner`] impl.

use serde::{Deserialize, Serialize};

use crate::config::{Algorithm, LcsConfig};
use crate::error::Error;
pub use crate::learner::ActedRule;
use crate::learner::{ClassifierLearner, Counters, Learner};
use crate::system::ClassifierSystem;
pub use crate::system::StrengthRule;
use crate::xcs::{Xcs, XcsRule};

/// The rules listing of any learner: the rows of the strength-based system or of XCS (a
/// learner of the list fills the variant its line names).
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

/// `Lcs` and its delegating arms, from the one list.
macro_rules! lcs {
    ($($kind:literal $variant:ident $config:tt => $learner:ty, rows $rows:ident, tag $tag:literal,
       strength_sections $strength:literal;)*) => {
        /// One variant per learner of the list. The variants are a few kB of inline buffers
        /// and headers; boxing would only add a pointer chase per call. Not exhaustive: a
        /// learner added to the list is not a breaking change for code that matches on it.
        #[allow(clippy::large_enum_variant)]
        #[derive(Debug, Clone, Serialize, Deserialize)]
        #[non_exhaustive]
        pub enum Lcs {
            $($variant($learner),)*
        }

        /// Tags of [`Lcs::to_bytes`], for the error on an unknown one.
        const TAGS: &str = concat!($($tag, " ", $kind, "; ",)*);

        impl Lcs {
            /// The system `config.algorithm` names (random initial population for the
            /// strength-based cycle, `initial_rules` and covering for XCS).
            pub fn new(config: LcsConfig, seed: u64) -> Result<Self, Error> {
                match config.algorithm {
                    $(Algorithm::$variant { .. } =>
                        <$learner as ClassifierLearner>::new(config, seed).map(Lcs::$variant),)*
                }
            }

            /// A population of exactly `rules` (`cond:action [strength]`; XCS reads the number
            /// as the initial prediction).
            pub fn from_rules(config: LcsConfig, rules: &[&str], seed: u64) -> Result<Self, Error> {
                match config.algorithm {
                    $(Algorithm::$variant { .. } =>
                        <$learner as ClassifierLearner>::from_rules(config, rules, seed)
                            .map(Lcs::$variant),)*
                }
            }

            /// The learner's `kind` (`"strength"`, `"xcs"`, ...).
            pub fn kind(&self) -> &'static str {
                match self {
                    $(Lcs::$variant(_) => $kind,)*
                }
            }

            pub fn config(&self) -> &LcsConfig {
                match self {
                    $(Lcs::$variant(l) => ClassifierLearner::config(l),)*
                }
            }

            /// Number of (macro-)classifiers.
            pub fn len(&self) -> usize {
                match self {
                    $(Lcs::$variant(l) => ClassifierLearner::len(l),)*
                }
            }

            pub fn rules(&self) -> Rules {
                match self {
                    $(Lcs::$variant(l) => Rules::$rows(ClassifierLearner::rules(l)),)*
                }
            }

            /// The classifier that acted in the last `step`: the auction's winner of the
            /// strength-based cycle (the old winner on its fallback path); in XCS the member
            /// of the action set [A] with the largest fitness, the largest weight in PA(a) =
            /// Σ p·F / Σ F (Butz & Wilson 2001, sec. 3.3); ties to the first member of [A].
            /// `None` when [A] is empty (XCS then acts at random) or the condition is longer
            /// than 64 bits; meaningless before the first step. Read it after `step` and
            /// before `end_cycle` (XCS moves [A] away at the end of a cycle).
            pub fn acted_rule(&self) -> Option<ActedRule> {
                match self {
                    $(Lcs::$variant(l) => ClassifierLearner::acted_rule(l),)*
                }
            }

            /// Single-step batch (see [`crate::learner::run_single_step`]).
            pub fn run_single_step(
                &mut self,
                messages: &[u64],
                rewarded_action: &[u64],
                reward: f64,
                punishment: f64,
            ) -> Vec<bool> {
                match self {
                    $(Lcs::$variant(l) => ClassifierLearner::run_single_step(
                        l, messages, rewarded_action, reward, punishment),)*
                }
            }

            /// Whole state as bytes: one tag byte (the list's: 0 strength, 1 XCS, ...), then
            /// the learner's own `to_bytes`.
            pub fn to_bytes(&self) -> Vec<u8> {
                let (tag, body) = match self {
                    $(Lcs::$variant(l) => ($tag, ClassifierLearner::to_bytes(l)),)*
                };
                let mut out = Vec::with_capacity(body.len() + 1);
                out.push(tag);
                out.extend_from_slice(&body);
                out
            }

            pub fn from_bytes(bytes: &[u8]) -> Result<Self, Error> {
                match bytes.split_first() {
                    $(Some((&$tag, body)) =>
                        <$learner as ClassifierLearner>::from_bytes(body).map(Lcs::$variant),)*
                    Some((tag, _)) => Err(Error::Checkpoint(format!(
                        "unknown classifier-system tag {tag} (known: {TAGS})"
                    ))),
                    None => Err(Error::Checkpoint("empty classifier-system state".into())),
                }
            }
        }

        impl Learner for Lcs {
            #[inline]
            fn step(&mut self, message: &[u64]) -> u64 {
                match self {
                    $(Lcs::$variant(l) => Learner::step(l, message),)*
                }
            }
            #[inline]
            fn reinforce(&mut self, reward: f64) {
                match self {
                    $(Lcs::$variant(l) => Learner::reinforce(l, reward),)*
                }
            }
            #[inline]
            fn end_cycle(&mut self) {
                match self {
                    $(Lcs::$variant(l) => Learner::end_cycle(l),)*
                }
            }
            fn end_problem(&mut self) {
                match self {
                    $(Lcs::$variant(l) => Learner::end_problem(l),)*
                }
            }
            fn truncate_problem(&mut self) {
                match self {
                    $(Lcs::$variant(l) => Learner::truncate_problem(l),)*
                }
            }
            fn set_learning(&mut self, on: bool) {
                match self {
                    $(Lcs::$variant(l) => Learner::set_learning(l, on),)*
                }
            }
            fn learning(&self) -> bool {
                match self {
                    $(Lcs::$variant(l) => Learner::learning(l),)*
                }
            }
            fn set_explore(&mut self, explore: bool) {
                match self {
                    $(Lcs::$variant(l) => Learner::set_explore(l, explore),)*
                }
            }
            fn counters(&self) -> Counters {
                match self {
                    $(Lcs::$variant(l) => Learner::counters(l),)*
                }
            }
        }
    };
}
learners!(lcs);

impl Lcs {
    /// The strength-based system, if that is what runs: `strength` itself, or the one a
    /// learner delegates to (the ZCS stub, docs/DECISIONS.md R8). The one place that says which
    /// learners are strength-based, so the rule views and the bindings' strength-only methods
    /// (`run_ga`, `total_strength`, `last`) ask it instead of matching on `Strength`.
    pub fn as_strength(&self) -> Option<&ClassifierSystem> {
        match self {
            Lcs::Strength(s) => Some(s),
            Lcs::Zcs(z) => Some(z.inner()),
            _ => None,
        }
    }

    /// See [`Lcs::as_strength`].
    pub fn as_strength_mut(&mut self) -> Option<&mut ClassifierSystem> {
        match self {
            Lcs::Strength(s) => Some(s),
            Lcs::Zcs(z) => Some(z.inner_mut()),
            _ => None,
        }
    }

    pub fn as_xcs(&self) -> Option<&Xcs> {
        match self {
            Lcs::Xcs(x) => Some(x),
            _ => None,
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}
