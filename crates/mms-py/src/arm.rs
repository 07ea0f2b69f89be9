//! `mms.Arm`: one manipulator's dynamics (docs/model.md#agents, docs/model.md#other-arms) —
//! H(q), C(q, q̇) q̇ + g(q), g(q), inverse and forward dynamics — for an arm of 1 to 7
//! joints: the paper's `planar2`, an n-link `planar` arm, or a serial chain read from URDF.
//! Every number comes from `mms_scenario::AnyArm`, the arm the simulations step; this module
//! only checks and converts the arguments.

use crate::Error;
use crate::convert::shape_text;
use mms_core::Planar2;
use mms_scenario::{AnyArm, ArmSpec, LoadedUrdf, PayloadSpec, Planar2Spec, PlanarLinkSpec};
use mms_urdf::{ChainChoice, UrdfChain};
use numpy::prelude::*;
use numpy::{PyArray1, PyArray2, PyUntypedArray};
use pyo3::exceptions::PyUserWarning;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyBytes, PyDict, PyMapping, PyString, PyTuple};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Arc;

/// The keys of one `planar` link, in the order of the scenario format.
const LINK_KEYS: [&str; 4] = ["length", "mass", "com", "inertia"];

/// One arm's dynamics, of any kind: `Arm.from_urdf`, `Arm.planar2`, `Arm.planar`, or
/// `Scenario.arm(i)`. Immutable.
#[pyclass(name = "Arm", module = "mms", frozen)]
#[derive(Debug, Clone)]
pub(crate) struct PyArm {
    spec: ArmSpec,
    arm: AnyArm,
}

impl PyArm {
    /// The arm of `spec`; what the core rejects is a `ValueError` with its message (for a URDF
    /// arm, after the file's path).
    pub(crate) fn from_spec(spec: ArmSpec) -> Result<Self, Error> {
        let arm = AnyArm::from_spec(&spec).map_err(|message| match &spec {
            ArmSpec::Urdf { path, .. } => Error::Argument(format!("{}: {message}", path.display())),
            _ => Error::Argument(message),
        })?;
        Ok(PyArm { spec, arm })
    }

    fn m(&self) -> usize {
        self.arm.joints()
    }

    /// `x` as m finite numbers.
    fn vector(&self, x: &Bound<'_, PyAny>, name: &str) -> Result<Vec<f64>, Error> {
        vector(x, name, self.m())
    }

    /// The rows `rows` makes of a URDF arm's chain, its link frame `name` and its link poses
    /// at q, as a NumPy array; the errors name `what` (the method), the frame and the arm
    /// kind.
    fn frame_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        name: &str,
        what: &str,
        rows: impl Fn(&UrdfChain, &mms_urdf::ChainFrame, &[mms_core::Pose<f64>]) -> Vec<Vec<f64>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (chain, frame, bodies) = self.frame_at(q, name, what)?;
        Ok(PyArray2::from_vec2(py, &rows(chain, frame, &bodies))?)
    }

    /// A URDF arm's chain, its link frame `name` and its link poses at q.
    fn frame_at(
        &self,
        q: &Bound<'_, PyAny>,
        name: &str,
        what: &str,
    ) -> Result<(&UrdfChain, &mms_urdf::ChainFrame, Vec<mms_core::Pose<f64>>), Error> {
        let q = self.vector(q, "q")?;
        let ArmSpec::Urdf { chain, .. } = &self.spec else {
            return Err(Error::Argument(format!(
                "{what}: only URDF arms have named frames, this arm is {}",
                self.kind()
            )));
        };
        let frame = chain.0.frame(name).ok_or_else(|| {
            Error::Argument(format!(
                "frame: no link \"{name}\" in the file (its links: {})",
                chain
                    .0
                    .frames
                    .iter()
                    .map(|f| format!("\"{}\"", f.name))
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
        })?;
        let bodies = self.arm.body_poses(&q).unwrap_or_default();
        Ok((&chain.0, frame, bodies))
    }

    /// The same arm without its payload, and the payload (for pickling).
    fn split_payload(&self) -> (ArmSpec, Option<PayloadSpec>) {
        let mut spec = self.spec.clone();
        let payload = match &mut spec {
            ArmSpec::Planar2(_) => None,
            ArmSpec::Planar { payload, .. } | ArmSpec::Urdf { payload, .. } => payload.take(),
        };
        (spec, payload)
    }
}

/// The paper's uniform arm, whose numbers are `Arm.planar2`'s defaults.
fn uniform() -> Planar2<f64> {
    Planar2::uniform()
}

/// The type name of `obj`, for messages.
fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "object".to_owned())
}

