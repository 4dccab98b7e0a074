//! A dynamic single-track (bicycle) car: Pacejka lateral tyres on a friction circle,
//! longitudinal load transfer, drag, rolling resistance, grade, an engine with an automatic
//! gearbox, brakes, and a speed-dependent steering ratio. Fixed control period with substeps;
//! the same inputs give bit-identical outputs.

pub mod params;
pub mod tyre;

use crate::control::{ControlGuard, Controls};
use crate::geom::Vec2;
pub use params::VehicleParams;
use serde::Serialize;

/// Standard gravity (m/s^2).
pub const G: f64 = 9.81;
/// The control period of the study (s): CARLA's fixed step, 20 Hz.
pub const CONTROL_PERIOD: f64 = 0.05;
/// Below this total speed the tyre model blends into kinematic steering, where slip angles
/// are ill-defined (m/s). Total, not forward: a car sliding sideways at speed is not at
/// walking pace, and its tyres, not the blend, must take its lateral velocity away.
const KINEMATIC_BELOW: f64 = 3.0;
/// Below this total speed a car rolling backwards stops (m/s): there is no reverse gear, so
/// backward motion only comes from a spin or a slide, and ends when it has nearly died out.
const BACKWARD_STOP_BELOW: f64 = 0.3;

/// What the car stands on this period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ground {
    pub mu: f64,
    pub rolling_resistance: f64,
    /// dz/ds along the car's heading, positive uphill.
    pub grade: f64,
}

impl Ground {
    pub fn asphalt(params: &VehicleParams) -> Self {
        Ground {
            mu: params.mu_asphalt,
            rolling_resistance: params.rolling_resistance,
            grade: 0.0,
        }
    }

    pub fn grass(params: &VehicleParams) -> Self {
        Ground {
            mu: params.mu_grass,
            rolling_resistance: params.rolling_resistance + params.rolling_resistance_grass,
            grade: 0.0,
        }
    }
}

/// The car's state. Velocities are in the body frame (x forward, y left).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct VehicleState {
    pub x: f64,
    pub y: f64,
    pub yaw: f64,
    pub vx: f64,
    pub vy: f64,
    pub yaw_rate: f64,
    /// Gear index into `VehicleParams::gear_ratios` (0 = first).
    pub gear: usize,
    pub rpm: f64,
    /// Longitudinal and lateral acceleration in the body frame (m/s^2), from the forces.
    pub ax: f64,
    pub ay: f64,
    /// Road-wheel angle applied this period (rad).
    pub wheel_angle: f64,
}

impl VehicleState {
    /// At rest at a pose.
    pub fn at_rest(position: Vec2, yaw: f64) -> Self {
        Self {
            x: position.x,
            y: position.y,
            yaw,
            vx: 0.0,
            vy: 0.0,
            yaw_rate: 0.0,
            gear: 0,
            rpm: 0.0,
            ax: 0.0,
            ay: 0.0,
            wheel_angle: 0.0,
        }
    }

    pub fn position(&self) -> Vec2 {
        Vec2::new(self.x, self.y)
    }

    pub fn speed(&self) -> f64 {
        self.vx.hypot(self.vy)
    }

    /// World-frame velocity.
    pub fn velocity(&self) -> Vec2 {
        let (s, c) = self.yaw.sin_cos();
        Vec2::new(self.vx * c - self.vy * s, self.vx * s + self.vy * c)
    }
}

/// The car: parameters, state and the input guard.
#[derive(Debug, Clone)]
pub struct Vehicle {
    params: VehicleParams,
    state: VehicleState,
    guard: ControlGuard,
}

impl Vehicle {
    pub fn new(params: VehicleParams, state: VehicleState) -> Self {
        Self {
            params,
            state,
            guard: ControlGuard::default(),
        }
    }

    pub fn params(&self) -> &VehicleParams {
        &self.params
    }

    pub fn state(&self) -> &VehicleState {
        &self.state
    }

