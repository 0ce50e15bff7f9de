// kernel.wgsl: many learning runs per dispatch, one workgroup per instance.
//
// The WGSL twin of gpu-sweep/src/experiment.rs `run_learner` with
// reference/src/agent.rs `Agent::update` (online), bit for bit in f32.
//
// Layout (see layout.rs, whose Rust structs mirror these byte for byte):
// - workgroup size WG = 16 (two 8-lane SIMD groups on llvmpipe);
//   invocation `lid` owns sixteen slots of four consecutive features each:
//   vec4 entries q = s·WG + lid for s = 0..15, features 4q..4q+3 (1024 ≥ 1001
//   features; the padding features are never active and stay 0);
// - the owner keeps its slots' five weights and three traces in registers
//   (the variables s0..s15, written out, never an indexed array: llvmpipe
//   lowers dynamically indexed private arrays to compare-and-select chains)
//   for the whole dispatch, loaded from and stored to `vecs` at its start and
//   end, and publishes every weight it changes to workgroup memory, where
//   invocation 0 reads the 11 active entries;
// - invocation 0 runs the scalar part of a step (policy, Gaussian draw,
//   environment, tiles of s′, δ, divergence rule, r̄, curve records) and
//   marks the active features of s in `tag` with a per-step stamp; after a
//   barrier every invocation applies the dense update to its slots; a second
//   barrier ends the step;
// - every constant a step needs (the task's partitions and start state, the
//   record capacity, the budget) is read from its buffer into a private
//   variable once per dispatch: llvmpipe's storage and uniform loads inside
//   the step loop cost about a quarter of the kernel's instructions
//   (measured with callgrind: 1.22 G → 0.84 G instructions for 8 instances ×
//   600 steps). Computing the scalar part in every invocation, in uniform
//   control flow, instead of invocation 0 alone was measured too: 40% more
//   instructions, so llvmpipe pays for the scalar part in every SIMD group
//   either way; hence few groups: 16 invocations (2 groups) of 16 slots
//   take 0.44 G instructions where 64 invocations (8 groups) of 4 slots
//   take 0.84 G, at the price of a longer shader compile (about 8 s).
//
// Loop budget: llvmpipe stops a loop after 65,535 iterations per invocation
// summed over every loop of the shader. The only loop is the step loop: the
// dot products over the 11 active features, the 10 tilings, the slots, the
// Threefry rounds and the reduction of sin/cos are written out. kernel.rs
// (`steps_per_dispatch`) keeps a margin of 64: 65,471 steps per dispatch.

const WG: u32 = 16u;
// vec4 entries per vector: NQ = WG · SLOTS, SLOTS = 16 per invocation.
const NQ: u32 = 256u;
// The eight vectors of an instance (NVEC, VEC_*): agent.wgsl.

// Per task: the tile coder's partitions and the start state.
struct TaskConsts {
    // parts[2·k + d]: tiling k, input d.
    parts: array<Partition, 20>,
    start0: f32,
    start1: f32,
    // The active features of the start state (the reset tiles).
    start_x: array<u32, 11>,
    _pad: u32,
}

// Per instance, carried across dispatches: the loop's scalar state.
struct InstState {
    t: u32,
    episodes: u32,
    episode_steps: u32,
    episode_reward: f32,
    bin_count: u32,
    bin_reward: f32,
    env_counter: u32,
    status: u32,
    diverged_step: u32,
    diverged_cause: u32,
    r_bar: f32,
    env0: f32,
    env1: f32,
    x: array<u32, 11>,
    _pad: array<u32, 8>,
}

// Binding 0: this dispatch's step budget and record capacity.
@group(0) @binding(0) var<uniform> dparams: DispatchParams;
// Binding 1: [mountain car, pendulum] constants.
@group(0) @binding(1) var<storage, read> tasks: array<TaskConsts, 2>;
// Binding 2: one InstParams per instance.
@group(0) @binding(2) var<storage, read> params: array<InstParams>;
// Binding 3: one InstState per instance.
@group(0) @binding(3) var<storage, read_write> states: array<InstState>;
// Binding 4: vecs[(instance·NVEC + vector)·NQ + j / 4][j % 4], the VEC_* vectors.
@group(0) @binding(4) var<storage, read_write> vecs: array<vec4<f32>>;
// Binding 5: records[instance·record_cap + i] = (kind, value bits, steps, terminal).
@group(0) @binding(5) var<storage, read_write> records: array<vec4<u32>>;
// Binding 6: records held per instance (the host clears them after reading).
@group(0) @binding(6) var<storage, read_write> record_counts: array<u32>;

