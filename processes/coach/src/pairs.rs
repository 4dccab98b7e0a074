//! Matching two streams of a tick each, by tick: the student's and the agent's command (for
//! the skill tally), and the sim's state and the student's command (for the coach's voice).
//! They come from different processes, so their arrival order is not the tick order: the SA
//! can answer a student command (and the sim can even end the trial) before the input process
//! has finished handing that same command to the coach, and the input can answer a state
//! between the coach's read of the states and its read of the commands. Both streams are
//! queued and matched by tick; `complete_through` says how far the matching is complete, so
//! the coach handles the end of a trial only once every tick of it has been paired.
//!
//! The voice once took each command with whatever state had arrived: a state published in
//! that gap was missed, the coach watched a different set of ticks and said different things
//! in one lockstep session of about ten with the same seed (issue 21: same seed, same bytes).

use std::collections::VecDeque;
use zcoach_schemas::{AgentCommand, SimState, StudentInput};

/// A message of one tick.
pub trait Ticked: Copy {
    fn tick(&self) -> u64;
}

impl Ticked for StudentInput {
    fn tick(&self) -> u64 {
        self.tick
    }
}

impl Ticked for AgentCommand {
    fn tick(&self) -> u64 {
        self.tick
    }
}

impl Ticked for SimState {
    fn tick(&self) -> u64 {
        self.tick
    }
}

/// A tick's two commands, once matched.
impl Ticked for (StudentInput, AgentCommand) {
    fn tick(&self) -> u64 {
        self.0.tick
    }
}

/// Two streams, each in tick order, matched by tick.
pub struct Join<A, B> {
    left: VecDeque<A>,
    right: VecDeque<B>,
    resolved_through: Option<u64>,
}

impl<A, B> Default for Join<A, B> {
    fn default() -> Self {
        Self {
            left: VecDeque::new(),
            right: VecDeque::new(),
            resolved_through: None,
        }
    }
}

/// The student's and the agent's command of each tick.
pub type Pairs = Join<StudentInput, AgentCommand>;

impl<A: Ticked, B: Ticked> Join<A, B> {
    pub fn push_left(&mut self, a: A) {
        self.left.push_back(a);
    }

    pub fn push_right(&mut self, b: B) {
        self.right.push_back(b);
    }

    /// The pairs that can be matched now, in tick order. Each stream arrives in tick order, so
    /// a message whose counterpart's stream has moved past its tick never gets one (a tick a
    /// restarted process skipped) and is dropped.
    pub fn take(&mut self) -> Vec<(A, B)> {
        let mut out = Vec::new();
        while let (Some(a), Some(b)) = (self.left.front(), self.right.front()) {
            let (at, bt) = (a.tick(), b.tick());
            if at == bt {
                out.push((*a, *b));
                self.left.pop_front();
                self.right.pop_front();
                self.resolved_through = Some(at);
            } else if at < bt {
                self.left.pop_front();
                self.resolved_through = Some(at);
            } else {
                self.right.pop_front();
                self.resolved_through = Some(bt);
            }
        }
        out
    }

    /// Every tick up to `tick` has been paired (or found to have no counterpart).
    pub fn complete_through(&self, tick: u64) -> bool {
        self.resolved_through.is_some_and(|t| t >= tick)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(tick: u64) -> StudentInput {
        StudentInput {
            tick,
            ..bytemuck::Zeroable::zeroed()
        }
    }

    fn a(tick: u64) -> AgentCommand {
        AgentCommand {
            tick,
            ..bytemuck::Zeroable::zeroed()
        }
    }

    #[test]
    fn an_agent_command_ahead_of_its_student_command_waits_for_it() {
        let mut p = Pairs::default();
        p.push_left(s(0));
        p.push_right(a(0));
        p.push_right(a(1)); // the student command of tick 1 is still on its way
        let got: Vec<u64> = p.take().iter().map(|(s, _)| s.tick).collect();
        assert_eq!(got, [0]);
        assert!(p.complete_through(0) && !p.complete_through(1));
        p.push_left(s(1));
        let got: Vec<u64> = p.take().iter().map(|(s, a)| s.tick.min(a.tick)).collect();
        assert_eq!(got, [1]);
        assert!(p.complete_through(1));
    }

    #[test]
    fn a_command_without_counterpart_is_dropped_once_the_other_stream_passes_it() {
        let mut p = Pairs::default();
        p.push_left(s(4));
        p.push_left(s(5));
        p.push_right(a(5)); // tick 4 was never answered (a restarted SA)
        let got: Vec<u64> = p.take().iter().map(|(s, _)| s.tick).collect();
        assert_eq!(got, [5]);
        assert!(p.complete_through(5));
    }

    #[test]
    fn a_student_command_read_before_its_state_waits_for_it() {
        // The coach drains the states, then the commands: a state published in between is
        // read at the next wake, after its command.
        let mut v: Join<SimState, StudentInput> = Join::default();
        let state = |tick| SimState {
            tick,
            ..bytemuck::Zeroable::zeroed()
        };
        v.push_left(state(7));
        v.push_right(s(7));
        v.push_right(s(8));
        let got: Vec<u64> = v.take().iter().map(|(st, _)| st.tick).collect();
        assert_eq!(got, [7]);
        v.push_left(state(8));
        let got: Vec<u64> = v.take().iter().map(|(st, u)| st.tick.min(u.tick)).collect();
        assert_eq!(got, [8], "tick 8 is watched, not skipped");
    }
}
