//! Property tests (case count from PROPTEST_CASES): matching, rule text, GA invariants, the
//! strength ledger (under every strategy of B11-B18), determinism.

mod common;

use lcs_core::condition::{Condition, Symbol, parse_bits, word_mask};
use lcs_core::ga::GaTrigger;
use lcs_core::store::{ClassifierStore, NewClassifier, Origin};
use lcs_core::{ClassifierLearner, ClassifierSystem, LcsConfig};
use proptest::prelude::*;

fn symbol() -> impl Strategy<Value = Symbol> {
    prop_oneof![Just(Symbol::Zero), Just(Symbol::One), Just(Symbol::Any)]
}

fn text(cond: &[Symbol]) -> String {
    cond.iter().map(|s| s.as_char()).collect()
}

fn bits(msg: &[bool]) -> String {
    msg.iter().map(|&b| if b { '1' } else { '0' }).collect()
}

fn naive_match(cond: &[Symbol], msg: &[bool]) -> bool {
    cond.iter().zip(msg).all(|(s, &b)| match s {
        Symbol::Any => true,
        Symbol::One => b,
        Symbol::Zero => !b,
    })
}

/// A condition and `k` messages of the same random length in 1..=256.
fn case(k: usize) -> impl Strategy<Value = (Vec<Vec<Symbol>>, Vec<bool>)> {
    (1usize..=256).prop_flat_map(move |len| {
        (
            prop::collection::vec(prop::collection::vec(symbol(), len), k),
            prop::collection::vec(any::<bool>(), len),
        )
    })
}

/// Random messages near the conditions so that matches actually occur: each message bit is
/// taken from the condition where it is specific, with a few flips.
fn near(cond: &[Symbol], flips: &[bool], msg: &[bool]) -> Vec<bool> {
    cond.iter()
        .zip(flips.iter().zip(msg))
        .map(|(s, (&f, &m))| match s {
            Symbol::Any => m,
            Symbol::One => !f,
            Symbol::Zero => f,
        })
        .collect()
}

