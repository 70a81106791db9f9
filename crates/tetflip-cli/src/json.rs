//! A tiny JSON writer: enough for the `--stats` and `verify --json` objects,
//! without a serialization dependency.

use std::fmt::Write;

/// A JSON string literal for `s`.
pub fn string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if (c as u32) < 0x20 => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// A JSON number for `v`; `null` when it is not finite (JSON has no NaN or
/// infinity).
pub fn number(v: f64) -> String {
    if v.is_finite() {
        format!("{v:?}")
    } else {
        "null".to_string()
    }
}

/// A JSON array of already-encoded values.
pub fn array<I, S>(items: I) -> String
where
    I: IntoIterator<Item = S>,
    S: AsRef<str>,
{
    let mut out = String::from("[");
    for (i, s) in items.into_iter().enumerate() {
        if i > 0 {
            out.push_str(", ");
        }
        out.push_str(s.as_ref());
    }
    out.push(']');
    out
}

/// A JSON object built field by field, in insertion order.
#[derive(Default)]
pub struct Object {
    fields: Vec<(String, String)>,
}

impl Object {
    /// An empty object.
    pub fn new() -> Object {
        Object::default()
    }

    /// Add a field whose value is already JSON.
    pub fn raw(mut self, key: &str, value: impl Into<String>) -> Object {
        self.fields.push((key.to_string(), value.into()));
        self
    }

    /// Add every field of a core field list ([`tetflip_core::Stats::fields`],
    /// [`tetflip_core::Certificate::fields`]).
    pub fn fields(mut self, fields: &[tetflip_core::Field]) -> Object {
        use tetflip_core::Value;
        for &(k, v) in fields {
            self = match v {
                Value::Str(s) => self.str(k, s),
                Value::Int(i) => self.int(k, i),
                Value::Float(x) => self.num(k, x),
                Value::Bool(b) => self.bool(k, b),
            };
        }
        self
    }

    /// Add a string field.
    pub fn str(self, key: &str, value: &str) -> Object {
        self.raw(key, string(value))
    }

    /// Add an integer field.
    pub fn int(self, key: &str, value: u64) -> Object {
        self.raw(key, value.to_string())
    }

    /// Add a real-number field.
    pub fn num(self, key: &str, value: f64) -> Object {
        self.raw(key, number(value))
    }

    /// Add a boolean field.
    pub fn bool(self, key: &str, value: bool) -> Object {
        self.raw(key, if value { "true" } else { "false" })
    }

    /// The object on one line.
    pub fn compact(&self) -> String {
        let body: Vec<String> = self.fields.iter().map(|(k, v)| format!("{}: {v}", string(k))).collect();
        format!("{{{}}}", body.join(", "))
    }

    /// The object with one field per line (values stay on their line).
    pub fn pretty(&self) -> String {
        if self.fields.is_empty() {
            return "{}".to_string();
        }
        let body: Vec<String> = self
            .fields
            .iter()
            .map(|(k, v)| format!("  {}: {v}", string(k)))
            .collect();
        format!("{{\n{}\n}}", body.join(",\n"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strings_are_escaped() {
        assert_eq!(string("a\"b\\c\nd\u{1}é"), "\"a\\\"b\\\\c\\nd\\u0001é\"");
    }

    #[test]
    fn numbers() {
        assert_eq!(number(1.5), "1.5");
        assert_eq!(number(0.0), "0.0");
        assert_eq!(number(1e-9), "1e-9");
        assert_eq!(number(f64::NAN), "null");
        assert_eq!(number(f64::INFINITY), "null");
    }

    #[test]
    fn objects() {
        let o = Object::new()
            .str("a", "x")
            .int("n", 3)
            .num("t", 0.25)
            .bool("ok", true)
            .raw("l", array(["1", "2"]));
        assert_eq!(
            o.compact(),
            "{\"a\": \"x\", \"n\": 3, \"t\": 0.25, \"ok\": true, \"l\": [1, 2]}"
        );
        assert_eq!(Object::new().int("n", 1).pretty(), "{\n  \"n\": 1\n}");
        assert_eq!(Object::new().pretty(), "{}");
    }
}
