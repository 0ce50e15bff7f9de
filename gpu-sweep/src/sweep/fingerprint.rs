//! The spec's fingerprint: what ties a journal line, a `summary.json` and a
//! compact results row to the sweep that made them.
//!
//! The fingerprint is FNV-1a 64 ([`super::checksum::fnv1a64`]) of the
//! spec's **canonical form** ([`canonical_form`]), in 16 hex digits. The
//! canonical form is made from the parsed, checked spec ([`SweepSpec`]),
//! never from the file's bytes, so comments, blank lines, whitespace, the
//! order of keys and tables, and equivalent spellings (`1e-4` and
//! `0.0001`; `tau = [2]` and `lambda = [0.5]`; `1` and `1.0`; a default
//! written out or left to itself) give the same fingerprint, while any
//! value a result depends on changes it.
//!
//! The canonical form is UTF-8 text, one `key = value` line per key, each
//! ending in `\n`, always in this order and always all of them (a default
//! written out), after a first line naming the form's version:
//!
//! ```text
//! acrl sweep spec, canonical form 1
//! task = pendulum                     (pendulum, mountain-car or robot)
//! robot.cycle_ms = 10                 (these three for the robot only;
//! robot.contact = ground               ground or suspended;
//! robot.ground_after = none            an integer, or none)
//! algorithms = [A, AC, AC-S, INAC, INAC-S]   (as listed: the order numbers the configurations)
//! runs = 30
//! seed = 1
//! precision = f32                     (f32 or f64)
//! length.steps = 100000               (or length.episodes = N)
//! record.bin_steps = 10000            (none for a per-episode curve)
//! record.curves = true
//! grid.alpha_v = [1e-4, 5e-4, …]      (as listed)
//! grid.alpha_u = […]
//! grid.alpha_r = […]                  ([0e0] where the task has no α_r)
//! grid.alpha_w = alpha_v              (tied), or a list
//! grid.lambda = [0e0, 5e-1, …]        (λ of each decay value, as listed)
//! grid.tau = [1e0, 2e0, …]            (τ of each, inf for λ = 1)
//! options.gamma = 1e0
//! options.sigma_scaling = default     (default, none, both or mean)
//! options.trace_threshold = 0e0
//! options.sigma0 = 1e0
//! options.sigma_epsilon = 0e0
//! options.sigma_min = 0e0
//! options.mu0 = 0e0
//! ```
//!
//! (The parenthesised notes are not part of it.) Every number is an f64 in
//! Rust's shortest round-trip scientific form (`{:e}`: `1e-4`, `5e-1`,
//! `1e0`, `-0e0`, `inf`), which names its bits exactly, or an integer in
//! decimal. Lists keep the spec's order, since the order numbers the
//! configurations and so the instances. Decay values appear as both λ and
//! τ, as the spec derives them, whichever the file listed: the runs use λ,
//! `configs.csv` records both. The file's name and the lines its keys are
//! on are not part of it.
//!
//! [`canonical_form`] destructures every field of the spec, so a field
//! added to [`SweepSpec`] does not compile until it is placed here; a
//! change to the form changes its version line, and with it every
//! fingerprint.
//!
//! Before the canonical form, acrl's fingerprint was FNV-1a 64 of the spec
//! file's bytes ([`legacy_fingerprint`]); a directory or compact results
//! carrying that old form are refused with [`needs_migration`]'s message,
//! and `acrl migrate` ([`crate::migrate`]) carries them over.

use std::fmt::Write as _;
use std::path::Path;

use acrl_envs::robot::Contact;
use acrl_reference::SigmaScaling;

use super::checksum::fnv1a64;
use super::spec::{AlphaW, Decay, Grid, Options, SweepSpec};
use crate::cli_error::CliError;
use crate::experiment::{Length, RobotTask, Task};
use crate::run_args::Precision;

/// The first line of every canonical form; a new version of the form
/// changes it.
pub const CANONICAL_VERSION: &str = "acrl sweep spec, canonical form 1";

/// The spec's fingerprint: FNV-1a 64 of [`canonical_form`], 16 hex digits.
pub fn spec_fingerprint(spec: &SweepSpec) -> String {
    format!("{:016x}", fnv1a64(canonical_form(spec).as_bytes()))
}

/// The fingerprint acrl gave a spec before [`canonical_form`]: FNV-1a 64 of
/// the file's bytes, 16 hex digits. Only `acrl migrate` ([`crate::migrate`])
/// and the messages that point to it use it.
pub fn legacy_fingerprint(spec_text: &str) -> String {
    format!("{:016x}", fnv1a64(spec_text.as_bytes()))
}

