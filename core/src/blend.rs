//! Shared autonomy (eq. 1 of the paper): `u = alpha * u_agent + (1 - alpha) * u_student`, one
//! alpha per channel, the study's modes, and the off-track rule that hands control back to the
//! student when the car is too far from the expert path.

use crate::control::{Channel, Controls};
use serde::{Deserialize, Serialize};

/// The agent's share of each channel, each in [0, 1].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Alphas {
    pub steer: f64,
    pub throttle: f64,
    pub brake: f64,
}

impl Alphas {
    pub const STUDENT: Alphas = Alphas {
        steer: 0.0,
        throttle: 0.0,
        brake: 0.0,
    };

    pub fn all(a: f64) -> Self {
        Self {
            steer: a,
            throttle: a,
            brake: a,
        }
    }

    pub fn get(&self, c: Channel) -> f64 {
        match c {
            Channel::Steer => self.steer,
            Channel::Throttle => self.throttle,
            Channel::Brake => self.brake,
        }
    }
}

/// The agent's share in the strong and weak modes (paper, section on the study).
pub const STRONG_ALPHA: f64 = 0.8;
pub const WEAK_ALPHA: f64 = 0.05;
/// Beyond this distance from the expert path, control goes back to the student (m).
pub const DEFAULT_OFF_TRACK_DISTANCE: f64 = 20.0;

/// The study's modes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// Unassisted (stages 1, 3 and 5).
    Baseline,
    StrongSa,
    WeakSa,
    /// Coaching: the agent assists every channel but the one the student practises.
    SkillSa(Channel),
    /// Unassisted practice (stage 4's control condition).
    SelfPractice,
    /// Any alphas, e.g. the original code's variants of the skill modes.
    Custom(Alphas),
}

impl Mode {
    pub fn alphas(&self) -> Alphas {
        match *self {
            Mode::Baseline | Mode::SelfPractice => Alphas::STUDENT,
            Mode::StrongSa => Alphas::all(STRONG_ALPHA),
            Mode::WeakSa => Alphas::all(WEAK_ALPHA),
            Mode::SkillSa(skill) => {
                let mut a = Alphas::all(STRONG_ALPHA);
                match skill {
                    Channel::Steer => a.steer = 0.0,
                    Channel::Throttle => a.throttle = 0.0,
                    Channel::Brake => a.brake = 0.0,
                }
                a
            }
            Mode::Custom(a) => Alphas {
                steer: a.steer.clamp(0.0, 1.0),
                throttle: a.throttle.clamp(0.0, 1.0),
                brake: a.brake.clamp(0.0, 1.0),
            },
        }
    }

    /// Whether the agent is involved at all.
    pub fn is_assisted(&self) -> bool {
        self.alphas() != Alphas::STUDENT
    }

    pub fn name(&self) -> String {
        match self {
            Mode::Baseline => "baseline".into(),
            Mode::StrongSa => "strong-sa".into(),
            Mode::WeakSa => "weak-sa".into(),
            Mode::SkillSa(c) => format!("skill-sa-{}", c.name()),
            Mode::SelfPractice => "self-practice".into(),
            Mode::Custom(a) => format!("custom:{},{},{}", a.steer, a.throttle, a.brake),
        }
    }
}

impl std::str::FromStr for Mode {
    type Err = String;
    /// `baseline`, `strong-sa`, `weak-sa`, `skill-sa-steer|throttle|brake`, `self-practice`,
    /// or `custom:STEER,THROTTLE,BRAKE`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let lower = s.trim().to_ascii_lowercase().replace('_', "-");
        if let Some(rest) = lower.strip_prefix("custom:") {
            let v: Vec<f64> = rest
                .split(',')
                .map(|x| x.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| format!("custom mode needs three numbers, got \"{rest}\""))?;
            let [steer, throttle, brake] = v[..] else {
                return Err(format!("custom mode needs three alphas, got {}", v.len()));
            };
            if v.iter().any(|a| !(0.0..=1.0).contains(a)) {
                return Err(format!("custom alphas must lie in [0, 1], got \"{rest}\""));
            }
            return Ok(Mode::Custom(Alphas {
                steer,
                throttle,
                brake,
            }));
        }
        if let Some(skill) = lower
            .strip_prefix("skill-sa-")
            .or_else(|| lower.strip_prefix("skillsa-"))
            .or_else(|| lower.strip_prefix("skill-"))
        {
            return Ok(Mode::SkillSa(skill.parse()?));
        }
        match lower.as_str() {
            "baseline" => Ok(Mode::Baseline),
            "strong-sa" | "strongsa" | "strong" => Ok(Mode::StrongSa),
            "weak-sa" | "weaksa" | "weak" => Ok(Mode::WeakSa),
            "self-practice" | "practice" => Ok(Mode::SelfPractice),
            _ => Err(format!(
                "unknown mode \"{s}\" (expected baseline, strong-sa, weak-sa, skill-sa-steer, \
                 skill-sa-throttle, skill-sa-brake, self-practice or custom:S,T,B)"
            )),
        }
    }
}

