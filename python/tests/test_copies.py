"""Copies and saved state: deepcopy and pickle of environments (wrapped or
not) and agents continue bit for bit as the originals do; state_dict,
load_state_dict and .npz files hold an agent's whole state."""

import copy
import pickle

import gymnasium as gym
import numpy as np
import pytest

import acrl

IDS = sorted(acrl.envs.IDS)


def actions(k, seed=3):
    return np.random.default_rng(seed).uniform(-3.0, 3.0, size=k)


def roll(env, acts):
    """Each step's (obs bits, reward, terminated, truncated, features), resetting at episode ends."""
    out = []
    for a in acts:
        obs, r, term, trunc, info = env.step(np.array([a], dtype=env.action_space.dtype))
        out.append((obs.tobytes(), r, term, trunc, info["features"].tobytes()))
        if term or trunc:
            obs, info = env.reset()
            out.append(("reset", obs.tobytes()))
    return out


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize("how", ["deepcopy", "pickle"])
def test_an_env_copy_continues_exactly_as_the_original(env_id, how):
    kwargs = {"max_steps": 150} if "MountainCar" in env_id else {}
    if "Pendulum" in env_id:
        kwargs["episode_steps"] = 120
    if "Robot" in env_id:
        kwargs["cycle_ms"] = 100  # episodes of 200 cycles
    env = gym.make(env_id, features=True, **kwargs)
    env.reset(seed=11)
    roll(env, actions(333))  # past at least one reset
    twin = copy.deepcopy(env) if how == "deepcopy" else pickle.loads(pickle.dumps(env))
    later = actions(400, seed=5)
    assert roll(twin, later) == roll(env, later)


def test_an_env_pickle_holds_set_observation_contact_and_key():
    env = acrl.Env("robot", "f64", cycle_ms=10)
    env.set_key(7, 2, 0)
    env.reset()
    for a in actions(30):
        env.step(a)
    env.set_contact("suspended")
    env.set_observation(env.observation())
    env.set_key(9, 2, 1000)
    twin = pickle.loads(pickle.dumps(env))
    assert twin.t == env.t == 1000
    for a in actions(200, seed=8):
        assert twin.step(a) == env.step(a)
    with pytest.raises(ValueError, match="not a pickle of acrl.Env"):
        acrl.Env._from_state(("something else", {}, (0, 0, 0, False), []))


def fed(agent, steps=300, seed=1):
    rng = np.random.default_rng(seed)
    for _ in range(steps):
        x = rng.choice(agent.n_features, size=5, replace=False)
        xn = rng.choice(agent.n_features, size=5, replace=False)
        agent.update((x, float(rng.normal()), float(rng.normal()), xn))
    return agent


@pytest.mark.parametrize("precision", ["f32", "f64"])
@pytest.mark.parametrize("algorithm", ["AC", "AC-S", "INAC-S"])
@pytest.mark.parametrize("how", ["deepcopy", "pickle", "state_dict", "npz"])
def test_an_agent_copy_continues_exactly_as_the_original(precision, algorithm, how, tmp_path):
    agent = fed(acrl.Agent(algorithm, alpha_v=0.1 / 5, alpha_u=0.01 / 5, alpha_r=0.01, tau=4,
                           n_features=40, precision=precision))
    assert any(np.any(t != 0) for t in agent.traces.values()), "traces to carry over"
    if how == "deepcopy":
        twin = copy.deepcopy(agent)
    elif how == "pickle":
        twin = pickle.loads(pickle.dumps(agent))
    elif how == "state_dict":
        twin = acrl.Agent.from_state_dict(agent.state_dict())
    else:
        twin = acrl.Agent.load(agent.save(tmp_path / "agent"))
    assert repr(twin) == repr(agent)
    fed(agent, seed=2)
    fed(twin, seed=2)
    assert twin.fingerprint() == agent.fingerprint()
    for k, v in agent.traces.items():
        assert twin.traces[k].tobytes() == v.tobytes()
    assert twin.sums() == agent.sums()


def test_a_copy_is_independent_and_a_state_dict_holds_copies():
    agent = fed(acrl.Agent("AC", alpha_v=0.01, alpha_u=0.001, n_features=40))
    state = agent.state_dict()
    before = state["weights"]["v"].copy()
    twin = copy.deepcopy(agent)
    fed(agent, seed=9)
    assert twin.fingerprint() != agent.fingerprint()
    assert state["weights"]["v"].tobytes() == before.tobytes()
    assert state["format"] == "acrl.Agent/1" and state["weights"]["v"].dtype == np.float64


def test_load_state_dict_restores_and_refuses_another_configuration():
    agent = fed(acrl.Agent("AC-S", alpha_v=0.01, alpha_u=0.001, n_features=40))
    saved = agent.state_dict()
    fresh = acrl.Agent("AC-S", alpha_v=0.01, alpha_u=0.001, n_features=40)
    fresh.load_state_dict(saved)
    assert fresh.fingerprint() == agent.fingerprint()
    other = acrl.Agent("AC-S", alpha_v=0.02, alpha_u=0.001, n_features=40)
    with pytest.raises(ValueError, match=r"another configuration \(alpha_v: 0.02 here, 0.01 in the state"):
        other.load_state_dict(saved)
    bad = dict(saved, weights=dict(saved["weights"], v=saved["weights"]["v"][:-1]))
    with pytest.raises(ValueError, match="weights.v has 39 entries, the agent 40 features"):
        fresh.load_state_dict(bad)
    # A refused state leaves the agent as it was.
    assert fresh.fingerprint() == agent.fingerprint()
    with pytest.raises(ValueError, match="expected .acrl.Agent/1."):
        fresh.load_state_dict({"format": "nope"})
    f32 = acrl.Agent("AC-S", alpha_v=0.01, alpha_u=0.001, n_features=40, precision="f32")
    bad = f32.state_dict()
    bad["weights"]["v"] = bad["weights"]["v"].astype(np.float64) + 1e-12
    with pytest.raises(ValueError, match=r"weights.v\[0\] = .* is not an f32 value"):
        f32.load_state_dict(bad)


def test_a_diverged_agent_stays_diverged_through_a_copy():
    agent = acrl.Agent("AC", alpha_v=50.0, alpha_u=50.0, n_features=10)
    for k in range(200):
        agent.update(([k % 10, (k + 3) % 10], 1.0, 100.0, [(k + 1) % 10]))
    assert agent.diverged is not None
    twin = pickle.loads(pickle.dumps(agent))
    assert twin.diverged == agent.diverged and "diverged" in repr(twin)


def test_a_file_that_is_not_an_agent_archive_is_refused(tmp_path):
    np.savez(tmp_path / "other.npz", a=np.zeros(3))
    with pytest.raises(ValueError, match="not an acrl.Agent state archive .missing config"):
        acrl.Agent.load(tmp_path / "other.npz")
