//! `coach/command` and `coach/event`: the study protocol as it runs.

use crate::message;
use crate::text::PARTICIPANT_LEN;
use crate::topics;
use bytemuck::{Pod, Zeroable};
use iceoryx2::prelude::ZeroCopySend;

/// What the next trial is. The sim starts a trial only on a command with that trial number;
/// the SA process blends with the alphas given here.
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable, ZeroCopySend, serde::Serialize)]
#[type_name("zcoach_msgs/msg/CoachCommand")]
#[repr(C)]
pub struct CoachCommand {
    /// The first tick of the trial.
    pub tick: u64,
    /// Trial length: the lap time limit, or the practice duration (s).
    pub time_limit: f64,
    pub alpha_steer: f64,
    pub alpha_throttle: f64,
    pub alpha_brake: f64,
    /// Trial number in the session (0-based).
    pub trial: u32,
    /// Trial number within its stage (0-based).
    pub stage_trial: u32,
    /// 1-5; 0 with `finished` set.
    pub stage: u8,
    /// A [`crate::codes::ModeCode`].
    pub mode: u8,
    /// A [`crate::codes::ChannelCode`] or 255.
    pub skill: u8,
    /// A [`crate::codes::ConditionCode`].
    pub condition: u8,
    /// 1 when the car is put back at the start after each run until the time is up (practice).
    pub practice: u8,
    /// 1 when the session is over: every process ends.
    pub finished: u8,
    pub reserved: [u8; 2],
    /// NUL-padded participant id (shown as text).
    #[serde(serialize_with = "crate::text::serialize_padded")]
    pub participant: [u8; PARTICIPANT_LEN],
}

message!(
    CoachCommand,
    topics::COACH_COMMAND,
    "CoachCommand",
    "# The next trial of the study protocol (Z-COACH coach/command)
# mode: 0 baseline, 1 strong-sa, 2 weak-sa, 3 skill-sa, 4 self-practice, 5 custom
# skill: 0 steer, 1 throttle, 2 brake, 255 none
# condition: 0 strong-sa/self-practice, 1 weak-sa/self-practice, 2 strong-sa/skill-sa, 3 weak-sa/skill-sa
uint64 tick
float64 time_limit
float64 alpha_steer
float64 alpha_throttle
float64 alpha_brake
uint32 trial
uint32 stage_trial
uint8 stage
uint8 mode
uint8 skill
uint8 condition
uint8 practice
uint8 finished
uint8[2] reserved
uint8[16] participant
"
);

/// A protocol event (kinds in [`crate::codes::CoachEventKind`]).
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable, ZeroCopySend, serde::Serialize)]
#[type_name("zcoach_msgs/msg/CoachEvent")]
#[repr(C)]
pub struct CoachEvent {
    pub tick: u64,
    /// Lap time of a completed trial (s), 0 otherwise.
    pub lap_time: f64,
    /// Lap fraction covered in the trial.
    pub progress: f64,
    /// zpd(z) per channel for `zpd-scores` (higher: more to gain from assistance).
    pub zpd_steer: f64,
    pub zpd_throttle: f64,
    pub zpd_brake: f64,
    pub trial: u32,
    pub lane_invasions: u32,
    pub kind: u8,
    pub stage: u8,
    /// A [`crate::codes::ChannelCode`] or 255.
    pub skill: u8,
    /// 1 when the trial's lap was completed inside the limit.
    pub completed: u8,
    /// 1 when the zpd scores come from eq. 3 with a skills file, 0 for the fallback.
    pub from_skills: u8,
    pub reserved: [u8; 3],
}

message!(
    CoachEvent,
    topics::COACH_EVENT,
    "CoachEvent",
    "# A study protocol event (Z-COACH coach/event)
# kind: 0 trial-start, 1 trial-end, 2 zpd-scores, 3 skill-chosen, 4 session-end
uint64 tick
float64 lap_time
float64 progress
float64 zpd_steer
float64 zpd_throttle
float64 zpd_brake
uint32 trial
uint32 lane_invasions
uint8 kind
uint8 stage
uint8 skill
uint8 completed
uint8 from_skills
uint8[3] reserved
"
);

/// Bytes of a feedback utterance's text.
pub const FEEDBACK_TEXT_LEN: usize = 64;

/// What the (virtual) coach said to the student, where the car was (core `feedback`). The
/// skill discovery learns from these (`zcoach feedback cluster`, `zcoach segments train`).
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable, ZeroCopySend, serde::Serialize)]
#[type_name("zcoach_msgs/msg/CoachFeedback")]
#[repr(C)]
pub struct CoachFeedback {
    pub tick: u64,
    /// Track station and position of the car (m).
    pub s: f64,
    pub x: f64,
    pub y: f64,
    pub trial: u32,
    /// What the coach saw (core `feedback::Category` code), or 7 for a corner debrief (core
    /// `feedback::corner_coach`: said after a corner from its numbers against the expert).
    pub category: u8,
    /// The category of what it said (another one when it misattributed the mistake).
    pub said: u8,
    pub reserved: [u8; 2],
    /// NUL-padded UTF-8.
    #[serde(serialize_with = "crate::text::serialize_padded")]
    pub text: [u8; FEEDBACK_TEXT_LEN],
}

message!(
    CoachFeedback,
    topics::COACH_FEEDBACK,
    "CoachFeedback",
    "# What the coach said, where the car was (Z-COACH coach/feedback)
# category: 0 braking-late, 1 braking-early, 2 off-the-line, 3 too-much-steering, 4 too-little-steering, 5 hesitant-throttle, 6 encouragement, 7 corner (a debrief at a corner's end from its numbers against the expert; said: its biggest fault's category)
# said: 0 braking-late, 1 braking-early, 2 off-the-line, 3 too-much-steering, 4 too-little-steering, 5 hesitant-throttle, 6 encouragement
uint64 tick
float64 s
float64 x
float64 y
uint32 trial
uint8 category
uint8 said
uint8[2] reserved
uint8[64] text
"
);
