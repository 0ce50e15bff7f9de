"""The vector environments (acrl.vector.AcrlVectorEnv): bit for bit N single
AcrlEnv inside Gymnasium's own SyncVectorEnv, stepped with the same actions,
across autoresets (the pendulum's truncations, mountain car's goal and cut,
the robot's target and 20 s cut), seeds, masked resets and features; the
registration; bad actions and seeds refused with messages naming them.

(Gymnasium has no checker for vector environments, as ``check_env`` is for
single ones: the comparison with ``SyncVectorEnv`` is the check.)
"""

import threading
import time

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode, SyncVectorEnv

import acrl
from acrl.vector import AcrlVectorEnv

IDS = sorted(acrl.envs.IDS)


def sync(env_id, n, **kwargs):
    """N single AcrlEnv (no wrappers) in Gymnasium's SyncVectorEnv: the reference."""
    return SyncVectorEnv([lambda: acrl.make_env(env_id, **kwargs) for _ in range(n)])


def assert_bits(got, want, what):
    """Same type, keys, dtypes, shapes and bytes (bit for bit), recursively."""
    if isinstance(want, dict):
        assert isinstance(got, dict), what
        assert list(got) == list(want), f"{what}: keys {list(got)} != {list(want)}"
        for k in want:
            assert_bits(got[k], want[k], f"{what}[{k!r}]")
    elif isinstance(want, tuple):
        assert isinstance(got, tuple) and len(got) == len(want), what
        for k, (g, w) in enumerate(zip(got, want)):
            assert_bits(g, w, f"{what}[{k}]")
    else:
        assert isinstance(got, np.ndarray) and isinstance(want, np.ndarray), what
        assert (got.dtype, got.shape) == (want.dtype, want.shape), \
            f"{what}: {got.dtype}{got.shape} != {want.dtype}{want.shape}"
        assert got.tobytes() == want.tobytes(), f"{what}: differs\n{got}\n{want}"


def drive(vec, ref, policy, steps, *, resets=None):
    """Steps `vec` and `ref` with the same actions `policy(t, obs)` for
    `steps` steps, comparing every result bit for bit; `resets` maps a step
    number to `reset`'s keyword arguments, done before that step. Returns
    the number of terminated and truncated instance-steps and of autoresets."""
    resets = resets or {}
    ends = {"terminated": 0, "truncated": 0, "autoresets": 0}
    obs = None
    done = None
    for t in range(steps):
        if t in resets or obs is None:
            kw = resets.get(t, {"seed": 11})
            want = ref.reset(**{k: (v.copy() if isinstance(v, dict) else v) for k, v in kw.items()})
            got = vec.reset(**kw)
            assert_bits(got, want, f"reset before step {t}")
            obs = want[0]
            if "options" in kw:  # a masked reset keeps the others' autoresets
                done = np.where(kw["options"]["reset_mask"], False, done)
            else:
                done = np.zeros(vec.num_envs, dtype=bool)
        a = policy(t, obs)
        want = ref.step(a)
        got = vec.step(a)
        assert_bits(got, want, f"step {t}")
        obs, _, term, trunc, _ = want
        # An autoreset step: the start state, reward 0, neither flag.
        auto = done
        ends["autoresets"] += int(auto.sum())
        assert not (term[auto] | trunc[auto]).any() and (want[1][auto] == 0).all()
        ends["terminated"] += int(term.sum())
        ends["truncated"] += int(trunc.sum())
        done = term | trunc
    return ends


def random_actions(n, scale, dtype, seed=0):
    rng = np.random.default_rng(seed)
    return lambda t, obs: (rng.normal(size=(n, 1)) * scale).astype(dtype)


