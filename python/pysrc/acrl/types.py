"""The types of acrl's arguments and results, for annotations and type checkers.

acrl ships typed stubs (``acrl/_acrl.pyi``) and ``py.typed``: ``mypy --strict``
checks code that uses it, and a misspelt method (``agent.updat(...)``) or a
wrong argument (``precision="f16"``) is an error before anything runs. The
names here are what those stubs use, importable at run time too::

    from acrl.types import StepReport

    report: StepReport = agent.update((x, a, r, x_next))
    report["delta"]  # float; report["dleta"] is a type error

- string choices as ``Literal`` types: :data:`Task`, :data:`Precision`,
  :data:`Algorithm`, :data:`Setting`, :data:`SigmaScaling`, :data:`Contact`,
  :data:`TimeLimit`, :data:`TraceKind`, :data:`DivergenceCause`;
- the dicts the native module returns, whose keys are fixed, as
  ``TypedDict``\\ s: :class:`StepReport` (``Agent.update``),
  :data:`AgentConfig` (``Agent.config``), :class:`AgentKwargs`,
  :class:`Weights`, :class:`Traces` and :class:`StateDict`
  (``Agent.state_dict()``), :data:`ConformanceConfig` (what
  ``conformance``'s factory gets), :class:`RunResult` (``acrl.run``),
  :class:`SpecSummary` (``acrl.load_spec``), :class:`SweepTables`;
- what the functions accept: :data:`Features` (active feature indices),
  :data:`Scalar` (a number, or a NumPy array of one), :data:`PathLike`, and
  :class:`ConformanceAgent` (what ``conformance``'s factory returns).
"""

from __future__ import annotations

import os
from typing import Any, Dict, List, Literal, Mapping, Optional, Protocol, Sequence, SupportsFloat, \
    SupportsIndex, TypedDict, Union

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "Algorithm",
    "AgentConfig",
    "AgentKwargs",
    "ConformanceAgent",
    "ConformanceConfig",
    "Contact",
    "DivergenceCause",
    "Features",
    "FloatArray",
    "PathLike",
    "PolicyConfig",
    "Precision",
    "RunApplied",
    "RunDivergence",
    "RunEpisode",
    "RunResult",
    "Scalar",
    "Setting",
    "SigmaScaling",
    "SpecSummary",
    "StateDict",
    "StepReport",
    "SweepMeta",
    "SweepTables",
    "Task",
    "TimeLimit",
    "TraceKind",
    "Traces",
    "WeightArrays",
    "WeightSums",
    "Weights",
]

Task = Literal["pendulum", "mountain-car", "robot"]
"""The paper's tasks."""
Precision = Literal["f32", "f64"]
"""The arithmetic: ``"f64"`` (std math, RLPark's) or ``"f32"`` (detmath, the GPU's)."""
Algorithm = Literal["A", "AC", "AC-S", "INAC", "INAC-S"]
"""The paper's algorithms."""
Setting = Literal["average-reward", "starting-state"]
"""The two settings of the paper."""
SigmaScaling = Literal["none", "both", "mean"]
"""σ² scaling of the actor's updates (Section IV)."""
Contact = Literal["ground", "suspended"]
"""The robot's contact with the ground."""
TimeLimit = Literal["truncate", "terminate"]
"""What mountain car's cut is: a truncation (RLPark's) or a terminal state."""
TraceKind = Literal["agent", "env", "tiles"]
"""The kinds of acrl-trace."""
DivergenceCause = Literal["delta", "value", "mean", "log-sigma", "compatible-features",
                          "natural-gradient"]
"""What made the agent refuse a step (its divergence rule)."""

PathLike = Union[str, "os.PathLike[str]"]
"""A file or directory: a string or a path object."""
Features = Union[Sequence[SupportsIndex], NDArray[np.integer[Any]]]
"""Active feature indices, each in ``0..n_features`` and given once: a list (or
any sequence) of integers, or a NumPy integer array."""
Scalar = Union[SupportsFloat, NDArray[Any], Sequence[SupportsFloat]]
"""A number: a float or int, a NumPy scalar, or a NumPy array or sequence of
one entry (Gymnasium's actions of shape ``(1,)``)."""
FloatArray = NDArray[np.floating[Any]]
"""A NumPy array of the agent's precision: float32 or float64."""


class StepReport(TypedDict):
    """What :meth:`acrl.Agent.update` returns: ``v``, ``v_next``, ``mu``,
    ``sigma``, ``delta`` before the update, ``r_bar`` after it, and
    ``diverged`` (``None``, or the cause when the agent refused the step)."""

    v: float
    v_next: float
    mu: float
    sigma: float
    delta: float
    r_bar: float
    diverged: Optional[DivergenceCause]


class PolicyConfig(TypedDict):
    """The Gaussian policy's parameters (``AgentConfig["policy"]``)."""

    mean_offset: float
    sigma_scale: float
    sigma_epsilon: float
    sigma_min: float


