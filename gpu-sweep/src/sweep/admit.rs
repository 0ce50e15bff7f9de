//! Which journal records a results directory may use: each one checked
//! against the sweep it claims to belong to, before it stands for a result.
//!
//! A record is admitted when
//! - it carries this sweep's spec fingerprint (a line of another sweep's
//!   journal, or a journal under a `spec.toml` edited in a value, carries
//!   another; a journal of the fingerprint's old form, of the file's bytes,
//!   is refused with the command that carries it over, `acrl migrate`);
//! - its instance is in the sweep and in this directory's shard;
//! - its divergence cause is one the reference knows;
//! - its shape fits the spec: the steps the length allows (all of them
//!   unless it diverged, and then at the divergence step), one reward bin per
//!   `bin_steps` steps, and episodes that fit the task's episode limit and
//!   add up to the steps;
//! - it is the only record of its instance, or equal to the others.
//!
//! The checksum of each line ([`super::journal`]) catches damage; these
//! checks catch mix-ups. Neither can catch a line forged with a recomputed
//! checksum: the journal is a record of work done, not a proof of it.

use std::collections::BTreeMap;
use std::path::Path;

use super::fingerprint::needs_migration;
use super::fingerprint::{legacy_fingerprint, spec_fingerprint};
use super::location::quoted;
use super::record::InstanceRecord;
use super::shard::Shard;
use super::spec::SweepSpec;
use crate::cli_error::CliError;
use crate::experiment::{Length, Recording};

/// The rules a directory's records must follow.
#[derive(Debug)]
pub struct Rules<'a> {
    spec: &'a SweepSpec,
    fingerprint: String,
    legacy: String,
    total: u64,
    shard: Option<Shard>,
}

impl<'a> Rules<'a> {
    /// The rules of the directory of `shard` (`None`: the whole sweep) of
    /// the sweep `spec`, whose instances number `total`. `run_text` is the
    /// text of the directory's `spec.toml` (the spec as the sweep started;
    /// the given spec's for a new directory), by whose old-form fingerprint
    /// ([`legacy_fingerprint`]) a journal written before the canonical form
    /// is recognised and sent to `acrl migrate`.
    pub fn new(spec: &'a SweepSpec, run_text: &str, total: u64, shard: Option<Shard>) -> Self {
        Self {
            spec,
            fingerprint: spec_fingerprint(spec),
            legacy: legacy_fingerprint(run_text),
            total,
            shard,
        }
    }

    /// The fingerprint records of this sweep carry.
    pub fn fingerprint(&self) -> &str {
        &self.fingerprint
    }

    /// Whether instance `index` belongs in this directory.
    pub fn holds(&self, index: u64) -> bool {
        index < self.total && self.shard.is_none_or(|s| s.contains(index))
    }

    /// Why `record` cannot stand for a result of this directory, if it cannot.
    pub fn check(&self, record: &InstanceRecord) -> Result<(), String> {
        if record.sweep != self.fingerprint {
            return Err(format!(
                "belongs to another sweep (spec fingerprint {}, but this spec's is {}): \
                 a value of spec.toml was changed after the sweep ran, or the line was copied \
                 from another sweep's journal",
                quoted(&record.sweep, '`'),
                self.fingerprint
            ));
        }
        let i = record.index;
        if !self.holds(i) {
            let whose = match self.shard {
                Some(s) if i < self.total => format!("shard {s}"),
                _ => format!("this sweep ({} instances)", self.total),
            };
            return Err(format!("holds instance {i}, which is not in {whose}"));
        }
        if record.result().is_none() {
            let cause = record.diverged.as_ref().map_or("", |d| d.1.as_str());
            return Err(format!(
                "instance {i}: unknown divergence cause {}",
                quoted(cause, '`')
            ));
        }
        self.shape(record)
            .map_err(|why| format!("instance {i}: {why}, which this spec cannot produce"))
    }

