//! What the rule inspector and the replay read out of a run: the rules each slot acted on per
//! trajectory row (as text), the messages a slot visited with the outputs that were correct on
//! them, and the frozen auction every one of those messages would hold.

use dlcs::acted::{ActedRules, NO_RULE};
use dlcs::ceilings::SlotCounts;
use dlcs::{Experiment, LcsId};
use lcs_core::condition::{write_bits, write_condition};
use lcs_core::rng::seeded;
use lcs_core::{ClassifierSystem, Xcs};
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// `cond:action` of a rule given by its first-word masks.
fn spell(len: usize, alen: usize, care: u64, value: u64, action: u64) -> String {
    let mut s = String::with_capacity(len + alen + 1);
    write_condition(&mut s, len, &[care], &[value]);
    s.push(':');
    write_bits(&mut s, alen, action);
    s
}

/// The acted rules as columns `rule_index_<slot>` (u32, `NO_RULE` = none) and `rule_<slot>`
/// (text, "" = none), added to the trajectory's dict `d`.
pub fn acted_columns(d: &Bound<'_, PyDict>, exp: &Experiment, acted: &ActedRules) -> PyResult<()> {
    let py = d.py();
    let rows = acted.len();
    let task = exp.controller().task();
    for (k, id) in LcsId::ALL.into_iter().enumerate() {
        let (len, alen) = dlcs::config::LcsConfigs::shape(task, id);
        let mut index = Vec::with_capacity(rows);
        let mut text = Vec::with_capacity(rows);
        for r in 0..rows {
            let i = 5 * r + k;
            index.push(acted.index[i]);
            text.push(if acted.index[i] == NO_RULE {
                String::new()
            } else {
                spell(
                    len,
                    alen,
                    acted.care[i],
                    acted.value[i],
                    u64::from(acted.action[i]),
                )
            });
        }
        d.set_item(format!("rule_index_{}", id.name()), index.into_pyarray(py))?;
        d.set_item(format!("rule_{}", id.name()), text)?;
    }
    Ok(())
}

/// The messages of `counts` as columns: `message` (u64), `message_bits` (text), `visits`, and
/// `correct` (per message, per output, the visits on which that output was correct; a list of
/// lists).
pub fn visited_dict<'py>(
    py: Python<'py>,
    counts: Option<&SlotCounts>,
    len: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let (mut message, mut bits, mut visits, mut correct) = (vec![], vec![], vec![], vec![]);
    if let Some(c) = counts {
        for (m, v, ok) in c.messages() {
            message.push(m);
            let mut s = String::with_capacity(len);
            write_bits(&mut s, len, m);
            bits.push(s);
            visits.push(v);
            correct.push(ok.to_vec());
        }
    }
    let d = PyDict::new(py);
    d.set_item("message", message.into_pyarray(py))?;
    d.set_item("message_bits", bits)?;
    d.set_item("visits", visits.into_pyarray(py))?;
    d.set_item("correct", correct)?;
    Ok(d)
}

/// Long columns, one row per (message, matching classifier).
#[derive(Default)]
struct ProbeRows {
    message: Vec<u64>,
    index: Vec<u64>,
    bid: Vec<f64>,
    effective_bid: Vec<f64>,
    share: Vec<f64>,
}

