//! Between core's types and the wire types, field for field, so that a driver in another
//! process sees bit-identical inputs to an in-process one.

use zcoach_core::control::Controls;
use zcoach_core::vehicle::VehicleState;
use zcoach_schemas::{AgentCommand, AppliedCommand, SimState, StudentInput};

/// The vehicle state a `sim/state` carries.
pub fn vehicle_state(m: &SimState) -> VehicleState {
    VehicleState {
        x: m.x,
        y: m.y,
        yaw: m.yaw,
        vx: m.vx,
        vy: m.vy,
        yaw_rate: m.yaw_rate,
        gear: m.gear as usize,
        rpm: m.rpm,
        ax: m.ax,
        ay: m.ay,
        wheel_angle: m.wheel_angle,
    }
}

/// Copies a vehicle state into a `sim/state` (the other fields are left as they are).
pub fn put_vehicle_state(m: &mut SimState, s: &VehicleState) {
    m.x = s.x;
    m.y = s.y;
    m.yaw = s.yaw;
    m.vx = s.vx;
    m.vy = s.vy;
    m.yaw_rate = s.yaw_rate;
    m.gear = s.gear as u32;
    m.rpm = s.rpm;
    m.ax = s.ax;
    m.ay = s.ay;
    m.wheel_angle = s.wheel_angle;
    m.speed = s.speed();
}

pub fn student_controls(m: &StudentInput) -> Controls {
    Controls {
        steer: m.steer,
        throttle: m.throttle,
        brake: m.brake,
    }
}

pub fn agent_controls(m: &AgentCommand) -> Controls {
    Controls {
        steer: m.steer,
        throttle: m.throttle,
        brake: m.brake,
    }
}

pub fn applied_controls(m: &AppliedCommand) -> Controls {
    Controls {
        steer: m.steer,
        throttle: m.throttle,
        brake: m.brake,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vehicle_state_survives_the_wire_bit_for_bit() {
        let s = VehicleState {
            x: 1.0 / 3.0,
            y: -2.5e-9,
            yaw: 3.1,
            vx: 40.123,
            vy: -0.7,
            yaw_rate: 0.01,
            gear: 4,
            rpm: 6500.5,
            ax: -9.0,
            ay: 7.5,
            wheel_angle: -0.02,
        };
        let mut m: SimState = bytemuck::Zeroable::zeroed();
        put_vehicle_state(&mut m, &s);
        let back = vehicle_state(&m);
        assert_eq!(format!("{back:?}"), format!("{s:?}"));
        assert_eq!(back, s);
    }
}
