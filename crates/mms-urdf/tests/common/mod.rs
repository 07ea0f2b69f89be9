//! What the URDF tests share.

/// A joint element, with limits ±3 (rad or m), effort 10 and velocity 5.
pub fn joint(
    name: &str,
    kind: &str,
    parent: &str,
    child: &str,
    xyz: &str,
    rpy: &str,
    axis: &str,
) -> String {
    format!(
        r#"<joint name="{name}" type="{kind}"><origin xyz="{xyz}" rpy="{rpy}"/>
           <parent link="{parent}"/><child link="{child}"/><axis xyz="{axis}"/>
           <limit lower="-3" upper="3" effort="10" velocity="5"/></joint>"#
    )
}
