"""acrl.Agent against `acrl run`: the same bits (fingerprint and weight sums)
from a Python loop over acrl's environments; copies, reports, bad input."""

import json
import re
import struct

import numpy as np
import pytest

import acrl
from conftest import cli_error


def bits(x: float) -> int:
    return struct.unpack("<q", struct.pack("<d", x))[0]


def python_run(task, algorithm, applied, lam, precision, steps=None, episodes=None,
               seed=1, run=0, episode_steps=None, starting_state=False):
    """The learning loop of gpu-sweep/src/experiment.rs, driven from Python."""
    env = acrl.Env(task, precision, episode_steps=episode_steps)
    env.set_key(seed, run, 0)
    agent = acrl.Agent(algorithm, precision=precision, lambda_=lam, n_features=env.n_features,
                       setting="starting-state" if starting_state else "average-reward",
                       **applied)
    env.reset()
    agent.begin_episode()
    x = env.features()
    t, done_episodes = 0, 0
    while (steps is None or t < steps) and (episodes is None or done_episodes < episodes):
        a = agent.sample(x, seed=seed, run=run, t=t)
        _, r, terminal, truncated = env.step(a)
        x_next = None if terminal else env.features()
        report = agent.update(acrl.Transition(x, a, r, x_next))
        assert report["diverged"] is None, t
        t += 1
        if terminal or truncated:
            done_episodes += 1
            env.reset()
            if starting_state or episode_steps is not None:
                agent.begin_episode()
            x = env.features()
        else:
            x = x_next
    return agent, t


def applied_of(record):
    s = record["config"]["step_sizes"]
    applied = {k: s[k]["applied"] for k in ["alpha_u", "alpha_v", "alpha_r"]}
    return applied


def assert_same_bits(agent, summary):
    assert agent.fingerprint() == summary["fingerprint"]
    got = agent.sums()
    want = summary["weight_sums"]
    for k, name in enumerate(["v", "u_mu", "u_sigma", "w_mu", "w_sigma", "r_bar"]):
        assert bits(got[k]) == bits(want[name]), (name, got[k], want[name])


@pytest.mark.parametrize("precision", ["f32", "f64"])
def test_a_python_loop_gives_acrl_runs_bits_on_the_pendulum(cli, tmp_path, precision):
    out = tmp_path / "run"
    cli("run", "--steps", 20000, "--seed", 3, "--run", 1, "--precision", precision,
        "--no-progress", "--out", out, check=True)
    record = json.loads((out / "run.json").read_text())
    agent, _ = python_run("pendulum", "AC-S", applied_of(record), record["config"]["lambda"],
                          precision, steps=20000, seed=3, run=1)
    assert_same_bits(agent, record["summary"])


def test_a_python_loop_gives_acrl_runs_bits_on_mountain_car(cli, tmp_path):
    out = tmp_path / "run"
    cli("run", "--task", "mountain-car", "--algorithm", "AC", "--episodes", 3, "--precision", "f64",
        "--no-progress", "--out", out, check=True)
    record = json.loads((out / "run.json").read_text())
    applied = applied_of(record)
    agent, steps = python_run("mountain-car", "AC", applied, record["config"]["lambda"], "f64",
                              episodes=3, starting_state=True)
    assert steps == record["summary"]["steps"]
    assert_same_bits(agent, record["summary"])


def test_episodic_pendulum_runs_agree_between_the_cli_python_and_acrl_run(cli, tmp_path):
    out = tmp_path / "run"
    cli("run", "--steps", 12000, "--episode-steps", 5000, "--bin", 1000, "--no-progress",
        "--out", out, check=True)
    record = json.loads((out / "run.json").read_text())
    assert record["summary"]["episodes"] == 2 and record["config"]["episode_steps"] == 5000
    agent, _ = python_run("pendulum", "AC-S", applied_of(record), record["config"]["lambda"], "f32",
                          steps=12000, episode_steps=5000)
    assert_same_bits(agent, record["summary"])
    r = acrl.run(steps=12000, episode_steps=5000, bin_steps=1000)
    assert r["fingerprint"] == record["summary"]["fingerprint"]
    assert [e["steps"] for e in r["episodes"]] == [5000, 5000]
    # Without the option: the paper's continuing pendulum, other bits.
    assert acrl.run(steps=12000, bin_steps=1000)["fingerprint"] != r["fingerprint"]


