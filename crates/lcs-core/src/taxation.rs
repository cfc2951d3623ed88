//! The taxcollector (SPEC B10 step 2, SCS `taxcollector`):
//! S_i <- S_i − Tax_life·S_i − Tax_bid·[i ∈ M]·S_i for every classifier.
//!
//! Enhanced taxation (B11), same place in the cycle:
//! Tax_bid,i  = c_bt · (1 + κ_b · ρ_i) · S_i for i ∈ M, ρ_i ← (1 − λ_ρ)·ρ_i + λ_ρ·[r < 0] per win;
//! Tax_life,i = c_lt · (1 + κ_l · min(1, idle_i / τ_idle)) · S_i for all i,
//! idle_i = cycles since i last matched (since its birth if it never did).
//! c_bt, c_lt are `bid_tax`, `life_tax`.

use serde::{Deserialize, Serialize};

use crate::ledger::Ledger;
use crate::store::{ClassifierStore, NEVER};

/// Which tax rule applies.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum TaxRule {
    /// SCS: flat rates.
    #[default]
    Standard,
    /// B11: error-prone bidders and idle classifiers pay more.
    Enhanced {
        #[serde(default = "default_kappa_b")]
        kappa_b: f64,
        #[serde(default = "default_lambda_rho")]
        lambda_rho: f64,
        #[serde(default = "default_kappa_l")]
        kappa_l: f64,
        #[serde(default = "default_tau_idle")]
        tau_idle: f64,
    },
}

fn default_kappa_b() -> f64 {
    5.0
}
fn default_lambda_rho() -> f64 {
    0.2
}
fn default_kappa_l() -> f64 {
    9.0
}
fn default_tau_idle() -> f64 {
    100.0
}

impl TaxRule {
    /// B11 with the SPEC defaults (κ_b 5, λ_ρ 0.2, κ_l 9, τ_idle 100).
    pub fn enhanced() -> Self {
        TaxRule::Enhanced {
            kappa_b: default_kappa_b(),
            lambda_rho: default_lambda_rho(),
            kappa_l: default_kappa_l(),
            tau_idle: default_tau_idle(),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TaxConfig {
    pub rule: TaxRule,
    /// Tax_bid, on members of the match set.
    pub bid_tax: f64,
    /// Tax_life, on every classifier.
    pub life_tax: f64,
}

impl Default for TaxConfig {
    fn default() -> Self {
        TaxConfig {
            rule: TaxRule::Standard,
            bid_tax: 0.01,
            life_tax: 0.001,
        }
    }
}

impl TaxConfig {
    /// Tax everybody at cycle `t`; `matched[i]` is the SCS matchflag. Strengths end at or above
    /// `s_min`.
    pub fn collect(
        &self,
        store: &mut ClassifierStore,
        matched: &[bool],
        match_set: &[u32],
        t: u64,
        s_min: f64,
        ledger: &mut Ledger,
    ) {
        match self.rule {
            TaxRule::Standard => {
                self.standard(&mut store.strength, matched, match_set, s_min, ledger)
            }
            TaxRule::Enhanced {
                kappa_b,
                kappa_l,
                tau_idle,
                ..
            } => self.enhanced(store, matched, t, s_min, ledger, kappa_b, kappa_l, tau_idle),
        }
    }

    /// After winner `w` was reinforced with `reward`: ρ_w ← (1 − λ_ρ)·ρ_w + λ_ρ·[r < 0] (B11).
    pub fn record_win(&self, store: &mut ClassifierStore, w: usize, reward: f64) {
        if let TaxRule::Enhanced { lambda_rho, .. } = self.rule {
            let punished = if reward < 0.0 { 1.0 } else { 0.0 };
            store.rho[w] = (1.0 - lambda_rho) * store.rho[w] + lambda_rho * punished;
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn enhanced(
        &self,
        store: &mut ClassifierStore,
        matched: &[bool],
        t: u64,
        s_min: f64,
        ledger: &mut Ledger,
        kappa_b: f64,
        kappa_l: f64,
        tau_idle: f64,
    ) {
        let (c_lt, c_bt) = (self.life_tax, self.bid_tax);
        let inv_tau = 1.0 / tau_idle;
        let mut taxes = 0.0;
        let mut floor = 0.0;
        let rows = store
            .strength
            .iter_mut()
            .zip(matched)
            .zip(store.rho.iter().zip(&store.last_match_t))
            .zip(&store.birth_t);
        for (((s, &m), (&rho, &last)), &birth) in rows {
            let since = if last == NEVER { birth } else { last };
            let idle = t.saturating_sub(since) as f64;
            let mut rate = c_lt * (1.0 + kappa_l * (idle * inv_tau).min(1.0));
            if m {
                rate += c_bt * (1.0 + kappa_b * rho);
            }
            let tax = rate * *s;
            taxes += tax;
            *s -= tax;
            if *s < s_min {
                floor += s_min - *s;
                *s = s_min;
            }
        }
        ledger.taxes += taxes;
        ledger.floor_added += floor;
    }

    fn standard(
        &self,
        strength: &mut [f64],
        matched: &[bool],
        match_set: &[u32],
        s_min: f64,
        ledger: &mut Ledger,
    ) {
        let (life, bid) = (self.life_tax, self.bid_tax);
        let mut taxes = 0.0;
        let mut floor = 0.0;
        let mut charge = |s: &mut f64, rate: f64| {
            let t = rate * *s;
            taxes += t;
            *s -= t;
            if *s < s_min {
                floor += s_min - *s;
                *s = s_min;
            }
        };
        if life == 0.0 {
            // Only the match set pays: O(|M|) instead of O(N).
            if bid != 0.0 {
                for &k in match_set {
                    charge(&mut strength[k as usize], bid);
                }
            }
        } else {
            // Four partial sums break the serial dependency of one float accumulator.
            let mut partial = [0.0f64; 4];
            let mut lowest = f64::INFINITY;
            let mut chunks = strength.chunks_exact_mut(4).zip(matched.chunks_exact(4));
            for (s4, m4) in &mut chunks {
                for k in 0..4 {
                    let t = if m4[k] { life + bid } else { life } * s4[k];
                    partial[k] += t;
                    s4[k] -= t;
                    lowest = lowest.min(s4[k]);
                }
            }
            taxes += partial.iter().sum::<f64>();
            let tail = strength.len() - strength.len() % 4;
            for (s, &m) in strength[tail..].iter_mut().zip(&matched[tail..]) {
                let t = if m { life + bid } else { life } * *s;
                taxes += t;
                *s -= t;
                lowest = lowest.min(*s);
            }
            // Floor pass only when some strength fell below S_min (rare).
            if lowest < s_min {
                for s in strength.iter_mut() {
                    if *s < s_min {
                        floor += s_min - *s;
                        *s = s_min;
                    }
                }
            }
        }
        ledger.taxes += taxes;
        ledger.floor_added += floor;
    }
}
