//! Reading JSON with field paths: the text is parsed into a [`serde_json::Value`] (syntax
//! errors with line and column, duplicate keys rejected), then walked by hand with [`Node`],
//! which knows where it is in the file, so every message names the field path.

use crate::error::ScenarioError;
use core::cell::RefCell;
use core::fmt;
use serde::de::{self, DeserializeSeed, MapAccess, SeqAccess, Visitor};
use serde_json::{Map, Number, Value};

/// Parses JSON text into a value; a key repeated within one object is an error.
pub(crate) fn parse(text: &str) -> Result<Value, ScenarioError> {
    let duplicate = RefCell::new(None);
    let mut de = serde_json::Deserializer::from_str(text);
    let parsed = ValueSeed {
        path: String::new(),
        duplicate: &duplicate,
    }
    .deserialize(&mut de)
    .and_then(|v| de.end().map(|()| v));
    parsed.map_err(|e| match duplicate.into_inner() {
        Some((path, key)) => ScenarioError::DuplicateKey {
            path,
            key,
            line: e.line(),
            column: e.column(),
        },
        None => {
            let full = e.to_string();
            let suffix = format!(" at line {} column {}", e.line(), e.column());
            let message = full.strip_suffix(&suffix).unwrap_or(&full).to_owned();
            ScenarioError::Syntax {
                line: e.line(),
                column: e.column(),
                message,
            }
        }
    })
}

/// Builds a `Value` like serde_json's own, tracking the path to report duplicate keys.
struct ValueSeed<'c> {
    path: String,
    duplicate: &'c RefCell<Option<(String, String)>>,
}

impl<'de> DeserializeSeed<'de> for ValueSeed<'_> {
    type Value = Value;
    fn deserialize<D: de::Deserializer<'de>>(self, deserializer: D) -> Result<Value, D::Error> {
        deserializer.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for ValueSeed<'_> {
    type Value = Value;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a JSON value")
    }
    fn visit_bool<E>(self, v: bool) -> Result<Value, E> {
        Ok(Value::Bool(v))
    }
    fn visit_i64<E>(self, v: i64) -> Result<Value, E> {
        Ok(Value::Number(v.into()))
    }
    fn visit_u64<E>(self, v: u64) -> Result<Value, E> {
        Ok(Value::Number(v.into()))
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Value, E> {
        Number::from_f64(v)
            .map(Value::Number)
            .ok_or_else(|| E::custom("number is not finite"))
    }
    fn visit_str<E>(self, v: &str) -> Result<Value, E> {
        Ok(Value::String(v.to_owned()))
    }
    fn visit_string<E>(self, v: String) -> Result<Value, E> {
        Ok(Value::String(v))
    }
    fn visit_unit<E>(self) -> Result<Value, E> {
        Ok(Value::Null)
    }
    fn visit_none<E>(self) -> Result<Value, E> {
        Ok(Value::Null)
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Value, A::Error> {
        let mut out = Vec::new();
        loop {
            let path = index_path(&self.path, out.len());
            match seq.next_element_seed(ValueSeed {
                path,
                duplicate: self.duplicate,
            })? {
                Some(v) => out.push(v),
                None => return Ok(Value::Array(out)),
            }
        }
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Value, A::Error> {
        let mut out = Map::new();
        while let Some(key) = map.next_key::<String>()? {
            if out.contains_key(&key) {
                *self.duplicate.borrow_mut() = Some((self.path.clone(), key.clone()));
                return Err(de::Error::custom(format!("duplicate key \"{key}\"")));
            }
            let path = key_path(&self.path, &key);
            let value = map.next_value_seed(ValueSeed {
                path,
                duplicate: self.duplicate,
            })?;
            out.insert(key, value);
        }
        Ok(Value::Object(out))
    }
}

/// `parent.key` (or `key` at the top level).
pub(crate) fn key_path(parent: &str, key: &str) -> String {
    if parent.is_empty() {
        key.to_owned()
    } else {
        format!("{parent}.{key}")
    }
}

/// `parent[index]`.
pub(crate) fn index_path(parent: &str, index: usize) -> String {
    format!("{parent}[{index}]")
}

/// "a string", "an array", ... for messages.
pub(crate) fn kind(value: &Value) -> &'static str {
    match value {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

/// Formats a number for a message: 4 significant digits, no trailing zeros (0.1163, 4,
/// -0.01), scientific below 1e-4 and from 1e15 on (1e-7, 2.5e20); integers as they are.
pub fn num(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == x.trunc() && x.abs() < 1e15 {
        return format!("{x}");
    }
    let trim = |s: &str| -> String {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_owned()
        } else {
            s.to_owned()
        }
    };
    if x.abs() < 1e-4 || x.abs() >= 1e15 {
        let s = format!("{x:.3e}");
        return match s.split_once('e') {
            Some((mantissa, exponent)) => format!("{}e{exponent}", trim(mantissa)),
            None => s,
        };
    }
    let magnitude = x.abs().log10().floor();
    let digits = (3.0 - magnitude).clamp(0.0, 17.0) as usize;
    trim(&format!("{x:.digits$}"))
}

/// A value in the file and where it is.
#[derive(Clone, Debug)]
pub(crate) struct Node<'a> {
    pub value: &'a Value,
    pub path: String,
}

/// An object in the file, its keys not yet all accounted for.
#[derive(Clone, Debug)]
pub(crate) struct Obj<'a> {
    pub map: &'a Map<String, Value>,
    pub path: String,
}

