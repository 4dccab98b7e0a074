//! The path-tracking pilot: curvature feed-forward with a second-order correction of lateral
//! and heading error toward the racing line, and a force-based speed controller toward the
//! speed profile. With [`HumanErrors::NONE`] it is the expert; the simulated students are the
//! same pilot with a driver's faults, each belonging to one channel and visible corner by
//! corner to anyone who watches the car (issue 23): a line offset and a turn-in early or late
//! (steering), over- or under-correction, a braking point early or late and a pressure too
//! light or too hard (braking), a throttle picked up late or early, squeezed timidly or
//! stamped, and lift-offs mid-corner (throttle). Which way a fault goes changes from corner to
//! corner (a smooth seeded function of the station, [`CornerVariation`]) around the student's
//! own bias, the same on every lap. Motor noise is a person's: low-pass (a 0.3 s time
//! constant, under 1 Hz), not tick-to-tick jitter, so a weak channel shows as faults a coach
//! can name, not as noise only a reader of the simulator could see.

use crate::control::Controls;
use crate::drivers::{Driver, Observation};
use crate::expert::RacePlan;
use crate::geom::wrap_angle;
use crate::vehicle::{G, VehicleParams};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal, Uniform};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Largest road-wheel angle (rad) the yaw-rate feedback adds to the geometric steering angle.
const MAX_COUNTER_STEER: f64 = 0.1;

/// Largest angle (rad) at which the pilot heads back toward the line when far from it.
const MAX_INTERCEPT_ANGLE: f64 = 0.6;

/// Longest reaction delay the pilot can model (ticks of 0.05 s).
pub const MAX_DELAY_TICKS: usize = 15;

/// Every way a human departs from the expert, grouped by the channel that makes the error.
/// Zero errors and unit gains give the expert.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HumanErrors {
    /// Ticks between seeing and acting, per channel: the steering wheel, the throttle pedal
    /// and the brake pedal each lag by their own.
    pub steer_delay_ticks: usize,
    pub throttle_delay_ticks: usize,
    pub brake_delay_ticks: usize,
    /// How far ahead the driver reads the line's curvature, in seconds of travel.
    pub preview_time: f64,
    /// Multiplies the lateral and heading correction (over 1: over-correcting).
    pub steer_gain: f64,
    /// Amplitude (m) and period (s) of the slow side-to-side "swinging" around the line.
    pub swing_amplitude: f64,
    pub swing_period: f64,
    /// Standard deviation (m) of a slowly wandering offset from the line (4 s correlation).
    pub line_wander: f64,
    /// Standard deviation of white noise on the steering command.
    pub steer_noise: f64,
    /// Throttle: the top speed the driver dares, as a fraction of the plan's highest speed
    /// (under 1: timid on the fast straights only).
    pub speed_confidence: f64,
    /// Throttle: the fraction of the plan's speed the driver accelerates toward everywhere (a
    /// demonstration lap's pace, a little off the expert's plan).
    pub pace: f64,
    /// Throttle: metres early the driver accelerates toward the speed ahead (positive: on the
    /// throttle before the apex, which runs a front-wheel-drive car wide).
    pub throttle_anticipation: f64,
    /// Multiplies the throttle, and caps it.
    pub throttle_gain: f64,
    pub throttle_max: f64,
    pub throttle_noise: f64,
    /// Brake: fraction of the expert's corner speed the driver brakes down to (over 1: into
    /// the corner too fast).
    pub corner_confidence: f64,
    /// Metres the driver brakes after the expert would (negative: early).
    pub brake_point_error: f64,
    /// Multiplies the brake pressure.
    pub brake_gain: f64,
    pub brake_noise: f64,
    /// Steering, per corner: amplitude (m) of a systematic offset from the line that changes
    /// with the corner (wide here, tight there), and (m) of reading the curvature early
    /// (turning in early, an early apex) or late.
    pub line_offset: f64,
    pub turn_in_error: f64,
    /// Braking, per corner: how far (m) the braking point moves about `brake_point_error`.
    pub brake_point_spread: f64,
    /// Throttle, per corner: how far (m) the pick-up moves about `throttle_anticipation`.
    pub pickup_spread: f64,
    /// Throttle: the fastest the foot presses (full travel per second; timid students
    /// squeeze). The expert's is far beyond anything a tick asks.
    pub throttle_rate: f64,
    /// Throttle: lift-offs per second while cornering on the throttle (each 0.4 s long).
    pub lift_rate: f64,
    /// A person's motor noise per channel (steer, throttle, brake): the standard deviation of
    /// a low-pass (0.3 s) disturbance of the command.
    pub motor_noise: [f64; 3],
    /// The hands' time constant (s): a first-order low-pass on the steering command, a
    /// person's steering bandwidth (0.1 s is a 1.6 Hz corner). Zero: the expert's hands.
    pub hands_tau: f64,
}

