//! Malformed scenarios, table-driven: each is the paper with one thing broken, and the
//! error must name the field path and say what was expected — the exact message.

use mms_scenario::{Scenario, ScenarioError};
use serde_json::{Value, json};

fn paper() -> Value {
    serde_json::from_str(mms_scenario::PAPER_JSON).expect("paper.json parses")
}

/// The paper with the value at JSON pointer `at` replaced (or added to its object).
fn set(at: &str, value: Value) -> Value {
    let mut v = paper();
    let (parent, key) = at.rsplit_once('/').expect("pointer");
    match v.pointer_mut(parent).expect("parent exists") {
        Value::Object(map) => {
            map.insert(key.to_owned(), value);
        }
        Value::Array(items) => items[key.parse::<usize>().expect("index")] = value,
        _ => panic!("{at}: parent is not a container"),
    }
    v
}

/// The paper without the key at `at`.
fn remove(at: &str) -> Value {
    let mut v = paper();
    let (parent, key) = at.rsplit_once('/').expect("pointer");
    v.pointer_mut(parent)
        .and_then(Value::as_object_mut)
        .expect("object")
        .remove(key)
        .expect("key exists");
    v
}

/// The paper with key `from` of the object at `at` renamed to `to`.
fn rename(at: &str, from: &str, to: &str) -> Value {
    let mut v = paper();
    let obj = v
        .pointer_mut(at)
        .and_then(Value::as_object_mut)
        .expect("object");
    let x = obj.remove(from).expect("key exists");
    obj.insert(to.to_owned(), x);
    v
}

fn switching(pinning1: Value) -> Value {
    set(
        "/graph",
        json!([
            {"until": 10.0, "edges": [[0, 2], [0, 3], [4, 5]], "pinning": [1, 1, 0, 0, 1, 0]},
            {"edges": [[0, 1]], "pinning": pinning1}
        ]),
    )
}

fn polynomial_leader(coefficients: Value) -> Value {
    set(
        "/leader",
        json!({"type": "polynomial", "coefficients": coefficients}),
    )
}

/// A master arm (the paper's) tracking the paper's circle, with `edit` applied to it.
fn master(edit: impl FnOnce(&mut Value)) -> Value {
    let arm = paper()["agents"]["model"].clone();
    let mut leader = json!({
        "type": "arm",
        "arm": arm,
        "initial": {"q": [30, 0], "qd": [0, 4.71238898038469]},
        "drive": {
            "type": "track",
            "reference": {"type": "circle", "radius": 30, "omega": 0.15707963267948966},
            "kp": 100,
            "kd": 20
        }
    });
    edit(&mut leader);
    set("/leader", leader)
}

