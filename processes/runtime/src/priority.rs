//! Scheduling priority for the processes the loop must not wait on (the live viewer): on a
//! machine with fewer cores than busy threads, the scheduler then runs the loop's processes
//! first when they wake at the same time as the viewer.

/// Raises this process's nice value by `increment` (lower priority). On Linux a nice value is
/// per thread and inherited by the threads started afterwards: call it before starting any.
pub fn lower_priority(increment: i32) -> std::io::Result<i32> {
    nix::errno::Errno::clear();
    // SAFETY: nice(2) takes an integer and touches no memory of ours.
    let now = unsafe { nix::libc::nice(increment) };
    if now == -1 && nix::errno::Errno::last_raw() != 0 {
        return Err(std::io::Error::last_os_error());
    }
    Ok(now)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_thread_lowered_runs_at_a_higher_nice_value() {
        // In a thread of its own, so that the test runner's other threads keep theirs.
        let (before, after) = std::thread::spawn(|| {
            let before = lower_priority(0).unwrap();
            (before, lower_priority(3).unwrap())
        })
        .join()
        .unwrap();
        assert_eq!(after, (before + 3).min(19));
    }
}
