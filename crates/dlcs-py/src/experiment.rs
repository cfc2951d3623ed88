//! `dlcs._core.Experiment`: one run through the runner seam (`dlcs::Run`): the five-LCS robot
//! controller through its schedule, or a learner on a benchmark environment (a maze, the
//! multiplexer; `environment.kind`). What only the robot has (trajectory, layout, slots'
//! probes) is refused by name on a benchmark run.
//!
//! The class is `frozen` with the experiment behind a mutex, so that `request_stop()` can be
//! called from another thread (a Dask worker's, a signal handler's) while `run` is busy with the
//! GIL released: a `&mut self` method would make such a call fail with "Already borrowed".

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::{Duration, Instant};

use dlcs::checkpoint::Checkpoint;
use dlcs::metrics::metric_label;
use dlcs::metrics::phase_label;
use dlcs::trials::TrialLearner;
use dlcs::{Experiment, ExperimentConfig, LcsId, Run};
use numpy::IntoPyArray;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};

use crate::errors::{config_error, controller_error};

#[pyclass(module = "dlcs._core", name = "Experiment", frozen)]
pub struct PyExperiment {
    inner: Mutex<Run>,
    /// Set by `request_stop`; consumed by the `run` call that sees it.
    stop: Arc<AtomicBool>,
    /// Whether the last `run` call returned early because of a stop request or its time budget.
    stopped: AtomicBool,
}

impl PyExperiment {
    fn lock(&self) -> PyResult<MutexGuard<'_, Run>> {
        self.inner
            .lock()
            .map_err(|_| PyRuntimeError::new_err("experiment poisoned by an earlier panic"))
    }
}

impl PyExperiment {
    fn wrap(inner: Run) -> Self {
        Self {
            inner: Mutex::new(inner),
            stop: Arc::new(AtomicBool::new(false)),
            stopped: AtomicBool::new(false),
        }
    }
}

#[pymethods]
impl PyExperiment {
    #[new]
    #[pyo3(signature = (config_json, *, seed = 0))]
    fn new(config_json: &str, seed: u64) -> PyResult<Self> {
        let config = ExperimentConfig::from_json_str(config_json).map_err(controller_error)?;
        let inner = Run::new(config, seed).map_err(controller_error)?;
        Ok(Self::wrap(inner))
    }

    /// Save the whole run (versioned envelope, postcard) to `path`, atomically.
    fn save(&self, py: Python<'_>, path: std::path::PathBuf) -> PyResult<()> {
        let exp = self.lock()?;
        let exp: &Run = &exp;
        py.detach(|| exp.save(&path)).map_err(controller_error)
    }

    /// Save into `directory` as `ckpt-<iterations>.dlcs`, keeping the newest `keep` files.
    #[pyo3(signature = (directory, keep = 3))]
    fn save_rotating(
        &self,
        py: Python<'_>,
        directory: std::path::PathBuf,
        keep: usize,
    ) -> PyResult<std::path::PathBuf> {
        let exp = self.lock()?;
        let exp: &Run = &exp;
        py.detach(|| dlcs::checkpoint::save_rotating(exp, &directory, keep))
            .map_err(controller_error)
    }

    /// Load a run saved with `save`; it resumes bit-identically. The file is only read.
    #[staticmethod]
    fn load(py: Python<'_>, path: std::path::PathBuf) -> PyResult<Self> {
        let exp = py.detach(|| Run::load(&path)).map_err(controller_error)?;
        Ok(Self::wrap(exp))
    }

