//! `LcsConfig`: every parameter of one classifier system, DESIGN B22's standard system
//! ([`LcsConfig::scs`]), lcs-core's own measured defaults ([`LcsConfig::default`],
//! docs/DECISIONS.md S8), and `validate()`.

use serde::{Deserialize, Serialize};

use crate::auction::{AuctionConfig, AuctionRule, Selection};
use crate::bucket_brigade::PaymentConfig;
use crate::condition::Rule;
use crate::covering::{Covering, WeakMatchOf};
use crate::error::Error;
use crate::ga::{ChildStrength, Crossover, GaConfig, GaScope, GaTrigger};
use crate::oscillation::Oscillation;
use crate::taxation::{TaxConfig, TaxRule};
use crate::xcs::config::XcsConfig;

/// `Algorithm` and its per-learner facts, from the one list (`learner_list.rs`).
macro_rules! algorithm {
    ($($kind:literal $variant:ident $config:tt => $learner:ty, rows $rows:ident, tag $tag:literal,
       strength_sections $strength:literal;)*) => {
        /// Which classifier system an `LcsConfig` builds (`lcs_core::Lcs::new`): the strength-based
        /// cycle of this crate's `ClassifierSystem` (SCS and the thesis's enhancements, configured by
        /// the other fields) or XCS, whose parameters all live in the variant
        /// (`{ kind = "xcs", beta = 0.2, ... }`; the shared fields condition_len, action_len, population
        /// = N, p_general = P# and initial_rules apply to both).
        #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
        #[serde(tag = "kind", deny_unknown_fields)]
        #[non_exhaustive]
        pub enum Algorithm {
            $(#[serde(rename = $kind)] $variant $config,)*
        }

        impl Algorithm {
            /// Every `kind`, in the list's order.
            pub const KINDS: &'static [&'static str] = &[$($kind),*];

            /// The `kind` this algorithm is written with (`"strength"`).
            pub fn kind(&self) -> &'static str {
                match self {
                    $(Algorithm::$variant { .. } => $kind,)*
                }
            }

            /// Whether the learner reads `LcsConfig`'s strength-based sections (`auction`, `tax`,
            /// `payment`, `covering`, `ga`, `oscillation`, `initial_strength`, `strength_min`);
            /// the others refuse a text that sets them (docs/DECISIONS.md R3).
            pub fn reads_strength_sections(&self) -> bool {
                match self {
                    $(Algorithm::$variant { .. } => $strength,)*
                }
            }
        }
    };
}
learners!(algorithm);

impl Default for Algorithm {
    fn default() -> Self {
        Algorithm::Strength {}
    }
}