    /// The record's steps, bins and episodes against the spec's length.
    fn shape(&self, r: &InstanceRecord) -> Result<(), String> {
        let diverged_at = r.diverged.as_ref().map(|d| d.0);
        if let Some(d) = diverged_at
            && d != r.steps
        {
            return Err(format!("diverged at step {d} after {} steps", r.steps));
        }
        let episodes = r.episodes.len() as u64;
        match (self.spec.length, diverged_at) {
            (Length::Steps(n), None) if r.steps != n => {
                return Err(format!("{} steps in a run of {n}", r.steps));
            }
            (Length::Steps(n), Some(_)) if r.steps >= n => {
                return Err(format!("diverged at step {} of a run of {n}", r.steps));
            }
            (Length::Episodes(n), None) if episodes != n => {
                return Err(format!("{episodes} episodes in a run of {n}"));
            }
            (Length::Episodes(n), Some(_)) if episodes >= n => {
                return Err(format!(
                    "diverged after {episodes} episodes of a run of {n}"
                ));
            }
            _ => {}
        }
        let bin = self
            .spec
            .bin_steps
            .unwrap_or(Recording::default().bin_steps);
        if r.bins.len() as u64 != r.steps / bin {
            return Err(format!(
                "{} reward bins for {} steps in bins of {bin}",
                r.bins.len(),
                r.steps
            ));
        }
        let Some(longest) = self.spec.task.longest_episode() else {
            return match episodes {
                0 => Ok(()),
                n => Err(format!("{n} episodes of a continuing task")),
            };
        };
        let mut in_episodes = 0u64;
        for (k, &(_, steps, terminal)) in r.episodes.iter().enumerate() {
            if steps == 0 || steps > longest || (!terminal && steps != longest) {
                return Err(format!(
                    "episode {} of {steps} steps (terminal: {terminal}; the limit is {longest})",
                    k + 1
                ));
            }
            in_episodes = in_episodes.saturating_add(steps);
        }
        let unfinished = r.steps.checked_sub(in_episodes);
        let fits = match (self.spec.length, diverged_at) {
            (Length::Episodes(_), None) => unfinished == Some(0),
            _ => unfinished.is_some_and(|u| u < longest),
        };
        if !fits {
            return Err(format!(
                "episodes of {in_episodes} steps in all, in a run of {} steps",
                r.steps
            ));
        }
        Ok(())
    }

    /// Admits `records` (line number, record) read from the journal at
    /// `journal`: each checked, one per instance (equal repeats allowed).
    pub fn admit(
        &self,
        journal: &Path,
        records: Vec<(usize, InstanceRecord)>,
    ) -> Result<BTreeMap<u64, InstanceRecord>, CliError> {
        let bad = |line: usize, why: String| {
            CliError::Io(format!(
                "`{}`: line {line} {why}; the results of this directory cannot be trusted: \
                 use another --out, or remove the directory to start the sweep again",
                journal.display()
            ))
        };
        if let Some((line, _)) = records
            .iter()
            .find(|(_, r)| r.sweep == self.legacy && r.sweep != self.fingerprint)
        {
            let dir = journal.parent().unwrap_or(journal);
            let at = format!("{}:{line}", journal.display());
            return Err(needs_migration(dir, &at, &self.legacy, &self.fingerprint));
        }
        let mut done: BTreeMap<u64, (usize, InstanceRecord)> = BTreeMap::new();
        for (line, record) in records {
            self.check(&record).map_err(|why| bad(line, why))?;
            match done.get(&record.index) {
                Some((first, old)) if *old != record => {
                    return Err(bad(
                        line,
                        format!(
                            "holds a result for instance {} that differs from line {first}'s",
                            record.index
                        ),
                    ));
                }
                Some(_) => {}
                None => {
                    done.insert(record.index, (line, record));
                }
            }
        }
        Ok(done.into_iter().map(|(i, (_, r))| (i, r)).collect())
    }
}
