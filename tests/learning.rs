//! Learning against the random baseline (issue #4): 15 runs (seeds 1000..1014) of the standard
//! system with the default 5,000-iteration phases, and the `random` controller in the same worlds.
//!
//! Run with `--nocapture` to see the figures. Measured at the time of writing (mean ± SD):
//! A1 chase&approach 0.323 ± 0.237 vs 0.125 ± 0.005, A2 avoid 0.451 ± 0.087 vs 0.343 ± 0.005,
//! P_coord 0.776 ± 0.213 vs 0.500 ± 0.004. Not (yet) beating random: A3 escape
//! (0.120 ± 0.033 vs 0.127 ± 0.004) and phase-C global (0.045 ± 0.125 vs 0.133 ± 0.006); see
//! docs/requests.md for the diagnosis (GA takeover of L3 by calm rules, no-match fallback
//! deadlocks, and absorbing collisions of the frozen deterministic test phase).

use dlcs::config::ControllerKind;
use dlcs::{Experiment, ExperimentConfig, Metric, Phase, Summary};

const SEEDS: std::ops::Range<u64> = 1000..1015;

fn summaries(controller: ControllerKind) -> Vec<Summary> {
    let config = ExperimentConfig {
        controller,
        ..Default::default()
    };
    SEEDS
        .map(|seed| {
            let mut e = Experiment::new(config.clone(), seed).unwrap();
            e.run_to_end();
            e.summary()
        })
        .collect()
}

fn mean_sd(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, var.sqrt())
}

#[test]
fn the_standard_dlcs_beats_random_on_what_it_learns() {
    let dlcs = summaries(ControllerKind::Dlcs);
    let random = summaries(ControllerKind::Random);
    let column = |runs: &[Summary], phase: Phase, metric: Metric| -> Vec<f64> {
        runs.iter().map(|s| s.get(phase, metric).unwrap()).collect()
    };
    let report = |name: &str, a: &[f64], b: &[f64]| {
        let ((ma, sa), (mb, sb)) = (mean_sd(a), mean_sd(b));
        println!("{name:16} dlcs {ma:.3} ± {sa:.3}   random {mb:.3} ± {sb:.3}");
        (ma, mb)
    };
    let chase = report(
        "A1 chase&appr",
        &column(&dlcs, Phase::A1, Metric::ChaseApproach),
        &column(&random, Phase::A1, Metric::ChaseApproach),
    );
    let avoid = report(
        "A2 avoid",
        &column(&dlcs, Phase::A2, Metric::Avoid),
        &column(&random, Phase::A2, Metric::Avoid),
    );
    let escape = report(
        "A3 escape",
        &column(&dlcs, Phase::A3, Metric::Escape),
        &column(&random, Phase::A3, Metric::Escape),
    );
    let coord = |runs: &[Summary]| runs.iter().map(|s| s.p_coord.unwrap()).collect::<Vec<_>>();
    let coord = report("P_coord B1+B2", &coord(&dlcs), &coord(&random));
    let global = report(
        "C global",
        &column(&dlcs, Phase::C, Metric::Global),
        &column(&random, Phase::C, Metric::Global),
    );
    let _ = (escape, global);

    // Margins of about three standard errors of the DLCS mean below today's gap: these fail when
    // learning breaks, not on noise (the runs are deterministic anyway).
    assert!(chase.0 > chase.1 + 0.08, "A1 chase&approach {chase:?}");
    assert!(avoid.0 > avoid.1 + 0.04, "A2 avoid {avoid:?}");
    assert!(coord.0 > coord.1 + 0.12, "P_coord {coord:?}");
    // The random controller is the baseline it claims to be: 1/8 of moves on target, C1 and C2
    // right half of the time.
    assert!((chase.1 - 0.125).abs() < 0.02 && (coord.1 - 0.5).abs() < 0.02);
}
