"""Fixtures: the `acrl` command (to compare with), the repository, temporary files.

The command is ``$ACRL_BIN``, or else ``release/acrl`` in cargo's target
directory (``cargo metadata``'s: ``CARGO_TARGET_DIR`` and cargo's config are
honoured), built there with cargo first if it is missing. Its absence is a
failure, not a skip: the comparisons with the command are the point.
"""

import json

import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO


def _cargo_binary() -> Path:
    """``release/acrl`` in cargo's target directory, built if missing."""
    try:
        meta = subprocess.run(["cargo", "metadata", "--no-deps", "--format-version", "1"],
                              cwd=REPO, capture_output=True, text=True, check=True)
    except (OSError, subprocess.CalledProcessError) as e:
        pytest.fail(f"the acrl command: set ACRL_BIN, or run from the repository with cargo "
                    f"on PATH ({e})")
    path = Path(json.loads(meta.stdout)["target_directory"]) / "release" / "acrl"
    if not path.exists():
        build = subprocess.run(["cargo", "build", "--release", "-p", "acrl-gpu-sweep", "--bin", "acrl"],
                               cwd=REPO, capture_output=True, text=True)
        if build.returncode != 0 or not path.exists():
            pytest.fail(f"the acrl command is not at {path} and cargo could not build it:\n"
                        f"{build.stderr[-2000:]}")
    return path


@pytest.fixture(scope="session")
def acrl_bin() -> Path:
    if "ACRL_BIN" in os.environ:
        path = Path(os.environ["ACRL_BIN"])
        if not path.exists():
            pytest.fail(f"ACRL_BIN={path}: no such file")
        return path
    return _cargo_binary()


@pytest.fixture
def cli(acrl_bin):
    """Runs ``acrl ARGS``; returns the CompletedProcess (text)."""

    def run(*args, check=False):
        p = subprocess.run([str(acrl_bin), *map(str, args)], capture_output=True, text=True)
        if check and p.returncode != 0:
            raise AssertionError(f"acrl {' '.join(map(str, args))} failed ({p.returncode}):\n{p.stderr}")
        return p

    return run


def cli_error(p) -> str:
    """The command's error message: its stderr's `error: ` line, without the prefix."""
    for line in p.stderr.splitlines():
        if line.startswith("error: "):
            return line[len("error: "):]
    raise AssertionError(f"no `error:` line in stderr:\n{p.stderr}")
