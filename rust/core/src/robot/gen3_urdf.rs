//! The Kinova Gen3 7-DOF chain of docs/design.md §5, read from the shipped URDF
//! (`python/opah/data/gen3.urdf`, the one copy of its joint table; Python reads the same file).
//!
//! For the core's tests and the kinematics bench (which includes this file by path), not for
//! the library: a minimal reader of that one file's joints, not a URDF parser. The parent
//! module must have `Chain`, `JointKind` and `JointSpec` in scope.

use super::{Chain, JointKind, JointSpec};

/// The shipped Kinova Gen3 URDF (`python/opah/data/gen3.urdf`), the one copy of its joint table.
const GEN3_URDF: &str = include_str!("../../../../python/opah/data/gen3.urdf");

/// The value of attribute `name` in one XML tag's text (`xyz="0 0 1"` → "0 0 1").
fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let at = tag.find(&format!(" {name}=\""))? + name.len() + 3;
    tag[at..].split('"').next()
}

/// Three numbers of attribute `name` of the first `<element .../>` in `joint` (or `default`).
fn triple(joint: &str, element: &str, name: &str, default: [f64; 3]) -> [f64; 3] {
    let Some(start) = joint.find(&format!("<{element} ")) else { return default };
    let tag = &joint[start..start + joint[start..].find('>').expect("a closed tag")];
    let Some(v) = attr(tag, name) else { return default };
    let n: Vec<f64> = v.split_whitespace().map(|x| x.parse().expect("a number")).collect();
    [n[0], n[1], n[2]]
}

/// The Gen3 chain: joint origins in m, all axes z, continuous joints 1, 3, 5, 7.
pub fn gen3() -> Chain {
    let specs: Vec<JointSpec> = GEN3_URDF
        .split("<joint ")
        .skip(1)
        .map(|joint| {
            let joint = &joint[..joint.find("</joint>").expect("a closed joint")];
            let kind = JointKind::parse(attr(joint, "type").expect("a joint type")).expect("a known type");
            let limit = |name| {
                let start = joint.find("<limit ")?;
                attr(&joint[start..], name)?.parse::<f64>().ok()
            };
            JointSpec {
                kind,
                xyz: triple(joint, "origin", "xyz", [0.0; 3]),
                rpy: triple(joint, "origin", "rpy", [0.0; 3]),
                axis: triple(joint, "axis", "xyz", [1.0, 0.0, 0.0]),
                lower: limit("lower").unwrap_or(0.0),
                upper: limit("upper").unwrap_or(0.0),
            }
        })
        .collect();
    Chain::new(&specs).expect("the shipped Gen3 URDF is a valid chain")
}
