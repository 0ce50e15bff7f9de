"""Ctrl-C during acrl.sweep and acrl.run: KeyboardInterrupt within 0.5 s,
and a stopped sweep resumes to the results of one never stopped."""

import os
import signal
import subprocess
import sys
import textwrap
import time

import pandas as pd
import pytest

import acrl

SPEC = """\
task = "pendulum"
algorithms = ["AC", "AC-S"]
runs = 6
seed = 1
precision = "f32"

[length]
steps = 200000

[grid]
alpha_v = [0.05, 0.1, 0.5]
alpha_u = [0.001, 0.005, 0.01]
alpha_r = [0.001]
tau = [4]

[record]
bin_steps = 10000
"""

CHILD = textwrap.dedent("""
    import sys, time
    import acrl
    print("started", flush=True)
    try:
        {call}
    except KeyboardInterrupt:
        print("interrupted", time.monotonic(), flush=True)
        sys.exit(3)
    print("finished", flush=True)
""")


def interrupt_after(call, delay, cwd):
    """Runs ``call`` in a child Python, sends it SIGINT ``delay`` s after it
    starts; returns (seconds from the signal to the child's
    KeyboardInterrupt, the child's exit status)."""
    child = subprocess.Popen([sys.executable, "-c", CHILD.format(call=call)], cwd=cwd,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert child.stdout.readline().strip() == "started"
    time.sleep(delay)
    sent = time.monotonic()
    child.send_signal(signal.SIGINT)
    out, err = child.communicate(timeout=60)
    lines = out.split()
    assert "interrupted" in lines, f"the call was not interrupted: {out!r} {err[-2000:]!r}"
    return float(lines[lines.index("interrupted") + 1]) - sent, child.returncode


def test_ctrl_c_stops_a_sweep_within_half_a_second_and_it_resumes(tmp_path):
    spec = tmp_path / "spec.toml"
    spec.write_text(SPEC)
    stopped, fresh = tmp_path / "stopped", tmp_path / "fresh"
    took, status = interrupt_after(f"acrl.sweep({str(spec)!r}, {str(stopped)!r}, threads=2)", 1.5,
                                   tmp_path)
    assert status == 3 and took <= 0.5, f"{took:.3f} s from SIGINT to KeyboardInterrupt"
    journal = (stopped / "journal.jsonl").read_text().splitlines()
    assert 0 < len(journal), "some instances finished before the signal"
    with pytest.raises(acrl.SpecError):
        acrl.read_sweep(stopped, quiet=True)  # incomplete: refused, never passed off as complete
    acrl.sweep(spec, stopped, threads=2, quiet=True)  # resumes
    acrl.sweep(spec, fresh, threads=2, quiet=True)
    a, b = acrl.read_sweep(stopped, quiet=True), acrl.read_sweep(fresh, quiet=True)
    pd.testing.assert_frame_equal(a.runs, b.runs)
    pd.testing.assert_frame_equal(a.configs, b.configs)


def test_ctrl_c_stops_a_long_run_within_half_a_second(tmp_path):
    took, status = interrupt_after("acrl.run(algorithm='AC', steps=10**9, bin_steps=10**6)", 1.0,
                                   tmp_path)
    assert status == 3 and took <= 0.5, f"{took:.3f} s from SIGINT to KeyboardInterrupt"
    # The flag is withdrawn: the next call in the same process runs whole.
    r = acrl.run(algorithm="AC", steps=20_000, bin_steps=10_000)
    assert r["steps"] == 20_000
