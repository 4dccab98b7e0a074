//! # zcoach-schemas
//!
//! The wire types of the Z-COACH process set: one `#[repr(C)]` payload per topic, sent
//! zero-copy over iceoryx2 and written to MCAP unchanged.
//!
//! Every payload is laid out so that its bytes *are* its little-endian XCDR1 (ROS 2 CDR)
//! encoding: naturally aligned primitives and fixed arrays in the order of the ros2msg schema,
//! no `bool`, no padding anywhere (`bytemuck::Pod` refuses to derive otherwise, so a padded
//! layout does not compile). The logger therefore writes the 4-byte CDR header followed by the
//! sample's bytes, and Foxglove, rerun or Python's `mcap-ros2-support` decode the file from
//! the schema text alone. `tests/xcdr_layout.rs` proves the equality field by field.

#[cfg(not(target_endian = "little"))]
compile_error!(
    "the payloads are their own little-endian CDR encoding: big-endian hosts are not supported"
);

pub mod cdr;
pub mod coach;
pub mod codes;
pub mod input;
pub mod sa;
pub mod session;
pub mod sim;
pub mod system;
pub mod text;
pub mod topics;

pub use coach::{CoachCommand, CoachEvent, CoachFeedback};
pub use input::{StudentInput, StudentTruth};
pub use sa::{AgentCommand, AppliedCommand};
pub use session::{ControlRequest, GateEvent};
pub use sim::{SimEvent, SimState};
pub use system::SystemEvent;

/// A topic payload: its topic, its schema, and the session tick it belongs to.
pub trait Message:
    bytemuck::Pod + iceoryx2::prelude::ZeroCopySend + core::fmt::Debug + Send + Sync
{
    /// The topic it travels on (iceoryx2 service name suffix and MCAP topic).
    const TOPIC: &'static str;
    /// ROS 2 style type name, the MCAP schema name (`zcoach_msgs/msg/SimState`).
    const SCHEMA_NAME: &'static str;
    /// The ros2msg text of the type, the MCAP schema data.
    const SCHEMA: &'static str;
    /// The session tick this payload answers (contiguous on the per-tick topics).
    fn tick(&self) -> u64;
}

/// Implements [`Message`] for a payload.
macro_rules! message {
    ($ty:ty, $topic:expr, $name:literal, $schema:expr) => {
        impl $crate::Message for $ty {
            const TOPIC: &'static str = $topic;
            const SCHEMA_NAME: &'static str = concat!("zcoach_msgs/msg/", $name);
            const SCHEMA: &'static str = $schema;
            fn tick(&self) -> u64 {
                self.tick
            }
        }
    };
}
pub(crate) use message;

/// The schema name (`zcoach_msgs/msg/...`) a Z-COACH topic carries; `None` for other topics.
pub fn schema_name_of(topic: &str) -> Option<&'static str> {
    [
        (SimState::TOPIC, SimState::SCHEMA_NAME),
        (SimEvent::TOPIC, SimEvent::SCHEMA_NAME),
        (StudentInput::TOPIC, StudentInput::SCHEMA_NAME),
        (StudentTruth::TOPIC, StudentTruth::SCHEMA_NAME),
        (AgentCommand::TOPIC, AgentCommand::SCHEMA_NAME),
        (AppliedCommand::TOPIC, AppliedCommand::SCHEMA_NAME),
        (CoachCommand::TOPIC, CoachCommand::SCHEMA_NAME),
        (CoachEvent::TOPIC, CoachEvent::SCHEMA_NAME),
        (CoachFeedback::TOPIC, CoachFeedback::SCHEMA_NAME),
        (SystemEvent::TOPIC, SystemEvent::SCHEMA_NAME),
        (ControlRequest::TOPIC, ControlRequest::SCHEMA_NAME),
        (GateEvent::TOPIC, GateEvent::SCHEMA_NAME),
    ]
    .into_iter()
    .find(|(t, _)| *t == topic)
    .map(|(_, s)| s)
}
