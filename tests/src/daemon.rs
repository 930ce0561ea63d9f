//! Daemons for the end-to-end tests: in this process (the same `run` as `rummaged`) or
//! as a child process, each on its own free loopback port with scouting off.
#![allow(clippy::expect_used, clippy::unwrap_used)] // test helpers fail loudly

use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use rummage_client::schemas::bus::{ErrorReply, ObservationPut, PlanRequest};
use rummage_client::schemas::config::DaemonConfig;
use rummage_client::schemas::{Encoding, decode};
use rummage_client::{Client, ClientConfig, observation};
use tokio::task::JoinHandle;
use tokio_util::sync::CancellationToken;

/// A loopback port nobody listens on (bound once, then released).
pub fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .unwrap_or(17_447)
}

/// The endpoint of `port`.
pub fn endpoint(port: u16) -> String {
    format!("tcp/127.0.0.1:{port}")
}

/// A daemon configuration listening on `port` only, state in `state_dir`.
pub fn config(port: u16, state_dir: &Path) -> DaemonConfig {
    let mut c = DaemonConfig {
        id: format!("test-{port}"),
        state_dir: Some(state_dir.to_path_buf()),
        ..DaemonConfig::default()
    };
    c.zenoh.listen = vec![endpoint(port)];
    c.zenoh.multicast = false;
    c.zenoh.gossip = false;
    c.limits.shutdown_grace_ms = 2_000;
    // A debug build perceives a 307,200-point cloud in seconds, and tests run two at a time
    // on these 2-core machines: a plan that names an observation may wait longer than the
    // daemon's default 5 s (one CI run saw `issue_6_observe_then_plan_round_trip` time out).
    c.limits.observation_wait_ms = 60_000;
    c
}

/// The deploy example `deploy/secure/rummaged-zenoh.json5`, written into `dir` with its
/// dictionary file pointing at `credentials` (one `user:password` a line, also written
/// there): the Zenoh config file of a secured daemon.
pub fn secure_zenoh_config(dir: &Path, credentials: &str) -> PathBuf {
    let dictionary = dir.join("credentials.txt");
    std::fs::write(&dictionary, credentials).unwrap();
    let example =
        std::fs::read_to_string(crate::workspace_root().join("deploy/secure/rummaged-zenoh.json5")).unwrap();
    let text = example.replace("/etc/rummage/credentials.txt", dictionary.to_str().unwrap());
    assert_ne!(text, example, "the example names its dictionary file");
    let path = dir.join("zenoh.json5");
    std::fs::write(&path, text).unwrap();
    path
}

/// A daemon running in this process.
pub struct InProcess {
    /// Cancel to stop it.
    pub shutdown: CancellationToken,
    /// Its task; `Ok` after a clean stop.
    pub task: JoinHandle<Result<(), String>>,
    /// Its endpoint.
    pub endpoint: String,
}

impl InProcess {
    /// Starts `config` and waits until it answers on the bus.
    pub async fn start(config: DaemonConfig) -> Self {
        let id = config.id.clone();
        let daemon = Self::spawn(config);
        wait_for_daemon(&daemon.endpoint, &id, Duration::from_secs(20)).await;
        daemon
    }

    /// Starts `config`, waits until it answers, and connects a client to it.
    pub async fn start_with_client(config: DaemonConfig) -> (Self, Client) {
        let daemon = Self::start(config).await;
        let client = Client::connect(client_config(&daemon.endpoint))
            .await
            .unwrap_or_else(|e| panic!("client: {e}"));
        (daemon, client)
    }

    /// Starts `config` without waiting (a daemon only some clients may see).
    pub fn spawn(config: DaemonConfig) -> Self {
        let endpoint = config.zenoh.listen[0].clone();
        let shutdown = CancellationToken::new();
        let token = shutdown.clone();
        let task = tokio::spawn(async move {
            rummage_service::rummaged::run(config, token)
                .await
                .map_err(|e| e.to_string())
        });
        Self {
            shutdown,
            task,
            endpoint,
        }
    }

    /// Stops it and waits for a clean end.
    pub async fn stop(self) {
        self.shutdown.cancel();
        let result = tokio::time::timeout(Duration::from_secs(15), self.task)
            .await
            .expect("the daemon stops within 15 s")
            .expect("the daemon task does not panic");
        assert_eq!(result, Ok(()));
    }
}

