//! Configuration defaults, validation errors, JSON, rule parsing errors, checkpoints.

use lcs_core::auction::{AuctionConfig, Selection};
use lcs_core::bucket_brigade::PaymentConfig;
use lcs_core::covering::{Covering, WeakMatchOf};
use lcs_core::ga::{ChildStrength, Crossover, GaConfig, GaScope, GaTrigger};
use lcs_core::{ClassifierLearner, ClassifierSystem, Error, LcsConfig, tasks};

#[test]
fn scs_is_the_standard_system_of_b22() {
    let c = LcsConfig::scs();
    assert_eq!((c.condition_len, c.action_len, c.population), (4, 4, 100));
    assert_eq!(
        (c.p_general, c.initial_strength, c.strength_min),
        (0.2, 10.0, 0.1)
    );
    let a = c.auction;
    assert_eq!(
        (a.cbid, a.bid_sigma, a.bid1, a.bid2, a.ebid1, a.ebid2),
        (0.1, 0.075, 1.0, 0.0, 1.0, 0.0)
    );
    assert_eq!((c.tax.bid_tax, c.tax.life_tax), (0.01, 0.001));
    assert!(c.payment.bucket_brigade);
    assert_eq!(c.ga.trigger, GaTrigger::Period { period: 100 });
    let g = c.ga;
    assert_eq!((g.proportion_select, g.p_mut, g.p_cross), (0.2, 0.02, 1.0));
    assert_eq!((g.crowding_factor, g.crowding_subpop), (3, 3));
    // The options added since keep SCS's rule in `scs()` (and in the sub-configs' Defaults,
    // which fill fields a checkpoint's config lacks).
    assert!(c.payment.across_problems);
    assert_eq!(c.ga.scope, GaScope::Population {});
    assert_eq!(c.ga.crossover, Crossover::ScsSites {});
    assert_eq!(c.ga.child_strength, ChildStrength::ParentsMean {});
    assert_eq!(c.covering, Covering::None {});
    assert_eq!(c.ga, GaConfig::default());
    assert_eq!(c.payment, PaymentConfig::default());
    c.validate().unwrap();
}

#[test]
fn defaults_are_scs_with_the_measured_changes() {
    // docs/DECISIONS.md S1-S9.
    let c = LcsConfig::default();
    let scs = LcsConfig::scs();
    assert_eq!(c.tax.life_tax, 0.0);
    assert!(c.payment.bucket_brigade && !c.payment.across_problems);
    assert_eq!(
        c.covering,
        Covering::MultiAction {
            k: None,
            p_dont_care: 0.33,
            weak_match_phi: Some(0.5),
            weak_match_of: WeakMatchOf::InitialStrength,
        }
    );
    assert_eq!(c.ga.trigger, GaTrigger::Period { period: 1000 });
    assert_eq!(c.ga.scope, GaScope::MatchSetParents {});
    assert_eq!(c.ga.crossover, Crossover::TwoPoint {});
    assert_eq!(
        c.ga.child_strength,
        ChildStrength::Fraction { fraction: 0.5 }
    );
    assert_eq!(
        c.auction.frozen_selection,
        Selection::RewardRate { power: None }
    );
    assert_eq!(
        AuctionConfig {
            frozen_selection: Selection::Max {},
            ..c.auction
        },
        scs.auction
    );
    // Everything else is SCS's.
    let same = LcsConfig {
        auction: c.auction,
        tax: c.tax,
        payment: c.payment,
        covering: c.covering,
        ga: c.ga,
        ..scs.clone()
    };
    assert_eq!(same, c);
    c.validate().unwrap();
}

