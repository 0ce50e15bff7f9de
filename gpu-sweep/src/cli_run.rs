//! `acrl run`: validate the flags, run with a progress bar, write the curve
//! (CSV, PNG, SVG) and `run.json`, print a summary.

use std::fmt::Write as _;

use acrl_reference::Real;
use indicatif::{ProgressBar, ProgressStyle};

use crate::cli_error::CliError;
use crate::curve::Curve;
use crate::experiment::{self, Length, RunResult, RunSpec, Task};
use crate::output_dir::OutputDir;
use crate::plot::{self, PlotSpec};
use crate::run_args::{Precision, RunArgs, RunPlan};
use crate::run_record::{AppliedValues, FilesRecord, RunRecord};

/// The learning curve, CSV.
pub const CURVE_CSV: &str = "curve.csv";
/// The learning curve, PNG.
pub const CURVE_PNG: &str = "curve.png";
/// The learning curve, SVG.
pub const CURVE_SVG: &str = "curve.svg";
/// The configuration and summary, written last.
pub const RUN_JSON: &str = "run.json";

/// Runs `acrl run` with `args`: every flag is checked before anything is
/// done; then the run, its files and a summary on stdout.
pub fn main(args: &RunArgs) -> Result<(), CliError> {
    let plan = args.plan()?;
    match plan.precision {
        Precision::F32 => execute::<f32>(&plan),
        Precision::F64 => execute::<f64>(&plan),
    }
}

fn execute<R: Real>(plan: &RunPlan) -> Result<(), CliError> {
    let agent = plan.agent_config::<R>()?;
    let spec = RunSpec {
        task: plan.task,
        agent,
        seed: plan.seed,
        run: plan.run,
        length: plan.length,
        recording: plan.recording(),
    };
    // Created before the run so that an unusable path fails at once.
    let out = OutputDir::create(&plan.out, RUN_JSON)?;

    let bar = progress_bar(plan);
    let implementation = plan.implementation.into();
    let result = experiment::run_with_options(&spec, implementation, &plan.options(), &mut |t| {
        bar.set_position(t)
    })
    .map_err(|e| CliError::Usage(e.to_string()))?;
    bar.finish_and_clear();

    let curve = Curve::from_result(&result, plan.bin_steps);
    write_outputs(&out, plan, &AppliedValues::of(&agent), &result, &curve)?;
    print!("{}", summary(plan, &result, &curve));
    Ok(())
}

fn progress_bar(plan: &RunPlan) -> ProgressBar {
    if !plan.progress {
        return ProgressBar::hidden();
    }
    let what = format!("{} {}", plan.task.name(), plan.algorithm.name());
    match plan.length {
        Length::Steps(n) => {
            let style = ProgressStyle::with_template(
                "{msg} [{elapsed_precise}] {wide_bar} {human_pos}/{human_len} steps · {rate} · ETA {eta}",
            )
            .expect("a valid template")
            .with_key("rate", rate);
            ProgressBar::new(n).with_style(style).with_message(what)
        }
        Length::Episodes(n) => {
            let style = ProgressStyle::with_template(
                "{spinner} {msg} [{elapsed_precise}] {human_pos} steps · {rate}",
            )
            .expect("a valid template")
            .with_key("rate", rate);
            ProgressBar::new_spinner()
                .with_style(style)
                .with_message(format!("{what}, {n} episodes"))
        }
    }
}

/// Steps per second, rounded: `12,345 steps/s`.
fn rate(state: &indicatif::ProgressState, w: &mut dyn std::fmt::Write) {
    let _ = write!(
        w,
        "{} steps/s",
        indicatif::HumanCount(state.per_sec() as u64)
    );
}

