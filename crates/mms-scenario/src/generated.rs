//! Reading the generator objects of a scenario (docs/scenario.md#generators): a graph
//! generator instead of `edges`, a pinning rule instead of the list of gains, a formation
//! generator instead of `offsets`. Each is checked with its field paths, then expanded by
//! [`crate::generators`] into the lists the rest of the loader and the core know.

use crate::error::ScenarioError;
use crate::generators;
use crate::reader::{Node, Obj, num};
use crate::schema;
use crate::spec::EdgeSpec;

type Result<T> = core::result::Result<T, ScenarioError>;

/// The most edges a `complete`, `random` or `nearest` graph may make (a complete graph of
/// 3163 agents; a dense graph of 10⁴ agents is not what the sparse set-up is for). `ring`,
/// `path`, `star` and `grid` make fewer than 2n edges and are bounded by the agent count.
pub const MAX_GENERATED_EDGES: u64 = 5_000_000;

/// Which of `explicit` (the written list) or the generators `names` `obj` gives: exactly
/// one, else an error (`explicit` reported missing when none is given, so a file without
/// either reads as before).
pub(crate) fn choose<'a>(
    obj: &Obj<'a>,
    explicit: &'static str,
    names: &[&'static str],
) -> Result<(&'static str, Node<'a>)> {
    let given: Vec<(&'static str, Node<'a>)> = core::iter::once(explicit)
        .chain(names.iter().copied())
        .filter_map(|k| obj.opt(k).map(|v| (k, v)))
        .collect();
    match given.as_slice() {
        [one] => Ok(one.clone()),
        [] => Err(ScenarioError::MissingField {
            path: obj.path.clone(),
            field: explicit.to_owned(),
        }),
        [(a, _), (b, _), ..] => Err(ScenarioError::Inconsistent {
            path: obj.path.clone(),
            message: format!(
                "give one of \"{explicit}\" or a generator ({}), not both \"{a}\" and \"{b}\"",
                names.join(", ")
            ),
        }),
    }
}

/// The `seed` of a random family: required, an integer ≥ 0.
fn seed(obj: &Obj<'_>) -> Result<u64> {
    obj.req("seed")?.integer()
}

/// The edges of graph generator `name` (one of `schema::GRAPH_GENERATORS`) at `node`, for
/// n agents.
pub(crate) fn graph(name: &str, node: &Node<'_>, n: usize) -> Result<Vec<EdgeSpec>> {
    let obj = node.object(schema::graph_generator(name))?;
    let weight = match obj.opt("weight") {
        Some(w) => w.non_negative()?,
        None => 1.0,
    };
    let too_many = |at: &Node<'_>, edges: f64| -> Result<()> {
        if edges > MAX_GENERATED_EDGES as f64 {
            return Err(at.range_error(format!(
                "would make {} edges for {n} agents, at most {MAX_GENERATED_EDGES}",
                num(edges.round())
            )));
        }
        Ok(())
    };
    let pairs = n as f64 * (n as f64 - 1.0) / 2.0;
    Ok(match name {
        "ring" => generators::ring(n, weight),
        "path" => generators::path(n, weight),
        "star" => generators::star(n, weight),
        "complete" => {
            too_many(node, pairs)?;
            generators::complete(n, weight)
        }
        "grid" => {
            let (rows, cols) = grid_size(&obj, node, n)?;
            generators::grid(rows, cols, weight)
        }
        "random" => {
            let p_node = obj.req("p")?;
            let p = p_node.non_negative()?;
            if p > 1.0 {
                return Err(
                    p_node.range_error(format!("must be <= 1 (a probability), got {}", num(p)))
                );
            }
            too_many(&p_node, p * pairs)?;
            generators::random(n, p, seed(&obj)?, weight)
        }
        "nearest" => {
            let k_node = obj.req("k")?;
            let k = k_node.positive_integer()?;
            if k >= n as u64 {
                return Err(k_node.range_error(format!(
                    "must be < agents.count = {n} (an agent has at most {} others), got {k}",
                    n - 1
                )));
            }
            too_many(&k_node, k as f64 * n as f64)?;
            generators::nearest(n, k as usize, seed(&obj)?, weight)
        }
        other => return Err(unhandled(node, other)),
    })
}

