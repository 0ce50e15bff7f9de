"""TraceWriter and crosscheck: traces from Python loops replay with zero error
(in Python and under `acrl crosscheck`), a departure is found at its step, and
malformed input is refused with the command's messages."""

import json

import gymnasium as gym
import numpy as np
import pytest

import acrl
from conftest import cli_error

AGENT = dict(algorithm="AC-S", setting="average-reward", gamma=1.0, lambda_=0.75,
             alpha_v=0.1 / 11, alpha_u=0.005 / 11, alpha_r=0.001 / 11, n_features=1001)


def record_agent_trace(path, steps, precision="f64", corrupt_at=None):
    """An agent trace of acrl.Agent on the Gymnasium pendulum, every value reported."""
    env = gym.make("acrl/Pendulum-v0" if precision == "f64" else "acrl/Pendulum-f32-v0",
                   features=True, episode_steps=10_000)
    agent = acrl.Agent("AC-S", precision=precision, alpha_v=AGENT["alpha_v"],
                       alpha_u=AGENT["alpha_u"], alpha_r=AGENT["alpha_r"], lambda_=0.75)
    with acrl.TraceWriter(path, "agent", precision=precision, producer="pytest", **AGENT) as w:
        _, info = env.reset(seed=1)
        x = info["features"]
        for t in range(steps):
            a = agent.sample(x, seed=1, run=0, t=t)
            _, r, term, trunc, info = env.step(np.array([a]))
            x_next = info["features"]
            rep = agent.update((x, a, r, x_next))
            s = agent.sums()
            sum_v = s[0] * (1.5 if t == corrupt_at else 1.0)
            w.step(episode_start=t == 0, x=x, a=a, r=r, x_next=x_next, v=rep["v"], mu=rep["mu"],
                   sigma=rep["sigma"], delta=rep["delta"], r_bar=rep["r_bar"], sum_v=sum_v,
                   sum_u_mu=s[1], sum_u_sigma=s[2])
            x = x_next
        assert w.steps == steps


@pytest.mark.parametrize("precision", ["f64", "f32"])
def test_an_agent_trace_of_the_reference_agent_holds_exactly(cli, tmp_path, precision):
    path = tmp_path / "agent.jsonl"
    record_agent_trace(path, 400, precision)
    res = acrl.crosscheck(path)
    assert res.holds and res.status == 0 and res.steps == 400 and res.kind == "agent"
    assert res.first_failure is None
    for name in ["v", "mu", "sigma", "delta", "r_bar", "sum_v", "sum_u_mu", "sum_u_sigma"]:
        f = res.field(name)
        assert f.compared == 400 and f.max_abs == 0.0, (name, f.max_abs)
    assert res.field("sum_w").compared == 0
    p = cli("crosscheck", "--json", path)
    assert p.returncode == 0
    doc = json.loads(p.stdout)["files"][0]
    assert [(f["name"], f["max_abs"]) for f in doc["fields"]] == [(f.name, f.max_abs) for f in res.fields]


def test_a_departure_is_reported_at_its_step_with_its_inputs(cli, tmp_path):
    path = tmp_path / "bad.jsonl"
    record_agent_trace(path, 50, corrupt_at=17)
    res = acrl.crosscheck(path)
    assert not res.holds and res.status == 1
    f = res.field("sum_v")
    assert f.failures == 1 and f.first_failure.t == 17 and f.first_failure.line == 19
    assert res.first_failure.t == 17
    assert f.first_failure.inputs["t"] == 17 and len(f.first_failure.inputs["x"]) == 11
    rows = f.first_failure.rows
    assert [r["t"] for r in rows] == [15, 16, 17, 18, 19] and not rows[2]["ok"]
    assert res.field("delta").holds
    assert cli("crosscheck", path).returncode == 1
    # rtol is the command's --rtol.
    assert acrl.crosscheck(path, rtol=1.0).holds


