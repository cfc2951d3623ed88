//! `ClassifierStore`: the population as a struct of arrays, one row per classifier (SPEC B8).
//!
//! Conditions are stored contiguously: row `i` owns words `i*W .. (i+1)*W` of `care` and `value`
//! (W = `words_for(condition_len)`), so matching one message is one linear pass over two arrays.

use serde::{Deserialize, Serialize};

use crate::condition::{self, Condition, words_for, write_bits, write_condition};

/// Where a classifier came from (bookkeeping of SPEC B8).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Origin {
    /// Initial population (random or given rules).
    Initial,
    /// Child of the GA (B15).
    Ga,
    /// Created by a covering approach (B16).
    Cover,
    /// Created by the oscillation operator Mutespec (B17).
    Mutespec,
}

/// A classifier to insert: condition masks, action, strength and provenance.
#[derive(Debug, Clone, Copy)]
pub struct NewClassifier<'a> {
    pub care: &'a [u64],
    pub value: &'a [u64],
    pub action: u64,
    pub strength: f64,
    pub origin: Origin,
    pub birth_t: u64,
}

/// `last_match_t` of a classifier that never matched.
pub const NEVER: u64 = u64::MAX;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClassifierStore {
    pub(crate) condition_len: usize,
    pub(crate) action_len: usize,
    pub(crate) words: usize,
    pub(crate) care: Vec<u64>,
    pub(crate) value: Vec<u64>,
    pub(crate) action: Vec<u64>,
    pub(crate) strength: Vec<f64>,
    /// B_i of the last auction this classifier took part in (SCS keeps it: the fallback pays it).
    pub(crate) bid: Vec<f64>,
    pub(crate) ebid: Vec<f64>,
    pub(crate) specificity: Vec<u32>,
    pub(crate) n_match: Vec<u64>,
    pub(crate) n_win: Vec<u64>,
    pub(crate) n_rew: Vec<u64>,
    pub(crate) n_pun: Vec<u64>,
    pub(crate) last_match_t: Vec<u64>,
    pub(crate) birth_t: Vec<u64>,
    pub(crate) origin: Vec<Origin>,
}

impl ClassifierStore {
    /// An empty store for conditions of `condition_len` positions and `action_len`-bit actions.
    pub fn new(condition_len: usize, action_len: usize, capacity: usize) -> Self {
        let words = words_for(condition_len);
        ClassifierStore {
            condition_len,
            action_len,
            words,
            care: Vec::with_capacity(capacity * words),
            value: Vec::with_capacity(capacity * words),
            action: Vec::with_capacity(capacity),
            strength: Vec::with_capacity(capacity),
            bid: Vec::with_capacity(capacity),
            ebid: Vec::with_capacity(capacity),
            specificity: Vec::with_capacity(capacity),
            n_match: Vec::with_capacity(capacity),
            n_win: Vec::with_capacity(capacity),
            n_rew: Vec::with_capacity(capacity),
            n_pun: Vec::with_capacity(capacity),
            last_match_t: Vec::with_capacity(capacity),
            birth_t: Vec::with_capacity(capacity),
            origin: Vec::with_capacity(capacity),
        }
    }

    /// Append a classifier with fresh bookkeeping.
    pub fn push(&mut self, new: &NewClassifier) {
        let cond = Condition::from_masks(self.condition_len, new.care, new.value);
        self.care.extend_from_slice(cond.care());
        self.value.extend_from_slice(cond.value());
        self.action
            .push(new.action & condition::low_mask(self.action_len));
        self.strength.push(new.strength);
        self.bid.push(0.0);
        self.ebid.push(0.0);
        self.specificity.push(cond.specificity());
        self.n_match.push(0);
        self.n_win.push(0);
        self.n_rew.push(0);
        self.n_pun.push(0);
        self.last_match_t.push(NEVER);
        self.birth_t.push(new.birth_t);
        self.origin.push(new.origin);
    }

    /// Overwrite row `i` with a new classifier (GA replacement, covering): fresh bookkeeping.
    pub fn replace(&mut self, i: usize, new: &NewClassifier) {
        let w = self.words;
        let len = self.condition_len;
        for k in 0..w {
            let c = new.care[k] & condition::word_mask(len, k);
            self.care[i * w + k] = c;
            self.value[i * w + k] = new.value[k] & c;
        }
        self.action[i] = new.action & condition::low_mask(self.action_len);
        self.strength[i] = new.strength;
        self.bid[i] = 0.0;
        self.ebid[i] = 0.0;
        self.specificity[i] = condition::specificity(&self.care[i * w..(i + 1) * w]);
        self.n_match[i] = 0;
        self.n_win[i] = 0;
        self.n_rew[i] = 0;
        self.n_pun[i] = 0;
        self.last_match_t[i] = NEVER;
        self.birth_t[i] = new.birth_t;
        self.origin[i] = new.origin;
    }