impl HumanErrors {
    /// The expert: no errors.
    pub const NONE: HumanErrors = HumanErrors {
        steer_delay_ticks: 0,
        throttle_delay_ticks: 0,
        brake_delay_ticks: 0,
        preview_time: 0.3,
        steer_gain: 1.0,
        swing_amplitude: 0.0,
        swing_period: 8.0,
        line_wander: 0.0,
        steer_noise: 0.0,
        speed_confidence: 1.0,
        pace: 1.0,
        throttle_anticipation: 0.0,
        throttle_gain: 1.0,
        throttle_max: 1.0,
        throttle_noise: 0.0,
        corner_confidence: 1.0,
        brake_point_error: 0.0,
        brake_gain: 1.0,
        brake_noise: 0.0,
        line_offset: 0.0,
        turn_in_error: 0.0,
        brake_point_spread: 0.0,
        pickup_spread: 0.0,
        throttle_rate: 1000.0,
        lift_rate: 0.0,
        motor_noise: [0.0; 3],
        hands_tau: 0.0,
    };
}

/// The time constant (s) of a person's motor noise: a first-order low-pass, so its power lies
/// under about 1 Hz (a person's steering bandwidth is 1-2 Hz).
pub const MOTOR_NOISE_TAU: f64 = 0.3;

/// How long (s) a lift-off lasts.
const LIFT_SECONDS: f64 = 0.4;

/// Lateral acceleration (m/s^2) above which the car is cornering (where lift-offs happen).
const CORNERING: f64 = 4.0;

/// A smooth seeded function of the station with unit variance and corner-scale wavelengths
/// (170, 290 and 470 m): which way a student's fault goes at each corner. The same student
/// makes the same fault at the same corner on every lap; a different corner, a different one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CornerVariation {
    phases: [f64; 3],
}

impl CornerVariation {
    const WAVELENGTHS: [f64; 3] = [170.0, 290.0, 470.0];

    pub fn seeded(rng: &mut ChaCha8Rng) -> Self {
        let u = Uniform::new(-std::f64::consts::PI, std::f64::consts::PI).expect("valid range");
        Self {
            phases: [(); 3].map(|_| u.sample(rng)),
        }
    }

    /// The value at station `s`: zero mean, unit variance over a lap.
    pub fn at(&self, s: f64) -> f64 {
        let sum: f64 = Self::WAVELENGTHS
            .iter()
            .zip(&self.phases)
            .map(|(l, p)| (std::f64::consts::TAU * s / l + p).sin())
            .sum();
        sum * (2.0f64 / 3.0).sqrt()
    }
}

/// The four corner-level faults' variations: line, turn-in, braking point, pick-up.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Variations {
    line: CornerVariation,
    turn_in: CornerVariation,
    brake_point: CornerVariation,
    pickup: CornerVariation,
}

impl Variations {
    fn seeded(seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0xC0_4E25);
        Self {
            line: CornerVariation::seeded(&mut rng),
            turn_in: CornerVariation::seeded(&mut rng),
            brake_point: CornerVariation::seeded(&mut rng),
            pickup: CornerVariation::seeded(&mut rng),
        }
    }
}

