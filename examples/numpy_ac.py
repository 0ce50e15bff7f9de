#!/usr/bin/env python3
"""An independent NumPy implementation of Degris, Pilarski & Sutton (2012) that
writes acrl-trace files (docs/trace-format.md, version 1).

Written from the paper's equations (Section III-B listings, eq. (8)-(10), the
sigma^2 scaling of Section IV) and the trace spec, with the tasks and tile
layout of RLPark (the authors' Java library) as docs/departures.md
describes them. It shares no code with the Rust reference: its traces are a
real cross-check (`acrl crosscheck FILE`).

    python3 examples/numpy_ac.py --algorithm AC-S --task pendulum --steps 3000 --out ac-s.jsonl
    python3 examples/numpy_ac.py --algorithm INAC --precision f32 --task mountain-car --out inac32.jsonl
    python3 examples/numpy_ac.py --kind tiles --task mountain-car --out tiles.jsonl
    python3 examples/numpy_ac.py --kind env --task pendulum --steps 500 --out env.jsonl
    cargo run --release -p acrl-gpu-sweep --bin acrl -- crosscheck ac-s.jsonl tiles.jsonl env.jsonl

Differences from the reference that stay below any tolerance: NumPy sums in
its own order (pairwise), and with --trace-threshold 0 it keeps every trace
entry, where the reference sets entries below 2^-960 (f64) to 0; such an
entry changes a weight only when that weight is below ~1e-276 relative.
"""

import argparse
import json
import math

import numpy as np

# ---------------------------------------------------------------- tasks ----
# RLPark's SwingPendulum: theta = 0 upright, reward cos(theta) of the new state.
PEND_DT = 0.01
PEND_MAX_V = (math.pi / 4.0) / PEND_DT  # the paper's velocity bound, 78.54
PEND_START = (math.pi / 2.0, 0.0)


def pendulum_step(s, a):
    theta, omega = s
    torque = min(max(a, -2.0), 2.0)
    acc = -0.01 * omega + (1.0 * 9.8 * 1.0) * math.sin(theta) + torque
    omega = min(max(omega + acc, -PEND_MAX_V), PEND_MAX_V)
    theta = theta + omega * PEND_DT
    if theta >= math.pi:
        theta -= 2.0 * math.pi
    if theta < -math.pi:
        theta += 2.0 * math.pi
    return (theta, omega), math.cos(theta), False


# RLPark's MountainCar: reward -1 every step, the goal p >= 0.6 is absorbing.
MC_START = (-0.5, 0.0)


def mountain_car_step(s, a):
    p, v = s
    throttle = min(max(a, -1.0), 1.0)
    v = min(max((v + 0.001 * throttle) - 0.0025 * math.cos(3.0 * p), -0.07), 0.07)
    p = p + v
    if p < -1.2:
        v = 0.0
    p = min(max(p, -1.2), 0.6)
    return (p, v), -1.0, p >= 0.6


TASKS = {
    "pendulum": dict(step=pendulum_step, start=PEND_START, setting="average-reward",
                     ranges=[(-math.pi, math.pi), (-PEND_MAX_V, PEND_MAX_V)]),
    "mountain-car": dict(step=mountain_car_step, start=MC_START, setting="starting-state",
                         ranges=[(-1.2, 0.6), (-0.07, 0.07)]),
}

# ---------------------------------------------------------- tile coding ----
# Ten 10x10 tilings over both inputs plus one bias feature, RLPark's
# TileCodersNoHashing layout: tiling k is shifted down by k offsets.
TILINGS, RES = 10, 10
N_FEATURES = TILINGS * RES * RES + 1


def tiles(obs, ranges):
    x = []
    for k in range(TILINGS):
        index, stride = k * RES ** len(ranges), 1
        for o, (lo, hi) in zip(obs, ranges):
            offset = (hi - lo) / (RES * TILINGS - TILINGS + 1)
            lo_k = lo - k * offset
            hi_k = lo_k + (offset * TILINGS) * RES
            width = (hi_k - lo_k) / RES
            o = min(max(o, lo_k + 1e-4 * width), hi_k - 1e-4 * width)
            index += int((o - lo_k) / width) * stride
            stride *= RES
        x.append(index)
    x.append(N_FEATURES - 1)  # the bias, last
    return x


