//! Configuration enumeration: counts with collapsed axes, canonical order,
//! and the agent each configuration runs.

mod sweep_support;

use acrl_gpu_sweep::sweep::configs::{self, config_and_run, instance_index};
use acrl_gpu_sweep::sweep::spec;
use acrl_reference::{Algorithm, SigmaScaling};
use sweep_support::small_spec;

fn count(text: &str) -> usize {
    let s = spec::parse("t.toml", text).expect("the spec is valid");
    configs::enumerate(&s).expect("configs are valid").len()
}

#[test]
fn paper_grids_collapse_unused_axes() {
    // Pendulum: A has no α_v (9 α_u × 9 α_r × 6 τ); the others 9 × 9 × 9 × 6
    // (α_w tied to α_v adds no axis).
    let p = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../specs/fig1-pendulum.toml"
    ))
    .unwrap();
    assert_eq!(count(&p), 486 + 4 * 4374);
    // Mountain car: no α_r either.
    let m = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../specs/fig1-mountain-car.toml"
    ))
    .unwrap();
    assert_eq!(count(&m), 54 + 4 * 486);
}

#[test]
fn own_alpha_w_axis_multiplies_natural_algorithms_only() {
    let text = small_spec(1000).replace("tau = [1, 4]", "tau = [1, 4]\nalpha_w = [0.01, 0.1, 1]");
    // A 2 τ × 2 α_u; AC 2 × 2 × 2; INAC 2 × 2 × 2 × 3.
    assert_eq!(count(&text), 4 + 8 + 24);
}

#[test]
fn canonical_order_and_applied_values() {
    let s = spec::parse("t.toml", &small_spec(1000)).unwrap();
    let c = configs::enumerate(&s).unwrap();
    assert_eq!(c.len(), 20);
    assert!(c.iter().enumerate().all(|(i, c)| c.id == i as u64));
    // A first: τ outermost, then α_u.
    assert_eq!(c[0].algorithm, Algorithm::A);
    assert_eq!(c[0].alpha_v, None);
    assert_eq!(c[0].alpha_w, None);
    assert_eq!(
        (c[0].decay.tau, c[1].alpha_u.factor, c[2].decay.tau),
        (1.0, 0.5, 4.0)
    );
    // AC next: τ, α_v, α_u.
    assert_eq!(c[4].algorithm, Algorithm::AC);
    assert_eq!(c[4].alpha_v.unwrap().factor, 0.1);
    assert_eq!(c[5].alpha_u.factor, 0.5);
    assert_eq!(c[6].alpha_v.unwrap().factor, 0.5);
    assert_eq!(c[8].decay.tau, 4.0);
    assert_eq!(c[8].decay.lambda, 0.75);
    // INAC: α_w tied to α_v.
    assert_eq!(c[12].algorithm, Algorithm::INAC);
    assert_eq!(c[14].alpha_w, c[14].alpha_v);
    assert_eq!(c[12].sigma_scaling, SigmaScaling::None);
    // Applied = factor / 11.
    assert_eq!(c[4].alpha_v.unwrap().applied, 0.1 / 11.0);
    let agent = c[0].agent_config::<f32>(&s);
    assert_eq!(agent.alpha_v, 0.0, "A's unused α_v goes to the agent as 0");
    assert_eq!(agent.alpha_u, (0.005f64 / 11.0) as f32);
    assert_eq!(agent.alpha_r, (0.001f64 / 11.0) as f32);
}

#[test]
fn instance_indices_are_config_major() {
    let s = spec::parse("t.toml", &small_spec(1000)).unwrap();
    assert_eq!(instance_index(&s, 4, 2), 14);
    assert_eq!(config_and_run(&s, 14), (4, 2));
    let run_spec = configs::enumerate(&s).unwrap()[4].run_spec::<f32>(&s, 2);
    assert_eq!((run_spec.seed, run_spec.run), (7, 2));
}

#[test]
fn sigma_scaling_override_applies_to_every_algorithm() {
    let text = small_spec(1000).replace(
        "[record]",
        "[options]\nsigma_scaling = \"mean\"\n\n[record]",
    );
    let s = spec::parse("t.toml", &text).unwrap();
    assert!(
        configs::enumerate(&s)
            .unwrap()
            .iter()
            .all(|c| c.sigma_scaling == SigmaScaling::MeanOnly)
    );
}
