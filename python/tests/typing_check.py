"""Typed use of acrl's API, which ``mypy --strict`` must pass (scripts/test.sh runs it
on this file and the examples, against the installed package): every name, argument
and result here is checked against the stubs (``acrl/_acrl.pyi``) and the package's
annotations. test_typing.py runs it too, and checks what it returns against the
types the stubs claim; and shows that a misspelt name here (``agent.updat``) is an
error to mypy.
"""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Tuple

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

import acrl
from acrl.types import (
    AgentConfig,
    ConformanceConfig,
    DivergenceCause,
    Precision,
    RunResult,
    Setting,
    SpecSummary,
    StateDict,
    StepReport,
    SweepTables,
    Task,
    Traces,
    Weights,
)

SPEC = """\
task = "pendulum"
algorithms = ["AC"]
runs = 1
seed = 1
precision = "f64"

[length]
steps = 1000

[grid]
alpha_v = [0.1]
alpha_u = [0.005]
alpha_r = [0.001]
tau = [4]

[record]
bin_steps = 500
"""


class ZeroAgent:
    """A conformance agent whose value is always 0 (it departs where the
    reference's is not)."""

    def __init__(self, config: ConformanceConfig) -> None:
        self.n = config["n_features"]

    def step(self, x: List[int], a: float, r: float, x_next: Optional[List[int]],
             episode_start: bool) -> Dict[str, float]:
        return {"v": 0.0}


def agent_and_env() -> Tuple[StepReport, AgentConfig, StateDict, Weights, Traces]:
    """The reference agent on the Gymnasium pendulum for a few steps."""
    env = gym.make("acrl/Pendulum-v0", features=True)
    core = env.unwrapped
    assert isinstance(core, acrl.AcrlEnv)
    k = core.n_active
    agent = acrl.Agent("AC-S", alpha_v=0.1 / k, alpha_u=0.005 / k, alpha_r=0.001 / k, tau=4,
                       n_features=core.n_features, precision="f64")
    _, info = env.reset(seed=1)
    x: NDArray[np.int64] = info["features"]
    report: Optional[StepReport] = None
    for t in range(5):
        a = agent.sample(x, seed=1, run=0, t=t)
        _, r, terminated, truncated, info = env.step(np.array([a]))
        x_next: Optional[NDArray[np.int64]] = None if terminated else info["features"]
        report = agent.update(acrl.Transition(x, a, float(r), x_next))
        assert x_next is not None
        x = x_next
    assert report is not None
    delta: float = report["delta"]
    mu, sigma = agent.policy(x)
    assert sigma > 0 and np.isfinite(mu + delta)
    state = agent.state_dict()
    copy = acrl.Agent.from_state_dict(state)
    copy.load_state_dict(state)
    assert copy.fingerprint() == agent.fingerprint()
    with tempfile.TemporaryDirectory() as d:
        saved = agent.save(Path(d) / "agent")
        assert acrl.Agent.load(saved).fingerprint() == agent.fingerprint()
    return report, agent.config, state, agent.weights, agent.traces


def native_env() -> Tuple[List[float], float, bool, bool]:
    """``acrl.Env`` directly."""
    env = acrl.Env("mountain-car", "f32", max_steps=10, time_limit="terminate")
    env.set_key(1, 0, 0)
    env.reset()
    features: NDArray[np.int64] = env.features_of(env.observation())
    assert features.shape == (env.n_active,)
    lo, hi = env.action_range()
    return env.step(hi - lo)


def agent_parts() -> Tuple[Tuple[float, float, float, float, float, float], Tuple[float, float],
                          float, float, str, Optional[DivergenceCause], int, Precision]:
    """Every other result of ``acrl.Agent``, after a diverging step."""
    agent = acrl.Agent("AC", alpha_u=1e6, alpha_v=1e6, n_features=3, precision="f32")
    for _ in range(3):
        agent.update({"x": [0, 2], "a": 100.0, "r": 1e30, "x_next": [1]})
    agent.begin_episode()
    return (agent.sums(), agent.policy([0]), agent.value(np.array([1, 2])),
            agent.sample([0], seed=1, run=2, t=3), agent.fingerprint(), agent.diverged,
            agent.n_features, agent.precision)


def env_parts() -> Tuple[Task, Precision, Setting, Optional[int], Optional[int], int, int, int,
                         List[Tuple[float, float]], Tuple[float, float]]:
    """``acrl.Env``'s getters and descriptions."""
    env = acrl.Env("robot", cycle_ms=20, contact="suspended")
    env.set_contact("ground")
    env.step(np.array([1.0]))
    return (env.task, env.precision, env.setting(), env.max_episode_steps,
            acrl.Env("pendulum").max_episode_steps, env.n_features, env.n_active, env.t,
            env.observation_ranges(), env.action_range())


