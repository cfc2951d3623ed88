//! The auction among the match set (DESIGN B9, SCS `aoc.scs` `auction`) and the default-hierarchy
//! auction rules of B18.
//!
//! Standard (SCS):
//! B_i  = cbid · (bid1 + bid2 · spec_i) · S_i
//! EB_i = cbid · (ebid1 + ebid2 · spec_i) · S_i + N(0, bidsigma)
//! winner = argmax EB_i provided EB_i > 0 (SCS starts from bidmaximum = 0); ties -> lowest index;
//! the winner pays B_w.
//!
//! Winner selection is a separate option ([`Selection`]), one for learning and one for frozen
//! LCSs: `max` is the rule above (DESIGN B9; frozen = deterministic argmax of the noise-free EB),
//! `roulette` the bid-proportional alternative of Holland et al. (1986, *Induction*), Goldberg
//! (1989, ch. 6) and CFS-C's probabilistic firing (BidPow): P(i) ∝ max(EB_i, 0)^power over the
//! match set, EB_i with its noise when learning and without when frozen (then EB_i = B_i under
//! the standard rule's defaults).
//!
//! DH-A, C, D, E use the SCS specificity coefficients bid1 = ebid1 = 0.25, bid2 = ebid2 = 0.75/ℓ
//! (factor 0.25 for an all-# condition, 1 for a fully specific one), whatever `bid1..ebid2` say.

use serde::{Deserialize, Serialize};

use rand::RngExt;

use crate::rng::{Rng, gaussian, standard_normal};
use crate::store::ClassifierStore;

/// How bids and effective bids are formed, the winner chosen and the payment set.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum AuctionRule {
    /// SCS: linear specificity factor from `bid1..ebid2`, absolute Gaussian noise.
    Standard {},
    /// DH-A: the SCS specificity-dependent bid and effective bid (0.25 + 0.75·spec/ℓ).
    Specificity {},
    /// DH-B (CFS-C EBRPow): B_i = cbid·S_i; EB_i = B_i·max(spec_i/ℓ, br_min)^power + noise.
    EffectiveBidBias {
        #[serde(default = "default_power")]
        power: f64,
        #[serde(default = "default_br_min")]
        br_min: f64,
    },
    /// DH-C (Goldberg's necessity auction): DH-A bids; the winner pays min(B_w, B_second),
    /// B_second = the largest B among the other matched classifiers (its own B_w if alone).
    Necessity {},
    /// DH-D (variance-sensitive bidding): DH-A bids; EB_i = B_i + N(0, beta_sigma·√Var_i) with
    /// Var_i ← (1 − beta_v)·Var_i + beta_v·(payoff − B_i)² after each win.
    VarianceSensitive {
        #[serde(default = "default_beta_v")]
        beta_v: f64,
        #[serde(default = "default_beta_sigma")]
        beta_sigma: f64,
    },
    /// DH-E: before a DH-A auction drop every g ∈ M with a strictly more specific s ∈ M
    /// (cond(s) ⊂ cond(g)) of strength S_s ≥ theta·mean_M S; GA and covering replacement skip
    /// classifiers with ≥ w_min wins in the last `recent` iterations and a reward ratio
    /// ≥ reward_ratio.
    SubsetPriority {
        #[serde(default = "default_theta")]
        theta: f64,
        #[serde(default = "default_w_min")]
        w_min: u32,
        #[serde(default = "default_recent")]
        recent: u32,
        #[serde(default = "default_reward_ratio")]
        reward_ratio: f64,
    },
}

impl Default for AuctionRule {
    fn default() -> Self {
        AuctionRule::Standard {}
    }
}

fn default_power() -> f64 {
    2.0
}
fn default_br_min() -> f64 {
    0.05
}
fn default_beta_v() -> f64 {
    0.1
}
fn default_beta_sigma() -> f64 {
    1.35
}
fn default_theta() -> f64 {
    0.5
}
fn default_w_min() -> u32 {
    5
}
fn default_recent() -> u32 {
    100
}
fn default_reward_ratio() -> f64 {
    0.7
}

impl AuctionRule {
    /// DH-B with the DESIGN defaults (power 2, br_min 0.05).
    pub fn effective_bid_bias() -> Self {
        AuctionRule::EffectiveBidBias {
            power: default_power(),
            br_min: default_br_min(),
        }
    }
    /// DH-D with the DESIGN defaults (beta_v 0.1, beta_sigma 1.35).
    pub fn variance_sensitive() -> Self {
        AuctionRule::VarianceSensitive {
            beta_v: default_beta_v(),
            beta_sigma: default_beta_sigma(),
        }
    }
    /// DH-E with the DESIGN defaults (theta 0.5, w_min 5, recent 100, reward_ratio 0.7).
    pub fn subset_priority() -> Self {
        AuctionRule::SubsetPriority {
            theta: default_theta(),
            w_min: default_w_min(),
            recent: default_recent(),
            reward_ratio: default_reward_ratio(),
        }
    }

