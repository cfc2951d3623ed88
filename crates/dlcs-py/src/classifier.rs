//! `dlcs._core.ClassifierSystem`: the classifier system an `LcsConfig` describes — the
//! strength-based cycle or XCS (`algorithm = {"kind": "xcs", ...}`), one `lcs_core::Lcs` — on
//! any binary-message task.

use lcs_core::tasks::{self, Environment, Maze, MazeName, Multiplexer, Trials};
use lcs_core::{ClassifierSystem, Lcs, LcsConfig, Learner, Rules};
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::errors::{PyLcsError, config_error};

#[pyclass(module = "dlcs._core", name = "ClassifierSystem")]
pub struct PyClassifierSystem {
    inner: Lcs,
    /// Explore (true) or exploit cycles, as last set (`Learner` has no getter).
    explore: bool,
    /// Reused message buffer: `step` allocates nothing once warmed up.
    message: Vec<u64>,
}

impl PyClassifierSystem {
    /// Convert a Python message (int, bit string, or numpy bool/int array of 0/1) into words.
    fn load_message(&mut self, message: &Bound<'_, PyAny>) -> PyResult<()> {
        let len = self.inner.config().condition_len;
        let words = len.div_ceil(64);
        self.message.clear();
        self.message.resize(words, 0);
        if let Ok(s) = message.cast::<PyString>() {
            let s = s.to_str()?;
            if s.len() != len || !s.bytes().all(|b| b == b'0' || b == b'1') {
                return Err(config_error(format!(
                    "message '{s}': expected a string of {len} characters 0 or 1"
                )));
            }
            for (pos, b) in s.bytes().enumerate() {
                if b == b'1' {
                    let bit = len - 1 - pos;
                    self.message[bit / 64] |= 1 << (bit % 64);
                }
            }
            return Ok(());
        }
        if let Ok(arr) = message.extract::<PyReadonlyArray1<'_, bool>>() {
            let a = arr.as_array();
            if a.len() != len {
                return Err(config_error(format!(
                    "message array of length {}: expected length {len}",
                    a.len()
                )));
            }
            for (pos, &b) in a.iter().enumerate() {
                if b {
                    let bit = len - 1 - pos;
                    self.message[bit / 64] |= 1 << (bit % 64);
                }
            }
            return Ok(());
        }
        // An int of any size: Python ints convert to u128 at most here; longer messages go
        // through the bit-string or array forms.
        if len <= 128 {
            let v: u128 = message.extract().map_err(|_| {
                config_error(format!(
                    "message {message}: expected a non-negative int < 2**{len}, a bit string or a bool array"
                ))
            })?;
            if len < 128 && v >> len != 0 {
                return Err(config_error(format!(
                    "message {v}: expected a non-negative int < 2**{len}"
                )));
            }
            self.message[0] = v as u64;
            if words > 1 {
                self.message[1] = (v >> 64) as u64;
            }
            return Ok(());
        }
        Err(config_error(format!(
            "message {message}: for conditions of {len} bits pass a bit string or a bool array"
        )))
    }
}

#[pymethods]
impl PyClassifierSystem {
    /// `ClassifierSystem(config_json=None, *, seed=0, rules=None)`.
    #[new]
    #[pyo3(signature = (config_json = None, *, seed = 0, rules = None))]
    fn new(config_json: Option<&str>, seed: u64, rules: Option<Vec<String>>) -> PyResult<Self> {
        let config = match config_json {
            Some(text) => LcsConfig::from_json(text).map_err(PyLcsError::from)?,
            None => LcsConfig::default(),
        };
        let inner = match rules {
            Some(rules) => {
                let refs: Vec<&str> = rules.iter().map(String::as_str).collect();
                Lcs::from_rules(config, &refs, seed)
            }
            None => Lcs::new(config, seed),
        }
        .map_err(PyLcsError::from)?;
        let words = inner.config().condition_len.div_ceil(64);
        Ok(Self {
            inner,
            explore: true,
            message: vec![0; words],
        })
    }

