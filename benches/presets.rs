//! Whole DLCS iterations per preset and phase of the staged schedule (issue 24), as
//! iterations/s: for `thesis`, `default` (XCS in every slot) and `strength`, each phase A1..C
//! on the state its predecessors trained (the schedule at `PHASE` iterations a phase, run up
//! to the phase's start). Each measured batch runs inside the phase: when the phase would end,
//! the run restarts from a copy taken at the phase's start, outside the timing.
//!
//! `cargo bench --bench presets -- --quick` (`-- default/` for one preset)

mod common;

use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use dlcs::ExperimentConfig;

const BATCH: u64 = 1_000;
/// Phase length: long enough for L2 / L3 to grow to most of their final populations.
const PHASE: u64 = 50_000;

fn presets(c: &mut Criterion) {
    let mut group = c.benchmark_group("presets");
    group.throughput(Throughput::Elements(BATCH));
    group.warm_up_time(Duration::from_millis(500));
    group.measurement_time(Duration::from_secs(2));
    for preset in ["thesis", "default", "strength"] {
        let config =
            ExperimentConfig::from_json_str(&format!(r#"{{"preset": "{preset}"}}"#)).unwrap();
        // Each phase from its start.
        for (phase, start) in common::phase_starts(config, PHASE, 0, None) {
            group.bench_function(format!("{preset}/{}", phase.name()), |b| {
                common::time_batches(b, &start, phase, BATCH, PHASE)
            });
        }
    }
    group.finish();
}

criterion_group!(benches, presets);
criterion_main!(benches);
