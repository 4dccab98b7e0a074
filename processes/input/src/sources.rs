//! Where the student's commands come from. Every source answers one `sim/state` with one
//! command; `new_run` is called when the car is put at the start (trial or practice reset).

use anyhow::{Context, Result, bail};
use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;
use zcoach_core::blend::Alphas;
use zcoach_core::control::Controls;
use zcoach_core::drivers::learning::LearningStudent;
use zcoach_core::drivers::pilot::Pilot;
use zcoach_core::drivers::{Driver, Observation};
use zcoach_core::expert::{RacePlan, demonstrations};
use zcoach_core::protocol::StudyConfig;
use zcoach_core::session::simulated_student;
use zcoach_core::track::Track;
use zcoach_core::vehicle::VehicleParams;
use zcoach_runtime::convert::{student_controls, vehicle_state};
use zcoach_schemas::SimState;
use zcoach_schemas::codes::InputSourceCode;

pub trait Source {
    fn code(&self) -> InputSourceCode;
    fn new_run(&mut self);
    fn command(&mut self, state: &SimState) -> Controls;
    /// What a tick gave to learn from: the alphas applied to it and how far beyond the lane's
    /// edge its state was. Only the simulated student learns from it.
    fn observe(&mut self, _alphas: Alphas, _off_track: f64) {}
    /// The simulated student behind the commands, whose hidden profile is the study's truth
    /// (`input/truth`); none for a person, a replay or the expert.
    fn learner(&self) -> Option<&LearningStudent> {
        None
    }
    /// Whether the student asked, since the last call, to be put back at the start.
    fn reset_request(&mut self) -> bool {
        false
    }
    /// Whether the driver, since the last call, said they are ready (a trial's gate); asked
    /// on every wake-up, also between trials when no state comes.
    fn start_request(&mut self) -> bool {
        false
    }
    /// A line for the log when the process ends.
    fn report(&self) -> String {
        String::new()
    }
}

/// Core's simulated novice for the participant: sees exactly what an in-process driver sees,
/// and learns between runs by the study's learning model, as the in-process session does.
pub struct Simulated {
    student: LearningStudent,
    period: f64,
}

impl Simulated {
    pub fn new(
        config: &StudyConfig,
        participant: &str,
        track: &Track,
        car: &VehicleParams,
    ) -> Self {
        let plan = Arc::new(RacePlan::compute(track, car));
        Self {
            student: simulated_student(config, participant, plan, car),
            period: car.control_period,
        }
    }
}

impl Source for Simulated {
    fn code(&self) -> InputSourceCode {
        InputSourceCode::Simulated
    }

    fn new_run(&mut self) {
        self.student.end_run();
        self.student.reset();
    }

    fn command(&mut self, s: &SimState) -> Controls {
        let vs = vehicle_state(s);
        let obs = Observation {
            tick: s.run_tick,
            time: s.run_tick as f64 * self.period,
            state: &vs,
            track_s: s.s,
            track_d: s.d,
        };
        self.student.act(&obs)
    }

    fn observe(&mut self, alphas: Alphas, off_track: f64) {
        self.student.observe(alphas, off_track);
    }

    fn learner(&self) -> Option<&LearningStudent> {
        Some(&self.student)
    }
}

/// The expert pilot, trial k driven with demonstration k's seeded variation, so that the
/// laps recorded are the expert demonstrations the agent follows.
pub struct Expert {
    plan: Arc<RacePlan>,
    car: VehicleParams,
    seed: u64,
    trial: Option<u32>,
    pilot: Option<Pilot>,
}

impl Expert {
    pub fn new(config: &StudyConfig, track: &Track, car: &VehicleParams) -> Self {
        Self {
            plan: Arc::new(RacePlan::compute(track, car)),
            car: car.clone(),
            // The study's demonstrations stream: trial k is the agent's demonstration k.
            seed: zcoach_core::session::demonstration_seed(config.seed),
            trial: None,
            pilot: None,
        }
    }
}

impl Source for Expert {
    fn code(&self) -> InputSourceCode {
        InputSourceCode::Expert
    }

    fn new_run(&mut self) {
        if let Some(p) = &mut self.pilot {
            p.reset();
        }
    }

    fn command(&mut self, s: &SimState) -> Controls {
        if self.trial != Some(s.trial) || self.pilot.is_none() {
            let k = s.trial as usize;
            self.pilot = Some(demonstrations::pilot(
                self.plan.clone(),
                &self.car,
                self.seed,
                k,
            ));
            self.trial = Some(s.trial);
        }
        let vs = vehicle_state(s);
        let obs = Observation {
            tick: s.run_tick,
            time: s.run_tick as f64 * self.car.control_period,
            state: &vs,
            track_s: s.s,
            track_d: s.d,
        };
        self.pilot.as_mut().expect("created above").act(&obs)
    }
}

/// The student channel of an earlier recording, matched by (trial, run, tick within the run),
/// so a recording replayed under the same study reproduces its session. A state the recording
/// has no command for gets the idle command (no pedals, straight wheel) and is counted.
pub struct Replay {
    commands: HashMap<(u32, u32, u64), Controls>,
    missing: u64,
    replayed: u64,
}

impl Replay {
    pub fn open(path: &Path) -> Result<Self> {
        let rec = zcoach_recording::Recording::read(path)
            .with_context(|| format!("replay file {}", path.display()))?;
        let keys: HashMap<u64, (u32, u32, u64)> = rec
            .states
            .iter()
            .map(|s| (s.tick, (s.trial, s.run, s.run_tick)))
            .collect();
        let students = rec.students;
        let commands: HashMap<_, _> = students
            .iter()
            .filter_map(|u| keys.get(&u.tick).map(|k| (*k, student_controls(u))))
            .collect();
        if commands.is_empty() {
            bail!(
                "replay file {}: no input/student commands matched to sim/state ticks",
                path.display()
            );
        }
        Ok(Self {
            commands,
            missing: 0,
            replayed: 0,
        })
    }
}

impl Source for Replay {
    fn code(&self) -> InputSourceCode {
        InputSourceCode::Replay
    }

    fn new_run(&mut self) {}

    fn command(&mut self, s: &SimState) -> Controls {
        match self.commands.get(&(s.trial, s.run, s.run_tick)) {
            Some(c) => {
                self.replayed += 1;
                *c
            }
            None => {
                self.missing += 1;
                Controls::IDLE
            }
        }
    }

    fn report(&self) -> String {
        format!(
            "replayed {} commands, {} states had none in the recording",
            self.replayed, self.missing
        )
    }
}