/// `obj` (a float64 NumPy array, or anything `numpy.asarray(obj, dtype=float64)` takes) as a
/// vector of `m` finite numbers; anything else is a `ValueError` naming `name` and the shape
/// expected.
pub(crate) fn vector(obj: &Bound<'_, PyAny>, name: &str, m: usize) -> Result<Vec<f64>, Error> {
    let expected = format!(
        "{name}: expected a float64 array of shape {}",
        shape_text(&[m])
    );
    let array: Bound<'_, PyUntypedArray> = match obj.cast::<PyArray1<f64>>() {
        Ok(a) => a.as_untyped().clone(),
        Err(_) => numpy::get_array_module(obj.py())
            .and_then(|np| np.call_method1("asarray", (obj, "float64")))
            .map_err(|e| Error::Argument(format!("{expected}, got a {} ({e})", type_name(obj))))?
            .cast_into::<PyUntypedArray>()
            .map_err(|_| Error::Argument(format!("{expected}, got a {}", type_name(obj))))?,
    };
    if array.shape() != [m] {
        return Err(Error::Argument(format!(
            "{expected}, got {}",
            shape_text(array.shape())
        )));
    }
    let typed = array.cast_into::<PyArray1<f64>>().map_err(|_| {
        Error::Argument(format!(
            "{expected}, got an array NumPy cannot view as float64"
        ))
    })?;
    let values: Vec<f64> = typed
        .try_readonly()
        .map_err(|e| Error::Argument(format!("{name}: cannot borrow the array: {e}")))?
        .as_array()
        .iter()
        .copied()
        .collect();
    finite(&values, &expected)?;
    Ok(values)
}

/// An error naming the first non-finite entry of `values`.
fn finite(values: &[f64], expected: &str) -> Result<(), Error> {
    match values.iter().position(|x| !x.is_finite()) {
        Some(k) => Err(Error::Argument(format!(
            "{expected} of finite numbers, got {} at index {k}",
            values[k]
        ))),
        None => Ok(()),
    }
}

/// What a number of an arm must be.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Range {
    /// > 0.
    Positive,
    /// ≥ 0.
    NonNegative,
    /// Any finite number.
    Finite,
}

/// `x` checked against `bound`; the error names `name`.
fn checked(name: &str, x: f64, bound: Range) -> Result<f64, Error> {
    let problem = if !x.is_finite() {
        Some("must be a finite number")
    } else {
        match bound {
            Range::Positive if x <= 0.0 => Some("must be > 0"),
            Range::NonNegative if x < 0.0 => Some("must be >= 0"),
            _ => None,
        }
    };
    match problem {
        Some(p) => Err(Error::Argument(format!("{name}: {p}, got {x}"))),
        None => Ok(x),
    }
}

/// A Python number (int or float, not bool) as f64; the error names `name`.
fn number(obj: &Bound<'_, PyAny>, name: &str) -> Result<f64, Error> {
    let wrong = || {
        Error::Argument(format!(
            "{name}: expected a number, got an object of type {}",
            type_name(obj)
        ))
    };
    if obj.cast::<PyBool>().is_ok() {
        return Err(wrong());
    }
    obj.extract::<f64>().map_err(|_| wrong())
}

/// `obj` as a mapping with no keys but `keys`; the errors name `at`.
fn mapping<'py>(
    obj: &Bound<'py, PyAny>,
    at: &str,
    keys: &[&str],
) -> Result<Bound<'py, PyMapping>, Error> {
    let map = obj.cast::<PyMapping>().map_err(|_| {
        Error::Argument(format!(
            "{at}: expected a dict with keys {}, got an object of type {}",
            keys.join(", "),
            type_name(obj)
        ))
    })?;
    let given = map
        .keys()
        .map_err(|e| Error::Argument(format!("{at}: {e}")))?;
    for key in given.iter() {
        let text = key
            .cast::<PyString>()
            .ok()
            .and_then(|s| s.to_str().ok().map(str::to_owned));
        if !text.as_deref().is_some_and(|s| keys.contains(&s)) {
            let shown =
                text.unwrap_or_else(|| key.repr().map(|r| r.to_string()).unwrap_or_default());
            return Err(Error::Argument(format!(
                "{at}.{shown}: unknown key (expected {})",
                keys.join(", ")
            )));
        }
    }
    Ok(map.clone())
}

