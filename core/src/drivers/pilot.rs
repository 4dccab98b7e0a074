//! The path-tracking pilot: curvature feed-forward with a second-order correction of lateral
//! and heading error toward the racing line, and a force-based speed controller toward the
//! speed profile. With [`HumanErrors::NONE`] it is the expert; the
//! simulated students are the same pilot with reaction delay, short preview, steering gain
//! error, low-frequency swinging, pedal timidity or aggression, braking point errors and noise.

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
    /// Throttle: fraction of the expert's speed the driver accelerates toward (under 1:
    /// timid on the straights).
    pub speed_confidence: f64,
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
        throttle_anticipation: 0.0,
        throttle_gain: 1.0,
        throttle_max: 1.0,
        throttle_noise: 0.0,
        corner_confidence: 1.0,
        brake_point_error: 0.0,
        brake_gain: 1.0,
        brake_noise: 0.0,
    };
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
}

impl Pilot {
    pub fn new(plan: Arc<RacePlan>, car: VehicleParams, errors: HumanErrors, seed: u64) -> Self {
        let mut pilot = Self {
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
        let offset = self.wander + swing;

        // Steering: the line's curvature ahead (feed-forward) plus a second-order correction
        // of lateral and heading error, turned into a yaw rate and then a wheel angle.
        let v_ctl = v.max(3.0);
        let ahead = path.pose_at(proj.s + e.preview_time * v);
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
        let force_for = |confidence: f64, shift: f64| {
            let at = |s: f64| confidence * plan.speed_at(s + shift);
            let v_now = at(proj.s);
            let v_ahead = at(proj.s + preview);
            let accel =
                (v_ahead * v_ahead - v * v) / (2.0 * preview) + self.gains.speed_gain * (v_now - v);
            self.car.mass * accel
                + self.car.drag(v)
                + self.car.rolling_resistance * self.car.mass * G
        };
        let braking = force_for(e.corner_confidence, -e.brake_point_error);
        let (throttle, brake) = if braking < 0.0 {
            (0.0, -braking / self.car.full_brake_force())
        } else {
            let pulling = force_for(e.speed_confidence, e.throttle_anticipation).max(0.0);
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
