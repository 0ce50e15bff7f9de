//! Tolerances and the per-field statistics a report is made of.
//!
//! ## The tolerance rule
//! A number passes when
//! ```text
//! |ours − theirs| ≤ rtol · max(|theirs|, S)          (default)
//! |ours − theirs| ≤ rtol · |theirs| + atol           (with --atol)
//! ```
//! rtol is 1e-9 for f64 producers and 1e-4 for f32 ones (the spec's
//! defaults; `--rtol` overrides). S, the field's *scale*, is the sum of the
//! magnitudes of the terms our reference added to form the value, so a value
//! that is small only because its terms cancel (δ near 0, μ crossing 0) is
//! judged against the size of the computation, not against its own size:
//!
//! | field | S |
//! |---|---|
//! | `v` | Σ_{i∈x} \|v_i\| |
//! | `mu` | Σ_{i∈x} \|u_μ,i\| + \|μ0\| |
//! | `sigma` | σ · (1 + Σ_{i∈x} \|u_σ,i\|) |
//! | `delta` | \|r\| + \|r̄\| + γ·Σ_{i∈x′} \|v_i\| + Σ_{i∈x} \|v_i\| |
//! | `r_bar` | \|r̄ before\| + α_r·\|δ\| |
//! | `sum_*` | Σ_i \|w_i\| over the vector (≤ n·max\|w_i\|) |
//! | env `r`, `obs_next` | 1 + Σ \|obs\| + Σ \|obs_next\| |
//!
//! A rounding-level difference (another summation order, another `sin`)
//! is a few ε·S; any departure from the equations is many orders of
//! magnitude above rtol·S. Feature indices and booleans are compared exactly.

use std::collections::VecDeque;

use serde::Serialize;

/// How many steps either side of the first failure a report shows.
pub const NEIGHBOURS: usize = 2;

/// The tolerance of one file's numbers.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Tolerance {
    /// Relative tolerance.
    pub rtol: f64,
    /// A fixed absolute tolerance replacing the scale rule (`--atol`).
    pub atol: Option<f64>,
}

impl Tolerance {
    /// The allowance for a value `theirs` of scale `scale`.
    pub fn allowance(&self, theirs: f64, scale: f64) -> f64 {
        match self.atol {
            Some(atol) => self.rtol * theirs.abs() + atol,
            None => self.rtol * theirs.abs().max(scale.abs()),
        }
    }

    /// The rule in words, for reports.
    pub fn describe(&self) -> String {
        match self.atol {
            Some(atol) => format!("|ours − theirs| ≤ {:e}·|theirs| + {atol:e}", self.rtol),
            None => format!(
                "|ours − theirs| ≤ {:e}·max(|theirs|, S), S = the magnitudes summed to form the value",
                self.rtol
            ),
        }
    }
}

/// One compared value: a number, a boolean, or a list of feature indices.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Val {
    /// A number.
    Num(f64),
    /// A boolean.
    Bool(bool),
    /// Feature indices.
    Indices(Vec<u32>),
    /// Not recorded at this step.
    Missing,
}

impl std::fmt::Display for Val {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Num(x) => write!(f, "{x:e}"),
            Self::Bool(b) => write!(f, "{b}"),
            Self::Indices(v) => {
                f.write_str("[")?;
                for (k, i) in v.iter().enumerate() {
                    if k > 0 {
                        f.write_str(",")?;
                    }
                    write!(f, "{i}")?;
                }
                f.write_str("]")
            }
            Self::Missing => f.write_str("—"),
        }
    }
}

/// One step's comparison of one field.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Row {
    /// The step's label: its `t` (agent), or its position among the steps.
    pub t: u64,
    /// The 1-based line of the file.
    pub line: usize,
    /// The reference's value.
    pub ours: Val,
    /// The trace's value.
    pub theirs: Val,
    /// |ours − theirs| for numbers (0 or 1 for exact comparisons).
    pub abs_err: f64,
    /// The allowance |ours − theirs| was held to (0 for exact comparisons).
    pub allowance: f64,
    /// The envelope's width at this step, k × the spread of the
    /// randomised-rounding replays (`None` under a fixed tolerance).
    pub envelope: Option<f64>,
    /// Whether it passed.
    pub ok: bool,
}

/// The first step outside the tolerance, with its neighbours.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Failure {
    /// Its label.
    pub t: u64,
    /// Its line.
    pub line: usize,
    /// Up to [`NEIGHBOURS`] steps before, the failing step, and up to
    /// [`NEIGHBOURS`] after, in order.
    pub rows: Vec<Row>,
}

/// Everything a report says about one field.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FieldStats {
    /// The field's name in the trace (`delta`, `obs_next[1]`, `x`).
    pub name: String,
    /// Steps at which it was compared.
    pub compared: u64,
    /// The largest |ours − theirs|.
    pub max_abs: f64,
    /// The largest |ours − theirs| / |theirs| (∞ where theirs is 0 and ours is not).
    pub max_rel: f64,
    /// The largest error / allowance (≤ 1 everywhere means the field holds).
    pub max_err_over_tol: f64,
    /// Steps outside the tolerance.
    pub failures: u64,
    /// The first of them.
    pub first_failure: Option<Failure>,
    #[serde(skip)]
    window: VecDeque<Row>,
    #[serde(skip)]
    after_needed: usize,
}

