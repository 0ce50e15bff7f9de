//! `acrl sweep`: check the spec, open (or resume) its results directory, run
//! the instances not yet in the journal, write the final files.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::admit::Rules;
use super::args::SweepArgs;
use super::configs::{self, SweepConfig, config_and_run};
use super::journal::{self, Journal};
use super::limits;
use super::progress::Progress;
use super::record::InstanceRecord;
use super::results::{self, Finished, Summary, TIMING_JSON};
use super::shard::Shard;
use super::spec::{self, SweepSpec};
use super::sweep_dir::SweepDir;
use super::{DEFAULT_SPEC, DEFAULT_SPEC_NAME, make_backend};
use crate::backend::Guarantee;
use crate::cli_error::CliError;
use crate::run_args::Precision;

/// A spec's text and the names it goes by.
#[derive(Debug)]
pub struct SpecSource {
    /// For messages: the path as given, or `default.toml`.
    pub file: String,
    /// The default results directory's name.
    pub stem: String,
    /// The text.
    pub text: String,
}

impl SpecSource {
    /// Reads `path`, or takes the built-in default spec.
    pub fn read(path: Option<&Path>) -> Result<Self, CliError> {
        let Some(path) = path else {
            return Ok(Self {
                file: DEFAULT_SPEC_NAME.into(),
                stem: "default".into(),
                text: DEFAULT_SPEC.into(),
            });
        };
        let bytes = std::fs::read(path).map_err(|e| CliError::io("cannot read spec", path, e))?;
        // Not UTF-8 is a bad spec (exit 2), located like every other.
        let text = String::from_utf8(bytes).map_err(|e| {
            let bad = e.utf8_error().valid_up_to();
            let before = &e.as_bytes()[..bad];
            let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
            let line_start = before
                .iter()
                .rposition(|&b| b == b'\n')
                .map_or(0, |i| i + 1);
            let column = bad - line_start + 1;
            CliError::Usage(format!(
                "{}:{line}: not valid UTF-8 (byte {column} of the line); a spec is UTF-8 text",
                path.display()
            ))
        })?;
        let stem = path
            .file_stem()
            .map_or_else(|| "sweep".into(), |s| s.to_string_lossy().into_owned());
        Ok(Self {
            file: path.display().to_string(),
            stem,
            text,
        })
    }
}

/// Runs `acrl sweep` with `args`.
pub fn main(args: &SweepArgs) -> Result<(), CliError> {
    // Every check before anything is written.
    let source = SpecSource::read(args.spec.as_deref())?;
    let spec = spec::parse(&source.file, &source.text)?;
    limits::check(&spec)?;
    let configs = configs::enumerate(&spec)?;
    let shard = args.shard.as_deref().map(Shard::parse).transpose()?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("sweeps").join(&source.stem));
    if out.as_os_str().is_empty() {
        return Err(CliError::flag("--out", "must not be empty"));
    }
    let dir_path = match shard {
        Some(s) => out.join(s.dir_name()),
        None => out,
    };
    let mut backend = make_backend(
        args.backend,
        args.adapter.as_deref(),
        args.threads,
        spec.precision,
    )?;

    if args.plan {
        return super::plan::main(
            &spec,
            &source.text,
            &configs,
            shard,
            &dir_path,
            backend.as_mut(),
            match args.pilot_instances {
                Some(n) => super::plan::PilotSize::Instances(n),
                None => super::plan::PilotSize::Seconds(args.pilot_seconds),
            },
        );
    }

    // One process at a time; the journal checked record by record before
    // the directory is touched.
    let dir = SweepDir::lock(&dir_path, &spec, &source.text)?;
    let total = configs.len() as u64 * u64::from(spec.runs);
    let rules = Rules::new(&spec, dir.run_text(), total, shard);
    let mut recovered = journal::read(&dir.journal_path())?;
    let mut done = rules.admit(&dir.journal_path(), std::mem::take(&mut recovered.records))?;
    dir.begin()?;
    let mut journal = Journal::open(&dir.journal_path(), &recovered)?;
    let expected = shard.map_or(total, |s| s.size(total));
    let todo: Vec<u64> = (0..total)
        .filter(|&i| rules.holds(i) && !done.contains_key(&i))
        .collect();
    let resumed = done.len() as u64;
    if resumed > 0 {
        let torn = if recovered.dropped_torn_line {
            " (a torn last journal line was dropped)"
        } else {
            ""
        };
        crate::note!("resuming: {resumed} of {expected} instances already done{torn}");
    }

    let label = shard.map_or(String::new(), |s| s.dir_name());
    let mut progress = Progress::labelled(expected, resumed, !args.no_progress, &label);
    let backend_name = backend.name();
    let ran = {
        let sink = Sink {
            sweep: rules.fingerprint(),
            journal: &mut journal,
            done: &mut done,
            progress: &mut progress,
            bit_exact: backend.guarantee() == Guarantee::BitExact,
            error: None,
        };
        let items: Vec<(u64, usize, u32)> = todo
            .iter()
            .map(|&index| {
                let (config, run) = config_and_run(&spec, index);
                (index, config as usize, run)
            })
            .collect();
        let sink = std::cell::RefCell::new(sink);
        let outcome = if items.is_empty() {
            Ok(())
        } else {
            super::run_instances(
                backend.as_mut(),
                &spec,
                &configs,
                &items,
                &mut |index, r| sink.borrow_mut().finished(index, &r),
                &mut |n| sink.borrow_mut().progress.steps(n),
            )
        };
        if let Some(e) = sink.into_inner().error {
            return Err(e);
        }
        outcome.map_err(|e| {
            CliError::Io(format!(
                "{e}; the finished instances are kept in the journal: run the same command again to resume"
            ))
        })?;
        todo.len() as u64
    };
    progress.finish();
    journal.sync()?;
    if done.len() as u64 != expected {
        return Err(CliError::Io(format!(
            "backend {backend_name} returned with {} of {expected} instances done; run again to resume",
            done.len()
        )));
    }

    let gap = if backend.guarantee() == Guarantee::Measured && spec.precision == Precision::F32 {
        crate::note!(
            "note: {backend_name} cannot promise results equal to the CPU backend's bit for bit ({}); measuring the gap on a sample",
            backend
                .why_measured()
                .unwrap_or_else(|| "no reason given".into())
        );
        let gap = super::gap::measure(&spec, &configs, &done, &todo)?;
        crate::note!("note: {gap}");
        Some(gap)
    } else {
        None
    };
    let records: Vec<InstanceRecord> = done.into_values().collect();
    let summary = results::write_final(
        dir.output(),
        &Finished {
            spec: &spec,
            spec_text: &source.text,
            configs: &configs,
            records: &records,
            shard,
        },
    )?;
    let timing = serde_json::json!({
        "acrl_commit": crate::build_info::THIS_BUILD,
        "made_by": made_by(&dir_path.join(TIMING_JSON), ran),
        "backend": backend_name,
        "wall_seconds": progress.elapsed(),
        "instances_run": ran,
        "instances_resumed": resumed,
        "instance_steps_run": progress.total_steps(),
        "instance_steps_per_second": progress.rate(),
        "measured_gap_vs_cpu": gap,
    });
    dir.output()
        .stage(TIMING_JSON, format!("{timing:#}\n").as_bytes())?;
    dir.output().commit(TIMING_JSON)?;
    // The summary is a note too: the Python package's quiet=True silences it.
    if !crate::notes::silenced() {
        print!(
            "{}",
            report(
                &spec,
                &configs,
                &records,
                &summary,
                &backend_name,
                ran,
                &progress,
                &dir_path
            )
        );
    }
    Ok(())
}

