//! The structural checks every URDF passes before a chain is built from it: unique link and
//! joint names, joints between links that exist, and a tree (every link the child of at most
//! one joint, no cycle), whether or not the chain's ends are given.

use std::collections::{HashMap, HashSet};

use urdf_rs::Robot;

use crate::error::KinematicsError;

/// Checks that `robot` is a tree of uniquely named links and joints.
///
/// # Errors
/// [`KinematicsError::DuplicateName`] for a link or joint name used twice;
/// [`KinematicsError::NotATree`] for a joint naming a link that does not exist, a link that is
/// the child of several joints, or joints that form a cycle.
pub(crate) fn check_tree(robot: &Robot) -> Result<(), KinematicsError> {
    let links = unique_names("link", robot.links.iter().map(|link| link.name.as_str()))?;
    unique_names(
        "joint",
        robot.joints.iter().map(|joint| joint.name.as_str()),
    )?;
    let mut parent_of = HashMap::new();
    for joint in &robot.joints {
        for link in [&joint.parent.link, &joint.child.link] {
            if !links.contains(link.as_str()) {
                return Err(KinematicsError::NotATree {
                    link: link.clone(),
                    detail: "a joint names it, but no <link> has that name",
                });
            }
        }
        if parent_of
            .insert(joint.child.link.as_str(), joint.parent.link.as_str())
            .is_some()
        {
            return Err(KinematicsError::NotATree {
                link: joint.child.link.clone(),
                detail: "it is the child of more than one joint",
            });
        }
    }
    // With one parent per link, a walk up from any link either reaches a root or cycles.
    for start in &robot.links {
        let mut link = start.name.as_str();
        for _ in 0..=robot.links.len() {
            match parent_of.get(link) {
                Some(parent) => link = parent,
                None => break,
            }
        }
        if parent_of.contains_key(link) {
            return Err(KinematicsError::NotATree {
                link: start.name.clone(),
                detail: "the joints above it form a cycle",
            });
        }
    }
    Ok(())
}

/// The set of `names` of the URDF's `element`s (`link` or `joint`).
///
/// # Errors
/// [`KinematicsError::DuplicateName`] for the first name given twice.
fn unique_names<'a>(
    element: &'static str,
    names: impl Iterator<Item = &'a str>,
) -> Result<HashSet<&'a str>, KinematicsError> {
    let mut seen = HashSet::new();
    for name in names {
        if !seen.insert(name) {
            return Err(KinematicsError::DuplicateName {
                element,
                name: name.to_owned(),
            });
        }
    }
    Ok(seen)
}
