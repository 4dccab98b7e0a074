//! Driver commands: the three channels every driver, the agent and the blend speak.

use serde::{Deserialize, Serialize};

/// One command for one control period. Steering is positive to the left (counter-clockwise,
/// ISO 8855), in [-1, 1] of full lock; throttle and brake are pedal fractions in [0, 1].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Controls {
    pub steer: f64,
    pub throttle: f64,
    pub brake: f64,
}

/// The three channels, for per-channel code (alphas, skills, proficiencies).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Channel {
    Steer,
    Throttle,
    Brake,
}

impl Channel {
    pub const ALL: [Channel; 3] = [Channel::Steer, Channel::Throttle, Channel::Brake];

    pub fn name(self) -> &'static str {
        match self {
            Channel::Steer => "steer",
            Channel::Throttle => "throttle",
            Channel::Brake => "brake",
        }
    }
}

impl std::str::FromStr for Channel {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_lowercase().as_str() {
            "steer" | "steering" => Ok(Channel::Steer),
            "throttle" => Ok(Channel::Throttle),
            "brake" | "braking" => Ok(Channel::Brake),
            other => Err(format!(
                "unknown channel \"{other}\" (expected steer, throttle or brake)"
            )),
        }
    }
}

impl Controls {
    pub const IDLE: Controls = Controls {
        steer: 0.0,
        throttle: 0.0,
        brake: 0.0,
    };

    pub fn get(&self, c: Channel) -> f64 {
        match c {
            Channel::Steer => self.steer,
            Channel::Throttle => self.throttle,
            Channel::Brake => self.brake,
        }
    }

    pub fn set(&mut self, c: Channel, v: f64) {
        match c {
            Channel::Steer => self.steer = v,
            Channel::Throttle => self.throttle = v,
            Channel::Brake => self.brake = v,
        }
    }

    /// Each channel clamped to its range (NaN is left as NaN for [`ControlGuard`] to catch).
    pub fn clamped(self) -> Controls {
        Controls {
            steer: self.steer.clamp(-1.0, 1.0),
            throttle: self.throttle.clamp(0.0, 1.0),
            brake: self.brake.clamp(0.0, 1.0),
        }
    }
}

/// Keeps non-finite commands out of the vehicle state: a NaN or infinite channel is replaced by
/// that channel's last good value and counted; finite values are clamped to their range.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ControlGuard {
    last_good: Controls,
    rejected: u64,
}

impl ControlGuard {
    pub fn accept(&mut self, raw: Controls) -> Controls {
        let mut out = raw.clamped();
        let mut bad = false;
        for c in Channel::ALL {
            if !raw.get(c).is_finite() {
                out.set(c, self.last_good.get(c));
                bad = true;
            }
        }
        if bad {
            self.rejected += 1;
        }
        self.last_good = out;
        out
    }

    /// Commands that had at least one non-finite channel.
    pub fn rejected(&self) -> u64 {
        self.rejected
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn guard_clamps_and_replaces_nan_by_last_good() {
        let mut g = ControlGuard::default();
        let a = g.accept(Controls {
            steer: 2.0,
            throttle: 0.5,
            brake: -1.0,
        });
        assert_eq!(
            a,
            Controls {
                steer: 1.0,
                throttle: 0.5,
                brake: 0.0
            }
        );
        let b = g.accept(Controls {
            steer: f64::NAN,
            throttle: f64::INFINITY,
            brake: 0.3,
        });
        assert_eq!(
            b,
            Controls {
                steer: 1.0,
                throttle: 0.5,
                brake: 0.3
            }
        );
        assert_eq!(g.rejected(), 1);
    }

    #[test]
    fn channel_parses_names() {
        assert_eq!("Steering".parse::<Channel>().unwrap(), Channel::Steer);
        assert!("clutch".parse::<Channel>().is_err());
    }
}
