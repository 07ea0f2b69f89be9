//! Choosing the arm in a robot file: a tip in a tree, a root, joints locked on and off the
//! chain (revolute and prismatic), point masses and thin rods, and each mistake named.
//!
//! A locked joint is checked against the same file with that joint written as a fixed joint
//! whose origin holds the locked motion: an independent way to the same rigid body.

use mms_core::{JointKind, Manipulator, SerialArm, Vector};
use mms_urdf::{ChainChoice, UrdfChain, UrdfError};
use std::collections::BTreeMap;

mod common;
use common::joint;

const I: &str = r#"<inertia ixx="0.02" ixy="0.001" ixz="0" iyy="0.03" iyz="0.002" izz="0.025"/>"#;

fn body(name: &str, mass: f64, com: &str) -> String {
    format!(
        r#"<link name="{name}"><inertial><origin xyz="{com}" rpy="0.1 0.2 0.3"/><mass value="{mass}"/>{I}</inertial></link>"#
    )
}

fn point(name: &str, mass: f64, com: &str) -> String {
    format!(
        r#"<link name="{name}"><inertial><origin xyz="{com}"/><mass value="{mass}"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>"#
    )
}

fn finger_joint(name: &str, child: &str, xyz: &str, axis: &str) -> String {
    format!(
        r#"<joint name="{name}" type="prismatic"><origin xyz="{xyz}"/><parent link="hand"/><child link="{child}"/><axis xyz="{axis}"/><limit lower="0" upper="0.04" effort="20" velocity="0.2"/></joint>"#
    )
}

fn robot(parts: &[String]) -> String {
    format!(
        r#"<?xml version="1.0"?><robot name="two-arm">{}</robot>"#,
        parts.concat()
    )
}

/// A torso with a turning head and two 3-joint arms; the left one ends in a hand with two
/// prismatic fingers and a point-mass sensor, and a thin rod hangs from the right one.
fn two_arms() -> Vec<String> {
    let mut p = vec![
        point("world", 0.0, "0 0 0"),
        body("torso", 20.0, "0 0 0.3"),
        joint(
            "torso_fix",
            "fixed",
            "world",
            "torso",
            "0 0 0.8",
            "0 0 0",
            "1 0 0",
        ),
        body("head", 2.0, "0 0 0.1"),
        joint(
            "head_pan", "revolute", "torso", "head", "0 0 0.6", "0 0 0", "0 0 1",
        ),
    ];
    for (side, y) in [("left", "0.2"), ("right", "-0.2")] {
        p.push(body(&format!("{side}_upper"), 3.0, "0.15 0.01 0"));
        p.push(body(&format!("{side}_fore"), 2.0, "0.12 0 0.02"));
        p.push(body(&format!("{side}_wrist"), 1.0, "0.03 0 0"));
        p.push(joint(
            &format!("{side}_shoulder"),
            "revolute",
            "torso",
            &format!("{side}_upper"),
            &format!("0 {y} 0.5"),
            "0.3 0 0",
            "0 1 0",
        ));
        p.push(joint(
            &format!("{side}_elbow"),
            "revolute",
            &format!("{side}_upper"),
            &format!("{side}_fore"),
            "0.3 0 0",
            "0 0 0",
            "0 0 1",
        ));
        p.push(joint(
            &format!("{side}_wrist_pitch"),
            "continuous",
            &format!("{side}_fore"),
            &format!("{side}_wrist"),
            "0.25 0 0",
            "0 0.2 0",
            "0 1 0",
        ));
    }
    p.push(body("hand", 0.7, "0.02 0 0.03"));
    p.push(joint(
        "hand_fix",
        "fixed",
        "left_wrist",
        "hand",
        "0.05 0 0",
        "0 0 0.4",
        "1 0 0",
    ));
    p.push(body("finger_a", 0.02, "0 0.01 0.04"));
    p.push(body("finger_b", 0.02, "0 -0.01 0.04"));
    p.push(finger_joint(
        "finger_a_joint",
        "finger_a",
        "0 0 0.06",
        "0 1 0",
    ));
    p.push(finger_joint(
        "finger_b_joint",
        "finger_b",
        "0 0 0.06",
        "0 -1 0",
    ));
    p.push(point("ft_sensor", 0.1, "0.01 0 0"));
    p.push(joint(
        "ft_fix",
        "fixed",
        "left_wrist",
        "ft_sensor",
        "0.02 0 0",
        "0 0 0",
        "1 0 0",
    ));
    p.push(
        r#"<link name="rod"><inertial><origin xyz="0.1 0 0"/><mass value="0.3"/><inertia ixx="0" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>"#
            .to_string(),
    );
    p.push(joint(
        "rod_fix",
        "fixed",
        "right_wrist",
        "rod",
        "0.04 0 0",
        "0 0 0",
        "1 0 0",
    ));
    p
}

