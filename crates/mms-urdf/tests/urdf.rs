//! URDF to chain to arm: the paper's arm written as URDF, welding fixed links, and every
//! rejection with the element named.

use mms_core::{Joint, Manipulator, Planar2, Pose, RigidInertia, SerialArm, Vector};
use mms_urdf::{UrdfChain, UrdfError, read_arm};
use nalgebra::{Matrix3, Vector2, Vector3};

mod common;
use common::joint;

fn inertial(xyz: &str, rpy: &str, mass: f64, i: [f64; 6]) -> String {
    format!(
        r#"<inertial><origin xyz="{xyz}" rpy="{rpy}"/><mass value="{mass}"/>
           <inertia ixx="{}" ixy="{}" ixz="{}" iyy="{}" iyz="{}" izz="{}"/></inertial>"#,
        i[0], i[1], i[2], i[3], i[4], i[5]
    )
}

fn link(name: &str, body: &str) -> String {
    format!(r#"<link name="{name}">{body}</link>"#)
}

fn robot(parts: &[String]) -> String {
    format!(
        r#"<?xml version="1.0"?><robot name="test">{}</robot>"#,
        parts.concat()
    )
}

/// Planar2's arm: joints about z, links along x, gravity along −y.
fn planar2_urdf(arm: &Planar2<f64>, extra: &[String]) -> String {
    let i = |v: f64| [v, 0.0, 0.0, v, 0.0, v];
    let mut parts = vec![
        link("base", ""),
        link(
            "upper",
            &inertial(&format!("{} 0 0", arm.lc1), "0 0 0", arm.m1, i(arm.i1)),
        ),
        link(
            "fore",
            &inertial(&format!("{} 0 0", arm.lc2), "0 0 0", arm.m2, i(arm.i2)),
        ),
        joint(
            "shoulder", "revolute", "base", "upper", "0 0 0", "0 0 0", "0 0 1",
        ),
        joint(
            "elbow",
            "continuous",
            "upper",
            "fore",
            &format!("{} 0 0", arm.l1),
            "0 0 0",
            "0 0 1",
        ),
    ];
    parts.extend_from_slice(extra);
    robot(&parts)
}

fn planar_gravity(arm: &Planar2<f64>) -> Vector3<f64> {
    Vector3::new(0.0, -arm.g, 0.0)
}

fn assert_same<const M: usize>(
    a: &impl Manipulator<f64, M>,
    b: &impl Manipulator<f64, M>,
    tol: f64,
) {
    for s in 0..5 {
        let t = s as f64;
        let q = Vector::<f64, M>::from_fn(|k, _| (1.3 * t + 0.7 * k as f64).sin() * 3.0);
        let qd = Vector::<f64, M>::from_fn(|k, _| (0.4 * t - 1.1 * k as f64).cos() * 2.0);
        let v = Vector::<f64, M>::from_fn(|k, _| (2.1 * t + k as f64).sin() * 20.0);
        let pairs = [
            (
                a.mass_matrix(&q).as_slice().to_vec(),
                b.mass_matrix(&q).as_slice().to_vec(),
            ),
            (
                a.bias(&q, &qd).as_slice().to_vec(),
                b.bias(&q, &qd).as_slice().to_vec(),
            ),
            (
                a.gravity(&q).as_slice().to_vec(),
                b.gravity(&q).as_slice().to_vec(),
            ),
            (
                a.inverse_dynamics(&q, &qd, &v).as_slice().to_vec(),
                b.inverse_dynamics(&q, &qd, &v).as_slice().to_vec(),
            ),
            (
                a.forward_dynamics(&q, &qd, &v).as_slice().to_vec(),
                b.forward_dynamics(&q, &qd, &v).as_slice().to_vec(),
            ),
        ];
        for (x, y) in pairs {
            let scale = 1.0 + x.iter().chain(&y).fold(0.0f64, |m, e| m.max(e.abs()));
            for (p, r) in x.iter().zip(&y) {
                assert!((p - r).abs() <= tol * scale, "{x:?} vs {y:?}");
            }
        }
    }
}

#[test]
fn a_two_link_planar_urdf_is_planar2() {
    let random = Planar2 {
        m1: 2.3,
        m2: 0.7,
        l1: 1.4,
        l2: 0.9,
        lc1: 0.6,
        lc2: 0.35,
        i1: 0.21,
        i2: 0.04,
        g: 9.7,
    };
    for paper in [Planar2::<f64>::uniform(), random] {
        let chain = UrdfChain::parse(&planar2_urdf(&paper, &[]))
            .unwrap()
            .with_gravity(planar_gravity(&paper));
        assert_eq!(chain.dof(), 2);
        assert_eq!(chain.root, "base");
        assert_eq!(chain.joints[1].name, "elbow");
        let arm: SerialArm<f64, 2> = chain.arm().unwrap();
        assert_same::<2>(&arm, &paper, 1e-12);
    }
    // Standard gravity by default.
    let chain = UrdfChain::parse(&planar2_urdf(&Planar2::uniform(), &[])).unwrap();
    assert_eq!(chain.gravity, Vector3::new(0.0, 0.0, -9.81));
    // Planar2 in a horizontal plane under −z gravity has no gravity torque.
    let arm: SerialArm<f64, 2> = chain.arm().unwrap();
    assert!(arm.gravity(&Vector2::new(0.4, 1.0)).norm() < 1e-12);
}

#[test]
fn a_fixed_tool_link_is_welded_to_its_parent() {
    let paper = Planar2::<f64>::uniform();
    let (tool_xyz, tool_rpy) = ([0.9, 0.1, -0.05], [0.3, -0.4, 1.1]);
    let (com_xyz, com_rpy) = ([0.02, -0.03, 0.04], [-0.2, 0.5, 0.1]);
    let tool_inertia = [0.004, 0.0005, -0.0002, 0.003, 0.0001, 0.005];
    let tool_mass = 0.45;
    let fmt = |v: [f64; 3]| format!("{} {} {}", v[0], v[1], v[2]);
    let extra = [
        link(
            "tool",
            &inertial(&fmt(com_xyz), &fmt(com_rpy), tool_mass, tool_inertia),
        ),
        joint(
            "flange",
            "fixed",
            "fore",
            "tool",
            &fmt(tool_xyz),
            &fmt(tool_rpy),
            "1 0 0",
        ),
        // A massless frame welded to the tool (no <inertial>) changes nothing.
        link("tcp", ""),
        joint(
            "tcp_joint",
            "fixed",
            "tool",
            "tcp",
            "0 0 0.1",
            "0 0 0",
            "1 0 0",
        ),
    ];
    let chain = UrdfChain::parse(&planar2_urdf(&paper, &extra))
        .unwrap()
        .with_gravity(planar_gravity(&paper));
    assert_eq!(chain.links[1].merged, ["tool", "tcp"]);
    let welded: SerialArm<f64, 2> = chain.arm().unwrap();

    // By hand: the tool's centre of mass and inertia in the forearm's frame, then the
    // parallel-axis theorem about the combined centre of mass.
    let flange = Pose::from_xyz_rpy(tool_xyz, tool_rpy);
    let com_frame = flange.compose(&Pose::from_xyz_rpy(com_xyz, com_rpy));
    let [ixx, ixy, ixz, iyy, iyz, izz] = tool_inertia;
    let i_tool = Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz);
    let c_tool = com_frame.translation;
    let i_tool = com_frame.rotation * i_tool * com_frame.rotation.transpose();
    let c_fore = Vector3::new(paper.lc2, 0.0, 0.0);
    let i_fore = Matrix3::identity() * paper.i2;
    let mass = paper.m2 + tool_mass;
    let com = (c_fore * paper.m2 + c_tool * tool_mass) / mass;
    let shift = |m: f64, d: Vector3<f64>| (Matrix3::identity() * d.dot(&d) - d * d.transpose()) * m;
    let inertia = i_fore + shift(paper.m2, c_fore - com) + i_tool + shift(tool_mass, c_tool - com);
    let joints = [
        Joint::new(Pose::identity(), Vector3::z()),
        Joint::new(
            Pose::from_translation(Vector3::new(paper.l1, 0.0, 0.0)),
            Vector3::z(),
        ),
    ];
    let links = [
        RigidInertia::new(
            paper.m1,
            Vector3::new(paper.lc1, 0.0, 0.0),
            Matrix3::identity() * paper.i1,
        ),
        RigidInertia::new(mass, com, inertia),
    ];
    let by_hand = SerialArm::new(joints, links, planar_gravity(&paper)).unwrap();
    assert_same::<2>(&welded, &by_hand, 1e-12);
    // And it is not Planar2 any more.
    let h =
        welded.mass_matrix(&Vector2::new(0.1, 0.2)) - paper.mass_matrix(&Vector2::new(0.1, 0.2));
    assert!(h.norm() > 0.1);
}

