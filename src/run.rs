//! The runner seam: what every run offers — the robot's [`Experiment`] and a benchmark
//! environment's [`TrialRun`] alike — so that the checkpoints, the Python `Experiment` class
//! and `dlcs run` drive either one, chosen by `environment.kind` in the config.

use std::path::Path;

use crate::config::ExperimentConfig;
use crate::error::Error;
use crate::experiment::Experiment;
use crate::metrics::Curves;
use crate::trials::TrialRun;

/// A run advanced in chunks by the caller; the loop of each chunk is the run's own, in Rust.
pub trait Runner {
    fn config(&self) -> &ExperimentConfig;
    fn seed(&self) -> u64;
    /// Run up to `iterations` more iterations; returns how many ran (fewer only at the end).
    fn run(&mut self, iterations: u64) -> u64;
    fn finished(&self) -> bool;
    /// Iterations run so far.
    fn iterations(&self) -> u64;
    /// Iterations of the whole run.
    fn total_iterations(&self) -> u64;
    /// The name of the running phase (`None` once finished).
    fn phase_name(&self) -> Option<&'static str>;
    /// Iterations completed in the running phase.
    fn phase_t(&self) -> u64;
    /// The strided curves (phase code, t, metric code, cumulative, window, counts).
    fn curves(&self) -> &Curves;
    /// The summary as JSON text: `{"phases": [{"phase", "iterations", "complete", "metrics",
    /// "events"}], "p_basic", "p_coord"}`.
    fn summary_json(&self) -> String;
}

impl Runner for Experiment {
    fn config(&self) -> &ExperimentConfig {
        Experiment::config(self)
    }
    fn seed(&self) -> u64 {
        Experiment::seed(self)
    }
    fn run(&mut self, iterations: u64) -> u64 {
        Experiment::run(self, iterations)
    }
    fn finished(&self) -> bool {
        Experiment::finished(self)
    }
    fn iterations(&self) -> u64 {
        Experiment::iterations(self)
    }
    fn total_iterations(&self) -> u64 {
        Experiment::total_iterations(self)
    }
    fn phase_name(&self) -> Option<&'static str> {
        self.phase().map(|p| p.name())
    }
    fn phase_t(&self) -> u64 {
        Experiment::phase_t(self)
    }
    fn curves(&self) -> &Curves {
        Experiment::curves(self)
    }
    fn summary_json(&self) -> String {
        // The summary's own field order (a `serde_json::Value` would sort the keys).
        self.summary().to_json()
    }
}

impl Runner for TrialRun {
    fn config(&self) -> &ExperimentConfig {
        TrialRun::config(self)
    }
    fn seed(&self) -> u64 {
        TrialRun::seed(self)
    }
    fn run(&mut self, iterations: u64) -> u64 {
        TrialRun::run(self, iterations)
    }
    fn finished(&self) -> bool {
        TrialRun::finished(self)
    }
    fn iterations(&self) -> u64 {
        TrialRun::iterations(self)
    }
    fn total_iterations(&self) -> u64 {
        TrialRun::total_iterations(self)
    }
    fn phase_name(&self) -> Option<&'static str> {
        (!self.finished()).then_some("T")
    }
    fn phase_t(&self) -> u64 {
        TrialRun::iterations(self)
    }
    fn curves(&self) -> &Curves {
        TrialRun::curves(self)
    }
    fn summary_json(&self) -> String {
        TrialRun::summary_json(self).to_string()
    }
}

/// A run of whichever environment the config names.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub enum Run {
    Robot(Experiment),
    Trials(TrialRun),
}

impl Run {
    /// Validate `config` and start the run its `environment.kind` names.
    pub fn new(config: ExperimentConfig, seed: u64) -> Result<Run, Error> {
        if config.environment.is_robot() {
            Experiment::new(config, seed).map(Run::Robot)
        } else {
            TrialRun::new(config, seed).map(Run::Trials)
        }
    }

    pub fn runner(&self) -> &dyn Runner {
        match self {
            Run::Robot(e) => e,
            Run::Trials(t) => t,
        }
    }

    pub fn runner_mut(&mut self) -> &mut dyn Runner {
        match self {
            Run::Robot(e) => e,
            Run::Trials(t) => t,
        }
    }

    /// The robot's experiment, if this is one.
    pub fn robot(&self) -> Option<&Experiment> {
        match self {
            Run::Robot(e) => Some(e),
            Run::Trials(_) => None,
        }
    }

    pub fn robot_mut(&mut self) -> Option<&mut Experiment> {
        match self {
            Run::Robot(e) => Some(e),
            Run::Trials(_) => None,
        }
    }

    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), Error> {
        crate::checkpoint::save_run(self, path.as_ref())
    }

    pub fn load(path: impl AsRef<Path>) -> Result<Run, Error> {
        crate::checkpoint::load_run(path.as_ref())
    }
}