/// The error for results in `dir` that carry `legacy`, the old form of
/// their spec's fingerprint, instead of `current`, found at `at` (a file,
/// or `file:line`): they are that spec's results, in a form this acrl no
/// longer reads, and `acrl migrate DIR` carries them over.
pub fn needs_migration(dir: &Path, at: &str, legacy: &str, current: &str) -> CliError {
    CliError::Usage(format!(
        "{at}: carries the spec's fingerprint in its old form (`{legacy}`, of spec.toml's \
         bytes), written by an acrl from before the fingerprint of the parsed spec (this \
         spec's is `{current}`): run `acrl migrate {}` to carry it over (every result is kept, \
         nothing is rerun), then run this command again",
        dir.display()
    ))
}

/// A float as the canonical form writes it: shortest round-trip `{:e}`.
fn float(x: f64) -> String {
    format!("{x:e}")
}

fn floats(xs: &[f64]) -> String {
    let items: Vec<String> = xs.iter().map(|&x| float(x)).collect();
    format!("[{}]", items.join(", "))
}

/// The canonical form of `spec` (see the module's documentation).
pub fn canonical_form(spec: &SweepSpec) -> String {
    // Every field named, so that a new one cannot be forgotten here.
    let SweepSpec {
        file: _,
        task,
        algorithms,
        runs,
        seed,
        precision,
        length,
        bin_steps,
        write_curves,
        grid,
        options,
        lines: _,
    } = spec;
    let mut s = format!("{CANONICAL_VERSION}\n");
    let mut line = |key: &str, value: &str| {
        let _ = writeln!(s, "{key} = {value}");
    };
    match task {
        Task::Pendulum => line("task", "pendulum"),
        Task::MountainCar => line("task", "mountain-car"),
        Task::Robot(RobotTask {
            cycle_ms,
            contact,
            ground_after,
        }) => {
            line("task", "robot");
            line("robot.cycle_ms", &cycle_ms.to_string());
            line(
                "robot.contact",
                match contact {
                    Contact::Ground => "ground",
                    Contact::Suspended => "suspended",
                },
            );
            line(
                "robot.ground_after",
                &ground_after.map_or("none".into(), |n| n.to_string()),
            );
        }
    }
    let names: Vec<&str> = algorithms.iter().map(|a| a.name()).collect();
    line("algorithms", &format!("[{}]", names.join(", ")));
    line("runs", &runs.to_string());
    line("seed", &seed.to_string());
    line(
        "precision",
        match precision {
            Precision::F32 => "f32",
            Precision::F64 => "f64",
        },
    );
    match length {
        Length::Steps(n) => line("length.steps", &n.to_string()),
        Length::Episodes(n) => line("length.episodes", &n.to_string()),
    }
    line(
        "record.bin_steps",
        &bin_steps.map_or("none".into(), |b| b.to_string()),
    );
    line("record.curves", &write_curves.to_string());
    let Grid {
        alpha_v,
        alpha_u,
        alpha_r,
        alpha_w,
        decay,
    } = grid;
    line("grid.alpha_v", &floats(alpha_v));
    line("grid.alpha_u", &floats(alpha_u));
    line("grid.alpha_r", &floats(alpha_r));
    match alpha_w {
        AlphaW::TiedToAlphaV => line("grid.alpha_w", "alpha_v"),
        AlphaW::Factors(w) => line("grid.alpha_w", &floats(w)),
    }
    let lambdas: Vec<f64> = decay.iter().map(|&Decay { lambda, .. }| lambda).collect();
    let taus: Vec<f64> = decay.iter().map(|&Decay { tau, .. }| tau).collect();
    line("grid.lambda", &floats(&lambdas));
    line("grid.tau", &floats(&taus));
    let Options {
        gamma,
        sigma_scaling,
        trace_threshold,
        sigma0,
        sigma_epsilon,
        sigma_min,
        mu0,
    } = options;
    line("options.gamma", &float(*gamma));
    line(
        "options.sigma_scaling",
        match sigma_scaling {
            None => "default",
            Some(SigmaScaling::None) => "none",
            Some(SigmaScaling::Both) => "both",
            Some(SigmaScaling::MeanOnly) => "mean",
        },
    );
    line("options.trace_threshold", &float(*trace_threshold));
    line("options.sigma0", &float(*sigma0));
    line("options.sigma_epsilon", &float(*sigma_epsilon));
    line("options.sigma_min", &float(*sigma_min));
    line("options.mu0", &float(*mu0));
    s
}