@pytest.mark.parametrize("env_id,name", [
    ("acrl/Pendulum-v0", "pendulum"), ("acrl/Pendulum-f32-v0", "pendulum"),
    ("acrl/MountainCar-v0", "mountain-car"), ("acrl/MountainCar-f32-v0", "mountain-car"),
])
@pytest.mark.parametrize("by_id", [False, True])
def test_an_env_trace_recorded_through_gymnasium_replays_with_zero_error(cli, tmp_path, env_id, name, by_id):
    env = gym.make(env_id, **({"episode_steps": 300} if name == "pendulum" else {"max_steps": 300}))
    precision = "f32" if "f32" in env_id else "f64"
    path = tmp_path / "env.jsonl"
    rng = np.random.default_rng(7)
    # The header names the environment as the project does, or by its Gymnasium id.
    with acrl.TraceWriter(path, "env", precision=precision, env=env_id if by_id else name) as w:
        obs, _ = env.reset(seed=0)
        for _ in range(1000):
            a = env.action_space.sample() * 3.0 if rng.random() < 0.5 else np.array([rng.normal()])
            nxt, r, term, trunc, _ = env.step(a)
            w.step(obs=obs, a=a[0], r=r, obs_next=nxt, terminal=term, truncated=trunc)
            obs = env.reset()[0] if term or trunc else nxt
    res = acrl.crosscheck(path)
    assert res.holds and res.steps == 1000
    for f in res.fields:
        assert f.compared == 1000 and f.max_abs == 0.0, (f.name, f.max_abs)
    assert cli("crosscheck", path).returncode == 0


def test_a_tiles_trace_of_the_environments_features_holds(tmp_path):
    env = gym.make("acrl/MountainCar-v0", features=True)
    path = tmp_path / "tiles.jsonl"
    ranges = env.unwrapped.core.observation_ranges()
    with acrl.TraceWriter(path, "tiles", tilings=10, resolution=[10, 10], ranges=ranges,
                          bias=True, layout="rlpark") as w:
        obs, info = env.reset()
        for _ in range(100):
            w.step(obs=obs, x=info["features"])
            obs, _, _, _, info = env.step(np.array([1.0]))
    assert acrl.crosscheck(path).holds


def test_the_writer_refuses_bad_headers_and_lines_with_the_readers_messages(tmp_path):
    path = tmp_path / "t.jsonl"
    name = str(path)
    bad_headers = [
        (dict(kind="agent", **{**AGENT, "algorithm": "ACS"}), f'{name}:1: field `algorithm`: expected one of "A", "AC", "AC-S", "INAC", "INAC-S", got "ACS"'),
        (dict(kind="agent", **{k: v for k, v in AGENT.items() if k != "gamma"}), f"{name}:1: field `gamma`: missing"),
        (dict(kind="agent", **{**AGENT, "alpha_v": -1.0}), f"{name}:1: field `alpha_v`: must be finite and ≥ 0, got -1"),
        (dict(kind="env", env="cartpole"), f'{name}:1: field `env`: unsupported environment "cartpole"'),
        (dict(kind="robot"), f'{name}:1: field `kind`: expected "env", "tiles" or "agent", got "robot"'),
        (dict(kind="agent", precision="f16", **AGENT), f'{name}:1: field `precision`: expected "f64" or "f32", got "f16"'),
    ]
    for kwargs, message in bad_headers:
        with pytest.raises(acrl.TraceFormatError) as e:
            acrl.TraceWriter(path, **kwargs)
        assert message in str(e.value), (message, str(e.value))
    with pytest.raises(ValueError, match="is not finite"):
        acrl.TraceWriter(path, "agent", **{**AGENT, "gamma": float("nan")})

    w = acrl.TraceWriter(path, "agent", **AGENT)
    assert w.path == path
    w.step(episode_start=True, x=[0, 1000], a=0.1, r=0.5, x_next=[1, 1000])
    bad_steps = [
        (dict(episode_start=False, x=[0, 1001], a=0.1, r=0.5, x_next=[1]), f"{name}:3: field `x`: "),
        (dict(x=[0], a=0.1, r=0.5, x_next=[1]), f"{name}:3: field `episode_start`: missing"),
        (dict(episode_start=False, x=[0], a="up", r=0.5, x_next=[1]), f'{name}:3: field `a`: expected a number, got "up"'),
        (dict(episode_start=False, x=[0], a=0.1, r=0.5, x_next=None, truncated=True), f"{name}:3: field `truncated`: true, but `x_next` is null"),
        (dict(episode_start=False, x=[0], a=0.1, r=float("inf"), x_next=[1]), f"{name}:3: field `r`: inf is not finite"),
    ]
    for kwargs, message in bad_steps:
        with pytest.raises(ValueError) as e:
            w.step(**kwargs)
        assert message in str(e.value), (message, str(e.value))
    assert w.steps == 1
    w.step(episode_start=False, x=np.array([2, 1000]), a=np.float64(0.2), r=1.0, x_next=None)
    w.close()
    w.close()
    with pytest.raises(ValueError, match="closed"):
        w.step(episode_start=False, x=[0], a=0.1, r=0.5, x_next=[1])
    lines = path.read_text().splitlines()
    assert len(lines) == 3 and json.loads(lines[2])["t"] == 1
    # Two valid lines, but neither reports a value: nothing to compare, no verdict.
    with pytest.raises(acrl.TraceFormatError, match=r":2: none of the 2 steps reports a value to compare"):
        acrl.crosscheck(path)


