//! Performance measures (DESIGN B7, B20, B21): cumulative and moving-window fractions of correct
//! moves per behaviour, strided curves and the per-run summary.
//!
//! # What each metric counts
//!
//! Every metric is a ratio `correct / samples`; the cumulative value counts from the start of
//! the phase (t = iterations since the phase began, DESIGN B7), the window value over the samples
//! of the last `window` iterations. An iteration adds at most a few samples to a metric.
//!
//! - `chase`, `approach`, `avoid`, `escape`: B7 move-correctness of the executed move on the
//!   iterations whose executed move was that behaviour's (β(t) = β: L1 without / with the
//!   object carried, L2, L3), judged against the correct set of the appropriate behaviour β*(t).
//!   In the training phases, only the iterations that exercise the behaviour count:
//!   in **A2** `avoid` counts the *blocked* trials only (on an unblocked trial L2 has no
//!   information about the target and is judged on its flag alone, see `flag`), and in **A3**
//!   `escape` counts the *danger* iterations only (calm iterations do not move the robot; they
//!   test L3's flag, see `flag`).
//! - `chase_approach`: `chase` and `approach` pooled (both are L1).
//! - `global`: all behaviour samples above pooled, so that chase 5/6 and escape 4/8 give
//!   9/14 (DESIGN A5). In phase C this is P_global.
//! - `flag`: accuracy of the flag bits the coordinators read: L1's flag against the target type
//!   in A1, L2's against `blocked` in A2, L3's against `danger` in A3, and L2's and L3's pooled
//!   (whichever run) in B1, B2, C and the holistic phase.
//! - `basic`: move-correctness of each running basic LCS judged on its own task whether or not
//!   its move was executed: L1's direction against C_L1 on every iteration, L2's against C_L2
//!   when blocked, L3's against C_L3 in danger. In A1, A2 and A3 it coincides with
//!   `chase_approach`, `avoid` and `escape`.
//! - `coord`: correct decisions of the running coordinators (C1 iff output = blocked, C2 iff
//!   output = danger; DESIGN B6), one sample per running coordinator per iteration.
//!
//! Pooled curves (DESIGN B7): P_basic = `basic` of A1, A2 and A3 pooled by within-phase index t
//! (curve phase code [`POOLED_BASIC`], label `A`), and P_coord = `coord` of B1 and B2 pooled
//! the same way (code [`POOLED_COORD`], label `B`). In the holistic schedule they are the
//! holistic phase's `basic` and `coord`.

use serde::{Deserialize, Serialize};

use crate::schedule::Phase;

/// A performance measure (see the module docs for what each one counts).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Metric {
    Chase,
    Approach,
    ChaseApproach,
    Avoid,
    Escape,
    Global,
    Flag,
    Basic,
    Coord,
}

/// Number of metrics.
pub const N_METRICS: usize = 9;

impl Metric {
    pub const ALL: [Metric; N_METRICS] = [
        Metric::Chase,
        Metric::Approach,
        Metric::ChaseApproach,
        Metric::Avoid,
        Metric::Escape,
        Metric::Global,
        Metric::Flag,
        Metric::Basic,
        Metric::Coord,
    ];

    /// Stable numeric code (curve column `metric`), the index in [`Metric::ALL`].
    pub const fn code(self) -> u8 {
        self as u8
    }

    pub fn from_code(code: u8) -> Option<Metric> {
        Metric::ALL.get(code as usize).copied()
    }

    pub const fn name(self) -> &'static str {
        match self {
            Metric::Chase => "chase",
            Metric::Approach => "approach",
            Metric::ChaseApproach => "chase_approach",
            Metric::Avoid => "avoid",
            Metric::Escape => "escape",
            Metric::Global => "global",
            Metric::Flag => "flag",
            Metric::Basic => "basic",
            Metric::Coord => "coord",
        }
    }

    pub fn from_name(name: &str) -> Option<Metric> {
        Metric::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// Curve phase code of P_basic (A1, A2, A3 pooled by t).
pub const POOLED_BASIC: u8 = 7;
/// Curve phase code of P_coord (B1, B2 pooled by t).
pub const POOLED_COORD: u8 = 8;

/// Label of a curve metric code: the robot's metrics and the benchmark runs' measures
/// ([`crate::trials::TrialMetric`]).
pub fn metric_label(code: u8) -> Option<&'static str> {
    Metric::from_code(code)
        .map(Metric::name)
        .or_else(|| crate::trials::TrialMetric::from_code(code).map(|m| m.name()))
}