proptest! {
    #[test]
    fn all_general_matches_everything(msg in prop::collection::vec(any::<bool>(), 1..=300)) {
        let c = Condition::general(msg.len());
        prop_assert!(c.matches(&parse_bits(&bits(&msg)).unwrap()));
        prop_assert_eq!(c.specificity(), 0);
    }

    #[test]
    fn mask_match_equals_naive_match((conds, msg) in case(8), flips in prop::collection::vec(prop::bool::weighted(0.01), 256)) {
        let len = msg.len();
        let mut store = ClassifierStore::new(len, 1, conds.len());
        for cond in &conds {
            let c = Condition::parse(&text(cond)).unwrap();
            store.push(&NewClassifier { care: c.care(), value: c.value(), action: 0, strength: 1.0, origin: Origin::Initial, birth_t: 0 });
        }
        // One random message and one built to match the first condition (modulo flips).
        for m in [msg.clone(), near(&conds[0], &flips[..len], &msg)] {
            let words = parse_bits(&bits(&m)).unwrap();
            let expected: Vec<u32> = (0..conds.len() as u32).filter(|&i| naive_match(&conds[i as usize], &m)).collect();
            let mut got = Vec::new();
            store.match_into(&words, &mut got);
            prop_assert_eq!(&got, &expected);
            for (i, cond) in conds.iter().enumerate() {
                let c = Condition::parse(&text(cond)).unwrap();
                prop_assert_eq!(c.matches(&words), naive_match(cond, &m));
                prop_assert_eq!(c.specificity() as usize, cond.iter().filter(|&&s| s != Symbol::Any).count());
                prop_assert_eq!(store.matches(i, &words), naive_match(cond, &m));
            }
        }
    }

    #[test]
    fn rule_strings_round_trip(cond in prop::collection::vec(symbol(), 1..=200), action in prop::collection::vec(any::<bool>(), 1..=64)) {
        let rule = format!("{}:{}", text(&cond), bits(&action));
        let config = LcsConfig { condition_len: cond.len(), action_len: action.len(), ..LcsConfig::scs() };
        let lcs = ClassifierSystem::from_rules(config, &[rule.as_str()], 0).unwrap();
        prop_assert_eq!(lcs.rule_string(0), rule);
        for (p, s) in cond.iter().enumerate() {
            prop_assert_eq!(lcs.store().condition(0).symbol(p + 1), *s);
        }
    }

    #[test]
    fn ga_keeps_lengths_population_and_canonical_rows(len in 1usize..=200, alen in 1usize..=64, n in 2usize..=60, seed in any::<u64>(), p_mut in 0.0f64..=0.5) {
        let mut config = LcsConfig { condition_len: len, action_len: alen, population: n, p_general: 0.3, ..LcsConfig::scs() };
        config.ga.p_mut = p_mut;
        config.ga.proportion_select = 1.0;
        let mut lcs = ClassifierSystem::new(config, seed).unwrap();
        for _ in 0..5 {
            lcs.run_ga();
        }
        prop_assert_eq!(lcs.store().len(), n);
        let ledger = lcs.ledger();
        prop_assert!((lcs.total_strength() - ledger.expected_total()).abs() <= 1e-9 * lcs.total_strength().max(1.0));
        for i in 0..n {
            let rule = lcs.rule_string(i);
            let (c, a) = rule.split_once(':').unwrap();
            prop_assert_eq!(c.len(), len);
            prop_assert_eq!(a.len(), alen);
            // The row is canonical: re-parsing its text gives the same masks and specificity.
            let parsed = Condition::parse(c).unwrap();
            prop_assert_eq!(parsed.care(), lcs.store().care(i));
            prop_assert_eq!(parsed.value(), lcs.store().value(i));
            prop_assert_eq!(parsed.specificity(), lcs.store().specificities()[i]);
        }
    }

    #[test]
    fn strength_ledger_balances(
        seed in any::<u64>(),
        len in prop_oneof![Just(4usize), Just(6), Just(70)],
        bb in any::<bool>(),
        life_tax in 0.0f64..0.05,
        bid_tax in 0.0f64..0.05,
        period in 1u64..40,
        s_min in prop_oneof![Just(0.0f64), Just(0.1), Just(5.0)],
        rewards in prop::collection::vec(-3.0f64..3.0, 300),
        strategy in 0usize..20,
    ) {
        let mut config = LcsConfig { condition_len: len, action_len: 3, population: 40, p_general: 0.4, strength_min: s_min, ..LcsConfig::scs() };
        config.payment.bucket_brigade = bb;
        config.tax.life_tax = life_tax;
        config.tax.bid_tax = bid_tax;
        config.ga.trigger = GaTrigger::Period { period };
        let strategies = common::strategies();
        let (name, apply) = strategies[strategy % strategies.len()];
        apply(&mut config);
        let mut lcs = ClassifierSystem::new(config, seed).unwrap();
        let words = len.div_ceil(64);
        let mut x = seed | 1;
        let mut msg = vec![0u64; words];
        for (t, &r) in rewards.iter().enumerate() {
            for w in msg.iter_mut() {
                x ^= x << 13; x ^= x >> 7; x ^= x << 17;
                *w = x;
            }
            msg[words - 1] &= word_mask(len, words - 1);
            lcs.step(&msg);
            lcs.reinforce(r);
            if t == 150 { lcs.set_learning(false); }
            if t == 200 { lcs.set_learning(true); }
            lcs.end_cycle();
            let total = lcs.total_strength();
            let expected = lcs.ledger().expected_total();
            prop_assert!((total - expected).abs() <= 1e-9 * total.abs().max(1.0), "{}: t {} total {} expected {}", name, t, total, expected);
            prop_assert!(lcs.store().strengths().iter().all(|&s| s >= s_min), "{}: strength below the floor", name);
            prop_assert_eq!(lcs.store().len(), 40);
        }
    }

    #[test]
    fn same_seed_same_run(seed in any::<u64>(), msgs in prop::collection::vec(0u64..64, 1..400)) {
        let mut config = LcsConfig { condition_len: 6, action_len: 1, population: 50, ..LcsConfig::scs() };
        config.ga.trigger = GaTrigger::Period { period: 20 };
        let target: Vec<u64> = msgs.iter().map(|&m| lcs_core::tasks::multiplexer_output(2, m)).collect();
        let mut a = ClassifierSystem::new(config.clone(), seed).unwrap();
        let mut b = ClassifierSystem::new(config, seed).unwrap();
        let ra = a.run_single_step(&msgs, &target, 1.0, 0.0);
        let rb = b.run_single_step(&msgs, &target, 1.0, 0.0);
        prop_assert_eq!(ra, rb);
        prop_assert_eq!(a.to_bytes(), b.to_bytes());
    }
}
