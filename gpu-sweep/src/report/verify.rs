//! `acrl verify`: an audit of results by recomputation.
//!
//! Digests catch accidental damage ([`super::compact`]); a deliberate edit
//! whose digest is recomputed, or a journal line forged with its checksum,
//! is caught only by running the instance again. `acrl verify` reruns, on
//! the CPU backend (bit for bit the reference), every instance the findings
//! rest on — all runs of each algorithm's best configuration, of its best
//! with traces (τ > 1) and of its best without (τ = 1) — and a uniform
//! random sample of the others (or all of them), and compares each rerun's
//! row with the stored one, every column bit for bit.
//!
//! **What a sample tells.** If `k` of the `M` other rows were altered, a
//! sample of `n` of them drawn without replacement misses every altered row
//! with probability `C(M − k, n) / C(M, n) = Π_{j<n} (M − k − j) / (M − j)`
//! ([`miss_probability`]); the command prints it for a few fractions of
//! altered rows. The sample is drawn from `--seed` (printed when it is
//! drawn from the clock), so an audit can be repeated exactly.

use std::path::PathBuf;

use clap::Args;
use rand::SeedableRng;
use rand::rngs::StdRng;

use super::compact::{self, Compact};
use crate::cli_error::CliError;

/// The sample size when neither `--sample` nor `--all` is given.
pub const DEFAULT_SAMPLE: u64 = 1000;

/// `acrl verify`.
#[derive(Args, Debug)]
#[command(
    about = "Rerun instances of compact results (or of a finished sweep) and compare them bit for bit",
    long_about = "Reruns, on the CPU backend, every run of the configurations the report's findings \
        compare (each algorithm's best, its best with traces and its best without) and a random \
        sample of the other instances (--sample N, default 1000) or all of them (--all), and \
        compares each rerun's row with the stored one, every column bit for bit. Prints how many \
        instances were checked and, for a sample, the probability that a given fraction of \
        altered rows would all have gone unseen.\n\n\
        Exit status: 0 when every rerun agrees; 2 when a row differs from its rerun (each such \
        row is printed) or the results cannot be read; 1 on an I/O error."
)]
pub struct VerifyArgs {
    /// Compact results (`acrl compact --into`) or a finished, unsharded sweep directory.
    #[arg(value_name = "RESULTS")]
    pub dir: PathBuf,
    /// Rerun this many instances drawn at random besides the compared configurations' [default: 1000].
    #[arg(long, value_name = "N", conflicts_with = "all")]
    pub sample: Option<u64>,
    /// Rerun every instance.
    #[arg(long)]
    pub all: bool,
    /// The sample's seed [default: drawn from the clock, and printed].
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,
    /// CPU threads for the reruns [default: every core].
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    pub no_progress: bool,
}

/// The probability that a uniform sample of `n` of `m` rows, drawn without
/// replacement, holds none of `k` altered ones: `C(m − k, n) / C(m, n)`.
pub fn miss_probability(m: u64, k: u64, n: u64) -> f64 {
    if k == 0 {
        return 1.0;
    }
    if n.saturating_add(k) > m {
        return 0.0;
    }
    // Π_{j<n} (m − k − j) / (m − j), summed in logarithms.
    let log: f64 = (0..n)
        .map(|j| ((m - k - j) as f64).ln() - ((m - j) as f64).ln())
        .sum();
    log.exp()
}

/// What to rerun: every instance of the compared configurations, in order,
/// and the sample of the rest (sorted), drawn from `seed`.
pub fn choose(c: &Compact, sample: Option<u64>, seed: u64) -> (Vec<u64>, Vec<u64>) {
    let runs = u64::from(c.results.spec.runs);
    let mut always: Vec<u64> = c
        .compared()
        .iter()
        .flat_map(|&cfg| (0..runs).map(move |r| cfg as u64 * runs + r))
        .collect();
    always.sort_unstable();
    let others: Vec<u64> = (0..c.instances())
        .filter(|i| always.binary_search(i).is_err())
        .collect();
    let n = sample.map_or(others.len() as u64, |n| n.min(others.len() as u64));
    let mut rng = StdRng::seed_from_u64(seed);
    let mut picked: Vec<u64> = rand::seq::index::sample(&mut rng, others.len(), n as usize)
        .into_iter()
        .map(|k| others[k])
        .collect();
    picked.sort_unstable();
    (always, picked)
}

