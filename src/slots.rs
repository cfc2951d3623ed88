//! A learner per slot of the hierarchy (L1, L2, L3, C1, C2), chosen by config separately for
//! the training phases and for the test phase C:
//!
//! | kind | what acts | learns |
//! |---|---|---|
//! | `lcs` | the slot's classifier system (`lcs.<slot>`: strength-based or XCS) | yes |
//! | `table` | a per-message action-value table, ε-greedy ([`lcs_core::TableLearner`]) | yes |
//! | `oracle` | the correct output (true flag, a move from the correct set; coordinators the appropriate behaviour) | no |
//! | `random` | a uniformly random output | no |
//!
//! In phase C a slot acts as its `test` kind: `trained` (its own learner, frozen, the
//! default), `oracle` or `random`. The table and the classifier system are the learners a user
//! compares; the oracle and the random controller bound what any learner can do, and the loss
//! breakdown swaps oracles in slot by slot to see where the test phase loses.

use lcs_core::rng::{Rng, derive_seed, seeded};
use lcs_core::{ClassifierSystem, Counters, Lcs, LcsConfig, Learner, TableConfig, TableLearner};
use rand::RngExt;
use serde::{Deserialize, Serialize};
use sim2d::Sensing;

use crate::error::Error;
use crate::hierarchy::LcsId;
use crate::task::{TaskConfig, oracle_output};

/// RNG stream of the random outputs of slot k: `RANDOM_STREAM + k` (the random baseline's
/// streams since the first release, so its runs stay bit-identical).
pub const RANDOM_STREAM: u64 = 16;
/// RNG stream of the oracle's draws of slot k: `ORACLE_STREAM + k`.
pub const ORACLE_STREAM: u64 = 24;
/// RNG stream of the table learner of slot k: `TABLE_STREAM + k`.
pub const TABLE_STREAM: u64 = 32;
/// RNG stream of the explore / exploit draws of slot k: `EXPLORE_STREAM + k`.
pub const EXPLORE_STREAM: u64 = 40;

/// What acts in a slot during training.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum LearnerKind {
    #[default]
    Lcs,
    Table,
    Oracle,
    Random,
}

/// What acts in a slot during the test phase C.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum TestKind {
    /// The slot's own (trained, frozen) learner.
    #[default]
    Trained,
    Oracle,
    Random,
}

/// One slot's learner choice (`learners.<slot>` in the experiment config).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct SlotConfig {
    pub kind: LearnerKind,
    pub test: TestKind,
    /// Probability that a learning cycle is an explore cycle (the learner's own exploration,
    /// and it learns); else an exploit cycle (greedy, no learning). 1 = every cycle explores:
    /// the strength-based system and the table always act and learn this way. XCS learns its
    /// accuracies right only from explore cycles whose actions are random (`p_explr = 1`): an
    /// over-general rule updated only where the greedy choice picks it looks accurate
    /// (docs/DECISIONS.md X7); mixing such cycles with greedy exploit ones is the field's
    /// explore/exploit regime, here per cycle, so the robot still behaves while it learns.
    pub explore_rate: f64,
    /// Probability that a trained learner's test-phase output is replaced by a uniformly
    /// random one (default 0). The table reference (`table.test_epsilon`) and the XCS slots
    /// (`frozen_p_explr`) answer 1% at random when frozen, which frees a reactive frozen robot
    /// from the absorbing states a deterministic answer makes (pushing into a wall under an
    /// unchanged message); this gives any learner the same (docs/DECISIONS.md S12).
    pub test_p_random: f64,
    /// The table learner's parameters (used when `kind = "table"`). Its default values are
    /// optimistic (an untried output is worth R+ = 1), so the frozen table chooses at random
    /// among the outputs that were never punished, as the oracle does; a table that answers
    /// each message with the one correct output it found first is a deterministic reactive
    /// policy, and those livelock at obstacles (avoid aside, chase back, blocked again:
    /// docs/DECISIONS.md T2).
    pub table: TableConfig,
}

impl Default for SlotConfig {
    fn default() -> Self {
        SlotConfig {
            kind: LearnerKind::Lcs,
            test: TestKind::Trained,
            explore_rate: 1.0,
            test_p_random: 0.0,
            table: TableConfig::default(),
        }
    }
}

/// The five slots' learner choices, keyed `l1 l2 l3 c1 c2`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct LearnerConfigs {
    pub l1: SlotConfig,
    pub l2: SlotConfig,
    pub l3: SlotConfig,
    pub c1: SlotConfig,
    pub c2: SlotConfig,
}

crate::hierarchy::slot_fields!(LearnerConfigs, SlotConfig);

impl LearnerConfigs {
    /// Every slot the same.
    pub const fn all(slot: SlotConfig) -> LearnerConfigs {
        LearnerConfigs {
            l1: slot,
            l2: slot,
            l3: slot,
            c1: slot,
            c2: slot,
        }
    }

