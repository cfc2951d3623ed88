//! The options of issue 12 on hand-made populations, each against its SCS rule: the crossover
//! splits, the GA children's strength, parents from M with panmictic replacement, the bucket
//! brigade bounded by problems, the weak-match trigger's reference, and frozen covering.

use std::collections::BTreeSet;

use lcs_core::auction::Selection;
use lcs_core::condition::parse_bits;
use lcs_core::covering::{Covering, WeakMatchOf};
use lcs_core::ga::{ChildStrength, Crossover, GaConfig, GaScope, GaTrigger};
use lcs_core::store::Origin;
use lcs_core::{ClassifierSystem, LcsConfig, Learner};

/// Deterministic system: no bid noise, no taxes, no bucket brigade, no GA trigger, no floor.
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

/// Parents `0000:0` and `1111:1` at strength 1000 among 30 fillers at 0.001, so that roulette
/// picks the parents and crowding replaces fillers; one GA call per seed, no mutation. Returns
/// the children (condition, action) of the calls whose two mates differed.
fn crossed_children(crossover: Crossover, seeds: u64) -> Vec<(String, char)> {
    let mut rules = vec!["0000:0 1000".to_string(), "1111:1 1000".to_string()];
    rules.extend((0..30).map(|i| format!("{:04b}:{} 0.001", i % 16, i % 2)));
    let refs: Vec<&str> = rules.iter().map(String::as_str).collect();
    let mut children = Vec::new();
    for seed in 0..seeds {
        let mut c = quiet(4, 1);
        c.ga.crossover = crossover;
        c.ga.p_mut = 0.0;
        c.ga.proportion_select = 2.0 / 32.0; // one pair
        let mut lcs = ClassifierSystem::from_rules(c, &refs, seed).unwrap();
        lcs.run_ga();
        let kids: Vec<(String, char)> = (0..lcs.store().len())
            .filter(|&i| lcs.store().origins()[i] == Origin::Ga)
            .map(|i| {
                let r = lcs.rule_string(i);
                let (cond, act) = r.split_once(':').unwrap();
                (cond.to_string(), act.chars().next().unwrap())
            })
            .collect();
        let actions: BTreeSet<char> = kids.iter().map(|k| k.1).collect();
        if actions.len() == 2 {
            children.extend(kids);
        }
    }
    children
}

/// The positions (1 = leftmost) at which a child kept its action's parent's symbol.
fn kept(cond: &str, action: char) -> Vec<usize> {
    let own = if action == '0' { '0' } else { '1' };
    cond.chars()
        .enumerate()
        .filter(|&(_, c)| c == own)
        .map(|(p, _)| p + 1)
        .collect()
}

#[test]
fn scs_sites_never_keep_the_leftmost_symbol_with_its_action() {
    let kids = crossed_children(Crossover::ScsSites {}, 200);
    assert!(kids.len() > 100, "{}", kids.len());
    let mut patterns = BTreeSet::new();
    for (cond, a) in &kids {
        let k = kept(cond, *a);
        // SCS keeps the rightmost site − 1 symbols: a suffix, never position 1.
        assert!(!k.contains(&1), "{cond}:{a}");
        assert!(
            k.iter().enumerate().all(|(i, &p)| p == 4 - k.len() + 1 + i),
            "{cond}:{a}"
        );
        patterns.insert(k.len());
    }
    assert_eq!(patterns, BTreeSet::from([0, 1, 2, 3]), "every site occurs");
    // ℓ = 2, LEARNING §7: `0#:0` × `1#:1` gives `1#:0` and `0#:1` at every site.
    for seed in 0..50 {
        let mut c = quiet(2, 1);
        c.ga.p_mut = 0.0;
        c.ga.proportion_select = 2.0 / 12.0;
        let mut rules = vec!["0#:0 1000", "1#:1 1000"];
        rules.extend(["00:0 0.001"; 10]);
        let mut lcs = ClassifierSystem::from_rules(c, &rules, seed).unwrap();
        lcs.run_ga();
        let kids: BTreeSet<String> = (0..12)
            .filter(|&i| lcs.store().origins()[i] == Origin::Ga)
            .map(|i| lcs.rule_string(i))
            .collect();
        let copies = BTreeSet::from(["0#:0".to_string(), "1#:1".to_string()]);
        assert!(
            kids.is_subset(&copies) && kids.len() == 1
                || kids == BTreeSet::from(["1#:0".to_string(), "0#:1".to_string()]),
            "seed {seed}: {kids:?}"
        );
    }
}

