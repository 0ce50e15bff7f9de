//! The names each line of a trace may carry: the fields the checker reads,
//! the documented extensions it does not need (`docs/crosscheck.md`,
//! "Extensions"), and the producer's own namespace, any key beginning with
//! `_`, which is ignored. Any other key is refused:
//!
//! ```text
//! FILE:LINE: field `rbar`: unknown field; accepted: t, episode_start, …, r_bar, …
//! ```
//!
//! A field the checker does not know is a field it never compares, so a
//! typo (`rbar` for `r_bar`) would otherwise be a check that silently did
//! not happen. The reader applies [`step`]'s list to every step line
//! ([`crate::reader::LineReader::accept_only`]), [`crate::header::parse`]
//! [`header`]'s to line 1 and the nested lists ([`POLICY`], [`INITIAL`],
//! [`SPARSE`]) to the objects inside; `TraceWriter.step` (Python) applies
//! them before it writes a line. `docs/acrl-trace.schema.json` says the same
//! with `additionalProperties: false` and `patternProperties: {"^_": {}}`.

use crate::header::{Body, EnvName};
use crate::reader::{Fields, TraceError, describe};

/// The JSON type of an extension: the checker does not read extensions,
/// but a value of the wrong type is refused all the same (as the schema
/// refuses it), so that a file is valid or not whoever reads it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Type {
    /// `true` or `false`.
    Bool,
    /// A non-negative integer.
    Count,
    /// A string.
    Text,
    /// An object (its keys are not checked: `env_params` is documentation).
    Object,
    /// An array of numbers.
    Numbers,
}

/// The vocabulary of one kind of line.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Names {
    /// Fields the checker reads, in the spec's order (their types are
    /// checked where they are read).
    pub read: &'static [&'static str],
    /// Documented extensions the checker does not read, with their types.
    pub extensions: &'static [(&'static str, Type)],
}

impl Names {
    /// Every accepted name, read fields first, in order.
    pub fn accepted(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.read
            .iter()
            .copied()
            .chain(self.extensions.iter().map(|&(n, _)| n))
    }

    /// Whether `key` may appear (a `_` key always may).
    pub fn accepts(&self, key: &str) -> bool {
        key.starts_with('_') || self.accepted().any(|n| n == key)
    }

    /// Refuses the first key of `f`'s line that is not accepted, and an
    /// extension of the wrong type.
    pub fn check(&self, f: &Fields<'_>) -> Result<(), TraceError> {
        for key in f.keys() {
            if key.starts_with('_') || self.read.contains(&key) {
                continue;
            }
            match self.extensions.iter().find(|&&(n, _)| n == key) {
                Some(&(_, ty)) => check_type(f, key, ty)?,
                None => return Err(f.err(&shown(key), self.unknown(key))),
            }
        }
        Ok(())
    }

    /// The reason for an unknown `key`: the accepted names, and the nearest
    /// one when `key` looks like a misspelling of it.
    pub fn unknown(&self, key: &str) -> String {
        let list: Vec<&str> = self.accepted().collect();
        let mut reason = format!(
            "unknown field; accepted: {} (and any name beginning with `_`, a producer's own, \
             which is ignored)",
            list.join(", ")
        );
        if let Some(near) = nearest(key, &list) {
            reason.push_str(&format!("; did you mean `{near}`?"));
        }
        reason
    }
}

/// A key as a message shows it: cut to 40 characters (`abc…`), so that a
/// huge key does not make a huge message.
fn shown(key: &str) -> String {
    let mut short: String = key.chars().take(40).collect();
    if short.len() < key.len() {
        short.push('…');
    }
    short
}

fn check_type(f: &Fields<'_>, key: &str, ty: Type) -> Result<(), TraceError> {
    match ty {
        Type::Bool => f.bool_or(key, false).map(drop),
        Type::Count => f.u64_opt(key).map(drop),
        Type::Text => f.str_opt(key).map(drop),
        Type::Object => f.object_opt(key).map(drop),
        Type::Numbers => {
            let items = f.array(key)?;
            match items
                .iter()
                .enumerate()
                .find(|(_, v)| !v.as_f64().is_some_and(f64::is_finite))
            {
                Some((i, bad)) => Err(f.err(
                    key,
                    format!("entry {i}: expected a number, got {}", describe(bad)),
                )),
                None => Ok(()),
            }
        }
    }
    // Said to be an extension, so that the message does not read as if the
    // checker needed the field.
    .map_err(|e| TraceError {
        reason: format!("{} (an extension; omit it or fix its type)", e.reason),
        ..e
    })
}

