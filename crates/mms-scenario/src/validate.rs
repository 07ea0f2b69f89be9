//! From a JSON value to a [`Scenario`]: every key, type, count, shape and range of the
//! format is checked here, and the first problem found is returned with its field path.
//! Breaking one of the paper's assumptions is not an error (see `warnings.rs`).

use crate::arm::{AnyArm, LoadedUrdf, PayloadSpec, PlanarLinkSpec, SUPPORTED_JOINTS};
use crate::error::ScenarioError;
use crate::generated;
use crate::imperfections::{DisturbanceSpec, MismatchSpec, NoiseSpec, PlantSpec, TorqueLimitSpec};
use crate::reader::{Node, Obj, num};
use crate::schema;
use crate::spec::*;
use mms_core::{Discretization, Integrator, MAX_POLY_COEFFS, Shaping};
use mms_urdf::ChainChoice;
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::Path;

type Result<T> = core::result::Result<T, ScenarioError>;

/// Validates a whole scenario.
/// Validates a whole scenario; relative URDF paths are resolved against `base` (the
/// scenario file's folder).
pub(crate) fn scenario(value: &Value, base: &Path) -> Result<Scenario> {
    let root = Node::root(value);
    let top = root.object(schema::TOP)?;
    let name = top.req("name")?.string()?.to_owned();
    let description = match top.opt("description") {
        Some(d) => d.string()?.to_owned(),
        None => String::new(),
    };
    let agents = agents(&top.req("agents")?, base)?;
    let (n, m) = (agents.count, agents.joints());
    let graph = graph(&top.req("graph")?, n)?;
    let leader = leader(&top.req("leader")?, m, base)?;
    let formations = formations(&top.req("formations")?, n, m)?;
    let controller = controller(&top.req("controller")?)?;
    let simulation = simulation(&top.req("simulation")?)?;
    let initial = initial(&top.req("initial")?, n, m)?;
    let settle = settle(&top.req("settle")?)?;
    let sweep = sweep(&top.req("sweep")?)?;
    let imperfections = top
        .opt("imperfections")
        .map(|node| imperfections(&node, &agents, base))
        .transpose()?;
    Ok(Scenario {
        name,
        description,
        agents,
        graph,
        leader,
        formations,
        controller,
        simulation,
        initial,
        settle,
        sweep,
        imperfections,
    })
}

/// The largest number of agents (indices are stored as u32 in the core's graphs).
const MAX_AGENTS: u64 = 1 << 24;

fn agents(node: &Node<'_>, base: &Path) -> Result<AgentsSpec> {
    let obj = node.object(schema::AGENTS)?;
    let count_node = obj.req("count")?;
    let count = count_node.integer_at_least(1)?;
    if count > MAX_AGENTS {
        return Err(count_node.range_error(format!("must be <= {MAX_AGENTS}, got {count}")));
    }
    let team =
        team(&obj, node, count as usize, &["arm", "arms", "model"], base)?.ok_or_else(|| {
            ScenarioError::MissingField {
                path: node.path.clone(),
                field: "arm".to_owned(),
            }
        })?;
    Ok(AgentsSpec {
        count: count as usize,
        team,
    })
}

