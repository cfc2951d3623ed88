//! The GA's operators (Butz & Wilson 2001, RUN GA, SELECT OFFSPRING, APPLY CROSSOVER, APPLY
//! MUTATION). The call itself (trigger, children, subsumption, insertion, deletion) is
//! `Xcs::run_ga`, which owns the sets the deletions must keep consistent.

use rand::RngExt;

use super::config::{Crossover, Selection};
use super::population::Population;
use crate::condition::{low_mask, word_mask, words_for};
use crate::rng::Rng;

/// Whether the GA is due in `set`: t − Σ ts · num / Σ num > θ_GA.
pub fn due(pop: &Population, set: &[u32], t: u64, theta_ga: u64) -> bool {
    let (mut ts_sum, mut num_sum) = (0.0, 0.0);
    for &k in set {
        let num = f64::from(pop.numerosity[k as usize]);
        ts_sum += pop.time_stamp[k as usize] as f64 * num;
        num_sum += num;
    }
    num_sum > 0.0 && t as f64 - ts_sum / num_sum > theta_ga as f64
}

/// A parent from `set` (non-empty).
pub fn select(pop: &Population, set: &[u32], selection: Selection, rng: &mut Rng) -> usize {
    match selection {
        Selection::Roulette {} => {
            let sum: f64 = set.iter().map(|&k| pop.fitness[k as usize]).sum();
            let choice = rng.random::<f64>() * sum;
            let mut acc = 0.0;
            for &k in set {
                acc += pop.fitness[k as usize];
                if acc > choice {
                    return k as usize;
                }
            }
            *set.last().expect("a non-empty set") as usize
        }
        Selection::Tournament { tau } => loop {
            // A macro-classifier enters if any of its num micro-classifiers does:
            // probability 1 − (1 − τ)^num; the entrant of highest F/num wins.
            let mut best: Option<(usize, f64)> = None;
            for &k in set {
                let k = k as usize;
                let num = pop.numerosity[k];
                let enter = 1.0 - (1.0 - tau).powi(num as i32);
                if rng.random::<f64>() < enter {
                    let f = pop.fitness[k] / f64::from(num);
                    if best.is_none_or(|(_, bf)| f > bf) {
                        best = Some((k, f));
                    }
                }
            }
            if let Some((k, _)) = best {
                return k;
            }
        },
    }
}

/// Mask (per word) of the positions `from..to` (0-based from the left) of a `len`-position
/// condition: integer bits `len − to .. len − from`.
fn span_mask(len: usize, from: usize, to: usize, w: usize) -> u64 {
    let (lo, hi) = (len - to, len - from);
    let (base, end) = (64 * w, 64 * w + 64);
    let (lo, hi) = (lo.clamp(base, end), hi.clamp(base, end));
    if lo >= hi {
        return 0;
    }
    let width = hi - lo;
    low_mask(width) << (lo - base)
}

/// Cross the conditions of two children (`words` words each) in place.
pub fn crossover(
    kind: Crossover,
    len: usize,
    rng: &mut Rng,
    (care1, value1): (&mut [u64], &mut [u64]),
    (care2, value2): (&mut [u64], &mut [u64]),
) {
    let (from, to) = match kind {
        Crossover::Uniform {} => (0, 0),
        Crossover::OnePoint {} => (rng.random_range(0..=len), len),
        Crossover::TwoPoint {} => {
            let x = rng.random_range(0..=len);
            let y = rng.random_range(0..=len);
            (x.min(y), x.max(y))
        }
    };
    for w in 0..words_for(len) {
        let mask = match kind {
            Crossover::Uniform {} => rng.random::<u64>() & word_mask(len, w),
            _ => span_mask(len, from, to, w),
        };
        let dc = (care1[w] ^ care2[w]) & mask;
        care1[w] ^= dc;
        care2[w] ^= dc;
        let dv = (value1[w] ^ value2[w]) & mask;
        value1[w] ^= dv;
        value2[w] ^= dv;
    }
}

