"""An :class:`acrl.Agent`'s state dict to and from a NumPy ``.npz`` archive
(``Agent.save``, ``Agent.load``): arrays only, never pickled objects, so that
loading a file runs no code from it."""

from __future__ import annotations

import json
import os
from typing import Any, Dict, Literal, Tuple, cast

import numpy as np

from .types import AgentKwargs, DivergenceCause, PathLike, StateDict, Traces, WeightArrays

_WEIGHTS: Tuple[Literal["v", "u_mu", "u_sigma", "w_mu", "w_sigma"], ...] = (
    "v", "u_mu", "u_sigma", "w_mu", "w_sigma")
_TRACES: Tuple[Literal["e_v", "e_mu", "e_sigma"], ...] = ("e_v", "e_mu", "e_sigma")


def save(state: StateDict, path: PathLike) -> str:
    """Writes ``state`` to ``path`` (``.npz`` added where missing); returns the path."""
    name = os.fspath(path)
    if not name.endswith(".npz"):
        name += ".npz"
    # Any: NumPy's stubs type savez's keywords as its own `allow_pickle`.
    arrays: Dict[str, Any] = {
        "format": np.array(state["format"]),
        "config": np.array(json.dumps(state["config"], sort_keys=True)),
        "r_bar": np.array(state["r_bar"], dtype=np.float64),
        "diverged": np.array("" if state["diverged"] is None else state["diverged"]),
    }
    arrays.update({f"weights.{k}": state["weights"][k] for k in _WEIGHTS})
    arrays.update({f"traces.{k}": state["traces"][k] for k in _TRACES})
    np.savez(name, **arrays)
    return name


def load(path: PathLike) -> StateDict:
    """The state dict saved at ``path``; a file that is not one raises
    ``ValueError`` naming it and what is missing."""
    name = os.fspath(path)
    try:
        archive = np.load(name, allow_pickle=False)
    except ValueError as e:
        raise ValueError(f"{name}: not an acrl.Agent state archive ({e})") from None
    with archive as z:
        names = set(z.files)
        wanted = {"format", "config", "r_bar", "diverged"} | {f"weights.{k}" for k in _WEIGHTS} \
            | {f"traces.{k}" for k in _TRACES}
        missing = sorted(wanted - names)
        if missing:
            raise ValueError(f"{name}: not an acrl.Agent state archive (missing {', '.join(missing)})")
        diverged = str(z["diverged"])
        # What the file holds is checked by Agent.from_state_dict, in Rust:
        # the casts say what it must be.
        return {
            "format": str(z["format"]),
            "config": cast(AgentKwargs, json.loads(str(z["config"]))),
            "weights": cast(WeightArrays, {k: z[f"weights.{k}"] for k in _WEIGHTS}),
            "r_bar": float(z["r_bar"]),
            "traces": cast(Traces, {k: z[f"traces.{k}"] for k in _TRACES}),
            "diverged": cast(DivergenceCause, diverged) if diverged else None,
        }
