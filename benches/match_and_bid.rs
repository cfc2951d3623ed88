//! The hot loop of lcs-core: match set + auction over populations of 100 .. 100,000 classifiers
//! with conditions of 4, 64 and 256 positions (classifiers per second), and one whole SCS step on
//! the 6-multiplexer with N = 400 (iterations per second), all on `LcsConfig::scs()` (the SCS
//! hot path the speed work of docs/DECISIONS.md D7 tuned); and one learning step of lcs-core's
//! own defaults (covering D, niche GA: docs/DECISIONS.md S8) on the same multiplexer.
//!
//! `cargo bench --bench match_and_bid -- --quick`

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use lcs_core::ga::GaTrigger;
use lcs_core::{ClassifierSystem, LcsConfig, tasks};

fn messages(len: usize, n: usize) -> Vec<Vec<u64>> {
    let words = len.div_ceil(64);
    let mut x = 0x9E37_79B9_7F4A_7C15u64;
    (0..n)
        .map(|_| {
            (0..words)
                .map(|w| {
                    x ^= x << 13;
                    x ^= x >> 7;
                    x ^= x << 17;
                    x & lcs_core::condition::word_mask(len, w)
                })
                .collect()
        })
        .collect()
}

fn match_and_bid(c: &mut Criterion) {
    let mut group = c.benchmark_group("match_and_bid");
    group.warm_up_time(std::time::Duration::from_millis(300));
    group.measurement_time(std::time::Duration::from_secs(1));
    for len in [4usize, 64, 256] {
        for n in [100usize, 1_000, 10_000, 100_000] {
            // Frozen: match + deterministic auction, no strength changes, so every iteration
            // does the same work; P#_init 0.2 as in the robot LCSs.
            let config = LcsConfig {
                condition_len: len,
                action_len: 4,
                population: n,
                ..LcsConfig::scs()
            };
            let mut lcs = ClassifierSystem::new(config, 1).unwrap();
            lcs.set_learning(false);
            let msgs = messages(len, 64);
            group.throughput(Throughput::Elements(n as u64));
            group.bench_with_input(BenchmarkId::new(format!("len{len}"), n), &n, |b, _| {
                let mut i = 0;
                b.iter(|| {
                    i = (i + 1) & 63;
                    black_box(lcs.step(black_box(&msgs[i])))
                })
            });
        }
    }
    group.finish();
}

fn scs_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("scs_step");
    group.warm_up_time(std::time::Duration::from_millis(300));
    group.measurement_time(std::time::Duration::from_secs(1));
    let mut config = LcsConfig {
        condition_len: 6,
        action_len: 1,
        population: 400,
        p_general: 0.5,
        ..LcsConfig::scs()
    };
    config.ga.trigger = GaTrigger::Period { period: 100 };
    let mut lcs = ClassifierSystem::new(config, 1).unwrap();
    let (msgs, outs) = tasks::multiplexer(2, 4096, 2);
    group.throughput(Throughput::Elements(1));
    group.bench_function("multiplexer6_n400_learning", |b| {
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) & 4095;
            let a = lcs.step(&msgs[i..=i]);
            lcs.reinforce(if a == outs[i] { 1.0 } else { 0.0 });
            lcs.end_cycle();
        })
    });
    // lcs-core's defaults: ±1 payoff, every trial a problem (the bucket brigade passes nothing).
    let config = LcsConfig {
        condition_len: 6,
        action_len: 1,
        population: 400,
        ..LcsConfig::default()
    };
    let mut lcs = ClassifierSystem::new(config, 1).unwrap();
    group.bench_function("multiplexer6_n400_learning_defaults", |b| {
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) & 4095;
            let a = lcs.step(&msgs[i..=i]);
            lcs.reinforce(if a == outs[i] { 1.0 } else { -1.0 });
            lcs.end_cycle();
            lcs.end_problem();
        })
    });
    group.finish();
}

/// Beyond L2: the 100,000 x 256-position store (care + value masks: 6.4 MB) matched per step,
/// in bytes per second, next to a plain streaming read of a buffer of the same size (the
/// machine's bandwidth at that size, the ceiling the match loop can reach).
fn bandwidth(c: &mut Criterion) {
    let mut group = c.benchmark_group("bandwidth");
    group.warm_up_time(std::time::Duration::from_millis(300));
    group.measurement_time(std::time::Duration::from_secs(1));
    let (len, n) = (256usize, 100_000usize);
    let mask_bytes = (n * 2 * len.div_ceil(64) * 8) as u64;
    group.throughput(Throughput::Bytes(mask_bytes));
    let config = LcsConfig {
        condition_len: len,
        action_len: 4,
        population: n,
        ..LcsConfig::scs()
    };
    let mut lcs = ClassifierSystem::new(config, 1).unwrap();
    lcs.set_learning(false);
    let msgs = messages(len, 64);
    group.bench_function("match_len256_n100000", |b| {
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) & 63;
            black_box(lcs.step(black_box(&msgs[i])))
        })
    });
    let buffer: Vec<u64> = (0..mask_bytes / 8).collect();
    group.bench_function("stream_read_same_bytes", |b| {
        b.iter(|| {
            // Four independent sums, so that the adds are not the bottleneck.
            let mut acc = [0u64; 4];
            for chunk in black_box(&buffer).chunks_exact(4) {
                for k in 0..4 {
                    acc[k] = acc[k].wrapping_add(chunk[k]);
                }
            }
            black_box(acc)
        })
    });
    group.finish();
}

/// The match scan alone (issue 24's AVX2 target): 10,000 conditions of 64 positions, P#_init 0.2,
/// the store's match set of a message in classifiers per second. The scan is compiled for the
/// baseline and for AVX2 and chosen at run time (docs/DECISIONS.md SP7): run on a CPU with AVX2
/// it measures the AVX2 path.
fn match_scan(c: &mut Criterion) {
    let mut group = c.benchmark_group("match_scan");
    group.warm_up_time(std::time::Duration::from_millis(300));
    group.measurement_time(std::time::Duration::from_secs(2));
    let (len, n) = (64usize, 10_000usize);
    let config = LcsConfig {
        condition_len: len,
        action_len: 4,
        population: n,
        ..LcsConfig::scs()
    };
    let lcs = ClassifierSystem::new(config, 1).unwrap();
    let msgs = messages(len, 64);
    let mut out = Vec::with_capacity(n);
    group.throughput(Throughput::Elements(n as u64));
    group.bench_function("len64_n10000", |b| {
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) & 63;
            lcs.store().match_into(black_box(&msgs[i]), &mut out);
            black_box(out.len())
        })
    });
    group.finish();
}

criterion_group!(benches, match_and_bid, scs_step, bandwidth, match_scan);
criterion_main!(benches);
