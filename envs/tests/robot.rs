//! The simulated robot's physics, sensors and features (`acrl_envs::robot`).
//!
//! A failure here means the motor model, the task or the 51-of-50,001
//! representation no longer behaves as `docs/robot.md` says.

use acrl_envs::robot::{
    COMMAND_MAX, Contact, DriveParams, DriveState, FINE_STEP_US, Robot, RobotConfig, Stepper,
    features, tile_coder,
};
use acrl_envs::{Environment, StepContext};

fn ctx(step: u32) -> StepContext {
    StepContext {
        seed: 3,
        run: 1,
        step,
    }
}

/// Energies over `steps` fine steps of `dt` from rest under constant voltage
/// `v`: (∫V·i, ∫R·i², ½L·i_end², ∫k_e·G·ω·i, Σ½L(Δi)²), each step's integral
/// taken as the integrator defines it (i′ held over the step, ω the start value).
fn energies(p: &DriveParams, contact: Contact, v: f64, dt: f64, steps: usize) -> [f64; 5] {
    let stepper = Stepper::<f64>::new(p, contact, dt);
    let mut s = DriveState::default();
    let mut e = [0.0; 5];
    for _ in 0..steps {
        let next = stepper.step(s, v);
        let i = next.current;
        e[0] += v * i * dt;
        e[1] += p.resistance * i * i * dt;
        e[3] += p.back_emf_constant * p.gear_ratio * s.speed * i * dt;
        e[4] += 0.5 * p.inductance * (i - s.current) * (i - s.current);
        s = next;
    }
    e[2] = 0.5 * p.inductance * s.current * s.current;
    e
}

/// Electrical power in = mechanical (converted) power + resistive losses +
/// d/dt of the inductor's energy: the residual over 0.5 s is exactly the
/// implicit step's numerical loss Σ½L(Δi)², which is below 1e-3 of the input
/// and halves with dt (first order).
#[test]
fn power_balance_holds_within_the_integrators_error() {
    let p = DriveParams::critterbot_like();
    for contact in [Contact::Suspended, Contact::Ground] {
        let dt = f64::from(FINE_STEP_US) * 1e-6;
        let e = energies(&p, contact, 9.0, dt, 5000);
        let residual = e[0] - (e[1] + e[2] + e[3]);
        assert!(
            (residual - e[4]).abs() <= 1e-9 * e[0],
            "{contact:?}: residual {residual} J is not the numerical loss {} J",
            e[4]
        );
        assert!(
            residual.abs() < 1e-3 * e[0],
            "{contact:?}: residual {residual} J of {} J in",
            e[0]
        );
        let half = energies(&p, contact, 9.0, dt / 2.0, 10_000);
        let residual_half = half[0] - (half[1] + half[2] + half[3]);
        let ratio = residual / residual_half;
        assert!(
            (1.8..2.2).contains(&ratio),
            "{contact:?}: halving dt divided the residual by {ratio}, expected ≈ 2"
        );
    }
}

/// The mechanical side: converted power = d/dt kinetic energy + viscous and
/// Coulomb losses, to first order in dt.
#[test]
fn mechanical_power_balance_holds_within_the_integrators_error() {
    let p = DriveParams::critterbot_like();
    let dt = 1e-5;
    for contact in [Contact::Suspended, Contact::Ground] {
        let load = p.load(contact);
        let stepper = Stepper::<f64>::new(&p, contact, dt);
        let mut s = DriveState::default();
        let (mut converted, mut losses) = (0.0, 0.0);
        for _ in 0..50_000 {
            let next = stepper.step(s, 9.0);
            let w = 0.5 * (s.speed + next.speed);
            converted += p.gear_ratio * p.torque_constant * next.current * w * dt;
            losses += (load.viscous * s.speed * w + load.coulomb * w.abs()) * dt;
            s = next;
        }
        let kinetic = 0.5 * load.inertia * s.speed * s.speed;
        let residual = converted - (kinetic + losses);
        assert!(
            residual.abs() < 1e-3 * converted,
            "{contact:?}: converted {converted} J, kinetic {kinetic} J + losses {losses} J"
        );
    }
}

fn frictionless() -> DriveParams {
    DriveParams {
        motor_coulomb: 0.0,
        rolling_resistance: 0.0,
        ..DriveParams::critterbot_like()
    }
}

