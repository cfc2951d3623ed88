//! `Population`: XCS's macro-classifiers as a struct of arrays, one row per macro-classifier
//! (Butz & Wilson 2001, "classifier"): condition (care, value masks), action, prediction p,
//! prediction error ε, fitness F, experience, time stamp ts, action-set size estimate as and
//! numerosity num. Σ num is kept as a running total (N bounds it).
//!
//! Conditions are rows of `care` / `value` words as in the strength-based store, matched by the
//! same code (`crate::matching`), with a match index for conditions of ≤ 8 positions. A removed
//! row is replaced by the last one (swap-remove), so the rows stay dense; [`Population::remove`]
//! says which row moved, for the sets that refer to rows.

use serde::{Deserialize, Serialize};

use crate::condition::{self, Condition, words_for, write_bits, write_condition};
use crate::matching::{self, ExactIndex, INDEX_MAX_LEN, MatchIndex};

/// A classifier to insert (covering, GA child, initial rule).
#[derive(Debug, Clone, Copy)]
pub struct NewMacro<'a> {
    pub care: &'a [u64],
    pub value: &'a [u64],
    pub action: u64,
    pub prediction: f64,
    pub error: f64,
    pub fitness: f64,
    pub time_stamp: u64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Population {
    pub(crate) condition_len: usize,
    pub(crate) action_len: usize,
    pub(crate) words: usize,
    pub(crate) care: Vec<u64>,
    pub(crate) value: Vec<u64>,
    pub(crate) action: Vec<u64>,
    /// p, the payoff prediction.
    pub(crate) prediction: Vec<f64>,
    /// ε, the mean absolute error of p.
    pub(crate) error: Vec<f64>,
    /// F, the macro-classifier's fitness (num micro-classifiers' share of relative accuracy).
    pub(crate) fitness: Vec<f64>,
    /// exp, the number of updates.
    pub(crate) experience: Vec<u64>,
    /// ts, the time of the last GA in an action set holding the classifier.
    pub(crate) time_stamp: Vec<u64>,
    /// as, the mean size (Σ num) of the action sets it belonged to.
    pub(crate) action_set_size: Vec<f64>,
    pub(crate) numerosity: Vec<u32>,
    /// Number of # positions (subsumption compares generality).
    pub(crate) generality: Vec<u32>,
    /// Σ num over the rows.
    pub(crate) numerosity_sum: u64,
    #[serde(skip)]
    index: MatchIndex,
    /// For conditions too long for `index`: the exact-match index (rebuilt on demand).
    #[serde(skip)]
    exact: ExactIndex,
}

impl Population {
    /// An empty population with room for `capacity` macro-classifiers.
    pub fn new(condition_len: usize, action_len: usize, capacity: usize) -> Self {
        let words = words_for(condition_len);
        Population {
            condition_len,
            action_len,
            words,
            care: Vec::with_capacity(capacity * words),
            value: Vec::with_capacity(capacity * words),
            action: Vec::with_capacity(capacity),
            prediction: Vec::with_capacity(capacity),
            error: Vec::with_capacity(capacity),
            fitness: Vec::with_capacity(capacity),
            experience: Vec::with_capacity(capacity),
            time_stamp: Vec::with_capacity(capacity),
            action_set_size: Vec::with_capacity(capacity),
            numerosity: Vec::with_capacity(capacity),
            generality: Vec::with_capacity(capacity),
            numerosity_sum: 0,
            index: MatchIndex::default(),
            exact: ExactIndex::default(),
        }
    }