#[test]
fn one_point_keeps_the_leftmost_symbols_with_the_action() {
    let kids = crossed_children(Crossover::OnePoint {}, 200);
    let mut patterns = BTreeSet::new();
    for (cond, a) in &kids {
        let k = kept(cond, *a);
        // DESIGN B15: positions 1..site−1 stay, a prefix, never position ℓ.
        assert!(k.iter().enumerate().all(|(i, &p)| p == i + 1), "{cond}:{a}");
        assert!(!k.contains(&4), "{cond}:{a}");
        patterns.insert(k.len());
    }
    assert_eq!(patterns, BTreeSet::from([0, 1, 2, 3]));
}

#[test]
fn two_point_keeps_either_end_and_uniform_any_subset() {
    let kids = crossed_children(Crossover::TwoPoint {}, 300);
    let mut first = false;
    let mut last = false;
    for (cond, a) in &kids {
        let k = kept(cond, *a);
        // What is exchanged is one contiguous block.
        let swapped: Vec<usize> = (1..=4).filter(|p| !k.contains(p)).collect();
        assert!(
            swapped.windows(2).all(|w| w[1] == w[0] + 1),
            "{cond}:{a} exchanges {swapped:?}"
        );
        first |= k.contains(&1) && !k.contains(&4);
        last |= k.contains(&4) && !k.contains(&1);
    }
    assert!(
        first && last,
        "both ends stay with the action in some children"
    );
    let kids = crossed_children(Crossover::Uniform {}, 300);
    let gapped = kids.iter().any(|(cond, a)| {
        let k = kept(cond, *a);
        k.windows(2).any(|w| w[1] > w[0] + 1)
    });
    assert!(gapped, "uniform crossover keeps non-contiguous positions");
}

/// Strength of the GA children of two parents at 8 and 12 among fillers at 0.5 (N = 12).
fn child_strengths(child: ChildStrength, s_min: f64) -> Vec<f64> {
    let mut c = quiet(2, 1);
    c.strength_min = s_min;
    c.ga.child_strength = child;
    c.ga.proportion_select = 2.0 / 12.0;
    let mut rules = vec!["1#:1 8", "#1:1 12"];
    rules.extend(["00:0 0.5"; 10]);
    let mut lcs = ClassifierSystem::from_rules(c, &rules, 3).unwrap();
    let mean = lcs.total_strength() / 12.0;
    lcs.run_ga();
    let kids: Vec<f64> = (0..12)
        .filter(|&i| lcs.store().origins()[i] == Origin::Ga)
        .map(|i| lcs.store().strength(i))
        .collect();
    assert!(!kids.is_empty());
    kids.into_iter().map(|s| s / mean).collect()
}

#[test]
fn children_strength_is_the_parents_mean_a_fraction_of_it_or_the_population_mean() {
    // Roulette picks mates with replacement: the parents' mean is 8, 10 or 12.
    let mean = (8.0 + 12.0 + 5.0) / 12.0;
    for k in child_strengths(ChildStrength::ParentsMean {}, 0.0) {
        assert!([8.0, 10.0, 12.0].iter().any(|&p| close(k * mean, p)), "{k}");
    }
    for k in child_strengths(ChildStrength::Fraction { fraction: 0.1 }, 0.0) {
        assert!([0.8, 1.0, 1.2].iter().any(|&p| close(k * mean, p)), "{k}");
    }
    // Raised to the floor.
    for k in child_strengths(ChildStrength::Fraction { fraction: 0.01 }, 0.5) {
        assert!(close(k * mean, 0.5), "{k}");
    }
    for k in child_strengths(ChildStrength::PopulationMean {}, 0.0) {
        assert!(close(k, 1.0), "{k}");
    }
}

#[test]
fn match_set_parents_breed_in_m_and_replace_anywhere() {
    // Five rules match 1111; children of two of them match it too (no mutation).
    let mut rules = vec!["11##:0", "1#1#:1", "111#:0", "#111:1", "1##1:0"];
    rules.extend([
        "0###:1", "00##:0", "0#0#:1", "000#:0", "#000:1", "0##0:0", "00#0:1", "0#00:0", "##00:1",
        "#0#0:0", "0000:1", "0001:0", "0010:1", "0100:0", "1000:1",
    ]);
    let mut outside = 0;
    for seed in 0..40 {
        let mut c = quiet(4, 1);
        c.ga.scope = GaScope::MatchSetParents {};
        c.ga.p_mut = 0.0;
        c.ga.proportion_select = 1.0;
        let mut lcs = ClassifierSystem::from_rules(c, &rules, seed).unwrap();
        let ids = lcs.store().ids().to_vec();
        lcs.step(&msg("1111"));
        lcs.run_ga();
        assert_eq!(lcs.last_ga().pairs, 3, "round(1.0 · |M| · 0.5)");
        for (i, &id) in ids.iter().enumerate() {
            if lcs.store().ids()[i] != id {
                assert!(
                    lcs.store().matches(i, &msg("1111")),
                    "{}",
                    lcs.rule_string(i)
                );
                outside += usize::from(i >= 5);
            }
        }
    }
    assert!(outside > 0, "replacement reaches outside M");
}