impl Algorithm {
    /// XCS with the defaults of Butz & Wilson 2001 (scaled to a maximum reward of 1).
    pub fn xcs() -> Self {
        Algorithm::Xcs(XcsConfig::default())
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct LcsConfig {
    /// ℓ, positions per condition (1..; multi-word above 64).
    pub condition_len: usize,
    /// m, bits per action (1..=64).
    pub action_len: usize,
    /// The classifier system these settings build: `{ kind = "strength" }` (default) or
    /// `{ kind = "xcs", ... }`.
    pub algorithm: Algorithm,
    /// N, classifiers (XCS: the bound on Σ numerosity).
    pub population: usize,
    /// P#_init: probability that a random initial position is # (SCS `pgeneral`).
    pub p_general: f64,
    /// S0, initial strength.
    pub initial_strength: f64,
    /// S_min, the strength floor applied after every update (CFS-C CfStrMin).
    pub strength_min: f64,
    /// Rules (`cond:action [strength]`) placed first; the rest of the population is random.
    pub initial_rules: Vec<String>,
    /// The auction: bids, effective bids and the winner's selection (strength-based systems).
    pub auction: AuctionConfig,
    /// Taxes: the life tax and the bid tax, and their rule.
    pub tax: TaxConfig,
    /// Payments: how a winner pays its bid (the rule) and passes it back (the bucket brigade).
    pub payment: PaymentConfig,
    /// What happens when no classifier matches the message (SCS fallback or covering A-D).
    pub covering: Covering,
    /// The genetic algorithm: its trigger, scope and operators.
    pub ga: GaConfig,
    /// The oscillation remedy (Mutespec, DESIGN B17); off by default.
    pub oscillation: Oscillation,
}

impl Default for LcsConfig {
    /// lcs-core's own defaults: SCS ([`LcsConfig::scs`]) with the changes measured on the
    /// micro-tasks and the multiplexer (docs/DECISIONS.md S1-S7): no life tax; the bucket
    /// brigade stops at the end of a problem (a single-step task's trials pass no credit to
    /// each other); covering D when M is empty or Σ_M S < 0.5·S0; the GA every 1,000 learning
    /// cycles, parents from M, replacement by crowding over the population, two-point
    /// crossover, children at half their parents' mean strength; a frozen LCS answers with the
    /// bidder of the best record of rewarded wins (S9).
    fn default() -> Self {
        let scs = LcsConfig::scs();
        LcsConfig {
            auction: AuctionConfig {
                frozen_selection: Selection::RewardRate { power: None },
                ..scs.auction
            },
            tax: TaxConfig {
                life_tax: 0.0,
                ..scs.tax
            },
            payment: PaymentConfig {
                across_problems: false,
                ..scs.payment
            },
            covering: Covering::MultiAction {
                k: None,
                p_dont_care: 0.33,
                weak_match_phi: Some(0.5),
                weak_match_of: WeakMatchOf::InitialStrength,
            },
            ga: GaConfig {
                trigger: GaTrigger::Period { period: 1_000 },
                scope: GaScope::MatchSetParents {},
                crossover: Crossover::TwoPoint {},
                child_strength: ChildStrength::Fraction { fraction: 0.5 },
                ..scs.ga
            },
            ..scs
        }
    }
}

impl LcsConfig {
    /// Goldberg's Simple Classifier System with DESIGN B22's values, every field spelled out so
    /// that it stays what it is when the crate's defaults change: the thesis's standard system
    /// S0 is built on it. SCS auction (cbid 0.1, bidsigma 0.075, no specificity, argmax winner),
    /// taxcollector (bid tax 0.01, life tax 0.001), clearinghouse with the bucket brigade, the
    /// B15 GA every 100 cycles (proportionselect 0.2, pmut 0.02, pcross 1, crowding 3 of 3),
    /// the "old winner acts again" fallback, no oscillation remedy.
    pub fn scs() -> Self {
        LcsConfig {
            condition_len: 4,
            action_len: 4,
            algorithm: Algorithm::Strength {},
            population: 100,
            p_general: 0.2,
            initial_strength: 10.0,
            strength_min: 0.1,
            initial_rules: Vec::new(),
            auction: AuctionConfig {
                rule: AuctionRule::Standard {},
                cbid: 0.1,
                bid_sigma: 0.075,
                bid1: 1.0,
                bid2: 0.0,
                ebid1: 1.0,
                ebid2: 0.0,
                selection: Selection::Max {},
                frozen_selection: Selection::Max {},
            },
            tax: TaxConfig {
                rule: TaxRule::Standard {},
                bid_tax: 0.01,
                life_tax: 0.001,
            },
            payment: PaymentConfig {
                rule: crate::bucket_brigade::PaymentRule::Standard {},
                bucket_brigade: true,
                across_problems: true,
            },
            covering: Covering::None {},
            ga: GaConfig {
                trigger: GaTrigger::Period { period: 100 },
                scope: crate::ga::GaScope::Population {},
                crossover: crate::ga::Crossover::ScsSites {},
                child_strength: crate::ga::ChildStrength::ParentsMean {},
                proportion_select: 0.2,
                p_mut: 0.02,
                p_cross: 1.0,
                crowding_factor: 3,
                crowding_subpop: 3,
            },
            oscillation: Oscillation::Off {},
        }
    }
}

/// Most memory one system's classifier store may take. The store is allocated whole when the
/// system is built, so a config that asks for more is refused before anything is allocated
/// (a population of 10^9 would otherwise end the process in an allocation failure); 4 GiB is a
/// sixth of the project's 24 GiB machines, room for the five systems of the robot and the rest.
pub const MAX_STORE_BYTES: u64 = 4 << 30;
/// Bytes per classifier besides its condition words: strength, bid, effective bid, counters,
/// ids and the enhancements' columns (store.rs), and the auction's per-row scratch.
const ROW_BYTES: u64 = 160;

impl LcsConfig {
    /// An upper estimate of the classifier store's bytes: per row the care and value masks
    /// (2 x ceil(ℓ/64) words), [`ROW_BYTES`] of columns, and the B17 win history (window x
    /// (message words + 1 byte)). Saturates instead of overflowing.
    pub fn store_bytes(&self) -> u64 {
        let words = (self.condition_len as u128).div_ceil(64);
        let history = match self.oscillation {
            Oscillation::Mutespec { window, .. } => window as u128 * (8 * words + 1),
            Oscillation::Off {} => 0,
        };
        let row = 16 * words + ROW_BYTES as u128 + history;
        u64::try_from(row.saturating_mul(self.population as u128)).unwrap_or(u64::MAX)
    }
}

fn probability(field: &str, v: f64) -> Result<(), Error> {
    if (0.0..=1.0).contains(&v) {
        Ok(())
    } else {
        Err(Error::config(field, v, "a probability in [0, 1]"))
    }
}

fn non_negative(field: &str, v: f64) -> Result<(), Error> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(Error::config(field, v, "a finite number >= 0"))
    }
}

