//! The taxcollector (DESIGN B10 step 2, SCS `taxcollector`):
//! S_i <- S_i − Tax_life·S_i − Tax_bid·[i ∈ M]·S_i for every classifier.
//!
//! Enhanced taxation (B11), same place in the cycle:
//! Tax_bid,i  = c_bt · (1 + κ_b · ρ_i) · S_i for i ∈ M, ρ_i ← (1 − λ_ρ)·ρ_i + λ_ρ·[r < 0] per win;
//! Tax_life,i = c_lt · (1 + κ_l · min(1, idle_i / τ_idle)) · S_i for all i,
//! idle_i = cycles since i last matched (since its birth if it never did).
//! c_bt, c_lt are `bid_tax`, `life_tax`.

use serde::{Deserialize, Serialize};

use wide::f64x4;

use crate::ledger::Ledger;
use crate::store::{ClassifierStore, NEVER};

/// Which tax rule applies.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum TaxRule {
    /// SCS: flat rates.
    Standard {},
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

impl Default for TaxRule {
    fn default() -> Self {
        TaxRule::Standard {}
    }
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
    /// B11 with the DESIGN defaults (κ_b 5, λ_ρ 0.2, κ_l 9, τ_idle 100).
    pub fn enhanced() -> Self {
        TaxRule::Enhanced {
            kappa_b: default_kappa_b(),
            lambda_rho: default_lambda_rho(),
            kappa_l: default_kappa_l(),
            tau_idle: default_tau_idle(),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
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
            rule: TaxRule::Standard {},
            bid_tax: 0.01,
            life_tax: 0.001,
        }
    }
}

