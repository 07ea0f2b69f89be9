//! # mms-urdf
//!
//! Reads a URDF robot description (parsed by the `urdf-rs` crate) into a [`UrdfChain`]: the
//! chain of revolute and prismatic joints from a root link to a tip link, with the number of joints
//! known at run time, and from it into a [`mms_core::SerialArm`] with the joint count `M`
//! fixed at compile time ([`UrdfChain::arm`]).
//!
//! How the tree becomes a chain ([`UrdfChain::from_robot_with`], with a [`ChainChoice`]):
//!
//! - The tree's root is the one link that is no joint's child; the base is fixed, so the
//!   inertia of the root link (and of anything rigidly attached to it) is ignored.
//! - The arm's joints are the moving joints on the path from `root` (default: the tree's
//!   root) to `tip`, minus the ones `lock` names; without `tip`, the moving joints that are
//!   not locked must form one chain (a tree is a [`UrdfError::Branching`] error that lists the
//!   leaves). They must be `revolute`, `continuous` or `prismatic`. Joint limits are read
//!   ([`ChainJoint::limits`], ±∞ where the file gives none) for the loader's warnings, not
//!   enforced; `dynamics` (damping, friction), `calibration`, `safety_controller` and `mimic`
//!   are ignored (a mimic joint is an independent joint here).
//! - Every other joint is rigid: a `fixed` joint, and a locked one at its `lock` value or
//!   else at 0 clamped into its limits (a revolute joint turned, a prismatic one slid; a
//!   floating, planar or spherical joint at its neutral pose), listed in
//!   [`UrdfChain::locked`]. A rigid joint welds its child to its parent: poses compose
//!   (origin ∘ motion) and the inertias add, expressed in the frame of the moving joint before
//!   them, with everything the child carries. This is Pinocchio's `buildReducedModel`.
//! - Every link has a mass ≥ 0 and a positive semi-definite rotational inertia (a point mass,
//!   a thin rod); a link without `<inertial>` (urdf-rs reads it as mass 0, inertia 0) is a
//!   frame. Every moving body (a link after a moving joint, with everything welded to it)
//!   needs a total mass > 0, and the chain's mass matrix H(0) must be positive definite
//!   ([`UrdfError::SingularMassMatrix`] names a joint that moves nothing).
//! - A link's principal moments of inertia (about its centre of mass) that break the
//!   triangle inequality (one larger than the sum of the other two) belong to no rigid body.
//!   Such a chain is still read, and [`UrdfChain::implausible_inertias`] lists those links so
//!   that the loader can warn.
//! - Gravity is (0, 0, −9.81) m/s² in the base frame unless [`UrdfChain::with_gravity`] says
//!   otherwise.
//!
//! Errors name the element (`joint "elbow": axis has zero length`); a file with several
//! problems gets one error that lists each ([`UrdfError::Several`]), and nothing here panics
//! on bad input.
#![warn(missing_docs)]

use mms_core::{ArmError, Joint, JointKind, Pose, RigidInertia, SerialArm};
use nalgebra::Vector3;
use std::collections::{BTreeMap, HashMap, HashSet};
use std::path::{Path, PathBuf};
use std::str::FromStr;

