//! `acrl crosscheck` and `acrl vectors`: the command line over the
//! [`acrl_crosscheck`] crate (the format, the replays and the verdict), and
//! the golden vectors, which are the sweep engine's own learning runs
//! recorded ([`recorder`], [`vectors`]).

pub mod args;
pub mod recorder;
pub mod vectors;

use std::process::ExitCode;

use acrl_crosscheck::{Envelope, Options, check_path, report};

/// The most replays `--replays` takes (each holds an agent, eight vectors
/// of the trace's features).
pub const MAX_REPLAYS: usize = 256;

/// `acrl crosscheck`: checks every file, prints the reports (text, or one
/// JSON document with `--json`) and returns 0 when every file holds, 1 when
/// one mismatches, 2 when one is malformed or unreadable (or a flag is bad).
pub fn main(args: &args::CrosscheckArgs) -> ExitCode {
    for (flag, v) in [("--rtol", args.rtol), ("--atol", args.atol)] {
        if let Some(v) = v
            && !(v.is_finite() && v >= 0.0)
        {
            eprintln!("error: {flag}: must be finite and ≥ 0, got {v}");
            return ExitCode::from(2);
        }
    }
    if !(1..=MAX_REPLAYS).contains(&args.replays) {
        eprintln!(
            "error: --replays: must be 1 to {MAX_REPLAYS}, got {}",
            args.replays
        );
        return ExitCode::from(2);
    }
    for (flag, v) in [
        ("--spreads", args.spreads),
        ("--floor", args.floor),
        ("--drift", args.drift),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            eprintln!("error: {flag}: must be finite and ≥ 0, got {v}");
            return ExitCode::from(2);
        }
    }
    let opts = Options {
        fixed: args.fixed,
        rtol: args.rtol,
        atol: args.atol,
        envelope: Envelope {
            replays: args.replays,
            seed: args.envelope_seed,
            k: args.spreads,
            floor_ulps: args.floor,
            drift: args.drift,
        },
    };
    let mut results = Vec::with_capacity(args.files.len());
    let mut worst = 0u8;
    for path in &args.files {
        let result = check_path(path, &opts);
        let code = match &result {
            Ok(r) if r.holds() => 0,
            Ok(_) => 1,
            Err(_) => 2,
        };
        worst = worst.max(code);
        if !args.json {
            match &result {
                Ok(r) => print!("{}", report::render(r)),
                Err(e) => {
                    println!("== {}\n   MALFORMED: {e}\n", e.file);
                    eprintln!("error: {e}");
                }
            }
        }
        results.push(result);
    }
    if args.json {
        println!("{}", report::render_json(&results));
    } else if args.files.len() > 1 {
        let count = |c: u8| {
            results
                .iter()
                .filter(|r| match r {
                    Ok(r) if r.holds() => c == 0,
                    Ok(_) => c == 1,
                    Err(_) => c == 2,
                })
                .count()
        };
        println!(
            "{} traces: {} hold, {} mismatch, {} malformed",
            results.len(),
            count(0),
            count(1),
            count(2)
        );
    }
    ExitCode::from(worst)
}
