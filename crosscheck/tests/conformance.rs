//! The conformance driver on an implementation written elsewhere: a
//! complete third-party A / AC / AC-S / INAC / INAC-S in both settings
//! (its own loops, sums in reverse order, σ² scaling written as
//! `(d²/σ² − 1)·σ²`), correct and with one bug planted at a time.
//!
//! - the correct agent passes every generated case;
//! - every planted bug is found, and shrunk to a case of a few steps whose
//!   trace `acrl crosscheck` reproduces (it does not hold).

use acrl_crosscheck::conformance::{self, CaseConfig, CaseStep, Implementation, Reported};
use acrl_crosscheck::{Options, check_reader, report};
use acrl_reference::algorithm::{Algorithm, Setting};
use acrl_reference::policy::SigmaScaling;

/// The bugs a third party might have.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Bug {
    None,
    /// α_u off by one part in a million.
    StepSize,
    /// The critic's trace decays by λ, not γλ.
    NoGammaInCriticTrace,
    /// r̄ updated with the previous step's δ.
    OldDeltaForRbar,
    /// The update of the 4th step (t = 3) skipped.
    SkipUpdate,
    /// Traces cleared one step after an episode start (the second episode on).
    LateEpisodeStart,
    /// μ's dot product accumulated in f32.
    F32Mean,
}

struct ThirdParty {
    c: CaseConfig,
    bug: Bug,
    t: u64,
    episodes: u64,
    clear_next: bool,
    old_delta: f64,
    r_bar: f64,
    v: Vec<f64>,
    u_mu: Vec<f64>,
    u_sigma: Vec<f64>,
    w_mu: Vec<f64>,
    w_sigma: Vec<f64>,
    e_v: Vec<f64>,
    e_mu: Vec<f64>,
    e_sigma: Vec<f64>,
}

fn dot(w: &[f64], x: &[u32]) -> f64 {
    x.iter().rev().fold(0.0, |s, &i| s + w[i as usize])
}

fn total(w: &[f64]) -> f64 {
    w.iter().rev().sum()
}

impl ThirdParty {
    fn new(c: &CaseConfig, bug: Bug) -> Self {
        let z = || vec![0.0; c.n_features];
        Self {
            c: *c,
            bug,
            t: 0,
            episodes: 0,
            clear_next: false,
            old_delta: 0.0,
            r_bar: 0.0,
            v: z(),
            u_mu: z(),
            u_sigma: z(),
            w_mu: z(),
            w_sigma: z(),
            e_v: z(),
            e_mu: z(),
            e_sigma: z(),
        }
    }

    fn clear(&mut self) {
        for e in [&mut self.e_v, &mut self.e_mu, &mut self.e_sigma] {
            e.fill(0.0);
        }
    }
}

impl Implementation for ThirdParty {
    fn step(&mut self, s: &CaseStep) -> Result<Reported, String> {
        let c = self.c;
        let t = self.t;
        self.t += 1;
        if s.episode_start {
            self.episodes += 1;
            if self.bug == Bug::LateEpisodeStart && self.episodes > 1 {
                self.clear_next = true;
            } else {
                self.clear();
            }
        } else if self.clear_next {
            self.clear_next = false;
            self.clear();
        }
        let x = &s.x;
        let mu = if self.bug == Bug::F32Mean {
            x.iter()
                .fold(0f32, |acc, &i| acc + self.u_mu[i as usize] as f32) as f64
        } else {
            dot(&self.u_mu, x)
        };
        let sigma = dot(&self.u_sigma, x).exp();
        let v_s = dot(&self.v, x);
        let v_next = s.x_next.as_deref().map_or(0.0, |xn| dot(&self.v, xn));
        let delta = s.r - self.r_bar + c.gamma * v_next - v_s;
        let reported_before = (v_s, mu, sigma, delta);
        if self.bug == Bug::SkipUpdate && t == 3 {
            return Ok(self.report(reported_before));
        }
        let rbar_delta = if self.bug == Bug::OldDeltaForRbar {
            self.old_delta
        } else {
            delta
        };
        self.old_delta = delta;
        self.r_bar += c.alpha_r * rbar_delta;
        let d = s.a - mu;
        let var = sigma * sigma;
        let (mut c_mu, mut c_sigma) = (d / var, d * d / var - 1.0);
        match c.sigma_scaling {
            SigmaScaling::None => {}
            SigmaScaling::Both => {
                c_mu *= var;
                c_sigma *= var;
            }
            SigmaScaling::MeanOnly => c_mu *= var,
        }
        let alpha_u = if self.bug == Bug::StepSize {
            c.alpha_u * (1.0 + 1e-6)
        } else {
            c.alpha_u
        };
        let decay = c.gamma * c.lambda;
        if c.algorithm != Algorithm::A {
            let critic_decay = if self.bug == Bug::NoGammaInCriticTrace {
                c.lambda
            } else {
                decay
            };
            self.e_v.iter_mut().for_each(|e| *e *= critic_decay);
            for &i in x {
                self.e_v[i as usize] += 1.0;
            }
            for (w, e) in self.v.iter_mut().zip(&self.e_v) {
                *w += c.alpha_v * delta * e;
            }
        }
        self.e_mu.iter_mut().for_each(|e| *e *= decay);
        self.e_sigma.iter_mut().for_each(|e| *e *= decay);
        for &i in x {
            self.e_mu[i as usize] += c_mu;
            self.e_sigma[i as usize] += c_sigma;
        }
        if matches!(c.algorithm, Algorithm::INAC | Algorithm::INACS) {
            let psi_w = c_mu * dot(&self.w_mu, x) + c_sigma * dot(&self.w_sigma, x);
            for &i in x {
                self.w_mu[i as usize] -= c.alpha_w * psi_w * c_mu;
                self.w_sigma[i as usize] -= c.alpha_w * psi_w * c_sigma;
            }
            for (w, e) in self.w_mu.iter_mut().zip(&self.e_mu) {
                *w += c.alpha_w * delta * e;
            }
            for (w, e) in self.w_sigma.iter_mut().zip(&self.e_sigma) {
                *w += c.alpha_w * delta * e;
            }
            for (u, w) in self.u_mu.iter_mut().zip(&self.w_mu) {
                *u += alpha_u * w;
            }
            for (u, w) in self.u_sigma.iter_mut().zip(&self.w_sigma) {
                *u += alpha_u * w;
            }
        } else {
            for (u, e) in self.u_mu.iter_mut().zip(&self.e_mu) {
                *u += alpha_u * delta * e;
            }
            for (u, e) in self.u_sigma.iter_mut().zip(&self.e_sigma) {
                *u += alpha_u * delta * e;
            }
        }
        Ok(self.report(reported_before))
    }
}