/// Two rules; `a` wins message 10, `b` message 01; BB on.
fn chain(across_problems: bool, end_problem: bool) -> (ClassifierSystem, f64) {
    let mut c = quiet(2, 1);
    c.payment.bucket_brigade = true;
    c.payment.across_problems = across_problems;
    let mut lcs = ClassifierSystem::from_rules(c, &["10:1 10", "01:0 20"], 1).unwrap();
    lcs.step(&msg("10"));
    lcs.reinforce(1.0);
    Learner::end_cycle(&mut lcs);
    if end_problem {
        Learner::end_problem(&mut lcs);
    }
    let a_before = lcs.store().strength(0);
    lcs.step(&msg("01"));
    assert_eq!(lcs.winner(), 1);
    (lcs, a_before)
}

#[test]
fn the_bucket_brigade_stops_at_the_end_of_a_problem_unless_across_problems() {
    let bid = 0.1 * 20.0;
    // Within a problem (or SCS): the next winner pays its bid to the previous one.
    for (across, end) in [(false, false), (true, false), (true, true)] {
        let (lcs, a) = chain(across, end);
        assert!(close(lcs.store().strength(0), a + bid), "{across} {end}");
        assert!(close(lcs.last().payment, bid));
        assert_eq!(lcs.old_winner(), 0);
    }
    // After end_problem: the bid leaves the system.
    let (lcs, a) = chain(false, true);
    assert!(close(lcs.store().strength(0), a));
    assert!(close(lcs.store().strength(1), 20.0 - bid));
    assert!(close(lcs.ledger().payments_out, bid));
    assert!(close(lcs.total_strength(), lcs.ledger().expected_total()));
    // SCS ignores end_problem bit for bit.
    let (x, _) = chain(true, true);
    let (y, _) = chain(true, false);
    assert_eq!(x.to_bytes(), y.to_bytes());
}

#[test]
fn after_end_problem_an_unmatched_message_still_repeats_the_previous_winner() {
    let mut c = quiet(2, 2);
    c.payment.across_problems = false;
    let mut lcs = ClassifierSystem::from_rules(c, &["00:01", "11:10"], 5).unwrap();
    assert_eq!(lcs.step(&msg("11")), 0b10);
    lcs.reinforce(0.0);
    lcs.end_cycle();
    lcs.end_problem();
    assert_eq!(lcs.old_winner(), 1);
    assert_eq!(lcs.step(&msg("01")), 0b10);
    assert!(lcs.last().fallback);
    assert_eq!(lcs.winner(), 1);
    // A checkpoint taken between end_problem and the next step keeps the cut chain.
    let mut lcs =
        ClassifierSystem::from_rules(lcs.config().clone(), &["10:01 10", "01:10 20"], 1).unwrap();
    lcs.step(&msg("10"));
    lcs.end_cycle();
    lcs.end_problem();
    let mut resumed = ClassifierSystem::from_bytes(&lcs.to_bytes()).unwrap();
    resumed.step(&msg("01"));
    lcs.step(&msg("01"));
    assert_eq!(resumed.to_bytes(), lcs.to_bytes());
}

/// M of message 11 = two rules at 2 each (Σ 4); the population mean is dragged to 0.1 by 38
/// rules at the floor.
fn weak_population(of: WeakMatchOf, learning: bool) -> ClassifierSystem {
    let mut c = quiet(2, 1);
    c.covering = Covering::MultiAction {
        k: None,
        p_dont_care: 0.0,
        weak_match_phi: Some(0.5),
        weak_match_of: of,
    };
    let mut rules = vec!["1#:0 2", "#1:0 2"];
    rules.extend(["00:1 0.1"; 38]);
    let mut lcs = ClassifierSystem::from_rules(c, &rules, 2).unwrap();
    lcs.set_learning(learning);
    lcs.step(&msg("11"));
    lcs
}

