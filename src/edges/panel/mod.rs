//! The control panel: one web page, its files compiled into the binary
//! (`web/`), served over HTTP beside the rosbridge server. The page is one
//! more rosbridge client: it learns where the server is from
//! `/config.json` and does everything through the same topics and services
//! a ROS client would use, so it works unchanged against any server that
//! offers them (the twin's `navtwin serve`, the robot's `navtwin drive`).
//!
//! The parts: [`files`] (what is served), [`http`] (the responder).

pub mod files;
pub mod http;

use std::net::SocketAddr;

use serde::Serialize;
use tokio::sync::watch;

use crate::base::error::{Error, Result};

/// What the page is told about the rosbridge server (`/config.json`).
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct PanelConfig {
    /// The rosbridge port; the page connects to it on the host it was loaded
    /// from (so a tablet that opened `http://robot:8080/` reaches
    /// `ws://robot:PORT/`).
    pub rosbridge_port: u16,
    /// The namespace every topic and service is under (`""` for none).
    pub namespace: String,
    /// A fleet's robots, by name (empty for one robot): the page picks
    /// which one its keys and goals go to (the first unless `?robot=`),
    /// and draws the others where they truly are.
    pub robots: Vec<String>,
    /// What the page serves, for its title (e.g. `twin: apartment live`).
    pub title: String,
}

/// A running panel server; stops when dropped.
pub struct Panel {
    addr: SocketAddr,
    stop: watch::Sender<bool>,
}

impl Panel {
    /// Binds `addr` (an error at once when it is taken) and serves the page
    /// on `runtime` (the rosbridge server's).
    pub fn start(
        runtime: &tokio::runtime::Handle,
        addr: SocketAddr,
        config: &PanelConfig,
    ) -> Result<Panel> {
        let io = |e: std::io::Error| Error::Request(format!("control panel on {addr}: {e}"));
        let listener = std::net::TcpListener::bind(addr).map_err(io)?;
        listener.set_nonblocking(true).map_err(io)?;
        let bound = listener.local_addr().map_err(io)?;
        let listener = {
            let _guard = runtime.enter();
            tokio::net::TcpListener::from_std(listener).map_err(io)?
        };
        let config = serde_json::to_string(config)
            .map_err(|e| Error::Request(format!("control panel: {e}")))?;
        let (stop, stopped) = watch::channel(false);
        runtime.spawn(http::serve(listener, config, stopped));
        Ok(Panel { addr: bound, stop })
    }

    /// The address it listens on.
    pub fn local_addr(&self) -> SocketAddr {
        self.addr
    }

    /// The page's URL.
    pub fn url(&self) -> String {
        format!("http://{}/", self.addr)
    }
}

impl Drop for Panel {
    fn drop(&mut self) {
        let _ = self.stop.send(true);
    }
}
