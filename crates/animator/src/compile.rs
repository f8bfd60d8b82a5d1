//! Scheduling (thesis §4.3): the global clock, local clocks of nested blocks, per-joint
//! tracks, the joint-limit tracker and the articulation check.

use crate::limits::LimitTable;
use crate::resolve::{self, GoalEvent, GoalReport};
use crate::timeline::{Op, Scheduled, Segment, Timeline, Track};
use diag::{Capped, Diagnostic, Diagnostics, Fixed};
use hanim::{Body, JointId, Quat, Skeleton, Vec3};
use notation::{Action, ActionKind, Node, Score, TurnMode};

/// Deepest block nesting the animator accepts (parsers have their own, smaller limits).
pub const MAX_NESTING: usize = 1024;

/// Warnings a timeline keeps in full; the rest are counted by kind
/// ([`Timeline::more_warnings`]), so a script with millions of limit violations costs no
/// more than the checking itself.
pub const MAX_WARNINGS: usize = 100;

/// How to compile.
#[derive(Clone, Debug, Default)]
pub struct CompileOptions<'a> {
    /// Joint limits to enforce; `None` disables the tracker.
    pub limits: Option<&'a LimitTable>,
    /// Which action of the score to play, `(library, action)`; default: the score's start.
    pub action: Option<(usize, usize)>,
    /// The avatar's body, to resolve goals (reach, handshape, orientation, path,
    /// constellation) against; a score with goals needs one.
    pub body: Option<&'a Body>,
}

struct Pending<'s> {
    action: &'s Action,
    /// On the global clock, in f64: a long script's many short actions add up exactly
    /// enough (f32 loses a second in 10^6 holds of 1 ms).
    start: f64,
}

/// A resolver time (f32) as the `f64` of its shortest decimal form, as the notations'
/// written times are (0.45, not 0.449999988).
fn seconds(x: f32) -> f64 {
    format!("{x}").parse().unwrap_or(f64::from(x))
}

/// Compiles the score's played action against `skeleton` into a [`Timeline`].
///
/// Timing: `seq` children run one after another on the block's local clock; `par`
/// children start together and the block ends when its longest child ends.  Actions on a
/// joint the skeleton lacks produce one articulation warning per joint (naming the
/// skeleton's level of articulation) and move nothing.  With limits, every action's
/// resulting rotation is checked in document order; a rotation past a limit is clamped to
/// it with a warning naming the joint, the limit and the script line.
pub fn compile(
    score: &Score,
    skeleton: &Skeleton,
    options: &CompileOptions<'_>,
) -> Result<Timeline, Diagnostics> {
    match compile_or_probe(score, skeleton, options, None)? {
        Compiled::Timeline(t) => Ok(t),
        Compiled::Probed(_) => unreachable!("no probe times given"),
    }
}

/// The world transforms of the skeleton at each of `times` (seconds), with the goals
/// resolved as [`compile`] resolves them but solved only at those times: much cheaper than
/// compiling when only a few poses are wanted (a sentence's transitions are timed from
/// them).  Limits are not applied to these poses.
pub fn probe_world(
    score: &Score,
    skeleton: &Skeleton,
    options: &CompileOptions<'_>,
    times: &[f64],
) -> Result<Vec<Vec<hanim::Affine3A>>, Diagnostics> {
    let t32: Vec<f32> = times.iter().map(|&t| t as f32).collect();
    match compile_or_probe(score, skeleton, options, Some(&t32))? {
        Compiled::Probed(p) => Ok(p),
        Compiled::Timeline(tl) => {
            // Nothing to resolve: the timeline itself.
            let mut pose = skeleton.neutral_pose();
            let mut world = vec![hanim::Affine3A::IDENTITY; skeleton.len()];
            Ok(times
                .iter()
                .map(|&t| {
                    tl.sample(t, &mut pose);
                    skeleton.world_transforms(&pose, &mut world);
                    world.clone()
                })
                .collect())
        }
    }
}

