//! Runs on lcs-core's benchmark environments (the grid mazes, the multiplexer) through the
//! same runner seam as the robot ([`crate::run::Runner`]): one config type, `run(n)` in
//! chunks, curves and a summary in the robot's table shapes, checkpoints, the Python
//! `Experiment` class and `dlcs run`.
//!
//! One iteration of such a run is the field's unit of a benchmark run (Wilson 1995): an explore
//! trial (the learner explores and learns) followed by an exploit trial (greedy, measured;
//! [`lcs_core::tasks::explore_exploit_pair`]). The run has one phase, `T`, of
//! `environment.trials` iterations. Its measures, per exploit trial:
//!
//! - `steps`: steps taken (cut at `environment.step_limit`); the cumulative value is the mean
//!   over the run so far, the window value the mean over the last `recording.window` trials
//!   (the mazes' "steps to food");
//! - `finished`: the fraction of exploit trials that ended before the step limit (food found);
//! - `correct`: the fraction of exploit steps whose action the environment called correct
//!   (the multiplexer's exploit accuracy; in a maze, a move on a shortest path to food).
//!
//! Any [`lcs_core::tasks::Environment`] plugs in here: add it to [`Benchmark`] and a name to
//! [`EnvironmentKind`].

use lcs_core::rng::{Rng, derive_seed, seeded};
use lcs_core::tasks::benchmarks::{self, table_maze, xcs_maze};
use lcs_core::tasks::{
    Environment, ExploitTrial, Maze, MazeName, Multiplexer, Outcome, Trials, explore_exploit_pair,
};
use lcs_core::{Counters, Lcs, LcsConfig, Learner, TableConfig, TableLearner};
use rand::RngExt;
use serde::{Deserialize, Serialize};

use crate::config::ExperimentConfig;
use crate::controller::WORLD_STREAM;
use crate::error::Error;
use crate::metrics::{Counts, Curves};
use crate::slots::{LearnerKind, RANDOM_STREAM, TABLE_STREAM};

/// Curve / summary phase code of a benchmark run's one phase (label `T`).
pub const TRIALS_PHASE: u8 = 9;

/// Which environment a run drives.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum EnvironmentKind {
    /// The five-LCS controller in the 2-D world (every other section of the config).
    #[default]
    Robot,
    /// A grid maze of the animat literature (`environment.maze`).
    Maze,
    /// The Boolean multiplexer (`environment.address_bits`).
    Multiplexer,
}

impl EnvironmentKind {
    pub const fn name(self) -> &'static str {
        match self {
            EnvironmentKind::Robot => "robot",
            EnvironmentKind::Maze => "maze",
            EnvironmentKind::Multiplexer => "multiplexer",
        }
    }
}

/// `environment` in the experiment config. With `kind = "robot"` (the default) the rest of
/// this section is unused; otherwise the robot's sections are.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct EnvironmentConfig {
    pub kind: EnvironmentKind,
    /// The maze (`kind = "maze"`): woods1, woods2, maze4, maze5, maze6, woods14.
    pub maze: MazeName,
    /// Address bits of the multiplexer (`kind = "multiplexer"`): 2 = the 6-multiplexer, 3 =
    /// 11 bits, 4 = 20, 5 = 37.
    pub address_bits: u32,
    /// Iterations of the run: explore trials, each followed by an exploit trial.
    pub trials: u64,
    /// Steps after which a trial is cut (the mazes; the multiplexer's trials are one step).
    pub step_limit: u32,
    /// What learns: `lcs` (the classifier system below), `table` or `random`.
    pub learner: LearnerKind,
    /// The classifier system (`learner = "lcs"`); its message and action widths are the
    /// environment's, and `population = 0` (the default) stands for the environment's standard
    /// N (Woods1/2 800, Maze4-6 1,600, Woods14 2,000; the 6/11/20/37-multiplexer 400 / 800 /
    /// 2,000 / 5,000), both set when the config is read. Default: XCS as the field runs the
    /// mazes (P# 0.33, γ 0.71, no action-set subsumption; DECISIONS X4, T4).
    pub lcs: LcsConfig,
    /// The table learner (`learner = "table"`); default one-step Q-learning, γ 0.71, random
    /// actions on explore trials, greedy on exploit trials.
    pub table: TableConfig,
}