/// The commits that made the directory's instances: those the last
/// `timing.json` at `path` records (of the invocations that finished before;
/// one that was killed records nothing, so its instances stay unrecorded),
/// and this binary's for the `ran` it ran now. Each `{"acrl_commit": TOKEN,
/// "instances": N}` ([`crate::build_info`]).
fn made_by(path: &Path, ran: u64) -> Vec<serde_json::Value> {
    let mut by: BTreeMap<String, u64> = BTreeMap::new();
    if let Ok(text) = crate::regular_file::read_to_string(path) {
        let before: Option<Vec<(String, u64)>> = serde_json::from_str::<serde_json::Value>(&text)
            .ok()
            .and_then(|v| {
                v.get("made_by")?
                    .as_array()?
                    .iter()
                    .map(|e| {
                        Some((
                            e["acrl_commit"].as_str()?.to_owned(),
                            e["instances"].as_u64()?,
                        ))
                    })
                    .collect()
            });
        match before {
            Some(list) => {
                for (commit, n) in list {
                    *by.entry(commit).or_default() += n;
                }
            }
            None => crate::note!(
                "note: `{}` records no commits of earlier runs (written by an older acrl, or \
                 damaged): their instances are left unrecorded",
                path.display()
            ),
        }
    }
    if ran > 0 {
        *by.entry(crate::build_info::THIS_BUILD.to_owned())
            .or_default() += ran;
    }
    by.into_iter()
        .map(|(c, n)| serde_json::json!({ "acrl_commit": c, "instances": n }))
        .collect()
}

/// Where finished instances go: the journal first, then memory.
struct Sink<'a> {
    sweep: &'a str,
    journal: &'a mut Journal,
    done: &'a mut BTreeMap<u64, InstanceRecord>,
    progress: &'a mut Progress,
    bit_exact: bool,
    error: Option<CliError>,
}

impl Sink<'_> {
    fn finished(&mut self, index: u64, result: &crate::experiment::RunResult) {
        if self.error.is_some() {
            return;
        }
        let record = InstanceRecord::new(self.sweep, index, self.bit_exact, result);
        match self.journal.append(&record) {
            Ok(()) => {
                self.done.insert(index, record);
                self.progress.instance_done();
            }
            Err(e) => self.error = Some(e),
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn report(
    spec: &SweepSpec,
    configs: &[SweepConfig],
    records: &[InstanceRecord],
    summary: &Summary,
    backend: &str,
    ran: u64,
    progress: &Progress,
    dir: &Path,
) -> String {
    let mut s = String::new();
    let shard = summary
        .shard
        .map_or(String::new(), |k| format!(", shard {k}"));
    let _ = writeln!(
        s,
        "acrl sweep: {} ({}), {} configs × {} runs = {} instances{shard}",
        spec.task.name(),
        spec.precision.name(),
        configs.len(),
        spec.runs,
        summary.instances_in_sweep
    );
    let _ = writeln!(
        s,
        "ran {ran} instances on {backend} in {:.1} s ({:.0} instance-steps/s); {} diverged",
        progress.elapsed(),
        progress.rate(),
        summary.diverged
    );
    let _ = write!(
        s,
        "{}",
        super::best::best_per_algorithm(spec, configs, records)
    );
    let _ = writeln!(s, "wrote {} in {}", summary.files.join(", "), dir.display());
    s
}
