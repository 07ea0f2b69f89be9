//! The keys of the format (docs/scenario.md) at each place in a scenario, shared by the validator
//! (unknown keys are errors) and the overrides (a path outside the format is an error).

/// Top level.
pub(crate) const TOP: &[&str] = &[
    "name",
    "description",
    "agents",
    "graph",
    "leader",
    "formations",
    "controller",
    "simulation",
    "initial",
    "settle",
    "sweep",
    "imperfections",
];
/// `imperfections`.
pub(crate) const IMPERFECTIONS: &[&str] = &[
    "plant",
    "torque_limit",
    "disturbance",
    "noise",
    "delay",
    "packet_loss",
];
/// `imperfections.plant`.
pub(crate) const PLANT: &[&str] = &["arm", "arms", "mismatch"];
/// `imperfections.plant.mismatch`.
pub(crate) const MISMATCH: &[&str] = &["relative"];
/// `imperfections.disturbance`.
pub(crate) const DISTURBANCE: &[&str] = &["type", "amplitude", "frequency", "phase_step"];
/// `imperfections.noise`.
pub(crate) const NOISE: &[&str] = &["q", "qd"];
/// `agents` (`model` is the first format's name of `arm`).
pub(crate) const AGENTS: &[&str] = &["count", "arm", "arms", "model"];
/// `agents.arm.type`.
pub(crate) const ARM_TYPES: &[&str] = &["planar2", "planar", "urdf"];
/// `agents.arm` of type `planar2`.
pub(crate) const PLANAR2: &[&str] = &[
    "type", "m1", "m2", "l1", "l2", "lc1", "lc2", "i1", "i2", "g",
];
/// `agents.arm` of type `planar`.
pub(crate) const PLANAR: &[&str] = &["type", "links", "g", "payload"];
/// `agents.arm.links[k]` of a `planar` arm.
pub(crate) const PLANAR_LINK: &[&str] = &["length", "mass", "com", "inertia"];
/// `agents.arm` of type `urdf`.
pub(crate) const URDF: &[&str] = &["type", "path", "tip", "root", "lock", "gravity", "payload"];
/// `agents.arm.payload`.
pub(crate) const PAYLOAD: &[&str] = &["mass", "com"];
/// Every arm key, for an arm whose type is not (yet) known.
const ARM_ANY: &[&str] = &[
    "type", "m1", "m2", "l1", "l2", "lc1", "lc2", "i1", "i2", "g", "links", "path", "tip", "root",
    "lock", "gravity", "payload",
];
/// The graph generators, each a key that may stand instead of `edges`.
pub(crate) const GRAPH_GENERATORS: &[&str] = &[
    "ring", "path", "star", "complete", "grid", "random", "nearest",
];
/// `graph` as one object: `edges` or one generator, and `pinning`.
pub(crate) const GRAPH: &[&str] = &[
    "edges", "ring", "path", "star", "complete", "grid", "random", "nearest", "pinning",
];
/// `graph[s]` of a switching graph.
pub(crate) const GRAPH_PIECE: &[&str] = &[
    "until", "edges", "ring", "path", "star", "complete", "grid", "random", "nearest", "pinning",
];
/// `graph.ring`, `graph.path`, `graph.star`, `graph.complete`.
pub(crate) const PLAIN_GRAPH: &[&str] = &["weight"];
/// `graph.grid`.
pub(crate) const GRID_GRAPH: &[&str] = &["rows", "cols", "weight"];
/// `graph.random`.
pub(crate) const RANDOM_GRAPH: &[&str] = &["p", "seed", "weight"];
/// `graph.nearest`.
pub(crate) const NEAREST_GRAPH: &[&str] = &["k", "seed", "weight"];
/// The keys of graph generator `name` (one of [`GRAPH_GENERATORS`]).
pub(crate) fn graph_generator(name: &str) -> &'static [&'static str] {
    match name {
        "grid" => GRID_GRAPH,
        "random" => RANDOM_GRAPH,
        "nearest" => NEAREST_GRAPH,
        _ => PLAIN_GRAPH,
    }
}
/// `graph.pinning` as a rule rather than a list.
pub(crate) const PINNING_RULE: &[&str] = &["first", "every", "fraction", "seed", "gain"];
/// The rules of [`PINNING_RULE`], exactly one of which is given.
pub(crate) const PINNING_RULES: &[&str] = &["first", "every", "fraction"];
/// `leader.type`.
pub(crate) const LEADER_TYPES: &[&str] = &["circle", "constant", "polynomial", "sinusoid", "arm"];
/// The analytic leaders, which a master's `track` drive may follow.
pub(crate) const CURVE_TYPES: &[&str] = &["circle", "constant", "polynomial", "sinusoid"];
/// `leader` of type `arm`.
pub(crate) const MASTER: &[&str] = &["type", "arm", "initial", "drive"];
/// `leader.initial` of a master arm.
pub(crate) const MASTER_INITIAL: &[&str] = &["q", "qd"];
/// `leader.drive.type`.
pub(crate) const DRIVE_TYPES: &[&str] = &["track", "torque"];
/// `leader.drive` of type `track`.
pub(crate) const TRACK: &[&str] = &["type", "reference", "kp", "kd", "servo"];
/// `leader.drive` of type `torque`.
pub(crate) const TORQUE: &[&str] = &["type", "offset", "amplitude", "frequency", "phase", "servo"];
/// `leader.drive.servo`.
pub(crate) const SERVOS: &[&str] = &["continuous", "sampled"];
/// Every drive key, for a drive whose type is not (yet) known.
const DRIVE_ANY: &[&str] = &[
    "type",
    "reference",
    "kp",
    "kd",
    "servo",
    "offset",
    "amplitude",
    "frequency",
    "phase",
];
/// `leader` of type `circle`.
pub(crate) const CIRCLE: &[&str] = &["type", "radius", "omega", "center", "joints"];
/// `leader` of type `constant`.
pub(crate) const CONSTANT: &[&str] = &["type", "position"];
/// `leader` of type `polynomial`.
pub(crate) const POLYNOMIAL: &[&str] = &["type", "coefficients"];
/// `leader` of type `sinusoid`.
pub(crate) const SINUSOID: &[&str] = &["type", "amplitude", "omega", "phase", "offset"];
/// Every leader key, for a leader whose type is not (yet) known.
const LEADER_ANY: &[&str] = &[
    "type",
    "radius",
    "omega",
    "center",
    "joints",
    "position",
    "coefficients",
    "amplitude",
    "phase",
    "offset",
    "arm",
    "initial",
    "drive",
];
/// The keys of an analytic leader of type `name` (`leader`, or a master's reference).
fn curve_keys(name: Option<&str>) -> &'static [&'static str] {
    match name {
        Some("circle") => CIRCLE,
        Some("constant") => CONSTANT,
        Some("polynomial") => POLYNOMIAL,
        Some("sinusoid") => SINUSOID,
        Some("arm") => MASTER,
        _ => LEADER_ANY,
    }
}
/// The keys of an arm of type `name`.
fn arm_keys(name: Option<&str>) -> &'static [&'static str] {
    match name {
        Some("planar2") => PLANAR2,
        Some("planar") => PLANAR,
        Some("urdf") => URDF,
        _ => ARM_ANY,
    }
}
/// The formation generators, each a key that may stand instead of `offsets`.
pub(crate) const FORMATION_GENERATORS: &[&str] = &["polygon", "line", "grid"];
/// `formations[s]`: `offsets` or one generator.
pub(crate) const FORMATION: &[&str] = &["until", "offsets", "polygon", "line", "grid"];
/// `formations[s].polygon`.
pub(crate) const POLYGON: &[&str] = &["radius", "phase", "joints"];
/// `formations[s].line`.
pub(crate) const LINE: &[&str] = &["spacing", "joint"];
/// `formations[s].grid`.
pub(crate) const GRID_FORMATION: &[&str] = &["rows", "cols", "spacing", "joints"];
/// The keys of formation generator `name` (one of [`FORMATION_GENERATORS`]).
pub(crate) fn formation_generator(name: &str) -> &'static [&'static str] {
    match name {
        "polygon" => POLYGON,
        "line" => LINE,
        _ => GRID_FORMATION,
    }
}
/// `controller`.
pub(crate) const CONTROLLER: &[&str] = &["alpha1", "alpha2", "beta", "phi", "psi"];
/// `controller.phi`, `controller.psi`.
pub(crate) const SHAPING: &[&str] = &["type", "gain"];
/// `simulation`.
pub(crate) const SIMULATION: &[&str] =
    &["dt", "duration", "integrator", "substeps", "discretization"];