/// The blend in force for a trial.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Blend {
    pub alphas: Alphas,
    /// Off-track rule distance (m).
    pub off_track_distance: f64,
}

/// What the blend did at a tick.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Blended {
    pub applied: Controls,
    /// The alphas actually used (all zero when the off-track rule fired).
    pub alphas: Alphas,
    /// The off-track rule handed control back to the student.
    pub forced_student: bool,
}

impl Blend {
    pub fn new(mode: Mode) -> Self {
        Self {
            alphas: mode.alphas(),
            off_track_distance: DEFAULT_OFF_TRACK_DISTANCE,
        }
    }

    /// Eq. 1 per channel, unless the car is beyond the off-track distance from the expert path.
    pub fn apply(&self, student: Controls, agent: Controls, distance_to_expert: f64) -> Blended {
        let forced = distance_to_expert > self.off_track_distance;
        let alphas = if forced { Alphas::STUDENT } else { self.alphas };
        let mut applied = Controls::IDLE;
        for c in Channel::ALL {
            let a = alphas.get(c);
            applied.set(c, a * agent.get(c) + (1.0 - a) * student.get(c));
        }
        Blended {
            applied,
            alphas,
            forced_student: forced,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const STUDENT: Controls = Controls {
        steer: -0.5,
        throttle: 0.2,
        brake: 0.0,
    };
    const AGENT: Controls = Controls {
        steer: 0.5,
        throttle: 0.7,
        brake: 0.4,
    };

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
    }

    #[test]
    fn every_mode_blends_each_channel_by_its_alpha() {
        let table = [
            (Mode::Baseline, [0.0, 0.0, 0.0]),
            (Mode::SelfPractice, [0.0, 0.0, 0.0]),
            (Mode::StrongSa, [0.8, 0.8, 0.8]),
            (Mode::WeakSa, [0.05, 0.05, 0.05]),
            (Mode::SkillSa(Channel::Steer), [0.0, 0.8, 0.8]),
            (Mode::SkillSa(Channel::Throttle), [0.8, 0.0, 0.8]),
            (Mode::SkillSa(Channel::Brake), [0.8, 0.8, 0.0]),
        ];
        for (mode, [s, t, b]) in table {
            let out = Blend::new(mode).apply(STUDENT, AGENT, 1.0);
            assert!(!out.forced_student);
            assert!(
                close(out.applied.steer, s * 0.5 + (1.0 - s) * -0.5),
                "{mode:?}"
            );
            assert!(
                close(out.applied.throttle, t * 0.7 + (1.0 - t) * 0.2),
                "{mode:?}"
            );
            assert!(close(out.applied.brake, b * 0.4), "{mode:?}");
            assert_eq!(
                out.alphas,
                Alphas {
                    steer: s,
                    throttle: t,
                    brake: b
                }
            );
        }
    }

    #[test]
    fn off_track_rule_hands_control_back_to_the_student() {
        let blend = Blend::new(Mode::StrongSa);
        let near = blend.apply(STUDENT, AGENT, 19.9);
        assert!(!near.forced_student && near.applied != STUDENT);
        let far = blend.apply(STUDENT, AGENT, 20.1);
        assert!(far.forced_student);
        assert_eq!(far.applied, STUDENT);
        assert_eq!(far.alphas, Alphas::STUDENT);
    }

    #[test]
    fn modes_parse_from_their_names() {
        for mode in [
            Mode::Baseline,
            Mode::StrongSa,
            Mode::WeakSa,
            Mode::SkillSa(Channel::Brake),
            Mode::SelfPractice,
        ] {
            assert_eq!(mode.name().parse::<Mode>().unwrap(), mode);
        }
        assert_eq!(
            "custom:1,0,0.8".parse::<Mode>().unwrap().alphas(),
            Alphas {
                steer: 1.0,
                throttle: 0.0,
                brake: 0.8
            }
        );
        assert!("custom:1,2,0".parse::<Mode>().is_err());
        assert!("turbo".parse::<Mode>().is_err());
    }
}
