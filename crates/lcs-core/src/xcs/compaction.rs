//! Rule compaction after training (docs/DECISIONS.md G5): the final population reduced to the
//! rules that carry its decisions on the messages it was used on, as the field's compaction
//! algorithms do (Wilson 2002's CRA, Dixon et al.'s CRA2, ExSTraCS's QRC / PDRC).
//!
//! 1. The decision of each message met: argmax PA over the whole population (ties: the lowest
//!    action, so the reference is deterministic).
//! 2. Greedy (CRA's ordering by the inputs a rule answers): repeatedly keep the rule whose
//!    addition makes the kept rules answer the most visits as the population does, net of those
//!    it makes them answer differently (ties: higher fitness per micro-classifier, then more
//!    #), while that gain is positive.
//! 3. Repair: a message still answered differently (a kept rule of another action outbids
//!    there) keeps its whole [M]; then every rule matching it is kept and it answers as the
//!    population does for good, so the repair ends.
//! 4. Prune (CRA's last stage): drop, least fit first, each kept rule whose removal changes no
//!    answer.
//!
//! The kept rules keep p, ε, F, num: they answer as a population, not as a decision list.

use super::population::Population;

/// What [`compact`] kept and how well the kept rules answer as the population did.
#[derive(Debug, Clone, PartialEq)]
pub struct Compaction {
    /// Rows of the population kept, ascending.
    pub kept: Vec<usize>,
    /// The original row of each row of the compacted population, in its order: `kept` from
    /// [`compact`]; [`super::Xcs::compacted`]'s removals reorder the rows.
    pub origin: Vec<usize>,
    /// Distinct messages given (with at least one matching rule).
    pub messages: usize,
    /// Messages whose decision the greedy cover alone (before the repair) got right.
    pub greedy_agreement: f64,
    /// Visit-weighted fraction of the messages the kept rules answer as the population did.
    pub agreement: f64,
    /// Repair rounds run.
    pub repairs: usize,
}

/// PAs closer than this are a tie (the lowest action wins), so that the running sums' rounding
/// does not decide between equal predictions.
const TIE: f64 = 1e-9;

/// argmax PA over `rows` matching `message` (ties: the lowest action); `None` if none matches.
fn decide(
    pop: &Population,
    rows: &[u32],
    message: &[u64],
    pa: &mut Vec<(f64, f64)>,
) -> Option<u64> {
    pa.clear();
    pa.resize(1 << pop.action_len(), (0.0, 0.0));
    let mut any = false;
    for &k in rows {
        let k = k as usize;
        if pop.matches(k, message) {
            let a = pop.actions()[k] as usize;
            pa[a].0 += pop.predictions()[k] * pop.fitnesses()[k];
            pa[a].1 += pop.fitnesses()[k];
            any = true;
        }
    }
    if !any {
        return None;
    }
    let mut best: Option<(u64, f64)> = None;
    for (a, &(pf, f)) in pa.iter().enumerate() {
        if f <= 0.0 && pf == 0.0 {
            // An action no matching rule offers (or of zero fitness and zero prediction).
            let offered = rows.iter().any(|&k| {
                pop.actions()[k as usize] == a as u64 && pop.matches(k as usize, message)
            });
            if !offered {
                continue;
            }
        }
        let v = if f > 0.0 { pf / f } else { pf };
        if best.is_none_or(|(_, b)| v > b + TIE) {
            best = Some((a as u64, v));
        }
    }
    best.map(|(a, _)| a)
}

/// The population's greedy answer to `message` (argmax PA, ties: the lowest action; `None` if
/// no rule matches), as [`compact`] judges agreement.
pub fn greedy_action(pop: &Population, message: &[u64]) -> Option<u64> {
    let all: Vec<u32> = (0..pop.len() as u32).collect();
    decide(pop, &all, message, &mut Vec::new())
}

/// The kept rules' prediction-array sums per (message, action), updated as rules come and go.
struct Sums {
    actions: usize,
    pf: Vec<f64>,
    f: Vec<f64>,
    count: Vec<u32>,
}

impl Sums {
    fn new(messages: usize, actions: usize) -> Self {
        Sums {
            actions,
            pf: vec![0.0; messages * actions],
            f: vec![0.0; messages * actions],
            count: vec![0; messages * actions],
        }
    }

    fn add(&mut self, pop: &Population, k: usize, matched: &[usize], sign: f64) {
        let a = pop.actions()[k] as usize;
        for &m in matched {
            let i = m * self.actions + a;
            self.pf[i] += sign * pop.predictions()[k] * pop.fitnesses()[k];
            self.f[i] += sign * pop.fitnesses()[k];
            if sign > 0.0 {
                self.count[i] += 1;
            } else {
                self.count[i] -= 1;
            }
        }
    }

    /// argmax PA at message `m` (ties: the lowest action), with rule `extra` of action
    /// `extra_action` added or removed (`sign`).
    fn decide(&self, m: usize, extra: Option<(usize, f64, f64, f64)>) -> Option<u64> {
        let mut best: Option<(u64, f64)> = None;
        for a in 0..self.actions {
            let i = m * self.actions + a;
            let (mut pf, mut f, mut c) = (self.pf[i], self.f[i], self.count[i] as i64);
            if let Some((ea, epf, ef, sign)) = extra
                && ea == a
            {
                pf += sign * epf;
                f += sign * ef;
                c += sign as i64;
            }
            if c <= 0 {
                continue;
            }
            let v = if f > 1e-300 { pf / f } else { pf };
            if best.is_none_or(|(_, b)| v > b + TIE) {
                best = Some((a as u64, v));
            }
        }
        best.map(|(a, _)| a)
    }
}

