//! How a simulated student learns: a stated hypothesis, chosen in the study file's
//! `[learning]` table, applied to the student's hidden proficiencies after every run (a trial,
//! or one run of the practice between resets).
//!
//! Every model closes part of the gap to the expert, `p += (1 - p) * (1 - exp(-r * E / 60))`:
//! `r` is the channel's learning rate (per minute) and `E` the seconds of experience the run
//! gave that channel. What counts as experience is the hypothesis:
//!
//! - `none`: nothing is learnt (the statistics' null case: stage 1 and stage 5 skill equal).
//! - `practice`: every second the student controls a channel on the track counts, in
//!   proportion to the student's share of it (`1 - alpha`).
//! - `proximal` (default): the same seconds, weighted by being within reach (the share of the
//!   run on the track, to the power `reach`: little is learnt off the track or crashing) and
//!   by focus (`1 / channels attended`, to the power `focus`, where the channels attended are
//!   the sum of the student's shares: practising one channel while the agent holds the others
//!   teaches that one more than driving alone teaches each).
//!
//! Rates differ per student and per channel: `rate * exp(rate_spread * aptitude)`, with the
//! student's standard-normal aptitudes drawn with the population, so the channel that gains
//! most from coaching is not always the weakest one.

use crate::blend::{Alphas, STRONG_ALPHA};
use crate::control::{Channel, Controls};
use crate::drivers::pilot::Pilot;
use crate::drivers::student::{Proficiency, StudentProfile};
use crate::drivers::{Driver, Observation};
use serde::{Deserialize, Serialize};

/// A learning hypothesis and its parameters, as written in the study file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "kebab-case", deny_unknown_fields)]
pub enum LearningModel {
    /// A struct variant (with no fields) so that a stray parameter is refused.
    None {},
    Practice {
        #[serde(default = "default_rate")]
        rate: f64,
        #[serde(default = "default_rate_spread")]
        rate_spread: f64,
    },
    Proximal {
        #[serde(default = "default_rate")]
        rate: f64,
        #[serde(default = "default_rate_spread")]
        rate_spread: f64,
        #[serde(default = "default_reach")]
        reach: f64,
        #[serde(default = "default_focus")]
        focus: f64,
    },
}

fn default_rate() -> f64 {
    0.1
}
fn default_rate_spread() -> f64 {
    0.5
}
fn default_reach() -> f64 {
    2.0
}
fn default_focus() -> f64 {
    1.0
}

impl Default for LearningModel {
    fn default() -> Self {
        LearningModel::Proximal {
            rate: default_rate(),
            rate_spread: default_rate_spread(),
            reach: default_reach(),
            focus: default_focus(),
        }
    }
}

/// Largest learning rate a study may ask for (per minute): beyond it one trial teaches all.
pub const MAX_RATE: f64 = 10.0;
/// Largest spread of the per-channel rates (log scale).
pub const MAX_RATE_SPREAD: f64 = 3.0;
/// Largest reach and focus exponents.
pub const MAX_EXPONENT: f64 = 10.0;

