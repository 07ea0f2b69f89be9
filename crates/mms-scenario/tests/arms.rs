//! Arms in scenario files: the three kinds load with their joint count, a team of one arm per
//! agent needs one m, the leader, formations and initial states live in R^m, and every bad
//! arm is an error with its field path (never a panic).

use mms_scenario::{ArmSpec, Scenario, ScenarioError};
use serde_json::{Value, json};
use std::path::Path;

fn scenarios() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

fn load(name: &str) -> Scenario {
    Scenario::from_path(&scenarios().join(format!("{name}.json"))).unwrap()
}

/// `value` with `arm` as every agent's arm and everything in R^m made to fit (a constant
/// leader, zero offsets, uniform initial states).
fn with_arm(arm: Value, m: usize) -> Value {
    let mut v = Scenario::paper().to_value();
    let agents = v["agents"].as_object_mut().unwrap();
    agents.remove("arm");
    agents.insert("arm".into(), arm);
    v["leader"] = json!({"type": "constant", "position": vec![0.0; m]});
    v["formations"] = json!([{"offsets": vec![vec![0.0; m]; 6]}]);
    v
}

fn error_of(v: Value) -> ScenarioError {
    Scenario::from_value(v).expect_err("invalid")
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

#[test]
fn shipped_teams_load_with_their_joint_counts() {
    assert_eq!(load("planar3").joints(), 3);
    assert_eq!(load("ur5-team").joints(), 6);
    assert_eq!(load("panda-team").joints(), 7);
    let mixed = load("mixed-payload");
    assert_eq!(mixed.joints(), 6);
    let ArmSpec::Urdf { payload, .. } = mixed.agents.arm(5) else {
        panic!("urdf arm")
    };
    assert_eq!(payload.as_ref().map(|p| p.mass), Some(5.0));
    // The canonical form (absolute URDF paths) loads back equal, from anywhere.
    for s in [load("ur5-team"), mixed] {
        assert_eq!(Scenario::from_value(s.to_value()).unwrap(), s);
    }
}

#[test]
fn urdf_paths_are_relative_to_the_scenario_file() {
    let text = std::fs::read_to_string(scenarios().join("ur5-team.json")).unwrap();
    // From the text alone the path is relative to the current directory (the crate's), where
    // there is no robots/ folder.
    let e = Scenario::from_json(&text).expect_err("not found from here");
    assert_eq!(e.path(), Some("agents.arm.path"));
    assert!(e.to_string().contains("cannot read"), "{e}");
    let s = Scenario::from_json_in(&text, &[], &scenarios()).unwrap();
    assert_eq!(s, load("ur5-team"));
}

#[test]
fn bad_urdf_files_are_errors_naming_the_field_and_the_element() {
    let dir = tempfile::tempdir().unwrap();
    let joint = |name: &str, kind: &str, parent: &str, child: &str| {
        format!(
            r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>
               <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
               <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#
        )
    };
    let link = |name: &str| {
        format!(
            r#"<link name="{name}"><inertial><origin xyz="0 0 0.05" rpy="0 0 0"/><mass value="1"/>
               <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>"#
        )
    };
    let robot = |body: String| {
        format!(r#"<?xml version="1.0"?><robot name="r"><link name="base"/>{body}</robot>"#)
    };
    let cases: Vec<(&str, String, &str)> = vec![
        ("malformed.urdf", "<robot name=\"r\"><link".to_owned(), ""),
        (
            "planar.urdf",
            robot(format!(
                "{}{}",
                joint("slider", "planar", "base", "a"),
                link("a")
            )),
            "slider",
        ),
        (
            "branching.urdf",
            robot(format!(
                "{}{}{}{}",
                joint("j1", "revolute", "base", "a"),
                link("a"),
                joint("j2", "revolute", "base", "b"),
                link("b")
            )),
            "base",
        ),
        (
            "floating.urdf",
            robot(format!(
                "{}{}",
                joint("free", "floating", "base", "a"),
                link("a")
            )),
            "free",
        ),
    ];
    for (file, text, element) in cases {
        let path = write(dir.path(), file, &text);
        let e = error_of(with_arm(json!({"type": "urdf", "path": path}), 1));
        assert_eq!(e.path(), Some("agents.arm.path"), "{file}: {e}");
        assert!(e.to_string().contains(element), "{file}: {e}");
    }
    let e = error_of(with_arm(
        json!({"type": "urdf", "path": "/no/such/robot.urdf"}),
        6,
    ));
    assert_eq!(e.path(), Some("agents.arm.path"));
    assert!(e.to_string().contains("/no/such/robot.urdf"), "{e}");
    let e = error_of(with_arm(
        json!({"type": "urdf", "path": "x.urdf", "lenght": 1}),
        6,
    ));
    assert!(e.to_string().contains("unknown field \"lenght\""), "{e}");
}

#[test]
fn planar_arms_are_validated_link_by_link() {
    let good = json!({"length": 1.0, "mass": 1.0, "com": 0.5, "inertia": 0.1});
    let s = Scenario::from_value(with_arm(
        json!({"type": "planar", "links": [good, good, good]}),
        3,
    ))
    .unwrap();
    assert_eq!(s.joints(), 3);
    let e = error_of(with_arm(
        json!({"type": "planar", "links": [good, {"length": 1.0, "mass": -1.0, "com": 0.5, "inertia": 0.1}]}),
        2,
    ));
    assert_eq!(
        e.to_string(),
        "agents.arm.links[1].mass: must be > 0, got -1"
    );
    let e = error_of(with_arm(json!({"type": "planar", "links": []}), 1));
    assert_eq!(e.path(), Some("agents.arm.links"));
    let eight = vec![good.clone(); 8];
    let e = error_of(with_arm(json!({"type": "planar", "links": eight}), 8));
    assert!(e.to_string().contains("mms supports 1 to 7"), "{e}");
}

#[test]
fn a_team_needs_one_joint_count_and_one_arm_per_agent() {
    let link = json!({"length": 1.0, "mass": 1.0, "com": 0.5, "inertia": 0.1});
    let two = json!({"type": "planar", "links": [link, link]});
    let three = json!({"type": "planar", "links": [link, link, link]});
    let mut v = with_arm(two.clone(), 2);
    let agents = v["agents"].as_object_mut().unwrap();
    agents.remove("arm");
    agents.insert("arms".into(), json!([two, two, two, three, two, two]));
    let e = error_of(v.clone());
    assert_eq!(e.path(), Some("agents.arms[3]"));
    assert!(e.to_string().contains("same number of joints"), "{e}");
    v["agents"]["arms"] = json!([two, two]);
    let e = error_of(v.clone());
    assert_eq!(
        e.to_string(),
        "agents.arms: expected 6 arms (agents.count), got 2"
    );
    v["agents"]["arm"] = two;
    let e = error_of(v);
    assert!(e.to_string().contains("not both"), "{e}");
}

#[test]
fn everything_in_joint_space_has_m_coordinates() {
    let sc = load("planar3");
    let text = sc.to_value().to_string();
    let set = |o: &str| Scenario::from_json_with_overrides(&text, &[o.to_owned()]).expect_err(o);
    let e = set("formations.0.offsets.2=[1, 2]");
    assert_eq!(
        e.to_string(),
        "formations[0].offsets[2]: expected 3 coordinates, got 2"
    );
    let e = set("leader.center=[0, 0]");
    assert_eq!(
        e.to_string(),
        "leader.center: expected 3 coordinates, got 2"
    );
    let e = set("leader.joints=[0, 3]");
    assert_eq!(e.path(), Some("leader.joints"));
    let e = set("initial.q=[[0, 0, 0]]");
    assert_eq!(e.path(), Some("initial.q"));
    let e = set(
        r#"agents.arm={"type": "planar2", "m1": 1, "m2": 1, "l1": 1, "l2": 1, "lc1": 0.5, "lc2": 0.5, "i1": 0.1, "i2": 0.1, "g": 9.81}"#,
    );
    assert!(
        e.to_string().contains("expected 2 coordinates, got 3"),
        "{e}"
    );
}

/// A two-link URDF arm whose forearm has the principal moments `forearm`.
fn two_link_urdf(forearm: [f64; 3]) -> String {
    let link = |name: &str, i: [f64; 3]| {
        format!(
            r#"<link name="{name}"><inertial><origin xyz="0.5 0 0"/><mass value="1"/>
               <inertia ixx="{}" ixy="0" ixz="0" iyy="{}" iyz="0" izz="{}"/></inertial></link>"#,
            i[0], i[1], i[2]
        )
    };
    let joint = |name: &str, parent: &str, child: &str, x: f64| {
        format!(
            r#"<joint name="{name}" type="revolute"><origin xyz="{x} 0 0"/><parent link="{parent}"/>
               <child link="{child}"/><axis xyz="0 0 1"/></joint>"#
        )
    };
    format!(
        r#"<robot name="r"><link name="base"/>{}{}{}{}</robot>"#,
        link("upper", [0.01, 0.01, 0.01]),
        link("forearm", forearm),
        joint("shoulder", "base", "upper", 0.0),
        joint("elbow", "upper", "forearm", 1.0),
    )
}

#[test]
fn a_urdf_inertia_no_rigid_body_has_is_a_warning_naming_file_and_link() {
    let dir = tempfile::tempdir().unwrap();
    let bad = write(dir.path(), "bad.urdf", &two_link_urdf([0.01, 0.01, 0.03]));
    let good = write(dir.path(), "good.urdf", &two_link_urdf([0.01, 0.01, 0.02]));
    let s = Scenario::from_value(with_arm(json!({"type": "urdf", "path": bad}), 2)).unwrap();
    let w: Vec<String> = s.warnings().iter().map(ToString::to_string).collect();
    // One warning for the file, not one per agent.
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(w[0].starts_with("physical inertia: "), "{w:?}");
    assert!(w[0].contains("bad.urdf: link \"forearm\""), "{w:?}");
    let s = Scenario::from_value(with_arm(json!({"type": "urdf", "path": good}), 2)).unwrap();
    assert!(s.warnings().is_empty(), "{:?}", s.warnings());
}

/// Two scenarios naming one URDF path are equal only if the file read the same both times:
/// an arm is its chain, not its path.
#[test]
fn arms_read_from_an_edited_file_differ() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), "arm.urdf", &two_link_urdf([0.01, 0.01, 0.02]));
    let arm = || Scenario::from_value(with_arm(json!({"type": "urdf", "path": path}), 2)).unwrap();
    let first = arm();
    assert_eq!(first, arm());
    write(dir.path(), "arm.urdf", &two_link_urdf([0.01, 0.01, 0.015]));
    assert_ne!(first, arm());
}

