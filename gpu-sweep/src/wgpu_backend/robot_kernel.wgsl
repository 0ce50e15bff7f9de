// robot_kernel.wgsl: learning runs on the simulated robot (Section VI), one
// workgroup per instance: the WGSL twin of gpu-sweep/src/experiment.rs
// `run_loop` on envs/src/robot (Robot::step, Stepper::step, the sensors) with
// its tile coder (five groups of ten 10×10×10 tilings plus the constant:
// 50,001 features, 51 active) and agent.wgsl's update, bit for bit in f32.
//
// Layout (robot_layout.rs mirrors these structs byte for byte):
// - WG = 64 invocations; the eight vectors of an instance (five weights,
//   three traces) live in `vecs`, NQR = 12,501 vec4 entries each (50,004 ≥
//   50,001 features); invocation `lid` updates entries q ≡ lid (mod WG);
// - invocation 0 runs the scalar part of a step (policy, draws, the motor
//   model's fine steps, the sensors, the tiles of s′, δ, divergence rule,
//   curve records) reading the 51 active weights from `vecs`, and stamps the
//   active features of s in `tags`; after a barrier every invocation applies
//   the dense update; a second barrier ends the step;
// - an entry whose three traces are zero and whose features are inactive is
//   left as it is (no load of its weights, no store) unless the algorithm is
//   INAC (u += α_u·w touches every feature): its update is the identity
//   bit for bit, because e stays 0 and w + (α δ)·0 = w for every weight
//   (weights start at +0 and a sum is −0 only when both terms are, so no
//   weight is ever −0; α δ is finite, the divergence rule sees to it).
//
// Loop budget (llvmpipe stops a loop after 65,535 iterations per invocation,
// summed over the shader's loops): per step invocation 0 runs the step loop
// (1), the dot products over the 51 active features (51), the tiles (5 + 50),
// v(s′) (51), the copy of the next state's features (51), the fine steps
// (substeps) and its share of the dense loop (⌈12,501/64⌉ = 196): 405 +
// substeps; robot_layout.rs `iterations_per_step` counts 448 + substeps.
// (gpu-sweep/tests/wgpu_robot.rs runs at that budget; 2,000 steps per
// dispatch, over the limit, fails it.)

const WG: u32 = 64u;
const NQR: u32 = 12501u;
const N_ACTIVE_R: u32 = 51u;
const GROUPS: u32 = 5u;
const TILES_PER_GROUP: u32 = 10000u;
const TILES_PER_TILING_R: u32 = 1000u;
const BIAS_R: u32 = 50000u;

const CONTACT_SUSPENDED: u32 = 0u;
const CONTACT_GROUND: u32 = 1u;

// motor.rs `Stepper`: one contact mode's coefficients of a fine step.
struct Stepper {
    dt_over_l: f32,
    denominator: f32,
    emf: f32,
    torque: f32,
    dt_over_j: f32,
    viscous: f32,
    friction_impulse: f32,
    _pad: f32,
}

// Per instance, read only: the robot (robot/mod.rs `Robot::new`'s constants
// in f32) and its tile coder's partitions.
struct RobotConsts {
    // parts[3·k + d]: tiling k of input d ∈ (ẋ, i, a), the same in every group.
    parts: array<Partition, 30>,
    suspended: Stepper,
    ground: Stepper,
    volts_per_unit: f32,
    edges_per_rad_dt: f32,
    speed_per_edge: f32,
    target_speed: f32,
    half_step: f32,
    current_step: f32,
    current_noise: f32,
    current_range: f32,
    command_max: f32,
    substeps: u32,
    max_episode_steps: u32,
    // Episodes after which the robot is put on the ground (0xffffffff: never).
    ground_after: u32,
    start_contact: u32,
    // The active features of the start state (all history 0).
    start_x: array<u32, 51>,
    _pad: array<u32, 2>,
}

// Per instance, carried across dispatches: the loop's state and the robot's.
struct RobotState {
    lp: LoopState,
    contact: u32,
    current: f32,
    speed: f32,
    phase: f32,
    obs: array<f32, 15>,
    x: array<u32, 51>,
    _pad: array<u32, 3>,
}

// Bindings 0, 5 and 6 (the dispatch, the records): learner.wgsl.
@group(0) @binding(1) var<storage, read> robots: array<RobotConsts>;
@group(0) @binding(2) var<storage, read> params: array<InstParams>;
@group(0) @binding(3) var<storage, read_write> states: array<RobotState>;
// vecs[(instance·NVEC + vector)·NQR + j / 4][j % 4].
@group(0) @binding(4) var<storage, read_write> vecs: array<vec4<f32>>;
// tags[instance·NQR + j / 4][j % 4] == stamp: feature j is active in s.
@group(0) @binding(7) var<storage, read_write> tags: array<vec4<u32>>;

// The active features of s and of the state after it (workgroup memory:
// indexed by a loop counter, which llvmpipe lowers to a real load here).
var<workgroup> x_cur: array<u32, 51>;
var<workgroup> x_new: array<u32, 51>;

