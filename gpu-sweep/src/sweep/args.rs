//! The flags of `acrl sweep` and `acrl merge`.

use std::path::PathBuf;

use clap::{Args, ValueEnum};

/// `--backend`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum BackendChoice {
    /// CPU threads (rayon), calling the reference: bit for bit.
    Cpu,
    /// wgpu compute (a GPU, or lavapipe with `--adapter fallback`).
    Wgpu,
    /// wgpu on a hardware Vulkan adapter, else the CPU (a software adapter
    /// such as lavapipe is slower than the CPU backend).
    Auto,
}

impl BackendChoice {
    /// The flag's spelling.
    pub fn name(self) -> &'static str {
        match self {
            Self::Cpu => "cpu",
            Self::Wgpu => "wgpu",
            Self::Auto => "auto",
        }
    }
}

/// The flags of `acrl sweep`.
#[derive(Args, Clone, Debug)]
#[command(
    about = "Run a parameter sweep from a spec file (resumable, shardable)",
    long_about = "Runs every (configuration, run) instance of a sweep spec (TOML; see specs/ \
        and the README's \"Sweeps\" section). Without SPEC, runs the built-in specs/default.toml.\n\n\
        Results go to --out (default sweeps/<spec file stem>): spec.toml, configs.csv, \
        instances.csv, curves.csv and summary.json (written last: its presence means complete), \
        plus journal.jsonl, to which each instance is appended as it finishes. A sweep killed \
        at any moment resumes when the same command is run again, and ends with the same files \
        as an uninterrupted one.\n\n\
        Spec errors print `error: FILE:LINE: key `KEY`: …` and exit with status 2 before anything \
        is written; I/O and backend errors exit with status 1."
)]
pub struct SweepArgs {
    /// The spec file [default: the built-in specs/default.toml].
    pub spec: Option<PathBuf>,

    /// Which backend runs the instances.
    #[arg(long, value_enum, default_value_t = BackendChoice::Auto)]
    pub backend: BackendChoice,

    /// wgpu adapter: `default`, `fallback` for wgpu's software (fallback)
    /// adapter, or `name:TEXT` for the first whose name contains TEXT
    /// (`acrl devices` lists them).
    #[arg(long, value_name = "ADAPTER")]
    pub adapter: Option<String>,

    /// CPU backend: worker threads [default: every core; at most four per core].
    #[arg(
        long,
        value_name = "N",
        allow_negative_numbers = true,
        value_parser = crate::run_args::whole_number::<usize>
    )]
    pub threads: Option<usize>,

    /// Results directory [default: `sweeps/SPEC_STEM`, the spec file's name without `.toml`].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,

    /// Run only shard K of N (K in 0..N): instances with index mod N = K,
    /// into DIR/shard-K-of-N/; join the shards with `acrl merge DIR`.
    #[arg(long, value_name = "K/N", allow_hyphen_values = true)]
    pub shard: Option<String>,

    /// Do not show the progress bar.
    #[arg(long)]
    pub no_progress: bool,

    /// Print what the sweep (or its --shard) will run and how long it will
    /// take here, from a timed pilot of a sample of its instances; write
    /// nothing.
    #[arg(long)]
    pub plan: bool,

    /// --plan: the pilot's time budget, seconds. A short gauge round times
    /// the backend; then as many whole instances run as fit (at least 48),
    /// or, when 48 whole instances would not fit, the first steps (or
    /// episodes) of each, as many as fit: the estimate is then per
    /// instance-step, and a prefix that did not diverge counts as running
    /// to the end (for episodes: at its steps per episode).
    #[arg(
        long,
        value_name = "SECONDS",
        default_value_t = 20.0,
        requires = "plan",
        allow_negative_numbers = true,
        value_parser = pilot_seconds
    )]
    pub pilot_seconds: f64,

    /// --plan: a pilot of exactly this many instances, evenly spaced and
    /// the same every time (no timed gauge, no time budget), so that plans
    /// taken minutes, engines or machines apart time the same instances.
    #[arg(
        long,
        value_name = "N",
        requires = "plan",
        conflicts_with = "pilot_seconds",
        allow_negative_numbers = true,
        value_parser = pilot_instances
    )]
    pub pilot_instances: Option<usize>,
}

/// `--pilot-instances`: a whole number of instances, at least 2 (the
/// estimate's spread needs two).
fn pilot_instances(text: &str) -> Result<usize, String> {
    match text.trim().parse::<usize>() {
        Ok(n) if n >= 2 => Ok(n),
        _ => Err(format!(
            "expected a whole number of instances, at least 2, got `{text}`"
        )),
    }
}

/// `--pilot-seconds`: a positive, finite number of seconds.
fn pilot_seconds(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(s) if s.is_finite() && s > 0.0 => Ok(s),
        _ => Err(format!(
            "expected a positive number of seconds, got `{text}`"
        )),
    }
}

/// The flags of `acrl merge`.
#[derive(Args, Clone, Debug)]
#[command(
    about = "Join the shards of a sweep (acrl sweep --shard K/N) into one result",
    long_about = "Joins the shards of a sweep run with `acrl sweep --shard K/N`. Give the sweep's \
        directory (it holds shard-K-of-N/ folders; the result is written into it), or the shard \
        directories one by one with --out. Every shard 0..N of the same spec must be present \
        and complete. The merged files are byte for byte those an unsharded sweep writes."
)]
pub struct MergeArgs {
    /// The sweep directory holding shard-K-of-N/ folders, or the shard directories.
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,

    /// Where to write the merged results [default: the single DIR given].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}
