//! Training with a new world per episode vs a fixed world (issue 19, docs/DECISIONS.md W9), as
//! iterations/s: the default preset, each training phase A1..B2 on the state its predecessors
//! trained (the schedule at `PHASE` iterations a phase), `schedule.worlds` fixed (the default
//! layout) or `{kind = "generated", per = "episode"}` (a layout drawn, swapped in and the world
//! reset every `EPISODE` iterations). Each measured batch of `BATCH` iterations holds the same
//! number of episode starts (`BATCH / EPISODE`); when the phase would end, the run restarts
//! from a copy taken `BATCH` iterations into the phase, outside the timing.
//!
//! `cargo bench --bench worlds -- --quick` (`-- episode/` for one side)

mod common;

use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use dlcs::{ExperimentConfig, Phase};

const BATCH: u64 = 1_000;
/// The default episode length (`schedule::DEFAULT_EPISODE_LENGTH`): two swaps per batch.
const EPISODE: u64 = dlcs::schedule::DEFAULT_EPISODE_LENGTH;
const PHASE: u64 = 10_000;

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
        let config =
            ExperimentConfig::from_json_str(&format!(r#"{{"schedule": {{"worlds": {worlds}}}}}"#))
                .unwrap();
        // `BATCH` iterations into each training phase (the first episode's world drawn).
        for (phase, start) in common::phase_starts(config, PHASE, BATCH, Some(Phase::C)) {
            group.bench_function(format!("{side}/{}", phase.name()), |b| {
                common::time_batches(b, &start, phase, BATCH, PHASE)
            });
        }
    }
    group.finish();
}

criterion_group!(benches, worlds);
criterion_main!(benches);
