//! Typed topics over iceoryx2: a publish-subscribe service for the payload plus an event
//! service of the same name, so that a send wakes every subscriber's wait set.
//!
//! Quality of service is fixed here, in one place, because iceoryx2 refuses to open a service
//! with settings other than those it was created with:
//! - subscriber buffers hold [`BUFFER`] samples and publishers retry until delivered (no
//!   silent overflow): under normal operation nothing is dropped, a slow logger slows the loop
//!   instead of losing ticks. 1024 samples is 51 s of 20 Hz ticks, far more than any consumer
//!   falls behind in lockstep, where each hop waits for the previous one anyway.
//! - every topic keeps a history of [`HISTORY`] samples (as many as a buffer), so a process
//!   restarted mid-trial receives the latest state, student command and coach command on
//!   connecting and the loop resumes where it stopped. The logger relies on it too: see
//!   zcoach-logger for how a restarted logger recovers what its predecessor had not flushed.

use anyhow::{Context, Result};
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::prelude::*;
use zcoach_schemas::Message;

/// Subscriber buffer per topic (samples).
pub const BUFFER: usize = 1024;
/// Samples replayed to a subscriber that connects late (a restarted process).
pub const HISTORY: usize = BUFFER;
/// Ports per service: room for a restarted process whose dead ports are not yet cleaned.
const MAX_PORTS: usize = 8;
const MAX_NODES: usize = 32;

type Ipc = ipc::Service;

/// The iceoryx2 file prefix of a session: `zc` + the FNV-1a hash of its name + `_` (names
/// may hold characters a file name may not). iceoryx2 scans for dead nodes, on every node's
/// creation and service open, only among the files of its own prefix; with one shared domain,
/// any process starting in a parallel session removed a killed logger's ports before its
/// successor had subscribed, and the publishers ran on past the history it recovers from.
pub fn domain_prefix(session: &str) -> String {
    let hash = session.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    });
    format!("zc{hash:016x}_")
}

/// The session's domain with every file of its prefix removed, when none of its processes
/// is alive: what a set stopped while its processes were still opening their topics leaves
/// behind (a topic half made, `HangsInCreation` for every later opener, which no dead-node
/// clean-up removes) goes with it. The caller holds the session's lock, so nothing else of the
/// session can be starting; other sessions' files have other prefixes. Returns the files
/// removed, or `None` when a process of the session is alive (nothing is touched).
pub fn reset_idle_domain(session: &str) -> Result<Option<usize>> {
    crate::session::check_name(session)?;
    let prefix = domain_prefix(session);
    let mut config = Config::global_config().clone();
    config.global.prefix = FileName::new(prefix.as_bytes())
        .map_err(|e| anyhow::anyhow!("iceoryx2 file prefix for session {session}: {e:?}"))?;
    let mut alive = 0;
    Node::<Ipc>::list(&config, |state| {
        if matches!(state, NodeState::Alive(_)) {
            alive += 1;
        }
        CallbackProgression::Continue
    })
    .map_err(|e| anyhow::anyhow!("cannot list the nodes of session {session}: {e:?}"))?;
    if alive > 0 {
        return Ok(None);
    }
    let root = std::path::PathBuf::from(config.global.root_path().to_string());
    let mut removed = 0;
    for dir in [root.as_path(), std::path::Path::new("/dev/shm")] {
        removed += remove_prefixed(dir, &prefix, 2);
    }
    Ok(Some(removed))
}

/// Removes the files under `dir` (to `depth` levels) whose names start with `prefix`.
fn remove_prefixed(dir: &std::path::Path, prefix: &str, depth: u32) -> usize {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return 0;
    };
    let mut removed = 0;
    for entry in entries.flatten() {
        let path = entry.path();
        let is_dir = entry.file_type().is_ok_and(|t| t.is_dir());
        if is_dir && depth > 0 {
            removed += remove_prefixed(&path, prefix, depth - 1);
        } else if !is_dir
            && entry.file_name().to_string_lossy().starts_with(prefix)
            && std::fs::remove_file(&path).is_ok()
        {
            removed += 1;
        }
    }
    removed
}

/// One process's handle on a session's topics.
pub struct Bus {
    node: Node<Ipc>,
    session: String,
}

impl Bus {
    /// Joins session `session` as node `process`. Each session is its own iceoryx2 domain
    /// (see [`domain_prefix`]) with services named `zcoach/<session>/<topic>`, so sessions and
    /// parallel tests never see each other's services, nor each other's dead processes.
    pub fn new(session: &str, process: &str) -> Result<Self> {
        Self::with_cleanup(session, process, true)
    }