impl LearningModel {
    pub fn name(&self) -> &'static str {
        match self {
            LearningModel::None {} => "none",
            LearningModel::Practice { .. } => "practice",
            LearningModel::Proximal { .. } => "proximal",
        }
    }

    /// Checks the parameters serde cannot; the error names the parameter.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        let check = |name: &'static str, v: f64, max: f64| {
            if v.is_finite() && (0.0..=max).contains(&v) {
                Ok(())
            } else {
                Err((
                    name,
                    format!(
                        "must be a number from 0 to {max}, got {}",
                        crate::protocol::shown(v)
                    ),
                ))
            }
        };
        match *self {
            LearningModel::None {} => Ok(()),
            LearningModel::Practice { rate, rate_spread } => {
                check("learning.rate", rate, MAX_RATE)?;
                check("learning.rate_spread", rate_spread, MAX_RATE_SPREAD)
            }
            LearningModel::Proximal {
                rate,
                rate_spread,
                reach,
                focus,
            } => {
                check("learning.rate", rate, MAX_RATE)?;
                check("learning.rate_spread", rate_spread, MAX_RATE_SPREAD)?;
                check("learning.reach", reach, MAX_EXPONENT)?;
                check("learning.focus", focus, MAX_EXPONENT)
            }
        }
    }

    /// The student's learning rate per channel (per minute of experience).
    pub fn rates(&self, profile: &StudentProfile) -> [f64; 3] {
        let (rate, spread) = match *self {
            LearningModel::None {} => return [0.0; 3],
            LearningModel::Practice { rate, rate_spread } => (rate, rate_spread),
            LearningModel::Proximal {
                rate, rate_spread, ..
            } => (rate, rate_spread),
        };
        profile.aptitude.map(|z| rate * (spread * z).exp())
    }

    /// Seconds of experience per channel that a run gave, under this hypothesis.
    pub fn experience(&self, run: &Experience) -> [f64; 3] {
        match *self {
            LearningModel::None {} => [0.0; 3],
            LearningModel::Practice { .. } => run.own_on_track,
            LearningModel::Proximal { reach, focus, .. } => {
                if run.time <= 0.0 {
                    return [0.0; 3];
                }
                let within_reach = (run.on_track / run.time).clamp(0.0, 1.0).powf(reach);
                let attended = run.own.iter().sum::<f64>() / run.time;
                let focused = attended.max(1.0).recip().powf(focus);
                run.own_on_track.map(|e| e * within_reach * focused)
            }
        }
    }

    /// The proficiencies after a run.
    pub fn learn(&self, profile: &StudentProfile, run: &Experience) -> Proficiency {
        let rates = self.rates(profile);
        let seconds = self.experience(run);
        let p = profile.proficiency;
        let step = |k: usize, v: f64| {
            let v = v.clamp(0.0, 1.0);
            v + (1.0 - v) * (1.0 - (-rates[k] * seconds[k] / 60.0).exp())
        };
        Proficiency {
            steer: step(0, p.steer),
            throttle: step(1, p.throttle),
            brake: step(2, p.brake),
        }
    }

    /// The virtual coach with full knowledge: the channel whose SkillSA practice of
    /// `practice_time` seconds (the student on it, the agent at 0.8 on the others, every
    /// second on the track) the model says gains most proficiency summed over the channels.
    /// `None` when the model learns nothing.
    pub fn best_skill(&self, profile: &StudentProfile, practice_time: f64) -> Option<Channel> {
        let gain = |c: Channel| {
            let mut own = [1.0 - STRONG_ALPHA; 3];
            own[c as usize] = 1.0;
            let run = Experience {
                time: practice_time,
                on_track: practice_time,
                own: own.map(|s| s * practice_time),
                own_on_track: own.map(|s| s * practice_time),
            };
            let after = self.learn(profile, &run);
            let before = profile.proficiency;
            (after.steer - before.steer)
                + (after.throttle - before.throttle)
                + (after.brake - before.brake)
        };
        let gains = Channel::ALL.map(gain);
        let best = (0..3).fold(0, |b, k| if gains[k] > gains[b] { k } else { b });
        (gains[best] > 0.0).then_some(Channel::ALL[best])
    }
}

/// What one run gave the student to learn from, gathered tick by tick.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Experience {
    /// Seconds of the run.
    pub time: f64,
    /// Seconds with the car on the track (the lane or its paved verge).
    pub on_track: f64,
    /// Per channel (steer, throttle, brake): seconds weighted by the student's share.
    pub own: [f64; 3],
    /// The same, on the track only.
    pub own_on_track: [f64; 3],
}

impl Experience {
    /// One control period with these alphas in force.
    pub fn add(&mut self, alphas: Alphas, on_track: bool, dt: f64) {
        self.time += dt;
        if on_track {
            self.on_track += dt;
        }
        for (k, c) in Channel::ALL.into_iter().enumerate() {
            let share = (1.0 - alphas.get(c)).clamp(0.0, 1.0) * dt;
            self.own[k] += share;
            if on_track {
                self.own_on_track[k] += share;
            }
        }
    }
}

/// A car less than this far beyond the lane's edge is still on the track for learning (m): a
/// wheel over the line is driving, a car on the grass is not.
pub const ON_TRACK_MARGIN: f64 = 1.0;

/// A simulated student who learns: the pilot with the errors of the current proficiencies,
/// the hidden profile, and the experience of the run in progress. The input process and the
/// in-process session both drive one, so both learn the same from the same ticks.
#[derive(Debug, Clone)]
pub struct LearningStudent {
    pilot: Pilot,
    profile: StudentProfile,
    model: LearningModel,
    run: Experience,
    period: f64,
}

impl LearningStudent {
    pub fn new(pilot: Pilot, profile: StudentProfile, model: LearningModel, period: f64) -> Self {
        Self {
            pilot,
            profile,
            model,
            run: Experience::default(),
            period,
        }
    }

    /// The hidden profile now (proficiencies as learnt so far).
    pub fn profile(&self) -> &StudentProfile {
        &self.profile
    }

    pub fn model(&self) -> &LearningModel {
        &self.model
    }

    /// What the tick gave to learn from: the alphas in force and how far beyond the lane's
    /// edge the car was.
    pub fn observe(&mut self, alphas: Alphas, off_track: f64) {
        self.run
            .add(alphas, off_track <= ON_TRACK_MARGIN, self.period);
    }

