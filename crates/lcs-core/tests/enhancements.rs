//! Each enhancement of DESIGN B11-B18 and the niche GA of (g) on hand-made populations: one test
//! (at least) per strategy showing its own effect, and checkpoint round trips for all of them.

mod common;

use lcs_core::auction::AuctionRule;
use lcs_core::bucket_brigade::PaymentRule;
use lcs_core::condition::parse_bits;
use lcs_core::covering::{Covering, WeakMatchOf};
use lcs_core::ga::{GaConfig, GaScope, GaTrigger};
use lcs_core::oscillation::Oscillation;
use lcs_core::store::Origin;
use lcs_core::taxation::TaxRule;
use lcs_core::{ClassifierSystem, Error, LcsConfig};

/// Deterministic system: no bid noise, no taxes, no bucket brigade, no GA.
fn quiet(len: usize, alen: usize) -> LcsConfig {
    let mut c = LcsConfig {
        condition_len: len,
        action_len: alen,
        strength_min: 0.0,
        ..LcsConfig::scs()
    };
    c.auction.bid_sigma = 0.0;
    c.tax.bid_tax = 0.0;
    c.tax.life_tax = 0.0;
    c.payment.bucket_brigade = false;
    c.ga = GaConfig {
        trigger: GaTrigger::Never {},
        ..GaConfig::default()
    };
    c
}

fn msg(bits: &str) -> Vec<u64> {
    parse_bits(bits).unwrap()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1.0)
}

fn cycle(lcs: &mut ClassifierSystem, m: &str, reward: f64) -> u64 {
    let a = lcs.step(&msg(m));
    lcs.reinforce(reward);
    lcs.end_cycle();
    a
}

fn rows(lcs: &ClassifierSystem) -> Vec<String> {
    (0..lcs.store().len()).map(|i| lcs.rule_string(i)).collect()
}

// ---------------------------------------------------------------- B11 enhanced taxation

#[test]
fn enhanced_tax_rho_tracks_punished_wins() {
    let mut c = quiet(2, 1);
    c.tax.rule = TaxRule::enhanced();
    let mut lcs = ClassifierSystem::from_rules(c, &["10:1", "01:1"], 1).unwrap();
    for _ in 0..2 {
        cycle(&mut lcs, "10", 1.0); // reliable
        cycle(&mut lcs, "01", -1.0); // error-prone
    }
    // ρ ← 0.8 ρ + 0.2 [r < 0]: 0.2, then 0.36.
    assert_eq!(lcs.store().rho()[0], 0.0);
    assert!(close(lcs.store().rho()[1], 0.36));
}

#[test]
fn enhanced_tax_drains_error_prone_bidders_and_idle_classifiers_faster() {
    // Two bidders that both match `11` and a never-matching idle rule; in the measured cycle
    // strength moves by the taxes and the winner's payment (added back below).
    let run = |rule: TaxRule| {
        let mut c = quiet(2, 1);
        c.tax.rule = rule;
        c.tax.bid_tax = 0.01;
        c.tax.life_tax = 0.001;
        let mut lcs =
            ClassifierSystem::from_rules(c, &["1#:1 10", "#1:0 10", "00:1 10"], 3).unwrap();
        // Rule 1 wins and is punished on `01`, rule 0 wins and is rewarded on `10`.
        for _ in 0..3 {
            cycle(&mut lcs, "10", 0.5);
            cycle(&mut lcs, "01", -0.5);
        }
        let before: Vec<f64> = lcs.store().strengths().to_vec();
        let rho = lcs.store().rho().to_vec();
        lcs.step(&msg("11"));
        lcs.reinforce(0.0);
        lcs.end_cycle();
        let after = lcs.store().strengths().to_vec();
        (before, after, rho, lcs.winner(), lcs.last().payment)
    };
    let (before, after, rho, w, paid) = run(TaxRule::enhanced());
    assert!(rho[1] > 0.0 && rho[0] == 0.0);
    let kept = |i: usize| {
        let mut s = after[i];
        if i == w {
            s += paid; // the winner's payment is not a tax
        }
        s / before[i]
    };
    // Reliable bidder: 1 − c_lt − c_bt; error-prone: 1 − c_lt − c_bt (1 + κ_b ρ).
    assert!(close(kept(0), 1.0 - 0.001 - 0.01));
    assert!(close(kept(1), 1.0 - 0.001 - 0.01 * (1.0 + 5.0 * rho[1])));
    assert!(kept(1) < kept(0));
    // The idle rule (never matched, 6 cycles old): c_lt (1 + κ_l · 6/100).
    assert!(close(kept(2), 1.0 - 0.001 * (1.0 + 9.0 * 6.0 / 100.0)));

    // The standard rule taxes both bidders alike.
    let (before, after, _, w, paid) = run(TaxRule::Standard {});
    let kept = |i: usize| (after[i] + if i == w { paid } else { 0.0 }) / before[i];
    assert!(close(kept(0), kept(1)));
}