fn choice(tip: Option<&str>, root: Option<&str>, lock: &[(&str, f64)]) -> ChainChoice {
    ChainChoice {
        tip: tip.map(str::to_owned),
        root: root.map(str::to_owned),
        lock: lock
            .iter()
            .map(|(k, v)| (k.to_string(), *v))
            .collect::<BTreeMap<_, _>>(),
    }
}

fn arm3(chain: &UrdfChain) -> SerialArm<f64, 3> {
    chain.arm::<3>().expect("a 3-joint arm")
}

/// H, the bias and the gravity of two arms agree at random states, to 1e-12 relative.
fn same_dynamics<const M: usize>(a: &SerialArm<f64, M>, b: &SerialArm<f64, M>) {
    let mut x = 0.37_f64;
    let mut next = || {
        x = (x * 997.0 + 0.123).fract();
        4.0 * x - 2.0
    };
    for _ in 0..5 {
        let q = Vector::<f64, M>::from_fn(|_, _| next());
        let qd = Vector::<f64, M>::from_fn(|_, _| next());
        let (ha, hb) = (a.mass_matrix(&q), b.mass_matrix(&q));
        let (ba, bb) = (a.bias(&q, &qd), b.bias(&q, &qd));
        let close = |x: f64, y: f64, scale: f64| (x - y).abs() <= 1e-12 * scale.max(1.0);
        let hs = hb.abs().max();
        assert!(
            ha.iter().zip(hb.iter()).all(|(x, y)| close(*x, *y, hs)),
            "H\n{ha}\n{hb}"
        );
        let bs = bb.abs().max();
        assert!(
            ba.iter().zip(bb.iter()).all(|(x, y)| close(*x, *y, bs)),
            "bias\n{ba}\n{bb}"
        );
    }
}

