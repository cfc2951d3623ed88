//! The task seam (issue 10): sensor profiles, a learner per slot, ceilings, the loss breakdown
//! and task outcomes, on the 15 seeds of `dlcs run` (1000..1014) with 5,000-iteration phases.
//! Figures: docs/DECISIONS.md T1-T3; `cargo run --release --example compare -- --ceilings
//! --diagnose NAME=JSON ...` prints them.

use dlcs::ceilings::CeilingRow;
use dlcs::diagnose::loss_breakdown;
use dlcs::{Experiment, ExperimentConfig, LcsId, Metric, Phase, Summary};

const SEEDS: std::ops::Range<u64> = 1000..1015;

struct Run {
    summary: Summary,
    ceilings: Vec<CeilingRow>,
}

/// Runs of `json` merged over the `xcs` preset (the default layout throughout, the local judge:
/// the measured figures below are of that task).
fn runs(json: &str) -> Vec<Run> {
    let mut value: serde_json::Value = serde_json::from_str(json).unwrap();
    value["preset"] = "xcs".into();
    let config = ExperimentConfig::from_json_str(&value.to_string()).unwrap();
    SEEDS
        .map(|seed| {
            let mut e = Experiment::new(config.clone(), seed).unwrap();
            e.run_to_end();
            Run {
                summary: e.summary(),
                ceilings: e.ceilings(),
            }
        })
        .collect()
}

fn mean(v: impl IntoIterator<Item = f64>) -> f64 {
    let v: Vec<f64> = v.into_iter().collect();
    v.iter().sum::<f64>() / v.len() as f64
}

/// Mean ceiling of `slot` in `phase` over the runs where it had judged states.
fn ceiling(rs: &[Run], phase: Phase, slot: LcsId) -> f64 {
    mean(rs.iter().filter_map(|r| {
        r.ceilings
            .iter()
            .find(|c| c.phase == phase && c.slot == slot)
            .map(|c| c.ceiling)
    }))
}

fn global(rs: &[Run]) -> f64 {
    mean(
        rs.iter()
            .map(|r| r.summary.get(Phase::C, Metric::Global).unwrap()),
    )
}

fn deliveries_per_k(rs: &[Run]) -> f64 {
    mean(rs.iter().map(|r| {
        let c = r.summary.phase(Phase::C).unwrap();
        1000.0 * c.events.deliveries as f64 / c.iterations as f64
    }))
}

const TABLES: &str = r#""learners": {"l1": {"kind": "table"}, "l2": {"kind": "table"},
    "l3": {"kind": "table"}, "c1": {"kind": "table"}, "c2": {"kind": "table"}}"#;

