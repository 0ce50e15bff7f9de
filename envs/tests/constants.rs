//! The environments' constants and boundary states, each expectation taken
//! from outside the code under test: the robot's defaults from the table
//! in `docs/robot.md` (and that table's derived quantities recomputed from
//! its own constants), the dynamics' steps from the equations written out
//! here, and every comparison in the dynamics tried exactly at its boundary.

use acrl_envs::robot::{Contact, DriveParams};
use acrl_envs::{Environment, MountainCar, Pendulum, StepContext};

fn robot_md() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/robot.md"))
        .expect("docs/robot.md")
}

/// A number as docs/robot.md writes it: `3.0`, `2.0 × 10⁻⁵`, `10/512 ≈
/// 0.0195` (the exact form before `≈`), `1.81 × 10⁻³ kg·m²` (units after).
fn parse_number(text: &str) -> f64 {
    let text = text.split('≈').next().unwrap().trim();
    let text = text.split(' ').collect::<Vec<_>>();
    let mantissa = |s: &str| -> f64 {
        match s.split_once('/') {
            Some((a, b)) => a.parse::<f64>().unwrap() / b.parse::<f64>().unwrap(),
            None => s.replace(',', "").parse().unwrap(),
        }
    };
    let m = mantissa(text[0]);
    if text.len() >= 3 && text[1] == "×" && text[2].starts_with("10") {
        let sup: String = text[2]["10".len()..]
            .chars()
            .map(|c| match c {
                '⁻' => '-',
                '⁰' => '0',
                '¹' => '1',
                '²' => '2',
                '³' => '3',
                '⁴' => '4',
                '⁵' => '5',
                '⁶' => '6',
                '⁷' => '7',
                '⁸' => '8',
                '⁹' => '9',
                c => panic!("`{c}` in an exponent"),
            })
            .collect();
        m * 10f64.powi(sup.parse().unwrap())
    } else {
        m
    }
}

/// The rows of the "constant | value | unit" table: (constant, value, unit).
fn constants_table(md: &str) -> Vec<(String, f64, String)> {
    let start = md
        .find("| constant | value | unit |")
        .expect("docs/robot.md has its constants table");
    md[start..]
        .lines()
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .map(|l| {
            let cells: Vec<&str> = l.trim_matches('|').split('|').map(str::trim).collect();
            (
                cells[0].to_string(),
                parse_number(cells[1]),
                cells[2].to_string(),
            )
        })
        .collect()
}

#[test]
fn the_robots_default_constants_are_the_documented_ones() {
    let p = DriveParams::critterbot_like();
    let rows = constants_table(&robot_md());
    // The table's row (by its symbol), its unit's factor to SI, the field.
    let fields: [(&str, f64, f64); 20] = [
        ("V_s", 1.0, p.supply_voltage),
        ("resistance R", 1.0, p.resistance),
        ("inductance L", 1e-3, p.inductance),
        ("k_t", 1.0, p.torque_constant),
        ("k_e", 1.0, p.back_emf_constant),
        ("J_rotor", 1.0, p.rotor_inertia),
        ("b_motor", 1.0, p.motor_viscous),
        ("c_motor", 1.0, p.motor_coulomb),
        ("ratio G", 1.0, p.gear_ratio),
        ("J_wheel", 1.0, p.wheel_inertia),
        ("r_w", 1.0, p.wheel_radius),
        ("mass m", 1.0, p.robot_mass),
        ("R_b", 1.0, p.robot_radius),
        ("I_b", 1.0, p.robot_inertia),
        ("c_rr", 1.0, p.rolling_resistance),
        ("b_floor", 1.0, p.floor_viscous),
        ("gravity g", 1.0, p.gravity),
        ("encoder", 1.0, p.encoder_counts),
        ("current noise", 1.0, p.current_noise),
        ("ADC step", 1.0, p.current_step),
    ];
    for (symbol, unit, value) in fields {
        let row = rows
            .iter()
            .find(|(name, ..)| name.contains(symbol))
            .unwrap_or_else(|| panic!("docs/robot.md has no row for {symbol}: {rows:?}"));
        let documented = row.1 * unit;
        assert_eq!(
            value.to_bits(),
            documented.to_bits(),
            "{symbol}: the code has {value}, docs/robot.md says {} {}",
            row.1,
            row.2
        );
    }
}

