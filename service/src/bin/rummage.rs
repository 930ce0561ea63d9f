//! `rummage`: parse the command line, set up tracing, run the command.

use std::process::ExitCode;

use clap::Parser;
use clap::error::ErrorKind;
use rummage_service::cli::{self, Cli};
use tracing_subscriber::EnvFilter;

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) => {
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            // One line naming the problem; --help has the rest.
            let text = e.render().to_string();
            let first = text.lines().next().unwrap_or("invalid arguments");
            eprintln!("{first}");
            return ExitCode::from(2);
        }
    };
    tracing_subscriber::fmt()
        .with_env_filter(
            EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new("warn,zenoh=error")),
        )
        .with_writer(std::io::stderr)
        .with_ansi(rummage_service::log_colour())
        .init();
    match cli::run(&cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            // With --json, a daemon's refusal is also printed as its ErrorReply, code and all.
            if let cli::CliError::Client(rummage_client::ClientError::Daemon { code, message }) = &e
                && std::env::args_os().any(|a| a == "--json")
            {
                let reply = rummage_client::schemas::bus::ErrorReply {
                    version: rummage_client::schemas::PROTOCOL_VERSION,
                    code: *code,
                    message: message.clone(),
                };
                if let Ok(line) = serde_json::to_string(&reply) {
                    println!("{line}");
                }
            }
            ExitCode::from(e.exit_code())
        }
    }
}
