//! The small enumerations carried as `uint8` fields. Each has a fixed code (recordings outlive
//! the code), a name for tools, and a checked conversion back from the wire.

/// Declares a `u8`-coded enum with names and a checked `from_code`.
macro_rules! codes {
    ($(#[$meta:meta])* $name:ident { $($(#[$vmeta:meta])* $variant:ident = $code:literal => $text:literal,)+ }) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        #[repr(u8)]
        pub enum $name {
            $($(#[$vmeta])* $variant = $code,)+
        }

        impl $name {
            pub const ALL: &'static [$name] = &[$($name::$variant,)+];

            pub fn code(self) -> u8 {
                self as u8
            }

            pub fn from_code(code: u8) -> Option<Self> {
                match code {
                    $($code => Some($name::$variant),)+
                    _ => None,
                }
            }

            pub fn name(self) -> &'static str {
                match self {
                    $($name::$variant => $text,)+
                }
            }
        }
    };
}

codes! {
    /// Shared-autonomy mode in force (the alphas travel beside it).
    ModeCode {
        Baseline = 0 => "baseline",
        StrongSa = 1 => "strong-sa",
        WeakSa = 2 => "weak-sa",
        SkillSa = 3 => "skill-sa",
        SelfPractice = 4 => "self-practice",
        Custom = 5 => "custom",
    }
}

codes! {
    /// A command channel (the SkillSA skill, the zpd argmax).
    ChannelCode {
        Steer = 0 => "steer",
        Throttle = 1 => "throttle",
        Brake = 2 => "brake",
    }
}

codes! {
    /// How a simulated student learns (the study's `[learning] model`).
    LearningModelCode {
        None = 0 => "none",
        Practice = 1 => "practice",
        Proximal = 2 => "proximal",
    }
}

/// "No channel" in a channel field.
pub const NO_CHANNEL: u8 = 255;

codes! {
    /// Stage-2 / stage-4 condition of a participant.
    ConditionCode {
        /// StrongSA in stage 2, self-practice in stage 4.
        StrongSelfPractice = 0 => "strong-sa/self-practice",
        /// WeakSA in stage 2, self-practice in stage 4.
        WeakSelfPractice = 1 => "weak-sa/self-practice",
        /// StrongSA in stage 2, SkillSA coaching in stage 4.
        StrongSkillSa = 2 => "strong-sa/skill-sa",
        /// WeakSA in stage 2, SkillSA coaching in stage 4.
        WeakSkillSa = 3 => "weak-sa/skill-sa",
    }
}

codes! {
    /// What a `sim/event` reports.
    SimEventKind {
        LaneInvasion = 0 => "lane-invasion",
        OffTrackStart = 1 => "off-track-start",
        OffTrackEnd = 2 => "off-track-end",
        /// The car was put back at the start (practice reset).
        Reset = 3 => "reset",
        Lap = 4 => "lap",
        /// The trial is over (reason in `reason`); the sim waits for the next command.
        TrialOver = 5 => "trial-over",
        /// The car was put back on the track where it left it (value: seconds off it).
        Recovered = 6 => "recovered",
    }
}

codes! {
    /// Why a trial (or a practice run) ended.
    EndReason {
        None = 0 => "none",
        LapComplete = 1 => "lap-complete",
        TimeLimit = 2 => "time-limit",
        PracticeOver = 3 => "practice-over",
        Stuck = 4 => "stuck",
        ResetRequested = 5 => "reset-requested",
        /// Practice: the car went too far beyond the lane edge.
        OffTrack = 6 => "off-track",
        /// The experimenter redid the trial: this attempt was set aside and the trial runs
        /// again under the same number.
        Redone = 7 => "redone",
    }
}

codes! {
    /// What a `coach/event` reports.
    CoachEventKind {
        TrialStart = 0 => "trial-start",
        TrialEnd = 1 => "trial-end",
        ZpdScores = 2 => "zpd-scores",
        SkillChosen = 3 => "skill-chosen",
        SessionEnd = 4 => "session-end",
    }
}

codes! {
    /// What a `session/control` request asks.
    ControlKind {
        Start = 0 => "start",
        Pause = 1 => "pause",
        Resume = 2 => "resume",
        Redo = 3 => "redo",
        Note = 4 => "note",
        End = 5 => "end",
    }
}

codes! {
    /// Who asked.
    ByCode {
        Driver = 0 => "driver",
        Experimenter = 1 => "experimenter",
        Coach = 255 => "coach",
    }
}

codes! {
    /// What a `coach/gate` event records.
    GateKind {
        /// The trial is announced; the car waits for the start. Text: what the driver is told.
        Briefing = 0 => "briefing",
        /// The start was pressed (by whom, after how long).
        Started = 1 => "started",
        Countdown = 2 => "countdown",
        /// The trial's command is out: the car may go.
        Go = 3 => "go",
        /// The trial is over. Text: what the driver is told of it.
        Result = 4 => "result",
        Note = 5 => "note",
        Paused = 6 => "paused",
        Resumed = 7 => "resumed",
        Redone = 8 => "redone",
    }
}

codes! {
    /// What a `system/event` reports (supervisor and logger).
    SystemEventKind {
        ProcessStarted = 0 => "process-started",
        ProcessDied = 1 => "process-died",
        ProcessRestarted = 2 => "process-restarted",
        ProcessFailed = 3 => "process-failed",
        /// The logger saw a tick missing on a per-tick topic.
        TickGap = 4 => "tick-gap",
        /// The real-time loop could not run for longer than two periods (a process it waits
        /// on, such as a stopped logger, held it); value: the stall in milliseconds.
        LoopStall = 5 => "loop-stall",
    }
}

codes! {
    /// A process of the set (for system events).
    ProcessCode {
        Sim = 0 => "sim",
        Input = 1 => "input",
        Sa = 2 => "sa",
        Coach = 3 => "coach",
        Logger = 4 => "logger",
        Supervisor = 5 => "supervisor",
        Viewer = 6 => "viewer",
    }
}

codes! {
    /// Where the student's commands come from.
    InputSourceCode {
        Simulated = 0 => "simulated",
        Gamepad = 1 => "gamepad",
        Keyboard = 2 => "keyboard",
        Replay = 3 => "replay",
        Expert = 4 => "expert",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_round_trip_and_unknown_codes_are_refused() {
        for m in ModeCode::ALL {
            assert_eq!(ModeCode::from_code(m.code()), Some(*m));
        }
        for k in SimEventKind::ALL {
            assert_eq!(SimEventKind::from_code(k.code()), Some(*k));
        }
        assert_eq!(ModeCode::from_code(200), None);
        assert_eq!(ChannelCode::from_code(NO_CHANNEL), None);
        assert_eq!(ProcessCode::Sa.name(), "sa");
    }
}
