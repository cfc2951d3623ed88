#![forbid(unsafe_code)]
//! dlcs: the Enhanced Distributed Learning Classifier System robot controller (DESIGN B0-B7,
//! B19-B21): five strength-based LCSs (`lcs-core`) in a three-level hierarchy that learn to
//! chase, approach, avoid and escape in the continuous 2-D world of `sim2d`.
//!
//! ```
//! use dlcs::{Experiment, ExperimentConfig, Phase, metrics::Metric};
//! let config = ExperimentConfig::from_json_str(r#"{"schedule": {"phase_length": 200}}"#).unwrap();
//! let mut exp = Experiment::new(config, 1000).unwrap();
//! exp.run_to_end();
//! assert!(exp.finished());
//! let global = exp.summary().get(Phase::C, Metric::Global).unwrap();
//! assert!((0.0..=1.0).contains(&global));
//! ```

pub mod acted;
pub mod ceilings;
pub mod checkpoint;
pub mod compaction;
pub mod config;
pub mod controller;
pub mod diagnose;
pub mod env;
pub mod error;
pub mod evaluate;
pub mod experiment;
pub mod hierarchy;
pub mod limits;
pub mod metrics;
pub mod progress;
pub mod run;
pub mod schedule;
pub mod slots;
pub mod task;
pub mod trials;

pub use config::{ExperimentConfig, Preset};
pub use error::Error;
pub use experiment::Experiment;
pub use hierarchy::LcsId;
pub use metrics::{Curves, Metric, Summary};
pub use run::{Run, Runner};
pub use schedule::Phase;
pub use trials::TrialRun;
