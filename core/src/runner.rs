//! The headless runner: one trial in lockstep (driver, optional agent and blend, vehicle,
//! track) until the lap is complete or the time limit is reached, returned as columns.

use crate::agent::Agent;
use crate::blend::{Alphas, Blend};
use crate::control::Controls;
use crate::drivers::Driver;
use crate::sim::Sim;
use crate::track::Track;
use crate::vehicle::VehicleParams;
use serde::Serialize;

/// The study's time limit per trial (s).
pub const TIME_LIMIT: f64 = 180.0;

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TrialConfig {
    pub time_limit: f64,
    /// Station of the start line.
    pub start_s: f64,
}

impl Default for TrialConfig {
    fn default() -> Self {
        Self {
            time_limit: TIME_LIMIT,
            start_s: 0.0,
        }
    }
}

/// The agent and the blend for an assisted trial.
pub struct Assist<'a> {
    pub agent: &'a mut Agent,
    pub blend: Blend,
}

/// Three command channels as columns.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct ControlColumns {
    pub steer: Vec<f64>,
    pub throttle: Vec<f64>,
    pub brake: Vec<f64>,
}

impl ControlColumns {
    fn push(&mut self, c: Controls) {
        self.steer.push(c.steer);
        self.throttle.push(c.throttle);
        self.brake.push(c.brake);
    }

    pub fn get(&self, i: usize) -> Controls {
        Controls {
            steer: self.steer[i],
            throttle: self.throttle[i],
            brake: self.brake[i],
        }
    }
}

/// One row per tick. Row k holds the state at time k * dt, the commands decided from it, and
/// the events detected on reaching it.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Trajectory {
    pub tick: Vec<u64>,
    pub time: Vec<f64>,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub yaw: Vec<f64>,
    pub speed: Vec<f64>,
    pub s: Vec<f64>,
    pub d: Vec<f64>,
    pub gear: Vec<u8>,
    pub student: ControlColumns,
    pub agent: ControlColumns,
    pub applied: ControlColumns,
    pub alpha: ControlColumns,
    pub forced_student: Vec<bool>,
    pub progress: Vec<f64>,
    pub lane_invasion: Vec<bool>,
    pub off_track: Vec<f64>,
    pub lap_completed: Vec<bool>,
}

impl Trajectory {
    pub fn len(&self) -> usize {
        self.tick.len()
    }

    pub fn is_empty(&self) -> bool {
        self.tick.is_empty()
    }

    /// Every column's bytes, in a fixed order: equal bytes mean equal trajectories.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = Vec::new();
        let f = |out: &mut Vec<u8>, c: &[f64]| c.iter().for_each(|v| out.extend(v.to_le_bytes()));
        let b = |out: &mut Vec<u8>, c: &[bool]| out.extend(c.iter().map(|&v| v as u8));
        self.tick.iter().for_each(|v| out.extend(v.to_le_bytes()));
        for c in [
            &self.time,
            &self.x,
            &self.y,
            &self.yaw,
            &self.speed,
            &self.s,
            &self.d,
        ] {
            f(&mut out, c);
        }
        out.extend(&self.gear);
        for cc in [&self.student, &self.agent, &self.applied, &self.alpha] {
            for c in [&cc.steer, &cc.throttle, &cc.brake] {
                f(&mut out, c);
            }
        }
        b(&mut out, &self.forced_student);
        f(&mut out, &self.progress);
        b(&mut out, &self.lane_invasion);
        f(&mut out, &self.off_track);
        b(&mut out, &self.lap_completed);
        out
    }
}

/// How the trial went.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrialSummary {
    pub ticks: usize,
    pub duration: f64,
    /// A full lap inside the time limit.
    pub completed: bool,
    pub lap_time: Option<f64>,
    /// Fraction of the lap covered.
    pub progress: f64,
    pub lane_invasions: u32,
    pub off_track_distance: f64,
    pub mean_speed: f64,
    pub max_speed: f64,
    /// Ticks where the off-track rule handed control to the student.
    pub forced_student_ticks: usize,
    /// Commands with a non-finite channel, replaced by the last good one.
    pub rejected_inputs: u64,
}

/// A trial's columns and summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrialResult {
    pub summary: TrialSummary,
    pub trajectory: Trajectory,
}

/// Drives one trial. `on_tick` is called after every tick with the tick count (for progress
/// bars); pass `|_| {}` when not needed.
pub fn run_trial(
    track: &Track,
    car: &VehicleParams,
    driver: &mut dyn Driver,
    mut assist: Option<Assist>,
    config: &TrialConfig,
    mut on_tick: impl FnMut(u64),
) -> TrialResult {
    let mut sim = Sim::new(track, car.clone(), config.start_s);
    driver.reset();
    if let Some(a) = assist.as_mut() {
        a.agent.reset();
    }
    let mut tr = Trajectory::default();
    let mut lap_time = None;
    let mut forced = 0;
    loop {
        let obs = sim.observation();
        let student = driver.act(&obs);
        let (agent, blended) = match assist.as_mut() {
            Some(a) => {
                let out = a.agent.act(&obs);
                (
                    out.controls,
                    a.blend.apply(student, out.controls, out.distance_to_expert),
                )
            }
            None => (
                Controls::IDLE,
                crate::blend::Blended {
                    applied: student,
                    alphas: Alphas::STUDENT,
                    forced_student: false,
                },
            ),
        };
        let st = *sim.state();
        let (s, d) = sim.track_position();
        let ev = sim.events();
        tr.tick.push(sim.tick());
        tr.time.push(sim.time());
        tr.x.push(st.x);
        tr.y.push(st.y);
        tr.yaw.push(st.yaw);
        tr.speed.push(st.speed());
        tr.s.push(s);
        tr.d.push(d);
        tr.gear.push(st.gear as u8 + 1);
        tr.student.push(student);
        tr.agent.push(agent);
        tr.applied.push(blended.applied);
        tr.alpha.push(Controls {
            steer: blended.alphas.steer,
            throttle: blended.alphas.throttle,
            brake: blended.alphas.brake,
        });
        tr.forced_student.push(blended.forced_student);
        tr.progress.push(if ev.lap_completed.is_some() {
            1.0
        } else {
            sim.laps().progress()
        });
        tr.lane_invasion.push(ev.lane_invasion);
        tr.off_track.push(ev.off_track);
        tr.lap_completed.push(ev.lap_completed.is_some());
        forced += blended.forced_student as usize;
        on_tick(sim.tick());
        if let Some(t) = ev.lap_completed {
            lap_time = Some(t);
            break;
        }
        if sim.time() >= config.time_limit - 1e-9 {
            break;
        }
        sim.step(blended.applied);
    }
    let n = tr.len();
    let summary = TrialSummary {
        ticks: n,
        duration: tr.time[n - 1],
        completed: lap_time.is_some(),
        lap_time,
        progress: *tr.progress.last().expect("at least one tick"),
        lane_invasions: sim.laps().invasions(),
        off_track_distance: sim.laps().off_track_distance(),
        mean_speed: tr.speed.iter().sum::<f64>() / n as f64,
        max_speed: tr.speed.iter().copied().fold(0.0, f64::max),
        forced_student_ticks: forced,
        rejected_inputs: sim.vehicle().rejected_inputs(),
    };
    TrialResult {
        summary,
        trajectory: tr,
    }
}
