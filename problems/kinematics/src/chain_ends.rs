//! Finding the serial chain of a URDF tree when its base or tip link is not given: the root, and
//! the one leaf that ends a chain of movable joints.

use std::collections::{HashMap, HashSet};

use urdf_rs::{JointType, Robot};

use crate::error::{ChainCandidate, KinematicsError, LinkRole};

/// How one end of a chain was chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EndChoice {
    /// The caller named the link.
    Given,
    /// The base: the root of the URDF tree (above the tip, when the tip was given).
    Root,
    /// The tip: the only leaf below the base that ends a chain of movable joints.
    UniqueLeaf,
}

/// The base and tip link of a chain, and how each was chosen.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ChainEnds {
    /// The base link, whose frame the chain's results are expressed in.
    pub base: String,
    /// How the base was chosen.
    pub base_choice: EndChoice,
    /// The tip link, the one the tool is attached to.
    pub tip: String,
    /// How the tip was chosen.
    pub tip_choice: EndChoice,
}

/// The ends of the chain of `robot` from `base` to `tip`, finding those not given (`None`):
///
/// - the base is the root of the URDF tree: the link no joint has as its child (with a tip
///   given, the root above the tip);
/// - the tip is the leaf below the base that ends a chain of movable (revolute, continuous or
///   prismatic) joints: leaves reached from the chain through fixed joints only, before its
///   last movable joint (a sensor frame on the upper arm, a base marker), are ignored, and so
///   the tip may lie below the last movable joint through fixed joints (a flange, `tool0`).
///   Leaves that end different chains, or several leaves after the same last movable joint,
///   make the choice ambiguous.
///
/// # Errors
/// - [`KinematicsError::LinkNotFound`]: a given link is not in the URDF.
/// - [`KinematicsError::NotATree`]: a link has two parent joints, or the joints form a cycle.
/// - [`KinematicsError::SeveralRoots`]: no base given and several links have no parent.
/// - [`KinematicsError::NoChainBelow`]: no tip given and no movable joint below the base.
/// - [`KinematicsError::AmbiguousChain`]: no tip given and several leaves qualify; the error
///   lists them with their numbers of movable joints.
pub fn find_chain_ends(
    robot: &Robot,
    base: Option<&str>,
    tip: Option<&str>,
) -> Result<ChainEnds, KinematicsError> {
    for (link, role) in [(base, LinkRole::Base), (tip, LinkRole::Tip)] {
        if let Some(link) = link {
            if !robot.links.iter().any(|candidate| candidate.name == link) {
                return Err(KinematicsError::LinkNotFound {
                    link: link.to_owned(),
                    role,
                });
            }
        }
    }
    let mut parent_joint: HashMap<&str, usize> = HashMap::with_capacity(robot.joints.len());
    let mut child_joints: HashMap<&str, Vec<usize>> = HashMap::new();
    for (index, joint) in robot.joints.iter().enumerate() {
        if parent_joint.insert(&joint.child.link, index).is_some() {
            return Err(KinematicsError::NotATree {
                link: joint.child.link.clone(),
                detail: "it is the child of more than one joint",
            });
        }
        child_joints
            .entry(&joint.parent.link)
            .or_default()
            .push(index);
    }
    let (base, base_choice) = match (base, tip) {
        (Some(base), _) => (base.to_owned(), EndChoice::Given),
        (None, Some(tip)) => (root_above(robot, &parent_joint, tip)?, EndChoice::Root),
        (None, None) => (root(robot, &parent_joint)?, EndChoice::Root),
    };
    let (tip, tip_choice) = match tip {
        Some(tip) => (tip.to_owned(), EndChoice::Given),
        None => (
            unique_leaf(robot, &child_joints, &base)?,
            EndChoice::UniqueLeaf,
        ),
    };
    Ok(ChainEnds {
        base,
        base_choice,
        tip,
        tip_choice,
    })
}

