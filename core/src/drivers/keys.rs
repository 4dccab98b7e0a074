//! The keyboard as a person drives with it: keys held and let go become a steering wheel and
//! two pedals. Pure and per second (the same feel at 20 and 60 Hz), shared by the input
//! process and the scripted person who measures it ([`super::key_person`]).
//!
//! Two modes, because terminals differ:
//!
//! - **Hold** (the terminal reports key releases: the kitty keyboard protocol of kitty, foot,
//!   WezTerm, Ghostty and recent Alacritty). A held arrow turns the wheel at
//!   [`HoldRates::steer`] toward that side; let go, the wheel returns to the centre at
//!   [`HoldRates::centre`], as a real wheel's self-aligning torque brings it back. Up and Down
//!   press their pedal in over [`HoldRates::pedal_in`] and let it out faster when released.
//!   Holding both pedals brakes (the brake wins).
//!
//! In both modes the wheel is speed-sensitive, as racing games make it for keys and pads: the
//! command is the wheel times [`steer_authority`], full lock up to [`FULL_LOCK_SPEED`] and
//! `(FULL_LOCK_SPEED / v)^2` of it above (a car's steering for a given grip falls with the
//! square of the speed). Without it, a wheel that moves in steps of a tick at 150 km/h swings
//! further than the whole steering the corner needs.
//! - **Step** (presses only, with the terminal's auto-repeat while a key is held). Each press
//!   of an arrow turns the wheel by [`STEER_STEP`] (2.8 degrees of the 70-degree lock) and the
//!   wheel drifts back at [`STEP_RETURN`] per second; each press of a pedal key adds a quarter.
//!   A tap used to turn 7 degrees and be gone in a quarter second, so that tapping through a
//!   hairpin wound the wheel to full lock.

use crate::control::Controls;

/// A key the driving model knows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DriveKey {
    Left,
    Right,
    Up,
    Down,
}

impl DriveKey {
    fn index(self) -> usize {
        match self {
            Self::Left => 0,
            Self::Right => 1,
            Self::Up => 2,
            Self::Down => 3,
        }
    }
}

/// How the terminal reports keys.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KeyMode {
    /// Presses and releases: keys are held.
    Hold,
    /// Presses (and auto-repeat) only: keys step.
    Step,
}

/// Rates of the hold mode, in full travel per second.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoldRates {
    /// The wheel's turn while an arrow is held (1.5: full lock in 0.67 s).
    pub steer: f64,
    /// The wheel's return to the centre when no arrow is held (2.5: from full lock in 0.4 s).
    pub centre: f64,
    /// A pedal pressed in (2: full in half a second). Faster pedals, pressed and let go as a
    /// key allows, rock the car at speed: the scripted person spun at 4 and 8.
    pub pedal_in: f64,
    /// A pedal let out (3: released in a third of a second).
    pub pedal_out: f64,
}

impl Default for HoldRates {
    fn default() -> Self {
        Self {
            steer: 1.5,
            centre: 2.5,
            pedal_in: 2.0,
            pedal_out: 3.0,
        }
    }
}

/// The speed (m/s, 72 km/h) up to which the keys have full lock.
pub const FULL_LOCK_SPEED: f64 = 20.0;

/// The share of full lock the keys' wheel commands at `speed` (m/s).
pub fn steer_authority(speed: f64) -> f64 {
    let v = speed.abs();
    if v <= FULL_LOCK_SPEED {
        1.0
    } else {
        (FULL_LOCK_SPEED / v).powi(2)
    }
}

/// One press of an arrow in step mode, as a share of full lock (2.8 degrees of 70).
pub const STEER_STEP: f64 = 0.04;
/// The wheel's drift back to the centre in step mode, full lock per second.
pub const STEP_RETURN: f64 = 0.3;
/// One press of a pedal key in step mode.
pub const PEDAL_STEP: f64 = 0.25;

/// The wheel and pedals the keys have made.
#[derive(Debug, Clone, PartialEq)]
pub struct Keys {
    mode: KeyMode,
    rates: HoldRates,
    held: [bool; 4],
    steer: f64,
    throttle: f64,
    brake: f64,
}

impl Keys {
    pub fn new(mode: KeyMode) -> Self {
        Self {
            mode,
            rates: HoldRates::default(),
            held: [false; 4],
            steer: 0.0,
            throttle: 0.0,
            brake: 0.0,
        }
    }

    pub fn mode(&self) -> KeyMode {
        self.mode
    }

