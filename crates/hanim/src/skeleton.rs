//! A skeleton as flat arrays in parent-before-child order, and forward kinematics.

use crate::tables::{JOINTS, JOINT_COUNT};
use crate::{JointId, Pose};
use glam::{Affine3A, Vec3};
use std::fmt;

/// Parent index of a root joint.
pub const NO_PARENT: u16 = u16::MAX;

/// A humanoid skeleton: joints stored parent before child, so one forward pass computes
/// every world transform.
#[derive(Clone, Debug, PartialEq)]
pub struct Skeleton {
    names: Vec<String>,
    ids: Vec<Option<JointId>>,
    parents: Vec<u16>,
    /// Neutral-pose joint centres in humanoid (world) coordinates.
    centres: Vec<Vec3>,
    /// `centre - parent centre` (the centre itself for roots).
    offsets: Vec<Vec3>,
    /// Skeleton index of every H-Anim joint, or `NO_PARENT` when absent.
    by_id: Vec<u16>,
}

/// Why a skeleton could not be built.
#[derive(Clone, Debug, PartialEq)]
pub enum SkeletonError {
    ParentAfterChild { joint: String, parent: usize },
    DuplicateJoint(String),
    TooManyJoints,
    NonFiniteCentre(String),
}

impl fmt::Display for SkeletonError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SkeletonError::ParentAfterChild { joint, parent } => {
                write!(
                    f,
                    "joint {joint} names parent #{parent}, which does not come before it"
                )
            }
            SkeletonError::DuplicateJoint(n) => write!(f, "joint {n} appears twice"),
            SkeletonError::TooManyJoints => write!(f, "more than 65534 joints"),
            SkeletonError::NonFiniteCentre(n) => write!(f, "joint {n} has a non-finite centre"),
        }
    }
}

impl std::error::Error for SkeletonError {}

/// Builds a [`Skeleton`] joint by joint (parents first).
#[derive(Default, Debug)]
pub struct SkeletonBuilder {
    names: Vec<String>,
    parents: Vec<u16>,
    centres: Vec<Vec3>,
}

impl SkeletonBuilder {
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a joint and returns its index.  `parent` must be an index returned earlier.
    /// Names that are H-Anim names or aliases are stored in canonical H-Anim 2.0 form.
    pub fn add(
        &mut self,
        name: &str,
        parent: Option<usize>,
        centre: Vec3,
    ) -> Result<usize, SkeletonError> {
        let canonical: &str = match JointId::from_name(name) {
            Some(id) => id.name(),
            None => name,
        };
        if self.names.iter().any(|n| n == canonical) {
            return Err(SkeletonError::DuplicateJoint(canonical.to_string()));
        }
        if !centre.is_finite() {
            return Err(SkeletonError::NonFiniteCentre(canonical.to_string()));
        }
        let index = self.names.len();
        if index >= NO_PARENT as usize {
            return Err(SkeletonError::TooManyJoints);
        }
        let parent = match parent {
            Some(p) if p >= index => {
                return Err(SkeletonError::ParentAfterChild {
                    joint: canonical.to_string(),
                    parent: p,
                })
            }
            Some(p) => p as u16,
            None => NO_PARENT,
        };
        self.names.push(canonical.to_string());
        self.parents.push(parent);
        self.centres.push(centre);
        Ok(index)
    }

    /// Whether a joint of this (canonical) name was added.
    pub fn contains(&self, name: &str) -> bool {
        let canonical: &str = match JointId::from_name(name) {
            Some(id) => id.name(),
            None => name,
        };
        self.names.iter().any(|n| n == canonical)
    }

    pub fn build(self) -> Skeleton {
        let offsets = self
            .parents
            .iter()
            .zip(&self.centres)
            .map(|(&p, &c)| {
                if p == NO_PARENT {
                    c
                } else {
                    c - self.centres[p as usize]
                }
            })
            .collect();
        let ids: Vec<Option<JointId>> = self.names.iter().map(|n| JointId::from_name(n)).collect();
        let mut by_id = vec![NO_PARENT; JOINT_COUNT];
        for (i, id) in ids.iter().enumerate() {
            if let Some(id) = id {
                by_id[id.index()] = i as u16;
            }
        }
        Skeleton {
            names: self.names,
            ids,
            parents: self.parents,
            centres: self.centres,
            offsets,
            by_id,
        }
    }
}

