//! The sweep's progress on stderr: instances done / total, instance-steps
//! per second, ETA. On a terminal, a bar; otherwise (a batch job's log, a
//! pipe) a line at the start, one every [`LOG_SECONDS`] seconds
//! (`ACRL_LOG_SECONDS` overrides it) and one at the end, so that a log
//! says how far a task got when it was killed or timed out.

use std::io::IsTerminal;
use std::time::{Duration, Instant};

use indicatif::{HumanCount, ProgressBar, ProgressStyle};

/// How often the rate in the message is recomputed.
const REFRESH: Duration = Duration::from_millis(250);

/// Seconds between two progress lines when stderr is not a terminal.
pub const LOG_SECONDS: f64 = 60.0;

/// Counts instances and instance-steps; draws when shown.
#[derive(Debug)]
pub struct Progress {
    bar: ProgressBar,
    start: Instant,
    last_message: Instant,
    steps: u64,
    log: Option<Log>,
}

/// The progress lines of a log (stderr not a terminal).
#[derive(Debug)]
struct Log {
    label: String,
    every: Duration,
    last: Instant,
    done: u64,
    total: u64,
    resumed: u64,
}

/// The interval between log lines: `ACRL_LOG_SECONDS` if it is a positive
/// number, else [`LOG_SECONDS`].
fn log_interval() -> Duration {
    std::env::var("ACRL_LOG_SECONDS")
        .ok()
        .and_then(|v| v.parse::<f64>().ok())
        .filter(|s| s.is_finite() && *s > 0.0)
        .map_or(
            Duration::from_secs_f64(LOG_SECONDS),
            Duration::from_secs_f64,
        )
}

/// Seconds as `hh:mm:ss`.
fn clock(s: f64) -> String {
    let s = s.max(0.0).round() as u64;
    format!("{:02}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60)
}

impl Progress {
    /// A bar over `total` instances of which `already_done` are done.
    pub fn new(total: u64, already_done: u64, show: bool) -> Self {
        Self::labelled(total, already_done, show, "")
    }

    /// [`Progress::new`], its log lines starting with `label` (e.g. the
    /// shard) when stderr is not a terminal.
    pub fn labelled(total: u64, already_done: u64, show: bool, label: &str) -> Self {
        let logged = show && !std::io::stderr().is_terminal();
        let bar = if show && !logged {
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
        let log = logged.then(|| Log {
            label: if label.is_empty() {
                "acrl".into()
            } else {
                format!("acrl {label}")
            },
            every: log_interval(),
            last: now,
            done: already_done,
            total,
            resumed: already_done,
        });
        let progress = Self {
            bar,
            start: now,
            last_message: now,
            steps: 0,
            log,
        };
        if let Some(log) = &progress.log {
            let resumed = if log.resumed > 0 {
                format!(" ({} resumed from the journal)", log.resumed)
            } else {
                String::new()
            };
            eprintln!(
                "{}: start: {}/{} instances done{resumed}",
                log.label, log.done, log.total
            );
        }
        progress
    }

    /// A log line, if one is due (or `force`d).
    fn log_line(&mut self, force: bool, what: &str) {
        let elapsed = self.elapsed();
        let rate = self.rate();
        let Some(log) = &mut self.log else {
            return;
        };
        if !force && log.last.elapsed() < log.every {
            return;
        }
        log.last = Instant::now();
        let run = log.done - log.resumed;
        let left = log.total.saturating_sub(log.done);
        let eta = if run > 0 && left > 0 {
            format!(", ETA {}", clock(elapsed / run as f64 * left as f64))
        } else {
            String::new()
        };
        eprintln!(
            "{}: {what}[{}] {}/{} instances, {} instance-steps/s{eta}",
            log.label,
            clock(elapsed),
            log.done,
            log.total,
            HumanCount(rate as u64)
        );
    }

    /// `n` more instance-steps done.
    pub fn steps(&mut self, n: u64) {
        self.steps += n;
        self.log_line(false, "");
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
        if let Some(log) = &mut self.log {
            log.done += 1;
        }
        self.log_line(false, "");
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

    /// Removes the bar; in a log, writes the last line.
    pub fn finish(&mut self) {
        self.bar.finish_and_clear();
        self.log_line(true, "end: ");
    }
}
