// learner.wgsl: the robot learner's (robot_kernel.wgsl) loop around
// agent.wgsl: the dispatch parameters and records (bindings 0, 5 and 6), the
// loop's own state (agent.wgsl `LoopState`), and the scalar part's opening checks and
// closing bookkeeping, run by invocation 0. kernel.wgsl has the same loop
// written inline: built on this file it ran 17% slower on lavapipe (see
// kernel.rs `LEARNER_WGSL`), so the copy stays, and wgpu_runs.rs and
// wgpu_robot.rs check both against the same CPU loop.

// Binding 0: this dispatch's step budget and record capacity.
@group(0) @binding(0) var<uniform> dparams: DispatchParams;
// Binding 5: records[i·n + instance] = (kind, value bits, steps, terminal), n
// instances (the length of record_counts): record-major (batch.rs).
@group(0) @binding(5) var<storage, read_write> records: array<vec4<u32>>;
// Binding 6: records held per instance (the host clears them after reading).
@group(0) @binding(6) var<storage, read_write> record_counts: array<u32>;

// What invocation 0 hands the dense update of one step.
struct StepScalars {
    go: u32,
    live: u32,
    clear: u32,
    stamp: u32,
    u: StepUpdate,
}
var<workgroup> sh: StepScalars;

// Invocation 0's copy of the loop's state, the record capacity and count.
var<private> lp: LoopState;
var<private> record_cap: u32;
var<private> rec_count: u32;

fn record(b: u32, kind: u32, value: f32, steps: u32, terminal: bool) {
    records[rec_count * arrayLength(&record_counts) + b] =
        vec4<u32>(kind, bitcast<u32>(value), steps, select(0u, 1u, terminal));
    rec_count = rec_count + 1u;
}

// Whether instance b may start a dispatch: running, with room for a step's
// records. Invocation 0 reads the state's loop part into `lp` first.
fn may_run() -> bool {
    return lp.status == STATUS_RUNNING && rec_count + 2u <= dparams.record_cap;
}

// The opening of a step: false (and `live` cleared) when the run is over or
// must wait for the host to drain its records; else sets this step's stamp.
fn begin_step(p: InstParams) -> bool {
    sh.go = 0u;
    if (lp.status != STATUS_RUNNING) {
        sh.live = 0u;
        return false;
    }
    var done = lp.t >= p.length;
    if ((p.flags & FLAG_LENGTH_EPISODES) != 0u) {
        done = lp.episodes >= p.length;
    }
    if (done) {
        lp.status = STATUS_FINISHED;
        sh.live = 0u;
        return false;
    }
    // A step writes at most two records; pause until the host drains them.
    if (rec_count + 2u > record_cap) {
        sh.live = 0u;
        return false;
    }
    sh.stamp = lp.t + 1u;
    return true;
}

// The divergence rule refused this step: the run stops here.
fn diverge(cause: u32) {
    lp.status = STATUS_DIVERGED;
    lp.diverged_step = lp.t;
    lp.diverged_cause = cause;
    sh.live = 0u;
}

// The update's scalars (agent.rs Agent::update) for the dense part, and the
// loop's bookkeeping (experiment.rs run_loop): counters, the reward bin, the
// episode's record. Returns whether the episode ended; the caller resets its
// environment, then sets `sh.clear` and `sh.go`.
fn end_step(b: u32, p: InstParams, pr: Prologue, reward: f32, terminal: bool, truncated: bool) -> bool {
    lp.r_bar = lp.r_bar + (p.alpha_r * pr.delta);
    sh.u = step_update(p, pr);

    lp.t = lp.t + 1u;
    lp.episode_reward = lp.episode_reward + reward;
    lp.episode_steps = lp.episode_steps + 1u;
    lp.bin_reward = lp.bin_reward + reward;
    lp.bin_count = lp.bin_count + 1u;
    if (lp.bin_count == p.bin_steps) {
        record(b, REC_BIN, lp.bin_reward / p.bin_f, 0u, false);
        lp.bin_reward = 0.0;
        lp.bin_count = 0u;
    }
    let ended = terminal || truncated;
    if (ended) {
        record(b, REC_EPISODE, lp.episode_reward, lp.episode_steps, terminal);
        lp.episode_reward = 0.0;
        lp.episode_steps = 0u;
        lp.episodes = lp.episodes + 1u;
    }
    return ended;
}
