//! Benchmark environments through the runner seam (`environment.kind = "maze" | "multiplexer"`,
//! src/trials.rs, src/run.rs): they learn, they are deterministic, chunking and checkpoints do
//! not change a run, and bad environment configs are named errors.

use dlcs::checkpoint::{self, Checkpoint};
use dlcs::trials::{TRIALS_PHASE, TrialMetric};
use dlcs::{Experiment, ExperimentConfig, Run, TrialRun};

fn config(json: &str) -> ExperimentConfig {
    ExperimentConfig::from_json_str(json).unwrap()
}

fn woods1(trials: u64) -> ExperimentConfig {
    config(&format!(
        r#"{{"environment": {{"kind": "maze", "maze": "woods1", "trials": {trials}}}}}"#
    ))
}

/// The window mean of `metric` (the last `recording.window` = 500 exploit trials).
fn window(run: &TrialRun, metric: TrialMetric) -> f64 {
    run.counts(metric).window()
}

#[test]
fn xcs_learns_woods1_through_the_runner() {
    let mut run = TrialRun::new(woods1(2_000), 1).unwrap();
    assert_eq!(run.run(u64::MAX), 2_000);
    assert!(run.finished());
    // Optimum 1.7 steps (Wilson 1994); random moves take about 27 (below).
    let steps = window(&run, TrialMetric::Steps);
    assert!(steps < 2.5, "steps to food {steps}");
    assert!(window(&run, TrialMetric::Finished) > 0.99);

    let mut random = config(
        r#"{"environment": {"kind": "maze", "maze": "woods1", "trials": 500, "learner": "random"}}"#,
    );
    random.recording.window = 500;
    let mut r = TrialRun::new(random, 1).unwrap();
    r.run(u64::MAX);
    let random_steps = window(&r, TrialMetric::Steps);
    assert!(random_steps > 10.0, "random steps {random_steps}");
}

#[test]
fn the_table_learns_the_6_multiplexer() {
    let c = config(
        r#"{"environment": {"kind": "multiplexer", "address_bits": 2, "trials": 3000,
            "learner": "table"}}"#,
    );
    let mut run = TrialRun::new(c, 3).unwrap();
    run.run(u64::MAX);
    let correct = window(&run, TrialMetric::Correct);
    // 64 messages, each tried on explore trials with random actions: all known long before.
    assert!(correct > 0.99, "{correct}");
    assert_eq!(window(&run, TrialMetric::Steps), 1.0);
}

#[test]
fn runs_are_deterministic_and_chunking_does_not_change_them() {
    let mut whole = TrialRun::new(woods1(600), 7).unwrap();
    whole.run(u64::MAX);
    let mut chunked = TrialRun::new(woods1(600), 7).unwrap();
    let mut ran = 0;
    while !chunked.finished() {
        ran += chunked.run(37);
    }
    assert_eq!(ran, 600);
    assert_eq!(whole.curves(), chunked.curves());
    assert_eq!(whole.summary_json(), chunked.summary_json());
    let mut other_seed = TrialRun::new(woods1(600), 8).unwrap();
    other_seed.run(u64::MAX);
    assert_ne!(whole.curves(), other_seed.curves());
    // Curves: phase T, the three measures, every `curve_stride` (10) trials.
    let c = whole.curves();
    assert!(c.phase.iter().all(|&p| p == TRIALS_PHASE));
    assert_eq!(c.len(), 3 * 60);
    assert_eq!(*c.t.last().unwrap(), 600);
}

#[test]
fn a_checkpointed_run_resumes_bit_identically() {
    let dir = tempfile::tempdir().unwrap();
    let mut straight = Run::new(woods1(500), 11).unwrap();
    straight.runner_mut().run(u64::MAX);

    let mut first = Run::new(woods1(500), 11).unwrap();
    first.runner_mut().run(200);
    let path = dir.path().join("woods1.dlcs");
    first.save(&path).unwrap();
    let mut resumed = Run::load(&path).unwrap();
    assert_eq!(resumed.runner().iterations(), 200);
    resumed.runner_mut().run(u64::MAX);
    assert_eq!(resumed.runner().curves(), straight.runner().curves());
    assert_eq!(
        resumed.runner().summary_json(),
        straight.runner().summary_json()
    );
    // Bytes round trip too, and rotation names the file by iterations.
    let again = Run::from_checkpoint_bytes(&resumed.to_checkpoint_bytes()).unwrap();
    assert_eq!(again.runner().curves(), straight.runner().curves());
    let rotated = checkpoint::save_rotating(&first, dir.path().join("ckpts"), 2).unwrap();
    assert!(rotated.ends_with("ckpt-000000000200.dlcs"), "{rotated:?}");

    // The robot's loader says what the file holds instead of failing to decode it.
    let e = Experiment::load(&path).unwrap_err().to_string();
    assert!(
        e.contains("woods1.dlcs") && e.contains("maze environment"),
        "{e}"
    );
}