#[test]
fn enhanced_life_tax_grows_with_idleness_up_to_tau() {
    let mut c = quiet(2, 1);
    c.tax.rule = TaxRule::enhanced();
    c.tax.life_tax = 0.001;
    c.auction.cbid = 0.0; // no bids: only the life tax moves strength
    let mut lcs = ClassifierSystem::from_rules(c, &["11:1 10", "00:1 10"], 5).unwrap();
    let mut last = lcs.store().strengths().to_vec();
    for t in 0..250u64 {
        cycle(&mut lcs, "11", 0.0);
        let s = lcs.store().strengths().to_vec();
        // Rule 0 matches every cycle (idle 0): the base rate.
        assert!(close(s[0] / last[0], 1.0 - 0.001), "t {t}");
        // Rule 1 never matches: idle = t (cycles since birth), capped at τ = 100.
        let idle = (t as f64).min(100.0);
        assert!(
            close(s[1] / last[1], 1.0 - 0.001 * (1.0 + 9.0 * idle / 100.0)),
            "t {t}"
        );
        last = s;
    }
    assert!(lcs.store().strength(1) < lcs.store().strength(0));
}

// ---------------------------------------------------------------- B12 gated payment

#[test]
fn the_gate_withholds_the_payment_after_a_punished_old_winner() {
    let run = |rule: PaymentRule| {
        let mut c = quiet(2, 1);
        c.payment.bucket_brigade = true;
        c.payment.rule = rule;
        let mut lcs = ClassifierSystem::from_rules(c, &["1#:1 10", "0#:1 10"], 1).unwrap();
        cycle(&mut lcs, "10", -1.0); // rule 0 wins, pays 1 and is punished
        let s0 = lcs.store().strength(0);
        lcs.step(&msg("01")); // rule 1 wins and pays its bid 1.0
        let after = lcs.store().strength(0);
        lcs.reinforce(1.0);
        lcs.end_cycle();
        lcs.step(&msg("10")); // rule 0 wins; its old winner (rule 1) was rewarded
        let paid = lcs.last().payment;
        (s0, after, lcs.store().strength(1), paid, *lcs.ledger())
    };
    let (s0, after, s1, paid, ledger) = run(PaymentRule::Gated {});
    assert!(
        close(after, s0),
        "withheld: the punished old winner receives nothing"
    );
    // Withheld twice: in cycle 1 the initial old winner had no reinforcement yet.
    assert!(
        close(ledger.payments_out, 2.0),
        "the withheld bids left the system"
    );
    // Rule 1 (rewarded) was paid rule 0's bid: 10 − 1 + 1 + 0.1·8.
    assert!(close(s1, 10.0 + 0.1 * 8.0) && close(paid, 0.8));

    let (s0, after, _, _, ledger) = run(PaymentRule::Standard {});
    assert!(close(after, s0 + 1.0), "ungated: the old winner is paid");
    assert_eq!(ledger.payments_out, 0.0);
}

// ---------------------------------------------------------------- B14 steady-state trigger

#[test]
fn the_steady_state_trigger_fires_on_a_flat_series_and_not_on_a_rising_one() {
    // cbid 0 and no taxes: strength moves only by the rewards.
    let run = |reward: f64, cycles: usize| {
        let mut c = quiet(2, 1);
        c.auction.cbid = 0.0;
        c.ga.trigger = GaTrigger::steady_state();
        c.ga.p_mut = 0.0;
        let mut lcs =
            ClassifierSystem::from_rules(c, &["1#:1", "0#:0", "##:1", "11:0"], 9).unwrap();
        let mut calls = Vec::new();
        for t in 1..=cycles {
            cycle(&mut lcs, if t % 2 == 0 { "10" } else { "01" }, reward);
            let tr = *lcs.steady_state().unwrap();
            assert_eq!(tr.t, t as u64);
            if tr.ga_called {
                assert!(lcs.last().ga);
                calls.push((t, tr.forced));
            }
        }
        (calls, *lcs.steady_state().unwrap(), lcs.counters().ga_calls)
    };
    // Flat: steady as soon as T_min = 50 has passed (2W = 40 < 50), so every 50 cycles.
    let (calls, tr, n) = run(0.0, 200);
    assert_eq!(
        calls,
        vec![(50, false), (100, false), (150, false), (200, false)]
    );
    assert_eq!((tr.ga_steady, tr.ga_forced, n), (4, 0, 4));
    assert!(tr.steady && tr.delta_strength < 0.01 && tr.delta_bid < 0.05);
    // Rising (+1 per cycle on a total of 40): never steady, forced at T_max = 300.
    let (calls, tr, _) = run(1.0, 320);
    assert_eq!(calls, vec![(300, true)]);
    assert_eq!((tr.ga_steady, tr.ga_forced, tr.last_ga_t), (0, 1, 300));
}

