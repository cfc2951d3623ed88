//! The no-match path (DESIGN B9, B16): what happens when no classifier matches the message.
//!
//! `None` is the SCS fallback ("if no match, oldwinner wins again"). Approaches A-D create
//! classifiers that match the message, at most one covering event per cycle, when M = ∅ (or,
//! with `weak_match_phi = φ`, when Σ_{i∈M} S_i < φ · reference: the population's mean strength
//! as in ZCS, or the initial strength S0, [`WeakMatchOf`]); they take part in the auction of the
//! same cycle. Covering of an empty M stays active when the LCS is frozen (it is part of the
//! performance system: something must act); the new rules are then simply not reinforced. The
//! weak-match trigger does not fire in a frozen LCS: it would replace weak rules by untested
//! ones that only learning sorts out (docs/DECISIONS.md S3). New-rule strength = the mean
//! strength of the population (CFS-C NwCfStrF = 1); each new rule replaces a row chosen by SCS
//! crowding (B15), never another rule of the same event (and, under DH-E, no protected one).
//!
//! `cover_effector` (CFS-C DscCEff, an ablation) fires on a *mistake* instead: after a punished
//! win (r < 0) it copies the winner, specialises one random # to the message bit and attaches
//! a random different action. With it the no-match path stays the SCS fallback.

use rand::RngExt;
use serde::{Deserialize, Serialize};

use crate::auction::Protect;
use crate::condition::{self, low_mask};
use crate::ga::{GaConfig, roulette_positive};
use crate::ledger::Ledger;
use crate::rng::Rng;
use crate::store::{ClassifierStore, NewClassifier, Origin};

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Covering {
    /// SCS fallback: the previous winner re-emits its action and pays its stored bid.
    None {},
    /// A (ZCS): the message with each position # with probability `p_dont_care`; random action.
    Random {
        /// Probability that a position of the new condition is #.
        #[serde(default = "default_p_dont_care")]
        p_dont_care: f64,
        /// φ: also cover when the match set's total strength is below φ times the reference
        /// (`weak_match_of`); none: only when nothing matches.
        #[serde(default)]
        weak_match_phi: Option<f64>,
        #[serde(default)]
        weak_match_of: WeakMatchOf,
    },
    /// B (CFS-C `GnrlzCf`): copy the classifier with the most specific positions equal to the
    /// message (ties: coin flip while scanning) and turn its mismatching positions into #.
    GeneraliseNearest {
        /// φ: also cover when the match set's total strength is below φ times the reference
        /// (`weak_match_of`); none: only when nothing matches.
        #[serde(default)]
        weak_match_phi: Option<f64>,
        #[serde(default)]
        weak_match_of: WeakMatchOf,
    },
    /// C (CFS-C `CDMGeo`): copy a strength-roulette parent, set its mismatching specific
    /// positions to the message bits (the #s stay); random action.
    Specialise {
        /// φ: also cover when the match set's total strength is below φ times the reference
        /// (`weak_match_of`); none: only when nothing matches.
        #[serde(default)]
        weak_match_phi: Option<f64>,
        #[serde(default)]
        weak_match_of: WeakMatchOf,
    },
    /// D (after XCS): `k` classifiers (default min(4, 2^m)) with one condition drawn as in A and
    /// distinct random actions.
    MultiAction {
        /// Classifiers created per covering event (none: min(4, 2^m)), with distinct random actions.
        #[serde(default)]
        k: Option<usize>,
        /// Probability that a position of the new condition is #.
        #[serde(default = "default_p_dont_care")]
        p_dont_care: f64,
        /// φ: also cover when the match set's total strength is below φ times the reference
        /// (`weak_match_of`); none: only when nothing matches.
        #[serde(default)]
        weak_match_phi: Option<f64>,
        #[serde(default)]
        weak_match_of: WeakMatchOf,
    },
    /// CFS-C cover-effector on a punished win (ablation; see the module doc).
    CoverEffector {},
}

impl Default for Covering {
    fn default() -> Self {
        Covering::None {}
    }
}

/// What φ of the weak-match trigger multiplies: Σ_{i∈M} S_i < φ · reference.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum WeakMatchOf {
    /// ZCS (Wilson 1994): the population's mean strength.
    #[default]
    PopulationMean,
    /// The initial strength S0. With punishments and a strength floor the population mean
    /// falls toward the floor as wrong rules are punished, and the ZCS trigger then no longer
    /// fires for a match set of punished rules; S0 is a fixed yardstick on the reward's scale
    /// (a correct rule's steady state under ±1 is R/(cbid + Tax_bid) ≈ 9 for S0 = 10).
    InitialStrength,
}

fn default_p_dont_care() -> f64 {
    0.33
}

