//! A sweep spec: parsing the TOML file and checking every value, with
//! messages that name the file, the line and the key:
//! `specs/x.toml:12: key `grid.alpha_v`: step-size factors must be finite and ≥ 0, got -1`.
//!
//! Nothing here writes anything; a [`SweepSpec`] is a sweep that can start.

use std::collections::{BTreeMap, HashSet};

use acrl_envs::robot::Contact;
use acrl_reference::{Algorithm, SigmaScaling};
use toml::Spanned;

use super::location::{key_at, line_of, number, quoted, shorten_quoted, written_key_at};
use super::spec_toml::{Numbers, OptionsToml, RobotToml, SpecToml};
use crate::cli_error::CliError;
use crate::experiment::{Length, RobotTask, Task};
use crate::robot::limits as robot_limits;
use crate::run_args::Precision;

/// The default steps per bin of the pendulum's curve (the paper's smoothing).
pub const DEFAULT_BIN_STEPS: u64 = 10_000;

/// How INAC's α_w is chosen.
#[derive(Clone, Debug, PartialEq)]
pub enum AlphaW {
    /// α_w = α_v, as the paper does (`alpha_w = "alpha_v"`, or omitted).
    TiedToAlphaV,
    /// Its own axis of factors.
    Factors(Vec<f64>),
}

/// One value of the trace-decay axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Decay {
    /// λ.
    pub lambda: f64,
    /// τ = 1/(1 − λ) (infinite for λ = 1).
    pub tau: f64,
}

/// The grid's axes. Step sizes are factors, divided by the number of active
/// features when applied.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    /// α_v factors.
    pub alpha_v: Vec<f64>,
    /// α_u factors.
    pub alpha_u: Vec<f64>,
    /// α_r factors (`[0]` for mountain car).
    pub alpha_r: Vec<f64>,
    /// α_w.
    pub alpha_w: AlphaW,
    /// λ / τ values, as listed.
    pub decay: Vec<Decay>,
}

/// `[options]`, defaults filled in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// γ (default 1).
    pub gamma: f64,
    /// σ² scaling for every algorithm; `None`: each algorithm's own.
    pub sigma_scaling: Option<SigmaScaling>,
    /// Trace threshold (default 0, the paper's dense equations).
    pub trace_threshold: f64,
    /// σ0 (default 1).
    pub sigma0: f64,
    /// ε added to σ (default 0).
    pub sigma_epsilon: f64,
    /// σ_min (default 0).
    pub sigma_min: f64,
    /// μ0 (default 0).
    pub mu0: f64,
}

/// A checked spec.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepSpec {
    /// The file's name, for messages (`specs/x.toml`).
    pub file: String,
    /// The task.
    pub task: Task,
    /// The algorithms, in the order listed.
    pub algorithms: Vec<Algorithm>,
    /// Runs per configuration (run numbers 0..runs).
    pub runs: u32,
    /// The seed.
    pub seed: u32,
    /// Arithmetic.
    pub precision: Precision,
    /// Length of every run.
    pub length: Length,
    /// Pendulum: steps per bin; mountain car: `None` (per-episode curve).
    pub bin_steps: Option<u64>,
    /// Whether `curves.csv` is written.
    pub write_curves: bool,
    /// The grid.
    pub grid: Grid,
    /// The agent's other constants.
    pub options: Options,
    /// The line of each key given, for messages about values checked later.
    pub lines: BTreeMap<String, usize>,
}

impl SweepSpec {
    /// A usage error about `key` (dotted, e.g. `grid.alpha_v`) at its line.
    pub fn error_at_key(&self, key: &str, reason: impl std::fmt::Display) -> CliError {
        let line = self.lines.get(key).copied().unwrap_or(1);
        located(&self.file, line, key, reason)
    }
}

/// `FILE:LINE: key `KEY`: REASON`, with the key and any quoted text in the
/// reason cut to a readable length (both may echo the user's text).
fn located(file: &str, line: usize, key: &str, reason: impl std::fmt::Display) -> CliError {
    let reason = shorten_quoted(&reason.to_string());
    CliError::Usage(format!("{file}:{line}: key {}: {reason}", quoted(key, '`')))
}