    /// DH-E's replacement protection, if this rule has one.
    pub(crate) fn protection(&self) -> Option<Protect> {
        match *self {
            AuctionRule::SubsetPriority {
                w_min,
                reward_ratio,
                ..
            } => Some(Protect {
                w_min: w_min.min(u32::from(u16::MAX)) as u16,
                reward_ratio,
            }),
            _ => None,
        }
    }

    /// Length of DH-E's recent-win window (0 = not kept).
    pub(crate) fn recent_window(&self) -> usize {
        match *self {
            AuctionRule::SubsetPriority { recent, .. } => recent as usize,
            _ => 0,
        }
    }
}

/// How the winner is drawn among the bidders with EB_i > 0.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Selection {
    /// SCS: the largest effective bid wins; ties -> lowest index (DESIGN B9).
    Max {},
    /// Bid-proportional (roulette) firing: P(i) ∝ max(EB_i, 0)^power over the match set
    /// (CFS-C BidPow; power 1 = Holland's proportional rule, larger powers approach `max`).
    Roulette {
        #[serde(default = "default_roulette_power")]
        power: f64,
    },
    /// Among the bidders (EB_i > 0), the classifier with the best record of rewarded wins,
    /// (n_rew + 1) / (n_rew + n_pun + 2) (Laplace's rule: an untried rule counts 1/2); ties to
    /// the larger EB, then the lowest index. Meant for frozen LCSs: strength is a recency-
    /// weighted payoff estimate (each win moves it by about cbid + Tax_bid of the difference),
    /// so where a message's correct outputs vary, the rule that won last before freezing is
    /// not the one that was right most often (docs/DECISIONS.md S9). n_rew / n_pun count a
    /// classifier's wins with r > 0 / r < 0 since its birth. With `power` the winner is drawn
    /// instead, P(i) ∝ rate_i^power over the bidders: a frozen robot then varies its answer
    /// between rules of similar record, which breaks the livelocks of a deterministic reactive
    /// policy (D5) without firing rules of poor record.
    RewardRate {
        #[serde(default)]
        power: Option<f64>,
    },
}

impl Default for Selection {
    fn default() -> Self {
        Selection::Max {}
    }
}

fn default_roulette_power() -> f64 {
    1.0
}

