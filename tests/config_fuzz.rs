//! Configs fuzzed at the Rust boundary (JSON and TOML): every input ends in a named error or a
//! valid config that builds and runs; none panics or aborts (sizes are refused before anything
//! is allocated, lcs-core's `MAX_STORE_BYTES`).

use std::panic::{AssertUnwindSafe, catch_unwind};

use dlcs::{Experiment, ExperimentConfig};
use proptest::prelude::*;
use serde_json::Value;

fn paths(v: &Value, prefix: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
    if let Value::Object(map) = v {
        for (k, child) in map {
            prefix.push(k.clone());
            out.push(prefix.clone());
            paths(child, prefix, out);
            prefix.pop();
        }
    }
}

fn default_paths() -> (Value, Vec<Vec<String>>) {
    let v: Value = serde_json::from_str(&ExperimentConfig::default().to_json()).unwrap();
    let mut out = Vec::new();
    paths(&v, &mut Vec::new(), &mut out);
    (v, out)
}

fn set(root: &mut Value, path: &[String], value: Value) {
    let mut node = root;
    for p in &path[..path.len() - 1] {
        if !node.get(p).is_some_and(Value::is_object) {
            node[p.as_str()] = Value::Object(Default::default());
        }
        node = &mut node[p.as_str()];
    }
    node[path[path.len() - 1].as_str()] = value;
}

fn weird() -> impl Strategy<Value = Value> {
    prop_oneof![
        any::<i64>().prop_map(Value::from),
        any::<u64>().prop_map(Value::from),
        prop::sample::select(vec![
            0u64,
            1 << 31,
            1 << 32,
            1 << 40,
            1_000_000_000,
            u64::MAX
        ])
        .prop_map(Value::from),
        any::<f64>()
            .prop_map(|f| serde_json::Number::from_f64(f).map_or(Value::Null, Value::Number)),
        "[a-z_]{0,8}".prop_map(Value::from),
        any::<bool>().prop_map(Value::from),
        Just(Value::Null),
        Just(serde_json::json!({"kind": "standard", "kapa_b": 3})),
        Just(serde_json::json!({"kind": "roulette", "power": -1})),
        Just(serde_json::json!([1, 2, 3])),
    ]
}

/// Parse, and if valid build and run a little: Ok(true) = valid run, Ok(false) = named error.
fn outcome(text: &str, toml: bool) -> Result<bool, String> {
    let parsed = catch_unwind(AssertUnwindSafe(|| {
        if toml {
            ExperimentConfig::from_toml_str(text)
        } else {
            ExperimentConfig::from_json_str(text)
        }
    }))
    .map_err(|_| format!("panic parsing {text}"))?;
    let mut cfg = match parsed {
        Err(e) => {
            // A named error (TOML syntax errors quote the line over several lines).
            let msg = e.to_string();
            assert!(
                msg.starts_with("config field") || msg.starts_with("could not parse"),
                "{msg}"
            );
            return Ok(false);
        }
        Ok(cfg) => cfg,
    };
    if dlcs::LcsId::ALL
        .iter()
        .any(|&id| cfg.lcs.get(id).population > 5_000)
    {
        return Ok(true); // valid; too big to run in a test
    }
    cfg.schedule.phase_length = Some(30);
    cfg.recording.trajectory_iterations = 10;
    catch_unwind(AssertUnwindSafe(|| match Experiment::new(cfg, 1) {
        Ok(mut exp) => {
            exp.run(200);
            true
        }
        Err(_) => false,
    }))
    .map_err(|_| format!("panic building or running {text}"))
}

proptest! {
    #[test]
    fn fuzzed_json_configs_end_in_a_named_error_or_a_run(
        edits in prop::collection::vec((any::<prop::sample::Index>(), weird()), 1..4),
    ) {
        let (mut v, all) = default_paths();
        for (i, value) in edits {
            let path: &Vec<String> = i.get(&all[..]);
            set(&mut v, path, value);
        }
        outcome(&v.to_string(), false).map_err(TestCaseError::fail)?;
    }

    #[test]
    fn fuzzed_toml_texts_end_in_a_named_error_or_a_run(
        text in prop_oneof![
            ".{0,40}",
            prop::sample::select(vec![
                "[lcs.l1]\npopulation = nan\n", "[world]\np_danger = inf\n", "lcs = 5\n",
                "[lcs.l1]\npopulation = 1000000000\n", "[lcs.c1]\ncondition_len = 1099511627776\n",
                "[lcs.l1]\npopulation = 'many'\n", "[schedule]\nphase_length = 0\n",
                "[recording]\nmax_points_per_phase = 18446744073709551615\n",
                "[recording]\nwindow = 0\n", "preset = 'nope'\n",
            ]).prop_map(String::from),
        ],
    ) {
        outcome(&text, true).map_err(TestCaseError::fail)?;
    }
}

#[test]
fn sizes_are_refused_by_name_before_allocating() {
    for (text, field) in [
        (
            r#"{"lcs": {"l1": {"population": 1000000000}}}"#,
            "lcs.l1.population",
        ),
        (
            r#"{"lcs": {"l1": {"population": "many"}}}"#,
            "lcs.l1.population",
        ),
        (
            r#"{"lcs": {"l1": {"tax": {"bid_tax": "x"}}}}"#,
            "lcs.l1.tax.bid_tax",
        ),
    ] {
        let err = ExperimentConfig::from_json_str(text)
            .unwrap_err()
            .to_string();
        assert!(err.contains(field), "{err}");
    }
    let mut cfg = lcs_core::LcsConfig::scs();
    cfg.condition_len = 1 << 40;
    let err = cfg.validate().unwrap_err().to_string();
    assert!(
        err.contains("condition_len") && err.contains("GiB"),
        "{err}"
    );
}

