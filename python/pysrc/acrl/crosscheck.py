"""acrl.crosscheck: a trace replayed through the reference, as a structured result."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, List, Optional

from . import _acrl
from .types import ConformanceAgent, ConformanceConfig, PathLike


@dataclass(frozen=True)
class Failure:
    """The first step where a field leaves the tolerance.

    ``t`` is the step's label (its ``t``, or its position), ``line`` its line in
    the file, ``rows`` the comparisons of the two steps either side and of this
    one (each a dict: ``t``, ``line``, ``ours``, ``theirs``, ``abs_err``, ``ok``),
    and ``inputs`` the failing step's line as recorded (its ``x``, ``a``, ``r``,
    ``x_next``, … for an agent trace).
    """

    t: int
    line: int
    rows: List[Dict[str, Any]]
    inputs: Optional[Dict[str, Any]]


@dataclass(frozen=True)
class FieldResult:
    """One compared field: how often it was compared, its largest absolute and
    relative errors, the largest error over its allowance (≤ 1 everywhere means
    it holds), how many steps failed, and the first of them."""

    name: str
    compared: int
    max_abs: float
    max_rel: Optional[float]
    max_err_over_tol: Optional[float]
    failures: int
    first_failure: Optional[Failure]

    @property
    def holds(self) -> bool:
        """Whether every comparison passed."""
        return self.failures == 0


@dataclass(frozen=True)
class CrosscheckResult:
    """What ``acrl crosscheck FILE`` reports, as data.

    ``status`` is the command's exit status for the file (0: every field holds,
    1: a mismatch; a malformed file raises :class:`acrl.TraceFormatError`, the
    command's 2). ``fields`` lists every field the format defines for the kind,
    those never reported with ``compared == 0``.
    """

    file: str
    kind: str
    summary: str
    producer: str
    precision: str
    rtol: float
    atol: Optional[float]
    rule: str
    steps: int
    fields: List[FieldResult]
    warnings: List[Dict[str, Any]]
    notes: List[str]
    stopped: Optional[str]
    holds: bool
    status: int
    raw: Dict[str, Any] = field(repr=False)

    def field(self, name: str) -> FieldResult:
        """The field called ``name`` (``"delta"``, ``"obs_next[1]"``, …)."""
        for f in self.fields:
            if f.name == name:
                return f
        raise KeyError(f"no field {name!r} in this {self.kind} trace")

    @property
    def first_failure(self) -> Optional[Failure]:
        """The earliest failure over all fields (by line), or None."""
        fails = [f.first_failure for f in self.fields if f.first_failure is not None]
        return min(fails, key=lambda x: x.line) if fails else None

    @property
    def max_errors(self) -> Dict[str, float]:
        """``{field: max_abs}`` over the fields that were compared."""
        return {f.name: f.max_abs for f in self.fields if f.compared}


def _failure(d: Optional[Dict[str, Any]]) -> Optional[Failure]:
    if d is None:
        return None
    return Failure(t=d["t"], line=d["line"], rows=d["rows"], inputs=d.get("inputs"))


def crosscheck(path: PathLike, *, fixed: bool = False,
               rtol: Optional[float] = None, atol: Optional[float] = None,
               replays: int = 8, envelope_seed: int = 1) -> CrosscheckResult:
    """Replays the acrl-trace at ``path`` through the reference (in the trace's
    precision, its actions injected) and returns a :class:`CrosscheckResult`.

    An agent trace's values are judged against an envelope measured on the
    trace: ``replays`` more replays with every operation stochastically rounded
    (seed ``envelope_seed``) and two rounded up and down, a value passing
    within 10 times their spread plus twice the directed ones' drift plus a
    floor of 64 ulps of its scale; steps from where a replay stops being finite
    are not judged (``raw["unjudged"]``; docs/crosscheck.md). ``fixed`` judges by
    the fixed tolerance instead; ``rtol`` and ``atol`` (``acrl crosscheck``'s
    ``--rtol`` and ``--atol``) set it and imply ``fixed``.
    Raises :class:`acrl.TraceFormatError` for a malformed trace (the command's
    ``FILE:LINE: reason``), ``OSError`` for one that cannot be read.
    """
    raw: Dict[str, Any] = json.loads(_acrl.crosscheck(
        os.fspath(path), fixed=fixed, rtol=rtol, atol=atol, replays=replays,
        envelope_seed=envelope_seed))
    fields = [
        FieldResult(
            name=f["name"],
            compared=f["compared"],
            max_abs=f["max_abs"],
            max_rel=f["max_rel"],
            max_err_over_tol=f["max_err_over_tol"],
            failures=f["failures"],
            first_failure=_failure(f.get("first_failure")),
        )
        for f in raw["fields"]
    ]
    return CrosscheckResult(
        file=raw["file"],
        kind=raw["kind"],
        summary=raw["summary"],
        producer=raw["producer"],
        precision=raw["precision"],
        rtol=raw["tolerance"]["rtol"],
        atol=raw["tolerance"]["atol"],
        rule=raw["rule"],
        steps=raw["steps"],
        fields=fields,
        warnings=raw["warnings"],
        notes=raw["notes"],
        stopped=raw["stopped"],
        holds=raw["holds"],
        status=raw["status"],
        raw=raw,
    )


@dataclass(frozen=True)
class Departure:
    """One generated case the agent failed, shrunk to the smallest that still
    fails: its index among the cases, its steps before and after shrinking, its
    configuration in words, the first departing step, the departing fields,
    the step where the agent reported a non-finite value (when that is the
    departure), the trace file written for it (with ``out``; ``acrl
    crosscheck FILE`` reproduces it) and the text report."""

    case_index: int
    original_steps: int
    steps: int
    config: str
    first_step: Optional[int]
    fields: List[str]
    non_finite_step: Optional[int]
    trace: Optional[str]
    report: str


@dataclass(frozen=True)
class ConformanceResult:
    """What :func:`conformance` found: cases and steps run, and the departures
    (empty when the agent conforms)."""

    cases: int
    steps: int
    departures: List[Departure]

    @property
    def holds(self) -> bool:
        """Whether every case passed."""
        return not self.departures


def conformance(factory: Callable[[ConformanceConfig], ConformanceAgent], *, cases: int = 50,
                steps: int = 60, seed: int = 0,
                out: Optional[PathLike] = None,
                producer: str = "a Python agent (acrl.conformance)") -> ConformanceResult:
    """Drives your agent through generated cases and judges every step against
    the reference (the envelope of ``acrl crosscheck``).

    ``factory(config)`` gets a dict (``algorithm``: ``"A"``, ``"AC"``,
    ``"AC-S"``, ``"INAC"`` or ``"INAC-S"``; ``sigma_scaling``: ``"none"``,
    ``"both"`` or ``"mean"``; ``setting``: ``"average-reward"`` or
    ``"starting-state"``; ``gamma``, ``lambda``, ``alpha_v``, ``alpha_u``,
    ``alpha_r``, ``alpha_w`` as applied, not divided by the active count;
    ``n_features``) and returns a fresh agent, all weights 0 and r̄ = 0, with
    σ = exp(u_σ·x) and μ = u_μ·x. Its ``step(x, a, r, x_next, episode_start)``
    takes the active features of s and s′ (lists of ints; ``x_next`` is
    ``None`` when s′ is terminal), the action, the reward, and whether to clear
    the traces first, and returns a dict of any of ``v``, ``mu``, ``sigma``,
    ``delta`` (before the update) and ``r_bar``, ``sum_v``, ``sum_u_mu``,
    ``sum_u_sigma``, ``sum_w`` (after it; INAC's w summed w_μ then w_σ).

    The cases cover the five algorithms, both settings, σ² scaling, λ from 0
    to 0.99, γ < 1, episode starts, terminal and truncated steps and extreme
    actions (``cases`` of ``steps`` steps each, from ``seed``). Each failing
    case is shrunk to the fewest steps and the simplest configuration that
    still fail; with ``out`` its trace is written there. An exception raised
    by ``factory`` or ``step`` is raised again.
    """
    raw = json.loads(_acrl.conformance(factory, cases=cases, steps=steps, seed=seed,
                                       out=None if out is None else os.fspath(out),
                                       producer=producer))
    return ConformanceResult(
        cases=raw["cases"],
        steps=raw["steps"],
        departures=[Departure(**d) for d in raw["departures"]],
    )