/// Compact `pop` for `visits` (message words, visits): the rows that answer every message as
/// the whole population does (module docs).
pub fn compact(pop: &Population, visits: &[(Vec<u64>, u64)]) -> Compaction {
    let all: Vec<u32> = (0..pop.len() as u32).collect();
    let mut pa = Vec::new();
    // Distinct messages with their decision and weight.
    let mut messages: Vec<(&[u64], u64, u64)> = Vec::new();
    let mut seen: std::collections::HashMap<&[u64], usize> = Default::default();
    for (m, w) in visits {
        if let Some(&i) = seen.get(m.as_slice()) {
            messages[i].2 += w;
            continue;
        }
        if let Some(d) = decide(pop, &all, m, &mut pa) {
            seen.insert(m.as_slice(), messages.len());
            messages.push((m.as_slice(), d, (*w).max(1)));
        }
    }
    let n = messages.len();
    let actions = 1usize << pop.action_len();
    let matched: Vec<Vec<usize>> = (0..pop.len())
        .map(|k| (0..n).filter(|&i| pop.matches(k, messages[i].0)).collect())
        .collect();
    let mut sums = Sums::new(n, actions);
    let mut kept = vec![false; pop.len()];
    let mut right = vec![false; n];
    // Net visits a change to the kept set answers right (+) or newly wrong (−).
    let net = |sums: &Sums, right: &[bool], k: usize, sign: f64| -> i64 {
        let extra = (
            pop.actions()[k] as usize,
            pop.predictions()[k] * pop.fitnesses()[k],
            pop.fitnesses()[k],
            sign,
        );
        matched[k]
            .iter()
            .map(|&m| {
                let now = sums.decide(m, Some(extra)) == Some(messages[m].1);
                let w = messages[m].2 as i64;
                match (right[m], now) {
                    (false, true) => w,
                    (true, false) => -w,
                    _ => 0,
                }
            })
            .sum()
    };
    let refresh = |sums: &Sums, right: &mut [bool], k: usize| {
        for &m in &matched[k] {
            right[m] = sums.decide(m, None) == Some(messages[m].1);
        }
    };
    // 2. Greedy: the rule whose addition answers the most visits right, net.
    loop {
        let mut best: Option<(usize, i64, f64, u32)> = None;
        for k in 0..pop.len() {
            if kept[k] || matched[k].is_empty() {
                continue;
            }
            let gain = net(&sums, &right, k, 1.0);
            if gain <= 0 {
                continue;
            }
            let f = pop.fitnesses()[k] / f64::from(pop.numerosities()[k]);
            let g = pop.generalities()[k];
            if best.is_none_or(|(_, bg, bf, bgen)| (gain, f, g) > (bg, bf, bgen)) {
                best = Some((k, gain, f, g));
            }
        }
        let Some((k, ..)) = best else { break };
        kept[k] = true;
        sums.add(pop, k, &matched[k], 1.0);
        refresh(&sums, &mut right, k);
    }
    let greedy_agreement = right.iter().filter(|&&r| r).count() as f64 / n.max(1) as f64;
    // 3. Repair: a message still answered differently keeps its whole [M] (then it answers as
    // the population does for good: every rule matching it is kept).
    let mut repairs = 0;
    while let Some(m) = (0..n).find(|&m| !right[m]) {
        repairs += 1;
        for k in 0..pop.len() {
            if !kept[k] && pop.matches(k, messages[m].0) {
                kept[k] = true;
                sums.add(pop, k, &matched[k], 1.0);
                refresh(&sums, &mut right, k);
            }
        }
        right[m] = true;
    }
    // 4. Prune (CRA's last stage): drop a kept rule whose removal answers nothing differently,
    // the least fit first.
    let mut order: Vec<usize> = (0..pop.len()).filter(|&k| kept[k]).collect();
    order.sort_by(|&a, &b| pop.fitnesses()[a].total_cmp(&pop.fitnesses()[b]));
    for k in order {
        // Every message is answered right here, so a net of 0 means none turns wrong.
        if net(&sums, &right, k, -1.0) == 0 {
            kept[k] = false;
            sums.add(pop, k, &matched[k], -1.0);
        }
    }
    let rows: Vec<u32> = (0..pop.len() as u32)
        .filter(|&k| kept[k as usize])
        .collect();
    let weight: u64 = messages.iter().map(|m| m.2).sum::<u64>().max(1);
    let wrong_weight: u64 = (0..n)
        .filter(|&i| decide(pop, &rows, messages[i].0, &mut pa) != Some(messages[i].1))
        .map(|i| messages[i].2)
        .sum();
    let kept: Vec<usize> = rows.iter().map(|&k| k as usize).collect();
    Compaction {
        origin: kept.clone(),
        kept,
        messages: n,
        greedy_agreement,
        agreement: 1.0 - wrong_weight as f64 / weight as f64,
        repairs,
    }
}
