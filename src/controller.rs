//! The five-LCS controller (SPEC B0, B4-B6): the classifier systems (or the random baseline),
//! one performance step per running LCS, suppression routing, and the per-LCS reinforcement
//! programs.

use lcs_core::rng::{Rng, derive_seed, seeded};
use lcs_core::{ClassifierSystem, Counters};
use rand::RngExt;
use serde::{Deserialize, Serialize};
use sim2d::{BasicLcs, Sensing};

use crate::config::{ControllerKind, ExperimentConfig, RewardConfig, RewardKind};
use crate::error::Error;
use crate::hierarchy::{LcsId, LcsSet};

/// RNG stream of the world (the LCSs use streams 0..5 = [`LcsId::index`]).
pub const WORLD_STREAM: u64 = 5;
/// RNG stream of the schedule's own draws (A2 trial kinds).
pub const SCHEDULE_STREAM: u64 = 6;
/// First RNG stream of the random baseline's outputs (one per LCS).
pub const RANDOM_STREAM: u64 = 16;

/// The outputs of one iteration: `out[k]` is the action of `LcsId::ALL[k]` (0 when it did not
/// run): 4 bits (flag << 3 | direction) for L1-L3, 1 bit for C1, C2.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Outputs {
    pub out: [u8; 5],
}

impl Outputs {
    #[inline]
    pub fn get(&self, id: LcsId) -> u8 {
        self.out[id.index()]
    }
}

/// One row of a rule listing.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RuleRow {
    /// Position in the population.
    pub index: usize,
    /// `condition:action`, e.g. `01#1:0110`.
    pub rule: String,
    pub strength: f64,
    /// Non-# positions.
    pub specificity: u32,
    pub n_match: u64,
    pub n_win: u64,
    pub n_rew: u64,
    pub n_pun: u64,
}

/// The five classifier systems and how their outputs are produced.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Controller {
    /// The five LCSs in [`LcsId::ALL`] order (also built for the random baseline, for
    /// inspection; it never steps them).
    lcs: Vec<ClassifierSystem>,
    /// Random baseline: one output stream per LCS; `None` for the DLCS.
    random: Option<Vec<Rng>>,
    reward: RewardConfig,
    l1_flag_required: bool,
}