#[test]
fn period_triggers_expose_no_steady_state_trace() {
    let lcs = ClassifierSystem::from_rules(quiet(2, 1), &["1#:1"], 1).unwrap();
    assert!(lcs.steady_state().is_none());
}

// ---------------------------------------------------------------- (g) niche GA

#[test]
fn the_niche_ga_only_touches_match_set_members() {
    let mut rules = vec!["11##:0", "1#1#:1", "111#:0", "#111:1", "1##1:0"];
    let others = [
        "0###:1", "00##:0", "0#0#:1", "000#:0", "#000:1", "0##0:0", "00#0:1", "0#00:0", "##00:1",
        "#0#0:0", "0000:1", "0001:0", "0010:1", "0100:0", "1000:1",
    ];
    rules.extend(others);
    let run = |scope: GaScope| {
        let mut c = quiet(4, 1);
        c.ga.scope = scope;
        c.ga.proportion_select = 1.0;
        let mut lcs = ClassifierSystem::from_rules(c, &rules, 11).unwrap();
        let before = rows(&lcs);
        let ids = lcs.store().ids().to_vec();
        lcs.step(&msg("1111"));
        let m: Vec<usize> = lcs.match_set().iter().map(|&k| k as usize).collect();
        assert_eq!(m, vec![0, 1, 2, 3, 4]);
        lcs.run_ga();
        let touched: Vec<usize> = (0..rules.len())
            .filter(|&i| lcs.store().ids()[i] != ids[i])
            .collect();
        (m, touched, before, rows(&lcs), lcs.last_ga().pairs)
    };
    let (m, touched, before, after, pairs) = run(GaScope::MatchSet {});
    assert_eq!(pairs, 3, "round(1.0 · |M| · 0.5) = round(2.5)");
    assert!(!touched.is_empty());
    assert!(
        touched.iter().all(|i| m.contains(i)),
        "replaced {touched:?} outside M"
    );
    for i in 5..rules.len() {
        assert_eq!(after[i], before[i]);
    }
    // Whole-population scope with the same seed reaches outside M.
    let (m, touched, _, _, pairs) = run(GaScope::Population {});
    assert_eq!(pairs, 10);
    assert!(touched.iter().any(|i| !m.contains(i)));
}

#[test]
fn the_niche_ga_needs_two_members() {
    let mut c = quiet(2, 1);
    c.ga.scope = GaScope::MatchSet {};
    let mut lcs = ClassifierSystem::from_rules(c, &["11:1", "00:0", "01:1"], 1).unwrap();
    let before = lcs.to_bytes();
    lcs.step(&msg("11"));
    lcs.run_ga();
    assert_eq!(lcs.last_ga().pairs, 0);
    let mut fresh = ClassifierSystem::from_bytes(&before).unwrap();
    fresh.step(&msg("11"));
    assert_eq!(rows(&lcs), rows(&fresh));
}

// ---------------------------------------------------------------- B16 covering

fn unmatched_population() -> Vec<&'static str> {
    vec![
        "0###:0000",
        "00##:0001",
        "0#0#:0010",
        "0##0:0011",
        "#0##:0100",
        "##0#:0101",
    ]
}

#[test]
fn covering_a_creates_a_matching_rule_that_wins_the_same_cycle() {
    let mut c = quiet(4, 4);
    c.covering = Covering::random();
    let mut lcs = ClassifierSystem::from_rules(c, &unmatched_population(), 4).unwrap();
    let mean = lcs.total_strength() / 6.0;
    let m = msg("1111");
    lcs.step(&m);
    let r = *lcs.last();
    assert!(r.covered && !r.fallback);
    assert_eq!(r.match_set_size, 1);
    let w = lcs.winner();
    assert!(lcs.store().matches(w, &m));
    assert_eq!(lcs.store().origins()[w], Origin::Cover);
    assert_eq!(lcs.match_set(), &[w as u32]);
    // Born with the mean strength, then paid its bid in this cycle's clearinghouse.
    assert!(close(lcs.store().strength(w) + lcs.last().payment, mean));
    assert!(lcs.last().payment > 0.0);
    assert_eq!(lcs.store().n_win()[w], 1);
    assert_eq!(
        (
            lcs.counters().cover_events,
            lcs.counters().covered_classifiers
        ),
        (1, 1)
    );
    assert_eq!(lcs.counters().fallback_events, 0);
}

#[test]
fn without_covering_the_old_winner_acts_again() {
    let mut lcs = ClassifierSystem::from_rules(quiet(4, 4), &unmatched_population(), 4).unwrap();
    lcs.step(&msg("1111"));
    assert!(lcs.last().fallback && !lcs.last().covered);
    assert_eq!(lcs.counters().cover_events, 0);
}