impl TaxConfig {
    /// Tax everybody at cycle `t`; `match_flag[i]` is the SCS matchflag as 1.0 (i ∈ M) or 0.0,
    /// a float so that the tax pass multiplies by it with no conversion. Strengths end at or
    /// above `s_min`.
    pub fn collect(
        &self,
        store: &mut ClassifierStore,
        match_flag: &[f64],
        match_set: &[u32],
        t: u64,
        s_min: f64,
        ledger: &mut Ledger,
    ) {
        match self.rule {
            TaxRule::Standard {} => {
                self.standard(&mut store.strength, match_flag, match_set, s_min, ledger)
            }
            TaxRule::Enhanced {
                kappa_b,
                kappa_l,
                tau_idle,
                ..
            } => self.enhanced(
                store, match_flag, t, s_min, ledger, kappa_b, kappa_l, tau_idle,
            ),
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
        match_flag: &[f64],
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
            .zip(match_flag)
            .zip(store.rho.iter().zip(&store.last_match_t))
            .zip(&store.birth_t);
        for (((s, &m), (&rho, &last)), &birth) in rows {
            let since = if last == NEVER { birth } else { last };
            let idle = t.saturating_sub(since) as f64;
            let mut rate = c_lt * (1.0 + kappa_l * (idle * inv_tau).min(1.0));
            if m != 0.0 {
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
        match_flag: &[f64],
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
            let (t, f) = life_and_bid_tax(strength, match_flag, life, bid, s_min);
            taxes += t;
            floor += f;
        }
        ledger.taxes += taxes;
        ledger.floor_added += floor;
    }
}

/// The standard tax of every row, one branch-free pass: rate = life + bid·flag_i (exact:
/// bid·1 = bid, life + bid·0 = life), S_i ← max(S_i − rate·S_i, S_min). Returns (taxes, raised
/// to the floor). Row i adds to lane i mod 4 of both sums (rows past the last multiple of 4 to
/// the totals, in order), which breaks the serial dependency of one accumulator and is exactly
/// what four-lane vectors (`wide::f64x4`: 2 SSE2 or 1 AVX register) do; no fused multiply-add,
/// so every CPU gives the same bits.
fn life_and_bid_tax(
    strength: &mut [f64],
    match_flag: &[f64],
    life: f64,
    bid: f64,
    s_min: f64,
) -> (f64, f64) {
    let n = strength.len();
    let body = n - n % 4;
    let (s_body, s_tail) = strength.split_at_mut(body);
    let (m_body, m_tail) = match_flag[..n].split_at(body);
    let (life4, bid4, s_min4) = (f64x4::splat(life), f64x4::splat(bid), f64x4::splat(s_min));
    let (mut taxes, mut raised) = (f64x4::ZERO, f64x4::ZERO);
    for (s4, m4) in s_body.chunks_exact_mut(4).zip(m_body.chunks_exact(4)) {
        let s = f64x4::new([s4[0], s4[1], s4[2], s4[3]]);
        let m = f64x4::new([m4[0], m4[1], m4[2], m4[3]]);
        let t = (life4 + bid4 * m) * s;
        taxes += t;
        let v = s - t;
        // fast_max(a, b) = if b < a { a } else { b }: what was raised, and the floored S.
        raised += (s_min4 - v).fast_max(f64x4::ZERO);
        s4.copy_from_slice(v.fast_max(s_min4).as_array());
    }
    let (taxes, raised) = (taxes.to_array(), raised.to_array());
    let (mut taxes, mut raised) = (taxes.iter().sum::<f64>(), raised.iter().sum::<f64>());
    for (s, &m) in s_tail.iter_mut().zip(m_tail) {
        let t = (life + bid * m) * *s;
        taxes += t;
        *s -= t;
        if *s < s_min {
            raised += s_min - *s;
            *s = s_min;
        }
    }
    (taxes, raised)
}

#[cfg(test)]
mod tests {
    use rand::RngExt;

    use super::*;
    use crate::rng::seeded;
    use crate::store::{NewClassifier, Origin};

    /// The SCS's two passes, which the fused pass must reproduce bit for bit: the tax pass, then
    /// the floor pass. Row i adds its tax, and what the floor raised it by, to lane i mod 4 of
    /// the sums; rows past the last multiple of 4 add to the totals.
    fn two_pass(strength: &mut [f64], matched: &[bool], c: &TaxConfig, s_min: f64) -> (f64, f64) {
        let rate = |m: bool| {
            if m {
                c.life_tax + c.bid_tax
            } else {
                c.life_tax
            }
        };
        let mut partial = [0.0f64; 4];
        let body = strength.len() - strength.len() % 4;
        for (i, s) in strength[..body].iter_mut().enumerate() {
            let t = rate(matched[i]) * *s;
            partial[i % 4] += t;
            *s -= t;
        }
        let mut taxes = partial.iter().sum::<f64>();
        for (i, s) in strength.iter_mut().enumerate().skip(body) {
            let t = rate(matched[i]) * *s;
            taxes += t;
            *s -= t;
        }
        let mut lanes = [0.0f64; 4];
        for (i, s) in strength[..body].iter_mut().enumerate() {
            if *s < s_min {
                lanes[i % 4] += s_min - *s;
                *s = s_min;
            }
        }
        let mut floor = lanes.iter().sum::<f64>();
        for s in strength[body..].iter_mut() {
            if *s < s_min {
                floor += s_min - *s;
                *s = s_min;
            }
        }
        (taxes, floor)
    }

    #[test]
    fn standard_tax_equals_the_two_pass_order_bit_for_bit() {
        let mut rng = seeded(7);
        let config = TaxConfig::default();
        let s_min = 0.1;
        for n in [0usize, 1, 3, 4, 5, 63, 64, 65, 130, 300] {
            let mut store = ClassifierStore::new(4, 4, n);
            for _ in 0..n {
                store.push(&NewClassifier {
                    care: &[0],
                    value: &[0],
                    action: 0,
                    strength: 1.0,
                    origin: Origin::Initial,
                    birth_t: 0,
                });
            }
            for _round in 0..20 {
                // A third of the rows at the floor (where they stay), others anywhere above.
                for s in store.strength.iter_mut() {
                    *s = if rng.random_bool(0.33) {
                        s_min
                    } else {
                        s_min * (1.0 + 100.0 * rng.random::<f64>())
                    };
                }
                let matched: Vec<bool> = (0..n).map(|_| rng.random_bool(0.2)).collect();
                let match_set: Vec<u32> = (0..n as u32).filter(|&k| matched[k as usize]).collect();
                let mut expected = store.strength.clone();
                let (taxes, floor) = two_pass(&mut expected, &matched, &config, s_min);
                let mut ledger = Ledger::default();
                let flags: Vec<f64> = matched.iter().map(|&m| f64::from(u8::from(m))).collect();
                config.collect(&mut store, &flags, &match_set, 0, s_min, &mut ledger);
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&store.strength), bits(&expected), "strengths, n = {n}");
                assert_eq!(ledger.taxes.to_bits(), taxes.to_bits(), "taxes, n = {n}");
                assert_eq!(
                    ledger.floor_added.to_bits(),
                    floor.to_bits(),
                    "floor, n = {n}"
                );
                assert!(n < 8 || floor > 0.0, "the floor must be exercised");
            }
        }
    }
}