#[allow(clippy::large_enum_variant)] // one value a compile, moved once
enum Compiled {
    Timeline(Timeline),
    Probed(Vec<Vec<hanim::Affine3A>>),
}

fn compile_or_probe(
    score: &Score,
    skeleton: &Skeleton,
    options: &CompileOptions<'_>,
    probe: Option<&[f32]>,
) -> Result<Compiled, Diagnostics> {
    let (li, ai) = options.action.unwrap_or(score.start);
    let body = score
        .libraries
        .get(li)
        .and_then(|l| l.actions.get(ai))
        .map(|a| &a.body)
        .ok_or_else(|| Diagnostics::from(Diagnostic::error(None, "no such action in the score")))?;

    let mut pending = Vec::new();
    let duration = schedule(body, 0.0, 0, &mut pending)?;

    let mut warnings = Capped::new(MAX_WARNINGS);
    let mut missing_reported = [false; hanim::tables::JOINT_COUNT];
    let mut by_joint: Vec<Vec<usize>> = vec![Vec::new(); skeleton.len()];
    let mut out_schedule = Vec::with_capacity(pending.len());
    for (i, p) in pending.iter().enumerate() {
        let a = p.action;
        let end = p.start + a.duration;
        let index = a.joint.and_then(|j| skeleton.index_of(j));
        if let (Some(j), None) = (a.joint, index) {
            if !std::mem::replace(&mut missing_reported[j.index()], true) {
                warnings.push_with("missing joint", || articulation_warning(j, a, skeleton));
            }
        }
        out_schedule.push(Scheduled {
            joint: a.joint,
            kind: a.kind_name(),
            hand: a.kind.hand(),
            start: p.start,
            end,
            span: a.span,
            articulated: a.joint.is_none() || index.is_some(),
        });
        if let (Some(ix), false) = (
            index,
            matches!(a.kind, ActionKind::Hold) || a.kind.is_goal(),
        ) {
            by_joint[ix].push(i);
        }
    }
    out_schedule.sort_by(|a, b| {
        a.start
            .total_cmp(&b.start)
            .then(a.span.line.cmp(&b.span.line))
            .then(a.span.offset.cmp(&b.span.offset))
    });

    // Every joint's segments in one list, joint after joint (a long script's are not
    // built per joint and then copied).
    let mut per_joint = PerJoint {
        segments: Vec::with_capacity(by_joint.iter().map(Vec::len).sum()),
        ranges: vec![0..0; skeleton.len()],
    };
    for (joint, list) in by_joint.iter().enumerate() {
        if list.is_empty() {
            continue;
        }
        let first = per_joint.segments.len() as u32;
        joint_segments(
            skeleton,
            joint,
            list,
            &pending,
            options.limits,
            &mut warnings,
            &mut per_joint.segments,
        );
        per_joint.ranges[joint] = first..per_joint.segments.len() as u32;
    }

    // Goals: resolved against the body, sampling the rest of the animation for its pose.
    let goals: Vec<GoalEvent> = pending
        .iter()
        .filter(|p| p.action.kind.is_goal())
        .map(|p| GoalEvent {
            // The resolver works in f32 seconds within a goal's span.
            start: p.start as f32,
            end: (p.start + p.action.duration) as f32,
            action: p.action,
        })
        .collect();
    let mut keys = Vec::new();
    let mut report = GoalReport::default();
    if !goals.is_empty() {
        let Some(body_model) = options.body else {
            return Err(Diagnostic::error(goals[0].action.span, "this script has goals (where a hand goes, its shape and orientation) that need an avatar's body to be resolved").into());
        };
        if body_model.skeleton.len() != skeleton.len() {
            return Err(
                Diagnostic::error(None, "the body does not belong to this skeleton").into(),
            );
        }
        // Each hand a goal moves needs its arm: shoulder, elbow and wrist, one below the
        // other.
        for g in &goals {
            let Some(side) = g.action.kind.hand() else {
                continue;
            };
            let c = body_model.hand(side).chain;
            let below = |j: usize, top: usize| {
                let mut k = j;
                for _ in 0..skeleton.len() {
                    match skeleton.parent(k) {
                        Some(p) if p == top => return true,
                        Some(p) => k = p,
                        None => return false,
                    }
                }
                false
            };
            if c.shoulder == c.elbow
                || c.elbow == c.wrist
                || !below(c.elbow, c.shoulder)
                || !below(c.wrist, c.elbow)
            {
                return Err(Diagnostic::error(
                    g.action.span,
                    format!(
                        "the avatar has no {} arm this sign can move: its skeleton lacks a shoulder, elbow and wrist one below the other (H-Anim {}_shoulder, {}_elbow, {}_wrist, or names the loader maps to them)",
                        side.name(),
                        side.prefix().trim_end_matches('_'),
                        side.prefix().trim_end_matches('_'),
                        side.prefix().trim_end_matches('_'),
                    ),
                )
                .into());
            }
        }
        let base = assemble(
            duration,
            skeleton.len(),
            Vec::new(),
            per_joint.clone(),
            Vec::new(),
            Capped::new(0),
            GoalReport::default(),
        );
        let moved: Vec<bool> = per_joint.ranges.iter().map(|r| !r.is_empty()).collect();
        if let Some(times) = probe {
            return Ok(Compiled::Probed(resolve::probe(
                &goals,
                &base,
                body_model,
                options.limits,
                &|j| moved[j],
                times,
            )));
        }
        let resolved = resolve::resolve(&goals, &base, body_model, options.limits, &|j| moved[j]);
        let mut curves: Vec<Vec<Segment>> = vec![Vec::new(); skeleton.len()];
        for (joint, k) in resolved.curves {
            if k.is_empty() {
                continue;
            }
            let first = keys.len() as u32;
            let (start, end) = (k[0].0, k[k.len() - 1].0);
            let last_rot = k[k.len() - 1].1;
            keys.extend(k.iter().copied());
            let trans = curves[joint]
                .last()
                .or_else(|| per_joint.of(joint).last())
                .map_or(Vec3::ZERO, |s| s.translation_after);
            let (start, end) = (f64::from(start), f64::from(end));
            curves[joint].push(Segment {
                start,
                end: end.max(start),
                inv_duration: 1.0 / (end - start).max(1e-6),
                op: Op::Curve {
                    first,
                    len: k.len() as u32,
                },
                max_end_before: 0.0,
                min_start_after: 0.0,
                rotation_after: last_rot,
                translation_after: trans,
            });
        }
        per_joint = per_joint.with(curves);
        for (joint, start, end, span) in resolved.listing {
            out_schedule.push(Scheduled {
                joint: skeleton.joint_ids()[joint],
                kind: "turn",
                hand: None,
                start: seconds(start),
                end: seconds(end),
                span,
                articulated: true,
            });
        }
        for w in resolved.warnings {
            warnings.push(w);
        }
        report = resolved.report;
        out_schedule.sort_by(|a, b| {
            a.start
                .total_cmp(&b.start)
                .then(a.span.line.cmp(&b.span.line))
                .then(a.span.offset.cmp(&b.span.offset))
        });
    }
    Ok(Compiled::Timeline(assemble(
        duration,
        skeleton.len(),
        out_schedule,
        per_joint,
        keys,
        warnings,
        report,
    )))
}