#[test]
fn covering_d_creates_k_matching_rules_with_distinct_actions() {
    let mut c = quiet(4, 4);
    c.covering = Covering::multi_action();
    let rules: Vec<&str> = unmatched_population()
        .into_iter()
        .chain(["0000:1111", "0001:1110"])
        .collect();
    let mut lcs = ClassifierSystem::from_rules(c, &rules, 8).unwrap();
    let m = msg("1111");
    lcs.step(&m);
    let created: Vec<usize> = (0..rules.len())
        .filter(|&i| lcs.store().origins()[i] == Origin::Cover)
        .collect();
    assert_eq!(created.len(), 4, "k = min(4, 2^4)");
    let mut actions: Vec<u64> = created.iter().map(|&i| lcs.store().action(i)).collect();
    actions.sort_unstable();
    actions.dedup();
    assert_eq!(actions.len(), 4, "distinct actions");
    let cond = lcs.store().condition(created[0]);
    for &i in &created {
        assert!(lcs.store().matches(i, &m));
        assert_eq!(lcs.store().condition(i), cond, "one condition for all k");
    }
    assert_eq!(lcs.match_set().len(), 4);
    assert!(created.contains(&lcs.winner()));
    assert_eq!(lcs.counters().covered_classifiers, 4);
    assert_eq!(lcs.counters().cover_events, 1);
}

#[test]
fn covering_b_generalises_the_nearest_classifier() {
    let mut c = quiet(4, 4);
    c.covering = Covering::GeneraliseNearest {
        weak_match_phi: None,
        weak_match_of: WeakMatchOf::PopulationMean,
    };
    // Match scores for 1110: 1100 → 3 (positions 1, 2, 4), 0011 → 1, 01#1 → 1.
    let rules = ["1100:0110", "0011:0101", "01#1:1000", "0000:0001"];
    let mut lcs = ClassifierSystem::from_rules(c, &rules, 2).unwrap();
    lcs.step(&msg("1110"));
    assert!(lcs.last().covered);
    assert_eq!(lcs.rule_string(lcs.winner()), "11#0:0110");
}

#[test]
fn covering_c_specialises_a_roulette_parent_toward_the_message() {
    let mut c = quiet(4, 4);
    c.covering = Covering::Specialise {
        weak_match_phi: None,
        weak_match_of: WeakMatchOf::PopulationMean,
    };
    // Rule 0 carries almost all the strength, so the roulette draws it.
    let rules = [
        "1#0#:0001 1000",
        "0011:0101 0.001",
        "0000:1111 0.001",
        "0110:1010 0.001",
    ];
    let mut lcs = ClassifierSystem::from_rules(c, &rules, 6).unwrap();
    lcs.step(&msg("1111"));
    let w = lcs.winner();
    assert!(lcs.last().covered);
    // Specific positions take the message bits, the #s stay: 1#0# → 1#1#.
    assert!(lcs.rule_string(w).starts_with("1#1#:"));
    assert_eq!(lcs.store().origins()[w], Origin::Cover);
}

#[test]
fn covering_stays_active_when_frozen() {
    let mut c = quiet(4, 4);
    c.covering = Covering::random();
    c.tax.bid_tax = 0.01;
    let mut lcs = ClassifierSystem::from_rules(c, &unmatched_population(), 4).unwrap();
    lcs.set_learning(false);
    lcs.step(&msg("1111"));
    let w = lcs.winner();
    assert!(lcs.last().covered);
    let s = lcs.store().strength(w);
    lcs.reinforce(5.0);
    lcs.end_cycle();
    assert_eq!(
        lcs.store().strength(w),
        s,
        "frozen: the new rule is not reinforced"
    );
}

#[test]
fn the_weak_match_trigger_covers_a_message_matched_only_weakly() {
    let rules = [
        "1111:0000 0.01",
        "0000:0001 10",
        "0011:0010 10",
        "0101:0100 10",
    ];
    let run = |phi: Option<f64>| {
        let mut c = quiet(4, 4);
        c.covering = Covering::Random {
            p_dont_care: 0.33,
            weak_match_phi: phi,
            weak_match_of: WeakMatchOf::PopulationMean,
        };
        let mut lcs = ClassifierSystem::from_rules(c, &rules, 3).unwrap();
        lcs.step(&msg("1111"));
        (lcs.last().covered, lcs.match_set().len())
    };
    // Σ_M S = 0.01 < 0.5 · mean S ≈ 3.75.
    let (covered, m) = run(Some(0.5));
    assert!(covered && m >= 1);
    assert_eq!(run(None), (false, 1));
}