def test_reports_weights_and_traces():
    agent = acrl.Agent("AC", alpha_v=0.1, alpha_u=0.01, alpha_r=0.01, n_features=5, tau=4)
    assert agent.config["lambda"] == 0.75 and agent.config["sigma_scaling"] == "none"
    x = [0, 3]
    mu, sigma = agent.policy(x)
    assert (mu, sigma) == (0.0, 1.0)
    rep = agent.update({"x": x, "a": 0.5, "r": 1.0, "x_next": [1, 4]})
    # δ = r − r̄ + v(s′) − v(s) = 1 with zero weights; the critic moves by α_v·δ·e.
    assert rep["delta"] == 1.0 and rep["v"] == 0.0 and rep["diverged"] is None
    assert rep["r_bar"] == 0.01
    w = agent.weights
    assert w["v"].tolist() == [0.1, 0.0, 0.0, 0.1, 0.0]
    assert agent.traces["e_v"].tolist() == [1.0, 0.0, 0.0, 1.0, 0.0]
    # Copies: changing them changes nothing.
    w["v"][:] = 7.0
    assert agent.weights["v"].tolist() == [0.1, 0.0, 0.0, 0.1, 0.0]
    agent.begin_episode()
    assert not agent.traces["e_v"].any()
    assert agent.weights["v"][0] == 0.1
    # A terminal s′ has no features.
    rep = agent.update(acrl.Transition([1], 0.0, -1.0, None))
    assert rep["v_next"] == 0.0
    f32 = acrl.Agent("AC-S", alpha_u=0.01, precision="f32", n_features=3)
    assert f32.weights["v"].dtype == np.float32 and f32.config["sigma_scaling"] == "both"
    # The draw acrl run uses: a = z·σ + μ.
    assert f32.sample([0], seed=1, run=0, t=5) == acrl.action_noise(1, 0, 5, "f32")


def test_bad_input_raises_value_errors_naming_what_is_wrong_and_never_panics():
    agent = acrl.Agent("AC", alpha_v=0.1, alpha_u=0.01, n_features=5)
    cases = [
        (lambda: acrl.Agent("ACS", alpha_u=0.1), 'algorithm: expected one of "A", "AC", "AC-S", "INAC", "INAC-S", got "ACS"'),
        (lambda: acrl.Agent("AC", alpha_u=0.1, alpha_v=-1.0), "agent `alpha_v`: must be finite and ≥ 0, got -1"),
        (lambda: acrl.Agent("AC", alpha_u=0.1, lambda_=1.5), "agent `lambda`: must be in [0, 1], got 1.5"),
        (lambda: acrl.Agent("AC", alpha_u=0.1, tau=0.5), "tau: must be finite and ≥ 1, got 0.5"),
        (lambda: acrl.Agent("AC", alpha_u=0.1, lambda_=0.5, tau=2.0), "tau: cannot be given with lambda_"),
        (lambda: acrl.Agent("AC", alpha_u=0.1, n_features=0), "n_features: must be in 1..=1048576, got 0"),
        (lambda: acrl.Agent("AC", alpha_u=0.1, setting="episodic"), "setting: expected"),
        (lambda: acrl.Agent("AC", alpha_u=0.1, sigma_scaling="all"), "sigma_scaling: expected"),
        (lambda: acrl.Agent("AC", alpha_u=0.1, precision="f16"), "precision: expected"),
        (lambda: acrl.Agent("AC", alpha_u=1e39, precision="f32"), "agent `alpha_u`: must be finite and ≥ 0, got inf (in f32 arithmetic)"),
        (lambda: agent.policy([0, 5]), "x[1]: feature index 5 is outside 0..5 (the agent has 5 features)"),
        (lambda: agent.policy([-1]), "x[0]: feature index -1 is outside 0..5"),
        (lambda: agent.policy([0.5]), "x[0]: expected an integer feature index, got 0.5 (float)"),
        (lambda: agent.policy(3), "x: expected a sequence of feature indices, got int"),
        (lambda: agent.update(([0], 0.1, float("nan"), [1])), "r: must be finite, got NaN"),
        (lambda: agent.update(([0], 0.1, 1.0, [9])), "x_next[0]: feature index 9 is outside 0..5"),
        (lambda: agent.update(([0], 0.1, 1.0)), "transition: expected (x, a, r, x_next), got a tuple of 3 entries"),
        (lambda: agent.update({"x": [0], "a": 0.1, "r": 1.0}), "transition: missing `x_next`"),
        (lambda: agent.update(42), "transition: 42 (int) has no attribute `x`"),
        (lambda: acrl.action_noise(1, 0, 0, "f16"), "precision: expected"),
    ]
    for call, message in cases:
        with pytest.raises(ValueError) as e:
            call()
        assert message in str(e.value), (message, str(e.value))
    # NumPy inputs are accepted.
    agent.update((np.array([0, 1]), np.float32(0.25), np.float64(1.0), np.array([2])))


