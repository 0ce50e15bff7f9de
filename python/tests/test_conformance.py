"""acrl.conformance on the independent NumPy implementation of
examples/numpy_ac.py: correct in every summation style it offers, it passes
every generated case; with each bug numpy_ac.py can plant, the driver finds
it and shrinks it to a case of a few steps, whose trace ``acrl crosscheck``
reproduces (exit status 1)."""

import importlib.util
import json
import subprocess

import numpy as np
import pytest

import acrl

from conftest import REPO

_spec = importlib.util.spec_from_file_location("numpy_ac", REPO / "examples" / "numpy_ac.py")
numpy_ac = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(numpy_ac)


class NumpyAgent:
    """examples/numpy_ac.py's Agent behind acrl.conformance's protocol."""

    def __init__(self, config, style="numpy", bug=None):
        self.agent = numpy_ac.Agent(
            config["algorithm"], config["sigma_scaling"], config["gamma"], config["lambda"],
            config["alpha_v"], config["alpha_u"], config["alpha_r"], config["alpha_w"], 0.0,
            summation=numpy_ac.Summation(style),
            bug=None if bug is None else numpy_ac.Bug.parse(bug),
            n_features=config["n_features"])
        self.t = 0

    def step(self, x, a, r, x_next, episode_start):
        x = np.array(x)
        x_next = None if x_next is None else np.array(x_next)
        report = self.agent.learn(self.t, episode_start, x, a, r, x_next)
        self.t += 1
        out = {k: float(v) for k, v in report.items()}
        out["r_bar"] = float(self.agent.r_bar)
        out.update({k: float(v) for k, v in self.agent.reported_sums().items()})
        return out


CASES, STEPS = 16, 40


@pytest.mark.parametrize("style", ["numpy", "dot", "sequential", "reversed", "fsum", "kahan"])
def test_a_correct_numpy_agent_passes_every_case(style):
    found = acrl.conformance(lambda c: NumpyAgent(c, style), cases=CASES, steps=STEPS, seed=3)
    assert found.cases == CASES
    assert found.holds, "\n".join(d.report for d in found.departures[:1])


@pytest.mark.parametrize("bug", ["alpha-rel=1e-6", "no-gamma-decay=e-v", "f32-dot=mu",
                                 "skip-update:3", "late-episode-start", "old-delta-rbar"])
def test_every_planted_bug_is_found_and_shrunk(bug, tmp_path, acrl_bin):
    found = acrl.conformance(lambda c: NumpyAgent(c, bug=bug), cases=CASES, steps=STEPS, seed=3,
                             out=tmp_path)
    assert not found.holds, f"{bug}: not found in {CASES} cases"
    smallest = min(found.departures, key=lambda d: d.steps)
    assert smallest.steps <= 8, f"{bug}: the smallest failing case has {smallest.steps} steps"
    assert smallest.non_finite_step is None
    p = subprocess.run([str(acrl_bin), "crosscheck", "--json", smallest.trace],
                       capture_output=True, text=True)
    assert p.returncode == 1, p.stdout + p.stderr
    assert json.loads(p.stdout)["files"][0]["holds"] is False


def test_an_agent_that_raises_stops_the_run_with_its_exception():
    class Broken:
        def __init__(self, config):
            pass

        def step(self, x, a, r, x_next, episode_start):
            raise ZeroDivisionError("my bug")

    with pytest.raises(ZeroDivisionError, match="my bug"):
        acrl.conformance(Broken, cases=2, steps=5)


def test_an_unknown_reported_key_is_refused_with_the_accepted_ones():
    class Typo:
        def __init__(self, config):
            pass

        def step(self, x, a, r, x_next, episode_start):
            return {"rbar": 0.0}

    with pytest.raises(ValueError, match='unknown key "rbar"; accepted: .*r_bar'):
        acrl.conformance(Typo, cases=1, steps=3)