/// The segments of every joint's track, joint after joint, and each joint's range of them.
#[derive(Clone)]
struct PerJoint {
    segments: Vec<Segment>,
    ranges: Vec<std::ops::Range<u32>>,
}

impl PerJoint {
    fn of(&self, joint: usize) -> &[Segment] {
        let r = &self.ranges[joint];
        &self.segments[r.start as usize..r.end as usize]
    }

    /// These segments with `extra[joint]` after each joint's own.
    fn with(self, extra: Vec<Vec<Segment>>) -> PerJoint {
        if extra.iter().all(Vec::is_empty) {
            return self;
        }
        let n = self.segments.len() + extra.iter().map(Vec::len).sum::<usize>();
        let mut out = PerJoint {
            segments: Vec::with_capacity(n),
            ranges: Vec::with_capacity(self.ranges.len()),
        };
        for (joint, more) in extra.iter().enumerate() {
            let first = out.segments.len() as u32;
            out.segments.extend_from_slice(self.of(joint));
            out.segments.extend_from_slice(more);
            out.ranges.push(first..out.segments.len() as u32);
        }
        out
    }
}

/// Flattens per-joint segment lists into a timeline.
fn assemble(
    duration: f64,
    joints: usize,
    schedule: Vec<Scheduled>,
    per_joint: PerJoint,
    keys: Vec<(f32, Quat)>,
    warnings: Capped,
    report: GoalReport,
) -> Timeline {
    let PerJoint {
        mut segments,
        ranges,
    } = per_joint;
    let mut tracks = Vec::with_capacity(ranges.iter().filter(|r| !r.is_empty()).count());
    for (joint, range) in ranges.into_iter().enumerate() {
        if range.is_empty() {
            continue;
        }
        let list = &mut segments[range.start as usize..range.end as usize];
        let mut max_end = f64::NEG_INFINITY;
        for s in list.iter_mut() {
            max_end = max_end.max(s.end);
            s.max_end_before = max_end;
        }
        let mut min_start = f64::INFINITY;
        for s in list.iter_mut().rev() {
            min_start = min_start.min(s.start);
            s.min_start_after = min_start;
        }
        tracks.push(Track {
            joint: joint as u32,
            segments: range,
        });
    }
    Timeline {
        duration,
        joints,
        schedule,
        tracks,
        index: crate::timeline::index_of(&segments),
        segments,
        keys,
        warnings: warnings.kept,
        more_warnings: warnings.overflow,
        report,
    }
}