/// Why a URDF could not be read into a chain or an arm.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum UrdfError {
    /// The file could not be read.
    #[error("cannot read {}: {source}", path.display())]
    Io {
        /// The path given.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// The text is not well-formed URDF.
    #[error("malformed URDF: {message}")]
    Parse {
        /// The parser's message.
        message: String,
    },
    /// Two links of the same name.
    #[error("link \"{link}\": defined more than once")]
    DuplicateLink {
        /// The name.
        link: String,
    },
    /// Two joints of the same name.
    #[error("joint \"{joint}\": defined more than once")]
    DuplicateJoint {
        /// The name.
        joint: String,
    },
    /// A joint whose parent or child is not a link of the robot.
    #[error("joint \"{joint}\": {role} link \"{link}\" does not exist")]
    UnknownLink {
        /// The joint.
        joint: String,
        /// "parent" or "child".
        role: &'static str,
        /// The missing link's name.
        link: String,
    },
    /// A link that is the child of two joints.
    #[error("link \"{link}\": child of two joints, \"{first}\" and \"{second}\"")]
    MultipleParents {
        /// The link.
        link: String,
        /// The first joint naming it as child.
        first: String,
        /// The second.
        second: String,
    },
    /// Every link is some joint's child.
    #[error("no root link: every link is the child of a joint")]
    NoRoot,
    /// More than one link is no joint's child.
    #[error("more than one root link: {}", quoted(links))]
    MultipleRoots {
        /// The root links.
        links: Vec<String>,
    },
    /// Links that the root does not reach (they form a cycle of joints).
    #[error("link \"{link}\": not reachable from the root link \"{root}\" (a cycle of joints)")]
    Unreachable {
        /// One unreachable link.
        link: String,
        /// The root link.
        root: String,
    },
    /// A joint of the arm's chain of a type other than revolute, continuous, prismatic and
    /// fixed.
    #[error(
        "joint \"{joint}\": {kind} joints are not supported on the arm's chain (only revolute, \
         continuous, prismatic and fixed; lock it, or end the chain before it with tip)"
    )]
    UnsupportedJoint {
        /// The joint.
        joint: String,
        /// Its type.
        kind: &'static str,
    },
    /// A link with more than one subtree holding moving joints, and no tip chosen.
    #[error(
        "branching tree at link \"{link}\": joints {} each lead to moving joints; choose the \
         arm's last link with tip (the tree's leaves: {})",
        quoted(joints),
        quoted(tips)
    )]
    Branching {
        /// The link.
        link: String,
        /// Its child joints that lead to moving joints.
        joints: Vec<String>,
        /// The links without children, each a possible tip.
        tips: Vec<String>,
    },
    /// `tip` or `root` names no link of the robot.
    #[error("{field}: link \"{link}\" does not exist")]
    NoSuchLink {
        /// "tip" or "root".
        field: &'static str,
        /// The name given.
        link: String,
    },
    /// The tip does not hang from the root.
    #[error("tip: link \"{tip}\" does not hang from the root link \"{root}\"")]
    TipNotBelowRoot {
        /// The tip.
        tip: String,
        /// The root (the tree's root where none is chosen).
        root: String,
    },
    /// `lock` names no joint.
    #[error("lock: joint \"{joint}\" does not exist")]
    NoSuchJoint {
        /// The name given.
        joint: String,
    },
    /// `lock` gives a value to a joint that takes none.
    #[error(
        "lock: joint \"{joint}\" is {kind}: only revolute, continuous and prismatic joints are \
         locked at a value"
    )]
    NotLockable {
        /// The joint.
        joint: String,
        /// Its type.
        kind: &'static str,
    },
    /// A `lock` value that is NaN or infinite.
    #[error("lock: joint \"{joint}\": the value is not finite")]
    NonFiniteLock {
        /// The joint.
        joint: String,
    },
    /// A `lock` value outside the joint's position limits.
    #[error("lock: joint \"{joint}\": {value} is outside its limits [{lower}, {upper}]")]
    LockOutsideLimits {
        /// The joint.
        joint: String,
        /// The value given.
        value: f64,
        /// The lower limit.
        lower: f64,
        /// The upper limit.
        upper: f64,
    },
    /// A joint axis of zero length.
    #[error("joint \"{joint}\": axis has zero length")]
    ZeroAxis {
        /// The joint.
        joint: String,
    },
    /// A NaN or infinite number in a joint.
    #[error("joint \"{joint}\": {field} is not finite")]
    NonFiniteJoint {
        /// The joint.
        joint: String,
        /// "origin" or "axis".
        field: &'static str,
    },
    /// A NaN or infinite number in a link's inertial.
    #[error("link \"{link}\": {field} is not finite")]
    NonFiniteLink {
        /// The link.
        link: String,
        /// "mass", "origin" or "inertia".
        field: &'static str,
    },
    /// A link (or a moving body: the link after a moving joint with everything welded to it)
    /// whose mass is not > 0.
    #[error("link \"{link}\": mass must be > 0, got {mass}")]
    NonPositiveMass {
        /// The link (for a body, the link right after its joint).
        link: String,
        /// The mass.
        mass: f64,
    },
    /// A link (or moving body) whose inertia tensor is not symmetric positive semi-definite.
    #[error("link \"{link}\": inertia is not positive semi-definite")]
    InertiaNotPositiveSemidefinite {
        /// The link (for a body, the link right after its joint).
        link: String,
    },
    /// A gravity vector with a NaN or infinite entry.
    #[error("gravity is not finite")]
    NonFiniteGravity,
    /// A chain whose mass matrix H(0) is not positive definite.
    #[error(
        "joint \"{joint}\": the mass matrix H(0) is singular (the joint moves no mass or inertia \
         that the joints before it do not)"
    )]
    SingularMassMatrix {
        /// The first joint whose pivot is 0.
        joint: String,
    },
    /// The chain's joint count is not the `M` asked for.
    #[error("the chain has {found} moving joints, the arm asked for has {expected}")]
    WrongJointCount {
        /// M.
        expected: usize,
        /// The chain's joints.
        found: usize,
    },
    /// Another rejection by the arm model.
    #[error("{0}")]
    Model(ArmError),
    /// More than one of the above, in the order the file was read.
    #[error("{} problems: {}", .0.len(), .0.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("; "))]
    Several(Vec<UrdfError>),
}

impl UrdfError {
    /// One error for `problems` (at least one): the problem itself, or [`UrdfError::Several`].
    fn all(mut problems: Vec<UrdfError>) -> UrdfError {
        if problems.len() == 1 {
            problems.remove(0)
        } else {
            UrdfError::Several(problems)
        }
    }

    /// The part of a [`ChainChoice`] the error is about (`"tip"`, `"root"` or `"lock"`), if it
    /// is about the choice rather than the file.
    pub fn choice_field(&self) -> Option<&'static str> {
        match self {
            UrdfError::NoSuchLink { field, .. } => Some(field),
            UrdfError::TipNotBelowRoot { .. } => Some("tip"),
            UrdfError::NoSuchJoint { .. }
            | UrdfError::NotLockable { .. }
            | UrdfError::NonFiniteLock { .. }
            | UrdfError::LockOutsideLimits { .. } => Some("lock"),
            UrdfError::Several(all) => {
                let first = all.first()?.choice_field();
                all.iter()
                    .all(|e| e.choice_field() == first)
                    .then_some(first)?
            }
            _ => None,
        }
    }
}

