//! The streaming trace reader: one JSON object per line, read with a reused
//! buffer, so memory stays flat however long the trace is. Every error names
//! the file and the 1-based line ([`TraceError`]); nothing here panics on any
//! input bytes.

use std::io::BufRead;

use serde_json::{Map, Value};

use crate::names::{self, Names};

/// The longest line the reader accepts (a step of the robot's 50,001-feature
/// agent is a few kilobytes).
pub const MAX_LINE_BYTES: usize = 16 << 20;

/// A malformed trace: where, and what is wrong.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TraceError {
    /// The file as given on the command line.
    pub file: String,
    /// The 1-based line, or 0 when the error is about the file as a whole.
    pub line: usize,
    /// What is wrong, starting with the field when there is one:
    /// ``field `a`: expected a number, got "x"``.
    pub reason: String,
}

impl std::fmt::Display for TraceError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.line == 0 {
            write!(f, "{}: {}", self.file, self.reason)
        } else {
            write!(f, "{}:{}: {}", self.file, self.line, self.reason)
        }
    }
}

impl std::error::Error for TraceError {}

/// One line's object with its 1-based line number.
pub type NumberedObject = (usize, Map<String, Value>);

/// Reads a trace line by line.
pub struct LineReader<B> {
    inner: B,
    file: String,
    line: usize,
    buf: Vec<u8>,
    /// A blank line seen and not yet followed by content (allowed only at the end).
    pending_blank: Option<usize>,
    /// The names a line may carry, once [`LineReader::accept_only`] set them.
    names: Option<&'static Names>,
}

impl<B: BufRead> LineReader<B> {
    /// A reader of `inner`, whose errors name `file`.
    pub fn new(file: &str, inner: B) -> Self {
        Self {
            inner,
            file: file.to_owned(),
            line: 0,
            buf: Vec::new(),
            pending_blank: None,
            names: None,
        }
    }

    /// From the next line on, refuses a line with a key that `names` does
    /// not accept ([`crate::names`]): set after the header, with the step
    /// lines' vocabulary.
    pub fn accept_only(&mut self, names: &'static Names) {
        self.names = Some(names);
    }

    /// The file name errors carry.
    pub fn file(&self) -> &str {
        &self.file
    }

    /// The line number of the object last returned.
    pub fn line(&self) -> usize {
        self.line
    }

    /// An error at `line` of this file.
    pub fn error_at(&self, line: usize, reason: impl Into<String>) -> TraceError {
        TraceError {
            file: self.file.clone(),
            line,
            reason: reason.into(),
        }
    }

    /// The next line's object, or `None` at the end of the file. Blank lines
    /// are allowed only at the end; a last line without a newline is
    /// accepted when it is complete JSON.
    pub fn next_object(&mut self) -> Result<Option<NumberedObject>, TraceError> {
        loop {
            self.buf.clear();
            let limit = MAX_LINE_BYTES as u64 + 1;
            let n = std::io::Read::take(&mut self.inner, limit)
                .read_until(b'\n', &mut self.buf)
                .map_err(|e| self.error_at(self.line + 1, format!("read error: {e}")))?;
            if n == 0 {
                return Ok(None);
            }
            self.line += 1;
            let terminated = self.buf.last() == Some(&b'\n');
            if !terminated && self.buf.len() > MAX_LINE_BYTES {
                return Err(self.error_at(
                    self.line,
                    format!("line longer than {} MiB", MAX_LINE_BYTES >> 20),
                ));
            }
            let mut bytes: &[u8] = &self.buf;
            if terminated {
                bytes = &bytes[..bytes.len() - 1];
                if bytes.last() == Some(&b'\r') {
                    bytes = &bytes[..bytes.len() - 1];
                }
            }
            let text = match std::str::from_utf8(bytes) {
                Ok(t) => t,
                Err(e) => {
                    return Err(self.error_at(
                        self.line,
                        format!("not valid UTF-8 (byte {} of the line)", e.valid_up_to() + 1),
                    ));
                }
            };
            // A byte-order mark (some Windows editors and .NET writers add
            // one) is not JSON, but it is not the producer's error either.
            let text = if self.line == 1 {
                text.strip_prefix('\u{feff}').unwrap_or(text)
            } else {
                text
            };
            if text.trim().is_empty() {
                self.pending_blank.get_or_insert(self.line);
                continue;
            }
            if let Some(blank) = self.pending_blank {
                return Err(self.error_at(
                    blank,
                    "empty line (JSON Lines has one object on every line)",
                ));
            }
            let value: Value = match serde_json::from_str(text) {
                Ok(v) => v,
                Err(e) => return Err(self.error_at(self.line, json_reason(text, &e, terminated))),
            };
            return match value {
                Value::Object(map) => {
                    if let Some(names) = self.names {
                        names.check(&Fields::new(&map, &self.file, self.line))?;
                    }
                    Ok(Some((self.line, map)))
                }
                other => Err(self.error_at(
                    self.line,
                    format!("expected a JSON object, got {}", describe(&other)),
                )),
            };
        }
    }
}