@pytest.mark.parametrize("env_id", ["acrl/Pendulum-v0", "acrl/Pendulum-f32-v0"])
def test_the_pendulum_is_n_single_envs_across_its_truncations(env_id):
    n = 5
    dtype = np.float32 if "f32" in env_id else np.float64
    vec = gym.make_vec(env_id, num_envs=n, features=True, episode_steps=7)
    ref = sync(env_id, n, features=True, episode_steps=7)
    ends = drive(vec, ref, random_actions(n, 4.0, dtype), 50)
    # Cut at steps 7, 15, 23, ... (each autoreset step is a step of no episode).
    assert ends == {"terminated": 0, "truncated": 6 * n, "autoresets": 6 * n}
    # The default episode is AcrlEnv's (1,000 steps), not the paper's endless one.
    vec = gym.make_vec(env_id, num_envs=2)
    ref = sync(env_id, 2)
    assert drive(vec, ref, random_actions(2, 1.0, dtype), 1002)["truncated"] == 2


def car_policy(n, dtype, seed=0):
    """Even instances bang-bang with the velocity (they reach the goal), odd
    ones random throttle past the limits (they are cut)."""
    rng = np.random.default_rng(seed)

    def policy(t, obs):
        bang = np.where(obs[:, 1] >= 0, 1.0, -1.0)
        noise = rng.normal(size=n) * 3.0
        return np.where(np.arange(n) % 2 == 0, bang, noise).astype(dtype)[:, None]

    return policy


@pytest.mark.parametrize("env_id", ["acrl/MountainCar-v0", "acrl/MountainCar-f32-v0"])
@pytest.mark.parametrize("time_limit", ["truncate", "terminate"])
def test_mountain_car_is_n_single_envs_across_goals_and_cuts(env_id, time_limit):
    n = 6
    dtype = np.float32 if "f32" in env_id else np.float64
    kw = dict(features=True, max_steps=200, time_limit=time_limit)
    vec = gym.make_vec(env_id, num_envs=n, **kw)
    ref = sync(env_id, n, **kw)
    ends = drive(vec, ref, car_policy(n, dtype), 700)
    # Both kinds of end happened, and autoresets after them.
    if time_limit == "truncate":
        assert ends["terminated"] >= 3 and ends["truncated"] >= 3, ends
    else:
        assert ends["terminated"] >= 6 and ends["truncated"] == 0, ends
    assert ends["autoresets"] >= 6


@pytest.mark.parametrize("env_id", ["acrl/Robot-v0", "acrl/Robot-f32-v0"])
def test_the_robot_is_n_single_envs_with_its_keyed_noise(env_id):
    n = 4
    dtype = np.float32 if "f32" in env_id else np.float64
    # 200 ms cycles: the 20 s cut at 100 steps. Full command reaches the
    # target; none never does.
    vec = gym.make_vec(env_id, num_envs=n, features=True, cycle_ms=200, run=3)
    ref = sync(env_id, n, features=True, cycle_ms=200, run=3)
    rng = np.random.default_rng(1)

    def policy(t, obs):
        full = np.where(np.arange(n) < 2, 100.0, 0.0)
        return (full + rng.normal(size=n) * 5.0).astype(dtype)[:, None]

    ends = drive(vec, ref, policy, 260, resets={150: {"seed": [7, None, 9, None]}})
    assert ends["terminated"] >= 2 and ends["truncated"] >= 2, ends
    # The noise is keyed by the seed: instances of different seeds differ.
    vec.reset(seed=0)
    o = vec.step(np.full((n, 1), 50.0, dtype))[0]
    assert len({row.tobytes() for row in o}) == n
    # The contact switch reaches every instance, as SyncVectorEnv.call's
    # does (and changes what they do).
    ground = gym.make_vec(env_id, num_envs=n, cycle_ms=200, run=3)
    for env in [vec, ref, ground]:
        env.reset(seed=2)
    vec.unwrapped.set_contact("suspended")
    ref.call("set_contact", "suspended")
    a = np.full((n, 1), 60.0, dtype)
    for t in range(3):
        got, want, other = vec.step(a), ref.step(a), ground.step(a)
        assert_bits(got, want, f"suspended, step {t}")
    assert all(got[0][i].tobytes() != other[0][i].tobytes() for i in range(n))


