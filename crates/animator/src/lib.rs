//! The generic animator (Fourie 2006, §3.3 and §4.3).
//!
//! [`compile`] turns an interface-notation [`notation::Score`] and a [`hanim::Skeleton`]
//! into a [`Timeline`]: a global clock, nested blocks on local clocks, and per-joint tracks
//! of timed segments, checked against joint limits as the thesis's animation tracker does.
//! [`Timeline::sample`] evaluates it at any time into a caller-owned [`hanim::Pose`],
//! allocating nothing.  Rotations are unit quaternions throughout; there are no Euler
//! angles anywhere inside.
//!
//! The animator knows no input notation and no file format.

mod compile;
pub mod limits;
pub mod resolve;
pub mod sentence;
mod timeline;

pub use compile::{compile, probe_world, CompileOptions, MAX_NESTING, MAX_WARNINGS};
pub use limits::{JointLimit, LimitTable};
pub use resolve::{ContactCheck, GoalReport, OrientCheck, PathCheck};
pub use timeline::{ease, Scheduled, Timeline};
