//! Watching a running set: the newest tick, the trials and the status line, the processes'
//! lines and deaths (restarted where a restart repairs them), until the session completes,
//! a process fails for good, the driver ends it, or a signal.

use crate::children::{describe, optional, restartable, status_value};
use crate::launch::{numbered, set_output};
use crate::{DRIVER_ENDED, Outcome, Supervisor, say};
use anyhow::Result;
use core::time::Duration;
use indicatif::ProgressBar;
use zcoach_schemas::codes::{CoachEventKind, ProcessCode, SimEventKind, SystemEventKind};

impl Supervisor {
    pub(crate) fn update_status(&mut self) {
        // The newest tick, so that system events carry the tick they happened at.
        let mut newest = None;
        let _ = self
            .states
            .drain(|s| newest = Some((s.tick, s.speed, s.run_tick)));
        if let Some((t, speed, run_tick)) = newest {
            self.last_tick = self.last_tick.max(t);
            self.car = Some((speed, run_tick as f64 * self.period));
        }
        let mut events = Vec::new();
        let _ = self.sim_events.drain(|e| events.push(e));
        for e in events {
            self.trials.sim_event(&e);
            self.last_tick = self.last_tick.max(e.tick);
            if SimEventKind::from_code(e.kind) == Some(SimEventKind::Lap) {
                self.status = format!("{} · lap {:.1} s", self.status, e.value);
            }
        }
        let trials = &mut self.trials;
        let limit = &mut self.limit;
        let _ = self.commands.drain(|c| {
            trials.command(&c);
            *limit = (c.finished == 0).then_some((c.time_limit, c.tick));
        });
        if let Some(g) = self.gates.as_mut() {
            let shown = g.take();
            self.end_asked |= shown.end.is_some();
            self.words.extend(shown.lines);
            if let Some(status) = shown.status {
                self.status = status;
            }
        }
        let mut events = Vec::new();
        let _ = self.coach_events.drain(|e| events.push(e));
        for e in &events {
            self.trials.event(e);
        }
        for e in events {
            self.last_tick = self.last_tick.max(e.tick);
            match CoachEventKind::from_code(e.kind) {
                // With gates the status is the gates' (in a driver's words).
                Some(CoachEventKind::TrialStart) if self.gates.is_none() => {
                    self.status = format!("stage {} · trial {}", e.stage, e.trial + 1)
                }
                Some(CoachEventKind::SkillChosen) => {
                    self.status = format!("{} · skill chosen", self.status)
                }
                _ => {}
            }
        }
    }

