// agent.wgsl: the agent's arithmetic shared by both learner kernels
// (kernel.wgsl for the Section V tasks, robot_kernel.wgsl for the robot):
// the per-instance configuration, the policy, the update's prologue (δ, ψ,
// ψᵀw, the divergence rule) and the dense update of four features — the
// WGSL twins of reference/src/policy.rs and agent.rs `Agent::update`.

// The eight vectors of an instance in a learner's `vecs`, in this order
// (each kernel says how long a vector is and where an instance's start).
const NVEC: u32 = 8u;
const VEC_V: u32 = 0u;
const VEC_U_MU: u32 = 1u;
const VEC_U_SIGMA: u32 = 2u;
const VEC_W_MU: u32 = 3u;
const VEC_W_SIGMA: u32 = 4u;
const VEC_E_V: u32 = 5u;
const VEC_E_MU: u32 = 6u;
const VEC_E_SIGMA: u32 = 7u;

// InstParams.flags bits.
const FLAG_CRITIC: u32 = 1u;
const FLAG_NATURAL: u32 = 2u;
const FLAG_STARTING_STATE: u32 = 4u;
const FLAG_LENGTH_EPISODES: u32 = 8u;

// InstParams.scaling.
const SCALING_NONE: u32 = 0u;
const SCALING_BOTH: u32 = 1u;

// InstState.status.
const STATUS_RUNNING: u32 = 0u;
const STATUS_FINISHED: u32 = 1u;
const STATUS_DIVERGED: u32 = 2u;

// Record kinds (records[i].x).
const REC_BIN: u32 = 1u;
const REC_EPISODE: u32 = 2u;

// The learning loop's state (experiment.rs `run_loop`: step and episode
// counters, the curve's sums, the status, r̄), the first eleven words of
// each learner's per-instance state (layout.rs `LoopState`).
struct LoopState {
    t: u32,
    episodes: u32,
    episode_steps: u32,
    episode_reward: f32,
    bin_count: u32,
    bin_reward: f32,
    // The Section V environments' step counter (unused by the robot).
    env_counter: u32,
    status: u32,
    diverged_step: u32,
    diverged_cause: u32,
    r_bar: f32,
}

// Per dispatch (uniform).
struct DispatchParams {
    // Steps each instance may take in this dispatch (≤ the loop budget).
    budget: u32,
    // Records each instance may hold in `records` before the host drains them.
    record_cap: u32,
    _pad0: u32,
    _pad1: u32,
}

// Per instance, read only: the configuration (AgentConfig, RunSpec).
struct InstParams {
    task: u32,
    flags: u32,
    scaling: u32,
    length: u32,
    bin_steps: u32,
    seed: u32,
    run: u32,
    bin_f: f32,
    gamma: f32,
    lambda: f32,
    alpha_v: f32,
    alpha_u: f32,
    alpha_r: f32,
    alpha_w: f32,
    mean_offset: f32,
    sigma_scale: f32,
    sigma_epsilon: f32,
    sigma_min: f32,
    threshold: f32,
    max_abs: f32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
    _pad3: u32,
}

// Four consecutive features: the five weights and three traces.
struct Slot {
    v: vec4<f32>,
    um: vec4<f32>,
    us: vec4<f32>,
    wm: vec4<f32>,
    ws: vec4<f32>,
    ev: vec4<f32>,
    em: vec4<f32>,
    es: vec4<f32>,
}

// The constants of one step's dense update.
struct Dense {
    critic: bool,
    natural: bool,
    gl: f32,
    // `prune_cut` of the trace threshold θ.
    cut: f32,
    alpha_u: f32,
    // This step's scalars.
    u: StepUpdate,
}

// The scalars of one step's update that every feature's update uses
// (agent.rs Agent::update): α_v δ, α_u δ, α_w ψᵀw, α_w δ and ψ.
struct StepUpdate {
    critic_step: f32,
    actor_step: f32,
    fisher_step: f32,
    td_step: f32,
    psi_mean: f32,
    psi_sigma: f32,
}

fn step_update(p: InstParams, pr: Prologue) -> StepUpdate {
    return StepUpdate(
        p.alpha_v * pr.delta,
        p.alpha_u * pr.delta,
        p.alpha_w * pr.psi_w,
        p.alpha_w * pr.delta,
        pr.psi_mean,
        pr.psi_sigma,
    );
}

// agent.rs `prune`: 0 where |e| ≤ θ or |e| < Real::TRACE_FLOOR = 2⁻¹⁰⁰,
// else e, as one comparison |e| ≤ cut with cut = `prune_cut(θ)`.
fn prune(e: vec4<f32>, cut: f32) -> vec4<f32> {
    return select(e, vec4<f32>(0.0), abs(e) <= vec4<f32>(cut));
}

// The cut that makes `prune`'s one comparison agent.rs's two: θ when
// θ ≥ 2⁻¹⁰⁰ (then |e| < 2⁻¹⁰⁰ implies |e| ≤ θ), else the float just below
// 2⁻¹⁰⁰ (then |e| ≤ θ implies |e| < 2⁻¹⁰⁰, which for floats is
// |e| ≤ 2⁻¹⁰⁰ − 2⁻¹²⁴). NaN is kept either way, ±0 dropped.
fn prune_cut(theta: f32) -> f32 {
    return select(0x1.fffffep-101f /* 0x0d7fffff */, theta, theta >= 0x1p-100f /* 0x0d800000 */);
}