    /// A key goes down (or repeats).
    pub fn press(&mut self, key: DriveKey) {
        match self.mode {
            KeyMode::Hold => self.held[key.index()] = true,
            KeyMode::Step => match key {
                DriveKey::Left => self.steer = (self.steer + STEER_STEP).min(1.0),
                DriveKey::Right => self.steer = (self.steer - STEER_STEP).max(-1.0),
                DriveKey::Up => {
                    self.throttle = (self.throttle + PEDAL_STEP).min(1.0);
                    self.brake = 0.0;
                }
                DriveKey::Down => {
                    self.brake = (self.brake + PEDAL_STEP).min(1.0);
                    self.throttle = 0.0;
                }
            },
        }
    }

    /// A key comes up (hold mode; step mode never hears one).
    pub fn release(&mut self, key: DriveKey) {
        self.held[key.index()] = false;
    }

    pub fn is_held(&self, key: DriveKey) -> bool {
        self.held[key.index()]
    }

    /// Both pedals off at once (the space bar), and in hold mode the pedal keys let go.
    pub fn release_pedals(&mut self) {
        self.throttle = 0.0;
        self.brake = 0.0;
        self.held[DriveKey::Up.index()] = false;
        self.held[DriveKey::Down.index()] = false;
    }

    /// Everything back to rest (a new run).
    pub fn clear(&mut self) {
        *self = Self {
            rates: self.rates,
            ..Self::new(self.mode)
        };
    }

    /// The command for a period of `dt` seconds with the car at `speed` (m/s): in hold mode the
    /// keys held move the wheel and pedals over the period first (a press is felt in the tick
    /// it arrives in); in step mode the command is what the presses made, and the wheel then
    /// drifts back.
    pub fn tick(&mut self, dt: f64, speed: f64) -> Controls {
        match self.mode {
            KeyMode::Hold => {
                self.hold_step(dt);
                self.controls(speed)
            }
            KeyMode::Step => {
                let c = self.controls(speed);
                self.steer = toward(self.steer, 0.0, STEP_RETURN * dt);
                c
            }
        }
    }

    /// The command the keys give now at `speed`, without moving anything.
    pub fn controls(&self, speed: f64) -> Controls {
        Controls {
            steer: self.steer * steer_authority(speed),
            throttle: self.throttle,
            brake: self.brake,
        }
    }

    /// How far one period of `dt` presses a pedal in, at most.
    pub fn pedal_step(&self, dt: f64) -> f64 {
        match self.mode {
            KeyMode::Hold => self.rates.pedal_in * dt,
            KeyMode::Step => PEDAL_STEP,
        }
    }

    /// How far one period of `dt` moves the command's steering at `speed`, at most.
    pub fn steer_step(&self, dt: f64, speed: f64) -> f64 {
        let wheel = match self.mode {
            KeyMode::Hold => self.rates.steer * dt,
            KeyMode::Step => STEER_STEP,
        };
        wheel * steer_authority(speed)
    }

    fn hold_step(&mut self, dt: f64) {
        let r = self.rates;
        let side = self.held[0] as i8 - self.held[1] as i8;
        self.steer = match side {
            0 => toward(self.steer, 0.0, r.centre * dt),
            s => {
                let target = f64::from(s);
                // Turning back through the centre is helped by the wheel's own return.
                let rate = if self.steer * target < 0.0 {
                    r.steer + r.centre
                } else {
                    r.steer
                };
                toward(self.steer, target, rate * dt)
            }
        };
        let braking = self.held[3];
        let accelerating = self.held[2] && !braking;
        self.brake = pedal(self.brake, braking, r, dt);
        self.throttle = pedal(self.throttle, accelerating, r, dt);
    }
}

fn pedal(value: f64, pressed: bool, r: HoldRates, dt: f64) -> f64 {
    if pressed {
        toward(value, 1.0, r.pedal_in * dt)
    } else {
        toward(value, 0.0, r.pedal_out * dt)
    }
}