# ---------------------------------------------------------------- agent ----
class Agent:
    """AC / AC-S / INAC / INAC-S with traces (and A: AC with alpha_v = 0)."""

    def __init__(self, algorithm, gamma, lam, alpha_v, alpha_u, alpha_r, alpha_w, threshold, dtype=np.float64):
        self.natural = algorithm.startswith("INAC")
        self.scaled = algorithm.endswith("-S")
        self.critic = algorithm != "A"
        # Every constant in the arithmetic's own type (f32: rounded once, as
        # the checker rounds the header's values).
        d = self.dtype = dtype
        self.gamma, self.lam, self.threshold = d(gamma), d(lam), d(threshold)
        self.alpha_v, self.alpha_u, self.alpha_r, self.alpha_w = d(alpha_v), d(alpha_u), d(alpha_r), d(alpha_w)
        z = lambda: np.zeros(N_FEATURES, dtype)
        self.v, self.u_mu, self.u_sigma, self.w_mu, self.w_sigma = z(), z(), z(), z(), z()
        self.e_v, self.e_mu, self.e_sigma = z(), z(), z()
        self.r_bar = d(0.0)

    def policy(self, x):
        mu = self.u_mu[x].sum()
        sigma = np.exp(self.u_sigma[x].sum())
        return mu, sigma

    def reset_traces(self):
        self.e_v[:] = 0.0
        self.e_mu[:] = 0.0
        self.e_sigma[:] = 0.0

    def _trace(self, e, x, value):
        e *= self.gamma * self.lam
        e[x] += value
        e[np.abs(e) <= self.threshold] = 0.0

    def update(self, x, a, r, x_next):
        mu, sigma = self.policy(x)
        v_s = self.v[x].sum()
        v_next = self.dtype(0.0) if x_next is None else self.v[x_next].sum()
        delta = r - self.r_bar + self.gamma * v_next - v_s  # TD error, Section III-A
        self.r_bar += self.alpha_r * delta
        if self.critic:  # TD(lambda)
            self._trace(self.e_v, x, 1.0)
            self.v += self.alpha_v * delta * self.e_v
        # Compatible features, eq. (9) and (10); x sigma^2 for AC-S / INAC-S.
        c_mu = (a - mu) / sigma ** 2
        c_sigma = (a - mu) ** 2 / sigma ** 2 - 1.0
        if self.scaled:
            c_mu, c_sigma = c_mu * sigma ** 2, c_sigma * sigma ** 2
        psi_mu, psi_sigma = np.zeros(N_FEATURES, self.dtype), np.zeros(N_FEATURES, self.dtype)
        psi_mu[x], psi_sigma[x] = c_mu, c_sigma
        self._trace(self.e_mu, x, c_mu)
        self._trace(self.e_sigma, x, c_sigma)
        if not self.natural:  # eq. (8)
            self.u_mu += self.alpha_u * delta * self.e_mu
            self.u_sigma += self.alpha_u * delta * self.e_sigma
        else:  # INAC: w <- w - alpha psi psi^T w + alpha delta e_u; u <- u + alpha_u w
            psi_w = psi_mu @ self.w_mu + psi_sigma @ self.w_sigma
            self.w_mu += -self.alpha_w * psi_w * psi_mu + self.alpha_w * delta * self.e_mu
            self.w_sigma += -self.alpha_w * psi_w * psi_sigma + self.alpha_w * delta * self.e_sigma
            self.u_mu += self.alpha_u * self.w_mu
            self.u_sigma += self.alpha_u * self.w_sigma
        return dict(v=v_s, mu=mu, sigma=sigma, delta=delta)


# --------------------------------------------------------------- output ----
def line(obj):
    # json.dumps writes floats with repr(): the shortest round-trip form.
    return json.dumps(obj, separators=(",", ":"), allow_nan=False) + "\n"


def header(kind, precision="f64", **fields):
    return dict(format="acrl-trace", version=1, kind=kind,
                producer="examples/numpy_ac.py (NumPy %s)" % np.__version__, precision=precision, **fields)