    /// The experience of the run in progress.
    pub fn experience(&self) -> &Experience {
        &self.run
    }

    /// Ends a run: the model updates the proficiencies from its experience, and the pilot
    /// drives with the new ones from the next run on.
    pub fn end_run(&mut self) {
        if self.run.time > 0.0 {
            self.profile.proficiency = self.model.learn(&self.profile, &self.run);
            self.pilot.set_errors(self.profile.errors());
        }
        self.run = Experience::default();
    }
}

impl Driver for LearningStudent {
    fn act(&mut self, obs: &Observation) -> Controls {
        self.pilot.act(obs)
    }

    fn reset(&mut self) {
        self.pilot.reset();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::blend::Mode;

    fn student(p: f64, aptitude: [f64; 3]) -> StudentProfile {
        StudentProfile {
            proficiency: Proficiency::uniform(p),
            aggression: 0.0,
            seed: 1,
            aptitude,
        }
    }

    fn practice(mode: Mode, seconds: f64, on_track: f64) -> Experience {
        let mut e = Experience::default();
        let ticks = (seconds / 0.05) as usize;
        for i in 0..ticks {
            e.add(mode.alphas(), (i as f64) < on_track * ticks as f64, 0.05);
        }
        e
    }

    #[test]
    fn none_learns_nothing() {
        let s = student(0.3, [0.0; 3]);
        let run = practice(Mode::SelfPractice, 300.0, 1.0);
        assert_eq!(LearningModel::None {}.learn(&s, &run), s.proficiency);
        assert_eq!(LearningModel::None {}.best_skill(&s, 300.0), None);
    }

    #[test]
    fn practice_counts_own_control_on_the_track() {
        let model = LearningModel::Practice {
            rate: 0.1,
            rate_spread: 0.0,
        };
        let s = student(0.3, [0.0; 3]);
        let alone = model.learn(&s, &practice(Mode::SelfPractice, 300.0, 1.0));
        // 5 minutes of full control: 1 - exp(-0.5) of the gap.
        let want = 0.3 + 0.7 * (1.0 - (-0.5f64).exp());
        assert!((alone.steer - want).abs() < 1e-9, "{alone:?}");
        // Off the track nothing counts; under StrongSA a fifth of the time.
        let off = model.learn(&s, &practice(Mode::SelfPractice, 300.0, 0.0));
        assert_eq!(off, s.proficiency);
        let strong = model.learn(&s, &practice(Mode::StrongSa, 300.0, 1.0));
        assert!(strong.steer > 0.3 && strong.steer < alone.steer);
    }

    #[test]
    fn proximal_teaches_the_practised_channel_more_than_driving_alone() {
        let model = LearningModel::default();
        let s = student(0.3, [0.0; 3]);
        let skill = model.learn(&s, &practice(Mode::SkillSa(Channel::Brake), 300.0, 1.0));
        let alone = model.learn(&s, &practice(Mode::SelfPractice, 300.0, 0.9));
        assert!(skill.brake > alone.brake, "{skill:?} vs {alone:?}");
        assert!(skill.steer < alone.steer);
        // Off the track most of the time: little is learnt.
        let lost = model.learn(&s, &practice(Mode::SelfPractice, 300.0, 0.2));
        assert!(lost.steer - 0.3 < 0.1 * (alone.steer - 0.3));
    }

    #[test]
    fn the_best_skill_follows_the_rates_not_only_the_gap() {
        let model = LearningModel::default();
        let mut s = student(0.3, [0.0; 3]);
        s.proficiency.throttle = 0.2;
        // Equal aptitudes: the widest gap gains most.
        assert_eq!(model.best_skill(&s, 300.0), Some(Channel::Throttle));
        // A gifted braker: braking gains most although throttle is weaker.
        s.aptitude = [0.0, -1.0, 1.5];
        assert_eq!(model.best_skill(&s, 300.0), Some(Channel::Brake));
    }

    #[test]
    fn the_study_file_names_the_model_and_bad_parameters_are_refused() {
        let m: LearningModel = toml::from_str("model = \"practice\"\nrate = 0.2\n").unwrap();
        assert_eq!(
            m,
            LearningModel::Practice {
                rate: 0.2,
                rate_spread: 0.5
            }
        );
        assert!(toml::from_str::<LearningModel>("model = \"osmosis\"\n").is_err());
        assert!(toml::from_str::<LearningModel>("model = \"none\"\nrate = 1\n").is_err());
        let bad = LearningModel::Proximal {
            rate: -1.0,
            rate_spread: 0.5,
            reach: 2.0,
            focus: 1.0,
        };
        assert_eq!(bad.validate().unwrap_err().0, "learning.rate");
    }
}
