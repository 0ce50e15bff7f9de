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


@dataclass(frozen=True)
class Findings:
    """The paper's findings as ``acrl report`` judged them (its
    ``findings.json``), decided by the protocol of
    ``docs/reproduction/protocol.md``.

    - ``verdicts``: one row per finding: ``number``, ``claim``, ``verdict``
      (``holds``, ``inconclusive``, ``contradicted``, …), ``summary``,
      ``rule``, and the decision's ``level``, ``family``, ``runs`` and
      ``seed``; from the confirmation runs where the report made them
      (``source == "confirmation"``), else in sample.
    - ``comparisons``: one row per comparison of each finding: ``number``,
      ``claim``, ``x``, ``y`` (the algorithms, their ``x_config`` and
      ``y_config``), ``decides``, ``result``, ``outcome``, the IQM
      difference Δ and its interval (``delta``, ``delta_lo``, ``delta_hi``),
      the probability of improvement (``poi``, ``poi_lo``, ``poi_hi``),
      ``level``, ``margin``, and Welch's test of means (``welch_t``,
      ``welch_df``, ``welch_p_greater``).
    - ``raw``: ``findings.json`` itself.
    """

    verdicts: pd.DataFrame
    comparisons: pd.DataFrame
    raw: Dict[str, Any]


def read_findings(report: PathLike) -> Findings:
    """The findings of the report in ``report`` (``acrl report``'s output
    directory, or its ``findings.json``) as :class:`Findings`. A missing or
    malformed file raises ``OSError`` or ``ValueError`` naming it."""
    import json

    import pandas as pd

    path = os.fspath(report)
    if os.path.isdir(path):
        path = os.path.join(path, "findings.json")
    with open(path, encoding="utf-8") as f:
        try:
            raw = json.load(f)
        except json.JSONDecodeError as e:
            raise ValueError(f"{path}: not JSON ({e})") from None
    try:
        source = "confirmation" if raw.get("confirmation") else "in_sample"
        findings = raw[source]["findings"]
        verdicts, comparisons = [], []
        for f in findings:
            d = f["decision"]
            verdicts.append({
                "number": f["number"], "claim": f["claim"], "verdict": f["verdict"],
                "summary": f["summary"], "rule": d["rule"], "level": d["level"],
                "family": d["family"], "runs": d["runs"], "seed": d["seed"], "source": source,
            })
            for c in f["comparisons"]:
                delta, poi = c["iqm_difference"], c["probability_of_improvement"]
                welch = c.get("welch_means") or {}
                comparisons.append({
                    "number": f["number"], "claim": c["claim"], "x": c["x"], "y": c["y"],
                    "x_config": c["x_config"], "y_config": c["y_config"], "decides": c["decides"],
                    "result": c["result"], "outcome": c["outcome"],
                    "delta": delta["point"], "delta_lo": delta["lo"], "delta_hi": delta["hi"],
                    "poi": poi["point"], "poi_lo": poi["lo"], "poi_hi": poi["hi"],
                    "level": c["level"],
                    "margin": float("nan") if c["margin"] is None else c["margin"],
                    "welch_t": welch.get("t", float("nan")), "welch_df": welch.get("df", float("nan")),
                    "welch_p_greater": welch.get("p_greater", float("nan")),
                })
    except (KeyError, TypeError) as e:
        raise ValueError(f"{path}: not an acrl report's findings.json (missing {e})") from None
    return Findings(verdicts=pd.DataFrame(verdicts), comparisons=pd.DataFrame(comparisons), raw=raw)