/// Gains of the pilot's controllers (shared by expert and students).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PilotGains {
    /// Natural frequency (rad/s) and damping of the lateral error correction.
    pub correction_bandwidth: f64,
    pub correction_damping: f64,
    /// Counter-steer per unit of yaw-rate error (dimensionless, on the yaw-rate demand).
    pub yaw_rate_gain: f64,
    /// Speed error feedback (1/s).
    pub speed_gain: f64,
    /// Speed preview (s): the controller aims at the profile this far ahead.
    pub speed_preview: f64,
}

impl Default for PilotGains {
    fn default() -> Self {
        Self {
            correction_bandwidth: 2.5,
            correction_damping: 1.0,
            yaw_rate_gain: 1.0,
            speed_gain: 1.5,
            speed_preview: 0.6,
        }
    }
}

#[derive(Debug, Clone)]
pub struct Pilot {
    plan: Arc<RacePlan>,
    car: VehicleParams,
    understeer: f64,
    errors: HumanErrors,
    gains: PilotGains,
    seed: u64,
    rng: ChaCha8Rng,
    hint: Option<usize>,
    wander: f64,
    swing_phase: f64,
    delay: [Controls; MAX_DELAY_TICKS + 1],
    delay_head: usize,
    variations: Variations,
    /// The low-pass motor noise per channel.
    motor: [f64; 3],
    /// Seconds left of a lift-off.
    lifting: f64,
    /// The throttle decided last tick (the foot's rate limit starts from it).
    last_throttle: f64,
    /// The hands' steering (low-passed), once the first tick has set it.
    hands: Option<f64>,
    /// The plan's highest speed (m/s): what a timid throttle's cap is a share of.
    top_speed: f64,
}

impl Pilot {
    pub fn new(plan: Arc<RacePlan>, car: VehicleParams, errors: HumanErrors, seed: u64) -> Self {
        let top_speed = plan.profile.speed.iter().copied().fold(0.0, f64::max);
        let mut pilot = Self {
            top_speed,
            plan,
            understeer: car.understeer_gradient(),
            car,
            errors,
            gains: PilotGains::default(),
            seed,
            rng: ChaCha8Rng::seed_from_u64(seed),
            hint: None,
            wander: 0.0,
            swing_phase: 0.0,
            delay: [Controls::IDLE; MAX_DELAY_TICKS + 1],
            delay_head: 0,
            variations: Variations::seeded(seed),
            motor: [0.0; 3],
            lifting: 0.0,
            last_throttle: 0.0,
            hands: None,
        };
        pilot.reset();
        pilot
    }

    /// The expert: the pilot without human errors.
    pub fn expert(plan: Arc<RacePlan>, car: VehicleParams) -> Self {
        Self::new(plan, car, HumanErrors::NONE, 0)
    }

    pub fn errors(&self) -> &HumanErrors {
        &self.errors
    }

    /// Changes the errors between trials (learning), keeping the random stream.
    pub fn set_errors(&mut self, errors: HumanErrors) {
        self.errors = errors;
    }

    fn gaussian(&mut self) -> f64 {
        StandardNormal.sample(&mut self.rng)
    }

