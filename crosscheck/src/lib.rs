//! # acrl-crosscheck: is another implementation the paper's algorithm?
//!
//! Cross-checking other implementations of Degris, Pilarski & Sutton (2012)
//! against the acrl reference: the acrl-trace format (`docs/trace-format.md`,
//! version 1), read and written, and the verdict on a trace.
//!
//! - [`check_path`] / [`check_reader`] replay one trace through the reference
//!   (in the producer's precision, with the recorded actions injected) and
//!   return a [`FileReport`]: per field, the largest absolute and relative
//!   error and the first step outside the tolerance with its neighbours.
//!   `acrl crosscheck FILE...` prints them and exits 0 when everything holds,
//!   1 on a mismatch, 2 on a malformed or unreadable file.
//! - [`writer`] writes trace lines whose floats read back to the same bits.
//!
//! The crate depends on the reference and the environments only (not on the
//! sweep engine, wgpu or a command line), so an implementation elsewhere can
//! check itself inside its own `cargo test`.
//!
//! One module per job: [`reader`] (streaming lines, line-numbered errors),
//! [`header`] (line 1, validated), [`names`] (the fields each line may
//! carry), [`replay_env`], [`replay_tiles`],
//! [`replay_agent`] (one per kind), [`compare`] (tolerances, statistics),
//! [`report`] (text and JSON), [`writer`] (round-trip floats, trace lines).
//! The reader keeps one line and two neighbour rows per field in memory,
//! whatever the trace's length.

pub mod compare;
pub mod conformance;
pub mod envelope;
pub mod header;
pub mod names;
pub mod reader;
pub mod replay_agent;
pub mod replay_env;
pub mod replay_tiles;
pub mod report;
pub mod writer;

use std::io::BufRead;
use std::path::Path;

use serde::Serialize;

use compare::{FieldSet, FieldStats, Tolerance};
pub use envelope::Envelope;
use header::{Body, Precision};
pub use reader::TraceError;
use replay_agent::Judge;

/// How values are judged.
///
/// By default an agent trace's values are judged against the [`Envelope`]
/// of randomised-rounding replays; env traces, which do not learn, against
/// the fixed tolerance of [`compare`]. Setting `fixed`, `rtol` or `atol`
/// judges agent traces by the fixed tolerance too.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Options {
    /// Judge agent traces by the fixed tolerance instead of the envelope.
    pub fixed: bool,
    /// Relative tolerance of the fixed rule (default: 1e-9 for f64
    /// producers, 1e-4 for f32); implies `fixed`.
    pub rtol: Option<f64>,
    /// A fixed absolute tolerance replacing the scale rule of [`compare`];
    /// implies `fixed`.
    pub atol: Option<f64>,
    /// The envelope's parameters.
    pub envelope: Envelope,
}

impl Options {
    /// Whether agent traces are judged by the fixed tolerance.
    pub fn is_fixed(&self) -> bool {
        self.fixed || self.rtol.is_some() || self.atol.is_some()
    }
}

/// A warning about a trace: replayed as written, but worth knowing.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Warning {
    /// What.
    pub message: String,
    /// The first line it applies to.
    pub line: usize,
    /// How many lines it applies to.
    pub count: u64,
}

/// What a replay produced, before it becomes a [`FileReport`].
#[derive(Clone, Debug, Default)]
pub struct Outcome {
    /// The compared fields.
    pub fields: FieldSet,
    /// Steps read.
    pub steps: u64,
    /// The first and last step lines (0 when there are none).
    pub first_line: usize,
    /// The last step line.
    pub last_line: usize,
    /// Remarks that do not change the verdict.
    pub notes: Vec<String>,
    /// Set when the replay could not go on (counts as a mismatch).
    pub stopped: Option<String>,
    /// Set when the steps from some point on were not judged because
    /// rounding alone makes the run diverge there (see [`FileReport::unjudged`]).
    pub unjudged: Option<String>,
    /// Warnings, one entry per distinct message.
    pub warnings: Vec<Warning>,
}

impl Outcome {
    /// Records `message` at `line` (repeats only count).
    pub fn warn(&mut self, message: &str, line: usize) {
        match self.warnings.iter_mut().find(|w| w.message == message) {
            Some(w) => w.count += 1,
            None => self.warnings.push(Warning {
                message: message.to_owned(),
                line,
                count: 1,
            }),
        }
    }
}

/// The verdict on one trace.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FileReport {
    /// The file as given.
    pub file: String,
    /// `env`, `tiles` or `agent`.
    pub kind: String,
    /// The header in a few words.
    pub summary: String,
    /// The header's `producer`.
    pub producer: String,
    /// The producer's precision, which the replay uses.
    pub precision: String,
    /// The fixed tolerance (applied to env traces, and to agent traces
    /// when `envelope` is `None`).
    pub tolerance: Tolerance,
    /// The envelope applied to an agent trace's values (`None`: the fixed
    /// tolerance was).
    pub envelope: Option<Envelope>,
    /// The rule in words.
    pub rule: String,
    /// Steps read.
    pub steps: u64,
    /// Line of the first step (0: none).
    pub first_line: usize,
    /// Line of the last step.
    pub last_line: usize,
    /// Per field, in report order (fields never reported included, with 0 compared).
    pub fields: Vec<FieldStats>,
    /// Warnings about the header and the steps.
    pub warnings: Vec<Warning>,
    /// Remarks.
    pub notes: Vec<String>,
    /// Why the replay stopped early, if it did (a mismatch).
    pub stopped: Option<String>,
    /// Where judging stopped, and why, when from some step on rounding alone
    /// makes the run diverge (a randomised-rounding replay's update stopped
    /// being finite): the steps before it were judged, the rest cannot be,
    /// and the verdict is the earlier steps'.
    pub unjudged: Option<String>,
}

