//! Unit tests of the XCS cycle: covering, the single- and multi-step updates, subsumption,
//! deletion bounds, freezing, determinism and checkpoints.

use super::*;
use crate::tasks::{self, Environment, Maze, MazeName, Multiplexer, Trials};

fn config(len: usize, alen: usize, n: usize, x: XcsConfig) -> LcsConfig {
    LcsConfig {
        condition_len: len,
        action_len: alen,
        population: n,
        p_general: 0.33,
        algorithm: Algorithm::Xcs(x),
        ..LcsConfig::default()
    }
}

fn mux6(seed: u64) -> Xcs {
    Xcs::new(config(6, 1, 400, XcsConfig::default()), seed).unwrap()
}

#[test]
fn covering_fills_the_match_set_with_every_action() {
    let mut x = Xcs::new(config(8, 2, 100, XcsConfig::default()), 1).unwrap();
    assert!(x.population().is_empty());
    x.step(&[0b1011_0001]);
    assert_eq!(x.population().len(), 4);
    assert_eq!(x.counters().cover_events, 1);
    assert_eq!(x.counters().covered_classifiers, 4);
    let mut actions: Vec<u64> = x
        .match_set()
        .iter()
        .map(|&k| x.population().actions()[k as usize])
        .collect();
    actions.sort_unstable();
    assert_eq!(actions, [0, 1, 2, 3]);
    for k in 0..4 {
        assert!(x.population().matches(k, &[0b1011_0001]));
        assert_eq!(x.population().predictions()[k], 0.01);
    }
    // θ_mna = 2: two actions suffice.
    let two = XcsConfig {
        theta_mna: Some(2),
        ..XcsConfig::default()
    };
    let mut x = Xcs::new(config(8, 2, 100, two), 1).unwrap();
    x.step(&[3]);
    assert_eq!(x.population().len(), 2);
    // Frozen: no covering; a random action.
    let mut x = Xcs::new(config(8, 2, 100, XcsConfig::default()), 1).unwrap();
    x.set_learning(false);
    assert!(x.step(&[3]) < 4);
    assert!(x.population().is_empty());
}

#[test]
fn single_step_update_uses_the_reward() {
    let cfg = XcsConfig {
        gamma: 0.0,
        theta_ga: 1_000_000,
        ..XcsConfig::default()
    };
    let mut x = Xcs::from_rules(
        config(3, 1, 10, cfg),
        &["1##:1", "1##:0", "0##:1", "0##:0"],
        2,
    )
    .unwrap();
    for _ in 0..50 {
        let a = x.step(&[0b100]);
        x.reinforce(if a == 1 { 1.0 } else { 0.0 });
        x.end_cycle();
    }
    let p = x.population().predictions();
    assert!((p[0] - 1.0).abs() < 1e-9 && p[1].abs() < 1e-9, "{p:?}");
    // The rows of 0## never matched.
    assert_eq!(&x.population().experiences()[2..], [0, 0]);
    assert_eq!(x.time(), 50);
    assert!(x.prediction(1).unwrap() > 0.99);
}

#[test]
fn multi_step_payoff_is_discounted_max_of_the_next_prediction_array() {
    // A chain 0 -> 1 -> food, one rule per (state, action); action 1 moves on.
    let cfg = XcsConfig {
        theta_ga: 1_000_000,
        do_action_set_subsumption: false,
        ..XcsConfig::default()
    };
    let rules = ["0:1", "0:0", "1:1", "1:0"];
    let mut x = Xcs::from_rules(config(1, 1, 4, cfg), &rules, 3).unwrap();
    for _ in 0..400 {
        let mut s = 0u64;
        loop {
            let a = x.step(&[s]);
            let food = s == 1 && a == 1;
            x.reinforce(if food { 1.0 } else { 0.0 });
            x.end_cycle();
            if food {
                x.end_problem();
                break;
            }
            s = (s + a).min(1);
        }
    }
    let p = x.population().predictions();
    assert!((p[2] - 1.0).abs() < 1e-6, "1:1 {p:?}");
    assert!((p[0] - 0.71).abs() < 1e-3, "0:1 {p:?}");
    // 1:0 stays in state 1: 0 + γ · 1; 0:0 stays in 0: γ · 0.71.
    assert!((p[3] - 0.71).abs() < 1e-3, "1:0 {p:?}");
    assert!((p[1] - 0.71 * 0.71).abs() < 1e-2, "0:0 {p:?}");
}

