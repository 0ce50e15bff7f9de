#!/usr/bin/env python3
"""A small NumPy actor-critic (AC, average reward, the paper's pendulum),
instrumented with acrl.TraceWriter and cross-checked with acrl.crosscheck.

The agent is written here in NumPy from the paper's AC listing (Section III-B,
eq. (8)-(10)); the pendulum and its tile-coded features come from
gymnasium.make("acrl/Pendulum-v0", features=True). Each step is written with
TraceWriter.step(...), which checks the line as it goes; at the end
acrl.crosscheck replays the trace through the reference and says where the two
first disagree.

    python examples/tracewriter_numpy_ac.py --steps 500
    python examples/tracewriter_numpy_ac.py --steps 500 --plant-bug-at 200

With --plant-bug-at T the critic's step size is doubled from step T on: the
first field out of tolerance is then sum_v (the critic's weights after the
update) at step T. Exit status: the cross-check's (0 holds, 1 a mismatch).
Needs `pip install ./python` (see the README's "From Python").
"""

import argparse
import sys
from typing import Dict, List, Optional, Tuple

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

import acrl

#: Active feature indices (``info["features"]``).
Features = NDArray[np.int64]


class NumpyAC:
    """AC with eligibility traces, a Gaussian policy over binary features."""

    def __init__(self, n: int, lam: float, alpha_v: float, alpha_u: float, alpha_r: float) -> None:
        self.n, self.lam = n, lam
        self.alpha_v, self.alpha_u, self.alpha_r = alpha_v, alpha_u, alpha_r
        self.v = np.zeros(n)
        self.u_mu = np.zeros(n)
        self.u_sigma = np.zeros(n)
        self.e_v = np.zeros(n)
        self.e_mu = np.zeros(n)
        self.e_sigma = np.zeros(n)
        self.r_bar = 0.0

    def policy(self, x: Features) -> Tuple[float, float]:
        return float(self.u_mu[x].sum()), float(np.exp(self.u_sigma[x].sum()))

    def update(self, x: Features, a: float, r: float, x_next: Features,
               alpha_v: float) -> Dict[str, float]:
        mu, sigma = self.policy(x)
        v_s = float(self.v[x].sum())
        v_next = float(self.v[x_next].sum())
        delta = r - self.r_bar + v_next - v_s  # gamma = 1
        self.r_bar += self.alpha_r * delta
        self.e_v *= self.lam
        self.e_v[x] += 1.0
        self.v += alpha_v * delta * self.e_v
        self.e_mu *= self.lam
        self.e_mu[x] += (a - mu) / sigma**2
        self.e_sigma *= self.lam
        self.e_sigma[x] += (a - mu) ** 2 / sigma**2 - 1.0
        self.u_mu += self.alpha_u * delta * self.e_mu
        self.u_sigma += self.alpha_u * delta * self.e_sigma
        return dict(v=v_s, mu=mu, sigma=sigma, delta=delta)


def main(argv: Optional[List[str]] = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--steps", type=int, default=500)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--plant-bug-at", type=int, default=None, metavar="T",
                   help="double the critic's step size from step T on")
    p.add_argument("--out", default="numpy-ac.jsonl")
    args = p.parse_args(argv)

    env = gym.make("acrl/Pendulum-v0", features=True)
    core = env.unwrapped
    assert isinstance(core, acrl.AcrlEnv)
    n, k = core.n_features, core.n_active
    lam, alpha_v, alpha_u, alpha_r = 0.75, 0.1 / k, 0.005 / k, 0.001 / k
    agent = NumpyAC(n, lam, alpha_v, alpha_u, alpha_r)
    rng = np.random.default_rng(args.seed)

    with acrl.TraceWriter(args.out, "agent", producer="examples/tracewriter_numpy_ac.py",
                          algorithm="AC", setting="average-reward", gamma=1.0, lambda_=lam,
                          alpha_v=alpha_v, alpha_u=alpha_u, alpha_r=alpha_r,
                          n_features=n) as trace:
        _, info = env.reset(seed=args.seed)
        x, episode_start = info["features"], True
        for t in range(args.steps):
            mu, sigma = agent.policy(x)
            a = mu + sigma * rng.standard_normal()
            _, r, terminated, truncated, info = env.step(np.array([a]))
            x_next = info["features"]
            bug = args.plant_bug_at is not None and t >= args.plant_bug_at
            report = agent.update(x, a, float(r), x_next, alpha_v * 2 if bug else alpha_v)
            trace.step(episode_start=episode_start, x=x, a=a, r=r, x_next=x_next,
                       truncated=truncated, r_bar=agent.r_bar, sum_v=agent.v.sum(),
                       sum_u_mu=agent.u_mu.sum(), sum_u_sigma=agent.u_sigma.sum(), **report)
            # The continuing task goes on through Gymnasium's episode cuts:
            # the next state is the start state, the traces are kept.
            episode_start = False
            if truncated or terminated:
                _, info = env.reset()
                x_next = info["features"]
            x = x_next

    result = acrl.crosscheck(args.out)
    print(f"{result.steps} steps, {result.summary}")
    if result.holds:
        print("every field holds: max abs errors " + ", ".join(
            f"{name} {err:.1e}" for name, err in result.max_errors.items()))
    else:
        f = result.first_failure
        if f is None:
            # No field left its tolerance: the replay stopped.
            print(f"the replay stopped: {result.stopped}")
            return result.status
        names = [fr.name for fr in result.fields
                 if fr.first_failure is not None and fr.first_failure.line == f.line]
        print(f"first departure at step {f.t} (line {f.line}): {', '.join(names)}")
        if f.inputs is not None:
            print(f"  inputs there: a = {f.inputs['a']}, r = {f.inputs['r']}")
    return result.status


if __name__ == "__main__":
    sys.exit(main())