/// The value of `key` in `map`; the error names `at.key`.
fn item<'py>(map: &Bound<'py, PyMapping>, at: &str, key: &str) -> Result<Bound<'py, PyAny>, Error> {
    map.get_item(key)
        .map_err(|_| Error::Argument(format!("{at}.{key}: missing")))
}

/// Link `k` of `Arm.planar`: a mapping with exactly the keys of [`LINK_KEYS`]. Bounds: the
/// scenario format's, except that the inertia must be > 0 (the planar model inverts it).
fn planar_link(obj: &Bound<'_, PyAny>, k: usize) -> Result<PlanarLinkSpec, Error> {
    let at = format!("links[{k}]");
    let map = mapping(obj, &at, &LINK_KEYS)?;
    let field = |key: &str, bound: Range| -> Result<f64, Error> {
        let name = format!("{at}.{key}");
        checked(&name, number(&item(&map, &at, key)?, &name)?, bound)
    };
    Ok(PlanarLinkSpec {
        length: field("length", Range::Positive)?,
        mass: field("mass", Range::Positive)?,
        com: field("com", Range::Finite)?,
        inertia: field("inertia", Range::Positive)?,
    })
}

/// `Arm.from_urdf`'s `tip` or `root`: a link name, or `None`.
fn link_name(obj: Option<&Bound<'_, PyAny>>, name: &str) -> Result<Option<String>, Error> {
    match obj {
        Some(o) if !o.is_none() => o.extract::<String>().map(Some).map_err(|_| {
            Error::Argument(format!(
                "{name}: expected a link name (str), got an object of type {}",
                type_name(o)
            ))
        }),
        _ => Ok(None),
    }
}

/// `Arm.from_urdf`'s `lock`: a dict {joint name: number}.
fn joint_values(obj: &Bound<'_, PyAny>) -> Result<BTreeMap<String, f64>, Error> {
    let expected = "lock: expected a dict {joint name: number}";
    let map = obj.cast::<PyMapping>().map_err(|_| {
        Error::Argument(format!(
            "{expected}, got an object of type {}",
            type_name(obj)
        ))
    })?;
    let items = map
        .items()
        .map_err(|e| Error::Argument(format!("{expected} ({e})")))?;
    let mut out = BTreeMap::new();
    for item in items.iter() {
        let (key, value): (Bound<'_, PyAny>, Bound<'_, PyAny>) = item
            .extract()
            .map_err(|e| Error::Argument(format!("{expected} ({e})")))?;
        let joint = key.extract::<String>().map_err(|_| {
            Error::Argument(format!("{expected}, got a key of type {}", type_name(&key)))
        })?;
        let at = format!("lock[{joint:?}]");
        out.insert(joint, number(&value, &at)?);
    }
    Ok(out)
}

/// `Arm.from_urdf`'s `payload`: {"mass": kg ≥ 0, "com": [x, y, z] m}, as a scenario's.
fn urdf_payload(obj: &Bound<'_, PyAny>) -> Result<PayloadSpec, Error> {
    let map = mapping(obj, "payload", &["mass", "com"])?;
    let mass = checked(
        "payload.mass",
        number(&item(&map, "payload", "mass")?, "payload.mass")?,
        Range::NonNegative,
    )?;
    let com = vector(&item(&map, "payload", "com")?, "payload.com", 3)?;
    Ok(PayloadSpec { mass, com })
}

/// A `planar` link as the dict `Arm.planar` takes.
fn link_dict<'py>(py: Python<'py>, l: &PlanarLinkSpec) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("length", l.length)?;
    d.set_item("mass", l.mass)?;
    d.set_item("com", l.com)?;
    d.set_item("inertia", l.inertia)?;
    Ok(d)
}

