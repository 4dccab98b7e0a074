//! Reading OpenDRIVE (`.xodr`) files: the XML model, plan-view geometry and road chaining.
//! `crate::track::Track::from_xodr` turns the result into the sampled circuit.

pub mod chain;
pub mod error;
pub mod geometry;
pub mod parse;
pub mod poly3;

pub use error::TrackError;