#[rustfmt::skip]
fn cases() -> Vec<(Value, &'static str, &'static str)> {
    let offsets0 = json!([[1.5, 1.7320508075688772], [2, 0], [1, -1.7320508075688772],
                          [-1, -1.7320508075688772], [-2, 0], [-1, 1.7320508075688772]]);
    vec![
        (set("/formations/1/offsets/3", json!([1, 2, 3])), "formations[1].offsets[3]", "formations[1].offsets[3]: expected 2 coordinates, got 3"),
        (set("/graph/edges/2", json!([7, 5, 1.0])), "graph.edges[2]", "graph.edges[2]: agent 7 out of range 0..6"),
        (set("/simulation/dt", json!(-0.01)), "simulation.dt", "simulation.dt: must be > 0, got -0.01"),
        (rename("/controller", "alpha1", "alhpa1"), "controller", "controller: unknown field \"alhpa1\", expected one of alpha1, alpha2, beta, phi, psi"),
        (set("/simulation/dt", json!("0.01")), "simulation.dt", "simulation.dt: expected a number, got a string"),
        (set("/agents/model/m1", json!(-1)), "agents.model.m1", "agents.model.m1: must be > 0, got -1"),
        (set("/agents/model/lc2", json!(0)), "agents.model.lc2", "agents.model.lc2: must be > 0, got 0"),
        (set("/agents/model/i1", json!(-0.1)), "agents.model.i1", "agents.model.i1: must be >= 0, got -0.1"),
        (remove("/agents/model/g"), "agents.model", "agents.model: missing field \"g\""),
        (set("/agents/model/type", json!("planar3")), "agents.model.type", "agents.model.type: unknown value \"planar3\", expected one of planar2, planar, urdf"),
        (set("/agents/count", json!(7)), "graph.pinning", "graph.pinning: expected 7 entries (agents.count), got 6"),
        (set("/agents/count", json!(1.5)), "agents.count", "agents.count: expected an integer, got 1.5"),
        (set("/agents/count", json!(0)), "agents.count", "agents.count: must be >= 1, got 0"),
        (switching(json!([1, 0, 0, 0, 0])), "graph[1].pinning", "graph[1].pinning: expected 6 entries (agents.count), got 5"),
        (switching(json!([1, 0, 0, 0, 0, "x"])), "graph[1].pinning[5]", "graph[1].pinning[5]: expected a number, got a string"),
        (set("/graph", json!([{"edges": [], "pinning": [1, 1, 1, 1, 1, 1]}, {"until": 5, "edges": [], "pinning": [1, 1, 1, 1, 1, 1]}])), "graph[0]", "graph[0]: missing field \"until\""),
        (set("/graph", json!([{"until": 5, "edges": [], "pinning": [1, 1, 1, 1, 1, 1]}, {"until": 9, "edges": [], "pinning": [1, 1, 1, 1, 1, 1]}])), "graph[1].until", "graph[1].until: the last graph must not have \"until\" (it lasts to the end of the run)"),
        (set("/graph", json!([{"until": 5, "edges": [], "pinning": [1, 1, 1, 1, 1, 1], "weights": []}, {"edges": [], "pinning": [1, 1, 1, 1, 1, 1]}])), "graph[0]", "graph[0]: unknown field \"weights\", expected one of until, edges, ring, path, star, complete, grid, random, nearest, pinning"),
        (set("/graph/until", json!(5)), "graph", "graph: unknown field \"until\", expected one of edges, ring, path, star, complete, grid, random, nearest, pinning"),
        (set("/graph/pinning", json!([1, 1, 0, 0, 1])), "graph.pinning", "graph.pinning: expected 6 entries (agents.count), got 5"),
        (set("/graph/pinning/3", json!(-1)), "graph.pinning[3]", "graph.pinning[3]: must be >= 0, got -1"),
        (set("/graph/edges/1", json!([2, 2])), "graph.edges[1]", "graph.edges[1]: self-loop at agent 2 (an agent is not its own neighbour)"),
        (set("/graph/edges/2", json!([2, 0, 1.0])), "graph.edges[2]", "graph.edges[2]: duplicate edge 2-0 (also graph.edges[0])"),
        (set("/graph/edges/0/2", json!(-1)), "graph.edges[0][2]", "graph.edges[0][2]: must be >= 0, got -1"),
        (set("/graph/edges/0", json!([0])), "graph.edges[0]", "graph.edges[0]: expected 2 or 3 entries ([i, j] or [i, j, weight]), got 1"),
        (set("/graph/edges/0/0", json!(1.5)), "graph.edges[0][0]", "graph.edges[0][0]: expected an integer, got 1.5"),
        (set("/graph/edges/0/1", json!(-2)), "graph.edges[0][1]", "graph.edges[0][1]: must be >= 0, got -2"),
        (set("/graph", json!(5)), "graph", "graph: expected an object {\"edges\", \"pinning\"} or a list of them with \"until\", got a number"),
        (set("/graph", json!([])), "graph", "graph: expected at least 1 graph piece, got 0"),
        (set("/formations/1/until", json!(10.0)), "formations[1].until", "formations[1].until: must be > formations[0].until = 15, got 10"),
        (set("/formations/0/until", json!(-1)), "formations[0].until", "formations[0].until: must be > 0, got -1"),
        (set("/formations/2/until", json!(60.0)), "formations[2].until", "formations[2].until: the last formation must not have \"until\" (it lasts to the end of the run)"),
        (remove("/formations/0/until"), "formations[0]", "formations[0]: missing field \"until\""),
        (set("/formations/0/offsets", json!([[0, 0], [0, 0], [0, 0], [0, 0], [0, 0]])), "formations[0].offsets", "formations[0].offsets: expected 6 offsets (agents.count), got 5"),
        (set("/formations/0/offsets", offsets0), "formations[0].offsets", "formations[0].offsets: formation is not closed: the offsets sum to [0.5, 0], they must sum to 0 (docs/model.md#formations)"),
        (set("/formations/0/offsets/2/1", json!(null)), "formations[0].offsets[2][1]", "formations[0].offsets[2][1]: expected a number, got null"),
        (set("/formations", json!({})), "formations", "formations: expected an array, got an object"),
        (set("/formations", json!([])), "formations", "formations: expected at least 1 formation piece, got 0"),
        (set("/formations/0/eta", json!([])), "formations[0]", "formations[0]: unknown field \"eta\", expected one of until, offsets, polygon, line, grid"),
        (set("/leader/type", json!("square")), "leader.type", "leader.type: unknown value \"square\", expected one of circle, constant, polynomial, sinusoid, arm"),
        (set("/leader/position", json!([0, 0])), "leader", "leader: unknown field \"position\", expected one of type, radius, omega, center, joints"),
        (set("/leader/center", json!([1, 2, 3])), "leader.center", "leader.center: expected 2 coordinates, got 3"),
        (set("/leader/radius", json!(-30)), "leader.radius", "leader.radius: must be >= 0, got -30"),
        (set("/leader/omega", json!(null)), "leader", "leader: missing field \"omega\""),
        (polynomial_leader(json!([[0, 1, 2, 3, 4, 5, 6, 7, 8], [0]])), "leader.coefficients[0]", "leader.coefficients[0]: expected at most 8 coefficients (degree 7), got 9"),
        (polynomial_leader(json!([[0, 1]])), "leader.coefficients", "leader.coefficients: expected 2 axes (joints of the model), got 1"),
        (set("/leader", json!({"type": "sinusoid", "amplitude": [1, 1], "omega": [1]})), "leader.omega", "leader.omega: expected 2 coordinates, got 1"),
        (set("/leader", json!({"type": "constant"})), "leader", "leader: missing field \"position\""),
        (master(|l| l["arm"] = json!({"type": "planar", "links": [{"length": 1, "mass": 1, "com": 0.5, "inertia": 0.1}]})), "leader.arm", "leader.arm: the master arm has 1 joints, the team's arms have 2: a master leads in the agents' joint space"),
        (master(|l| l["initial"]["q"] = json!([30])), "leader.initial.q", "leader.initial.q: expected 2 coordinates, got 1"),
        (master(|l| { l["initial"].as_object_mut().unwrap().remove("q"); }), "leader.initial", "leader.initial: missing field \"q\""),
        (master(|l| l["drive"]["reference"] = json!({"type": "arm"})), "leader.drive.reference.type", "leader.drive.reference.type: a master tracks an analytic leader (circle, constant, polynomial or sinusoid), not another arm"),
        (master(|l| l["drive"]["kp"] = json!(0)), "leader.drive.kp", "leader.drive.kp: must be > 0, got 0"),
        (master(|l| l["drive"]["servo"] = json!("fast")), "leader.drive.servo", "leader.drive.servo: unknown value \"fast\", expected one of continuous, sampled"),
        (master(|l| l["drive"]["type"] = json!("push")), "leader.drive.type", "leader.drive.type: unknown value \"push\", expected one of track, torque"),
        (master(|l| l["drive"] = json!({"type": "torque", "amplitude": [1, 2], "frequency": 1, "kp": 3})), "leader.drive", "leader.drive: unknown field \"kp\", expected one of type, offset, amplitude, frequency, phase, servo"),
        (master(|l| l["drive"] = json!({"type": "torque", "amplitude": [1], "frequency": 1})), "leader.drive.amplitude", "leader.drive.amplitude: expected 2 coordinates, got 1"),
        (master(|l| l["drive"] = json!({"type": "torque", "amplitude": [1, 2], "frequency": -1})), "leader.drive.frequency", "leader.drive.frequency: must be >= 0, got -1"),
        (master(|l| l["speed"] = json!(1)), "leader", "leader: unknown field \"speed\", expected one of type, arm, initial, drive"),
        (set("/controller/phi/type", json!("cubic")), "controller.phi.type", "controller.phi.type: unknown value \"cubic\", expected one of linear, tanh, sat"),
        (set("/controller/psi/gain", json!(0)), "controller.psi.gain", "controller.psi.gain: must be > 0, got 0"),
        (set("/controller/psi/slope", json!(1)), "controller.psi", "controller.psi: unknown field \"slope\", expected one of type, gain"),
        (set("/controller/alpha2", json!(-0.5)), "controller.alpha2", "controller.alpha2: must be > 0, got -0.5"),
        (set("/controller/beta", json!(0)), "controller.beta", "controller.beta: must be > 0, got 0"),
        (set("/controller/alpha1", json!(true)), "controller.alpha1", "controller.alpha1: expected a number, got a boolean"),
        (set("/simulation/integrator", json!("rk45")), "simulation.integrator", "simulation.integrator: unknown value \"rk45\", expected one of rk4, semi-implicit-euler, euler"),
        (set("/simulation/discretization", json!("implicit")), "simulation.discretization", "simulation.discretization: unknown value \"implicit\", expected one of explicit, implicit-local"),
        (set("/simulation/substeps", json!(0)), "simulation.substeps", "simulation.substeps: must be >= 1, got 0"),
        (set("/simulation/substeps", json!(2.5)), "simulation.substeps", "simulation.substeps: expected an integer, got 2.5"),
        (set("/simulation/substeps", json!(5_000_000_000u64)), "simulation.substeps", "simulation.substeps: must be <= 4294967295, got 5000000000"),
        (set("/simulation/duration", json!(0.001)), "simulation.duration", "simulation.duration: must be >= simulation.dt = 0.01, got 0.001"),
        (set("/simulation/duration", json!(-50)), "simulation.duration", "simulation.duration: must be > 0, got -50"),
        (set("/simulation/dt", json!(1e-300)), "simulation.duration", "simulation.duration: duration / dt = 4.999999999999999e301 periods, at most 1e9 (is simulation.dt in seconds?)"),
        (set("/initial/q/uniform", json!([6, -6])), "initial.q.uniform", "initial.q.uniform: low = 6 is above high = -6"),
        (set("/initial/qd/uniform", json!([-1e308, 1e308])), "initial.qd.uniform", "initial.qd.uniform: high - low overflows: [-1e308, 1e308] is too wide to draw from"),
        (set("/initial/q/uniform", json!([6])), "initial.q.uniform", "initial.q.uniform: expected 2 numbers [low, high], got 1"),
        (set("/initial/q/uniform", json!([[0, 1]])), "initial.q.uniform", "initial.q.uniform: expected 2 ranges [low, high], one per joint, got 1"),
        (set("/initial/q/uniform", json!([[0, 1], [1, 0.5]])), "initial.q.uniform[1]", "initial.q.uniform[1]: low = 1 is above high = 0.5"),
        (set("/initial/a/uniform", json!([[0, 1], [2]])), "initial.a.uniform[1]", "initial.a.uniform[1]: expected 2 numbers [low, high], got 1"),
        (set("/initial/a/uniform", json!([[0, 1], 2])), "initial.a.uniform[1]", "initial.a.uniform[1]: expected an array, got a number"),
        (set("/initial/q/normal", json!([0, 1])), "initial.q", "initial.q: unknown field \"normal\", expected one of uniform"),
        (set("/initial/a", json!([[0, 0]])), "initial.a", "initial.a: expected 6 rows (agents.count), got 1"),
        (set("/initial/a", json!([[0, 0], [0, 0], [0, 0], [0, 0], [0, 0], [0]])), "initial.a[5]", "initial.a[5]: expected 2 coordinates, got 1"),
        (set("/initial/qd", json!("random")), "initial.qd", "initial.qd: expected {\"uniform\": [low, high]}, {\"uniform\": [[low, high], …]} (one per joint) or an n×m array, got a string"),
        (remove("/initial/a"), "initial", "initial: missing field \"a\""),
        (set("/settle/velocity", json!(0)), "settle.velocity", "settle.velocity: must be > 0, got 0"),
        (remove("/settle/tracking"), "settle", "settle: missing field \"tracking\""),
        (set("/settle/position", json!(0.1)), "settle", "settle: unknown field \"position\", expected one of formation, centroid, velocity, estimator, tracking, window, hold"),
        (set("/settle/window", json!(0)), "settle.window", "settle.window: must be > 0, got 0"),
        (set("/settle/window", json!(-1.5)), "settle.window", "settle.window: must be > 0, got -1.5"),
        (set("/settle/window", json!("1s")), "settle.window", "settle.window: expected a number, got a string"),
        (set("/settle/window", json!([1.0])), "settle.window", "settle.window: expected a number, got an array"),
        (set("/sweep/runs", json!(0)), "sweep.runs", "sweep.runs: must be >= 1, got 0"),
        (set("/sweep/runs", json!(10.5)), "sweep.runs", "sweep.runs: expected an integer, got 10.5"),
        (set("/sweep/seed", json!(-1)), "sweep.seed", "sweep.seed: must be >= 0, got -1"),
        (set("/nmae", json!("x")), "", "(root): unknown field \"nmae\", expected one of name, description, agents, graph, leader, formations, controller, simulation, initial, settle, sweep, imperfections"),
        (remove("/name"), "", "(root): missing field \"name\""),
        (set("/name", json!(7)), "name", "name: expected a string, got a number"),
        (set("/description", json!(["x"])), "description", "description: expected a string, got an array"),
        (json!([1, 2]), "", "(root): expected an object, got an array"),
    ]
}

