//! A Zenoh session from the daemon's configuration.

use rummage_schemas::config::ZenohConfig;

/// Why the bus could not start.
#[derive(Debug, thiserror::Error)]
pub enum BusError {
    /// Zenoh's configuration was refused.
    #[error("zenoh configuration: {0}")]
    Config(String),
    /// The session could not open.
    #[error("zenoh session: {0}")]
    Open(String),
    /// A key expression could not be declared.
    #[error("declaring {key}: {message}")]
    Declare {
        /// The key expression.
        key: String,
        /// Why.
        message: String,
    },
}

fn json_list(items: &[String]) -> String {
    serde_json::to_string(items).unwrap_or_else(|_| "[]".into())
}

/// Zenoh's configuration: the file (if any), then the fields of `config` over it.
pub fn zenoh_config(config: &ZenohConfig) -> Result<zenoh::Config, BusError> {
    let bad = |e: zenoh::Error| BusError::Config(e.to_string());
    let mut z = match &config.config_file {
        Some(path) => zenoh::Config::from_file(path)
            .map_err(|e| BusError::Config(format!("{}: {e}", path.display())))?,
        None => zenoh::Config::default(),
    };
    if !matches!(config.mode.as_str(), "peer" | "client" | "router") {
        return Err(BusError::Config(format!(
            "mode {:?} is not peer, client or router",
            config.mode
        )));
    }
    z.insert_json5("mode", &format!("{:?}", config.mode))
        .map_err(bad)?;
    if !config.listen.is_empty() {
        z.insert_json5("listen/endpoints", &json_list(&config.listen))
            .map_err(bad)?;
    }
    if !config.connect.is_empty() {
        z.insert_json5("connect/endpoints", &json_list(&config.connect))
            .map_err(bad)?;
    }
    if !config.multicast {
        z.insert_json5("scouting/multicast/enabled", "false")
            .map_err(bad)?;
    }
    if !config.gossip {
        z.insert_json5("scouting/gossip/enabled", "false").map_err(bad)?;
    }
    Ok(z)
}

/// Opens a session.
pub async fn open_session(config: &ZenohConfig) -> Result<zenoh::Session, BusError> {
    let z = zenoh_config(config)?;
    zenoh::open(z).await.map_err(|e| BusError::Open(e.to_string()))
}