/// Without Coulomb friction the steady-state speed is G·k_t·V/((G·k_t)(G·k_e)
/// + R·b): proportional to the command.
#[test]
fn free_motor_steady_speed_is_proportional_to_command() {
    let p = frictionless();
    for contact in [Contact::Suspended, Contact::Ground] {
        let cfg = RobotConfig {
            params: p,
            ..RobotConfig::new(10, contact)
        };
        let mut ratios = Vec::new();
        for command in [10.0, 25.0, 50.0, 100.0] {
            let mut robot = Robot::<f64>::new(cfg).unwrap();
            for _ in 0..300 {
                robot.advance(command);
            }
            let speed = robot.drive_state().speed;
            let expected = p.free_steady_speed(command / COMMAND_MAX * p.supply_voltage, contact);
            assert!(
                (speed - expected).abs() < 1e-9 * expected,
                "{contact:?} command {command}: speed {speed}, expected {expected}"
            );
            ratios.push(speed / command);
        }
        for r in &ratios {
            assert!(
                (r / ratios[0] - 1.0).abs() < 1e-9,
                "{contact:?}: {ratios:?}"
            );
        }
    }
}

/// With Coulomb friction the wheel does not move until the stall torque
/// exceeds it, and the steady speed is offset: ω = (G·k_t·V − R·c)/((G·k_t)(G·k_e) + R·b).
#[test]
fn coulomb_friction_gives_a_dead_band_and_an_offset() {
    let p = DriveParams::critterbot_like();
    let contact = Contact::Ground;
    let load = p.load(contact);
    let gk = p.gear_ratio * p.torque_constant;
    let dead_band = load.coulomb * p.resistance / gk / p.supply_voltage * COMMAND_MAX;
    let mut robot = Robot::<f64>::new(RobotConfig::new(10, contact)).unwrap();
    for _ in 0..100 {
        robot.advance(0.9 * dead_band);
    }
    assert_eq!(robot.drive_state().speed, 0.0, "moved inside the dead band");
    let command = 60.0;
    let v = command / COMMAND_MAX * p.supply_voltage;
    let mut robot = Robot::<f64>::new(RobotConfig::new(10, contact)).unwrap();
    for _ in 0..300 {
        robot.advance(command);
    }
    let expected = (gk * v - p.resistance * load.coulomb)
        / (gk * p.gear_ratio * p.back_emf_constant + p.resistance * load.viscous);
    let speed = robot.drive_state().speed;
    assert!(
        (speed - expected).abs() < 1e-9 * expected,
        "{speed} vs {expected}"
    );
}

/// Commands beyond ±100 saturate at the supply voltage: the same trajectory
/// as ±100, and from rest the current never exceeds V_s/R (the stall current),
/// coming within 10% of it.
#[test]
fn supply_voltage_saturation_limits_the_current() {
    let p = DriveParams::critterbot_like();
    for contact in [Contact::Suspended, Contact::Ground] {
        let cfg = RobotConfig::new(10, contact);
        let mut a = Robot::<f32>::new(cfg).unwrap();
        let mut b = Robot::<f32>::new(cfg).unwrap();
        let mut peak = 0.0f32;
        for t in 0..100 {
            let oa = a.step(1000.0, ctx(t));
            let ob = b.step(100.0, ctx(t));
            assert_eq!(oa.reward.to_bits(), ob.reward.to_bits());
            assert_eq!(a.drive_state(), b.drive_state());
            peak = peak.max(a.last_cycle().peak_current);
            if oa.terminal {
                break;
            }
        }
        let stall = p.stall_current() as f32;
        assert!(
            peak <= stall,
            "{contact:?}: peak {peak} A above stall {stall} A"
        );
        assert!(
            peak > 0.9 * stall,
            "{contact:?}: peak {peak} A, stall {stall} A"
        );
    }
}