impl Default for EnvironmentConfig {
    fn default() -> Self {
        EnvironmentConfig {
            kind: EnvironmentKind::Robot,
            maze: MazeName::Woods1,
            address_bits: 2,
            trials: lcs_core::tasks::benchmarks::MAZE_EXPLORE_TRIALS,
            step_limit: lcs_core::tasks::benchmarks::MAZE_STEP_LIMIT,
            learner: LearnerKind::Lcs,
            lcs: LcsConfig {
                population: 0,
                ..xcs_maze(MazeName::Woods1)
            },
            table: table_maze(),
        }
    }
}

impl EnvironmentConfig {
    pub fn is_robot(&self) -> bool {
        self.kind == EnvironmentKind::Robot
    }

    /// The environment of a run seeded `seed` (`derive_seed(seed, WORLD_STREAM)`, the stream
    /// the robot's world uses).
    pub fn build(&self, seed: u64) -> Result<Benchmark, Error> {
        let seed = derive_seed(seed, WORLD_STREAM);
        match self.kind {
            EnvironmentKind::Robot => Err(Error::config(
                "environment.kind",
                "robot: the robot runs as an Experiment, not as trials",
            )),
            EnvironmentKind::Maze => Ok(Benchmark::Maze(Maze::named(self.maze, seed))),
            EnvironmentKind::Multiplexer => Multiplexer::new(self.address_bits, seed)
                .map(Benchmark::Multiplexer)
                .map_err(|e| Error::config("environment.address_bits", e.to_string())),
        }
    }

    /// The classifier system as it runs: `lcs` with the environment's widths, and the
    /// environment's standard N for a population of 0.
    pub fn learner_config(&self) -> Result<LcsConfig, Error> {
        let (condition_len, action_len) = self.build(0)?.shape();
        let population = match self.lcs.population {
            0 => self.standard_population(),
            n => n,
        };
        Ok(LcsConfig {
            condition_len,
            action_len,
            population,
            ..self.lcs.clone()
        })
    }

