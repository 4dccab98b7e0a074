//! The one way a process waits: an iceoryx2 wait set over its subscribers' listeners, with an
//! optional fixed-rate interval (the real-time sim) and an idle timeout. The thread sleeps in
//! the kernel until a sample is announced, the interval fires, the timeout passes or a signal
//! arrives; it never spins.

use anyhow::Result;
use core::time::Duration;
use iceoryx2::port::listener::Listener;
use iceoryx2::prelude::*;
use iceoryx2::waitset::WaitSetRunResult;

/// Why the body is called.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wake {
    /// At least one subscriber was announced a sample.
    Event,
    /// The fixed-rate interval fired (and maybe events too).
    Interval,
    /// Nothing for the idle timeout: a chance to reconnect and re-check.
    Idle,
}

/// What the body wants next.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Flow {
    Continue,
    Stop,
}

/// How the loop ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LoopEnd {
    /// The body returned [`Flow::Stop`].
    Stopped,
    /// SIGINT or SIGTERM.
    Signal,
}

/// Calls `body` after every wake-up until it stops or a termination signal arrives.
/// Announcements are consumed before `body` runs; `body` then drains its subscribers.
pub fn run_event_loop(
    listeners: &[&Listener<ipc::Service>],
    interval: Option<Duration>,
    idle: Duration,
    mut body: impl FnMut(Wake) -> Result<Flow>,
) -> Result<LoopEnd> {
    let waitset = WaitSetBuilder::new()
        .create::<ipc::Service>()
        .map_err(|e| anyhow::anyhow!("wait set: {e:?}"))?;
    let mut guards = Vec::with_capacity(listeners.len());
    for l in listeners {
        guards.push(
            waitset
                .attach_notification(*l)
                .map_err(|e| anyhow::anyhow!("attach listener: {e:?}"))?,
        );
    }
    let interval_guard = match interval {
        Some(period) => Some(
            waitset
                .attach_interval(period)
                .map_err(|e| anyhow::anyhow!("attach interval: {e:?}"))?,
        ),
        None => None,
    };
    loop {
        let mut woke_by_event = false;
        let mut woke_by_interval = false;
        let result = waitset
            .wait_and_process_once_with_timeout(
                |id| {
                    match &interval_guard {
                        Some(g) if id.has_event_from(g) => woke_by_interval = true,
                        _ => woke_by_event = true,
                    }
                    CallbackProgression::Continue
                },
                idle,
            )
            .map_err(|e| anyhow::anyhow!("wait: {e:?}"))?;
        match result {
            WaitSetRunResult::TerminationRequest => return Ok(LoopEnd::Signal),
            // The wait was cut short by a signal. For SIGINT / SIGTERM the next wait reports
            // the termination request; anything else (SIGCONT after a stop, which makes
            // epoll_wait fail with EINTR even without a handler) is not a reason to end.
            WaitSetRunResult::Interrupt => continue,
            WaitSetRunResult::StopRequest | WaitSetRunResult::AllEventsHandled => {}
        }
        if woke_by_event {
            for l in listeners {
                l.try_wait(|_| {})
                    .map_err(|e| anyhow::anyhow!("consume wake-ups: {e:?}"))?;
            }
        }
        let wake = if woke_by_interval {
            Wake::Interval
        } else if woke_by_event {
            Wake::Event
        } else {
            Wake::Idle
        };
        if body(wake)? == Flow::Stop {
            return Ok(LoopEnd::Stopped);
        }
    }
}