#[test]
fn a_tree_needs_a_tip_and_lists_its_leaves() {
    let text = robot(&two_arms());
    let err = UrdfChain::parse(&text).unwrap_err();
    let said = err.to_string();
    assert!(
        said.starts_with(r#"branching tree at link "torso""#),
        "{said}"
    );
    for leaf in [
        "head",
        "left_upper",
        "finger_a",
        "finger_b",
        "ft_sensor",
        "rod",
    ] {
        let quoted = format!("\"{leaf}\"");
        assert_eq!(
            said.contains(&quoted),
            leaf != "left_upper",
            "{leaf}: {said}"
        );
    }
}

#[test]
fn the_tip_chooses_one_arm_and_locks_every_other_joint() {
    let text = robot(&two_arms());
    let chain = UrdfChain::parse_with(&text, &choice(Some("hand"), None, &[])).unwrap();
    let names: Vec<&str> = chain.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, ["left_shoulder", "left_elbow", "left_wrist_pitch"]);
    let locked: Vec<(&str, f64)> = chain
        .locked
        .iter()
        .map(|j| (j.name.as_str(), j.value))
        .collect();
    assert_eq!(
        locked,
        [
            ("head_pan", 0.0),
            ("right_shoulder", 0.0),
            ("right_elbow", 0.0),
            ("right_wrist_pitch", 0.0),
            ("finger_a_joint", 0.0),
            ("finger_b_joint", 0.0),
        ]
    );
    // The hand, both fingers and the point-mass sensor ride on the last body.
    let last = &chain.links[2];
    assert_eq!(last.name, "left_wrist");
    let mut merged = last.merged.clone();
    merged.sort();
    assert_eq!(merged, ["finger_a", "finger_b", "ft_sensor", "hand"]);
    assert!((last.inertia.mass - (1.0 + 0.7 + 0.02 + 0.02 + 0.1)).abs() < 1e-12);
    // The same arm as the hand-written file with the other arm, the head and the fingers
    // cut off (fingers welded at 0): the locked joints carry nothing into the base.
    let mut parts = two_arms();
    parts.retain(|p| !p.contains("right_") && !p.contains("rod") && !p.contains("\"head"));
    let cut = robot(&parts).replace(r#"type="prismatic""#, r#"type="fixed""#);
    same_dynamics(&arm3(&chain), &arm3(&UrdfChain::parse(&cut).unwrap()));
    // A tip inside the arm ends it there.
    let short = UrdfChain::parse_with(&text, &choice(Some("left_fore"), None, &[])).unwrap();
    assert_eq!(short.dof(), 2);
    assert_eq!(short.links[1].name, "left_fore");
}

#[test]
fn a_locked_joint_is_a_fixed_joint_at_its_value() {
    let text = robot(&two_arms());
    // The elbow locked at 0.7 rad, a finger open 3 cm: against the file with the elbow a
    // fixed joint rotated 0.7 rad about its axis (z) and the finger moved 3 cm along y.
    let chain = UrdfChain::parse_with(
        &text,
        &choice(
            Some("hand"),
            None,
            &[("left_elbow", 0.7), ("finger_a_joint", 0.03)],
        ),
    )
    .unwrap();
    let names: Vec<&str> = chain.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, ["left_shoulder", "left_wrist_pitch"]);
    let edited = text
        .replace(
            r#"<joint name="left_elbow" type="revolute"><origin xyz="0.3 0 0" rpy="0 0 0"/>"#,
            r#"<joint name="left_elbow" type="fixed"><origin xyz="0.3 0 0" rpy="0 0 0.7"/>"#,
        )
        .replace(
            r#"<joint name="finger_a_joint" type="prismatic"><origin xyz="0 0 0.06"/>"#,
            r#"<joint name="finger_a_joint" type="fixed"><origin xyz="0 0.03 0.06"/>"#,
        );
    assert_ne!(edited, text);
    let fixed = UrdfChain::parse_with(&edited, &choice(Some("hand"), None, &[])).unwrap();
    same_dynamics(&chain.arm::<2>().unwrap(), &fixed.arm::<2>().unwrap());
    // Locking the head at 1 rad changes nothing of an arm it does not carry.
    let head =
        UrdfChain::parse_with(&text, &choice(Some("hand"), None, &[("head_pan", 1.0)])).unwrap();
    same_dynamics(
        &arm3(&head),
        &arm3(&UrdfChain::parse_with(&text, &choice(Some("hand"), None, &[])).unwrap()),
    );
}

#[test]
fn a_root_locks_the_joints_above_it() {
    let text = robot(&two_arms());
    let chain =
        UrdfChain::parse_with(&text, &choice(Some("hand"), Some("left_upper"), &[])).unwrap();
    let names: Vec<&str> = chain.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, ["left_elbow", "left_wrist_pitch"]);
    assert!(chain.locked.iter().any(|j| j.name == "left_shoulder"));
    // The same as locking the shoulder at 0 (its default), in the base frame of the file.
    let locked = UrdfChain::parse_with(
        &text,
        &choice(Some("hand"), None, &[("left_shoulder", 0.0)]),
    )
    .unwrap();
    same_dynamics(&chain.arm::<2>().unwrap(), &locked.arm::<2>().unwrap());
}

#[test]
fn a_single_chain_with_locks_needs_no_tip() {
    // One arm and a hand: the fingers locked, the rest is one chain.
    let mut parts = two_arms();
    parts.retain(|p| !p.contains("right_") && !p.contains("rod") && !p.contains("\"head"));
    let text = robot(&parts);
    assert!(matches!(
        UrdfChain::parse(&text),
        Err(UrdfError::Branching { .. })
    ));
    let chain = UrdfChain::parse_with(
        &text,
        &choice(
            None,
            None,
            &[("finger_a_joint", 0.0), ("finger_b_joint", 0.01)],
        ),
    )
    .unwrap();
    assert_eq!(chain.dof(), 3);
}