/// The arms of `obj`'s `arm` (every agent) or `arms` (one per agent, one m) keys (`keys`:
/// the names allowed, the first format's `model` too for `agents`); `None` if none given.
fn team(
    obj: &Obj<'_>,
    node: &Node<'_>,
    count: usize,
    keys: &[&'static str],
    base: &Path,
) -> Result<Option<Team>> {
    let given: Vec<(&str, Node<'_>)> = keys
        .iter()
        .filter_map(|k| obj.opt(k).map(|v| (*k, v)))
        .collect();
    Ok(Some(match given.as_slice() {
        [("arms", list)] => {
            let items = list.array_of_len(count, &format!("{count} arms (agents.count)"))?;
            let arms = items
                .iter()
                .map(|item| arm(item, base))
                .collect::<Result<Vec<ArmSpec>>>()?;
            let m = arms[0].joints();
            if let Some((i, other)) = arms.iter().enumerate().find(|(_, a)| a.joints() != m) {
                return Err(items[i].inconsistent(format!(
                    "this arm has {} joints, agents.arms[0] has {m}: every arm of a team needs the same number of joints",
                    other.joints()
                )));
            }
            Team::PerAgent(arms)
        }
        [(_, one)] => Team::Same(arm(one, base)?),
        [] => return Ok(None),
        [(a, _), (b, _), ..] => {
            return Err(node.inconsistent(format!(
                "give one of \"arm\" (every agent) or \"arms\" (one per agent), not both \"{a}\" and \"{b}\""
            )));
        }
    }))
}

/// One arm: `planar2`, `planar` or `urdf` (docs/scenario.md).
fn arm(node: &Node<'_>, base: &Path) -> Result<ArmSpec> {
    let obj = node.map()?;
    let spec = match obj.req("type")?.variant(schema::ARM_TYPES)? {
        "planar2" => {
            obj.only(schema::PLANAR2)?;
            ArmSpec::Planar2(Planar2Spec {
                m1: obj.req("m1")?.positive()?,
                m2: obj.req("m2")?.positive()?,
                l1: obj.req("l1")?.positive()?,
                l2: obj.req("l2")?.positive()?,
                lc1: obj.req("lc1")?.positive()?,
                lc2: obj.req("lc2")?.positive()?,
                i1: obj.req("i1")?.non_negative()?,
                i2: obj.req("i2")?.non_negative()?,
                g: obj.req("g")?.number()?,
            })
        }
        "planar" => {
            obj.only(schema::PLANAR)?;
            let links_node = obj.req("links")?;
            let items = links_node.array()?;
            if items.is_empty() {
                return Err(ScenarioError::Shape {
                    path: links_node.path.clone(),
                    expected: "at least 1 link".to_owned(),
                    found: 0,
                });
            }
            let links = items
                .iter()
                .map(|l| {
                    let o = l.object(schema::PLANAR_LINK)?;
                    Ok(PlanarLinkSpec {
                        length: o.req("length")?.positive()?,
                        mass: o.req("mass")?.positive()?,
                        com: o.req("com")?.number()?,
                        inertia: o.req("inertia")?.positive()?,
                    })
                })
                .collect::<Result<Vec<_>>>()?;
            ArmSpec::Planar {
                links,
                g: match obj.opt("g") {
                    Some(g) => g.number()?,
                    None => 9.81,
                },
                payload: obj.opt("payload").map(|p| payload(&p, 1)).transpose()?,
            }
        }
        "urdf" => {
            obj.only(schema::URDF)?;
            let path_node = obj.req("path")?;
            let link = |key| -> Result<Option<String>> {
                obj.opt(key)
                    .map(|n| n.string().map(str::to_owned))
                    .transpose()
            };
            let (tip, root) = (link("tip")?, link("root")?);
            let lock = match obj.opt("lock") {
                Some(node) => node
                    .map()?
                    .entries()
                    .map(|(name, value)| Ok((name.to_owned(), value.number()?)))
                    .collect::<Result<BTreeMap<String, f64>>>()?,
                None => BTreeMap::new(),
            };
            let choice = ChainChoice {
                tip: tip.clone(),
                root: root.clone(),
                lock: lock.clone(),
            };
            let (path, chain) = ArmSpec::read_urdf(path_node.string()?, base, &choice).map_err(
                |(message, field)| {
                    field
                        .and_then(|f| obj.opt(f))
                        .unwrap_or_else(|| path_node.clone())
                        .inconsistent(message)
                },
            )?;
            let gravity = match obj.opt("gravity") {
                Some(g) => {
                    let v = g.coordinates(3)?;
                    Some([v[0], v[1], v[2]])
                }
                None => None,
            };
            ArmSpec::Urdf {
                path,
                tip,
                root,
                lock,
                gravity,
                payload: obj.opt("payload").map(|p| payload(&p, 3)).transpose()?,
                chain: LoadedUrdf(std::sync::Arc::new(chain)),
            }
        }
        other => return Err(unhandled(node, other)),
    };
    let m = spec.joints();
    if !SUPPORTED_JOINTS.contains(&m) {
        return Err(node.inconsistent(format!(
            "the arm has {m} joints; mms supports {} to {}",
            SUPPORTED_JOINTS.start(),
            SUPPORTED_JOINTS.end()
        )));
    }
    // Build it once: what the core rejects (a non-positive-definite inertia, …) is an error
    // here, with the arm's path.
    AnyArm::from_spec(&spec).map_err(|message| node.inconsistent(message))?;
    Ok(spec)
}

/// `payload`: `{"mass": kg, "com": …}` with `com` of `dims` coordinates (1: along the last
/// planar link; 3: in the last URDF link's frame).
fn payload(node: &Node<'_>, dims: usize) -> Result<PayloadSpec> {
    let obj = node.object(schema::PAYLOAD)?;
    let mass = obj.req("mass")?.non_negative()?;
    let com_node = obj.req("com")?;
    let com = if dims == 1 {
        vec![com_node.number()?]
    } else {
        com_node.coordinates(dims)?
    };
    Ok(PayloadSpec { mass, com })
}

/// `graph`: one object `{edges, pinning}`, or a list of `{until, edges, pinning}`.
fn graph(node: &Node<'_>, n: usize) -> Result<Vec<GraphPieceSpec>> {
    match node.value {
        Value::Object(_) => {
            let obj = node.object(schema::GRAPH)?;
            Ok(vec![graph_piece(&obj, None, n)?])
        }
        Value::Array(_) => {
            let items = node.array()?;
            let untils = schedule(node, &items, "graph", schema::GRAPH_PIECE)?;
            items
                .iter()
                .zip(untils)
                .map(|(item, until)| graph_piece(&item.map()?, until, n))
                .collect()
        }
        _ => {
            Err(node
                .type_error("an object {\"edges\", \"pinning\"} or a list of them with \"until\""))
        }
    }
}

/// The `until`s of a switching list (graphs or formations): every piece but the last has
/// one, > 0 and strictly increasing; the last has none.
fn schedule(
    node: &Node<'_>,
    items: &[Node<'_>],
    what: &str,
    keys: &[&str],
) -> Result<Vec<Option<f64>>> {
    if items.is_empty() {
        return Err(ScenarioError::Shape {
            path: node.path.clone(),
            expected: format!("at least 1 {what} piece"),
            found: 0,
        });
    }
    let mut out = Vec::with_capacity(items.len());
    let mut previous: Option<(f64, String)> = None;
    for (s, item) in items.iter().enumerate() {
        let obj = item.object(keys)?;
        let last = s + 1 == items.len();
        let until = match (obj.opt("until"), last) {
            (Some(u), true) => {
                return Err(u.inconsistent(format!(
                    "the last {what} must not have \"until\" (it lasts to the end of the run)"
                )));
            }
            (None, true) => None,
            (None, false) => {
                return Err(ScenarioError::MissingField {
                    path: item.path.clone(),
                    field: "until".to_owned(),
                });
            }
            (Some(u), false) => {
                let t = u.positive()?;
                if let Some((p, ppath)) = &previous
                    && t <= *p
                {
                    return Err(u.range_error(format!(
                        "must be > {ppath} = {}, got {}",
                        num(*p),
                        num(t)
                    )));
                }
                previous = Some((t, u.path.clone()));
                Some(t)
            }
        };
        out.push(until);
    }
    Ok(out)
}

/// One graph: `edges` or a generator (docs/scenario.md#generators), and `pinning` (a list
/// or a rule).
fn graph_piece(obj: &Obj<'_>, until: Option<f64>, n: usize) -> Result<GraphPieceSpec> {
    let edges = match generated::choose(obj, "edges", schema::GRAPH_GENERATORS)? {
        ("edges", list) => explicit_edges(&list, n)?,
        (name, generator) => generated::graph(name, &generator, n)?,
    };
    let pinning = generated::pinning(&obj.req("pinning")?, n)?;
    Ok(GraphPieceSpec {
        until,
        edges,
        pinning,
    })
}

/// A written edge list: `[i, j]` or `[i, j, w]`, agents in range, no self-loops, each pair
/// at most once.
fn explicit_edges(edges_node: &Node<'_>, n: usize) -> Result<Vec<EdgeSpec>> {
    let mut edges: Vec<EdgeSpec> = Vec::new();
    let mut seen = std::collections::HashMap::new();
    for (e, item) in edges_node.array()?.iter().enumerate() {
        let parts = item.array()?;
        if !(parts.len() == 2 || parts.len() == 3) {
            return Err(ScenarioError::Shape {
                path: item.path.clone(),
                expected: "2 or 3 entries ([i, j] or [i, j, weight])".to_owned(),
                found: parts.len(),
            });
        }
        let mut ends = [0usize; 2];
        for (slot, part) in ends.iter_mut().zip(&parts) {
            let k = part.integer()?;
            if k >= n as u64 {
                return Err(item.range_error(format!("agent {k} out of range 0..{n}")));
            }
            *slot = k as usize;
        }
        let [i, j] = ends;
        if i == j {
            return Err(item.inconsistent(format!(
                "self-loop at agent {i} (an agent is not its own neighbour)"
            )));
        }
        let weight = match parts.get(2) {
            Some(w) => w.non_negative()?,
            None => 1.0,
        };
        if let Some(first) = seen.insert((i.min(j), i.max(j)), e) {
            return Err(item.inconsistent(format!(
                "duplicate edge {i}-{j} (also {}[{first}])",
                edges_node.path
            )));
        }
        edges.push(EdgeSpec { i, j, weight });
    }
    Ok(edges)
}

fn leader(node: &Node<'_>, m: usize, base: &Path) -> Result<LeaderSpec> {
    let obj = node.map()?;
    if obj.req("type")?.variant(schema::LEADER_TYPES)? == "arm" {
        return master(node, m, base);
    }
    curve(node, m)
}

/// An analytic leader (`leader`, or a master's `drive.reference`).
fn curve(node: &Node<'_>, m: usize) -> Result<LeaderSpec> {
    let obj = node.map()?;
    let kind = obj.req("type")?.variant(schema::CURVE_TYPES)?;
    let optional = |key: &str| -> Result<Vec<f64>> {
        match obj.opt(key) {
            Some(v) => v.coordinates(m),
            None => Ok(vec![0.0; m]),
        }
    };
    Ok(match kind {
        "circle" => {
            obj.only(schema::CIRCLE)?;
            if m < 2 {
                return Err(node.inconsistent(format!(
                    "a circle needs at least 2 joints, the model has {m}"
                )));
            }
            let joints = match obj.opt("joints") {
                None => [0, 1],
                Some(j) => generated::joint_pair(&j, m)?,
            };
            LeaderSpec::Circle {
                radius: obj.req("radius")?.non_negative()?,
                omega: obj.req("omega")?.number()?,
                center: optional("center")?,
                joints,
            }
        }
        "constant" => {
            obj.only(schema::CONSTANT)?;
            LeaderSpec::Constant {
                position: obj.req("position")?.coordinates(m)?,
            }
        }
        "polynomial" => {
            obj.only(schema::POLYNOMIAL)?;
            let rows = obj.req("coefficients")?;
            let mut coefficients = Vec::with_capacity(m);
            for axis in rows.array_of_len(m, &format!("{m} axes (joints of the model)"))? {
                let c = axis.array()?;
                if c.len() > MAX_POLY_COEFFS {
                    return Err(ScenarioError::Shape {
                        path: axis.path.clone(),
                        expected: format!(
                            "at most {MAX_POLY_COEFFS} coefficients (degree {})",
                            MAX_POLY_COEFFS - 1
                        ),
                        found: c.len(),
                    });
                }
                coefficients.push(c.iter().map(Node::number).collect::<Result<Vec<f64>>>()?);
            }
            LeaderSpec::Polynomial { coefficients }
        }
        "sinusoid" => {
            obj.only(schema::SINUSOID)?;
            LeaderSpec::Sinusoid {
                amplitude: obj.req("amplitude")?.coordinates(m)?,
                omega: obj.req("omega")?.coordinates(m)?,
                phase: optional("phase")?,
                offset: optional("offset")?,
            }
        }
        other => return Err(unhandled(node, other)),
    })
}

/// `leader` of type `arm`: a master arm with the team's m joints, its state at t = 0 and
/// its drive.
fn master(node: &Node<'_>, m: usize, base: &Path) -> Result<LeaderSpec> {
    let obj = node.object(schema::MASTER)?;
    let arm_node = obj.req("arm")?;
    let arm = arm(&arm_node, base)?;
    if arm.joints() != m {
        return Err(arm_node.inconsistent(format!(
            "the master arm has {} joints, the team's arms have {m}: a master leads in the agents' joint space",
            arm.joints()
        )));
    }
    let initial_node = obj.req("initial")?;
    let init = initial_node.object(schema::MASTER_INITIAL)?;
    let initial = MasterInitialSpec {
        q: init.req("q")?.coordinates(m)?,
        qd: match init.opt("qd") {
            Some(v) => v.coordinates(m)?,
            None => vec![0.0; m],
        },
    };
    let drive_node = obj.req("drive")?;
    let d = drive_node.map()?;
    let servo = match d.opt("servo") {
        Some(s) => match s.variant(schema::SERVOS)? {
            "sampled" => mms_core::Servo::Sampled,
            _ => mms_core::Servo::Continuous,
        },
        None => mms_core::Servo::Continuous,
    };
    let drive = match d.req("type")?.variant(schema::DRIVE_TYPES)? {
        "track" => {
            d.only(schema::TRACK)?;
            let reference = d.req("reference")?;
            let kind = reference.map()?.req("type")?;
            if kind.string()? == "arm" {
                return Err(kind.inconsistent(
                    "a master tracks an analytic leader (circle, constant, polynomial or sinusoid), not another arm",
                ));
            }
            DriveSpec::Track {
                reference: Box::new(curve(&reference, m)?),
                kp: d.req("kp")?.positive()?,
                kd: d.req("kd")?.positive()?,
                servo,
            }
        }
        "torque" => {
            d.only(schema::TORQUE)?;
            let optional = |key: &str| -> Result<Vec<f64>> {
                match d.opt(key) {
                    Some(v) => v.coordinates(m),
                    None => Ok(vec![0.0; m]),
                }
            };
            DriveSpec::Torque {
                offset: optional("offset")?,
                amplitude: d.req("amplitude")?.coordinates(m)?,
                frequency: d.req("frequency")?.non_negative()?,
                phase: optional("phase")?,
                servo,
            }
        }
        other => return Err(unhandled(&drive_node, other)),
    };
    Ok(LeaderSpec::Arm {
        arm: Box::new(arm),
        initial,
        drive,
    })
}

/// Relative tolerance of the closedness check Σ_i η_si = 0.
pub(crate) const CLOSURE_TOLERANCE: f64 = 1e-9;

fn formations(node: &Node<'_>, n: usize, m: usize) -> Result<Vec<FormationSpec>> {
    let items = node.array()?;
    let untils = schedule(node, &items, "formation", schema::FORMATION)?;
    let mut out = Vec::with_capacity(items.len());
    for (item, until) in items.iter().zip(untils) {
        let obj = item.map()?;
        let (key, offsets_node) = generated::choose(&obj, "offsets", schema::FORMATION_GENERATORS)?;
        let offsets = match key {
            "offsets" => offsets_node.matrix(n, m, &format!("{n} offsets (agents.count)"))?,
            name => generated::formation(name, &offsets_node, n, m)?,
        };
        let mut sum = vec![0.0f64; m];
        let mut scale = 1.0f64;
        for row in &offsets {
            for (s, x) in sum.iter_mut().zip(row) {
                *s += x;
                scale = scale.max(x.abs());
            }
        }
        if sum
            .iter()
            .any(|s| s.abs() > CLOSURE_TOLERANCE * scale * n as f64)
        {
            let shown: Vec<String> = sum.iter().map(|s| num(*s)).collect();
            return Err(offsets_node.inconsistent(format!(
                "formation is not closed: the offsets sum to [{}], they must sum to 0 (docs/model.md#formations)",
                shown.join(", ")
            )));
        }
        out.push(FormationSpec { until, offsets });
    }
    Ok(out)
}

fn shaping(node: &Node<'_>) -> Result<Shaping<f64>> {
    let obj = node.object(schema::SHAPING)?;
    Ok(Shaping {
        kind: obj.req("type")?.named()?,
        gain: obj.req("gain")?.positive()?,
    })
}

fn controller(node: &Node<'_>) -> Result<ControllerSpec> {
    let obj = node.object(schema::CONTROLLER)?;
    Ok(ControllerSpec {
        alpha1: obj.req("alpha1")?.positive()?,
        alpha2: obj.opt("alpha2").map(|a| a.positive()).transpose()?,
        beta: obj.req("beta")?.positive()?,
        phi: shaping(&obj.req("phi")?)?,
        psi: shaping(&obj.req("psi")?)?,
    })
}

/// The most periods one run may have (1e9: hours of computing per run).
const MAX_PERIODS: f64 = 1e9;

fn simulation(node: &Node<'_>) -> Result<SimulationSpec> {
    let obj = node.object(schema::SIMULATION)?;
    let dt = obj.req("dt")?.positive()?;
    let duration_node = obj.req("duration")?;
    let duration = duration_node.positive()?;
    if duration < dt {
        return Err(duration_node.range_error(format!(
            "must be >= simulation.dt = {}, got {}",
            num(dt),
            num(duration)
        )));
    }
    let periods = (duration / dt).round();
    if periods > MAX_PERIODS {
        return Err(duration_node.range_error(format!(
            "duration / dt = {periods:e} periods, at most {MAX_PERIODS:e} (is simulation.dt in seconds?)"
        )));
    }
    let integrator = match obj.opt("integrator") {
        Some(i) => i.named()?,
        None => Integrator::Rk4,
    };
    let substeps = match obj.opt("substeps") {
        None => 1,
        Some(s) => {
            let k = s.integer_at_least(1)?;
            u32::try_from(k)
                .map_err(|_| s.range_error(format!("must be <= {}, got {k}", u32::MAX)))?
        }
    };
    let discretization = match obj.opt("discretization") {
        Some(d) => d.named()?,
        None => Discretization::Explicit,
    };
    Ok(SimulationSpec {
        dt,
        duration,
        integrator,
        substeps,
        discretization,
    })
}

fn initial(node: &Node<'_>, n: usize, m: usize) -> Result<InitialSpec> {
    let obj = node.object(schema::INITIAL)?;
    let one = |key: &str| -> Result<InitialValueSpec> {
        let v = obj.req(key)?;
        match v.value {
            Value::Object(_) => {
                let u = v.object(schema::UNIFORM)?.req("uniform")?;
                let per_joint = u.array()?.first().is_some_and(|e| e.value.is_array());
                if per_joint {
                    let rows = u.array_of_len(m, &format!("{m} ranges [low, high], one per joint"))?;
                    Ok(InitialValueSpec::PerJoint(
                        rows.iter().map(uniform_range).collect::<Result<_>>()?,
                    ))
                } else {
                    let (low, high) = uniform_range(&u)?;
                    Ok(InitialValueSpec::Uniform { low, high })
                }
            }
            Value::Array(_) => Ok(InitialValueSpec::Explicit(v.matrix(
                n,
                m,
                &format!("{n} rows (agents.count)"),
            )?)),
            _ => Err(v.type_error(
                "{\"uniform\": [low, high]}, {\"uniform\": [[low, high], …]} (one per joint) or an n×m array",
            )),
        }
    };
    Ok(InitialSpec {
        q: one("q")?,
        qd: one("qd")?,
        a: one("a")?,
    })
}

/// One range `[low, high]` of `initial.*.uniform` to draw from: low ≤ high, high − low finite.
fn uniform_range(u: &Node<'_>) -> Result<(f64, f64)> {
    let ends = u.array_of_len(2, "2 numbers [low, high]")?;
    let (low, high) = (ends[0].number()?, ends[1].number()?);
    if low > high {
        return Err(u.inconsistent(format!("low = {} is above high = {}", num(low), num(high))));
    }
    if !(high - low).is_finite() {
        return Err(u.inconsistent(format!(
            "high - low overflows: [{}, {}] is too wide to draw from",
            num(low),
            num(high)
        )));
    }
    Ok((low, high))
}

fn settle(node: &Node<'_>) -> Result<SettleSpec> {
    let obj = node.object(schema::SETTLE)?;
    Ok(SettleSpec {
        formation: obj.req("formation")?.positive()?,
        centroid: obj.req("centroid")?.positive()?,
        velocity: obj.req("velocity")?.positive()?,
        estimator: obj.req("estimator")?.positive()?,
        tracking: obj.req("tracking")?.positive()?,
        window: match obj.opt("window") {
            Some(w) => w.positive()?,
            None => DEFAULT_SETTLE_WINDOW,
        },
        hold: match obj.opt("hold") {
            Some(h) => h.non_negative()?,
            None => 0.0,
        },
    })
}

fn sweep(node: &Node<'_>) -> Result<SweepSpec> {
    let obj = node.object(schema::SWEEP)?;
    Ok(SweepSpec {
        runs: obj.req("runs")?.integer_at_least(1)?,
        seed: obj.req("seed")?.integer()?,
    })
}

/// A `type` the schema lists but the validator has no arm for: a bug of mms, reported as an
/// error rather than read as some default.
fn unhandled(node: &Node<'_>, name: &str) -> ScenarioError {
    node.inconsistent(format!(
        "type \"{name}\" is listed in the format but not implemented (a bug of mms)"
    ))
}

/// `imperfections` (docs/scenario.md#imperfections): every key optional; vectors in R^m.
/// `torque_limit: "urdf"`: per agent, the `effort` limits of its true arm's URDF file (the
/// plant's arm if `plant` gives one, else the agent's); an error naming the agent, or the
/// file and joint, where there is no such limit.
fn urdf_effort_limits(
    node: &Node<'_>,
    agents: &AgentsSpec,
    plant: Option<&PlantSpec>,
) -> Result<Vec<Vec<f64>>> {
    (0..agents.count)
        .map(|i| {
            let true_arm = plant.and_then(|p| p.team.as_ref()?.arm(i));
            let arm = true_arm.unwrap_or_else(|| agents.arm(i));
            let ArmSpec::Urdf { path, .. } = arm else {
                return Err(node.inconsistent(format!(
                    "\"urdf\" takes the effort limits of URDF files, and agent {i}'s arm is not a urdf arm"
                )));
            };
            arm.joint_table()
                .into_iter()
                .map(|(name, l)| {
                    if l.effort.is_finite() {
                        Ok(l.effort)
                    } else {
                        Err(node.inconsistent(format!(
                            "\"urdf\": {}: joint \"{name}\" has no effort limit (<limit effort> > 0)",
                            path.display()
                        )))
                    }
                })
                .collect()
        })
        .collect()
}

fn imperfections(node: &Node<'_>, agents: &AgentsSpec, base: &Path) -> Result<ImperfectionsSpec> {
    let (n, m) = (agents.count, agents.joints());
    let obj = node.object(schema::IMPERFECTIONS)?;
    let plant = match obj.opt("plant") {
        None => None,
        Some(p) => {
            let o = p.object(schema::PLANT)?;
            let team = team(&o, &p, n, &["arm", "arms"], base)?;
            if let Some(first) = team.as_ref().and_then(|t| t.arm(0))
                && first.joints() != m
            {
                return Err(p.inconsistent(format!(
                    "the true arm has {} joints, the nominal arms {m}",
                    first.joints()
                )));
            }
            let mismatch = match o.opt("mismatch") {
                None => None,
                Some(mm) => {
                    let r_node = mm.object(schema::MISMATCH)?.req("relative")?;
                    let relative = r_node.non_negative()?;
                    if relative >= 1.0 {
                        return Err(r_node.range_error(format!(
                            "must be < 1 (a factor 1 + δ, |δ| ≤ r, must stay positive), got {}",
                            num(relative)
                        )));
                    }
                    Some(MismatchSpec { relative })
                }
            };
            Some(PlantSpec { team, mismatch })
        }
    };
    let positive_vector = |v: &Node<'_>| -> Result<Vec<f64>> {
        v.array_of_len(m, &format!("{m} coordinates"))?
            .iter()
            .map(Node::positive)
            .collect()
    };
    let torque_limit = match obj.opt("torque_limit") {
        None => None,
        Some(t) if matches!(t.value, Value::String(_)) => {
            if t.string()? != "urdf" {
                return Err(t.range_error(format!(
                    "expected \"urdf\" (the files' effort limits), {m} numbers or {n} rows, got \"{}\"",
                    t.string()?
                )));
            }
            Some(TorqueLimitSpec::Urdf(urdf_effort_limits(
                &t,
                agents,
                plant.as_ref(),
            )?))
        }
        Some(t) => {
            let items = t.array()?;
            if items
                .first()
                .is_some_and(|i| matches!(i.value, Value::Array(_)))
            {
                let rows = t.array_of_len(n, &format!("{n} rows (agents.count) or {m} numbers"))?;
                Some(TorqueLimitSpec::PerAgent(
                    rows.iter().map(positive_vector).collect::<Result<_>>()?,
                ))
            } else {
                Some(TorqueLimitSpec::Same(positive_vector(&t)?))
            }
        }
    };
    let disturbance = match obj.opt("disturbance") {
        None => None,
        Some(d) => {
            let o = d.object(schema::DISTURBANCE)?;
            Some(DisturbanceSpec {
                kind: o.req("type")?.named()?,
                amplitude: o.req("amplitude")?.coordinates(m)?,
                frequency: o.req("frequency")?.non_negative()?,
                phase_step: match o.opt("phase_step") {
                    Some(p) => p.number()?,
                    None => 0.0,
                },
            })
        }
    };
    let noise = match obj.opt("noise") {
        None => None,
        Some(v) => {
            let o = v.object(schema::NOISE)?;
            let sigma = |k: &str| -> Result<f64> { o.opt(k).map_or(Ok(0.0), |s| s.non_negative()) };
            Some(NoiseSpec {
                q: sigma("q")?,
                qd: sigma("qd")?,
            })
        }
    };
    let delay = match obj.opt("delay") {
        None => 0,
        Some(d) => {
            let k = d.integer()?;
            if k > MAX_DELAY {
                return Err(d.range_error(format!("must be <= {MAX_DELAY} periods, got {k}")));
            }
            k
        }
    };
    let packet_loss = match obj.opt("packet_loss") {
        None => 0.0,
        Some(p) => {
            let v = p.non_negative()?;
            if v >= 1.0 {
                return Err(p.range_error(format!(
                    "must be in [0, 1) (a probability; 1 would cut every link), got {}",
                    num(v)
                )));
            }
            v
        }
    };
    Ok(ImperfectionsSpec {
        plant,
        torque_limit,
        disturbance,
        noise,
        delay,
        packet_loss,
    })
}

/// The longest communication delay (periods): the packet ring holds d + 1 periods.
const MAX_DELAY: u64 = 100_000;
