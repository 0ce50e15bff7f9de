"""An :class:`acrl.Agent`'s state dict to and from a NumPy ``.npz`` archive
(``Agent.save``, ``Agent.load``): arrays only, never pickled objects, so that
loading a file runs no code from it."""

from __future__ import annotations

import json
import os
from typing import Any, Dict, Union

import numpy as np

_WEIGHTS = ("v", "u_mu", "u_sigma", "w_mu", "w_sigma")
_TRACES = ("e_v", "e_mu", "e_sigma")


def save(state: Dict[str, Any], path: Union[str, "os.PathLike[str]"]) -> str:
    """Writes ``state`` to ``path`` (``.npz`` added where missing); returns the path."""
    path = os.fspath(path)
    if not path.endswith(".npz"):
        path += ".npz"
    arrays = {
        "format": np.array(state["format"]),
        "config": np.array(json.dumps(state["config"], sort_keys=True)),
        "r_bar": np.array(state["r_bar"], dtype=np.float64),
        "diverged": np.array("" if state["diverged"] is None else state["diverged"]),
    }
    arrays.update({f"weights.{k}": state["weights"][k] for k in _WEIGHTS})
    arrays.update({f"traces.{k}": state["traces"][k] for k in _TRACES})
    np.savez(path, **arrays)
    return path


def load(path: Union[str, "os.PathLike[str]"]) -> Dict[str, Any]:
    """The state dict saved at ``path``; a file that is not one raises
    ``ValueError`` naming it and what is missing."""
    path = os.fspath(path)
    try:
        archive = np.load(path, allow_pickle=False)
    except ValueError as e:
        raise ValueError(f"{path}: not an acrl.Agent state archive ({e})") from None
    with archive as z:
        names = set(z.files)
        wanted = {"format", "config", "r_bar", "diverged"} | {f"weights.{k}" for k in _WEIGHTS} \
            | {f"traces.{k}" for k in _TRACES}
        missing = sorted(wanted - names)
        if missing:
            raise ValueError(f"{path}: not an acrl.Agent state archive (missing {', '.join(missing)})")
        diverged = str(z["diverged"])
        return {
            "format": str(z["format"]),
            "config": json.loads(str(z["config"])),
            "weights": {k: z[f"weights.{k}"] for k in _WEIGHTS},
            "r_bar": float(z["r_bar"]),
            "traces": {k: z[f"traces.{k}"] for k in _TRACES},
            "diverged": diverged or None,
        }
