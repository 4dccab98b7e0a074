//! A scripted person at the keyboard: what the expert would do, pressed and let go on the
//! keys as a person would (hold an arrow while the wheel is short of
//! where it should be, let go when it is there; in step mode, press at most [`TAP_RATE`]
//! times a second, as a held key repeats). It measures whether the keyboard can be driven: a hairpin, a lap, against the
//! expert (`core/tests/keyboard_driving.rs`). It is not a model of people's skill: it knows
//! the line and reacts at once. (The expert's path tracker is not made for a reaction delay:
//! fed its own commands 0.1 s late it weaves off the track at 190 km/h, with keys or without,
//! so a delay here would measure the tracker, not the keys.)

use super::keys::{DriveKey, KeyMode, Keys};
use super::pilot::Pilot;
use super::{Driver, Observation};
use crate::control::Controls;

/// Presses per second at most when the terminal has no releases: a key held down repeats
/// (X11's default repeat is 25 a second).
pub const TAP_RATE: f64 = 25.0;

/// A person driving the expert's line with the keys.
pub struct KeyPerson {
    expert: Pilot,
    keys: Keys,
    period: f64,
    since_tap: [f64; 4],
    presses: u64,
}

impl KeyPerson {
    pub fn new(expert: Pilot, mode: KeyMode, period: f64) -> Self {
        Self {
            expert,
            keys: Keys::new(mode),
            period,
            since_tap: [f64::INFINITY; 4],
            presses: 0,
        }
    }

    /// Key presses so far (taps in step mode, holds begun in hold mode).
    pub fn presses(&self) -> u64 {
        self.presses
    }

    fn set(&mut self, key: DriveKey, down: bool) {
        let i = key as usize;
        match self.keys.mode() {
            KeyMode::Hold => {
                if down && !self.keys.is_held(key) {
                    self.presses += 1;
                    self.keys.press(key);
                } else if !down {
                    self.keys.release(key);
                }
            }
            KeyMode::Step => {
                if down && self.since_tap[i] >= 1.0 / TAP_RATE {
                    self.presses += 1;
                    self.since_tap[i] = 0.0;
                    self.keys.press(key);
                }
            }
        }
    }
}

impl Driver for KeyPerson {
    fn act(&mut self, obs: &Observation) -> Controls {
        let want = self.expert.act(obs);
        for t in &mut self.since_tap {
            *t += self.period;
        }
        let speed = obs.state.speed();
        let wheel = self.keys.controls(speed);
        // Held while the wheel is more than half a period's turn short of where it should be.
        let band = 0.5 * self.keys.steer_step(self.period, speed);
        let short = want.steer - wheel.steer;
        self.set(DriveKey::Left, short > band);
        self.set(DriveKey::Right, short < -band);
        let pedal_band = 0.5 * self.keys.pedal_step(self.period);
        let braking = want.brake > wheel.brake + pedal_band;
        let accelerating = want.throttle > wheel.throttle + pedal_band && want.brake <= 0.0;
        match self.keys.mode() {
            KeyMode::Hold => {
                self.set(DriveKey::Down, braking);
                self.set(DriveKey::Up, accelerating);
            }
            KeyMode::Step => {
                // No release to send: the space bar lets a pedal go that is too far in.
                let too_far = wheel.brake > want.brake + pedal_band
                    || wheel.throttle > want.throttle + pedal_band;
                if too_far {
                    self.keys.release_pedals();
                }
                self.set(DriveKey::Down, braking);
                self.set(DriveKey::Up, accelerating);
            }
        }
        self.keys.tick(self.period, speed)
    }

    fn reset(&mut self) {
        self.expert.reset();
        self.keys.clear();
        self.since_tap = [f64::INFINITY; 4];
    }
}