// The instance's weights as the scalar part reads them, four features per
// vec4: feature j is component j % 4 of entry j / 4. Their owners keep the
// master copy in registers and publish every change here.
var<workgroup> w_v: array<vec4<f32>, NQ>;
var<workgroup> w_um: array<vec4<f32>, NQ>;
var<workgroup> w_us: array<vec4<f32>, NQ>;
var<workgroup> w_wm: array<vec4<f32>, NQ>;
var<workgroup> w_ws: array<vec4<f32>, NQ>;
// tag[j / 4][j % 4] == stamp: feature j is active in s this step.
var<workgroup> tag: array<vec4<u32>, NQ>;

// What invocation 0 hands the dense update of one step.
struct StepScalars {
    go: u32,
    live: u32,
    clear: u32,
    stamp: u32,
    critic_step: f32,
    actor_step: f32,
    fisher_step: f32,
    td_step: f32,
    psi_mean: f32,
    psi_sigma: f32,
}
var<workgroup> sh: StepScalars;

// Invocation 0's copy of the instance's scalar state.
var<private> st: InstState;
// The active features of s (this step's) and of the state after it.
var<private> x_cur: array<u32, 11>;
var<private> x_new: array<u32, 11>;
// The task's partitions, copied from `tasks` once per dispatch.
var<private> parts: array<Partition, 20>;
// The task's start state and its features, and the record capacity: storage
// and uniform loads inside the step loop cost llvmpipe dearly, so every
// constant the step needs is read into a private variable once.
var<private> start0: f32;
var<private> start1: f32;
var<private> start_x: array<u32, 11>;
var<private> record_cap: u32;
var<private> rec_count: u32;

// Σ_k w[x[k]] from 0, in tiling order, the constant feature last
// (agent.rs `dot_active`), written out: one function per published vector
// (WGSL passes no workgroup pointers to functions).

fn dot_v(x: array<u32, 11>) -> f32 {
    var d = 0.0;
    d = d + w_v[x[0] >> 2u][x[0] & 3u];
    d = d + w_v[x[1] >> 2u][x[1] & 3u];
    d = d + w_v[x[2] >> 2u][x[2] & 3u];
    d = d + w_v[x[3] >> 2u][x[3] & 3u];
    d = d + w_v[x[4] >> 2u][x[4] & 3u];
    d = d + w_v[x[5] >> 2u][x[5] & 3u];
    d = d + w_v[x[6] >> 2u][x[6] & 3u];
    d = d + w_v[x[7] >> 2u][x[7] & 3u];
    d = d + w_v[x[8] >> 2u][x[8] & 3u];
    d = d + w_v[x[9] >> 2u][x[9] & 3u];
    d = d + w_v[x[10] >> 2u][x[10] & 3u];
    return d;
}

fn dot_um(x: array<u32, 11>) -> f32 {
    var d = 0.0;
    d = d + w_um[x[0] >> 2u][x[0] & 3u];
    d = d + w_um[x[1] >> 2u][x[1] & 3u];
    d = d + w_um[x[2] >> 2u][x[2] & 3u];
    d = d + w_um[x[3] >> 2u][x[3] & 3u];
    d = d + w_um[x[4] >> 2u][x[4] & 3u];
    d = d + w_um[x[5] >> 2u][x[5] & 3u];
    d = d + w_um[x[6] >> 2u][x[6] & 3u];
    d = d + w_um[x[7] >> 2u][x[7] & 3u];
    d = d + w_um[x[8] >> 2u][x[8] & 3u];
    d = d + w_um[x[9] >> 2u][x[9] & 3u];
    d = d + w_um[x[10] >> 2u][x[10] & 3u];
    return d;
}

