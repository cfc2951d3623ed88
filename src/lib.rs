#![forbid(unsafe_code)]
//! dlcs: the Enhanced Distributed Learning Classifier System robot controller (SPEC B0-B7,
//! B19-B21): five strength-based LCSs in a three-level hierarchy that learn to chase, approach,
//! avoid and escape in the continuous 2-D world of `sim2d`.

pub mod error;
pub mod hierarchy;
pub mod metrics;
pub mod schedule;

pub use error::Error;
pub use hierarchy::LcsId;
pub use schedule::Phase;
