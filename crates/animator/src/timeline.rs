//! The compiled timeline and its sampling.

use diag::{Diagnostic, Span};
use hanim::{JointId, Pose, Quat, Vec3};

/// One action as scheduled on the global clock.
#[derive(Clone, Debug, PartialEq)]
pub struct Scheduled {
    /// The H-Anim joint, `None` for a whole-body hold.
    pub joint: Option<JointId>,
    /// `"turn"`, `"trans"` or `"hold"`.
    pub kind: &'static str,
    pub start: f32,
    pub end: f32,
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
}

/// A timed piece of one joint's track.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Segment {
    pub start: f32,
    pub end: f32,
    pub inv_duration: f32,
    pub op: Op,
    /// Largest `end` of this and all earlier segments of the track (document order).
    pub max_end_before: f32,
    /// Smallest `start` of this and all later segments of the track.
    pub min_start_after: f32,
    /// The joint's rotation and translation once this and every earlier segment of the track
    /// are complete.
    pub rotation_after: Quat,
    pub translation_after: Vec3,
}

/// What sampling reads of the segments to find a track's active ones, kept apart from the
/// segments themselves (96 bytes each): the binary search reads only `ends` (4 bytes a
/// segment, a track's on one or two cache lines), the forward scan `windows`.  With the
/// segments alone a sample touched about six cache lines a joint; on a shared machine,
/// whose caches other work keeps evicting, each was a miss.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Keys {
    /// `max_end_before` of each segment.
    pub ends: Vec<f32>,
    /// `(min_start_after, start)` of each segment.
    pub windows: Vec<(f32, f32)>,
}

/// The keys of `segments`.
pub(crate) fn keys_of(segments: &[Segment]) -> Keys {
    Keys {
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
    pub(crate) duration: f32,
    pub(crate) joints: usize,
    pub(crate) schedule: Vec<Scheduled>,
    pub(crate) tracks: Vec<Track>,
    pub(crate) segments: Vec<Segment>,
    /// `keys_of(&segments)`.
    pub(crate) keys: Keys,
    pub(crate) warnings: Vec<Diagnostic>,
}

/// Ease-in/ease-out: the smoothstep curve, zero velocity at both ends.
#[inline]
pub fn ease(f: f32) -> f32 {
    let f = f.clamp(0.0, 1.0);
    f * f * (3.0 - 2.0 * f)
}

impl Timeline {
    /// Length in seconds: when the last action ends.
    pub fn duration(&self) -> f32 {
        self.duration
    }

    /// Every action with its start and end, sorted by start time, then source line.
    pub fn schedule(&self) -> &[Scheduled] {
        &self.schedule
    }

    /// Joint-limit and articulation warnings found while compiling.
    pub fn warnings(&self) -> &[Diagnostic] {
        &self.warnings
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
    pub fn sample(&self, t: f32, pose: &mut Pose) {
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
                &self.keys.ends[range.clone()],
                &self.keys.windows[range.clone()],
                &self.segments[range],
                t,
            );
            pose.rotations[track.joint as usize] = r;
            pose.translations[track.joint as usize] = tr;
        }
    }

    /// Samples at `fps` frames per second: frame `i` is at `i / fps` seconds, from 0 up to
    /// the first frame at or after the end.
    pub fn frame_times(&self, fps: f32) -> impl Iterator<Item = f32> {
        let n = (self.duration * fps - 1e-4).ceil().max(0.0) as usize;
        (0..=n).map(move |i| i as f32 / fps)
    }
}

#[inline]
fn eval_track(ends: &[f32], windows: &[(f32, f32)], segs: &[Segment], t: f32) -> (Quat, Vec3) {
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
        let f = ease((t - s.start) * s.inv_duration);
        match s.op {
            Op::Relative { axis, angle } => r = Quat::from_axis_angle(axis, angle * f) * r,
            Op::Absolute { target } => r = r.slerp(target, f),
            Op::Trans { displacement } => tr += displacement * f,
        }
    }
    (r.normalize(), tr)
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