AgentConfig = TypedDict("AgentConfig", {
    "algorithm": Algorithm,
    "sigma_scaling": SigmaScaling,
    "setting": Setting,
    "gamma": float,
    "lambda": float,
    "alpha_v": float,
    "alpha_u": float,
    "alpha_r": float,
    "alpha_w": float,
    "n_features": int,
    "policy": PolicyConfig,
    "trace_threshold": float,
})
"""``Agent.config``: the configuration as applied, with the trace header's
names (``lambda``, not ``lambda_``)."""


class AgentKwargs(TypedDict):
    """The keyword arguments that make an agent of a configuration
    (``StateDict["config"]``): ``acrl.Agent(**kwargs)``."""

    algorithm: Algorithm
    alpha_v: float
    alpha_u: float
    alpha_r: float
    alpha_w: float
    lambda_: float
    gamma: float
    setting: Setting
    n_features: int
    sigma_scaling: SigmaScaling
    precision: Precision
    mean_offset: float
    sigma_scale: float
    sigma_epsilon: float
    sigma_min: float
    trace_threshold: float


class WeightArrays(TypedDict):
    """The weight vectors, NumPy arrays in the agent's precision (copies)."""

    v: FloatArray
    u_mu: FloatArray
    u_sigma: FloatArray
    w_mu: FloatArray
    w_sigma: FloatArray


class Weights(WeightArrays):
    """``Agent.weights``: the weight vectors and r̄."""

    r_bar: float


class Traces(TypedDict):
    """``Agent.traces``: the eligibility traces (copies)."""

    e_v: FloatArray
    e_mu: FloatArray
    e_sigma: FloatArray


class StateDict(TypedDict):
    """``Agent.state_dict()``: everything that decides the agent's next steps
    (``format`` is ``"acrl.Agent/1"``)."""

    format: str
    config: AgentKwargs
    weights: WeightArrays
    r_bar: float
    traces: Traces
    diverged: Optional[DivergenceCause]


ConformanceConfig = TypedDict("ConformanceConfig", {
    "algorithm": Algorithm,
    "sigma_scaling": SigmaScaling,
    "setting": Setting,
    "gamma": float,
    "lambda": float,
    "alpha_v": float,
    "alpha_u": float,
    "alpha_r": float,
    "alpha_w": float,
    "n_features": int,
})
"""What :func:`acrl.conformance`'s factory is called with (step sizes as applied)."""


class ConformanceAgent(Protocol):
    """What :func:`acrl.conformance`'s factory returns: an agent whose ``step``
    takes the active features of s, the action, the reward, the active
    features of s′ (``None`` when s′ is terminal) and whether to clear the
    traces first, and returns a dict of what it computed (any of ``v``,
    ``mu``, ``sigma``, ``delta``, ``r_bar``, ``sum_v``, ``sum_u_mu``,
    ``sum_u_sigma``, ``sum_w``). Any parameter names will do."""

    def step(self, x: List[int], a: float, r: float, x_next: Optional[List[int]],
             episode_start: bool, /) -> Mapping[str, float]:
        """One learning step; returns what it computed."""
        ...

RunApplied = TypedDict("RunApplied", {
    "alpha_v": float,
    "alpha_u": float,
    "alpha_r": float,
    "alpha_w": float,
    "lambda": float,
    "gamma": float,
    "sigma_scaling": SigmaScaling,
    "setting": Setting,
})
"""``RunResult["applied"]``: the run's agent configuration as applied."""


class RunEpisode(TypedDict):
    """One episode of a run."""

    steps: int
    total_reward: float
    reached_terminal: bool


class RunDivergence(TypedDict):
    """The step a run's agent refused, and why."""

    step: int
    cause: DivergenceCause


class WeightSums(TypedDict):
    """The final weights' plain sums, and r̄."""

    v: float
    u_mu: float
    u_sigma: float
    w_mu: float
    w_sigma: float
    r_bar: float


class RunResult(TypedDict):
    """What :func:`acrl.run` returns (``acrl run``'s result, without files)."""

    task: Task
    algorithm: Algorithm
    precision: Precision
    seed: int
    run: int
    episode_steps: Optional[int]
    applied: RunApplied
    steps: int
    episodes: List[RunEpisode]
    reward_bins: List[float]
    diverged: Optional[RunDivergence]
    fingerprint: str
    weight_sums: WeightSums


class _SpecSummaryRequired(TypedDict):
    task: Task
    algorithms: List[Algorithm]
    runs: int
    seed: int
    precision: Precision
    bin_steps: Optional[int]
    configs: int
    instances: int


class SpecSummary(_SpecSummaryRequired, total=False):
    """What :func:`acrl.load_spec` returns; the run length is ``steps`` or
    ``episodes``, whichever the spec gives."""

    steps: int
    episodes: int


class SweepMeta(TypedDict):
    """A finished sweep's task and scoring (``Sweep.meta``)."""

    task: Task
    point: str
    score: str
    planned_points: int
    worst: float
    bin_steps: Optional[int]
    runs_per_config: int
    spec: str


class SweepTables(TypedDict):
    """The native ``sweep_tables``' result: each table as columns
    (name → values), and the meta data."""

    configs: Dict[str, List[Any]]
    runs: Dict[str, List[Any]]
    curves: Dict[str, List[Any]]
    best: Dict[str, List[Any]]
    meta: SweepMeta
