// envs.wgsl: the WGSL twins of envs/src/pendulum.rs and mountain_car.rs (the
// paper's settings: pendulum re-initialised every 1,000 steps, mountain car
// cut at 5,000 steps and truncated, as RLPark's `Runner`).

const TASK_MOUNTAIN_CAR: u32 = 0u;
const TASK_PENDULUM: u32 = 1u;
const PENDULUM_RESET_PERIOD: u32 = 1000u;
const MOUNTAIN_CAR_MAX_STEPS: u32 = 5000u;

// One environment step: the new state, the reward, how the episode goes on,
// and the environment's step counter (pendulum: all steps; mountain car:
// steps of the current episode).
struct EnvStep {
    s0: f32,
    s1: f32,
    reward: f32,
    terminal: bool,
    truncated: bool,
    counter: u32,
}

// Pendulum::step: every 1,000th step (counter % 1000 == 0) moves to the
// start state and ignores the action; reward cos θ of the new state.
fn pendulum_step(theta: f32, omega: f32, a: f32, counter: u32) -> EnvStep {
    let reinit = (counter % PENDULUM_RESET_PERIOD) == 0u;
    var th = 0x1.921fb6p0f /* 0x3fc90fdb */; // π/2
    var om = 0.0;
    if (!reinit) {
        // Pendulum::dynamics → integrate(state, clip(a, ±2), 0.01).
        let torque = clamp_to(a, (-0x1p1f) /* 0xc0000000 */, 0x1p1f /* 0x40000000 */);
        let friction = 0x1.47ae14p-7f /* 0x3c23d70a */; // 0.01
        let dt = 0x1.47ae14p-7f /* 0x3c23d70a */;       // 0.01
        let mgl = 0x1.39999ap3f /* 0x411ccccd */;      // 9.8
        let pi = 0x1.921fb6p1f /* 0x40490fdb */;
        let two_pi = 0x1.921fb6p2f /* 0x40c90fdb */;
        let acc = (((-friction) * omega) + (mgl * det_sin(theta))) + torque;
        // ±(π/4)/0.01
        om = clamp_to(omega + acc, (-0x1.3a28c6p6f) /* 0xc29d1463 */, 0x1.3a28c6p6f /* 0x429d1463 */);
        th = theta + (om * dt);
        if (th >= pi) {
            th = th - two_pi;
        }
        if (th < -pi) {
            th = th + two_pi;
        }
    }
    return EnvStep(th, om, det_cos(th), false, false, counter + 1u);
}

// MountainCar::step: reward −1, terminal at p ≥ 0.6, cut after 5,000 steps.
fn mountain_car_step(p0: f32, v0: f32, a: f32, counter: u32) -> EnvStep {
    let p_min = (-0x1.333334p0f) /* 0xbf99999a */; // -1.2
    let p_max = 0x1.333334p-1f /* 0x3f19999a */; // 0.6
    let v_max = 0x1.1eb852p-4f /* 0x3d8f5c29 */; // 0.07
    let throttle = clamp_to(a, -1.0, 1.0);
    let v1 = clamp_to(
        (v0 + (0x1.0624dep-10f /* 0x3a83126f */ * throttle))
            - (0x1.47ae14p-9f /* 0x3b23d70a */ * det_cos(0x1.8p1f /* 0x40400000 */ * p0)),
        -v_max,
        v_max,
    );
    let p1 = p0 + v1;
    let v2 = select(v1, 0.0, p1 < p_min);
    let p2 = clamp_to(p1, p_min, p_max);
    let steps = counter + 1u;
    let goal = p2 >= p_max;
    let cut = !goal && steps >= MOUNTAIN_CAR_MAX_STEPS;
    return EnvStep(p2, v2, -1.0, goal, cut, steps);
}

fn env_step(task: u32, s0: f32, s1: f32, a: f32, counter: u32) -> EnvStep {
    if (task == TASK_PENDULUM) {
        return pendulum_step(s0, s1, a, counter);
    }
    return mountain_car_step(s0, s1, a, counter);
}