fn positive(field: &str, v: f64) -> Result<(), Error> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::config(field, v, "a finite number > 0"))
    }
}

fn finite(field: &str, v: f64) -> Result<(), Error> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(Error::config(field, v, "a finite number"))
    }
}

impl LcsConfig {
    /// Parse JSON (only the fields that differ from [`LcsConfig::default`] need be given) and
    /// validate. The text is merged over the defaults key by key, so that `{"ga": {"p_mut":
    /// 0.05}}` keeps the default GA's other fields (plain `serde(default)` would fill them from
    /// `GaConfig::default()`, SCS's values); a kind-tagged object whose kind changes replaces the
    /// default's wholesale.
    pub fn from_json(json: &str) -> Result<Self, Error> {
        Self::from_json_over(json, &LcsConfig::default())
    }

    /// [`LcsConfig::from_json`] over another base (e.g. [`LcsConfig::scs`]).
    pub fn from_json_over(json: &str, base: &LcsConfig) -> Result<Self, Error> {
        let over: serde_json::Value =
            serde_json::from_str(json).map_err(|e| Error::Json(e.to_string()))?;
        let base = serde_json::to_value(base).expect("LcsConfig serializes");
        let mut merged = base.clone();
        merge(&mut merged, over.clone());
        // The path names the field of a wrong type or an unknown key (`ga.p_mut`).
        let config: LcsConfig = crate::field_path::deserialize(merged)
            .map_err(|(path, e)| Error::Json(format!("field '{path}': {e}")))?;
        config.refuse_strength_only(&over, &base, "the")?;
        config.validate()?;
        Ok(config)
    }

    /// Refuse a config text `over` that, over `base` (both JSON), sets a field only the
    /// strength-based system reads while this (the merged) config's algorithm is XCS: such a
    /// field would be read by nothing and still change the run cache's key (docs/DECISIONS.md
    /// R3). A complete config repeats the base's values and passes; the error names the first
    /// field that differs (`tax.bid_tax`) and says `{whose} algorithm is xcs` ("the", "the
    /// slot's").
    pub fn refuse_strength_only(
        &self,
        over: &serde_json::Value,
        base: &serde_json::Value,
        whose: &str,
    ) -> Result<(), Error> {
        if self.algorithm.reads_strength_sections() {
            return Ok(());
        }
        let kind = self.algorithm.kind();
        for (key, why) in STRENGTH_ONLY {
            let Some(given) = over.get(key) else { continue };
            if let Some((field, value)) = first_difference(given, base.get(key), key.to_string()) {
                return Err(Error::Config {
                    field,
                    message: format!(
                        "{value}: {whose} algorithm is {kind}, which {why}; this field applies \
                         to algorithm kind = \"strength\""
                    ),
                });
            }
        }
        Ok(())
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("LcsConfig serializes")
    }

