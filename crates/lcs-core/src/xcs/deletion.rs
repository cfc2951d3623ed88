//! Deletion (Butz & Wilson 2001, DELETE FROM POPULATION / DELETION VOTE): while Σ num > N, a
//! micro-classifier is chosen by roulette on the vote as · num, raised to as · num · F̄ / (F/num)
//! for a classifier with exp > θ_del whose fitness per micro-classifier F/num is below δ · F̄
//! (F̄ = Σ F / Σ num, the population's mean fitness per micro-classifier). The chosen
//! macro-classifier loses one micro-classifier (num − 1) or, with num = 1, its row.

use rand::RngExt;

use super::config::XcsConfig;
use super::population::Population;
use crate::rng::Rng;

/// The row that loses a micro-classifier; `cumulative` is scratch (the running vote sums, so
/// the roulette is a binary search over the same sums a linear walk would form).
pub fn choose_victim(
    pop: &Population,
    cfg: &XcsConfig,
    rng: &mut Rng,
    cumulative: &mut Vec<f64>,
) -> usize {
    let fitness_sum: f64 = pop.fitness.iter().sum();
    let mean_fitness = fitness_sum / pop.numerosity_sum as f64;
    let threshold = cfg.delta * mean_fitness;
    cumulative.clear();
    let mut sum = 0.0;
    for k in 0..pop.len() {
        let num = f64::from(pop.numerosity[k]);
        let mut vote = pop.action_set_size[k] * num;
        // F / num only where the vote reads it (an experienced row), and not divided for num 1
        // (x / 1.0 is x exactly): the same votes without a division per row (docs/DECISIONS.md
        // SP9).
        if pop.experience[k] > cfg.theta_del {
            let micro_fitness = if pop.numerosity[k] == 1 {
                pop.fitness[k]
            } else {
                pop.fitness[k] / num
            };
            if micro_fitness < threshold {
                vote *= mean_fitness / micro_fitness;
            }
        }
        sum += vote;
        cumulative.push(sum);
    }
    let choice = rng.random::<f64>() * sum;
    cumulative
        .partition_point(|&c| c <= choice)
        .min(pop.len() - 1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::seeded;
    use crate::xcs::population::NewMacro;

    #[test]
    fn votes_follow_action_set_size_numerosity_and_low_fitness() {
        let mut pop = Population::new(2, 1, 3);
        for _ in 0..3 {
            pop.push(&NewMacro {
                care: &[0],
                value: &[0],
                action: 0,
                prediction: 0.0,
                error: 0.0,
                fitness: 1.0,
                time_stamp: 0,
            });
        }
        // Row 0: as 1, num 1 (vote 1). Row 1: as 2, num 2 (vote 4), F/num = 0.5.
        // Row 2: as 1, num 1, experienced and F/num = 0.01 < δ F̄ → vote · F̄ / 0.01.
        pop.action_set_size[1] = 2.0;
        pop.numerosity[1] = 2;
        pop.numerosity_sum = 4;
        pop.fitness[2] = 0.01;
        pop.experience[2] = 21;
        let mean = 2.01 / 4.0;
        let votes = [1.0, 4.0, mean / 0.01];
        let total: f64 = votes.iter().sum();
        let mut rng = seeded(5);
        let mut scratch = Vec::new();
        let mut hits = [0u32; 3];
        let n = 200_000;
        let cfg = XcsConfig::default();
        for _ in 0..n {
            hits[choose_victim(&pop, &cfg, &mut rng, &mut scratch)] += 1;
        }
        for k in 0..3 {
            let rate = f64::from(hits[k]) / f64::from(n);
            assert!((rate - votes[k] / total).abs() < 0.005, "row {k}: {rate}");
        }
    }
}
