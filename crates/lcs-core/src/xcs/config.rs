//! `XcsConfig`: the parameters of XCS, named and defaulted as Butz & Wilson 2001 ("An algorithmic
//! description of XCS") name and set them, and their validation.
//!
//! Reward scale: the paper's values assume a maximum reward ρ = 1000 (ε0 = 10 = 1% of it). lcs-core
//! tasks pay 1 by default (the multiplexer's `run_single_step`, the mazes) and the robot ±1, so
//! the defaults here are the paper's scaled to a maximum reward of 1: ε0 = 0.01, p_I = 0.01. With
//! another scale multiply `epsilon_0` and `p_i` (and `epsilon_i`) by the maximum reward; every
//! other parameter is scale-free (κ depends on ε/ε0 only).

use serde::{Deserialize, Serialize};

use crate::error::Error;

/// Parent selection of the GA in [A] (schema name `XcsSelection`: the strength-based auction has
/// a `Selection` of its own).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
#[schemars(rename = "XcsSelection")]
pub enum Selection {
    /// Roulette wheel on fitness F (Butz & Wilson 2001, SELECT OFFSPRING).
    Roulette {},
    /// Tournament of the micro-classifiers of [A], each entering with probability τ; the one of
    /// highest fitness per micro-classifier F/num wins (Butz, Sastry & Goldberg 2005).
    Tournament {
        #[serde(default = "default_tau")]
        tau: f64,
    },
}

fn default_tau() -> f64 {
    0.4
}

/// Crossover of the two children's conditions (the action is not crossed; schema name
/// `XcsCrossover`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
#[schemars(rename = "XcsCrossover")]
pub enum Crossover {
    /// Each position swapped with probability 1/2.
    Uniform {},
    /// Positions x.. swapped, x uniform in 0..=ℓ.
    OnePoint {},
    /// Positions x..y swapped, x ≤ y uniform in 0..=ℓ (Butz & Wilson 2001, APPLY CROSSOVER).
    TwoPoint {},
}

/// Which prediction the error update measures |P − p| against (docs/DECISIONS.md G1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ErrorUpdate {
    /// The prediction before this step's update: ε first, then p (Wilson's settled order,
    /// XCSJava, xcsf). A first sample leaves ε = |P − p_I|, so a new classifier is not
    /// accurate before it has been tested twice.
    PriorPrediction,
    /// The prediction just updated: p first, then ε (Butz & Wilson 2001's UPDATE SET listing).
    /// With the MAM rate a classifier's first update sets p = P and ε = 0, so every new
    /// classifier looks accurate once.
    UpdatedPrediction,
}

