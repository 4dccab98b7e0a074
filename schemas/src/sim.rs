//! `sim/state` and `sim/event`: what the simulator publishes.

use crate::message;
use crate::topics;
use bytemuck::{Pod, Zeroable};
use iceoryx2::prelude::ZeroCopySend;

/// The car at one tick, with where it is on the track and what happened on reaching it. The
/// vehicle fields are the whole `VehicleState` of core, so a driver in another process sees
/// exactly what an in-process driver sees.
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable, ZeroCopySend, serde::Serialize)]
#[type_name("zcoach_msgs/msg/SimState")]
#[repr(C)]
pub struct SimState {
    /// Session tick: +1 per published state, never reset.
    pub tick: u64,
    /// Ticks since the car was last put at the start (trial start or practice reset).
    pub run_tick: u64,
    pub x: f64,
    pub y: f64,
    pub yaw: f64,
    pub vx: f64,
    pub vy: f64,
    pub yaw_rate: f64,
    pub rpm: f64,
    pub ax: f64,
    pub ay: f64,
    pub wheel_angle: f64,
    pub speed: f64,
    /// Track station and lateral offset of the car (m).
    pub s: f64,
    pub d: f64,
    /// Fraction of the lap covered in this run.
    pub progress: f64,
    /// Distance of the car's centre beyond the lane edge (m), 0 inside.
    pub off_track: f64,
    /// Lap time when a lap was completed at this tick (s), otherwise 0.
    pub lap_time: f64,
    pub trial: u32,
    /// Practice resets so far in this trial.
    pub run: u32,
    pub gear: u32,
    pub lane_invasions: u32,
    pub laps: u32,
    pub stage: u8,
    /// 1 when a wheel crossed the lane edge at this tick.
    pub lane_invasion: u8,
    /// 1 when a lap was completed at this tick.
    pub lap_completed: u8,
    /// 1 when the step into this state used the previous command because this tick's command
    /// was late (real-time clock only).
    pub held: u8,
}

message!(
    SimState,
    topics::SIM_STATE,
    "SimState",
    "# The car at one tick (Z-COACH sim/state)
uint64 tick
uint64 run_tick
float64 x
float64 y
float64 yaw
float64 vx
float64 vy
float64 yaw_rate
float64 rpm
float64 ax
float64 ay
float64 wheel_angle
float64 speed
float64 s
float64 d
float64 progress
float64 off_track
float64 lap_time
uint32 trial
uint32 run
uint32 gear
uint32 lane_invasions
uint32 laps
uint8 stage
uint8 lane_invasion
uint8 lap_completed
uint8 held
"
);

/// Something the simulator detected (kinds in [`crate::codes::SimEventKind`]).
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable, ZeroCopySend, serde::Serialize)]
#[type_name("zcoach_msgs/msg/SimEvent")]
#[repr(C)]
pub struct SimEvent {
    pub tick: u64,
    /// Lap time for `lap`, distance beyond the edge for `off-track-*`, trial time otherwise.
    pub value: f64,
    pub trial: u32,
    pub run: u32,
    pub kind: u8,
    /// An [`crate::codes::EndReason`] for `reset` and `trial-over`.
    pub reason: u8,
    pub reserved: [u8; 6],
}

message!(
    SimEvent,
    topics::SIM_EVENT,
    "SimEvent",
    "# Something the simulator detected (Z-COACH sim/event)
# kind: 0 lane-invasion, 1 off-track-start, 2 off-track-end, 3 reset, 4 lap, 5 trial-over, 6 recovered (value: seconds off the track)
# reason: 0 none, 1 lap-complete, 2 time-limit, 3 practice-over, 4 stuck, 5 reset-requested, 6 off-track, 7 redone
uint64 tick
float64 value
uint32 trial
uint32 run
uint8 kind
uint8 reason
uint8[6] reserved
"
);