fn dot_us(x: array<u32, 11>) -> f32 {
    var d = 0.0;
    d = d + w_us[x[0] >> 2u][x[0] & 3u];
    d = d + w_us[x[1] >> 2u][x[1] & 3u];
    d = d + w_us[x[2] >> 2u][x[2] & 3u];
    d = d + w_us[x[3] >> 2u][x[3] & 3u];
    d = d + w_us[x[4] >> 2u][x[4] & 3u];
    d = d + w_us[x[5] >> 2u][x[5] & 3u];
    d = d + w_us[x[6] >> 2u][x[6] & 3u];
    d = d + w_us[x[7] >> 2u][x[7] & 3u];
    d = d + w_us[x[8] >> 2u][x[8] & 3u];
    d = d + w_us[x[9] >> 2u][x[9] & 3u];
    d = d + w_us[x[10] >> 2u][x[10] & 3u];
    return d;
}

fn dot_wm(x: array<u32, 11>) -> f32 {
    var d = 0.0;
    d = d + w_wm[x[0] >> 2u][x[0] & 3u];
    d = d + w_wm[x[1] >> 2u][x[1] & 3u];
    d = d + w_wm[x[2] >> 2u][x[2] & 3u];
    d = d + w_wm[x[3] >> 2u][x[3] & 3u];
    d = d + w_wm[x[4] >> 2u][x[4] & 3u];
    d = d + w_wm[x[5] >> 2u][x[5] & 3u];
    d = d + w_wm[x[6] >> 2u][x[6] & 3u];
    d = d + w_wm[x[7] >> 2u][x[7] & 3u];
    d = d + w_wm[x[8] >> 2u][x[8] & 3u];
    d = d + w_wm[x[9] >> 2u][x[9] & 3u];
    d = d + w_wm[x[10] >> 2u][x[10] & 3u];
    return d;
}

fn dot_ws(x: array<u32, 11>) -> f32 {
    var d = 0.0;
    d = d + w_ws[x[0] >> 2u][x[0] & 3u];
    d = d + w_ws[x[1] >> 2u][x[1] & 3u];
    d = d + w_ws[x[2] >> 2u][x[2] & 3u];
    d = d + w_ws[x[3] >> 2u][x[3] & 3u];
    d = d + w_ws[x[4] >> 2u][x[4] & 3u];
    d = d + w_ws[x[5] >> 2u][x[5] & 3u];
    d = d + w_ws[x[6] >> 2u][x[6] & 3u];
    d = d + w_ws[x[7] >> 2u][x[7] & 3u];
    d = d + w_ws[x[8] >> 2u][x[8] & 3u];
    d = d + w_ws[x[9] >> 2u][x[9] & 3u];
    d = d + w_ws[x[10] >> 2u][x[10] & 3u];
    return d;
}

// The tiles of observation (o0, o1) on `task`, the constant feature last.
fn tiles_of(task: u32, o0: f32, o1: f32) -> array<u32, 11> {
    return array<u32, 11>(
        tile_of(task, 0u, o0, o1), tile_of(task, 1u, o0, o1), tile_of(task, 2u, o0, o1),
        tile_of(task, 3u, o0, o1), tile_of(task, 4u, o0, o1), tile_of(task, 5u, o0, o1),
        tile_of(task, 6u, o0, o1), tile_of(task, 7u, o0, o1), tile_of(task, 8u, o0, o1),
        tile_of(task, 9u, o0, o1), BIAS_FEATURE,
    );
}

fn tile_of(task: u32, k: u32, o0: f32, o1: f32) -> u32 {
    return tile_index(parts[2u * k], parts[2u * k + 1u], k, o0, o1);
}

fn wget(a: u32, q: u32) -> vec4<f32> {
    return vecs[a + q];
}

// Slot q of the instance whose vectors start at vec4 index `a` (vecs).
fn load_slot(a: u32, q: u32) -> Slot {
    return Slot(
        wget(a + VEC_V * NQ, q), wget(a + VEC_U_MU * NQ, q), wget(a + VEC_U_SIGMA * NQ, q),
        wget(a + VEC_W_MU * NQ, q), wget(a + VEC_W_SIGMA * NQ, q),
        wget(a + VEC_E_V * NQ, q), wget(a + VEC_E_MU * NQ, q), wget(a + VEC_E_SIGMA * NQ, q),
    );
}

