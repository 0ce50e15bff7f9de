//! Large traces stream: a million-step agent trace, produced on the fly by a
//! `Read` implementation (never held in memory), replays with the peak
//! resident memory of the process (`VmHWM`, Linux) growing by less than
//! 8 MiB over a 10,000-step warm-up, although every one of its steps is a
//! mismatch (the report keeps the first failure and its neighbours only).
//!
//! One test in its own binary, so no other test's allocations count.

use std::io::{BufReader, Read};

use acrl_crosscheck::{self, Options};

/// An acrl-trace of `steps` AC steps over 16 features, written as it is read.
struct Generator {
    steps: u64,
    t: u64,
    pending: Vec<u8>,
    at: usize,
}

impl Generator {
    fn new(steps: u64) -> Self {
        let header = "{\"format\":\"acrl-trace\",\"version\":1,\"kind\":\"agent\",\"producer\":\"generator\",\
            \"precision\":\"f64\",\"algorithm\":\"AC\",\"setting\":\"average-reward\",\"gamma\":1.0,\
            \"lambda\":0.5,\"alpha_v\":0.01,\"alpha_u\":0.001,\"alpha_r\":0.001,\"n_features\":16}\n";
        Self {
            steps,
            t: 0,
            pending: header.as_bytes().to_vec(),
            at: 0,
        }
    }

    fn refill(&mut self) {
        let t = self.t;
        let (i, j) = (t % 15, (t + 1) % 15);
        // `delta` is deliberately wrong at every step.
        self.pending = format!(
            "{{\"t\":{t},\"episode_start\":{},\"x\":[{i},15],\"a\":{},\"r\":{},\"x_next\":[{j},15],\"delta\":12345.0}}\n",
            t == 0,
            ((t % 7) as f64 - 3.0) * 0.25,
            ((t % 5) as f64) * 0.1 - 0.2,
        )
        .into_bytes();
        self.at = 0;
        self.t += 1;
    }
}

impl Read for Generator {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        if self.at == self.pending.len() {
            if self.t == self.steps {
                return Ok(0);
            }
            self.refill();
        }
        let n = buf.len().min(self.pending.len() - self.at);
        buf[..n].copy_from_slice(&self.pending[self.at..self.at + n]);
        self.at += n;
        Ok(n)
    }
}

/// Peak resident memory of this process in KiB (`VmHWM`).
fn peak_kib() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").expect("/proc/self/status (Linux)");
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .expect("VmHWM in /proc/self/status")
}

fn replay(steps: u64) -> acrl_crosscheck::FileReport {
    acrl_crosscheck::check_reader(
        "generated.jsonl",
        BufReader::new(Generator::new(steps)),
        // The fixed rule: this test is about the reader's memory, and the
        // envelope's replays (K agents of 16 features, a batch of inputs)
        // are a fixed cost too, but a million steps of them take minutes.
        &Options {
            fixed: true,
            ..Options::default()
        },
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn a_million_step_trace_replays_in_flat_memory() {
    let warm = replay(10_000);
    assert_eq!(warm.steps, 10_000);
    let before = peak_kib();
    let started = std::time::Instant::now();
    let r = replay(1_000_000);
    let after = peak_kib();
    eprintln!(
        "1,000,000 steps in {:.1} s; peak RSS {before} KiB after the warm-up, {after} KiB after",
        started.elapsed().as_secs_f64()
    );
    assert_eq!((r.steps, r.last_line), (1_000_000, 1_000_001));
    let delta = r.fields.iter().find(|f| f.name == "delta").expect("delta");
    assert_eq!((delta.compared, delta.failures), (1_000_000, 1_000_000));
    assert_eq!(delta.first_failure.as_ref().map(|f| f.rows.len()), Some(3));
    assert!(
        after - before < 8 << 10,
        "peak RSS grew by {} KiB over the warm-up",
        after - before
    );
}
