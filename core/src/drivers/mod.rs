//! Drivers: anything that turns what it sees into a command each control period. The expert and
//! the simulated students are the same path-tracking pilot with different human errors.

pub mod calibration;
pub mod key_person;
pub mod keys;
pub mod learning;
pub mod pilot;
pub mod student;

use crate::control::Controls;
use crate::vehicle::VehicleState;

/// What a driver sees at a tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation<'a> {
    pub tick: u64,
    /// Seconds since the trial started.
    pub time: f64,
    pub state: &'a VehicleState,
    /// Where the car is on the track (station, lateral offset from the lane centre).
    pub track_s: f64,
    pub track_d: f64,
}

pub trait Driver {
    /// The command for this period.
    fn act(&mut self, obs: &Observation) -> Controls;

    /// Called when the car is put back to the start (trial or practice reset).
    fn reset(&mut self) {}
}