/// The segments of one joint's actions in document order, limit-checked, added to `out`.
fn joint_segments(
    skeleton: &Skeleton,
    joint: usize,
    list: &[usize],
    pending: &[Pending<'_>],
    limits: Option<&LimitTable>,
    warnings: &mut Capped,
    out: &mut Vec<Segment>,
) {
    let mut rot = Quat::IDENTITY;
    let mut trans = Vec3::ZERO;
    let id = skeleton.joint_ids()[joint];
    let limit = id.and_then(|id| limits.and_then(|l| l.get(id)));
    // The limit's help line, written once for all this joint's warnings.
    let mut limit_help: Option<String> = None;
    for &i in list {
        let p = &pending[i];
        let a = p.action;
        let mut op = match a.kind {
            ActionKind::Turn(t) => match t.mode {
                TurnMode::Relative => Op::Relative {
                    axis: t.axis,
                    angle: t.angle,
                },
                TurnMode::Absolute => Op::Absolute { target: t.quat() },
            },
            ActionKind::Trans { displacement } => Op::Trans { displacement },
            _ => unreachable!("holds and goals are not put on tracks"),
        };
        let before = rot;
        match op {
            Op::Relative { axis, angle } => {
                rot = (Quat::from_axis_angle(axis, angle) * rot).normalize()
            }
            Op::Absolute { target } => rot = target,
            Op::Trans { displacement } => trans += displacement,
            Op::Curve { .. } => {}
        }
        // The animation tracker: check the joint's rotation after this action.
        if let (Some(limit), Op::Relative { .. } | Op::Absolute { .. }) = (limit, op) {
            if let Some((clamped, v)) = limit.clamp(rot) {
                warnings.push_with("joint limit", || {
                    let name = skeleton.name(joint);
                    let axis = ["x", "y", "z", "its twist axis y"][v.axis];
                    let side = if v.value > v.bound { "upper" } else { "lower" };
                    Diagnostic::warning(
                        a.span,
                        format!(
                            "{name} turned past its {side} limit about {axis}: {} rad ({}°) where the limit is {} rad ({}°); clamped to the limit",
                            Fixed(v.value, 3),
                            Fixed(v.value.to_degrees(), 1),
                            Fixed(v.bound, 3),
                            Fixed(v.bound.to_degrees(), 1)
                        ),
                    )
                    .with_help(limit_help.get_or_insert_with(|| format!("{name} may rotate {} (rotation vector, radians, parent axes x y z)", fmt_limit(limit))).clone())
                });
                rot = clamped;
                op = match op {
                    Op::Relative { .. } => {
                        let (axis, angle) =
                            (clamped * before.inverse()).normalize().to_axis_angle();
                        Op::Relative { axis, angle }
                    }
                    _ => Op::Absolute { target: clamped },
                };
            }
        }
        // A relative turn may pass outside the limit on its way even when it ends inside
        // (the thesis's head turned 360°): check the path, and take the short way round.
        if let (Some(limit), Op::Relative { axis, angle }) = (limit, op) {
            let steps = (angle.abs() / 0.25).ceil() as usize;
            let outside = (1..steps).find_map(|k| {
                let q = Quat::from_axis_angle(axis, angle * k as f32 / steps as f32) * before;
                limit.clamp(q).map(|(_, v)| v)
            });
            if let Some(v) = outside {
                let mut delta = (rot * before.inverse()).normalize();
                if delta.w < 0.0 {
                    delta = -delta;
                }
                let (axis, angle) = delta.to_axis_angle();
                warnings.push_with("limit on the way", || {
                    let name = skeleton.name(joint);
                    let ax = ["x", "y", "z", "its twist axis y"][v.axis];
                    Diagnostic::warning(
                        a.span,
                        format!(
                            "{name} would pass its limit about {ax} on the way ({} rad where the limit is {} rad); it takes the shorter way round ({} rad) instead",
                            Fixed(v.value, 3), Fixed(v.bound, 3), Fixed(angle, 3)
                        ),
                    )
                });
                op = Op::Relative { axis, angle };
            }
        }
        out.push(Segment {
            start: p.start,
            end: p.start + a.duration,
            inv_duration: 1.0 / a.duration,
            op,
            max_end_before: 0.0,
            min_start_after: 0.0,
            rotation_after: rot,
            translation_after: trans,
        });
    }
}

/// Places `node` starting at `start` on its block's local clock; returns when it ends.
fn schedule<'s>(
    node: &'s Node,
    start: f64,
    depth: usize,
    out: &mut Vec<Pending<'s>>,
) -> Result<f64, Diagnostics> {
    if depth > MAX_NESTING {
        return Err(Diagnostic::error(
            node.span(),
            format!("blocks nested more than {MAX_NESTING} deep"),
        )
        .into());
    }
    Ok(match node {
        Node::Seq(b) => {
            let mut t = start;
            for c in &b.children {
                t = schedule(c, t, depth + 1, out)?;
            }
            t
        }
        Node::Par(b) => {
            let mut end = start;
            for c in &b.children {
                end = end.max(schedule(c, start, depth + 1, out)?);
            }
            end
        }
        Node::Action(a) => {
            out.push(Pending { action: a, start });
            start + a.duration
        }
    })
}

fn articulation_warning(j: JointId, a: &Action, skeleton: &Skeleton) -> Diagnostic {
    let mut d = Diagnostic::warning(
        a.span,
        format!(
            "the avatar has no joint {} (H-Anim LOA {}); the avatar's level of articulation is {}, so actions on this joint are ignored",
            j.name(),
            j.loa(),
            skeleton.loa()
        ),
    );
    if let Some(p) =
        std::iter::successors(j.parent(), |p| p.parent()).find(|p| skeleton.index_of(*p).is_some())
    {
        d.help.push(format!(
            "its nearest ancestor in the avatar is {}",
            p.name()
        ));
    }
    d
}

fn fmt_limit(l: &crate::limits::JointLimit) -> String {
    format!(
        "x {}..{}, y {}..{}, z {}..{}",
        Fixed(l.lower.x, 3),
        Fixed(l.upper.x, 3),
        Fixed(l.lower.y, 3),
        Fixed(l.upper.y, 3),
        Fixed(l.lower.z, 3),
        Fixed(l.upper.z, 3)
    )
}