    pub fn validate(&self) -> Result<(), Error> {
        for id in LcsId::ALL {
            let slot = self.get(id);
            for (field, rate) in [
                ("explore_rate", slot.explore_rate),
                ("test_p_random", slot.test_p_random),
            ] {
                if !(0.0..=1.0).contains(&rate) {
                    return Err(Error::config(
                        format!("learners.{id}.{field}"),
                        format!("{rate}: expected a probability in [0, 1]"),
                    ));
                }
            }
            self.get(id).table.validate().map_err(|e| match e {
                lcs_core::Error::Config { field, message } => {
                    Error::config(format!("learners.{id}.table.{field}"), message)
                }
                other => Error::config(format!("learners.{id}.table"), other.to_string()),
            })?;
        }
        Ok(())
    }
}

/// The learner that acts in a slot.
// Five per run, stepped in place: the size difference of the variants costs nothing, a box
// would cost an indirection per decision.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, Serialize, Deserialize)]
pub enum SlotLearner {
    /// A classifier system: strength-based or XCS (`lcs.<slot>.algorithm`).
    Lcs(Lcs),
    Table(TableLearner),
    Oracle,
    Random,
}

impl SlotLearner {
    fn as_learner(&mut self) -> Option<&mut dyn Learner> {
        match self {
            SlotLearner::Lcs(l) => Some(l),
            SlotLearner::Table(t) => Some(t),
            SlotLearner::Oracle | SlotLearner::Random => None,
        }
    }
}

/// What acts in one slot, and its own random streams.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Slot {
    id: LcsId,
    learner: SlotLearner,
    test: TestKind,
    /// The test phase is on: act as `test`.
    testing: bool,
    /// Outputs of the random kind.
    random: Rng,
    /// Draws of the oracle kind.
    oracle: Rng,
    /// Explore / exploit draws (`explore_rate` < 1).
    explorer: Rng,
    explore_rate: f64,
    /// `SlotConfig::test_p_random`; not in checkpoints, so that a format-2 file (the robot's
    /// state before this option) still decodes: set again from the run's config on load.
    #[serde(skip)]
    test_p_random: f64,
    /// Output mask (all 1s over the slot's action bits).
    output_bits: u8,
}

impl Slot {
    /// The slot `id` of a run with seed `seed`: its learner from `slot`, its classifier system
    /// (if any) from `lcs` with the task's message and output widths, seeded `derive_seed(seed,
    /// k)` as the thesis's five LCSs always were.
    pub fn new(
        id: LcsId,
        slot: &SlotConfig,
        lcs: &LcsConfig,
        task: &TaskConfig,
        seed: u64,
    ) -> Result<Slot, Error> {
        let k = id.index() as u64;
        let (len, alen) = (task.message_len(id), TaskConfig::action_len(id));
        let learner = match slot.kind {
            LearnerKind::Lcs => SlotLearner::Lcs(
                Lcs::new(lcs.clone(), derive_seed(seed, k))
                    .map_err(|e| Error::config(format!("lcs.{id}"), e.to_string()))?,
            ),
            LearnerKind::Table => SlotLearner::Table(
                TableLearner::new(slot.table, len, alen, derive_seed(seed, TABLE_STREAM + k))
                    .map_err(|e| Error::config(format!("learners.{id}.table"), e.to_string()))?,
            ),
            LearnerKind::Oracle => SlotLearner::Oracle,
            LearnerKind::Random => SlotLearner::Random,
        };
        Ok(Slot {
            id,
            learner,
            test: slot.test,
            testing: false,
            random: seeded(derive_seed(seed, RANDOM_STREAM + k)),
            oracle: seeded(derive_seed(seed, ORACLE_STREAM + k)),
            explorer: seeded(derive_seed(seed, EXPLORE_STREAM + k)),
            explore_rate: slot.explore_rate,
            test_p_random: slot.test_p_random,
            output_bits: ((1u16 << alen) - 1) as u8,
        })
    }

    pub fn learner(&self) -> &SlotLearner {
        &self.learner
    }

    /// The slot's classifier system, if its learner is one.
    pub fn lcs(&self) -> Option<&Lcs> {
        match &self.learner {
            SlotLearner::Lcs(l) => Some(l),
            _ => None,
        }
    }

    /// Replace the slot's XCS (a compacted population, `Experiment::compacted`); the caller
    /// has checked that the learner is one.
    pub(crate) fn set_xcs(&mut self, x: lcs_core::Xcs) {
        debug_assert!(matches!(self.learner, SlotLearner::Lcs(Lcs::Xcs(_))));
        self.learner = SlotLearner::Lcs(Lcs::Xcs(x));
    }

    /// The slot's strength-based classifier system, if that is its learner.
    pub fn strength_system(&self) -> Option<&ClassifierSystem> {
        self.lcs().and_then(Lcs::as_strength)
    }

    /// The slot's table, if its learner is one.
    pub fn table(&self) -> Option<&TableLearner> {
        match &self.learner {
            SlotLearner::Table(t) => Some(t),
            _ => None,
        }
    }

    /// Learning on or off (frozen) for the slot's learner.
    pub fn set_learning(&mut self, on: bool) {
        if let Some(l) = self.learner.as_learner() {
            l.set_learning(on);
        }
    }