impl ThirdParty {
    fn report(&self, (v, mu, sigma, delta): (f64, f64, f64, f64)) -> Reported {
        let natural = matches!(self.c.algorithm, Algorithm::INAC | Algorithm::INACS);
        Reported {
            v: Some(v),
            mu: Some(mu),
            sigma: Some(sigma),
            delta: Some(delta),
            r_bar: (self.c.setting == Setting::AverageReward).then_some(self.r_bar),
            sum_v: Some(total(&self.v)),
            sum_u_mu: Some(total(&self.u_mu)),
            sum_u_sigma: Some(total(&self.u_sigma)),
            sum_w: natural.then(|| total(&self.w_mu) + total(&self.w_sigma)),
        }
    }
}

const CASES: usize = 60;
const STEPS: usize = 60;

fn drive(bug: Bug) -> conformance::Conformance {
    conformance::run(
        |c: &CaseConfig| Ok(ThirdParty::new(c, bug)),
        CASES,
        STEPS,
        7,
        &Options::default(),
        &format!("crosscheck/tests/conformance.rs ({bug:?})"),
    )
    .expect("the third party never fails a step")
}

#[test]
fn a_correct_implementation_passes_every_case() {
    let found = drive(Bug::None);
    assert_eq!(found.cases, CASES);
    assert!(found.steps > CASES * STEPS / 2, "{} steps", found.steps);
    if let Some(d) = found.departures.first() {
        panic!(
            "{} of {} cases depart; the first, shrunk: {} (non-finite at {:?})\n{}",
            found.departures.len(),
            CASES,
            d.case.config.describe(),
            d.non_finite_step,
            report::render(&d.report)
        );
    }
}

#[test]
fn every_planted_bug_is_found_and_shrunk_to_a_few_steps() {
    for bug in [
        Bug::StepSize,
        Bug::NoGammaInCriticTrace,
        Bug::OldDeltaForRbar,
        Bug::SkipUpdate,
        Bug::LateEpisodeStart,
        Bug::F32Mean,
    ] {
        let found = drive(bug);
        let smallest = found
            .departures
            .iter()
            .min_by_key(|d| d.case.steps.len())
            .unwrap_or_else(|| panic!("{bug:?}: not found in {CASES} cases"));
        let steps = smallest.case.steps.len();
        assert!(
            steps <= 8,
            "{bug:?}: the smallest case has {steps} steps: {}",
            smallest.case.config.describe()
        );
        // The written trace reproduces the departure.
        assert_eq!(smallest.non_finite_step, None, "{bug:?}");
        let r = check_reader(
            "shrunk.jsonl",
            smallest.trace.as_bytes(),
            &Options::default(),
        )
        .expect("a well-formed trace");
        assert!(!r.holds(), "{bug:?}: {}", report::render(&r));
        eprintln!(
            "{bug:?}: found in {} of {CASES} cases; smallest {steps} steps (from {}): {}",
            found.departures.len(),
            smallest.original_steps,
            smallest.case.config.describe()
        );
    }
}