impl Controller {
    /// Build the five LCSs, each from its own seed stream `derive_seed(seed, k)`.
    pub fn new(config: &ExperimentConfig, seed: u64) -> Result<Controller, Error> {
        let lcs = LcsId::ALL
            .into_iter()
            .map(|id| {
                ClassifierSystem::new(
                    config.lcs.get(id).clone(),
                    derive_seed(seed, id.index() as u64),
                )
                .map_err(|e| Error::config(format!("lcs.{id}"), e.to_string()))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let random = (config.controller == ControllerKind::Random).then(|| {
            LcsId::ALL
                .into_iter()
                .map(|id| seeded(derive_seed(seed, RANDOM_STREAM + id.index() as u64)))
                .collect()
        });
        Ok(Controller {
            lcs,
            random,
            reward: config.reward,
            l1_flag_required: config.l1_flag_required,
        })
    }

    pub fn lcs(&self, id: LcsId) -> &ClassifierSystem {
        &self.lcs[id.index()]
    }

    pub fn is_random(&self) -> bool {
        self.random.is_some()
    }

    /// Switch learning on for the LCSs in `learning`, off (frozen) for the others.
    pub fn set_learning(&mut self, learning: LcsSet) {
        for id in LcsId::ALL {
            self.lcs[id.index()].set_learning(learning.contains(id));
        }
    }

    /// One performance step of LCS `id` on `message`; returns its action.
    #[inline]
    pub fn step(&mut self, id: LcsId, message: u8) -> u8 {
        let k = id.index();
        match &mut self.random {
            None => self.lcs[k].step(&[message as u64]) as u8,
            Some(rngs) => {
                let bits = if id.is_coordinator() { 0b1 } else { 0b1111 };
                rngs[k].random::<u8>() & bits
            }
        }
    }

    /// The reinforcement program of `id` (SPEC B6): reward its winner for `output` judged on the
    /// pre-move state `s`. A no-op for the random baseline and for frozen LCSs (lcs-core).
    #[inline]
    pub fn reinforce(&mut self, id: LcsId, s: &Sensing, output: u8) {
        if self.random.is_none() {
            let r = reward(&self.reward, self.l1_flag_required, id, s, output);
            self.lcs[id.index()].reinforce(r);
        }
    }

    /// End of LCS `id`'s major cycle (GA trigger when learning, then advance).
    #[inline]
    pub fn end_cycle(&mut self, id: LcsId) {
        if self.random.is_none() {
            self.lcs[id.index()].end_cycle();
        }
    }

    /// The counters of every LCS (GA calls, covering, fallbacks), in [`LcsId::ALL`] order.
    pub fn counters(&self) -> [Counters; 5] {
        std::array::from_fn(|k| *self.lcs[k].counters())
    }

    /// The population of `id` as readable rows.
    pub fn rules(&self, id: LcsId) -> Vec<RuleRow> {
        let sys = &self.lcs[id.index()];
        let st = sys.store();
        (0..st.len())
            .map(|i| RuleRow {
                index: i,
                rule: sys.rule_string(i),
                strength: st.strengths()[i],
                specificity: st.specificities()[i],
                n_match: st.n_match()[i],
                n_win: st.n_win()[i],
                n_rew: st.n_rew()[i],
                n_pun: st.n_pun()[i],
            })
            .collect()
    }
}

/// Is `output` of LCS `id` correct on the pre-move state `s` (SPEC B6)?
#[inline]
pub fn correct(id: LcsId, s: &Sensing, output: u8, l1_flag_required: bool) -> bool {
    match id {
        LcsId::L1 => s.lcs_correct(BasicLcs::L1, output, l1_flag_required),
        LcsId::L2 => s.lcs_correct(BasicLcs::L2, output, l1_flag_required),
        LcsId::L3 => s.lcs_correct(BasicLcs::L3, output, l1_flag_required),
        LcsId::C1 => (output != 0) == s.blocked,
        LcsId::C2 => (output != 0) == s.danger,
    }
}

/// The reward the RP of `id` pays for `output` (SPEC B6 constant, B13 enhanced).
///
/// Enhanced: correct gives R+; a wrong required flag gives R-; a right flag with a wrong
/// direction gives `R- + (R+ - R-) * q / 2`, where `q = (g - g_min) / (g_max - g_min)` is the
/// move's gain normalised over the 8 directions (q = 0 when all gains tie). Since q <= 1 a wrong
/// move never earns more than the midpoint (0 with the defaults). Coordinators are binary.
pub fn reward(
    cfg: &RewardConfig,
    l1_flag_required: bool,
    id: LcsId,
    s: &Sensing,
    output: u8,
) -> f64 {
    if correct(id, s, output, l1_flag_required) {
        return cfg.r_plus;
    }
    let basic = match id {
        LcsId::L1 => BasicLcs::L1,
        LcsId::L2 => BasicLcs::L2,
        LcsId::L3 => BasicLcs::L3,
        LcsId::C1 | LcsId::C2 => return cfg.r_minus,
    };
    if cfg.kind == RewardKind::Constant {
        return cfg.r_minus;
    }
    let flag = output & 0b1000 != 0;
    let flag_right = match basic {
        BasicLcs::L1 => !l1_flag_required || flag == s.carrying,
        BasicLcs::L2 => flag == s.blocked,
        BasicLcs::L3 => flag == s.danger,
    };
    // A right flag without a direction to judge is correct, so here the direction is wrong.
    if !flag_right {
        return cfg.r_minus;
    }
    let gains = s.gains(basic);
    let (lo, hi) = gains
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &g| {
            (lo.min(g), hi.max(g))
        });
    let q = if hi > lo {
        (gains[(output & 7) as usize] - lo) / (hi - lo)
    } else {
        0.0
    };
    cfg.r_minus + (cfg.r_plus - cfg.r_minus) * 0.5 * q
}

#[cfg(test)]
mod tests {
    use super::*;
    use sim2d::{Vector, World, WorldConfig};

