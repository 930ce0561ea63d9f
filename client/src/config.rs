//! How a client joins the bus.

use std::time::Duration;

use rummage_schemas::Encoding;

/// How a client joins the bus.
#[derive(Debug, Clone, PartialEq)]
pub struct ClientConfig {
    /// `client` (through a router or the daemon's listening endpoint) or `peer`.
    pub mode: String,
    /// Endpoints to connect to, e.g. `tcp/127.0.0.1:7447`.
    pub connect: Vec<String>,
    /// Endpoints to listen on (peers only).
    pub listen: Vec<String>,
    /// Multicast and gossip scouting (find daemons without naming an endpoint).
    pub scouting: bool,
    /// Longest wait for a query's reply (a plan's own deadline is added).
    pub timeout: Duration,
    /// The encoding requests are sent in (replies come back in it).
    pub encoding: Encoding,
    /// User and password for Zenoh's user-password authentication, when the daemon (or
    /// router) asks for it.
    pub credentials: Option<Credentials>,
}

/// A user and password (Zenoh's `transport/auth/usrpwd`).
#[derive(Clone, PartialEq, Eq)]
pub struct Credentials {
    /// User name.
    pub user: String,
    /// Password.
    pub password: String,
}

impl std::fmt::Debug for Credentials {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Credentials")
            .field("user", &self.user)
            .finish_non_exhaustive()
    }
}

impl Default for ClientConfig {
    /// A peer that finds daemons by multicast scouting; 10 s timeout; bincode.
    fn default() -> Self {
        Self {
            mode: "peer".into(),
            connect: Vec::new(),
            listen: Vec::new(),
            scouting: true,
            timeout: Duration::from_secs(10),
            encoding: Encoding::Bincode,
            credentials: None,
        }
    }
}

impl ClientConfig {
    /// A Zenoh client of the daemon (or router) at `endpoint`, scouting off.
    pub fn connect_to(endpoint: &str) -> Self {
        Self {
            mode: "client".into(),
            connect: vec![endpoint.to_string()],
            scouting: false,
            ..Self::default()
        }
    }

    pub(crate) fn zenoh(&self) -> Result<zenoh::Config, zenoh::Error> {
        let mut z = zenoh::Config::default();
        let list = |v: &[String]| serde_json::to_string(v).unwrap_or_else(|_| "[]".into());
        z.insert_json5("mode", &format!("{:?}", self.mode))?;
        if !self.connect.is_empty() {
            z.insert_json5("connect/endpoints", &list(&self.connect))?;
        }
        if !self.listen.is_empty() {
            z.insert_json5("listen/endpoints", &list(&self.listen))?;
        }
        if !self.scouting {
            z.insert_json5("scouting/multicast/enabled", "false")?;
            z.insert_json5("scouting/gossip/enabled", "false")?;
        }
        if let Some(c) = &self.credentials {
            let quoted = |v: &str| serde_json::to_string(v).unwrap_or_else(|_| "\"\"".into());
            z.insert_json5("transport/auth/usrpwd/user", &quoted(&c.user))?;
            z.insert_json5("transport/auth/usrpwd/password", &quoted(&c.password))?;
        }
        Ok(z)
    }
}