    /// Number of macro-classifiers (rows).
    pub fn len(&self) -> usize {
        self.action.len()
    }
    pub fn is_empty(&self) -> bool {
        self.action.is_empty()
    }
    /// Σ num, the number of micro-classifiers.
    pub fn numerosity_sum(&self) -> u64 {
        self.numerosity_sum
    }
    pub fn condition_len(&self) -> usize {
        self.condition_len
    }
    pub fn action_len(&self) -> usize {
        self.action_len
    }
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
    pub fn actions(&self) -> &[u64] {
        &self.action
    }
    pub fn predictions(&self) -> &[f64] {
        &self.prediction
    }
    pub fn errors(&self) -> &[f64] {
        &self.error
    }
    pub fn fitnesses(&self) -> &[f64] {
        &self.fitness
    }
    pub fn experiences(&self) -> &[u64] {
        &self.experience
    }
    pub fn time_stamps(&self) -> &[u64] {
        &self.time_stamp
    }
    pub fn action_set_sizes(&self) -> &[f64] {
        &self.action_set_size
    }
    pub fn numerosities(&self) -> &[u32] {
        &self.numerosity
    }
    /// Number of # positions per row.
    pub fn generalities(&self) -> &[u32] {
        &self.generality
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

    fn indexable(&self) -> bool {
        self.condition_len <= INDEX_MAX_LEN
    }

    /// Build the match index if the conditions are short and it is not current (after
    /// deserialization). Room for twice the rows, so that the population can grow to that
    /// without a rebuild.
    pub(crate) fn ensure_index(&mut self) {
        if self.indexable() {
            if !self.index.covers(self.len()) {
                let blocks = (2 * self.len().max(64)).div_ceil(64);
                self.index
                    .rebuild(self.condition_len, &self.care, &self.value, blocks);
            }
        } else {
            let capacity = self.action.capacity();
            self.exact.ensure_covers(
                self.condition_len,
                self.words,
                &self.care,
                &self.value,
                capacity,
            );
        }
    }

    /// The match set of `message` (ascending rows) into `out`, which is cleared.
    #[inline]
    pub fn match_into(&self, message: &[u64], out: &mut Vec<u32>) {
        let index = (self.indexable() && self.index.covers(self.len())).then_some(&self.index);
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

    /// Append a macro-classifier of numerosity 1 (exp 0, as 1); returns its row.
    pub fn push(&mut self, new: &NewMacro) -> usize {
        let i = self.len();
        let len = self.condition_len;
        let mut specific = 0;
        for k in 0..self.words {
            let c = new.care[k] & condition::word_mask(len, k);
            self.care.push(c);
            self.value.push(new.value[k] & c);
            specific += c.count_ones();
        }
        self.action
            .push(new.action & condition::low_mask(self.action_len));
        self.prediction.push(new.prediction);
        self.error.push(new.error);
        self.fitness.push(new.fitness);
        self.experience.push(0);
        self.time_stamp.push(new.time_stamp);
        self.action_set_size.push(1.0);
        self.numerosity.push(1);
        self.generality.push(len as u32 - specific);
        self.numerosity_sum += 1;
        if self.indexable() {
            if self.index.covers(i) && self.index.blocks * 64 > i {
                self.index.rows += 1;
                self.index.set_row(i, self.care[i], self.value[i]);
            } else {
                self.ensure_index();
            }
        } else if self.exact.covers(i) {
            self.exact.push(len, self.words, &self.care, &self.value);
        }
        i
    }

    /// Remove row `i` (its num micro-classifiers with it); the last row moves into `i`.
    /// Returns the old row number of the moved classifier (`None` if `i` was the last row).
    pub fn remove(&mut self, i: usize) -> Option<usize> {
        let last = self.len() - 1;
        let w = self.words;
        self.numerosity_sum -= u64::from(self.numerosity[i]);
        let exact = self.exact.covers(last + 1);
        if exact {
            let len = self.condition_len;
            let row = |k: usize| {
                (
                    &self.care[k * w..(k + 1) * w],
                    &self.value[k * w..(k + 1) * w],
                )
            };
            let (c, v) = row(i);
            self.exact.unlink(len, i, c, v);
            if i != last {
                let (c, v) = row(last);
                self.exact.unlink(len, last, c, v);
            }
        }
        if i != last {
            self.care.copy_within(last * w..(last + 1) * w, i * w);
            self.value.copy_within(last * w..(last + 1) * w, i * w);
        }
        self.care.truncate(last * w);
        self.value.truncate(last * w);
        self.action.swap_remove(i);
        self.prediction.swap_remove(i);
        self.error.swap_remove(i);
        self.fitness.swap_remove(i);
        self.experience.swap_remove(i);
        self.time_stamp.swap_remove(i);
        self.action_set_size.swap_remove(i);
        self.numerosity.swap_remove(i);
        self.generality.swap_remove(i);
        if self.indexable() && self.index.covers(last + 1) {
            if i != last {
                self.index.set_row(i, self.care[i], self.value[i]);
            }
            self.index.clear_row(last);
            self.index.rows = last;
        }
        if exact {
            self.exact.pop();
            if i != last {
                let (c, v) = (
                    &self.care[i * w..(i + 1) * w],
                    &self.value[i * w..(i + 1) * w],
                );
                self.exact.link(self.condition_len, i, c, v);
            }
        }
        (i != last).then_some(last)
    }

    /// Row of a classifier with exactly this condition and action, if any.
    pub fn find_identical(&self, care: &[u64], value: &[u64], action: u64) -> Option<usize> {
        let w = self.words;
        if w == 1 {
            let (c0, v0) = (care[0], value[0]);
            return self
                .care
                .iter()
                .zip(&self.value)
                .zip(&self.action)
                .position(|((&c, &v), &a)| c == c0 && v == v0 && a == action);
        }
        (0..self.len()).find(|&i| {
            self.action[i] == action
                && &self.care[i * w..(i + 1) * w] == care
                && &self.value[i * w..(i + 1) * w] == value
        })
    }

    /// Whether condition `g` (row) is more general than the condition (care, value): it has
    /// more # positions and every specific position of `g` is specific and equal in the other
    /// (Butz & Wilson 2001, IS MORE GENERAL).
    pub fn is_more_general(&self, g: usize, care: &[u64], value: &[u64]) -> bool {
        let gen_other = self.condition_len as u32 - condition::specificity(care);
        if self.generality[g] <= gen_other {
            return false;
        }
        self.care(g)
            .iter()
            .zip(self.value(g))
            .zip(care.iter().zip(value))
            .all(|((&cg, &vg), (&c, &v))| cg & !c == 0 && (vg ^ v) & cg == 0)
    }

    /// Check the invariants (tests, checkpoints): column lengths, canonical conditions, Σ num.
    pub fn check(&self) -> Result<(), String> {
        let n = self.len();
        let w = self.words;
        let cols = [
            self.prediction.len(),
            self.error.len(),
            self.fitness.len(),
            self.experience.len(),
            self.time_stamp.len(),
            self.action_set_size.len(),
            self.numerosity.len(),
            self.generality.len(),
        ];
        if cols.iter().any(|&l| l != n) || self.care.len() != n * w || self.value.len() != n * w {
            return Err("population columns of different lengths".into());
        }
        if w != words_for(self.condition_len) {
            return Err(format!(
                "{w} words per condition, {} positions need {}",
                self.condition_len,
                words_for(self.condition_len)
            ));
        }
        let sum: u64 = self.numerosity.iter().map(|&k| u64::from(k)).sum();
        if sum != self.numerosity_sum {
            return Err(format!(
                "numerosity sum {} but the rows hold {sum}",
                self.numerosity_sum
            ));
        }
        for i in 0..n {
            if self.numerosity[i] == 0 {
                return Err(format!("row {i} has numerosity 0"));
            }
            let spec = condition::specificity(self.care(i));
            if self.generality[i] != self.condition_len as u32 - spec {
                return Err(format!("row {i}: generality column out of date"));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use rand::RngExt;

    use super::*;
    use crate::rng::seeded;

    /// The exact-match index answers as the scan does through pushes, swap-removes (the moved
    /// row is relinked) and deserialization, with equal keys, colliding keys and a few # rows.
    #[test]
    fn exact_index_follows_push_remove_and_deserialization() {
        let mut rng = seeded(11);
        for len in [12, 64, 100] {
            let words = words_for(len);
            let key = |k: u64| -> Vec<u64> {
                (0..words)
                    .map(|w| {
                        k.wrapping_mul(0x9E37_79B9_7F4A_7C15)
                            .rotate_left(w as u32 * 7)
                    })
                    .collect()
            };
            let messages: Vec<Vec<u64>> = (0..10).map(key).collect();
            let mut pop = Population::new(len, 2, 8);
            let push = |pop: &mut Population, rng: &mut crate::rng::Rng| {
                let value = key(rng.random_range(0..8));
                let care: Vec<u64> = if rng.random::<f64>() < 0.05 {
                    (0..words).map(|_| rng.random()).collect()
                } else {
                    vec![u64::MAX; words]
                };
                pop.push(&NewMacro {
                    care: &care,
                    value: &value,
                    action: rng.random_range(0..4),
                    prediction: 0.0,
                    error: 0.0,
                    fitness: 0.0,
                    time_stamp: 0,
                });
            };
            let check = |pop: &Population, what: &str| {
                let mut out = Vec::new();
                for m in &messages {
                    pop.match_into(m, &mut out);
                    let scan: Vec<u32> = (0..pop.len() as u32)
                        .filter(|&i| pop.matches(i as usize, m))
                        .collect();
                    assert_eq!(out, scan, "{len} {what}");
                }
            };
            pop.ensure_index();
            for _ in 0..200 {
                push(&mut pop, &mut rng);
            }
            assert!(pop.exact.worth_it(pop.len()));
            check(&pop, "push");
            for n in 0..400 {
                if rng.random::<bool>() || pop.len() < 10 {
                    push(&mut pop, &mut rng);
                } else {
                    let i = rng.random_range(0..pop.len());
                    pop.remove(i);
                }
                if n % 23 == 0 {
                    check(&pop, "push / remove");
                }
            }
            let last = pop.len() - 1;
            pop.remove(last);
            check(&pop, "remove the last row");
            let mut back: Population =
                postcard::from_bytes(&postcard::to_stdvec(&pop).unwrap()).unwrap();
            assert!(!back.exact.covers(back.len()));
            check(&back, "deserialized, scanned");
            back.ensure_index();
            back.remove(0);
            push(&mut back, &mut rng);
            check(&back, "rebuilt");
        }
    }
}
