//! Phases of a preset made endless, for profilers (`perf record`, callgrind), and the staged
//! schedule timed phase by phase.
//!
//! ```text
//! cargo run --release --example profile_phase -- [preset] <a1|a2|a3|b1|b2|c|holistic> <iterations>
//! cargo run --release --example profile_phase -- [preset] staged <phase_length>
//! valgrind --tool=callgrind target/release/examples/profile_phase default holistic 50000
//! perf record -g target/release/examples/profile_phase strength a2 2000000
//! ```
//!
//! `preset` is `default` (the default when omitted), `thesis`, `strength` or `xcs`.
//! A phase alone: 2,000 warm-up iterations, then `iterations` in 5 chunks; prints the best
//! chunk's rate. A phase after A1 runs on its predecessors' trained state: the staged schedule
//! first runs its earlier phases for `iterations / 5` each (`PRE=n` sets that length).
//! `staged`: the whole staged schedule at `phase_length` per phase, each phase's rate and the
//! whole schedule's. `MSZ=1` first prints each LCS's population and mean match-set size.
use std::time::Instant;

use dlcs::schedule::{Phase, ScheduleKind};
use dlcs::{Experiment, ExperimentConfig};

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let preset = match args.first().map(String::as_str) {
        Some(p @ ("default" | "thesis" | "strength" | "xcs")) => {
            let p = p.to_string();
            args.remove(0);
            p
        }
        _ => "default".to_string(),
    };
    let base =
        ExperimentConfig::from_json_str(&format!(r#"{{"preset": "{preset}"}}"#)).expect("a preset");
    let mode = args.first().cloned().unwrap_or_else(|| "a1".into());
    let n: u64 = args
        .get(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(5_000_000);
    if mode == "staged" {
        return staged(base, &preset, n);
    }
    let phase = match mode.as_str() {
        "a1" => Phase::A1,
        "a2" => Phase::A2,
        "a3" => Phase::A3,
        "b1" => Phase::B1,
        "b2" => Phase::B2,
        "c" => Phase::C,
        _ => Phase::Holistic,
    };
    let pre: u64 = std::env::var("PRE")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(n / 5);
    let mut config = base;
    let mut exp = if phase == Phase::Holistic {
        config.schedule.kind = ScheduleKind::Holistic;
        config.schedule.phase_length = Some(1 << 40);
        let mut exp = Experiment::new(config, 1000).unwrap();
        exp.run(2_000);
        exp
    } else {
        // The earlier phases at `pre` iterations, then this one made endless: run the
        // schedule until the phase starts (phase lengths cannot differ, so `pre` for all, and
        // the phase itself at the same length but run for as long as asked in chunks).
        config.schedule.kind = ScheduleKind::Staged;
        config.schedule.phase_length = Some(pre.max(2_000));
        let mut exp = Experiment::new(config, 1000).unwrap();
        while exp.phase() != Some(phase) {
            exp.run(1);
        }
        exp
    };
    msz(&mut exp);
    let chunk = if phase == Phase::Holistic {
        n / 5
    } else {
        // A staged phase ends after `pre` iterations: time chunks within it.
        (n / 5).min(
            exp.plans()
                .iter()
                .find(|p| p.phase == phase)
                .unwrap()
                .length
                / 5,
        )
    };
    let best = (0..5)
        .map(|_| {
            let start = Instant::now();
            exp.run(chunk);
            start.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min);
    println!(
        "{preset} {}: best of 5 x {chunk}: {:.0} k it/s",
        phase.name(),
        chunk as f64 / best / 1e3
    );
}

/// The staged schedule at `len` iterations per phase, timed phase by phase.
fn staged(mut config: ExperimentConfig, preset: &str, len: u64) {
    config.schedule.kind = ScheduleKind::Staged;
    config.schedule.phase_length = Some(len);
    let mut exp = Experiment::new(config, 1000).unwrap();
    let all = Instant::now();
    let mut line = format!("{preset} staged {len}/phase:");
    while let Some(phase) = exp.phase() {
        let start = Instant::now();
        exp.run(len);
        let s = start.elapsed().as_secs_f64();
        line += &format!(" {} {:.0}k", phase.name(), len as f64 / s / 1e3);
    }
    let s = all.elapsed().as_secs_f64();
    println!(
        "{line}; whole {:.0} k it/s",
        exp.iterations() as f64 / s / 1e3
    );
}

fn msz(exp: &mut Experiment) {
    if std::env::var("MSZ").is_err() {
        return;
    }
    use dlcs::hierarchy::LcsId;
    let mut sum = [0u64; 5];
    let k = 20_000;
    for _ in 0..k {
        exp.run(1);
        for id in LcsId::ALL {
            if let Some(l) = exp.controller().slot(id).lcs() {
                sum[id.index()] += match l {
                    lcs_core::Lcs::Strength(s) => s.match_set().len(),
                    lcs_core::Lcs::Xcs(x) => x.match_set().len(),
                    lcs_core::Lcs::Zcs(z) => z.inner().match_set().len(),
                    _ => 0,
                } as u64;
            }
        }
    }
    for id in LcsId::ALL {
        let Some(l) = exp.controller().slot(id).lcs() else {
            continue;
        };
        println!(
            "{id}: rows {} len {} mean |M| {:.1}",
            l.len(),
            l.config().condition_len,
            sum[id.index()] as f64 / k as f64
        );
    }
}