/// Label of a curve phase code: the phase names, `A` for P_basic and `B` for P_coord.
pub fn phase_label(code: u8) -> &'static str {
    match code {
        POOLED_BASIC => "A",
        POOLED_COORD => "B",
        crate::trials::TRIALS_PHASE => "T",
        c => Phase::from_code(c).map_or("?", Phase::name),
    }
}

/// The samples one iteration contributes, per metric (at most 15 each).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Tally {
    correct: [u8; N_METRICS],
    total: [u8; N_METRICS],
}

impl Tally {
    #[inline]
    pub fn add(&mut self, metric: Metric, correct: bool) {
        let m = metric as usize;
        self.total[m] += 1;
        self.correct[m] += correct as u8;
    }

    /// A behaviour sample: counts for the behaviour, its pooled families and `global`.
    #[inline]
    pub fn add_move(&mut self, behaviour: Metric, correct: bool) {
        self.add(behaviour, correct);
        if matches!(behaviour, Metric::Chase | Metric::Approach) {
            self.add(Metric::ChaseApproach, correct);
        }
        self.add(Metric::Global, correct);
    }

    pub fn total(&self, metric: Metric) -> u8 {
        self.total[metric as usize]
    }

    pub fn correct(&self, metric: Metric) -> u8 {
        self.correct[metric as usize]
    }
}

/// Counts of one metric: cumulative over the phase and over the moving window.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Counts {
    pub cum_correct: u64,
    pub cum_total: u64,
    pub win_correct: u32,
    pub win_total: u32,
}

impl Counts {
    /// Cumulative fraction correct (NaN without samples).
    pub fn cumulative(&self) -> f64 {
        ratio(self.cum_correct, self.cum_total)
    }

    /// Fraction correct over the window (NaN without samples in the window).
    pub fn window(&self) -> f64 {
        ratio(self.win_correct as u64, self.win_total as u64)
    }
}

fn ratio(correct: u64, total: u64) -> f64 {
    if total == 0 {
        f64::NAN
    } else {
        correct as f64 / total as f64
    }
}

/// Cumulative and moving-window counts of every metric in one phase. O(1) per iteration: the
/// window is a ring of the last `window` iterations' tallies, one byte per metric
/// (`correct << 4 | total`), so the oldest iteration is subtracted as the newest is added.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Tracker {
    counts: [Counts; N_METRICS],
    ring: Vec<u8>,
    window: usize,
    pos: usize,
}

impl Tracker {
    /// A tracker with a window of `window >= 1` iterations.
    pub fn new(window: usize) -> Tracker {
        let window = window.max(1);
        Tracker {
            counts: [Counts::default(); N_METRICS],
            ring: vec![0; window * N_METRICS],
            window,
            pos: 0,
        }
    }

    /// Start a new phase: all counts zero.
    pub fn clear(&mut self) {
        self.counts = [Counts::default(); N_METRICS];
        self.ring.fill(0);
        self.pos = 0;
    }

    /// Add one iteration's samples.
    #[inline]
    pub fn record(&mut self, tally: &Tally) {
        let slot = &mut self.ring[self.pos * N_METRICS..(self.pos + 1) * N_METRICS];
        for (m, (c, old)) in self.counts.iter_mut().zip(slot.iter_mut()).enumerate() {
            let (nc, nt) = (tally.correct[m], tally.total[m]);
            c.cum_correct += nc as u64;
            c.cum_total += nt as u64;
            c.win_correct = c.win_correct + nc as u32 - (*old >> 4) as u32;
            c.win_total = c.win_total + nt as u32 - (*old & 0xF) as u32;
            *old = (nc.min(15) << 4) | nt.min(15);
        }
        self.pos += 1;
        if self.pos == self.window {
            self.pos = 0;
        }
    }

