//! Line 1 of a trace: parsing and validation of the header of each kind.
//!
//! Hard errors (exit 2): a missing or mistyped field, an unknown kind,
//! algorithm, setting or layout, a value out of its domain, and a header
//! that contradicts itself (`ranges` and `resolution` of different lengths,
//! a stated `n_features` that the tiling does not give). Soft contradictions
//! are replayed as written and reported as warnings: A with α_v ≠ 0 (A has no
//! critic), the average-reward setting with γ ≠ 1, the starting-state setting
//! with α_r ≠ 0, AC-S/INAC-S without σ² scaling or AC/INAC with it.

use acrl_envs::robot::Contact;
use acrl_reference::Real;
use acrl_reference::agent::{AgentConfig, DivergenceRule};
use acrl_reference::algorithm::{Algorithm, Setting};
use acrl_reference::policy::{PolicyParams, SigmaScaling};
use acrl_reference::tiles::{TileCoder, TilingGroup};
use serde_json::{Map, Value};

use crate::names;
use crate::reader::{Fields, TraceError, describe_str};

/// The most features a replayed agent or tile coder may have (2²⁰ =
/// 1,048,576; the robot's 50,001 fit twenty times): the replay holds eight
/// vectors of this length, 64 MiB in f64, so a header cannot make the
/// checker allocate more.
pub const MAX_FEATURES: u64 = 1 << 20;

/// The producer's arithmetic, which is also the replay's: the same choice
/// as `acrl run --precision`, spelled the same way (`"f32"`, `"f64"`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Precision {
    /// f32, with the reference's deterministic `detmath` for exp, ln, sin, cos.
    F32,
    /// f64 with the standard library's math.
    F64,
}

impl Precision {
    /// `"f32"` or `"f64"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::F32 => "f32",
            Self::F64 => "f64",
        }
    }

    /// The default relative tolerance: 1e-4 for f32, 1e-9 for f64 (the spec).
    pub fn default_rtol(self) -> f64 {
        match self {
            Self::F32 => 1e-4,
            Self::F64 => 1e-9,
        }
    }
}

/// Which environment an env trace records.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EnvName {
    /// `"pendulum"`, `"acrl/Pendulum-v0"`: RLPark's `SwingPendulum`.
    Pendulum,
    /// `"mountain-car"`, `"acrl/MountainCar-v0"`: RLPark's `MountainCar`.
    MountainCar,
    /// `"robot"`, `"acrl/Robot-v0"`: the simulated robot of Section VI
    /// (`docs/robot.md`).
    Robot,
}

impl EnvName {
    /// The names an env header may give, each with the environment and the
    /// precision it fixes: the project's own, and the Gymnasium ids `import
    /// acrl` registers (`python/pysrc/acrl/envs.py`; the `-f32-` ids are the
    /// f32 dynamics).
    pub const NAMES: [(&'static str, EnvName, Option<Precision>); 9] = [
        ("pendulum", Self::Pendulum, None),
        ("mountain-car", Self::MountainCar, None),
        ("robot", Self::Robot, None),
        ("acrl/Pendulum-v0", Self::Pendulum, Some(Precision::F64)),
        ("acrl/Pendulum-f32-v0", Self::Pendulum, Some(Precision::F32)),
        (
            "acrl/MountainCar-v0",
            Self::MountainCar,
            Some(Precision::F64),
        ),
        (
            "acrl/MountainCar-f32-v0",
            Self::MountainCar,
            Some(Precision::F32),
        ),
        ("acrl/Robot-v0", Self::Robot, Some(Precision::F64)),
        ("acrl/Robot-f32-v0", Self::Robot, Some(Precision::F32)),
    ];

    /// The project's name: `"pendulum"`, `"mountain-car"`, `"robot"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Pendulum => "pendulum",
            Self::MountainCar => "mountain-car",
            Self::Robot => "robot",
        }
    }
}

/// What a robot env trace's header states (`params`): the two settings a
/// replay cannot do without; the other constants are `docs/robot.md`'s.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RobotParams {
    /// The control cycle, ms (1..=1000, as `acrl robot` and `acrl/Robot-v0`).
    pub cycle_ms: u32,
    /// The contact mode of a step that does not give its own.
    pub contact: Contact,
}

/// The longest robot control cycle, ms (`acrl robot`'s and the Python
/// environment's limit).
pub const MAX_ROBOT_CYCLE_MS: u64 = 1000;

