//! `session/control` and `coach/gate`: a session with a person at the wheel. The driver (a
//! key or a wheel button, through the input process) and the experimenter (`zcoach session
//! NAME ...` in a second terminal) ask; the coach, which runs the protocol, decides and
//! records what happened at each trial's gate: what the driver was told, who started the
//! trial after how long, the countdown, the result, the experimenter's notes. Only sessions
//! with gates (a person driving in real time) have these topics; simulated and lockstep
//! sessions stay as they were, byte for byte.

use crate::message;
use crate::topics;
use bytemuck::{Pod, Zeroable};
use iceoryx2::prelude::ZeroCopySend;

/// Bytes of a request's note.
pub const NOTE_LEN: usize = 128;
/// Bytes of a gate event's text (what the driver was told, or a note).
pub const GATE_TEXT_LEN: usize = 512;

/// A request to the session (kinds in [`crate::codes::ControlKind`]).
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable, ZeroCopySend, serde::Serialize)]
#[type_name("zcoach_msgs/msg/ControlRequest")]
#[repr(C)]
pub struct ControlRequest {
    /// Numbered by the sender, from 1: the tick field of the recording (requests carry no
    /// sim tick; the gate event that answers one does).
    pub tick: u64,
    /// A [`crate::codes::ControlKind`].
    pub kind: u8,
    /// A [`crate::codes::ByCode`].
    pub by: u8,
    pub reserved: [u8; 6],
    /// A note's text, NUL-padded UTF-8.
    #[serde(serialize_with = "crate::text::serialize_padded")]
    pub text: [u8; NOTE_LEN],
}

message!(
    ControlRequest,
    topics::SESSION_CONTROL,
    "ControlRequest",
    "# A request to a session with a person at the wheel (Z-COACH session/control)
# kind: 0 start, 1 pause, 2 resume, 3 redo, 4 note, 5 end
# by: 0 driver, 1 experimenter
uint64 tick
uint8 kind
uint8 by
uint8[6] reserved
uint8[128] text
"
);

/// What happened at a trial's gate (kinds in [`crate::codes::GateKind`]).
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable, ZeroCopySend, serde::Serialize)]
#[type_name("zcoach_msgs/msg/GateEvent")]
#[repr(C)]
pub struct GateEvent {
    /// The trial's first tick (the session's next tick while it waits).
    pub tick: u64,
    /// `started`: seconds the gate was shown before the start; `paused`/`resumed`: seconds
    /// of the pause so far.
    pub wait_s: f64,
    pub trial: u32,
    /// A [`crate::codes::GateKind`].
    pub kind: u8,
    /// Who asked: a [`crate::codes::ByCode`] (the coach itself for its own events: 255).
    pub by: u8,
    pub stage: u8,
    /// `countdown`: the number shown (3, 2, 1).
    pub count: u8,
    /// What the driver was told (`briefing`, `result`), or the experimenter's note; lines
    /// separated by a line feed, NUL-padded UTF-8.
    #[serde(serialize_with = "crate::text::serialize_padded")]
    pub text: [u8; GATE_TEXT_LEN],
}

message!(
    GateEvent,
    topics::COACH_GATE,
    "GateEvent",
    "# What happened at a trial's gate (Z-COACH coach/gate)
# kind: 0 briefing, 1 started, 2 countdown, 3 go, 4 result, 5 note, 6 paused, 7 resumed, 8 redone
# by: 0 driver, 1 experimenter, 255 the coach
uint64 tick
float64 wait_s
uint32 trial
uint8 kind
uint8 by
uint8 stage
uint8 count
uint8[512] text
"
);
