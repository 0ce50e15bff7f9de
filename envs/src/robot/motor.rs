//! The drive train of one wheel: a brushed DC motor through a gearbox into an
//! omni-wheel, and what the wheel pushes against in each contact mode.
//!
//! With the armature current i (A), the wheel's angular speed ω (rad/s) and
//! the terminal voltage V (V):
//! ```text
//! L·di/dt = V − R·i − k_e·G·ω                          armature circuit
//! J·dω/dt = G·k_t·i − b·ω − c·sign(ω)                  wheel shaft
//! ```
//! J, b and c are the values seen at the wheel shaft: the rotor's through the
//! gearbox (×G² for J and b, ×G for c), the wheel's own, and in
//! [`Contact::Ground`] the robot's share (see [`DriveParams::load`]).
//!
//! ## Integration, one fine step of `dt`
//! ```text
//! i′ = (i + (dt/L)·(V − k_e·G·ω)) / (1 + dt·R/L)       implicit in i (stable for any dt)
//! ω₁ = ω + (dt/J)·(G·k_t·i′ − b·ω)                     semi-implicit Euler
//! f  = (dt/J)·c                                        Coulomb friction impulse
//! ω′ = ω₁ − f if ω₁ > f;  ω₁ + f if ω₁ < −f;  else 0   (friction stops, never reverses)
//! ```
//! The electrical step satisfies, exactly in real arithmetic,
//! `V·i′·dt = R·i′²·dt + ½L(i′² − i²) + k_e·G·ω·i′·dt + ½L(i′ − i)²`: the
//! power balance with a numerical loss ½L(Δi)² that vanishes as dt² (checked
//! by `envs/tests/robot.rs`). Only `+ − × ÷` and comparisons are used, in the
//! order written, so f32 runs are bit-for-bit reproducible.

use acrl_reference::Real;

/// Where the wheels are.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Contact {
    /// The robot is held up: each wheel spins against its own rotor and wheel
    /// inertia and the bearings' friction only.
    Suspended,
    /// The robot stands on the floor and spins in place: each wheel also
    /// carries a third of the robot's rotational inertia and the floor's
    /// rolling and scrubbing friction.
    Ground,
}

impl Contact {
    /// The command line's spelling.
    pub fn name(self) -> &'static str {
        match self {
            Self::Suspended => "suspended",
            Self::Ground => "ground",
        }
    }
}

/// The physical constants of the robot (SI units). The paper gives none; the
/// defaults ([`DriveParams::critterbot_like`]) are plausible values for a
/// small 12 V brushed gear-motor on a 7 kg, three-wheeled robot, chosen by us,
/// not measured: see `docs/robot.md` for each value's reasoning.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveParams {
    /// Supply (battery) voltage V_s, V: command ±100 applies ±V_s.
    pub supply_voltage: f64,
    /// Armature resistance R, Ω.
    pub resistance: f64,
    /// Armature inductance L, H.
    pub inductance: f64,
    /// Torque constant k_t, N·m/A.
    pub torque_constant: f64,
    /// Back-EMF constant k_e, V·s/rad (equal to k_t in SI for an ideal motor).
    pub back_emf_constant: f64,
    /// Rotor inertia, kg·m² (at the motor shaft).
    pub rotor_inertia: f64,
    /// Viscous friction of the motor, N·m·s/rad (at the motor shaft).
    pub motor_viscous: f64,
    /// Coulomb friction of the motor and gearbox, N·m (at the motor shaft).
    pub motor_coulomb: f64,
    /// Gear ratio G (motor turns per wheel turn).
    pub gear_ratio: f64,
    /// The omni-wheel's own inertia, kg·m² (at the wheel shaft).
    pub wheel_inertia: f64,
    /// Wheel radius r_w, m.
    pub wheel_radius: f64,
    /// Robot mass m, kg.
    pub robot_mass: f64,
    /// Distance from the robot's centre to each wheel's contact point R_b, m.
    pub robot_radius: f64,
    /// The robot's moment of inertia about its vertical axis I_b, kg·m².
    pub robot_inertia: f64,
    /// Floor rolling-resistance coefficient of an omni-wheel, dimensionless.
    pub rolling_resistance: f64,
    /// Floor scrub damping of an omni-wheel's rollers, N·m·s/rad (at the wheel shaft).
    pub floor_viscous: f64,
    /// Standard gravity g, m/s².
    pub gravity: f64,
    /// Encoder counts per motor revolution (quadrature edges).
    pub encoder_counts: f64,
    /// Standard deviation of the current sensor's noise, A.
    pub current_noise: f64,
    /// The current sensor's ADC step, A.
    pub current_step: f64,
}

/// The constants of one contact mode, reduced to the wheel shaft.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Load {
    /// Total inertia J at the wheel shaft, kg·m².
    pub inertia: f64,
    /// Total viscous friction b at the wheel shaft, N·m·s/rad.
    pub viscous: f64,
    /// Total Coulomb friction c at the wheel shaft, N·m.
    pub coulomb: f64,
}

