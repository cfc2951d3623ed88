//! The ZCS stub (docs/DECISIONS.md R8): a learner of the list that delegates to the
//! strength-based system, so on a maze and on the multiplexer it acts, learns and checkpoints
//! exactly as `kind = "strength"` does, under its own kind and checkpoint tag.

use lcs_core::tasks::{self, Maze, MazeName, Trials, benchmarks};
use lcs_core::{Algorithm, Lcs, LcsConfig, Learner, Rules, ZcsConfig};

fn as_zcs(mut config: LcsConfig) -> LcsConfig {
    config.algorithm = Algorithm::Zcs(ZcsConfig {});
    config
}

fn strength_rows(lcs: &Lcs) -> Vec<lcs_core::lcs::StrengthRule> {
    match lcs.rules() {
        Rules::Strength(rows) => rows,
        other => panic!("strength rows expected, got {other:?}"),
    }
}

#[test]
fn zcs_on_a_maze_runs_as_the_strength_based_system() {
    let strength = benchmarks::strength_maze(MazeName::Woods1);
    let trials = Trials {
        explore_trials: 300,
        ..Default::default()
    };
    let mut runs = Vec::new();
    for config in [strength.clone(), as_zcs(strength)] {
        let mut lcs = Lcs::new(config, 4).unwrap();
        let mut env = Maze::named(MazeName::Woods1, 5);
        let report = tasks::run_trials(&mut lcs, &mut env, &trials);
        runs.push((lcs, report.steps));
    }
    let (zcs, zcs_steps) = runs.pop().unwrap();
    let (strength, strength_steps) = runs.pop().unwrap();
    assert_eq!(zcs.kind(), "zcs");
    assert_eq!(strength.kind(), "strength");
    assert!(zcs.counters().cycles > 300, "{:?}", zcs.counters());
    assert!(zcs.counters().ga_calls > 0, "{:?}", zcs.counters());
    assert_eq!(zcs_steps, strength_steps);
    assert_eq!(zcs.counters(), strength.counters());
    assert_eq!(strength_rows(&zcs), strength_rows(&strength));
    assert_eq!(zcs.config().algorithm.kind(), "zcs");
}

#[test]
fn zcs_on_the_multiplexer_runs_as_the_strength_based_system_and_checkpoints() {
    let config = LcsConfig {
        condition_len: 6,
        action_len: 1,
        population: 200,
        ..LcsConfig::default()
    };
    let (messages, targets) = tasks::multiplexer::multiplexer(2, 3_000, 5);
    let mut strength = Lcs::new(config.clone(), 9).unwrap();
    let mut zcs = Lcs::new(as_zcs(config), 9).unwrap();
    let a = strength.run_single_step(&messages, &targets, 1.0, 0.0);
    let b = zcs.run_single_step(&messages, &targets, 1.0, 0.0);
    assert_eq!(a, b);
    assert!(
        b.iter().filter(|&&c| c).count() > 1_500,
        "learns above chance"
    );
    assert_eq!(strength_rows(&zcs), strength_rows(&strength));

    // Its own tag (2), and the state reads back whole: the next steps agree.
    let bytes = zcs.to_bytes();
    assert_eq!(bytes[0], 2);
    let mut back = Lcs::from_bytes(&bytes).unwrap();
    assert_eq!(back.kind(), "zcs");
    assert_eq!(back.to_bytes(), bytes);
    assert_eq!(
        back.run_single_step(&messages[..500], &targets[..500], 1.0, 0.0),
        zcs.run_single_step(&messages[..500], &targets[..500], 1.0, 0.0)
    );
    // The strength-based system's checkpoints keep tag 0.
    assert_eq!(strength.to_bytes()[0], 0);
}

#[test]
fn zcs_is_written_kind_zcs_takes_the_strength_sections_and_refuses_unknown_keys() {
    let c = LcsConfig::from_json(r#"{"algorithm": {"kind": "zcs"}, "tax": {"bid_tax": 0.05}}"#)
        .unwrap();
    assert_eq!(c.algorithm, Algorithm::Zcs(ZcsConfig {}));
    assert_eq!(c.tax.bid_tax, 0.05);
    assert!(c.algorithm.reads_strength_sections());
    assert_eq!(c.to_json(), {
        let mut back = c.clone();
        back = LcsConfig::from_json(&back.to_json()).unwrap();
        back.to_json()
    });
    assert!(
        c.to_json().contains(r#""algorithm":{"kind":"zcs"}"#),
        "{}",
        c.to_json()
    );
    let e = LcsConfig::from_json(r#"{"algorithm": {"kind": "zcs", "beta": 0.2}}"#)
        .unwrap_err()
        .to_string();
    assert!(e.contains("algorithm") && e.contains("beta"), "{e}");
    assert!(Algorithm::KINDS.contains(&"zcs"));
}

#[test]
fn a_cut_zcs_state_is_refused() {
    let lcs = Lcs::new(as_zcs(LcsConfig::default()), 1).unwrap();
    let mut bytes = lcs.to_bytes();
    bytes.truncate(bytes.len() / 2);
    assert!(Lcs::from_bytes(&bytes).is_err());
}

#[test]
fn zcs_is_reached_as_a_strength_based_system() {
    // `Lcs::as_strength` is what the rule views and the bindings' strength-only methods ask
    // (docs/DECISIONS.md R11): ZCS answers with the system it delegates to, XCS with none.
    let config = LcsConfig {
        condition_len: 6,
        action_len: 1,
        population: 100,
        ..LcsConfig::default()
    };
    let (messages, targets) = tasks::multiplexer::multiplexer(2, 1_000, 5);
    let mut strength = Lcs::new(config.clone(), 3).unwrap();
    let mut zcs = Lcs::new(as_zcs(config.clone()), 3).unwrap();
    strength.run_single_step(&messages, &targets, 1.0, 0.0);
    zcs.run_single_step(&messages, &targets, 1.0, 0.0);
    strength.as_strength_mut().unwrap().run_ga();
    zcs.as_strength_mut().unwrap().run_ga();
    let (s, z) = (strength.as_strength().unwrap(), zcs.as_strength().unwrap());
    assert_eq!(z.total_strength(), s.total_strength());
    assert_eq!(z.last(), s.last());
    assert_eq!(z.store().strengths(), s.store().strengths());
    assert_eq!(z.counters().ga_calls, s.counters().ga_calls);
    let xcs = LcsConfig {
        algorithm: Algorithm::Xcs(lcs_core::XcsConfig::default()),
        ..config
    };
    assert!(Lcs::new(xcs, 3).unwrap().as_strength().is_none());
}