/// `docs/robot.md`'s derived table, row `name`: the suspended and ground values.
fn derived(md: &str, name: &str) -> (f64, f64) {
    let line = md
        .lines()
        .find(|l| l.starts_with(&format!("| {name}")))
        .unwrap_or_else(|| panic!("docs/robot.md has no derived row `{name}`"));
    let cells: Vec<&str> = line.trim_matches('|').split('|').map(str::trim).collect();
    (parse_number(cells[1]), parse_number(cells[2]))
}

/// Equal to the documented `doc` at the precision it is printed with.
fn as_printed(value: f64, doc: f64, digits: i32) {
    let tol = 0.5 * 10f64.powi(doc.abs().log10().floor() as i32 - (digits - 1)) * 1.0001;
    assert!(
        (value - doc).abs() <= tol,
        "{value} is not {doc} to {digits} digits"
    );
}

#[test]
fn the_documented_derived_quantities_follow_from_the_documented_constants() {
    // Recomputed here from the table's constants, as docs/robot.md derives
    // them: J = G²·J_rotor + J_wheel (+ I_b·(r_w/R_b)²/3 on the ground),
    // b = G²·b_motor (+ b_floor), c = G·c_motor (+ c_rr·m·g·r_w/3).
    let md = robot_md();
    let v = |sym: &str| {
        constants_table(&md)
            .into_iter()
            .find(|(n, ..)| n.contains(sym))
            .unwrap()
            .1
    };
    let (g, jr, jw, ib, rw, rb) = (
        v("ratio G"),
        v("J_rotor"),
        v("J_wheel"),
        v("I_b"),
        v("r_w"),
        v("R_b"),
    );
    let j = [
        g * g * jr + jw,
        g * g * jr + jw + ib * (rw / rb).powi(2) / 3.0,
    ];
    let b = [g * g * v("b_motor"), g * g * v("b_motor") + v("b_floor")];
    let c = [
        g * v("c_motor"),
        g * v("c_motor") + v("c_rr") * v("mass m") * v("gravity g") * rw / 3.0,
    ];
    let (j_doc, b_doc, c_doc) = (
        derived(&md, "inertia J"),
        derived(&md, "viscous b"),
        derived(&md, "Coulomb c"),
    );
    for (i, doc) in [(0, j_doc.0), (1, j_doc.1)] {
        as_printed(j[i], doc, 3);
    }
    for (i, doc) in [(0, b_doc.0), (1, b_doc.1)] {
        as_printed(b[i], doc, 2);
    }
    for (i, doc) in [(0, c_doc.0), (1, c_doc.1)] {
        as_printed(c[i], doc, 2);
    }
    // And the code's reduction to the wheel shaft is the same.
    let p = DriveParams::critterbot_like();
    for (i, contact) in [Contact::Suspended, Contact::Ground]
        .into_iter()
        .enumerate()
    {
        let load = p.load(contact);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
        assert!(close(load.inertia, j[i]), "{contact:?} J {}", load.inertia);
        assert!(close(load.viscous, b[i]), "{contact:?} b {}", load.viscous);
        assert!(close(load.coulomb, c[i]), "{contact:?} c {}", load.coulomb);
    }
    // The mechanical time constant J·R/((G·k)² + R·b), in ms.
    let (r, k) = (v("resistance R"), v("k_t"));
    let tau_doc = derived(&md, "mechanical time constant");
    for (i, doc) in [(0, tau_doc.0), (1, tau_doc.1)] {
        let tau_ms = 1e3 * j[i] * r / ((g * k).powi(2) + r * b[i]);
        as_printed(tau_ms, doc, 2);
    }
}

/// The mountain car's step as its module documents it, in f64 with std's
/// cosine: v ← clip((v + 0.001·a) − 0.0025·cos(3p), ±0.07); p ← p + v; v ← 0
/// if p < −1.2; p ← clip(p, −1.2, 0.6).
fn mountain_car_step(p: f64, v: f64, a: f64) -> (f64, f64) {
    let a = a.clamp(-1.0, 1.0);
    let v = ((v + 0.001 * a) - 0.0025 * (3.0 * p).cos()).clamp(-0.07, 0.07);
    let p = p + v;
    let v = if p < -1.2 { 0.0 } else { v };
    (p.clamp(-1.2, 0.6), v)
}