#[test]
fn fixed_joints_between_moving_ones_compose() {
    // base -fixed-> mount -revolute-> a -fixed-> spacer -revolute-> b, against the same arm
    // with the fixed origins composed by hand.
    let i = [0.01, 0.0, 0.0, 0.02, 0.0, 0.03];
    let text = robot(&[
        link("base", &inertial("0 0 0", "0 0 0", 100.0, i)),
        link("mount", &inertial("0 0 0", "0 0 0", 50.0, i)),
        link("a", &inertial("0.1 0 0", "0 0 0", 1.0, i)),
        link("spacer", ""),
        link("b", &inertial("0 0.2 0", "0.1 0 0", 2.0, i)),
        joint(
            "to_mount", "fixed", "base", "mount", "0 0 0.5", "0 0 0.3", "1 0 0",
        ),
        joint(
            "j1", "revolute", "mount", "a", "0.1 0 0", "0.2 0 0", "0 1 0",
        ),
        joint(
            "to_spacer",
            "fixed",
            "a",
            "spacer",
            "0.3 0 0",
            "0 0.4 0",
            "1 0 0",
        ),
        joint(
            "j2", "revolute", "spacer", "b", "0 0 0.2", "0 0 -0.5", "1 1 0",
        ),
    ]);
    let chain = UrdfChain::parse(&text).unwrap();
    assert_eq!(chain.links[0].merged, ["spacer"]);
    let arm: SerialArm<f64, 2> = chain.arm().unwrap();
    let p = |xyz: [f64; 3], rpy: [f64; 3]| Pose::from_xyz_rpy(xyz, rpy);
    let joints = [
        Joint::new(
            p([0.0, 0.0, 0.5], [0.0, 0.0, 0.3]).compose(&p([0.1, 0.0, 0.0], [0.2, 0.0, 0.0])),
            Vector3::y(),
        ),
        Joint::new(
            p([0.3, 0.0, 0.0], [0.0, 0.4, 0.0]).compose(&p([0.0, 0.0, 0.2], [0.0, 0.0, -0.5])),
            Vector3::new(1.0, 1.0, 0.0),
        ),
    ];
    let tensor = Matrix3::from_diagonal(&Vector3::new(0.01, 0.02, 0.03));
    let links = [
        RigidInertia::new(1.0, Vector3::new(0.1, 0.0, 0.0), tensor),
        RigidInertia::from_inertial(&p([0.0, 0.2, 0.0], [0.1, 0.0, 0.0]), 2.0, tensor),
    ];
    let by_hand = SerialArm::new(joints, links, Vector3::new(0.0, 0.0, -9.81)).unwrap();
    assert_same::<2>(&arm, &by_hand, 1e-13);
}