/// A seed from the clock, for a sample nobody could have predicted.
fn clock_seed() -> u64 {
    let now = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap_or_default();
    now.as_secs().wrapping_mul(1_000_000_007)
        ^ u64::from(now.subsec_nanos())
        ^ u64::from(std::process::id())
}

/// Runs `acrl verify` with `args`.
pub fn main(args: &VerifyArgs) -> Result<(), CliError> {
    super::check_threads(args.threads)?;
    let c = if args.dir.join(crate::sweep::results::SUMMARY_JSON).exists() {
        Compact::from_sweep(&args.dir)?
    } else if compact::has_compact_files(&args.dir) {
        compact::read(&args.dir)?
    } else {
        return Err(CliError::Usage(format!(
            "`{}` holds neither compact results (shard-K-of-N.csv.gz) nor a finished sweep \
             (summary.json)",
            args.dir.display()
        )));
    };
    let seed = args.seed.unwrap_or_else(clock_seed);
    let sample = if args.all {
        None
    } else {
        Some(args.sample.unwrap_or(DEFAULT_SAMPLE))
    };
    let (always, picked) = choose(&c, sample, seed);
    let total = c.instances();
    let others = total - always.len() as u64;
    let todo: Vec<u64> = always.iter().chain(&picked).copied().collect();
    eprintln!(
        "acrl verify: rerunning {} instances of {total}: the {} of the {} configurations the \
         findings compare, and {} of the other {others}{}",
        todo.len(),
        always.len(),
        c.compared().len(),
        picked.len(),
        if args.all {
            " (all)".to_string()
        } else {
            format!(" drawn at random (seed {seed})")
        }
    );
    let start = std::time::Instant::now();
    let (_, differ) = c.rerun(&todo, args.threads, !args.no_progress)?;
    let secs = start.elapsed().as_secs_f64();
    let checked = todo.len() as u64 - differ.len() as u64;
    for d in &differ {
        eprintln!("acrl verify: {d}");
    }
    println!(
        "{}: {} of {} instances rerun ({:.1} s); {checked} agree bit for bit, {} differ",
        args.dir.display(),
        todo.len(),
        total,
        secs,
        differ.len()
    );
    if !args.all && others > 0 {
        let n = picked.len() as u64;
        println!(
            "sample: {n} of the {others} other instances (seed {seed}; `--seed {seed}` repeats it)"
        );
        println!(
            "had a fraction of those other rows been altered, this sample would have missed them all with probability:"
        );
        for f in [0.001, 0.01, 0.05] {
            let k = ((f * others as f64).ceil() as u64).max(1);
            println!(
                "  {:>5} % ({k} rows): {:.3e}",
                f * 100.0,
                miss_probability(others, k, n)
            );
        }
        println!(
            "  one row: {:.4} (each other row is rerun with probability {:.4})",
            miss_probability(others, 1, n),
            n as f64 / others as f64
        );
    }
    if differ.is_empty() {
        Ok(())
    } else {
        Err(CliError::Usage(format!(
            "{} of {} rerun instances differ from their rows (listed above): `{}` does not hold \
             what this acrl computes",
            differ.len(),
            todo.len(),
            args.dir.display()
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// C(m − k, n) / C(m, n) by exact integer binomials, for small cases.
    fn exact(m: u64, k: u64, n: u64) -> f64 {
        fn binom(a: u64, b: u64) -> f64 {
            if b > a {
                return 0.0;
            }
            let mut r: u128 = 1;
            for j in 0..b {
                r = r * u128::from(a - j) / u128::from(j + 1);
            }
            r as f64
        }
        binom(m - k, n) / binom(m, n)
    }

    #[test]
    fn the_miss_probability_is_the_hypergeometric_one() {
        for (m, k, n) in [(10, 1, 3), (20, 5, 4), (50, 2, 25), (7, 7, 1), (30, 3, 0)] {
            let p = miss_probability(m, k, n);
            assert!((p - exact(m, k, n)).abs() < 1e-12, "{m} {k} {n}: {p}");
        }
        // One row in m is missed by n draws with probability 1 − n/m.
        assert!((miss_probability(1000, 1, 100) - 0.9).abs() < 1e-12);
        assert_eq!(miss_probability(10, 4, 7), 0.0);
    }
}
