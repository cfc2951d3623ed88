//! Frozen tests on other worlds (src/evaluate.rs, docs/DECISIONS.md W4): in its own world a
//! frozen test is the run's phase C bit for bit, also from a checkpoint; in a generated or
//! another layout it runs, for every learner kind, beside the planner oracle.

use dlcs::config::ExperimentConfig;
use dlcs::evaluate::{TestWorld, frozen_test};
use dlcs::experiment::Experiment;
use dlcs::metrics::Metric;
use dlcs::schedule::Phase;
use sim2d::{GeneratorConfig, Layout};

fn short(preset: &str, phase_length: u64) -> ExperimentConfig {
    ExperimentConfig::from_json_str(&format!(
        r#"{{"preset": "{preset}", "schedule": {{"phase_length": {phase_length}}}}}"#
    ))
    .unwrap()
}

fn trained(preset: &str, seed: u64) -> Experiment {
    let mut e = Experiment::new(short(preset, 2_000), seed).unwrap();
    e.run_to_end();
    e
}

fn enc<T: serde::Serialize>(v: &T) -> Vec<u8> {
    postcard::to_stdvec(v).unwrap()
}

#[test]
fn a_frozen_test_in_the_trained_world_is_phase_c_bit_for_bit() {
    for preset in ["default", "thesis"] {
        let run = trained(preset, 11);
        let own = run.summary();
        let own_c = own.phase(Phase::C).unwrap();
        let mut test = run.test_phase(None, None).unwrap();
        test.run_to_end();
        let test_summary = test.summary();
        assert_eq!(
            enc(own_c),
            enc(test_summary.phase(Phase::C).unwrap()),
            "{preset}"
        );
        // From the saved run too, and through `frozen_test` with its measures.
        let loaded = Experiment::from_checkpoint_bytes(&run.to_checkpoint_bytes()).unwrap();
        let outcome = frozen_test(
            &loaded,
            &TestWorld::Own,
            &GeneratorConfig::default(),
            None,
            true,
        )
        .unwrap();
        let global = own.get(Phase::C, Metric::Global).unwrap();
        assert_eq!(outcome.global.to_bits(), global.to_bits(), "{preset}");
        assert_eq!(outcome.iterations, own_c.iterations);
        let deliveries = 1000.0 * own_c.events.deliveries as f64 / own_c.iterations as f64;
        assert_eq!(outcome.deliveries, deliveries);
        assert!((0.0..=1.0).contains(&outcome.loop_share), "{outcome:?}");
        // The planner oracle delivers in the default layout.
        assert!(outcome.oracle_deliveries > 0.0, "{outcome:?}");
    }
}

#[test]
fn a_run_not_yet_in_its_test_phase_is_tested_as_it_stands() {
    let mut e = Experiment::new(short("default", 2_000), 3).unwrap();
    e.run(2_500);
    let mut test = e.test_phase(None, Some(300)).unwrap();
    assert_eq!(test.run_to_end(), 300);
    assert_eq!(test.summary().phase(Phase::C).unwrap().iterations, 300);
    // The run itself is untouched.
    assert_eq!(e.iterations(), 2_500);
    // A schedule without phase C has nothing to test.
    let mut cfg = short("default", 100);
    cfg.schedule.only = vec![Phase::A1];
    let e = Experiment::new(cfg, 3).unwrap();
    let err = e.test_phase(None, None).unwrap_err().to_string();
    assert!(err.contains("schedule") && err.contains("phase C"), "{err}");
    let err = frozen_test(
        &e,
        &TestWorld::Own,
        &GeneratorConfig::default(),
        Some(0),
        false,
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("iterations") || err.contains("phase C"),
        "{err}"
    );
}

#[test]
fn every_learner_kind_is_tested_in_generated_worlds_beside_the_planner_oracle() {
    let u_trap = Layout::from_toml_file(format!(
        "{}/layouts/u_trap.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    let worlds = [
        TestWorld::Generated { seed: 9_000_001 },
        TestWorld::Generated { seed: 9_000_002 },
        TestWorld::Layout {
            name: "u_trap".into(),
            layout: u_trap,
        },
    ];
    let tables = r#""learners": {"l1": {"kind": "table"}, "l2": {"kind": "table"},
        "l3": {"kind": "table"}, "c1": {"kind": "table"}, "c2": {"kind": "table"}}"#;
    for (preset, extra) in [("default", ""), ("strength", ""), ("default", tables)] {
        let sep = if extra.is_empty() { "" } else { ", " };
        let cfg = ExperimentConfig::from_json_str(&format!(
            r#"{{"preset": "{preset}", "schedule": {{"phase_length": 1500}}{sep}{extra}}}"#
        ))
        .unwrap();
        let mut run = Experiment::new(cfg, 5).unwrap();
        run.run_to_end();
        for world in &worlds {
            let a =
                frozen_test(&run, world, &GeneratorConfig::default(), Some(1_000), true).unwrap();
            assert_eq!(a.world, world.name());
            assert_eq!(a.iterations, 1_000);
            assert!(
                a.global.is_finite() && (0.0..=1.0).contains(&a.loop_share),
                "{a:?}"
            );
            // Deterministic: the same test twice is the same outcome.
            let b =
                frozen_test(&run, world, &GeneratorConfig::default(), Some(1_000), true).unwrap();
            assert_eq!(enc(&a), enc(&b));
            // The planner oracle delivers in every one of these worlds.
            assert!(a.oracle_deliveries > 0.0, "{preset} {}: {a:?}", a.world);
        }
    }
}

