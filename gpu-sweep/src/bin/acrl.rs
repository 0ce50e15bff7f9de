//! `acrl`: learning runs of continuous-action actor–critic with eligibility
//! traces (Degris, Pilarski & Sutton, ACC 2012) from the command line.
//!
//! Each subcommand is a variant of [`Command`] with its own flags and its own
//! `main` in the library; add one by adding a variant and a match arm.

use std::process::ExitCode;

use acrl_gpu_sweep::cli_error::CliError;
use acrl_gpu_sweep::cli_run;
use acrl_gpu_sweep::run_args::RunArgs;
use acrl_gpu_sweep::sweep;
use clap::{Parser, Subcommand};

/// The command line.
#[derive(Parser, Debug)]
#[command(
    name = "acrl",
    version = concat!(env!("CARGO_PKG_VERSION"), " (", env!("ACRL_COMMIT"), ")"),
    about = "Continuous-action actor–critic with eligibility traces (Degris, Pilarski & Sutton 2012): \
             learning runs of the paper's algorithms on its tasks, with learning curves.",
    arg_required_else_help = true,
    propagate_version = true
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// The subcommands.
#[derive(Subcommand, Debug)]
enum Command {
    // `acrl run`'s help text is on `RunArgs`.
    Run(RunArgs),
    Sweep(sweep::args::SweepArgs),
    Merge(sweep::args::MergeArgs),
    Report(acrl_gpu_sweep::report::ReportArgs),
    Figure1(acrl_gpu_sweep::report::figure1::Figure1Args),
    Compact(acrl_gpu_sweep::report::compact::CompactArgs),
    Verify(acrl_gpu_sweep::report::verify::VerifyArgs),
    Status(sweep::status::StatusArgs),
    Migrate(acrl_gpu_sweep::migrate::MigrateArgs),
    Robot(acrl_gpu_sweep::robot::RobotArgs),
    /// List the Vulkan adapters and the guarantee the wgpu backend gives on each.
    Devices,
    Crosscheck(acrl_gpu_sweep::crosscheck::args::CrosscheckArgs),
    Vectors(acrl_gpu_sweep::crosscheck::args::VectorsArgs),
}

impl Command {
    /// Whether the command may open a Vulkan instance (and so meet Mesa's
    /// layers, see `acrl_gpu_sweep::wgpu_backend::runtime_dir`).
    #[cfg_attr(not(feature = "wgpu"), allow(dead_code))]
    fn may_use_vulkan(&self) -> bool {
        match self {
            Command::Devices => true,
            Command::Sweep(args) => args.backend != sweep::args::BackendChoice::Cpu,
            _ => false,
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    #[cfg(feature = "wgpu")]
    if cli.command.may_use_vulkan() {
        // Before any thread or Vulkan call; returns when there is nothing to do.
        acrl_gpu_sweep::wgpu_backend::runtime_dir::reexec_with_private_runtime_dir();
    }
    let result: Result<(), CliError> = match &cli.command {
        Command::Run(args) => cli_run::main(args),
        Command::Sweep(args) => sweep::command::main(args),
        Command::Merge(args) => sweep::merge::main(args),
        Command::Report(args) => acrl_gpu_sweep::report::main(args),
        Command::Figure1(args) => acrl_gpu_sweep::report::figure1::main(args),
        Command::Compact(args) => acrl_gpu_sweep::report::compact::main(args),
        Command::Verify(args) => acrl_gpu_sweep::report::verify::main(args),
        // Exit 0 when every shard is done, 3 when some are not.
        Command::Status(args) => match sweep::status::main(args) {
            Ok(true) => Ok(()),
            Ok(false) => return ExitCode::from(sweep::status::NOT_DONE),
            Err(e) => Err(e),
        },
        Command::Migrate(args) => acrl_gpu_sweep::migrate::main(args),
        Command::Robot(args) => acrl_gpu_sweep::robot::main(args),
        #[cfg(feature = "wgpu")]
        Command::Devices => acrl_gpu_sweep::wgpu_backend::devices::main().map_err(CliError::Io),
        #[cfg(not(feature = "wgpu"))]
        Command::Devices => Err(CliError::Io(
            "this acrl was built without the wgpu backend (cargo feature \"wgpu\", on by default): there are no adapters to list".into(),
        )),
        // Exit 0, 1 (mismatch) or 2 (malformed); prints its own errors.
        Command::Crosscheck(args) => return acrl_gpu_sweep::crosscheck::main(args),
        Command::Vectors(args) => acrl_gpu_sweep::crosscheck::vectors::main(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}