    /// The ideal command for the pilot's current intent, before pedal and steering errors.
    fn intent(&mut self, obs: &Observation) -> Controls {
        let st = obs.state;
        let e = self.errors;
        let v = st.speed();
        let pos = st.position();
        let plan = self.plan.clone();
        let path = plan.path();
        let proj = path.project(pos, self.hint);
        self.hint = Some(proj.segment);

        // Where the driver means to be: the line, plus wander and swinging.
        let dt = self.car.control_period;
        let tau = 4.0;
        if e.line_wander > 0.0 {
            let kick = self.gaussian();
            self.wander += -self.wander * dt / tau + e.line_wander * (2.0 * dt / tau).sqrt() * kick;
        }
        let swing = e.swing_amplitude
            * (std::f64::consts::TAU * obs.time / e.swing_period + self.swing_phase).sin();
        let var = self.variations;
        let offset = self.wander + swing + e.line_offset * var.line.at(proj.s);

        // Steering: the line's curvature ahead (feed-forward) plus a second-order correction
        // of lateral and heading error, turned into a yaw rate and then a wheel angle.
        let v_ctl = v.max(3.0);
        let turn_in = e.turn_in_error * var.turn_in.at(proj.s);
        let ahead = path.pose_at(proj.s + e.preview_time * v + turn_in);
        let here = path.pose_at(proj.s);
        // Side-slip only means something once the car is rolling.
        let rolling = ((v - 1.0) / 4.0).clamp(0.0, 1.0);
        let beta = rolling * st.vy.atan2(st.vx.max(0.1));
        let heading_error = wrap_angle(st.yaw + beta - here.heading);
        let lateral_error = proj.d - offset;
        let (omega, zeta) = (
            self.gains.correction_bandwidth,
            self.gains.correction_damping,
        );
        // The lateral error asks for a heading toward the line; far from it (off the track
        // after a spin) a driver heads back at a bounded angle instead of circling at full
        // lock. Near the line this is the linear law 2 zeta omega psi + omega^2 e / v.
        let intercept = (omega * lateral_error / (2.0 * zeta * v_ctl))
            .clamp(-MAX_INTERCEPT_ANGLE, MAX_INTERCEPT_ANGLE);
        let yaw_rate = v_ctl * ahead.curvature
            - e.steer_gain * 2.0 * zeta * omega * wrap_angle(heading_error + intercept);
        // Feel for the car's rotation: steer against a yaw rate that runs away from the
        // intended one (a slide the velocity direction does not show yet).
        // Counter-steer is bounded: beyond a few degrees past the geometric angle the front
        // tyres are saturated and more lock only scrubs speed.
        // The geometric angle plus what the car's understeer needs at this lateral
        // acceleration (the expert knows the car).
        let geometric =
            (self.car.wheelbase * yaw_rate / v_ctl).atan() + self.understeer * v * yaw_rate;
        let yaw_feedback = rolling * self.gains.yaw_rate_gain * (yaw_rate - st.yaw_rate);
        let wheel = ((self.car.wheelbase * (yaw_rate + yaw_feedback) / v_ctl).atan()
            + self.understeer * v * yaw_rate)
            .clamp(geometric - MAX_COUNTER_STEER, geometric + MAX_COUNTER_STEER);
        let steer = self.car.steer_for_angle(wheel, v);

        // Speed: the profile ahead, as an acceleration, turned into pedal force. The throttle
        // foot and the brake foot each read the profile their own way (the throttle's target
        // and anticipation, the brake's corner speed and braking point); the brake wins.
        let preview = (v * self.gains.speed_preview).max(2.0);
        // The brake foot scales the whole profile (a corner taken slower or faster); the
        // throttle foot caps it (a top speed the driver dares, below the expert's on the
        // long straights only), so that a timid throttle does not slow the car into every
        // corner and hide the brake foot's faults (issue 23).
        let cap = e.speed_confidence * self.top_speed;
        let force_for = |confidence: f64, shift: f64, capped: bool| {
            let at = |s: f64| {
                let v = confidence * plan.speed_at(s + shift);
                if capped { v.min(cap) } else { v }
            };
            let v_now = at(proj.s);
            let v_ahead = at(proj.s + preview);
            let accel =
                (v_ahead * v_ahead - v * v) / (2.0 * preview) + self.gains.speed_gain * (v_now - v);
            self.car.mass * accel
                + self.car.drag(v)
                + self.car.rolling_resistance * self.car.mass * G
        };
        let brake_point = e.brake_point_error + e.brake_point_spread * var.brake_point.at(proj.s);
        let braking = force_for(e.corner_confidence, -brake_point, false);
        let (throttle, brake) = if braking < 0.0 {
            (0.0, -braking / self.car.full_brake_force())
        } else {
            let pickup = e.throttle_anticipation + e.pickup_spread * var.pickup.at(proj.s);
            let pulling = force_for(e.pace, pickup, true).max(0.0);
            (
                pulling / self.car.full_drive_force(v, st.gear).max(1.0),
                0.0,
            )
        };
        Controls {
            steer,
            throttle,
            brake,
        }
    }
}

