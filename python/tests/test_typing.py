"""The typed stubs: mypy --strict finds the mistakes they exist to find (a misspelt
method, a wrong string choice, a misspelt report key, an optional value used
unchecked), and what the API returns at run time is what they say.

The mypy tests need mypy (the package's ``typing`` extra). Without it they are
skipped, unless ``ACRL_REQUIRE_MYPY=1`` (scripts/test.sh sets it), where its
absence fails them.
"""

from __future__ import annotations

import dataclasses
import importlib.util
import os
import re
import subprocess
import sys
import typing
from pathlib import Path
from typing import Any, Dict, List, Tuple

import numpy as np
import pytest

import acrl
import typing_check

#: The snippets' common start (mypy --strict must accept it as is).
BASE = """\
import acrl
agent = acrl.Agent("AC", alpha_u=0.1)
"""

#: One mistake each (the snippet's last line): mypy's error code there, and a
#: part of its message.
MISTAKES = {
    "misspelt_method": ('agent.updat(([0], 0.0, 0.0, None))',
                        "attr-defined", '"Agent" has no attribute "updat"'),
    "misspelt_report_key": ('agent.update(([0], 0.0, 0.0, None))["dleta"]',
                            "typeddict-item", '"StepReport" has no key "dleta"'),
    "wrong_precision": ('acrl.Agent("AC", alpha_u=0.1, precision="f16")',
                        "arg-type", 'incompatible type "Literal[\'f16\']"'),
    "wrong_algorithm": ('acrl.Agent("ACS", alpha_u=0.1)',
                        "arg-type", 'incompatible type "Literal[\'ACS\']"'),
    "misspelt_keyword": ('acrl.AcrlEnv("pendulum", episode_step=10)',
                         "call-arg", 'Unexpected keyword argument "episode_step"'),
    "optional_unchecked": ('acrl.crosscheck("t.jsonl").field("delta").first_failure.line',
                           "union-attr", 'Item "None" of "Failure | None"'),
    "wrong_return_use": ('n: str = agent.n_features',
                         "assignment", 'expression has type "int", variable has type "str"'),
}


def _mypy_or_skip() -> None:
    if importlib.util.find_spec("mypy") is None:
        if os.environ.get("ACRL_REQUIRE_MYPY") == "1":
            pytest.fail("ACRL_REQUIRE_MYPY=1 but mypy is not installed (pip install "
                        "'acrl-reference[typing]')")
        pytest.skip("mypy is not installed (the `typing` extra)")


def test_mypy_strict_finds_each_mistake_and_nothing_else(tmp_path: Path) -> None:
    _mypy_or_skip()
    for name, (line, _, _) in MISTAKES.items():
        (tmp_path / f"{name}.py").write_text(BASE + line + "\n")
    (tmp_path / "clean.py").write_text(BASE)
    files = sorted(p.name for p in tmp_path.glob("*.py"))
    p = subprocess.run([sys.executable, "-m", "mypy", "--strict", "--no-color-output",
                        "--no-error-summary", "--cache-dir", str(tmp_path / "cache"), *files],
                       cwd=tmp_path, capture_output=True, text=True)
    assert p.returncode in (0, 1), \
        f"mypy stopped (exit status {p.returncode}):\n{p.stdout}{p.stderr}"
    errors: Dict[str, List[Tuple[int, str, str]]] = {}
    for m in re.finditer(r"^(\w+)\.py:(\d+): error: (.*)  \[([\w-]+)\]$", p.stdout, re.M):
        errors.setdefault(m[1], []).append((int(m[2]), m[4], m[3]))
    assert "clean" not in errors, errors["clean"]
    last = BASE.count("\n") + 1
    for name, (_, code, message) in MISTAKES.items():
        found = errors.get(name, [])
        assert len(found) == 1, f"{name}: expected one error, mypy said:\n{p.stdout}"
        assert found[0][:2] == (last, code), f"{name}: {found}"
        assert message in found[0][2], f"{name}: {found}"


# ---------------------------------------------------------------- run time ----

def _is_typeddict(hint: Any) -> bool:
    """Whether ``hint`` is a TypedDict (``typing.is_typeddict``, Python 3.10+)."""
    return isinstance(hint, type) and issubclass(hint, dict) and hasattr(hint, "__total__")