// The newer surface (issue 23): XCS fields in a slot and in a benchmark environment's learner,
// the environment section, counts. A named error must name the field it is about.

const XCS_FIELDS: &[&str] = &[
    "beta",
    "alpha",
    "epsilon_0",
    "nu",
    "gamma",
    "theta_ga",
    "chi",
    "mu",
    "mu_action",
    "theta_del",
    "delta",
    "theta_sub",
    "p_i",
    "epsilon_i",
    "f_i",
    "theta_mna",
    "p_explr",
    "exploit_tolerance",
    "frozen_p_explr",
    "do_ga",
    "selection",
];
const ENV_FIELDS: &[&str] = &[
    "maze",
    "address_bits",
    "trials",
    "step_limit",
    "learner",
    "lcs",
];

/// A valid trials config runs a few trial pairs (it is small: the counts are bounded).
fn run_or_name(v: &Value, field: &str) -> Result<(), String> {
    let text = v.to_string();
    let parsed = catch_unwind(AssertUnwindSafe(|| ExperimentConfig::from_json_str(&text)))
        .map_err(|_| format!("panic parsing {text}"))?;
    match parsed {
        Err(e) => {
            let msg = e.to_string();
            if !msg.contains(field) {
                return Err(format!("{text}: the error does not name '{field}': {msg}"));
            }
            Ok(())
        }
        Ok(mut cfg) => {
            if cfg.environment.is_robot() {
                return Ok(());
            }
            cfg.environment.trials = cfg.environment.trials.min(20);
            cfg.environment.step_limit = cfg.environment.step_limit.min(20);
            catch_unwind(AssertUnwindSafe(|| {
                if let Ok(mut run) = dlcs::Run::new(cfg, 1) {
                    run.runner_mut().run(20);
                }
            }))
            .map_err(|_| format!("panic running {text}"))
        }
    }
}

proptest! {
    #[test]
    fn fuzzed_xcs_fields_are_named(
        slot in prop::sample::select(vec!["l1", "l2", "l3", "c1", "c2", "env"]),
        field in prop::sample::select(XCS_FIELDS.to_vec()),
        value in weird(),
    ) {
        let algorithm = serde_json::json!({"kind": "xcs", field: value});
        let v = if slot == "env" {
            serde_json::json!({"environment": {"kind": "multiplexer", "lcs": {"algorithm": algorithm}}})
        } else {
            serde_json::json!({"lcs": {slot: {"algorithm": algorithm}}})
        };
        let path = if slot == "env" { "environment.lcs.algorithm".to_owned() } else { format!("lcs.{slot}.algorithm") };
        // `theta_mna` is also checked against the population ("algorithm.theta_mna").
        run_or_name(&v, &format!("{path}.{field}")).map_err(TestCaseError::fail)?;
    }

    #[test]
    fn fuzzed_environment_fields_are_named(
        kind in prop::sample::select(vec!["maze", "multiplexer"]),
        field in prop::sample::select(ENV_FIELDS.to_vec()),
        value in weird(),
    ) {
        let v = serde_json::json!({"environment": {"kind": kind, field: value}});
        run_or_name(&v, &format!("environment.{field}")).map_err(TestCaseError::fail)?;
    }
}

#[test]
fn counts_are_bounded_before_anything_starts() {
    for (text, field) in [
        (
            r#"{"environment": {"kind": "maze", "trials": 1000000000000}}"#,
            "environment.trials",
        ),
        (
            r#"{"environment": {"kind": "maze", "step_limit": 4294967295}}"#,
            "environment.step_limit",
        ),
        (
            r#"{"schedule": {"phase_length": 9223372036854775808}}"#,
            "schedule.phase_length",
        ),
        (
            r#"{"schedule": {"phase_length": 4000000000}}"#,
            "schedule.phase_length",
        ),
        (
            r#"{"schedule": {"kind": "holistic", "holistic_phases": 1000000000000}}"#,
            "schedule.holistic_phases",
        ),
        (
            r#"{"lcs": {"l1": {"algorithm": {"kind": "xcs", "theta_ga": -1}}}}"#,
            "lcs.l1.algorithm.theta_ga",
        ),
        (
            r#"{"lcs": {"l1": {"algorithm": {"kind": "xcs", "p_i": -1}}}}"#,
            "lcs.l1.algorithm.p_i",
        ),
        (
            r#"{"environment": {"kind": "maze", "lcs": {"condition_len": 3}}}"#,
            "environment.lcs.condition_len",
        ),
        (
            r#"{"environment": {"kind": "maze", "lcs": {"action_len": 13}}}"#,
            "environment.lcs.action_len",
        ),
    ] {
        let err = ExperimentConfig::from_json_str(text)
            .unwrap_err()
            .to_string();
        assert!(err.contains(field), "{text}: {err}");
    }
    // The limit is said, and the total of a staged schedule does not wrap.
    let err =
        ExperimentConfig::from_json_str(r#"{"schedule": {"phase_length": 9223372036854775807}}"#)
            .unwrap_err()
            .to_string();
    assert!(err.contains("10000000000"), "{err}");
}