// One step's update of four features, `act` marking the active ones
// (agent.rs Agent::update and the fast agent's passes, per element in their
// order; every vector operation is the scalar one on each component):
// inactive: e ← prune(γλ e);  active: e ← prune(γλ e + add). A step that
// ends an episode in the starting-state setting then clears the traces
// (`traces_cleared`, which the caller applies after this update):
// kept out of this function, the update carries no select for it, which
// llvmpipe would run at every feature of every step (docs/lavapipe.md).
fn dense_update(x: Slot, act: vec4<bool>, c: Dense) -> Slot {
    var o = x;
    // Critic: e_v ← prune(γλ e_v [+ 1]); v += (α_v δ) e_v.
    if (c.critic) {
        var e = vec4<f32>(c.gl) * x.ev;
        e = prune(select(e, e + vec4<f32>(1.0), act), c.cut);
        o.v = x.v + (vec4<f32>(c.u.critic_step) * e);
        o.ev = e;
    }
    // Actor trace: e_u ← prune(γλ e_u [+ ψ]).
    var m = vec4<f32>(c.gl) * x.em;
    var s = vec4<f32>(c.gl) * x.es;
    m = prune(select(m, m + vec4<f32>(c.u.psi_mean), act), c.cut);
    s = prune(select(s, s + vec4<f32>(c.u.psi_sigma), act), c.cut);
    if (c.natural) {
        // INAC: w[x] −= (α_w ψᵀw) ψ; w += (α_w δ) e_u; u += α_u w.
        var wm = select(x.wm, x.wm - vec4<f32>(c.u.fisher_step * c.u.psi_mean), act);
        var ws = select(x.ws, x.ws - vec4<f32>(c.u.fisher_step * c.u.psi_sigma), act);
        wm = wm + (vec4<f32>(c.u.td_step) * m);
        ws = ws + (vec4<f32>(c.u.td_step) * s);
        o.wm = wm;
        o.ws = ws;
        o.um = x.um + (vec4<f32>(c.alpha_u) * wm);
        o.us = x.us + (vec4<f32>(c.alpha_u) * ws);
    } else {
        // AC: u += (α_u δ) e_u.
        o.um = x.um + (vec4<f32>(c.u.actor_step) * m);
        o.us = x.us + (vec4<f32>(c.u.actor_step) * s);
    }
    o.em = m;
    o.es = s;
    return o;
}

// Starting-state setting: the traces restart with the episode (agent.rs
// `begin_episode`), after the update of the step that ended it; the
// weights are kept.
fn traces_cleared(x: Slot) -> Slot {
    let zero = vec4<f32>(0.0);
    var o = x;
    o.ev = zero;
    o.em = zero;
    o.es = zero;
    return o;
}

// The dense update's constants that stay fixed for a dispatch.
fn dense_of(p: InstParams) -> Dense {
    var c: Dense;
    c.critic = (p.flags & FLAG_CRITIC) != 0u;
    c.natural = (p.flags & FLAG_NATURAL) != 0u;
    c.gl = p.gamma * p.lambda;
    c.cut = prune_cut(p.threshold);
    c.alpha_u = p.alpha_u;
    return c;
}

// The Gaussian policy at s (policy.rs `Gaussian::at`) from the dot products
// u_μᵀx and u_σᵀx: μ = u_μᵀx + μ0, σ = max(exp(clamp(u_σᵀx, ±80))·σ0 + ε, σ_min).
struct Policy {
    mu: f32,
    sigma: f32,
}

fn policy_at(p: InstParams, d_um: f32, d_us: f32) -> Policy {
    let mu = d_um + p.mean_offset;
    let guard = 0x1.4p6f /* 0x42a00000 */; // EXP_GUARD = 80
    let sg = clamp_to(d_us, -guard, guard);
    let sigma = max_of((det_exp(sg) * p.sigma_scale) + p.sigma_epsilon, p.sigma_min);
    return Policy(mu, sigma);
}

// agent.rs prologue: δ, the compatible features ψ, ψᵀw and the divergence
// rule's cause (0: none; 1 δ, 2 value, 3 mean, 4 log σ, 5 ψ, 6 ψᵀw).
struct Prologue {
    delta: f32,
    psi_mean: f32,
    psi_sigma: f32,
    psi_w: f32,
    cause: u32,
}

fn within(x: f32, bound: f32) -> bool {
    return abs(x) <= bound;
}

fn prologue(
    p: InstParams,
    reward: f32,
    r_bar: f32,
    v_next: f32,
    d_v: f32,
    d_us: f32,
    d_wm: f32,
    d_ws: f32,
    pi: Policy,
    a: f32,
) -> Prologue {
    let delta = ((reward - r_bar) + (p.gamma * v_next)) - d_v;
    let dd = a - pi.mu;
    let sigma2 = pi.sigma * pi.sigma;
    var psi_mean = dd;
    var psi_sigma = (dd * dd) - sigma2;
    if (p.scaling == SCALING_NONE) {
        psi_mean = dd / sigma2;
    }
    if (p.scaling != SCALING_BOTH) {
        psi_sigma = ((dd * dd) / sigma2) - 1.0;
    }
    let psi_w = (psi_mean * d_wm) + (psi_sigma * d_ws);
    var cause = 0u;
    if (!within(delta, p.max_abs)) {
        cause = 1u;
    } else if (!within(d_v, p.max_abs) || !within(v_next, p.max_abs)) {
        cause = 2u;
    } else if (!within(pi.mu, p.max_abs)) {
        cause = 3u;
    } else if (!is_finite(d_us)) {
        cause = 4u;
    } else if (!is_finite(psi_mean) || !is_finite(psi_sigma)) {
        cause = 5u;
    } else if (!is_finite(psi_w)) {
        cause = 6u;
    }
    return Prologue(delta, psi_mean, psi_sigma, psi_w, cause);
}