def test_crosscheck_raises_the_commands_message_on_a_malformed_file(cli, tmp_path):
    path = tmp_path / "m.jsonl"
    record_agent_trace(path, 5)
    lines = path.read_text().splitlines()
    lines[3] = lines[3].replace('"episode_start":false', '"episode_start":"no"')
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(acrl.TraceFormatError) as e:
        acrl.crosscheck(path)
    p = cli("crosscheck", path)
    assert p.returncode == 2
    assert str(e.value) == cli_error(p)
    assert str(e.value).startswith(f"{path}:4: field `episode_start`: expected")
    (tmp_path / "empty.jsonl").write_text("")
    with pytest.raises(acrl.TraceFormatError, match="empty file"):
        acrl.crosscheck(tmp_path / "empty.jsonl")
    with pytest.raises(OSError, match="cannot open"):
        acrl.crosscheck(tmp_path / "missing.jsonl")
    with pytest.raises(ValueError, match="rtol: must be finite and ≥ 0, got -1"):
        acrl.crosscheck(path, rtol=-1.0)


def test_the_example_finds_its_planted_bug_at_its_step(repo, tmp_path):
    import subprocess
    import sys

    script = repo / "examples" / "tracewriter_numpy_ac.py"
    ok = subprocess.run([sys.executable, script, "--steps", "400", "--out", tmp_path / "ok.jsonl"],
                        capture_output=True, text=True)
    assert ok.returncode == 0, ok.stdout + ok.stderr
    assert "every field holds" in ok.stdout
    bug = subprocess.run([sys.executable, script, "--steps", "400", "--plant-bug-at", "150",
                          "--out", tmp_path / "bug.jsonl"], capture_output=True, text=True)
    assert bug.returncode == 1, bug.stdout + bug.stderr
    assert "first departure at step 150 (line 152): sum_v" in bug.stdout
    assert acrl.crosscheck(tmp_path / "bug.jsonl").first_failure.t == 150