    /// Enter (true) or leave the test phase: the slot acts as its test kind.
    pub fn set_testing(&mut self, on: bool) {
        self.testing = on;
    }

    /// Override the test kind (the loss breakdown swaps oracles in).
    pub fn set_test_kind(&mut self, test: TestKind) {
        self.test = test;
    }

    /// Set [`SlotConfig::test_p_random`] (a loaded checkpoint does not hold it).
    pub fn set_test_p_random(&mut self, p: f64) {
        self.test_p_random = p;
    }

    pub fn test_kind(&self) -> TestKind {
        self.test
    }

    /// One decision on `message` (pre-move state `s`).
    #[inline]
    pub fn act(&mut self, s: &Sensing, message: u64) -> u8 {
        let kind = if self.testing {
            self.test
        } else {
            TestKind::Trained
        };
        if self.explore_rate < 1.0
            && let Some(l) = self.learner.as_learner()
            && l.learning()
        {
            l.set_explore(self.explorer.random_bool(self.explore_rate));
        }
        let trained = match (kind, &mut self.learner) {
            (TestKind::Trained, SlotLearner::Lcs(l)) => l.step(&[message]) as u8,
            (TestKind::Trained, SlotLearner::Table(t)) => t.step(&[message]) as u8,
            (TestKind::Oracle, _) | (TestKind::Trained, SlotLearner::Oracle) => {
                oracle_output(self.id, s, &mut self.oracle)
            }
            (TestKind::Random, _) | (TestKind::Trained, SlotLearner::Random) => {
                self.random.random::<u8>() & self.output_bits
            }
        };
        // The learner stepped as usual (its state and streams are unchanged); only the
        // output acted on is replaced.
        if self.test_p_random > 0.0
            && kind == TestKind::Trained
            && matches!(self.learner, SlotLearner::Lcs(_) | SlotLearner::Table(_))
            && self.testing
            && self.random.random_bool(self.test_p_random)
        {
            return self.random.random::<u8>() & self.output_bits;
        }
        trained
    }

    /// The reward of this cycle's output, for the learners that learn from one.
    #[inline]
    pub fn reinforce(&mut self, reward: f64) {
        if !self.acting_learner() {
            return;
        }
        if let Some(l) = self.learner.as_learner() {
            l.reinforce(reward);
        }
    }

    /// End of the slot's cycle.
    #[inline]
    pub fn end_cycle(&mut self) {
        if !self.acting_learner() {
            return;
        }
        if let Some(l) = self.learner.as_learner() {
            l.end_cycle();
        }
    }

    /// Does the slot's own learner act now (not swapped out for the test)?
    #[inline]
    fn acting_learner(&self) -> bool {
        !self.testing || self.test == TestKind::Trained
    }

    /// The classifier that made this cycle's decision, when the slot's own classifier system
    /// acted (not a table, oracle or random output, nor a test-phase stand-in); read between
    /// `act` and `end_cycle`.
    #[inline]
    pub fn acted_rule(&self) -> Option<lcs_core::lcs::ActedRule> {
        match &self.learner {
            SlotLearner::Lcs(l) if self.acting_learner() => l.acted_rule(),
            _ => None,
        }
    }

    /// Does the slot learn from rewards at all (a classifier system or a table)?
    pub fn learns(&self) -> bool {
        matches!(self.learner, SlotLearner::Lcs(_) | SlotLearner::Table(_))
    }

    /// The learner's counters (zero for the oracle and the random kind).
    pub fn counters(&self) -> Counters {
        match &self.learner {
            SlotLearner::Lcs(l) => l.counters(),
            SlotLearner::Table(t) => t.counters(),
            SlotLearner::Oracle | SlotLearner::Random => Counters::default(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::ExperimentConfig;

    /// `test_p_random` replaces that share of a trained slot's frozen outputs by uniform
    /// draws, in the test phase only, and a bad value names its field.
    #[test]
    fn test_p_random_replaces_frozen_outputs_in_the_test_phase_only() {
        let cfg = ExperimentConfig::strength();
        let s = sim2d::World::new(cfg.world.clone(), 1).unwrap().sense();
        let outputs = |p: f64, testing: bool| {
            let slot_cfg = SlotConfig {
                test_p_random: p,
                ..cfg.learners.c1
            };
            let mut slot = Slot::new(LcsId::C1, &slot_cfg, &cfg.lcs.c1, &cfg.task, 7).unwrap();
            slot.set_learning(false);
            slot.set_testing(testing);
            (0..2_000).map(|_| slot.act(&s, 0b10)).collect::<Vec<u8>>()
        };
        let ones = |v: &[u8]| v.iter().filter(|&&o| o == 1).count();
        let random = outputs(1.0, true);
        assert!((900..1_100).contains(&ones(&random)), "{}", ones(&random));
        assert_ne!(random, outputs(0.0, true));
        // Outside the test phase the option does nothing.
        assert_eq!(outputs(1.0, false), outputs(0.0, false));

        let mut bad = cfg.learners;
        bad.l2.test_p_random = 1.5;
        let msg = bad.validate().unwrap_err().to_string();
        assert!(msg.contains("learners.l2.test_p_random"), "{msg}");
    }
}