/// Parses and checks `text`, the contents of the file named `file`.
pub fn parse(file: &str, text: &str) -> Result<SweepSpec, CliError> {
    let raw: SpecToml = toml::from_str(text).map_err(|e| toml_error(file, text, &e))?;
    Checker {
        file,
        text,
        lines: BTreeMap::new(),
    }
    .check(raw)
}

/// Turns serde's message into ours: file, line, dotted key, lowercase reason.
fn toml_error(file: &str, text: &str, e: &toml::de::Error) -> CliError {
    let span = e.span().unwrap_or(0..0);
    let line = line_of(text, span.start);
    let message = e.message().trim();
    let quoted = |prefix: &str| -> Option<(String, String)> {
        let rest = message.strip_prefix(prefix)?;
        let (name, tail) = rest.split_once('`')?;
        Some((
            name.to_owned(),
            tail.trim_start_matches([',', ' ']).to_owned(),
        ))
    };
    let table = table_at(text, span.start);
    let join = |name: &str| match &table {
        Some(t) => format!("{t}.{name}"),
        None => name.to_owned(),
    };
    if let Some((name, tail)) = quoted("unknown field `") {
        let tail = if tail.is_empty() {
            String::new()
        } else {
            format!("; {tail}")
        };
        return located(file, line, &join(&name), format!("unknown key{tail}"));
    }
    if let Some((name, _)) = quoted("missing field `") {
        return located(file, line, &join(&name), "missing (required)");
    }
    // An error in a key itself (`runsé = 10`) is about the text before its
    // `=`, not about the last well-formed key above it.
    let key = match written_key_at(text, span.start) {
        Some(written) => join(&written),
        None => key_at(text, span.start).unwrap_or_else(|| "?".into()),
    };
    let mut reason = message.replace('\n', " ");
    if let Some(first) = reason.get(..1) {
        reason = format!("{}{}", first.to_lowercase(), &reason[1..]);
    }
    if span.is_empty() && e.span().is_none() {
        return CliError::Usage(format!("{file}: {}", shorten_quoted(&reason)));
    }
    located(file, line, &key, reason)
}

/// The `[table]` whose header is the nearest at or above byte `offset`.
fn table_at(text: &str, offset: usize) -> Option<String> {
    let offset = offset.min(text.len());
    let line_end = text[offset..].find('\n').map_or(text.len(), |i| offset + i);
    text[..line_end].lines().rev().find_map(|l| {
        let rest = l.trim_start().strip_prefix('[')?;
        Some(rest.split(']').next().unwrap_or("").trim().to_owned())
    })
}

struct Checker<'a> {
    file: &'a str,
    text: &'a str,
    lines: BTreeMap<String, usize>,
}

/// A key under which two non-NaN floats are equal exactly when they are
/// `==`: their bits, with −0 taken as +0 (the only pair of distinct bit
/// patterns that `==` holds equal; NaN never reaches here, every list is
/// checked finite first). The duplicate checks use it in a hash set, so a
/// long axis is checked in linear time (a list search made a 10⁶-value axis
/// take minutes).
fn equality_key(x: f64) -> u64 {
    debug_assert!(!x.is_nan());
    if x == 0.0 { 0 } else { x.to_bits() }
}