impl Driver for Pilot {
    fn act(&mut self, obs: &Observation) -> Controls {
        let ideal = self.intent(obs);
        let e = self.errors;
        let mut u = ideal;
        if e.steer_noise > 0.0 {
            u.steer += e.steer_noise * self.gaussian();
        }
        u.throttle = (u.throttle * e.throttle_gain).min(e.throttle_max);
        if e.throttle_noise > 0.0 && u.throttle > 0.0 {
            u.throttle += e.throttle_noise * self.gaussian();
        }
        u.brake *= e.brake_gain;
        if e.brake_noise > 0.0 && u.brake > 0.0 {
            u.brake += e.brake_noise * self.gaussian();
        }
        let dt = self.car.control_period;
        // The foot presses no faster than its rate; a lift-off holds it off the pedal.
        if e.throttle_rate < HumanErrors::NONE.throttle_rate {
            u.throttle = u.throttle.min(self.last_throttle + e.throttle_rate * dt);
        }
        if e.lift_rate > 0.0 {
            let lateral = (obs.state.yaw_rate * obs.state.speed()).abs();
            if self.lifting <= 0.0 && u.throttle > 0.0 && lateral > CORNERING {
                let draw: f64 = Uniform::new(0.0, 1.0)
                    .expect("valid range")
                    .sample(&mut self.rng);
                if draw < e.lift_rate * dt {
                    self.lifting = LIFT_SECONDS;
                }
            }
            if self.lifting > 0.0 {
                u.throttle = 0.0;
                self.lifting -= dt;
            }
        }
        self.last_throttle = u.throttle.clamp(0.0, 1.0);
        // A person's motor noise: low-pass, on the pedal only while it is pressed.
        for (k, sd) in e.motor_noise.into_iter().enumerate() {
            if sd > 0.0 {
                let kick = self.gaussian();
                let a = dt / MOTOR_NOISE_TAU;
                self.motor[k] += -self.motor[k] * a + sd * (2.0 * a).sqrt() * kick;
            }
        }
        if e.hands_tau > 0.0 {
            let a = dt / (e.hands_tau + dt);
            let held = self.hands.unwrap_or(u.steer);
            u.steer = held + a * (u.steer - held);
            self.hands = Some(u.steer);
        }
        u.steer += self.motor[0];
        if u.throttle > 0.0 {
            u.throttle += self.motor[1];
        }
        if u.brake > 0.0 {
            u.brake += self.motor[2];
        }
        let u = u.clamped();
        // Reaction delay: each channel acts on what was decided its delay ago.
        let slots = MAX_DELAY_TICKS + 1;
        self.delay[self.delay_head] = u;
        let past = |ticks: usize| {
            self.delay[(self.delay_head + slots - ticks.min(MAX_DELAY_TICKS)) % slots]
        };
        let out = Controls {
            steer: past(e.steer_delay_ticks).steer,
            throttle: past(e.throttle_delay_ticks).throttle,
            brake: past(e.brake_delay_ticks).brake,
        };
        self.delay_head = (self.delay_head + 1) % slots;
        out
    }

    fn reset(&mut self) {
        self.hint = None;
        self.wander = 0.0;
        self.motor = [0.0; 3];
        self.lifting = 0.0;
        self.last_throttle = 0.0;
        self.hands = None;
        self.delay = [Controls::IDLE; MAX_DELAY_TICKS + 1];
        self.delay_head = 0;
        self.swing_phase = if self.errors.swing_amplitude > 0.0 {
            let mut phase_rng = ChaCha8Rng::seed_from_u64(self.seed ^ 0x5157_1A6E);
            Uniform::new(-std::f64::consts::PI, std::f64::consts::PI)
                .expect("valid range")
                .sample(&mut phase_rng)
        } else {
            0.0
        };
    }
}