impl Selection {
    /// Roulette with power 1.
    pub fn roulette() -> Self {
        Selection::Roulette {
            power: default_roulette_power(),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct AuctionConfig {
    /// How bids and effective bids are computed: `standard` (SCS, from `cbid` and `bid1..ebid2`)
    /// or one of the default-hierarchy rules (the other kinds).
    pub rule: AuctionRule,
    /// c_bid, the bid coefficient: B_i = cbid · (bid1 + bid2 · spec_i) · S_i.
    pub cbid: f64,
    /// σ of the Gaussian noise of the effective bid (SCS `bidsigma`):
    /// EB_i = cbid · (ebid1 + ebid2 · spec_i) · S_i + N(0, bid_sigma).
    pub bid_sigma: f64,
    /// The bid's constant term (SCS `bid1`).
    pub bid1: f64,
    /// The bid's specificity coefficient (SCS `bid2`).
    pub bid2: f64,
    /// The effective bid's constant term (SCS `ebid1`).
    pub ebid1: f64,
    /// The effective bid's specificity coefficient (SCS `ebid2`).
    pub ebid2: f64,
    /// Winner selection while learning (default `max`, SCS).
    pub selection: Selection,
    /// Winner selection of a frozen LCS (default `max`: DESIGN B9's deterministic argmax).
    pub frozen_selection: Selection,
}

impl Default for AuctionConfig {
    /// SCS `perfect.dta` (B22): cbid 0.1, bidsigma 0.075, no specificity dependence.
    fn default() -> Self {
        AuctionConfig {
            rule: AuctionRule::Standard {},
            cbid: 0.1,
            bid_sigma: 0.075,
            bid1: 1.0,
            bid2: 0.0,
            ebid1: 1.0,
            ebid2: 0.0,
            selection: Selection::Max {},
            frozen_selection: Selection::Max {},
        }
    }
}

/// The auction's outcome.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    pub winner: usize,
    /// B_w.
    pub bid: f64,
    /// What the winner pays: B_w, or min(B_w, B_second) under the necessity auction.
    pub payment: f64,
    pub effective_bid: f64,
}

/// Reusable buffers of the auction (the bid noise, the roulette's weights), so that a
/// classifier system's step allocates nothing.
#[derive(Debug, Clone, Default)]
pub struct AuctionScratch {
    normals: Vec<f64>,
    weights: Vec<f64>,
    pow: PowMemo,
}

/// Slots of the [`PowMemo`] (a power of two).
const POW_MEMO: usize = 1 << 10;

/// `x.powf(power)` for the roulette's weights, remembered in a direct-mapped table: `powf`
/// is a pure function, so a remembered result has the bits of a fresh one. The frozen low
/// levels of the `strength` preset draw on reward rates (r + 1) / (r + p + 2), a few distinct
/// values raised to 8 or 16, and `powf` was a fifth of that preset's time (docs/DECISIONS.md
/// SP1). A derived cache: never serialized.
#[derive(Debug, Clone, Default)]
struct PowMemo {
    /// (x, power) bits and x^power per slot; empty until first used, then every slot holds
    /// (0.0, 0.0) -> 1.0, which is `0.0f64.powf(0.0)`.
    keys: Vec<(u64, u64)>,
    values: Vec<f64>,
}

impl PowMemo {
    #[inline]
    fn pow(&mut self, x: f64, power: f64) -> f64 {
        if self.keys.is_empty() {
            self.keys = vec![(0, 0); POW_MEMO];
            self.values = vec![0.0f64.powf(0.0); POW_MEMO];
        }
        let key = (x.to_bits(), power.to_bits());
        let h = (key.0 ^ key.1.rotate_left(29)).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        let slot = (h >> (64 - POW_MEMO.trailing_zeros())) as usize;
        if self.keys[slot] != key {
            self.keys[slot] = key;
            self.values[slot] = x.powf(power);
        }
        self.values[slot]
    }
}

impl AuctionConfig {
    /// Compute B and EB for every member of `match_set` (stored in the store, as SCS does) and
    /// return the winner, or `None` if no effective bid is positive. `noisy = false` (frozen)
    /// draws no noise and selects by `frozen_selection` (default: a deterministic argmax);
    /// `noisy = true` (learning) selects by `selection`.
    pub fn run(
        &self,
        store: &mut ClassifierStore,
        match_set: &[u32],
        rng: &mut Rng,
        noisy: bool,
    ) -> Option<Outcome> {
        self.run_with(store, match_set, rng, noisy, &mut AuctionScratch::default())
    }

    /// [`AuctionConfig::run`] with reusable buffers (no allocation once they have grown).
    pub fn run_with(
        &self,
        store: &mut ClassifierStore,
        match_set: &[u32],
        rng: &mut Rng,
        noisy: bool,
        scratch: &mut AuctionScratch,
    ) -> Option<Outcome> {
        let inv_len = 1.0 / store.condition_len as f64;
        // Parameters and columns copied into the closures (`move`), so that the loops keep
        // them in registers. Every column is cut to the same length N, so that one bounds check
        // of k < N covers them all; the B and EB columns the loop writes are borrowed apart.
        let (cbid, bid_sigma) = (self.cbid, self.bid_sigma);
        let n = store.strength.len();
        let cols = Columns {
            strength: &store.strength[..n],
            specificity: &store.specificity[..n],
            variance: &store.variance[..n],
            care: &store.care,
            words: store.words,
        };
        let round = Round {
            bids: &mut store.bid[..n],
            ebids: &mut store.ebid[..n],
            rewarded: &store.n_rew[..n],
            punished: &store.n_pun[..n],
            match_set,
            rng,
            noisy,
            selection: if noisy {
                self.selection
            } else {
                self.frozen_selection
            },
            scratch,
        };
        // DH-A, C and D bid cbid·(0.25 + 0.75·spec/ℓ)·S, with EB = B before the noise.
        let dh_a_price = move |k: usize| {
            let spec = f64::from(cols.specificity[k]);
            let bid = cbid * (0.25 + 0.75 * spec * inv_len) * cols.strength[k];
            (bid, bid)
        };
        match self.rule {
            AuctionRule::Standard {} => {
                let (b1, b2, e1, e2) = (self.bid1, self.bid2, self.ebid1, self.ebid2);
                let price = move |k: usize| {
                    let spec = f64::from(cols.specificity[k]);
                    let s = cols.strength[k];
                    let bid = cbid * (b1 + b2 * spec) * s;
                    (bid, cbid * (e1 + e2 * spec) * s)
                };
                round.select::<false, false>(price, move |_| bid_sigma)
            }
            AuctionRule::Specificity {} => {
                round.select::<false, false>(dh_a_price, move |_| bid_sigma)
            }
            AuctionRule::EffectiveBidBias { power, br_min } => {
                let price = move |k: usize| {
                    let bid = cbid * cols.strength[k];
                    let br = (f64::from(cols.specificity[k]) * inv_len).max(br_min);
                    (bid, bid * br.powf(power))
                };
                round.select::<false, false>(price, move |_| bid_sigma)
            }
            AuctionRule::Necessity {} => {
                round.select::<false, true>(dh_a_price, move |_| bid_sigma)
            }
            AuctionRule::VarianceSensitive { beta_sigma, .. } => round
                .select::<false, false>(dh_a_price, move |k| beta_sigma * cols.variance[k].sqrt()),
            AuctionRule::SubsetPriority { theta, .. } => {
                let threshold = theta * mean_strength(cols.strength, match_set);
                let price = move |k: usize| {
                    let (bid, _) = dh_a_price(k);
                    // Dropped before the auction: it does not bid.
                    let dropped = cols.dominated(match_set, k, threshold);
                    (bid, if dropped { f64::NAN } else { bid })
                };
                round.select::<true, false>(price, move |_| bid_sigma)
            }
        }
    }
}

/// One auction's inputs besides its prices: the B and EB columns it writes, M, the generator,
/// whether the bids are noisy (learning), the selection in force and the reusable buffers.
struct Round<'a> {
    bids: &'a mut [f64],
    ebids: &'a mut [f64],
    /// n_rew and n_pun (read by [`Selection::RewardRate`] only).
    rewarded: &'a [u64],
    punished: &'a [u64],
    match_set: &'a [u32],
    rng: &'a mut Rng,
    noisy: bool,
    selection: Selection,
    scratch: &'a mut AuctionScratch,
}

impl Round<'_> {
    /// The shared auction: `price(k)` gives (B_k, deterministic EB_k), `sigma(k)` the noise
    /// σ_k; B and EB are stored in `bids` and `ebids`. With `FILTER` an EB of NaN means "not in
    /// the auction" (stored as 0); with `NECESSITY` the winner pays min(B_w, largest B of the
    /// others). Both, and the selection kind, are compile-time, so the standard rule's loop
    /// carries none of their tests.
    #[inline(always)]
    fn select<const FILTER: bool, const NECESSITY: bool>(
        mut self,
        price: impl Fn(usize) -> (f64, f64),
        sigma: impl Fn(usize) -> f64,
    ) -> Option<Outcome> {
        let (best, (top_b, top_k, second_b)) = match self.selection {
            Selection::Max {} => self.bid_loop::<FILTER, NECESSITY, false>(0.0, &price, &sigma),
            Selection::Roulette { power } => {
                self.bid_loop::<FILTER, NECESSITY, true>(power, &price, &sigma)
            }
            Selection::RewardRate { power } => {
                let (_, necessity) = self.bid_loop::<FILTER, NECESSITY, false>(0.0, &price, &sigma);
                (self.by_reward_rate(power), necessity)
            }
        };
        best.map(|w| {
            let bid = self.bids[w];
            let payment = if NECESSITY {
                let others = if top_k == w { second_b } else { top_b };
                if others.is_finite() {
                    bid.min(others)
                } else {
                    bid
                }
            } else {
                bid
            };
            Outcome {
                winner: w,
                bid,
                payment,
                effective_bid: self.ebids[w],
            }
        })
    }