#[test]
fn a_mountain_car_step_follows_the_documented_equations() {
    for &(p, v, a) in &[
        (-0.5, 0.0, 1.0),
        (-0.5, 0.0, -1.0),
        (0.3, 0.05, 0.25),
        (-1.0, -0.03, 3.0),
        (0.55, 0.069, 1.0),
    ] {
        let [p1, v1] = MountainCar::<f64>::dynamics([p, v], a);
        let (p2, v2) = mountain_car_step(p, v, a);
        // The code's cosine is its own deterministic one: a few ulps apart
        // at most, where a wrong constant moves v by 10⁻⁴·cos.
        assert!(
            (p1 - p2).abs() < 1e-15 && (v1 - v2).abs() < 1e-15,
            "{p},{v},{a}: {p1},{v1} vs {p2},{v2}"
        );
    }
}

/// A position p with p − 0.07 = −1.2 exactly in f64 (searched in ulps).
fn lands_exactly_on_the_wall() -> f64 {
    let mut p: f64 = -1.2 + 0.07;
    for _ in 0..64 {
        match (p - 0.07).total_cmp(&-1.2) {
            std::cmp::Ordering::Equal => return p,
            std::cmp::Ordering::Less => p = f64::from_bits(p.to_bits() - 1),
            std::cmp::Ordering::Greater => p = f64::from_bits(p.to_bits() + 1),
        }
    }
    panic!("no p lands on −1.2");
}

#[test]
fn the_mountain_cars_comparisons_hold_exactly_at_their_boundaries() {
    // A car driven left hard enough that its speed is clipped to −0.07
    // exactly (the speed before the clip is below it: v + 0.001·a ≤ −0.081,
    // −0.0025·cos(3p) ≤ 0.0025), landing exactly on p = −1.2: not past the
    // wall (`p < −1.2` is false), so its speed is kept, as RLPark's `<` does.
    let p = lands_exactly_on_the_wall();
    let [p1, v1] = MountainCar::<f64>::dynamics([p, -0.08], -1.0);
    assert_eq!((p1, v1), (-1.2, -0.07));
    // One ulp further right and it would not reach the wall; one ulp left and
    // it is past it: the speed is zeroed.
    let [p2, v2] = MountainCar::<f64>::dynamics([f64::from_bits(p.to_bits() + 1), -0.08], -1.0);
    assert_eq!((p2, v2), (-1.2, 0.0));
    // The speed clip holds exactly at +0.07 too.
    let [_, v3] = MountainCar::<f64>::dynamics([0.0, 0.08], 1.0);
    assert_eq!(v3, 0.07);
    // The goal is p ≥ 0.6: exactly 0.6 is the goal, the float below it not.
    assert!(MountainCar::<f64>::at_goal([0.6, 0.0]));
    assert!(!MountainCar::<f64>::at_goal([
        f64::from_bits(0.6f64.to_bits() - 1),
        0.0
    ]));
}

/// The pendulum's step as its module documents it (RLPark's), in f64 with
/// std's sine: ω ← clip(ω + (−0.01·ω + 9.8·sin θ) + clip(u, ±2), ±(π/4)/0.01);
/// θ ← θ + 0.01·ω, wrapped into [−π, π).
fn pendulum_step(theta: f64, omega: f64, u: f64) -> (f64, f64) {
    let max_v = std::f64::consts::FRAC_PI_4 / 0.01;
    let u = u.clamp(-2.0, 2.0);
    let omega = (omega + ((-0.01 * omega + 9.8 * theta.sin()) + u)).clamp(-max_v, max_v);
    let mut theta = theta + omega * 0.01;
    if theta >= std::f64::consts::PI {
        theta -= std::f64::consts::TAU;
    }
    if theta < -std::f64::consts::PI {
        theta += std::f64::consts::TAU;
    }
    (theta, omega)
}