def test_seeds_masked_resets_and_the_step_counter_follow_sync_vector_env():
    env_id = "acrl/Robot-v0"  # the robot's noise depends on the key
    n = 3
    vec = gym.make_vec(env_id, num_envs=n, features=True, cycle_ms=1000)
    ref = sync(env_id, n, features=True, cycle_ms=1000)
    policy = random_actions(n, 60.0, np.float64, seed=4)
    mask = np.array([True, False, True])
    resets = {
        0: {"seed": 2**32 - 3},  # the last seeds there are: 2**32-3+2
        9: {},  # no seed: every key kept, counters go on
        16: {"seed": [None, 5, 6]},
        19: {"options": {"reset_mask": mask}},  # instance 1 not reset
        21: {"seed": 8, "options": {"reset_mask": ~mask}},
        37: {"seed": 8, "options": {"reset_mask": np.array([False, False, True])}},
    }
    drive(vec, ref, policy, 45, resets=resets)


def test_every_id_registers_its_vector_entry_point():
    for env_id in IDS:
        vec = gym.make_vec(env_id, num_envs=3)
        assert isinstance(vec, AcrlVectorEnv), env_id
        assert vec.spec.id == env_id and vec.num_envs == 3
        assert vec.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
        ref = gym.make_vec(env_id, num_envs=3, vectorization_mode="sync")
        assert isinstance(ref, SyncVectorEnv)
        assert vec.single_observation_space == ref.single_observation_space
        assert vec.single_action_space == ref.single_action_space
        assert vec.observation_space == ref.observation_space
        assert vec.action_space == ref.action_space
        explicit = gym.make_vec(env_id, num_envs=3, vectorization_mode="vector_entry_point")
        assert isinstance(explicit, AcrlVectorEnv)
        # The registered kwargs reach the vector: the ids' precision.
        assert drive(vec, ref, lambda t, obs: ref.action_space.sample(), 3) is not None


def test_results_are_fresh_writable_arrays():
    vec = gym.make_vec("acrl/MountainCar-v0", num_envs=2, features=True)
    obs, info = vec.reset(seed=0)
    obs2, r, term, trunc, info2 = vec.step(np.zeros((2, 1)))
    for arr in [obs, obs2, r, term, trunc, info["t"], info2["features"], info2["_t"]]:
        assert arr.flags.writeable
    obs2[:] = 99.0
    info2["features"][:] = -1
    obs3, *_ , info3 = vec.step(np.zeros((2, 1)))
    assert obs3[0, 0] < 0.6 and (info3["features"] >= 0).all()


def test_bad_actions_are_refused_with_messages_and_leave_the_envs_untouched():
    n = 4
    vec = gym.make_vec("acrl/Pendulum-v0", num_envs=n)
    ref = sync("acrl/Pendulum-v0", n)
    vec.reset(seed=1), ref.reset(seed=1)
    bad = [
        (np.zeros((n, 2)), r"actions: expected shape \(4, 1\), one action for each of the 4 "
                           r"environments \(or \(4,\)\), got shape \(4, 2\)"),
        (np.zeros((n + 1, 1)), r"got shape \(5, 1\)"),
        (np.zeros((1, n)), r"got shape \(1, 4\)"),
        (np.zeros(()), r"got shape \(\)"),
        ([0.0, 1.0], r"got shape \(2,\)"),
        (np.array([["a"]] * n), r"actions: expected numbers, got an array of dtype <U1"),
        (np.ones((n, 1), dtype=bool), r"actions: expected numbers, got an array of dtype bool"),
        (np.array([[0.0], [1.0], [np.nan], [0.0]]), r"actions\[2\]: must be finite, got NaN"),
        (np.array([0.0, np.inf, 1.0, 0.0]), r"actions\[1\]: must be finite, got inf"),
    ]
    for a, message in bad:
        with pytest.raises(ValueError, match=message):
            vec.step(a)
    # Nothing stepped: still bit for bit the reference; (N,) is accepted.
    a = np.array([0.5, -3.0, 2.0, 1.0])
    assert_bits(vec.step(a), ref.step(a), "after the refused steps")
    # The core refuses a buffer of the wrong length with its own message.
    with pytest.raises(ValueError, match=r"actions: 8 bytes, expected 32 \(one float64 for each of the 4"):
        vec.unwrapped.core.step(np.zeros(1).tobytes())


