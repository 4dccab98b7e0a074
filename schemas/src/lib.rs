//! # zcoach-schemas
//!
//! Wire types shared by the Z-COACH processes and the logger. The payloads arrive with the
//! process set (issue 3); this crate holds the topic names the design fixes already.

/// Topic names of the process set (see DESIGN.md, "Data flow").
pub mod topics {
    pub const SIM_STATE: &str = "sim/state";
    pub const SIM_EVENT: &str = "sim/event";
    pub const INPUT_STUDENT: &str = "input/student";
    pub const SA_AGENT: &str = "sa/agent";
    pub const SA_APPLIED: &str = "sa/applied";
    pub const COACH_COMMAND: &str = "coach/command";
    pub const COACH_EVENT: &str = "coach/event";

    /// Every topic, for the logger and for checks that none is forgotten.
    pub const ALL: [&str; 7] = [
        SIM_STATE,
        SIM_EVENT,
        INPUT_STUDENT,
        SA_AGENT,
        SA_APPLIED,
        COACH_COMMAND,
        COACH_EVENT,
    ];
}

#[cfg(test)]
mod tests {
    #[test]
    fn topic_names_are_unique_and_namespaced() {
        let mut all = super::topics::ALL.to_vec();
        all.sort();
        all.dedup();
        assert_eq!(all.len(), super::topics::ALL.len());
        assert!(super::topics::ALL.iter().all(|t| t.contains('/')));
    }
}
