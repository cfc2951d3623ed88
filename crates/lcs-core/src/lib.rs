#![forbid(unsafe_code)]
//! lcs-core: learning classifier systems on bit-mask conditions — the strength-based cycle of
//! Goldberg's Simple Classifier System (DESIGN B8-B10, B15) with the thesis's enhancements as
//! strategies selected per LCS by config: enhanced taxation (B11, `taxation`), gated payment
//! (B12, `bucket_brigade`), the steady-state GA trigger (B14, `steady_state`) and niche GA
//! (DESIGN (g), `ga`), covering A-D (B16, `covering`), Mutespec (B17, `oscillation`) and the
//! default-hierarchy auctions DH-A..E (B18, `auction`), their per-classifier data extra
//! struct-of-arrays columns of the store — and the accuracy-based XCS (`xcs`, Butz & Wilson
//! 2001). `LcsConfig.algorithm` picks one; [`Lcs`] builds either. `tasks` holds the field's
//! benchmarks (multiplexer, animat mazes) for any [`Learner`].
//!
//! ```
//! use lcs_core::{ClassifierSystem, LcsConfig};
//! let config = LcsConfig { condition_len: 2, action_len: 1, ..LcsConfig::default() };
//! let mut lcs = ClassifierSystem::from_rules(config, &["1#:1", "0#:0"], 7).unwrap();
//! let action = lcs.step(&[0b10]);
//! assert_eq!(action, 1);
//! lcs.reinforce(1.0);
//! lcs.end_cycle();
//! ```
//!
//! XCS through the same seam, on the 6-multiplexer with the field's settings:
//!
//! ```
//! use lcs_core::Lcs;
//! use lcs_core::tasks::{Multiplexer, Trials, benchmarks, run_trials};
//! let mut xcs = Lcs::new(benchmarks::xcs_multiplexer(6), 1).unwrap();
//! let mut env = Multiplexer::with_bits(6, 2).unwrap();
//! let trials = Trials { explore_trials: 5_000, step_limit: 1, freeze_exploit: false };
//! let report = run_trials(&mut xcs, &mut env, &trials);
//! assert!(report.accuracy_last(1_000) > 0.95);
//! ```

#[macro_use]
mod learner_list;

pub mod auction;
pub mod bucket_brigade;
pub mod condition;
pub mod config;
pub mod covering;
pub mod error;
pub mod field_path;
pub mod ga;
pub mod lcs;
pub mod learner;
pub mod ledger;
pub mod matching;
pub mod oscillation;
pub mod rng;
pub mod steady_state;
pub mod store;
pub mod system;
pub mod table;
pub mod tasks;
pub mod taxation;
pub mod xcs;
pub mod zcs;

pub use config::{Algorithm, LcsConfig};
pub use error::Error;
pub use lcs::{Lcs, Rules};
pub use learner::{ClassifierLearner, Learner};
pub use ledger::Ledger;
pub use steady_state::SteadyStateTrace;
pub use store::ClassifierStore;
pub use system::{ClassifierSystem, Counters, StepRecord};
pub use table::{TableConfig, TableLearner};
pub use xcs::{Xcs, XcsConfig};
pub use zcs::{Zcs, ZcsConfig};
