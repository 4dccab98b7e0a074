//! The ordered stop (Ctrl-C, SIGTERM, a failed session): the producers first, then the
//! logger, which finishes the recording.
//!
//! A producer gets a few seconds. The logger gets them too until it says it has written the
//! finished recording (`FINISHING logger <bytes>`, [`zcoach_runtime::ready`]); from then on
//! its rewrite in canonical order gets a time bounded by the file's size, said in the log. A
//! logger that still does not finish is killed, and its finished `.partial` file is
//! published under the final name as it is (complete, but in arrival order), so a stop never
//! leaves a `.partial` the next start refuses.

use crate::Supervisor;
use crate::launch::{ordering_of, partial_of};
use core::time::Duration;
use nix::sys::signal::Signal;
use std::time::Instant;
use zcoach_runtime::ready::{finish_budget, finishing_bytes};
use zcoach_schemas::codes::ProcessCode;

/// What a process gets to stop before it is killed.
const STOP_TIME: Duration = Duration::from_secs(5);

impl Supervisor {
    /// Stops the producers, then the logger; kills what does not stop.
    pub(crate) fn shutdown(&mut self) {
        let producers = [
            ProcessCode::Coach,
            ProcessCode::Input,
            ProcessCode::Sa,
            ProcessCode::Sim,
            ProcessCode::Viewer,
        ];
        self.stop_group(&producers);
        let finishing = self.stop_group(&[ProcessCode::Logger]);
        // The current logger's file (a restarted logger writes NAME-N.mcap).
        let output = self.outputs.last().unwrap_or(&self.output).clone();
        if let Some(bytes) = finishing.filter(|_| !output.exists()) {
            publish_unordered(&output, bytes);
        }
        clean_up_bounded(self.bus.session());
    }

    /// SIGTERM to `group`, then waits; returns the size the logger said it finished, if it was
    /// killed after saying so.
    fn stop_group(&mut self, group: &[ProcessCode]) -> Option<u64> {
        for p in self.procs.iter().filter(|p| group.contains(&p.code)) {
            p.signal(Signal::SIGTERM);
        }
        let mut deadline = Instant::now() + STOP_TIME;
        let mut finishing = None;
        while Instant::now() < deadline
            && self
                .procs
                .iter()
                .any(|p| group.contains(&p.code) && p.running())
        {
            while let Ok(line) = self.lines.try_recv() {
                let bytes = finishing_bytes(&line.text);
                if let Some(bytes) = bytes.filter(|_| line.process == ProcessCode::Logger) {
                    let budget = finish_budget(bytes);
                    zcoach_runtime::elog!(
                        "zcoach-supervisor: the logger is writing the finished recording ({:.1} MB) \
                         in canonical order: waiting up to {} s",
                        bytes as f64 / 1e6,
                        budget.as_secs()
                    );
                    deadline = Instant::now() + budget;
                    finishing = Some(bytes);
                }
            }
            for p in self.procs.iter_mut() {
                let _ = p.poll();
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let mut killed = false;
        for p in self
            .procs
            .iter_mut()
            .filter(|p| group.contains(&p.code) && p.running())
        {
            zcoach_runtime::elog!("zcoach-supervisor: {} did not stop, killing it", p.name());
            p.signal(Signal::SIGKILL);
            std::thread::sleep(Duration::from_millis(50));
            let _ = p.poll();
            killed = true;
        }
        finishing.filter(|_| killed)
    }
}

/// What iceoryx2's clean-up of the stopped processes' resources gets before the supervisor
/// goes on without it.
const CLEANUP_TIME: Duration = Duration::from_secs(5);

/// iceoryx2's clean-up of what the stopped (or killed) processes left in the session's domain,
/// on a thread of its own with a node of its own, given `CLEANUP_TIME`: once, after a logger
/// that did not stop on SIGTERM was killed, the supervisor's own clean-up call never returned
/// and `zcoach up` hung (a `.ci/run` of the no-device test). A clean-up that does not finish
/// is left to the next start of the session, which clears an idle domain before anything runs.
fn clean_up_bounded(session: &str) {
    let (done, finished) = std::sync::mpsc::channel();
    let session = session.to_string();
    let spawned = std::thread::Builder::new()
        .name("iceoryx2-cleanup".into())
        .spawn(move || {
            let counts = zcoach_runtime::Bus::with_cleanup(&session, "supervisor-cleanup", false)
                .map(|bus| bus.clean_dead_nodes());
            let _ = done.send(counts);
        });
    if spawned.is_err() {
        return;
    }
    if finished.recv_timeout(CLEANUP_TIME).is_err() {
        zcoach_runtime::elog!(
            "zcoach-supervisor: the clean-up of the stopped processes' shared memory did not \
             finish in {} s: the next start of this session removes what is left",
            CLEANUP_TIME.as_secs()
        );
    }
}

/// The logger was killed in its rewrite: its `.partial` is a finished recording (summary and
/// index written, `bytes` long); the half-written `.ordering` is the logger's own scratch file
/// and goes, the partial takes the final name (never over a file).
fn publish_unordered(output: &std::path::Path, bytes: u64) {
    let (partial, ordering) = (partial_of(output), ordering_of(output));
    let whole = std::fs::metadata(&partial).is_ok_and(|m| m.len() == bytes);
    if !whole {
        return;
    }
    let _ = std::fs::remove_file(&ordering);
    match zcoach_runtime::publish::publish(&partial, output) {
        Ok(()) => zcoach_runtime::elog!(
            "zcoach-supervisor: the rewrite in canonical order did not finish: the finished \
                 recording is published as written (complete, in arrival order): {}",
            output.display()
        ),
        Err(e) => zcoach_runtime::elog!(
            "zcoach-supervisor: cannot give {} its final name {}: {e}",
            partial.display(),
            output.display()
        ),
    }
}