    /// Puts the car somewhere else (trial reset), keeping parameters and the input count.
    pub fn reset(&mut self, state: VehicleState) {
        self.state = state;
    }

    /// Commands that were rejected for a non-finite channel.
    pub fn rejected_inputs(&self) -> u64 {
        self.guard.rejected()
    }

    /// Advances one control period with one command (clamped, NaN replaced by the last good).
    /// Returns the command actually applied.
    pub fn step(&mut self, raw: Controls, ground: Ground) -> Controls {
        let u = self.guard.accept(raw);
        let n = self.params.substeps.max(1);
        let dt = self.params.control_period / n as f64;
        self.shift_gear(u.throttle);
        for _ in 0..n {
            self.substep(u, ground, dt);
        }
        self.state.rpm = self.params.rpm_at(self.state.vx.max(0.0), self.state.gear);
        u
    }

    /// Automatic gearbox: up at the shift speed, down when the engine would bog (or on
    /// kick-down when the lower gear pulls harder and stays below the upshift speed).
    fn shift_gear(&mut self, throttle: f64) {
        let p = &self.params;
        let v = self.state.vx.max(0.0);
        let g = self.state.gear;
        let top = p.gear_ratios.len() - 1;
        if g < top && p.rpm_at(v, g) > p.upshift_rpm {
            self.state.gear = g + 1;
        } else if g > 0 {
            let lower_rpm = p.rpm_at(v, g - 1);
            let bogging = p.rpm_at(v, g) < p.downshift_rpm;
            let kick_down =
                throttle > 0.9 && p.full_drive_force(v, g - 1) > p.full_drive_force(v, g) * 1.05;
            if (bogging || kick_down) && lower_rpm < p.upshift_rpm * 0.95 {
                self.state.gear = g - 1;
            }
        }
    }

