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

/// `input/truth`: a simulated student's hidden profile, published when each run starts (the
/// first state of every trial and of every practice run): what the study's analyses are
/// checked against. Human participants have none, so sessions with a person driving have no
/// message on this topic.
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable, ZeroCopySend, serde::Serialize)]
#[type_name("zcoach_msgs/msg/StudentTruth")]
#[repr(C)]
pub struct StudentTruth {
    /// The first tick of the run this profile holds for.
    pub tick: u64,
    /// Proficiency per channel at the start of the run, 0 (novice) to 1 (the expert).
    pub steer: f64,
    pub throttle: f64,
    pub brake: f64,
    /// Learning rate per channel (per minute of experience) under the study's model.
    pub rate_steer: f64,
    pub rate_throttle: f64,
    pub rate_brake: f64,
    /// Temperament on the pedals, -1 timid to +1 over-aggressive.
    pub aggression: f64,
    pub trial: u32,
    pub run: u32,
    /// A [`crate::codes::LearningModelCode`].
    pub model: u8,
    /// The channel whose SkillSA practice the model says gains most now (a
    /// [`crate::codes::ChannelCode`], or [`crate::codes::NO_CHANNEL`] when nothing is learnt).
    pub best_skill: u8,
    /// The channel of the lowest proficiency.
    pub weakest: u8,
    pub reserved: [u8; 5],
}

message!(
    StudentTruth,
    topics::INPUT_TRUTH,
    "StudentTruth",
    "# A simulated student's hidden profile at the start of a run (Z-COACH input/truth)
# model: 0 none, 1 practice, 2 proximal; best_skill, weakest: 0 steer, 1 throttle, 2 brake,
# 255 none
uint64 tick
float64 steer
float64 throttle
float64 brake
float64 rate_steer
float64 rate_throttle
float64 rate_brake
float64 aggression
uint32 trial
uint32 run
uint8 model
uint8 best_skill
uint8 weakest
uint8[5] reserved
"
);