    /// The whole run as checkpoint bytes (what pickling uses).
    fn to_bytes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let bytes = self.lock()?.to_checkpoint_bytes();
        Ok(PyBytes::new(py, &bytes))
    }

    #[staticmethod]
    fn from_bytes(data: &[u8]) -> PyResult<Self> {
        Ok(Self::wrap(
            Run::from_checkpoint_bytes(data).map_err(controller_error)?,
        ))
    }

    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyBytes>,))> {
        let bytes = slf.get().to_bytes(slf.py())?;
        Ok((slf.get_type().getattr("from_bytes")?, (bytes,)))
    }

    /// Run up to `iterations` iterations (all that remain if None), GIL released. Ctrl-C is
    /// honoured between chunks of `chunk` iterations (it raises KeyboardInterrupt and leaves the
    /// experiment usable); so are `request_stop()` and `time_budget_s`. Returns how many ran.
    #[pyo3(signature = (iterations = None, *, chunk = 10_000, time_budget_s = None))]
    fn run(
        &self,
        py: Python<'_>,
        iterations: Option<u64>,
        chunk: u64,
        time_budget_s: Option<f64>,
    ) -> PyResult<u64> {
        if chunk == 0 {
            return Err(config_error(
                "chunk = 0: expected a positive number of iterations",
            ));
        }
        let deadline = match time_budget_s {
            Some(s) if !(s.is_finite() && s >= 0.0) => {
                return Err(config_error(format!(
                    "time_budget_s = {s}: expected a non-negative number of seconds"
                )));
            }
            Some(s) => Some(Instant::now() + Duration::from_secs_f64(s)),
            None => None,
        };
        let mut left = iterations.unwrap_or(u64::MAX);
        let mut done = 0;
        self.stopped.store(false, Ordering::Relaxed);
        while left > 0 {
            if self.stop.swap(false, Ordering::Relaxed)
                || deadline.is_some_and(|d| Instant::now() >= d)
            {
                self.stopped.store(true, Ordering::Relaxed);
                break;
            }
            let n = left.min(chunk);
            let mut guard = self.lock()?;
            let run: &mut Run = &mut guard;
            let ran = py.detach(|| run.runner_mut().run(n));
            drop(guard);
            done += ran;
            left -= n;
            if ran < n {
                break; // schedule finished
            }
            py.check_signals()?;
        }
        Ok(done)
    }

    /// Run to the end of the schedule (GIL released) and return the Appendix B trace as
    /// columns `lcs, phase, t, delta_s, delta_b, steady, ga_called` (see `trace.rs`); the run
    /// is the same as `run()`'s. `request_stop()` stops it within 10,000 iterations.
    fn run_traced<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.stopped.store(false, Ordering::Relaxed);
        let mut guard = self.lock()?;
        let exp = robot_mut(&mut guard, "run_traced")?;
        let stop = &self.stop;
        let tr =
            py.detach(|| crate::trace::run_traced(exp, &|| stop.swap(false, Ordering::Relaxed)));
        let stopped = !guard.runner().finished();
        drop(guard);
        self.stopped.store(stopped, Ordering::Relaxed);
        let d = PyDict::new(py);
        d.set_item("lcs", tr.lcs)?;
        d.set_item("phase", tr.phase)?;
        d.set_item("t", tr.t.into_pyarray(py))?;
        d.set_item("delta_s", tr.delta_s.into_pyarray(py))?;
        d.set_item("delta_b", tr.delta_b.into_pyarray(py))?;
        d.set_item("steady", tr.steady.into_pyarray(py))?;
        d.set_item("ga_called", tr.ga_called.into_pyarray(py))?;
        Ok(d)
    }

    /// Ask a running `run` to return after its current chunk (safe from any thread). A request
    /// made while nothing runs stops the next `run` call before it starts.
    fn request_stop(&self) {
        self.stop.store(true, Ordering::Relaxed);
    }

    /// True if the last `run` returned early because of `request_stop` or its time budget.
    #[getter]
    fn stopped(&self) -> bool {
        self.stopped.load(Ordering::Relaxed)
    }

    #[getter]
    fn finished(&self) -> PyResult<bool> {
        Ok(self.lock()?.runner().finished())
    }

    /// Name of the current phase (`None` once the schedule has finished).
    #[getter]
    fn phase(&self) -> PyResult<Option<&'static str>> {
        Ok(self.lock()?.runner().phase_name())
    }

    #[getter]
    fn phase_t(&self) -> PyResult<u64> {
        Ok(self.lock()?.runner().phase_t())
    }

    #[getter]
    fn iterations(&self) -> PyResult<u64> {
        Ok(self.lock()?.runner().iterations())
    }

    #[getter]
    fn total_iterations(&self) -> PyResult<u64> {
        Ok(self.lock()?.runner().total_iterations())
    }

    #[getter]
    fn seed(&self) -> PyResult<u64> {
        Ok(self.lock()?.runner().seed())
    }

    fn config_json(&self) -> PyResult<String> {
        Ok(self.lock()?.runner().config().to_json())
    }

    /// The world's layout as JSON (arena, start, goal, lair, obstacles).
    fn layout_json(&self) -> PyResult<String> {
        let guard = self.lock()?;
        let exp = robot(&guard, "layout")?;
        serde_json::to_string(&exp.config().world.layout)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))
    }

    /// Strided curves as columns of a tidy long table: phase, t, metric, cumulative, window, ...
    fn curves<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let c = self.lock()?.runner().curves().clone();
        let d = PyDict::new(py);
        d.set_item("phase", c.phase.into_pyarray(py))?;
        d.set_item("t", c.t.into_pyarray(py))?;
        d.set_item("metric", c.metric.into_pyarray(py))?;
        d.set_item("cumulative", c.cumulative.into_pyarray(py))?;
        d.set_item("window", c.window.into_pyarray(py))?;
        d.set_item("cum_correct", c.cum_correct.into_pyarray(py))?;
        d.set_item("cum_total", c.cum_total.into_pyarray(py))?;
        d.set_item("win_correct", c.win_correct.into_pyarray(py))?;
        d.set_item("win_total", c.win_total.into_pyarray(py))?;
        Ok(d)
    }

    /// Frozen tests of this run (`dlcs::evaluate`): one per world spec (`trained`,
    /// `generated:<seed>`, a layout TOML path), learners frozen from the start of phase C, with
    /// the loop share and the planner oracle's deliveries; `generator_json` overrides the
    /// generator's ranges. A JSON list of outcomes. GIL released.
    #[pyo3(signature = (worlds, *, generator_json = "{}", iterations = None, oracle = true))]
    fn frozen_tests_json(
        &self,
        py: Python<'_>,
        worlds: Vec<String>,
        generator_json: &str,
        iterations: Option<u64>,
        oracle: bool,
    ) -> PyResult<String> {
        let generator: sim2d::GeneratorConfig = serde_json::from_str(generator_json)
            .map_err(|e| config_error(format!("generator: {e}")))?;
        generator
            .validate()
            .map_err(|e| config_error(format!("generator: {e}")))?;
        let worlds = worlds
            .iter()
            .map(|w| dlcs::evaluate::TestWorld::from_spec(w))
            .collect::<Result<Vec<_>, _>>()
            .map_err(controller_error)?;
        let run = robot(&*self.lock()?, "frozen tests")?.clone();
        let outcomes = py
            .detach(|| {
                worlds
                    .iter()
                    .map(|w| dlcs::evaluate::frozen_test(&run, w, &generator, iterations, oracle))
                    .collect::<Result<Vec<_>, _>>()
            })
            .map_err(controller_error)?;
        serde_json::to_string(&outcomes).map_err(|e| PyRuntimeError::new_err(e.to_string()))
    }

    /// Per-phase final values, event counts and pooled P_basic / P_coord, as JSON.
    fn summary_json(&self) -> PyResult<String> {
        Ok(self.lock()?.runner().summary_json())
    }

    /// The recorded trajectory (phase C) as columns.
    fn trajectory<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let guard = self.lock()?;
        let exp = robot(&guard, "trajectory")?;
        let tr = exp.trajectory().clone();
        let d = PyDict::new(py);
        crate::inspect::acted_columns(&d, exp, exp.acted_rules())?;
        drop(guard);
        d.set_item("iteration", tr.iteration.into_pyarray(py))?;
        d.set_item("robot_x", tr.robot_x.into_pyarray(py))?;
        d.set_item("robot_y", tr.robot_y.into_pyarray(py))?;
        d.set_item("object_x", tr.object_x.into_pyarray(py))?;
        d.set_item("object_y", tr.object_y.into_pyarray(py))?;
        d.set_item("mode", tr.mode.into_pyarray(py))?;
        d.set_item("carrying", tr.carrying.into_pyarray(py))?;
        d.set_item("behaviour", tr.behaviour.into_pyarray(py))?;
        d.set_item("active_lcs", tr.active_lcs.into_pyarray(py))?;
        d.set_item("events", tr.events.into_pyarray(py))?;
        Ok(d)
    }

    /// The population of one slot's classifier system (`"l1"`, `"l2"`, `"l3"`, `"c1"`,
    /// `"c2"`) as columns; no rows when the slot's learner is not a classifier system.
    fn rules<'py>(&self, py: Python<'py>, lcs: &str) -> PyResult<Bound<'py, PyDict>> {
        let guard = self.lock()?;
        if let Run::Trials(t) = &*guard {
            let learner = match t.learner() {
                TrialLearner::Lcs(l) => Some(l),
                _ => None,
            };
            return match (
                lcs,
                learner.and_then(|l| l.as_strength()),
                learner.and_then(|l| l.as_xcs()),
            ) {
                ("learner", Some(cs), _) => crate::results::rules_dict(py, cs.store()),
                ("learner", None, Some(x)) => crate::results::xcs_rules_dict(py, &x.rules()),
                ("learner", ..) => crate::results::rules_dict(
                    py,
                    &lcs_core::ClassifierStore::new(
                        t.config().environment.lcs.condition_len,
                        t.config().environment.lcs.action_len,
                        0,
                    ),
                ),
                _ => Err(config_error(format!(
                    "lcs '{lcs}': a run on a benchmark environment has one learner, 'learner'"
                ))),
            };
        }
        let id = LcsId::from_name(lcs).ok_or_else(|| {
            config_error(format!("lcs '{lcs}': expected one of l1, l2, l3, c1, c2"))
        })?;
        let exp = robot(&guard, "rules")?;
        let l = exp.controller().lcs(id);
        match (l.and_then(|l| l.as_strength()), l.and_then(|l| l.as_xcs())) {
            (Some(cs), _) => crate::results::rules_dict(py, cs.store()),
            (None, Some(x)) => crate::results::xcs_rules_dict(py, &x.rules()),
            _ => {
                let task = exp.controller().task();
                let (len, alen) = dlcs::config::LcsConfigs::shape(task, id);
                crate::results::rules_dict(py, &lcs_core::ClassifierStore::new(len, alen, 0))
            }
        }
    }

    /// The shape of a slot's rules: `"strength"` (a strength-based system: `strength` and the
    /// ZCS stub, `Lcs::as_strength`), `"xcs"`, or None when its learner lists no rules (the
    /// table, oracle, random).
    fn rule_rows(&self, lcs: &str) -> PyResult<Option<&'static str>> {
        let guard = self.lock()?;
        let l = if let Run::Trials(t) = &*guard {
            if lcs != "learner" {
                return Err(config_error(format!(
                    "lcs '{lcs}': a run on a benchmark environment has one learner, 'learner'"
                )));
            }
            match t.learner() {
                TrialLearner::Lcs(l) => Some(l),
                _ => None,
            }
        } else {
            let id = slot_id(lcs)?;
            robot(&guard, "rule_rows")?.controller().lcs(id)
        };
        Ok(match l {
            Some(l) if l.as_strength().is_some() => Some("strength"),
            Some(l) if l.as_xcs().is_some() => Some("xcs"),
            _ => None,
        })
    }

    /// What acts in a slot: `"strength"`, `"xcs"`, `"zcs"` (its classifier system), `"table"`,
    /// `"oracle"` or `"random"`.
    fn learner_kind(&self, lcs: &str) -> PyResult<&'static str> {
        let guard = self.lock()?;
        if let Run::Trials(t) = &*guard {
            if lcs != "learner" {
                return Err(config_error(format!(
                    "lcs '{lcs}': a run on a benchmark environment has one learner, 'learner'"
                )));
            }
            return Ok(match t.learner() {
                TrialLearner::Lcs(l) => l.kind(),
                other => other.name(),
            });
        }
        let id = slot_id(lcs)?;
        let exp = robot(&guard, "learner_kind")?;
        Ok(match exp.controller().slot(id).learner() {
            dlcs::slots::SlotLearner::Lcs(l) => l.kind(),
            dlcs::slots::SlotLearner::Table(_) => "table",
            dlcs::slots::SlotLearner::Oracle => "oracle",
            dlcs::slots::SlotLearner::Random => "random",
        })
    }

    /// The messages slot `lcs` visited in `phase` (first phase of that name; L2 counted in
    /// blocked states, L3 in danger), in order of first visit: `message`, `message_bits`,
    /// `visits`, `correct` (per output, the visits on which it was correct). Empty when the
    /// phase did not run the slot or `recording.ceilings` is off.
    #[pyo3(signature = (lcs, phase = "C"))]
    fn visited<'py>(
        &self,
        py: Python<'py>,
        lcs: &str,
        phase: &str,
    ) -> PyResult<Bound<'py, PyDict>> {
        let id = slot_id(lcs)?;
        let ph = phase_named(phase)?;
        let guard = self.lock()?;
        let exp = robot(&guard, "visited")?;
        let len = exp.controller().task().message_len(id);
        crate::inspect::visited_dict(py, exp.ceiling_counts().counts(ph, id), len)
    }

    /// The frozen auction slot `lcs` would hold on each of `messages`, on a copy of its
    /// population: one row per (message, matching classifier) with `message, index, bid,
    /// effective_bid, share` (share of `draws` frozen auctions it wins; XCS: bid = PA of its
    /// action, share split among the best action's set). No rows without a classifier system.
    #[pyo3(signature = (lcs, messages, *, draws = 200, seed = 0))]
    fn probe<'py>(
        &self,
        py: Python<'py>,
        lcs: &str,
        messages: Vec<u64>,
        draws: u32,
        seed: u64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let id = slot_id(lcs)?;
        if draws == 0 {
            return Err(config_error(
                "draws = 0: expected a positive number of auctions",
            ));
        }
        let guard = self.lock()?;
        let exp = robot(&guard, "probe")?;
        let len = exp.controller().task().message_len(id);
        if let Some(&m) = messages.iter().find(|&&m| len < 64 && m >> len != 0) {
            return Err(config_error(format!(
                "messages: {m} does not fit slot {lcs}'s {len}-bit message"
            )));
        }
        crate::inspect::probe_dict(py, exp.controller().lcs(id), &messages, draws, seed)
    }

    /// A copy of this run with the XCS of each slot in `slots` compacted over the messages
    /// `phase` met (docs/DECISIONS.md G5; `dlcs::Experiment::compacted`), and per slot a dict:
    /// `slot, phase, before, after` (macro-classifiers), `messages, visits`, `agreement` (the
    /// visit-weighted share of those messages the kept rules answer as the whole population
    /// did: 1.0 by construction), `greedy_agreement` (before the repair), `repairs` and
    /// `origin` (the original row of each compacted row). A slot that is not XCS is a
    /// ConfigError naming its field.
    #[pyo3(signature = (slots, phase = "C"))]
    fn compacted<'py>(
        &self,
        py: Python<'py>,
        slots: Vec<String>,
        phase: &str,
    ) -> PyResult<(PyExperiment, Vec<Bound<'py, PyDict>>)> {
        let ids = slots
            .iter()
            .map(|s| slot_id(s))
            .collect::<PyResult<Vec<_>>>()?;
        let ph = phase_named(phase)?;
        let guard = self.lock()?;
        let exp = robot(&guard, "compacted")?;
        let (small, found) = exp.compacted(&ids, ph).map_err(controller_error)?;
        let mut dicts = Vec::with_capacity(found.len());
        for c in found {
            let d = PyDict::new(py);
            d.set_item("slot", c.slot.name())?;
            d.set_item("phase", c.phase.name())?;
            d.set_item("before", c.before)?;
            d.set_item("after", c.after)?;
            d.set_item("messages", c.compaction.messages)?;
            d.set_item("visits", c.visits)?;
            d.set_item("agreement", c.compaction.agreement)?;
            d.set_item("greedy_agreement", c.compaction.greedy_agreement)?;
            d.set_item("repairs", c.compaction.repairs)?;
            d.set_item("origin", c.compaction.origin)?;
            dicts.push(d);
        }
        Ok((PyExperiment::wrap(Run::Robot(small)), dicts))
    }

    /// The B14 steady-state detector of one LCS as of its last learning cycle (None unless its
    /// `ga.trigger` is `steady_state*`): what Appendix B plots, read by stepping the run.
    fn steady_state<'py>(
        &self,
        py: Python<'py>,
        lcs: &str,
    ) -> PyResult<Option<Bound<'py, PyDict>>> {
        let id = LcsId::from_name(lcs).ok_or_else(|| {
            config_error(format!("lcs '{lcs}': expected one of l1, l2, l3, c1, c2"))
        })?;
        let guard = self.lock()?;
        let exp = robot(&guard, "steady_state")?;
        let Some(tr) = exp
            .controller()
            .slot(id)
            .strength_system()
            .and_then(|cs| cs.steady_state())
        else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        d.set_item("t", tr.t)?;
        d.set_item("delta_strength", tr.delta_strength)?;
        d.set_item("delta_bid", tr.delta_bid)?;
        d.set_item("winner_mean_strength", tr.winner_mean_strength)?;
        d.set_item("s_ss", tr.s_ss)?;
        d.set_item("steady", tr.steady)?;
        d.set_item("ga_called", tr.ga_called)?;
        d.set_item("forced", tr.forced)?;
        d.set_item("last_ga_t", tr.last_ga_t)?;
        d.set_item("since_ga", tr.since_ga)?;
        Ok(Some(d))
    }

    /// Per phase and slot that ran: visits, distinct messages, the slot's own score and the
    /// ceiling of its message (the best fixed map's score on the visited states), as JSON rows.
    fn ceilings_json(&self) -> PyResult<String> {
        let guard = self.lock()?;
        // A benchmark run has no slots of the robot's, so no ceiling rows.
        let rows = guard.robot().map(Experiment::ceilings).unwrap_or_default();
        serde_json::to_string(&rows).map_err(|e| PyRuntimeError::new_err(e.to_string()))
    }

    /// GA calls of one LCS so far (all phases).
    fn ga_calls(&self, lcs: &str) -> PyResult<u64> {
        let id = LcsId::from_name(lcs).ok_or_else(|| {
            config_error(format!("lcs '{lcs}': expected one of l1, l2, l3, c1, c2"))
        })?;
        let guard = self.lock()?;
        Ok(robot(&guard, "ga_calls")?.controller().counters()[id.index()].ga_calls)
    }
}