    /// Like [`Bus::new`]; with `clean_dead = false` the node does not remove dead processes'
    /// ports when it is created or opens a service (iceoryx2 does by default). A restarted
    /// logger joins that way, so the publishers stay blocked on its dead predecessor's full
    /// buffer until it is subscribed and the supervisor cleans up.
    pub fn with_cleanup(session: &str, process: &str, clean_dead: bool) -> Result<Self> {
        crate::session::check_name(session)?;
        // iceoryx2 warns that no config file was loaded on every start; only errors matter here.
        set_log_level_from_env_or(LogLevel::Error);
        let name = NodeName::new(&format!("zcoach-{process}"))
            .map_err(|e| anyhow::anyhow!("node name for {process}: {e:?}"))?;
        let mut config = Config::global_config().clone();
        config.global.prefix = FileName::new(domain_prefix(session).as_bytes())
            .map_err(|e| anyhow::anyhow!("iceoryx2 file prefix for session {session}: {e:?}"))?;
        config.global.node.cleanup_dead_nodes_on_creation &= clean_dead;
        config.global.service.cleanup_dead_nodes_on_open &= clean_dead;
        let node = NodeBuilder::new()
            .name(&name)
            .config(&config)
            .create::<Ipc>()
            .map_err(|e| anyhow::anyhow!("iceoryx2 node for {process}: {e:?}"))?;
        Ok(Self {
            node,
            session: session.to_string(),
        })
    }

    pub fn node(&self) -> &Node<Ipc> {
        &self.node
    }

    /// The session's nodes now: (alive, dead), this one included. Listing failures count as
    /// no nodes (the numbers are for reports and tests).
    pub fn node_counts(&self) -> (usize, usize) {
        let (mut alive, mut dead) = (0, 0);
        let _ = Node::<Ipc>::list(self.node.config(), |state| {
            match state {
                NodeState::Alive(_) => alive += 1,
                NodeState::Dead(_) => dead += 1,
                _ => {}
            }
            CallbackProgression::Continue
        });
        (alive, dead)
    }

    /// The session this bus belongs to.
    pub fn session(&self) -> &str {
        &self.session
    }

    /// Removes what dead processes left in shared memory (their ports, nodes, locks).
    pub fn clean_dead_nodes(&self) -> (u64, u64) {
        let state = self.node.try_cleanup_dead_nodes();
        (state.cleanups, state.failed_cleanups)
    }

    /// Sleeps for `period`; true if SIGINT or SIGTERM arrived. A sleep cut short by another
    /// signal (SIGCONT after Ctrl-Z, a child's SIGCHLD) is not a termination request.
    pub fn termination_requested_after(&self, period: core::time::Duration) -> bool {
        match self.node.wait(period) {
            Ok(()) => false,
            Err(iceoryx2::node::NodeWaitFailure::TerminationRequest) => true,
            // Cut short: a pending SIGINT / SIGTERM shows on the check without sleeping.
            Err(iceoryx2::node::NodeWaitFailure::Interrupt) => {
                self.node.wait(core::time::Duration::ZERO).is_err()
            }
        }
    }

    fn service_name(&self, topic: &str) -> Result<ServiceName> {
        let full = format!("zcoach/{}/{topic}", self.session);
        ServiceName::new(&full).map_err(|e| anyhow::anyhow!("service name {full}: {e:?}"))
    }

    fn services<M: Message>(
        &self,
    ) -> Result<(
        iceoryx2::service::port_factory::publish_subscribe::PortFactory<Ipc, M, ()>,
        iceoryx2::service::port_factory::event::PortFactory<Ipc>,
    )> {
        let name = self.service_name(M::TOPIC)?;
        let pubsub = self
            .node
            .service_builder(&name)
            .publish_subscribe::<M>()
            .history_size(HISTORY)
            .subscriber_max_buffer_size(BUFFER)
            .enable_safe_overflow(false)
            .max_publishers(MAX_PORTS)
            .max_subscribers(MAX_PORTS)
            .max_nodes(MAX_NODES)
            .open_or_create()
            .map_err(|e| anyhow::anyhow!("topic {}: {e:?}", M::TOPIC))?;
        let event = self
            .node
            .service_builder(&name)
            .event()
            .max_notifiers(MAX_PORTS)
            .max_listeners(MAX_PORTS)
            .max_nodes(MAX_NODES)
            .open_or_create()
            .map_err(|e| anyhow::anyhow!("wake-up events of {}: {e:?}", M::TOPIC))?;
        Ok((pubsub, event))
    }

