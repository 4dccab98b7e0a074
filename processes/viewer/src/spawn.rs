//! The one rerun viewer a session spawns. Both views may ask for `spawn`; rerun's own spawn
//! looks for a viewer on the port and starts one when it finds none, but without waiting for
//! it to listen, so two views asking one after the other started two viewers on one port and
//! the second died with "Address already in use", silently. Here the viewer is started once,
//! waited for until it listens, and every view that asked for `spawn` connects to it: one
//! window with both recordings.

use anyhow::{Context, Result};

/// Starts the viewer on first use; later uses get the same address.
pub struct Spawner {
    port: u16,
    url: Option<String>,
}

impl Spawner {
    pub fn new(port: u16) -> Self {
        Self { port, url: None }
    }

    /// The gRPC URL of the session's viewer, started now if it is not running yet.
    pub fn url(&mut self) -> Result<String> {
        if let Some(url) = &self.url {
            return Ok(url.clone());
        }
        let opts = rerun::SpawnOptions {
            port: self.port,
            wait_for_bind: true,
            ..Default::default()
        };
        let info = rerun::spawn(&opts).with_context(|| {
            format!(
                "cannot start the rerun viewer on port {} (is `rerun` on the PATH? pip install \
                 rerun-sdk; is the port taken by another program?)",
                self.port
            )
        })?;
        let url = format!("rerun+http://127.0.0.1:{}/proxy", info.port);
        match info.child_pid {
            Some(pid) => zcoach_runtime::elog!("viewer: started rerun (pid {pid}) at {url}"),
            None => zcoach_runtime::elog!("viewer: a viewer already listens at {url}: using it"),
        }
        self.url = Some(url.clone());
        Ok(url)
    }
}
