//! # zcoach-runtime
//!
//! What every Z-COACH process shares and nothing else: typed iceoryx2 topics that wake their
//! subscribers ([`bus`]), the wait loop that never busy-polls ([`event_loop`]), the readiness
//! line the supervisor waits for ([`ready`]), the session name and its lock ([`session`]), where a live view goes ([`view_sink`]), and the arguments and files every process reads
//! the same way ([`args`]).
//!
//! A process is then "open the topics, say ready, loop: take samples -> call core -> publish".

pub mod args;
pub mod bus;
pub mod convert;
pub mod event_loop;
pub mod lock;
pub mod priority;
pub mod publish;
pub mod ready;
pub mod resume;
pub mod session;
pub mod timing;
pub mod view_sink;

pub use args::CommonArgs;
pub use bus::{Bus, Publisher, Subscriber};
pub use event_loop::{Flow, LoopEnd, Wake, run_event_loop};