    /// [`Selection::RewardRate`]'s winner among the members of M with EB > 0: the best rate
    /// (ties to the larger EB, then the lowest index), or with `power` a roulette draw on
    /// rate^power.
    fn by_reward_rate(&mut self, power: Option<f64>) -> Option<usize> {
        let rate = |k: usize| {
            let (r, p) = (self.rewarded[k] as f64, self.punished[k] as f64);
            (r + 1.0) / (r + p + 2.0)
        };
        if let Some(power) = power {
            let len = self.match_set.len();
            let weights = &mut self.scratch.weights;
            if weights.len() < len {
                weights.resize(len, 0.0);
            }
            for (w, &k) in weights[..len].iter_mut().zip(self.match_set) {
                let k = k as usize;
                *w = if self.ebids[k] > 0.0 { rate(k) } else { 0.0 };
            }
            return roulette(
                self.match_set,
                &mut weights[..len],
                power,
                &mut self.scratch.pow,
                self.rng,
            );
        }
        let mut best: Option<(usize, f64)> = None;
        for &k in self.match_set {
            let k = k as usize;
            let eb = self.ebids[k];
            if !(eb > 0.0) {
                continue;
            }
            let r = rate(k);
            let better = match best {
                None => true,
                Some((b, b_rate)) => r > b_rate || (r == b_rate && eb > self.ebids[b]),
            };
            if better {
                best = Some((k, r));
            }
        }
        best.map(|(k, _)| k)
    }