#[test]
fn generated_training_worlds_per_phase_or_per_run_and_phase_c_in_the_configured_layout() {
    let config = |per: &str| {
        ExperimentConfig::from_json_str(&format!(
            r#"{{"schedule": {{"phase_length": 300, "worlds": {{"kind": "generated", "per": "{per}"}}}}}}"#
        ))
        .unwrap()
    };
    let default_layout = Layout::default();
    let mut e = Experiment::new(config("phase"), 8).unwrap();
    let training = [Phase::A1, Phase::A2, Phase::A3, Phase::B1, Phase::B2];
    let layouts: Vec<_> = training.iter().map(|&p| e.layout_of(p).clone()).collect();
    for (k, layout) in layouts.iter().enumerate() {
        assert_ne!(*layout, default_layout);
        assert!(
            layouts[k + 1..].iter().all(|other| other != layout),
            "phase {k}"
        );
    }
    assert_eq!(*e.layout_of(Phase::C), default_layout);
    // The world follows: each phase runs in its layout, phase C in the configured one.
    for (&phase, layout) in training.iter().zip(&layouts) {
        assert_eq!(e.phase(), Some(phase));
        assert_eq!(e.world().config().layout, *layout);
        e.run(300);
    }
    assert_eq!(e.phase(), Some(Phase::C));
    assert_eq!(e.world().config().layout, default_layout);
    e.run_to_end();
    // Deterministic from the seed; another seed, other worlds.
    let mut again = Experiment::new(config("phase"), 8).unwrap();
    again.run_to_end();
    assert_eq!(enc(&e.summary()), enc(&again.summary()));
    let other = Experiment::new(config("phase"), 9).unwrap();
    assert_ne!(*other.layout_of(Phase::A1), layouts[0]);
    // Per run: one layout for the whole training.
    let run = Experiment::new(config("run"), 8).unwrap();
    let first = run.layout_of(Phase::A1).clone();
    assert!(training.iter().all(|&p| *run.layout_of(p) == first));
    assert_ne!(first, default_layout);
    // A bad generator range is named.
    let err = ExperimentConfig::from_json_str(
        r#"{"schedule": {"worlds": {"kind": "generated", "generator": {"width": [50, 30]}}}}"#,
    )
    .and_then(|c| Experiment::new(c, 1))
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("schedule.worlds.generator") && err.contains("width"),
        "{err}"
    );
}

#[test]
fn generated_training_worlds_per_episode_change_every_episode_and_redraw_from_the_seed() {
    let config = |extra: &str| {
        ExperimentConfig::from_json_str(&format!(
            r#"{{"schedule": {{"phase_length": 300, "worlds": {{"kind": "generated", "per": "episode"{extra}}}}}}}"#
        ))
    };
    let mut e = Experiment::new(config(r#", "episode_length": 100"#).unwrap(), 8).unwrap();
    let default_layout = Layout::default();
    let training = [Phase::A1, Phase::A2, Phase::A3, Phase::B1, Phase::B2];
    let mut seen: Vec<Layout> = Vec::new();
    for &phase in &training {
        for episode in 0..3 {
            // Iterations 100 k + 1 ..= 100 (k + 1) of the phase run in episode k's layout.
            assert_eq!(e.phase(), Some(phase));
            e.run(1);
            let layout = e.world().config().layout.clone();
            assert_eq!(Some(layout.clone()), e.episode_layout(phase, episode));
            assert!(
                layout != default_layout && !seen.contains(&layout),
                "{phase} {episode}"
            );
            seen.push(layout);
            e.run(99);
        }
    }
    // Phase C runs in the configured layout, with no episodes.
    assert_eq!(e.phase(), Some(Phase::C));
    assert_eq!(e.world().config().layout, default_layout);
    assert_eq!(e.episode_layout(Phase::C, 0), None);
    e.run_to_end();
    assert_eq!(e.world().config().layout, default_layout);
    // Deterministic from the seed; another seed, other worlds.
    let mut again = Experiment::new(config(r#", "episode_length": 100"#).unwrap(), 8).unwrap();
    again.run_to_end();
    assert_eq!(enc(&e.summary()), enc(&again.summary()));
    let other = Experiment::new(config("").unwrap(), 9).unwrap();
    assert_ne!(other.episode_layout(Phase::A1, 0).unwrap(), seen[0]);
    // The default episode length, and what does not apply is refused by name.
    let c = config("").unwrap();
    assert_eq!(
        c.schedule.worlds.episode_length(),
        Some(dlcs::schedule::DEFAULT_EPISODE_LENGTH)
    );
    for (json, expected) in [
        (
            r#"{"schedule": {"worlds": {"kind": "generated", "per": "phase", "episode_length": 50}}}"#,
            "applies only to per = \"episode\"",
        ),
        (
            r#"{"schedule": {"worlds": {"kind": "generated", "per": "episode", "episode_length": 0}}}"#,
            "expected 1..=",
        ),
    ] {
        let err = ExperimentConfig::from_json_str(json)
            .and_then(|c| Experiment::new(c, 1))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("schedule.worlds.episode_length") && err.contains(expected),
            "{err}"
        );
    }
}