#[test]
fn truncation_drops_the_waiting_update() {
    let cfg = XcsConfig {
        theta_ga: 1_000_000,
        ..XcsConfig::default()
    };
    let mut x = Xcs::from_rules(config(1, 1, 2, cfg), &["#:0", "#:1"], 4).unwrap();
    x.step(&[0]);
    x.reinforce(0.0);
    x.end_cycle();
    x.truncate_problem();
    assert!(x.population().experiences().iter().all(|&e| e == 0));
    x.step(&[0]);
    x.reinforce(1.0);
    x.end_cycle();
    x.end_problem();
    assert_eq!(x.population().experiences().iter().sum::<u64>(), 1);
}

#[test]
fn exploit_cycles_act_greedily_and_do_not_learn() {
    let mut x = mux6(5);
    let mut env = Multiplexer::new(2, 6).unwrap();
    tasks::run_trials(
        &mut x,
        &mut env,
        &Trials {
            explore_trials: 3_000,
            step_limit: 1,
            freeze_exploit: false,
        },
    );
    let before = x.to_bytes();
    let t = x.time();
    x.set_explore(false);
    for _ in 0..200 {
        env.reset();
        let a = x.step(env.message());
        let out = env.execute(a);
        assert_eq!(out.correct, Some(true), "greedy after 3,000 explore trials");
        x.reinforce(out.reward);
        x.end_cycle();
        x.end_problem();
    }
    assert_eq!(x.time(), t);
    // Nothing but the cycle counter and this cycle's sets moved.
    let mut back = Xcs::from_bytes(&before).unwrap();
    assert_eq!(back.population(), x.population());
    assert_eq!(back.counters().cycles + 200, x.counters().cycles);
    back.set_explore(false);
    assert_eq!(back.step(&[0b000100]), x.step(&[0b000100]));
}

#[test]
fn numerosity_stays_bounded_and_the_population_consistent() {
    let mut x = Xcs::new(config(11, 1, 200, XcsConfig::default()), 7).unwrap();
    let mut env = Multiplexer::new(3, 8).unwrap();
    for i in 0..20_000 {
        env.reset();
        let a = x.step(env.message());
        let r = env.execute(a).reward;
        x.reinforce(r);
        x.end_cycle();
        x.end_problem();
        assert!(x.population().numerosity_sum() <= 200);
        if i % 997 == 0 {
            x.check().unwrap();
            for &k in x.match_set() {
                assert!(x.population().matches(k as usize, env.message()));
            }
        }
    }
    let s = *x.stats();
    assert!(
        s.ga_subsumed > 0 && s.action_set_subsumed > 0 && s.deletions > 0,
        "{s:?}"
    );
    assert!(x.counters().ga_calls > 1_000);
}

#[test]
fn subsumption_merges_accurate_general_classifiers() {
    // After learning, the 6-mux population is a few maximally general accurate rules with
    // large numerosity, e.g. 000###:0 (address 00, data bit 0 = 0 → output 0).
    let mut x = mux6(11);
    let mut env = Multiplexer::new(2, 12).unwrap();
    let r = tasks::run_trials(
        &mut x,
        &mut env,
        &Trials {
            explore_trials: 10_000,
            step_limit: 1,
            freeze_exploit: false,
        },
    );
    assert!(r.accuracy_last(1_000) > 0.99);
    let rules = x.rules();
    let top = rules.iter().max_by_key(|r| r.numerosity).unwrap();
    assert!(top.numerosity >= 10, "{top:?}");
    assert_eq!(top.specificity, 3, "{top:?}");
    assert!(top.accuracy == 1.0 && top.error < 0.01);
    assert!(rules.len() < 120, "{} macro-classifiers", rules.len());
}