/// Every XCS parameter (`LcsConfig.algorithm = { kind = "xcs", ... }`). The shared fields of
/// `LcsConfig` give ℓ (`condition_len`), the action bits (`action_len`), N (`population`, the
/// bound on Σ num), P# (`p_general`, covering's don't-care probability) and `initial_rules`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct XcsConfig {
    /// β, learning rate of p, ε, as and F.
    pub beta: f64,
    /// α, accuracy fall-off above ε0: κ = α (ε/ε0)^−ν.
    pub alpha: f64,
    /// ε0, the error below which a classifier is accurate (κ = 1); 1% of the maximum reward.
    pub epsilon_0: f64,
    /// ν, exponent of the accuracy fall-off.
    pub nu: f64,
    /// γ, discount of the next step's max PA in multi-step problems; 0 makes every cycle its
    /// own problem (single-step: [A] is updated with P = r at the end of its cycle).
    pub gamma: f64,
    /// Whether the GA runs at all; off, rules come from covering alone (fully specific with
    /// P# 0: the robot's low levels, docs/DECISIONS.md X7).
    pub do_ga: bool,
    /// θ_GA: the GA runs in [A] when t − Σ ts·num / Σ num > θ_GA.
    pub theta_ga: u64,
    /// χ, crossover probability per GA call.
    pub chi: f64,
    /// μ, mutation probability per position (and for the action unless `mu_action` is set).
    pub mu: f64,
    /// Mutation probability of the action; absent = μ (the paper). A child whose action is
    /// mutated keeps its parent's prediction, made for another action: in a slot of 16 actions
    /// explored a few thousand times such children misstate [M]'s other actions until their
    /// niche is explored (docs/DECISIONS.md X7).
    pub mu_action: Option<f64>,
    /// θ_del: experience above which a low-fitness classifier's deletion vote is raised.
    pub theta_del: u64,
    /// δ: fraction of the mean fitness below which it is raised.
    pub delta: f64,
    /// θ_sub: experience above which an accurate classifier may subsume.
    pub theta_sub: u64,
    /// p_I, ε_I, F_I: prediction, error and fitness of covered (and initial) classifiers.
    pub p_i: f64,
    /// ε_I, the prediction error of covered (and initial) classifiers.
    pub epsilon_i: f64,
    /// F_I, the fitness of covered (and initial) classifiers.
    pub f_i: f64,
    /// θ_mna: covering runs until [M] holds this many actions; absent = all 2^action_len.
    pub theta_mna: Option<u64>,
    /// p_explr: probability of a uniformly random action in an explore cycle (else the best
    /// action). 1 = the pure-explore trials of the field's benchmarks; below 1 = ε-greedy.
    pub p_explr: f64,
    /// Exploit and frozen cycles choose at random among the actions whose PA is within this
    /// of the best (0 = the paper's argmax, ties at random). A frozen reactive controller that
    /// always answers a message the same way livelocks at obstacles; choosing among the actions
    /// predicted as good as the best, as a table does among its never-punished outputs, does
    /// not (docs/DECISIONS.md X7).
    pub exploit_tolerance: f64,
    /// Probability of a uniformly random action on a frozen cycle (0 = greedy).
    pub frozen_p_explr: f64,
    /// Gradient prediction update (Butz, Goldberg & Lanzi 2005): p's step scaled by
    /// F / Σ_{[A]} F. Off in the paper; it lets XCS learn the longer mazes (DECISIONS X5).
    pub gradient: bool,
    /// ε measured against the prediction before or after this step's update (G1).
    pub error_update: ErrorUpdate,
    /// Multi-step (γ > 0) exploit cycles update [A]_{t−1} (and run action-set subsumption)
    /// without the GA, as XCSJava's and xcsf's multi-step loops do; off, exploit cycles learn
    /// nothing (G2). Single-step (γ = 0) exploit cycles never learn.
    pub exploit_updates: bool,
    /// A GA child starts with its parent's action-set size estimate (the paper's copy, XCSJava,
    /// xcsf); off, with 1 (this crate before G3).
    pub inherit_action_set_size: bool,
    pub selection: Selection,
    pub crossover: Crossover,
    /// GA subsumption: a parent that could subsume absorbs its more specific child.
    pub do_ga_subsumption: bool,
    /// Action-set subsumption: the most general subsumer of [A] absorbs the rest it covers.
    pub do_action_set_subsumption: bool,
}

impl Default for XcsConfig {
    fn default() -> Self {
        XcsConfig {
            beta: 0.2,
            alpha: 0.1,
            epsilon_0: 0.01,
            nu: 5.0,
            gamma: 0.71,
            do_ga: true,
            theta_ga: 25,
            chi: 0.8,
            mu: 0.04,
            mu_action: None,
            theta_del: 20,
            delta: 0.1,
            theta_sub: 20,
            p_i: 0.01,
            epsilon_i: 0.0,
            f_i: 0.01,
            theta_mna: None,
            p_explr: 1.0,
            exploit_tolerance: 0.0,
            frozen_p_explr: 0.0,
            gradient: false,
            error_update: ErrorUpdate::PriorPrediction,
            exploit_updates: true,
            inherit_action_set_size: true,
            selection: Selection::Roulette {},
            crossover: Crossover::TwoPoint {},
            do_ga_subsumption: true,
            do_action_set_subsumption: true,
        }
    }
}

