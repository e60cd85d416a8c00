//! The skeleton type shared by the embedding, morphology, skinning and
//! export stages: joints with positions and parents, a tree.
//!
//! Conventions: joints are stored in a stable order with every parent
//! before its children (the root is joint 0), so a single forward pass
//! visits the tree top-down. Positions are in the mesh's own coordinates.
//! A bone is the segment from a joint's parent to the joint.

use serde::Serialize;

/// Index of a joint in [`Skeleton::joints`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
pub struct JointId(pub u32);

impl JointId {
    /// The index as a `usize`.
    #[inline]
    pub fn idx(self) -> usize {
        self.0 as usize
    }
}

/// Where a joint came from in the pipeline.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
#[non_exhaustive]
pub enum JointOrigin {
    /// A node of the simplified contour graph (an extremum or a saddle).
    Node {
        /// Index of the node in the simplified graph.
        node: usize,
    },
    /// A contour of an arc at a level (subdivision, saddle neighbours N_i).
    ArcLevel {
        /// Index of the arc in the simplified graph.
        arc: usize,
        /// The field value of the contour.
        level: f64,
    },
    /// Inserted by a template (morphology) or by the user.
    Template,
}

/// Which side of the symmetry plane a joint is on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
#[non_exhaustive]
pub enum Side {
    /// On the symmetry axis.
    Center,
    /// Left (the character's own left).
    Left,
    /// Right.
    Right,
}

/// One joint.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Joint {
    /// A name unique in the skeleton (semantic when a template named it,
    /// else generic: "joint_7").
    pub name: String,
    /// Position, in the mesh's coordinates.
    pub position: [f64; 3],
    /// The parent joint; `None` only for the root (joint 0).
    pub parent: Option<JointId>,
    /// Where the joint came from.
    pub origin: JointOrigin,
    /// The mirror twin of the joint, if the symmetry found one.
    pub twin: Option<JointId>,
    /// Side of the symmetry plane.
    pub side: Side,
}

impl Joint {
    /// A joint placed by hand or by a template: no twin, on the axis.
    ///
    /// ```
    /// use reebrig::skeleton::{Joint, JointId};
    /// let j = Joint::new("elbow", [0.0, 1.0, 0.0], Some(JointId(0)));
    /// assert_eq!(j.name, "elbow");
    /// ```
    pub fn new(name: impl Into<String>, position: [f64; 3], parent: Option<JointId>) -> Joint {
        Joint {
            name: name.into(),
            position,
            parent,
            origin: JointOrigin::Template,
            twin: None,
            side: Side::Center,
        }
    }
}

/// Why a list of joints is not a skeleton.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SkeletonError {
    /// No joint at all.
    #[error("a skeleton needs at least one joint")]
    Empty,
    /// Joint 0 has a parent, or another joint has none.
    #[error("joint {joint} must have a parent that comes before it (joint 0 alone is the root)")]
    BadParent {
        /// The joint at fault.
        joint: usize,
    },
    /// Two joints share a name.
    #[error("joints {first} and {second} are both named {name:?}")]
    DuplicateName {
        /// The name.
        name: String,
        /// The first joint with it.
        first: usize,
        /// The second.
        second: usize,
    },
    /// A position is NaN or infinite.
    #[error("joint {joint} has a non-finite position")]
    NonFinite {
        /// The joint at fault.
        joint: usize,
    },
}

/// A tree of joints, root first, every parent before its children.
///
/// ```
/// use reebrig::skeleton::{Joint, JointId, JointOrigin, Side, Skeleton};
/// let j = |name: &str, p: [f64; 3], parent: Option<u32>| Joint {
///     name: name.into(),
///     position: p,
///     parent: parent.map(JointId),
///     origin: JointOrigin::Template,
///     twin: None,
///     side: Side::Center,
/// };
/// let s = Skeleton::new(vec![j("root", [0.0; 3], None), j("tip", [0.0, 1.0, 0.0], Some(0))]).unwrap();
/// assert_eq!(s.children(JointId(0)), vec![JointId(1)]);
/// assert_eq!(s.leaves(), vec![JointId(1)]);
/// ```
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Skeleton {
    joints: Vec<Joint>,
}

impl Skeleton {
    /// Checks the order and names and builds the skeleton.
    ///
    /// # Errors
    /// [`SkeletonError`] naming the joint at fault.
    pub fn new(joints: Vec<Joint>) -> Result<Self, SkeletonError> {
        if joints.is_empty() {
            return Err(SkeletonError::Empty);
        }
        let mut names = std::collections::HashMap::new();
        for (i, j) in joints.iter().enumerate() {
            let ok = match j.parent {
                None => i == 0,
                Some(p) => p.idx() < i,
            };
            if !ok {
                return Err(SkeletonError::BadParent { joint: i });
            }
            if !j.position.iter().all(|c| c.is_finite()) {
                return Err(SkeletonError::NonFinite { joint: i });
            }
            if let Some(&first) = names.get(j.name.as_str()) {
                return Err(SkeletonError::DuplicateName {
                    name: j.name.clone(),
                    first,
                    second: i,
                });
            }
            names.insert(j.name.as_str(), i);
        }
        Ok(Skeleton { joints })
    }