impl Covering {
    /// A with P#_cov = 0.33, no weak-match trigger.
    pub fn random() -> Self {
        Covering::Random {
            p_dont_care: default_p_dont_care(),
            weak_match_phi: None,
            weak_match_of: WeakMatchOf::PopulationMean,
        }
    }
    /// D with k = min(4, 2^m) and P#_cov = 0.33.
    pub fn multi_action() -> Self {
        Covering::MultiAction {
            k: None,
            p_dont_care: default_p_dont_care(),
            weak_match_phi: None,
            weak_match_of: WeakMatchOf::PopulationMean,
        }
    }

    /// Whether this strategy covers unmatched messages (approaches A-D).
    pub fn covers_no_match(&self) -> bool {
        !matches!(self, Covering::None {} | Covering::CoverEffector {})
    }

    /// φ of the optional ZCS-style trigger.
    pub fn weak_match_phi(&self) -> Option<f64> {
        self.weak_match().map(|(phi, _)| phi)
    }

    /// φ and its reference of the optional weak-match trigger.
    pub fn weak_match(&self) -> Option<(f64, WeakMatchOf)> {
        match *self {
            Covering::Random {
                weak_match_phi,
                weak_match_of,
                ..
            }
            | Covering::GeneraliseNearest {
                weak_match_phi,
                weak_match_of,
            }
            | Covering::Specialise {
                weak_match_phi,
                weak_match_of,
            }
            | Covering::MultiAction {
                weak_match_phi,
                weak_match_of,
                ..
            } => weak_match_phi.map(|phi| (phi, weak_match_of)),
            Covering::None {} | Covering::CoverEffector {} => None,
        }
    }

    /// Classifiers per covering event (k_cov of D; 1 otherwise).
    pub fn per_event(&self, action_len: usize) -> usize {
        match *self {
            Covering::MultiAction { k, .. } => k.unwrap_or_else(|| default_k(action_len)),
            _ => 1,
        }
    }
}

/// k_cov = min(4, 2^m).
pub fn default_k(action_len: usize) -> usize {
    if action_len >= 3 { 4 } else { 1 << action_len }
}

/// Reused buffers of the covering operators (no allocation per event).
#[derive(Debug, Clone, Default)]
pub(crate) struct CoverScratch {
    pub care: Vec<u64>,
    pub value: Vec<u64>,
    /// Rows written by the current event.
    pub created: Vec<u32>,
    pub actions: Vec<u64>,
}

/// Everything a covering operator touches.
pub(crate) struct CoverCtx<'a> {
    pub store: &'a mut ClassifierStore,
    pub ga: &'a GaConfig,
    pub protect: Option<Protect>,
    pub rng: &'a mut Rng,
    pub ledger: &'a mut Ledger,
    pub scratch: &'a mut CoverScratch,
    pub t: u64,
}

impl CoverCtx<'_> {
    /// Insert the classifier in the scratch masks with `action` by crowding (skipping rows of
    /// this event and `also_exclude`) at the population's mean strength `strength`.
    fn insert(&mut self, action: u64, strength: f64, also_exclude: Option<u32>) -> usize {
        if let Some(r) = also_exclude {
            self.scratch.created.push(r);
        }
        let mort = self.ga.crowding(
            self.store,
            &self.scratch.care,
            &self.scratch.value,
            action,
            None,
            &self.scratch.created,
            self.protect,
            self.rng,
        );
        if also_exclude.is_some() {
            self.scratch.created.pop();
        }
        self.ledger.removed += self.store.strength[mort];
        self.ledger.created += strength;
        self.store.replace(
            mort,
            &NewClassifier {
                care: &self.scratch.care,
                value: &self.scratch.value,
                action,
                strength,
                origin: Origin::Cover,
                birth_t: self.t,
            },
        );
        self.scratch.created.push(mort as u32);
        mort
    }

    fn mean_strength(&self) -> f64 {
        self.store.total_strength() / self.store.len() as f64
    }

    fn random_action(&mut self) -> u64 {
        self.rng.random::<u64>() & low_mask(self.store.action_len)
    }

    /// Condition of approach A into the scratch masks.
    fn random_cover_condition(&mut self, message: &[u64], p_dont_care: f64) {
        let len = self.store.condition_len;
        let s = &mut *self.scratch;
        for (w, (c, v)) in s.care.iter_mut().zip(s.value.iter_mut()).enumerate() {
            *c = condition::word_mask(len, w);
            *v = message[w] & *c;
        }
        for pos in 1..=len {
            if self.rng.random_bool(p_dont_care) {
                condition::set_symbol(len, &mut s.care, &mut s.value, pos, condition::Symbol::Any);
            }
        }
    }

    fn prepare(&mut self) {
        let w = self.store.words;
        self.scratch.care.resize(w, 0);
        self.scratch.value.resize(w, 0);
        self.scratch.created.clear();
    }
}

