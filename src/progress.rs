//! The progress bar of a `simulate` run on stderr: shown once a run has taken a second,
//! only when stderr is a terminal and not with `--quiet`; a run that ends, fails or is
//! stopped clears it before its message is printed.

use std::io::IsTerminal;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use tunnel_cosim::master::Progress;

/// Runs shorter than this never show a bar.
const SHOW_AFTER: Duration = Duration::from_secs(1);
/// The bar is looked at every this many recorded rows (a row costs well under a
/// microsecond; the clock and the bar cost more).
const ROWS_BETWEEN_LOOKS: u64 = 512;
/// Steps of the bar's length.
const LENGTH: u64 = 1000;

pub struct RunProgress {
    bar: Option<ProgressBar>,
    enabled: bool,
    started: Instant,
    rows: u64,
}

impl RunProgress {
    pub fn new(quiet: bool) -> RunProgress {
        RunProgress {
            bar: None,
            enabled: !quiet && std::io::stderr().is_terminal(),
            started: Instant::now(),
            rows: 0,
        }
    }

    /// Told of every recorded row.
    pub fn update(&mut self, p: Progress) {
        self.rows += 1;
        if !self.enabled || !self.rows.is_multiple_of(ROWS_BETWEEN_LOOKS) {
            return;
        }
        if self.bar.is_none() && self.started.elapsed() >= SHOW_AFTER {
            let bar = ProgressBar::with_draw_target(Some(LENGTH), ProgressDrawTarget::stderr())
                .with_elapsed(self.started.elapsed());
            bar.set_style(
                ProgressStyle::with_template("[{bar:40}] {msg} ({elapsed}, {eta} left)")
                    .unwrap_or_else(|_| ProgressStyle::default_bar())
                    .progress_chars("=> "),
            );
            self.bar = Some(bar);
        }
        if let Some(bar) = &self.bar {
            let span = p.stop - p.start;
            let fraction = if span > 0.0 {
                (p.time - p.start) / span
            } else {
                1.0
            };
            bar.set_position((fraction.clamp(0.0, 1.0) * LENGTH as f64) as u64);
            bar.set_message(format!("t = {:.1} of {} s", p.time, p.stop));
        }
    }
}

impl Drop for RunProgress {
    fn drop(&mut self) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
    }
}
