//! Corners: where a lap gains or loses time against the expert, and doing what. The circuit is
//! cut into numbered corners (T1, T2, ... in driving order) and the straights between them
//! ([`finder`]); a lap is read by distance ([`trace`]) and compared with the expert's at the
//! same stations ([`compare`]): braking point, minimum speed, throttle pick-up, line and the time
//! each stretch cost, which sum to the lap's delta; [`advice`] turns a corner's numbers into a
//! coach's sentence.

pub mod advice;
pub mod alignment;
pub mod compare;
pub mod finder;
pub mod live;
pub mod trace;

pub use alignment::{Alignment, BoundaryOffset, Edge};
pub use compare::{CornerComparison, CornerDrive, LapComparison, SectionDelta};
pub use finder::{Corner, CornerMap, FinderParams, Section, Turn};
pub use live::CornerWatch;
pub use trace::{LapSample, LapTrace};