#[test]
fn runs_are_deterministic_and_checkpoints_resume_bit_identically() {
    // Multi-step (Woods2, mid-trial checkpoints) and single-step.
    let maze_cfg = || {
        let x = XcsConfig {
            do_action_set_subsumption: false,
            selection: Selection::Tournament { tau: 0.4 },
            crossover: Crossover::Uniform {},
            ..XcsConfig::default()
        };
        config(24, 3, 300, x)
    };
    let drive = |x: &mut Xcs, env: &mut Maze, steps: usize| {
        let mut trace = Vec::with_capacity(steps);
        let mut in_trial = 0;
        for _ in 0..steps {
            if in_trial == 0 {
                env.reset();
            }
            let a = x.step(env.message());
            let out = env.execute(a);
            x.reinforce(out.reward);
            x.end_cycle();
            in_trial += 1;
            if out.terminal || in_trial == 20 {
                if out.terminal {
                    x.end_problem();
                } else {
                    x.truncate_problem();
                }
                in_trial = 0;
            }
            trace.push(a);
        }
        trace
    };
    let mut a = Xcs::new(maze_cfg(), 21).unwrap();
    let mut ea = Maze::named(MazeName::Woods2, 22);
    let mut b = Xcs::new(maze_cfg(), 21).unwrap();
    let mut eb = Maze::named(MazeName::Woods2, 22);
    assert_eq!(drive(&mut a, &mut ea, 5_003), drive(&mut b, &mut eb, 5_003));
    // Resume from bytes in the middle of a chain; the environment is cloned alongside.
    let bytes = a.to_bytes();
    let mut c = Xcs::from_bytes(&bytes).unwrap();
    let mut ec = ea.clone();
    assert_eq!(drive(&mut a, &mut ea, 3_000), drive(&mut c, &mut ec, 3_000));
    assert_eq!(a.to_bytes(), c.to_bytes());
    // Deserialized without the match index: the same rows match (mux 6, indexed).
    let mut m = mux6(3);
    m.run_single_step(&[1, 2, 3, 4, 5], &[0, 1, 0, 1, 0], 1.0, 0.0);
    let mut back = Xcs::from_bytes(&m.to_bytes()).unwrap();
    let msgs: Vec<u64> = (0..64).collect();
    let acts: Vec<u64> = msgs
        .iter()
        .map(|&s| tasks::multiplexer_output(2, s))
        .collect();
    assert_eq!(
        m.run_single_step(&msgs, &acts, 1.0, 0.0),
        back.run_single_step(&msgs, &acts, 1.0, 0.0)
    );
    assert_eq!(m.to_bytes(), back.to_bytes());
    assert!(Xcs::from_bytes(&bytes[..bytes.len() / 2]).is_err());
}

#[test]
fn configs_are_validated_with_the_field_named() {
    let bad = |x: XcsConfig| Xcs::new(config(6, 1, 400, x), 0).unwrap_err().to_string();
    let d = XcsConfig::default;
    assert!(bad(XcsConfig { beta: 0.0, ..d() }).contains("'algorithm.beta' = 0"));
    assert!(bad(XcsConfig { gamma: 1.0, ..d() }).contains("'algorithm.gamma' = 1"));
    assert!(
        bad(XcsConfig {
            epsilon_0: -1.0,
            ..d()
        })
        .contains("'algorithm.epsilon_0' = -1")
    );
    assert!(bad(XcsConfig { mu: 1.5, ..d() }).contains("'algorithm.mu' = 1.5"));
    assert!(
        bad(XcsConfig {
            theta_mna: Some(3),
            ..d()
        })
        .contains("'algorithm.theta_mna' = 3")
    );
    assert!(
        bad(XcsConfig {
            selection: Selection::Tournament { tau: 0.0 },
            ..d()
        })
        .contains("'algorithm.selection.tau' = 0")
    );
    let e = Xcs::new(config(6, 13, 400, d()), 0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("'action_len' = 13"), "{e}");
    let e = Xcs::new(LcsConfig::default(), 0).unwrap_err().to_string();
    assert!(e.contains("algorithm.kind"), "{e}");
    let e = crate::ClassifierSystem::new(config(6, 1, 400, d()), 0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("algorithm.kind"), "{e}");
}