/// The header of an env trace.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvHeader {
    /// Which environment.
    pub env: EnvName,
    /// The robot's settings (`None` for the other environments).
    pub robot: Option<RobotParams>,
}

impl EnvHeader {
    /// The environment in a few words, for reports.
    pub fn describe(&self) -> String {
        match self.robot {
            Some(p) => format!(
                "robot, {} ms cycle, {}",
                p.cycle_ms,
                match p.contact {
                    Contact::Ground => "on the ground",
                    Contact::Suspended => "suspended",
                }
            ),
            None => self.env.name().to_owned(),
        }
    }
}

/// A contact mode by its name, `"ground"` or `"suspended"`.
pub fn contact_from_name(name: &str) -> Option<Contact> {
    match name {
        "ground" => Some(Contact::Ground),
        "suspended" => Some(Contact::Suspended),
        _ => None,
    }
}

/// The header of a tiles trace, resolved to the reference's layout.
#[derive(Clone, Debug, PartialEq)]
pub struct TilesHeader {
    /// Offset tilings.
    pub tilings: u32,
    /// Tiles per input (the same for every input).
    pub resolution: u32,
    /// `[lo, hi]` per input.
    pub ranges: Vec<(f64, f64)>,
    /// The constant feature, last.
    pub bias: bool,
    /// tilings × resolution^inputs + bias.
    pub n_features: u64,
}

impl TilesHeader {
    /// The reference's coder for this header: one joint group over all inputs.
    pub fn coder<R: Real>(&self) -> Result<TileCoder<R>, String> {
        let ranges: Vec<(R, R)> = self
            .ranges
            .iter()
            .map(|&(lo, hi)| (R::from_f64(lo), R::from_f64(hi)))
            .collect();
        let group = TilingGroup {
            inputs: (0..self.ranges.len()).collect(),
            resolution: self.resolution,
            n_tilings: self.tilings,
        };
        TileCoder::new(&ranges, vec![group], self.bias).map_err(|e| e.to_string())
    }
}

/// The header of an agent trace, in f64 as read.
#[derive(Clone, Debug, PartialEq)]
pub struct AgentHeader {
    /// The algorithm.
    pub algorithm: Algorithm,
    /// σ² scaling of the compatible features.
    pub sigma_scaling: SigmaScaling,
    /// The setting.
    pub setting: Setting,
    /// γ.
    pub gamma: f64,
    /// λ.
    pub lambda: f64,
    /// α_v as applied.
    pub alpha_v: f64,
    /// α_u as applied.
    pub alpha_u: f64,
    /// α_r as applied.
    pub alpha_r: f64,
    /// α_w as applied (default α_v).
    pub alpha_w: f64,
    /// Length of x(s).
    pub n_features: u64,
    /// μ0, σ0, ε, σ_min.
    pub policy: PolicyParams<f64>,
    /// The trace threshold θ.
    pub trace_threshold: f64,
    /// r̄'s initial value.
    pub r_bar0: f64,
}

impl AgentHeader {
    /// The reference configuration in `R`, checked by
    /// [`AgentConfig::validate`]. The divergence rule is widened to "any
    /// non-finite value": a checker replays whatever finite values the
    /// producer computed.
    pub fn config<R: Real>(&self) -> Result<AgentConfig<R>, String> {
        let named = |e: acrl_reference::agent::ConfigError| {
            let field = match e.field {
                "sigma_scale" | "sigma_epsilon" | "sigma_min" | "mean_offset" => {
                    format!("policy.{}", e.field)
                }
                "r_bar0" => "initial.r_bar".to_owned(),
                other => other.to_owned(),
            };
            format!("field `{field}`: {}", e.reason)
        };
        let r = R::from_f64;
        let cfg = AgentConfig {
            algorithm: self.algorithm,
            sigma_scaling: self.sigma_scaling,
            setting: self.setting,
            gamma: r(self.gamma),
            lambda: r(self.lambda),
            alpha_v: r(self.alpha_v),
            alpha_u: r(self.alpha_u),
            alpha_r: r(self.alpha_r),
            alpha_w: r(self.alpha_w),
            policy: PolicyParams {
                mean_offset: r(self.policy.mean_offset),
                sigma_scale: r(self.policy.sigma_scale),
                sigma_epsilon: r(self.policy.sigma_epsilon),
                sigma_min: r(self.policy.sigma_min),
            },
            trace_threshold: r(self.trace_threshold),
            n_features: self.n_features as usize,
            divergence: DivergenceRule {
                max_abs: r(f64::MAX),
            },
            r_bar0: r(self.r_bar0),
        };
        cfg.validate().map_err(named)?;
        Ok(cfg)
    }
}