def test_acrl_run_takes_acrl_runs_flags_with_its_messages(cli, tmp_path):
    # The command's message, its flags written as the Python keywords.
    for kwargs, args in [
        (dict(task="mountain-car", episode_steps=10), ["--task", "mountain-car", "--episode-steps", "10"]),
        (dict(algorithm="A", alpha_v=0.1 / 11), ["--algorithm", "A", "--alpha-v", "0.1"]),
        (dict(steps=1000, bin_steps=300), ["--steps", "1000", "--bin", "300"]),
    ]:
        with pytest.raises(acrl.SpecError) as e:
            acrl.run(**kwargs)
        p = cli("run", *args, "--out", tmp_path / "never")
        assert p.returncode == 2
        python_names = {"--episode-steps": "episode_steps", "--alpha-v": "alpha_v", "--bin": "bin_steps",
                        "--steps": "steps", "--task": "task", "--algorithm": "algorithm"}
        want = re.sub(r"--[a-z-]+", lambda m: python_names.get(m.group(0), m.group(0)), cli_error(p))
        assert str(e.value) == want and "--" not in str(e.value)
    assert not (tmp_path / "never").exists()
    with pytest.raises(acrl.SpecError, match=r"^alpha_v: must be finite and ≥ 0, got -1"):
        acrl.run(alpha_v=-1)
    with pytest.raises(acrl.SpecError, match=r"^bin: the keyword is bin_steps"):
        acrl.run(bin=1000)
    with pytest.raises(acrl.SpecError, match="unexpected argument 'colour'"):
        acrl.run(colour="red")
    with pytest.raises(ValueError, match="writes no files"):
        acrl.run(out="x")


@pytest.mark.parametrize("precision", ["f32", "f64"])
def test_acrl_run_takes_step_sizes_as_applied_as_agent_does(cli, tmp_path, precision):
    """alpha_v=0.1/11 in Python is the command's --alpha-v 0.1: the same run, bit for bit."""
    out = tmp_path / "run"
    cli("run", "--steps", 20000, "--alpha-v", 0.1, "--alpha-u", 0.005, "--alpha-r", 0.001,
        "--precision", precision, "--no-progress", "--out", out, check=True)
    record = json.loads((out / "run.json").read_text())
    r = acrl.run(steps=20000, alpha_v=0.1 / 11, alpha_u=0.005 / 11, alpha_r=0.001 / 11,
                 precision=precision)
    assert r["fingerprint"] == record["summary"]["fingerprint"]
    rounded = (lambda x: float(np.float32(x))) if precision == "f32" else float
    assert r["applied"]["alpha_v"] == rounded(0.1 / 11)
    assert r["applied"]["alpha_w"] == r["applied"]["alpha_v"]  # α_w defaults to α_v, as applied
    assert acrl.run(steps=20000, alpha_v=0.1, precision=precision)["applied"]["alpha_v"] == rounded(0.1)
    # Exactly as given, also where a factor × 11 / 11 would round elsewhere.
    x = 0.04596034657377336
    assert (x * 11) / 11 != x
    assert acrl.run(steps=4096, bin_steps=4096, alpha_v=x, precision="f64")["applied"]["alpha_v"] == x


def test_key_words_outside_32_bits_are_refused_naming_the_argument():
    agent = acrl.Agent("AC", alpha_v=0.1, alpha_u=0.01, n_features=10)
    for bad, what in [(dict(seed=-1, run=0, t=0), "seed"), (dict(seed=0, run=2**32, t=0), "run"),
                      (dict(seed=0, run=0, t=-5), "t")]:
        with pytest.raises(ValueError, match=rf"^{what}: must be in 0..2\*\*32 \(0 to 4294967295\), got"):
            agent.sample([1], **bad)
        with pytest.raises(ValueError, match=rf"^{what}: must be in 0..2\*\*32"):
            acrl.action_noise(bad["seed"], bad["run"], bad["t"])
    assert agent.sample([1], seed=np.uint32(7), run=0, t=0) == agent.sample([1], seed=7, run=0, t=0)


def test_exceptions_are_named_from_the_package(tmp_path):
    assert acrl.TraceFormatError.__module__ == "acrl" and acrl.SpecError.__module__ == "acrl"
    with pytest.raises(IsADirectoryError, match="is a directory, not an acrl-trace file"):
        acrl.crosscheck(tmp_path)


def test_value_and_divergence():
    agent = acrl.Agent("AC", alpha_v=1e300, alpha_u=0.0, n_features=3)
    assert agent.n_features == 3 and agent.precision == "f64" and agent.diverged is None
    agent.update(([0], 0.0, 1.0, [1]))
    assert agent.value([0]) == 1e300 and agent.value([1, 2]) == 0.0
    rep = agent.update(([0], 0.0, 1.0, [1]))
    assert rep["diverged"] == "delta" and agent.diverged == "delta"
    assert agent.value([0]) == 1e300  # the refused step changed nothing
