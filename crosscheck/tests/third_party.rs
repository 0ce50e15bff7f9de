//! How an implementation elsewhere checks itself inside its own `cargo test`
//! with `acrl-crosscheck` (`cargo add --dev acrl-crosscheck`): a small
//! actor–critic written the way a third party would write it — its own
//! vectors, its own loops, every sum accumulated in *reverse* order, so its
//! rounding differs from the reference's at every step — records a trace
//! with the crate's [`Line`] writer and has it judged by [`check_reader`].
//!
//! - the correct agent holds under the envelope (and its departures from
//!   the reference grow over the run: its largest error in μ is a few
//!   hundred times its error in v);
//! - the same agent with a step size off by 10⁻⁶ relative is found at the
//!   first step the wrong step size can change a value.
//!
//! Only the crate's public API is used; the environment and the tile coder
//! supply the inputs (a third party records its own).

use acrl_crosscheck::writer::Line;
use acrl_crosscheck::{FileReport, Options, check_reader, report};
use acrl_envs::{Environment, MountainCar, StepContext, TimeLimit};
use acrl_reference::TileCoder;

const GAMMA: f64 = 0.99;
const LAMBDA: f64 = 0.9;
const ALPHA_V: f64 = 0.1 / 11.0;
const ALPHA_U: f64 = 0.005 / 11.0;
const MAX_STEPS: u32 = 400;
/// Steps of the correct agent's run.
const STEPS: u64 = 3_000;

/// AC with traces in the starting-state setting (σ² not scaled), written
/// from the paper's listing: δ = r + γv(s′) − v(s); e_v ← γλe_v + x;
/// v ← v + α_v δ e_v; e_u ← γλe_u + ψ; u ← u + α_u δ e_u.
struct ThirdPartyAc {
    alpha_u: f64,
    v: Vec<f64>,
    u_mu: Vec<f64>,
    u_sigma: Vec<f64>,
    e_v: Vec<f64>,
    e_mu: Vec<f64>,
    e_sigma: Vec<f64>,
}

/// Σ w_i over the active features, last to first.
fn dot(w: &[f64], x: &[u32]) -> f64 {
    x.iter().rev().fold(0.0, |s, &i| s + w[i as usize])
}

/// Σ w_i over the whole vector, last to first.
fn total(w: &[f64]) -> f64 {
    w.iter().rev().sum()
}

impl ThirdPartyAc {
    fn new(n: usize, alpha_u: f64) -> Self {
        let z = || vec![0.0; n];
        Self {
            alpha_u,
            v: z(),
            u_mu: z(),
            u_sigma: z(),
            e_v: z(),
            e_mu: z(),
            e_sigma: z(),
        }
    }

    fn policy(&self, x: &[u32]) -> (f64, f64) {
        (dot(&self.u_mu, x), dot(&self.u_sigma, x).exp())
    }

    fn reset_traces(&mut self) {
        for e in [&mut self.e_v, &mut self.e_mu, &mut self.e_sigma] {
            e.fill(0.0);
        }
    }

    /// One update; returns (v(s), μ, σ, δ).
    fn update(&mut self, x: &[u32], a: f64, r: f64, x_next: Option<&[u32]>) -> [f64; 4] {
        let (mu, sigma) = self.policy(x);
        let v_s = dot(&self.v, x);
        let v_next = x_next.map_or(0.0, |xn| dot(&self.v, xn));
        let delta = r + GAMMA * v_next - v_s;
        let c_mu = (a - mu) / (sigma * sigma);
        let c_sigma = (a - mu) * (a - mu) / (sigma * sigma) - 1.0;
        let decay = GAMMA * LAMBDA;
        for e in [&mut self.e_v, &mut self.e_mu, &mut self.e_sigma] {
            e.iter_mut().for_each(|e| *e *= decay);
        }
        for &i in x {
            self.e_v[i as usize] += 1.0;
            self.e_mu[i as usize] += c_mu;
            self.e_sigma[i as usize] += c_sigma;
        }
        let (sv, su) = (ALPHA_V * delta, self.alpha_u * delta);
        for (w, e) in self.v.iter_mut().zip(&self.e_v) {
            *w += sv * e;
        }
        for (w, e) in self.u_mu.iter_mut().zip(&self.e_mu) {
            *w += su * e;
        }
        for (w, e) in self.u_sigma.iter_mut().zip(&self.e_sigma) {
            *w += su * e;
        }
        [v_s, mu, sigma, delta]
    }
}