type Res<T> = core::result::Result<T, ScenarioError>;

impl<'a> Node<'a> {
    /// The top of a file.
    pub fn root(value: &'a Value) -> Self {
        Node {
            value,
            path: String::new(),
        }
    }

    /// A `Type` error at this node.
    pub fn type_error(&self, expected: &str) -> ScenarioError {
        ScenarioError::Type {
            path: self.path.clone(),
            expected: expected.to_owned(),
            found: kind(self.value).to_owned(),
        }
    }

    /// A `Range` error at this node.
    pub fn range_error(&self, message: impl Into<String>) -> ScenarioError {
        ScenarioError::Range {
            path: self.path.clone(),
            message: message.into(),
        }
    }

    /// An `Inconsistent` error at this node.
    pub fn inconsistent(&self, message: impl Into<String>) -> ScenarioError {
        ScenarioError::Inconsistent {
            path: self.path.clone(),
            message: message.into(),
        }
    }

    /// The object here, any keys allowed (check them with [`Obj::only`]).
    pub fn map(&self) -> Res<Obj<'a>> {
        match self.value {
            Value::Object(map) => Ok(Obj {
                map,
                path: self.path.clone(),
            }),
            _ => Err(self.type_error("an object")),
        }
    }

    /// The object here, with only the keys `allowed`.
    pub fn object(&self, allowed: &[&str]) -> Res<Obj<'a>> {
        let obj = self.map()?;
        obj.only(allowed)?;
        Ok(obj)
    }

    /// The array here, its elements with their paths.
    pub fn array(&self) -> Res<Vec<Node<'a>>> {
        match self.value {
            Value::Array(items) => Ok(items
                .iter()
                .enumerate()
                .map(|(i, value)| Node {
                    value,
                    path: index_path(&self.path, i),
                })
                .collect()),
            _ => Err(self.type_error("an array")),
        }
    }

    /// The array here, of exactly `len` elements (`expected` names them: "6 entries
    /// (agents.count)").
    pub fn array_of_len(&self, len: usize, expected: &str) -> Res<Vec<Node<'a>>> {
        let items = self.array()?;
        if items.len() != len {
            return Err(ScenarioError::Shape {
                path: self.path.clone(),
                expected: expected.to_owned(),
                found: items.len(),
            });
        }
        Ok(items)
    }

    /// A finite number.
    pub fn number(&self) -> Res<f64> {
        match self.value {
            Value::Number(n) => match n.as_f64() {
                Some(x) if x.is_finite() => Ok(x),
                _ => Err(self.range_error(format!("must be a finite number, got {n}"))),
            },
            _ => Err(self.type_error("a number")),
        }
    }

    /// A number > 0.
    pub fn positive(&self) -> Res<f64> {
        let x = self.number()?;
        if x > 0.0 {
            Ok(x)
        } else {
            Err(self.range_error(format!("must be > 0, got {}", num(x))))
        }
    }

    /// A number ≥ 0.
    pub fn non_negative(&self) -> Res<f64> {
        let x = self.number()?;
        if x >= 0.0 {
            Ok(x)
        } else {
            Err(self.range_error(format!("must be >= 0, got {}", num(x))))
        }
    }

    /// A non-negative integer (a JSON integer, or a number with no fractional part up to
    /// 2^53).
    pub fn integer(&self) -> Res<u64> {
        let Value::Number(n) = self.value else {
            return Err(self.type_error("an integer"));
        };
        if let Some(u) = n.as_u64() {
            return Ok(u);
        }
        if let Some(i) = n.as_i64() {
            return Err(self.range_error(format!("must be >= 0, got {i}")));
        }
        let x = n.as_f64().unwrap_or(f64::NAN);
        if x.is_finite() && x == x.trunc() {
            if x < 0.0 {
                return Err(self.range_error(format!("must be >= 0, got {x}")));
            }
            if x <= 9_007_199_254_740_992.0 {
                return Ok(x as u64);
            }
        }
        Err(ScenarioError::Type {
            path: self.path.clone(),
            expected: "an integer".to_owned(),
            found: n.to_string(),
        })
    }

    /// An integer ≥ `min`.
    pub fn integer_at_least(&self, min: u64) -> Res<u64> {
        let k = self.integer()?;
        if k >= min {
            Ok(k)
        } else {
            Err(self.range_error(format!("must be >= {min}, got {k}")))
        }
    }

    /// An integer ≥ 1, any other value reported as "expected a positive integer, got 0".
    pub fn positive_integer(&self) -> Res<u64> {
        let found = match self.value {
            Value::Number(n) => match self.integer() {
                Ok(k) if k >= 1 => return Ok(k),
                _ => n.to_string(),
            },
            other => kind(other).to_owned(),
        };
        Err(ScenarioError::Type {
            path: self.path.clone(),
            expected: "a positive integer".to_owned(),
            found,
        })
    }

    /// A string.
    pub fn string(&self) -> Res<&'a str> {
        match self.value {
            Value::String(s) => Ok(s),
            _ => Err(self.type_error("a string")),
        }
    }

    /// One of the names `allowed`.
    pub fn variant(&self, allowed: &[&'static str]) -> Res<&'static str> {
        let s = self.string()?;
        allowed
            .iter()
            .copied()
            .find(|a| *a == s)
            .ok_or_else(|| ScenarioError::UnknownVariant {
                path: self.path.clone(),
                value: s.to_owned(),
                expected: allowed.iter().map(|a| (*a).to_owned()).collect(),
            })
    }

    /// A string naming a variant of the core's enum `E`, by the names of its serde derive.
    pub fn named<E: serde::de::DeserializeOwned>(&self) -> Res<E> {
        let s = self.string()?;
        crate::names::parse_name::<E>(s).ok_or_else(|| ScenarioError::UnknownVariant {
            path: self.path.clone(),
            value: s.to_owned(),
            expected: crate::names::variants::<E>()
                .iter()
                .map(|a| (*a).to_owned())
                .collect(),
        })
    }

    /// A vector of `m` finite numbers ("expected 2 coordinates, got 3").
    pub fn coordinates(&self, m: usize) -> Res<Vec<f64>> {
        self.array_of_len(m, &format!("{m} coordinates"))?
            .iter()
            .map(Node::number)
            .collect()
    }

    /// An `n × m` array of finite numbers, `rows` naming the rows ("6 offsets (agents.count)").
    pub fn matrix(&self, n: usize, m: usize, rows: &str) -> Res<Vec<Vec<f64>>> {
        self.array_of_len(n, rows)?
            .iter()
            .map(|row| row.coordinates(m))
            .collect()
    }
}

impl<'a> Obj<'a> {
    /// Rejects keys not in `allowed` (the first one in key order).
    pub fn only(&self, allowed: &[&str]) -> Res<()> {
        match self.map.keys().find(|k| !allowed.contains(&k.as_str())) {
            None => Ok(()),
            Some(field) => Err(ScenarioError::UnknownField {
                path: self.path.clone(),
                field: field.clone(),
                expected: allowed.iter().map(|a| (*a).to_owned()).collect(),
            }),
        }
    }

    /// A required key (null counts as absent).
    pub fn req(&self, key: &str) -> Res<Node<'a>> {
        self.opt(key).ok_or_else(|| ScenarioError::MissingField {
            path: self.path.clone(),
            field: key.to_owned(),
        })
    }

    /// Every key with its value, in key order (an object of free keys, such as names).
    pub fn entries(&self) -> impl Iterator<Item = (&'a str, Node<'a>)> + '_ {
        let map: &'a Map<String, Value> = self.map;
        map.iter().map(|(key, value)| {
            (
                key.as_str(),
                Node {
                    value,
                    path: key_path(&self.path, key),
                },
            )
        })
    }

    /// An optional key; `null` counts as absent.
    pub fn opt(&self, key: &str) -> Option<Node<'a>> {
        match self.map.get(key) {
            None | Some(Value::Null) => None,
            Some(value) => Some(Node {
                value,
                path: key_path(&self.path, key),
            }),
        }
    }
}
