//! The scores' worst values and the curve-point check against their
//! definitions written out here: the robot's worst return per episode from
//! docs/robot.md (reward −(1{|ẋ| < ẋ*} + 0.5·i²) with the measured current
//! at most the sensor's 10 A, an episode cut at 20 s of control cycles),
//! and a diverged run's points at most the planned number.

use acrl_envs::robot::Contact;
use acrl_gpu_sweep::experiment::{RobotTask, Task};
use acrl_gpu_sweep::report::score::{
    MOUNTAIN_CAR_WORST, PENDULUM_WORST, Scoring, robot_worst, score_points,
};

#[test]
fn the_worst_scores_are_each_tasks_worst_reward_over_its_longest_episode() {
    assert_eq!(PENDULUM_WORST, -1.0, "cos θ ≥ −1");
    assert_eq!(MOUNTAIN_CAR_WORST, -5000.0, "−1 per step, 5,000 steps");
    // Worst step: below the target speed (−1) at the sensor's full range
    // (−0.5·10² = −50); ⌈20 s / cycle⌉ steps.
    for (cycle_ms, steps) in [
        (10u32, 2000.0),
        (50, 400.0),
        (100, 200.0),
        (250, 80.0),
        (300, 67.0),
        (1000, 20.0),
    ] {
        for contact in [Contact::Suspended, Contact::Ground] {
            let task = RobotTask {
                cycle_ms,
                contact,
                ground_after: None,
            };
            assert_eq!(robot_worst(task), -51.0 * steps, "{cycle_ms} ms");
        }
    }
}

#[test]
fn a_diverged_run_has_at_most_the_planned_points_and_a_finished_one_all() {
    let scoring = Scoring {
        task: Task::MountainCar,
        planned: 3,
        worst: -5000.0,
        bin_steps: None,
    };
    for n in 0..=3 {
        let points = vec![-100.0; n];
        let r = score_points(0, true, &points, &scoring).expect("a diverged run, at most 3");
        // Padded with the worst value to the planned 3.
        let want = (-100.0 * n as f64 - 5000.0 * (3 - n) as f64) / 3.0;
        assert!((r.score - want).abs() < 1e-9, "{n} points: {}", r.score);
        assert_eq!(r.curve.len(), 3);
    }
    let err = score_points(0, true, &[-1.0; 4], &scoring).unwrap_err();
    assert_eq!(err, "has 4 curve points, expected at most 3");
    assert!(score_points(0, false, &[-1.0; 3], &scoring).is_ok());
    for n in [2, 4] {
        let err = score_points(0, false, &vec![-1.0; n], &scoring).unwrap_err();
        assert_eq!(err, format!("has {n} curve points, expected 3"));
    }
}
