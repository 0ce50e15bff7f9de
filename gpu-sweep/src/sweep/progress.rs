//! The sweep's progress bar on stderr: instances done / total, instance-steps
//! per second, ETA.

use std::time::{Duration, Instant};

use indicatif::{HumanCount, ProgressBar, ProgressStyle};

/// How often the rate in the message is recomputed.
const REFRESH: Duration = Duration::from_millis(250);

/// Counts instances and instance-steps; draws when shown.
#[derive(Debug)]
pub struct Progress {
    bar: ProgressBar,
    start: Instant,
    last_message: Instant,
    steps: u64,
}

impl Progress {
    /// A bar over `total` instances of which `already_done` are done.
    pub fn new(total: u64, already_done: u64, show: bool) -> Self {
        let bar = if show {
            let style = ProgressStyle::with_template(
                "[{elapsed_precise}] {wide_bar} {human_pos}/{human_len} instances · {msg} · ETA {eta}",
            )
            .expect("a valid template");
            ProgressBar::new(total).with_style(style)
        } else {
            ProgressBar::hidden()
        };
        bar.set_position(already_done);
        bar.reset_eta();
        bar.set_message("0 instance-steps/s");
        let now = Instant::now();
        Self {
            bar,
            start: now,
            last_message: now,
            steps: 0,
        }
    }

    /// `n` more instance-steps done.
    pub fn steps(&mut self, n: u64) {
        self.steps += n;
        if self.last_message.elapsed() >= REFRESH {
            self.last_message = Instant::now();
            self.bar.set_message(format!(
                "{} instance-steps/s",
                HumanCount(self.rate() as u64)
            ));
        }
    }

    /// One more instance done.
    pub fn instance_done(&mut self) {
        self.bar.inc(1);
    }

    /// Instance-steps since the start.
    pub fn total_steps(&self) -> u64 {
        self.steps
    }

    /// Seconds since the start.
    pub fn elapsed(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }

    /// Instance-steps per second since the start.
    pub fn rate(&self) -> f64 {
        self.steps as f64 / self.elapsed().max(1e-9)
    }

    /// Removes the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