var<private> st: RobotState;
var<private> rc: RobotConsts;


// Stepper::step: implicit current, semi-implicit speed, Coulomb impulse.
fn fine_step(m: Stepper, v: f32) {
    let current = (st.current + (m.dt_over_l * (v - (m.emf * st.speed)))) / m.denominator;
    let w1 = st.speed + (m.dt_over_j * ((m.torque * current) - (m.viscous * st.speed)));
    let f = m.friction_impulse;
    var speed = 0.0;
    if (w1 > f) {
        speed = w1 - f;
    } else if (w1 < -f) {
        speed = w1 + f;
    }
    st.current = current;
    st.speed = speed;
}

struct RobotStep {
    reward: f32,
    terminal: bool,
    truncated: bool,
}

// Robot::step: the command held for the cycle's fine steps, the sensors,
// the history, the reward.
fn robot_step(p: InstParams, a: f32) -> RobotStep {
    let command = clamp_to(a, -rc.command_max, rc.command_max);
    // Robot::advance.
    let v = clamp_to(command, -rc.command_max, rc.command_max) * rc.volts_per_unit;
    var m = rc.suspended;
    if (st.contact == CONTACT_GROUND) {
        m = rc.ground;
    }
    for (var k = 0u; k < rc.substeps; k = k + 1u) {
        fine_step(m, v);
        st.phase = st.phase + (st.speed * rc.edges_per_rad_dt);
    }
    // Robot::sense.
    let edges = floor(st.phase);
    st.phase = st.phase - edges;
    let speed = edges * rc.speed_per_edge;
    let z = gaussian(p.seed, p.run, lp.t, 1u);
    let noisy = clamp_to(st.current + (z * rc.current_noise), -rc.current_range, rc.current_range);
    let current = floor((noisy / rc.current_step) + rc.half_step) * rc.current_step;
    // obs.copy_within(0..12, 3), newest first.
    st.obs[14] = st.obs[11];
    st.obs[13] = st.obs[10];
    st.obs[12] = st.obs[9];
    st.obs[11] = st.obs[8];
    st.obs[10] = st.obs[7];
    st.obs[9] = st.obs[6];
    st.obs[8] = st.obs[5];
    st.obs[7] = st.obs[4];
    st.obs[6] = st.obs[3];
    st.obs[5] = st.obs[2];
    st.obs[4] = st.obs[1];
    st.obs[3] = st.obs[0];
    st.obs[0] = speed;
    st.obs[1] = current;
    st.obs[2] = command;
    let steps = lp.episode_steps + 1u;
    let reached = abs(speed) >= rc.target_speed;
    let below = select(1.0, 0.0, reached);
    let reward = -(below + (rc.half_step * (current * current)));
    return RobotStep(reward, reached, !reached && steps >= rc.max_episode_steps);
}

// The robot's tiles of the current observation into x_new, group then
// tiling order, the constant last (tiles.rs `active_into`).
fn robot_tiles() {
    for (var g = 0u; g < GROUPS; g = g + 1u) {
        let o0 = st.obs[3u * g];
        let o1 = st.obs[3u * g + 1u];
        let o2 = st.obs[3u * g + 2u];
        for (var k = 0u; k < TILINGS; k = k + 1u) {
            var index = tile_coordinate(rc.parts[3u * k], o0);
            index = index + RESOLUTION * tile_coordinate(rc.parts[3u * k + 1u], o1);
            index = index + (RESOLUTION * RESOLUTION) * tile_coordinate(rc.parts[3u * k + 2u], o2);
            x_new[g * TILINGS + k] = (g * TILES_PER_GROUP + k * TILES_PER_TILING_R) + index;
        }
    }
    x_new[N_ACTIVE_R - 1u] = BIAS_R;
}

fn weight(a: u32, vector: u32, j: u32) -> f32 {
    return vecs[a + vector * NQR + (j >> 2u)][j & 3u];
}