    pub fn counts(&self, metric: Metric) -> &Counts {
        &self.counts[metric as usize]
    }

    pub fn window(&self) -> usize {
        self.window
    }
}

/// Event counts of one phase (DESIGN B20).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct PhaseEvents {
    /// Prey caught by the robot.
    pub catches: u64,
    /// Prey delivered to the goal.
    pub deliveries: u64,
    /// Robot captured by the predator.
    pub captures: u64,
    /// Executed moves that were infeasible (the robot stayed).
    pub collisions: u64,
    /// Danger episodes started.
    pub danger_onsets: u64,
    /// GA calls per LCS (index = [`crate::LcsId::index`]).
    pub ga_calls: [u64; 5],
    /// Covering events per LCS.
    pub cover_events: [u64; 5],
    /// No-match / no-positive-bid fallbacks ("old winner acts again") per LCS.
    pub fallbacks: [u64; 5],
    /// Iterations from each catch to its delivery, summed over the deliveries (the mean is
    /// `delivery_steps / deliveries`).
    pub delivery_steps: u64,
    /// Iterations whose robot position and messages equal the previous iteration's: the robot
    /// is stuck in a repeated state (a move into a wall under an unchanged message).
    pub stuck: u64,
}

impl PhaseEvents {
    /// Mean iterations from a catch to its delivery (NaN without deliveries).
    pub fn mean_delivery_steps(&self) -> f64 {
        if self.deliveries == 0 {
            f64::NAN
        } else {
            self.delivery_steps as f64 / self.deliveries as f64
        }
    }
}

/// Strided curves as a tidy long table in struct-of-arrays form: one row per recorded
/// (phase, t, metric). Rows are only written for metrics that have samples in the phase, at
/// every `stride`-th iteration of a phase and at its last iteration, so memory grows with
/// `horizon / stride`, never per iteration. Every column is a plain numeric vector, which turns
/// into numpy / polars without copying.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Curves {
    /// Phase code ([`Phase::code`]; [`POOLED_BASIC`], [`POOLED_COORD`] for pooled curves).
    pub phase: Vec<u8>,
    /// Iterations completed in the phase (1-based).
    pub t: Vec<u64>,
    /// Metric code ([`Metric::code`]).
    pub metric: Vec<u8>,
    pub cumulative: Vec<f64>,
    pub window: Vec<f64>,
    pub cum_correct: Vec<u64>,
    pub cum_total: Vec<u64>,
    pub win_correct: Vec<u32>,
    pub win_total: Vec<u32>,
}

impl Curves {
    pub fn len(&self) -> usize {
        self.t.len()
    }

    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    fn push(&mut self, phase: u8, t: u64, metric: Metric, c: &Counts) {
        self.push_code(phase, t, metric.code(), c);
    }

    /// One row under raw phase and metric codes (the benchmark runs' `T` and trial measures,
    /// [`crate::trials`]).
    pub fn push_code(&mut self, phase: u8, t: u64, metric: u8, c: &Counts) {
        self.phase.push(phase);
        self.t.push(t);
        self.metric.push(metric);
        self.cumulative.push(c.cumulative());
        self.window.push(c.window());
        self.cum_correct.push(c.cum_correct);
        self.cum_total.push(c.cum_total);
        self.win_correct.push(c.win_correct);
        self.win_total.push(c.win_total);
    }

    /// Write one row per metric with samples.
    pub fn record(&mut self, phase: Phase, t: u64, tracker: &Tracker) {
        for m in Metric::ALL {
            let c = tracker.counts(m);
            if c.cum_total > 0 {
                self.push(phase.code(), t, m, c);
            }
        }
    }