impl Checker<'_> {
    fn line<T>(&self, v: &Spanned<T>) -> usize {
        line_of(self.text, v.span().start)
    }

    fn at<T>(&mut self, key: &str, v: &Spanned<T>) -> usize {
        let line = self.line(v);
        self.lines.insert(key.to_owned(), line);
        line
    }

    fn err<T>(&self, key: &str, v: &Spanned<T>, reason: impl std::fmt::Display) -> CliError {
        located(self.file, self.line(v), key, reason)
    }

    fn check(mut self, raw: SpecToml) -> Result<SweepSpec, CliError> {
        self.at("task", &raw.task);
        let task = match raw.task.get_ref().as_str() {
            "robot" => Task::Robot(self.robot(raw.robot.as_ref())?),
            name => {
                let task = Task::from_name(name).ok_or_else(|| {
                    self.err(
                        "task",
                        &raw.task,
                        format!(
                            "unknown task `{name}`; expected `pendulum`, `mountain-car` or `robot`"
                        ),
                    )
                })?;
                if let Some(r) = &raw.robot {
                    return Err(self.err(
                        "robot",
                        r,
                        format!("applies to `task = \"robot\"` only, not `{name}`"),
                    ));
                }
                task
            }
        };
        let algorithms = self.algorithms(&raw.algorithms)?;
        self.at("runs", &raw.runs);
        let runs = *raw.runs.get_ref();
        if !(1..=i64::from(u32::MAX)).contains(&runs) {
            return Err(self.err(
                "runs",
                &raw.runs,
                format!("must be in 1..={}, got {runs}", u32::MAX),
            ));
        }
        self.at("seed", &raw.seed);
        let seed = *raw.seed.get_ref();
        if !(0..=i64::from(u32::MAX)).contains(&seed) {
            return Err(self.err(
                "seed",
                &raw.seed,
                format!("must be in 0..={}, got {seed}", u32::MAX),
            ));
        }
        let precision = match &raw.precision {
            None => Precision::F32,
            Some(p) => {
                self.at("precision", p);
                match p.get_ref().as_str() {
                    "f32" => Precision::F32,
                    "f64" => Precision::F64,
                    other => {
                        return Err(self.err(
                            "precision",
                            p,
                            format!("unknown precision `{other}`; expected `f32` or `f64`"),
                        ));
                    }
                }
            }
        };
        let length = self.length(task, &raw.length)?;
        let (bin_steps, write_curves) = self.record(task, length, &raw)?;
        let grid = self.grid(task, &raw.grid)?;
        let options = self.options(raw.options.as_ref())?;
        Ok(SweepSpec {
            file: self.file.to_owned(),
            task,
            algorithms,
            runs: runs as u32,
            seed: seed as u32,
            precision,
            length,
            bin_steps,
            write_curves,
            grid,
            options,
            lines: self.lines,
        })
    }

    /// `[robot]`: the control cycle, the first contact mode and the switch.
    fn robot(&mut self, raw: Option<&Spanned<RobotToml>>) -> Result<RobotTask, CliError> {
        let mut task = RobotTask {
            cycle_ms: 10,
            contact: Contact::Ground,
            ground_after: None,
        };
        let Some(raw) = raw else { return Ok(task) };
        let r = raw.get_ref();
        if let Some(c) = &r.cycle_ms {
            self.at("robot.cycle_ms", c);
            task.cycle_ms = robot_limits::cycle_ms((*c.get_ref()).into())
                .map_err(|reason| self.err("robot.cycle_ms", c, reason))?;
        }
        if let Some(c) = &r.contact {
            self.at("robot.contact", c);
            task.contact = match c.get_ref().as_str() {
                "ground" => Contact::Ground,
                "suspended" => Contact::Suspended,
                other => {
                    return Err(self.err(
                        "robot.contact",
                        c,
                        format!("unknown contact `{other}`; expected `ground` or `suspended`"),
                    ));
                }
            };
        }
        if let Some(g) = &r.ground_after {
            self.at("robot.ground_after", g);
            let n = *g.get_ref();
            if task.contact == Contact::Ground {
                return Err(self.err(
                    "robot.ground_after",
                    g,
                    "the robot starts on the ground; set `contact = \"suspended\"` to switch",
                ));
            }
            let n = robot_limits::ground_after(n.into()).map_err(|reason| {
                self.err(
                    "robot.ground_after",
                    g,
                    format!("{reason} (use `contact = \"ground\"` to start there)"),
                )
            })?;
            task.ground_after = Some(n);
        }
        Ok(task)
    }

    fn algorithms(
        &mut self,
        list: &Spanned<Vec<Spanned<String>>>,
    ) -> Result<Vec<Algorithm>, CliError> {
        self.at("algorithms", list);
        if list.get_ref().is_empty() {
            return Err(self.err("algorithms", list, "must not be empty"));
        }
        let mut out = Vec::new();
        for name in list.get_ref() {
            let a = Algorithm::from_name(name.get_ref()).ok_or_else(|| {
                self.err(
                    "algorithms",
                    name,
                    format!(
                        "unknown algorithm `{}`; expected one of {} (spelled exactly so)",
                        name.get_ref(),
                        Algorithm::NAMES.map(|n| format!("`{n}`")).join(", ")
                    ),
                )
            })?;
            if out.contains(&a) {
                return Err(self.err(
                    "algorithms",
                    name,
                    format!("`{}` is listed twice", a.name()),
                ));
            }
            out.push(a);
        }
        Ok(out)
    }

    fn length(
        &mut self,
        task: Task,
        raw: &Spanned<super::spec_toml::LengthToml>,
    ) -> Result<Length, CliError> {
        let max_steps = u64::from(u32::MAX);
        let l = raw.get_ref();
        match (&l.steps, &l.episodes) {
            (Some(_), Some(e)) => {
                Err(self.err("length.episodes", e, "cannot be used with `length.steps`"))
            }
            (None, None) => Err(self.err("length", raw, "give `steps` or `episodes`")),
            (Some(s), None) => {
                self.at("length.steps", s);
                let n = *s.get_ref();
                if n < 1 || n as u64 > max_steps {
                    return Err(self.err(
                        "length.steps",
                        s,
                        format!("must be in 1..={max_steps} (the generator's step key is 32 bits), got {n}"),
                    ));
                }
                Ok(Length::Steps(n as u64))
            }
            (None, Some(e)) => {
                self.at("length.episodes", e);
                if task == Task::Pendulum {
                    return Err(self.err(
                        "length.episodes",
                        e,
                        "the pendulum is a continuing task with no episodes; use `steps`",
                    ));
                }
                let n = *e.get_ref();
                if let Task::Robot(r) = task {
                    let n = robot_limits::episodes(n.into(), r.cycle_ms)
                        .map_err(|reason| self.err("length.episodes", e, reason))?;
                    return Ok(Length::Episodes(n));
                }
                // The longest episode bounds `episodes`, so that the
                // generator's 32-bit step counter cannot wrap.
                let max = max_steps / task.longest_episode().unwrap_or(1);
                if n < 1 || n as u64 > max {
                    return Err(self.err(
                        "length.episodes",
                        e,
                        format!(
                            "must be in 1..={max} (the generator's step key is 32 bits), got {n}"
                        ),
                    ));
                }
                Ok(Length::Episodes(n as u64))
            }
        }
    }

    fn record(
        &mut self,
        task: Task,
        length: Length,
        raw: &SpecToml,
    ) -> Result<(Option<u64>, bool), CliError> {
        let given = raw.record.as_ref().and_then(|r| r.bin_steps.as_ref());
        let curves = raw.record.as_ref().and_then(|r| r.curves).unwrap_or(true);
        let bin = match (task, given) {
            (Task::MountainCar | Task::Robot(_), Some(b)) => {
                return Err(self.err(
                    "record.bin_steps",
                    b,
                    format!(
                        "applies to the pendulum only ({}'s curve is per episode)",
                        task.name()
                    ),
                ));
            }
            (Task::MountainCar | Task::Robot(_), None) => None,
            (Task::Pendulum, given) => {
                let bin = match given {
                    Some(b) => {
                        self.at("record.bin_steps", b);
                        let n = *b.get_ref();
                        if n < 1 {
                            return Err(self.err(
                                "record.bin_steps",
                                b,
                                format!("must be at least 1, got {n}"),
                            ));
                        }
                        n as u64
                    }
                    None => DEFAULT_BIN_STEPS,
                };
                let Length::Steps(steps) = length else {
                    unreachable!("pendulum runs steps")
                };
                if steps % bin != 0 {
                    let which = if given.is_some() {
                        ""
                    } else {
                        " (the default)"
                    };
                    let reason = format!("{bin}{which} must divide `length.steps` = {steps}");
                    return Err(match given {
                        Some(b) => self.err("record.bin_steps", b, reason),
                        None => located(
                            self.file,
                            self.lines.get("length.steps").copied().unwrap_or(1),
                            "record.bin_steps",
                            reason,
                        ),
                    });
                }
                Some(bin)
            }
        };
        Ok((bin, curves))
    }

    /// A non-empty list of distinct factors, each finite and ≥ 0.
    fn factors(&mut self, key: &str, list: &Numbers) -> Result<Vec<f64>, CliError> {
        self.at(key, list);
        if list.get_ref().is_empty() {
            return Err(self.err(key, list, "must not be empty"));
        }
        let mut out: Vec<f64> = Vec::new();
        let mut seen = HashSet::new();
        for x in list.get_ref() {
            let v = *x.get_ref();
            if !(v.is_finite() && v >= 0.0) {
                return Err(self.err(
                    key,
                    x,
                    format!(
                        "step-size factors must be finite and ≥ 0, got {}",
                        number(v)
                    ),
                ));
            }
            if !seen.insert(equality_key(v)) {
                return Err(self.err(key, x, format!("{} is listed twice", number(v))));
            }
            out.push(v);
        }
        Ok(out)
    }

    fn grid(
        &mut self,
        task: Task,
        raw: &Spanned<super::spec_toml::GridToml>,
    ) -> Result<Grid, CliError> {
        let g = raw.get_ref();
        let alpha_v = self.factors("grid.alpha_v", &g.alpha_v)?;
        let alpha_u = self.factors("grid.alpha_u", &g.alpha_u)?;
        let alpha_r = match (task, &g.alpha_r) {
            (Task::Pendulum, None) => {
                return Err(self.err(
                    "grid.alpha_r",
                    raw,
                    "missing: the pendulum is an average-reward task; list its α_r factors",
                ));
            }
            (Task::Pendulum, Some(list)) => self.factors("grid.alpha_r", list)?,
            (Task::MountainCar | Task::Robot(_), None) => vec![0.0],
            (Task::MountainCar | Task::Robot(_), Some(list)) => {
                let v = self.factors("grid.alpha_r", list)?;
                if let Some(x) = list.get_ref().iter().find(|x| *x.get_ref() != 0.0) {
                    return Err(self.err(
                        "grid.alpha_r",
                        x,
                        format!(
                            "{} is a starting-state task with no average reward: omit `grid.alpha_r` or give [0], got {}",
                            task.name(),
                            number(*x.get_ref())
                        ),
                    ));
                }
                v
            }
        };
        let alpha_w = match &g.alpha_w {
            None => AlphaW::TiedToAlphaV,
            Some(v) => {
                self.at("grid.alpha_w", v);
                match v.get_ref() {
                    toml::Value::String(s) if s == "alpha_v" => AlphaW::TiedToAlphaV,
                    toml::Value::Array(items) => {
                        let mut nums = Vec::new();
                        for item in items {
                            let x = match item {
                                toml::Value::Float(f) => *f,
                                toml::Value::Integer(i) => *i as f64,
                                other => {
                                    return Err(self.err(
                                        "grid.alpha_w",
                                        v,
                                        format!("expected numbers, got {}", other.type_str()),
                                    ));
                                }
                            };
                            nums.push(Spanned::new(v.span(), x));
                        }
                        let list = Spanned::new(v.span(), nums);
                        AlphaW::Factors(self.factors("grid.alpha_w", &list)?)
                    }
                    _ => {
                        return Err(self.err(
                            "grid.alpha_w",
                            v,
                            "expected \"alpha_v\" (tied to α_v, as the paper) or a list of factors",
                        ));
                    }
                }
            }
        };
        let decay = match (&g.tau, &g.lambda) {
            (Some(_), Some(l)) => {
                return Err(self.err("grid.lambda", l, "cannot be used with `grid.tau`"));
            }
            (None, None) => return Err(self.err("grid", raw, "give `tau` or `lambda`")),
            (Some(t), None) => self.decay("grid.tau", t, |x| {
                (x.is_finite() && x >= 1.0)
                    .then(|| Decay {
                        lambda: 1.0 - 1.0 / x,
                        tau: x,
                    })
                    .ok_or_else(|| format!("τ must be finite and ≥ 1, got {}", number(x)))
            })?,
            (None, Some(l)) => self.decay("grid.lambda", l, |x| {
                (x.is_finite() && (0.0..=1.0).contains(&x))
                    .then(|| Decay {
                        lambda: x,
                        tau: 1.0 / (1.0 - x),
                    })
                    .ok_or_else(|| format!("λ must be in [0, 1], got {}", number(x)))
            })?,
        };
        Ok(Grid {
            alpha_v,
            alpha_u,
            alpha_r,
            alpha_w,
            decay,
        })
    }

    fn decay(
        &mut self,
        key: &str,
        list: &Numbers,
        convert: impl Fn(f64) -> Result<Decay, String>,
    ) -> Result<Vec<Decay>, CliError> {
        self.at(key, list);
        if list.get_ref().is_empty() {
            return Err(self.err(key, list, "must not be empty"));
        }
        let mut out: Vec<Decay> = Vec::new();
        let mut seen = HashSet::new();
        for x in list.get_ref() {
            let d = convert(*x.get_ref()).map_err(|r| self.err(key, x, r))?;
            if !seen.insert(equality_key(d.lambda)) {
                return Err(self.err(key, x, format!("{} is listed twice", number(*x.get_ref()))));
            }
            out.push(d);
        }
        Ok(out)
    }

    fn options(&mut self, raw: Option<&OptionsToml>) -> Result<Options, CliError> {
        let mut o = Options {
            gamma: 1.0,
            sigma_scaling: None,
            trace_threshold: 0.0,
            sigma0: 1.0,
            sigma_epsilon: 0.0,
            sigma_min: 0.0,
            mu0: 0.0,
        };
        let Some(raw) = raw else { return Ok(o) };
        type Check = fn(f64) -> Option<&'static str>;
        let unit: Check =
            |x| (!(x.is_finite() && (0.0..=1.0).contains(&x))).then_some("must be in [0, 1]");
        let nonneg: Check = |x| (!(x.is_finite() && x >= 0.0)).then_some("must be finite and ≥ 0");
        let positive: Check = |x| (!(x.is_finite() && x > 0.0)).then_some("must be finite and > 0");
        let finite: Check = |x| (!x.is_finite()).then_some("must be finite");
        let fields: [(&str, &Option<Spanned<f64>>, &mut f64, Check); 6] = [
            ("options.gamma", &raw.gamma, &mut o.gamma, unit),
            (
                "options.trace_threshold",
                &raw.trace_threshold,
                &mut o.trace_threshold,
                nonneg,
            ),
            ("options.sigma0", &raw.sigma0, &mut o.sigma0, positive),
            (
                "options.sigma_epsilon",
                &raw.sigma_epsilon,
                &mut o.sigma_epsilon,
                nonneg,
            ),
            (
                "options.sigma_min",
                &raw.sigma_min,
                &mut o.sigma_min,
                nonneg,
            ),
            ("options.mu0", &raw.mu0, &mut o.mu0, finite),
        ];
        for (key, given, slot, check) in fields {
            if let Some(v) = given {
                let line = line_of(self.text, v.span().start);
                self.lines.insert(key.to_owned(), line);
                let x = *v.get_ref();
                if let Some(reason) = check(x) {
                    return Err(located(
                        self.file,
                        line,
                        key,
                        format!("{reason}, got {}", number(x)),
                    ));
                }
                *slot = x;
            }
        }
        if let Some(s) = &raw.sigma_scaling {
            self.at("options.sigma_scaling", s);
            o.sigma_scaling = match s.get_ref().as_str() {
                "default" => None,
                "none" => Some(SigmaScaling::None),
                "both" => Some(SigmaScaling::Both),
                "mean" => Some(SigmaScaling::MeanOnly),
                other => {
                    return Err(self.err(
                        "options.sigma_scaling",
                        s,
                        format!("unknown scaling `{other}`; expected `default`, `none`, `both` or `mean`"),
                    ));
                }
            };
        }
        Ok(o)
    }
}
