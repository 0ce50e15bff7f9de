"""The Gymnasium environments: registration, check_env, the reference's
dynamics, terminated vs truncated, features, bad input."""

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import acrl

IDS = sorted(acrl.envs.IDS)


def test_every_task_is_registered_in_both_precisions():
    assert set(IDS) == {
        "acrl/Pendulum-v0", "acrl/Pendulum-f32-v0",
        "acrl/MountainCar-v0", "acrl/MountainCar-f32-v0",
        "acrl/Robot-v0", "acrl/Robot-f32-v0",
    }
    for env_id in IDS:
        assert env_id in gym.registry


@pytest.mark.parametrize("env_id", IDS)
def test_check_env_passes(env_id):
    env = gym.make(env_id, features=True)
    check_env(env.unwrapped, skip_render_check=True)
    obs, _ = env.reset(seed=0)
    want = np.float32 if "f32" in env_id else np.float64
    assert obs.dtype == want and env.action_space.dtype == want


def pendulum_by_hand(s, a):
    """The module's formula (envs/src/pendulum.rs, RLPark's SwingPendulum), in f64."""
    theta, omega = s
    torque = min(max(a, -2.0), 2.0)
    acc = (-0.01 * omega + 9.8 * math.sin(theta)) + torque
    omega = min(max(omega + acc, -math.pi / 4 / 0.01), math.pi / 4 / 0.01)
    theta = theta + omega * 0.01
    if theta >= math.pi:
        theta -= 2 * math.pi
    if theta < -math.pi:
        theta += 2 * math.pi
    return (theta, omega), math.cos(theta)


def test_the_pendulum_steps_as_the_reference_and_clips_its_action():
    env = gym.make("acrl/Pendulum-v0")
    obs, _ = env.reset(seed=0)
    s = (math.pi / 2, 0.0)
    assert tuple(obs) == s
    rng = np.random.default_rng(0)
    for _ in range(300):
        a = float(rng.normal() * 5.0)  # often outside [-2, 2]
        obs, r, term, trunc, _ = env.step(np.array([a]))
        s, r_want = pendulum_by_hand(s, a)
        assert abs(obs[0] - s[0]) <= 1e-12 and abs(obs[1] - s[1]) <= 1e-9
        assert abs(r - r_want) <= 1e-12
        assert not term and not trunc
        s = (float(obs[0]), float(obs[1]))
    # An unclipped action is clipped: 50 acts as 2.
    a, b = acrl.Env("pendulum"), acrl.Env("pendulum")
    a.reset(), b.reset()
    assert a.step(50.0) == b.step(2.0)


def test_the_5000_step_cut_of_mountain_car_is_a_truncation_and_the_goal_a_termination():
    env = gym.make("acrl/MountainCar-v0")
    env.reset(seed=0)
    for t in range(1, 5001):
        _, r, term, trunc, _ = env.step(np.array([0.0]))  # never reaches the goal
        assert r == -1.0 and not term
        assert trunc == (t == 5000), t
    # Bang-bang with the velocity reaches the goal: terminated, not truncated.
    obs, _ = env.reset()
    for _ in range(5000):
        obs, _, term, trunc, _ = env.step(np.array([1.0 if obs[1] >= 0 else -1.0]))
        if term or trunc:
            break
    assert term and not trunc and obs[0] >= 0.6
    # time_limit="terminate" makes the cut terminal; max_steps moves it.
    env = gym.make("acrl/MountainCar-v0", max_steps=10, time_limit="terminate")
    env.reset()
    for t in range(1, 11):
        _, _, term, trunc, _ = env.step(np.array([0.0]))
    assert term and not trunc


def test_the_pendulum_is_cut_into_episodes_of_episode_steps():
    env = gym.make("acrl/Pendulum-v0", episode_steps=7)
    env.reset()
    cuts = []
    for t in range(1, 22):
        _, _, term, trunc, _ = env.step(np.array([0.5]))
        assert not term
        if trunc:
            cuts.append(t)
            obs, _ = env.reset()
            assert tuple(obs) == (math.pi / 2, 0.0)
    assert cuts == [7, 14, 21]


def test_the_robot_terminates_at_its_target_speed_and_takes_its_cycle_and_contact():
    for contact in ["ground", "suspended"]:
        env = gym.make("acrl/Robot-v0", cycle_ms=10, contact=contact)
        env.reset(seed=3)
        for t in range(2000):
            obs, r, term, trunc, _ = env.step(np.array([100.0]))
            if term or trunc:
                break
        assert term and not trunc, contact
        assert abs(obs[0]) >= 10.0 and r < 0
    # A longer cycle is fewer, longer steps; the noise is keyed by the seed.
    steps = {}
    for cycle in [10, 50]:
        env = gym.make("acrl/Robot-v0", cycle_ms=cycle)
        env.reset(seed=3)
        n = 0
        while True:
            n += 1
            _, _, term, trunc, _ = env.step(np.array([100.0]))
            if term or trunc:
                break
        steps[cycle] = n
    assert steps[50] < steps[10]
    a, b = gym.make("acrl/Robot-v0"), gym.make("acrl/Robot-v0")
    oa, _ = a.reset(seed=5)
    ob, _ = b.reset(seed=5)
    for _ in range(20):
        oa = a.step(np.array([30.0]))[0]
        ob = b.step(np.array([30.0]))[0]
    assert np.array_equal(oa, ob)


