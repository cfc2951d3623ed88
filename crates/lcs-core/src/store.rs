//! `ClassifierStore`: the population as a struct of arrays, one row per classifier (DESIGN B8).
//!
//! Conditions are stored contiguously: row `i` owns words `i*W .. (i+1)*W` of `care` and `value`
//! (W = `words_for(condition_len)`), so matching one message is one linear pass over two arrays.
//! Short conditions (at most [`INDEX_MAX_LEN`] positions, as the robot's 4- and 2-bit LCSs have)
//! also keep a match index (`crate::matching`): the match set of every possible message as a bit
//! set, so matching reads |M| set bits instead of testing every row.

use serde::{Deserialize, Serialize};

use crate::condition::{self, Condition, words_for, write_bits, write_condition};
pub use crate::matching::INDEX_MAX_LEN;
use crate::matching::{self, ExactIndex, MatchIndex};

/// Where a classifier came from (bookkeeping of DESIGN B8).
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
    /// Serial number of the classifier in this row (unique over the run; a row that is
    /// overwritten gets a new one), so that records of past wins can tell whether they still
    /// refer to the same classifier.
    pub(crate) id: Vec<u64>,
    pub(crate) next_id: u64,
    // Columns of the enhancements (B11-B18): allocated with the row, touched only by the
    // strategy that needs them, so the standard hot loop never reads them.
    /// ρ_i, EWMA of punishment when i wins (B11).
    pub(crate) rho: Vec<f64>,
    /// Var_i, EWMA of the squared payoff surprise (payoff − B_i)² (DH-D, B18).
    pub(crate) variance: Vec<f64>,
    /// Sign of the last reinforcement i received as winner: −1, 0 (none yet, or r = 0), +1 (B12).
    pub(crate) last_sign: Vec<i8>,
    /// Wins and rewarded wins among the last `recent` iterations (DH-E protection, B18).
    pub(crate) recent_wins: Vec<u16>,
    pub(crate) recent_rewarded: Vec<u16>,
    /// Win history ring buffers H_i (B17), `history_window` slots per row: the message of each
    /// win (`words` words per slot) and sign(r). Empty unless the oscillation remedy is on.
    pub(crate) history_window: usize,
    pub(crate) hist_msg: Vec<u64>,
    pub(crate) hist_sign: Vec<i8>,
    /// Number of valid slots (≤ window) and the next slot to write.
    pub(crate) hist_len: Vec<u8>,
    pub(crate) hist_head: Vec<u8>,
    #[serde(skip)]
    index: MatchIndex,
    /// For conditions too long for `index`: the exact-match index (built by
    /// [`ClassifierStore::ensure_exact_index`]).
    #[serde(skip)]
    exact: ExactIndex,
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
            id: Vec::with_capacity(capacity),
            next_id: 0,
            rho: Vec::with_capacity(capacity),
            variance: Vec::with_capacity(capacity),
            last_sign: Vec::with_capacity(capacity),
            recent_wins: Vec::with_capacity(capacity),
            recent_rewarded: Vec::with_capacity(capacity),
            history_window: 0,
            hist_msg: Vec::new(),
            hist_sign: Vec::new(),
            hist_len: Vec::with_capacity(capacity),
            hist_head: Vec::with_capacity(capacity),
            index: MatchIndex::default(),
            exact: ExactIndex::default(),
        }
    }

    /// Give every row a win-history ring buffer of `window` slots (B17; `window` ≤ 255).
    /// Call before pushing rows; the columns are then allocated once, with the rows.
    pub fn enable_history(&mut self, window: usize) {
        assert!(
            (1..=255).contains(&window),
            "history window {window}: expected 1..=255"
        );
        self.history_window = window;
        let n = self.len();
        self.hist_msg = vec![0; n * window * self.words];
        self.hist_sign = vec![0; n * window];
        self.hist_msg
            .reserve(self.strength.capacity().saturating_sub(n) * window * self.words);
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
        self.id.push(self.next_id);
        self.next_id += 1;
        self.rho.push(0.0);
        self.variance.push(0.0);
        self.last_sign.push(0);
        self.recent_wins.push(0);
        self.recent_rewarded.push(0);
        let h = self.history_window;
        self.hist_msg
            .resize(self.hist_msg.len() + h * self.words, 0);
        self.hist_sign.resize(self.hist_sign.len() + h, 0);
        self.hist_len.push(0);
        self.hist_head.push(0);
        if self.indexable() {
            if self.index.rows + 1 == self.len() && self.index.blocks == self.len().div_ceil(64) {
                self.index.rows += 1;
                self.index_row(self.len() - 1);
            } else {
                self.rebuild_match_index();
            }
        } else if self.exact.covers(self.len() - 1) {
            self.exact
                .push(self.condition_len, self.words, &self.care, &self.value);
        }
    }

    /// Overwrite row `i` with a new classifier (GA replacement, covering): fresh bookkeeping.
    pub fn replace(&mut self, i: usize, new: &NewClassifier) {
        let w = self.words;
        let len = self.condition_len;
        let exact = self.exact.covers(self.len());
        if exact {
            let (c, v) = (
                &self.care[i * w..(i + 1) * w],
                &self.value[i * w..(i + 1) * w],
            );
            self.exact.unlink(len, i, c, v);
        }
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
        self.id[i] = self.next_id;
        self.next_id += 1;
        self.rho[i] = 0.0;
        self.variance[i] = 0.0;
        self.last_sign[i] = 0;
        self.recent_wins[i] = 0;
        self.recent_rewarded[i] = 0;
        self.hist_len[i] = 0;
        self.hist_head[i] = 0;
        if self.indexed() {
            self.index_row(i);
        }
        if exact {
            let (c, v) = (
                &self.care[i * w..(i + 1) * w],
                &self.value[i * w..(i + 1) * w],
            );
            self.exact.link(len, i, c, v);
        }
    }

    /// Build the [`ExactIndex`] if the conditions are too long for the [`MatchIndex`] and it
    /// is not current (first step, after deserialization).
    pub(crate) fn ensure_exact_index(&mut self) {
        if !self.indexable() {
            let capacity = self.strength.capacity();
            self.exact.ensure_covers(
                self.condition_len,
                self.words,
                &self.care,
                &self.value,
                capacity,
            );
        }
    }

    /// Whether conditions are short enough for a [`MatchIndex`].
    fn indexable(&self) -> bool {
        self.condition_len <= INDEX_MAX_LEN
    }

    /// Whether the [`MatchIndex`] is built and current.
    fn indexed(&self) -> bool {
        self.indexable() && self.index.rows == self.len()
    }

    /// (Re)build the [`MatchIndex`] from the conditions (after deserialization; a no-op for
    /// conditions longer than [`INDEX_MAX_LEN`]).
    pub fn rebuild_match_index(&mut self) {
        if !self.indexable() {
            return;
        }
        let blocks = self.len().div_ceil(64);
        self.index
            .rebuild(self.condition_len, &self.care, &self.value, blocks);
    }

    /// Set row `i`'s bit in the bit set of each message its condition matches, clear it in
    /// the others.
    fn index_row(&mut self, i: usize) {
        self.index.set_row(i, self.care[i], self.value[i]);
    }

    /// Record a win of row `i` on `message` with reinforcement sign `sign` in its ring buffer.
    pub(crate) fn push_history(&mut self, i: usize, message: &[u64], sign: i8) {
        let (h, w) = (self.history_window, self.words);
        let slot = usize::from(self.hist_head[i]);
        let at = (i * h + slot) * w;
        self.hist_msg[at..at + w].copy_from_slice(&message[..w]);
        self.hist_sign[i * h + slot] = sign;
        self.hist_head[i] = ((slot + 1) % h) as u8;
        self.hist_len[i] = (usize::from(self.hist_len[i]) + 1).min(h) as u8;
    }

    /// The valid history slots of row `i` as (message, sign) pairs, in no particular order.
    pub fn history(&self, i: usize) -> impl Iterator<Item = (&[u64], i8)> + '_ {
        let (h, w) = (self.history_window, self.words);
        (0..usize::from(self.hist_len.get(i).copied().unwrap_or(0))).map(move |slot| {
            let at = (i * h + slot) * w;
            (&self.hist_msg[at..at + w], self.hist_sign[i * h + slot])
        })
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
    /// Serial numbers of the classifiers in the rows.
    pub fn ids(&self) -> &[u64] {
        &self.id
    }
    /// ρ_i of the enhanced bid tax (B11).
    pub fn rho(&self) -> &[f64] {
        &self.rho
    }
    /// Payoff variance of variance-sensitive bidding (DH-D).
    pub fn variances(&self) -> &[f64] {
        &self.variance
    }
    /// Sign of each classifier's last reinforcement as winner (B12 gate).
    pub fn last_signs(&self) -> &[i8] {
        &self.last_sign
    }
    /// Wins in the recent window of DH-E (maintained only under `subset_priority`).
    pub fn recent_wins(&self) -> &[u16] {
        &self.recent_wins
    }
    pub fn recent_rewarded(&self) -> &[u16] {
        &self.recent_rewarded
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
        let index = self.indexed().then_some(&self.index);
        let exact = self.exact.worth_it(self.len()).then_some(&self.exact);
        matching::match_into(
            self.condition_len,
            self.words,
            self.len(),
            &self.care,
            &self.value,
            index,
            exact,
            message,
            out,
        );
    }
}