    /// The joints, root first.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }
    /// Number of joints.
    pub fn len(&self) -> usize {
        self.joints.len()
    }
    /// Always false: a skeleton has a root.
    pub fn is_empty(&self) -> bool {
        self.joints.is_empty()
    }
    /// One joint.
    pub fn joint(&self, j: JointId) -> &Joint {
        &self.joints[j.idx()]
    }
    /// Children of a joint, in order.
    pub fn children(&self, j: JointId) -> Vec<JointId> {
        (0..self.joints.len() as u32)
            .map(JointId)
            .filter(|&c| self.joints[c.idx()].parent == Some(j))
            .collect()
    }
    /// The branching joints: the root, the forks and the tips (joints with
    /// other than one child), as (position, child count), in joint order.
    /// Joints with one child only subdivide a bone: they are not topology.
    pub fn branching(&self) -> Vec<([f64; 3], usize)> {
        let mut children = vec![0usize; self.joints.len()];
        for j in &self.joints {
            if let Some(p) = j.parent {
                children[p.idx()] += 1;
            }
        }
        self.joints
            .iter()
            .zip(children)
            .filter(|(j, c)| *c != 1 || j.parent.is_none())
            .map(|(j, c)| (j.position, c))
            .collect()
    }
    /// Compares the branching structure of two skeletons (the same to
    /// metamorphic tests, to the proxy path against the direct one): an
    /// error saying how when their sorted child counts differ, else the
    /// largest distance from a branching joint of either to the nearest
    /// one of the other with the same child count.
    ///
    /// ```
    /// use reebrig::skeleton::{Joint, JointId, Skeleton};
    /// let s = |x: f64| Skeleton::new(vec![
    ///     Joint::new("a", [0.0; 3], None),
    ///     Joint::new("b", [x, 1.0, 0.0], Some(JointId(0))),
    ///     Joint::new("c", [x, 2.0, 0.0], Some(JointId(1))),
    /// ]).unwrap();
    /// assert_eq!(s(0.0).branching_distance(&s(0.5)), Ok(0.5));
    /// ```
    pub fn branching_distance(&self, other: &Skeleton) -> Result<f64, String> {
        let (a, b) = (self.branching(), other.branching());
        let degrees = |v: &[([f64; 3], usize)]| {
            let mut d: Vec<usize> = v.iter().map(|x| x.1).collect();
            d.sort_unstable();
            d
        };
        if degrees(&a) != degrees(&b) {
            return Err(format!(
                "branching differs: child counts {:?} vs {:?}",
                degrees(&a),
                degrees(&b)
            ));
        }
        let mut worst: f64 = 0.0;
        for (x, y) in [(&a, &b), (&b, &a)] {
            for (p, c) in x.iter() {
                let d = y
                    .iter()
                    .filter(|q| q.1 == *c)
                    .map(|q| crate::mesh::vec3::dist(q.0, *p))
                    .fold(f64::INFINITY, f64::min);
                worst = worst.max(d);
            }
        }
        Ok(worst)
    }
    /// Joints with no child.
    pub fn leaves(&self) -> Vec<JointId> {
        let mut has_child = vec![false; self.joints.len()];
        for j in &self.joints {
            if let Some(p) = j.parent {
                has_child[p.idx()] = true;
            }
        }
        (0..self.joints.len() as u32)
            .map(JointId)
            .filter(|c| !has_child[c.idx()])
            .collect()
    }
    /// Bones as (parent, child) joint pairs, one per non-root joint.
    pub fn bones(&self) -> Vec<(JointId, JointId)> {
        self.joints
            .iter()
            .enumerate()
            .filter_map(|(i, j)| j.parent.map(|p| (p, JointId(i as u32))))
            .collect()
    }
    /// The joint nearest a point (ties: the smaller id).
    pub fn nearest_joint(&self, p: [f64; 3]) -> JointId {
        let d = |j: &Joint| crate::mesh::vec3::dist(j.position, p);
        let i = (0..self.joints.len())
            .min_by(|&x, &y| {
                d(&self.joints[x])
                    .total_cmp(&d(&self.joints[y]))
                    .then(x.cmp(&y))
            })
            .unwrap_or(0);
        JointId(i as u32)
    }
    /// Finds a joint by name.
    pub fn find(&self, name: &str) -> Option<JointId> {
        self.joints
            .iter()
            .position(|j| j.name == name)
            .map(|i| JointId(i as u32))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn joint(name: &str, parent: Option<u32>) -> Joint {
        Joint {
            name: name.into(),
            position: [0.0; 3],
            parent: parent.map(JointId),
            origin: JointOrigin::Template,
            twin: None,
            side: Side::Center,
        }
    }

    #[test]
    fn order_and_names_are_checked() {
        assert_eq!(Skeleton::new(vec![]), Err(SkeletonError::Empty));
        assert_eq!(
            Skeleton::new(vec![
                joint("a", None),
                joint("b", Some(2)),
                joint("c", Some(0))
            ]),
            Err(SkeletonError::BadParent { joint: 1 })
        );
        assert_eq!(
            Skeleton::new(vec![joint("a", None), joint("b", None)]),
            Err(SkeletonError::BadParent { joint: 1 })
        );
        assert!(matches!(
            Skeleton::new(vec![joint("a", None), joint("a", Some(0))]),
            Err(SkeletonError::DuplicateName {
                first: 0,
                second: 1,
                ..
            })
        ));
        let s = Skeleton::new(vec![
            joint("a", None),
            joint("b", Some(0)),
            joint("c", Some(0)),
        ])
        .unwrap();
        assert_eq!(s.bones().len(), 2);
        assert_eq!(s.leaves(), vec![JointId(1), JointId(2)]);
        assert_eq!(s.find("c"), Some(JointId(2)));
    }
}
