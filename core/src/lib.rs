//! # zcoach-core
//!
//! The domain of Z-COACH as pure, deterministic functions and types: no I/O, no threads, no
//! clocks. Processes and tools are thin shells around it.
//!
//! - [`track`]: the circuit from OpenDRIVE, projection and lane queries.
//! - [`vehicle`]: the dynamic single-track car with the paper's parameters.
//! - [`control`]: the three command channels and the guard against bad input.

pub mod control;
pub mod geom;
pub mod track;
pub mod vehicle;