/// What a header records, per kind.
#[derive(Clone, Debug, PartialEq)]
pub enum Body {
    /// `kind: "env"`.
    Env(EnvHeader),
    /// `kind: "tiles"`.
    Tiles(TilesHeader),
    /// `kind: "agent"`.
    Agent(AgentHeader),
}

impl Body {
    /// The kind's name.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Env(_) => "env",
            Self::Tiles(_) => "tiles",
            Self::Agent(_) => "agent",
        }
    }
}

/// A parsed, validated header.
#[derive(Clone, Debug, PartialEq)]
pub struct Header {
    /// Free text naming the producer.
    pub producer: String,
    /// The producer's arithmetic.
    pub precision: Precision,
    /// The kind and its fields.
    pub body: Body,
    /// Soft contradictions, replayed as written.
    pub warnings: Vec<String>,
}

/// Parses and validates line 1.
pub fn parse(map: &Map<String, Value>, file: &str) -> Result<Header, TraceError> {
    let f = Fields::new(map, file, 1);
    let format = f.str("format")?;
    if format != "acrl-trace" {
        return Err(f.err(
            "format",
            format!("expected \"acrl-trace\", got {}", describe_str(format)),
        ));
    }
    let version = f.u64("version")?;
    if version != 1 {
        return Err(f.err(
            "version",
            format!("version {version} is not supported (this checker reads version 1)"),
        ));
    }
    let producer = f.str_opt("producer")?.unwrap_or("").to_owned();
    let precision = match f.str("precision")? {
        "f64" => Precision::F64,
        "f32" => Precision::F32,
        other => {
            return Err(f.err(
                "precision",
                format!("expected \"f64\" or \"f32\", got {}", describe_str(other)),
            ));
        }
    };
    let mut warnings = Vec::new();
    let kind = f.str("kind")?;
    if let Some(names) = names::header(kind) {
        names.check(&f)?;
    }
    let body = match kind {
        "env" => Body::Env(env(&f, precision)?),
        "tiles" => Body::Tiles(tiles(&f)?),
        "agent" => Body::Agent(agent(&f, &mut warnings)?),
        other => {
            return Err(f.err(
                "kind",
                format!(
                    "expected \"env\", \"tiles\" or \"agent\", got {}",
                    describe_str(other)
                ),
            ));
        }
    };
    Ok(Header {
        producer,
        precision,
        body,
        warnings,
    })
}

fn env(f: &Fields<'_>, precision: Precision) -> Result<EnvHeader, TraceError> {
    let name = f.str("env")?;
    let Some(&(_, env, fixed)) = EnvName::NAMES.iter().find(|(n, _, _)| *n == name) else {
        let accepted: Vec<String> = EnvName::NAMES
            .iter()
            .map(|(n, _, _)| format!("{n:?}"))
            .collect();
        return Err(f.err(
            "env",
            format!(
                "unsupported environment {}; accepted: {} (Gymnasium's own \"Pendulum-v1\" is a \
                 different pendulum and its \"MountainCarContinuous-v0\" a different mountain \
                 car: other dynamics, rewards and start states; `docs/crosscheck.md`)",
                describe_str(name),
                accepted.join(", ")
            ),
        ));
    };
    if let Some(fixed) = fixed
        && fixed != precision
    {
        return Err(f.err(
            "env",
            format!(
                "{name:?} is the {} {}, but `precision` is {:?}: the header contradicts itself",
                fixed.name(),
                env.name(),
                precision.name()
            ),
        ));
    }
    // The parameters each environment accepts, with their types: the
    // pendulum's and mountain car's are documentation (a replay from `obs`
    // needs none), the robot's are required.
    let known: &[&str] = match env {
        EnvName::Pendulum => &["reset_period"],
        EnvName::MountainCar => &["max_steps", "time_limit"],
        EnvName::Robot => &["cycle_ms", "contact"],
    };
    let params = f.object_opt("params")?;
    if let Some(params) = params
        && let Some(key) = params
            .keys()
            .find(|k| !k.starts_with('_') && !known.contains(&k.as_str()))
    {
        return Err(f.err(
            "params",
            format!(
                "`{key}` is not a parameter the checker can apply (known: {}); a replay \
                     with the defaults would report a false mismatch",
                known.join(", ")
            ),
        ));
    }
    let empty = Map::new();
    let p = f.nested(params.unwrap_or(&empty), "params");
    let robot = match env {
        EnvName::Pendulum => {
            p.u64_opt("reset_period")?;
            None
        }
        EnvName::MountainCar => {
            p.u64_opt("max_steps")?;
            if let Some(limit) = p.str_opt("time_limit")?
                && !matches!(limit, "truncate" | "terminate")
            {
                return Err(p.err(
                    "time_limit",
                    format!(
                        "expected \"truncate\" or \"terminate\", got {}",
                        describe_str(limit)
                    ),
                ));
            }
            None
        }
        EnvName::Robot => {
            let cycle_ms = p.u64("cycle_ms")?;
            if !(1..=MAX_ROBOT_CYCLE_MS).contains(&cycle_ms) {
                return Err(p.err(
                    "cycle_ms",
                    format!("must be in 1..={MAX_ROBOT_CYCLE_MS} (ms), got {cycle_ms}"),
                ));
            }
            let contact_name = p.str("contact")?;
            let contact = contact_from_name(contact_name).ok_or_else(|| {
                p.err(
                    "contact",
                    format!(
                        "expected \"ground\" or \"suspended\", got {}",
                        describe_str(contact_name)
                    ),
                )
            })?;
            Some(RobotParams {
                cycle_ms: cycle_ms as u32,
                contact,
            })
        }
    };
    Ok(EnvHeader { env, robot })
}

