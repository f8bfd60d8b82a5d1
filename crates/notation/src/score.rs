//! The interface notation: the animation queue as a tree.

use crate::target::{Constellation, Hand, HandShape, Orient, Path, Reach};
use diag::{Diagnostic, Span};
use hanim::{JointId, Quat, Vec3};

/// A parsed script: its libraries of named actions, which one plays, and what the parser
/// noticed.  Durations are in seconds; notation-specific notions (tempo, speed words) are
/// resolved by the parser.
#[derive(Clone, Debug, PartialEq)]
pub struct Score {
    /// Name of the source (a path), for messages.
    pub source_name: String,
    /// The notation it was written in (`NotationParser::name`).
    pub notation: &'static str,
    /// The avatar the script was written for, when it says (SignSTEP `<world url>`).
    pub world: Option<String>,
    pub libraries: Vec<Library>,
    /// `(library index, action index)` of the action that plays.
    pub start: (usize, usize),
    /// Warnings found while parsing.
    pub warnings: Vec<Diagnostic>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Library {
    pub name: Option<String>,
    pub actions: Vec<NamedAction>,
    pub span: Span,
}

/// A named, reusable piece of animation (a sign).
#[derive(Clone, Debug, PartialEq)]
pub struct NamedAction {
    pub name: Option<String>,
    pub body: Node,
    pub span: Span,
}

/// One node of the animation queue.
#[derive(Clone, Debug, PartialEq)]
pub enum Node {
    /// Children run one after another.
    Seq(Block),
    /// Children start together; the block ends when its longest child ends.
    Par(Block),
    Action(Action),
}

#[derive(Clone, Debug, PartialEq)]
pub struct Block {
    pub children: Vec<Node>,
    pub span: Span,
}

/// The smallest unit of animation: one joint doing one thing for a time, or one hand
/// reaching a goal ([`crate::target`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Action {
    /// The joint acted on; `None` for a whole-body [`ActionKind::Hold`] (a pause) and for
    /// goals, which name their hand instead.
    pub joint: Option<JointId>,
    pub kind: ActionKind,
    /// Seconds, finite and positive.
    pub duration: f64,
    /// Where the action is written, for messages (limit warnings name this line).
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum ActionKind {
    Turn(Turn),
    /// Displace the joint centre by this vector (metres, parent's axes), relative to where
    /// it is.
    Trans {
        displacement: Vec3,
    },
    /// Keep still (the joint, or everything when `joint` is `None`) for the duration.
    Hold,
    /// A hand reaches a place (goal; resolved against the avatar's body by the animator).
    ///
    /// The goals are boxed: they are several times the size of a turn, and a script of
    /// joint turns should not pay for them in every node of its tree.
    Reach(Box<Reach>),
    /// A hand takes a handshape.
    HandShape(Box<HandShape>),
    /// A hand takes an orientation.
    Orient(Box<Orient>),
    /// A hand follows a path from where it is.
    Path(Box<Path>),
    /// The two hands are brought together.
    Constellation(Box<Constellation>),
}

impl ActionKind {
    /// The hand a goal moves (the dominant hand of a constellation); `None` for joint
    /// actions.
    pub fn hand(&self) -> Option<Hand> {
        match self {
            ActionKind::Turn(_) | ActionKind::Trans { .. } | ActionKind::Hold => None,
            ActionKind::Reach(r) => Some(r.hand),
            ActionKind::HandShape(h) => Some(h.hand),
            ActionKind::Orient(o) => Some(o.hand),
            ActionKind::Path(p) => Some(p.hand),
            ActionKind::Constellation(c) => Some(c.dominant),
        }
    }

    /// Whether this is a goal (resolved against a body) rather than a joint action.
    pub fn is_goal(&self) -> bool {
        self.hand().is_some()
    }