    fn substep(&mut self, u: Controls, ground: Ground, dt: f64) {
        let p = &self.params;
        let s = &mut self.state;
        let (a, b, l) = (p.a(), p.b(), p.wheelbase);
        let m = p.mass;
        let speed = s.vx.hypot(s.vy);
        let delta = p.wheel_angle(u.steer, speed);
        s.wheel_angle = delta;

        // Axle loads with longitudinal load transfer from the last acceleration.
        let transfer = m * s.ax * p.com_height / l;
        let weight = m * G;
        let fz_front = (weight * b / l - transfer).max(0.05 * weight);
        let fz_rear = (weight * a / l + transfer).max(0.05 * weight);

        // Engine and brakes at the wheels.
        let rpm = p.rpm_at(s.vx.max(0.0), s.gear);
        let crank = u.throttle * p.full_torque(rpm)
            - (1.0 - u.throttle) * (p.engine_brake.0 + p.engine_brake.1 * rpm);
        let moving = s.vx > 0.0;
        // Backwards at speed (a spin): the brakes and resistances act forwards.
        let sliding_back = s.vx < 0.0 && speed >= BACKWARD_STOP_BELOW;
        let crank = if moving { crank } else { crank.max(0.0) };
        let ratio = p.gear_ratios[s.gear] * p.final_ratio;
        let mut drive = crank * ratio * p.driveline_efficiency / p.wheel_radius;
        let mut brake = u.brake * p.full_brake_force();
        if sliding_back {
            brake = -brake;
        } else if !moving {
            // At a standstill the brakes hold the car against the engine; they cannot push it
            // backwards.
            drive = (drive - brake).max(0.0);
            brake = 0.0;
        }
        let (drive_front, drive_rear) = if p.front_wheel_drive {
            (drive, 0.0)
        } else {
            (0.0, drive)
        };
        // Electronic brake-force distribution: the rear never takes more than its share of the
        // load, so the rear axle does not lock first under heavy load transfer.
        let bias_front = p.brake_bias_front.max(fz_front / (fz_front + fz_rear));
        let demand_front = drive_front - brake * bias_front;
        let demand_rear = drive_rear - brake * (1.0 - bias_front);

        // Slip angles, pure lateral forces, and their combination with the longitudinal ones.
        // Each is the angle of the contact patch's velocity in its wheel's frame, against the
        // wheel's rolling speed whichever way it rolls, so a tyre sliding backwards or sideways
        // still pushes against its lateral velocity.
        let (sin_d, cos_d) = delta.sin_cos();
        let vy_front = s.vy + a * s.yaw_rate;
        let along_front = s.vx * cos_d + vy_front * sin_d;
        let across_front = vy_front * cos_d - s.vx * sin_d;
        let alpha_f = across_front.atan2(along_front.abs().max(0.5));
        let alpha_r = (s.vy - b * s.yaw_rate).atan2(s.vx.abs().max(0.5));
        let (mu_f, mu_r) = (ground.mu * fz_front, ground.mu * fz_rear);
        let shape = |fz: f64, factor: f64| {
            let (b, c, e) = p.pacejka;
            (b * factor * (p.nominal_axle_load / fz).sqrt(), c, e)
        };
        let (fx_f, fy_f) = tyre::friction_circle(
            demand_front,
            tyre::lateral_force(alpha_f, mu_f, shape(fz_front, 1.0)),
            mu_f,
        );
        let (fx_r, fy_r) = tyre::friction_circle(
            demand_rear,
            tyre::lateral_force(alpha_r, mu_r, shape(fz_rear, p.rear_cornering_factor)),
            mu_r,
        );

        // Resistances act against the motion only while moving.
        let resist = if moving || sliding_back {
            (p.drag(s.vx) + ground.rolling_resistance * weight) * s.vx.signum()
        } else {
            0.0
        };
        let grade_force = weight * ground.grade.atan().sin();

        // At walking pace slip angles are meaningless and the kinematic blend below sets the
        // lateral motion; the tyres' lateral forces must not brake the car there.
        let lateral_weight = (speed / KINEMATIC_BELOW).clamp(0.0, 1.0).powi(2);
        let (fy_f, fy_r) = (fy_f * lateral_weight, fy_r * lateral_weight);
        // At walking pace the tyres hold the car on its kinematic circle, so the front axle's
        // drive pushes it along that circle, not only by its component along the body (at
        // full lock from rest that component alone cannot beat the grass's resistance).
        let front_along =
            lateral_weight * (fx_f * cos_d - fy_f * sin_d) + (1.0 - lateral_weight) * fx_f;
        let fx = front_along + fx_r - resist - grade_force;
        let fy = fx_f * sin_d + fy_f * cos_d + fy_r;
        let mz = a * (fx_f * sin_d + fy_f * cos_d) - b * fy_r;

        s.ax = fx / m;
        s.ay = fy / m;
        s.vx += dt * (fx / m + s.vy * s.yaw_rate);
        s.vy += dt * (fy / m - s.vx * s.yaw_rate);
        s.yaw_rate += dt * mz / p.yaw_inertia;
        let speed = s.vx.hypot(s.vy);
        if s.vx <= 0.0 && speed < BACKWARD_STOP_BELOW {
            // No reverse gear: a car braked or rolled back to a stop stays stopped; one that
            // spun keeps rolling backwards until it has nearly stopped.
            s.vx = 0.0;
            s.ax = s.ax.max(0.0);
        }
        // Kinematic steering at walking pace, blended in smoothly.
        if speed < KINEMATIC_BELOW {
            let w = (speed / KINEMATIC_BELOW).powi(2);
            let r_kin = s.vx * delta.tan() / l;
            let vy_kin = r_kin * b;
            s.yaw_rate = w * s.yaw_rate + (1.0 - w) * r_kin;
            s.vy = w * s.vy + (1.0 - w) * vy_kin;
        }
        s.yaw += s.yaw_rate * dt;
        let (sin_y, cos_y) = s.yaw.sin_cos();
        s.x += (s.vx * cos_y - s.vy * sin_y) * dt;
        s.y += (s.vx * sin_y + s.vy * cos_y) * dt;
    }
}