    /// One pass over M: B and EB of every member (EB with its noise when `noisy`), and either
    /// the argmax of EB > 0 (ties to the lowest index, SCS) or, with `ROULETTE`, the roulette
    /// draw with weights max(EB, 0)^power (the pass copies the EBs to the contiguous
    /// `weights`). Roulette falls back to the argmax when the weights overflow (the limit of a
    /// large power). Returns the winner and, for the necessity auction, (largest B, its member,
    /// second-largest B).
    #[inline(always)]
    fn bid_loop<const FILTER: bool, const NECESSITY: bool, const ROULETTE: bool>(
        &mut self,
        power: f64,
        price: &impl Fn(usize) -> (f64, f64),
        sigma: &impl Fn(usize) -> f64,
    ) -> (Option<usize>, (f64, usize, f64)) {
        let (bids, ebids) = (&mut *self.bids, &mut *self.ebids);
        let (match_set, rng, noisy) = (self.match_set, &mut *self.rng, self.noisy);
        // The buffers grow to |M| once and are then only overwritten (every slot read below is
        // written first in this call); slices, so that the loops keep their pointers in
        // registers.
        let len = match_set.len();
        let AuctionScratch {
            normals,
            weights,
            pow,
        } = &mut *self.scratch;
        if normals.len() < len {
            normals.resize(len, 0.0);
            weights.resize(len, 0.0);
        }
        let (normals, weights) = (&mut normals[..len], &mut weights[..len]);
        // Without the filter every member with σ > 0 draws, in M's order: draw them all first,
        // in a loop of their own, so that the pricing loop below calls nothing (the ziggurat's
        // rare slow path calls into libm, which would make the one loop keep its values on the
        // stack). Same draws in the same order as drawing inside the loop.
        let predrawn = !FILTER && noisy;
        if predrawn {
            let mut noise = rng.clone();
            for (z, &k) in normals.iter_mut().zip(match_set) {
                if sigma(k as usize) > 0.0 {
                    *z = standard_normal(&mut noise);
                }
            }
            *rng = noise;
        }
        let mut best: Option<usize> = None;
        let mut best_eb = 0.0;
        // Largest and second-largest B among the bidders (necessity auction only).
        let (mut top_b, mut top_k, mut second_b) =
            (f64::NEG_INFINITY, usize::MAX, f64::NEG_INFINITY);
        // A local copy of the generator lets the loop keep its state in registers.
        let mut noise = rng.clone();
        for (i, &k) in match_set.iter().enumerate() {
            let k = k as usize;
            let (bid, mut ebid) = price(k);
            bids[k] = bid;
            if FILTER && ebid.is_nan() {
                ebids[k] = 0.0;
                if ROULETTE {
                    weights[i] = 0.0;
                }
                continue;
            }
            let sigma = sigma(k);
            if noisy && sigma > 0.0 {
                ebid += if predrawn {
                    sigma * normals[i]
                } else {
                    gaussian(&mut noise, sigma)
                };
            }
            ebids[k] = ebid;
            if ROULETTE {
                weights[i] = ebid;
            } else if ebid > best_eb {
                best_eb = ebid;
                best = Some(k);
            }
            if NECESSITY {
                if bid > top_b {
                    second_b = top_b;
                    (top_b, top_k) = (bid, k);
                } else if bid > second_b {
                    second_b = bid;
                }
            }
        }
        *rng = noise;
        if ROULETTE {
            best =
                roulette(match_set, weights, power, pow, rng).or_else(|| argmax(ebids, match_set));
        }
        (best, (top_b, top_k, second_b))
    }
}

/// The member of M with the largest EB > 0 (ties to the lowest index), if any.
fn argmax(ebids: &[f64], match_set: &[u32]) -> Option<usize> {
    let mut best = None;
    let mut best_eb = 0.0;
    for &k in match_set {
        let eb = ebids[k as usize];
        if eb > best_eb {
            (best_eb, best) = (eb, Some(k as usize));
        }
    }
    best
}

/// The store columns the auction rules read.
#[derive(Clone, Copy)]
struct Columns<'a> {
    strength: &'a [f64],
    specificity: &'a [u32],
    variance: &'a [f64],
    care: &'a [u64],
    words: usize,
}

impl Columns<'_> {
    fn care(&self, i: usize) -> &[u64] {
        &self.care[i * self.words..(i + 1) * self.words]
    }

    /// DH-E: does some other strong s ∈ M have cond(s) ⊂ cond(g)? Both match the same message,
    /// so they agree wherever both are specific, and the strict-subset test reduces to
    /// care(g) ⊊ care(s).
    fn dominated(&self, match_set: &[u32], g: usize, threshold: f64) -> bool {
        let spec_g = self.specificity[g];
        let care_g = self.care(g);
        match_set.iter().any(|&s| {
            let s = s as usize;
            self.specificity[s] > spec_g
                && self.strength[s] >= threshold
                && care_g
                    .iter()
                    .zip(self.care(s))
                    .all(|(&cg, &cs)| cg & !cs == 0)
        })
    }
}

