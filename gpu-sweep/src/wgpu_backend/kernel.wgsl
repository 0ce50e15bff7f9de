// kernel.wgsl: many learning runs per dispatch, one workgroup per instance.
//
// The WGSL twin of gpu-sweep/src/experiment.rs `run_learner` with
// reference/src/agent.rs `Agent::update` (online), bit for bit in f32.
//
// CRITIC and NATURAL (bool) are constants that kernel.rs puts before this
// file, one pipeline per algorithm family (LearnerVariant). This file is a
// template: learner_layout.rs replaces each `//@ NAME` line with the code of
// the layout it builds (the workgroup width WG and its SLOTS = 256 / WG
// slots per invocation, written out), and `/*@ WG */8` in the entry point's
// attribute. The comments below describe the layout for WG = 8 (lavapipe's;
// on a hardware adapter WG is its subgroup size: docs/gpu.md, layout D).
//
// Layout (see layout.rs, whose Rust structs mirror these byte for byte):
// - workgroup size WG = 8, one SIMD group on llvmpipe (its subgroup size);
//   invocation `lane` owns 32 slots of four consecutive features each: vec4
//   entries q = s·WG + lane for s = 0..31, features 4q..4q+3, so slot s
//   holds features 32s..32s+31 across the group (1024 ≥ 1001 features; the
//   padding features are never active and stay 0);
// - each invocation keeps its slots' five weights and three traces in
//   registers (the private variables s0..s31, written out, never an indexed
//   array: llvmpipe lowers dynamically indexed arrays to compare-and-select
//   chains) for the whole dispatch, loaded from and stored to `vecs` at its
//   start and end;
// - every invocation runs the scalar part of a step (policy, Gaussian draw,
//   environment, tiles of s′, δ, divergence rule, r̄) on the same values, so
//   every one knows the active features and the update's scalars without
//   workgroup memory or barriers; only invocation 0 writes records and the
//   state back;
// - the scalar part's dot products read the weights of the 11 active
//   features from their owners with subgroupShuffle: tiling k's 100
//   features (100k..100k+99) lie in the four slots from ⌊100k/32⌋, so each
//   invocation picks its candidate from four registers and the owner's
//   (lane (f/4) mod 8) is read; the constant feature 1000 is in slot 31;
// - each slot's active features are found by comparing its feature numbers
//   with those of the (at most two) tilings it overlaps.
//
// Why this shape, measured with sweep_throughput on llvmpipe (Mesa 22.3,
// docs/lavapipe.md): llvmpipe runs every workgroup- and storage-memory
// access as a loop over the SIMD lanes and executes both sides of every
// branch under a mask, so the previous layout (16 invocations in two SIMD
// groups, invocation 0 alone running the scalar part and reading published
// weights from workgroup memory) paid for the scalar part twice and for
// five workgroup stores per slot per step.
//
// Loop budget: llvmpipe stops a loop after 65,535 iterations per invocation
// summed over every loop of the shader. The only loops are the step loop
// and the one around it that clears the traces between episodes of the
// starting-state setting: the dot products over the 11 active features,
// the 10 tilings, the slots, the Threefry rounds and the reduction of
// sin/cos are written out. kernel.rs (`steps_per_dispatch`) keeps a margin
// of 64: 65,471 steps per dispatch, where a step that ends such an episode
// counts two (its trip and the enclosing loop's after it), so that the two
// loops' trips stay within the budget and the last checks.

//@ CONSTS
// vec4 entries per vector: NQ = WG · SLOTS.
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
    lp: LoopState,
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
// Binding 5: records[i·n + instance] = (kind, value bits, steps, terminal), n
// instances (the length of record_counts): record-major, so that the host
// reads back only the rows some instance filled (batch.rs).
@group(0) @binding(5) var<storage, read_write> records: array<vec4<u32>>;
// Binding 6: records held per instance (the host clears them after reading).
@group(0) @binding(6) var<storage, read_write> record_counts: array<u32>;
// This invocation's lane, 0..WG − 1: its subgroup invocation id when the
// gather shuffles (the workgroup is one subgroup, or part of one: the layout
// requires subgroups of ≥ WG), else its local invocation index.
var<private> lane: u32;
// The invocation's slots: slot s holds entry q = s·WG + lane of each vector.
//@ SLOT_VARS

// The scalars of one step's update (agent.rs Agent::update).
struct StepScalars {
    go: bool,
    clear: bool,
    u: StepUpdate,
}

// The instance's scalar state (the same in every invocation).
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
// The batch's instance count: the stride of a record row.
var<private> n_inst: u32;

// The five weights of one feature.
struct Five {
    v: f32,
    um: f32,
    us: f32,
    wm: f32,
    ws: f32,
}

// This invocation's candidate for feature f of a tiling whose features lie
// in the slots from `base` (pick5: all five weights; pickv: one vector):
// the entry of f's slot and component among its own. Only the owner's
// candidate is f's weight.
//@ PICKS

