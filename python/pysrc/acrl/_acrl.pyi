# Typed stubs of the native module acrl._acrl (python/src/*.rs, PyO3).
# Checked against the built module by `python -m mypy.stubtest acrl`
# (scripts/test.sh): a method, argument or default that differs fails it.
# The named types (Literal choices, TypedDicts) are acrl.types', which exist
# at run time too.

from pathlib import Path
from typing import Any, Callable, Literal, Mapping, Optional, Protocol, Sequence, Union, final

import numpy as np
from numpy.typing import NDArray

from acrl.types import (
    Algorithm,
    AgentConfig,
    ConformanceAgent,
    ConformanceConfig,
    Contact,
    DivergenceCause,
    Features,
    PathLike,
    Precision,
    RunResult,
    Scalar,
    Setting,
    SigmaScaling,
    SpecSummary,
    StateDict,
    StepReport,
    SweepTables,
    Task,
    TimeLimit,
    TraceKind,
    Traces,
    Weights,
)

__all__ = [
    "TraceFormatError",
    "SpecError",
    "__version__",
    "Env",
    "VecEnv",
    "Agent",
    "TraceWriter",
    "crosscheck",
    "conformance",
    "action_noise",
    "sweep_tables",
    "sweep",
    "run",
    "load_spec",
]

__version__: str

class TraceFormatError(ValueError):
    """A malformed acrl-trace file or line: the message is `FILE:LINE: reason`."""

class SpecError(ValueError):
    """A sweep spec, flag or results directory the `acrl` command would refuse."""

class _TransitionLike(Protocol):
    """An object with the transition's four attributes."""

    @property
    def x(self) -> Features: ...
    @property
    def a(self) -> Scalar: ...
    @property
    def r(self) -> Scalar: ...
    @property
    def x_next(self) -> Optional[Features]: ...

_Transition = Union[
    tuple[Features, Scalar, Scalar, Optional[Features]],
    Mapping[str, Any],
    _TransitionLike,
]

@final
class Env:
    def __new__(
        cls,
        task: Task,
        precision: Precision = "f64",
        *,
        episode_steps: Optional[int] = None,
        max_steps: int = 5000,
        time_limit: TimeLimit = "truncate",
        cycle_ms: int = 10,
        contact: Contact = "ground",
    ) -> Env: ...
    def __copy__(self) -> Env: ...
    def __deepcopy__(self, _memo: dict[int, Any]) -> Env: ...
    def __reduce__(self) -> tuple[Callable[[tuple[Any, ...]], Env], tuple[tuple[Any, ...]]]: ...
    @staticmethod
    def _from_state(state: tuple[Any, ...]) -> Env: ...
    @property
    def task(self) -> Task: ...
    @property
    def precision(self) -> Precision: ...
    def observation_ranges(self) -> list[tuple[float, float]]: ...
    def action_range(self) -> tuple[float, float]: ...
    def setting(self) -> Setting: ...
    @property
    def max_episode_steps(self) -> Optional[int]: ...
    @property
    def n_features(self) -> int: ...
    @property
    def n_active(self) -> int: ...
    def set_key(self, seed: int, run: int, t: int) -> None: ...
    @property
    def t(self) -> int: ...
    def reset(self) -> list[float]: ...
    def observation(self) -> list[float]: ...
    def features(self) -> NDArray[np.int64]: ...
    def features_of(self, obs: Union[Sequence[Scalar], NDArray[Any]]) -> NDArray[np.int64]: ...
    def step(self, a: Scalar) -> tuple[list[float], float, bool, bool]: ...
    def set_observation(self, obs: Union[Sequence[Scalar], NDArray[Any]]) -> None: ...
    def set_contact(self, contact: Contact) -> None: ...