// The scalar part of one step, by invocation 0.
fn scalar_step(b: u32, p: InstParams) {
    if (!begin_step(p)) {
        return;
    }
    let stamp = sh.stamp;
    let a0 = b * NVEC * NQR;
    let tb = b * NQR;

    // Dot products over the active features of s, in order from 0; stamps.
    var d_v = 0.0;
    var d_um = 0.0;
    var d_us = 0.0;
    var d_wm = 0.0;
    var d_ws = 0.0;
    for (var k = 0u; k < N_ACTIVE_R; k = k + 1u) {
        let j = x_cur[k];
        d_v = d_v + weight(a0, VEC_V, j);
        d_um = d_um + weight(a0, VEC_U_MU, j);
        d_us = d_us + weight(a0, VEC_U_SIGMA, j);
        d_wm = d_wm + weight(a0, VEC_W_MU, j);
        d_ws = d_ws + weight(a0, VEC_W_SIGMA, j);
        tags[tb + (j >> 2u)][j & 3u] = stamp;
    }

    let pi = policy_at(p, d_um, d_us);
    let z = gaussian(p.seed, p.run, lp.t, 0u);
    let a = (z * pi.sigma) + pi.mu;

    let e = robot_step(p, a);
    var v_next = 0.0;
    if (!e.terminal) {
        robot_tiles();
        for (var k = 0u; k < N_ACTIVE_R; k = k + 1u) {
            v_next = v_next + weight(a0, VEC_V, x_new[k]);
        }
    }

    let pr = prologue(p, e.reward, lp.r_bar, v_next, d_v, d_us, d_wm, d_ws, pi, a);
    if (pr.cause != 0u) {
        diverge(pr.cause);
        return;
    }

    // The update's scalars and the loop's bookkeeping (learner.wgsl); at an
    // episode's end the switch to the ground, then Robot::reset.
    let ended = end_step(b, p, pr, e.reward, e.terminal, e.truncated);
    var clear = 0u;
    if (ended) {
        if (lp.episodes == rc.ground_after) {
            st.contact = CONTACT_GROUND;
        }
        st.current = 0.0;
        st.speed = 0.0;
        st.phase = 0.0;
        st.obs = array<f32, 15>();
        if ((p.flags & FLAG_STARTING_STATE) != 0u) {
            clear = 1u;
        }
    }
    for (var k = 0u; k < N_ACTIVE_R; k = k + 1u) {
        x_cur[k] = select(x_new[k], rc.start_x[k], ended);
    }
    sh.clear = clear;
    sh.go = 1u;
}

fn load_slot(a: u32, q: u32) -> Slot {
    return Slot(
        vecs[a + VEC_V * NQR + q], vecs[a + VEC_U_MU * NQR + q], vecs[a + VEC_U_SIGMA * NQR + q],
        vecs[a + VEC_W_MU * NQR + q], vecs[a + VEC_W_SIGMA * NQR + q],
        vecs[a + VEC_E_V * NQR + q], vecs[a + VEC_E_MU * NQR + q], vecs[a + VEC_E_SIGMA * NQR + q],
    );
}

fn store_slot(a: u32, q: u32, x: Slot) {
    vecs[a + VEC_V * NQR + q] = x.v;
    vecs[a + VEC_U_MU * NQR + q] = x.um;
    vecs[a + VEC_U_SIGMA * NQR + q] = x.us;
    vecs[a + VEC_W_MU * NQR + q] = x.wm;
    vecs[a + VEC_W_SIGMA * NQR + q] = x.ws;
    vecs[a + VEC_E_V * NQR + q] = x.ev;
    vecs[a + VEC_E_MU * NQR + q] = x.em;
    vecs[a + VEC_E_SIGMA * NQR + q] = x.es;
}

@compute @workgroup_size(64, 1, 1)
fn main(
    @builtin(local_invocation_index) lid: u32,
    @builtin(workgroup_id) wid: vec3<u32>,
) {
    let b = wid.x;
    if (lid == 0u) {
        st = states[b];
        lp = st.lp;
        rec_count = record_counts[b];
        sh.live = select(0u, 1u, may_run());
    }
    if (workgroupUniformLoad(&sh.live) == 0u) {
        return;
    }
    let p = params[b];
    if (lid == 0u) {
        rc = robots[b];
        record_cap = dparams.record_cap;
        x_cur = st.x;
    }
    let a = b * NVEC * NQR;
    let tb = b * NQR;
    var c = dense_of(p);
    let zero = vec4<f32>(0.0);
    let budget = dparams.budget;
    for (var it = 0u; it < budget; it = it + 1u) {
        if (lid == 0u) {
            scalar_step(b, p);
        }
        storageBarrier();
        workgroupBarrier();
        if (sh.go == 1u) {
            let stamp = vec4<u32>(sh.stamp);
            let clear = sh.clear == 1u;
            c.u = sh.u;
            for (var q = lid; q < NQR; q = q + WG) {
                let act = tags[tb + q] == stamp;
                let ev = vecs[a + VEC_E_V * NQR + q];
                let em = vecs[a + VEC_E_MU * NQR + q];
                let es = vecs[a + VEC_E_SIGMA * NQR + q];
                let idle = !any(act) && all(ev == zero) && all(em == zero) && all(es == zero);
                if (c.natural || !idle) {
                    var o = dense_update(load_slot(a, q), act, c);
                    if (clear) {
                        o = traces_cleared(o);
                    }
                    store_slot(a, q, o);
                }
            }
        }
        storageBarrier();
        workgroupBarrier();
        if ((it & 15u) == 15u) {
            let live = workgroupUniformLoad(&sh.live);
            workgroupBarrier();
            if (live == 0u) {
                break;
            }
        }
    }
    if (lid == 0u) {
        st.lp = lp;
        st.x = x_cur;
        states[b] = st;
        record_counts[b] = rec_count;
    }
}