#[cfg(test)]
mod tests {
    use rand::RngExt;

    use super::*;
    use crate::rng::seeded;

    fn random_row(rng: &mut crate::rng::Rng, len: usize) -> (u64, u64) {
        let care = rng.random::<u64>() & rng.random::<u64>() & condition::low_mask(len);
        (care, rng.random::<u64>() & care)
    }

    fn push_random(store: &mut ClassifierStore, rng: &mut crate::rng::Rng) {
        let (care, value) = random_row(rng, store.condition_len);
        store.push(&NewClassifier {
            care: &[care],
            value: &[value],
            action: 0,
            strength: 1.0,
            origin: Origin::Initial,
            birth_t: 0,
        });
    }

    /// The match set by testing every row (the path without an index).
    fn scanned(store: &ClassifierStore, m: u64) -> Vec<u32> {
        (0..store.len() as u32)
            .filter(|&i| store.matches(i as usize, &[m]))
            .collect()
    }

    fn assert_index_matches_scan(store: &ClassifierStore, what: &str) {
        let mut out = Vec::new();
        for m in 0..1u64 << store.condition_len {
            // Bits beyond the condition length are ignored.
            store.match_into(&[m | 1 << 60], &mut out);
            assert_eq!(out, scanned(store, m), "{what}: message {m:b}");
        }
    }