type Reduced<'py> = (Bound<'py, PyAny>, Bound<'py, PyTuple>);

#[pymethods]
impl PyArm {
    /// A serial chain of revolute and prismatic joints read from a URDF file, under `gravity` (m/s², in the
    /// base frame; default (0, 0, -9.81)). `tip` (a link) ends the arm and `root` (a link)
    /// starts it, where the file is a tree; `lock` ({joint: value}) holds joints still.
    /// Every joint that is not the arm's is locked (at its `lock` value, else at 0 clamped
    /// into its limits) and what it carries is welded to the body it hangs from. `payload`
    /// ({"mass": kg, "com": [x, y, z] m}) is a point mass on the last link. A missing file
    /// is `FileNotFoundError`; a file that is no such chain (malformed XML, a prismatic joint
    /// on the chain, a tree without `tip`, a bad inertia, more than 7 joints, ...) or a bad
    /// choice a `ValueError` naming the element. A link whose principal moments break the
    /// triangle inequality (no rigid body has them) is read, with a `UserWarning` naming it.
    #[staticmethod]
    #[pyo3(signature = (path, gravity = None, *, tip = None, root = None, lock = None, payload = None))]
    fn from_urdf(
        py: Python<'_>,
        path: PathBuf,
        gravity: Option<&Bound<'_, PyAny>>,
        tip: Option<&Bound<'_, PyAny>>,
        root: Option<&Bound<'_, PyAny>>,
        lock: Option<&Bound<'_, PyAny>>,
        payload: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let gravity = match gravity {
            Some(g) if !g.is_none() => {
                let v = vector(g, "gravity", 3)?;
                Some([v[0], v[1], v[2]])
            }
            _ => None,
        };
        let payload = payload.map(urdf_payload).transpose()?;
        let choice = ChainChoice {
            tip: link_name(tip, "tip")?,
            root: link_name(root, "root")?,
            lock: match lock {
                Some(l) if !l.is_none() => joint_values(l)?,
                _ => BTreeMap::new(),
            },
        };
        let path = std::path::absolute(&path).unwrap_or(path);
        let chain =
            UrdfChain::from_file_with(&path, &choice).map_err(|e| Error::Urdf(path.clone(), e))?;
        for bad in &chain.implausible_inertias {
            let message =
                std::ffi::CString::new(format!("{}: {bad}", path.display())).unwrap_or_default();
            PyErr::warn(py, &py.get_type::<PyUserWarning>(), &message, 1)?;
        }
        Ok(Self::from_spec(ArmSpec::Urdf {
            path,
            tip: choice.tip,
            root: choice.root,
            lock: choice.lock,
            gravity,
            payload,
            chain: LoadedUrdf(Arc::new(chain)),
        })?)
    }

    /// The joints of the file that are not the arm's, each held at its position: a dict
    /// {name: value} (rad, or m for a prismatic joint); empty for a planar arm.
    #[getter]
    fn locked(&self) -> BTreeMap<String, f64> {
        match &self.spec {
            ArmSpec::Urdf { chain, .. } => chain
                .0
                .locked
                .iter()
                .map(|j| (j.name.clone(), j.value))
                .collect(),
            _ => BTreeMap::new(),
        }
    }