    /// Watches the set until the session completes, a process fails for good, or a signal.
    pub(crate) fn watch(&mut self, bar: &ProgressBar) -> Result<Outcome> {
        loop {
            if self
                .bus
                // Often enough to take every state long before its 1024-sample buffer
                // fills (publishers wait on a full buffer): 100,000 ticks/s of lockstep.
                .termination_requested_after(Duration::from_millis(10))
            {
                return Ok(Outcome::Interrupted("SIGINT or SIGTERM"));
            }
            if DRIVER_ENDED.load(std::sync::atomic::Ordering::Relaxed) {
                return Ok(Outcome::EndedByDriver);
            }
            if self.end_asked {
                return Ok(Outcome::EndedByExperimenter);
            }
            self.take_lines();
            for words in std::mem::take(&mut self.words) {
                say(bar, format!("zcoach-supervisor: {words}"));
            }
            let _ = self.system.update_connections();
            self.update_status();
            let restarts: u32 = self.procs.iter().map(|p| p.restarts).sum();
            let car = self.car.map_or_else(String::new, |(speed, t)| {
                // The trial's time, not the run's: a practice trial is many runs.
                let left = match (self.gates.is_some(), self.limit) {
                    (true, Some((limit, first))) => {
                        let elapsed = self.last_tick.saturating_sub(first) as f64 * self.period;
                        format!(" · {}", crate::gates::time_left(limit, elapsed))
                    }
                    _ => String::new(),
                };
                format!(
                    " · {:.0} km/h · {}{left}",
                    speed * 3.6,
                    zcoach_core::lap_clock::lap_clock(t)
                )
            });
            bar.set_message(format!(
                "{}{car} · tick {} · restarts {restarts}",
                self.status, self.last_tick
            ));
            bar.tick();
            for i in 0..self.procs.len() {
                if self.procs[i].given_up {
                    continue;
                }
                let Some(status) = self.procs[i].poll()? else {
                    continue;
                };
                if status.success() {
                    continue;
                }
                self.take_last_words();
                let name = self.procs[i].name();
                say(
                    bar,
                    format!(
                        "zcoach-supervisor: {name} (pid {}) died: {}",
                        self.procs[i].pid,
                        describe(&status)
                    ),
                );
                self.system_event(SystemEventKind::ProcessDied, i, status_value(&status));
                let code = self.procs[i].code;
                // A dead logger's ports stay until its successor is subscribed: the
                // publishers block on its full buffer meanwhile, so nothing is sent that the
                // successor's history would not cover (see zcoach-logger).
                let (cleaned, _) = if code == ProcessCode::Logger {
                    (0, 0)
                } else {
                    self.bus.clean_dead_nodes()
                };
                // A logger that cannot write its file would fail the same way again, and one
                // that dies after the coach ended the session has nothing left to receive
                // (a successor would wait for an end that has passed).
                let storage = status.code() == Some(i32::from(zcoach_runtime::ready::EXIT_STORAGE));
                let session_over = self.proc_mut(ProcessCode::Coach).done;
                let hopeless = code == ProcessCode::Logger && (storage || session_over);
                if optional(code) && self.procs[i].restarts >= self.max_restarts {
                    let why = format!(
                        "{name} died {} times; last lines of {}:\n{}",
                        self.procs[i].restarts + 1,
                        self.procs[i].log.display(),
                        self.procs[i].log_tail(5)
                    );
                    self.give_up(code, &why, bar);
                    continue;
                }
                if hopeless || !restartable(code) || self.procs[i].restarts >= self.max_restarts {
                    self.system_event(SystemEventKind::ProcessFailed, i, status_value(&status));
                    if code == ProcessCode::Logger {
                        // No successor comes: its dead ports go now, so that a producer
                        // blocked on its full buffer is released and stops when asked (it
                        // was killed after 5 s when the disk filled on a loaded machine).
                        self.bus.clean_dead_nodes();
                    }
                    let why = if storage {
                        " (it cannot write the recording)"
                    } else if hopeless {
                        " (while finishing the recording)"
                    } else {
                        ""
                    };
                    return Ok(Outcome::Failed(format!(
                        "{name} failed{why} ({}, {} restarts); last lines of {}:\n{}",
                        describe(&status),
                        self.procs[i].restarts,
                        self.procs[i].log.display(),
                        self.procs[i].log_tail(10)
                    )));
                }
                self.procs[i].restarts += 1;
                // A successor takes the topics' history: it knows it is one.
                if !self.procs[i].args.iter().any(|a| a == "--resume") {
                    self.procs[i].args.push("--resume".into());
                }
                if code == ProcessCode::Logger {
                    let n = self.procs[i].restarts;
                    let next = numbered(&self.output, n);
                    set_output(&mut self.procs[i].args, &next);
                    self.outputs.push(next.clone());
                    say(
                        bar,
                        format!(
                            "zcoach-supervisor: the recording continues in {} (the cut file stays as .partial; `zcoach mcap recover` repairs it)",
                            next.display()
                        ),
                    );
                }
                self.start(code)?;
                let cleaned = if code == ProcessCode::Logger {
                    self.wait_ready(&[ProcessCode::Logger], Duration::from_secs(60))?;
                    self.bus.clean_dead_nodes().0
                } else {
                    cleaned
                };
                self.system_event(SystemEventKind::ProcessRestarted, i, cleaned as i64);
            }
            if self.procs.iter().all(|p| p.done || optional(p.code)) {
                self.finish_optional();
                return Ok(Outcome::Complete);
            }
        }
    }
}
