//! The auction among the match set (SPEC B9, SCS `aoc.scs` `auction`).
//!
//! B_i  = cbid · (bid1 + bid2 · spec_i) · S_i
//! EB_i = cbid · (ebid1 + ebid2 · spec_i) · S_i + N(0, bidsigma)
//! winner = argmax EB_i provided EB_i > 0 (SCS starts from bidmaximum = 0); ties -> lowest index.

use serde::{Deserialize, Serialize};

use crate::rng::{Rng, gaussian};
use crate::store::ClassifierStore;

/// How bids and effective bids are formed and the winner chosen. The default-hierarchy
/// approaches of B18 (DH-B..E) become further variants; DH-A is `Standard` with bid2 > 0.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum AuctionRule {
    /// SCS: linear specificity factor, absolute Gaussian noise on the effective bid.
    #[default]
    Standard,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AuctionConfig {
    pub rule: AuctionRule,
    pub cbid: f64,
    pub bid_sigma: f64,
    pub bid1: f64,
    pub bid2: f64,
    pub ebid1: f64,
    pub ebid2: f64,
}

impl Default for AuctionConfig {
    /// SCS `perfect.dta` (B22): cbid 0.1, bidsigma 0.075, no specificity dependence.
    fn default() -> Self {
        AuctionConfig {
            rule: AuctionRule::Standard,
            cbid: 0.1,
            bid_sigma: 0.075,
            bid1: 1.0,
            bid2: 0.0,
            ebid1: 1.0,
            ebid2: 0.0,
        }
    }
}

/// The auction's outcome.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    pub winner: usize,
    pub bid: f64,
    pub effective_bid: f64,
}

impl AuctionConfig {
    /// Compute B and EB for every member of `match_set` (stored in the store, as SCS does) and
    /// return the winner, or `None` if no effective bid is positive. `noisy = false` (frozen)
    /// draws no noise, which makes the choice a deterministic argmax.
    pub fn run(
        &self,
        store: &mut ClassifierStore,
        match_set: &[u32],
        rng: &mut Rng,
        noisy: bool,
    ) -> Option<Outcome> {
        match self.rule {
            AuctionRule::Standard => self.standard(store, match_set, rng, noisy),
        }
    }

    fn standard(
        &self,
        store: &mut ClassifierStore,
        match_set: &[u32],
        rng: &mut Rng,
        noisy: bool,
    ) -> Option<Outcome> {
        let mut best: Option<usize> = None;
        let mut best_eb = 0.0;
        let noise_on = noisy && self.bid_sigma > 0.0;
        for &k in match_set {
            let k = k as usize;
            let spec = f64::from(store.specificity[k]);
            let s = store.strength[k];
            let bid = self.cbid * (self.bid1 + self.bid2 * spec) * s;
            let mut ebid = self.cbid * (self.ebid1 + self.ebid2 * spec) * s;
            if noise_on {
                ebid += gaussian(rng, self.bid_sigma);
            }
            store.bid[k] = bid;
            store.ebid[k] = ebid;
            if ebid > best_eb {
                best_eb = ebid;
                best = Some(k);
            }
        }
        best.map(|w| Outcome {
            winner: w,
            bid: store.bid[w],
            effective_bid: best_eb,
        })
    }
}