#[test]
fn a_pendulum_step_follows_the_documented_equations() {
    for &(theta, omega, u) in &[
        (std::f64::consts::FRAC_PI_2, 0.0, 0.0),
        (1.0, 3.0, 2.0),
        (-2.5, -10.0, -5.0),
        (0.1, 50.0, 1.5),
        (3.1, 20.0, 0.5),
    ] {
        let [t1, w1] = Pendulum::<f64>::dynamics([theta, omega], u);
        let (t2, w2) = pendulum_step(theta, omega, u);
        assert!(
            (t1 - t2).abs() < 1e-13 && (w1 - w2).abs() < 1e-12,
            "{theta},{omega},{u}: {t1},{w1} vs {t2},{w2}"
        );
    }
}

#[test]
fn the_pendulums_wrap_and_clip_hold_exactly_at_their_boundaries() {
    let pi = std::f64::consts::PI;
    let max_v = Pendulum::<f64>::max_velocity();
    // Spinning so fast that ω is clipped to its bound exactly, from a θ that
    // lands exactly on π: π is outside [−π, π), so it wraps to −π.
    let step = max_v * 0.01;
    let mut theta = pi - step;
    while theta + step < pi {
        theta = f64::from_bits(theta.to_bits() + 1);
    }
    while theta + step > pi {
        theta = f64::from_bits(theta.to_bits() - 1);
    }
    assert_eq!(theta + step, pi, "a θ that lands on π");
    let [t1, w1] = Pendulum::<f64>::dynamics([theta, 1e4], 0.0);
    assert_eq!(w1, max_v, "the velocity clip, exactly at its bound");
    assert_eq!(t1, pi - std::f64::consts::TAU, "θ = π wraps to −π");
    // Spinning the other way onto −π exactly: −π is inside, it stays.
    let [t2, w2] = Pendulum::<f64>::dynamics([-theta, -1e4], 0.0);
    assert_eq!(w2, -max_v);
    assert_eq!(t2, -pi, "θ = −π is in [−π, π) and stays");
    // The torque clip at ±2 exactly: a torque of 2 and of 7 act the same.
    assert_eq!(
        Pendulum::<f64>::dynamics([1.0, 0.0], 2.0),
        Pendulum::<f64>::dynamics([1.0, 0.0], 7.0)
    );
}

/// The pendulum as the learning loop drives it, through
/// [`Environment::step`] (its own call of the integration, with the sin θ
/// the previous step kept): each step from the documented equations above,
/// its reward cos θ′ by std's cosine, and the paper's re-initialisation to
/// (π/2, 0) at every 1,000th step (counting from 0), whatever the action.
#[test]
fn the_pendulums_environment_step_follows_the_documented_equations() {
    let ctx = StepContext {
        seed: 0,
        run: 0,
        step: 0,
    };
    let mut env = Pendulum::<f64>::paper();
    let (mut theta, mut omega) = (0.0, 0.0);
    for t in 0..2_100u64 {
        if t == 10 || t == 1_500 {
            env.set_observation(&[-2.5, 7.0]).unwrap();
            (theta, omega) = (-2.5, 7.0);
        }
        // Actions inside and beyond the ±2 clip, of both signs.
        let u = ((t * 37) % 11) as f64 - 5.0;
        let out = env.step(u, ctx);
        (theta, omega) = if t % 1_000 == 0 {
            (std::f64::consts::FRAC_PI_2, 0.0)
        } else {
            pendulum_step(theta, omega, u)
        };
        let [t1, w1] = env.state();
        // A few ulps of the code's own sine per step, compounding; a doubled
        // friction moves ω by 0.01·|ω| (up to 0.8) in one step.
        assert!(
            (t1 - theta).abs() < 1e-9 && (w1 - omega).abs() < 1e-7,
            "step {t}: {t1},{w1} vs {theta},{omega}"
        );
        assert!((out.reward - theta.cos()).abs() < 1e-9, "step {t}: reward");
        assert!(
            !out.terminal && !out.truncated,
            "step {t}: a continuing task"
        );
        // Resynchronised on the code's state, so that the tolerance holds per
        // step rather than over a chaotic trajectory.
        (theta, omega) = (t1, w1);
    }
}