/// The robot's experiment of `run`, or a ConfigError saying that `what` is the robot's only.
fn robot<'a>(run: &'a Run, what: &str) -> PyResult<&'a Experiment> {
    run.robot().ok_or_else(|| not_the_robot(run, what))
}

fn robot_mut<'a>(run: &'a mut Run, what: &str) -> PyResult<&'a mut Experiment> {
    if run.robot().is_none() {
        return Err(not_the_robot(run, what));
    }
    Ok(run.robot_mut().expect("checked above"))
}

fn not_the_robot(run: &Run, what: &str) -> PyErr {
    config_error(format!(
        "{what}: only the robot's runs have it; this run is on the {} environment \
         (environment.kind)",
        run.runner().config().environment.kind.name()
    ))
}

/// The phase named `phase`, or a ConfigError naming it.
fn phase_named(phase: &str) -> PyResult<dlcs::Phase> {
    dlcs::Phase::ALL
        .into_iter()
        .find(|p| p.name() == phase)
        .ok_or_else(|| {
            config_error(format!(
                "phase '{phase}': expected A1, A2, A3, B1, B2, C or H"
            ))
        })
}

/// The slot named `lcs`, or a ConfigError naming the field.
fn slot_id(lcs: &str) -> PyResult<LcsId> {
    LcsId::from_name(lcs)
        .ok_or_else(|| config_error(format!("lcs '{lcs}': expected one of l1, l2, l3, c1, c2")))
}

