//! `system/event`: the supervisor's and the logger's own records (process deaths, restarts,
//! tick gaps), so a recording says what happened to the process set while it ran.

use crate::message;
use crate::topics;
use bytemuck::{Pod, Zeroable};
use iceoryx2::prelude::ZeroCopySend;

#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable, ZeroCopySend, serde::Serialize)]
#[type_name("zcoach_msgs/msg/SystemEvent")]
#[repr(C)]
pub struct SystemEvent {
    /// The last `sim/state` tick seen when it happened (or the gap's first missing tick).
    pub tick: u64,
    /// Ticks missing for `tick-gap`; the exit status (or -signal) for process events; the
    /// stall in milliseconds for `loop-stall`.
    pub value: i64,
    /// Restarts of that process so far.
    pub restarts: u32,
    /// A [`crate::codes::SystemEventKind`].
    pub kind: u8,
    /// A [`crate::codes::ProcessCode`].
    pub process: u8,
    /// For `tick-gap`: index of the topic in `topics::PER_TICK`.
    pub topic: u8,
    /// Process ids are in the processes' logs, not here: they differ from run to run, and
    /// the same study must make the same bytes.
    pub reserved: [u8; 9],
}

message!(
    SystemEvent,
    topics::SYSTEM_EVENT,
    "SystemEvent",
    "# What happened to the process set (Z-COACH system/event)
# kind: 0 process-started, 1 process-died, 2 process-restarted, 3 process-failed, 4 tick-gap, 5 loop-stall
# process: 0 sim, 1 input, 2 sa, 3 coach, 4 logger, 5 supervisor, 6 viewer
# topic (tick-gap): 0 sim/state, 1 input/student, 2 sa/agent, 3 sa/applied
uint64 tick
int64 value
uint32 restarts
uint8 kind
uint8 process
uint8 topic
uint8[9] reserved
"
);