/// Niche mutation: each position with probability μ toggles between # and σ's bit, so the
/// child still matches σ; then the action, with probability `mu_action` (the paper: μ), becomes another action.
#[allow(clippy::too_many_arguments)]
pub fn mutate(
    len: usize,
    mu: f64,
    mu_action: f64,
    message: &[u64],
    n_actions: u64,
    rng: &mut Rng,
    care: &mut [u64],
    value: &mut [u64],
    action: &mut u64,
) {
    if mu > 0.0 {
        for w in 0..words_for(len) {
            let used = (len - 64 * w).min(64);
            let mut m = 0u64;
            for b in 0..used {
                if rng.random::<f64>() < mu {
                    m |= 1 << b;
                }
            }
            if m != 0 {
                let c = care[w];
                care[w] = c ^ m;
                value[w] = (value[w] & !m) | (message[w] & m & !c);
            }
        }
    }
    if mu_action > 0.0 && rng.random::<f64>() < mu_action {
        let other = rng.random_range(0..n_actions - 1);
        *action = if other >= *action { other + 1 } else { other };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::condition::{self, Condition};
    use crate::rng::seeded;

    #[test]
    fn span_masks_cover_positions_from_the_left() {
        // len 6: positions 1..3 (0-based 1..3) = integer bits 3, 4.
        assert_eq!(span_mask(6, 1, 3, 0), 0b011000);
        assert_eq!(span_mask(6, 0, 6, 0), 0b111111);
        assert_eq!(span_mask(6, 2, 2, 0), 0);
        // len 70: position 0 is bit 69 (word 1 bit 5); positions 0..10 = bits 60..70.
        assert_eq!(span_mask(70, 0, 10, 1), 0b111111);
        assert_eq!(span_mask(70, 0, 10, 0), 0xF << 60);
    }

    #[test]
    fn two_point_crossover_swaps_one_segment() {
        let mut rng = seeded(2);
        for _ in 0..200 {
            let a = Condition::parse("0000000000").unwrap();
            let b = Condition::parse("1111111111").unwrap();
            let (mut c1, mut v1) = (a.care().to_vec(), a.value().to_vec());
            let (mut c2, mut v2) = (b.care().to_vec(), b.value().to_vec());
            crossover(
                Crossover::TwoPoint {},
                10,
                &mut rng,
                (&mut c1, &mut v1),
                (&mut c2, &mut v2),
            );
            let s1 = Condition::from_masks(10, &c1, &v1).to_string();
            let s2 = Condition::from_masks(10, &c2, &v2).to_string();
            // The children are complements, and child 1's ones form one contiguous block.
            assert!(s1.bytes().zip(s2.bytes()).all(|(x, y)| x != y), "{s1} {s2}");
            let trimmed = s1.trim_matches('0');
            assert!(trimmed.bytes().all(|c| c == b'1'), "{s1}");
        }
    }

    #[test]
    fn niche_mutation_keeps_the_child_matching() {
        let mut rng = seeded(3);
        let len = 20;
        for i in 0..2_000u64 {
            let msg = [i.wrapping_mul(0x2545_F491_4F6C_DD1D) & low_mask(len)];
            let mut care = [rng.random::<u64>() & low_mask(len)];
            let mut value = [msg[0] & care[0]];
            let mut action = i % 4;
            mutate(
                len,
                0.3,
                0.3,
                &msg,
                4,
                &mut rng,
                &mut care,
                &mut value,
                &mut action,
            );
            assert!(condition::matches(&care, &value, &msg));
            assert_eq!(value[0] & !care[0], 0);
            assert!(action < 4);
        }
    }

    #[test]
    fn action_mutation_picks_another_action() {
        let mut rng = seeded(4);
        let (mut care, mut value) = ([0u64], [0u64]);
        let mut counts = [0u32; 4];
        for _ in 0..4_000 {
            let mut action = 2;
            mutate(
                3,
                1.0,
                1.0,
                &[0],
                4,
                &mut rng,
                &mut care,
                &mut value,
                &mut action,
            );
            counts[action as usize] += 1;
        }
        assert_eq!(counts[2], 0);
        assert!(counts.iter().enumerate().all(|(a, &c)| a == 2 || c > 1_200));
    }

    #[test]
    fn action_mutation_rate_zero_keeps_the_action() {
        let mut rng = seeded(5);
        let (mut care, mut value) = ([0u64], [0u64]);
        let mut generalised = 0;
        for _ in 0..200 {
            let mut action = 1;
            care[0] = 0b111;
            mutate(
                3,
                1.0,
                0.0,
                &[0b101],
                4,
                &mut rng,
                &mut care,
                &mut value,
                &mut action,
            );
            assert_eq!(action, 1);
            generalised += (care[0] == 0) as u32;
        }
        // μ = 1 still toggles every position of the condition.
        assert_eq!(generalised, 200);
    }
}