impl Skeleton {
    /// The canonical H-Anim 2.0 skeleton at level of articulation `loa` (0–4; larger values
    /// mean 4) with the default joint centres: every joint whose LOA is at most `loa`, each
    /// parented to its nearest ancestor in that set.  Needs no file.
    pub fn canonical(loa: u8) -> Skeleton {
        let mut b = SkeletonBuilder::new();
        let mut map = [usize::MAX; JOINT_COUNT];
        for (i, j) in JOINTS.iter().enumerate() {
            if j.loa > loa {
                continue;
            }
            let mut p = j.parent;
            while p != NO_PARENT && map[p as usize] == usize::MAX {
                p = JOINTS[p as usize].parent;
            }
            let parent = (p != NO_PARENT).then(|| map[p as usize]);
            map[i] = b
                .add(j.name, parent, Vec3::from(j.centre))
                .expect("the H-Anim table is parent-first and unique");
        }
        b.build()
    }

    /// The full LOA-4 skeleton (all 146 H-Anim 2.0 joints).
    pub fn loa4() -> Skeleton {
        Skeleton::canonical(4)
    }

    pub fn len(&self) -> usize {
        self.names.len()
    }

    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    pub fn names(&self) -> &[String] {
        &self.names
    }

    pub fn name(&self, index: usize) -> &str {
        &self.names[index]
    }

    /// Parent indices, `NO_PARENT` for roots; always smaller than the child's index.
    pub fn parents(&self) -> &[u16] {
        &self.parents
    }

    pub fn parent(&self, index: usize) -> Option<usize> {
        let p = self.parents[index];
        (p != NO_PARENT).then_some(p as usize)
    }

    pub fn centres(&self) -> &[Vec3] {
        &self.centres
    }

    pub fn offsets(&self) -> &[Vec3] {
        &self.offsets
    }

    /// The H-Anim identity of each joint (None for joints outside the H-Anim vocabulary).
    pub fn joint_ids(&self) -> &[Option<JointId>] {
        &self.ids
    }

    /// Index of an H-Anim joint in this skeleton.
    pub fn index_of(&self, id: JointId) -> Option<usize> {
        let i = self.by_id[id.index()];
        (i != NO_PARENT).then_some(i as usize)
    }

    /// Index of a joint by any H-Anim name or alias, or by its exact name.
    pub fn find(&self, name: &str) -> Option<usize> {
        match JointId::from_name(name) {
            Some(id) => self.index_of(id),
            None => self.names.iter().position(|n| n == name),
        }
    }

    /// The highest H-Anim level of articulation whose every joint this skeleton has.
    pub fn loa(&self) -> u8 {
        (0..=4u8)
            .rev()
            .find(|&l| {
                JointId::all()
                    .filter(|j| j.loa() <= l)
                    .all(|j| self.index_of(j).is_some())
            })
            .unwrap_or(0)
    }

    /// A neutral pose sized for this skeleton.
    pub fn neutral_pose(&self) -> Pose {
        Pose::neutral(self.len())
    }

    /// Forward kinematics: the world transform of every joint frame (origin at the posed
    /// joint centre) into `out`, which must hold `self.len()` entries.  A point `p` given in
    /// neutral-pose world coordinates and rigidly attached to joint `i` is at
    /// `out[i].transform_point3(p - centres[i])` in the pose.  Allocates nothing.
    pub fn world_transforms(&self, pose: &Pose, out: &mut [Affine3A]) {
        assert_eq!(pose.len(), self.len(), "pose does not fit this skeleton");
        assert_eq!(out.len(), self.len(), "output does not fit this skeleton");
        for i in 0..self.len() {
            let local = Affine3A::from_rotation_translation(
                pose.rotations[i],
                self.offsets[i] + pose.translations[i],
            );
            let p = self.parents[i];
            out[i] = if p == NO_PARENT {
                local
            } else {
                out[p as usize] * local
            };
        }
    }

    /// Recomputes the world transforms of `joints` only (a parent-first list whose other
    /// parents' transforms in `out` are current), after their rotations changed.
    pub fn update_world_transforms(&self, pose: &Pose, out: &mut [Affine3A], joints: &[u16]) {
        for &j in joints {
            let i = j as usize;
            let local = Affine3A::from_rotation_translation(
                pose.rotations[i],
                self.offsets[i] + pose.translations[i],
            );
            let p = self.parents[i];
            out[i] = if p == NO_PARENT {
                local
            } else {
                out[p as usize] * local
            };
        }
    }

