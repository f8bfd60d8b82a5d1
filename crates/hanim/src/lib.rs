//! The H-Anim vocabulary: names, aliases, levels of articulation and default centres of
//! every ISO/IEC 19774 (H-Anim 2.0) joint, segment and site; a flat [`Skeleton`]
//! (parent before child); a [`Pose`]; and forward kinematics.
//!
//! Coordinates follow H-Anim: metres, +y up, +z the direction the humanoid faces, +x toward
//! the humanoid's left.  In the neutral pose every joint frame is aligned with the
//! humanoid's frame, so a joint's local rotation is expressed in its parent's axes.

pub mod body;
mod joint;
pub mod math;
mod pose;
mod skeleton;
#[rustfmt::skip]
pub mod tables;
mod tables_types;

pub use body::{Body, BodySide, Digits, Face, HandPart, Location};
pub use glam::{Affine3A, Mat3, Mat4, Quat, Vec3, Vec3A, Vec4};
pub use joint::{JointId, Side};
pub use pose::Pose;
pub use skeleton::{Skeleton, SkeletonBuilder, SkeletonError, NO_PARENT};
pub use tables_types::{CentreSource, JointInfo, SegmentInfo, SiteInfo};