#[test]
fn the_robot_runs_through_the_same_seam() {
    let c = config(r#"{"preset": "thesis", "schedule": {"phase_length": 30}}"#);
    let mut via_run = Run::new(c.clone(), 5).unwrap();
    assert!(via_run.robot().is_some());
    via_run.runner_mut().run(u64::MAX);
    let mut direct = Experiment::new(c, 5).unwrap();
    direct.run_to_end();
    assert_eq!(via_run.runner().curves(), direct.curves());
    assert_eq!(via_run.runner().total_iterations(), 180);
    // A robot checkpoint of this version is a Run too.
    let bytes = Checkpoint::to_checkpoint_bytes(&direct);
    assert!(
        Run::from_checkpoint_bytes(&bytes)
            .unwrap()
            .robot()
            .is_some()
    );
}

#[test]
fn bad_environment_configs_are_named_errors() {
    let err = |json: &str| {
        ExperimentConfig::from_json_str(json)
            .unwrap_err()
            .to_string()
    };
    let e = err(r#"{"environment": {"kind": "maze", "learner": "oracle"}}"#);
    assert!(e.contains("environment.learner"), "{e}");
    let e = err(r#"{"environment": {"kind": "maze", "trials": 0}}"#);
    assert!(e.contains("environment.trials"), "{e}");
    let e = err(r#"{"environment": {"kind": "multiplexer", "address_bits": 7}}"#);
    assert!(e.contains("environment.address_bits"), "{e}");
    let e = err(r#"{"environment": {"kind": "maze", "maze": "woods9"}}"#);
    assert!(e.contains("environment.maze"), "{e}");
    let e = err(r#"{"environment": {"kind": "lake"}}"#);
    assert!(e.contains("environment.kind"), "{e}");
    // An Experiment is the robot's: it refuses a maze config by name.
    let e = Experiment::new(woods1(10), 1).unwrap_err().to_string();
    assert!(e.contains("environment.kind"), "{e}");
    // The learner's widths are the environment's: a config may leave them out, and a
    // different width is refused by name rather than silently replaced (DECISIONS F4).
    let e =
        err(r#"{"environment": {"kind": "maze", "maze": "woods2", "lcs": {"condition_len": 3}}}"#);
    assert!(
        e.contains("environment.lcs.condition_len") && e.contains("expected 24"),
        "{e}"
    );
    let c = config(
        r#"{"environment": {"kind": "maze", "maze": "woods2", "lcs": {"p_general": 0.33}}}"#,
    );
    assert_eq!(c.environment.lcs.condition_len, 24);
    // A partial `lcs` is merged over the environment's XCS, not over lcs-core's defaults.
    assert!(matches!(
        c.environment.lcs.algorithm,
        lcs_core::config::Algorithm::Xcs(_)
    ));
    assert_eq!(c.environment.lcs.p_general, 0.33);
    // Population 0 (the default) is the environment's standard N; a given one is kept.
    assert_eq!(c.environment.lcs.population, 800);
    let c = config(r#"{"environment": {"kind": "maze", "maze": "maze4"}}"#);
    assert_eq!(c.environment.lcs.population, 1_600);
    let c = config(r#"{"environment": {"kind": "multiplexer", "address_bits": 3}}"#);
    assert_eq!(c.environment.lcs.population, 800);
    let c =
        config(r#"{"environment": {"kind": "maze", "maze": "maze4", "lcs": {"population": 99}}}"#);
    assert_eq!(c.environment.lcs.population, 99);
}