fn quoted(names: &[String]) -> String {
    names
        .iter()
        .map(|n| format!("\"{n}\""))
        .collect::<Vec<_>>()
        .join(", ")
}

/// One moving joint of the chain.
#[derive(Clone, Debug, PartialEq)]
pub struct ChainJoint {
    /// The URDF joint name.
    pub name: String,
    /// The joint frame in the previous moving body's frame (the base for the first joint),
    /// with the fixed joints between them composed in.
    pub origin: Pose<f64>,
    /// The unit axis in the joint frame: of rotation, or of translation for a prismatic
    /// joint.
    pub axis: Vector3<f64>,
    /// Revolute (`revolute`, `continuous`) or prismatic.
    pub kind: JointKind,
    /// The file's `<limit>`, ±∞ where it gives none.
    pub limits: JointLimits,
}

/// A joint's limits as the file gives them: ±∞ (or +∞) where it gives none.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimits {
    /// Lowest position (rad); −∞ for a `continuous` joint or without `lower` < `upper`.
    pub lower: f64,
    /// Highest position (rad); +∞ likewise.
    pub upper: f64,
    /// Largest |q̇| (rad/s); +∞ without a `velocity` > 0.
    pub velocity: f64,
    /// Largest |τ| (N·m); +∞ without an `effort` > 0.
    pub effort: f64,
}

impl JointLimits {
    /// No limits at all.
    pub const NONE: JointLimits = JointLimits {
        lower: f64::NEG_INFINITY,
        upper: f64::INFINITY,
        velocity: f64::INFINITY,
        effort: f64::INFINITY,
    };

    /// The limits of a moving joint of `kind` as urdf-rs read them. Without a `<limit>`
    /// urdf-rs gives 0 for all four (before URDF 1.2) or infinities (1.2): a position range
    /// counts only where `lower` < `upper`, and a rate or effort only where it is > 0.
    fn of(kind: &urdf_rs::JointType, limit: &urdf_rs::JointLimit) -> JointLimits {
        let ranged = matches!(
            kind,
            urdf_rs::JointType::Revolute | urdf_rs::JointType::Prismatic
        ) && limit.lower.is_finite()
            && limit.upper.is_finite()
            && limit.lower < limit.upper;
        let positive = |x: f64| {
            if x > 0.0 && !x.is_nan() {
                x
            } else {
                f64::INFINITY
            }
        };
        JointLimits {
            lower: if ranged {
                limit.lower
            } else {
                f64::NEG_INFINITY
            },
            upper: if ranged { limit.upper } else { f64::INFINITY },
            velocity: positive(limit.velocity),
            effort: positive(limit.effort),
        }
    }

    /// Whether the position range is bounded.
    pub fn has_range(&self) -> bool {
        self.lower.is_finite() && self.upper.is_finite()
    }
}

/// One moving body of the chain: the link after a moving joint with every link welded to it.
#[derive(Clone, Debug, PartialEq)]
pub struct ChainLink {
    /// The URDF name of the link right after the joint.
    pub name: String,
    /// The links welded to it by fixed joints, in the order they were met.
    pub merged: Vec<String>,
    /// The body's inertia in its joint's frame.
    pub inertia: RigidInertia<f64>,
}

/// Which chain of a robot file is the arm: where it ends and starts, and which joints are
/// held still. The default is the file's one chain of moving joints.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ChainChoice {
    /// The arm's last link; `None`: the file's moving joints must form one chain.
    pub tip: Option<String>,
    /// The link the arm's joints start below; `None`: the tree's root. The base frame stays
    /// the tree root's frame (gravity is given in it), whatever `root` is.
    pub root: Option<String>,
    /// Joints held at a position (rad; m for a prismatic joint), by name: not the arm's
    /// joints even where they lie on its chain.
    pub lock: BTreeMap<String, f64>,
}

/// A moving joint of the file that is not one of the arm's: held at `value` (rad, or m),
/// with everything it carries welded to the body it hangs from.
#[derive(Clone, Debug, PartialEq)]
pub struct LockedJoint {
    /// The URDF joint name.
    pub name: String,
    /// Its position: the `lock` value, else 0 clamped into its limits (0 for a floating,
    /// planar or spherical joint: its neutral pose).
    pub value: f64,
}

/// A link's frame, rigidly on one of the chain's bodies.
#[derive(Clone, Debug, PartialEq)]
pub struct ChainFrame {
    /// The URDF link name.
    pub name: String,
    /// The body it moves with: 0 for the fixed base, k for the body after joint k.
    pub body: usize,
    /// Its pose in that body's frame (the base frame, or link frame k).
    pub pose: Pose<f64>,
}

/// A URDF chain with its joint count known at run time.
#[derive(Clone, Debug, PartialEq)]
pub struct UrdfChain {
    /// The robot's name.
    pub name: String,
    /// The root link's name.
    pub root: String,
    /// The moving joints from the root out.
    pub joints: Vec<ChainJoint>,
    /// The moving bodies, one per joint.
    pub links: Vec<ChainLink>,
    /// The file's other moving joints, each held still, in file order.
    pub locked: Vec<LockedJoint>,
    /// Every link's frame, on the body it moves with, from the root out.
    pub frames: Vec<ChainFrame>,
    /// The gravitational acceleration in the base frame (m/s²).
    pub gravity: Vector3<f64>,
    /// The links, welded or moving, whose own inertia no rigid body has, in file order.
    pub implausible_inertias: Vec<ImplausibleInertia>,
}