#[test]
fn each_mistake_in_the_choice_is_named() {
    let text = robot(&two_arms());
    let said = |c: ChainChoice| UrdfChain::parse_with(&text, &c).unwrap_err().to_string();
    assert_eq!(
        said(choice(Some("gripper"), None, &[])),
        r#"tip: link "gripper" does not exist"#
    );
    assert_eq!(
        said(choice(Some("hand"), Some("base"), &[])),
        r#"root: link "base" does not exist"#
    );
    assert_eq!(
        said(choice(Some("hand"), Some("right_upper"), &[])),
        r#"tip: link "hand" does not hang from the root link "right_upper""#
    );
    assert_eq!(
        said(choice(Some("hand"), None, &[("knee", 0.0)])),
        r#"lock: joint "knee" does not exist"#
    );
    assert_eq!(
        said(choice(Some("hand"), None, &[("hand_fix", 0.0)])),
        r#"lock: joint "hand_fix" is fixed: only revolute, continuous and prismatic joints are locked at a value"#
    );
    assert_eq!(
        said(choice(Some("hand"), None, &[("finger_a_joint", 0.05)])),
        r#"lock: joint "finger_a_joint": 0.05 is outside its limits [0, 0.04]"#
    );
    assert_eq!(
        said(choice(Some("hand"), None, &[("left_elbow", f64::NAN)])),
        r#"lock: joint "left_elbow": the value is not finite"#
    );
    // A prismatic joint on the chain is one of the arm's joints.
    let finger = UrdfChain::parse_with(&text, &choice(Some("finger_a"), None, &[])).unwrap();
    let kinds: Vec<JointKind> = finger.joints.iter().map(|j| j.kind).collect();
    assert_eq!(
        kinds,
        [
            JointKind::Revolute,
            JointKind::Revolute,
            JointKind::Revolute,
            JointKind::Prismatic
        ]
    );
    assert_eq!(finger.joints[3].limits.upper, 0.04);
    assert!(finger.arm::<4>().is_ok());
}