    /// The kind borrowed with its goal out of its box, for matching nested patterns
    /// (`KindRef::Path(Path { kind: PathKind::Wrist { .. }, .. })`).
    pub fn view(&self) -> KindRef<'_> {
        match self {
            ActionKind::Turn(t) => KindRef::Turn(t),
            ActionKind::Trans { displacement } => KindRef::Trans(displacement),
            ActionKind::Hold => KindRef::Hold,
            ActionKind::Reach(r) => KindRef::Reach(r),
            ActionKind::HandShape(h) => KindRef::HandShape(h),
            ActionKind::Orient(o) => KindRef::Orient(o),
            ActionKind::Path(p) => KindRef::Path(p),
            ActionKind::Constellation(c) => KindRef::Constellation(c),
        }
    }
}

/// [`ActionKind`] borrowed, its variants in the same order ([`ActionKind::view`]).
#[derive(Clone, Copy, Debug)]
pub enum KindRef<'a> {
    Turn(&'a Turn),
    /// The displacement of [`ActionKind::Trans`].
    Trans(&'a Vec3),
    Hold,
    Reach(&'a Reach),
    HandShape(&'a HandShape),
    Orient(&'a Orient),
    Path(&'a Path),
    Constellation(&'a Constellation),
}

/// A rotation about `axis` (unit, in the parent joint's axes) by `angle` radians.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Turn {
    pub axis: Vec3,
    pub angle: f32,
    pub mode: TurnMode,
}

impl Turn {
    pub fn quat(&self) -> Quat {
        Quat::from_axis_angle(self.axis, self.angle)
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TurnMode {
    /// Applied on top of the joint's current rotation: `q_new = q_turn · q_current`.
    Relative,
    /// Sets the joint's rotation (from the neutral pose) to the turn.
    Absolute,
}

impl Action {
    pub fn kind_name(&self) -> &'static str {
        match self.kind {
            ActionKind::Turn(_) => "turn",
            ActionKind::Trans { .. } => "trans",
            ActionKind::Hold => "hold",
            ActionKind::Reach(_) => "reach",
            ActionKind::HandShape(_) => "handshape",
            ActionKind::Orient(_) => "orient",
            ActionKind::Path(_) => "path",
            ActionKind::Constellation(_) => "constellation",
        }
    }
}

impl Score {
    /// The body of the action that plays.
    pub fn played(&self) -> &NamedAction {
        &self.libraries[self.start.0].actions[self.start.1]
    }

    /// Finds an action by name, optionally only in the named library.
    pub fn find_action(&self, action: &str, library: Option<&str>) -> Option<(usize, usize)> {
        self.libraries.iter().enumerate().find_map(|(li, lib)| {
            if library.is_some() && lib.name.as_deref() != library {
                return None;
            }
            lib.actions
                .iter()
                .position(|a| a.name.as_deref() == Some(action))
                .map(|ai| (li, ai))
        })
    }

    /// Names of all actions, as `library/action` (or just `action`).
    pub fn action_names(&self) -> Vec<String> {
        let mut out = Vec::new();
        for lib in &self.libraries {
            for a in &lib.actions {
                let name = a.name.as_deref().unwrap_or("(unnamed)");
                out.push(match &lib.name {
                    Some(l) => format!("{l}/{name}"),
                    None => name.to_string(),
                });
            }
        }
        out
    }
}

impl Node {
    pub fn span(&self) -> Span {
        match self {
            Node::Seq(b) | Node::Par(b) => b.span,
            Node::Action(a) => a.span,
        }
    }

    /// Visits every action below this node in document order.
    pub fn for_each_action<'a>(&'a self, f: &mut impl FnMut(&'a Action)) {
        match self {
            Node::Seq(b) | Node::Par(b) => b.children.iter().for_each(|c| c.for_each_action(f)),
            Node::Action(a) => f(a),
        }
    }

    /// Depth of nesting (an action alone is 1).
    /// Whether any action below this node is a goal.
    pub fn has_goals(&self) -> bool {
        match self {
            Node::Seq(b) | Node::Par(b) => b.children.iter().any(Node::has_goals),
            Node::Action(a) => a.kind.is_goal(),
        }
    }

    pub fn depth(&self) -> usize {
        match self {
            Node::Seq(b) | Node::Par(b) => {
                1 + b.children.iter().map(Node::depth).max().unwrap_or(0)
            }
            Node::Action(_) => 1,
        }
    }
}