#[test]
fn the_mask_of_infeasible_moves_lifts_the_ceilings_of_l2_and_l3() {
    // Under the oracle the visited states are those a perfect robot visits.
    let thesis = runs(r#"{"controller": "oracle", "task": {"sensors": "thesis"}}"#);
    let feasible = runs(r#"{"controller": "oracle", "task": {"sensors": "feasible"}}"#);
    let (l1, l2, l3) = (LcsId::L1, LcsId::L2, LcsId::L3);
    for rs in [&thesis, &feasible] {
        // The sector says it all, but for the rare step where a wall blocks the way to T.
        assert!(ceiling(rs, Phase::A1, l1) > 0.995, "L1");
    }
    // Measured: L2 0.828 vs 0.994 (A2), L3 0.416 vs 0.938 (C).
    let (t2, f2) = (
        ceiling(&thesis, Phase::A2, l2),
        ceiling(&feasible, Phase::A2, l2),
    );
    assert!(
        (0.75..0.90).contains(&t2) && f2 > 0.97,
        "L2 A2: {t2} vs {f2}"
    );
    let (t3, f3) = (
        ceiling(&thesis, Phase::C, l3),
        ceiling(&feasible, Phase::C, l3),
    );
    assert!(t3 < 0.6 && f3 > 0.9, "L3 C: {t3} vs {f3}");
    // The oracle's flags are the truth, so C1's message determines the routing.
    assert_eq!(ceiling(&thesis, Phase::C, LcsId::C1), 1.0);
}

#[test]
fn table_learners_with_the_mask_and_sensed_coordinator_inputs_do_the_job() {
    let tables = runs(&format!(
        r#"{{"task": {{"sensors": "feasible", "coordinator_inputs": "sensors"}}, {TABLES}}}"#
    ));
    let oracle = runs(r#"{"controller": "oracle"}"#);
    let random = runs(r#"{"controller": "random"}"#);
    // Measured: 0.918 ± 0.030, deliveries 10.4 per 1,000 (oracle 11.3, random 0.1).
    let g = global(&tables);
    assert!(g >= 0.90, "frozen test-phase global {g}");
    let (d, d_oracle) = (deliveries_per_k(&tables), deliveries_per_k(&oracle));
    assert!(
        d >= 0.8 * d_oracle,
        "deliveries {d} vs the oracle's {d_oracle}"
    );
    assert!(deliveries_per_k(&random) < 0.5);
    assert_eq!(global(&oracle), 1.0);
}

#[test]
fn the_loss_breakdown_of_the_thesis_run_splits_as_measured_outside() {
    // LEARNING.md §3: loss 0.737, coordinators about 0.22, low levels about 0.52.
    let config = ExperimentConfig::from_json_str(r#"{"preset": "thesis"}"#).unwrap();
    let bs: Vec<_> = SEEDS
        .map(|seed| loss_breakdown(&config, seed).unwrap())
        .collect();
    let loss = mean(bs.iter().map(|b| b.loss()));
    let coord = mean(bs.iter().map(|b| b.level_split().0));
    let low = mean(bs.iter().map(|b| b.level_split().1));
    assert!((loss - 0.737).abs() < 1e-3, "the trained run's loss {loss}");
    assert!((0.12..0.32).contains(&coord), "coordinators {coord}");
    assert!((0.40..0.65).contains(&low), "low levels {low}");
    // Oracle low levels under the learned coordinators (LEARNING.md: 0.637).
    let lows = mean(
        bs.iter()
            .map(|b| b.replay(&[LcsId::L1, LcsId::L2, LcsId::L3]).global),
    );
    assert!((0.55..0.72).contains(&lows), "{lows}");
}

#[test]
fn a_thesis_preset_text_is_the_thesis_config_and_shapes_follow_the_task() {
    let t = ExperimentConfig::from_json_str(r#"{"preset": "thesis"}"#).unwrap();
    assert_eq!(t, ExperimentConfig::thesis());
    let f = ExperimentConfig::from_json_str(r#"{"task": {"sensors": "feasible"}}"#).unwrap();
    assert_eq!(f.lcs.l2.condition_len, 12);
    assert_eq!(f.lcs.l1.condition_len, 4);
    assert_eq!(f.lcs.c2.condition_len, 2);
    // A complete thesis config with the sensors switched: the widths follow the task.
    let mut v = serde_json::to_value(ExperimentConfig::thesis()).unwrap();
    v["task"]["sensors"] = "feasible".into();
    let f = ExperimentConfig::from_json_str(&v.to_string()).unwrap();
    assert_eq!(f.lcs.l3.condition_len, 12);
    // A config built in code must agree with its task.
    let mut c = ExperimentConfig::thesis();
    c.task.sensors = dlcs::task::SensorProfile::Feasible;
    let e = c.validate().unwrap_err().to_string();
    assert!(
        e.contains("lcs.l2.condition_len") && e.contains("expected 12"),
        "{e}"
    );
    c.lcs.fit_to(&c.task);
    c.validate().unwrap();
    let e = ExperimentConfig::from_json_str(r#"{"preset": "best"}"#)
        .unwrap_err()
        .to_string();
    assert!(e.contains("'preset'") && e.contains("\"thesis\""), "{e}");
}

#[test]
fn every_learner_kind_resumes_bit_identically_in_every_slot() {
    let json = format!(
        r#"{{"task": {{"sensors": "feasible", "coordinator_inputs": "sensors"}},
            "schedule": {{"phase_length": 300}},
            "learners": {{"l1": {{"kind": "table"}}, "l2": {{"kind": "oracle"}},
                "l3": {{"kind": "lcs", "test": "random"}}, "c1": {{"kind": "random"}},
                "c2": {{"kind": "table", "test": "oracle"}}}}}}"#
    );
    let config = ExperimentConfig::from_json_str(&json).unwrap();
    let mut whole = Experiment::new(config.clone(), 5).unwrap();
    whole.run_to_end();
    for cut in [150, 300, 1_000, 1_650] {
        let mut first = Experiment::new(config.clone(), 5).unwrap();
        first.run(cut);
        let mut resumed = Experiment::from_checkpoint_bytes(&first.to_checkpoint_bytes()).unwrap();
        resumed.run_to_end();
        assert_eq!(
            postcard::to_stdvec(&resumed.summary()).unwrap(),
            postcard::to_stdvec(&whole.summary()).unwrap(),
            "cut {cut}"
        );
        assert_eq!(resumed.ceilings(), whole.ceilings(), "cut {cut}");
    }
}