/// One covering event of approaches A-D for `message`; the rows written are left in
/// `ctx.scratch.created`.
pub(crate) fn cover(covering: &Covering, ctx: &mut CoverCtx, message: &[u64]) {
    ctx.prepare();
    let strength = ctx.mean_strength();
    match *covering {
        Covering::None {} | Covering::CoverEffector {} => {}
        Covering::Random { p_dont_care, .. } => {
            ctx.random_cover_condition(message, p_dont_care);
            let a = ctx.random_action();
            ctx.insert(a, strength, None);
        }
        Covering::GeneraliseNearest { .. } => {
            // Parent: the most specific positions equal to the message (ties: coin flip).
            let store = &*ctx.store;
            let mut parent = 0;
            let mut best = -1i64;
            for i in 0..store.len() {
                let score: u32 = store
                    .care(i)
                    .iter()
                    .zip(store.value(i))
                    .zip(message)
                    .map(|((&c, &v), &m)| (c & !(m ^ v)).count_ones())
                    .sum();
                let score = i64::from(score);
                if score > best || (score == best && ctx.rng.random_bool(0.5)) {
                    best = score;
                    parent = i;
                }
            }
            // Generalise: keep only the specific positions that agree with the message.
            let (pc, pv) = (store.care(parent), store.value(parent));
            for (w, &m) in message.iter().enumerate().take(store.words) {
                let c = pc[w] & !(m ^ pv[w]);
                ctx.scratch.care[w] = c;
                ctx.scratch.value[w] = m & c;
            }
            let a = store.action[parent];
            ctx.insert(a, strength, None);
        }
        Covering::Specialise { .. } => {
            let Some(parent) = roulette_positive(&ctx.store.strength, ctx.rng) else {
                // Every strength is 0 (S_min = 0): nothing to draw a parent from; cover as A.
                ctx.random_cover_condition(message, default_p_dont_care());
                let a = ctx.random_action();
                ctx.insert(a, strength, None);
                return;
            };
            // Specialise: every specific position takes the message bit; the #s stay.
            let s = &mut *ctx.scratch;
            s.care.copy_from_slice(ctx.store.care(parent));
            for ((v, &c), &m) in s.value.iter_mut().zip(&s.care).zip(message) {
                *v = m & c;
            }
            let a = ctx.random_action();
            ctx.insert(a, strength, None);
        }
        Covering::MultiAction { p_dont_care, .. } => {
            let k = covering.per_event(ctx.store.action_len);
            ctx.random_cover_condition(message, p_dont_care);
            // k distinct actions by rejection (k ≤ 2^m is validated).
            let mut actions = std::mem::take(&mut ctx.scratch.actions);
            actions.clear();
            while actions.len() < k {
                let a = ctx.random_action();
                if !actions.contains(&a) {
                    actions.push(a);
                }
            }
            for &a in &actions {
                ctx.insert(a, strength, None);
            }
            ctx.scratch.actions = actions;
        }
    }
}

/// CFS-C cover-effector after winner `w` was punished on `message`: a copy of `w` with one
/// random # set to the message bit and a random different action. Returns the new row.
pub(crate) fn cover_effector(ctx: &mut CoverCtx, w: usize, message: &[u64]) -> usize {
    ctx.prepare();
    let strength = ctx.mean_strength();
    let (len, words) = (ctx.store.condition_len, ctx.store.words);
    ctx.scratch.care.copy_from_slice(ctx.store.care(w));
    ctx.scratch.value.copy_from_slice(ctx.store.value(w));
    let generality = len - ctx.store.specificity[w] as usize;
    if generality > 0 {
        // The r-th # position from the left.
        let mut r = ctx.rng.random_range(0..generality);
        for pos in 1..=len {
            let (wd, b) = condition::locate(len, pos);
            if ctx.scratch.care[wd] >> b & 1 == 0 {
                if r == 0 {
                    let sym = if message[wd] >> b & 1 == 1 {
                        condition::Symbol::One
                    } else {
                        condition::Symbol::Zero
                    };
                    condition::set_symbol(
                        len,
                        &mut ctx.scratch.care,
                        &mut ctx.scratch.value,
                        pos,
                        sym,
                    );
                    break;
                }
                r -= 1;
            }
        }
    }
    debug_assert_eq!(ctx.scratch.care.len(), words);
    let a = different_action(ctx.store.action[w], ctx.store.action_len, ctx.rng);
    ctx.insert(a, strength, Some(w as u32))
}

/// A uniformly random action other than `a` (m-bit): a XOR a uniform non-zero mask.
pub(crate) fn different_action(a: u64, action_len: usize, rng: &mut Rng) -> u64 {
    let mask = low_mask(action_len);
    let flip = if mask == u64::MAX {
        rng.random_range(1..=u64::MAX)
    } else {
        rng.random_range(1..=mask)
    };
    (a ^ flip) & mask
}