    fn sensing_with_target_east() -> Sensing {
        let mut w = World::new(WorldConfig::default(), 1).unwrap();
        w.place(Vector::new(20.0, 20.5), Vector::new(26.0, 20.5))
            .unwrap();
        w.sense()
    }

    #[test]
    fn constant_rp_pays_r_plus_or_r_minus() {
        let s = sensing_with_target_east();
        assert_eq!(s.correct_l1, 1 << 2, "target east: only E is correct");
        let cfg = RewardConfig::default();
        assert_eq!(reward(&cfg, false, LcsId::L1, &s, 0b0010), 1.0);
        assert_eq!(
            reward(&cfg, false, LcsId::L1, &s, 0b1010),
            1.0,
            "flag not required"
        );
        assert_eq!(
            reward(&cfg, true, LcsId::L1, &s, 0b1010),
            -1.0,
            "flag required: 0 = chase"
        );
        assert_eq!(reward(&cfg, false, LcsId::L1, &s, 0b0011), -1.0);
        // Not blocked, no danger: the coordinators are right to answer 0.
        assert_eq!(reward(&cfg, false, LcsId::C1, &s, 0), 1.0);
        assert_eq!(reward(&cfg, false, LcsId::C2, &s, 1), -1.0);
        // L2 unblocked: flag 0 is right whatever the direction.
        assert_eq!(reward(&cfg, false, LcsId::L2, &s, 0b0101), 1.0);
        assert_eq!(reward(&cfg, false, LcsId::L2, &s, 0b1101), -1.0);
    }

    #[test]
    fn enhanced_rp_grades_wrong_directions_by_gain() {
        let s = sensing_with_target_east();
        let cfg = RewardConfig {
            kind: RewardKind::Enhanced,
            ..Default::default()
        };
        let ne = reward(&cfg, false, LcsId::L1, &s, 0b0001);
        let n = reward(&cfg, false, LcsId::L1, &s, 0b0000);
        let w = reward(&cfg, false, LcsId::L1, &s, 0b0110);
        assert_eq!(reward(&cfg, false, LcsId::L1, &s, 0b0010), 1.0);
        assert!(ne < 0.0 && ne > n && n > w, "NE {ne}, N {n}, W {w}");
        assert!(
            (ne + 0.15).abs() < 0.02,
            "45 deg off earns about -0.15: {ne}"
        );
        assert!((w + 1.0).abs() < 1e-9, "straight away earns R-: {w}");
        // A wrong required flag is a full punishment.
        assert_eq!(reward(&cfg, true, LcsId::L1, &s, 0b1001), -1.0);
    }

    #[test]
    fn random_controller_outputs_fit_the_action_lengths() {
        let cfg = ExperimentConfig {
            controller: ControllerKind::Random,
            ..Default::default()
        };
        let mut c = Controller::new(&cfg, 3).unwrap();
        let mut seen = [0u32; 16];
        for _ in 0..400 {
            let o = c.step(LcsId::L1, 0);
            assert!(o < 16);
            seen[o as usize] += 1;
            assert!(c.step(LcsId::C1, 0) < 2);
        }
        assert!(
            seen.iter().all(|&n| n > 5),
            "uniform over 16 actions: {seen:?}"
        );
    }

    #[test]
    fn lcs_streams_differ_and_repeat() {
        let cfg = ExperimentConfig::default();
        let a = Controller::new(&cfg, 9).unwrap();
        let b = Controller::new(&cfg, 9).unwrap();
        assert_eq!(a.rules(LcsId::L1), b.rules(LcsId::L1));
        let c = Controller::new(&cfg, 10).unwrap();
        assert_ne!(a.rules(LcsId::L1), c.rules(LcsId::L1));
        assert_eq!(a.rules(LcsId::C1).len(), 10);
        assert_eq!(a.rules(LcsId::C1)[0].rule.len(), "##:#".len());
    }
}