/// The only link without a parent joint.
fn root(robot: &Robot, parent_joint: &HashMap<&str, usize>) -> Result<String, KinematicsError> {
    let roots: Vec<String> = robot
        .links
        .iter()
        .filter(|link| !parent_joint.contains_key(link.name.as_str()))
        .map(|link| link.name.clone())
        .collect();
    match roots.len() {
        1 => Ok(roots[0].clone()),
        0 => Err(KinematicsError::NotATree {
            link: robot
                .links
                .first()
                .map_or_else(String::new, |link| link.name.clone()),
            detail: "every link is the child of a joint, so the joints form a cycle",
        }),
        _ => Err(KinematicsError::SeveralRoots { roots }),
    }
}

/// The root of the tree `tip` is in: up its parent joints until a link has none.
fn root_above(
    robot: &Robot,
    parent_joint: &HashMap<&str, usize>,
    tip: &str,
) -> Result<String, KinematicsError> {
    let mut link = tip;
    for _ in 0..=robot.joints.len() {
        match parent_joint.get(link) {
            Some(&index) => link = &robot.joints[index].parent.link,
            None => return Ok(link.to_owned()),
        }
    }
    Err(KinematicsError::NotATree {
        link: tip.to_owned(),
        detail: "the joints above it form a cycle",
    })
}

/// A link on the walk down from the base: its name, the movable joints above it (counted from
/// the base) and the link just below the last of them (the base if none).
struct Visit<'a> {
    link: &'a str,
    movable: usize,
    after_last_movable: &'a str,
}

/// The leaf below `base` that ends the chain of movable joints (see [`find_chain_ends`]).
fn unique_leaf(
    robot: &Robot,
    child_joints: &HashMap<&str, Vec<usize>>,
    base: &str,
) -> Result<String, KinematicsError> {
    // Depth first with an explicit stack; every link is visited once in a tree, so more visits
    // than links mean a cycle.
    let mut stack = vec![Visit {
        link: base,
        movable: 0,
        after_last_movable: base,
    }];
    let mut leaves: Vec<Visit> = Vec::new();
    // The links that a chain's last movable joint leads to (or the base) with a movable joint
    // somewhere below them.
    let mut movable_below: HashSet<&str> = HashSet::new();
    let mut visits = 0;
    while let Some(visit) = stack.pop() {
        visits += 1;
        if visits > robot.links.len() {
            return Err(KinematicsError::NotATree {
                link: visit.link.to_owned(),
                detail: "the joints below it form a cycle",
            });
        }
        let children = child_joints.get(visit.link).map_or(&[][..], Vec::as_slice);
        if children.is_empty() {
            leaves.push(visit);
            continue;
        }
        for &index in children {
            let joint = &robot.joints[index];
            let child = joint.child.link.as_str();
            let movable = joint.joint_type != JointType::Fixed;
            if movable {
                movable_below.insert(visit.after_last_movable);
            }
            stack.push(Visit {
                link: child,
                movable: visit.movable + usize::from(movable),
                after_last_movable: if movable {
                    child
                } else {
                    visit.after_last_movable
                },
            });
        }
    }
    // The topmost movable joint below a chain's last movable joint hangs from a link whose
    // `after_last_movable` is that joint's child, so the mark on it alone tells.
    let ends_a_chain =
        |leaf: &Visit| leaf.movable > 0 && !movable_below.contains(leaf.after_last_movable);
    let candidates: Vec<&Visit> = leaves.iter().filter(|leaf| ends_a_chain(leaf)).collect();
    match candidates.as_slice() {
        [only] => Ok(only.link.to_owned()),
        [] => Err(KinematicsError::NoChainBelow {
            base: base.to_owned(),
        }),
        several => {
            let mut candidates: Vec<ChainCandidate> = several
                .iter()
                .map(|leaf| ChainCandidate {
                    leaf: leaf.link.to_owned(),
                    movable_joints: leaf.movable,
                })
                .collect();
            candidates.sort_by(|a, b| a.leaf.cmp(&b.leaf));
            Err(KinematicsError::AmbiguousChain {
                base: base.to_owned(),
                candidates,
            })
        }
    }
}