/// Draw a member of `match_set` with probability ∝ max(EB_i, 0)^power, `weights[i]` holding
/// EB_i on entry (the weights on return). Powers 1 and 2 are exact (EB, EB·EB: correctly
/// rounded on every platform and 20x faster than `powf`, whose last bit depends on the C
/// library). The total is summed in 4 lanes (weight i to lane i mod 4); the member drawn is the
/// first whose running sum exceeds u·total, u uniform in [0, 1), and its weight is positive.
/// `None` if no weight is positive (the caller's argmax is `None` then too) or if the weights
/// overflow (the caller then keeps the argmax, the limit of a large power).
fn roulette(
    match_set: &[u32],
    weights: &mut [f64],
    power: f64,
    memo: &mut PowMemo,
    rng: &mut Rng,
) -> Option<usize> {
    let positive = |eb: f64| if eb > 0.0 { eb } else { 0.0 };
    if power == 2.0 {
        weights
            .iter_mut()
            .for_each(|w| *w = positive(*w) * positive(*w));
    } else if power == 1.0 {
        weights.iter_mut().for_each(|w| *w = positive(*w));
    } else {
        weights
            .iter_mut()
            .for_each(|w| *w = memo.pow(positive(*w), power));
    }
    let mut lanes = [0.0f64; 4];
    let body = weights.len() - weights.len() % 4;
    for w4 in weights[..body].chunks_exact(4) {
        for k in 0..4 {
            lanes[k] += w4[k];
        }
    }
    let total = lanes.iter().sum::<f64>() + weights[body..].iter().sum::<f64>();
    if !(total > 0.0 && total.is_finite()) {
        return None;
    }
    let target = rng.random::<f64>() * total;
    // The first running sum above the target ends on a positive weight (a zero weight leaves
    // the sum as it was), so the scan needs no test of the weight.
    let mut sum = 0.0;
    let first = weights.iter().position(|&w| {
        sum += w;
        sum > target
    });
    // Otherwise the running sum, rounded differently from the lanes, stayed at or below
    // u·total: the last member with a positive weight.
    let i = first.or_else(|| weights.iter().rposition(|&w| w > 0.0))?;
    Some(match_set[i] as usize)
}

fn mean_strength(strength: &[f64], match_set: &[u32]) -> f64 {
    if match_set.is_empty() {
        return 0.0;
    }
    let sum: f64 = match_set.iter().map(|&k| strength[k as usize]).sum();
    sum / match_set.len() as f64
}

/// DH-E's GA/covering replacement protection: ≥ `w_min` recent wins with a reward ratio
/// ≥ `reward_ratio` (in the spirit of CFS-C RplCfUBd).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Protect {
    pub w_min: u16,
    pub reward_ratio: f64,
}

impl Protect {
    #[inline]
    pub fn protects(&self, store: &ClassifierStore, i: usize) -> bool {
        let wins = store.recent_wins[i];
        wins >= self.w_min
            && f64::from(store.recent_rewarded[i]) >= self.reward_ratio * f64::from(wins)
    }
}

/// DH-E bookkeeping: the winners of the last `recent` iterations as a ring, and per classifier
/// the number of wins / rewarded wins in it (store columns), updated in O(1) per cycle. Each slot
/// keeps the winner's serial id, so a row overwritten since is not debited.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct RecentWins {
    slots: Vec<(u32, u64, bool)>,
    head: usize,
    window: usize,
}

const NO_WIN: u32 = u32::MAX;

impl RecentWins {
    pub fn new(window: usize) -> Self {
        RecentWins {
            slots: Vec::with_capacity(window),
            head: 0,
            window,
        }
    }

