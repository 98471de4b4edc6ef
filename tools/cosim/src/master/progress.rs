//! The progress bar of a long run.

use std::io::IsTerminal;
use std::time::{Duration, Instant};

/// A bar that appears only on a terminal and only once a run has taken a second, so short
/// runs and logs stay free of it.
pub(super) struct Progress {
    bar: Option<indicatif::ProgressBar>,
    started: Instant,
    enabled: bool,
    total: u64,
}

impl Progress {
    pub(super) fn new(enabled: bool, total: u64) -> Progress {
        Progress {
            bar: None,
            started: Instant::now(),
            enabled: enabled && std::io::stderr().is_terminal(),
            total,
        }
    }

    /// Moves the bar to step `n`; only every 256th step looks at the clock, so that the loop
    /// pays nearly nothing for it.
    pub(super) fn update(&mut self, n: u64) {
        if !self.enabled || !n.is_multiple_of(256) {
            return;
        }
        if self.bar.is_none() && self.started.elapsed() >= Duration::from_secs(1) {
            let bar = indicatif::ProgressBar::new(self.total);
            bar.set_style(
                indicatif::ProgressStyle::with_template(
                    "{bar:40} {pos}/{len} steps, {elapsed} (eta {eta})",
                )
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            self.bar = Some(bar);
        }
        if let Some(bar) = &self.bar {
            bar.set_position(n);
        }
    }

    pub(super) fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}
