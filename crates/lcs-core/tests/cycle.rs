//! The SCS major cycle in exact order (DESIGN B9, B10), checked by hand-computed strengths,
//! the analytic steady state of DESIGN (d)3, the fallback, and frozen mode.

use lcs_core::auction::AuctionConfig;
use lcs_core::bucket_brigade::PaymentConfig;
use lcs_core::ga::{GaConfig, GaTrigger};
use lcs_core::{ClassifierSystem, LcsConfig};

fn config(len: usize, alen: usize, sigma: f64, bb: bool) -> LcsConfig {
    LcsConfig {
        condition_len: len,
        action_len: alen,
        auction: AuctionConfig {
            bid_sigma: sigma,
            ..AuctionConfig::default()
        },
        payment: PaymentConfig {
            bucket_brigade: bb,
            ..PaymentConfig::default()
        },
        ga: GaConfig {
            trigger: GaTrigger::Never {},
            ..GaConfig::default()
        },
        ..LcsConfig::scs()
    }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * b.abs().max(1.0)
}

#[test]
fn auction_tax_clearinghouse_reinforcement_in_scs_order() {
    // cbid 0.1, bid tax 0.01, life tax 0.001, BB on, no noise.
    let mut lcs =
        ClassifierSystem::from_rules(config(2, 1, 0.0, true), &["1#:1 20", "#1:0 10"], 1).unwrap();
    // Cycle 1, message 11: both match; B = 2.0 and 1.0; classifier 0 wins.
    assert_eq!(lcs.step(&[0b11]), 1);
    assert_eq!(lcs.last().winner, 0);
    assert_eq!(lcs.last().match_set_size, 2);
    assert!(close(lcs.last().bid, 2.0));
    // Tax from the pre-auction strength, then the winner pays its bid to the old winner
    // (initially classifier 0, i.e. itself).
    let s = lcs.store().strengths();
    assert!(close(s[0], 20.0 - 0.011 * 20.0), "{s:?}");
    assert!(close(s[1], 10.0 - 0.011 * 10.0), "{s:?}");
    lcs.reinforce(1.0);
    assert!(close(lcs.store().strength(0), 20.78));
    lcs.end_cycle();
    // Cycle 2, message 01: only classifier 1 matches, bids 0.1 * 9.89; pays classifier 0.
    assert_eq!(lcs.step(&[0b01]), 0);
    assert_eq!(lcs.last().winner, 1);
    let b1 = 0.1 * 9.89;
    let s = lcs.store().strengths();
    assert!(close(s[0], 20.78 * 0.999 + b1), "{s:?}");
    assert!(close(s[1], 9.89 * 0.989 - b1), "{s:?}");
    assert!(close(lcs.total_strength(), lcs.ledger().expected_total()));
}

#[test]
fn analytic_steady_state_strength() {
    // S_ss = R / (cbid + Tax_bid + Tax_life) = 1 / 0.111 = 9.009 with BB off.
    let mut lcs =
        ClassifierSystem::from_rules(config(4, 4, 0.075, false), &["####:0001"], 3).unwrap();
    for _ in 0..500 {
        lcs.step(&[0b1010]);
        lcs.reinforce(1.0);
        lcs.end_cycle();
    }
    let s = lcs.store().strength(0);
    let expected = 1.0 / (0.1 + 0.01 + 0.001);
    eprintln!("steady state BB off: {s:.6} (analytic {expected:.6})");
    assert!((s - expected).abs() / expected < 0.01, "{s}");
    // With the bucket brigade the lone winner pays itself: S_ss = R / (Tax_bid + Tax_life).
    let mut lcs =
        ClassifierSystem::from_rules(config(4, 4, 0.075, true), &["####:0001"], 3).unwrap();
    for _ in 0..5000 {
        lcs.step(&[0b0110]);
        lcs.reinforce(1.0);
        lcs.end_cycle();
    }
    let s = lcs.store().strength(0);
    let expected = 1.0 / (0.01 + 0.001);
    eprintln!("steady state BB on: {s:.4} (analytic {expected:.4})");
    assert!((s - expected).abs() / expected < 0.01, "{s}");
}

#[test]
fn no_match_means_the_old_winner_acts_again_and_pays_its_stored_bid() {
    let mut lcs =
        ClassifierSystem::from_rules(config(2, 2, 0.0, false), &["00:01", "11:10"], 5).unwrap();
    assert_eq!(lcs.step(&[0b11]), 0b10);
    lcs.reinforce(0.0);
    lcs.end_cycle();
    let before = lcs.store().strength(1);
    let stored_bid = lcs.store().bids()[1];
    // 01 matches nobody: classifier 1 acts again, pays its stored bid (BB off: it leaves).
    assert_eq!(lcs.step(&[0b01]), 0b10);
    let rec = *lcs.last();
    assert!(rec.fallback);
    assert_eq!(rec.winner, 1);
    assert_eq!(rec.match_set_size, 0);
    assert_eq!(lcs.counters().fallback_events, 1);
    let after = lcs.store().strength(1);
    assert!(
        close(after, before * (1.0 - 0.001) - stored_bid),
        "{before} {after} {stored_bid}"
    );
}

#[test]
fn frozen_mode_is_deterministic_and_changes_no_strength() {
    let mut cfg = config(3, 1, 0.075, true);
    cfg.ga.trigger = GaTrigger::Period { period: 1 };
    // Equal strengths: ties go to the lowest index when frozen.
    let mut lcs = ClassifierSystem::from_rules(cfg, &["1##:1", "1##:0", "#1#:0 50"], 9).unwrap();
    lcs.set_learning(false);
    assert!(!lcs.learning());
    let before = lcs.store().strengths().to_vec();
    for m in 0..200u64 {
        let msg = m % 8;
        let a = lcs.step(&[msg]);
        let expected = if msg & 0b010 != 0 {
            0
        } else if msg & 0b100 != 0 {
            1
        } else {
            a
        };
        assert_eq!(a, expected, "message {msg:03b}");
        lcs.reinforce(1.0);
        lcs.end_cycle();
    }
    assert_eq!(lcs.store().strengths(), &before[..]);
    assert_eq!(lcs.counters().ga_calls, 0);
    assert_eq!(lcs.counters().cycles, 200);
    assert_eq!(lcs.counters().learning_cycles, 0);
    // Learning back on: taxes apply again and the GA fires every cycle.
    lcs.set_learning(true);
    lcs.step(&[0b111]);
    lcs.end_cycle();
    assert_ne!(lcs.store().strengths(), &before[..]);
    assert_eq!(lcs.counters().ga_calls, 1);
}

#[test]
fn ga_period_counts_learning_cycles() {
    let mut cfg = config(4, 2, 0.075, true);
    cfg.ga.trigger = GaTrigger::Period { period: 10 };
    let mut lcs = ClassifierSystem::new(cfg, 4).unwrap();
    for i in 0..100u64 {
        lcs.step(&[i % 16]);
        lcs.reinforce(if i % 3 == 0 { 1.0 } else { -1.0 });
        lcs.end_cycle();
    }
    assert_eq!(lcs.counters().ga_calls, 10);
    assert_eq!(lcs.store().len(), 100);
    // nselect = round(0.2 * 100 * 0.5) = 10 pairs per call.
    assert_eq!(lcs.last_ga().pairs, 10);
}