    pub fn len(&self) -> usize {
        self.strength.len()
    }
    pub fn is_empty(&self) -> bool {
        self.strength.is_empty()
    }
    pub fn condition_len(&self) -> usize {
        self.condition_len
    }
    pub fn action_len(&self) -> usize {
        self.action_len
    }
    /// Words per condition.
    pub fn words(&self) -> usize {
        self.words
    }
    pub fn care(&self, i: usize) -> &[u64] {
        &self.care[i * self.words..(i + 1) * self.words]
    }
    pub fn value(&self, i: usize) -> &[u64] {
        &self.value[i * self.words..(i + 1) * self.words]
    }
    pub fn condition(&self, i: usize) -> Condition {
        Condition::from_masks(self.condition_len, self.care(i), self.value(i))
    }
    pub fn action(&self, i: usize) -> u64 {
        self.action[i]
    }
    pub fn actions(&self) -> &[u64] {
        &self.action
    }
    pub fn strength(&self, i: usize) -> f64 {
        self.strength[i]
    }
    pub fn strengths(&self) -> &[f64] {
        &self.strength
    }
    pub fn bids(&self) -> &[f64] {
        &self.bid
    }
    pub fn effective_bids(&self) -> &[f64] {
        &self.ebid
    }
    pub fn specificities(&self) -> &[u32] {
        &self.specificity
    }
    pub fn n_match(&self) -> &[u64] {
        &self.n_match
    }
    pub fn n_win(&self) -> &[u64] {
        &self.n_win
    }
    pub fn n_rew(&self) -> &[u64] {
        &self.n_rew
    }
    pub fn n_pun(&self) -> &[u64] {
        &self.n_pun
    }
    /// Cycle of the last match ([`NEVER`] if none).
    pub fn last_match_t(&self) -> &[u64] {
        &self.last_match_t
    }
    pub fn birth_t(&self) -> &[u64] {
        &self.birth_t
    }
    pub fn origins(&self) -> &[Origin] {
        &self.origin
    }
    pub fn total_strength(&self) -> f64 {
        self.strength.iter().sum()
    }

    /// `cond:action` text of row `i`.
    pub fn rule_string(&self, i: usize) -> String {
        let mut s = String::with_capacity(self.condition_len + self.action_len + 1);
        write_condition(&mut s, self.condition_len, self.care(i), self.value(i));
        s.push(':');
        write_bits(&mut s, self.action_len, self.action[i]);
        s
    }

    /// Whether row `i` matches `message`.
    #[inline]
    pub fn matches(&self, i: usize, message: &[u64]) -> bool {
        condition::matches(self.care(i), self.value(i), message)
    }

    /// The match set of `message` (indices in ascending order) into `out`, which is cleared.
    /// No allocation once `out` has capacity `len()`.
    pub fn match_into(&self, message: &[u64], out: &mut Vec<u32>) {
        assert_eq!(
            message.len(),
            self.words,
            "message has {} words, conditions of {} positions need {}",
            message.len(),
            self.condition_len,
            self.words
        );
        out.clear();
        out.reserve(self.len());
        if self.words == 1 {
            match_single_word(&self.care, &self.value, message[0], out);
        } else {
            let w = self.words;
            for (i, (c, v)) in self
                .care
                .chunks_exact(w)
                .zip(self.value.chunks_exact(w))
                .enumerate()
            {
                if condition::matches(c, v, message) {
                    out.push(i as u32);
                }
            }
        }
    }
}

/// Fast path for conditions of <= 64 positions: a branch-free match bit per classifier, 64 at a
/// time, then only the set bits are visited (match sets are usually small).
fn match_single_word(care: &[u64], value: &[u64], m: u64, out: &mut Vec<u32>) {
    const LANES: usize = 64;
    let mut base = 0u32;
    let mut care_chunks = care.chunks_exact(LANES);
    let mut value_chunks = value.chunks_exact(LANES);
    for (c, v) in (&mut care_chunks).zip(&mut value_chunks) {
        // Pass 1, vectorisable with plain SSE2 u64 ops: does any row of this block match?
        // x == 0  <=>  (x | -x) has its top bit clear.
        let any = c.iter().zip(v).fold(0u64, |acc, (&c, &v)| {
            let x = (m ^ v) & c;
            acc | !(x | x.wrapping_neg())
        }) >> 63;
        if any != 0 {
            let mut bits = 0u64;
            for k in 0..LANES {
                bits |= u64::from((m ^ v[k]) & c[k] == 0) << k;
            }
            push_set_bits(bits, base, out);
        }
        base += LANES as u32;
    }
    let mut bits = 0u64;
    for (k, (&c, &v)) in care_chunks
        .remainder()
        .iter()
        .zip(value_chunks.remainder())
        .enumerate()
    {
        bits |= u64::from((m ^ v) & c == 0) << k;
    }
    push_set_bits(bits, base, out);
}

#[inline]
fn push_set_bits(mut bits: u64, base: u32, out: &mut Vec<u32>) {
    while bits != 0 {
        out.push(base + bits.trailing_zeros());
        bits &= bits - 1;
    }
}
