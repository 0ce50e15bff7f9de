//! The tasks' rules as their module docs' tables state them, each
//! expectation written from those tables (not from the code): the start
//! states, the action ranges, what `reset` restores, the mountain car's
//! goal and time limit in both of its modes, the robot's episode cut and its
//! target-speed check. The mutation run of issue 36 found each unchecked.

use acrl_envs::robot::{Contact, RobotConfig};
use acrl_envs::{Environment, MountainCar, Pendulum, StepContext, TimeLimit};

const CTX: StepContext = StepContext {
    seed: 0,
    run: 0,
    step: 0,
};

#[test]
fn start_states_and_action_ranges_are_the_documented_ones() {
    // mountain_car.rs: start p = −0.5, v = 0; throttle clipped to [−1, 1].
    assert_eq!(MountainCar::<f64>::start(), [-0.5, 0.0]);
    assert_eq!(MountainCar::<f64>::paper().observation(), &[-0.5, 0.0]);
    assert_eq!(MountainCar::<f64>::paper().action_range(), (-1.0, 1.0));
    // pendulum.rs: start (π/2, 0); torque clipped to [−2, 2].
    let half_pi = std::f64::consts::FRAC_PI_2;
    assert_eq!(Pendulum::<f64>::paper().observation(), &[half_pi, 0.0]);
    assert_eq!(Pendulum::<f64>::paper().action_range(), (-2.0, 2.0));
}

#[test]
fn reset_restores_the_start_state() {
    let mut car = MountainCar::<f64>::new(3, TimeLimit::Truncate);
    car.set_observation(&[0.1, 0.05]).unwrap();
    car.step(1.0, CTX);
    car.step(1.0, CTX);
    car.reset();
    assert_eq!(car.observation(), &[-0.5, 0.0]);
    // The episode's step count restarts too: two steps after the reset are
    // not yet the cut at 3 (two steps before it plus two after would be).
    assert!(!car.step(0.0, CTX).truncated);
    assert!(!car.step(0.0, CTX).truncated);
    assert!(car.step(0.0, CTX).truncated);

    let mut pendulum = Pendulum::<f64>::new(None);
    pendulum.set_observation(&[-2.5, 7.0]).unwrap();
    pendulum.step(1.0, CTX);
    pendulum.reset();
    assert_eq!(pendulum.observation(), &[std::f64::consts::FRAC_PI_2, 0.0]);
}

/// Steps a car at rest in the valley's bottom (it cannot reach the goal in a
/// few steps) `n` times: (terminal, truncated) of each step.
fn cut_steps(limit: TimeLimit, n: usize) -> Vec<(bool, bool)> {
    let mut car = MountainCar::<f64>::new(3, limit);
    (0..n)
        .map(|_| {
            let out = car.step(0.0, CTX);
            assert_eq!(out.reward, -1.0, "−1 on every step");
            (out.terminal, out.truncated)
        })
        .collect()
}

#[test]
fn the_mountain_cars_time_limit_truncates_or_terminates_as_documented() {
    // Truncate (RLPark's Runner): the third step is cut, not terminal.
    assert_eq!(
        cut_steps(TimeLimit::Truncate, 3),
        [(false, false), (false, false), (false, true)]
    );
    // Terminate: the cut is treated as terminal, not as a truncation.
    assert_eq!(
        cut_steps(TimeLimit::Terminate, 3),
        [(false, false), (false, false), (true, false)]
    );
}

#[test]
fn the_goal_is_terminal_and_never_a_cut() {
    // A car one step from the goal, on the step the limit would cut: the goal
    // wins (terminal), in both modes; the reward is still −1.
    for limit in [TimeLimit::Truncate, TimeLimit::Terminate] {
        let mut car = MountainCar::<f64>::new(1, limit);
        car.set_observation(&[0.59, 0.07]).unwrap();
        let out = car.step(1.0, CTX);
        assert_eq!(car.observation()[0], 0.6, "clipped at the goal");
        assert!(out.terminal && !out.truncated, "{limit:?}: {out:?}");
        assert_eq!(out.reward, -1.0);
    }
    // Far from the goal, with a long limit: neither.
    let mut car = MountainCar::<f64>::new(100, TimeLimit::Truncate);
    let out = car.step(1.0, CTX);
    assert!(!out.terminal && !out.truncated);
}

#[test]
fn the_robots_episode_is_cut_after_twenty_simulated_seconds() {
    // mod.rs: the default cut is 20 s of simulated time, ceil(20 s / cycle).
    for (cycle_ms, steps) in [(10, 2_000), (30, 667), (100, 200), (1, 20_000)] {
        let cfg = RobotConfig::new(cycle_ms, Contact::Suspended);
        assert_eq!(cfg.max_episode_steps, steps, "{cycle_ms} ms");
        assert_eq!(cfg.cycle_us, cycle_ms * 1000);
    }
}

