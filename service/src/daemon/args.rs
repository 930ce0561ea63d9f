//! `rummaged`'s command line: a config file, then overrides, into one [`DaemonConfig`].

use std::path::PathBuf;

use clap::Parser;
use rummage_schemas::config::DaemonConfig;

/// rummaged: Rummage's planning daemon.
///
/// Holds each shelf's world model across iterations, takes point clouds over Zenoh on
/// `rummage/<scene>/observation` and answers plan queries on `rummage/<scene>/plan` with
/// the moves that reveal the most hidden space (docs/protocol.md has every key). State
/// is stored before each acknowledging reply and restored on restart. SIGINT or SIGTERM
/// stops it cleanly.
///
/// Examples:
///   rummaged --listen tcp/0.0.0.0:7447 --no-multicast
///   rummaged --config /etc/rummage/rummaged.toml
///   rummaged --print-config > rummaged.toml
#[derive(Debug, Clone, Parser)]
#[command(name = "rummaged", version, verbatim_doc_comment)]
pub struct DaemonArgs {
    /// The configuration file (TOML; every field is optional, see deploy/rummaged.toml).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Where scene state is kept [default: $XDG_STATE_HOME/rummage].
    #[arg(long, value_name = "DIR")]
    pub state_dir: Option<PathBuf>,
    /// Zenoh's own JSON5 configuration file.
    #[arg(long, value_name = "FILE")]
    pub zenoh_config: Option<PathBuf>,
    /// An endpoint to listen on, e.g. tcp/0.0.0.0:7447 (repeatable).
    #[arg(long, value_name = "ENDPOINT")]
    pub listen: Vec<String>,
    /// An endpoint to connect to, e.g. a router's tcp/10.0.0.2:7447 (repeatable).
    #[arg(long, value_name = "ENDPOINT")]
    pub connect: Vec<String>,
    /// Turn multicast (and gossip) scouting off: only --listen / --connect endpoints.
    #[arg(long)]
    pub no_multicast: bool,
    /// The daemon id in its liveliness token rummage/@daemons/<ID>.
    #[arg(long)]
    pub id: Option<String>,
    /// The scenes this daemon owns, a glob over scene ids, e.g. 'kitchen-*' (default: every
    /// scene). Behind one router, each daemon owns its scenes by key.
    #[arg(long, value_name = "GLOB")]
    pub scenes: Option<String>,
    /// Serve a Foxglove WebSocket of every scene (cloud, world, objects, samples, plan,
    /// status) at ADDR [default ADDR: 127.0.0.1:8765]; open it in the Foxglove app as
    /// ws://ADDR (docs/foxglove.md).
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = "127.0.0.1:8765")]
    pub foxglove: Option<String>,
    /// Record the same channels to an MCAP file (overwritten), for the Foxglove app later.
    #[arg(long, value_name = "FILE.mcap")]
    pub record: Option<PathBuf>,
    /// Print the configuration these arguments give, as TOML, and exit.
    #[arg(long)]
    pub print_config: bool,
}

impl DaemonArgs {
    /// The configuration: the file's (or the defaults), with the arguments over it.
    pub fn config(&self) -> Result<DaemonConfig, String> {
        let mut config = match &self.config {
            Some(path) => {
                let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
                toml::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?
            }
            None => DaemonConfig::default(),
        };
        if let Some(dir) = &self.state_dir {
            config.state_dir = Some(dir.clone());
        }
        if let Some(file) = &self.zenoh_config {
            config.zenoh.config_file = Some(file.clone());
        }
        if !self.listen.is_empty() {
            config.zenoh.listen = self.listen.clone();
        }
        if !self.connect.is_empty() {
            config.zenoh.connect = self.connect.clone();
        }
        if self.no_multicast {
            config.zenoh.multicast = false;
            config.zenoh.gossip = false;
        }
        if let Some(id) = &self.id {
            config.id = id.clone();
        }
        if let Some(scenes) = &self.scenes {
            config.scenes = scenes.clone();
        }
        if let Some(addr) = &self.foxglove {
            config.foxglove.listen = Some(addr.clone());
        }
        if let Some(file) = &self.record {
            config.foxglove.record = Some(file.clone());
        }
        Ok(config)
    }
}

/// The configuration as TOML (an error, not an empty text, if it cannot be written).
pub fn config_toml(config: &DaemonConfig) -> Result<String, toml::ser::Error> {
    toml::to_string_pretty(config)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arguments_override_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("d.toml");
        std::fs::write(&file, "id = \"from-file\"\n[world]\nresolution = 0.02\n").unwrap();
        let args = DaemonArgs::parse_from([
            "rummaged",
            "--config",
            file.to_str().unwrap(),
            "--id",
            "cli",
            "--no-multicast",
        ]);
        let config = args.config().unwrap();
        assert_eq!(config.id, "cli");
        assert_eq!(config.world.resolution, 0.02);
        assert!(!config.zenoh.multicast);
        assert_eq!(config.limits, DaemonConfig::default().limits);
    }

    #[test]
    fn issue_18_foxglove_takes_a_default_address_and_a_recording() {
        let bare = DaemonArgs::parse_from(["rummaged", "--foxglove"])
            .config()
            .unwrap();
        assert_eq!(bare.foxglove.listen.as_deref(), Some("127.0.0.1:8765"));
        assert_eq!(bare.foxglove.record, None);
        let both = DaemonArgs::parse_from(["rummaged", "--foxglove", "0.0.0.0:9000", "--record", "r.mcap"])
            .config()
            .unwrap();
        assert_eq!(both.foxglove.listen.as_deref(), Some("0.0.0.0:9000"));
        assert_eq!(
            both.foxglove.record.as_deref(),
            Some(std::path::Path::new("r.mcap"))
        );
        let none = DaemonArgs::parse_from(["rummaged"]).config().unwrap();
        assert_eq!(none.foxglove, Default::default());
    }

    #[test]
    fn the_printed_defaults_read_back() {
        let text = config_toml(&DaemonConfig::default()).unwrap();
        let back: DaemonConfig = toml::from_str(&text).unwrap();
        assert_eq!(back, DaemonConfig::default());
        assert!(toml::from_str::<DaemonConfig>("bogus = 1").is_err());
    }
}