    /// Check every field; the error names the first bad field, its value and what was expected.
    pub fn validate(&self) -> Result<(), Error> {
        if self.condition_len == 0 {
            return Err(Error::config("condition_len", 0, "a condition length >= 1"));
        }
        if !(1..=64).contains(&self.action_len) {
            return Err(Error::config(
                "action_len",
                self.action_len,
                "an action length in 1..=64",
            ));
        }
        if self.population == 0 {
            return Err(Error::config("population", 0, "a population >= 1"));
        }
        let bytes = self.store_bytes();
        if bytes > MAX_STORE_BYTES {
            let field = if self.population as u128 * ROW_BYTES as u128 > MAX_STORE_BYTES as u128 {
                "population"
            } else {
                "condition_len"
            };
            let value = if field == "population" {
                self.population
            } else {
                self.condition_len
            };
            return Err(Error::config(
                field,
                value,
                &format!(
                    "a size whose classifiers fit in {} GiB (population {} x condition_len {} \
                     needs about {} GiB, allocated up front)",
                    MAX_STORE_BYTES >> 30,
                    self.population,
                    self.condition_len,
                    bytes.div_ceil(1 << 30)
                ),
            ));
        }
        probability("p_general", self.p_general)?;
        if let Algorithm::Xcs(x) = &self.algorithm {
            x.validate(self.action_len, self.population)?;
        }
        non_negative("initial_strength", self.initial_strength)?;
        non_negative("strength_min", self.strength_min)?;
        if self.initial_rules.len() > self.population {
            return Err(Error::config(
                "population",
                self.population,
                &format!("at least the {} initial rules", self.initial_rules.len()),
            ));
        }
        for (i, text) in self.initial_rules.iter().enumerate() {
            if let Err(e) = Rule::parse(i, text, self.condition_len, self.action_len) {
                let message = match e {
                    Error::Rule {
                        position, message, ..
                    } => format!("position {position}: {message}"),
                    other => other.to_string(),
                };
                return Err(Error::config(
                    &format!("initial_rules[{i}]"),
                    format!("'{text}'"),
                    &message,
                ));
            }
        }
        let a = &self.auction;
        non_negative("auction.cbid", a.cbid)?;
        non_negative("auction.bid_sigma", a.bid_sigma)?;
        finite("auction.bid1", a.bid1)?;
        finite("auction.bid2", a.bid2)?;
        finite("auction.ebid1", a.ebid1)?;
        finite("auction.ebid2", a.ebid2)?;
        self.validate_auction_rule()?;
        for (field, sel) in [
            ("auction.selection.power", a.selection),
            ("auction.frozen_selection.power", a.frozen_selection),
        ] {
            if let Selection::Roulette { power } | Selection::RewardRate { power: Some(power) } =
                sel
            {
                positive(field, power)?;
            }
        }
        probability("tax.bid_tax", self.tax.bid_tax)?;
        probability("tax.life_tax", self.tax.life_tax)?;
        if let TaxRule::Enhanced {
            kappa_b,
            lambda_rho,
            kappa_l,
            tau_idle,
        } = self.tax.rule
        {
            non_negative("tax.rule.kappa_b", kappa_b)?;
            probability("tax.rule.lambda_rho", lambda_rho)?;
            non_negative("tax.rule.kappa_l", kappa_l)?;
            positive("tax.rule.tau_idle", tau_idle)?;
            // The highest combined rate (ρ = 1, idle ≥ τ) must not take more than S.
            let top = self.tax.bid_tax * (1.0 + kappa_b) + self.tax.life_tax * (1.0 + kappa_l);
            if top > 1.0 {
                return Err(Error::config(
                    "tax.rule",
                    format!("top rate {top}"),
                    "bid_tax·(1 + kappa_b) + life_tax·(1 + kappa_l) <= 1",
                ));
            }
        }
        self.validate_covering()?;
        if let Oscillation::Mutespec {
            window,
            n_min,
            theta,
            ..
        } = self.oscillation
        {
            if !(1..=255).contains(&window) {
                return Err(Error::config(
                    "oscillation.window",
                    window,
                    "a window in 1..=255",
                ));
            }
            if !(1..=window).contains(&n_min) {
                return Err(Error::config(
                    "oscillation.n_min",
                    n_min,
                    &format!("a count in 1..={window} (the window)"),
                ));
            }
            if !(0.0..=0.5).contains(&theta) {
                return Err(Error::config(
                    "oscillation.theta",
                    theta,
                    "a fraction in [0, 0.5]",
                ));
            }
        }
        let g = &self.ga;
        if let Some(p) = g.trigger.steady_state_params() {
            if p.window == 0 {
                return Err(Error::config("ga.trigger.window", 0, "a window >= 1"));
            }
            non_negative("ga.trigger.eps_strength", p.eps_strength)?;
            non_negative("ga.trigger.eps_bid", p.eps_bid)?;
            if p.t_max == 0 || p.t_min > p.t_max {
                return Err(Error::config(
                    "ga.trigger.t_max",
                    p.t_max,
                    &format!("t_max >= 1 and >= t_min = {}", p.t_min),
                ));
            }
        }
        if let GaTrigger::Period { period: 0 } = g.trigger {
            return Err(Error::config(
                "ga.trigger.period",
                0,
                "a period >= 1 (or kind = \"never\")",
            ));
        }
        if let crate::ga::ChildStrength::Fraction { fraction } = g.child_strength {
            positive("ga.child_strength.fraction", fraction)?;
        }
        probability("ga.proportion_select", g.proportion_select)?;
        probability("ga.p_mut", g.p_mut)?;
        probability("ga.p_cross", g.p_cross)?;
        if g.crowding_factor == 0 {
            return Err(Error::config(
                "ga.crowding_factor",
                0,
                "a crowding factor >= 1",
            ));
        }
        if g.crowding_subpop == 0 {
            return Err(Error::config(
                "ga.crowding_subpop",
                0,
                "a crowding subpopulation >= 1",
            ));
        }
        Ok(())
    }
}

