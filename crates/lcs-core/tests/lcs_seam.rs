//! The `algorithm` seam: `LcsConfig.algorithm` in JSON, `Lcs` built from it for either
//! algorithm, its rules listing and checkpoints; the strength-based path unchanged.

use lcs_core::tasks::{self, Environment, Maze, MazeName};
use lcs_core::xcs::Selection;
use lcs_core::{
    Algorithm, ClassifierLearner, ClassifierSystem, Lcs, LcsConfig, Learner, Rules, XcsConfig,
};

#[test]
fn algorithm_is_a_kind_tagged_field_defaulting_to_strength() {
    let c = LcsConfig::from_json(r#"{"condition_len": 6, "action_len": 1}"#).unwrap();
    assert_eq!(c.algorithm, Algorithm::Strength {});
    assert!(c.to_json().contains(r#""algorithm":{"kind":"strength"}"#));
    let c = LcsConfig::from_json(
        r#"{"condition_len": 6, "action_len": 1, "population": 400,
            "algorithm": {"kind": "xcs", "beta": 0.15, "selection": {"kind": "tournament"}}}"#,
    )
    .unwrap();
    let Algorithm::Xcs(x) = c.algorithm else {
        panic!("{c:?}")
    };
    assert_eq!(x.beta, 0.15);
    assert_eq!(x.selection, Selection::Tournament { tau: 0.4 });
    assert_eq!(
        XcsConfig {
            beta: 0.2,
            selection: Selection::Roulette {},
            ..x
        },
        XcsConfig::default()
    );
    assert_eq!(LcsConfig::from_json(&c.to_json()).unwrap(), c);
    for (json, needle) in [
        (r#"{"algorithm": {"kind": "xcs", "betta": 0.1}}"#, "betta"),
        (r#"{"algorithm": {"kind": "xcsf"}}"#, "xcsf"),
        (
            r#"{"algorithm": {"kind": "xcs", "mu": 2}}"#,
            "'algorithm.mu' = 2",
        ),
        (
            r#"{"action_len": 2, "algorithm": {"kind": "xcs", "theta_mna": 5}}"#,
            "'algorithm.theta_mna' = 5",
        ),
    ] {
        let e = LcsConfig::from_json(json).unwrap_err().to_string();
        assert!(e.contains(needle), "{json}: {e}");
    }
}

#[test]
fn strength_lcs_is_the_classifier_system_bit_for_bit() {
    let config = LcsConfig {
        condition_len: 6,
        action_len: 1,
        population: 200,
        ..LcsConfig::default()
    };
    let mut direct = ClassifierSystem::new(config.clone(), 9).unwrap();
    let mut lcs = Lcs::new(config, 9).unwrap();
    let (msgs, outs) = tasks::multiplexer(2, 5_000, 3);
    let a = direct.run_single_step(&msgs, &outs, 1.0, 0.0);
    let b = lcs.run_single_step(&msgs, &outs, 1.0, 0.0);
    assert_eq!(a, b);
    assert_eq!(&lcs.to_bytes()[1..], direct.to_bytes().as_slice());
    let Rules::Strength(rows) = lcs.rules() else {
        panic!("strength rows")
    };
    assert_eq!(rows.len(), 200);
    assert_eq!(rows[7].rule, direct.rule_string(7));
    assert_eq!(rows[7].strength, direct.store().strengths()[7]);
}

#[test]
fn xcs_lcs_lists_rules_and_round_trips() {
    let mut config = LcsConfig {
        condition_len: 16,
        action_len: 3,
        population: 400,
        algorithm: Algorithm::xcs(),
        ..LcsConfig::default()
    };
    config.p_general = 0.33;
    let mut lcs = Lcs::new(config, 4).unwrap();
    let mut env = Maze::named(MazeName::Woods1, 5);
    tasks::run_trials(
        &mut lcs,
        &mut env,
        &tasks::Trials {
            explore_trials: 300,
            ..Default::default()
        },
    );
    assert!(lcs.counters().ga_calls > 0);
    let Rules::Xcs(rows) = lcs.rules() else {
        panic!("xcs rows")
    };
    assert_eq!(rows.len(), lcs.len());
    let micro: u64 = rows.iter().map(|r| u64::from(r.numerosity)).sum();
    assert!(micro <= 400);
    for r in &rows {
        assert_eq!(r.rule.len(), 16 + 1 + 3, "{}", r.rule);
        assert!(
            r.fitness > 0.0 && (0.0..=1.0).contains(&r.accuracy),
            "{r:?}"
        );
        assert!(r.numerosity >= 1 && r.action_set_size >= 1.0 - 1e-9);
    }
    let bytes = lcs.to_bytes();
    assert_eq!(bytes[0], 1);
    let mut back = Lcs::from_bytes(&bytes).unwrap();
    assert_eq!(back.rules(), lcs.rules());
    // Both go on identically.
    for _ in 0..200 {
        env.reset();
        let m = env.message().to_vec();
        assert_eq!(lcs.step(&m), back.step(&m));
        lcs.reinforce(0.5);
        back.reinforce(0.5);
        lcs.end_cycle();
        back.end_cycle();
    }
    assert_eq!(lcs.to_bytes(), back.to_bytes());
    let e = Lcs::from_bytes(&[7, 1, 2]).unwrap_err().to_string();
    assert!(e.contains("tag 7"), "{e}");
    assert!(Lcs::from_bytes(&[]).is_err());
    // Serde of the enum itself (how a controller holding an Lcs checkpoints it).
    let via_serde: Lcs = postcard::from_bytes(&postcard::to_stdvec(&lcs).unwrap()).unwrap();
    assert_eq!(via_serde.to_bytes(), lcs.to_bytes());
}

/// `acted_rule` names the classifier whose action was taken: the strength-based winner, or
/// XCS's fittest member of [A]; its masks spell the rule the listing shows.
#[test]
fn acted_rule_is_the_rule_that_acted() {
    let spell = |lcs: &Lcs, r: lcs_core::lcs::ActedRule, len: usize, alen: usize| {
        let mut s = String::new();
        lcs_core::condition::write_condition(&mut s, len, &[r.care], &[r.value]);
        s.push(':');
        lcs_core::condition::write_bits(&mut s, alen, r.action);
        let listed = match lcs.rules() {
            Rules::Strength(rows) => rows[r.index as usize].rule.clone(),
            Rules::Xcs(rows) => rows[r.index as usize].rule.clone(),
        };
        assert_eq!(s, listed);
        s
    };
    let config = LcsConfig {
        condition_len: 3,
        action_len: 1,
        population: 3,
        ..LcsConfig::default()
    };
    // The specific rule outbids the general one on 101 (same strength, SCS bids ∝ strength
    // here, so the larger strength wins).
    let mut lcs =
        Lcs::from_rules(config.clone(), &["###:0 10", "1#1:1 40", "000:0 90"], 1).unwrap();
    lcs.set_learning(false);
    assert_eq!(lcs.step(&[0b101]), 1);
    let r = lcs.acted_rule().unwrap();
    assert_eq!((r.index, spell(&lcs, r, 3, 1)), (1, "1#1:1".to_owned()));
    assert_eq!(lcs.step(&[0b000]), 0);
    assert_eq!(lcs.acted_rule().unwrap().index, 2);

    let xcs = LcsConfig {
        algorithm: Algorithm::Xcs(XcsConfig::default()),
        ..config
    };
    let mut lcs = Lcs::from_rules(xcs, &["1##:1 500", "1#1:1 900", "##1:0 100"], 1).unwrap();
    lcs.set_learning(false);
    let action = lcs.step(&[0b101]);
    let r = lcs.acted_rule().unwrap();
    assert_eq!(r.action, action);
    let x = lcs.as_xcs().unwrap();
    let f = x.population().fitnesses();
    assert!(
        x.action_set()
            .iter()
            .all(|&k| f[k as usize] <= f[r.index as usize])
    );
    spell(&lcs, r, 3, 1);
}