def _conforms(value: Any, hint: Any, where: str) -> None:
    """Asserts that ``value`` is of type ``hint`` (the stubs' types: TypedDicts,
    Literals, unions, lists, tuples, dicts, NumPy arrays, dataclasses)."""
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if hint is Any or hint is object:
        return
    if hint is None or hint is type(None):
        assert value is None, f"{where}: {value!r} is not None"
        return
    if origin is typing.Union:
        why = []
        for option in args:
            try:
                _conforms(value, option, where)
                return
            except AssertionError as e:
                why.append(str(e))
        raise AssertionError(f"{where}: {value!r} is none of {hint} ({'; '.join(why)})")
    if origin is typing.Literal:
        assert value in args, f"{where}: {value!r} is not one of {args}"
        return
    if _is_typeddict(hint):
        assert isinstance(value, dict), f"{where}: {type(value).__name__}, not a dict"
        hints = typing.get_type_hints(hint)
        keys = set(value)
        assert hint.__required_keys__ <= keys <= set(hints), (
            f"{where}: keys {sorted(keys)}, {hint.__name__} has {sorted(hints)} "
            f"({sorted(hint.__required_keys__)} required)")
        for k in keys:
            _conforms(value[k], hints[k], f"{where}[{k!r}]")
        return
    if dataclasses.is_dataclass(hint):
        assert isinstance(value, hint), f"{where}: {type(value).__name__}, not {hint.__name__}"
        import pandas
        hints = typing.get_type_hints(hint, localns={"pd": pandas})
        for f in dataclasses.fields(hint):
            _conforms(getattr(value, f.name), hints[f.name], f"{where}.{f.name}")
        return
    if origin is np.ndarray:
        assert isinstance(value, np.ndarray), f"{where}: {type(value).__name__}, not an array"
        scalar = typing.get_args(args[1])[0]
        scalar = typing.get_origin(scalar) or scalar
        assert np.issubdtype(value.dtype, scalar), f"{where}: dtype {value.dtype}, not {scalar}"
        return
    if origin in (list, tuple, dict):
        assert isinstance(value, origin), f"{where}: {type(value).__name__}, not {origin.__name__}"
        if origin is list:
            for i, v in enumerate(value):
                _conforms(v, args[0], f"{where}[{i}]")
        elif origin is tuple and len(args) == 2 and args[1] is Ellipsis:
            for i, v in enumerate(value):
                _conforms(v, args[0], f"{where}[{i}]")
        elif origin is tuple:
            assert len(value) == len(args), f"{where}: {len(value)} entries, not {len(args)}"
            for i, (v, a) in enumerate(zip(value, args)):
                _conforms(v, a, f"{where}[{i}]")
        else:
            for k, v in value.items():
                _conforms(k, args[0], f"{where} key")
                _conforms(v, args[1], f"{where}[{k!r}]")
        return
    if origin is not None:
        assert isinstance(value, origin), f"{where}: {type(value).__name__}, not {hint}"
        return
    if hint is float:
        # Exactly float: an int where the stubs say float would be a wrong stub.
        assert type(value) is float, f"{where}: {value!r} ({type(value).__name__}), not a float"
        return
    if hint is int:
        assert isinstance(value, int) and not isinstance(value, bool), \
            f"{where}: {value!r} ({type(value).__name__}), not an int"
        return
    assert isinstance(value, hint), f"{where}: {value!r} ({type(value).__name__}), not {hint}"


def test_what_the_api_returns_is_what_the_stubs_say(tmp_path: Path) -> None:
    # typing_check's return annotations are the stubs' types (mypy --strict
    # accepts them); its functions run here and their results are checked
    # against them, key by key and dtype by dtype.
    import pandas

    values = typing_check.everything(tmp_path)
    for name, value in values.items():
        hints = typing.get_type_hints(getattr(typing_check, name),
                                      localns={"pd": pandas})
        _conforms(value, hints["return"], name)


def test_the_checker_refuses_what_the_stubs_do_not_say() -> None:
    # The run-time checker itself: a missing key, an unknown key, a wrong
    # Literal, an int for a float, a wrong dtype each fail it.
    from acrl.types import StepReport, Weights

    report = acrl.Agent("AC", alpha_u=0.1).update(([0], 0.0, 0.0, None))
    _conforms(report, StepReport, "report")
    for bad in ({k: v for k, v in report.items() if k != "delta"},
                {**report, "extra": 0.0},
                {**report, "diverged": "exploded"},
                {**report, "v": 0}):
        with pytest.raises(AssertionError):
            _conforms(bad, StepReport, "report")
    weights = acrl.Agent("AC", alpha_u=0.1, precision="f32").weights
    _conforms(weights, Weights, "weights")
    with pytest.raises(AssertionError):
        _conforms({**weights, "v": weights["v"].astype(np.int64)}, Weights, "weights")
