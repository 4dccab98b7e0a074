//! # zcoach-core
//!
//! The domain of Z-COACH as pure, deterministic functions and types: no I/O, no threads, no
//! clocks. Processes and tools are thin shells around it.
//!
//! - [`track`]: the circuit from OpenDRIVE, projection and lane queries.
//! - [`vehicle`]: the dynamic single-track car with the paper's parameters.
//! - [`control`]: the three command channels and the guard against bad input.
//! - [`corners`]: the corners of a circuit and a lap against the expert, corner by corner.
//! - [`expert`]: racing line, speed profile and the expert demonstrations.
//! - [`drivers`]: the path-tracking pilot (expert) and the simulated students.
//! - [`agent`]: pi_agent, driving toward the expert's line.
//! - [`blend`]: shared autonomy (eq. 1), modes and the off-track rule.
//! - [`events`]: lap, progress, lane invasion and off-track events.
//! - [`sim`] and [`runner`]: the world stepped per control period, and the headless trial.
//! - [`feedback`]: the virtual coach's utterances, their clustering, and psi(s).
//! - [`protocol`]: the study's stages, trials, conditions, trial ends and skill choice.
//! - [`session`]: a whole session in lockstep, in the order the process set runs it.
//! - [`streams`]: one random stream per purpose and participant, so that no two draws share bits.

pub mod agent;
pub mod analysis;
pub mod blend;
pub mod control;
pub mod corners;
pub mod drivers;
pub mod events;
pub mod expert;
pub mod feedback;
pub mod geom;
pub mod lap_clock;
pub mod protocol;
pub mod runner;
pub mod session;
pub mod sim;
pub mod streams;
pub mod track;
pub mod vehicle;
