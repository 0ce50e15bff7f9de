//! Robot env traces of the reference's own robot, written as a producer
//! would (`docs/trace-format.md`, kind `env`, the robot): each step's
//! observation and hidden state before and after, the command, the current
//! sensor's draw and the contact. Shared by `robot_env.rs`, `schema.rs`
//! and the malformed cases.

use acrl_crosscheck::writer::Line;
use acrl_envs::robot::{Contact, Robot, RobotConfig};
use acrl_envs::{Environment, StepContext};
use acrl_reference::Real;

/// How a trace is recorded.
#[derive(Clone, Copy, Debug)]
pub struct Recording {
    /// The header's `env`: `"robot"`, `"acrl/Robot-v0"`, `"acrl/Robot-f32-v0"`.
    pub env: &'static str,
    /// The control cycle, ms.
    pub cycle_ms: u32,
    /// The contact of the first step (the header's).
    pub contact: Contact,
    /// Put the robot on the ground before this step (each later step says
    /// `contact` explicitly).
    pub ground_at: Option<u64>,
    /// Steps.
    pub steps: u64,
}

impl Recording {
    /// 40 cycles of 10 ms, suspended, put on the ground at step 20.
    pub fn transition(env: &'static str) -> Self {
        Self {
            env,
            cycle_ms: 10,
            contact: Contact::Suspended,
            ground_at: Some(20),
            steps: 40,
        }
    }
}

fn contact_name(c: Contact) -> &'static str {
    c.name()
}

/// The trace, in precision `R`: commands cycling through a ramp, full
/// command, beyond the bound and reverse, episodes ending at the target
/// speed (then the robot is at rest again).
pub fn record<R: Real>(rec: Recording) -> String {
    let mut robot =
        Robot::<R>::new(RobotConfig::new(rec.cycle_ms, rec.contact)).expect("a valid robot");
    let params = Line::new()
        .int("cycle_ms", u64::from(rec.cycle_ms))
        .str("contact", contact_name(rec.contact));
    let mut text = Line::new()
        .str("format", "acrl-trace")
        .int("version", 1)
        .str("kind", "env")
        .str("producer", "crosscheck/tests/robot_trace")
        .str("precision", R::NAME)
        .str("env", rec.env)
        .object("params", params)
        .finish()
        .expect("a finite header");
    let commands = [35.0, 70.0, 100.0, 140.0, -60.0, 0.0, 55.0];
    for t in 0..rec.steps {
        if rec.ground_at == Some(t) {
            robot.set_contact(Contact::Ground);
        }
        let ctx = StepContext {
            seed: 7,
            run: 2,
            step: t as u32,
        };
        let obs = robot.observation().to_vec();
        let (drive, phase) = robot.full_state();
        let z = Robot::<R>::noise_draw(ctx);
        let a = R::from_f64(commands[t as usize % commands.len()]);
        let o = robot.step(a, ctx);
        let (next, next_phase) = robot.full_state();
        let mut line = Line::new()
            .int("t", t)
            .nums("obs", &obs)
            .nums("state", &[drive.current, drive.speed, phase])
            .num("a", a)
            .num("noise", z)
            .num("r", o.reward)
            .nums("obs_next", robot.observation())
            .nums("state_next", &[next.current, next.speed, next_phase])
            .bool("terminal", o.terminal);
        if rec.ground_at.is_some_and(|g| t >= g) {
            line = line.str("contact", contact_name(robot.contact()));
        }
        text.push_str(&line.finish().expect("finite values"));
        if o.terminal || o.truncated {
            robot.reset();
        }
    }
    text
}
