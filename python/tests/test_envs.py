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


@pytest.mark.parametrize("env_id,steps", [
    ("acrl/Pendulum-v0", 1000), ("acrl/MountainCar-v0", 5000), ("acrl/Robot-v0", 2000),
])
def test_the_spec_names_the_episode_cut_and_no_time_limit_is_added(env_id, steps):
    env = gym.make(env_id)
    assert env.spec.max_episode_steps == steps
    assert "TimeLimit" not in str(env)
    kwargs = {"Pendulum": {"episode_steps": 30}, "MountainCar": {"max_steps": 30},
              "Robot": {"cycle_ms": 100}}[env_id.split("/")[1].split("-")[0]]
    env = gym.make(env_id, **kwargs)
    cut = env.spec.max_episode_steps
    env.reset(seed=0)
    for t in range(1, cut + 1):
        _, _, term, trunc, _ = env.step(np.zeros(1))
        if term or trunc:
            break
    assert (t, trunc) == (cut, True)


def test_seeds_outside_32_bits_and_reset_options_are_refused():
    env = gym.make("acrl/Robot-v0")
    for bad in (2**32, 2**32 + 5, -1):
        with pytest.raises(ValueError, match=r"seed: must be in 0..2\*\*32 \(0 to 4294967295\), got"):
            env.reset(seed=bad)
    with pytest.raises(TypeError, match="seed: expected an integer"):
        env.reset(seed=1.5)
    a, _ = env.reset(seed=2**32 - 1)
    b, _ = env.reset(seed=np.uint32(2**32 - 1))
    assert a.tobytes() == b.tobytes()
    with pytest.raises(ValueError, match=r"options: robot takes no reset options, got \['x'\]"):
        env.reset(options={"x": 1})
    env.reset(options={})  # nothing asked, nothing refused


def test_rgb_array_frames_draw_the_state():
    env = gym.make("acrl/Pendulum-v0", render_mode="rgb_array")
    assert env.metadata["render_fps"] == 30
    env.reset(seed=0)
    core = env.unwrapped.core

    def rod(theta):
        core.set_observation([theta, 0.0])
        frame = env.render()
        assert frame.shape == (500, 500, 3) and frame.dtype == np.uint8
        ys, xs = np.nonzero(np.all(frame == (204, 77, 77), axis=-1))
        return xs.mean() - 250, 250 - ys.mean()  # the rod's centre, y up

    up, down, right = rod(0.0), rod(math.pi - 1e-9), rod(math.pi / 2)
    assert up[1] > 50 and abs(up[0]) < 2
    assert down[1] < -50 and abs(down[0]) < 2
    assert right[0] > 50 and abs(right[1]) < 2

    car = gym.make("acrl/MountainCar-v0", render_mode="rgb_array")
    car.reset(seed=0)

    def car_x(p):
        car.unwrapped.core.set_observation([p, 0.0])
        frame = car.render()
        assert frame.shape == (400, 600, 3)
        ys, xs = np.nonzero(np.all(frame == 0, axis=-1)[:, :590])  # the car, not the flag
        return xs.mean()

    # The car is drawn where its position maps to across the 600 pixels.
    for p in (-1.1, -0.5, 0.3):
        assert abs(car_x(p) - (p + 1.2) / 1.8 * 600) < 3
    plain = gym.make("acrl/Pendulum-v0")
    plain.reset(seed=0)
    assert plain.render() is None
    # ("human" through gym.make is Gymnasium's HumanRendering over rgb_array.)
    with pytest.raises(ValueError, match="render_mode: 'ansi' is not offered"):
        gym.make("acrl/Pendulum-v0", render_mode="ansi")
    with pytest.raises(ValueError, match="render_mode: 'rgb_array' is not offered .none for the robot"):
        gym.make("acrl/Robot-v0", render_mode="rgb_array")


def test_feature_lists_take_any_integer_type_and_refuse_repeats():
    agent = acrl.Agent("AC", alpha_v=0.1, alpha_u=0.01, n_features=10)
    ref = agent.policy([0, 1, 2])
    assert agent.policy(list(np.arange(3))) == ref
    assert agent.policy(np.arange(3, dtype=np.int32)) == ref
    assert agent.policy(np.arange(3, dtype=np.uint64)) == ref
    with pytest.raises(ValueError, match=r"x\[1\]: feature index 3 repeats x\[0\]"):
        agent.policy([3, 3])
    with pytest.raises(ValueError, match=r"x\[0\]: expected an integer feature index, got True"):
        agent.policy([True])
    with pytest.raises(ValueError, match=r"x\[0\]: expected an integer feature index, got 1.0"):
        agent.value(np.array([1.0]))