/// A readable reason for a JSON syntax error on one line.
fn json_reason(text: &str, e: &serde_json::Error, terminated: bool) -> String {
    let full = e.to_string();
    let msg = full
        .rsplit_once(" at line ")
        .map_or(full.as_str(), |(m, _)| m);
    let at = format!("{msg} at column {}", e.column());
    if let Some(token) = non_finite_token(text) {
        return format!(
            "`{token}` is not a JSON number (JSON has no NaN or Infinity: a non-finite value \
             cannot be compared; omit the field or stop the trace before it): {at}"
        );
    }
    if !terminated && e.is_eof() {
        return format!(
            "truncated last line (no newline at the end of the file, and the line is \
             incomplete JSON): {at}"
        );
    }
    if !terminated {
        return format!("invalid JSON on the last line (no newline at the end of the file): {at}");
    }
    format!("invalid JSON: {at}")
}

/// `NaN`, `Infinity` or `-Infinity` outside string literals, if present.
fn non_finite_token(text: &str) -> Option<&'static str> {
    let bytes = text.as_bytes();
    let mut in_string = false;
    let mut i = 0;
    while i < bytes.len() {
        let b = bytes[i];
        if in_string {
            match b {
                b'\\' => i += 1,
                b'"' => in_string = false,
                _ => {}
            }
        } else if b == b'"' {
            in_string = true;
        } else {
            let rest = &bytes[i..];
            for token in ["-Infinity", "Infinity", "NaN", "-NaN", "inf", "-inf", "nan"] {
                let end_ok = rest
                    .get(token.len())
                    .is_none_or(|c| !c.is_ascii_alphanumeric());
                if rest.starts_with(token.as_bytes()) && end_ok {
                    return Some(token);
                }
            }
        }
        i += 1;
    }
    None
}

/// `v` as a non-negative integer: a JSON number with no fractional part,
/// however it is written (`5`, `5.0`, `5e0`: JSON and JSON Schema do not
/// tell them apart), up to 2⁵³ when written with a fraction or exponent
/// (beyond it an f64 is not an exact integer).
pub fn as_count(v: &Value) -> Option<u64> {
    v.as_u64().or_else(|| {
        let x = v.as_f64()?;
        (x >= 0.0 && x.fract() == 0.0 && x <= 9_007_199_254_740_992.0).then_some(x as u64)
    })
}

/// A short description of a JSON value for error messages: `"x"`, `null`,
/// `an array`, `1.5`.
pub fn describe(v: &Value) -> String {
    match v {
        Value::Null => "null".into(),
        Value::Bool(b) => b.to_string(),
        Value::Number(n) => n.to_string(),
        Value::String(s) => describe_str(s),
        Value::Array(a) => format!("an array of {}", a.len()),
        Value::Object(_) => "an object".into(),
    }
}

/// A string value for a message: quoted, cut to 40 characters (`"abc"…`).
pub fn describe_str(s: &str) -> String {
    let short: String = s.chars().take(40).collect();
    if short.len() < s.len() {
        format!("{short:?}…")
    } else {
        format!("{short:?}")
    }
}

