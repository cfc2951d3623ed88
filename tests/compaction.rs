//! `Experiment::compacted` (docs/DECISIONS.md G5, G7): an XCS slot's population reduced to the
//! rules that answer every message phase C met as the whole population does, in a copy of the
//! run whose frozen tests then run the compacted rules; slots that cannot be compacted are
//! errors naming their field.

use dlcs::compaction::{phase_visits, slot_xcs};
use dlcs::{Error, Experiment, ExperimentConfig, LcsId, Phase};
use lcs_core::xcs::compaction::greedy_action;

fn trained(json: &str, seed: u64) -> Experiment {
    let mut e = Experiment::new(ExperimentConfig::from_json_str(json).unwrap(), seed).unwrap();
    e.run_to_end();
    e
}

/// The `xcs` preset (the default layout throughout) with the GA on in L1 (so that its rules
/// generalise), short phases.
const GA_L1: &str = r#"{"preset": "xcs", "schedule": {"phase_length": 600},
    "lcs": {"l1": {"algorithm": {"kind": "xcs", "do_ga": true, "mu_action": 0.0}}}}"#;

#[test]
fn compacted_slots_answer_every_message_of_phase_c_as_before_with_fewer_rules() {
    let e = trained(GA_L1, 1000);
    let (small, found) = e.compacted(&LcsId::ALL, Phase::C).unwrap();
    assert_eq!(found.len(), 5);
    for c in &found {
        let id = c.slot;
        let (whole, kept) = (slot_xcs(&e, id).unwrap(), slot_xcs(&small, id).unwrap());
        let visits = phase_visits(&e, id, Phase::C).unwrap();
        assert_eq!(c.compaction.agreement, 1.0, "{id}: {c:?}");
        assert_eq!(
            (c.before, c.after),
            (whole.population().len(), kept.population().len())
        );
        assert!(
            c.after >= 1 && c.after < c.before,
            "{id}: {} -> {}",
            c.before,
            c.after
        );
        // Messages that no rule matches (frozen XCS does not cover) are not compacted over.
        let matched = visits
            .iter()
            .filter(|(m, _)| greedy_action(whole.population(), m).is_some())
            .count();
        assert_eq!(c.compaction.messages, matched, "{id}");
        assert_eq!(c.visits, visits.iter().map(|v| v.1).sum::<u64>(), "{id}");
        // The kept rules' greedy answer on every message met is the whole population's.
        for (m, _) in &visits {
            assert_eq!(
                greedy_action(kept.population(), m),
                greedy_action(whole.population(), m),
                "{id}, message {m:?}"
            );
        }
        // Each compacted row is the rule of its origin, parameters unchanged.
        for (k, &o) in c.compaction.origin.iter().enumerate() {
            let (a, b) = (kept.population(), whole.population());
            assert_eq!(a.rule_string(k), b.rule_string(o), "{id}");
            assert_eq!(a.predictions()[k], b.predictions()[o], "{id}");
            assert_eq!(a.numerosities()[k], b.numerosities()[o], "{id}");
        }
    }
    // L1 with the GA holds rules of every message met and many more; compaction keeps few.
    let l1 = &found[0];
    assert!(
        l1.after * 4 <= l1.before,
        "L1: {} -> {}",
        l1.before,
        l1.after
    );
    // The original run is untouched.
    assert_eq!(
        slot_xcs(&e, LcsId::L1).unwrap().population().len(),
        l1.before
    );
}

#[test]
fn a_frozen_test_of_the_compacted_run_runs_the_compacted_rules() {
    let e = trained(GA_L1, 1001);
    let (small, found) = e.compacted(&[LcsId::L1], Phase::C).unwrap();
    let mut test = small.test_phase(None, None).unwrap();
    // The start of phase C (where frozen tests begin) holds the compacted L1 too.
    let n = slot_xcs(&test, LcsId::L1).unwrap().population().len();
    assert_eq!(n, found[0].after);
    test.run_to_end();
    let global = test.summary().get(Phase::C, dlcs::Metric::Global).unwrap();
    assert!((0.0..=1.0).contains(&global));
    // Frozen: still the compacted population after the test.
    assert_eq!(slot_xcs(&test, LcsId::L1).unwrap().population().len(), n);
}

fn field_of(e: Error) -> String {
    match e {
        Error::Config { field, .. } => field,
        other => panic!("expected a config error, got {other}"),
    }
}

#[test]
fn slots_that_cannot_be_compacted_are_errors_naming_their_field() {
    let strength = trained(
        r#"{"preset": "strength", "schedule": {"phase_length": 100}}"#,
        1000,
    );
    let e = strength.compacted(&[LcsId::L2], Phase::C).unwrap_err();
    assert!(e.to_string().contains("strength-based"), "{e}");
    assert_eq!(field_of(e), "lcs.l2.algorithm");

    let table = trained(
        r#"{"preset": "default", "schedule": {"phase_length": 100}, "learners": {"l3": {"kind": "table"}}}"#,
        1000,
    );
    assert_eq!(
        field_of(table.compacted(&[LcsId::L3], Phase::C).unwrap_err()),
        "learners.l3.kind"
    );
    // The other slots of that run compact.
    assert!(table.compacted(&[LcsId::L1], Phase::C).is_ok());

    let unrecorded = trained(
        r#"{"preset": "default", "schedule": {"phase_length": 100}, "recording": {"ceilings": false}}"#,
        1000,
    );
    let e = unrecorded.compacted(&[LcsId::L1], Phase::C).unwrap_err();
    assert_eq!(field_of(e), "recording.ceilings");
}