/// Largest action length for XCS: the prediction array holds 2^action_len entries.
pub const MAX_ACTION_BITS: usize = 12;

impl XcsConfig {
    /// Butz & Wilson 2001's XCS as its listings read, where the defaults follow Wilson's
    /// settled update order and the field's implementations instead (G1, G2): ε measured
    /// after p's update, exploit cycles learning nothing (the listings run explore problems
    /// only).
    pub fn butz_wilson_2001() -> Self {
        XcsConfig {
            error_update: ErrorUpdate::UpdatedPrediction,
            exploit_updates: false,
            ..XcsConfig::default()
        }
    }

    /// θ_mna for `action_len`-bit actions.
    pub fn theta_mna_for(&self, action_len: usize) -> u64 {
        self.theta_mna.unwrap_or(1u64 << action_len)
    }

    /// Check every field (errors name `algorithm.<field>`); `action_len` and `population`
    /// are the shared fields of the enclosing `LcsConfig`.
    pub fn validate(&self, action_len: usize, population: usize) -> Result<(), Error> {
        let unit = |field: &str, v: f64, closed_low: bool| {
            let ok = if closed_low {
                (0.0..=1.0).contains(&v)
            } else {
                v > 0.0 && v <= 1.0
            };
            if ok {
                Ok(())
            } else {
                let range = if closed_low { "[0, 1]" } else { "(0, 1]" };
                Err(Error::config(
                    &format!("algorithm.{field}"),
                    v,
                    &format!("a number in {range}"),
                ))
            }
        };
        let positive = |field: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::config(
                    &format!("algorithm.{field}"),
                    v,
                    "a finite number > 0",
                ))
            }
        };
        let non_negative = |field: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(Error::config(
                    &format!("algorithm.{field}"),
                    v,
                    "a finite number >= 0",
                ))
            }
        };
        if action_len > MAX_ACTION_BITS {
            return Err(Error::config(
                "action_len",
                action_len,
                &format!(
                    "an action length in 1..={MAX_ACTION_BITS} for XCS (its prediction array has 2^action_len entries)"
                ),
            ));
        }
        unit("beta", self.beta, false)?;
        unit("alpha", self.alpha, false)?;
        positive("epsilon_0", self.epsilon_0)?;
        positive("nu", self.nu)?;
        unit("gamma", self.gamma, true)?;
        if self.gamma >= 1.0 {
            return Err(Error::config(
                "algorithm.gamma",
                self.gamma,
                "a discount in [0, 1)",
            ));
        }
        unit("chi", self.chi, true)?;
        unit("mu", self.mu, true)?;
        if let Some(m) = self.mu_action {
            unit("mu_action", m, true)?;
        }
        unit("delta", self.delta, true)?;
        // Predictions estimate payoffs, which XCS takes in [0, max reward] (like epsilon_i).
        non_negative("p_i", self.p_i)?;
        non_negative("epsilon_i", self.epsilon_i)?;
        positive("f_i", self.f_i)?;
        unit("p_explr", self.p_explr, true)?;
        unit("frozen_p_explr", self.frozen_p_explr, true)?;
        non_negative("exploit_tolerance", self.exploit_tolerance)?;
        let actions = 1u64 << action_len;
        let mna = self.theta_mna_for(action_len);
        if mna == 0 || mna > actions || mna > population as u64 {
            return Err(Error::config(
                "algorithm.theta_mna",
                mna,
                &format!(
                    "a count in 1..={} (min of 2^action_len and the population)",
                    actions.min(population as u64)
                ),
            ));
        }
        if let Selection::Tournament { tau } = self.selection
            && !(tau > 0.0 && tau <= 1.0)
        {
            return Err(Error::config(
                "algorithm.selection.tau",
                tau,
                "a fraction in (0, 1]",
            ));
        }
        Ok(())
    }
}
