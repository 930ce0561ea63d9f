//! A progress bar on stderr that appears only once work has taken about a second, and
//! never when stderr is not a terminal.

use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// Counts finished work items and shows a bar for long work.
pub struct Progress {
    bar: ProgressBar,
    started: Instant,
    shown: bool,
}

const SHOW_AFTER: Duration = Duration::from_secs(1);

impl Progress {
    /// A bar for `total` items, hidden for now.
    pub fn new(total: usize, what: &str) -> Self {
        let bar = ProgressBar::with_draw_target(Some(total as u64), ProgressDrawTarget::hidden());
        let style = ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} ({elapsed}, eta {eta})")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> ");
        bar.set_style(style);
        bar.set_message(what.to_string());
        Self {
            bar,
            started: Instant::now(),
            shown: false,
        }
    }

    /// One more item done.
    pub fn tick(&mut self) {
        self.bar.inc(1);
        if !self.shown && self.started.elapsed() > SHOW_AFTER {
            self.shown = true;
            self.bar.set_draw_target(ProgressDrawTarget::stderr());
        }
    }

    /// Removes the bar from the terminal.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