impl FieldStats {
    /// A field not yet compared.
    pub fn new(name: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            compared: 0,
            max_abs: 0.0,
            max_rel: 0.0,
            max_err_over_tol: 0.0,
            failures: 0,
            first_failure: None,
            window: VecDeque::with_capacity(NEIGHBOURS),
            after_needed: 0,
        }
    }

    /// Whether every comparison passed.
    pub fn holds(&self) -> bool {
        self.failures == 0
    }

    /// Compares two numbers: `theirs` passes when |ours − theirs| ≤
    /// `allowance`; `envelope` is the envelope's part of it, for reports.
    pub fn number(
        &mut self,
        t: u64,
        line: usize,
        ours: f64,
        theirs: f64,
        allowance: f64,
        envelope: Option<f64>,
    ) {
        let abs = (ours - theirs).abs();
        let abs = if abs.is_nan() { f64::INFINITY } else { abs };
        let rel = if abs == 0.0 {
            0.0
        } else if theirs == 0.0 {
            f64::INFINITY
        } else {
            abs / theirs.abs()
        };
        let ok = abs <= allowance;
        let ratio = if abs == 0.0 {
            0.0
        } else if allowance > 0.0 {
            abs / allowance
        } else {
            f64::INFINITY
        };
        self.max_abs = self.max_abs.max(abs);
        self.max_rel = self.max_rel.max(rel);
        self.max_err_over_tol = self.max_err_over_tol.max(ratio);
        self.push(Row {
            t,
            line,
            ours: Val::Num(ours),
            theirs: Val::Num(theirs),
            abs_err: abs,
            allowance,
            envelope,
            ok,
        });
    }

    /// Compares two values that must be equal.
    pub fn exact(&mut self, t: u64, line: usize, ours: Val, theirs: Val) {
        let ok = ours == theirs;
        let err = if ok { 0.0 } else { 1.0 };
        self.max_abs = self.max_abs.max(err);
        self.max_rel = self.max_rel.max(err);
        self.max_err_over_tol = self
            .max_err_over_tol
            .max(if ok { 0.0 } else { f64::INFINITY });
        self.push(Row {
            t,
            line,
            ours,
            theirs,
            abs_err: err,
            allowance: 0.0,
            envelope: None,
            ok,
        });
    }

    fn push(&mut self, row: Row) {
        self.compared += 1;
        if let Some(f) = &mut self.first_failure {
            if self.after_needed > 0 {
                f.rows.push(row.clone());
                self.after_needed -= 1;
            }
        } else if !row.ok {
            let mut rows: Vec<Row> = self.window.drain(..).collect();
            rows.push(row.clone());
            self.first_failure = Some(Failure {
                t: row.t,
                line: row.line,
                rows,
            });
            self.after_needed = NEIGHBOURS;
        }
        if !row.ok {
            self.failures += 1;
        }
        if self.first_failure.is_none() {
            if self.window.len() == NEIGHBOURS {
                self.window.pop_front();
            }
            self.window.push_back(row);
        }
    }
}

/// The statistics of a fixed list of fields, in report order.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct FieldSet {
    /// The fields.
    pub fields: Vec<FieldStats>,
}

impl FieldSet {
    /// Fields with these names, in this order.
    pub fn new<S: Into<String>>(names: impl IntoIterator<Item = S>) -> Self {
        Self {
            fields: names.into_iter().map(FieldStats::new).collect(),
        }
    }

    /// The field at position `k`.
    pub fn at(&mut self, k: usize) -> &mut FieldStats {
        &mut self.fields[k]
    }

    /// Whether every field holds.
    pub fn holds(&self) -> bool {
        self.fields.iter().all(FieldStats::holds)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TOL: Tolerance = Tolerance {
        rtol: 1e-9,
        atol: None,
    };

    #[test]
    fn the_first_failure_keeps_two_neighbours_each_side() {
        let mut f = FieldStats::new("delta");
        for t in 0..10u64 {
            let theirs = t as f64;
            let ours = if t == 5 || t == 7 {
                theirs + 1.0
            } else {
                theirs
            };
            f.number(
                t,
                t as usize + 2,
                ours,
                theirs,
                TOL.allowance(theirs, 1.0),
                None,
            );
        }
        let fail = f.first_failure.as_ref().unwrap();
        assert_eq!(fail.t, 5);
        assert_eq!(
            fail.rows.iter().map(|r| r.t).collect::<Vec<_>>(),
            [3, 4, 5, 6, 7]
        );
        assert_eq!(f.failures, 2);
        assert_eq!(f.max_abs, 1.0);
    }

    #[test]
    fn the_scale_admits_cancellation_but_not_departures() {
        // δ = 1e-12 formed from terms of size 10: an error of 1e-15 is rounding.
        assert!(1e-15 <= TOL.allowance(1e-12, 10.0));
        assert!(1e-6 > TOL.allowance(1.0, 10.0));
        let fixed = Tolerance {
            rtol: 0.0,
            atol: Some(1e-3),
        };
        assert_eq!(fixed.allowance(5.0, 1e9), 1e-3);
    }

    #[test]
    fn exact_fields_fail_on_any_difference() {
        let mut f = FieldStats::new("x");
        f.exact(0, 2, Val::Indices(vec![1, 2]), Val::Indices(vec![1, 2]));
        f.exact(1, 3, Val::Indices(vec![1, 2]), Val::Indices(vec![1, 3]));
        assert_eq!(f.first_failure.unwrap().t, 1);
    }
}