    /// Append the curve of `metric` over `sources` pooled by within-phase t, under the curve
    /// phase code `code` (DESIGN B7 P_basic / P_coord). Counts are summed over the source phases
    /// that have a row at that t.
    pub fn append_pooled(&mut self, code: u8, sources: &[Phase], metric: Metric) {
        let mut pooled: std::collections::BTreeMap<u64, Counts> = Default::default();
        for i in 0..self.len() {
            let from_source = sources.iter().any(|p| p.code() == self.phase[i]);
            if from_source && self.metric[i] == metric.code() {
                let c = pooled.entry(self.t[i]).or_default();
                c.cum_correct += self.cum_correct[i];
                c.cum_total += self.cum_total[i];
                c.win_correct += self.win_correct[i];
                c.win_total += self.win_total[i];
            }
        }
        for (t, c) in pooled {
            self.push(code, t, metric, &c);
        }
    }

    /// The (t, cumulative) series of one metric in one curve phase.
    pub fn series(&self, phase_code: u8, metric: Metric) -> Vec<(u64, f64)> {
        (0..self.len())
            .filter(|&i| self.phase[i] == phase_code && self.metric[i] == metric.code())
            .map(|i| (self.t[i], self.cumulative[i]))
            .collect()
    }
}

/// Final values of one metric in one phase.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MetricSummary {
    pub metric: Metric,
    pub cumulative: f64,
    pub window: f64,
    pub correct: u64,
    pub total: u64,
}

/// One phase in the summary: final values of the metrics with samples, and event counts.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PhaseSummary {
    pub phase: Phase,
    /// Iterations run in the phase (its length once it is complete).
    pub iterations: u64,
    pub complete: bool,
    pub metrics: Vec<MetricSummary>,
    pub events: PhaseEvents,
}

impl PhaseSummary {
    pub fn from_tracker(
        phase: Phase,
        iterations: u64,
        complete: bool,
        tracker: &Tracker,
        events: PhaseEvents,
    ) -> PhaseSummary {
        let metrics = Metric::ALL
            .into_iter()
            .filter_map(|m| {
                let c = tracker.counts(m);
                (c.cum_total > 0).then(|| MetricSummary {
                    metric: m,
                    cumulative: c.cumulative(),
                    window: c.window(),
                    correct: c.cum_correct,
                    total: c.cum_total,
                })
            })
            .collect();
        PhaseSummary {
            phase,
            iterations,
            complete,
            metrics,
            events,
        }
    }

    pub fn metric(&self, metric: Metric) -> Option<&MetricSummary> {
        self.metrics.iter().find(|m| m.metric == metric)
    }
}

/// The per-run summary (DESIGN B21): final values per phase and metric, event counts, and the
/// pooled P_basic and P_coord.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub phases: Vec<PhaseSummary>,
    /// Final P_basic (cumulative), once its phases have run.
    pub p_basic: Option<f64>,
    /// Final P_coord (cumulative), once its phases have run.
    pub p_coord: Option<f64>,
}

impl Summary {
    pub fn phase(&self, phase: Phase) -> Option<&PhaseSummary> {
        self.phases.iter().find(|p| p.phase == phase)
    }

    /// Final cumulative value of `metric` in `phase` (None if absent or without samples).
    pub fn get(&self, phase: Phase, metric: Metric) -> Option<f64> {
        self.phase(phase)?.metric(metric).map(|m| m.cumulative)
    }

