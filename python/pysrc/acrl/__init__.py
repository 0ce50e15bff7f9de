"""acrl from Python: the paper's environments for Gymnasium, the reference agent,
acrl-trace writing and cross-checking, and sweep results as pandas DataFrames.

Everything here wraps the Rust crates of acrl (Degris, Pilarski & Sutton 2012,
continuous-action actor-critic); nothing is re-implemented in Python.

- ``gymnasium.make("acrl/Pendulum-v0")``, ``"acrl/MountainCar-v0"``,
  ``"acrl/Robot-v0"`` (and ``-f32-v0`` variants): registered on ``import acrl``
  (see :mod:`acrl.envs`).
- :class:`Agent`: the reference agent, bit for bit ``acrl run``'s.
- :class:`TraceWriter` and :func:`crosscheck`: write an acrl-trace from your own
  loop, replay it through the reference; :func:`conformance`: drive your agent
  through generated cases and shrink any departure to a few steps.
- :func:`read_sweep`, :func:`sweep`, :func:`run`, :func:`load_spec`: sweeps and
  runs as the ``acrl`` command makes them.

Errors are exceptions with the ``acrl`` command's messages:
:class:`TraceFormatError` and :class:`SpecError` (both ``ValueError``),
``ValueError`` for a bad argument, ``OSError`` for a file.
"""

from collections import namedtuple

from . import _acrl
from ._acrl import (
    Agent,
    SpecError,
    TraceFormatError,
    TraceWriter,
    __version__,
    action_noise,
    load_spec,
    run,
    sweep,
)
from .crosscheck import (
    ConformanceResult,
    CrosscheckResult,
    Departure,
    FieldResult,
    Failure,
    conformance,
    crosscheck,
)
from .results import Findings, Sweep, read_findings, read_sweep
from . import envs
from .envs import AcrlEnv, make_env
from .vector import AcrlVectorEnv

Transition = namedtuple("Transition", ["x", "a", "r", "x_next"])
Transition.__doc__ = """One transition for :meth:`Agent.update`: active features ``x`` of s,
the sampled (unclipped) action ``a``, the reward ``r``, and ``x_next``, the active
features of s′ (``None`` where s′ is terminal)."""

Env = _acrl.Env

__all__ = [
    "AcrlEnv",
    "AcrlVectorEnv",
    "Agent",
    "ConformanceResult",
    "CrosscheckResult",
    "Departure",
    "Env",
    "Failure",
    "FieldResult",
    "Findings",
    "SpecError",
    "Sweep",
    "TraceFormatError",
    "TraceWriter",
    "Transition",
    "__version__",
    "action_noise",
    "conformance",
    "crosscheck",
    "envs",
    "load_spec",
    "make_env",
    "read_findings",
    "read_sweep",
    "run",
    "sweep",
]

envs.register_all()