/// Putting the robot down keeps its state: current, speed and encoder phase
/// are bit for bit the same after the switch, and the next cycle starts from
/// them under the ground load.
#[test]
fn state_is_continuous_at_the_mode_switch() {
    let cfg = RobotConfig::new(10, Contact::Suspended);
    let mut robot = Robot::<f32>::new(cfg).unwrap();
    for t in 0..3 {
        robot.step(35.0, ctx(t));
    }
    let before = robot.full_state();
    assert!(
        before.0.speed > 1.0,
        "the wheel should be turning: {before:?}"
    );
    robot.set_contact(Contact::Ground);
    assert_eq!(robot.contact(), Contact::Ground);
    let after = robot.full_state();
    assert_eq!(before.0.current.to_bits(), after.0.current.to_bits());
    assert_eq!(before.0.speed.to_bits(), after.0.speed.to_bits());
    assert_eq!(before.1.to_bits(), after.1.to_bits());
    let stepper = Stepper::<f32>::new(&cfg.params, Contact::Ground, 1e-4);
    let v = 35.0f32 * (12.0 / 100.0);
    let expected = stepper.step(after.0, v);
    robot.advance(35.0);
    let mut s = after.0;
    for _ in 0..cfg.substeps() {
        s = stepper.step(s, v);
    }
    assert_eq!(robot.drive_state(), s);
    assert_ne!(expected, after.0);
}

/// The features: 50,001 of them, exactly 51 distinct active indices, all in
/// range, one per tiling in its own block, the constant (50,000) last — for
/// ordinary, extreme and non-finite observations.
#[test]
fn the_representation_has_exactly_51_of_50001_active() {
    let robot = Robot::<f32>::new(RobotConfig::new(10, Contact::Ground)).unwrap();
    let tiles = tile_coder(&robot);
    assert_eq!(tiles.n_features(), features::N_FEATURES);
    assert_eq!(tiles.n_active(), features::N_ACTIVE);
    let mut observations = vec![[0.0f32; 15]];
    let mut k = 1u32;
    for _ in 0..200 {
        let mut o = [0.0f32; 15];
        for x in o.iter_mut() {
            k = k.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            *x = (k >> 8) as f32 / (1u32 << 24) as f32 * 300.0 - 150.0;
        }
        observations.push(o);
    }
    observations.push([f32::MAX; 15]);
    observations.push([f32::NEG_INFINITY; 15]);
    observations.push([f32::NAN; 15]);
    for obs in &observations {
        let x = tiles.active(obs);
        assert_eq!(x.len(), 51, "{obs:?}");
        assert_eq!(*x.last().unwrap(), 50_000, "the constant is last");
        let mut sorted = x.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(sorted.len(), 51, "indices must be distinct: {x:?}");
        for (j, &i) in x[..50].iter().enumerate() {
            let block = j as u32; // group j / 10, tiling j % 10: 1,000 tiles each
            assert!(
                (block * 1000..(block + 1) * 1000).contains(&i),
                "tiling {j} gave index {i}"
            );
        }
    }
}

/// The history: the newest (ẋ, i, a) first, older ones shifted by three.
#[test]
fn the_observation_is_the_last_five_steps_newest_first() {
    let mut robot = Robot::<f32>::new(RobotConfig::new(10, Contact::Ground)).unwrap();
    let mut seen = Vec::new();
    for (t, a) in [80.0f32, -20.0, 150.0, 40.0, 60.0, 10.0]
        .into_iter()
        .enumerate()
    {
        robot.step(a, ctx(t as u32));
        let o = robot.observation();
        seen.push([o[0], o[1], o[2]]);
        assert_eq!(o[2], a.clamp(-100.0, 100.0), "the command applied, clipped");
    }
    let o = robot.observation();
    for k in 0..5 {
        let newest_k = seen[seen.len() - 1 - k];
        assert_eq!(
            [o[3 * k], o[3 * k + 1], o[3 * k + 2]],
            newest_k,
            "offset {k}"
        );
    }
    robot.reset();
    assert!(robot.observation().iter().all(|&x| x == 0.0));
}

/// The reward is −(1{|ẋ| < ẋ*} + 0.5·i²) of the measured values, and the
/// episode ends at the target speed.
#[test]
fn reward_and_termination_follow_the_paper() {
    let mut robot = Robot::<f32>::new(RobotConfig::new(10, Contact::Suspended)).unwrap();
    let mut reached = false;
    for t in 0..200 {
        let out = robot.step(60.0, ctx(t));
        let (v, i) = (robot.measured_speed(), robot.measured_current());
        let below = if v.abs() < 10.0 { 1.0 } else { 0.0 };
        assert_eq!(out.reward, -(below + 0.5 * (i * i)));
        assert_eq!(out.terminal, v.abs() >= 10.0);
        if out.terminal {
            reached = true;
            break;
        }
    }
    assert!(reached, "command 60 should reach the target suspended");
}