fn write_outputs(
    out: &OutputDir,
    plan: &RunPlan,
    applied: &AppliedValues,
    result: &RunResult,
    curve: &Curve,
) -> Result<(), CliError> {
    out.stage(CURVE_CSV, curve.to_csv().as_bytes())?;

    let spec = PlotSpec {
        title: title(plan),
        caption: caption(plan, result),
        curve,
        x_max: match plan.length {
            Length::Steps(n) if plan.task == Task::Pendulum => n as f64,
            Length::Episodes(n) => n as f64,
            Length::Steps(_) => result.episodes.len() as f64,
        },
        divergence: result.diverged.map(|d| {
            let x = match plan.task {
                Task::MountainCar | Task::Robot(_) => (result.episodes.len() + 1) as f64,
                Task::Pendulum => d.step as f64,
            };
            (x, format!("diverged at step {}", d.step))
        }),
    };
    let png = out.staging_path(CURVE_PNG);
    plot::write_png(&png, &spec).map_err(|e| CliError::io("cannot write", &png, e))?;
    let svg_path = out.path().join(CURVE_SVG);
    let svg = plot::svg(&spec).map_err(|e| CliError::io("cannot draw", &svg_path, e))?;
    out.stage(CURVE_SVG, svg.as_bytes())?;

    let files = FilesRecord {
        curve_csv: CURVE_CSV,
        curve_png: CURVE_PNG,
        curve_svg: CURVE_SVG,
    };
    let record = RunRecord::new(plan, applied, result, curve, files);
    let mut json = serde_json::to_string_pretty(&record).expect("run.json serialises");
    json.push('\n');
    out.stage(RUN_JSON, json.as_bytes())?;

    for name in [CURVE_CSV, CURVE_PNG, CURVE_SVG, RUN_JSON] {
        out.commit(name)?;
    }
    Ok(())
}

fn title(plan: &RunPlan) -> String {
    format!(
        "{} · {} · {} · seed {}, run {}",
        plan.task.name(),
        plan.algorithm.name(),
        plan.precision.name(),
        plan.seed,
        plan.run
    )
}

fn caption(plan: &RunPlan, result: &RunResult) -> String {
    let n = plan.active_features;
    let mut s = String::new();
    if plan.algorithm.has_critic() {
        let _ = write!(s, "α_v = {}/{n}, ", plan.alpha_v.factor);
    }
    let _ = write!(s, "α_u = {}/{n}, ", plan.alpha_u.factor);
    if plan.algorithm.is_natural() {
        let _ = write!(s, "α_w = {}/{n}, ", plan.alpha_w.factor);
    }
    if plan.setting == acrl_reference::Setting::AverageReward {
        let _ = write!(s, "α_r = {}/{n}, ", plan.alpha_r.factor);
    }
    let _ = write!(
        s,
        "τ = {} (λ = {}), γ = {}, σ² scaling {}",
        plan.tau,
        plan.lambda,
        plan.gamma,
        plan.sigma_scaling.name()
    );
    if let Some(n) = plan.episode_steps {
        let _ = write!(s, ", episodes of {n} steps");
    }
    if let Some(d) = result.diverged {
        let _ = write!(s, " — diverged at step {} ({})", d.step, d.cause.name());
    }
    s
}

/// The text printed on stdout at the end.
fn summary(plan: &RunPlan, result: &RunResult, curve: &Curve) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "acrl run: {} {} ({}, seed {}, run {}): {} steps, {} episodes",
        plan.task.name(),
        plan.algorithm.name(),
        plan.precision.name(),
        plan.seed,
        plan.run,
        result.steps,
        result.episodes.len()
    );
    let points = match curve {
        Curve::Episodes(e) => format!("{} episodes", e.len()),
        Curve::Bins { bin_steps, means } => format!("{} bins of {bin_steps} steps", means.len()),
    };
    match (curve.final_value(), curve.mean()) {
        (Some(last), Some(mean)) => {
            let last_is = match curve {
                Curve::Episodes(_) => "last 10 episodes' mean",
                Curve::Bins { .. } => "last bin",
            };
            let _ = writeln!(
                s,
                "curve: {points} of {}: {last_is} {last:.4}, mean over the run {mean:.4}",
                curve.quantity()
            );
        }
        _ => {
            let _ = writeln!(s, "curve: empty (no completed episode or bin)");
        }
    }
    match result.diverged {
        Some(d) => {
            let _ = writeln!(s, "diverged at step {} ({})", d.step, d.cause.name());
        }
        None => {
            let _ = writeln!(s, "not diverged");
        }
    }
    let _ = writeln!(
        s,
        "wrote {CURVE_CSV}, {CURVE_PNG}, {CURVE_SVG}, {RUN_JSON} in {}",
        plan.out.display()
    );
    s
}
