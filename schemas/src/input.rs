//! `input/student`: the student's command for a tick, whatever its source.

use crate::message;
use crate::topics;
use bytemuck::{Pod, Zeroable};
use iceoryx2::prelude::ZeroCopySend;

#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable, ZeroCopySend, serde::Serialize)]
#[type_name("zcoach_msgs/msg/StudentInput")]
#[repr(C)]
pub struct StudentInput {
    /// The `sim/state` tick this command answers.
    pub tick: u64,
    /// Steering in [-1, 1], positive to the left; pedals in [0, 1].
    pub steer: f64,
    pub throttle: f64,
    pub brake: f64,
    pub trial: u32,
    /// An [`crate::codes::InputSourceCode`].
    pub source: u8,
    /// 1 when the student asks to be put back at the start (practice only).
    pub reset_request: u8,
    pub reserved: [u8; 2],
}

message!(
    StudentInput,
    topics::INPUT_STUDENT,
    "StudentInput",
    "# The student's command for a tick (Z-COACH input/student)
# source: 0 simulated, 1 gamepad, 2 keyboard, 3 replay
uint64 tick
float64 steer
float64 throttle
float64 brake
uint32 trial
uint8 source
uint8 reset_request
uint8[2] reserved
"
);
