//! Whether the binaries' logs are coloured: only on a terminal, and never when `NO_COLOR` is
//! set (a log written to a file or to journald carries no escape codes).

use std::ffi::OsStr;
use std::io::IsTerminal;

/// Colour for a log on standard error, by the terminal and the environment.
pub fn log_colour() -> bool {
    colour_wanted(
        std::io::stderr().is_terminal(),
        std::env::var_os("NO_COLOR").as_deref(),
    )
}

/// Colour only on a terminal, and not when `NO_COLOR` is set to anything but the empty
/// string (<https://no-color.org>).
pub fn colour_wanted(terminal: bool, no_color: Option<&OsStr>) -> bool {
    terminal && no_color.is_none_or(OsStr::is_empty)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn issue_14_logs_are_coloured_only_on_a_terminal_without_no_color() {
        assert!(colour_wanted(true, None));
        assert!(colour_wanted(true, Some(OsStr::new(""))));
        assert!(!colour_wanted(true, Some(OsStr::new("1"))));
        assert!(
            !colour_wanted(false, None),
            "a file or journald gets no escape codes"
        );
        assert!(!colour_wanted(false, Some(OsStr::new("1"))));
    }
}
