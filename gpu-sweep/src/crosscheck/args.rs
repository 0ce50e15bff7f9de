//! The flags of `acrl crosscheck` and `acrl vectors`.

use std::path::PathBuf;

use clap::Args;

/// The flags of `acrl crosscheck`.
#[derive(Args, Clone, Debug)]
#[command(
    about = "Replay acrl-trace files (env, tiles, agent) through the reference and report where they depart",
    long_about = "Replays each acrl-trace file (docs/trace-format.md) through the reference, in \
        the producer's precision (f64 or f32), with the recorded actions injected, and prints per \
        field the largest absolute and relative error and the first step outside the tolerance, \
        with the two steps either side.\n\n\
        Tolerance: |ours − theirs| ≤ rtol·max(|theirs|, S), where S is the sum of the magnitudes \
        the value is formed from (README, \"Cross-checking your implementation\"); rtol is 1e-9 \
        for f64 producers and 1e-4 for f32. --atol A replaces S by a fixed floor: \
        |ours − theirs| ≤ rtol·|theirs| + A. Feature indices and booleans are compared exactly.\n\n\
        Exit status: 0 when every file holds, 1 when one mismatches, 2 when one is malformed or \
        unreadable (the message names FILE:LINE and the field)."
)]
pub struct CrosscheckArgs {
    /// Trace files (JSON Lines, header on line 1).
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<PathBuf>,

    /// Relative tolerance [default: 1e-9 for f64 producers, 1e-4 for f32].
    #[arg(long, value_name = "X", allow_negative_numbers = true)]
    pub rtol: Option<f64>,

    /// A fixed absolute tolerance, replacing the scale rule.
    #[arg(long, value_name = "X", allow_negative_numbers = true)]
    pub atol: Option<f64>,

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