/// The loss breakdown of one run (`dlcs::diagnose`): trained with `seed`, phase C replayed
/// under all 32 sets of oracles; JSON with the replays and the Shapley values. GIL released.
#[pyfunction]
pub fn loss_breakdown_json(py: Python<'_>, config_json: &str, seed: u64) -> PyResult<String> {
    let config = ExperimentConfig::from_json_str(config_json).map_err(controller_error)?;
    py.detach(|| dlcs::diagnose::loss_breakdown(&config, seed))
        .map(|b| b.to_json())
        .map_err(controller_error)
}

/// A preset's complete config as JSON (`"default"`, `"thesis"`).
#[pyfunction]
pub fn preset_config_json(name: &str) -> PyResult<String> {
    let preset = dlcs::Preset::from_name(name).ok_or_else(|| {
        let names: Vec<_> = dlcs::Preset::ALL.iter().map(|p| p.name()).collect();
        config_error(format!(
            "preset '{name}': expected one of {}",
            names.join(", ")
        ))
    })?;
    Ok(preset.config().to_json())
}

/// The newest rotated checkpoint (`ckpt-<n>.dlcs`) in `directory`, or None.
#[pyfunction]
pub fn latest_checkpoint(directory: std::path::PathBuf) -> PyResult<Option<std::path::PathBuf>> {
    dlcs::checkpoint::latest(&directory).map_err(controller_error)
}

/// Code -> label maps for the curve columns `phase` and `metric`.
#[pyfunction]
pub fn curve_labels<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
    let phases = PyDict::new(py);
    for code in 0..=u8::MAX {
        let label = phase_label(code);
        if label != "?" {
            phases.set_item(code, label)?;
        }
    }
    let metrics = PyDict::new(py);
    for code in 0..=u8::MAX {
        if let Some(name) = metric_label(code) {
            metrics.set_item(code, name)?;
        }
    }
    let d = PyDict::new(py);
    d.set_item("phase", phases)?;
    d.set_item("metric", metrics)?;
    Ok(d)
}