impl LcsConfig {
    fn validate_auction_rule(&self) -> Result<(), Error> {
        match self.auction.rule {
            AuctionRule::Standard {} | AuctionRule::Specificity {} | AuctionRule::Necessity {} => {
                Ok(())
            }
            AuctionRule::EffectiveBidBias { power, br_min } => {
                non_negative("auction.rule.power", power)?;
                if !(br_min > 0.0 && br_min <= 1.0) {
                    return Err(Error::config(
                        "auction.rule.br_min",
                        br_min,
                        "a ratio in (0, 1]",
                    ));
                }
                Ok(())
            }
            AuctionRule::VarianceSensitive { beta_v, beta_sigma } => {
                probability("auction.rule.beta_v", beta_v)?;
                non_negative("auction.rule.beta_sigma", beta_sigma)
            }
            AuctionRule::SubsetPriority {
                theta,
                w_min,
                recent,
                reward_ratio,
            } => {
                non_negative("auction.rule.theta", theta)?;
                if !(1..=u32::from(u16::MAX)).contains(&recent) {
                    return Err(Error::config(
                        "auction.rule.recent",
                        recent,
                        "a window in 1..=65535",
                    ));
                }
                if !(1..=recent).contains(&w_min) {
                    return Err(Error::config(
                        "auction.rule.w_min",
                        w_min,
                        &format!("a count in 1..={recent} (recent)"),
                    ));
                }
                probability("auction.rule.reward_ratio", reward_ratio)
            }
        }
    }