/// A link whose principal moments of inertia break the triangle inequality
/// `I₁ + I₂ ≥ I₃` that every rigid body's moments satisfy (`I₃` the largest): the tensor may be
/// positive definite, but no distribution of mass has it.
#[derive(Clone, Debug, PartialEq)]
pub struct ImplausibleInertia {
    /// The URDF link name.
    pub link: String,
    /// The principal moments about the centre of mass (kg·m²), ascending.
    pub moments: [f64; 3],
}

impl core::fmt::Display for ImplausibleInertia {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let [a, b, c] = self.moments;
        write!(
            f,
            "link \"{}\": principal moments {a:.3e}, {b:.3e}, {c:.3e} kg·m² break the triangle \
             inequality (the largest exceeds the sum of the others): no rigid body has this inertia",
            self.link
        )
    }
}

/// Relative slack of the triangle-inequality check, for moments rounded in the file: a thin
/// rod (I₁ = 0, I₂ = I₃) or a flat plate (I₁ + I₂ = I₃) is on the boundary, and is accepted.
const TRIANGLE_SLACK: f64 = 1e-6;

/// The principal moments of a rotational inertia tensor, ascending; `Some` only when they
/// break the triangle inequality by more than [`TRIANGLE_SLACK`] of the largest.
fn triangle_violation(tensor: &nalgebra::Matrix3<f64>) -> Option<[f64; 3]> {
    let eigen = tensor.symmetric_eigenvalues();
    let mut moments = [eigen[0], eigen[1], eigen[2]];
    moments.sort_by(f64::total_cmp);
    let [a, b, c] = moments;
    (a + b < c - TRIANGLE_SLACK * c.abs()).then_some(moments)
}

/// Standard gravity along −z.
pub const DEFAULT_GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];

fn pose(origin: &urdf_rs::Pose) -> Pose<f64> {
    Pose::from_xyz_rpy(origin.xyz.0, origin.rpy.0)
}

fn finite(values: &[f64]) -> bool {
    values.iter().all(|x| x.is_finite())
}

fn joint_kind(kind: &urdf_rs::JointType) -> Option<&'static str> {
    use urdf_rs::JointType::*;
    match kind {
        Revolute | Continuous | Prismatic | Fixed => None,
        Floating => Some("floating"),
        Planar => Some("planar"),
        Spherical => Some("spherical"),
    }
}

/// A body being assembled: its inertia in its joint's frame.
struct Body {
    name: String,
    merged: Vec<String>,
    inertia: RigidInertia<f64>,
    /// Whether one of its links' inertias was rejected (then the body's own checks would only
    /// repeat that).
    rejected: bool,
}

impl Body {
    /// Adds a link's inertia, or notes its rejection in `problems`.
    fn add(
        &mut self,
        link: Result<Option<RigidInertia<f64>>, UrdfError>,
        problems: &mut Vec<UrdfError>,
    ) {
        match link {
            Ok(Some(inertia)) => self.inertia = self.inertia.merged(&inertia),
            Ok(None) => {}
            Err(e) => {
                self.rejected = true;
                problems.push(e);
            }
        }
    }
}

/// A link's own inertia in the body frame, given the link frame's pose in the body frame;
/// `None` for a link without inertial (mass 0, tensor 0).
/// A link whose moments break the triangle inequality is added to `implausible`.
fn link_inertia(
    link: &urdf_rs::Link,
    in_body: &Pose<f64>,
    implausible: &mut Vec<ImplausibleInertia>,
) -> Result<Option<RigidInertia<f64>>, UrdfError> {
    let name = || link.name.clone();
    let inertial = &link.inertial;
    let mass = inertial.mass.value;
    let i = &inertial.inertia;
    let tensor = [i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz];
    if !mass.is_finite() {
        return Err(UrdfError::NonFiniteLink {
            link: name(),
            field: "mass",
        });
    }
    if !finite(&tensor) {
        return Err(UrdfError::NonFiniteLink {
            link: name(),
            field: "inertia",
        });
    }
    if !finite(&inertial.origin.xyz.0) || !finite(&inertial.origin.rpy.0) {
        return Err(UrdfError::NonFiniteLink {
            link: name(),
            field: "origin",
        });
    }
    if mass == 0.0 && tensor.iter().all(|&x| x == 0.0) {
        return Ok(None);
    }
    if mass <= 0.0 {
        return Err(UrdfError::NonPositiveMass { link: name(), mass });
    }
    let tensor = RigidInertia::tensor(i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz);
    let own = RigidInertia::new(mass, Vector3::zeros(), tensor);
    if !own.inertia_is_positive_semidefinite() {
        return Err(UrdfError::InertiaNotPositiveSemidefinite { link: name() });
    }
    if let Some(moments) = triangle_violation(&tensor) {
        implausible.push(ImplausibleInertia {
            link: name(),
            moments,
        });
    }
    let in_link = RigidInertia::from_inertial(&pose(&inertial.origin), mass, tensor);
    Ok(Some(in_link.expressed_in_parent(in_body)))
}