fn store_slot(a: u32, q: u32, x: Slot) {
    vecs[a + VEC_V * NQ + q] = x.v;
    vecs[a + VEC_U_MU * NQ + q] = x.um;
    vecs[a + VEC_U_SIGMA * NQ + q] = x.us;
    vecs[a + VEC_W_MU * NQ + q] = x.wm;
    vecs[a + VEC_W_SIGMA * NQ + q] = x.ws;
    vecs[a + VEC_E_V * NQ + q] = x.ev;
    vecs[a + VEC_E_MU * NQ + q] = x.em;
    vecs[a + VEC_E_SIGMA * NQ + q] = x.es;
}

fn publish(q: u32, x: Slot) {
    w_v[q] = x.v;
    w_um[q] = x.um;
    w_us[q] = x.us;
    w_wm[q] = x.wm;
    w_ws[q] = x.ws;
    tag[q] = vec4<u32>(0u);
}

// One step's update of the owner's slot q (agent.wgsl `dense_update`), the
// features active in s marked by this step's stamp; every weight it changes
// is published for invocation 0.
fn dense_step(q: u32, x: Slot, c: Dense, stamp: u32) -> Slot {
    let o = dense_update(x, tag[q] == vec4<u32>(stamp), c);
    if (c.critic) {
        w_v[q] = o.v;
    }
    if (c.natural) {
        w_wm[q] = o.wm;
        w_ws[q] = o.ws;
    }
    w_um[q] = o.um;
    w_us[q] = o.us;
    return o;
}

fn record(b: u32, kind: u32, value: f32, steps: u32, terminal: bool) {
    records[b * record_cap + rec_count] =
        vec4<u32>(kind, bitcast<u32>(value), steps, select(0u, 1u, terminal));
    rec_count = rec_count + 1u;
}