impl FileReport {
    /// Whether every compared value is within the tolerance and the replay ran to the end.
    pub fn holds(&self) -> bool {
        self.stopped.is_none()
            && self.fields.iter().all(FieldStats::holds)
            && self.fields.iter().any(|f| f.compared > 0)
    }
}

/// Replays the trace at `path`.
pub fn check_path(path: &Path, opts: &Options) -> Result<FileReport, TraceError> {
    let name = path.display().to_string();
    let file = std::fs::File::open(path).map_err(|e| TraceError {
        file: name.clone(),
        line: 0,
        reason: format!("cannot open: {e}"),
    })?;
    check_reader(
        &name,
        std::io::BufReader::with_capacity(1 << 16, file),
        opts,
    )
}

/// Replays a trace read from `input`, naming it `name` in errors and reports.
pub fn check_reader<B: BufRead>(
    name: &str,
    input: B,
    opts: &Options,
) -> Result<FileReport, TraceError> {
    let mut rd = reader::LineReader::new(name, input);
    let Some((_, first)) = rd.next_object()? else {
        return Err(rd.error_at(1, "empty file: expected the header on line 1"));
    };
    let h = header::parse(&first, name)?;
    rd.accept_only(names::step(&h.body));
    let tol = Tolerance {
        rtol: opts.rtol.unwrap_or(h.precision.default_rtol()),
        atol: opts.atol,
    };
    let envelope = (matches!(h.body, Body::Agent(_)) && !opts.is_fixed()).then_some(opts.envelope);
    let mut out = Outcome::default();
    for w in &h.warnings {
        out.warn(w, 1);
    }
    let f64p = h.precision == Precision::F64;
    let summary = match &h.body {
        Body::Env(e) => {
            if f64p {
                replay_env::replay::<f64, _>(e, &mut rd, &tol, &mut out)?;
            } else {
                replay_env::replay::<f32, _>(e, &mut rd, &tol, &mut out)?;
            }
            format!("env trace, {}", e.describe())
        }
        Body::Tiles(t) => {
            if f64p {
                replay_tiles::replay::<f64, _>(t, &mut rd, &mut out)?;
            } else {
                replay_tiles::replay::<f32, _>(t, &mut rd, &mut out)?;
            }
            format!(
                "tiles trace, {} tilings of {}^{}{}, {} features, layout rlpark",
                t.tilings,
                t.resolution,
                t.ranges.len(),
                if t.bias { " + bias" } else { "" },
                t.n_features
            )
        }
        Body::Agent(a) => {
            let judge = if opts.is_fixed() {
                Judge::Fixed(&tol)
            } else {
                Judge::Envelope(&opts.envelope)
            };
            if f64p {
                replay_agent::replay::<f64, _>(a, &mut rd, judge, &mut out)?;
            } else {
                replay_agent::replay::<f32, _>(a, &mut rd, judge, &mut out)?;
            }
            format!(
                "agent trace, {} (sigma scaling {}), {}, γ = {}, λ = {}, {} features",
                a.algorithm.name(),
                a.sigma_scaling.name(),
                a.setting.name(),
                a.gamma,
                a.lambda,
                a.n_features
            )
        }
    };
    if out.stopped.is_none()
        && out.unjudged.is_none()
        && out.fields.fields.iter().all(|f| f.compared == 0)
    {
        return Err(nothing_to_compare(&rd, &out));
    }
    Ok(FileReport {
        file: name.to_owned(),
        kind: h.body.kind().to_owned(),
        summary,
        producer: h.producer,
        precision: h.precision.name().to_owned(),
        tolerance: tol,
        envelope,
        rule: envelope.map_or_else(|| tol.describe(), |e| e.describe()),
        steps: out.steps,
        first_line: out.first_line,
        last_line: out.last_line,
        fields: out.fields.fields,
        warnings: out.warnings,
        notes: out.notes,
        stopped: out.stopped,
        unjudged: out.unjudged,
    })
}

/// No verdict without a comparison: a trace with no steps, or whose steps
/// report none of the compared values (an agent trace of inputs only), is
/// refused (exit status 2) rather than said to hold.
fn nothing_to_compare<B: BufRead>(rd: &reader::LineReader<B>, out: &Outcome) -> TraceError {
    if out.steps == 0 {
        return rd.error_at(
            1,
            "no steps after the header: nothing to compare (a trace needs at least one step)",
        );
    }
    let names: Vec<&str> = out.fields.fields.iter().map(|f| f.name.as_str()).collect();
    rd.error_at(
        out.first_line,
        format!(
            "none of the {} steps reports a value to compare ({}): nothing to compare; report at \
             least one",
            out.steps,
            names.join(", ")
        ),
    )
}