fn tiles(f: &Fields<'_>) -> Result<TilesHeader, TraceError> {
    let layout = f.str("layout")?;
    if layout != "rlpark" {
        return Err(f.err(
            "layout",
            format!(
                "unsupported layout {} (supported: \"rlpark\")",
                describe_str(layout)
            ),
        ));
    }
    let tilings = f.u64("tilings")?;
    if tilings == 0 || tilings > u64::from(u16::MAX) {
        return Err(f.err("tilings", format!("must be in 1..=65535, got {tilings}")));
    }
    let res = f.array("resolution")?;
    let mut resolution = None;
    for (i, r) in res.iter().enumerate() {
        let Some(r) = crate::reader::as_count(r).filter(|&r| r >= 1) else {
            return Err(f.err(
                "resolution",
                format!(
                    "entry {i}: expected an integer ≥ 1, got {}",
                    crate::reader::describe(r)
                ),
            ));
        };
        match resolution {
            None => resolution = Some(r),
            Some(r0) if r0 != r => {
                return Err(f.err(
                    "resolution",
                    format!("different resolutions per input ({r0} and {r}) are not supported yet (RLPark's addFullTilings uses one)"),
                ));
            }
            Some(_) => {}
        }
    }
    let Some(resolution) = resolution else {
        return Err(f.err("resolution", "must have one entry per input, got none"));
    };
    let ranges_v = f.array("ranges")?;
    if ranges_v.len() != res.len() {
        return Err(f.err(
            "ranges",
            format!("{} ranges but {} resolutions: the header contradicts itself (one of each per input)", ranges_v.len(), res.len()),
        ));
    }
    let mut ranges = Vec::with_capacity(ranges_v.len());
    for (i, r) in ranges_v.iter().enumerate() {
        let pair = r
            .as_array()
            .filter(|a| a.len() == 2)
            .and_then(|a| Some((a[0].as_f64()?, a[1].as_f64()?)));
        match pair {
            Some((lo, hi)) if lo.is_finite() && hi.is_finite() && lo < hi => ranges.push((lo, hi)),
            Some(_) => {
                return Err(f.err(
                    "ranges",
                    format!("entry {i}: expected lo < hi, both finite"),
                ));
            }
            None => {
                return Err(f.err(
                    "ranges",
                    format!(
                        "entry {i}: expected [lo, hi], got {}",
                        crate::reader::describe(r)
                    ),
                ));
            }
        }
    }
    let bias = f.bool("bias")?;
    let per_tiling = (resolution as u128)
        .checked_pow(ranges.len() as u32)
        .unwrap_or(u128::MAX);
    let n = per_tiling
        .saturating_mul(tilings as u128)
        .saturating_add(bias as u128);
    if n > MAX_FEATURES as u128 {
        return Err(f.line_err(format!(
            "the tiling has {n} features, more than the checker's limit of {MAX_FEATURES}"
        )));
    }
    let n_features = n as u64;
    if let Some(stated) = f.u64_opt("n_features")?
        && stated != n_features
    {
        return Err(f.err(
                "n_features",
                format!("{stated}, but {tilings} tilings of {resolution}^{} tiles{} give {n_features}: the header contradicts itself", ranges.len(), if bias { " plus the bias" } else { "" }),
            ));
    }
    Ok(TilesHeader {
        tilings: tilings as u32,
        resolution: resolution as u32,
        ranges,
        bias,
        n_features,
    })
}