    /// The learner's kind: `"strength"`, `"xcs"`, ... (lcs-core's learner list).
    #[getter]
    fn algorithm(&self) -> &'static str {
        self.inner.kind()
    }

    /// One performance-system step; returns the action as an int.
    fn step(&mut self, message: &Bound<'_, PyAny>) -> PyResult<u64> {
        self.load_message(message)?;
        Ok(self.inner.step(&self.message))
    }

    /// Reinforce this step's action with `reward` (then call `end_cycle`).
    fn reinforce(&mut self, reward: f64) -> PyResult<()> {
        if !reward.is_finite() {
            return Err(config_error(format!(
                "reward {reward}: expected a finite number"
            )));
        }
        self.inner.reinforce(reward);
        Ok(())
    }

    /// End of the cycle (strength: GA trigger, oldwinner := winner; XCS: updates and GA).
    fn end_cycle(&mut self) {
        self.inner.end_cycle();
    }

    /// The problem (episode) ended with the cycle just closed: multi-step credit stops.
    fn end_problem(&mut self) {
        self.inner.end_problem();
    }

    /// The problem was cut off (a step limit): XCS drops the credit waiting for a successor.
    fn truncate_problem(&mut self) {
        self.inner.truncate_problem();
    }

    /// Force one GA call now (strength-based cycle only; XCS runs its GA in the action sets).
    fn run_ga(&mut self) -> PyResult<()> {
        let kind = self.inner.kind();
        match self.inner.as_strength_mut() {
            Some(s) => {
                s.run_ga();
                Ok(())
            }
            None => Err(config_error(format!(
                "run_ga: expected a strength-based cycle, not {kind} (XCS runs its GA in [A] when θ_GA says)"
            ))),
        }
    }

    #[getter]
    fn learning(&self) -> bool {
        self.inner.learning()
    }

    #[setter]
    fn set_learning(&mut self, on: bool) {
        self.inner.set_learning(on);
    }

    /// Explore (True: XCS acts randomly with p_explr and learns) or exploit cycles (False:
    /// greedy, no learning); the strength-based cycle ignores it.
    #[getter]
    fn explore(&self) -> bool {
        self.explore
    }

    #[setter]
    fn set_explore(&mut self, explore: bool) {
        self.explore = explore;
        self.inner.set_explore(explore);
    }

    #[getter]
    fn condition_len(&self) -> usize {
        self.inner.config().condition_len
    }

    #[getter]
    fn action_len(&self) -> usize {
        self.inner.config().action_len
    }

    /// Σ strength (strength-based cycle only).
    #[getter]
    fn total_strength(&self) -> PyResult<f64> {
        match self.inner.as_strength() {
            Some(s) => Ok(s.total_strength()),
            None => Err(config_error(format!(
                "total_strength: expected a strength-based cycle, not {} (XCS classifiers have predictions, see rules())",
                self.inner.kind()
            ))),
        }
    }

    fn config_json(&self) -> String {
        self.inner.config().to_json()
    }

    /// The last step. Strength: winner, bid, effective bid, winner strength, match-set size,
    /// flags. XCS: match-set and action-set sizes (macro-classifiers) and the prediction array
    /// {action: PA(action)} over the actions [M] holds.
    fn last<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        match (self.inner.as_strength(), self.inner.as_xcs()) {
            (Some(s), _) => {
                let r = s.last();
                d.set_item("winner", r.winner)?;
                d.set_item("bid", r.bid)?;
                d.set_item("effective_bid", r.effective_bid)?;
                d.set_item("winner_strength", r.winner_strength)?;
                d.set_item("match_set_size", r.match_set_size)?;
                d.set_item("covered", r.covered)?;
                d.set_item("fallback", r.fallback)?;
            }
            (None, Some(x)) => {
                d.set_item("match_set_size", x.match_set().len())?;
                d.set_item("action_set_size", x.action_set().len())?;
                let pa = PyDict::new(py);
                for a in 0..1u64 << x.config().action_len {
                    if let Some(v) = x.prediction(a) {
                        pa.set_item(a, v)?;
                    }
                }
                d.set_item("prediction_array", pa)?;
            }
            _ => {}
        }
        Ok(d)
    }

    /// Event counters: cycles, GA calls, covering events, fallbacks; XCS also t (explore
    /// cycles), micro- and macro-classifiers, GA children, subsumptions, deletions.
    fn counters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let c = self.inner.counters();
        let d = PyDict::new(py);
        d.set_item("cycles", c.cycles)?;
        d.set_item("learning_cycles", c.learning_cycles)?;
        d.set_item("ga_calls", c.ga_calls)?;
        d.set_item("cover_events", c.cover_events)?;
        d.set_item("covered_classifiers", c.covered_classifiers)?;
        d.set_item("fallback_events", c.fallback_events)?;
        if let Lcs::Xcs(x) = &self.inner {
            let s = x.stats();
            d.set_item("time", x.time())?;
            d.set_item("macro_classifiers", x.population().len())?;
            d.set_item("micro_classifiers", x.population().numerosity_sum())?;
            d.set_item("children_inserted", s.children_inserted)?;
            d.set_item("children_merged", s.children_merged)?;
            d.set_item("ga_subsumed", s.ga_subsumed)?;
            d.set_item("action_set_subsumed", s.action_set_subsumed)?;
            d.set_item("deletions", s.deletions)?;
        }
        Ok(d)
    }

    /// The rule set as columns. Strength: condition, action, strength, bid, ... (one row per
    /// classifier). XCS: condition, action, prediction, error, fitness, accuracy, numerosity,
    /// experience, action_set_size, time_stamp, specificity (one row per macro-classifier).
    fn rules<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        match self.inner.as_strength() {
            Some(s) => crate::results::rules_dict(py, s.store()),
            None => match self.inner.rules() {
                Rules::Xcs(rows) => crate::results::xcs_rules_dict(py, &rows),
                // A learner with no rows of a kind listed here: none.
                _ => crate::results::rules_dict(
                    py,
                    &lcs_core::ClassifierStore::new(
                        self.inner.config().condition_len,
                        self.inner.config().action_len,
                        0,
                    ),
                ),
            },
        }
    }

    /// Run a whole single-step task in Rust with the GIL released: each iteration steps on
    /// `messages[i]`, pays `reward` if the action equals `rewarded_action[i]` else `punishment`,
    /// and ends the cycle (XCS: and the problem). Returns the per-iteration correctness.
    #[pyo3(signature = (messages, rewarded_action, reward = 1.0, punishment = 0.0))]
    fn run_single_step<'py>(
        &mut self,
        py: Python<'py>,
        messages: PyReadonlyArray1<'py, u64>,
        rewarded_action: PyReadonlyArray1<'py, u64>,
        reward: f64,
        punishment: f64,
    ) -> PyResult<Bound<'py, PyArray1<bool>>> {
        if self.inner.config().condition_len > 64 {
            return Err(config_error(
                "run_single_step: expected conditions of at most 64 bits (one word per message)",
            ));
        }
        let m = messages.as_slice()?.to_vec();
        let a = rewarded_action.as_slice()?.to_vec();
        if m.len() != a.len() {
            return Err(config_error(format!(
                "rewarded_action has {} entries: expected one per message ({})",
                a.len(),
                m.len()
            )));
        }
        for (name, v) in [("reward", reward), ("punishment", punishment)] {
            if !v.is_finite() {
                return Err(config_error(format!(
                    "{name} = {v}: expected a finite number"
                )));
            }
        }
        let c = self.inner.config();
        let (bits, abits) = (c.condition_len, c.action_len);
        // A message wider than the condition would match on bits no condition has.
        let too_wide = |v: u64, b: usize| b < 64 && v >> b != 0;
        if let Some(i) = m.iter().position(|&v| too_wide(v, bits)) {
            return Err(config_error(format!(
                "messages[{i}] = {}: wider than the {bits}-bit condition (expected < 2^{bits})",
                m[i]
            )));
        }
        if let Some(i) = a.iter().position(|&v| too_wide(v, abits)) {
            return Err(config_error(format!(
                "rewarded_action[{i}] = {}: wider than the {abits}-bit action (expected < 2^{abits})",
                a[i]
            )));
        }
        let inner = &mut self.inner;
        let correct = py.detach(|| inner.run_single_step(&m, &a, reward, punishment));
        Ok(correct.into_pyarray(py))
    }

    /// Explore / exploit trials on a built-in task, in Rust with the GIL released:
    /// `explore_trials` explore trials, each followed by an exploit trial (lcs_core::tasks).
    /// `task`: "multiplexer6" | "multiplexer11" | "multiplexer20" | "multiplexer37" (or 3) or a
    /// maze: "woods1" | "woods2" | "maze4" | "maze5" | "maze6" | "woods14"; the task's messages
    /// must have `condition_len` bits and its actions `action_len` (mazes: 16, Woods2 24; 3).
    /// `reward`: what a correct output / food pays. Returns per exploit trial: steps,
    /// correct_steps, finished (before the step limit); mazes add "optimum" (mean shortest
    /// path over the start cells). The learner keeps what it learnt.
    #[pyo3(signature = (task, explore_trials, *, step_limit = 50, seed = 0, reward = 1.0, freeze_exploit = false))]
    #[allow(clippy::too_many_arguments)]
    fn run_trials<'py>(
        &mut self,
        py: Python<'py>,
        task: &str,
        explore_trials: u64,
        step_limit: u32,
        seed: u64,
        reward: f64,
        freeze_exploit: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        if !reward.is_finite() {
            return Err(config_error(format!(
                "reward = {reward}: expected a finite number"
            )));
        }
        let max_steps = dlcs::limits::MAX_STEP_LIMIT;
        if step_limit == 0 || u64::from(step_limit) > max_steps {
            return Err(config_error(format!(
                "step_limit = {step_limit}: expected 1..={max_steps} steps (docs/DECISIONS.md F3)"
            )));
        }
        let mut env: Box<dyn Environment + Send> = if let Some(bits) =
            task.strip_prefix("multiplexer")
        {
            let bits: usize = bits.parse().map_err(|_| {
                config_error(format!(
                    "task '{task}': expected multiplexer3, multiplexer6, multiplexer11, multiplexer20 or multiplexer37"
                ))
            })?;
            let mut m = Multiplexer::with_bits(bits, seed).map_err(PyLcsError::from)?;
            m.reward = reward;
            Box::new(m)
        } else if let Some(name) = MazeName::parse(task) {
            let mut m = Maze::named(name, seed);
            m.reward = reward;
            Box::new(m)
        } else {
            let mazes: Vec<&str> = MazeName::ALL.iter().map(|m| m.as_str()).collect();
            return Err(config_error(format!(
                "task '{task}': expected multiplexer<bits> or a maze ({})",
                mazes.join(", ")
            )));
        };
        let c = self.inner.config();
        if env.message_len() != c.condition_len || env.action_len() != c.action_len {
            return Err(config_error(format!(
                "task '{task}' has {}-bit messages and {}-bit actions: the config has condition_len = {} and action_len = {}",
                env.message_len(),
                env.action_len(),
                c.condition_len,
                c.action_len
            )));
        }
        let optimum = MazeName::parse(task).map(|name| Maze::named(name, 0).optimum());
        // The per-trial columns are bounded before they are allocated, and the trials run in
        // chunks of at most CHUNK_STEPS steps with the signals checked between them, so Ctrl-C
        // stops a long call within a chunk (docs/DECISIONS.md F3, D-P4). Chunks give the
        // trials of one call: the loop keeps no state between trials but the learner's and the
        // environment's.
        let max = dlcs::limits::MAX_REPORTED_TRIALS;
        if explore_trials > max {
            return Err(config_error(format!(
                "explore_trials = {explore_trials}: expected at most {max} (the per-trial columns are kept in memory; docs/DECISIONS.md F3)"
            )));
        }
        const CHUNK_STEPS: u64 = 20_000;
        let chunk = (CHUNK_STEPS / (2 * u64::from(step_limit))).max(1);
        let n = explore_trials as usize;
        let (mut steps, mut correct_steps, mut finished) = (
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
        );
        let mut done = 0;
        let outcome = loop {
            if done >= explore_trials {
                break Ok(());
            }
            let trials = Trials {
                explore_trials: chunk.min(explore_trials - done),
                step_limit,
                freeze_exploit,
            };
            let inner = &mut self.inner;
            let part = py.detach(|| tasks::run_trials(inner, env.as_mut(), &trials));
            done += trials.explore_trials;
            steps.extend_from_slice(&part.steps);
            correct_steps.extend_from_slice(&part.correct_steps);
            finished.extend_from_slice(&part.finished);
            if let Err(e) = py.check_signals() {
                break Err(e);
            }
        };
        self.inner.set_explore(self.explore);
        outcome?;
        let d = PyDict::new(py);
        d.set_item("steps", steps.into_pyarray(py))?;
        d.set_item("correct_steps", correct_steps.into_pyarray(py))?;
        d.set_item("finished", finished.into_pyarray(py))?;
        if let Some(o) = optimum {
            d.set_item("optimum", o)?;
        }
        Ok(d)
    }

    fn __repr__(&self) -> String {
        let c = self.inner.config();
        format!(
            "ClassifierSystem(algorithm={}, condition_len={}, action_len={}, population={}, learning={})",
            self.algorithm(),
            c.condition_len,
            c.action_len,
            self.inner.len(),
            self.inner.learning()
        )
    }

    fn __getstate__(&self) -> Vec<u8> {
        self.inner.to_bytes()
    }

    fn __setstate__(&mut self, state: Vec<u8>) -> PyResult<()> {
        // `Lcs::to_bytes` starts with a tag byte 0 or 1; a pickle of the strength-based system
        // from before XCS starts with its config's length as a postcard varint (> 127 bytes,
        // so the first byte is >= 0x80).
        self.inner = match state.first() {
            Some(0 | 1) | None => Lcs::from_bytes(&state),
            Some(_) => ClassifierSystem::from_bytes(&state).map(Lcs::Strength),
        }
        .map_err(PyLcsError::from)?;
        self.explore = true;
        self.inner.set_explore(true);
        self.message = vec![0; self.inner.config().condition_len.div_ceil(64)];
        Ok(())
    }

    fn __getnewargs__(&self) -> (Option<String>,) {
        (Some(self.inner.config().to_json()),)
    }
}

/// Two u64 arrays: messages and their correct actions.
type MessagesAndActions<'py> = (Bound<'py, PyArray1<u64>>, Bound<'py, PyArray1<u64>>);

/// `multiplexer(address_bits, n, seed)`: messages and correct actions of the Boolean multiplexer.
#[pyfunction]
#[pyo3(signature = (address_bits, n, seed = 0))]
pub fn multiplexer<'py>(
    py: Python<'py>,
    address_bits: u32,
    n: usize,
    seed: u64,
) -> PyResult<MessagesAndActions<'py>> {
    if address_bits == 0 || address_bits > 5 {
        return Err(config_error(format!(
            "address_bits {address_bits}: expected 1..=5 (messages of at most 64 bits)"
        )));
    }
    // Two u64 columns of n rows: bounded before they are allocated (docs/DECISIONS.md F3).
    let max = dlcs::limits::MAX_REPORTED_TRIALS;
    if n as u64 > max {
        return Err(config_error(format!(
            "n = {n}: expected at most {max} messages (two 8-byte columns each; docs/DECISIONS.md F3)"
        )));
    }
    let (m, a) = lcs_core::tasks::multiplexer(address_bits, n, seed);
    Ok((m.into_pyarray(py), a.into_pyarray(py)))
}
