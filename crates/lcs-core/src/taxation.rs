//! The taxcollector (SPEC B10 step 2, SCS `taxcollector`):
//! S_i <- S_i − Tax_life·S_i − Tax_bid·[i ∈ M]·S_i for every classifier.

use serde::{Deserialize, Serialize};

use crate::ledger::Ledger;

/// Which tax rule applies; the enhanced taxation of B11 becomes a further variant.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum TaxRule {
    #[default]
    Standard,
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
    /// Tax everybody; `matched[i]` is the SCS matchflag. Strengths end at or above `s_min`.
    pub fn collect(
        &self,
        strength: &mut [f64],
        matched: &[bool],
        match_set: &[u32],
        s_min: f64,
        ledger: &mut Ledger,
    ) {
        match self.rule {
            TaxRule::Standard => self.standard(strength, matched, match_set, s_min, ledger),
        }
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