#[test]
fn partial_json_is_merged_over_the_defaults() {
    // A partly given sub-config keeps the defaults' other fields, not the sub-config's own
    // Default (SCS's values).
    let c = LcsConfig::from_json(r#"{"ga": {"p_mut": 0.05}}"#).unwrap();
    let d = LcsConfig::default();
    assert_eq!(
        c.ga,
        GaConfig {
            p_mut: 0.05,
            ..d.ga
        }
    );
    // Same kind: its other fields stay; another kind: replaced wholesale.
    let c = LcsConfig::from_json(r#"{"covering": {"kind": "multi_action", "k": 2}}"#).unwrap();
    assert!(matches!(
        c.covering,
        Covering::MultiAction {
            k: Some(2),
            weak_match_phi: Some(_),
            ..
        }
    ));
    let c = LcsConfig::from_json(r#"{"covering": {"kind": "random"}}"#).unwrap();
    assert_eq!(c.covering, Covering::random());
    let c = LcsConfig::from_json(r#"{"ga": {"trigger": {"kind": "never"}}}"#).unwrap();
    assert_eq!(c.ga.trigger, GaTrigger::Never {});
    // Over SCS.
    let c = LcsConfig::from_json_over(r#"{"population": 7}"#, &LcsConfig::scs()).unwrap();
    assert_eq!(
        c,
        LcsConfig {
            population: 7,
            ..LcsConfig::scs()
        }
    );
    // Errors still name the field.
    let e =
        LcsConfig::from_json(r#"{"ga": {"child_strength": {"kind": "fraction", "fraction": 0}}}"#)
            .unwrap_err()
            .to_string();
    assert!(e.contains("ga.child_strength.fraction"), "{e}");
    let e = LcsConfig::from_json(r#"{"ga": {"crossover": {"kind": "three_point"}}}"#).unwrap_err();
    assert!(matches!(e, Error::Json(_)), "{e}");
    let e = LcsConfig::from_json(r#"{"payment": {"across": true}}"#).unwrap_err();
    assert!(e.to_string().contains("across"), "{e}");
}

fn field_of(c: LcsConfig) -> String {
    match c.validate() {
        Err(Error::Config { field, .. }) => field,
        other => panic!("expected a config error, got {other:?}"),
    }
}

#[test]
fn validation_names_the_field_and_value() {
    let mut c = LcsConfig::default();
    c.ga.p_mut = 1.5;
    assert_eq!(
        c.validate().unwrap_err().to_string(),
        "config field 'ga.p_mut' = 1.5: expected a probability in [0, 1]"
    );
    let d = LcsConfig::default;
    assert_eq!(
        field_of(LcsConfig {
            condition_len: 0,
            ..d()
        }),
        "condition_len"
    );
    assert_eq!(
        field_of(LcsConfig {
            action_len: 65,
            ..d()
        }),
        "action_len"
    );
    assert_eq!(
        field_of(LcsConfig {
            action_len: 0,
            ..d()
        }),
        "action_len"
    );
    assert_eq!(
        field_of(LcsConfig {
            population: 0,
            ..d()
        }),
        "population"
    );
    assert_eq!(
        field_of(LcsConfig {
            p_general: -0.1,
            ..d()
        }),
        "p_general"
    );
    let mut c = d();
    c.tax.life_tax = -0.001;
    assert_eq!(field_of(c), "tax.life_tax");
    let mut c = d();
    c.tax.bid_tax = f64::NAN;
    assert_eq!(field_of(c), "tax.bid_tax");
    let mut c = d();
    c.ga.trigger = GaTrigger::Period { period: 0 };
    assert_eq!(field_of(c), "ga.trigger.period");
    let c = LcsConfig {
        population: 2,
        initial_rules: vec!["01#:0110".into()],
        ..d()
    };
    let e = c.validate().unwrap_err().to_string();
    assert!(
        e.starts_with("config field 'initial_rules[0]' = '01#:0110'"),
        "{e}"
    );
    assert!(e.contains("4 positions"), "{e}");
    let c = LcsConfig {
        population: 2,
        initial_rules: vec!["01#1:0110".into(), "01x1:0110".into()],
        ..d()
    };
    let e = c.validate().unwrap_err().to_string();
    assert!(
        e.starts_with("config field 'initial_rules[1]'") && e.contains("position 3"),
        "{e}"
    );
}

#[test]
fn json_reads_tagged_strategies_and_rejects_unknown_keys() {
    let c = LcsConfig::from_json(
        r#"{"condition_len": 6, "ga": {"trigger": {"kind": "period", "period": 5000}}}"#,
    )
    .unwrap();
    assert_eq!(c.condition_len, 6);
    assert_eq!(c.ga.trigger, GaTrigger::Period { period: 5000 });
    assert_eq!(c.ga.p_mut, 0.02);
    let c = LcsConfig::from_json(
        r#"{"ga": {"trigger": {"kind": "never"}}, "covering": {"kind": "none"}}"#,
    )
    .unwrap();
    assert_eq!(c.ga.trigger, GaTrigger::Never {});
    assert!(matches!(
        LcsConfig::from_json(r#"{"ga": {"p_mutt": 0.1}}"#),
        Err(Error::Json(_))
    ));
    assert!(matches!(
        LcsConfig::from_json(r#"{"ga": {"p_mut": 2.0}}"#),
        Err(Error::Config { .. })
    ));
    let back = LcsConfig::from_json(&c.to_json()).unwrap();
    assert_eq!(back, c);
    // A key beside a parameterless kind is refused too, with or without the kind in the text
    // (the merge keeps the default's `standard`).
    for text in [
        r#"{"tax": {"rule": {"kind": "standard", "kapa_b": 3}}}"#,
        r#"{"tax": {"rule": {"kapa_b": 3}}}"#,
        r#"{"covering": {"kind": "none", "k": 3}}"#,
        r#"{"algorithm": {"kind": "strength", "beta": 0.2}}"#,
    ] {
        let e = LcsConfig::from_json(text).unwrap_err().to_string();
        assert!(e.contains("unknown field"), "{text}: {e}");
    }
}

#[test]
fn rule_parse_errors_name_the_rule_and_position() {
    let c = LcsConfig::default();
    let e = ClassifierSystem::from_rules(c.clone(), &["01#1:0110", "01#1:01a0"], 1).unwrap_err();
    assert_eq!(
        e.to_string(),
        "rule 1 '01#1:01a0' at position 8: expected 0 or 1 in the action, found 'a'"
    );
    let e = ClassifierSystem::from_rules(c.clone(), &["0?#1:0110"], 1).unwrap_err();
    assert!(
        matches!(
            e,
            Error::Rule {
                index: 0,
                position: 2,
                ..
            }
        ),
        "{e}"
    );
    let e = ClassifierSystem::from_rules(c.clone(), &["01#10110"], 1).unwrap_err();
    assert!(e.to_string().contains("expected ':'"), "{e}");
    let e = ClassifierSystem::from_rules(c, &["01#1:0110 -3"], 1).unwrap_err();
    assert!(e.to_string().contains("strength"), "{e}");
}

#[test]
fn rules_print_as_written_and_strength_is_optional() {
    let lcs =
        ClassifierSystem::from_rules(LcsConfig::default(), &["01#1:0110", "####:1111 2.5"], 1)
            .unwrap();
    assert_eq!(lcs.rule_string(0), "01#1:0110");
    assert_eq!(lcs.rule_string(1), "####:1111");
    assert_eq!(lcs.store().strengths(), &[10.0, 2.5]);
    assert_eq!(lcs.store().action(0), 0b0110);
    assert!(lcs.store().matches(0, &[0b0111]) && lcs.store().matches(0, &[0b0101]));
    assert!(!lcs.store().matches(0, &[0b1101]));
    assert_eq!(lcs.config().population, 2);
}

fn drive(lcs: &mut ClassifierSystem, n: usize, seed: u64) {
    let (m, o) = tasks::multiplexer(2, n, seed);
    lcs.run_single_step(&m, &o, 1.0, -0.5);
}

fn mux_config() -> LcsConfig {
    let mut c = LcsConfig {
        condition_len: 6,
        action_len: 1,
        p_general: 0.4,
        ..LcsConfig::default()
    };
    c.ga.trigger = GaTrigger::Period { period: 50 };
    c
}

#[test]
fn same_seed_same_run_and_checkpoints_resume_exactly() {
    let mut a = ClassifierSystem::new(mux_config(), 42).unwrap();
    let mut b = ClassifierSystem::new(mux_config(), 42).unwrap();
    drive(&mut a, 3000, 7);
    drive(&mut b, 3000, 7);
    assert_eq!(a.to_bytes(), b.to_bytes());
    assert!(a.counters().ga_calls > 0);
    let mut c = ClassifierSystem::new(mux_config(), 43).unwrap();
    drive(&mut c, 3000, 7);
    assert_ne!(a.to_bytes(), c.to_bytes());

    // Checkpoint mid-run, resume, and compare with the uninterrupted run.
    let mut resumed = ClassifierSystem::from_bytes(&a.to_bytes()).unwrap();
    assert_eq!(resumed.config(), a.config());
    drive(&mut a, 2000, 8);
    drive(&mut resumed, 2000, 8);
    assert_eq!(a.to_bytes(), resumed.to_bytes());
    assert!(matches!(
        ClassifierSystem::from_bytes(&[1, 2, 3]),
        Err(Error::Checkpoint(_))
    ));
}

#[test]
fn derive_seed_gives_distinct_reproducible_streams() {
    use lcs_core::rng::derive_seed;
    assert_eq!(derive_seed(1, 2), derive_seed(1, 2));
    let seeds: std::collections::BTreeSet<u64> = (0..1000).map(|s| derive_seed(12345, s)).collect();
    assert_eq!(seeds.len(), 1000);
    assert_ne!(derive_seed(1, 0), derive_seed(2, 0));
}

/// A strength-only field written beside an XCS algorithm is refused with its path; a
/// complete XCS config (which repeats the base's values) and XCS's own fields are read
/// (docs/DECISIONS.md R3).
#[test]
fn strength_only_fields_beside_xcs_are_refused() {
    for (text, field) in [
        (
            r#"{"algorithm": {"kind": "xcs"}, "tax": {"bid_tax": 0.5}}"#,
            "tax.bid_tax",
        ),
        (
            r#"{"algorithm": {"kind": "xcs"}, "initial_strength": 2}"#,
            "initial_strength",
        ),
        (
            r#"{"algorithm": {"kind": "xcs"}, "ga": {"trigger": {"kind": "never"}}}"#,
            "ga.trigger.kind",
        ),
    ] {
        match LcsConfig::from_json(text) {
            Err(Error::Config { field: f, message }) => {
                assert_eq!(f, field, "{text}");
                assert!(message.contains("the algorithm is xcs"), "{message}");
            }
            other => panic!("{text}: {other:?}"),
        }
    }
    let mut xcs = LcsConfig::default();
    xcs.algorithm = lcs_core::Algorithm::xcs();
    assert_eq!(LcsConfig::from_json(&xcs.to_json()).unwrap(), xcs);
    let c = LcsConfig::from_json(
        r#"{"algorithm": {"kind": "xcs"}, "population": 50, "p_general": 0.5}"#,
    )
    .unwrap();
    assert_eq!((c.population, c.p_general), (50, 0.5));
    // Beside the strength-based system the same field is read.
    assert_eq!(
        LcsConfig::from_json(r#"{"tax": {"bid_tax": 0.5}}"#)
            .unwrap()
            .tax
            .bid_tax,
        0.5
    );
}