def test_bad_seeds_and_arguments_are_refused_with_messages():
    vec = gym.make_vec("acrl/Pendulum-v0", num_envs=3)
    bad = [
        (dict(seed=-1), r"seed: instance 0's seed \(seed \+ 0\): must be in 0..2\*\*32 "
                        r"\(0 to 4294967295\), got -1"),
        (dict(seed=2**32 - 2), r"instance 2's seed \(seed \+ 2\): must be in 0..2\*\*32 "
                               r"\(0 to 4294967295\), got 4294967296"),
        (dict(seed=[0, 2**40, None]), r"seed\[1\]: must be in 0..2\*\*32 \(0 to 4294967295\), got 1099511627776"),
        (dict(seed=[0, 1.5, None]), r"seed\[1\]: expected an integer or None, got 1.5 \(float\)"),
        (dict(seed=[0, 1]), r"length must match num_envs=3 but got length=2"),
        (dict(seed="12"), r"seed: expected None, an integer or a list of 3, got '12' \(str\)"),
        (dict(seed=1.0), r"seed: expected None, an integer or a list of 3, got 1.0 \(float\)"),
    ]
    for kw, message in bad:
        with pytest.raises(ValueError, match=message):
            vec.reset(**kw)
    with pytest.raises(TypeError, match=r"reset_mask'\]` must have `dtype=np.bool_`"):
        vec.reset(options={"reset_mask": np.ones(3, dtype=int)})
    with pytest.raises(ValueError, match=r"must have shape `\(3,\)`"):
        vec.reset(options={"reset_mask": np.ones(2, dtype=bool)})
    args = [
        (dict(num_envs=0), r"num_envs: must be an integer of at least 1, got 0"),
        (dict(num_envs=2.0), r"num_envs: must be an integer of at least 1, got 2.0"),
        (dict(num_envs=2, render_mode="human"), r"render_mode: the vector environment renders nothing"),
        (dict(num_envs=2, run=2**32), r"run: must be in 0..2\*\*32 \(0 to 4294967295\), got 4294967296"),
        (dict(num_envs=2, episode_steps=0), r"episode_steps: must be at least 1, got 0"),
    ]
    for kw, message in args:
        with pytest.raises(ValueError, match=message):
            gym.make_vec("acrl/Pendulum-v0", **kw)
    with pytest.raises(ValueError, match=r"task: expected \"pendulum\", \"mountain-car\" or \"robot\""):
        AcrlVectorEnv(2, "cartpole")
    with pytest.raises(ValueError, match=r"num_envs: must be at least 1, got 0"):
        acrl._acrl.VecEnv(0, "pendulum")
    with pytest.raises(ValueError, match=r"run: must be in 0..2\*\*32 \(0 to 4294967295\), got -1"):
        acrl._acrl.VecEnv(1, "pendulum", run=-1)
    with pytest.raises(ValueError, match=r"set_contact: applies to the robot only, not the pendulum"):
        vec.unwrapped.set_contact("ground")
    with pytest.raises(ValueError, match=r"contact: expected \"ground\" or \"suspended\""):
        gym.make_vec("acrl/Robot-v0", num_envs=2).unwrapped.set_contact("air")


def test_stepping_releases_the_gil():
    """While one thread steps a batch (about 0.1 s a step), another runs
    Python: its longest pause is well under one step (with the GIL held
    through the step, it would be the whole step)."""
    vec = AcrlVectorEnv(1000, "robot", cycle_ms=1000)  # 10,000 fine steps each
    vec.reset(seed=0)
    a = np.zeros((vec.num_envs, 1))  # never the target: no (short) autoreset steps
    started = time.perf_counter()
    vec.step(a)
    one = time.perf_counter() - started
    done = threading.Event()

    def stepper():
        for _ in range(5):
            vec.step(a)
        done.set()

    thread = threading.Thread(target=stepper)
    longest, last = 0.0, time.perf_counter()
    thread.start()
    while not done.is_set():
        now = time.perf_counter()
        longest, last = max(longest, now - last), now
    thread.join()
    assert longest < 0.5 * one, f"the other thread paused {longest:.3f} s; one step takes {one:.3f} s"
