//! Helpers shared by the command-line tests.

pub mod cli;