    /// The paper's 2-link planar arm (docs/model.md#agents): link masses, lengths, centres of
    /// mass from the joints, inertias about the centres of mass, gravity along -y. The
    /// defaults are the uniform arm of `scenarios/paper.json`.
    #[staticmethod]
    #[pyo3(signature = (
        m1 = uniform().m1, m2 = uniform().m2, l1 = uniform().l1, l2 = uniform().l2,
        lc1 = uniform().lc1, lc2 = uniform().lc2, i1 = uniform().i1, i2 = uniform().i2,
        g = uniform().g
    ))]
    #[allow(clippy::too_many_arguments)]
    fn planar2(
        m1: f64,
        m2: f64,
        l1: f64,
        l2: f64,
        lc1: f64,
        lc2: f64,
        i1: f64,
        i2: f64,
        g: f64,
    ) -> PyResult<Self> {
        use Range::{Finite, NonNegative, Positive};
        Ok(Self::from_spec(ArmSpec::Planar2(Planar2Spec {
            m1: checked("m1", m1, Positive)?,
            m2: checked("m2", m2, Positive)?,
            l1: checked("l1", l1, Positive)?,
            l2: checked("l2", l2, Positive)?,
            lc1: checked("lc1", lc1, Positive)?,
            lc2: checked("lc2", lc2, Positive)?,
            i1: checked("i1", i1, NonNegative)?,
            i2: checked("i2", i2, NonNegative)?,
            g: checked("g", g, Finite)?,
        }))?)
    }

    /// An n-link planar arm in a vertical plane (docs/model.md#other-arms), 1 <= n <= 7:
    /// `links` from the base, each `{"length", "mass", "com", "inertia"}` (m, kg, m from the
    /// joint along the link, kg m² about the centre of mass); gravity `g` along -y.
    #[staticmethod]
    #[pyo3(signature = (links, g = 9.81))]
    fn planar(links: &Bound<'_, PyAny>, g: f64) -> PyResult<Self> {
        let joints = mms_scenario::SUPPORTED_JOINTS;
        let not_a_list = || {
            Error::Argument(format!(
                "links: expected a list of {} to {} dicts, got an object of type {}",
                joints.start(),
                joints.end(),
                type_name(links)
            ))
        };
        if links.cast::<PyString>().is_ok()
            || links.cast::<PyBytes>().is_ok()
            || links.cast::<PyMapping>().is_ok()
        {
            return Err(not_a_list().into());
        }
        let items = links.try_iter().map_err(|_| not_a_list())?;
        let mut specs = Vec::new();
        for (k, item) in items.enumerate() {
            let item = item.map_err(|e| Error::Argument(format!("links: {e}")))?;
            specs.push(planar_link(&item, k)?);
        }
        if !joints.contains(&specs.len()) {
            return Err(Error::Argument(format!(
                "links: expected {} to {} links, got {}",
                joints.start(),
                joints.end(),
                specs.len()
            ))
            .into());
        }
        Ok(Self::from_spec(ArmSpec::Planar {
            links: specs,
            g: checked("g", g, Range::Finite)?,
            payload: None,
        })?)
    }

    /// The number of joints m.
    #[getter]
    fn joints(&self) -> usize {
        self.m()
    }

    /// The joints' names from the base out: a URDF arm's from its file, a planar arm's
    /// `"joint 1"` … `"joint m"`.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.spec
            .joint_table()
            .into_iter()
            .map(|(name, _)| name)
            .collect()
    }

    /// The joints' limits as the URDF file gives them: a dict of float64 arrays of shape (m,),
    /// `"lower"` and `"upper"` (rad), `"velocity"` (rad/s) and `"effort"` (N·m); ±inf where the
    /// file gives none (always, for a planar arm). mms does not enforce them.
    #[getter]
    fn limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let table = self.spec.joint_table();
        let column = |f: fn(&mms_scenario::JointLimits) -> f64| {
            PyArray1::from_vec(py, table.iter().map(|(_, l)| f(l)).collect())
        };
        let out = PyDict::new(py);
        out.set_item("lower", column(|l| l.lower))?;
        out.set_item("upper", column(|l| l.upper))?;
        out.set_item("velocity", column(|l| l.velocity))?;
        out.set_item("effort", column(|l| l.effort))?;
        Ok(out)
    }

    /// `"planar2"`, `"planar"` or `"urdf"`.
    #[getter]
    fn kind(&self) -> &'static str {
        match self.spec {
            ArmSpec::Planar2(_) => "planar2",
            ArmSpec::Planar { .. } => "planar",
            ArmSpec::Urdf { .. } => "urdf",
        }
    }

    /// The inertia matrix H(q), shape (m, m), symmetric positive definite.
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = self.vector(q, "q")?;
        let m = self.m();
        PyArray1::from_vec(py, self.arm.mass_matrix(&q)).reshape([m, m])
    }

    /// The bias C(q, qd) qd + g(q), shape (m,).
    fn bias<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, qd) = (self.vector(q, "q")?, self.vector(qd, "qd")?);
        Ok(PyArray1::from_vec(py, self.arm.bias(&q, &qd)))
    }

    /// The gravity torques g(q) (those that hold the arm still), shape (m,).
    fn gravity<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = self.vector(q, "q")?;
        Ok(PyArray1::from_vec(py, self.arm.gravity(&q)))
    }

    /// The positions of the m joints, then of the tip, at q: an (m + 1, 3) array of
    /// [x, y, z] in the base frame (m). Planar arms lie in z = 0 (gravity along −y); a URDF
    /// arm's joints are its link frames' origins and its tip the end of a uniform last link
    /// (its frame's origin plus twice the way to its centre of mass).
    fn forward_kinematics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = self.vector(q, "q")?;
        let points: Vec<Vec<f64>> = self
            .arm
            .forward_kinematics(&q)
            .into_iter()
            .map(|p| p.to_vec())
            .collect();
        Ok(PyArray2::from_vec2(py, &points)?)
    }

    /// The names of a URDF arm's link frames, from the root out: every link of the file,
    /// each moving with the body it is welded to (empty for a planar arm).
    #[getter]
    fn frame_names(&self) -> Vec<String> {
        match &self.spec {
            ArmSpec::Urdf { chain, .. } => chain.0.frames.iter().map(|f| f.name.clone()).collect(),
            _ => Vec::new(),
        }
    }

    /// The 4 × 4 pose of link `frame`'s frame in the base frame at q (a URDF arm's).
    fn frame_placement<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &str,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.frame_matrix(py, q, frame, "frame_placement", |chain, frame, bodies| {
            let pose = chain.frame_placement(frame, bodies);
            let mut rows: Vec<Vec<f64>> = (0..3)
                .map(|r| {
                    let mut row: Vec<f64> = (0..3).map(|c| pose.rotation[(r, c)]).collect();
                    row.push(pose.translation[r]);
                    row
                })
                .collect();
            rows.push(vec![0.0, 0.0, 0.0, 1.0]);
            rows
        })
    }

    /// The 6 × m Jacobian of link `frame`'s origin at q, linear rows then angular, in the base
    /// frame's axes (Pinocchio's LOCAL_WORLD_ALIGNED); a URDF arm's.
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &str,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.frame_matrix(py, q, frame, "jacobian", |chain, frame, bodies| {
            let columns = chain.frame_jacobian(frame, bodies);
            (0..6)
                .map(|r| columns.iter().map(|c| c[r]).collect())
                .collect()
        })
    }

    /// The torques tau = H(q) qdd + C(q, qd) qd + g(q), shape (m,).
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, qd) = (self.vector(q, "q")?, self.vector(qd, "qd")?);
        let qdd = self.vector(qdd, "qdd")?;
        Ok(PyArray1::from_vec(
            py,
            self.arm.inverse_dynamics(&q, &qd, &qdd),
        ))
    }

    /// The accelerations qdd = H(q)^-1 (tau - C(q, qd) qd - g(q)), shape (m,).
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, qd) = (self.vector(q, "q")?, self.vector(qd, "qd")?);
        let tau = self.vector(tau, "tau")?;
        Ok(PyArray1::from_vec(
            py,
            self.arm.forward_dynamics(&q, &qd, &tau),
        ))
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyArm>()
            .is_ok_and(|o| o.get().spec == self.spec)
    }

    fn __repr__(&self) -> String {
        let mut text = format!("Arm(kind={:?}, joints={}", self.kind(), self.m());
        match &self.spec {
            ArmSpec::Urdf {
                path, payload, tip, ..
            } => {
                text += &format!(", path={:?}", path.display().to_string());
                if let Some(tip) = tip {
                    text += &format!(", tip={tip:?}");
                }
                if let Some(p) = payload {
                    text += &format!(", payload={:?}", p.mass);
                }
            }
            ArmSpec::Planar {
                payload: Some(p), ..
            } => text += &format!(", payload={:?}", p.mass),
            _ => {}
        }
        text + ")"
    }

    fn __copy__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    fn __deepcopy__<'py>(slf: PyRef<'py, Self>, _memo: &Bound<'py, PyAny>) -> PyRef<'py, Self> {
        slf
    }

    /// Pickling: the constructor call (a URDF arm reads its file again), then the payload of
    /// a scenario's arm, if any.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Reduced<'py>> {
        let cls = py.get_type::<PyArm>();
        let (bare, payload) = self.split_payload();
        if let Some(p) = payload {
            let inner = Bound::new(py, PyArm::from_spec(bare)?)?;
            let args = (inner, p.mass, p.com).into_pyobject(py)?;
            return Ok((cls.getattr("_with_payload")?, args));
        }
        Ok(match &self.spec {
            ArmSpec::Planar2(s) => (
                cls.getattr("planar2")?,
                (s.m1, s.m2, s.l1, s.l2, s.lc1, s.lc2, s.i1, s.i2, s.g).into_pyobject(py)?,
            ),
            ArmSpec::Planar { links, g, .. } => {
                let dicts = links
                    .iter()
                    .map(|l| link_dict(py, l))
                    .collect::<PyResult<Vec<_>>>()?;
                (cls.getattr("planar")?, (dicts, *g).into_pyobject(py)?)
            }
            ArmSpec::Urdf {
                path,
                gravity,
                tip,
                root,
                lock,
                ..
            } => (
                cls.getattr("_from_urdf_choice")?,
                (
                    path.clone(),
                    gravity.map(|g| g.to_vec()),
                    tip.clone(),
                    root.clone(),
                    lock.clone(),
                )
                    .into_pyobject(py)?,
            ),
        })
    }

    /// [`PyArm::from_urdf`] with its arguments in order, for unpickling.
    #[staticmethod]
    fn _from_urdf_choice(
        py: Python<'_>,
        path: PathBuf,
        gravity: Option<&Bound<'_, PyAny>>,
        tip: Option<&Bound<'_, PyAny>>,
        root: Option<&Bound<'_, PyAny>>,
        lock: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        Self::from_urdf(py, path, gravity, tip, root, lock, None)
    }

    /// `arm` with a point mass `mass` at `com` on its last link (what a scenario's `payload`
    /// does); for unpickling the arms of scenarios.
    #[staticmethod]
    fn _with_payload(arm: &PyArm, mass: f64, com: Vec<f64>) -> PyResult<Self> {
        let mut spec = arm.spec.clone();
        let payload = PayloadSpec { mass, com };
        match &mut spec {
            ArmSpec::Planar2(_) => {
                return Err(Error::Argument("a planar2 arm carries no payload".into()).into());
            }
            ArmSpec::Planar { payload: p, .. } | ArmSpec::Urdf { payload: p, .. } => {
                *p = Some(payload);
            }
        }
        Ok(Self::from_spec(spec)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_name_the_argument() {
        assert_eq!(checked("m1", 2.0, Range::Positive).ok(), Some(2.0));
        let message = |r: Result<f64, Error>| match r {
            Err(Error::Argument(m)) => m,
            other => panic!("{other:?}"),
        };
        assert_eq!(
            message(checked("m1", 0.0, Range::Positive)),
            "m1: must be > 0, got 0"
        );
        assert_eq!(
            message(checked("i1", -1.0, Range::NonNegative)),
            "i1: must be >= 0, got -1"
        );
        assert_eq!(
            message(checked("g", f64::NAN, Range::Finite)),
            "g: must be a finite number, got NaN"
        );
        assert_eq!(checked("i1", 0.0, Range::NonNegative).ok(), Some(0.0));
    }

    #[test]
    fn non_finite_entries_are_located() {
        assert!(finite(&[1.0, 2.0], "q").is_ok());
        match finite(&[1.0, f64::INFINITY], "q: expected") {
            Err(Error::Argument(m)) => {
                assert_eq!(m, "q: expected of finite numbers, got inf at index 1")
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn the_defaults_are_the_papers_arm() {
        let spec = ArmSpec::Planar2(Planar2Spec {
            m1: 1.0,
            m2: 1.0,
            l1: 1.0,
            l2: 1.0,
            lc1: 0.5,
            lc2: 0.5,
            i1: 1.0 / 12.0,
            i2: 1.0 / 12.0,
            g: 9.81,
        });
        assert_eq!(uniform(), Planar2::<f64>::uniform());
        let paper = mms_scenario::Scenario::paper();
        assert_eq!(paper.agents.arm(0), &spec);
    }
}
