//! What a process answers on its first wake-up.
//!
//! A restarted SA or input process receives the topics' history (up to 1024 samples), which
//! holds states its predecessor already answered: it answers only the newest, and the sim's
//! clock carries on from there. A process on its first start answers every state it finds,
//! however many arrived before it woke (a loaded machine, a real-time clock): dropping them
//! lost tick 0 of `input/student`, `sa/agent` and `sa/applied` silently.

/// How many of the `found` states of a wake-up to skip (the oldest first).
pub fn states_to_skip(found: usize, first_wake: bool, resumed: bool) -> usize {
    if first_wake && resumed {
        found.saturating_sub(1)
    } else {
        0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_first_start_answers_every_state_a_restart_only_the_newest() {
        assert_eq!(
            states_to_skip(3, true, false),
            0,
            "first start: ticks 0, 1, 2"
        );
        assert_eq!(states_to_skip(3, true, true), 2, "restart: only the newest");
        assert_eq!(states_to_skip(3, false, true), 0, "later wake-ups: all");
        assert_eq!(states_to_skip(0, true, true), 0);
    }
}