// The scalar part of one step of `run_learner`, by invocation 0.
fn scalar_step(b: u32, p: InstParams) {
    sh.go = 0u;
    if (st.status != STATUS_RUNNING) {
        sh.live = 0u;
        return;
    }
    var done = st.t >= p.length;
    if ((p.flags & FLAG_LENGTH_EPISODES) != 0u) {
        done = st.episodes >= p.length;
    }
    if (done) {
        st.status = STATUS_FINISHED;
        sh.live = 0u;
        return;
    }
    // A step writes at most two records; pause until the host drains them.
    if (rec_count + 2u > record_cap) {
        sh.live = 0u;
        return;
    }
    let stamp = st.t + 1u;
    sh.stamp = stamp;

    // Dot products over the active features of s, in tiling order from 0.
    let d_um = dot_um(x_cur);
    let d_us = dot_us(x_cur);
    let d_v = dot_v(x_cur);
    let d_wm = dot_wm(x_cur);
    let d_ws = dot_ws(x_cur);
    tag[x_cur[0] >> 2u][x_cur[0] & 3u] = stamp;
    tag[x_cur[1] >> 2u][x_cur[1] & 3u] = stamp;
    tag[x_cur[2] >> 2u][x_cur[2] & 3u] = stamp;
    tag[x_cur[3] >> 2u][x_cur[3] & 3u] = stamp;
    tag[x_cur[4] >> 2u][x_cur[4] & 3u] = stamp;
    tag[x_cur[5] >> 2u][x_cur[5] & 3u] = stamp;
    tag[x_cur[6] >> 2u][x_cur[6] & 3u] = stamp;
    tag[x_cur[7] >> 2u][x_cur[7] & 3u] = stamp;
    tag[x_cur[8] >> 2u][x_cur[8] & 3u] = stamp;
    tag[x_cur[9] >> 2u][x_cur[9] & 3u] = stamp;
    tag[x_cur[10] >> 2u][x_cur[10] & 3u] = stamp;

    // Policy (agent.wgsl policy_at) and action (rng::gaussian, sample).
    let pi = policy_at(p, d_um, d_us);
    let z = gaussian(p.seed, p.run, st.t, 0u);
    let a = (z * pi.sigma) + pi.mu;

    // Environment, then the tiles of s′ and v(s′) unless s′ is terminal.
    let e = env_step(p.task, st.env0, st.env1, a, st.env_counter);
    var v_next = 0.0;
    if (!e.terminal) {
        x_new = tiles_of(p.task, e.s0, e.s1);
        v_next = dot_v(x_new);
    }

    // agent.rs prologue: δ, ψ, ψᵀw, the divergence rule.
    let pr = prologue(p, e.reward, st.r_bar, v_next, d_v, d_us, d_wm, d_ws, pi, a);
    if (pr.cause != 0u) {
        st.status = STATUS_DIVERGED;
        st.diverged_step = st.t;
        st.diverged_cause = pr.cause;
        sh.live = 0u;
        return;
    }

    // The update's scalars (agent.rs Agent::update).
    st.r_bar = st.r_bar + (p.alpha_r * pr.delta);
    sh.critic_step = p.alpha_v * pr.delta;
    sh.actor_step = p.alpha_u * pr.delta;
    sh.fisher_step = p.alpha_w * pr.psi_w;
    sh.td_step = p.alpha_w * pr.delta;
    sh.psi_mean = pr.psi_mean;
    sh.psi_sigma = pr.psi_sigma;

    // The loop's bookkeeping (experiment.rs run_learner).
    st.t = st.t + 1u;
    st.episode_reward = st.episode_reward + e.reward;
    st.episode_steps = st.episode_steps + 1u;
    st.bin_reward = st.bin_reward + e.reward;
    st.bin_count = st.bin_count + 1u;
    if (st.bin_count == p.bin_steps) {
        record(b, REC_BIN, st.bin_reward / p.bin_f, 0u, false);
        st.bin_reward = 0.0;
        st.bin_count = 0u;
    }
    st.env0 = e.s0;
    st.env1 = e.s1;
    st.env_counter = e.counter;
    var clear = 0u;
    if (e.terminal || e.truncated) {
        record(b, REC_EPISODE, st.episode_reward, st.episode_steps, e.terminal);
        st.episode_reward = 0.0;
        st.episode_steps = 0u;
        st.episodes = st.episodes + 1u;
        st.env0 = start0;
        st.env1 = start1;
        if (p.task == TASK_MOUNTAIN_CAR) {
            st.env_counter = 0u;
        }
        if ((p.flags & FLAG_STARTING_STATE) != 0u) {
            clear = 1u;
        }
        x_new = start_x;
    }
    x_cur = x_new;
    sh.clear = clear;
    sh.go = 1u;
}

