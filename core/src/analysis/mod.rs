//! Trajectory analyses shared by the coach (online, zpd) and the offline tools.

pub mod dtw;