    #[test]
    fn match_index_follows_push_replace_and_deserialization() {
        let mut rng = seeded(3);
        for len in [1, 2, 4, 8] {
            let mut store = ClassifierStore::new(len, 2, 0);
            assert_index_matches_scan(&store, "empty");
            // Pushes across several 64-row blocks.
            for n in 0..150 {
                push_random(&mut store, &mut rng);
                if n % 37 == 0 || n == 63 || n == 64 {
                    assert_index_matches_scan(&store, "push");
                }
            }
            assert!(store.indexed());
            for _ in 0..200 {
                let i = rng.random_range(0..store.len());
                let (care, value) = random_row(&mut rng, len);
                store.replace(
                    i,
                    &NewClassifier {
                        care: &[care],
                        value: &[value],
                        action: 1,
                        strength: 2.0,
                        origin: Origin::Ga,
                        birth_t: 5,
                    },
                );
            }
            assert_index_matches_scan(&store, "replace");
            // Deserialized: no index, the scan answers; replaces keep working; rebuild.
            let bytes = postcard::to_stdvec(&store).unwrap();
            let mut back: ClassifierStore = postcard::from_bytes(&bytes).unwrap();
            assert!(!back.indexed());
            assert_eq!(back, store);
            assert_index_matches_scan(&back, "deserialized");
            let (care, value) = random_row(&mut rng, len);
            back.replace(
                0,
                &NewClassifier {
                    care: &[care],
                    value: &[value],
                    action: 0,
                    strength: 1.0,
                    origin: Origin::Cover,
                    birth_t: 9,
                },
            );
            back.rebuild_match_index();
            assert!(back.indexed());
            assert_index_matches_scan(&back, "rebuilt");
            push_random(&mut back, &mut rng);
            assert_index_matches_scan(&back, "push after rebuild");
        }
    }

