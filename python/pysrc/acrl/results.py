"""acrl.read_sweep: a finished sweep's results as pandas DataFrames."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Dict

from .types import PathLike

if TYPE_CHECKING:
    import pandas as pd


@dataclass(frozen=True)
class Sweep:
    """A finished sweep, analysed as ``acrl report`` analyses it.

    Every frame carries its configuration's columns (``config``, ``algorithm``,
    ``tau``, and the step-size factors ``alpha_v``, ``alpha_u``, ``alpha_r``,
    ``alpha_w``, NaN on an axis the algorithm does not use).

    - ``configs``: one row per configuration: ``score_mean`` and ``score_se``
      (mean and standard error over its runs of the run's score), ``runs``,
      ``diverged_runs``, and ``best`` (its algorithm's best configuration).
    - ``runs``: one row per run: ``run``, ``score``, ``diverged``,
      ``completed_points``.
    - ``curves``: one row per run and curve point: ``run``, ``point``,
      ``value``, and ``padded`` (a point after the run diverged, set to the
      task's worst value by the report's divergence rule).
    - ``best``: the report's table of best configurations.
    - ``meta``: the task, what a point and a score measure, the planned
      points per run, the worst value, the spec's text.
    """

    configs: pd.DataFrame
    runs: pd.DataFrame
    curves: pd.DataFrame
    best: pd.DataFrame
    meta: Dict[str, Any] = field(default_factory=dict)


def read_sweep(dir: PathLike, *, quiet: bool = False) -> Sweep:
    """Reads the finished sweep in ``dir`` (``acrl sweep``'s results directory)
    and returns a :class:`Sweep` of pandas DataFrames holding the numbers
    ``acrl report`` computes: each run's score with the divergence rule's
    padding applied, each configuration's mean and standard error, each
    algorithm's best configuration. ``dir`` may also be a directory of
    compact results (``acrl compact``), as ``acrl report`` takes it: every
    run's score is there, and ``curves`` holds the runs of each algorithm's
    best configuration only (rerun, and checked bit for bit against the
    scores).

    Errors are the report's (a directory that is not a finished sweep, a
    damaged file): :class:`acrl.SpecError` or ``OSError``, with its message.
    ``quiet=True`` silences the report's notes on stderr.
    """
    import pandas as pd

    from . import _acrl

    t = _acrl.sweep_tables(os.fspath(dir), quiet)
    return Sweep(
        configs=pd.DataFrame(t["configs"]),
        runs=pd.DataFrame(t["runs"]),
        curves=pd.DataFrame(t["curves"]),
        best=pd.DataFrame(t["best"]),
        meta=dict(t["meta"]),
    )