/// The frozen auction of the strength-based system `cs` on each of `messages`: per member of
/// the match set its bid B and noise-free effective bid EB, and its share of `draws` auctions
/// under the frozen selection (each draw from a generator seeded `seed`; a deterministic
/// selection gives one member share 1). A copy of the population bids: the run is untouched.
/// An empty match set gives no rows (the run would cover or fall back there).
fn probe_strength(cs: &ClassifierSystem, messages: &[u64], draws: u32, seed: u64) -> ProbeRows {
    let mut store = cs.store().clone();
    let auction = cs.config().auction;
    let mut rng = seeded(seed);
    let mut scratch = lcs_core::auction::AuctionScratch::default();
    let mut ms = Vec::new();
    let mut wins = Vec::new();
    let mut out = ProbeRows::default();
    for &m in messages {
        store.match_into(&[m], &mut ms);
        if ms.is_empty() {
            continue;
        }
        wins.clear();
        wins.resize(ms.len(), 0u32);
        for _ in 0..draws.max(1) {
            if let Some(o) = auction.run_with(&mut store, &ms, &mut rng, false, &mut scratch)
                && let Some(pos) = ms.iter().position(|&k| k as usize == o.winner)
            {
                wins[pos] += 1;
            }
        }
        for (pos, &k) in ms.iter().enumerate() {
            let k = k as usize;
            out.message.push(m);
            out.index.push(k as u64);
            out.bid.push(store.bids()[k]);
            out.effective_bid.push(store.effective_bids()[k]);
            out.share
                .push(f64::from(wins[pos]) / f64::from(draws.max(1)));
        }
    }
    out
}

/// XCS on each of `messages`: per member of [M] the prediction array's value PA(a) of its
/// action a (Σ p·F / Σ F over [M]'s members advocating a; Butz & Wilson 2001, sec. 3.3), and
/// share 1 / |actions tied at the best PA| for the members of a best action's set, else 0
/// (the frozen greedy choice; `exploit_tolerance` and `frozen_p_explr` aside).
fn probe_xcs(x: &Xcs, messages: &[u64]) -> ProbeRows {
    let pop = x.population();
    let (p, f, act) = (pop.predictions(), pop.fitnesses(), pop.actions());
    let mut ms = Vec::new();
    let mut out = ProbeRows::default();
    for &m in messages {
        ms.clear();
        ms.extend((0..pop.len() as u32).filter(|&k| pop.matches(k as usize, &[m])));
        if ms.is_empty() {
            continue;
        }
        let pa = |a: u64| {
            let (mut pf, mut sf) = (0.0, 0.0);
            for &k in &ms {
                let k = k as usize;
                if act[k] == a {
                    pf += p[k] * f[k];
                    sf += f[k];
                }
            }
            if sf > 0.0 { pf / sf } else { 0.0 }
        };
        let values: Vec<(u64, f64)> = ms
            .iter()
            .map(|&k| (act[k as usize], pa(act[k as usize])))
            .collect();
        let best = values.iter().map(|v| v.1).fold(f64::NEG_INFINITY, f64::max);
        let mut best_actions: Vec<u64> =
            values.iter().filter(|v| v.1 == best).map(|v| v.0).collect();
        best_actions.sort_unstable();
        best_actions.dedup();
        for (&k, &(a, v)) in ms.iter().zip(&values) {
            let members = ms.iter().filter(|&&j| act[j as usize] == a).count();
            out.message.push(m);
            out.index.push(u64::from(k));
            out.bid.push(v);
            out.effective_bid.push(v);
            out.share.push(if v == best {
                1.0 / (best_actions.len() * members) as f64
            } else {
                0.0
            });
        }
    }
    out
}

/// [`probe_strength`] or [`probe_xcs`] as columns `message, index, bid, effective_bid, share`
/// (XCS: `bid` = `effective_bid` = PA of the rule's action); no rows without a classifier
/// system.
pub fn probe_dict<'py>(
    py: Python<'py>,
    lcs: Option<&lcs_core::Lcs>,
    messages: &[u64],
    draws: u32,
    seed: u64,
) -> PyResult<Bound<'py, PyDict>> {
    let rows = match (
        lcs.and_then(|l| l.as_strength()),
        lcs.and_then(|l| l.as_xcs()),
    ) {
        (Some(cs), _) => probe_strength(cs, messages, draws, seed),
        (None, Some(x)) => probe_xcs(x, messages),
        _ => ProbeRows::default(),
    };
    let d = PyDict::new(py);
    d.set_item("message", rows.message.into_pyarray(py))?;
    d.set_item("index", rows.index.into_pyarray(py))?;
    d.set_item("bid", rows.bid.into_pyarray(py))?;
    d.set_item("effective_bid", rows.effective_bid.into_pyarray(py))?;
    d.set_item("share", rows.share.into_pyarray(py))?;
    Ok(d)
}
