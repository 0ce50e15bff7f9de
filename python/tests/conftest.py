"""Fixtures: the `acrl` command (to compare with), the repository, temporary files.

The command is ``$ACRL_BIN`` or ``target/release/acrl`` at the repository's top
(``scripts/test.sh`` builds it before running this suite). Its absence is a
failure, not a skip: the comparisons with the command are the point.
"""

import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO


@pytest.fixture(scope="session")
def acrl_bin() -> Path:
    path = Path(os.environ.get("ACRL_BIN", REPO / "target" / "release" / "acrl"))
    if not path.exists():
        pytest.fail(f"the acrl command is not at {path}: build it (cargo build --release "
                    f"-p acrl-gpu-sweep) or set ACRL_BIN")
    return path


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