impl UrdfChain {
    /// Reads and converts a URDF file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self, UrdfError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| UrdfError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text)
    }

    /// Parses and converts URDF text.
    pub fn parse(text: &str) -> Result<Self, UrdfError> {
        let robot = urdf_rs::read_from_string(text).map_err(|e| UrdfError::Parse {
            message: e.to_string(),
        })?;
        Self::from_robot(&robot)
    }

    /// Converts a robot parsed by `urdf-rs`: its one chain of moving joints.
    pub fn from_robot(robot: &urdf_rs::Robot) -> Result<Self, UrdfError> {
        Self::from_robot_with(robot, &ChainChoice::default())
    }

    /// Reads and converts a URDF file, the arm chosen by `choice`.
    pub fn from_file_with(path: impl AsRef<Path>, choice: &ChainChoice) -> Result<Self, UrdfError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| UrdfError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse_with(&text, choice)
    }

    /// Parses and converts URDF text, the arm chosen by `choice`.
    pub fn parse_with(text: &str, choice: &ChainChoice) -> Result<Self, UrdfError> {
        let robot = urdf_rs::read_from_string(text).map_err(|e| UrdfError::Parse {
            message: e.to_string(),
        })?;
        Self::from_robot_with(&robot, choice)
    }

    /// Converts a robot parsed by `urdf-rs`, the arm chosen by `choice`: its joints are the
    /// moving joints on the path from `choice.root` to `choice.tip` that `choice.lock`
    /// does not hold; every other joint is locked (at its `lock` value, else at 0 clamped
    /// into its limits) and what it carries is welded to the body it hangs from.
    pub fn from_robot_with<'a>(
        robot: &'a urdf_rs::Robot,
        choice: &ChainChoice,
    ) -> Result<Self, UrdfError> {
        // Every problem of the file, reported together (the structure's first: the rest
        // needs a tree to be found).
        let mut problems = Vec::new();
        let mut links: HashMap<&str, &urdf_rs::Link> = HashMap::new();
        for link in &robot.links {
            if links.insert(link.name.as_str(), link).is_some() {
                problems.push(UrdfError::DuplicateLink {
                    link: link.name.clone(),
                });
            }
        }
        let mut by_name: HashMap<&str, &urdf_rs::Joint> = HashMap::new();
        let mut children: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
        let mut parent_joint: HashMap<&str, &urdf_rs::Joint> = HashMap::new();
        for joint in &robot.joints {
            if by_name.insert(joint.name.as_str(), joint).is_some() {
                problems.push(UrdfError::DuplicateJoint {
                    joint: joint.name.clone(),
                });
            }
            let mut known = true;
            for (role, link) in [("parent", &joint.parent.link), ("child", &joint.child.link)] {
                if !links.contains_key(link.as_str()) {
                    known = false;
                    problems.push(UrdfError::UnknownLink {
                        joint: joint.name.clone(),
                        role,
                        link: link.clone(),
                    });
                }
            }
            if !known {
                continue;
            }
            if let Some(first) = parent_joint.insert(joint.child.link.as_str(), joint) {
                problems.push(UrdfError::MultipleParents {
                    link: joint.child.link.clone(),
                    first: first.name.clone(),
                    second: joint.name.clone(),
                });
                continue;
            }
            children
                .entry(joint.parent.link.as_str())
                .or_default()
                .push(joint);
        }
        if !problems.is_empty() {
            return Err(UrdfError::all(problems));
        }
        let roots: Vec<&str> = robot
            .links
            .iter()
            .map(|l| l.name.as_str())
            .filter(|l| !parent_joint.contains_key(l))
            .collect();
        let root = match roots.as_slice() {
            [] => return Err(UrdfError::NoRoot),
            [root] => *root,
            _ => {
                return Err(UrdfError::MultipleRoots {
                    links: roots.iter().map(|s| s.to_string()).collect(),
                });
            }
        };
        let no_children = Vec::new();
        let children_of = |link: &str| children.get(link).unwrap_or(&no_children);

        // Breadth-first order from the root (no recursion: deep trees cannot overflow the
        // stack).
        let subtree = |from: &'a str| -> Vec<&'a str> {
            let mut order = vec![from];
            let mut next = 0;
            while next < order.len() {
                let link = order[next];
                next += 1;
                order.extend(children_of(link).iter().map(|j| j.child.link.as_str()));
            }
            order
        };
        let order = subtree(root);
        if order.len() != robot.links.len() {
            let reached: HashSet<&str> = order.iter().copied().collect();
            let link = robot
                .links
                .iter()
                .find(|l| !reached.contains(l.name.as_str()))
                .map(|l| l.name.clone())
                .unwrap_or_default();
            return Err(UrdfError::Unreachable {
                link,
                root: root.to_string(),
            });
        }

        // The choice: which joints may move, and where every other one is held.
        let named_link = |field: &'static str, name: &Option<String>| match name {
            Some(link) => match links.get_key_value(link.as_str()) {
                Some((&found, _)) => Ok(Some(found)),
                None => Err(UrdfError::NoSuchLink {
                    field,
                    link: link.clone(),
                }),
            },
            None => Ok(None),
        };
        let start: &'a str = named_link("root", &choice.root)?.unwrap_or(root);
        let tip: Option<&'a str> = named_link("tip", &choice.tip)?;
        for (name, &value) in &choice.lock {
            match by_name.get(name.as_str()) {
                Some(joint) => {
                    if let Err(e) = lock_value(joint, Some(value)) {
                        problems.push(e);
                    }
                }
                None => problems.push(UrdfError::NoSuchJoint {
                    joint: name.clone(),
                }),
            }
        }
        if !problems.is_empty() {
            return Err(UrdfError::all(problems));
        }
        // The joints below `start` (its own parent joint is above it).
        let below_start: HashSet<&str> = subtree(start)
            .into_iter()
            .skip(1)
            .filter_map(|l| parent_joint.get(l).map(|j| j.name.as_str()))
            .collect();
        let on_path: Option<HashSet<&str>> = match tip {
            None => None,
            Some(tip) => {
                let mut path = HashSet::new();
                let mut link = tip;
                while link != start {
                    let Some(joint) = parent_joint.get(link) else {
                        return Err(UrdfError::TipNotBelowRoot {
                            tip: tip.to_string(),
                            root: start.to_string(),
                        });
                    };
                    path.insert(joint.name.as_str());
                    link = joint.parent.link.as_str();
                }
                Some(path)
            }
        };
        let free = |j: &urdf_rs::Joint| {
            j.joint_type != urdf_rs::JointType::Fixed
                && !choice.lock.contains_key(&j.name)
                && below_start.contains(j.name.as_str())
                && on_path.as_ref().is_none_or(|p| p.contains(j.name.as_str()))
        };
        let mut locked = Vec::new();
        let mut rigid: HashMap<&str, Pose<f64>> = HashMap::new();
        for joint in &robot.joints {
            if free(joint) {
                continue;
            }
            let value = lock_value(joint, choice.lock.get(&joint.name).copied()).unwrap_or(0.0);
            if joint.joint_type != urdf_rs::JointType::Fixed {
                locked.push(LockedJoint {
                    name: joint.name.clone(),
                    value,
                });
            }
            let motion = check_origin(joint).and_then(|()| locked_motion(joint, value));
            rigid.insert(
                joint.name.as_str(),
                match motion {
                    Ok(motion) => pose(&joint.origin).compose(&motion),
                    Err(e) => {
                        problems.push(e);
                        Pose::identity()
                    }
                },
            );
        }
        let weld = |j: &urdf_rs::Joint| {
            rigid
                .get(j.name.as_str())
                .copied()
                .unwrap_or_else(|| pose(&j.origin))
        };

        // From the tips in, whether each link's subtree holds a joint that may move.
        let mut moving: HashMap<&str, bool> = HashMap::new();
        for &link in order.iter().rev() {
            let any = children_of(link)
                .iter()
                .any(|j| free(j) || moving.get(j.child.link.as_str()).copied().unwrap_or(false));
            moving.insert(link, any);
        }
        let leads_to_motion = |j: &urdf_rs::Joint| {
            free(j) || moving.get(j.child.link.as_str()).copied().unwrap_or(false)
        };

        let mut joints = Vec::new();
        let mut bodies: Vec<ChainLink> = Vec::new();
        // The body being assembled (None: the fixed base, whose inertia is ignored), the
        // current link and its pose in that body's frame.
        let mut body: Option<Body> = None;
        let mut implausible = Vec::new();
        let mut frames = Vec::new();
        let mut link = root;
        let mut in_body = Pose::<f64>::identity();
        loop {
            let kids = children_of(link);
            let (to_motion, welded): (Vec<&urdf_rs::Joint>, Vec<&urdf_rs::Joint>) =
                kids.iter().partition(|j| leads_to_motion(j));
            if to_motion.len() > 1 {
                problems.push(UrdfError::Branching {
                    link: link.to_string(),
                    joints: to_motion.iter().map(|j| j.name.clone()).collect(),
                    tips: order
                        .iter()
                        .filter(|l| children_of(l).is_empty() && **l != root)
                        .map(|l| l.to_string())
                        .collect(),
                });
                return Err(UrdfError::all(problems));
            }
            // This link, then every subtree welded to it (rigid joints only, by the partition
            // above), each link at its pose in the body frame: a frame on the body, and its
            // inertia merged into it (on the fixed base, only the frame).
            let here = joints.len();
            frames.push(ChainFrame {
                name: link.to_string(),
                body: here,
                pose: in_body,
            });
            if let Some(body) = body.as_mut() {
                body.add(
                    link_inertia(links[link], &in_body, &mut implausible),
                    &mut problems,
                );
            }
            let mut stack = Vec::new();
            for j in &welded {
                stack.push((j.child.link.as_str(), in_body.compose(&weld(j))));
            }
            while let Some((name, at)) = stack.pop() {
                frames.push(ChainFrame {
                    name: name.to_string(),
                    body: here,
                    pose: at,
                });
                if let Some(body) = body.as_mut() {
                    body.merged.push(name.to_string());
                    body.add(
                        link_inertia(links[name], &at, &mut implausible),
                        &mut problems,
                    );
                }
                for j in children_of(name) {
                    stack.push((j.child.link.as_str(), at.compose(&weld(j))));
                }
            }
            let Some(joint) = to_motion.first() else {
                break;
            };
            // A bad origin is reported once; the identity stands in for it, so that nothing
            // downstream reports it again.
            let joint_pose = match check_origin(joint) {
                Ok(()) => pose(&joint.origin),
                Err(e) => {
                    problems.push(e);
                    Pose::identity()
                }
            };
            link = joint.child.link.as_str();
            if !free(joint) {
                // Welded on the way to the next moving joint.
                in_body = in_body.compose(&weld(joint));
                if let Some(body) = body.as_mut() {
                    body.merged.push(link.to_string());
                }
                continue;
            }
            if let Some(kind) = joint_kind(&joint.joint_type) {
                problems.push(UrdfError::UnsupportedJoint {
                    joint: joint.name.clone(),
                    kind,
                });
            }
            let origin = in_body.compose(&joint_pose);
            joints.push(ChainJoint {
                name: joint.name.clone(),
                origin,
                axis: kept(unit_axis(joint).map(Some), &mut problems).unwrap_or(Vector3::z()),
                kind: if joint.joint_type == urdf_rs::JointType::Prismatic {
                    JointKind::Prismatic
                } else {
                    JointKind::Revolute
                },
                limits: JointLimits::of(&joint.joint_type, &joint.limit),
            });
            if let Some(done) = body.take() {
                bodies.extend(kept(finish(done), &mut problems));
            }
            body = Some(Body {
                name: link.to_string(),
                merged: Vec::new(),
                inertia: RigidInertia::zero(),
                rejected: false,
            });
            in_body = Pose::identity();
        }
        if let Some(done) = body.take() {
            bodies.extend(kept(finish(done), &mut problems));
        }
        if !problems.is_empty() {
            return Err(UrdfError::all(problems));
        }
        Ok(UrdfChain {
            name: robot.name.clone(),
            root: root.to_string(),
            joints,
            links: bodies,
            locked,
            frames,
            gravity: Vector3::from(DEFAULT_GRAVITY),
            implausible_inertias: implausible,
        })
    }

    /// The number of moving joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The frame of link `name`, if the file has that link.
    pub fn frame(&self, name: &str) -> Option<&ChainFrame> {
        self.frames.iter().find(|f| f.name == name)
    }

    /// The pose of `frame` in the base frame, given the poses of the chain's m link frames
    /// in the base frame at some q (`mms_core::SerialArm::body_poses`).
    pub fn frame_placement(&self, frame: &ChainFrame, bodies: &[Pose<f64>]) -> Pose<f64> {
        match frame.body.checked_sub(1).and_then(|k| bodies.get(k)) {
            Some(body) => body.compose(&frame.pose),
            None => frame.pose,
        }
    }

    /// The 6 × m Jacobian of `frame`'s origin, rows (linear velocity; angular velocity) in
    /// the base frame's axes (Pinocchio's `LOCAL_WORLD_ALIGNED`), as columns: column j is
    /// (â_j × (p − p_j); â_j) for the joints the frame moves with, 0 for the others. `bodies`
    /// as for [`UrdfChain::frame_placement`]. A prismatic joint's column is (â_j; 0).
    pub fn frame_jacobian(&self, frame: &ChainFrame, bodies: &[Pose<f64>]) -> Vec<[f64; 6]> {
        let p = self.frame_placement(frame, bodies).translation;
        (0..self.joints.len())
            .map(|j| match bodies.get(j) {
                Some(b) if j < frame.body => {
                    let axis = b.rotation * self.joints[j].axis;
                    match self.joints[j].kind {
                        JointKind::Revolute => {
                            let linear = axis.cross(&(p - b.translation));
                            [linear.x, linear.y, linear.z, axis.x, axis.y, axis.z]
                        }
                        JointKind::Prismatic => [axis.x, axis.y, axis.z, 0.0, 0.0, 0.0],
                    }
                }
                _ => [0.0; 6],
            })
            .collect()
    }

    /// The same chain under another gravity vector (m/s², base frame).
    pub fn with_gravity(mut self, gravity: Vector3<f64>) -> Self {
        self.gravity = gravity;
        self
    }

    /// The chain as an arm of `M` joints; an error unless the chain has exactly `M`.
    pub fn arm<const M: usize>(&self) -> Result<SerialArm<f64, M>, UrdfError> {
        if self.joints.len() != M || self.links.len() != M {
            return Err(UrdfError::WrongJointCount {
                expected: M,
                found: self.joints.len(),
            });
        }
        let joints = core::array::from_fn(|k| {
            let j = &self.joints[k];
            Joint {
                origin: j.origin,
                axis: j.axis,
                kind: j.kind,
            }
        });
        let links = core::array::from_fn(|k| self.links[k].inertia);
        SerialArm::new(joints, links, self.gravity).map_err(|e| self.named(e))
    }

    /// An arm error with its 1-based indices replaced by the URDF names.
    fn named(&self, error: ArmError) -> UrdfError {
        let joint = |k: usize| self.joints[k - 1].name.clone();
        let link = |k: usize| self.links[k - 1].name.clone();
        match error {
            ArmError::ZeroAxis { joint: k } => UrdfError::ZeroAxis { joint: joint(k) },
            ArmError::NonPositiveMass { link: k, mass } => UrdfError::NonPositiveMass {
                link: link(k),
                mass,
            },
            ArmError::InertiaNotPositiveSemidefinite { link: k } => {
                UrdfError::InertiaNotPositiveSemidefinite { link: link(k) }
            }
            ArmError::SingularMassMatrix { joint: k } => {
                UrdfError::SingularMassMatrix { joint: joint(k) }
            }
            ArmError::NonFiniteJoint { joint: k, field } => UrdfError::NonFiniteJoint {
                joint: joint(k),
                field,
            },
            ArmError::NonFiniteLink { link: k, field } => UrdfError::NonFiniteLink {
                link: link(k),
                field,
            },
            ArmError::NonFiniteGravity => UrdfError::NonFiniteGravity,
            other => UrdfError::Model(other),
        }
    }
}

