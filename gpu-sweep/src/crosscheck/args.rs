//! The flags of `acrl crosscheck` and `acrl vectors`.

use std::path::PathBuf;

use acrl_crosscheck::Envelope;
use clap::Args;

/// The flags of `acrl crosscheck`.
#[derive(Args, Clone, Debug)]
#[command(
    about = "Replay acrl-trace files (env, tiles, agent) through the reference and report where they depart",
    long_about = "Replays each acrl-trace file (docs/trace-format.md) through the reference, in \
        the producer's precision (f64 or f32), with the recorded actions injected, and prints per \
        field the largest absolute and relative error and the first step outside the allowance, \
        with the two steps either side.\n\n\
        Agent traces are judged against an envelope measured on the trace itself: the trace is \
        replayed --replays more times (default 8) with every operation stochastically rounded, and \
        two more with every operation rounded up and rounded down, and a value passes when \
        |ours − theirs| ≤ k·s + b·d + floor·ε·max(|theirs|, S), where s is the stochastic \
        replays' spread at that step and field, d the directed ones' drift, S the sum of the \
        magnitudes the value is formed from, ε 2⁻⁵² (f64) or 2⁻²³ (f32); k = 10, b = 2, \
        floor = 64 (docs/crosscheck.md). So rounding amplified by learning, which grows with the \
        run, is told apart from departures from the equations. From the first step at which a \
        replay stops being finite, rounding alone can make the run diverge: the steps from there \
        on are not judged, and the report says so.\n\n\
        --fixed (or --rtol/--atol) judges agent traces by a fixed tolerance instead: \
        |ours − theirs| ≤ rtol·max(|theirs|, S), rtol 1e-9 for f64 producers and 1e-4 for f32; \
        --atol A replaces S by a fixed floor: |ours − theirs| ≤ rtol·|theirs| + A. Env traces \
        always use the fixed tolerance; feature indices and booleans are compared exactly.\n\n\
        Exit status: 0 when every file holds, 1 when one mismatches, 2 when one is malformed or \
        unreadable (the message names FILE:LINE and the field)."
)]
pub struct CrosscheckArgs {
    /// Trace files (JSON Lines, header on line 1).
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<PathBuf>,

    /// Judge agent traces by the fixed tolerance instead of the envelope.
    #[arg(long)]
    pub fixed: bool,

    /// Relative tolerance of the fixed rule [default: 1e-9 for f64 producers, 1e-4 for f32]; implies --fixed.
    #[arg(long, value_name = "X", allow_negative_numbers = true)]
    pub rtol: Option<f64>,

    /// A fixed absolute tolerance, replacing the scale rule; implies --fixed.
    #[arg(long, value_name = "X", allow_negative_numbers = true)]
    pub atol: Option<f64>,

    /// K, the envelope's randomised-rounding replays (1 to 256).
    #[arg(long, value_name = "K", default_value_t = Envelope::default().replays)]
    pub replays: usize,

    /// The seed of the replays' random streams.
    #[arg(long, value_name = "S", default_value_t = Envelope::default().seed)]
    pub envelope_seed: u64,

    /// k: how many spreads a value may lie from the reference's.
    #[arg(long, value_name = "X", default_value_t = Envelope::default().k, allow_negative_numbers = true)]
    pub spreads: f64,

    /// b: how many times the drift of the replays rounded up and rounded down a value may lie from the reference's, beyond the spread (0: no directed replays).
    #[arg(long, value_name = "X", default_value_t = Envelope::default().drift, allow_negative_numbers = true)]
    pub drift: f64,

    /// The envelope's floor, in units of ε·max(|theirs|, S).
    #[arg(long, value_name = "X", default_value_t = Envelope::default().floor_ulps, allow_negative_numbers = true)]
    pub floor: f64,

    /// Print one JSON document instead of text.
    #[arg(long)]
    pub json: bool,
}

/// The flags of `acrl vectors`.
#[derive(Args, Clone, Debug)]
#[command(
    about = "Write the golden acrl-trace vectors (every kind, algorithm, setting, task, precision)",
    long_about = "Writes golden traces computed by the reference: agent traces of learning runs \
        (A, AC, AC-S, INAC, INAC-S on the pendulum and mountain car, f32 and f64, every reported \
        value filled in), env traces and tiles traces (edge cases included), plus MANIFEST.tsv \
        (file, lines, bytes, FNV-1a-64 digest) and README.md. The files are written to a \
        temporary directory beside DIR and moved into place when all are complete. DIR must be \
        new, empty, or a vector directory written before (it is replaced). The repository's \
        set is `acrl vectors vectors` (at the repository top)."
)]
pub struct VectorsArgs {
    /// The directory to write.
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,

    /// Steps of each agent trace.
    #[arg(
        long,
        value_name = "N",
        default_value_t = super::vectors::DEFAULT_AGENT_STEPS,
        allow_negative_numbers = true,
        value_parser = crate::run_args::whole_number::<u64>
    )]
    pub agent_steps: u64,
}