@final
class VecEnv:
    def __new__(
        cls,
        num_envs: int,
        task: Task,
        precision: Precision = "f64",
        *,
        features: bool = False,
        episode_steps: Optional[int] = None,
        max_steps: int = 5000,
        time_limit: TimeLimit = "truncate",
        cycle_ms: int = 10,
        contact: Contact = "ground",
        run: int = 0,
    ) -> VecEnv: ...
    @property
    def num_envs(self) -> int: ...
    @property
    def task(self) -> Task: ...
    @property
    def precision(self) -> Precision: ...
    @property
    def features(self) -> bool: ...
    @property
    def obs_dim(self) -> int: ...
    @property
    def n_active(self) -> int: ...
    def autoreset(self) -> list[bool]: ...
    def reset(
        self, seeds: Sequence[Optional[int]], mask: Optional[Sequence[bool]] = None
    ) -> tuple[bytearray, bytearray, Optional[bytearray]]: ...
    def step(
        self, actions: bytes
    ) -> tuple[bytearray, bytearray, bytearray, bytearray, bytearray, Optional[bytearray]]: ...
    def set_contact(self, contact: Contact) -> None: ...

@final
class Agent:
    def __new__(
        cls,
        algorithm: Algorithm,
        *,
        alpha_u: float,
        alpha_v: float = 0.0,
        alpha_r: float = 0.0,
        alpha_w: Optional[float] = None,
        lambda_: Optional[float] = None,
        tau: Optional[float] = None,
        gamma: float = 1.0,
        setting: Setting = "average-reward",
        n_features: int = 1001,
        sigma_scaling: Optional[SigmaScaling] = None,
        precision: Precision = "f64",
        mean_offset: float = 0.0,
        sigma_scale: float = 1.0,
        sigma_epsilon: float = 0.0,
        sigma_min: float = 0.0,
        trace_threshold: float = 0.0,
    ) -> Agent: ...
    def __copy__(self) -> Agent: ...
    def __deepcopy__(self, _memo: dict[int, Any]) -> Agent: ...
    def __reduce__(self) -> tuple[Callable[[StateDict], Agent], tuple[StateDict]]: ...
    def state_dict(self) -> StateDict: ...
    @staticmethod
    def from_state_dict(state: StateDict) -> Agent: ...
    def load_state_dict(self, state: StateDict) -> None: ...
    def save(self, path: PathLike) -> str: ...
    @staticmethod
    def load(path: PathLike) -> Agent: ...
    @property
    def n_features(self) -> int: ...
    @property
    def precision(self) -> Precision: ...
    @property
    def config(self) -> AgentConfig: ...
    def policy(self, x: Features) -> tuple[float, float]: ...
    def value(self, x: Features) -> float: ...
    def sample(self, x: Features, *, seed: int, run: int, t: int) -> float: ...
    def begin_episode(self) -> None: ...
    def update(self, transition: _Transition) -> StepReport: ...
    @property
    def weights(self) -> Weights: ...
    @property
    def traces(self) -> Traces: ...
    def sums(self) -> tuple[float, float, float, float, float, float]: ...
    def fingerprint(self) -> str: ...
    @property
    def diverged(self) -> Optional[DivergenceCause]: ...

@final
class TraceWriter:
    def __new__(
        cls,
        path: PathLike,
        kind: TraceKind,
        *,
        precision: Precision = "f64",
        producer: Optional[str] = None,
        **fields: Any,
    ) -> TraceWriter: ...
    def step(self, **fields: Any) -> None: ...
    @property
    def steps(self) -> int: ...
    @property
    def path(self) -> Path: ...
    def close(self) -> None: ...
    def __enter__(self) -> TraceWriter: ...
    def __exit__(self, *_args: object) -> Literal[False]: ...

def crosscheck(
    path: PathLike,
    *,
    fixed: bool = False,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    replays: int = ...,
    envelope_seed: int = ...,
) -> str: ...
def conformance(
    factory: Callable[[ConformanceConfig], ConformanceAgent],
    *,
    cases: int = 50,
    steps: int = 60,
    seed: int = 0,
    out: Optional[PathLike] = None,
    producer: str = "a Python agent (acrl.conformance)",
) -> str: ...
def action_noise(seed: int, run: int, t: int, precision: Precision = "f64") -> float: ...
def sweep_tables(dir: PathLike, quiet: bool = False) -> SweepTables: ...
def sweep(
    spec: Optional[PathLike] = None,
    out: Optional[PathLike] = None,
    *,
    threads: Optional[int] = None,
    progress: bool = False,
    quiet: bool = False,
) -> Path: ...
def run(**flags: Union[str, float, bool, None]) -> RunResult: ...
def load_spec(path: PathLike) -> SpecSummary: ...
