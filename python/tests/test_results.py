"""read_sweep, sweep and load_spec against `acrl sweep` and `acrl report`."""

import math
import re

import pandas as pd
import pytest

import acrl
from conftest import cli_error

SPEC = """\
task = "pendulum"
algorithms = ["AC", "AC-S"]
runs = 3
seed = 1
precision = "f32"

[length]
steps = 4000

[grid]
alpha_v = [0.1, 1.0]
alpha_u = [0.005, 5.0]
alpha_r = [0.001]
tau = [4]

[record]
bin_steps = 1000
"""


@pytest.fixture(scope="module")
def finished(tmp_path_factory, acrl_bin):
    import subprocess

    d = tmp_path_factory.mktemp("sweep")
    spec = d / "small.toml"
    spec.write_text(SPEC)
    out = d / "out"
    for args in (["sweep", spec, "--backend", "cpu", "--threads", "2", "--out", out, "--no-progress"],
                 ["report", out]):
        p = subprocess.run([str(acrl_bin), *map(str, args)], capture_output=True, text=True)
        assert p.returncode == 0, p.stderr
    return spec, out


def test_read_sweep_reads_compact_results_as_the_sweep(finished, acrl_bin, tmp_path):
    import subprocess

    _, out = finished
    compact = tmp_path / "compact"
    p = subprocess.run([str(acrl_bin), "compact", str(out), "--into", str(compact)],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    full, small = acrl.read_sweep(out), acrl.read_sweep(compact)
    pd.testing.assert_frame_equal(full.runs, small.runs)
    pd.testing.assert_frame_equal(full.configs, small.configs)
    pd.testing.assert_frame_equal(full.best, small.best)
    # The curves: the best configurations' runs only, equal to the sweep's.
    best = set(full.best.config)
    assert set(small.curves.config) == best
    want = full.curves[full.curves.config.isin(best)].reset_index(drop=True)
    pd.testing.assert_frame_equal(want, small.curves.reset_index(drop=True))


def test_read_sweep_gives_the_reports_numbers(finished):
    _, out = finished
    s = acrl.read_sweep(out)
    assert s.meta["task"] == "pendulum" and s.meta["planned_points"] == 4
    assert len(s.configs) == 8 and len(s.runs) == 24 and len(s.curves) == 96
    assert {"algorithm", "tau", "alpha_v", "alpha_u", "alpha_r"} <= set(s.runs.columns)
    # The best table of report.md, number for number.
    md = (out / "report" / "report.md").read_text()
    for _, b in s.best.iterrows():
        row = next(line for line in md.splitlines() if line.startswith(f"| {b.algorithm} | {b.config} |"))
        assert f"{b.score_mean:.4f} ± {b.score_se:.4f}" in row, row
        assert f"| {b.diverged_runs} / {b.runs} | {b.diverged_runs_all_configs} / {b.runs_all_configs} |" in row
    assert s.configs.best.sum() == 2


def test_diverged_runs_are_padded_with_the_worst_value_as_the_report_does(finished):
    _, out = finished
    s = acrl.read_sweep(out)
    inst = pd.read_csv(out / "instances.csv")
    curves = pd.read_csv(out / "curves.csv")
    diverged = inst[inst.diverged]
    assert len(diverged) > 0, "the grid's α_u = 5 should diverge"
    for _, i in inst.iterrows():
        points = curves[(curves.config == i.config) & (curves.run == i.run)].mean_reward.tolist()
        padded = points + [-1.0] * (4 - len(points))
        run = s.runs[(s.runs.config == i.config) & (s.runs.run == i.run)].iloc[0]
        assert run.diverged == i.diverged and run.completed_points == len(points)
        assert run.score == sum(padded) / 4
        got = s.curves[(s.curves.config == i.config) & (s.curves.run == i.run)]
        assert got.value.tolist() == padded
        assert got.padded.tolist() == [k >= len(points) for k in range(4)]
    for _, c in s.configs.iterrows():
        scores = s.runs[s.runs.config == c.config].score
        assert math.isclose(c.score_mean, scores.mean(), rel_tol=1e-12)


def test_sweep_from_python_writes_the_commands_files(finished, tmp_path):
    spec, out = finished
    mine = acrl.sweep(spec, tmp_path / "py", threads=2)
    assert mine == tmp_path / "py"
    for name in ["configs.csv", "instances.csv", "curves.csv", "summary.json", "spec.toml"]:
        assert (mine / name).read_bytes() == (out / name).read_bytes(), name


def test_load_spec_and_errors_carry_the_commands_messages(finished, tmp_path, cli):
    spec, out = finished
    d = acrl.load_spec(spec)
    assert d["task"] == "pendulum" and d["configs"] == 8 and d["instances"] == 24
    bad = tmp_path / "bad.toml"
    bad.write_text(SPEC.replace("alpha_v = [0.1, 1.0]", "alpha_v = [-1]"))
    with pytest.raises(acrl.SpecError) as e:
        acrl.load_spec(bad)
    p = cli("sweep", bad, "--out", tmp_path / "never")
    assert p.returncode == 2 and str(e.value) == cli_error(p)
    assert re.match(rf"{re.escape(str(bad))}:\d+: key `grid.alpha_v`: ", str(e.value))
    typo = tmp_path / "typo.toml"
    typo.write_text(SPEC.replace("runs = 3", "rnus = 3"))
    with pytest.raises(acrl.SpecError) as e:
        acrl.sweep(typo, tmp_path / "never")
    assert str(e.value) == cli_error(cli("sweep", typo, "--out", tmp_path / "never"))
    assert not (tmp_path / "never").exists()
    with pytest.raises(acrl.SpecError) as e:
        acrl.read_sweep(tmp_path)
    assert str(e.value) == cli_error(cli("report", tmp_path))
    with pytest.raises(OSError, match="cannot read spec"):
        acrl.load_spec(tmp_path / "missing.toml")


def test_read_findings_gives_the_reports_verdicts_and_intervals(repo, tmp_path):
    # The committed full-grid reports; their verdicts are the ones
    # docs/reproduction/README.md tabulates (pendulum: finding 2 inconclusive).
    f = acrl.read_findings(repo / "docs" / "reproduction" / "full" / "pendulum")
    assert list(f.verdicts["number"]) == [1, 2, 3, 4]
    assert list(f.verdicts["verdict"]) == ["holds", "inconclusive", "holds", "holds"]
    assert set(f.verdicts["source"]) == {"confirmation"} and set(f.verdicts["runs"]) == {30}
    c = f.comparisons
    assert (c["delta_lo"] <= c["delta"]).all() and (c["delta"] <= c["delta_hi"]).all()
    assert (c["poi_lo"] <= c["poi"]).all() and (c["poi"] <= c["poi_hi"]).all()
    first = c[(c["number"] == 1) & c["decides"]]
    assert list(first["x"]) == ["AC"] and list(first["y"]) == ["A"] and (first["delta_lo"] > 0).all()
    car = acrl.read_findings(repo / "docs" / "reproduction" / "full" / "mountain-car" / "findings.json")
    assert car.verdicts.set_index("number")["verdict"][2] == "contradicted"
    (tmp_path / "findings.json").write_text('{"confirmation": {"findings": [{"number": 1}]}}')
    with pytest.raises(ValueError, match="not an acrl report's findings.json .missing 'decision'"):
        acrl.read_findings(tmp_path)
    with pytest.raises(OSError):
        acrl.read_findings(tmp_path / "nowhere")


def test_quiet_silences_the_notes_and_unused_axes_are_nan(finished, capfd):
    spec, out = finished
    capfd.readouterr()
    acrl.sweep(spec, out, threads=1)  # already done: the command says it resumes
    assert "resuming: 24 of 24 instances already done" in capfd.readouterr().err
    acrl.sweep(spec, out, threads=1, quiet=True)
    acrl.read_sweep(out, quiet=True)
    assert capfd.readouterr() == ("", "")
    configs = acrl.read_sweep(out, quiet=True).configs
    assert configs["alpha_w"].dtype == "float64" and configs["alpha_w"].isna().all()  # AC, AC-S: no α_w
