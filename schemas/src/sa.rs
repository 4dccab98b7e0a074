//! `sa/agent` and `sa/applied`: what the agent would do, and what the car is given.

use crate::message;
use crate::topics;
use bytemuck::{Pod, Zeroable};
use iceoryx2::prelude::ZeroCopySend;

/// The agent's own command (pi_agent), computed every tick in every mode.
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable, ZeroCopySend, serde::Serialize)]
#[type_name("zcoach_msgs/msg/AgentCommand")]
#[repr(C)]
pub struct AgentCommand {
    pub tick: u64,
    pub steer: f64,
    pub throttle: f64,
    pub brake: f64,
    /// Distance from the car to the nearest expert point (m), the off-track rule's input.
    pub distance_to_expert: f64,
    pub target_speed: f64,
    pub target_x: f64,
    pub target_y: f64,
    pub trial: u32,
    pub reserved: u32,
}

message!(
    AgentCommand,
    topics::SA_AGENT,
    "AgentCommand",
    "# The agent's command for a tick (Z-COACH sa/agent)
uint64 tick
float64 steer
float64 throttle
float64 brake
float64 distance_to_expert
float64 target_speed
float64 target_x
float64 target_y
uint32 trial
uint32 reserved
"
);

/// The blended command the sim applies: `alpha * agent + (1 - alpha) * student` per channel.
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable, ZeroCopySend, serde::Serialize)]
#[type_name("zcoach_msgs/msg/AppliedCommand")]
#[repr(C)]
pub struct AppliedCommand {
    pub tick: u64,
    pub steer: f64,
    pub throttle: f64,
    pub brake: f64,
    /// The alphas used at this tick (all 0 when the off-track rule forced student control).
    pub alpha_steer: f64,
    pub alpha_throttle: f64,
    pub alpha_brake: f64,
    pub trial: u32,
    /// A [`crate::codes::ModeCode`].
    pub mode: u8,
    /// The SkillSA skill as a [`crate::codes::ChannelCode`], 255 otherwise.
    pub skill: u8,
    /// 1 when the off-track rule handed control to the student.
    pub forced_student: u8,
    /// 1 when the student asked for a reset (passed through to the sim).
    pub reset_request: u8,
}

message!(
    AppliedCommand,
    topics::SA_APPLIED,
    "AppliedCommand",
    "# The command the car is given at a tick (Z-COACH sa/applied)
# mode: 0 baseline, 1 strong-sa, 2 weak-sa, 3 skill-sa, 4 self-practice, 5 custom
# skill: 0 steer, 1 throttle, 2 brake, 255 none
uint64 tick
float64 steer
float64 throttle
float64 brake
float64 alpha_steer
float64 alpha_throttle
float64 alpha_brake
uint32 trial
uint8 mode
uint8 skill
uint8 forced_student
uint8 reset_request
"
);
