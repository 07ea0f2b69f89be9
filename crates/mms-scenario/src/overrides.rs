//! Overrides `dotted.path=VALUE` applied to a scenario's JSON before validation (the CLI's
//! `--set`, Python's keyword arguments). VALUE is parsed as JSON, else taken as a string.
//! Segments are object keys or array indices: `formations.0.until`, `formations[0].until`.
//! A key the format does not have at that place is an error naming the override.

use crate::error::ScenarioError;
use crate::schema::object_keys;
use serde_json::Value;

/// One path segment.
#[derive(Clone, Debug, PartialEq)]
enum Segment {
    Key(String),
    Index(usize),
}

impl Segment {
    fn text(&self) -> String {
        match self {
            Segment::Key(k) => k.clone(),
            Segment::Index(i) => i.to_string(),
        }
    }
}

/// Splits `a.b[2].c` / `a.b.2.c` into segments (numbers become indices).
fn segments(key: &str) -> Option<Vec<Segment>> {
    let mut out = Vec::new();
    for part in key.split('.') {
        let (head, mut rest) = match part.find('[') {
            Some(p) => part.split_at(p),
            None => (part, ""),
        };
        if !head.is_empty() {
            out.push(match head.parse::<usize>() {
                Ok(i) => Segment::Index(i),
                Err(_) => Segment::Key(head.to_owned()),
            });
        } else if rest.is_empty() {
            return None;
        }
        while !rest.is_empty() {
            let close = rest.find(']')?;
            let index = rest.get(1..close)?.parse::<usize>().ok()?;
            out.push(Segment::Index(index));
            rest = rest.get(close + 1..)?;
            if !rest.is_empty() && !rest.starts_with('[') {
                return None;
            }
        }
    }
    if out.is_empty() { None } else { Some(out) }
}

/// The one spelling of an override path: keys joined by `.`, indices in brackets, so that
/// `formations.0.until` and `formations[0].until` are both `formations[0].until`; `None`
/// if `key` is not a path.
pub fn canonical_path(key: &str) -> Option<String> {
    let mut shown = String::new();
    for seg in segments(key.trim())? {
        shown = match seg {
            Segment::Key(k) => crate::reader::key_path(&shown, &k),
            Segment::Index(i) => crate::reader::index_path(&shown, i),
        };
    }
    Some(shown)
}

/// An override's VALUE as `--set` and grid axes read it: JSON, or else a bare word taken as
/// a string (`implicit-local`). Text that begins as JSON does (a digit, `-`, `[`, `{`,
/// `"`) but is not valid JSON, or a number out of range (`1e400`), is an error saying so,
/// rather than a string that the field would then refuse for its type.
pub fn override_value(raw: &str) -> Result<Value, String> {
    match serde_json::from_str::<Value>(raw) {
        Ok(value) => Ok(value),
        Err(e) => {
            let text = raw.trim();
            let json_like = text
                .chars()
                .next()
                .is_some_and(|c| c.is_ascii_digit() || "-[{\"".contains(c));
            if json_like {
                let what = if e.to_string().contains("number out of range") {
                    "a number out of range (beyond ±1.8e308)".to_owned()
                } else {
                    format!("not valid JSON ({e})")
                };
                Err(format!(
                    "the value {text} is {what}; a string that starts like JSON must be quoted, \"…\""
                ))
            } else {
                Ok(Value::String(raw.to_owned()))
            }
        }
    }
}

/// Applies every override in order.
pub(crate) fn apply(root: &mut Value, overrides: &[String]) -> Result<(), ScenarioError> {
    for o in overrides {
        apply_one(root, o)?;
    }
    Ok(())
}

fn apply_one(root: &mut Value, text: &str) -> Result<(), ScenarioError> {
    let Some((key, raw)) = text.split_once('=') else {
        return Err(ScenarioError::Override {
            key: text.to_owned(),
            message: "expected dotted.path=VALUE".to_owned(),
        });
    };
    let key = key.trim();
    let fail = |message: String| ScenarioError::Override {
        key: key.to_owned(),
        message,
    };
    let segs = segments(key).ok_or_else(|| {
        fail(
            "not a path: expected keys and indices like formations.0.until or formations[0].until"
                .to_owned(),
        )
    })?;
    let value = override_value(raw).map_err(fail)?;

    let mut here = root;
    // The path so far with indices as `#`, for the format's keys at each place.
    let mut pattern: Vec<String> = Vec::new();
    let mut shown = String::new();
    for (depth, seg) in segs.iter().enumerate() {
        let last = depth + 1 == segs.len();
        let place = if shown.is_empty() {
            "the top level".to_owned()
        } else {
            shown.clone()
        };
        match (here, seg) {
            (Value::Object(map), Segment::Key(k)) => {
                let pat: Vec<&str> = pattern.iter().map(String::as_str).collect();
                let allowed = object_keys(&pat, map.get("type").and_then(Value::as_str))
                    .ok_or_else(|| fail(format!("{place} is not an object of the format")))?;
                if !allowed.contains(&k.as_str()) {
                    return Err(fail(format!(
                        "unknown field \"{k}\" in {place}, expected one of {}",
                        allowed.join(", ")
                    )));
                }
                if last {
                    map.insert(k.clone(), value);
                    return Ok(());
                }
                let child = map
                    .entry(k.clone())
                    .or_insert_with(|| Value::Object(serde_json::Map::new()));
                if child.is_null() {
                    *child = Value::Object(serde_json::Map::new());
                }
                pattern.push(k.clone());
                shown = crate::reader::key_path(&shown, k);
                here = child;
            }
            (Value::Array(items), Segment::Index(i)) => {
                let len = items.len();
                if last && *i == len {
                    items.push(value);
                    return Ok(());
                }
                let child = items.get_mut(*i).ok_or_else(|| {
                    fail(format!("index {i} out of range: {place} has {len} entries"))
                })?;
                if last {
                    *child = value;
                    return Ok(());
                }
                pattern.push("#".to_owned());
                shown = crate::reader::index_path(&shown, *i);
                here = child;
            }
            (other, seg) => {
                let what = crate::reader::kind(other);
                return Err(fail(format!(
                    "{place} is {what}, it has no entry \"{}\"",
                    seg.text()
                )));
            }
        }
    }
    Ok(())
}
