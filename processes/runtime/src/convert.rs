//! Between core's types and the wire types, field for field, so that a driver in another
//! process sees bit-identical inputs to an in-process one.

use zcoach_core::blend::{Alphas, Blend, DEFAULT_OFF_TRACK_DISTANCE, Mode};
use zcoach_core::control::{Channel, Controls};
use zcoach_core::drivers::learning::{LearningModel, LearningStudent};
use zcoach_core::protocol::channel_score::CoachTick;
use zcoach_core::protocol::{Condition, EndReason, Stage2Mode, Stage4Mode};
use zcoach_core::vehicle::VehicleState;
use zcoach_schemas::codes::LearningModelCode;
use zcoach_schemas::codes::{
    ChannelCode, ConditionCode, EndReason as WireReason, ModeCode, NO_CHANNEL,
};
use zcoach_schemas::{
    AgentCommand, AppliedCommand, CoachCommand, SimState, StudentInput, StudentTruth,
};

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

/// One tick as the coach ranks it (core's `CoachTick`): the state, the student's and the
/// agent's command of the same tick (`period`: seconds per tick). The coach process builds it
/// live; `zcoach study report` rebuilds it from a recording, so both rank alike.
pub fn coach_tick(
    state: &SimState,
    student: &StudentInput,
    agent: &AgentCommand,
    period: f64,
) -> CoachTick {
    CoachTick {
        run: state.run,
        progress: state.progress,
        run_time: state.run_tick as f64 * period,
        s: state.s,
        x: state.x,
        y: state.y,
        speed: state.speed,
        d: state.d,
        student: student_controls(student),
        agent: agent_controls(agent),
        forced_student: agent.distance_to_expert > DEFAULT_OFF_TRACK_DISTANCE,
    }
}

pub fn applied_controls(m: &AppliedCommand) -> Controls {
    Controls {
        steer: m.steer,
        throttle: m.throttle,
        brake: m.brake,
    }
}

/// A learning model's wire code.
pub fn learning_model_code(m: &LearningModel) -> LearningModelCode {
    match m {
        LearningModel::None {} => LearningModelCode::None,
        LearningModel::Practice { .. } => LearningModelCode::Practice,
        LearningModel::Proximal { .. } => LearningModelCode::Proximal,
    }
}

/// The hidden profile of a simulated student at the start of a run (the state `s`), with the
/// skill its model says a SkillSA practice of `practice_time` seconds would teach most.
pub fn student_truth(s: &SimState, student: &LearningStudent, practice_time: f64) -> StudentTruth {
    let profile = student.profile();
    let p = profile.proficiency;
    let rates = student.model().rates(profile);
    StudentTruth {
        tick: s.tick,
        steer: p.steer,
        throttle: p.throttle,
        brake: p.brake,
        rate_steer: rates[0],
        rate_throttle: rates[1],
        rate_brake: rates[2],
        aggression: profile.aggression,
        trial: s.trial,
        run: s.run,
        model: learning_model_code(student.model()).code(),
        best_skill: student
            .model()
            .best_skill(profile, practice_time)
            .map_or(NO_CHANNEL, channel_code),
        weakest: channel_code(profile.weakest()),
        reserved: [0; 5],
    }
}

/// A channel's wire code.
pub fn channel_code(c: Channel) -> u8 {
    match c {
        Channel::Steer => ChannelCode::Steer.code(),
        Channel::Throttle => ChannelCode::Throttle.code(),
        Channel::Brake => ChannelCode::Brake.code(),
    }
}

/// A mode's wire code and its skill channel code (255 unless SkillSA).
pub fn mode_code(m: Mode) -> (ModeCode, u8) {
    match m {
        Mode::Baseline => (ModeCode::Baseline, NO_CHANNEL),
        Mode::StrongSa => (ModeCode::StrongSa, NO_CHANNEL),
        Mode::WeakSa => (ModeCode::WeakSa, NO_CHANNEL),
        Mode::SkillSa(c) => (ModeCode::SkillSa, channel_code(c)),
        Mode::SelfPractice => (ModeCode::SelfPractice, NO_CHANNEL),
        Mode::Custom(_) => (ModeCode::Custom, NO_CHANNEL),
    }
}

/// A command's mode, back from its wire codes (`None` for a code this build does not know).
pub fn mode_of(cmd: &CoachCommand) -> Option<Mode> {
    let channel = match ChannelCode::from_code(cmd.skill) {
        Some(ChannelCode::Steer) => Some(Channel::Steer),
        Some(ChannelCode::Throttle) => Some(Channel::Throttle),
        Some(ChannelCode::Brake) => Some(Channel::Brake),
        None => None,
    };
    Some(match ModeCode::from_code(cmd.mode)? {
        ModeCode::Baseline => Mode::Baseline,
        ModeCode::StrongSa => Mode::StrongSa,
        ModeCode::WeakSa => Mode::WeakSa,
        ModeCode::SkillSa => Mode::SkillSa(channel?),
        ModeCode::SelfPractice => Mode::SelfPractice,
        ModeCode::Custom => Mode::Custom(Alphas {
            steer: cmd.alpha_steer,
            throttle: cmd.alpha_throttle,
            brake: cmd.alpha_brake,
        }),
    })
}

pub fn condition_code(c: Condition) -> ConditionCode {
    match (c.stage2, c.stage4) {
        (Stage2Mode::StrongSa, Stage4Mode::SelfPractice) => ConditionCode::StrongSelfPractice,
        (Stage2Mode::WeakSa, Stage4Mode::SelfPractice) => ConditionCode::WeakSelfPractice,
        (Stage2Mode::StrongSa, Stage4Mode::SkillSa) => ConditionCode::StrongSkillSa,
        (Stage2Mode::WeakSa, Stage4Mode::SkillSa) => ConditionCode::WeakSkillSa,
    }
}

pub fn end_reason_code(r: EndReason) -> WireReason {
    match r {
        EndReason::LapComplete => WireReason::LapComplete,
        EndReason::TimeLimit => WireReason::TimeLimit,
        EndReason::PracticeOver => WireReason::PracticeOver,
        EndReason::Stuck => WireReason::Stuck,
        EndReason::ResetRequested => WireReason::ResetRequested,
        EndReason::OffTrack => WireReason::OffTrack,
    }
}

/// The blend a coach command asks for: its alphas are authoritative (the mode code only names
/// them), with the default off-track distance.
pub fn blend_of(cmd: &CoachCommand) -> Blend {
    Blend::new(Mode::Custom(Alphas {
        steer: cmd.alpha_steer,
        throttle: cmd.alpha_throttle,
        brake: cmd.alpha_brake,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_commands_blend_has_exactly_its_modes_alphas() {
        for mode in [
            Mode::Baseline,
            Mode::StrongSa,
            Mode::WeakSa,
            Mode::SkillSa(Channel::Brake),
            Mode::SelfPractice,
        ] {
            let a = mode.alphas();
            let cmd = CoachCommand {
                alpha_steer: a.steer,
                alpha_throttle: a.throttle,
                alpha_brake: a.brake,
                ..bytemuck::Zeroable::zeroed()
            };
            assert_eq!(blend_of(&cmd), Blend::new(mode), "{mode:?}");
        }
        assert_eq!(
            mode_code(Mode::SkillSa(Channel::Throttle)).1,
            ChannelCode::Throttle.code()
        );
    }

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