    /// Widths given in `lcs` must be the environment's: a width that is neither its nor the
    /// default's (what a config of another kind carries; both are refitted by [`Self::fit`]) is
    /// an error instead of being replaced unseen (docs/DECISIONS.md F4).
    pub fn check_widths(&self) -> Result<(), Error> {
        if self.is_robot() {
            return Ok(());
        }
        let Ok(env) = self.build(0) else {
            return Ok(()); // `validate` names the environment's own error
        };
        let default = EnvironmentConfig::default().lcs;
        let (len, alen) = env.shape();
        for (field, given, want, carried, what) in [
            (
                "environment.lcs.condition_len",
                self.lcs.condition_len,
                len,
                default.condition_len,
                "message",
            ),
            (
                "environment.lcs.action_len",
                self.lcs.action_len,
                alen,
                default.action_len,
                "action",
            ),
        ] {
            if given != want && given != carried {
                return Err(Error::config(
                    field,
                    format!(
                        "{given}: expected {want} (the width of the environment's {what}s; a \
                         config file may leave it out)"
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Set the classifier system to [`Self::learner_config`] (a robot config is left as is).
    pub fn fit(&mut self) {
        if let Ok(lcs) = self.learner_config() {
            self.lcs = lcs;
        }
    }

    /// N of the field's benchmark setting of this environment (`lcs_core::tasks::benchmarks`).
    pub fn standard_population(&self) -> usize {
        match self.kind {
            EnvironmentKind::Maze => benchmarks::maze_population(self.maze),
            EnvironmentKind::Multiplexer => {
                let bits = self.address_bits as usize + (1usize << self.address_bits.min(5));
                benchmarks::multiplexer_setting(bits).0
            }
            EnvironmentKind::Robot => 0,
        }
    }

    pub fn validate(&self) -> Result<(), Error> {
        use crate::limits::{MAX_ITERATIONS, bounded_count};
        // Bounded on every kind (a robot run ignores it, but a huge count is a mistake anyway).
        bounded_count(
            "environment.trials",
            self.trials,
            1,
            MAX_ITERATIONS,
            " explore / exploit trial pairs",
        )?;
        if self.is_robot() {
            return Ok(());
        }
        // The widths and N as they will run (a config built in Rust may not be fitted yet).
        let lcs = self.learner_config()?;
        if self.trials == 0 {
            return Err(Error::config(
                "environment.trials",
                "0: expected at least 1 explore trial",
            ));
        }
        if self.step_limit == 0 {
            return Err(Error::config(
                "environment.step_limit",
                "0: expected at least 1 step",
            ));
        }
        use crate::limits::MAX_STEP_LIMIT;
        bounded_count(
            "environment.step_limit",
            u64::from(self.step_limit),
            1,
            MAX_STEP_LIMIT,
            " steps",
        )?;
        match self.learner {
            LearnerKind::Lcs => {
                lcs.validate().map_err(|e| match e {
                    lcs_core::Error::Config { field, message } => {
                        Error::config(format!("environment.lcs.{field}"), message)
                    }
                    other => Error::config("environment.lcs", other.to_string()),
                })?;
            }
            LearnerKind::Table => self
                .table
                .validate()
                .map_err(|e| Error::config("environment.table", e.to_string()))?,
            LearnerKind::Random => {}
            LearnerKind::Oracle => {
                return Err(Error::config(
                    "environment.learner",
                    "oracle: expected lcs, table or random (the oracle is the robot's)",
                ));
            }
        }
        Ok(())
    }
}

/// The benchmark environments a run can drive (serialisable, so a run checkpoints).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub enum Benchmark {
    Maze(Maze),
    Multiplexer(Multiplexer),
}

impl Benchmark {
    fn env(&self) -> &dyn Environment {
        match self {
            Benchmark::Maze(m) => m,
            Benchmark::Multiplexer(m) => m,
        }
    }

    fn env_mut(&mut self) -> &mut dyn Environment {
        match self {
            Benchmark::Maze(m) => m,
            Benchmark::Multiplexer(m) => m,
        }
    }

    fn shape(&self) -> (usize, usize) {
        (self.message_len(), self.action_len())
    }
}

impl Environment for Benchmark {
    fn message_len(&self) -> usize {
        self.env().message_len()
    }
    fn action_len(&self) -> usize {
        self.env().action_len()
    }
    fn max_reward(&self) -> f64 {
        self.env().max_reward()
    }
    fn reset(&mut self) {
        self.env_mut().reset()
    }
    fn message(&self) -> &[u64] {
        self.env().message()
    }
    fn execute(&mut self, action: u64) -> Outcome {
        self.env_mut().execute(action)
    }
}

/// Uniformly random actions, learning nothing (the reference below every learner).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RandomLearner {
    rng: Rng,
    actions: u64,
}

impl Learner for RandomLearner {
    fn step(&mut self, _message: &[u64]) -> u64 {
        self.rng.random_range(0..self.actions)
    }
    fn reinforce(&mut self, _reward: f64) {}
    fn end_cycle(&mut self) {}
    fn set_learning(&mut self, _on: bool) {}
    fn learning(&self) -> bool {
        false
    }
    fn counters(&self) -> Counters {
        Counters::default()
    }
}

/// What learns in a benchmark run.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, Serialize, Deserialize)]
pub enum TrialLearner {
    Lcs(Lcs),
    Table(TableLearner),
    Random(RandomLearner),
}

impl TrialLearner {
    fn as_learner(&mut self) -> &mut dyn Learner {
        match self {
            TrialLearner::Lcs(l) => l,
            TrialLearner::Table(t) => t,
            TrialLearner::Random(r) => r,
        }
    }

    pub fn counters(&self) -> Counters {
        match self {
            TrialLearner::Lcs(l) => l.counters(),
            TrialLearner::Table(t) => t.counters(),
            TrialLearner::Random(r) => r.counters(),
        }
    }

    pub fn name(&self) -> &'static str {
        match self {
            TrialLearner::Lcs(_) => "lcs",
            TrialLearner::Table(_) => "table",
            TrialLearner::Random(_) => "random",
        }
    }
}

/// A benchmark run's measures (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TrialMetric {
    Steps,
    Finished,
    Correct,
}

impl TrialMetric {
    pub const ALL: [TrialMetric; 3] = [
        TrialMetric::Steps,
        TrialMetric::Finished,
        TrialMetric::Correct,
    ];

    /// Curve column `metric` code; after the robot's metrics' codes (0..N_METRICS).
    pub const fn code(self) -> u8 {
        16 + self as u8
    }

    pub const fn name(self) -> &'static str {
        match self {
            TrialMetric::Steps => "steps",
            TrialMetric::Finished => "finished",
            TrialMetric::Correct => "correct",
        }
    }

    pub fn from_code(code: u8) -> Option<TrialMetric> {
        Self::ALL.into_iter().find(|m| m.code() == code)
    }

    /// (numerator, denominator) this trial adds.
    fn sample(self, e: &ExploitTrial) -> (u32, u32) {
        match self {
            TrialMetric::Steps => (e.steps, 1),
            TrialMetric::Finished => (u32::from(e.finished), 1),
            TrialMetric::Correct => (e.correct_steps, e.steps),
        }
    }
}

/// Cumulative and moving-window sums of the three measures; the window is a ring of the last
/// `window` exploit trials (O(1) per trial).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct TrialTracker {
    counts: [Counts; 3],
    ring: Vec<ExploitRecord>,
    pos: usize,
}