/// Where the reference x0 + η leaves a URDF joint's position range, or the leader's speed a
/// joint's velocity limit, the scenario warns once per file, joint and kind, with the worst
/// agent, the instant and the amount; a continuous joint has no position range, and a file
/// without `<limit>` none at all.
#[test]
fn joint_limits_the_reference_passes_are_warnings_naming_file_joint_and_agent() {
    let dir = tempfile::tempdir().unwrap();
    let limit = r#"<limit lower="-1" upper="1" effort="10" velocity="0.5"/>"#;
    let warnings = |text: &str, radius: f64| -> Vec<String> {
        let path = write(dir.path(), "limited.urdf", text);
        let mut v = with_arm(json!({"type": "urdf", "path": path}), 2);
        // A circle of `radius` in (q1, q2) at 0.5 rad/s (speed 0.5·radius), offsets ±0.2 in q2.
        v["leader"] = json!({"type": "circle", "center": [0.0, 0.0], "radius": radius,
                             "omega": 0.5, "joints": [0, 1]});
        let offsets: Vec<Vec<f64>> = (0..6)
            .map(|i| vec![0.0, if i % 2 == 0 { 0.2 } else { -0.2 }])
            .collect();
        v["formations"] = json!([{"offsets": offsets}]);
        v["simulation"]["duration"] = json!(20.0);
        Scenario::from_value(v)
            .unwrap()
            .warnings()
            .iter()
            .map(ToString::to_string)
            .filter(|w| w.starts_with("joint limits: "))
            .collect()
    };
    // The elbow (q2) carries the limit; the shoulder (q1) is revolute without one.
    let plain = two_link_urdf([0.01, 0.01, 0.02]);
    let (shoulder, elbow) = plain.split_at(plain.rfind("</joint>").unwrap());
    let limited = format!("{shoulder}{limit}{elbow}");
    // Within: radius 0.5 + offset 0.2 < 1, speed 0.25 < 0.5.
    assert_eq!(warnings(&limited, 0.5), Vec::<String>::new());
    // Beyond: radius 1.2 + 0.2 = 1.4 > 1 in q2 (upper and lower), speed 0.6 > 0.5.
    let w = warnings(&limited, 1.2);
    assert_eq!(w.len(), 2, "{w:?}");
    assert!(
        w[0].contains("limited.urdf: joint \"elbow\" (q2) position: agent 0's reference x0 + η reaches 1.4 rad"),
        "{w:?}"
    );
    assert!(
        w[0].contains("beyond the joint's upper limit 1 rad by 0.4"),
        "{w:?}"
    );
    assert!(
        w[1].contains("joint \"elbow\" (q2) velocity: the leader's |v0| reaches 0.6 rad/s"),
        "{w:?}"
    );
    assert!(w[1].contains("above the joint's limit 0.5 rad/s"), "{w:?}");
    // No <limit> at all: nothing to pass.
    assert_eq!(
        warnings(&two_link_urdf([0.01, 0.01, 0.02]), 1.2),
        Vec::<String>::new()
    );
}

