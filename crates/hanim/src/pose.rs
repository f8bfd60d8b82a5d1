//! A pose: one local rotation and translation per skeleton joint.

use glam::{Quat, Vec3};

/// Local joint state relative to the neutral pose, one entry per skeleton joint.
///
/// `rotations[i]` rotates joint `i` about its centre, in its parent's axes;
/// `translations[i]` displaces its centre from its neutral place, in its parent's axes.
/// The neutral pose is all identity rotations and zero translations.
#[derive(Clone, Debug, PartialEq)]
pub struct Pose {
    pub rotations: Vec<Quat>,
    pub translations: Vec<Vec3>,
}

impl Pose {
    /// The neutral pose for a skeleton of `joints` joints.
    pub fn neutral(joints: usize) -> Self {
        Pose {
            rotations: vec![Quat::IDENTITY; joints],
            translations: vec![Vec3::ZERO; joints],
        }
    }

    pub fn len(&self) -> usize {
        self.rotations.len()
    }

    pub fn is_empty(&self) -> bool {
        self.rotations.is_empty()
    }

    /// Back to neutral, keeping the buffers.
    pub fn reset(&mut self) {
        self.rotations.fill(Quat::IDENTITY);
        self.translations.fill(Vec3::ZERO);
    }
}
