//! The compiled timeline and its sampling.

use crate::resolve::GoalReport;
use diag::{Diagnostic, Overflow, Span};
use hanim::{BodySide, JointId, Pose, Quat, Vec3};

/// One action as scheduled on the global clock.
#[derive(Clone, Debug, PartialEq)]
pub struct Scheduled {
    /// The H-Anim joint, `None` for a whole-body hold.
    pub joint: Option<JointId>,
    /// `"turn"`, `"trans"`, `"hold"`, or a goal: `"reach"`, `"handshape"`, `"orient"`,
    /// `"path"`, `"constellation"`.
    pub kind: &'static str,
    /// The hand a goal moves (`None` for joint actions).
    pub hand: Option<BodySide>,
    /// Seconds on the global clock.
    pub start: f64,
    pub end: f64,
    pub span: Span,
    /// False when the skeleton lacks the joint (the action is scheduled but moves nothing).
    pub articulated: bool,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Op {
    /// Rotate by `angle` about `axis` on top of the current rotation.
    Relative { axis: Vec3, angle: f32 },
    /// Rotate from the current rotation to `target`.
    Absolute { target: Quat },
    /// Displace by this vector.
    Trans { displacement: Vec3 },
    /// Follow keyed rotations (a resolved goal): `keys[first..first + len]`, linear
    /// (slerp) between keys, absolute.
    Curve { first: u32, len: u32 },
}

/// A timed piece of one joint's track.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Segment {
    pub start: f64,
    pub end: f64,
    pub inv_duration: f64,
    pub op: Op,
    /// Largest `end` of this and all earlier segments of the track (document order).
    pub max_end_before: f64,
    /// Smallest `start` of this and all later segments of the track.
    pub min_start_after: f64,
    /// The joint's rotation and translation once this and every earlier segment of the track
    /// are complete.
    pub rotation_after: Quat,
    pub translation_after: Vec3,
}

/// What sampling reads of the segments to find a track's active ones, kept apart from the
/// segments themselves (over 100 bytes each): the binary search reads only `ends` (8 bytes
/// a segment, a track's on one or two cache lines), the forward scan `windows`.  With the
/// segments alone a sample touched about six cache lines a joint; on a shared machine,
/// whose caches other work keeps evicting, each was a miss.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct SegmentIndex {
    /// `max_end_before` of each segment.
    pub ends: Vec<f64>,
    /// `(min_start_after, start)` of each segment.
    pub windows: Vec<(f64, f64)>,
}

/// The index of `segments`.
pub(crate) fn index_of(segments: &[Segment]) -> SegmentIndex {
    SegmentIndex {
        ends: segments.iter().map(|s| s.max_end_before).collect(),
        windows: segments
            .iter()
            .map(|s| (s.min_start_after, s.start))
            .collect(),
    }
}

/// All segments of one skeleton joint, in document order.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Track {
    pub joint: u32,
    pub segments: std::ops::Range<u32>,
}

/// A compiled animation: per-joint tracks of timed segments on one global clock.
#[derive(Clone, Debug, PartialEq)]
pub struct Timeline {
    pub(crate) duration: f64,
    pub(crate) joints: usize,
    pub(crate) schedule: Vec<Scheduled>,
    pub(crate) tracks: Vec<Track>,
    pub(crate) segments: Vec<Segment>,
    /// `index_of(&segments)`.
    pub(crate) index: SegmentIndex,
    /// Keys of `Op::Curve` segments: `(time, rotation)`.
    pub(crate) keys: Vec<(f32, Quat)>,
    pub(crate) warnings: Vec<Diagnostic>,
    pub(crate) more_warnings: Overflow,
    pub(crate) report: GoalReport,
}

/// Ease-in/ease-out: the smoothstep curve, zero velocity at both ends.
#[inline]
pub fn ease(f: f32) -> f32 {
    let f = f.clamp(0.0, 1.0);
    f * f * (3.0 - 2.0 * f)
}

impl Timeline {
    /// Length in seconds: when the last action ends.
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// Every action with its start and end, sorted by start time, then source line.
    pub fn schedule(&self) -> &[Scheduled] {
        &self.schedule
    }

    /// Joint-limit and articulation warnings found while compiling: the first
    /// [`crate::MAX_WARNINGS`] in full (each with its [`Diagnostic::kind`]).
    pub fn warnings(&self) -> &[Diagnostic] {
        &self.warnings
    }

    /// Takes the warnings out (leaving none), for a caller that keeps them after the
    /// timeline.
    pub fn take_warnings(&mut self) -> Vec<Diagnostic> {
        std::mem::take(&mut self.warnings)
    }

    /// Warnings past [`crate::MAX_WARNINGS`], counted by kind.
    pub fn more_warnings(&self) -> &Overflow {
        &self.more_warnings
    }

    /// What the goal resolver did (contacts, orientations and paths, for checks).
    pub fn goal_report(&self) -> &GoalReport {
        &self.report
    }

    /// Number of skeleton joints the timeline was compiled for (the pose size it fills).
    pub fn joint_count(&self) -> usize {
        self.joints
    }