/// Typed access to one line's fields, with errors that name the file, line
/// and field.
pub struct Fields<'a> {
    map: &'a Map<String, Value>,
    file: &'a str,
    line: usize,
    prefix: &'a str,
}

impl<'a> Fields<'a> {
    /// The fields of `map`, read from `file` at `line`.
    pub fn new(map: &'a Map<String, Value>, file: &'a str, line: usize) -> Self {
        Self {
            map,
            file,
            line,
            prefix: "",
        }
    }

    /// The fields of a nested object (`policy`), named `prefix.key` in errors.
    pub fn nested(&self, map: &'a Map<String, Value>, prefix: &'a str) -> Self {
        Self {
            map,
            file: self.file,
            line: self.line,
            prefix,
        }
    }

    /// The line these fields come from.
    pub fn line(&self) -> usize {
        self.line
    }

    /// An error about `key`.
    pub fn err(&self, key: &str, reason: impl std::fmt::Display) -> TraceError {
        let name = if self.prefix.is_empty() {
            key.to_owned()
        } else {
            format!("{}.{key}", self.prefix)
        };
        TraceError {
            file: self.file.to_owned(),
            line: self.line,
            reason: format!("field `{name}`: {reason}"),
        }
    }

    /// An error about the line as a whole.
    pub fn line_err(&self, reason: impl Into<String>) -> TraceError {
        TraceError {
            file: self.file.to_owned(),
            line: self.line,
            reason: reason.into(),
        }
    }

    /// The line's keys, in the reader's order (sorted).
    pub fn keys(&self) -> impl Iterator<Item = &'a str> + use<'a> {
        self.map.keys().map(String::as_str)
    }

