//! The planner oracle on generated layouts (issue 19's "Must show"): for each of N seeds, a
//! layout from `sim2d::generate` (default ranges), phase C alone for 5,000 iterations with every
//! slot the oracle under the geodesic judge; prints how many layouts got at least one delivery,
//! the deliveries per 1,000 iterations (min / mean) and the generation time per layout: mean,
//! median, p99 and max over the seeds of each seed's time (wall, the least of 3 repeats, so that
//! a preemption on a loaded machine does not count as generation; docs/DECISIONS.md W8).
//!
//!     cargo run --release --example worlds -- 1000      # seeds 0..1000 (default 1000)

use std::time::Instant;

use dlcs::config::{ControllerKind, ExperimentConfig};
use dlcs::experiment::Experiment;
use dlcs::schedule::Phase;
use dlcs::task::Judge;
use sim2d::{GeneratorConfig, generate};

fn main() {
    let n: u64 = std::env::args()
        .nth(1)
        .map_or(1_000, |a| a.parse().expect("the number of seeds"));
    let generator = GeneratorConfig::default();
    let (mut delivered, mut min, mut sum) = (0u64, f64::INFINITY, 0.0);
    let mut times = Vec::with_capacity(n as usize);
    let mut failed = Vec::new();
    let start = Instant::now();
    for seed in 0..n {
        let mut layout = None;
        let time = (0..3)
            .map(|_| {
                let t = Instant::now();
                layout = Some(generate(&generator, seed).expect("a solvable layout"));
                t.elapsed().as_secs_f64()
            })
            .fold(f64::INFINITY, f64::min);
        times.push(time);
        let layout = layout.expect("generated");
        let mut cfg = ExperimentConfig {
            controller: ControllerKind::Oracle,
            ..Default::default()
        };
        cfg.task.judge = Judge::Geodesic;
        cfg.world.layout = layout;
        cfg.schedule.only = vec![Phase::C];
        cfg.schedule.phase_length = Some(5_000);
        let mut e = Experiment::new(cfg, seed).expect("a valid config");
        e.run_to_end();
        let d = e.summary().phase(Phase::C).expect("ran").events.deliveries;
        let per_1000 = d as f64 / 5.0;
        if d > 0 {
            delivered += 1;
        } else {
            failed.push(seed);
        }
        min = min.min(per_1000);
        sum += per_1000;
    }
    println!(
        "{delivered} of {n} generated layouts: the planner oracle delivered (failed seeds: {failed:?})"
    );
    times.sort_by(f64::total_cmp);
    let at = |q: f64| 1e3 * times[((q * n as f64).ceil() as usize).clamp(1, times.len()) - 1];
    println!(
        "deliveries per 1,000 iterations: min {min:.1}, mean {:.2}; {:.0} s in all",
        sum / n as f64,
        start.elapsed().as_secs_f64()
    );
    println!(
        "generation per layout: mean {:.3} ms, median {:.3} ms, p99 {:.3} ms, max {:.3} ms",
        1e3 * times.iter().sum::<f64>() / n as f64,
        at(0.5),
        at(0.99),
        at(1.0)
    );
}