/// A standard normal variate per step (xorshift64* and Box–Muller).
fn normal(state: &mut u64) -> f64 {
    let mut uniform = || {
        *state ^= *state >> 12;
        *state ^= *state << 25;
        *state ^= *state >> 27;
        ((state.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    };
    let (u1, u2) = (uniform(), uniform());
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// The trace of `steps` steps of mountain car by an agent whose actor
/// step size is `alpha_u` (the header always states [`ALPHA_U`]).
fn trace(steps: u64, alpha_u: f64) -> String {
    let tiles = TileCoder::<f64>::paper_2d([(-1.2, 0.6), (-0.07, 0.07)]);
    let n = tiles.n_features();
    let mut agent = ThirdPartyAc::new(n, alpha_u);
    let mut env = MountainCar::<f64>::new(MAX_STEPS, TimeLimit::Truncate);
    let header = Line::new()
        .str("format", "acrl-trace")
        .int("version", 1)
        .str("kind", "agent")
        .str(
            "producer",
            "a third-party AC (crosscheck/tests/third_party.rs)",
        )
        .str("precision", "f64")
        .str("algorithm", "AC")
        .str("sigma_scaling", "none")
        .str("setting", "starting-state")
        .num("gamma", GAMMA)
        .num("lambda", LAMBDA)
        .num("alpha_v", ALPHA_V)
        .num("alpha_u", ALPHA_U)
        .num("alpha_r", 0.0)
        .int("n_features", n as u64)
        .object(
            "policy",
            Line::new()
                .num("mean_offset", 0.0)
                .num("sigma_scale", 1.0)
                .num("sigma_epsilon", 0.0)
                .num("sigma_min", 0.0),
        )
        .num("trace_threshold", 0.0);
    let mut out = header.finish().expect("header");
    let mut rng = 0x0123_4567_89ab_cdefu64;
    let mut episode_start = true;
    let mut x = tiles.active(env.observation());
    for t in 0..steps {
        let (mu, sigma) = agent.policy(&x);
        let a = mu + sigma * normal(&mut rng);
        let o = env.step(
            a,
            StepContext {
                seed: 0,
                run: 0,
                step: t as u32,
            },
        );
        let x_next = (!o.terminal).then(|| tiles.active(env.observation()));
        if episode_start {
            agent.reset_traces();
        }
        let [v, mu, sigma, delta] = agent.update(&x, a, o.reward, x_next.as_deref());
        let mut line = Line::new()
            .int("t", t)
            .bool("episode_start", episode_start)
            .indices("x", &x)
            .num("a", a)
            .num("r", o.reward);
        line = match &x_next {
            Some(xn) => line.indices("x_next", xn),
            None => line.null("x_next"),
        };
        if o.truncated {
            line = line.bool("truncated", true);
        }
        line = line
            .num("v", v)
            .num("mu", mu)
            .num("sigma", sigma)
            .num("delta", delta)
            .num("sum_v", total(&agent.v))
            .num("sum_u_mu", total(&agent.u_mu))
            .num("sum_u_sigma", total(&agent.u_sigma));
        out += &line.finish().expect("step");
        episode_start = o.terminal || o.truncated;
        if episode_start {
            env.reset();
        }
        x = tiles.active(env.observation());
    }
    out
}

fn check(text: &str, opts: &Options) -> FileReport {
    check_reader("third-party.jsonl", text.as_bytes(), opts).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn a_correct_agent_summing_in_another_order_holds() {
    let text = trace(STEPS, ALPHA_U);
    let r = check(&text, &Options::default());
    assert!(r.holds(), "{}", report::render(&r));
    // It was compared, and it does depart from the reference's bits.
    assert!(
        r.fields
            .iter()
            .all(|f| f.compared == 0 || f.compared == STEPS)
    );
    assert!(
        r.fields.iter().any(|f| f.max_abs > 0.0),
        "{}",
        report::render(&r)
    );
}

#[test]
fn a_step_size_off_by_one_part_in_a_million_is_found_at_once() {
    let text = trace(300, ALPHA_U * (1.0 + 1e-6));
    let r = check(&text, &Options::default());
    assert!(!r.holds(), "{}", report::render(&r));
    // α_u first changes u at step 0 (δ ≠ 0 from the first reward), and the
    // sums report it after that step's update.
    let first = r
        .fields
        .iter()
        .filter_map(|f| f.first_failure.as_ref().map(|ff| ff.t))
        .min();
    assert_eq!(first, Some(0), "{}", report::render(&r));
}