    /// Record this iteration: `winner` (None on the fallback path) and whether it was rewarded.
    pub fn record(&mut self, store: &mut ClassifierStore, winner: Option<usize>, rewarded: bool) {
        if self.window == 0 {
            return;
        }
        let entry = match winner {
            Some(w) => {
                store.recent_wins[w] = store.recent_wins[w].saturating_add(1);
                if rewarded {
                    store.recent_rewarded[w] = store.recent_rewarded[w].saturating_add(1);
                }
                (w as u32, store.id[w], rewarded)
            }
            None => (NO_WIN, 0, false),
        };
        if self.slots.len() < self.window {
            self.slots.push(entry);
            return;
        }
        let (row, id, was_rewarded) = std::mem::replace(&mut self.slots[self.head], entry);
        self.head = (self.head + 1) % self.window;
        let row = row as usize;
        if row != NO_WIN as usize && store.id.get(row) == Some(&id) {
            store.recent_wins[row] = store.recent_wins[row].saturating_sub(1);
            if was_rewarded {
                store.recent_rewarded[row] = store.recent_rewarded[row].saturating_sub(1);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::LcsConfig;
    use crate::error::Error;
    use crate::rng::seeded;
    use crate::system::ClassifierSystem;

    /// Four matching rules of strengths 10, 20, 40, 80 on message `11`, one that never matches
    /// (`0#`, strength 500) and one matching rule at strength 0 (bid 0: never a bidder).
    const RULES: [&str; 6] = [
        "1#:00 10",
        "#1:01 20",
        "11:10 40",
        "##:11 80",
        "0#:00 500",
        "1#:01 0",
    ];
    const DRAWS: usize = 6000;

    fn lcs(selection: Selection, frozen_selection: Selection) -> ClassifierSystem {
        let mut cfg = LcsConfig {
            condition_len: 2,
            action_len: 2,
            ..LcsConfig::default()
        };
        cfg.auction.selection = selection;
        cfg.auction.frozen_selection = frozen_selection;
        ClassifierSystem::from_rules(cfg, &RULES, 7).unwrap()
    }

    /// Pearson's χ² of winner counts against P(i) ∝ S_i^power over the four bidders.
    fn chi_square(counts: &[usize; 6], power: f64) -> f64 {
        let weights = [10.0f64, 20.0, 40.0, 80.0].map(|s| s.powf(power));
        let total: f64 = weights.iter().sum();
        weights
            .iter()
            .zip(counts)
            .map(|(w, &c)| {
                let expected = DRAWS as f64 * w / total;
                (c as f64 - expected).powi(2) / expected
            })
            .sum()
    }

    /// χ² with 3 degrees of freedom at p = 0.001.
    const CHI2_3_999: f64 = 16.27;

    #[test]
    fn reused_scratch_draws_exactly_what_a_fresh_one_draws() {
        let system = lcs(Selection::roulette(), Selection::Max {});
        let config = AuctionConfig {
            selection: Selection::Roulette { power: 2.0 },
            ..system.config().auction
        };
        let (mut a, mut b) = (system.store().clone(), system.store().clone());
        let (mut rng_a, mut rng_b) = (seeded(11), seeded(11));
        let mut scratch = AuctionScratch::default();
        let sets: [&[u32]; 3] = [&[0, 1, 2, 3, 5], &[3], &[1, 2]];
        for round in 0..300 {
            let m = sets[round % 3];
            let reused = config.run_with(&mut a, m, &mut rng_a, true, &mut scratch);
            let fresh = config.run(&mut b, m, &mut rng_b, true);
            assert_eq!(reused, fresh, "round {round}");
        }
        assert_eq!(a, b);
        assert_eq!(rng_a, rng_b);
    }

    #[test]
    fn frozen_roulette_fires_in_proportion_to_bid_to_the_power() {
        for power in [1.0, 2.0] {
            let mut lcs = lcs(Selection::Max {}, Selection::Roulette { power });
            lcs.set_learning(false);
            let mut counts = [0usize; 6];
            for _ in 0..DRAWS {
                lcs.step(&[0b11]);
                counts[lcs.winner()] += 1;
                lcs.end_cycle();
            }
            assert_eq!(
                counts[4] + counts[5],
                0,
                "non-bidders never win: {counts:?}"
            );
            let chi2 = chi_square(&counts, power);
            assert!(chi2 < CHI2_3_999, "power {power}: χ² {chi2} for {counts:?}");
            // The other power's proportions are far off: the test tells powers apart.
            let wrong = chi_square(&counts, 3.0 - power);
            assert!(wrong > 10.0 * CHI2_3_999, "power {power}: χ² vs {wrong}");
            // The strongest rule does not always win (it would under `max`).
            assert!(counts[3] < DRAWS - 500, "{counts:?}");
        }
    }

    #[test]
    fn other_powers_use_powf_and_overflow_falls_back_to_the_argmax() {
        // Power 3 (the powf path): P(i) ∝ S_i^3.
        let mut lcs3 = lcs(Selection::Max {}, Selection::Roulette { power: 3.0 });
        lcs3.set_learning(false);
        let mut counts = [0usize; 6];
        for _ in 0..DRAWS {
            lcs3.step(&[0b11]);
            counts[lcs3.winner()] += 1;
            lcs3.end_cycle();
        }
        let chi2 = chi_square(&counts, 3.0);
        assert!(chi2 < CHI2_3_999, "power 3: χ² {chi2} for {counts:?}");
        assert!(chi_square(&counts, 2.0) > 10.0 * CHI2_3_999, "{counts:?}");
        // EB up to 8: 8^400 overflows, so the draw is the argmax, the strongest rule.
        let mut huge = lcs(Selection::Max {}, Selection::Roulette { power: 400.0 });
        huge.set_learning(false);
        for _ in 0..50 {
            huge.step(&[0b11]);
            assert_eq!(huge.winner(), 3);
            huge.end_cycle();
        }
    }

    #[test]
    fn learning_roulette_uses_the_effective_bids() {
        // Without noise EB_i = B_i = 0.1·S_i, so P(i) ∝ S_i^power exactly.
        let mut system = lcs(Selection::Roulette { power: 2.0 }, Selection::Max {});
        let mut config = system.config().auction;
        config.bid_sigma = 0.0;
        // One frozen step only to get M (a learning one would tax and floor the strengths).
        system.set_learning(false);
        system.step(&[0b11]);
        let match_set = system.match_set().to_vec();
        let mut store = system.store().clone();
        let mut rng = seeded(3);
        let mut counts = [0usize; 6];
        for _ in 0..DRAWS {
            let o = config.run(&mut store, &match_set, &mut rng, true).unwrap();
            assert_eq!(o.bid, store.bid[o.winner]);
            assert_eq!(o.payment, o.bid);
            assert_eq!(o.effective_bid, store.ebid[o.winner]);
            counts[o.winner] += 1;
        }
        assert_eq!(counts[4] + counts[5], 0, "{counts:?}");
        let chi2 = chi_square(&counts, 2.0);
        assert!(chi2 < CHI2_3_999, "χ² {chi2} for {counts:?}");
        // Learning draws from `selection`, not `frozen_selection`: frozen stays the argmax.
        let o = config.run(&mut store, &match_set, &mut rng, false).unwrap();
        assert_eq!(o.winner, 3);
    }

    #[test]
    fn max_is_the_scs_argmax_with_exactly_its_noise_draws() {
        let system = lcs(Selection::Max {}, Selection::Max {});
        let config = system.config().auction;
        let match_set: Vec<u32> = vec![0, 1, 2, 3, 5];
        let mut store = system.store().clone();
        for seed in 0..50 {
            let mut rng = seeded(seed);
            let mut replay = rng.clone();
            let o = config.run(&mut store, &match_set, &mut rng, true).unwrap();
            // One N(0, σ) per bidder with σ > 0, nothing else; the winner is the largest EB.
            let ebs: Vec<f64> = match_set
                .iter()
                .map(|&k| 0.1 * store.strength[k as usize] + gaussian(&mut replay, 0.075))
                .collect();
            assert_eq!(rng, replay, "seed {seed}: the RNG stream moved differently");
            let (arg, _) = ebs
                .iter()
                .enumerate()
                .fold(
                    (0, f64::NEG_INFINITY),
                    |b, (i, &e)| if e > b.1 { (i, e) } else { b },
                );
            assert_eq!(o.winner, match_set[arg] as usize, "seed {seed}");
            assert_eq!(o.effective_bid, ebs[arg]);
        }
        // Frozen `max` draws nothing and picks the strongest.
        let mut rng = seeded(1);
        let untouched = rng.clone();
        let o = config.run(&mut store, &match_set, &mut rng, false).unwrap();
        assert_eq!((o.winner, rng), (3, untouched));
    }

    #[test]
    fn roulette_without_a_positive_bid_is_no_winner() {
        let system = lcs(Selection::roulette(), Selection::roulette());
        let config = system.config().auction;
        let mut store = system.store().clone();
        let mut rng = seeded(1);
        for noisy in [false, true] {
            let mut c = config;
            c.bid_sigma = 0.0;
            assert_eq!(c.run(&mut store, &[5], &mut rng, noisy), None);
            assert_eq!(c.run(&mut store, &[], &mut rng, noisy), None);
        }
    }

    #[test]
    fn selection_parses_defaults_and_validates() {
        let c = LcsConfig::from_json("{}").unwrap();
        assert_eq!(
            (c.auction.selection, c.auction.frozen_selection),
            (Selection::Max {}, Selection::RewardRate { power: None })
        );
        let scs = LcsConfig::scs().auction;
        assert_eq!(
            (scs.selection, scs.frozen_selection),
            (Selection::Max {}, Selection::Max {})
        );
        let c = LcsConfig::from_json(
            r#"{"auction": {"frozen_selection": {"kind": "reward_rate", "power": 3}}}"#,
        )
        .unwrap();
        assert_eq!(
            c.auction.frozen_selection,
            Selection::RewardRate { power: Some(3.0) }
        );
        let err = LcsConfig::from_json(
            r#"{"auction": {"frozen_selection": {"kind": "reward_rate", "power": -1}}}"#,
        )
        .unwrap_err()
        .to_string();
        assert!(err.contains("auction.frozen_selection.power"), "{err}");
        let c = LcsConfig::from_json(
            r#"{"auction": {"frozen_selection": {"kind": "roulette", "power": 4},
                            "selection": {"kind": "roulette"}}}"#,
        )
        .unwrap();
        assert_eq!(
            c.auction.frozen_selection,
            Selection::Roulette { power: 4.0 }
        );
        assert_eq!(c.auction.selection, Selection::roulette());
        assert_eq!(LcsConfig::from_json(&c.to_json()).unwrap(), c);
        for (key, power) in [
            ("selection", "0"),
            ("frozen_selection", "-1"),
            ("selection", "0.0"),
        ] {
            let json =
                format!(r#"{{"auction": {{"{key}": {{"kind": "roulette", "power": {power}}}}}}}"#);
            let err = LcsConfig::from_json(&json).unwrap_err().to_string();
            assert!(
                err.contains(&format!("auction.{key}.power")) && err.contains("> 0"),
                "{json}: {err}"
            );
        }
        // Non-finite powers cannot come from JSON but can from code.
        for power in [f64::INFINITY, f64::NAN] {
            let mut c = LcsConfig::default();
            c.auction.frozen_selection = Selection::Roulette { power };
            let err = c.validate().unwrap_err().to_string();
            assert!(err.contains("auction.frozen_selection.power"), "{err}");
        }
        let err = LcsConfig::from_json(r#"{"auction": {"selection": {"kind": "tournament"}}}"#)
            .unwrap_err();
        assert!(matches!(err, Error::Json(_)), "{err}");
    }
}