#[test]
fn a_target_speed_must_be_finite_and_positive() {
    let ok = RobotConfig::new(10, Contact::Suspended);
    assert!(ok.validate().is_ok());
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let cfg = RobotConfig {
            target_speed: bad,
            ..ok
        };
        let err = cfg.validate().expect_err(&format!("target {bad}"));
        assert!(err.0.contains("robot target speed"), "{bad}: {}", err.0);
    }
    // The smallest positive speed is allowed.
    let tiny = RobotConfig {
        target_speed: f64::MIN_POSITIVE,
        ..ok
    };
    assert!(tiny.validate().is_ok());
}

/// The cycle log's sums by their definitions (docs: ∫V·i dt, ∫i² dt, the
/// largest |i|), summed here over the fine steps of the public stepper, with
/// V = command · V_s/100 and dt = the cycle over its fine steps.
#[test]
fn a_cycles_log_sums_its_fine_steps_by_definition() {
    use acrl_envs::robot::Robot;
    let cfg = RobotConfig::new(10, Contact::Suspended);
    let mut robot = Robot::<f64>::new(cfg).unwrap();
    let stepper = robot.stepper_for(Contact::Suspended);
    let dt = cfg.cycle_seconds() / f64::from(cfg.substeps());
    let mut state = robot.drive_state();
    for command in [35.0, 35.0, -60.0, 10.0] {
        let v = command * cfg.params.supply_voltage / 100.0;
        let (mut energy, mut i2t, mut peak) = (0.0, 0.0, 0.0f64);
        for _ in 0..cfg.substeps() {
            state = stepper.step(state, v);
            energy += v * state.current * dt;
            i2t += state.current * state.current * dt;
            peak = peak.max(state.current.abs());
        }
        let log = robot.advance(command);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1e-300);
        assert!(
            close(log.supply_energy, energy),
            "{command}: energy {} vs {energy}",
            log.supply_energy
        );
        assert!(
            close(log.current_squared_time, i2t),
            "{command}: ∫i² {} vs {i2t}",
            log.current_squared_time
        );
        assert!(
            close(log.peak_current, peak),
            "{command}: peak {} vs {peak}",
            log.peak_current
        );
        assert_eq!(robot.last_cycle(), log);
        assert!(energy != 0.0 && i2t > 0.0);
    }
}

#[test]
fn the_robots_episode_is_truncated_at_its_cut_and_its_action_range_is_documented() {
    use acrl_envs::robot::Robot;
    // A target no command reaches: only the cut can end the episode, after
    // exactly max_episode_steps steps, truncated and not terminal.
    let cfg = RobotConfig {
        target_speed: 1e9,
        max_episode_steps: 3,
        ..RobotConfig::new(10, Contact::Suspended)
    };
    let mut robot = Robot::<f64>::new(cfg).unwrap();
    assert_eq!(robot.action_range(), (-100.0, 100.0), "commands ±100");
    let ends: Vec<(bool, bool)> = (0..3)
        .map(|_| {
            let out = robot.step_with_noise(20.0, 0.0);
            (out.terminal, out.truncated)
        })
        .collect();
    assert_eq!(ends, [(false, false), (false, false), (false, true)]);
}

#[test]
fn the_no_load_speed_is_the_documented_one() {
    // docs/robot.md: wheel no-load speed 33.3 rad/s, V_s/(k_e·G) = 12/(0.04·9).
    let p = acrl_envs::robot::DriveParams::critterbot_like();
    assert!((p.no_load_speed() - 12.0 / (0.04 * 9.0)).abs() < 1e-12);
    assert_eq!(format!("{:.1}", p.no_load_speed()), "33.3");
}

#[test]
fn the_sensed_current_is_the_true_one_to_the_nearest_step() {
    use acrl_envs::robot::Robot;
    // With no noise (z = 0) the sensed current is the true current rounded to
    // the nearest multiple of the sensor's step (std's round; a tie, an exact
    // half step, does not occur on these states).
    let cfg = RobotConfig::new(10, Contact::Suspended);
    let step = cfg.params.current_step;
    let mut robot = Robot::<f64>::new(cfg).unwrap();
    for command in [35.0, 35.0, 80.0, -40.0, 5.0, 0.0] {
        robot.step_with_noise(command, 0.0);
        let i = robot.drive_state().current;
        let want = (i / step).round() * step;
        assert!(
            (robot.measured_current() - want).abs() < 1e-12,
            "{command}: sensed {} for a true {i} (step {step})",
            robot.measured_current()
        );
    }
}