/// `pinning`: n gains p_i ≥ 0, or a rule `{"first": k}`, `{"every": k}` or
/// `{"fraction": f, "seed": s}` (optional `gain`, default 1).
pub(crate) fn pinning(node: &Node<'_>, n: usize) -> Result<Vec<f64>> {
    if !matches!(node.value, serde_json::Value::Object(_)) {
        return node
            .array_of_len(n, &format!("{n} entries (agents.count)"))?
            .iter()
            .map(Node::non_negative)
            .collect();
    }
    let obj = node.object(schema::PINNING_RULE)?;
    let gain = match obj.opt("gain") {
        Some(g) => g.positive()?,
        None => 1.0,
    };
    let rules: Vec<(&str, Node<'_>)> = schema::PINNING_RULES
        .iter()
        .filter_map(|k| obj.opt(k).map(|v| (*k, v)))
        .collect();
    let [(rule, value)] = rules.as_slice() else {
        return Err(node.inconsistent(format!(
            "expected exactly one rule of \"first\", \"every\", \"fraction\", got {}",
            rules.len()
        )));
    };
    if *rule != "fraction"
        && let Some(s) = obj.opt("seed")
    {
        return Err(s.inconsistent("\"seed\" only goes with \"fraction\""));
    }
    Ok(match *rule {
        "first" => {
            let k = value.integer()?;
            if k > n as u64 {
                return Err(value.range_error(format!("must be <= agents.count = {n}, got {k}")));
            }
            generators::pin_first(n, k as usize, gain)
        }
        "every" => generators::pin_every(n, value.positive_integer()?.min(n as u64) as usize, gain),
        _ => {
            let f = value.non_negative()?;
            if f > 1.0 {
                return Err(value.range_error(format!(
                    "must be <= 1 (a fraction of the agents), got {}",
                    num(f)
                )));
            }
            generators::pin_fraction(n, f, seed(&obj)?, gain)
        }
    })
}

/// `rows` and `cols` of a grid, positive integers with rows × cols = n.
fn grid_size(obj: &Obj<'_>, node: &Node<'_>, n: usize) -> Result<(usize, usize)> {
    let rows = obj.req("rows")?.positive_integer()?;
    let cols = obj.req("cols")?.positive_integer()?;
    if rows.checked_mul(cols) != Some(n as u64) {
        return Err(node.inconsistent(format!(
            "rows × cols = {rows} × {cols} = {} agents, but agents.count = {n}",
            u128::from(rows) * u128::from(cols)
        )));
    }
    Ok((rows as usize, cols as usize))
}

/// A generator the schema lists but this module has no arm for: a bug of mms, reported as
/// an error rather than read as some default.
fn unhandled(node: &Node<'_>, name: &str) -> ScenarioError {
    node.inconsistent(format!(
        "generator \"{name}\" is listed in the format but not implemented (a bug of mms)"
    ))
}

/// Two different joints in 0..m (`joints` of a circle, a polygon, a grid).
pub(crate) fn joint_pair(node: &Node<'_>, m: usize) -> Result<[usize; 2]> {
    let parts = node.array_of_len(2, "2 joint indices [i, j]")?;
    let (a, b) = (parts[0].integer()?, parts[1].integer()?);
    if a >= m as u64 || b >= m as u64 || a == b {
        return Err(node.range_error(format!(
            "expected two different joints in 0..{m}, got [{a}, {b}]"
        )));
    }
    Ok([a as usize, b as usize])
}

/// The offsets of formation generator `name` (one of `schema::FORMATION_GENERATORS`) at
/// `node`, for n agents of m joints, closed.
pub(crate) fn formation(name: &str, node: &Node<'_>, n: usize, m: usize) -> Result<Vec<Vec<f64>>> {
    let obj = node.object(schema::formation_generator(name))?;
    let plane = || -> Result<[usize; 2]> {
        if m < 2 {
            return Err(node.inconsistent(format!(
                "a {name} needs at least 2 joints, the model has {m}"
            )));
        }
        obj.opt("joints").map_or(Ok([0, 1]), |j| joint_pair(&j, m))
    };
    Ok(match name {
        "polygon" => {
            let joints = plane()?;
            let radius = obj.req("radius")?.non_negative()?;
            let phase = obj.opt("phase").map_or(Ok(0.0), |p| p.number())?;
            generators::polygon(n, m, radius, phase, joints)
        }
        "line" => {
            let spacing = obj.req("spacing")?.number()?;
            let joint = match obj.opt("joint") {
                None => 0,
                Some(j) => {
                    let k = j.integer()?;
                    if k >= m as u64 {
                        return Err(j.range_error(format!("expected a joint in 0..{m}, got {k}")));
                    }
                    k as usize
                }
            };
            generators::line(n, m, spacing, joint)
        }
        "grid" => {
            let joints = plane()?;
            let (_, cols) = grid_size(&obj, node, n)?;
            let spacing = obj.req("spacing")?.number()?;
            generators::grid_formation(n, m, cols, spacing, joints)
        }
        other => return Err(unhandled(node, other)),
    })
}
