//! The car: the paper's appendix parameters (CARLA units) plus the choices this model needs
//! that CARLA keeps inside PhysX. Every number that is not from the paper says why it is what
//! it is.

use serde::Serialize;

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VehicleParams {
    /// kg (paper).
    pub mass: f64,
    /// Aerodynamic drag coefficient (paper).
    pub drag_coefficient: f64,
    /// Frontal area (m^2): a Prius-sized car.
    pub frontal_area: f64,
    /// Air density (kg/m^3), sea level.
    pub air_density: f64,
    /// Rolling resistance coefficient on asphalt.
    pub rolling_resistance: f64,
    /// Wheelbase (m): the Toyota Prius the study's CARLA car was derived from.
    pub wheelbase: f64,
    /// Centre of mass ahead of the wheelbase midpoint (m). The paper's CoM (0.5, 0, -0.3) is
    /// an offset in CARLA's actor frame, whose origin is not the wheelbase midpoint, so it does
    /// not fix the weight split; we take a front-drive hatchback's 57/43 split.
    pub com_forward: f64,
    /// Centre of mass height above ground (m): CARLA's CoM z = -0.3 below a root about
    /// 0.85 m up.
    pub com_height: f64,
    /// Yaw moment of inertia (kg m^2): m * a * b, the usual estimate for a sedan.
    pub yaw_inertia: f64,
    /// Engine torque curve (rpm, N m) (paper); held at its last value and tapered to
    /// `torque_at_max_rpm` at the rev limit, a choice of this model.
    pub torque_curve: Vec<(f64, f64)>,
    pub torque_at_max_rpm: f64,
    /// Rev limiter (paper).
    pub max_rpm: f64,
    pub idle_rpm: f64,
    /// Engine braking at closed throttle (N m at the crank): `a + b * rpm`.
    pub engine_brake: (f64, f64),
    /// Forward gear ratios of the automatic gearbox: a close-ratio six-speed whose top gear
    /// reaches the rev limit near 250 km/h.
    pub gear_ratios: Vec<f64>,
    /// Final drive ratio (paper).
    pub final_ratio: f64,
    /// Driveline efficiency.
    pub driveline_efficiency: f64,
    /// Upshift and downshift engine speeds of the automatic gearbox (rpm).
    pub upshift_rpm: f64,
    pub downshift_rpm: f64,
    /// Wheel radius (m) (paper: 37 cm).
    pub wheel_radius: f64,
    /// Road-wheel angle at full lock (rad) (paper: 70 deg).
    pub max_steer_angle: f64,
    /// Steering reduction with speed, (km/h, factor) (paper).
    pub steering_curve: Vec<(f64, f64)>,
    /// Brake torque per wheel at full pedal (N m) (paper: 3000).
    pub brake_torque_per_wheel: f64,
    /// Share of brake force on the front axle.
    pub brake_bias_front: f64,
    /// Peak tyre-road friction on asphalt. CARLA's `tire_friction` 3.05 is a multiplier inside
    /// PhysX with no physical unit; we map it to 1.0, a dry road tyre's peak, which gives the
    /// ~1 g cornering of a sporty road car.
    pub mu_asphalt: f64,
    /// Peak friction on grass, and the extra rolling resistance it adds.
    pub mu_grass: f64,
    pub rolling_resistance_grass: f64,
    /// Pacejka magic-formula shape for lateral force: B, C, E (D is mu * Fz). B is for
    /// `nominal_axle_load`; it falls with the square root of the load above it (tyres' cornering
    /// stiffness grows less than their load), which keeps the car stable under braking.
    pub pacejka: (f64, f64, f64),
    pub nominal_axle_load: f64,
    /// Rear axle cornering stiffness relative to the front (multiplies B at the rear): road
    /// cars get it from rear toe-in and compliance steer, and it gives them their mild static
    /// understeer and keep them stable when braking moves load off the rear.
    pub rear_cornering_factor: f64,
    /// The front axle drives (the Prius is front-wheel drive).
    pub front_wheel_drive: bool,
    /// Physics substeps per control period.
    pub substeps: u32,
    /// Seconds between commands: 0.05 (20 Hz) like the study's CARLA; 1/60 for a 60 Hz loop.
    pub control_period: f64,
}