#[test]
fn point_masses_and_thin_rods_are_bodies_and_a_joint_that_moves_nothing_is_named() {
    // The right arm carries a thin rod (one principal moment 0): read.
    let text = robot(&two_arms());
    let right = UrdfChain::parse_with(&text, &choice(Some("rod"), None, &[])).unwrap();
    assert_eq!(right.links[2].merged, ["rod"]);
    assert!(right.arm::<3>().is_ok());
    // A joint whose body is one point mass on its own axis moves nothing: H(0) is singular.
    let parts = [
        point("base", 0.0, "0 0 0"),
        body("upper", 1.0, "0.2 0 0"),
        point("spinner", 0.5, "0 0 0.1"),
        joint(
            "shoulder", "revolute", "base", "upper", "0 0 0", "0 0 0", "0 0 1",
        ),
        joint(
            "spin", "revolute", "upper", "spinner", "0.4 0 0", "0 0 0", "0 0 1",
        ),
    ];
    let chain = UrdfChain::parse(&robot(&parts)).unwrap();
    let err = chain.arm::<2>().unwrap_err();
    assert!(
        matches!(&err, UrdfError::SingularMassMatrix { joint } if joint == "spin"),
        "{err}"
    );
    assert_eq!(
        err.to_string(),
        r#"joint "spin": the mass matrix H(0) is singular (the joint moves no mass or inertia that the joints before it do not)"#
    );
    // Off its axis, the same point mass is a body.
    let moved = robot(&parts).replace(r#"<origin xyz="0 0 0.1"/>"#, r#"<origin xyz="0.1 0 0"/>"#);
    assert!(UrdfChain::parse(&moved).unwrap().arm::<2>().is_ok());
}

#[test]
fn every_problem_of_a_file_is_in_one_error() {
    let bad_inertia = r#"<link name="left_fore"><inertial><origin xyz="0 0 0"/><mass value="2"/><inertia ixx="0.01" ixy="0.02" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>"#;
    let mut parts = two_arms();
    for p in parts.iter_mut() {
        if p.starts_with(r#"<link name="left_fore">"#) {
            *p = bad_inertia.to_string();
        }
        if p.starts_with(r#"<link name="left_wrist">"#) {
            *p = p.replace(r#"<mass value="1"/>"#, r#"<mass value="-1"/>"#);
        }
        if p.contains(r#"name="left_elbow""#) {
            *p = p.replace(r#"<axis xyz="0 0 1"/>"#, r#"<axis xyz="0 0 0"/>"#);
        }
    }
    let err = UrdfChain::parse_with(&robot(&parts), &choice(Some("hand"), None, &[])).unwrap_err();
    let UrdfError::Several(all) = &err else {
        panic!("one error for all: {err}")
    };
    let said: Vec<String> = all.iter().map(|e| e.to_string()).collect();
    assert_eq!(
        said,
        [
            r#"joint "left_elbow": axis has zero length"#,
            r#"link "left_fore": inertia is not positive semi-definite"#,
            r#"link "left_wrist": mass must be > 0, got -1"#,
        ]
    );
    assert!(
        err.to_string()
            .starts_with("3 problems: joint \"left_elbow\"")
    );
    // The other arm is not the chain: its problems are none of the arm's.
    let right = UrdfChain::parse_with(&robot(&parts), &choice(Some("rod"), None, &[]));
    assert!(right.is_ok(), "{:?}", right.err());
    // Structure: two unknown links and a second parent, all at once.
    let mut parts = two_arms();
    parts.push(joint(
        "ghost", "fixed", "nowhere", "head", "0 0 0", "0 0 0", "1 0 0",
    ));
    parts.push(joint(
        "ghost2", "fixed", "torso", "nothing", "0 0 0", "0 0 0", "1 0 0",
    ));
    parts.push(joint(
        "again", "fixed", "torso", "head", "0 0 0", "0 0 0", "1 0 0",
    ));
    let said = UrdfChain::parse(&robot(&parts)).unwrap_err().to_string();
    assert_eq!(
        said,
        r#"3 problems: joint "ghost": parent link "nowhere" does not exist; joint "ghost2": child link "nothing" does not exist; link "head": child of two joints, "head_pan" and "again""#
    );
}

/// The arm of a chain of any joint count the core takes, or the error.
fn any_arm(chain: &UrdfChain) -> Result<usize, UrdfError> {
    match chain.dof() {
        1 => chain.arm::<1>().map(|_| 1),
        2 => chain.arm::<2>().map(|_| 2),
        3 => chain.arm::<3>().map(|_| 3),
        4 => chain.arm::<4>().map(|_| 4),
        5 => chain.arm::<5>().map(|_| 5),
        6 => chain.arm::<6>().map(|_| 6),
        7 => chain.arm::<7>().map(|_| 7),
        n => Ok(n),
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(256))]

    /// Any byte of the two-arm file replaced, the file cut anywhere, any tip, root and lock:
    /// an error or an arm, never a panic; and an arm built from what was read.
    #[test]
    fn any_mutated_tree_and_choice_is_an_error_or_an_arm(
        at in 0usize..100_000,
        byte in 0x20u8..0x7f,
        cut in proptest::option::of(0usize..100_000),
        tip in proptest::option::of(0usize..64),
        root in proptest::option::of(0usize..64),
        lock in proptest::option::of((0usize..64, -3.0f64..3.0)),
    ) {
        let good = robot(&two_arms());
        let mut bytes = good.clone().into_bytes();
        let k = at % bytes.len();
        bytes[k] = byte;
        let mut text = String::from_utf8(bytes).expect("ASCII in, ASCII out");
        if let Some(cut) = cut {
            text.truncate(cut % (text.len() + 1));
        }
        let links = ["world", "torso", "head", "hand", "left_upper", "left_fore", "left_wrist", "finger_a", "rod", "right_wrist", "nowhere"];
        let joints = ["head_pan", "left_elbow", "finger_a_joint", "hand_fix", "right_shoulder", "ghost"];
        let choice = ChainChoice {
            tip: tip.map(|i| links[i % links.len()].to_owned()),
            root: root.map(|i| links[i % links.len()].to_owned()),
            lock: lock
                .map(|(j, v)| (joints[j % joints.len()].to_owned(), v))
                .into_iter()
                .collect(),
        };
        let outcome = std::panic::catch_unwind(|| {
            UrdfChain::parse_with(&text, &choice).and_then(|c| any_arm(&c))
        });
        proptest::prop_assert!(outcome.is_ok(), "panicked on {:?} with {:?}", text, choice);
    }
}
