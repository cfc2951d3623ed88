//! Training with a new world per episode vs a fixed world (issue 19, docs/DECISIONS.md W9), as
//! iterations/s: the default preset, each training phase A1..B2 on the state its predecessors
//! trained (the schedule at `PHASE` iterations a phase), `schedule.worlds` fixed (the default
//! layout) or `{kind = "generated", per = "episode"}` (a layout drawn, swapped in and the world
//! reset every `EPISODE` iterations). Each measured batch of `BATCH` iterations holds the same
//! number of episode starts (`BATCH / EPISODE`); when the phase would end, the run restarts
//! from a copy taken `BATCH` iterations into the phase, outside the timing.
//!
//! `cargo bench --bench worlds -- --quick` (`-- episode/` for one side)

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use dlcs::{Experiment, ExperimentConfig, Phase};

const BATCH: u64 = 1_000;
/// The default episode length (`schedule::DEFAULT_EPISODE_LENGTH`): two swaps per batch.
const EPISODE: u64 = dlcs::schedule::DEFAULT_EPISODE_LENGTH;
const PHASE: u64 = 10_000;

/// The experiment `BATCH` iterations into each training phase of the staged schedule.
fn phase_starts(worlds: &str) -> Vec<(Phase, Experiment)> {
    let mut config =
        ExperimentConfig::from_json_str(&format!(r#"{{"schedule": {{"worlds": {worlds}}}}}"#))
            .unwrap();
    config.schedule.phase_length = Some(PHASE);
    let mut exp = Experiment::new(config, 1000).unwrap();
    let mut starts = Vec::new();
    while let Some(phase) = exp.phase()
        && phase != Phase::C
    {
        exp.run(BATCH);
        starts.push((phase, exp.clone()));
        exp.run(PHASE - BATCH);
    }
    starts
}

fn worlds(c: &mut Criterion) {
    assert_eq!(
        BATCH % EPISODE,
        0,
        "every batch holds the same episode starts"
    );
    let mut group = c.benchmark_group("worlds");
    group.throughput(Throughput::Elements(BATCH));
    group.warm_up_time(Duration::from_millis(500));
    group.measurement_time(Duration::from_secs(3));
    let sides = [
        ("fixed", r#"{"kind": "fixed"}"#),
        ("episode", r#"{"kind": "generated", "per": "episode"}"#),
    ];
    for (side, worlds) in sides {
        for (phase, start) in phase_starts(worlds) {
            let mut exp = start.clone();
            group.bench_function(format!("{side}/{}", phase.name()), |b| {
                b.iter_custom(|iters| {
                    let mut spent = Duration::ZERO;
                    for _ in 0..iters {
                        if exp.phase() != Some(phase) || exp.phase_t() + BATCH >= PHASE {
                            exp = start.clone();
                        }
                        let t = Instant::now();
                        black_box(exp.run(BATCH));
                        spent += t.elapsed();
                    }
                    spent
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, worlds);
criterion_main!(benches);
