//! The Appendix B trace (docs/DESIGN.md, "Steady state for calling the GA"): in every phase
//! where exactly one LCS learns (A1 L1, A2 L2, A3 L3, B1 C1, B2 C2), one row per iteration
//! with that LCS's steady-state indicators (B14's δ_S, δ_B and flag; NaN and false when its GA
//! trigger is not a steady-state one) and whether it called the GA. The run is stepped one
//! iteration at a time in Rust, which gives the same run as running it through (the stepping
//! is the schedule's, not the trace's); the phases after B2 run through.

use dlcs::{Experiment, LcsId};

/// Columns of the trace (struct of arrays; `lcs` and `phase` as names).
#[derive(Default)]
pub struct SteadyStateTrace {
    pub lcs: Vec<&'static str>,
    pub phase: Vec<&'static str>,
    pub t: Vec<u64>,
    pub delta_s: Vec<f64>,
    pub delta_b: Vec<f64>,
    pub steady: Vec<bool>,
    pub ga_called: Vec<bool>,
}

/// The one LCS that learns in the current phase, if exactly one does.
fn sole_learner(exp: &Experiment) -> Option<LcsId> {
    let phase = exp.phase()?;
    let mut learning = phase.plan(1).learning.iter();
    match (learning.next(), learning.next()) {
        (Some(id), None) => Some(id),
        _ => None,
    }
}

/// Run `exp` to the end of its schedule, tracing as the module says; `stop` is polled every
/// 10,000 iterations (a stop leaves the experiment consistent and returns the trace so far).
pub fn run_traced(exp: &mut Experiment, stop: &dyn Fn() -> bool) -> SteadyStateTrace {
    let mut tr = SteadyStateTrace::default();
    let mut since_poll = 0u32;
    let mut current: Option<&'static str> = None;
    let mut t = 0u64;
    while !exp.finished() {
        since_poll += 1;
        if since_poll == 10_000 {
            since_poll = 0;
            if stop() {
                break;
            }
        }
        let Some(id) = sole_learner(exp) else {
            exp.run(10_000);
            since_poll = 9_999; // poll after every chunk
            continue;
        };
        let phase = exp.phase().map_or("?", |p| p.name());
        // t counts the phase's iterations from 1 (after the step the phase may have ended).
        t = if current == Some(phase) { t + 1 } else { 1 };
        current = Some(phase);
        let before = exp.controller().counters()[id.index()].ga_calls;
        exp.run(1);
        let after = exp.controller().counters()[id.index()].ga_calls;
        let ss = exp
            .controller()
            .slot(id)
            .strength_system()
            .and_then(|cs| cs.steady_state());
        tr.lcs.push(id.name());
        tr.phase.push(phase);
        tr.t.push(t);
        tr.delta_s.push(ss.map_or(f64::NAN, |s| s.delta_strength));
        tr.delta_b.push(ss.map_or(f64::NAN, |s| s.delta_bid));
        tr.steady.push(ss.is_some_and(|s| s.steady));
        tr.ga_called.push(after > before);
    }
    tr
}