    #[test]
    fn long_conditions_are_scanned() {
        let mut rng = seeded(4);
        let mut store = ClassifierStore::new(INDEX_MAX_LEN + 1, 1, 10);
        for _ in 0..10 {
            push_random(&mut store, &mut rng);
        }
        assert!(!store.indexed());
        assert_index_matches_scan(&store, "scan");
    }

    /// A condition of `len` positions over `words` words: fully specific with a value drawn
    /// from 8 (so that chains hold equal and colliding keys), or random with #s.
    fn exact_row(rng: &mut crate::rng::Rng, len: usize, general: bool) -> (Vec<u64>, Vec<u64>) {
        let words = words_for(len);
        let pick: u64 = rng.random_range(0..8);
        let care: Vec<u64> = (0..words)
            .map(|k| {
                let m = condition::word_mask(len, k);
                if general { rng.random::<u64>() & m } else { m }
            })
            .collect();
        let value = (0..words)
            .map(|k| {
                pick.wrapping_mul(0x9E37_79B9_7F4A_7C15)
                    .rotate_left(k as u32)
                    & care[k]
            })
            .collect();
        (care, value)
    }

    fn assert_exact_matches_scan(store: &ClassifierStore, messages: &[Vec<u64>], what: &str) {
        let mut out = Vec::new();
        for m in messages {
            store.match_into(m, &mut out);
            let scan: Vec<u32> = (0..store.len() as u32)
                .filter(|&i| store.matches(i as usize, m))
                .collect();
            assert_eq!(out, scan, "{what}");
        }
    }

    #[test]
    fn exact_index_follows_push_replace_and_deserialization() {
        let mut rng = seeded(7);
        for len in [12, 64, 100] {
            let words = words_for(len);
            // The 8 keys, with bits beyond the condition set (ignored), and a random message.
            let mut messages: Vec<Vec<u64>> = (0..8)
                .map(|_| {
                    let (_, v) = exact_row(&mut rng, len, false);
                    v.iter().map(|&w| w | 1 << 63).collect()
                })
                .collect();
            for _ in 0..8 {
                let (c, v) = exact_row(&mut rng, len, false);
                messages.push(v.into_iter().zip(c).map(|(v, c)| v | !c).collect());
            }
            messages.push((0..words).map(|_| rng.random()).collect());
            let mut store = ClassifierStore::new(len, 2, 4);
            let row = |store: &mut ClassifierStore, rng: &mut crate::rng::Rng, i: Option<usize>| {
                let general = rng.random::<f64>() < 0.05;
                let (care, value) = exact_row(rng, len, general);
                let new = NewClassifier {
                    care: &care,
                    value: &value,
                    action: 0,
                    strength: 1.0,
                    origin: Origin::Cover,
                    birth_t: 0,
                };
                match i {
                    Some(i) => store.replace(i, &new),
                    None => store.push(&new),
                }
            };
            store.ensure_exact_index();
            // Pushes past the first bucket array (rebuilds), then replacements.
            for n in 0..300 {
                row(&mut store, &mut rng, None);
                if n % 37 == 0 {
                    assert_exact_matches_scan(&store, &messages, "push");
                }
            }
            assert!(store.exact.worth_it(store.len()), "{len}: few # rows");
            for n in 0..300 {
                let i = rng.random_range(0..store.len());
                row(&mut store, &mut rng, Some(i));
                if n % 37 == 0 {
                    assert_exact_matches_scan(&store, &messages, "replace");
                }
            }
            assert_exact_matches_scan(&store, &messages, "replace");
            let mut back: ClassifierStore =
                postcard::from_bytes(&postcard::to_stdvec(&store).unwrap()).unwrap();
            assert!(!back.exact.covers(back.len()));
            assert_exact_matches_scan(&back, &messages, "deserialized, scanned");
            back.ensure_exact_index();
            assert_exact_matches_scan(&back, &messages, "rebuilt");
            row(&mut back, &mut rng, None);
            row(&mut back, &mut rng, Some(3));
            assert_exact_matches_scan(&back, &messages, "push after rebuild");
        }
    }
}