#[test]
fn mazes_message_lengths_fit_the_learner() {
    let env = Maze::named(MazeName::Maze4, 0);
    let mut x = Xcs::new(
        config(
            env.message_len(),
            env.action_len(),
            100,
            XcsConfig::default(),
        ),
        0,
    )
    .unwrap();
    assert!(x.step(env.message()) < 8);
}

fn maze_xcs(x: XcsConfig, seed: u64) -> Xcs {
    let mut c = tasks::benchmarks::xcs_maze(MazeName::Maze4);
    c.algorithm = Algorithm::Xcs(XcsConfig {
        do_action_set_subsumption: false,
        ..x
    });
    Xcs::new(c, seed).unwrap()
}

/// One exploit trial of Maze4 from a learnt population; returns (population before, after).
fn exploit_trial(x: &mut Xcs, env: &mut Maze) -> (Population, Population) {
    let before = x.population().clone();
    x.set_explore(false);
    env.reset();
    for _ in 0..50 {
        let a = x.step(env.message());
        let out = env.execute(a);
        x.reinforce(out.reward);
        x.end_cycle();
        if out.terminal {
            x.end_problem();
            break;
        }
    }
    x.set_explore(true);
    (before, x.population().clone())
}

#[test]
fn multi_step_exploit_cycles_update_without_the_ga() {
    let trials = Trials {
        explore_trials: 300,
        step_limit: 50,
        freeze_exploit: false,
    };
    let mut x = maze_xcs(XcsConfig::default(), 3);
    let mut env = Maze::named(MazeName::Maze4, 4);
    tasks::run_trials(&mut x, &mut env, &trials);
    let (t, ga) = (x.time(), x.counters().ga_calls);
    let mut moved = 0;
    for _ in 0..20 {
        let (before, after) = exploit_trial(&mut x, &mut env);
        assert_eq!(
            before.len(),
            after.len(),
            "no GA children, no covering after learning"
        );
        moved += usize::from(before.experiences() != after.experiences());
    }
    assert!(
        moved >= 15,
        "exploit trials of several steps update: {moved} of 20"
    );
    assert_eq!((x.time(), x.counters().ga_calls), (t, ga));

    let mut x = maze_xcs(XcsConfig::butz_wilson_2001(), 3);
    let mut env = Maze::named(MazeName::Maze4, 4);
    tasks::run_trials(&mut x, &mut env, &trials);
    for _ in 0..20 {
        let (before, after) = exploit_trial(&mut x, &mut env);
        assert_eq!(before.experiences(), after.experiences());
        assert_eq!(before.predictions(), after.predictions());
    }
}

#[test]
fn ga_children_start_with_their_parents_action_set_size() {
    for inherit in [true, false] {
        let cfg = XcsConfig {
            inherit_action_set_size: inherit,
            do_ga_subsumption: false,
            mu: 0.3,
            ..XcsConfig::default()
        };
        let mut x = Xcs::new(config(6, 1, 400, cfg), 7).unwrap();
        let mut env = Multiplexer::new(2, 8).unwrap();
        let mut fresh = Vec::new();
        for _ in 0..2_000 {
            env.reset();
            let a = x.step(env.message());
            let out = env.execute(a);
            x.reinforce(out.reward);
            x.end_cycle();
            x.end_problem();
            let pop = x.population();
            // Rows never updated that covering did not make (covering's as is 1 either way).
            for k in 0..pop.len() {
                if pop.experiences()[k] == 0 && pop.time_stamps()[k] == x.time() {
                    fresh.push(pop.action_set_sizes()[k]);
                }
            }
        }
        let above_one = fresh.iter().filter(|&&s| s > 1.5).count();
        if inherit {
            assert!(
                above_one * 2 > fresh.len(),
                "{above_one} of {}",
                fresh.len()
            );
        } else {
            assert_eq!(above_one, 0);
        }
    }
}

