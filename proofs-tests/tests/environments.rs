//! The environments' claims: bounds hold under any actions, an
//! energy-pumping policy drives the car to the goal, the frictionless,
//! torque-free pendulum conserves energy up to its integrator's bounded error,
//! and the same seed gives the same trajectory.

use acrl_envs::{Environment, MountainCar, Pendulum, StepContext, TimeLimit};
use acrl_gpu_sweep::experiment::{Length, Recording, RunSpec, Task, run};
use acrl_reference::agent::AgentConfig;
use acrl_reference::algorithm::Algorithm;
use acrl_reference::{Real, TileCoder};
use proptest::prelude::*;

const CTX: StepContext = StepContext {
    seed: 0,
    run: 0,
    step: 0,
};

proptest! {
    #[test]
    fn prop_pendulum_stays_in_bounds(actions in proptest::collection::vec(-100.0..100.0f64, 1..3000)) {
        let mut env = Pendulum::<f64>::paper();
        let vmax = Pendulum::<f64>::max_velocity();
        for a in actions {
            let out = env.step(a, CTX);
            let [theta, omega] = env.state();
            prop_assert!((-std::f64::consts::PI..std::f64::consts::PI).contains(&theta), "θ = {theta}");
            prop_assert!(omega.abs() <= vmax, "ω = {omega}");
            prop_assert!((-1.0..=1.0).contains(&out.reward));
            prop_assert!(!out.terminal && !out.truncated);
        }
    }

    #[test]
    fn prop_mountain_car_stays_in_bounds(actions in proptest::collection::vec(-10.0..10.0f32, 1..3000)) {
        let mut env = MountainCar::<f32>::paper();
        for a in actions {
            let out = env.step(a, CTX);
            let [p, v] = env.state();
            prop_assert!((-1.2..=0.6).contains(&p), "p = {p}");
            prop_assert!(v.abs() <= 0.07, "v = {v}");
            prop_assert_eq!(out.reward, -1.0);
            if out.terminal {
                prop_assert!(MountainCar::at_goal(env.state()));
                env.reset();
            }
        }
    }
}

fn pump_to_goal<R: Real>() -> u32 {
    let mut env = MountainCar::<R>::paper();
    for t in 1..=1000 {
        let [_, v] = env.state();
        let a = if v >= R::ZERO { R::ONE } else { -R::ONE };
        if env.step(a, CTX).terminal {
            return t;
        }
    }
    panic!(
        "{}: the energy-pumping policy did not reach the goal in 1000 steps",
        R::NAME
    );
}

#[test]
fn energy_pumping_reaches_the_goal() {
    // Full throttle along the velocity reaches p ≥ 0.6 in about a hundred
    // steps from (−0.5, 0); doing nothing never does.
    let (t32, t64) = (pump_to_goal::<f32>(), pump_to_goal::<f64>());
    println!("energy pumping reaches the goal in {t32} (f32) / {t64} (f64) steps");
    assert!(t32 < 200 && t64 < 200);
    let mut idle = MountainCar::<f64>::new(5000, TimeLimit::Terminate);
    let steps = (1..=5000).find(|_| idle.step(0.0, CTX).terminal).unwrap();
    assert!(
        !MountainCar::at_goal(idle.state()),
        "the time limit, not the goal, ended it ({steps})"
    );
}

/// Without friction or torque the pendulum obeys dω/dt = k·sin θ with
/// k = 9.8/0.01 = 980 (RLPark adds 9.8·sin θ to ω every 0.01 s step), so
/// E = ½ω² + k·cos θ is conserved. Semi-implicit Euler is symplectic: it
/// conserves a nearby "shadow" energy, so E's error stays bounded, of order
/// h·k·|ω|·|sin θ|/2 per oscillation, and does not drift over time.
#[test]
fn frictionless_pendulum_energy_error_stays_bounded() {
    let k = 980.0;
    let h = 0.01;
    let energy = |[theta, omega]: [f64; 2]| 0.5 * omega * omega + k * theta.cos();
    let mut s = Pendulum::<f64>::start();
    let e0 = energy(s);
    let mut bound: f64 = 0.0;
    let (mut early, mut late) = (0.0f64, 0.0f64);
    let n = 100_000;
    for t in 0..n {
        s = Pendulum::integrate(s, 0.0, 0.0);
        bound = bound.max(h * k * (s[1] * s[0].sin()).abs() / 2.0);
        let err = (energy(s) - e0).abs();
        if t < n / 10 {
            early = early.max(err);
        } else if t >= n - n / 10 {
            late = late.max(err);
        }
    }
    println!(
        "energy error: first 10% {early:.3}, last 10% {late:.3}, bound {bound:.3} (E0 = {e0})"
    );
    assert!(
        early <= 1.5 * bound && late <= 1.5 * bound,
        "error beyond the integrator's bound"
    );
    assert!(
        late <= 1.1 * early,
        "energy drifts: {early} early, {late} late"
    );
    // Explicit Euler (θ with the old ω) gains energy steadily: the bound bites.
    let mut s = Pendulum::<f64>::start();
    for _ in 0..2000 {
        let [theta, omega] = s;
        s = [theta + omega * h, omega + 9.8 * theta.sin()];
    }
    assert!(
        (energy(s) - e0).abs() > 1.5 * bound,
        "explicit Euler should drift out"
    );
}

fn spec<R: Real>(task: Task, seed: u32) -> RunSpec<R> {
    let tiles: TileCoder<R> = task.tile_coder();
    let m = R::from_f64(tiles.n_active() as f64);
    let mut agent = AgentConfig::new(
        Algorithm::ACS,
        task.setting(),
        tiles.n_features(),
        R::from_f64(0.75),
        R::from_f64(0.1) / m,
        R::from_f64(0.01) / m,
        R::from_f64(0.001) / m,
    );
    agent.alpha_r = if task == Task::Pendulum {
        agent.alpha_r
    } else {
        R::ZERO
    };
    let length = if task == Task::Pendulum {
        Length::Steps(5000)
    } else {
        Length::Episodes(1)
    };
    RunSpec {
        task,
        agent,
        seed,
        run: 0,
        length,
        recording: Recording { bin_steps: 500 },
    }
}

#[test]
fn same_seed_same_trajectory_other_seed_other_trajectory() {
    for task in Task::ALL {
        let a = run(&spec::<f32>(task, 11)).unwrap();
        let b = run(&spec::<f32>(task, 11)).unwrap();
        let c = run(&spec::<f32>(task, 12)).unwrap();
        assert_eq!(a, b, "{}: same seed, different run", task.name());
        assert_ne!(
            a.fingerprint,
            c.fingerprint,
            "{}: the seed has no effect",
            task.name()
        );
    }
}