def test_an_unknown_keyword_is_refused_with_the_accepted_names(tmp_path):
    # A typo (rbar= for r_bar=) was written and never compared: refused, nothing written.
    path = tmp_path / "t.jsonl"
    w = acrl.TraceWriter(path, "agent", **AGENT)
    step = dict(episode_start=True, x=[0, 1000], a=0.1, r=0.5, x_next=[1, 1000], v=0.0)
    with pytest.raises(acrl.TraceFormatError) as e:
        w.step(**step, rbar=0.0)
    assert str(e.value).startswith(
        f"{path}:2: field `rbar`: unknown field; accepted: t, episode_start, x, a, r, x_next, truncated, "
        "v, mu, sigma, delta, r_bar, sum_v,"), str(e.value)
    assert str(e.value).endswith("did you mean `r_bar`?")
    assert w.steps == 0
    # A producer's own fields begin with `_`, and the format's names pass.
    w.step(**step, _loss=1.5, _note="mine")
    w.close()
    assert json.loads(path.read_text().splitlines()[1])["_loss"] == 1.5
    assert acrl.crosscheck(path).holds
    with pytest.raises(acrl.TraceFormatError, match="field `alpha`: unknown field; accepted: format, version, kind"):
        acrl.TraceWriter(path, "agent", alpha=0.1, **AGENT)
    with pytest.raises(acrl.TraceFormatError, match=r"field `policy.sigma0`: unknown field; accepted: mean_offset"):
        acrl.TraceWriter(path, "agent", policy=dict(sigma0=1.0), **AGENT)
    env = acrl.TraceWriter(tmp_path / "env.jsonl", "env", env="acrl/Pendulum-v0")
    with pytest.raises(acrl.TraceFormatError, match="field `done`: unknown field; accepted: obs, a, r, obs_next, terminal"):
        env.step(obs=[0.0, 0.0], a=0.1, r=1.0, obs_next=[0.0, 0.0], done=False)


def test_every_registered_gymnasium_id_names_an_env_trace(tmp_path):
    from acrl.envs import IDS

    for env_id, (task, precision) in IDS.items():
        params = dict(params=dict(cycle_ms=10, contact="ground")) if task == "robot" else {}
        w = acrl.TraceWriter(tmp_path / "t.jsonl", "env", precision=precision, env=env_id, **params)
        w.close()
        other = "f32" if precision == "f64" else "f64"
        with pytest.raises(acrl.TraceFormatError, match=f'is the {precision} {task}, but `precision` is "{other}"'):
            acrl.TraceWriter(tmp_path / "t.jsonl", "env", precision=other, env=env_id, **params)
    # The robot's header states its control cycle and contact; its steps the hidden state.
    with pytest.raises(acrl.TraceFormatError, match="field `params.cycle_ms`: missing"):
        acrl.TraceWriter(tmp_path / "t.jsonl", "env", env="acrl/Robot-v0")
    w = acrl.TraceWriter(tmp_path / "t.jsonl", "env", env="robot", params=dict(cycle_ms=250, contact="suspended"))
    zeros = [0.0] * 15
    with pytest.raises(acrl.TraceFormatError, match="field `state`: missing"):
        w.step(obs=zeros, a=50.0, r=-1.0, obs_next=zeros, terminal=False)


def test_an_unknown_environment_lists_the_accepted_ones(tmp_path):
    with pytest.raises(acrl.TraceFormatError) as e:
        acrl.TraceWriter(tmp_path / "t.jsonl", "env", env="Pendulum-v1")
    message = str(e.value)
    assert 'unsupported environment "Pendulum-v1"; accepted: "pendulum", "mountain-car", "robot", ' \
        '"acrl/Pendulum-v0"' in message, message
    assert "Gymnasium's own \"Pendulum-v1\" is a different pendulum" in message
    assert '"MountainCarContinuous-v0" a different mountain car' in message


def test_a_trace_with_no_steps_gets_no_verdict(cli, tmp_path):
    # It held before (status 0), with nothing compared.
    path = tmp_path / "empty.jsonl"
    with acrl.TraceWriter(path, "agent", **AGENT):
        pass
    with pytest.raises(acrl.TraceFormatError, match=r":1: no steps after the header: nothing to compare"):
        acrl.crosscheck(path)
    p = cli("crosscheck", path)
    assert p.returncode == 2 and "nothing to compare" in cli_error(p)