#[test]
fn a_urdf_tree_is_chosen_by_tip_root_and_lock_and_each_mistake_names_its_field() {
    let hand = scenarios()
        .join("robots/panda-hand.urdf")
        .display()
        .to_string();
    let arm = |extra: Value| {
        let mut a = json!({"type": "urdf", "path": hand});
        a.as_object_mut()
            .unwrap()
            .extend(extra.as_object().unwrap().clone());
        with_arm(a, 7)
    };
    // Without a tip the tree is one error at `path` that lists the leaves.
    let said = error_of(arm(json!({}))).to_string();
    assert!(
        said.starts_with("agents.arm.path: ")
            && said.contains(r#"branching tree at link "panda_hand""#)
            && said.contains(r#""panda_leftfinger", "panda_rightfinger""#),
        "{said}"
    );
    // With it the fingers are locked, and the canonical form keeps the choice.
    let sc = Scenario::from_value(arm(json!({"tip": "panda_hand"}))).unwrap();
    assert_eq!(sc.joints(), 7);
    let back = sc.to_value();
    assert_eq!(back["agents"]["arm"]["tip"], "panda_hand");
    assert!(back["agents"]["arm"].get("lock").is_none());
    assert_eq!(Scenario::from_value(back).unwrap(), sc);
    assert_eq!(load("panda-team").agents.arm(0), sc.agents.arm(0));
    // A lock on the chain makes a 6-joint arm; the wrong joint count is the usual error.
    let locked = Scenario::from_value(with_arm(
        json!({"type": "urdf", "path": hand, "tip": "panda_hand", "lock": {"panda_joint7": 0.5}}),
        6,
    ))
    .unwrap();
    assert_eq!(locked.joints(), 6);
    assert_eq!(
        locked.to_value()["agents"]["arm"]["lock"],
        json!({"panda_joint7": 0.5})
    );
    for (extra, field, message) in [
        (
            json!({"tip": "gripper"}),
            "tip",
            r#"tip: link "gripper" does not exist"#,
        ),
        (
            json!({"tip": "panda_hand", "root": "panda_link9"}),
            "root",
            r#"root: link "panda_link9" does not exist"#,
        ),
        (
            json!({"tip": "panda_hand", "lock": {"knee": 0.0}}),
            "lock",
            r#"lock: joint "knee" does not exist"#,
        ),
        (
            json!({"tip": "panda_hand", "lock": {"panda_finger_joint1": 0.1}}),
            "lock",
            r#"lock: joint "panda_finger_joint1": 0.1 is outside its limits [0, 0.04]"#,
        ),
        (
            // The finger slides, but Franka publishes no finger mass: nothing to move.
            json!({"tip": "panda_leftfinger"}),
            "path",
            r#"link "panda_leftfinger": mass must be > 0, got 0"#,
        ),
    ] {
        let said = error_of(arm(extra.clone())).to_string();
        assert!(
            said.starts_with(&format!("agents.arm.{field}: ")) && said.contains(message),
            "{extra}: {said}"
        );
    }
    // The types are checked as usual.
    assert!(
        error_of(arm(json!({"tip": 3})))
            .to_string()
            .starts_with("agents.arm.tip: expected a string")
    );
    assert!(
        error_of(arm(
            json!({"tip": "panda_hand", "lock": {"panda_joint7": "up"}})
        ))
        .to_string()
        .starts_with("agents.arm.lock.panda_joint7: expected a number")
    );
}

#[test]
fn each_arm_of_a_two_arm_file_warns_for_its_own_links() {
    // A torso with two 1-joint arms, each link's moments breaking the triangle inequality.
    let arm = |side: &str, y: f64| {
        format!(
            r#"<link name="{side}"><inertial><origin xyz="0.2 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.03"/></inertial></link>
               <joint name="{side}_j" type="revolute"><origin xyz="0 {y} 0"/><parent link="torso"/><child link="{side}"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="5"/></joint>"#
        )
    };
    let text = format!(
        r#"<?xml version="1.0"?><robot name="two"><link name="torso"/>{}{}</robot>"#,
        arm("left", 0.3),
        arm("right", -0.3)
    );
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), "two.urdf", &text);
    let mut v = with_arm(json!({"type": "urdf", "path": path, "tip": "left"}), 1);
    let agents = v["agents"].as_object_mut().unwrap();
    agents.remove("arm");
    let arms: Vec<Value> = (0..6)
        .map(|i| json!({"type": "urdf", "path": path, "tip": if i < 3 { "left" } else { "right" }}))
        .collect();
    agents.insert("arms".into(), json!(arms));
    let s = Scenario::from_value(v).unwrap();
    let w: Vec<String> = s.warnings().iter().map(ToString::to_string).collect();
    assert_eq!(w.len(), 2, "{w:?}");
    assert!(
        w[0].contains(r#"two.urdf: link "left""#) && w[1].contains(r#"two.urdf: link "right""#),
        "{w:?}"
    );
    // And validate's facts list the two arms apart, each with the other's joint locked.
    let facts = s.facts();
    assert_eq!(facts.urdf_arms.len(), 2);
    assert_eq!(facts.urdf_arms[0].agents, [0, 1, 2]);
    assert_eq!(facts.urdf_arms[1].locked[0].name, "left_j");
}
