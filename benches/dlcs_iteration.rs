//! Whole DLCS iterations (DESIGN B0) in learning phases with the GA on, as iterations/s:
//! phase A1 (L1 alone), phases A2 and A3 with the `feasible` sensors (12-bit conditions), the
//! holistic schedule (all five step and learn) under the thesis preset and the default (XCS),
//! and the table learner in every slot. The
//! `random` variants drive the same worlds with random outputs, which isolates the world's
//! (sim2d) and the controller's own share from the learners'.
//!
//! The `trials` group runs a benchmark environment through the runner seam (`TrialRun`, XCS on
//! Maze4 after 2,000 trial pairs) beside lcs-core's own trial loop on the same learner, as
//! explore / exploit trial pairs per second: the seam's cost is the difference.
//!
//! `cargo bench --bench dlcs_iteration -- --quick`

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use dlcs::{Experiment, ExperimentConfig, Phase, TrialRun};
use lcs_core::tasks::{Maze, MazeName, Trials, benchmarks, explore_exploit_pair};

const BATCH: u64 = 1_000;

const TABLES: &str = r#""learners": {"l1": {"kind": "table"}, "l2": {"kind": "table"},
    "l3": {"kind": "table"}, "c1": {"kind": "table"}, "c2": {"kind": "table"}}"#;

/// An experiment running only phase `phase` of `json`'s schedule, made endless so the bench
/// never crosses a phase boundary, after 2,000 warm-up iterations (several GA calls).
fn experiment(json: &str, phase: Phase) -> Experiment {
    let mut config = ExperimentConfig::from_json_str(json).unwrap();
    config.schedule.phase_length = Some(1 << 40);
    config.schedule.only = vec![phase];
    let mut exp = Experiment::new(config, 1000).unwrap();
    exp.run(2_000);
    exp
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("dlcs_iteration");
    group.throughput(Throughput::Elements(BATCH));
    let feasible = r#"{"preset": "thesis", "task": {"sensors": "feasible"}}"#;
    let tables = format!(
        r#"{{"task": {{"sensors": "feasible", "coordinator_inputs": "sensors"}}, {TABLES}}}"#
    );
    let holistic_tables = format!(
        r#"{{"schedule": {{"kind": "holistic"}}, "task": {{"sensors": "feasible"}}, {TABLES}}}"#
    );
    let cases: [(&str, String, Phase); 9] = [
        ("a1", r#"{"preset": "thesis"}"#.into(), Phase::A1),
        ("a1_random", r#"{"controller": "random"}"#.into(), Phase::A1),
        ("a2_feasible", feasible.into(), Phase::A2),
        ("a3_feasible", feasible.into(), Phase::A3),
        (
            "holistic",
            r#"{"preset": "thesis", "schedule": {"kind": "holistic"}}"#.into(),
            Phase::Holistic,
        ),
        (
            "holistic_random",
            r#"{"controller": "random", "schedule": {"kind": "holistic"}}"#.into(),
            Phase::Holistic,
        ),
        ("a1_table", tables, Phase::A1),
        // The main job's default (XCS in every slot, DECISIONS T3), all five learning at once.
        (
            "holistic_default",
            r#"{"schedule": {"kind": "holistic"}}"#.into(),
            Phase::Holistic,
        ),
        ("holistic_table", holistic_tables, Phase::Holistic),
    ];
    for (name, json, phase) in cases {
        let mut exp = experiment(&json, phase);
        group.bench_function(name, |b| b.iter(|| black_box(exp.run(BATCH))));
    }
    group.finish();
}

fn trials(c: &mut Criterion) {
    const PAIRS: u64 = 100;
    let mut group = c.benchmark_group("trials");
    group.throughput(Throughput::Elements(PAIRS));
    let json = r#"{"environment": {"kind": "maze", "maze": "maze4", "trials": 1000000000,
        "lcs": {"population": 1600}}}"#;
    let mut run = TrialRun::new(ExperimentConfig::from_json_str(json).unwrap(), 1000).unwrap();
    let config = run.config().clone();
    run.run(2_000);
    group.bench_function("maze4_run", |b| b.iter(|| black_box(run.run(PAIRS))));
    // The same learner and maze with the same seeds as the run's, so both loops make the same
    // trials.
    use lcs_core::rng::derive_seed;
    let mut xcs = lcs_core::Lcs::new(config.environment.lcs.clone(), derive_seed(1000, 0)).unwrap();
    let maze_seed = derive_seed(1000, dlcs::controller::WORLD_STREAM);
    let mut maze = Maze::named(MazeName::Maze4, maze_seed);
    let t = Trials {
        explore_trials: 1,
        step_limit: benchmarks::MAZE_STEP_LIMIT,
        freeze_exploit: false,
    };
    for _ in 0..2_000 {
        explore_exploit_pair(&mut xcs, &mut maze, &t);
    }
    group.bench_function("maze4_lcs_core", |b| {
        b.iter(|| {
            for _ in 0..PAIRS {
                black_box(explore_exploit_pair(&mut xcs, &mut maze, &t));
            }
        })
    });
    group.finish();
}

criterion_group!(benches, bench, trials);
criterion_main!(benches);