    fn validate_covering(&self) -> Result<(), Error> {
        let c = &self.covering;
        if let Covering::Random { p_dont_care, .. } | Covering::MultiAction { p_dont_care, .. } = *c
        {
            probability("covering.p_dont_care", p_dont_care)?;
        }
        if let Some(phi) = c.weak_match_phi() {
            non_negative("covering.weak_match_phi", phi)?;
        }
        if let Covering::MultiAction { k: Some(k), .. } = *c {
            let actions = if self.action_len >= 63 {
                u64::MAX
            } else {
                1u64 << self.action_len
            };
            let top = actions.min(self.population as u64);
            if k == 0 || k as u64 > top {
                return Err(Error::config(
                    "covering.k",
                    k,
                    &format!("a count in 1..={top} (min of 2^action_len and the population)"),
                ));
            }
        }
        Ok(())
    }
}

/// The fields of [`LcsConfig`] that only the strength-based system reads, and why XCS reads
/// none of them (its own settings are in `algorithm`; docs/DECISIONS.md R3). XCS does read
/// `condition_len`, `action_len`, `population`, `p_general` and `initial_rules`.
pub const STRENGTH_ONLY: [(&str, &str); 8] = [
    (
        "initial_strength",
        "has no strength (a new classifier starts from algorithm.p_i, epsilon_i and f_i)",
    ),
    ("strength_min", "has no strength to floor"),
    (
        "auction",
        "holds no auction (it acts on its prediction array)",
    ),
    ("tax", "has no bid or life tax"),
    (
        "payment",
        "has no bucket brigade (its payoff is algorithm.gamma's Q-learning update)",
    ),
    ("covering", "covers by its own rule (algorithm.theta_mna)"),
    ("ga", "runs its own GA (algorithm.theta_ga, chi, mu)"),
    ("oscillation", "has no oscillation remedy"),
];

/// The first leaf of `given` (at `path`) that `base` does not hold with the same value:
/// `(path, given value)`. Numbers compare by value (`1` equals `1.0`).
fn first_difference(
    given: &serde_json::Value,
    base: Option<&serde_json::Value>,
    path: String,
) -> Option<(String, serde_json::Value)> {
    use serde_json::Value;
    match given {
        Value::Object(fields) => fields.iter().find_map(|(key, value)| {
            first_difference(
                value,
                base.and_then(|b| b.get(key)),
                format!("{path}.{key}"),
            )
        }),
        Value::Number(g) => match base {
            Some(Value::Number(b)) if g.as_f64() == b.as_f64() => None,
            _ => Some((path, given.clone())),
        },
        _ if base == Some(given) => None,
        _ => Some((path, given.clone())),
    }
}

/// Deep-merge `over` into `base`: objects merge key by key, anything else replaces; a
/// kind-tagged object (`{"kind": ...}`) whose kind changes replaces the old one wholesale, so
/// that the old variant's fields do not leak into the new one. The one merge of config texts
/// (the robot's `ExperimentConfig` and the Python layer use it too).
pub fn merge(base: &mut serde_json::Value, over: serde_json::Value) {
    use serde_json::Value;
    match (base, over) {
        (Value::Object(b), Value::Object(o)) => {
            let kind_changes =
                matches!((b.get("kind"), o.get("kind")), (Some(x), Some(y)) if x != y);
            if kind_changes {
                *b = o;
                return;
            }
            for (k, v) in o {
                match b.get_mut(&k) {
                    Some(slot) => merge(slot, v),
                    None => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (slot, v) => *slot = v,
    }
}

/// Serde adapter that stores a config as a JSON string: the kind-tagged strategy enums need a
/// self-describing format, so postcard checkpoints carry configs this way
/// (`#[serde(with = "lcs_core::config::as_json")]`).
pub mod as_json {
    use serde::{Deserialize, Deserializer, Serialize, Serializer, de::DeserializeOwned};

    pub fn serialize<T: Serialize, S: Serializer>(value: &T, s: S) -> Result<S::Ok, S::Error> {
        let json = serde_json::to_string(value).map_err(serde::ser::Error::custom)?;
        s.serialize_str(&json)
    }

    pub fn deserialize<'de, T: DeserializeOwned, D: Deserializer<'de>>(
        d: D,
    ) -> Result<T, D::Error> {
        let json = String::deserialize(d)?;
        serde_json::from_str(&json).map_err(serde::de::Error::custom)
    }
}