/// The accepted name nearest to `key`, if `key` is plausibly a misspelling
/// of it: the same letters ignoring case, `_` and `-`, or at most two edits
/// away (and fewer than half of `key`'s characters).
fn nearest<'a>(key: &str, names: &[&'a str]) -> Option<&'a str> {
    let fold = |s: &str| -> String {
        s.chars()
            .filter(|c| !matches!(c, '_' | '-'))
            .flat_map(char::to_lowercase)
            .collect()
    };
    if key.len() > 64 {
        return None;
    }
    let k = fold(key);
    if let Some(n) = names.iter().find(|n| fold(n) == k) {
        return Some(n);
    }
    let limit = 2.min(key.chars().count().saturating_sub(1) / 2);
    names
        .iter()
        .map(|n| (edits(key, n), *n))
        .filter(|&(d, _)| d <= limit)
        .min_by_key(|&(d, _)| d)
        .map(|(_, n)| n)
}

/// The Levenshtein distance between `a` and `b`, in characters.
fn edits(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let above = row[j + 1];
            row[j + 1] = (diagonal + usize::from(ca != cb))
                .min(above + 1)
                .min(row[j] + 1);
            diagonal = above;
        }
    }
    row[b.len()]
}

/// A header's fields: those every kind has, then the kind's.
macro_rules! header_names {
    ($($name:literal),* $(,)?) => {
        &["format", "version", "kind", "producer", "precision", $($name),*]
    };
}

/// An agent trace's header: what the checker reads, and the extensions of
/// the golden vectors (`task`, `env_params`, `seed`, `run`) and of RLPark's
/// traces (`env`, `reset_period`, `max_episode_steps`, `steps`, `rlpark`).
pub const AGENT_HEADER: Names = Names {
    read: header_names!(
        "algorithm",
        "sigma_scaling",
        "setting",
        "gamma",
        "lambda",
        "alpha_v",
        "alpha_u",
        "alpha_r",
        "alpha_w",
        "n_features",
        "policy",
        "trace_threshold",
        "initial",
    ),
    extensions: &[
        ("task", Type::Text),
        ("env_params", Type::Object),
        ("seed", Type::Count),
        ("run", Type::Count),
        ("env", Type::Text),
        ("reset_period", Type::Count),
        ("max_episode_steps", Type::Count),
        ("steps", Type::Count),
        ("rlpark", Type::Text),
    ],
};

/// An env trace's header (`params` has its own list per environment, in
/// [`crate::header`]).
pub const ENV_HEADER: Names = Names {
    read: header_names!("env", "params"),
    extensions: &[("rlpark_class", Type::Text), ("action_source", Type::Text)],
};

/// A tiles trace's header.
pub const TILES_HEADER: Names = Names {
    read: header_names!(
        "tilings",
        "resolution",
        "ranges",
        "bias",
        "layout",
        "n_features"
    ),
    extensions: &[("rlpark_class", Type::Text)],
};

/// An agent header's `policy` object.
pub const POLICY: Names = Names {
    read: &["mean_offset", "sigma_scale", "sigma_epsilon", "sigma_min"],
    extensions: &[],
};

/// An agent header's `initial` object.
pub const INITIAL: Names = Names {
    read: &["r_bar"],
    extensions: &[],
};

/// Sparse features, `{"idx": […], "val": […]}`.
pub const SPARSE: Names = Names {
    read: &["idx", "val"],
    extensions: &[],
};

/// An agent step: the inputs, the reported values (`sum_w_mu` and
/// `sum_w_sigma` an extension the checker compares), and the golden
/// vectors' `reset` and RLPark's `obs`, `obs_next` for readers.
pub const AGENT_STEP: Names = Names {
    read: &[
        "t",
        "episode_start",
        "x",
        "a",
        "r",
        "x_next",
        "truncated",
        "v",
        "mu",
        "sigma",
        "delta",
        "r_bar",
        "sum_v",
        "sum_u_mu",
        "sum_u_sigma",
        "sum_w",
        "sum_w_mu",
        "sum_w_sigma",
    ],
    extensions: &[
        ("reset", Type::Bool),
        ("obs", Type::Numbers),
        ("obs_next", Type::Numbers),
    ],
};

/// What every env step may label itself with: its step number and the
/// golden vectors' segment.
const ENV_LABELS: &[(&str, Type)] = &[("t", Type::Count), ("segment", Type::Count)];

/// A pendulum env step (`reset`: RLPark's re-initialisation).
pub const PENDULUM_STEP: Names = Names {
    read: &[
        "obs",
        "a",
        "r",
        "obs_next",
        "terminal",
        "truncated",
        "reset",
    ],
    extensions: ENV_LABELS,
};

