//! Writing acrl-trace lines: numbers in round-trip form, keys in a fixed
//! order, so the same values always give the same bytes.
//!
//! An f64 is written in Rust's shortest round-trip form (plain between 1e-5
//! and 1e16, else with an exponent; an integral value keeps ".0"). An f32 is written in its own shortest
//! round-trip form when reading that decimal as an f64 and rounding to f32
//! gives the same bits back (what [`crate::reader`] does), else as the exact
//! value in f64 form; either way the reader gets the same bits.

use std::fmt::Write;

use acrl_reference::Real;
use acrl_reference::agent::AgentConfig;

/// `x` in a form that reads back to the same bits through an f64 parse
/// (then, for f32, rounding to f32). `None` for a non-finite `x`, which JSON
/// cannot hold.
pub fn number<R: Real>(x: R) -> Option<String> {
    if !x.is_finite() {
        return None;
    }
    let wide = x.to_f64();
    if wide == 0.0 {
        return Some(
            if wide.is_sign_negative() {
                "-0.0"
            } else {
                "0.0"
            }
            .into(),
        );
    }
    let short = short_form(x, wide);
    if R::from_f64(short.parse::<f64>().ok()?).bits() == x.bits() {
        Some(short)
    } else {
        Some(short_form(wide, wide))
    }
}

fn short_form<T: std::fmt::Display + std::fmt::LowerExp>(x: T, wide: f64) -> String {
    let a = wide.abs();
    let mut s = if (1e-5..1e16).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    };
    // Integral values keep a decimal point ("1.0", not "1"), so that readers
    // in typed languages see a float.
    if !s.contains(['.', 'e']) {
        s.push_str(".0");
    }
    s
}

/// One JSON object, written field by field in the order given.
#[derive(Default)]
pub struct Line {
    text: String,
    /// Set when a non-finite number was given: the line must not be written.
    non_finite: Option<&'static str>,
}

impl Line {
    /// An empty object.
    pub fn new() -> Self {
        Self::default()
    }

    fn key(&mut self, key: &str) {
        self.text.push(if self.text.is_empty() { '{' } else { ',' });
        let _ = write!(self.text, "\"{key}\":");
    }

    /// A string (plain ASCII without quotes or backslashes, or JSON-escaped).
    pub fn str(mut self, key: &str, v: &str) -> Self {
        self.key(key);
        self.text
            .push_str(&serde_json::Value::String(v.to_owned()).to_string());
        self
    }

    /// An integer.
    pub fn int(mut self, key: &str, v: u64) -> Self {
        self.key(key);
        let _ = write!(self.text, "{v}");
        self
    }

    /// A boolean.
    pub fn bool(mut self, key: &str, v: bool) -> Self {
        self.key(key);
        self.text.push_str(if v { "true" } else { "false" });
        self
    }

    /// `null`.
    pub fn null(mut self, key: &str) -> Self {
        self.key(key);
        self.text.push_str("null");
        self
    }

    /// A number in round-trip form.
    pub fn num<R: Real>(mut self, key: &'static str, v: R) -> Self {
        self.key(key);
        match number(v) {
            Some(s) => self.text.push_str(&s),
            None => {
                self.non_finite.get_or_insert(key);
                self.text.push_str("null");
            }
        }
        self
    }

    /// An array of numbers.
    pub fn nums<R: Real>(mut self, key: &'static str, v: &[R]) -> Self {
        self.key(key);
        self.text.push('[');
        for (k, &x) in v.iter().enumerate() {
            if k > 0 {
                self.text.push(',');
            }
            match number(x) {
                Some(s) => self.text.push_str(&s),
                None => {
                    self.non_finite.get_or_insert(key);
                    self.text.push_str("null");
                }
            }
        }
        self.text.push(']');
        self
    }

    /// An array of feature indices.
    pub fn indices(mut self, key: &str, v: &[u32]) -> Self {
        self.key(key);
        self.text.push('[');
        for (k, i) in v.iter().enumerate() {
            if k > 0 {
                self.text.push(',');
            }
            let _ = write!(self.text, "{i}");
        }
        self.text.push(']');
        self
    }

