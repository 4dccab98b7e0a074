//! # zcoach-core
//!
//! The domain of Z-COACH as pure, deterministic functions and types: no I/O, no threads, no
//! clocks. Processes and tools are thin shells around it.
//!
//! - [`track`]: the circuit from OpenDRIVE, projection and lane queries.
//! - [`vehicle`]: the dynamic single-track car with the paper's parameters.

pub mod geom;
pub mod track;