#[test]
fn malformed_values_name_the_field_path() {
    let cases = cases();
    assert!(cases.len() >= 30);
    for (value, path, message) in cases {
        match Scenario::from_value(value) {
            Ok(_) => panic!("accepted, expected: {message}"),
            Err(e) => {
                assert_eq!(e.to_string(), message);
                assert_eq!(e.path(), Some(path), "{message}");
            }
        }
    }
}

#[test]
fn malformed_text_gives_line_and_column() {
    let cases: &[(&str, usize, usize, &str)] = &[
        (
            "{\n  \"name\": \"x\",\n  oops }",
            3,
            3,
            "key must be a string",
        ),
        ("{\"name\": \"x\"} trailing", 1, 15, "trailing characters"),
        ("", 1, 0, "EOF while parsing a value"),
        ("{\"name\": 1e400}", 1, 14, "number out of range"),
        (
            "{\"name\": \"x\",\n\"agents\": [1, 2,]}",
            2,
            17,
            "trailing comma",
        ),
    ];
    for &(text, line, column, message) in cases {
        match Scenario::from_json(text) {
            Err(ScenarioError::Syntax {
                line: l,
                column: c,
                message: m,
            }) => {
                assert_eq!((l, c, m.as_str()), (line, column, message), "{text:?}");
            }
            other => panic!("{text:?}: expected a syntax error, got {other:?}"),
        }
    }
    let e = Scenario::from_json("{\n  \"name\": \"x\",\n  oops }").expect_err("syntax");
    assert_eq!(e.to_string(), "line 3, column 3: key must be a string");
    assert_eq!(e.path(), None);
}

#[test]
fn duplicate_keys_are_errors_with_their_path() {
    let text = mms_scenario::PAPER_JSON.replace("\"dt\": 0.01,", "\"dt\": 0.01, \"dt\": 0.02,");
    let e = Scenario::from_json(&text).expect_err("duplicate");
    assert!(
        matches!(e, ScenarioError::DuplicateKey { ref path, ref key, .. } if path == "simulation" && key == "dt"),
        "{e}"
    );
    assert!(
        e.to_string()
            .ends_with("simulation: duplicate key \"dt\" (line 23, column 33)"),
        "{e}"
    );

    let text = mms_scenario::PAPER_JSON.replace("[4, 5, 1.0]]", "[4, 5, 1.0]], \"edges\": []");
    let e = Scenario::from_json(&text).expect_err("duplicate");
    assert_eq!(e.path(), Some("graph"));
}

#[test]
fn missing_file_is_an_io_error_naming_it() {
    let e = Scenario::from_path(std::path::Path::new("/nonexistent/scenario.json"))
        .expect_err("missing");
    assert!(matches!(e, ScenarioError::Io { .. }));
    assert!(
        e.to_string().starts_with("/nonexistent/scenario.json: "),
        "{e}"
    );
}