/// A mountain-car env step (`truncated`: a time limit recorded as terminal).
pub const MOUNTAIN_CAR_STEP: Names = Names {
    read: &["obs", "a", "r", "obs_next", "terminal", "truncated"],
    extensions: ENV_LABELS,
};

/// A robot env step: the observation and the hidden state before and after,
/// the command, the current sensor's noise draw, and the contact mode.
pub const ROBOT_STEP: Names = Names {
    read: &[
        "obs",
        "state",
        "a",
        "noise",
        "r",
        "obs_next",
        "state_next",
        "terminal",
        "truncated",
        "contact",
    ],
    extensions: ENV_LABELS,
};

/// A tiles step (`case`: the golden vectors' label of the point).
pub const TILES_STEP: Names = Names {
    read: &["obs", "x"],
    extensions: &[("case", Type::Text)],
};

/// The header vocabulary of `kind` (`None`: not a kind).
pub fn header(kind: &str) -> Option<&'static Names> {
    match kind {
        "agent" => Some(&AGENT_HEADER),
        "env" => Some(&ENV_HEADER),
        "tiles" => Some(&TILES_HEADER),
        _ => None,
    }
}

/// The vocabulary of the step lines of a trace with header `body`.
pub fn step(body: &Body) -> &'static Names {
    match body {
        Body::Agent(_) => &AGENT_STEP,
        Body::Tiles(_) => &TILES_STEP,
        Body::Env(e) => match e.env {
            EnvName::Pendulum => &PENDULUM_STEP,
            EnvName::MountainCar => &MOUNTAIN_CAR_STEP,
            EnvName::Robot => &ROBOT_STEP,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::Value;

    fn check(names: &Names, line: &str) -> Result<(), String> {
        let v: Value = serde_json::from_str(line).unwrap();
        names
            .check(&Fields::new(v.as_object().unwrap(), "t.jsonl", 3))
            .map_err(|e| e.to_string())
    }

    #[test]
    fn an_unknown_field_is_refused_with_the_accepted_names_and_the_nearest() {
        let e = check(&AGENT_STEP, r#"{"t":0,"rbar":0.5}"#).unwrap_err();
        assert!(
            e.starts_with(
                "t.jsonl:3: field `rbar`: unknown field; accepted: t, episode_start, x, a, r, \
                 x_next, truncated, v, mu, sigma, delta, r_bar,"
            ),
            "{e}"
        );
        assert!(e.ends_with("; did you mean `r_bar`?"), "{e}");
        let e = check(&AGENT_STEP, r#"{"Sum-V":1}"#).unwrap_err();
        assert!(e.ends_with("did you mean `sum_v`?"), "{e}");
        let e = check(&AGENT_STEP, r#"{"git_sha":"abc"}"#).unwrap_err();
        assert!(!e.contains("did you mean"), "{e}");
        let huge = format!(r#"{{"{}":1}}"#, "k".repeat(100_000));
        let e = check(&AGENT_STEP, &huge).unwrap_err();
        assert!(e.starts_with(&format!(
            "t.jsonl:3: field `{}…`: unknown field",
            "k".repeat(40)
        )));
        assert!(e.len() < 600, "{} chars", e.len());
    }

    #[test]
    fn a_producers_own_fields_begin_with_an_underscore() {
        assert_eq!(
            check(&AGENT_STEP, r#"{"_rbar":1,"_":{"any":null}}"#),
            Ok(())
        );
        assert_eq!(check(&POLICY, r#"{"_note":"x","sigma_min":1}"#), Ok(()));
    }

    #[test]
    fn extensions_are_accepted_with_their_types_only() {
        assert_eq!(
            check(&PENDULUM_STEP, r#"{"t":3,"segment":1.0,"reset":true}"#),
            Ok(())
        );
        let e = check(&TILES_STEP, r#"{"case":7}"#).unwrap_err();
        assert_eq!(
            e,
            "t.jsonl:3: field `case`: expected a string, got 7 (an extension; omit it or fix its type)"
        );
        let e = check(&AGENT_STEP, r#"{"obs":[0.5,"x"]}"#).unwrap_err();
        assert!(e.contains("field `obs`: entry 1: expected a number"), "{e}");
        // The robot's fields belong to robot steps only.
        assert!(check(&PENDULUM_STEP, r#"{"state":[0,0,0]}"#).is_err());
        assert!(check(&MOUNTAIN_CAR_STEP, r#"{"reset":true}"#).is_err());
    }

    #[test]
    fn edits_counts_insertions_deletions_and_substitutions() {
        assert_eq!(edits("rbar", "r_bar"), 1);
        assert_eq!(edits("sigma", "sigma"), 0);
        assert_eq!(edits("", "abc"), 3);
        assert_eq!(edits("kitten", "sitting"), 3);
    }
}
