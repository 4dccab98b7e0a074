//! Trajectory analyses shared by the coach (online, zpd) and the offline tools.

pub mod baseline;
pub mod dtw;
pub mod metrics;
pub mod ratings;
pub mod report;
pub mod spectrum;
pub mod stats;