def test_features_are_the_tile_coders_active_indices():
    env = gym.make("acrl/Pendulum-v0", features=True)
    obs, info = env.reset()
    x = info["features"]
    assert x.dtype == np.int64 and len(x) == 11 and x[-1] == 1000
    # The paper's layout: tiling k's indices in 100k..100k+99, bias last.
    assert all(100 * k <= x[k] < 100 * (k + 1) for k in range(10))
    core = env.unwrapped.core
    assert np.array_equal(core.features_of(obs), x)
    obs, _, _, _, info = env.step(np.array([1.0]))
    assert np.array_equal(core.features_of(obs), info["features"])
    robot = gym.make("acrl/Robot-v0", features=True)
    _, info = robot.reset()
    assert len(info["features"]) == 51 and info["features"][-1] == 50_000
    assert robot.unwrapped.n_features == 50_001


def test_f32_environments_differ_from_f64_only_by_rounding():
    a, b = gym.make("acrl/Pendulum-v0"), gym.make("acrl/Pendulum-f32-v0")
    a.reset(), b.reset()
    for _ in range(50):
        oa = a.step(np.array([1.0]))[0]
        ob = b.step(np.array([1.0]))[0]
    assert ob.dtype == np.float32
    assert np.allclose(oa, ob, rtol=1e-4, atol=1e-4) and not np.array_equal(oa, ob.astype(np.float64))


def test_bad_arguments_are_value_errors_that_name_what_is_wrong():
    cases = [
        (lambda: acrl.Env("cartpole"), "task: expected \"pendulum\", \"mountain-car\" or \"robot\", got \"cartpole\""),
        (lambda: acrl.Env("pendulum", "f16"), "precision: expected \"f32\" or \"f64\""),
        (lambda: acrl.Env("robot", cycle_ms=0), "cycle_ms: must be in 1..=1000, got 0"),
        (lambda: acrl.Env("robot", contact="air"), "contact: expected \"ground\" or \"suspended\""),
        (lambda: acrl.Env("mountain-car", episode_steps=5), "episode_steps: applies to the pendulum only"),
        (lambda: acrl.Env("pendulum", episode_steps=0), "episode_steps: must be at least 1, got 0"),
        (lambda: acrl.Env("mountain-car", time_limit="cut"), "time_limit: expected"),
        (lambda: acrl.Env("pendulum").step(float("nan")), "action: must be finite, got NaN"),
        (lambda: acrl.Env("pendulum").step([1.0, 2.0]), "action: expected a number, got a sequence of 2 entries"),
        (lambda: acrl.Env("pendulum").step("up"), "action: expected a number"),
        (lambda: acrl.Env("pendulum").set_observation([0.0]), "pendulum: observation has 1 entries, expected 2"),
        (lambda: acrl.Env("pendulum", "f32").set_observation([1e300, 0.0]), "obs: a value is outside the f32 range"),
        (lambda: acrl.Env("pendulum").features_of([1.0, 2.0, 3.0]), "obs: 3 entries, but the pendulum observation has 2"),
        (lambda: acrl.Env("pendulum").set_contact("ground"), "set_contact: applies to the robot only"),
    ]
    for make, message in cases:
        with pytest.raises(ValueError) as e:
            make()
        assert message in str(e.value), (message, str(e.value))
    with pytest.raises(ValueError, match="unknown id"):
        acrl.make_env("acrl/CartPole-v0")


def test_make_env_builds_the_registered_tasks_without_wrappers():
    env = acrl.make_env("acrl/MountainCar-f32-v0", features=True)
    assert isinstance(env, acrl.AcrlEnv) and env.precision == "f32" and env.task == "mountain-car"
    assert env.n_features == 1001 and env.n_active == 11 and env.core.task == "mountain-car"


def test_the_rest_of_the_env_api():
    env = acrl.Env("mountain-car", "f32")
    assert env.task == "mountain-car" and env.precision == "f32"
    assert env.setting() == "starting-state" and acrl.Env("pendulum").setting() == "average-reward"
    assert env.action_range() == (-1.0, 1.0)
    assert env.n_features == 1001 and env.n_active == 11
    assert env.observation() == [-0.5, 0.0]
    env.set_observation([0.1, 0.01])
    assert env.observation() == [np.float32(0.1), np.float32(0.01)]
    env.set_key(9, 2, 40)
    env.step(0.0)
    assert env.t == 41
    assert env.reset() == [-0.5, 0.0]
    # The robot's contact can be switched (the transition experiment).
    robot = gym.make("acrl/Robot-v0", contact="suspended")
    robot.reset(seed=1)
    free = [robot.step(np.array([40.0]))[0][0] for _ in range(5)]
    robot.reset(seed=1)
    robot.unwrapped.set_contact("ground")
    ground = [robot.step(np.array([40.0]))[0][0] for _ in range(5)]
    assert free != ground
    with pytest.raises(ValueError, match="contact: expected"):
        robot.unwrapped.set_contact("air")