#[test]
fn the_weak_match_trigger_against_s0_fires_where_the_zcs_one_does_not() {
    // ZCS: Σ_M S = 4 ≥ 0.5 · mean S (≈ 0.2): no covering.
    let lcs = weak_population(WeakMatchOf::PopulationMean, true);
    assert!(!lcs.last().covered);
    // Against S0 = 10: 4 < 5, covering D adds both actions for 11.
    let lcs = weak_population(WeakMatchOf::InitialStrength, true);
    assert!(lcs.last().covered);
    let covered: BTreeSet<String> = (0..40)
        .filter(|&i| lcs.store().origins()[i] == Origin::Cover)
        .map(|i| lcs.rule_string(i))
        .collect();
    assert_eq!(covered, BTreeSet::from(["11:0".into(), "11:1".into()]));
    // Frozen: the weak trigger is off (its rules would never be tested) ...
    let lcs = weak_population(WeakMatchOf::InitialStrength, false);
    assert!(!lcs.last().covered);
    assert_eq!(lcs.counters().cover_events, 0);
    // ... but an empty M is still covered.
    let mut lcs = weak_population(WeakMatchOf::InitialStrength, false);
    lcs.end_cycle();
    let mut c = lcs.config().clone();
    c.covering = Covering::multi_action();
    let mut frozen = ClassifierSystem::from_rules(c, &["00:1", "01:1"], 4).unwrap();
    frozen.set_learning(false);
    frozen.step(&msg("11"));
    assert!(frozen.last().covered && !frozen.last().fallback);
}

#[test]
fn a_frozen_reward_rate_winner_is_the_rule_of_the_best_record() {
    // Three bidders on 11 of strengths 9, 5, 2; the strongest has the worst record.
    let mut c = quiet(2, 2);
    c.auction.frozen_selection = Selection::RewardRate { power: None };
    let mut lcs = ClassifierSystem::from_rules(c, &["1#:00 9", "#1:01 5", "11:10 2"], 1).unwrap();
    // Records: rule 0 won 4 rewarded / 6 punished, rule 1 8 / 2, rule 2 untried (1/2).
    let record = |lcs: &mut ClassifierSystem, rule: usize, rewarded: bool| {
        // Only `rule` matches its own message, so it wins; learning off keeps the strengths.
        let m = ["10", "01", "11"][rule];
        lcs.set_learning(true);
        lcs.step(&msg(m));
        assert_eq!(lcs.winner(), rule);
        lcs.set_learning(false);
        lcs.reinforce(if rewarded { 1.0 } else { -1.0 });
        lcs.end_cycle();
    };
    for k in 0..10 {
        record(&mut lcs, 0, k < 4);
        record(&mut lcs, 1, k < 8);
    }
    assert_eq!((lcs.store().n_rew()[0], lcs.store().n_pun()[0]), (4, 6));
    assert_eq!((lcs.store().n_rew()[1], lcs.store().n_pun()[1]), (8, 2));
    lcs.set_learning(false);
    lcs.step(&msg("11"));
    // Rates 5/12, 9/12, 1/2: rule 1, although rule 0 is the strongest.
    assert_eq!(lcs.winner(), 1);
    assert!(lcs.store().strength(0) > lcs.store().strength(1));
    // Under `max` the strongest answers.
    let mut c = lcs.config().clone();
    c.auction.frozen_selection = Selection::Max {};
    let mut max = ClassifierSystem::from_rules(c, &["1#:00 9", "#1:01 5", "11:10 2"], 1).unwrap();
    max.set_learning(false);
    max.step(&msg("11"));
    assert_eq!(max.winner(), 0);
    // With a power, the draw follows rate^power: rule 1 most often, rule 0 least.
    let mut c = lcs.config().clone();
    c.auction.frozen_selection = Selection::RewardRate { power: Some(4.0) };
    let mut counts = [0usize; 3];
    let mut drawn = ClassifierSystem::from_rules(c, &["1#:00 9", "#1:01 5", "11:10 2"], 9).unwrap();
    for k in 0..10 {
        record(&mut drawn, 0, k < 4);
        record(&mut drawn, 1, k < 8);
    }
    drawn.set_learning(false);
    for _ in 0..4000 {
        drawn.step(&msg("11"));
        counts[drawn.winner()] += 1;
        drawn.end_cycle();
    }
    // Expected shares ∝ (5/12)^4, (9/12)^4, (1/2)^4 = 0.030, 0.316, 0.0625: 7%, 77%, 15%.
    let share = |i: usize| counts[i] as f64 / 4000.0;
    assert!((share(1) - 0.774).abs() < 0.03, "{counts:?}");
    assert!((share(0) - 0.074).abs() < 0.02, "{counts:?}");
    assert!((share(2) - 0.153).abs() < 0.025, "{counts:?}");
}
