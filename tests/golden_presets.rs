//! Golden runs of the other presets: `default`, `xcs`, `worlds` and `strength`, pinned bit for bit beside
//! the thesis's (`tests/golden.rs`), so that a restructuring of the config and learner types
//! (docs/DECISIONS.md R1) is seen to change nothing these presets compute. Shorter than the
//! thesis's pin so that it runs in seconds: three seeds (1000..1003), 2,500-iteration phases
//! (the GA of period 1,000 fires), and the `default` preset's random controller once.
//!
//! Regenerate only for a change that is *meant* to alter a preset's results:
//! `DLCS_BLESS=1 cargo test --release --test golden_presets` (and say why in the commit). Each
//! preset has its own file (`tests/data/golden-<preset>.txt`), so a change meant for one preset
//! re-blesses only that one.

use std::fmt::Write as _;

use dlcs::{Experiment, ExperimentConfig};

const SEEDS: std::ops::Range<u64> = 1000..1003;

/// The preset with shorter phases (what they compute is the same code at any length).
fn preset(name: &str, extra: &str) -> ExperimentConfig {
    let text = format!(r#"{{"preset": "{name}", "schedule": {{"phase_length": 2500}}{extra}}}"#);
    ExperimentConfig::from_json_str(&text).unwrap()
}

/// FNV-1a over 64-bit words (the fingerprint of tests/golden.rs, restated so that file stays
/// byte-for-byte as it is).
fn fnv(words: impl IntoIterator<Item = u64>) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for w in words {
        for b in w.to_le_bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    }
    h
}

/// One run's fingerprint: per phase the exact counts, plus the curves' and the trajectory's
/// checksums (as tests/golden.rs writes it).
fn fingerprint(out: &mut String, label: &str, e: &Experiment) {
    let s = e.summary();
    for p in &s.phases {
        let ev = &p.events;
        write!(
            out,
            "{label} {} it={} catches={} deliveries={} captures={} collisions={} onsets={} ga={:?} cover={:?} fallback={:?} |",
            p.phase.name(),
            p.iterations,
            ev.catches,
            ev.deliveries,
            ev.captures,
            ev.collisions,
            ev.danger_onsets,
            ev.ga_calls,
            ev.cover_events,
            ev.fallbacks
        )
        .unwrap();
        for m in &p.metrics {
            write!(
                out,
                " {}={}/{}:{:016x}",
                m.metric.name(),
                m.correct,
                m.total,
                m.window.to_bits()
            )
            .unwrap();
        }
        out.push('\n');
    }
    let c = e.curves();
    let h = fnv(c
        .phase
        .iter()
        .map(|&x| x as u64)
        .chain(c.t.iter().copied())
        .chain(c.metric.iter().map(|&x| x as u64))
        .chain(c.cumulative.iter().map(|x| x.to_bits()))
        .chain(c.window.iter().map(|x| x.to_bits()))
        .chain(c.cum_correct.iter().copied())
        .chain(c.cum_total.iter().copied()));
    let tr = e.trajectory();
    let ht = fnv(tr.robot_x.iter().chain(&tr.robot_y).map(|x| x.to_bits()));
    writeln!(
        out,
        "{label} curves rows={} fnv={h:016x} trajectory={} fnv={ht:016x} p_basic={:?} p_coord={:?}",
        c.len(),
        tr.robot_x.len(),
        s.p_basic.map(f64::to_bits),
        s.p_coord.map(f64::to_bits)
    )
    .unwrap();
}

fn golden_text(runs: &[(&str, ExperimentConfig)]) -> String {
    let mut out = String::new();
    for (label, config) in runs {
        for seed in SEEDS {
            let mut e = Experiment::new(config.clone(), seed).unwrap();
            e.run_to_end();
            fingerprint(&mut out, &format!("{label} {seed}"), &e);
        }
    }
    out
}

fn check(preset_name: &str, runs: &[(&str, ExperimentConfig)]) {
    let path = format!(
        "{}/tests/data/golden-{preset_name}.txt",
        env!("CARGO_MANIFEST_DIR")
    );
    let got = golden_text(runs);
    if std::env::var_os("DLCS_BLESS").is_some() {
        std::fs::write(&path, &got).unwrap();
        return;
    }
    let want = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    for (k, (g, w)) in got.lines().zip(want.lines()).enumerate() {
        assert_eq!(g, w, "{path}: line {} differs", k + 1);
    }
    assert_eq!(
        got.lines().count(),
        want.lines().count(),
        "{path}: line count"
    );
}

#[test]
fn the_default_preset_reproduces_its_golden_runs() {
    check(
        "default",
        &[
            ("default", preset("default", "")),
            ("random", preset("default", r#", "controller": "random""#)),
        ],
    );
}

#[test]
fn the_xcs_preset_reproduces_its_golden_runs() {
    check("xcs", &[("xcs", preset("xcs", ""))]);
}

#[test]
fn the_worlds_preset_reproduces_its_golden_runs() {
    // 2,500-iteration phases hold five episodes, each in its own generated layout.
    check("worlds", &[("worlds", preset("worlds", ""))]);
}

#[test]
fn the_strength_preset_reproduces_its_golden_runs() {
    check("strength", &[("strength", preset("strength", ""))]);
}