    /// A nested object, already built.
    pub fn object(mut self, key: &str, v: Line) -> Self {
        self.non_finite = self.non_finite.or(v.non_finite);
        self.key(key);
        self.text.push_str(&v.text);
        if v.text.is_empty() {
            self.text.push('{');
        }
        self.text.push('}');
        self
    }

    /// The line with its newline, or the first key holding a non-finite number.
    pub fn finish(mut self) -> Result<String, String> {
        if let Some(key) = self.non_finite {
            return Err(format!("field `{key}` is not finite"));
        }
        if self.text.is_empty() {
            self.text.push('{');
        }
        self.text.push_str("}\n");
        Ok(self.text)
    }
}

/// The header of an agent trace of configuration `c` by `producer`
/// (precision `R`), every field the reader takes stated; callers may add
/// their own before [`Line::finish`].
pub fn agent_header<R: Real>(c: &AgentConfig<R>, producer: &str) -> Line {
    Line::new()
        .str("format", "acrl-trace")
        .int("version", 1)
        .str("kind", "agent")
        .str("producer", producer)
        .str("precision", R::NAME)
        .str("algorithm", c.algorithm.name())
        .str("sigma_scaling", c.sigma_scaling.name())
        .str("setting", c.setting.name())
        .num("gamma", c.gamma)
        .num("lambda", c.lambda)
        .num("alpha_v", c.alpha_v)
        .num("alpha_u", c.alpha_u)
        .num("alpha_r", c.alpha_r)
        .num("alpha_w", c.alpha_w)
        .int("n_features", c.n_features as u64)
        .object(
            "policy",
            Line::new()
                .num("mean_offset", c.policy.mean_offset)
                .num("sigma_scale", c.policy.sigma_scale)
                .num("sigma_epsilon", c.policy.sigma_epsilon)
                .num("sigma_min", c.policy.sigma_min),
        )
        .num("trace_threshold", c.trace_threshold)
        .object("initial", Line::new().num("r_bar", c.r_bar0))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read_back<R: Real>(s: &str) -> R {
        let v: serde_json::Value = serde_json::from_str(s).unwrap();
        R::from_f64(v.as_f64().unwrap())
    }

    #[test]
    fn numbers_read_back_to_the_same_bits() {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..200_000 {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let d = f64::from_bits(state);
            let f = f32::from_bits((state >> 32) as u32);
            if d.is_finite() {
                assert_eq!(
                    read_back::<f64>(&number(d).unwrap()).to_bits(),
                    d.to_bits(),
                    "{d:e}"
                );
            }
            if f.is_finite() {
                assert_eq!(
                    read_back::<f32>(&number(f).unwrap()).to_bits(),
                    f.to_bits(),
                    "{f:e}"
                );
            }
        }
        for x in [0.1f32, 1.0, -0.0, 1e-45, f32::MAX, f32::MIN_POSITIVE] {
            assert_eq!(read_back::<f32>(&number(x).unwrap()).to_bits(), x.to_bits());
        }
        assert_eq!(number(1e-300f64).unwrap(), "1e-300");
        assert_eq!(number(0.5f64).unwrap(), "0.5");
        assert_eq!(number(1.0f32).unwrap(), "1.0");
        assert_eq!(number(-3e15f64).unwrap(), "-3000000000000000.0");
        assert_eq!(number(f64::NAN), None);
    }

    #[test]
    fn lines_keep_their_key_order_and_refuse_non_finite_numbers() {
        let l = Line::new()
            .int("t", 3)
            .indices("x", &[1, 2])
            .num("a", 0.25f64)
            .null("x_next");
        assert_eq!(
            l.finish().unwrap(),
            "{\"t\":3,\"x\":[1,2],\"a\":0.25,\"x_next\":null}\n"
        );
        assert!(
            Line::new()
                .num("v", f64::INFINITY)
                .finish()
                .unwrap_err()
                .contains("`v`")
        );
    }
}
