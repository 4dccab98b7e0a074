//! A recording's laps by distance, the unit of every corner comparison: a `sim/state` with the
//! command the SA applied in answer to it is a [`LapSample`]; each trial's run is a
//! [`LapTrace`]. Shared by `zcoach corners`, `zcoach rerun` and the live views.

use crate::Recording;
use std::collections::{BTreeMap, HashMap};
use zcoach_core::corners::{LapSample, LapTrace};
use zcoach_schemas::SimState;

/// A state by lap distance with the controls in force (`[steer, throttle, brake]`, as the SA
/// applied them). Time is the run's: ticks since the car was put at the start, times the
/// control period.
pub fn lap_sample(s: &SimState, controls: [f64; 3], period: f64, lap_length: f64) -> LapSample {
    LapSample {
        dist: s.progress * lap_length,
        time: s.run_tick as f64 * period,
        speed: s.speed,
        steer: controls[0],
        throttle: controls[1],
        brake: controls[2],
        offset: s.d,
    }
}

/// One trial's lap: the run that got furthest (the first that completed the lap).
pub struct TrialLap {
    pub trial: u32,
    pub run: u32,
    /// The session tick the run started at.
    pub first_tick: u64,
    pub trace: LapTrace,
}

/// Every trial's lap in a recording, by distance. A tick whose applied command is missing
/// (the SA was down) reads the last one, as the sim held it.
pub fn trial_laps(rec: &Recording, period: f64, lap_length: f64) -> Vec<TrialLap> {
    let applied: HashMap<u64, [f64; 3]> = rec
        .applied
        .iter()
        .map(|a| (a.tick, [a.steer, a.throttle, a.brake]))
        .collect();
    let mut runs: BTreeMap<(u32, u32), Vec<&SimState>> = BTreeMap::new();
    for s in &rec.states {
        runs.entry((s.trial, s.run)).or_default().push(s);
    }
    let mut best: BTreeMap<u32, TrialLap> = BTreeMap::new();
    for ((trial, run), states) in runs {
        let mut held = [0.0; 3];
        let samples: Vec<_> = states
            .iter()
            .map(|s| {
                if let Some(a) = applied.get(&s.tick) {
                    held = *a;
                }
                lap_sample(s, held, period, lap_length)
            })
            .collect();
        let trace = LapTrace::new(samples, lap_length);
        let better = match best.get(&trial) {
            None => true,
            Some(b) => !b.trace.completed() && trace.covered() > b.trace.covered(),
        };
        if better {
            let first_tick = states[0].tick;
            best.insert(
                trial,
                TrialLap {
                    trial,
                    run,
                    first_tick,
                    trace,
                },
            );
        }
    }
    best.into_values().collect()
}
