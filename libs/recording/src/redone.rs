//! Trials the experimenter redid. A redo ends the attempt under way and runs the trial again
//! under the same number, so a recording can hold two attempts of one trial: both are kept in
//! the file (nothing a participant did is lost), and the reader sets the earlier ones aside,
//! so that every analysis reads the attempt that counts. An attempt begins with its trial's
//! command; a later command for the same trial supersedes every message of that trial before
//! it.

use crate::Recording;
use std::collections::BTreeMap;
use zcoach_schemas::*;

/// An attempt of a trial that was redone, set aside by the reader.
#[derive(Debug, Clone, PartialEq)]
pub struct RedoneAttempt {
    pub trial: u32,
    /// Its first and last tick.
    pub first_tick: u64,
    pub last_tick: u64,
    /// Its `sim/state` messages (kept in `Recording::redone_states`).
    pub states: usize,
}

/// A message of one trial at one tick.
trait OfTrial {
    fn at(&self) -> (u32, u64);
}

macro_rules! of_trial {
    ($($t:ty),+) => {
        $(impl OfTrial for $t {
            fn at(&self) -> (u32, u64) {
                (self.trial, self.tick)
            }
        })+
    };
}

of_trial!(
    SimState,
    SimEvent,
    StudentInput,
    StudentTruth,
    AgentCommand,
    AppliedCommand,
    CoachCommand,
    CoachEvent,
    CoachFeedback
);

/// Moves the messages before `redo[trial]` out of `v` (returns them).
fn split<M: OfTrial + Copy>(v: &mut Vec<M>, redo: &BTreeMap<u32, u64>) -> Vec<M> {
    let superseded = |m: &M| {
        let (trial, tick) = m.at();
        redo.get(&trial).is_some_and(|first| tick < *first)
    };
    let (old, kept): (Vec<M>, Vec<M>) = v.iter().partition(|m| superseded(m));
    *v = kept;
    old
}

/// Each redone trial's attempts: the ticks its commands began them at, in order (trials with
/// more than one command only).
fn attempt_starts(commands: &[CoachCommand]) -> BTreeMap<u32, Vec<u64>> {
    let mut starts: BTreeMap<u32, Vec<u64>> = BTreeMap::new();
    for c in commands.iter().filter(|c| c.finished == 0) {
        starts.entry(c.trial).or_default().push(c.tick);
    }
    starts.retain(|_, ticks| ticks.len() > 1);
    starts.values_mut().for_each(|t| t.sort_unstable());
    starts
}

impl Recording {
    /// Sets the redone attempts aside: their messages leave the typed lists (their states
    /// go to `redone_states`) and each is listed in `redone`.
    pub(crate) fn set_aside_redone(&mut self) {
        let starts = attempt_starts(&self.commands);
        let redo: BTreeMap<u32, u64> = starts
            .iter()
            .filter_map(|(trial, ticks)| ticks.last().map(|t| (*trial, *t)))
            .collect();
        if redo.is_empty() {
            return;
        }
        let states = split(&mut self.states, &redo);
        split(&mut self.sim_events, &redo);
        split(&mut self.students, &redo);
        split(&mut self.truths, &redo);
        split(&mut self.agents, &redo);
        split(&mut self.applied, &redo);
        split(&mut self.commands, &redo);
        split(&mut self.coach_events, &redo);
        split(&mut self.feedback, &redo);
        self.redone = starts
            .iter()
            .flat_map(|(trial, ticks)| {
                let states = &states;
                ticks.windows(2).map(move |w| {
                    let of: Vec<u64> = states
                        .iter()
                        .filter(|s| s.trial == *trial && (w[0]..w[1]).contains(&s.tick))
                        .map(|s| s.tick)
                        .collect();
                    RedoneAttempt {
                        trial: *trial,
                        first_tick: w[0],
                        last_tick: of.last().copied().unwrap_or(w[0]),
                        states: of.len(),
                    }
                })
            })
            .collect();
        self.redone_states = states;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bytemuck::Zeroable;

    fn state(trial: u32, tick: u64) -> SimState {
        let mut s = SimState::zeroed();
        s.trial = trial;
        s.tick = tick;
        s
    }

    fn command(trial: u32, tick: u64) -> CoachCommand {
        let mut c = CoachCommand::zeroed();
        c.trial = trial;
        c.tick = tick;
        c
    }

    #[test]
    fn a_redone_attempt_is_set_aside_and_the_redo_kept() {
        let mut r = Recording {
            // Trial 0, then trial 1 twice (redone at tick 6), then trial 2.
            commands: vec![command(0, 0), command(1, 3), command(1, 7), command(2, 10)],
            states: [(0, 0..3), (1, 3..7), (1, 7..10), (2, 10..12)]
                .into_iter()
                .flat_map(|(trial, ticks)| ticks.map(move |t| state(trial, t)))
                .collect(),
            ..Default::default()
        };
        r.set_aside_redone();
        assert_eq!(
            r.redone,
            vec![RedoneAttempt {
                trial: 1,
                first_tick: 3,
                last_tick: 6,
                states: 4
            }]
        );
        let ticks: Vec<u64> = r.states.iter().map(|s| s.tick).collect();
        assert_eq!(ticks, [0, 1, 2, 7, 8, 9, 10, 11]);
        assert_eq!(r.commands.len(), 3, "the redo's command stays");
        assert_eq!(r.redone_states.len(), 4);
    }

    #[test]
    fn a_trial_redone_twice_has_two_attempts_set_aside() {
        let mut r = Recording {
            commands: vec![command(0, 0), command(0, 4), command(0, 6)],
            states: (0..9).map(|t| state(0, t)).collect(),
            ..Default::default()
        };
        r.set_aside_redone();
        let spans: Vec<(u64, u64, usize)> = r
            .redone
            .iter()
            .map(|a| (a.first_tick, a.last_tick, a.states))
            .collect();
        assert_eq!(spans, [(0, 3, 4), (4, 5, 2)]);
        assert_eq!(r.states.len(), 3);
    }

    #[test]
    fn a_recording_without_a_redo_is_untouched() {
        let mut r = Recording {
            commands: vec![command(0, 0), command(1, 3)],
            states: (0..6).map(|t| state((t >= 3) as u32, t)).collect(),
            ..Default::default()
        };
        r.set_aside_redone();
        assert!(r.redone.is_empty());
        assert_eq!(r.states.len(), 6);
    }
}