    /// Serialise as JSON (the Python layer's exchange format).
    pub fn to_json(&self) -> String {
        // NaN never occurs in a summary (metrics without samples are left out), so this cannot fail.
        serde_json::to_string(self).expect("summary is plain data")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seed_example_gives_nine_fourteenths() {
        // DESIGN A5: chase active 6 iterations with 5 correct, escape 8 with 4 correct.
        let mut tr = Tracker::new(500);
        for i in 0..6 {
            let mut t = Tally::default();
            t.add_move(Metric::Chase, i < 5);
            tr.record(&t);
        }
        for i in 0..8 {
            let mut t = Tally::default();
            t.add_move(Metric::Escape, i < 4);
            tr.record(&t);
        }
        assert_eq!(tr.counts(Metric::Chase).cumulative(), 5.0 / 6.0);
        assert_eq!(tr.counts(Metric::Escape).cumulative(), 0.5);
        assert_eq!(tr.counts(Metric::Global).cumulative(), 9.0 / 14.0);
        assert_eq!(tr.counts(Metric::ChaseApproach).cumulative(), 5.0 / 6.0);
        assert!(tr.counts(Metric::Avoid).cumulative().is_nan());
    }

    #[test]
    fn window_forgets_old_iterations() {
        let mut tr = Tracker::new(4);
        // 4 wrong, then 3 right: the window holds [wrong, right, right, right].
        for i in 0..7 {
            let mut t = Tally::default();
            t.add(Metric::Coord, i >= 4);
            tr.record(&t);
        }
        let c = tr.counts(Metric::Coord);
        assert_eq!((c.win_correct, c.win_total), (3, 4));
        assert_eq!(c.cumulative(), 3.0 / 7.0);
        // Iterations without samples push samples out of the window too.
        for _ in 0..4 {
            tr.record(&Tally::default());
        }
        assert!(tr.counts(Metric::Coord).window().is_nan());
        assert_eq!(tr.counts(Metric::Coord).cum_total, 7);
    }

    #[test]
    fn window_matches_a_naive_recount() {
        let mut tr = Tracker::new(7);
        let mut history = Vec::new();
        let mut x = 12345u64;
        for _ in 0..200 {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let mut t = Tally::default();
            let k = (x >> 60) % 3;
            for j in 0..k {
                t.add(Metric::Coord, (x >> (50 + j)) & 1 == 1);
            }
            tr.record(&t);
            history.push(t);
            let tail = &history[history.len().saturating_sub(7)..];
            let wc: u32 = tail.iter().map(|t| t.correct(Metric::Coord) as u32).sum();
            let wt: u32 = tail.iter().map(|t| t.total(Metric::Coord) as u32).sum();
            let c = tr.counts(Metric::Coord);
            assert_eq!((c.win_correct, c.win_total), (wc, wt));
        }
    }

    #[test]
    fn pooled_curves_sum_counts_by_t() {
        let mut curves = Curves::default();
        let mut a = Tracker::new(10);
        let mut b = Tracker::new(10);
        let mut tally = Tally::default();
        tally.add(Metric::Basic, true);
        a.record(&tally);
        curves.record(Phase::A1, 1, &a);
        let mut tally = Tally::default();
        tally.add(Metric::Basic, false);
        b.record(&tally);
        curves.record(Phase::A2, 1, &b);
        curves.append_pooled(
            POOLED_BASIC,
            &[Phase::A1, Phase::A2, Phase::A3],
            Metric::Basic,
        );
        assert_eq!(curves.series(POOLED_BASIC, Metric::Basic), vec![(1, 0.5)]);
        assert_eq!(phase_label(POOLED_BASIC), "A");
        assert_eq!(phase_label(Phase::B2.code()), "B2");
    }

    #[test]
    fn summary_lists_only_metrics_with_samples() {
        let mut tr = Tracker::new(10);
        let mut t = Tally::default();
        t.add_move(Metric::Approach, true);
        tr.record(&t);
        let s = PhaseSummary::from_tracker(Phase::A1, 1, false, &tr, PhaseEvents::default());
        let names: Vec<_> = s.metrics.iter().map(|m| m.metric.name()).collect();
        assert_eq!(names, vec!["approach", "chase_approach", "global"]);
        let summary = Summary {
            phases: vec![s],
            ..Default::default()
        };
        assert_eq!(summary.get(Phase::A1, Metric::Global), Some(1.0));
        assert_eq!(summary.get(Phase::C, Metric::Global), None);
        assert!(summary.to_json().contains("\"chase_approach\""));
    }

    #[test]
    fn codes_and_names_round_trip() {
        for m in Metric::ALL {
            assert_eq!(Metric::from_code(m.code()), Some(m));
            assert_eq!(Metric::from_name(m.name()), Some(m));
        }
    }
}