#[test]
fn cover_effector_copies_a_punished_winner_with_another_action() {
    let mut c = quiet(4, 2);
    c.covering = Covering::CoverEffector {};
    let rules = ["1#1#:01", "0000:00", "0001:11", "0010:10"];
    let mut lcs = ClassifierSystem::from_rules(c, &rules, 5).unwrap();
    cycle(&mut lcs, "1111", 1.0);
    assert_eq!(
        lcs.counters().cover_events,
        0,
        "a rewarded win is no mistake"
    );
    cycle(&mut lcs, "1111", -1.0);
    assert_eq!(lcs.counters().cover_events, 1);
    assert_eq!(lcs.rule_string(0), "1#1#:01", "the punished parent stays");
    let child = (1..4)
        .find(|&i| lcs.store().origins()[i] == Origin::Cover)
        .unwrap();
    let text = lcs.rule_string(child);
    // One # specialised to the message bit (1), a different action.
    assert!(["111#", "1#11"].contains(&&text[..4]), "{text}");
    assert_ne!(&text[5..], "01");
}

// ---------------------------------------------------------------- B17 Mutespec

fn mutespec_config() -> LcsConfig {
    let mut c = quiet(4, 4);
    c.oscillation = Oscillation::mutespec();
    c
}

#[test]
fn mutespec_splits_the_b17_example_on_the_separating_position() {
    // L3: 1#00 → 1100 is rewarded for 1000 (predator N) and punished for 1100 (predator S).
    let rules = [
        "1#00:1100",
        "0###:0000",
        "0#1#:0001",
        "00##:0010",
        "0##1:0011",
    ];
    let mut lcs = ClassifierSystem::from_rules(mutespec_config(), &rules, 7).unwrap();
    for k in 0..6 {
        assert_eq!(
            lcs.counters().mutespec_events,
            0,
            "only after n_min = 6 wins"
        );
        let (m, r) = if k % 2 == 0 {
            ("1000", 1.0)
        } else {
            ("1100", -1.0)
        };
        cycle(&mut lcs, m, r);
    }
    assert_eq!(lcs.counters().mutespec_events, 1);
    assert!(lcs.last().mutespec);
    assert_eq!(
        lcs.rule_string(0),
        "1000:1100",
        "the rewarded child replaces the parent"
    );
    let other = (1..rules.len())
        .find(|&i| lcs.store().origins()[i] == Origin::Mutespec)
        .unwrap();
    assert_eq!(lcs.rule_string(other), "1100:1100");
    assert_eq!(lcs.store().strength(0), lcs.store().strength(other));
    assert_eq!(
        lcs.store().history(0).count(),
        0,
        "children start with empty histories"
    );
}

#[test]
fn mutespec_picks_the_position_with_the_highest_separation() {
    // Position 2 varies independently of the reward; position 3 separates it.
    let rules = [
        "1##0:0110",
        "0###:0000",
        "0#1#:0001",
        "00##:0010",
        "0##1:0011",
    ];
    let mut lcs = ClassifierSystem::from_rules(mutespec_config(), &rules, 7).unwrap();
    for (m, r) in [
        ("1010", 1.0),
        ("1000", -1.0),
        ("1110", 1.0),
        ("1100", -1.0),
        ("1010", 1.0),
        ("1100", -1.0),
    ] {
        cycle(&mut lcs, m, r);
    }
    assert_eq!(lcs.counters().mutespec_events, 1);
    assert_eq!(lcs.rule_string(0), "1#10:0110");
    assert!(rows(&lcs).contains(&"1#00:0110".to_string()));
}

#[test]
fn a_consistent_classifier_is_not_split_and_repair_changes_the_loser_action() {
    let rules = [
        "1#00:1100",
        "0###:0000",
        "0#1#:0001",
        "00##:0010",
        "0##1:0011",
    ];
    let mut lcs = ClassifierSystem::from_rules(mutespec_config(), &rules, 7).unwrap();
    for k in 0..20 {
        cycle(&mut lcs, if k % 2 == 0 { "1000" } else { "1100" }, 1.0);
    }
    assert_eq!(lcs.counters().mutespec_events, 0);

    let mut c = mutespec_config();
    c.oscillation = Oscillation::Mutespec {
        window: 10,
        n_min: 6,
        theta: 0.25,
        repair: true,
    };
    let mut lcs = ClassifierSystem::from_rules(c, &rules, 7).unwrap();
    for k in 0..6 {
        let (m, r) = if k % 2 == 0 {
            ("1000", 1.0)
        } else {
            ("1100", -1.0)
        };
        cycle(&mut lcs, m, r);
    }
    assert_eq!(lcs.rule_string(0), "1000:1100");
    let other = (1..rules.len())
        .find(|&i| lcs.store().origins()[i] == Origin::Mutespec)
        .unwrap();
    let text = lcs.rule_string(other);
    assert!(
        text.starts_with("1100:") && !text.ends_with(":1100"),
        "{text}"
    );
}