def raw_vector_env() -> Tuple[int, Task, Precision, bool, int, int, List[bool],
                              Tuple[bytearray, bytearray, Optional[bytearray]],
                              Tuple[bytearray, bytearray, bytearray, bytearray, bytearray,
                                    Optional[bytearray]]]:
    """``acrl._acrl.VecEnv``, the byte buffers AcrlVectorEnv reads."""
    core = acrl._acrl.VecEnv(2, "mountain-car", features=False, time_limit="truncate")
    reset = core.reset([1, None], mask=[True, True])
    step = core.step(np.zeros(2).tobytes())
    return (core.num_envs, core.task, core.precision, core.features, core.obs_dim,
            core.n_active, core.autoreset(), reset, step)


def vector_env() -> NDArray[np.floating[Any]]:
    """N pendulums stepped together."""
    envs = acrl.AcrlVectorEnv(4, "pendulum", "f32", features=True)
    obs, infos = envs.reset(seed=[1, 2, None, 4])
    obs, rewards, terminations, truncations, infos = envs.step(np.zeros((4, 1)))
    assert rewards.dtype == np.float64 and not terminations.any()
    return obs


def trace_and_crosscheck(directory: Path) -> acrl.CrosscheckResult:
    """An env trace written and cross-checked."""
    env = acrl.Env("pendulum")
    path = directory / "env.jsonl"
    with acrl.TraceWriter(path, "env", env="acrl/Pendulum-v0") as trace:
        obs = env.reset()
        obs_next, r, terminal, _ = env.step(0.5)
        trace.step(obs=obs, a=0.5, r=r, obs_next=obs_next, terminal=terminal)
    written: Path = trace.path
    assert trace.steps == 1 and written == path
    return acrl.crosscheck(written, replays=2)


def conformance() -> acrl.ConformanceResult:
    """A Python agent through two short cases."""
    return acrl.conformance(ZeroAgent, cases=2, steps=5)


def runs_and_sweeps(directory: Path) -> Tuple[RunResult, RunResult, SpecSummary, SweepTables,
                                               acrl.Sweep]:
    """``acrl.run`` (in episodes, and diverging), ``acrl.load_spec``, ``acrl.sweep``
    and ``acrl.read_sweep``."""
    result = acrl.run(steps=1000, bin_steps=500, episode_steps=500, algorithm="AC", alpha_v=0.1,
                      rlpark=False)
    assert len(result["episodes"]) == 2
    diverging = acrl.run(steps=2000, bin_steps=500, algorithm="AC", alpha_v=1000, alpha_u=1000)
    assert diverging["diverged"] is not None
    spec = directory / "tiny.toml"
    spec.write_text(SPEC)
    summary = acrl.load_spec(spec)
    out: Path = acrl.sweep(spec, directory / "out", threads=1)
    assert isinstance(out, Path)
    tables = acrl._acrl.sweep_tables(out)
    return result, diverging, summary, tables, acrl.read_sweep(out)


def errors() -> List[str]:
    """The exceptions are ValueErrors."""
    messages: List[str] = []
    try:
        acrl.load_spec("no-such-spec.toml")
    except (acrl.SpecError, OSError) as e:
        messages.append(str(e))
    try:
        acrl.crosscheck("no-such-trace.jsonl")
    except acrl.TraceFormatError as e:
        messages.append(str(e))
    except OSError as e:
        messages.append(str(e))
    return messages


def noise() -> float:
    return acrl.action_noise(1, 0, 0, "f32")


def everything(directory: Path) -> Mapping[str, object]:
    """Every part above, by name (test_typing.py checks their types)."""
    return {
        "agent_and_env": agent_and_env(),
        "native_env": native_env(),
        "agent_parts": agent_parts(),
        "env_parts": env_parts(),
        "raw_vector_env": raw_vector_env(),
        "vector_env": vector_env(),
        "trace_and_crosscheck": trace_and_crosscheck(directory),
        "conformance": conformance(),
        "runs_and_sweeps": runs_and_sweeps(directory),
        "errors": errors(),
        "noise": noise(),
    }


if __name__ == "__main__":
    with tempfile.TemporaryDirectory() as d:
        for name, value in everything(Path(d)).items():
            print(name, type(value).__name__)