// Feature f's owner: the lane of entry f / 4.
fn owner(f: u32) -> u32 {
    return (f >> 2u) & (WG - 1u);
}

fn owned(f: u32, c: Five) -> Five {
    let o = owner(f);
    return Five(
        subgroupShuffle(c.v, o), subgroupShuffle(c.um, o), subgroupShuffle(c.us, o),
        subgroupShuffle(c.wm, o), subgroupShuffle(c.ws, o),
    );
}

fn owned_v(f: u32, c: f32) -> f32 {
    return subgroupShuffle(c, owner(f));
}

// The five weights of the active features x, and v at them, in tiling
// order, each read from its owner.
//@ GATHER

// Σ_k w[x[k]] from 0, in tiling order, the constant feature last
// (agent.rs `dot_active`).
fn dot11(w: array<f32, 11>) -> f32 {
    var d = 0.0;
    d = d + w[0];
    d = d + w[1];
    d = d + w[2];
    d = d + w[3];
    d = d + w[4];
    d = d + w[5];
    d = d + w[6];
    d = d + w[7];
    d = d + w[8];
    d = d + w[9];
    d = d + w[10];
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

// Slot s of this invocation, of the instance whose vectors start at vec4
// index `a` (vecs).
fn load_slot(a: u32, s: u32) -> Slot {
    let q = s * WG + lane;
    return Slot(
        wget(a + VEC_V * NQ, q), wget(a + VEC_U_MU * NQ, q), wget(a + VEC_U_SIGMA * NQ, q),
        wget(a + VEC_W_MU * NQ, q), wget(a + VEC_W_SIGMA * NQ, q),
        wget(a + VEC_E_V * NQ, q), wget(a + VEC_E_MU * NQ, q), wget(a + VEC_E_SIGMA * NQ, q),
    );
}

fn store_slot(a: u32, s: u32, x: Slot) {
    let q = s * WG + lane;
    vecs[a + VEC_V * NQ + q] = x.v;
    vecs[a + VEC_U_MU * NQ + q] = x.um;
    vecs[a + VEC_U_SIGMA * NQ + q] = x.us;
    vecs[a + VEC_W_MU * NQ + q] = x.wm;
    vecs[a + VEC_W_SIGMA * NQ + q] = x.ws;
    vecs[a + VEC_E_V * NQ + q] = x.ev;
    vecs[a + VEC_E_MU * NQ + q] = x.em;
    vecs[a + VEC_E_SIGMA * NQ + q] = x.es;
}

// Which entries of slot s are active: those equal to the active feature of
// a tiling the slot overlaps (one to four of them: act1..act4).
//@ ACTS

// The features of this invocation's slot s.
fn slot_features(s: u32) -> vec4<u32> {
    return vec4<u32>(4u * (s * WG + lane)) + vec4<u32>(0u, 1u, 2u, 3u);
}

fn record(b: u32, kind: u32, value: f32, steps: u32, terminal: bool) {
    if (lane == 0u) {
        records[rec_count * n_inst + b] =
            vec4<u32>(kind, bitcast<u32>(value), steps, select(0u, 1u, terminal));
    }
    rec_count = rec_count + 1u;
}

// The scalar part of one step of `run_learner`, in every invocation alike.
fn scalar_step(b: u32, p: InstParams) -> StepScalars {
    var sh: StepScalars;
    sh.go = false;
    if (st.lp.status != STATUS_RUNNING) {
        return sh;
    }
    var done = st.lp.t >= p.length;
    if ((p.flags & FLAG_LENGTH_EPISODES) != 0u) {
        done = st.lp.episodes >= p.length;
    }
    if (done) {
        st.lp.status = STATUS_FINISHED;
        return sh;
    }
    // A step writes at most two records; pause until the host drains them.
    if (rec_count + 2u > record_cap) {
        return sh;
    }

    // Dot products over the active features of s, in tiling order from 0.
    let w = weights_at(x_cur);
    let d_um = dot11(array<f32, 11>(
        w[0].um, w[1].um, w[2].um, w[3].um, w[4].um, w[5].um, w[6].um, w[7].um, w[8].um, w[9].um, w[10].um));
    let d_us = dot11(array<f32, 11>(
        w[0].us, w[1].us, w[2].us, w[3].us, w[4].us, w[5].us, w[6].us, w[7].us, w[8].us, w[9].us, w[10].us));
    let d_v = dot11(array<f32, 11>(
        w[0].v, w[1].v, w[2].v, w[3].v, w[4].v, w[5].v, w[6].v, w[7].v, w[8].v, w[9].v, w[10].v));
    // INAC's w: without a natural gradient it stays 0, and its dots are the
    // +0 that summing its zeros gives.
    var d_wm = 0.0;
    var d_ws = 0.0;
    if (NATURAL) {
        d_wm = dot11(array<f32, 11>(
            w[0].wm, w[1].wm, w[2].wm, w[3].wm, w[4].wm, w[5].wm, w[6].wm, w[7].wm, w[8].wm, w[9].wm, w[10].wm));
        d_ws = dot11(array<f32, 11>(
            w[0].ws, w[1].ws, w[2].ws, w[3].ws, w[4].ws, w[5].ws, w[6].ws, w[7].ws, w[8].ws, w[9].ws, w[10].ws));
    }

    // Policy (agent.wgsl policy_at) and action (rng::gaussian, sample).
    let pi = policy_at(p, d_um, d_us);
    let z = gaussian(p.seed, p.run, st.lp.t, 0u);
    let a = (z * pi.sigma) + pi.mu;

    // Environment, then the tiles of s′ and v(s′) unless s′ is terminal.
    let e = env_step(p.task, st.env0, st.env1, a, st.lp.env_counter);
    var v_next = 0.0;
    if (!e.terminal) {
        x_new = tiles_of(p.task, e.s0, e.s1);
        v_next = dot11(v_at(x_new));
    }

    // agent.rs prologue: δ, ψ, ψᵀw, the divergence rule.
    let pr = prologue(p, e.reward, st.lp.r_bar, v_next, d_v, d_us, d_wm, d_ws, pi, a);
    if (pr.cause != 0u) {
        st.lp.status = STATUS_DIVERGED;
        st.lp.diverged_step = st.lp.t;
        st.lp.diverged_cause = pr.cause;
        return sh;
    }

    // The update's scalars (agent.rs Agent::update).
    st.lp.r_bar = st.lp.r_bar + (p.alpha_r * pr.delta);
    sh.u = step_update(p, pr);

    // The loop's bookkeeping (experiment.rs run_learner).
    st.lp.t = st.lp.t + 1u;
    st.lp.episode_reward = st.lp.episode_reward + e.reward;
    st.lp.episode_steps = st.lp.episode_steps + 1u;
    st.lp.bin_reward = st.lp.bin_reward + e.reward;
    st.lp.bin_count = st.lp.bin_count + 1u;
    if (st.lp.bin_count == p.bin_steps) {
        record(b, REC_BIN, st.lp.bin_reward / p.bin_f, 0u, false);
        st.lp.bin_reward = 0.0;
        st.lp.bin_count = 0u;
    }
    st.env0 = e.s0;
    st.env1 = e.s1;
    st.lp.env_counter = e.counter;
    sh.clear = false;
    if (e.terminal || e.truncated) {
        record(b, REC_EPISODE, st.lp.episode_reward, st.lp.episode_steps, e.terminal);
        st.lp.episode_reward = 0.0;
        st.lp.episode_steps = 0u;
        st.lp.episodes = st.lp.episodes + 1u;
        st.env0 = start0;
        st.env1 = start1;
        if (p.task == TASK_MOUNTAIN_CAR) {
            st.lp.env_counter = 0u;
        }
        sh.clear = (p.flags & FLAG_STARTING_STATE) != 0u;
        x_new = start_x;
    }
    sh.go = true;
    return sh;
}

@compute @workgroup_size(/*@ WG */8, 1, 1)
fn main(
    @builtin(subgroup_invocation_id) sid: u32,
    @builtin(local_invocation_index) lid: u32,
    @builtin(workgroup_id) wid: vec3<u32>,
) {
    let b = wid.x;
//@ LANE
    st = states[b];
    rec_count = record_counts[b];
    record_cap = dparams.record_cap;
    n_inst = arrayLength(&record_counts);
    if (st.lp.status != STATUS_RUNNING || rec_count + 2u > record_cap) {
        return;
    }
    let p = params[b];
    x_cur = st.x;
    parts = tasks[p.task].parts;
    start0 = tasks[p.task].start0;
    start1 = tasks[p.task].start1;
    start_x = tasks[p.task].start_x;

    // Load: this invocation's slots to registers.
    let a = b * NVEC * NQ;
//@ LOAD

    // The pipeline's algorithm family (kernel.rs LearnerVariant), which the
    // host matched to these instances' flags.
    var c = dense_of(p);
    c.critic = CRITIC;
    c.natural = NATURAL;
    let budget = dparams.budget;
    // The step loop. A step that ends an episode in the starting-state
    // setting leaves it after its update, the traces are cleared here, and
    // the loop goes on: the dense update in the loop then carries no select
    // for the restart, which llvmpipe would run at every feature of every
    // step (a fifth of the pendulum's step on lavapipe, docs/lavapipe.md).
    // That step counts two against the budget: its own trip and the
    // enclosing loop's (the loop budget above).
    var it = 0u;
    loop {
        var restart = false;
        for (; it < budget; it = it + 1u) {
            let sh = scalar_step(b, p);
            if (!sh.go) {
                break;
            }
            c.u = sh.u;
//@ DENSE
            x_cur = x_new;
            if (sh.clear) {
                restart = true;
                it = it + 2u;
                break;
            }
        }
        if (!restart) {
            break;
        }
//@ RESTART
    }

    // Store.
//@ STORE
    if (lane == 0u) {
        st.x = x_cur;
        states[b] = st;
        record_counts[b] = rec_count;
    }
}