    /// The raw value of `key`, if present.
    pub fn get(&self, key: &str) -> Option<&'a Value> {
        self.map.get(key)
    }

    fn required(&self, key: &str) -> Result<&'a Value, TraceError> {
        self.map.get(key).ok_or_else(|| self.err(key, "missing"))
    }

    fn expected(&self, key: &str, what: &str, got: &Value) -> TraceError {
        self.err(key, format!("expected {what}, got {}", describe(got)))
    }

    /// A required number.
    pub fn f64(&self, key: &str) -> Result<f64, TraceError> {
        let v = self.required(key)?;
        self.number(key, v)
    }

    /// An optional number (absent: `None`; `null` is an error).
    pub fn f64_opt(&self, key: &str) -> Result<Option<f64>, TraceError> {
        match self.map.get(key) {
            None => Ok(None),
            Some(Value::Null) => Err(self.err(
                key,
                "expected a number, got null (omit a value that is not reported)",
            )),
            Some(v) => self.number(key, v).map(Some),
        }
    }

    /// An optional number with a default.
    pub fn f64_or(&self, key: &str, default: f64) -> Result<f64, TraceError> {
        Ok(self.f64_opt(key)?.unwrap_or(default))
    }

    fn number(&self, key: &str, v: &Value) -> Result<f64, TraceError> {
        match v.as_f64() {
            Some(x) if x.is_finite() => Ok(x),
            Some(x) => Err(self.err(key, format!("{x} is not finite"))),
            None => Err(self.expected(key, "a number", v)),
        }
    }

    /// A required non-negative integer.
    pub fn u64(&self, key: &str) -> Result<u64, TraceError> {
        let v = self.required(key)?;
        as_count(v).ok_or_else(|| self.expected(key, "a non-negative integer", v))
    }

    /// An optional non-negative integer.
    pub fn u64_opt(&self, key: &str) -> Result<Option<u64>, TraceError> {
        match self.map.get(key) {
            None => Ok(None),
            Some(v) => as_count(v)
                .map(Some)
                .ok_or_else(|| self.expected(key, "a non-negative integer", v)),
        }
    }

    /// A required string.
    pub fn str(&self, key: &str) -> Result<&'a str, TraceError> {
        let v = self.required(key)?;
        v.as_str().ok_or_else(|| self.expected(key, "a string", v))
    }

    /// An optional string.
    pub fn str_opt(&self, key: &str) -> Result<Option<&'a str>, TraceError> {
        match self.map.get(key) {
            None => Ok(None),
            Some(v) => v
                .as_str()
                .map(Some)
                .ok_or_else(|| self.expected(key, "a string", v)),
        }
    }

    /// A required boolean.
    pub fn bool(&self, key: &str) -> Result<bool, TraceError> {
        let v = self.required(key)?;
        v.as_bool()
            .ok_or_else(|| self.expected(key, "true or false", v))
    }

    /// An optional boolean with a default.
    pub fn bool_or(&self, key: &str, default: bool) -> Result<bool, TraceError> {
        match self.map.get(key) {
            None => Ok(default),
            Some(v) => v
                .as_bool()
                .ok_or_else(|| self.expected(key, "true or false", v)),
        }
    }

    /// An optional object.
    pub fn object_opt(&self, key: &str) -> Result<Option<&'a Map<String, Value>>, TraceError> {
        match self.map.get(key) {
            None => Ok(None),
            Some(v) => v
                .as_object()
                .map(Some)
                .ok_or_else(|| self.expected(key, "an object", v)),
        }
    }

    /// A required array.
    pub fn array(&self, key: &str) -> Result<&'a [Value], TraceError> {
        let v = self.required(key)?;
        v.as_array()
            .map(Vec::as_slice)
            .ok_or_else(|| self.expected(key, "an array", v))
    }

    /// A required array of numbers, into `out` (cleared first).
    pub fn floats_into(&self, key: &str, out: &mut Vec<f64>) -> Result<(), TraceError> {
        out.clear();
        for (i, v) in self.array(key)?.iter().enumerate() {
            match v.as_f64() {
                Some(x) if x.is_finite() => out.push(x),
                _ => {
                    return Err(self.err(
                        key,
                        format!("entry {i}: expected a number, got {}", describe(v)),
                    ));
                }
            }
        }
        Ok(())
    }

    /// Feature indices at `key`: an array of integers in `0..n_features`, or
    /// `{"idx": [...], "val": [...]}` with every value 1 (real-valued
    /// features are refused: the reference takes binary features only). No
    /// index may repeat. Written into `out` (cleared first).
    pub fn indices_into(
        &self,
        key: &str,
        n_features: u64,
        out: &mut Vec<u32>,
    ) -> Result<(), TraceError> {
        out.clear();
        let v = self.required(key)?;
        let list = match v {
            Value::Array(a) => a.as_slice(),
            Value::Object(o) => {
                let inner = self.nested(o, key);
                names::SPARSE.check(&inner)?;
                let idx = inner.array("idx")?;
                let val = inner.array("val")?;
                if idx.len() != val.len() {
                    return Err(self.err(
                        key,
                        format!(
                            "`idx` has {} entries but `val` has {}",
                            idx.len(),
                            val.len()
                        ),
                    ));
                }
                if let Some((i, bad)) = val
                    .iter()
                    .enumerate()
                    .find(|(_, x)| x.as_f64() != Some(1.0))
                {
                    return Err(self.err(
                        key,
                        format!(
                            "real-valued features are not supported yet (val[{i}] = {}): the \
                             reference takes binary features; give the active indices, or \
                             {{\"idx\", \"val\"}} with every value 1",
                            describe(bad)
                        ),
                    ));
                }
                idx
            }
            other => {
                return Err(self.expected(key, "an array of feature indices", other));
            }
        };
        for (pos, item) in list.iter().enumerate() {
            let Some(i) = as_count(item) else {
                return Err(self.err(
                    key,
                    format!(
                        "entry {pos}: expected a feature index (an integer ≥ 0), got {}",
                        describe(item)
                    ),
                ));
            };
            if i >= n_features {
                return Err(self.err(
                    key,
                    format!("entry {pos}: index {i} out of range (n_features = {n_features})"),
                ));
            }
            let i = i as u32;
            if out.contains(&i) {
                return Err(self.err(
                    key,
                    format!(
                        "entry {pos}: index {i} appears twice (binary features: each active \
                         index once)"
                    ),
                ));
            }
            out.push(i);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read_all(text: &[u8]) -> Result<usize, TraceError> {
        let mut r = LineReader::new("t.jsonl", text);
        let mut n = 0;
        while r.next_object()?.is_some() {
            n += 1;
        }
        Ok(n)
    }

    #[test]
    fn lines_are_numbered_from_one_and_blank_lines_only_at_the_end() {
        assert_eq!(read_all(b"{}\n{}\n\n\n"), Ok(2));
        let e = read_all(b"{}\n\n{}\n").unwrap_err();
        assert_eq!((e.line, e.reason.starts_with("empty line")), (2, true));
        assert_eq!(read_all(b"{}\n{\"a\":1}"), Ok(2));
        assert_eq!(read_all(b"\xef\xbb\xbf{}\r\n{}\r\n"), Ok(2));
        assert!(read_all(b"{}\n\xef\xbb\xbf{}\n").is_err());
    }

    #[test]
    fn truncation_nan_and_non_objects_are_named() {
        let e = read_all(b"{}\n{\"a\":1.5,\"b\"").unwrap_err();
        assert_eq!(e.line, 2);
        assert!(e.reason.starts_with("truncated last line"), "{e}");
        let e = read_all(b"{}\n{\"a\":NaN}\n").unwrap_err();
        assert!(e.reason.starts_with("`NaN` is not a JSON number"), "{e}");
        let e = read_all(b"{\"s\":\"NaN\",\"a\":-Infinity}\n").unwrap_err();
        assert!(e.reason.starts_with("`-Infinity`"), "{e}");
        let e = read_all(b"[1]\n").unwrap_err();
        assert_eq!(
            e.to_string(),
            "t.jsonl:1: expected a JSON object, got an array of 1"
        );
        let e = read_all(b"{\"a\":\xff}\n").unwrap_err();
        assert!(e.reason.contains("UTF-8"), "{e}");
    }

    #[test]
    fn an_integer_is_a_number_without_a_fraction_however_written() {
        // JSON (and JSON Schema's `integer`) do not tell 5 from 5.0: neither does the reader.
        let v: Value =
            serde_json::from_str(r#"{"t":5.0,"u":2e1,"x":[1.0,3],"h":0.5,"big":1e300,"neg":-1}"#)
                .unwrap();
        let f = Fields::new(v.as_object().unwrap(), "t.jsonl", 2);
        assert_eq!((f.u64("t"), f.u64("u")), (Ok(5), Ok(20)));
        let mut out = Vec::new();
        f.indices_into("x", 10, &mut out).unwrap();
        assert_eq!(out, [1, 3]);
        for key in ["h", "big", "neg"] {
            assert!(
                f.u64(key)
                    .unwrap_err()
                    .reason
                    .contains("expected a non-negative integer"),
                "{key}"
            );
        }
    }

    #[test]
    fn field_errors_name_the_field_and_what_was_found() {
        let v: Value =
            serde_json::from_str(r#"{"a":"x","x":[1,2,1],"y":[5],"z":{"idx":[1],"val":[0.5]}}"#)
                .unwrap();
        let f = Fields::new(v.as_object().unwrap(), "t.jsonl", 17);
        assert_eq!(
            f.f64("a").unwrap_err().to_string(),
            "t.jsonl:17: field `a`: expected a number, got \"x\""
        );
        assert!(f.f64("b").unwrap_err().reason.ends_with("missing"));
        let mut out = Vec::new();
        assert!(
            f.indices_into("x", 10, &mut out)
                .unwrap_err()
                .reason
                .contains("appears twice")
        );
        assert!(
            f.indices_into("y", 5, &mut out)
                .unwrap_err()
                .reason
                .contains("out of range")
        );
        assert!(
            f.indices_into("z", 5, &mut out)
                .unwrap_err()
                .reason
                .contains("not supported yet")
        );
        f.indices_into("y", 6, &mut out).unwrap();
        assert_eq!(out, [5]);
    }
}
