//! Matching the student's and the agent's command of each tick. They come from two processes,
//! so their arrival order is not the tick order: the SA can answer a student command (and the
//! sim can even end the trial) before the input process has finished handing that same
//! command to the coach. Both streams are queued and matched by tick; `resolved_through` says
//! how far the matching is complete, so the coach handles the end of a trial only once every
//! tick of it has been paired.

use std::collections::VecDeque;
use zcoach_schemas::{AgentCommand, StudentInput};

#[derive(Default)]
pub struct Pairs {
    students: VecDeque<StudentInput>,
    agents: VecDeque<AgentCommand>,
    resolved_through: Option<u64>,
}

impl Pairs {
    pub fn push_student(&mut self, s: StudentInput) {
        self.students.push_back(s);
    }

    pub fn push_agent(&mut self, a: AgentCommand) {
        self.agents.push_back(a);
    }

    /// The pairs that can be matched now, in tick order. Each stream arrives in tick order, so
    /// a command whose counterpart's stream has moved past its tick never gets one (a tick a
    /// restarted process skipped) and is dropped.
    pub fn take(&mut self) -> Vec<(StudentInput, AgentCommand)> {
        let mut out = Vec::new();
        while let (Some(s), Some(a)) = (self.students.front(), self.agents.front()) {
            let (st, at) = (s.tick, a.tick);
            if st == at {
                out.push((*s, *a));
                self.students.pop_front();
                self.agents.pop_front();
                self.resolved_through = Some(st);
            } else if st < at {
                self.students.pop_front();
                self.resolved_through = Some(st);
            } else {
                self.agents.pop_front();
                self.resolved_through = Some(at);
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
        p.push_student(s(0));
        p.push_agent(a(0));
        p.push_agent(a(1)); // the student command of tick 1 is still on its way
        let got: Vec<u64> = p.take().iter().map(|(s, _)| s.tick).collect();
        assert_eq!(got, [0]);
        assert!(p.complete_through(0) && !p.complete_through(1));
        p.push_student(s(1));
        let got: Vec<u64> = p.take().iter().map(|(s, a)| s.tick.min(a.tick)).collect();
        assert_eq!(got, [1]);
        assert!(p.complete_through(1));
    }

    #[test]
    fn a_command_without_counterpart_is_dropped_once_the_other_stream_passes_it() {
        let mut p = Pairs::default();
        p.push_student(s(4));
        p.push_student(s(5));
        p.push_agent(a(5)); // tick 4 was never answered (a restarted SA)
        let got: Vec<u64> = p.take().iter().map(|(s, _)| s.tick).collect();
        assert_eq!(got, [5]);
        assert!(p.complete_through(5));
    }
}
