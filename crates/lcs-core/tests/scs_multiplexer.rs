//! Goldberg 1989's 6-multiplexer runs with SCS (DESIGN (d)2, Figs 6.18-6.22), single step:
//! reward 1.0 for the correct output, 0 otherwise; bucket brigade off, life tax 0.

use lcs_core::auction::AuctionConfig;
use lcs_core::bucket_brigade::PaymentConfig;
use lcs_core::ga::{GaConfig, GaTrigger};
use lcs_core::taxation::TaxConfig;
use lcs_core::{ClassifierLearner, ClassifierSystem, LcsConfig, tasks};

const PERFECT: [&str; 10] = [
    "###000:0", "###100:1", "##0#01:0", "##1#01:1", "#0##10:0", "#1##10:1", "0###11:0", "1###11:1",
    "######:0", "######:1",
];
const LESSTHAN: [&str; 7] = [
    "###000:0", "##0#01:0", "#0##10:0", "0###11:0", "######:1", "0###11:1", "######:0",
];

/// SCS data files' parameters: cbid 0.1, bidsigma 0.075, bidtax 0.01, lifetax 0, BB off, GA off.
fn scs_config(bid1: f64, bid2: f64) -> LcsConfig {
    LcsConfig {
        condition_len: 6,
        action_len: 1,
        auction: AuctionConfig {
            cbid: 0.1,
            bid_sigma: 0.075,
            bid1,
            bid2,
            ebid1: bid1,
            ebid2: bid2,
            ..AuctionConfig::default()
        },
        tax: TaxConfig {
            bid_tax: 0.01,
            life_tax: 0.0,
            ..TaxConfig::default()
        },
        payment: PaymentConfig {
            bucket_brigade: false,
            ..PaymentConfig::default()
        },
        ga: GaConfig {
            trigger: GaTrigger::Never {},
            ..GaConfig::default()
        },
        ..LcsConfig::scs()
    }
}

/// Correctness of each of `n` iterations on random 6-multiplexer signals.
fn run(lcs: &mut ClassifierSystem, n: usize, seed: u64) -> Vec<bool> {
    let (messages, outputs) = tasks::multiplexer(2, n, seed);
    lcs.run_single_step(&messages, &outputs, 1.0, 0.0)
}

fn proportion(v: &[bool]) -> f64 {
    v.iter().filter(|&&c| c).count() as f64 / v.len() as f64
}

#[test]
fn multiplexer_semantics_match_scs() {
    // Address = the two rightmost bits (least significant first), data bits to their left.
    for rule in PERFECT.iter().take(8) {
        let (cond, action) = rule.split_once(':').unwrap();
        let action: u64 = action.parse().unwrap();
        for m in 0u64..64 {
            let text = format!("{m:06b}");
            let matched = cond
                .chars()
                .zip(text.chars())
                .all(|(c, b)| c == '#' || c == b);
            if matched {
                assert_eq!(
                    tasks::multiplexer_output(2, m),
                    action,
                    "rule {rule} message {text}"
                );
            }
        }
    }
}

#[test]
fn fig_6_18_perfect_rules_reach_090_within_1000_iterations() {
    for seed in 0..5 {
        let mut lcs = ClassifierSystem::from_rules(scs_config(1.0, 0.0), &PERFECT, seed).unwrap();
        let correct = run(&mut lcs, 1000, 100 + seed);
        let all_time = proportion(&correct);
        eprintln!("perfect seed {seed}: all-time proportion correct after 1000 = {all_time:.3}");
        assert!(all_time >= 0.9, "seed {seed}: {all_time}");
        // Good rules gain strength, the general ones lose it.
        let s = lcs.store().strengths();
        let min_perfect = s[..8].iter().copied().fold(f64::INFINITY, f64::min);
        assert!(min_perfect > s[8].max(s[9]), "strengths {s:?}");
    }
}

/// Mean proportion correct over the last 1000 of 5000 iterations, over 10 seeds.
fn lessthan_last_1000(bid1: f64, bid2: f64) -> f64 {
    let mut total = 0.0;
    for seed in 0..10 {
        let mut lcs =
            ClassifierSystem::from_rules(scs_config(bid1, bid2), &LESSTHAN, seed).unwrap();
        let correct = run(&mut lcs, 5000, 200 + seed);
        total += proportion(&correct[4000..]);
    }
    total / 10.0
}

#[test]
fn fig_6_19_6_20_default_hierarchy_needs_specificity_bidding() {
    let flat = lessthan_last_1000(1.0, 0.0);
    let dh = lessthan_last_1000(0.25, 0.125);
    eprintln!("lessthan last-1000 mean over 10 seeds: bid2 = 0: {flat:.3}; bid2 = 0.125: {dh:.3}");
    assert!(dh >= 0.95, "with specificity bidding: {dh}");
    assert!(dh - flat >= 0.04, "flat {flat} vs DH {dh}");
}

/// Proportion correct over the last 5000 of `n` iterations, mean over 5 seeds, of 100 random
/// classifiers (pgeneral 0.5) with DH bidding.
fn class100(n: usize, ga: GaTrigger) -> f64 {
    let mut total = 0.0;
    for seed in 0..5 {
        let mut config = scs_config(0.25, 0.125);
        config.population = 100;
        config.p_general = 0.5;
        config.ga.trigger = ga;
        let mut lcs = ClassifierSystem::new(config, seed).unwrap();
        let correct = run(&mut lcs, n, 300 + seed);
        total += proportion(&correct[n - 5000..]);
    }
    total / 5.0
}

#[test]
fn fig_6_21_6_22_random_classifiers_learn_and_the_ga_helps() {
    let n = 40_000;
    let no_ga = class100(n, GaTrigger::Never {});
    let ga = class100(n, GaTrigger::Period { period: 5000 });
    eprintln!("class100 last-5000 of {n}, 5 seeds: GA off {no_ga:.3}, GA every 5000 {ga:.3}");
    assert!(no_ga > 0.6, "without GA: {no_ga}");
    assert!(ga > no_ga + 0.02, "GA {ga} vs none {no_ga}");
}