#[test]
fn compaction_keeps_the_decisions_of_a_learnt_multiplexer_with_few_rules() {
    let mut x = mux6(11);
    let mut env = Multiplexer::new(2, 12).unwrap();
    tasks::run_trials(
        &mut x,
        &mut env,
        &Trials {
            explore_trials: 10_000,
            step_limit: 1,
            freeze_exploit: false,
        },
    );
    let visits: Vec<(Vec<u64>, u64)> = (0..64u64).map(|m| (vec![m], 1)).collect();
    let (small, found) = x.compacted(&visits);
    assert_eq!(found.messages, 64);
    assert_eq!(found.agreement, 1.0);
    assert_eq!(small.population().len(), found.kept.len());
    // The 6-multiplexer's best-action map is 8 rules; the population holds far more.
    assert!(found.kept.len() <= 16, "{} kept", found.kept.len());
    assert!(
        x.population().len() > found.kept.len() + 8,
        "{} of {}",
        found.kept.len(),
        x.population().len()
    );
    let mut small = small;
    small.set_learning(false);
    x.set_learning(false);
    for m in 0..64u64 {
        let correct = tasks::multiplexer::multiplexer_output(2, m);
        assert_eq!(small.step(&[m]), correct, "message {m:06b}");
    }
    small.check().unwrap();
}

#[test]
fn compaction_repairs_a_message_a_general_rule_would_answer_wrongly() {
    // Equal fitnesses. At 11 the population answers 0: `11:0` (0.6) beats action 1's
    // PA (0.8 + 0.2) / 2 = 0.5. The cover keeps `0#:0` (00, 01), `1#:1` (10) and `11:0` (11),
    // but without `#1:1` action 1's PA at 11 is 0.8, so the repair keeps `#1:1` too.
    let c = config(2, 1, 10, XcsConfig::default());
    let mut x = Xcs::from_rules(
        c,
        &["1#:1 0.8", "0#:0 1.0", "11:0 0.6", "00:1 0.1", "#1:1 0.2"],
        1,
    )
    .unwrap();
    let visits: Vec<(Vec<u64>, u64)> = (0..4u64).map(|m| (vec![m], 10)).collect();
    let (small, found) = x.compacted(&visits);
    assert_eq!(found.agreement, 1.0);
    assert_eq!((found.greedy_agreement, found.repairs), (0.75, 1));
    let kept: Vec<String> = (0..small.population().len())
        .map(|k| small.population().rule_string(k))
        .collect();
    assert!(kept.contains(&"11:0".to_string()), "{kept:?}");
    assert!(
        kept.contains(&"1#:1".to_string()) && kept.contains(&"0#:0".to_string()),
        "{kept:?}"
    );
    assert!(kept.contains(&"#1:1".to_string()), "{kept:?}");
    assert_eq!(kept.len(), 4, "`00:1` carries nothing: {kept:?}");
    // `origin` names the row each compacted row came from.
    for (k, &o) in found.origin.iter().enumerate() {
        assert_eq!(
            small.population().rule_string(k),
            x.population().rule_string(o)
        );
    }
    let mut sorted = found.origin.clone();
    sorted.sort_unstable();
    assert_eq!(sorted, found.kept);
    x.set_learning(false);
    assert_eq!(x.step(&[0b11]), 0);
}