impl DriveParams {
    /// The default robot (see `docs/robot.md`, "Constants").
    pub fn critterbot_like() -> Self {
        Self {
            supply_voltage: 12.0,
            resistance: 3.0,
            inductance: 2.0e-3,
            torque_constant: 0.04,
            back_emf_constant: 0.04,
            rotor_inertia: 2.0e-5,
            motor_viscous: 1.0e-6,
            motor_coulomb: 4.0e-3,
            gear_ratio: 9.0,
            wheel_inertia: 1.9e-4,
            wheel_radius: 0.05,
            robot_mass: 7.0,
            robot_radius: 0.2,
            robot_inertia: 0.14,
            rolling_resistance: 0.03,
            floor_viscous: 0.01,
            gravity: 9.81,
            encoder_counts: 256.0,
            current_noise: 0.05,
            current_step: 10.0 / 512.0,
        }
    }

    /// J, b and c at the wheel shaft in `contact`.
    ///
    /// Spinning in place, each wheel's contact point moves at r_w·ω along the
    /// body circle of radius R_b, so the robot turns at Ω = (r_w/R_b)·ω and a
    /// third of I_b appears at each wheel as (I_b/3)·(r_w/R_b)². The floor's
    /// rolling resistance is the coefficient times a third of the robot's
    /// weight, at radius r_w.
    pub fn load(&self, contact: Contact) -> Load {
        let g2 = self.gear_ratio * self.gear_ratio;
        let own = Load {
            inertia: g2 * self.rotor_inertia + self.wheel_inertia,
            viscous: g2 * self.motor_viscous,
            coulomb: self.gear_ratio * self.motor_coulomb,
        };
        match contact {
            Contact::Suspended => own,
            Contact::Ground => {
                let ratio = self.wheel_radius / self.robot_radius;
                Load {
                    inertia: own.inertia + self.robot_inertia / 3.0 * ratio * ratio,
                    viscous: own.viscous + self.floor_viscous,
                    coulomb: own.coulomb
                        + self.rolling_resistance * self.robot_mass * self.gravity / 3.0
                            * self.wheel_radius,
                }
            }
        }
    }

    /// The stall current V_s/R, A: the most a wheel starting from rest (or
    /// driven in its direction of motion) can draw.
    pub fn stall_current(&self) -> f64 {
        self.supply_voltage / self.resistance
    }

    /// The no-load wheel speed at full voltage without friction, V_s/(k_e·G), rad/s.
    pub fn no_load_speed(&self) -> f64 {
        self.supply_voltage / (self.back_emf_constant * self.gear_ratio)
    }

    /// The steady-state wheel speed under constant voltage `v` with Coulomb
    /// friction ignored: ω = G·k_t·V / ((G·k_t)(G·k_e) + R·b), rad/s.
    pub fn free_steady_speed(&self, v: f64, contact: Contact) -> f64 {
        let gk_t = self.gear_ratio * self.torque_constant;
        let gk_e = self.gear_ratio * self.back_emf_constant;
        gk_t * v / (gk_t * gk_e + self.resistance * self.load(contact).viscous)
    }
}

/// The per-fine-step coefficients of one contact mode, in `R`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stepper<R> {
    /// dt/L.
    pub dt_over_l: R,
    /// 1 + dt·R/L.
    pub denominator: R,
    /// k_e·G.
    pub emf: R,
    /// G·k_t.
    pub torque: R,
    /// dt/J.
    pub dt_over_j: R,
    /// b.
    pub viscous: R,
    /// (dt/J)·c.
    pub friction_impulse: R,
}

/// The continuous state of one drive train.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct DriveState<R> {
    /// Armature current i, A.
    pub current: R,
    /// Wheel speed ω, rad/s.
    pub speed: R,
}

impl<R: Real> Stepper<R> {
    /// The coefficients for `params` in `contact` with fine step `dt` seconds.
    pub fn new(params: &DriveParams, contact: Contact, dt: f64) -> Self {
        let load = params.load(contact);
        Self {
            dt_over_l: R::from_f64(dt / params.inductance),
            denominator: R::from_f64(1.0 + dt * params.resistance / params.inductance),
            emf: R::from_f64(params.back_emf_constant * params.gear_ratio),
            torque: R::from_f64(params.gear_ratio * params.torque_constant),
            dt_over_j: R::from_f64(dt / load.inertia),
            viscous: R::from_f64(load.viscous),
            friction_impulse: R::from_f64(dt / load.inertia * load.coulomb),
        }
    }

    /// One fine step under terminal voltage `v` (the module's equations).
    #[inline]
    pub fn step(&self, s: DriveState<R>, v: R) -> DriveState<R> {
        let current = (s.current + self.dt_over_l * (v - self.emf * s.speed)) / self.denominator;
        let w1 = s.speed + self.dt_over_j * (self.torque * current - self.viscous * s.speed);
        let f = self.friction_impulse;
        let speed = if w1 > f {
            w1 - f
        } else if w1 < -f {
            w1 + f
        } else {
            R::ZERO
        };
        DriveState { current, speed }
    }
}
