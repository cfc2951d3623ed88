//! The oscillation remedy of DESIGN B17: Mutespec (after Dorigo's ALECSYS operator).
//!
//! Detection: classifier i (spec_i < ℓ) keeps a ring buffer H_i of its last `window` wins
//! (message, sign r); it oscillates iff |H_i| ≥ n_min and min(frac rewarded, frac punished)
//! ≥ θ. Checked for the winner after reinforcement, so at most one Mutespec per cycle.
//! Position: over the # positions j at which both message values occur in H_i,
//! sep_j = |P(r > 0 | m_j = 1) − P(r > 0 | m_j = 0)|, j* = argmax (ties at random); if there is
//! no such j, a uniformly random # position.
//! Operator: two copies of i with c_j* = 0 and c_j* = 1, same action, each with S_i, empty
//! history; the one whose bit value had the higher reward rate replaces i in place, the other is
//! inserted by SCS crowding (never over i). With `repair` the other gets a random different
//! action.

use rand::RngExt;
use serde::{Deserialize, Serialize};

use crate::auction::Protect;
use crate::condition::{self, Symbol};
use crate::covering::different_action;
use crate::ga::GaConfig;
use crate::ledger::Ledger;
use crate::rng::Rng;
use crate::store::{ClassifierStore, NewClassifier, Origin};

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Oscillation {
    Off {},
    Mutespec {
        #[serde(default = "default_window")]
        window: usize,
        #[serde(default = "default_n_min")]
        n_min: usize,
        #[serde(default = "default_theta")]
        theta: f64,
        #[serde(default)]
        repair: bool,
    },
}

impl Default for Oscillation {
    fn default() -> Self {
        Oscillation::Off {}
    }
}

fn default_window() -> usize {
    10
}
fn default_n_min() -> usize {
    6
}
fn default_theta() -> f64 {
    0.25
}

impl Oscillation {
    /// Mutespec with the DESIGN defaults (W_osc 10, n_min 6, θ 0.25, no repair).
    pub fn mutespec() -> Self {
        Oscillation::Mutespec {
            window: default_window(),
            n_min: default_n_min(),
            theta: default_theta(),
            repair: false,
        }
    }

    /// Slots of the win-history ring buffers (0 = none kept).
    pub fn history_window(&self) -> usize {
        match *self {
            Oscillation::Off {} => 0,
            Oscillation::Mutespec { window, .. } => window,
        }
    }
}

/// What a Mutespec event did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MutespecEvent {
    /// The 1-based condition position that was specialised.
    pub position: usize,
    /// Row of the child kept in place of the parent, and of the crowded-in child.
    pub kept: usize,
    pub inserted: usize,
}

/// Does row `i` oscillate (the detection rule above)?
pub fn oscillates(store: &ClassifierStore, i: usize, n_min: usize, theta: f64) -> bool {
    if store.specificity[i] as usize >= store.condition_len {
        return false;
    }
    let n = usize::from(store.hist_len[i]);
    if n < n_min || n == 0 {
        return false;
    }
    let (mut rew, mut pun) = (0usize, 0usize);
    for (_, sign) in store.history(i) {
        rew += usize::from(sign > 0);
        pun += usize::from(sign < 0);
    }
    rew.min(pun) as f64 >= theta * n as f64
}

/// Per value v of position `pos` in H_i: (wins with m_pos = v, rewarded among them).
fn counts(store: &ClassifierStore, i: usize, pos: usize) -> [(u32, u32); 2] {
    let (w, b) = condition::locate(store.condition_len, pos);
    let mut c = [(0u32, 0u32); 2];
    for (msg, sign) in store.history(i) {
        let v = (msg[w] >> b & 1) as usize;
        c[v].0 += 1;
        c[v].1 += u32::from(sign > 0);
    }
    c
}

fn rate((n, r): (u32, u32)) -> f64 {
    if n == 0 {
        -1.0
    } else {
        f64::from(r) / f64::from(n)
    }
}

/// Apply Mutespec to the oscillating row `i` (the caller has checked `oscillates`).
#[allow(clippy::too_many_arguments)]
pub(crate) fn mutespec(
    store: &mut ClassifierStore,
    i: usize,
    repair: bool,
    ga: &GaConfig,
    protect: Option<Protect>,
    rng: &mut Rng,
    t: u64,
    ledger: &mut Ledger,
) -> MutespecEvent {
    let len = store.condition_len;
    // j* = argmax sep_j over the # positions where both values occur (reservoir over ties).
    let mut best: Option<(usize, f64)> = None;
    let mut ties = 0u32;
    let mut generality = 0usize;
    for pos in 1..=len {
        if condition::symbol_at(len, store.care(i), store.value(i), pos) != Symbol::Any {
            continue;
        }
        generality += 1;
        let c = counts(store, i, pos);
        if c[0].0 == 0 || c[1].0 == 0 {
            continue;
        }
        let sep = (rate(c[1]) - rate(c[0])).abs();
        match best {
            Some((_, b)) if sep < b => {}
            Some((_, b)) if sep == b => {
                ties += 1;
                if rng.random_range(0..ties) == 0 {
                    best = Some((pos, sep));
                }
            }
            _ => {
                best = Some((pos, sep));
                ties = 1;
            }
        }
    }
    let position = match best {
        Some((pos, _)) => pos,
        None => {
            // A uniformly random # position.
            let mut r = rng.random_range(0..generality);
            (1..=len)
                .find(|&pos| {
                    let any = condition::symbol_at(len, store.care(i), store.value(i), pos)
                        == Symbol::Any;
                    if any && r == 0 {
                        return true;
                    }
                    r -= usize::from(any);
                    false
                })
                .expect("a # position exists")
        }
    };
    let c = counts(store, i, position);
    let (r0, r1) = (rate(c[0]), rate(c[1]));
    let kept_one = if r1 == r0 {
        rng.random_bool(0.5)
    } else {
        r1 > r0
    };

    let w = store.words;
    let mut masks = [0u64; 8];
    let mut heap;
    let (care, value): (&mut [u64], &mut [u64]) = if w <= 4 {
        let (a, b) = masks.split_at_mut(4);
        (&mut a[..w], &mut b[..w])
    } else {
        heap = vec![0u64; 2 * w];
        heap.split_at_mut(w)
    };
    care.copy_from_slice(store.care(i));
    value.copy_from_slice(store.value(i));
    let strength = store.strength[i];
    let action = store.action[i];
    let sym = |one: bool| if one { Symbol::One } else { Symbol::Zero };

    // The other child first (it must not land on i), then the kept one in place of i.
    condition::set_symbol(len, care, value, position, sym(!kept_one));
    let other_action = if repair {
        different_action(action, store.action_len, rng)
    } else {
        action
    };
    let exclude = [i as u32];
    let inserted = ga.crowding(
        store,
        care,
        value,
        other_action,
        None,
        &exclude,
        protect,
        rng,
    );
    ledger.removed += store.strength[inserted];
    ledger.created += strength;
    store.replace(
        inserted,
        &NewClassifier {
            care,
            value,
            action: other_action,
            strength,
            origin: Origin::Mutespec,
            birth_t: t,
        },
    );
    condition::set_symbol(len, care, value, position, sym(kept_one));
    ledger.removed += strength;
    ledger.created += strength;
    store.replace(
        i,
        &NewClassifier {
            care,
            value,
            action,
            strength,
            origin: Origin::Mutespec,
            birth_t: t,
        },
    );
    MutespecEvent {
        position,
        kept: i,
        inserted,
    }
}
