//! How a simulated population drives before any practice, against the paper's participants:
//! each novice's baseline trial, and the same novice with the agent on one channel alone
//! (0.8 on that channel, the student on the two others), so that the table says whether every
//! channel matters to the outcome. `zcoach population calibrate` prints it.

use crate::agent::{Agent, AgentParams, Demonstration};
use crate::blend::{Alphas, Blend, Mode, STRONG_ALPHA};
use crate::control::Channel;
use crate::drivers::pilot::Pilot;
use crate::drivers::student::StudentProfile;
use crate::expert::RacePlan;
use crate::runner::{Assist, TrialConfig, TrialSummary, run_trial};
use crate::track::Track;
use crate::vehicle::VehicleParams;
use serde::Serialize;
use std::sync::Arc;

/// What one novice did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CalibrationRow {
    pub profile: StudentProfile,
    /// The channel of the lowest proficiency.
    pub weakest: Channel,
    pub baseline: TrialSummary,
    /// With the agent on steer, throttle, brake alone (in `Channel::ALL` order).
    pub agent_on: [TrialSummary; 3],
}

/// The agent's share of one channel, the student's of the others.
pub fn agent_on(channel: Channel) -> Mode {
    let mut a = Alphas::STUDENT;
    match channel {
        Channel::Steer => a.steer = STRONG_ALPHA,
        Channel::Throttle => a.throttle = STRONG_ALPHA,
        Channel::Brake => a.brake = STRONG_ALPHA,
    }
    Mode::Custom(a)
}

/// Drives one novice's baseline trial and the three single-channel assisted ones.
pub fn calibrate_one(
    track: &Track,
    car: &VehicleParams,
    plan: &Arc<RacePlan>,
    demonstrations: &[Demonstration],
    profile: &StudentProfile,
    config: &TrialConfig,
) -> CalibrationRow {
    let drive = |mode: Option<Mode>| {
        let mut pilot = Pilot::new(plan.clone(), car.clone(), profile.errors(), profile.seed);
        let mut agent = mode.map(|_| Agent::new(demonstrations.to_vec(), AgentParams::default()));
        let assist = agent.as_mut().zip(mode).map(|(agent, mode)| Assist {
            agent,
            blend: Blend::new(mode),
        });
        run_trial(track, car, &mut pilot, assist, config, |_| {}).summary
    };
    CalibrationRow {
        profile: *profile,
        weakest: profile.weakest(),
        baseline: drive(None),
        agent_on: Channel::ALL.map(|c| drive(Some(agent_on(c)))),
    }
}

/// One line of the calibration table: a share of the population and its outcomes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Outcome {
    pub participants: usize,
    /// Share that finished a lap.
    pub finished: f64,
    /// Median lap time of those who finished, over the expert's.
    pub lap_time_ratio: Option<f64>,
    pub mean_progress: f64,
    pub mean_lane_invasions: f64,
}

impl Outcome {
    pub fn of(trials: &[&TrialSummary], expert_lap: f64) -> Self {
        let n = trials.len().max(1) as f64;
        let mut laps: Vec<f64> = trials.iter().filter_map(|t| t.lap_time).collect();
        laps.sort_by(f64::total_cmp);
        Outcome {
            participants: trials.len(),
            finished: laps.len() as f64 / n,
            lap_time_ratio: (!laps.is_empty()).then(|| laps[laps.len() / 2] / expert_lap),
            mean_progress: trials.iter().map(|t| t.progress).sum::<f64>() / n,
            mean_lane_invasions: trials.iter().map(|t| t.lane_invasions as f64).sum::<f64>() / n,
        }
    }
}

/// The calibration of a population: baseline, each channel handed to the agent, and who is
/// weakest where.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Calibration {
    pub expert_lap_time: f64,
    pub baseline: Outcome,
    pub agent_on: [Outcome; 3],
    /// Share of the population weakest on steer, throttle, brake.
    pub weakest_share: [f64; 3],
}

impl Calibration {
    pub fn of(rows: &[CalibrationRow], expert_lap_time: f64) -> Self {
        let n = rows.len().max(1) as f64;
        let baseline: Vec<&TrialSummary> = rows.iter().map(|r| &r.baseline).collect();
        Calibration {
            expert_lap_time,
            baseline: Outcome::of(&baseline, expert_lap_time),
            agent_on: [0, 1, 2].map(|k| {
                let trials: Vec<&TrialSummary> = rows.iter().map(|r| &r.agent_on[k]).collect();
                Outcome::of(&trials, expert_lap_time)
            }),
            weakest_share: Channel::ALL
                .map(|c| rows.iter().filter(|r| r.weakest == c).count() as f64 / n),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agent_on_one_channel_leaves_the_others_to_the_student() {
        let a = agent_on(Channel::Throttle).alphas();
        assert_eq!((a.steer, a.throttle, a.brake), (0.0, STRONG_ALPHA, 0.0));
    }
}