#[test]
fn mutespec_is_off_when_frozen() {
    let rules = ["1#00:1100", "0###:0000"];
    let mut lcs = ClassifierSystem::from_rules(mutespec_config(), &rules, 7).unwrap();
    lcs.set_learning(false);
    for k in 0..12 {
        cycle(
            &mut lcs,
            if k % 2 == 0 { "1000" } else { "1100" },
            if k % 2 == 0 { 1.0 } else { -1.0 },
        );
    }
    assert_eq!(lcs.counters().mutespec_events, 0);
    assert_eq!(lcs.rule_string(0), "1#00:1100");
}

// ---------------------------------------------------------------- B18 default hierarchies

/// A default (spec 1) and an exception (spec 4) that both match 1101.
const DH: [&str; 3] = ["1###:0 10", "1101:1 10", "0000:0 10"];

fn dh(rule: AuctionRule) -> LcsConfig {
    let mut c = quiet(4, 1);
    c.auction.rule = rule;
    c
}

#[test]
fn dh_a_specificity_bids_let_the_exception_win() {
    let mut std = ClassifierSystem::from_rules(dh(AuctionRule::Standard {}), &DH, 1).unwrap();
    std.step(&msg("1101"));
    assert_eq!(
        std.winner(),
        0,
        "strength-only bids tie; the lowest index wins"
    );
    let mut lcs = ClassifierSystem::from_rules(dh(AuctionRule::Specificity {}), &DH, 1).unwrap();
    lcs.step(&msg("1101"));
    assert_eq!(lcs.winner(), 1);
    // B = cbid·(0.25 + 0.75·spec/ℓ)·S.
    assert!(close(
        lcs.store().bids()[0],
        0.1 * (0.25 + 0.75 / 4.0) * 10.0
    ));
    assert!(close(lcs.last().bid, 1.0) && close(lcs.last().payment, 1.0));
}

#[test]
fn dh_b_biases_only_the_effective_bid() {
    // A default ten times stronger still loses: EB = B·max(spec/ℓ, 0.05)².
    let rules = ["1###:0 100", "1101:1 10"];
    let mut lcs =
        ClassifierSystem::from_rules(dh(AuctionRule::effective_bid_bias()), &rules, 1).unwrap();
    lcs.step(&msg("1101"));
    assert_eq!(lcs.winner(), 1);
    assert!(close(
        lcs.store().effective_bids()[0],
        10.0 * 0.25f64.powi(2)
    ));
    assert!(
        close(lcs.last().payment, 1.0),
        "the payment is cbid·S, unbiased"
    );
}

#[test]
fn dh_c_the_necessity_auction_charges_the_second_highest_bid() {
    let mut lcs = ClassifierSystem::from_rules(dh(AuctionRule::Necessity {}), &DH, 1).unwrap();
    lcs.step(&msg("1101"));
    assert_eq!(lcs.winner(), 1);
    let second = 0.1 * (0.25 + 0.75 / 4.0) * 10.0;
    assert!(close(lcs.last().bid, 1.0));
    assert!(close(lcs.last().payment, second));
    assert!(close(lcs.store().strength(1), 10.0 - second));
    // The only bidder pays its own bid.
    lcs.reinforce(0.0);
    lcs.end_cycle();
    lcs.step(&msg("0000"));
    assert_eq!(lcs.winner(), 2);
    assert!(close(lcs.last().payment, lcs.last().bid));
}

#[test]
fn dh_d_noise_follows_the_payoff_variance() {
    let mut c = dh(AuctionRule::variance_sensitive());
    c.auction.bid_sigma = 0.5; // ignored by DH-D: its noise is β_σ·√Var
    let mut lcs = ClassifierSystem::from_rules(c, &DH, 1).unwrap();
    // Var = 0 at first: the effective bid is the bid, exactly.
    lcs.step(&msg("1101"));
    assert_eq!(lcs.store().effective_bids()[1], lcs.store().bids()[1]);
    let b = lcs.last().bid;
    lcs.reinforce(3.0);
    lcs.end_cycle();
    // Var ← 0.9·0 + 0.1·(payoff − B)².
    assert!(close(
        lcs.store().variances()[1],
        0.1 * (3.0 - b) * (3.0 - b)
    ));
    lcs.step(&msg("1101"));
    let (eb, bid) = (lcs.store().effective_bids()[1], lcs.store().bids()[1]);
    assert_ne!(eb, bid, "a varying payoff makes the bid noisy");
    // Frozen: no noise at all.
    lcs.reinforce(0.0);
    lcs.end_cycle();
    lcs.set_learning(false);
    lcs.step(&msg("1101"));
    assert_eq!(lcs.store().effective_bids()[1], lcs.store().bids()[1]);
}