/// `initial`.
pub(crate) const INITIAL: &[&str] = &["q", "qd", "a"];
/// `initial.q` as a distribution.
pub(crate) const UNIFORM: &[&str] = &["uniform"];
/// `settle`: the tolerances in the order of `mms_core::Metric::ALL`, then the window and the
/// hold.
pub(crate) const SETTLE: &[&str] = &[
    "formation",
    "centroid",
    "velocity",
    "estimator",
    "tracking",
    "window",
    "hold",
];
/// `sweep`.
pub(crate) const SWEEP: &[&str] = &["runs", "seed"];

/// The keys an object at `path` may hold (`path` with array indices written `#`), given the
/// object's `type` as it stands (it picks the keys of a leader). `None`: the format has no
/// object there.
pub(crate) fn object_keys(
    path: &[&str],
    type_name: Option<&str>,
) -> Option<&'static [&'static str]> {
    let type_of = || type_name;
    Some(match path {
        [] => TOP,
        ["agents"] => AGENTS,
        ["imperfections"] => IMPERFECTIONS,
        ["imperfections", "plant"] => PLANT,
        ["imperfections", "plant", "mismatch"] => MISMATCH,
        ["imperfections", "disturbance"] => DISTURBANCE,
        ["imperfections", "noise"] => NOISE,
        ["imperfections", "plant", "arm"]
        | ["imperfections", "plant", "arms", "#"]
        | ["agents", "model" | "arm"]
        | ["agents", "arms", "#"]
        | ["leader", "arm"] => arm_keys(type_of()),
        ["imperfections", "plant", "arm", "links", "#"]
        | ["imperfections", "plant", "arms", "#", "links", "#"]
        | ["agents", "model" | "arm", "links", "#"]
        | ["agents", "arms", "#", "links", "#"]
        | ["leader", "arm", "links", "#"] => PLANAR_LINK,
        ["imperfections", "plant", "arm", "payload"]
        | ["imperfections", "plant", "arms", "#", "payload"]
        | ["agents", "model" | "arm", "payload"]
        | ["agents", "arms", "#", "payload"]
        | ["leader", "arm", "payload"] => PAYLOAD,
        ["graph"] => GRAPH,
        ["graph", "#"] => GRAPH_PIECE,
        ["graph", "pinning"] | ["graph", "#", "pinning"] => PINNING_RULE,
        ["graph", generator] | ["graph", "#", generator]
            if GRAPH_GENERATORS.contains(generator) =>
        {
            graph_generator(generator)
        }
        ["leader"] | ["leader", "drive", "reference"] => curve_keys(type_of()),
        ["leader", "initial"] => MASTER_INITIAL,
        ["leader", "drive"] => match type_of() {
            Some("track") => TRACK,
            Some("torque") => TORQUE,
            _ => DRIVE_ANY,
        },
        ["formations", "#"] => FORMATION,
        ["formations", "#", generator] if FORMATION_GENERATORS.contains(generator) => {
            formation_generator(generator)
        }
        ["controller"] => CONTROLLER,
        ["controller", "phi" | "psi"] => SHAPING,
        ["simulation"] => SIMULATION,
        ["initial"] => INITIAL,
        ["initial", "q" | "qd" | "a"] => UNIFORM,
        ["settle"] => SETTLE,
        ["sweep"] => SWEEP,
        _ => return None,
    })
}