impl FromStr for UrdfChain {
    type Err = UrdfError;
    fn from_str(text: &str) -> Result<Self, UrdfError> {
        Self::parse(text)
    }
}

/// Reads a URDF file into an arm of `M` joints under standard gravity.
pub fn read_arm<const M: usize>(path: impl AsRef<Path>) -> Result<SerialArm<f64, M>, UrdfError> {
    UrdfChain::from_file(path)?.arm()
}

/// A joint's axis, normalised.
fn unit_axis(joint: &urdf_rs::Joint) -> Result<Vector3<f64>, UrdfError> {
    let axis = Vector3::from(joint.axis.xyz.0);
    if !finite(axis.as_slice()) {
        return Err(UrdfError::NonFiniteJoint {
            joint: joint.name.clone(),
            field: "axis",
        });
    }
    let norm = axis.norm();
    if norm <= 1e-12 {
        return Err(UrdfError::ZeroAxis {
            joint: joint.name.clone(),
        });
    }
    Ok(axis / norm)
}

/// The position a joint that is not the arm's is held at: `given` (checked), else 0 clamped
/// into the joint's limits.
fn lock_value(joint: &urdf_rs::Joint, given: Option<f64>) -> Result<f64, UrdfError> {
    use urdf_rs::JointType::*;
    let kind = match joint.joint_type {
        Revolute | Continuous | Prismatic => None,
        Fixed => Some("fixed"),
        Floating => Some("floating"),
        Planar => Some("planar"),
        Spherical => Some("spherical"),
    };
    if let Some(kind) = kind {
        return match given {
            Some(_) => Err(UrdfError::NotLockable {
                joint: joint.name.clone(),
                kind,
            }),
            None => Ok(0.0),
        };
    }
    let (lower, upper) = (joint.limit.lower, joint.limit.upper);
    let ranged =
        joint.joint_type != Continuous && lower.is_finite() && upper.is_finite() && lower < upper;
    match given {
        Some(value) if !value.is_finite() => Err(UrdfError::NonFiniteLock {
            joint: joint.name.clone(),
        }),
        Some(value) if ranged && !(lower..=upper).contains(&value) => {
            Err(UrdfError::LockOutsideLimits {
                joint: joint.name.clone(),
                value,
                lower,
                upper,
            })
        }
        Some(value) => Ok(value),
        None if ranged => Ok(0.0_f64.clamp(lower, upper)),
        None => Ok(0.0),
    }
}