@compute @workgroup_size(16, 1, 1)
fn main(
    @builtin(local_invocation_index) lid: u32,
    @builtin(workgroup_id) wid: vec3<u32>,
) {
    let b = wid.x;
    if (lid == 0u) {
        st = states[b];
        rec_count = record_counts[b];
        sh.live = select(0u, 1u, st.status == STATUS_RUNNING && rec_count + 2u <= dparams.record_cap);
    }
    if (workgroupUniformLoad(&sh.live) == 0u) {
        return;
    }
    let p = params[b];

    // Load: this invocation's four slots to registers, published to the
    // workgroup; tags cleared.
    let a = b * NVEC * NQ;
    var s0 = load_slot(a, lid);
    var s1 = load_slot(a, WG + lid);
    var s2 = load_slot(a, 2u * WG + lid);
    var s3 = load_slot(a, 3u * WG + lid);
    var s4 = load_slot(a, 4u * WG + lid);
    var s5 = load_slot(a, 5u * WG + lid);
    var s6 = load_slot(a, 6u * WG + lid);
    var s7 = load_slot(a, 7u * WG + lid);
    var s8 = load_slot(a, 8u * WG + lid);
    var s9 = load_slot(a, 9u * WG + lid);
    var s10 = load_slot(a, 10u * WG + lid);
    var s11 = load_slot(a, 11u * WG + lid);
    var s12 = load_slot(a, 12u * WG + lid);
    var s13 = load_slot(a, 13u * WG + lid);
    var s14 = load_slot(a, 14u * WG + lid);
    var s15 = load_slot(a, 15u * WG + lid);
    publish(lid, s0);
    publish(WG + lid, s1);
    publish(2u * WG + lid, s2);
    publish(3u * WG + lid, s3);
    publish(4u * WG + lid, s4);
    publish(5u * WG + lid, s5);
    publish(6u * WG + lid, s6);
    publish(7u * WG + lid, s7);
    publish(8u * WG + lid, s8);
    publish(9u * WG + lid, s9);
    publish(10u * WG + lid, s10);
    publish(11u * WG + lid, s11);
    publish(12u * WG + lid, s12);
    publish(13u * WG + lid, s13);
    publish(14u * WG + lid, s14);
    publish(15u * WG + lid, s15);
    if (lid == 0u) {
        x_cur = st.x;
        parts = tasks[p.task].parts;
        start0 = tasks[p.task].start0;
        start1 = tasks[p.task].start1;
        start_x = tasks[p.task].start_x;
        record_cap = dparams.record_cap;
    }
    workgroupBarrier();

    var c = dense_of(p);
    let budget = dparams.budget;
    for (var it = 0u; it < budget; it = it + 1u) {
        if (lid == 0u) {
            scalar_step(b, p);
        }
        workgroupBarrier();
        if (sh.go == 1u) {
            let stamp = sh.stamp;
            c.clear = sh.clear == 1u;
            c.critic_step = sh.critic_step;
            c.actor_step = sh.actor_step;
            c.fisher_step = sh.fisher_step;
            c.td_step = sh.td_step;
            c.psi_mean = sh.psi_mean;
            c.psi_sigma = sh.psi_sigma;
            s0 = dense_step(lid, s0, c, stamp);
            s1 = dense_step(WG + lid, s1, c, stamp);
            s2 = dense_step(2u * WG + lid, s2, c, stamp);
            s3 = dense_step(3u * WG + lid, s3, c, stamp);
            s4 = dense_step(4u * WG + lid, s4, c, stamp);
            s5 = dense_step(5u * WG + lid, s5, c, stamp);
            s6 = dense_step(6u * WG + lid, s6, c, stamp);
            s7 = dense_step(7u * WG + lid, s7, c, stamp);
            s8 = dense_step(8u * WG + lid, s8, c, stamp);
            s9 = dense_step(9u * WG + lid, s9, c, stamp);
            s10 = dense_step(10u * WG + lid, s10, c, stamp);
            s11 = dense_step(11u * WG + lid, s11, c, stamp);
            s12 = dense_step(12u * WG + lid, s12, c, stamp);
            s13 = dense_step(13u * WG + lid, s13, c, stamp);
            s14 = dense_step(14u * WG + lid, s14, c, stamp);
            s15 = dense_step(15u * WG + lid, s15, c, stamp);
        }
        workgroupBarrier();
        if ((it & 15u) == 15u) {
            // workgroupUniformLoad synchronises before its load only: the
            // barrier after it keeps invocation 0's next step from changing
            // `live` before every invocation has read it.
            let live = workgroupUniformLoad(&sh.live);
            workgroupBarrier();
            if (live == 0u) {
                break;
            }
        }
    }

    // Store.
    store_slot(a, lid, s0);
    store_slot(a, WG + lid, s1);
    store_slot(a, 2u * WG + lid, s2);
    store_slot(a, 3u * WG + lid, s3);
    store_slot(a, 4u * WG + lid, s4);
    store_slot(a, 5u * WG + lid, s5);
    store_slot(a, 6u * WG + lid, s6);
    store_slot(a, 7u * WG + lid, s7);
    store_slot(a, 8u * WG + lid, s8);
    store_slot(a, 9u * WG + lid, s9);
    store_slot(a, 10u * WG + lid, s10);
    store_slot(a, 11u * WG + lid, s11);
    store_slot(a, 12u * WG + lid, s12);
    store_slot(a, 13u * WG + lid, s13);
    store_slot(a, 14u * WG + lid, s14);
    store_slot(a, 15u * WG + lid, s15);
    if (lid == 0u) {
        st.x = x_cur;
        states[b] = st;
        record_counts[b] = rec_count;
    }
}