    /// Skeleton indices of the joints the script moves, in skeleton order.
    pub fn moved_joints(&self) -> impl Iterator<Item = usize> + '_ {
        self.tracks.iter().map(|t| t.joint as usize)
    }

    /// Evaluates the animation at `t` seconds (clamped to `[0, duration]`) into `pose`,
    /// which must be sized for the skeleton.  Joints the script does not move are left
    /// neutral.  Allocates nothing.
    ///
    /// A joint's rotation is the composition, in document order, of its segments, each at
    /// its eased progress: relative turns multiply on the left (`q = q_turn^f · q`), absolute
    /// turns slerp from the current value toward their target, translations add.
    pub fn sample(&self, t: f64, pose: &mut Pose) {
        assert_eq!(
            pose.len(),
            self.joints,
            "pose does not fit the timeline's skeleton"
        );
        let t = if t.is_finite() {
            t.clamp(0.0, self.duration)
        } else {
            0.0
        };
        pose.reset();
        for track in &self.tracks {
            let range = track.segments.start as usize..track.segments.end as usize;
            let (r, tr) = eval_track(
                &self.index.ends[range.clone()],
                &self.index.windows[range.clone()],
                &self.segments[range],
                &self.keys,
                t,
            );
            pose.rotations[track.joint as usize] = r;
            pose.translations[track.joint as usize] = tr;
        }
    }

    /// Samples at `fps` frames per second: frame `i` is at `i / fps` seconds, from 0 up to
    /// the first frame at or after the end.
    pub fn frame_times(&self, fps: f32) -> impl Iterator<Item = f64> {
        let fps = f64::from(fps);
        let n = (self.duration * fps - 1e-4).ceil().max(0.0) as usize;
        (0..=n).map(move |i| i as f64 / fps)
    }

    /// `fps`, or fewer frames a second where the whole timeline would take more than
    /// `most` of them.
    pub fn pose_rate(&self, fps: f32, most: usize) -> f32 {
        fps.min(most.max(2) as f32 / self.duration.max(1e-3) as f32)
    }

    /// Poses `skeleton` at `fps` frames a second over the whole timeline and gives each
    /// pose's world transforms to `visit` (one pose and one set of transforms reused).
    pub fn each_world_pose(
        &self,
        skeleton: &hanim::Skeleton,
        fps: f32,
        mut visit: impl FnMut(&[hanim::Affine3A]),
    ) {
        let mut pose = skeleton.neutral_pose();
        let mut world = vec![hanim::Affine3A::IDENTITY; skeleton.len()];
        for t in self.frame_times(fps) {
            self.sample(t, &mut pose);
            skeleton.world_transforms(&pose, &mut world);
            visit(&world);
        }
    }
}

#[inline]
fn eval_track(
    ends: &[f64],
    windows: &[(f64, f64)],
    segs: &[Segment],
    keys: &[(f32, Quat)],
    t: f64,
) -> (Quat, Vec3) {
    // Segments before `first` are all complete at `t`: start from their folded result.
    let first = ends.partition_point(|&e| e <= t);
    let (mut r, mut tr) = if first == 0 {
        (Quat::IDENTITY, Vec3::ZERO)
    } else {
        let s = &segs[first - 1];
        (s.rotation_after, s.translation_after)
    };
    for (&(min_start_after, start), s) in windows[first..].iter().zip(&segs[first..]) {
        if min_start_after > t {
            break;
        }
        if t <= start {
            continue;
        }
        let f = ease(((t - start) * s.inv_duration) as f32);
        match s.op {
            Op::Relative { axis, angle } => r = Quat::from_axis_angle(axis, angle * f) * r,
            Op::Absolute { target } => r = r.slerp(target, f),
            Op::Trans { displacement } => tr += displacement * f,
            Op::Curve { first, len } => {
                // Curve keys are f32 (resolved goals); the clock is f64.
                r = eval_curve(&keys[first as usize..(first + len) as usize], t as f32)
            }
        }
    }
    (r.normalize(), tr)
}

/// A keyed curve at `t` (held at its ends).
#[inline]
fn eval_curve(keys: &[(f32, Quat)], t: f32) -> Quat {
    let i = keys.partition_point(|k| k.0 <= t);
    if i == 0 {
        return keys[0].1;
    }
    if i >= keys.len() {
        return keys[keys.len() - 1].1;
    }
    let (t0, q0) = keys[i - 1];
    let (t1, q1) = keys[i];
    let f = (t - t0) / (t1 - t0).max(1e-9);
    q0.slerp(q1, f)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ease_is_smooth_and_monotonic() {
        assert_eq!(ease(0.0), 0.0);
        assert_eq!(ease(1.0), 1.0);
        assert_eq!(ease(0.5), 0.5);
        assert_eq!(ease(-1.0), 0.0);
        assert_eq!(ease(2.0), 1.0);
        let mut prev = 0.0;
        for i in 1..=100 {
            let e = ease(i as f32 / 100.0);
            assert!(e >= prev);
            prev = e;
        }
        // Zero slope at the ends.
        assert!(ease(0.001) < 1e-5);
        assert!(1.0 - ease(0.999) < 1e-5);
    }
}