/// One exploit trial as the ring keeps it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
struct ExploitRecord {
    steps: u32,
    correct_steps: u32,
    finished: bool,
}

impl From<ExploitRecord> for ExploitTrial {
    fn from(r: ExploitRecord) -> Self {
        ExploitTrial {
            steps: r.steps,
            correct_steps: r.correct_steps,
            finished: r.finished,
        }
    }
}

impl TrialTracker {
    fn new(window: usize) -> Self {
        TrialTracker {
            counts: [Counts::default(); 3],
            // The ring's slots start as empty trials (0 / 0 for every measure).
            ring: vec![ExploitRecord::default(); window.max(1)],
            pos: 0,
        }
    }

    fn record(&mut self, e: &ExploitTrial, trials_so_far: u64) {
        let full = trials_so_far > self.ring.len() as u64;
        let old: ExploitTrial = self.ring[self.pos].into();
        for (c, m) in self.counts.iter_mut().zip(TrialMetric::ALL) {
            let (n, d) = m.sample(e);
            c.cum_correct += u64::from(n);
            c.cum_total += u64::from(d);
            let (on, od) = if full { m.sample(&old) } else { (0, 0) };
            c.win_correct = c.win_correct + n - on;
            c.win_total = c.win_total + d - od;
        }
        self.ring[self.pos] = ExploitRecord {
            steps: e.steps,
            correct_steps: e.correct_steps,
            finished: e.finished,
        };
        self.pos = (self.pos + 1) % self.ring.len();
    }

    fn counts(&self, m: TrialMetric) -> &Counts {
        &self.counts[m as usize]
    }
}

/// One run of a learner on a benchmark environment: `new`, `run(n)`, then curves and summary.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct TrialRun {
    #[serde(with = "lcs_core::config::as_json")]
    config: ExperimentConfig,
    seed: u64,
    env: Benchmark,
    learner: TrialLearner,
    trials: Trials,
    done: u64,
    tracker: TrialTracker,
    curves: Curves,
}