def agent_trace(args, out):
    task = TASKS[args.task]
    m = 11.0  # step sizes are factors divided by the active features
    alpha_r = args.alpha_r / m if task["setting"] == "average-reward" else 0.0
    alpha_v = 0.0 if args.algorithm == "A" else args.alpha_v / m
    dt = dict(f64=np.float64, f32=np.float32)[args.precision]
    agent = Agent(args.algorithm, 1.0, args.lam, alpha_v, args.alpha_u / m, alpha_r, alpha_v, args.trace_threshold, dt)
    out.write(line(header(
        "agent", args.precision, algorithm=args.algorithm, sigma_scaling="both" if agent.scaled else "none",
        setting=task["setting"], gamma=1.0, **{"lambda": args.lam}, alpha_v=alpha_v,
        alpha_u=args.alpha_u / m, alpha_r=alpha_r, alpha_w=alpha_v, n_features=N_FEATURES,
        policy=dict(mean_offset=0.0, sigma_scale=1.0, sigma_epsilon=0.0, sigma_min=0.0),
        trace_threshold=args.trace_threshold, initial=dict(r_bar=0.0), task=args.task)))
    rng = np.random.default_rng(args.seed)
    s, steps_in_episode, episode_start = task["start"], 0, True
    for t in range(args.steps):
        x = tiles(s, task["ranges"])
        mu, sigma = agent.policy(x)
        a = dt(mu + sigma * dt(rng.standard_normal()))
        if args.task == "pendulum" and t % args.reset_period == 0:
            s_next, r, terminal = PEND_START, math.cos(PEND_START[0]), False  # re-initialised
        else:
            s_next, r, terminal = task["step"](s, a)
        steps_in_episode += 1
        cut = args.task == "mountain-car" and not terminal and steps_in_episode >= args.max_steps
        if cut and args.time_limit == "terminate":
            terminal, cut = True, False
        x_next = None if terminal else tiles(s_next, task["ranges"])
        if episode_start:
            agent.reset_traces()
        r = dt(r)
        rep = agent.update(x, a, r, x_next)
        if not all(math.isfinite(v) for v in rep.values()):
            raise SystemExit("numpy_ac.py: the run diverged at step %d: use smaller step sizes" % t)
        step = dict(t=t, episode_start=episode_start, x=x, a=a, r=r, x_next=x_next)
        if cut:
            step["truncated"] = True
        step.update(rep, r_bar=agent.r_bar, sum_v=agent.v.sum(), sum_u_mu=agent.u_mu.sum(),
                    sum_u_sigma=agent.u_sigma.sum())
        if agent.natural:
            step["sum_w"] = agent.w_mu.sum() + agent.w_sigma.sum()
        out.write(line({k: float(v) if isinstance(v, np.floating) else v for k, v in step.items()}))
        episode_start = False
        if terminal or cut:
            s, steps_in_episode = task["start"], 0
            episode_start = task["setting"] == "starting-state"
        else:
            s = s_next


def env_trace(args, out):
    task = TASKS[args.task]
    out.write(line(header("env", env=args.task, params={})))
    rng = np.random.default_rng(args.seed)
    s = task["start"]
    for _ in range(args.steps):
        a = float(1.5 * rng.standard_normal())
        s_next, r, terminal = task["step"](s, a)
        out.write(line(dict(obs=list(s), a=a, r=r, obs_next=list(s_next), terminal=terminal)))
        s = task["start"] if terminal else s_next


def tiles_trace(args, out):
    ranges = TASKS[args.task]["ranges"]
    out.write(line(header("tiles", tilings=TILINGS, resolution=[RES, RES], ranges=ranges, bias=True,
                          layout="rlpark", n_features=N_FEATURES)))
    rng = np.random.default_rng(args.seed)
    for _ in range(args.steps):
        obs = [float(lo + (hi - lo) * (1.4 * rng.random() - 0.2)) for lo, hi in ranges]  # some outside
        out.write(line(dict(obs=obs, x=tiles(obs, ranges))))


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--kind", choices=["agent", "env", "tiles"], default="agent")
    p.add_argument("--algorithm", choices=["A", "AC", "AC-S", "INAC", "INAC-S"], default="AC")
    p.add_argument("--task", choices=sorted(TASKS), default="pendulum")
    p.add_argument("--steps", type=int, default=2000)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--lambda", dest="lam", type=float, default=0.75)
    p.add_argument("--alpha-v", type=float, default=0.1, help="factor, divided by 11")
    p.add_argument("--alpha-u", type=float, default=0.001, help="factor, divided by 11")
    p.add_argument("--alpha-r", type=float, default=0.01, help="factor, divided by 11 (pendulum only)")
    p.add_argument("--trace-threshold", type=float, default=0.0)
    p.add_argument("--reset-period", type=int, default=1000, help="pendulum re-initialisation")
    p.add_argument("--max-steps", type=int, default=5000, help="mountain car time limit")
    p.add_argument("--time-limit", choices=["truncate", "terminate"], default="truncate")
    p.add_argument("--precision", choices=["f64", "f32"], default="f64",
                   help="the agent's arithmetic (agent traces; the tasks run in f64)")
    p.add_argument("--out", required=True)
    args = p.parse_args()
    with open(args.out, "w", encoding="utf-8") as out:
        dict(agent=agent_trace, env=env_trace, tiles=tiles_trace)[args.kind](args, out)


if __name__ == "__main__":
    main()