    /// The joint `root` and every joint below it, parent first.
    pub fn subtree(&self, root: usize) -> Vec<u16> {
        let mut inside = vec![false; self.len()];
        let mut out = Vec::new();
        for i in 0..self.len() {
            let p = self.parents[i];
            if i == root || (p != NO_PARENT && inside[p as usize]) {
                inside[i] = true;
                out.push(i as u16);
            }
        }
        out
    }

    /// World positions of every joint centre in `pose`.
    pub fn world_positions(&self, pose: &Pose) -> Vec<Vec3> {
        let mut m = vec![Affine3A::IDENTITY; self.len()];
        self.world_transforms(pose, &mut m);
        m.iter().map(|t| Vec3::from(t.translation)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Quat;
    use std::f32::consts::FRAC_PI_2;

    #[test]
    fn canonical_skeletons_have_the_h_anim_counts() {
        assert_eq!(Skeleton::loa4().len(), 146);
        assert_eq!(Skeleton::canonical(0).len(), 1);
        let loa1 = Skeleton::canonical(1);
        // LOA 1 (H-Anim 2.0 figure 4.4): 18 joints.
        assert_eq!(loa1.len(), 18, "{:?}", loa1.names());
        assert_eq!(loa1.loa(), 1);
        assert_eq!(Skeleton::loa4().loa(), 4);
        for s in [Skeleton::canonical(2), Skeleton::canonical(3)] {
            for (i, &p) in s.parents().iter().enumerate() {
                assert!(p == NO_PARENT || (p as usize) < i);
            }
        }
        // In LOA 1 the wrist hangs directly from the elbow, the skull from vl5 via skullbase.
        let w = loa1.find("l_wrist").unwrap();
        assert_eq!(loa1.name(loa1.parent(w).unwrap()), "l_elbow");
        let s = loa1.find("l_shoulder").unwrap();
        assert_eq!(loa1.name(loa1.parent(s).unwrap()), "vl5");
    }

    #[test]
    fn neutral_fk_gives_default_centres() {
        let s = Skeleton::loa4();
        let pos = s.world_positions(&s.neutral_pose());
        for (p, c) in pos.iter().zip(s.centres()) {
            assert!((*p - *c).length() < 1e-5);
        }
    }

    #[test]
    fn rotating_the_shoulder_moves_the_arm_about_its_centre() {
        let s = Skeleton::loa4();
        let mut pose = s.neutral_pose();
        let sh = s.find("l_shoulder").unwrap();
        let el = s.find("l_elbow").unwrap();
        // Abduct the left arm 90 degrees about +z: the hanging arm points to the left (+x).
        pose.rotations[sh] = Quat::from_rotation_z(FRAC_PI_2);
        let pos = s.world_positions(&pose);
        let upper = s.centres()[el] - s.centres()[sh];
        let expected = s.centres()[sh] + Quat::from_rotation_z(FRAC_PI_2) * upper;
        assert!((pos[el] - expected).length() < 1e-5);
        assert!(pos[el].x > s.centres()[sh].x + 0.25);
        // Translation moves the joint and its children.
        pose.translations[sh] = Vec3::new(0.0, 0.1, 0.0);
        let pos2 = s.world_positions(&pose);
        assert!((pos2[el] - pos[el] - Vec3::new(0.0, 0.1, 0.0)).length() < 1e-5);
    }

    #[test]
    fn builder_rejects_bad_input() {
        let mut b = SkeletonBuilder::new();
        b.add("HumanoidRoot", None, Vec3::ZERO).unwrap();
        assert!(matches!(
            b.add("humanoid_root", None, Vec3::ZERO),
            Err(SkeletonError::DuplicateJoint(_))
        ));
        assert!(matches!(
            b.add("x", Some(5), Vec3::ZERO),
            Err(SkeletonError::ParentAfterChild { .. })
        ));
        assert!(matches!(
            b.add("y", Some(0), Vec3::NAN),
            Err(SkeletonError::NonFiniteCentre(_))
        ));
        let s = b.build();
        assert_eq!(s.names()[0], "humanoid_root");
        assert_eq!(s.find("HumanoidRoot"), Some(0));
    }
}