fn two_links(extra: &[String]) -> Vec<String> {
    let i = [0.01, 0.0, 0.0, 0.01, 0.0, 0.01];
    let mut parts = vec![
        link("base", ""),
        link("upper", &inertial("0.5 0 0", "0 0 0", 1.0, i)),
        link("forearm", &inertial("0.5 0 0", "0 0 0", 1.0, i)),
        joint(
            "shoulder", "revolute", "base", "upper", "0 0 0", "0 0 0", "0 0 1",
        ),
        joint(
            "elbow", "revolute", "upper", "forearm", "1 0 0", "0 0 0", "0 0 1",
        ),
    ];
    parts.extend_from_slice(extra);
    parts
}

fn error_of(text: &str) -> String {
    UrdfChain::parse(text).unwrap_err().to_string()
}

#[test]
fn each_bad_description_is_rejected_with_the_element_named() {
    let i = [0.01, 0.0, 0.0, 0.01, 0.0, 0.01];
    // Branching: two moving subtrees at "upper".
    let text = robot(&two_links(&[
        link("other", &inertial("0 0 0", "0 0 0", 1.0, i)),
        joint(
            "wrist", "revolute", "upper", "other", "0 0 0", "0 0 0", "1 0 0",
        ),
    ]));
    let err = UrdfChain::parse(&text).unwrap_err();
    assert!(
        matches!(&err, UrdfError::Branching { link, .. } if link == "upper"),
        "{err}"
    );
    assert_eq!(
        err.to_string(),
        r#"branching tree at link "upper": joints "elbow", "wrist" each lead to moving joints; choose the arm's last link with tip (the tree's leaves: "forearm", "other")"#
    );
    // A branch through a fixed joint that leads to a moving one is branching too.
    let text = robot(&two_links(&[
        link("bracket", ""),
        link("other", &inertial("0 0 0", "0 0 0", 1.0, i)),
        joint(
            "weld", "fixed", "upper", "bracket", "0 0 0", "0 0 0", "1 0 0",
        ),
        joint(
            "wrist", "revolute", "bracket", "other", "0 0 0", "0 0 0", "1 0 0",
        ),
    ]));
    assert!(error_of(&text).starts_with(r#"branching tree at link "upper""#));

    // Unsupported joint types.
    for kind in ["floating", "planar"] {
        let text = robot(&two_links(&[
            link("carriage", &inertial("0 0 0", "0 0 0", 1.0, i)),
            joint(
                "slider", kind, "forearm", "carriage", "0 0 0", "0 0 0", "1 0 0",
            ),
        ]));
        assert_eq!(
            error_of(&text),
            format!(
                r#"joint "slider": {kind} joints are not supported on the arm's chain (only revolute, continuous, prismatic and fixed; lock it, or end the chain before it with tip)"#
            )
        );
    }

    // Zero axis.
    let mut parts = two_links(&[]);
    parts[4] = joint(
        "elbow", "revolute", "upper", "forearm", "1 0 0", "0 0 0", "0 0 0",
    );
    assert_eq!(
        error_of(&robot(&parts)),
        r#"joint "elbow": axis has zero length"#
    );

    // Negative mass, zero mass (missing inertial on a moving link), non-PD inertia.
    let mut parts = two_links(&[]);
    parts[2] = link("forearm", &inertial("0.5 0 0", "0 0 0", -1.0, i));
    assert_eq!(
        error_of(&robot(&parts)),
        r#"link "forearm": mass must be > 0, got -1"#
    );
    parts[2] = link("forearm", "");
    assert_eq!(
        error_of(&robot(&parts)),
        r#"link "forearm": mass must be > 0, got 0"#
    );
    parts[2] = link(
        "forearm",
        &inertial("0.5 0 0", "0 0 0", 1.0, [0.01, 0.02, 0.0, 0.01, 0.0, 0.01]),
    );
    assert_eq!(
        error_of(&robot(&parts)),
        r#"link "forearm": inertia is not positive semi-definite"#
    );
    parts[2] = link(
        "forearm",
        &inertial("0.5 0 0", "0 0 0", 1.0, [0.01, 0.0, 0.0, 0.01, 0.0, -0.01]),
    );
    let err = UrdfChain::parse(&robot(&parts)).unwrap_err();
    assert!(
        matches!(&err, UrdfError::InertiaNotPositiveSemidefinite { link } if link == "forearm")
    );
    // A welded link with a mass needs a valid inertia too.
    let text = robot(&two_links(&[
        link(
            "tool",
            &inertial("0 0 0", "0 0 0", 1.0, [0.0, 0.0, 0.0, 0.0, 0.0, -1e-3]),
        ),
        joint(
            "flange", "fixed", "forearm", "tool", "0 0 0", "0 0 0", "1 0 0",
        ),
    ]));
    assert_eq!(
        error_of(&text),
        r#"link "tool": inertia is not positive semi-definite"#
    );
    // The base's inertia is ignored, whatever it is.
    let mut parts = two_links(&[]);
    parts[0] = link("base", &inertial("0 0 0", "0 0 0", 1.0, [0.0; 6]));
    assert!(UrdfChain::parse(&robot(&parts)).is_ok());

    // Structure: unknown link, two parents, two roots, no root.
    let text = robot(&two_links(&[joint(
        "ghost", "fixed", "forearm", "nowhere", "0 0 0", "0 0 0", "1 0 0",
    )]));
    assert_eq!(
        error_of(&text),
        r#"joint "ghost": child link "nowhere" does not exist"#
    );
    let text = robot(&two_links(&[joint(
        "again", "fixed", "base", "forearm", "0 0 0", "0 0 0", "1 0 0",
    )]));
    assert_eq!(
        error_of(&text),
        r#"link "forearm": child of two joints, "elbow" and "again""#
    );
    let text = robot(&two_links(&[link("stray", "")]));
    assert_eq!(
        error_of(&text),
        r#"more than one root link: "base", "stray""#
    );
    let text = robot(&two_links(&[joint(
        "loop", "fixed", "forearm", "base", "0 0 0", "0 0 0", "1 0 0",
    )]));
    assert_eq!(
        error_of(&text),
        "no root link: every link is the child of a joint"
    );
    let text = robot(&two_links(&[
        link("a", ""),
        link("b", ""),
        joint("ab", "fixed", "a", "b", "0 0 0", "0 0 0", "1 0 0"),
        joint("ba", "fixed", "b", "a", "0 0 0", "0 0 0", "1 0 0"),
    ]));
    assert!(
        error_of(&text).contains("not reachable from the root link \"base\""),
        "{}",
        error_of(&text)
    );
}

#[test]
fn files_malformed_text_and_the_joint_count() {
    // Missing file.
    let err = UrdfChain::from_file("/nonexistent/arm.urdf").unwrap_err();
    assert!(
        matches!(&err, UrdfError::Io { path, .. } if path.to_str() == Some("/nonexistent/arm.urdf"))
    );
    assert!(
        err.to_string()
            .starts_with("cannot read /nonexistent/arm.urdf: "),
        "{err}"
    );

    // A file that is there.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("arm.urdf");
    std::fs::write(&path, robot(&two_links(&[]))).unwrap();
    let arm: SerialArm<f64, 2> = read_arm(&path).unwrap();
    assert_eq!(arm.joints().len(), 2);

    // Wrong M.
    let chain = UrdfChain::from_file(&path).unwrap();
    let err = chain.arm::<3>().unwrap_err();
    assert!(matches!(
        err,
        UrdfError::WrongJointCount {
            expected: 3,
            found: 2
        }
    ));
    assert_eq!(
        err.to_string(),
        "the chain has 2 moving joints, the arm asked for has 3"
    );

    // Non-finite gravity, named by the arm.
    let err = chain
        .clone()
        .with_gravity(Vector3::new(f64::NAN, 0.0, 0.0))
        .arm::<2>()
        .unwrap_err();
    assert!(matches!(err, UrdfError::NonFiniteGravity));
}

#[test]
fn malformed_input_is_an_error_not_a_panic() {
    let good = robot(&two_links(&[]));
    let mut inputs: Vec<String> = vec![
        String::new(),
        "not xml at all".into(),
        "<robot".into(),
        "<robot name=\"x\"><link name=\"a\"></robot>".into(),
        "<robot name=\"x\"><joint name=\"j\" type=\"revolute\"></joint></robot>".into(),
        "<robot name=\"x\"><joint name=\"j\" type=\"teleport\"><parent link=\"a\"/><child link=\"b\"/></joint><link name=\"a\"/><link name=\"b\"/></robot>".into(),
        good.replace("0.5 0 0", "0.5 zero 0"),
        good.replace("value=\"1\"", "value=\"heavy\""),
        good.replace("0 0 1", "nan 0 1"),
        good.replace("0 0 1", "inf 0 1"),
    ];
    // Every truncation of a good file.
    for cut in (0..good.len()).step_by(7) {
        if good.is_char_boundary(cut) {
            inputs.push(good[..cut].to_string());
        }
    }
    for input in &inputs {
        let outcome =
            std::panic::catch_unwind(|| UrdfChain::parse(input).and_then(|c| c.arm::<2>()));
        let result = outcome.unwrap_or_else(|_| panic!("panicked on {input:?}"));
        if let Err(err) = result {
            assert!(!err.to_string().is_empty());
        }
    }
    let err = UrdfChain::parse("<robot").unwrap_err();
    assert!(matches!(err, UrdfError::Parse { .. }), "{err}");
    assert!(err.to_string().starts_with("malformed URDF: "));
    let err = UrdfChain::parse(&good.replace("0 0 1", "nan 0 1")).unwrap_err();
    assert!(
        err.to_string().contains("not finite") || matches!(err, UrdfError::Parse { .. }),
        "{err}"
    );
}

#[test]
fn moments_that_no_rigid_body_has_are_listed_and_the_chain_still_reads() {
    // 0.01 + 0.01 < 0.05: positive definite, but the largest moment exceeds the sum of the
    // other two. A flat plate (0.01 + 0.01 = 0.02) sits on the boundary and is physical.
    let impossible = link(
        "camera",
        &inertial("0 0 0", "0 0 0", 0.2, [0.01, 0.0, 0.0, 0.01, 0.0, 0.05]),
    );
    let plate = link(
        "plate",
        &inertial("0 0 0", "0 0 0", 0.2, [0.01, 0.0, 0.0, 0.01, 0.0, 0.02]),
    );
    let parts = two_links(&[
        impossible,
        plate,
        joint(
            "mount", "fixed", "forearm", "camera", "0 0 0", "0 0 0", "0 0 1",
        ),
        joint(
            "flange", "fixed", "upper", "plate", "0 0 0", "0 0 0", "0 0 1",
        ),
    ]);
    let chain = UrdfChain::parse(&robot(&parts)).expect("positive definite: read");
    assert_eq!(chain.implausible_inertias.len(), 1, "{chain:?}");
    let bad = &chain.implausible_inertias[0];
    assert_eq!(bad.link, "camera");
    assert!((bad.moments[2] - 0.05).abs() < 1e-15, "{:?}", bad.moments);
    let text = bad.to_string();
    assert!(
        text.starts_with("link \"camera\": principal moments"),
        "{text}"
    );
    assert!(text.contains("5.000e-2"), "{text}");
    // A rotated tensor with the same moments is judged by its principal moments.
    let (c, s) = (0.6f64, 0.8f64);
    let rotated = |d: [f64; 3]| {
        // R diag(d) Rᵀ for a rotation about z by atan2(s, c).
        let xx = c * c * d[0] + s * s * d[1];
        let yy = s * s * d[0] + c * c * d[1];
        let xy = c * s * (d[0] - d[1]);
        [xx, xy, 0.0, yy, 0.0, d[2]]
    };
    let tilted = two_links(&[
        link(
            "wrist",
            &inertial("0 0 0", "0 0 0", 0.2, rotated([0.05, 0.01, 0.01])),
        ),
        joint(
            "mount", "fixed", "forearm", "wrist", "0 0 0", "0 0 0", "0 0 1",
        ),
    ]);
    let chain = UrdfChain::parse(&robot(&tilted)).unwrap();
    assert_eq!(chain.implausible_inertias.len(), 1);
    assert_eq!(chain.implausible_inertias[0].link, "wrist");
    assert!(
        UrdfChain::parse(&robot(&two_links(&[])))
            .unwrap()
            .implausible_inertias
            .is_empty()
    );
}

/// A moving joint's `<limit>` is read as the file gives it; a continuous joint has no
/// position range, and a joint without `<limit>` (urdf-rs reads zeros before URDF 1.2) has
/// no limit at all.
#[test]
fn joint_limits_are_read_with_infinities_where_the_file_gives_none() {
    let arm = Planar2::<f64>::uniform();
    let text = planar2_urdf(&arm, &[]);
    let chain: UrdfChain = text.parse().unwrap();
    let l = chain.joints[0].limits;
    assert_eq!(
        (l.lower, l.upper, l.velocity, l.effort),
        (-3.0, 3.0, 5.0, 10.0)
    );
    assert!(l.has_range());
    let continuous: UrdfChain = text.replacen("revolute", "continuous", 1).parse().unwrap();
    let l = continuous.joints[0].limits;
    assert_eq!((l.lower, l.upper), (f64::NEG_INFINITY, f64::INFINITY));
    assert!(!l.has_range() && l.velocity == 5.0);
    let bare: UrdfChain = text
        .replace(
            r#"<limit lower="-3" upper="3" effort="10" velocity="5"/>"#,
            "",
        )
        .parse()
        .unwrap();
    assert_eq!(bare.joints[1].limits, mms_urdf::JointLimits::NONE);
}
