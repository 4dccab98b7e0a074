//! Topic names of the process set (see DESIGN.md, "Data flow").

pub const SIM_STATE: &str = "sim/state";
pub const SIM_EVENT: &str = "sim/event";
pub const INPUT_STUDENT: &str = "input/student";
pub const INPUT_TRUTH: &str = "input/truth";
pub const SA_AGENT: &str = "sa/agent";
pub const SA_APPLIED: &str = "sa/applied";
pub const COACH_COMMAND: &str = "coach/command";
pub const COACH_EVENT: &str = "coach/event";
pub const COACH_FEEDBACK: &str = "coach/feedback";
pub const SYSTEM_EVENT: &str = "system/event";
pub const SESSION_CONTROL: &str = "session/control";
pub const COACH_GATE: &str = "coach/gate";

/// Every topic, for the logger and for checks that none is forgotten.
pub const ALL: [&str; 10] = [
    SIM_STATE,
    SIM_EVENT,
    INPUT_STUDENT,
    INPUT_TRUTH,
    SA_AGENT,
    SA_APPLIED,
    COACH_COMMAND,
    COACH_EVENT,
    COACH_FEEDBACK,
    SYSTEM_EVENT,
];

/// The topics of a session with gates (a person at the wheel in real time): recorded only
/// there, so that every other session's recording is what it was.
pub const GATED: [&str; 2] = [SESSION_CONTROL, COACH_GATE];

/// Topics with one message per sim tick: their ticks must be contiguous in a recording.
pub const PER_TICK: [&str; 4] = [SIM_STATE, INPUT_STUDENT, SA_AGENT, SA_APPLIED];

#[cfg(test)]
mod tests {
    #[test]
    fn topic_names_are_unique_and_namespaced() {
        let mut all = super::ALL.to_vec();
        all.sort();
        all.dedup();
        assert_eq!(all.len(), super::ALL.len());
        assert!(super::ALL.iter().all(|t| t.contains('/')));
        assert!(super::PER_TICK.iter().all(|t| super::ALL.contains(t)));
        assert!(super::GATED.iter().all(|t| !super::ALL.contains(t)));
    }
}