#[test]
fn dh_e_drops_a_default_when_a_strong_exception_matches() {
    let rules = ["1###:0 30", "11##:1 10", "0000:0 10"];
    let mut a = ClassifierSystem::from_rules(dh(AuctionRule::Specificity {}), &rules, 1).unwrap();
    a.step(&msg("1101"));
    assert_eq!(
        a.winner(),
        0,
        "under DH-A the strong default out-bids the exception"
    );
    let mut e =
        ClassifierSystem::from_rules(dh(AuctionRule::subset_priority()), &rules, 1).unwrap();
    e.step(&msg("1101"));
    assert_eq!(
        e.winner(),
        1,
        "S_exception = 10 ≥ 0.5 · mean_M S = 10: the default is dropped"
    );
    assert_eq!(e.store().effective_bids()[0], 0.0);
    // A weak exception (S < θ·mean) does not drop the default.
    let weak = ["1###:0 30", "11##:1 5", "0000:0 10"];
    let mut e = ClassifierSystem::from_rules(dh(AuctionRule::subset_priority()), &weak, 1).unwrap();
    e.step(&msg("1101"));
    assert_eq!(e.winner(), 0);
}

#[test]
fn dh_e_protects_recently_rewarded_winners_from_ga_replacement() {
    // Rule 0 is by far the weakest (so crowding would pick it) but wins and is rewarded.
    let mut rules = vec!["1111:1 0.5"];
    let filler = [
        "0000:0", "0001:0", "0010:0", "0011:0", "0100:0", "0101:0", "0110:0", "0111:0",
    ];
    rules.extend(filler);
    let run = |rule: AuctionRule| {
        let mut c = dh(rule);
        c.ga.proportion_select = 1.0;
        c.ga.crowding_factor = 1;
        c.ga.crowding_subpop = 9;
        let mut lcs = ClassifierSystem::from_rules(c, &rules, 13).unwrap();
        for _ in 0..6 {
            cycle(&mut lcs, "1111", 0.001);
        }
        let id = lcs.store().ids()[0];
        for _ in 0..5 {
            lcs.run_ga();
        }
        (lcs.store().ids()[0] == id, lcs.store().recent_wins()[0])
    };
    let (kept, wins) = run(AuctionRule::subset_priority());
    assert_eq!(wins, 6);
    assert!(kept, "≥ 5 recent wins with reward ratio 1: protected");
    let (kept, _) = run(AuctionRule::Specificity {});
    assert!(!kept, "without protection the weakest rule is replaced");
}

#[test]
fn dh_e_recent_wins_slide_with_the_window() {
    let mut c = dh(AuctionRule::SubsetPriority {
        theta: 0.5,
        w_min: 2,
        recent: 4,
        reward_ratio: 0.7,
    });
    c.auction.cbid = 0.01;
    let mut lcs = ClassifierSystem::from_rules(c, &["11##:1", "00##:0"], 1).unwrap();
    for (m, r) in [
        ("1100", 1.0),
        ("1100", -1.0),
        ("0000", 1.0),
        ("1100", 1.0),
        ("0000", 1.0),
        ("0000", 1.0),
    ] {
        cycle(&mut lcs, m, r);
    }
    // Last 4 iterations: 00+, 11+, 00+, 00+.
    assert_eq!(lcs.store().recent_wins(), &[1, 3]);
    assert_eq!(lcs.store().recent_rewarded(), &[1, 3]);
}

// ---------------------------------------------------------------- config and checkpoints