/// The motion of a joint held at `value`: its child frame in its joint frame.
fn locked_motion(joint: &urdf_rs::Joint, value: f64) -> Result<Pose<f64>, UrdfError> {
    use urdf_rs::JointType::*;
    if value == 0.0 {
        return Ok(Pose::identity());
    }
    let axis = unit_axis(joint)?;
    Ok(match joint.joint_type {
        Revolute | Continuous => Pose::new(
            nalgebra::Rotation3::new(axis * value).into_inner(),
            Vector3::zeros(),
        ),
        Prismatic => Pose::from_translation(axis * value),
        _ => Pose::identity(),
    })
}

/// The value of `result`, or `None` with its error added to `problems`.
fn kept<T>(result: Result<Option<T>, UrdfError>, problems: &mut Vec<UrdfError>) -> Option<T> {
    result.unwrap_or_else(|e| {
        problems.push(e);
        None
    })
}

fn check_origin(joint: &urdf_rs::Joint) -> Result<(), UrdfError> {
    if finite(&joint.origin.xyz.0) && finite(&joint.origin.rpy.0) {
        Ok(())
    } else {
        Err(UrdfError::NonFiniteJoint {
            joint: joint.name.clone(),
            field: "origin",
        })
    }
}

/// The body's link, checked; `None` where one of its links was rejected already.
fn finish(body: Body) -> Result<Option<ChainLink>, UrdfError> {
    if body.rejected {
        return Ok(None);
    }
    if body.inertia.mass <= 0.0 {
        return Err(UrdfError::NonPositiveMass {
            link: body.name,
            mass: body.inertia.mass,
        });
    }
    if !body.inertia.inertia_is_positive_semidefinite() {
        return Err(UrdfError::InertiaNotPositiveSemidefinite { link: body.name });
    }
    Ok(Some(ChainLink {
        name: body.name,
        merged: body.merged,
        inertia: body.inertia,
    }))
}