/// `from` moved toward `to` by at most `step`.
fn toward(from: f64, to: f64, step: f64) -> f64 {
    if (to - from).abs() <= step {
        to
    } else {
        from + step * (to - from).signum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT: f64 = 0.05;

    #[test]
    fn a_held_arrow_turns_the_wheel_at_its_rate_and_it_returns_when_let_go() {
        let mut k = Keys::new(KeyMode::Hold);
        k.press(DriveKey::Left);
        let first = k.tick(DT, 0.0).steer;
        assert!(
            (first - 1.5 * DT).abs() < 1e-12,
            "felt in the tick: {first}"
        );
        let c = (0..9).map(|_| k.tick(DT, 0.0)).last().unwrap();
        assert!((c.steer - 0.75).abs() < 1e-12, "half a second: {}", c.steer);
        k.release(DriveKey::Left);
        let back = (0..6).map(|_| k.tick(DT, 0.0)).last().unwrap();
        assert_eq!(back.steer, 0.0, "0.75 back in 0.3 s at 2.5/s");
        // Holding Right against a left wheel is helped by the return.
        k.press(DriveKey::Left);
        k.tick(0.2, 0.0);
        k.release(DriveKey::Left);
        k.press(DriveKey::Right);
        let s = k.tick(0.05, 0.0).steer;
        assert!((s - (0.3 - 4.0 * 0.05)).abs() < 1e-12, "{s}");
    }

    #[test]
    fn the_same_hold_gives_the_same_wheel_at_20_and_60_hz() {
        let mut slow = Keys::new(KeyMode::Hold);
        let mut fast = Keys::new(KeyMode::Hold);
        slow.press(DriveKey::Right);
        fast.press(DriveKey::Right);
        let a = (0..4).map(|_| slow.tick(0.05, 0.0)).last().unwrap();
        let b = (0..12).map(|_| fast.tick(0.05 / 3.0, 0.0)).last().unwrap();
        assert!((a.steer - b.steer).abs() < 1e-9, "{} {}", a.steer, b.steer);
    }

    #[test]
    fn the_wheel_has_full_lock_in_slow_corners_and_less_at_speed() {
        assert_eq!(steer_authority(FULL_LOCK_SPEED), 1.0);
        assert!((steer_authority(2.0 * FULL_LOCK_SPEED) - 0.25).abs() < 1e-12);
        let mut k = Keys::new(KeyMode::Hold);
        k.press(DriveKey::Left);
        k.tick(1.0, 0.0);
        assert_eq!(k.controls(FULL_LOCK_SPEED).steer, 1.0);
        assert!((k.controls(4.0 * FULL_LOCK_SPEED).steer - 1.0 / 16.0).abs() < 1e-12);
        let at_twice = k.steer_step(0.05, 2.0 * FULL_LOCK_SPEED);
        assert!((at_twice - 1.5 * 0.05 / 4.0).abs() < 1e-12);
    }

    #[test]
    fn pedals_press_in_let_out_and_the_brake_wins() {
        let mut k = Keys::new(KeyMode::Hold);
        k.press(DriveKey::Up);
        assert_eq!(k.tick(0.25, 0.0).throttle, 0.5, "half in a quarter second");
        assert_eq!(k.tick(0.25, 0.0).throttle, 1.0);
        k.press(DriveKey::Down);
        let c = k.tick(0.25, 0.0);
        assert_eq!((c.throttle, c.brake), (0.25, 0.5), "the brake wins");
        k.release(DriveKey::Down);
        k.release(DriveKey::Up);
        let c = k.tick(0.25, 0.0);
        assert_eq!((c.throttle, c.brake), (0.0, 0.0), "let out at 3 a second");
        k.press(DriveKey::Up);
        k.tick(0.1, 0.0);
        k.release_pedals();
        assert_eq!(k.tick(DT, 0.0).throttle, 0.0, "space lets both go");
    }

    #[test]
    fn steps_are_small_and_the_wheel_drifts_back() {
        let mut k = Keys::new(KeyMode::Step);
        k.press(DriveKey::Left);
        let c = k.tick(DT, 0.0);
        assert_eq!(c.steer, STEER_STEP, "2.8 degrees a tap");
        // A tap is gone in 0.04 / 0.3 = 0.13 s.
        let c = (0..2).map(|_| k.tick(DT, 0.0)).last().unwrap();
        assert!(c.steer > 0.0 && c.steer < STEER_STEP, "{}", c.steer);
        assert_eq!(k.tick(DT, 0.0).steer, 0.0);
        // Taps at 7.5 a second for three seconds: not full lock.
        let mut k = Keys::new(KeyMode::Step);
        for t in 0..60 {
            if t % 3 == 0 {
                k.press(DriveKey::Right);
            }
            k.tick(DT, 0.0);
        }
        let s = k.tick(DT, 0.0).steer;
        assert!(s > -0.5, "tapping a hairpin winds {s} of lock");
        k.press(DriveKey::Up);
        k.press(DriveKey::Up);
        assert_eq!(k.tick(DT, 0.0).throttle, 0.5);
        k.press(DriveKey::Down);
        let c = k.tick(DT, 0.0);
        assert_eq!((c.throttle, c.brake), (0.0, 0.25));
        k.release(DriveKey::Down);
        assert_eq!(k.tick(DT, 0.0).brake, 0.25, "step mode hears no release");
    }
}