#[test]
fn the_config_names_of_interfaces_md_parse() {
    let cases = [
        r#"{"tax": {"rule": {"kind": "enhanced", "kappa_b": 4}}}"#,
        r#"{"payment": {"rule": {"kind": "gated"}}}"#,
        r#"{"ga": {"trigger": {"kind": "steady_state", "window": 10}}}"#,
        r#"{"ga": {"trigger": {"kind": "steady_state_analytic"}, "scope": {"kind": "match_set"}}}"#,
        r#"{"covering": {"kind": "random", "p_dont_care": 0.5, "weak_match_phi": 0.5}}"#,
        r#"{"covering": {"kind": "generalise_nearest"}}"#,
        r#"{"covering": {"kind": "specialise"}}"#,
        r#"{"covering": {"kind": "multi_action", "k": 3}}"#,
        r#"{"covering": {"kind": "cover_effector"}}"#,
        r#"{"oscillation": {"kind": "mutespec", "repair": true}}"#,
        r#"{"auction": {"rule": {"kind": "specificity"}}}"#,
        r#"{"auction": {"rule": {"kind": "effective_bid_bias", "power": 3}}}"#,
        r#"{"auction": {"rule": {"kind": "necessity"}}}"#,
        r#"{"auction": {"rule": {"kind": "variance_sensitive"}}}"#,
        r#"{"auction": {"rule": {"kind": "subset_priority", "theta": 0.6}}}"#,
    ];
    for json in cases {
        let c = LcsConfig::from_json(json).unwrap_or_else(|e| panic!("{json}: {e}"));
        assert_eq!(LcsConfig::from_json(&c.to_json()).unwrap(), c);
    }
    let c =
        LcsConfig::from_json(r#"{"tax": {"rule": {"kind": "enhanced", "kappa_b": 4}}}"#).unwrap();
    assert_eq!(
        c.tax.rule,
        TaxRule::Enhanced {
            kappa_b: 4.0,
            lambda_rho: 0.2,
            kappa_l: 9.0,
            tau_idle: 100.0
        }
    );
    let c = LcsConfig::from_json(r#"{"ga": {"trigger": {"kind": "steady_state"}}}"#).unwrap();
    assert_eq!(c.ga.trigger, GaTrigger::steady_state());
    assert!(LcsConfig::from_json(r#"{"covering": {"kind": "random", "pdc": 0.5}}"#).is_err());
}

#[test]
fn bad_strategy_parameters_name_their_field() {
    let field = |json: &str| match LcsConfig::from_json(json) {
        Err(Error::Config { field, .. }) => field,
        other => panic!("{json}: expected a config error, got {other:?}"),
    };
    assert_eq!(
        field(r#"{"covering": {"kind": "multi_action", "k": 17}}"#),
        "covering.k"
    );
    assert_eq!(
        field(r#"{"oscillation": {"kind": "mutespec", "n_min": 11}}"#),
        "oscillation.n_min"
    );
    assert_eq!(
        field(r#"{"ga": {"trigger": {"kind": "steady_state", "t_min": 400}}}"#),
        "ga.trigger.t_max"
    );
    assert_eq!(
        field(r#"{"tax": {"rule": {"kind": "enhanced", "tau_idle": 0}}}"#),
        "tax.rule.tau_idle"
    );
    assert_eq!(
        field(r#"{"auction": {"rule": {"kind": "subset_priority", "reward_ratio": 2}}}"#),
        "auction.rule.reward_ratio"
    );
    assert_eq!(
        field(r#"{"auction": {"rule": {"kind": "effective_bid_bias", "br_min": 0}}}"#),
        "auction.rule.br_min"
    );
    assert_eq!(
        field(r#"{"covering": {"kind": "random", "p_dont_care": 1.5}}"#),
        "covering.p_dont_care"
    );
}

/// Messages and rewards from a small xorshift stream.
fn drive(lcs: &mut ClassifierSystem, n: usize, seed: u64) {
    let mut x = seed | 1;
    for _ in 0..n {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        let m = x & 0xF;
        let a = lcs.step(&[m]);
        lcs.reinforce(if a & 1 == (m >> 3) & 1 { 1.0 } else { -1.0 });
        lcs.end_cycle();
    }
}

#[test]
fn every_strategy_round_trips_through_bytes_and_resumes_identically() {
    for (name, apply) in common::strategies() {
        let mut c = LcsConfig {
            population: 24,
            p_general: 0.1,
            ..LcsConfig::scs()
        };
        c.ga.trigger = GaTrigger::Period { period: 25 };
        apply(&mut c);
        let mut a = ClassifierSystem::new(c, 42).unwrap();
        drive(&mut a, 300, 5);
        let mut b = ClassifierSystem::from_bytes(&a.to_bytes()).unwrap();
        assert_eq!(a.to_bytes(), b.to_bytes(), "{name}");
        drive(&mut a, 300, 6);
        drive(&mut b, 300, 6);
        assert_eq!(a.to_bytes(), b.to_bytes(), "{name}: resumed run differs");
        assert_eq!(a.counters(), b.counters(), "{name}");
    }
}

#[test]
fn the_strategies_actually_fire_in_a_driven_run() {
    let mut seen = Vec::new();
    for (name, apply) in common::strategies() {
        let mut c = LcsConfig {
            population: 24,
            p_general: 0.1,
            ..LcsConfig::scs()
        };
        c.ga.trigger = GaTrigger::Period { period: 25 };
        apply(&mut c);
        let mut lcs = ClassifierSystem::new(c, 42).unwrap();
        drive(&mut lcs, 600, 5);
        let k = *lcs.counters();
        seen.push((
            name,
            k.cover_events,
            k.mutespec_events,
            k.fallback_events,
            k.ga_calls,
        ));
    }
    let get = |n: &str| *seen.iter().find(|s| s.0 == n).unwrap();
    assert!(
        get("standard").3 > 0,
        "the standard system falls back: {seen:?}"
    );
    for n in [
        "covering.random",
        "covering.generalise_nearest",
        "covering.specialise",
        "covering.multi_action",
        "covering.cover_effector",
    ] {
        assert!(get(n).1 > 0, "{n} never covered: {seen:?}");
    }
    assert!(get("covering.random").3 < get("standard").3);
    assert!(get("oscillation.mutespec").2 > 0, "{seen:?}");
    assert!(get("ga.steady_state").4 > 0, "{seen:?}");
}