impl TrialRun {
    /// Validate the config and build the environment and the learner (seeds: the learner
    /// `derive_seed(seed, 0)`, as the robot's L1; the table `TABLE_STREAM`, random
    /// `RANDOM_STREAM`; the environment `WORLD_STREAM`).
    pub fn new(mut config: ExperimentConfig, seed: u64) -> Result<TrialRun, Error> {
        config.environment.fit();
        config.validate()?;
        let ec = &config.environment;
        let env = ec.build(seed)?;
        let (len, alen) = env.shape();
        let learner = match ec.learner {
            LearnerKind::Lcs => TrialLearner::Lcs(
                Lcs::new(ec.lcs.clone(), derive_seed(seed, 0))
                    .map_err(|e| Error::config("environment.lcs", e.to_string()))?,
            ),
            LearnerKind::Table => TrialLearner::Table(
                TableLearner::new(ec.table, len, alen, derive_seed(seed, TABLE_STREAM))
                    .map_err(|e| Error::config("environment.table", e.to_string()))?,
            ),
            LearnerKind::Random => TrialLearner::Random(RandomLearner {
                rng: seeded(derive_seed(seed, RANDOM_STREAM)),
                actions: 1 << alen,
            }),
            LearnerKind::Oracle => unreachable!("refused by validate"),
        };
        // The strength-based system has no greedy mode of its own: its exploit trials are
        // frozen (bid noise off, no learning), as lcs-core's benchmarks run it.
        let freeze_exploit = matches!(&learner, TrialLearner::Lcs(Lcs::Strength(_)));
        Ok(TrialRun {
            trials: Trials {
                explore_trials: ec.trials,
                step_limit: ec.step_limit,
                freeze_exploit,
            },
            tracker: TrialTracker::new(config.recording.window),
            env,
            learner,
            done: 0,
            curves: Curves::default(),
            seed,
            config,
        })
    }

    pub fn config(&self) -> &ExperimentConfig {
        &self.config
    }

    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Run up to `iterations` more explore / exploit pairs; returns how many ran.
    pub fn run(&mut self, iterations: u64) -> u64 {
        let n = iterations.min(self.trials.explore_trials - self.done);
        let stride = self
            .config
            .recording
            .effective_stride(self.trials.explore_trials);
        for _ in 0..n {
            let e = explore_exploit_pair(self.learner.as_learner(), &mut self.env, &self.trials);
            self.done += 1;
            self.tracker.record(&e, self.done);
            if self.done.is_multiple_of(stride) || self.done == self.trials.explore_trials {
                for m in TrialMetric::ALL {
                    let c = *self.tracker.counts(m);
                    self.curves.push_code(TRIALS_PHASE, self.done, m.code(), &c);
                }
            }
        }
        n
    }

    pub fn finished(&self) -> bool {
        self.done >= self.trials.explore_trials
    }

    pub fn iterations(&self) -> u64 {
        self.done
    }

    pub fn total_iterations(&self) -> u64 {
        self.trials.explore_trials
    }

    pub fn curves(&self) -> &Curves {
        &self.curves
    }

    pub fn learner(&self) -> &TrialLearner {
        &self.learner
    }

    pub fn environment(&self) -> &Benchmark {
        &self.env
    }

    /// The measures' counts so far.
    pub fn counts(&self, metric: TrialMetric) -> Counts {
        *self.tracker.counts(metric)
    }

    /// The summary in the robot's JSON shape (`phases[0]` is phase `T`), so that tables and
    /// the Python `summary()` read both.
    pub fn summary_json(&self) -> serde_json::Value {
        let metrics: Vec<_> = TrialMetric::ALL
            .into_iter()
            .filter(|&m| self.tracker.counts(m).cum_total > 0)
            .map(|m| {
                let c = self.tracker.counts(m);
                serde_json::json!({
                    "metric": m.name(),
                    "cumulative": c.cumulative(),
                    "window": c.window(),
                    "correct": c.cum_correct,
                    "total": c.cum_total,
                })
            })
            .collect();
        let counters = self.learner.counters();
        // The learner's own counts (the robot's world events do not exist here).
        let events = serde_json::json!({
            "cycles": counters.cycles,
            "ga_calls": counters.ga_calls,
            "cover_events": counters.cover_events,
            "fallbacks": counters.fallback_events,
        });
        let phases = if self.done == 0 {
            vec![]
        } else {
            vec![serde_json::json!({
                "phase": "T",
                "iterations": self.done,
                "complete": self.finished(),
                "metrics": metrics,
                "events": events,
            })]
        };
        serde_json::json!({ "phases": phases, "p_basic": null, "p_coord": null })
    }
}