fn agent(f: &Fields<'_>, warnings: &mut Vec<String>) -> Result<AgentHeader, TraceError> {
    let name = f.str("algorithm")?;
    let algorithm = Algorithm::from_name(name).ok_or_else(|| {
        let names = Algorithm::NAMES.map(|n| format!("{n:?}")).join(", ");
        f.err(
            "algorithm",
            format!("expected one of {names}, got {}", describe_str(name)),
        )
    })?;
    let sigma_scaling = match f.str_opt("sigma_scaling")? {
        None => algorithm.default_sigma_scaling(),
        Some(s) => SigmaScaling::from_name(s).ok_or_else(|| {
            f.err(
                "sigma_scaling",
                format!(
                    "expected \"none\", \"both\" or \"mean\", got {}",
                    describe_str(s)
                ),
            )
        })?,
    };
    let setting_name = f.str("setting")?;
    let setting = Setting::from_name(setting_name).ok_or_else(|| {
        f.err(
            "setting",
            format!(
                "expected \"average-reward\" or \"starting-state\", got {}",
                describe_str(setting_name)
            ),
        )
    })?;
    let gamma = f.f64("gamma")?;
    let lambda = f.f64("lambda")?;
    let alpha_v = f.f64("alpha_v")?;
    let alpha_u = f.f64("alpha_u")?;
    let alpha_r = f.f64("alpha_r")?;
    let alpha_w = f.f64_or("alpha_w", alpha_v)?;
    let n_features = f.u64("n_features")?;
    if n_features == 0 || n_features > MAX_FEATURES {
        return Err(f.err(
            "n_features",
            format!("must be in 1..={MAX_FEATURES}, got {n_features}"),
        ));
    }
    let paper = PolicyParams::<f64>::paper();
    let policy = match f.object_opt("policy")? {
        None => paper,
        Some(p) => {
            let p = f.nested(p, "policy");
            names::POLICY.check(&p)?;
            PolicyParams {
                mean_offset: p.f64_or("mean_offset", paper.mean_offset)?,
                sigma_scale: p.f64_or("sigma_scale", paper.sigma_scale)?,
                sigma_epsilon: p.f64_or("sigma_epsilon", paper.sigma_epsilon)?,
                sigma_min: p.f64_or("sigma_min", paper.sigma_min)?,
            }
        }
    };
    let trace_threshold = f.f64_or("trace_threshold", 0.0)?;
    let r_bar0 = match f.object_opt("initial")? {
        None => 0.0,
        Some(i) => {
            let i = f.nested(i, "initial");
            names::INITIAL.check(&i)?;
            i.f64_or("r_bar", 0.0)?
        }
    };
    if algorithm == Algorithm::A && alpha_v != 0.0 {
        warnings.push(format!(
            "algorithm A has no critic: alpha_v = {alpha_v} is ignored (v stays 0)"
        ));
    }
    if setting == Setting::AverageReward && gamma != 1.0 {
        warnings.push(format!("average-reward setting with gamma = {gamma} (the paper uses γ = 1); replayed as written"));
    }
    if setting == Setting::StartingState && alpha_r != 0.0 {
        warnings.push(format!("starting-state setting with alpha_r = {alpha_r} (the paper uses 0); replayed as written: r̄ is learned"));
    }
    let scaled = matches!(algorithm, Algorithm::ACS | Algorithm::INACS);
    if scaled && sigma_scaling == SigmaScaling::None
        || !scaled && sigma_scaling == SigmaScaling::Both
    {
        warnings.push(format!(
            "algorithm {name} with sigma_scaling \"{}\": replayed as written",
            sigma_scaling.name()
        ));
    }
    if !algorithm.is_natural() && f.get("alpha_w").is_some() && alpha_w != alpha_v {
        warnings.push(format!("alpha_w = {alpha_w} is unused by {name}"));
    }
    let h = AgentHeader {
        algorithm,
        sigma_scaling,
        setting,
        gamma,
        lambda,
        alpha_v,
        alpha_u,
        alpha_r,
        alpha_w,
        n_features,
        policy,
        trace_threshold,
        r_bar0,
    };
    // The same checks the reference applies, in f64 (the replay repeats
    // them in its own precision).
    h.config::<f64>().map_err(|e| f.line_err(e))?;
    Ok(h)
}
