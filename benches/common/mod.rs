//! The phase harness of the whole-iteration benches (`presets.rs`, `worlds.rs`): the
//! experiment at a point of each phase of the staged schedule, and a criterion routine that
//! times batches inside one phase, restarting from that point (outside the timing) when a
//! batch would end the phase (its end-of-phase work is not what is measured).

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::Bencher;
use dlcs::{Experiment, ExperimentConfig, Phase};

/// `config` run through its schedule at `phase_length` iterations a phase (seed 1000): the
/// experiment `into` iterations into each phase, for every phase before `until` (None: all).
pub fn phase_starts(
    mut config: ExperimentConfig,
    phase_length: u64,
    into: u64,
    until: Option<Phase>,
) -> Vec<(Phase, Experiment)> {
    config.schedule.phase_length = Some(phase_length);
    let mut exp = Experiment::new(config, 1000).unwrap();
    let mut starts = Vec::new();
    while let Some(phase) = exp.phase()
        && Some(phase) != until
    {
        if into > 0 {
            exp.run(into);
        }
        starts.push((phase, exp.clone()));
        exp.run(phase_length - into);
    }
    starts
}

/// Time `batch`-iteration runs of a copy of `start` (in `phase`, `phase_length` iterations
/// long); a batch that would reach the phase's end starts again from `start`, untimed.
pub fn time_batches(
    b: &mut Bencher<'_>,
    start: &Experiment,
    phase: Phase,
    batch: u64,
    phase_length: u64,
) {
    let mut exp = start.clone();
    b.iter_custom(|iters| {
        let mut spent = Duration::ZERO;
        for _ in 0..iters {
            if exp.phase() != Some(phase) || exp.phase_t() + batch >= phase_length {
                exp = start.clone();
            }
            let t = Instant::now();
            black_box(exp.run(batch));
            spent += t.elapsed();
        }
        spent
    })
}