    pub fn publisher<M: Message>(&self) -> Result<Publisher<M>> {
        let (pubsub, event) = self.services::<M>()?;
        let publisher = pubsub
            .publisher_builder()
            .backpressure_strategy(BackpressureStrategy::RetryUntilDelivered)
            .create()
            .map_err(|e| anyhow::anyhow!("publisher on {}: {e:?}", M::TOPIC))?;
        let notifier = event
            .notifier_builder()
            .create()
            .map_err(|e| anyhow::anyhow!("notifier on {}: {e:?}", M::TOPIC))?;
        Ok(Publisher {
            publisher,
            notifier,
            sent: 0,
        })
    }

    pub fn subscriber<M: Message>(&self) -> Result<Subscriber<M>> {
        self.subscriber_with_buffer(BUFFER)
    }

    /// A subscriber with a smaller buffer than [`BUFFER`] (at most that). The history a
    /// subscriber receives on connecting is limited by its own buffer.
    pub fn subscriber_with_buffer<M: Message>(&self, buffer: usize) -> Result<Subscriber<M>> {
        let (pubsub, event) = self.services::<M>()?;
        let subscriber = pubsub
            .subscriber_builder()
            .buffer_size(buffer.clamp(1, BUFFER))
            .create()
            .map_err(|e| anyhow::anyhow!("subscriber on {}: {e:?}", M::TOPIC))?;
        let listener = event
            .listener_builder()
            .create()
            .map_err(|e| anyhow::anyhow!("listener on {}: {e:?}", M::TOPIC))?;
        Ok(Subscriber {
            subscriber,
            listener,
        })
    }
}

/// Sends one payload type and wakes its subscribers.
pub struct Publisher<M: Message> {
    publisher: iceoryx2::port::publisher::Publisher<Ipc, M, ()>,
    notifier: Notifier<Ipc>,
    sent: u64,
}

impl<M: Message> Publisher<M> {
    /// Copies `msg` into shared memory, delivers it and wakes the subscribers.
    pub fn send(&mut self, msg: &M) -> Result<()> {
        let sample = self
            .publisher
            .loan_uninit()
            .map_err(|e| anyhow::anyhow!("loan on {}: {e:?}", M::TOPIC))?;
        sample
            .write_payload(*msg)
            .send()
            .map_err(|e| anyhow::anyhow!("send on {}: {e:?}", M::TOPIC))?;
        self.notifier
            .notify()
            .map_err(|e| anyhow::anyhow!("notify on {}: {e:?}", M::TOPIC))?;
        self.sent += 1;
        Ok(())
    }

    /// Connects subscribers that appeared since the last send and hands them the history
    /// (they read it on their next idle wake-up; no announcement, to avoid waking everyone).
    pub fn update_connections(&self) -> Result<()> {
        self.publisher
            .update_connections()
            .map_err(|e| anyhow::anyhow!("connections of {}: {e:?}", M::TOPIC))?;
        Ok(())
    }

    pub fn sent(&self) -> u64 {
        self.sent
    }
}

/// Receives one payload type; its listener is what a wait set waits on.
pub struct Subscriber<M: Message> {
    subscriber: iceoryx2::port::subscriber::Subscriber<Ipc, M, ()>,
    listener: Listener<Ipc>,
}

impl<M: Message> Subscriber<M> {
    /// The next payload, if any (copied out: the payloads are small and `Copy`).
    pub fn receive(&self) -> Result<Option<M>> {
        let sample = self
            .subscriber
            .receive()
            .with_context(|| format!("receive on {}", M::TOPIC))?;
        Ok(sample.map(|s| *s.payload()))
    }

    /// Every payload waiting, oldest first.
    pub fn drain(&self, mut each: impl FnMut(M)) -> Result<usize> {
        let mut n = 0;
        while let Some(m) = self.receive()? {
            each(m);
            n += 1;
        }
        Ok(n)
    }

    pub fn listener(&self) -> &Listener<Ipc> {
        &self.listener
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_session_gets_its_own_valid_prefix() {
        // FNV-1a's published values for "" and "a".
        assert_eq!(domain_prefix(""), "zccbf29ce484222325_");
        assert_eq!(domain_prefix("a"), "zcaf63dc4c8601ec8c_");
        assert_ne!(
            domain_prefix("kill-logger-1"),
            domain_prefix("kill-logger-2")
        );
        let odd = "P 01/ü:*";
        assert!(FileName::new(domain_prefix(odd).as_bytes()).is_ok());
    }
}