/// The same seed gives the same trajectory bit for bit; another seed another
/// (the current sensor's noise).
#[test]
fn same_seed_same_trajectory() {
    let trajectory = |seed: u32| {
        let mut robot = Robot::<f32>::new(RobotConfig::new(10, Contact::Ground)).unwrap();
        let mut bits = Vec::new();
        for t in 0..300u32 {
            let a = ((t * 37) % 200) as f32 - 60.0;
            let out = robot.step(
                a,
                StepContext {
                    seed,
                    run: 0,
                    step: t,
                },
            );
            bits.extend(robot.observation().iter().map(|x| x.to_bits()));
            bits.push(out.reward.to_bits());
        }
        bits
    };
    assert_eq!(trajectory(5), trajectory(5));
    assert_ne!(trajectory(5), trajectory(6));
}

/// Bad configurations are refused with a message, not a panic.
#[test]
fn bad_configurations_are_refused() {
    let mut cfg = RobotConfig::new(10, Contact::Ground);
    cfg.cycle_us = 150;
    assert!(
        Robot::<f32>::new(cfg)
            .unwrap_err()
            .0
            .contains("multiple of 100")
    );
    let mut cfg = RobotConfig::new(10, Contact::Ground);
    cfg.target_speed = f64::NAN;
    assert!(Robot::<f32>::new(cfg).is_err());
    assert!(Robot::<f32>::new(RobotConfig::new(0, Contact::Ground)).is_err());
    let mut cfg = RobotConfig::new(10, Contact::Ground);
    cfg.params.resistance = 0.0;
    let err = Robot::<f32>::new(cfg).unwrap_err().0;
    assert!(err.contains("`resistance`"), "{err}");
    let mut cfg = RobotConfig::new(10, Contact::Ground);
    cfg.params.floor_viscous = -1.0;
    assert!(Robot::<f32>::new(cfg).is_err());
}

/// A recorded full state and noise draw replay a cycle exactly: what a
/// robot env trace (`docs/trace-format.md`) relies on.
fn replay_from_recorded_state<R: acrl_reference::Real>() {
    for (cycle_ms, contact) in [(10, Contact::Ground), (250, Contact::Suspended)] {
        let mut live = Robot::<R>::new(RobotConfig::new(cycle_ms, contact)).unwrap();
        let mut replay = live.clone();
        for t in 0..60u32 {
            let a = R::from_f64([70.0, -130.0, 35.0, 0.0][t as usize % 4]);
            let obs = live.observation().to_vec();
            let (drive, phase) = live.full_state();
            let z = Robot::<R>::noise_draw(ctx(t));
            let o = live.step(a, ctx(t));
            replay.set_state(&obs, drive, phase).unwrap();
            let p = replay.step_with_noise(a, z);
            assert_eq!(
                (p.reward.bits(), p.terminal),
                (o.reward.bits(), o.terminal),
                "{cycle_ms} ms, step {t}"
            );
            let bits = |r: &Robot<R>| {
                let (d, ph) = r.full_state();
                let mut v: Vec<u64> = r.observation().iter().map(|x| x.bits()).collect();
                v.extend([d.current.bits(), d.speed.bits(), ph.bits()]);
                v
            };
            assert_eq!(bits(&replay), bits(&live), "{cycle_ms} ms, step {t}");
            if o.terminal {
                live.reset();
            }
        }
    }
    let mut r = Robot::<R>::new(RobotConfig::new(10, Contact::Ground)).unwrap();
    let zeros = [R::ZERO; 15];
    assert!(
        r.set_state(&zeros[..14], DriveState::default(), R::ZERO)
            .is_err()
    );
    let e = r
        .set_state(&zeros, DriveState::default(), R::from_f64(1.5))
        .unwrap_err();
    assert!(e.contains("encoder phase"), "{e}");
}

#[test]
fn a_cycle_replays_from_its_recorded_state_and_noise_in_f64_and_f32() {
    replay_from_recorded_state::<f64>();
    replay_from_recorded_state::<f32>();
}