impl Default for VehicleParams {
    fn default() -> Self {
        let mass = 1775.0;
        let wheelbase = 2.7;
        let com_forward = 0.2;
        let a = wheelbase / 2.0 - com_forward;
        let b = wheelbase / 2.0 + com_forward;
        Self {
            mass,
            drag_coefficient: 0.3,
            frontal_area: 2.2,
            air_density: 1.225,
            rolling_resistance: 0.015,
            wheelbase,
            com_forward,
            com_height: 0.55,
            yaw_inertia: mass * a * b,
            torque_curve: vec![(0.0, 1000.0), (1890.8, 900.0), (5729.6, 700.0)],
            torque_at_max_rpm: 500.0,
            max_rpm: 8750.0,
            idle_rpm: 900.0,
            engine_brake: (20.0, 0.006),
            gear_ratios: vec![3.3, 2.45, 1.9, 1.55, 1.32, 1.17],
            final_ratio: 4.17,
            driveline_efficiency: 0.9,
            upshift_rpm: 8200.0,
            downshift_rpm: 4200.0,
            wheel_radius: 0.37,
            max_steer_angle: 70f64.to_radians(),
            steering_curve: vec![(0.0, 1.0), (20.0, 0.9), (60.0, 0.8), (120.0, 0.7)],
            brake_torque_per_wheel: 3000.0,
            brake_bias_front: 0.6,
            mu_asphalt: 1.0,
            mu_grass: 0.5,
            rolling_resistance_grass: 0.08,
            pacejka: (10.0, 1.9, 0.97),
            nominal_axle_load: mass * 9.81 / 2.0,
            rear_cornering_factor: 1.3,
            front_wheel_drive: true,
            substeps: 10,
            control_period: super::CONTROL_PERIOD,
        }
    }
}

impl VehicleParams {
    /// Distance from the centre of mass to the front axle (m).
    pub fn a(&self) -> f64 {
        self.wheelbase / 2.0 - self.com_forward
    }

    /// Distance from the centre of mass to the rear axle (m).
    pub fn b(&self) -> f64 {
        self.wheelbase / 2.0 + self.com_forward
    }

    /// Road-wheel angle (rad) for a steering command at a speed.
    pub fn wheel_angle(&self, steer: f64, speed: f64) -> f64 {
        steer * self.max_steer_angle * crate::geom::interp_table(&self.steering_curve, speed * 3.6)
    }

    /// The steering command that gives a road-wheel angle at a speed (unclamped).
    pub fn steer_for_angle(&self, angle: f64, speed: f64) -> f64 {
        angle
            / (self.max_steer_angle * crate::geom::interp_table(&self.steering_curve, speed * 3.6))
    }

    /// Engine torque at full throttle (N m).
    pub fn full_torque(&self, rpm: f64) -> f64 {
        let last = *self.torque_curve.last().expect("torque curve has points");
        if rpm >= self.max_rpm {
            0.0
        } else if rpm > last.0 {
            crate::geom::lerp(
                last.1,
                self.torque_at_max_rpm,
                (rpm - last.0) / (self.max_rpm - last.0),
            )
        } else {
            crate::geom::interp_table(&self.torque_curve, rpm)
        }
    }

    /// Engine speed in a gear at a road speed (rpm), not below idle.
    pub fn rpm_at(&self, speed: f64, gear: usize) -> f64 {
        let wheel = speed / self.wheel_radius;
        (wheel * self.gear_ratios[gear] * self.final_ratio * 60.0 / std::f64::consts::TAU)
            .max(self.idle_rpm)
    }

    /// Tractive force at the driven wheels at full throttle in a gear (N).
    pub fn full_drive_force(&self, speed: f64, gear: usize) -> f64 {
        self.full_torque(self.rpm_at(speed, gear))
            * self.gear_ratios[gear]
            * self.final_ratio
            * self.driveline_efficiency
            / self.wheel_radius
    }

    /// The best full-throttle tractive force over the gears (N): what an expert can ask for.
    pub fn best_drive_force(&self, speed: f64) -> f64 {
        (0..self.gear_ratios.len())
            .map(|g| self.full_drive_force(speed, g))
            .fold(0.0, f64::max)
    }

    /// Total brake force at full pedal (N).
    pub fn full_brake_force(&self) -> f64 {
        4.0 * self.brake_torque_per_wheel / self.wheel_radius
    }

    /// Linear cornering stiffness of the front and rear axle at their static loads (N/rad).
    pub fn cornering_stiffness(&self) -> (f64, f64) {
        let (b, c, _) = self.pacejka;
        let l = self.wheelbase;
        let weight = self.mass * 9.81;
        let axle = |fz: f64, factor: f64| {
            b * factor * (self.nominal_axle_load / fz).sqrt() * c * self.mu_asphalt * fz
        };
        (
            axle(weight * self.b() / l, 1.0),
            axle(weight * self.a() / l, self.rear_cornering_factor),
        )
    }

    /// Understeer gradient (rad of road-wheel angle per m/s^2 of lateral acceleration): the
    /// steering a corner needs beyond the geometric `L / R`.
    pub fn understeer_gradient(&self) -> f64 {
        let (cf, cr) = self.cornering_stiffness();
        self.mass / self.wheelbase * (self.b() / cf - self.a() / cr)
    }

    /// Aerodynamic drag at a speed (N).
    pub fn drag(&self, speed: f64) -> f64 {
        0.5 * self.air_density * self.drag_coefficient * self.frontal_area * speed * speed
    }
}