/// Waits until daemon `id` is alive at `endpoint` (its liveliness token is seen).
pub async fn wait_for_daemon(endpoint: &str, id: &str, within: Duration) {
    let started = Instant::now();
    while started.elapsed() < within {
        if let Ok(client) = Client::connect(client_config(endpoint)).await {
            let seen = client.daemons().await.unwrap_or_default();
            let _ = client.close().await;
            if seen.iter().any(|d| d == id) {
                return;
            }
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    panic!("daemon {id} did not come up at {endpoint} within {within:?}");
}

/// A client of `endpoint` with scouting off.
pub fn client_config(endpoint: &str) -> ClientConfig {
    ClientConfig {
        timeout: Duration::from_secs(30),
        ..ClientConfig::connect_to(endpoint)
    }
}

/// A bare Zenoh session in client mode connected to `endpoint`, scouting off: for what the
/// client library does not send (raw payloads, ROS 2 publishers).
pub async fn raw_session(endpoint: &str) -> zenoh::Session {
    let mut c = zenoh::Config::default();
    c.insert_json5("mode", "\"client\"").unwrap();
    c.insert_json5("connect/endpoints", &format!("[\"{endpoint}\"]"))
        .unwrap();
    c.insert_json5("scouting/multicast/enabled", "false").unwrap();
    zenoh::open(c).await.unwrap()
}

/// Sends one query on a raw session and returns its one reply: the payload, or the daemon's
/// [`ErrorReply`] decoded in the encoding it came in.
pub async fn raw_query(
    session: &zenoh::Session,
    key: &str,
    payload: Vec<u8>,
    encoding: zenoh::bytes::Encoding,
) -> Result<Vec<u8>, ErrorReply> {
    let replies = session
        .get(key)
        .payload(payload)
        .encoding(encoding)
        .timeout(Duration::from_secs(30))
        .await
        .unwrap();
    let reply = tokio::time::timeout(Duration::from_secs(30), replies.recv_async())
        .await
        .expect("a reply within 30 s")
        .expect("the daemon replies");
    match reply.result() {
        Ok(sample) => Ok(sample.payload().to_bytes().into_owned()),
        Err(err) => {
            let enc = Encoding::from_mime(&err.encoding().to_string()).unwrap();
            Err(decode(&err.payload().to_bytes(), enc).expect("a typed error reply"))
        }
    }
}

/// The real cloud the tests observe (`fixtures/real/floor_laptop_box.pcd`).
pub fn fixture_observation(sequence: u64) -> ObservationPut {
    let path = crate::fixtures().join("real/floor_laptop_box.pcd");
    let bytes = std::fs::read(&path).expect("the fixture is there (fixtures/real)");
    let file = rummage_client::cloud::read_cloud_file("floor_laptop_box.pcd", &bytes, 5_000_000)
        .expect("the fixture reads");
    observation(file.cloud, sequence)
}

/// A cheap plan request (debug builds plan slowly): 2,000 samples, 10 destinations.
pub fn small_plan() -> PlanRequest {
    PlanRequest {
        target_samples: 2_000,
        placement_samples: 10,
        max_horizon: 2,
        deadline_ms: 60_000,
        ..PlanRequest::for_target([0.04, 0.04, 0.1])
    }
}

/// The `rummaged` binary of this build (built if it is not there yet).
pub fn daemon_binary() -> PathBuf {
    let exe = std::env::current_exe().expect("the test binary has a path");
    let dir = exe
        .parent()
        .and_then(Path::parent)
        .map(Path::to_path_buf)
        .unwrap_or_default();
    let binary = dir.join("rummaged");
    if !binary.exists() {
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let status = Command::new(cargo)
            .args(["build", "-p", "rummage-service", "--bin", "rummaged"])
            .current_dir(crate::workspace_root())
            .status()
            .expect("cargo runs");
        assert!(status.success(), "building rummaged failed");
    }
    binary
}

/// A daemon as a child process; killed on drop.
pub struct Process {
    /// The child.
    pub child: Child,
}

impl Process {
    /// Starts `rummaged` listening on `port` with state in `state_dir`, id `id`.
    pub fn start(port: u16, state_dir: &Path, id: &str) -> Self {
        let listen = endpoint(port);
        Self::start_with(&[
            "--listen".as_ref(),
            listen.as_ref(),
            "--no-multicast".as_ref(),
            "--id".as_ref(),
            id.as_ref(),
            "--state-dir".as_ref(),
            state_dir.as_os_str(),
        ])
    }

    /// Starts `rummaged` with `args` alone (a `--config` file, say).
    pub fn start_with(args: &[&std::ffi::OsStr]) -> Self {
        let child = Command::new(daemon_binary())
            .args(args)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("rummaged starts");
        Self { child }
    }

    /// kill -9.
    pub fn kill(mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }

    /// SIGINT, then the exit status.
    pub fn interrupt(mut self) -> Option<i32> {
        let pid = self.child.id().to_string();
        let _ = Command::new("kill").args(["-INT", &pid]).status();
        let started = Instant::now();
        while started.elapsed() < Duration::from_secs(15) {
            if let Ok(Some(status)) = self.child.try_wait() {
                return status.code();
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        None
    }
}

impl Drop for Process {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}
