#![forbid(unsafe_code)]
//! sim2d: the robot's continuous 2-D world in parry geometry (SPEC B1-B7, B19). It knows
//! nothing of classifiers: it offers a world to move in, detectors that turn the state into
//! messages, effectors that take a direction, and the oracle that judges moves.
//!
//! One iteration: `let s = world.sense(); /* choose dir */ world.execute(dir);
//! world.update_objects();` — `s` describes the pre-move state that every judgement uses.

pub mod config;
pub mod error;
pub mod geometry;
pub mod layout;
pub mod performance;
mod scene;
pub mod sensing;
pub mod trajectory;
pub mod world;

pub use config::{EscapeTarget, WorldConfig};
pub use error::Error;
pub use geometry::{Real, Vector, parry};
pub use layout::{Layout, Obstacle, Rect};
pub use performance::{Performance, Tally};
pub use sensing::{BasicLcs, Behaviour, Sensing};
pub use trajectory::Trajectory;
pub use world::{
    DangerEnd, Events, MoveOutcome, ObjectMode, World, WorldCounters, WorldSnapshot, WorldState,
};
