//! Sentences: signs played one after another as one animation, with co-articulation.
//!
//! A sign read on its own starts from rest and ends with a return to rest.  In a sentence
//! the hands go from the end of one sign straight to the start of the next: every sign but
//! the last loses its return to rest, and a hand the next sign does not use goes back to
//! rest while that sign begins.  The sentence starts from rest (the first sign's approach)
//! and ends at rest (the last sign's return).  How long each transition takes depends on
//! how far the hands travel, which only the animator knows: [`compose`] takes the
//! transition durations (or keeps the written ones), and the animator measures and
//! composes again.

use crate::score::{Action, ActionKind, Block, Library, NamedAction, Node, Score};
use crate::target::{Hand, Place};
use diag::Span;

/// One sign of a sentence.
#[derive(Clone, Debug, PartialEq)]
pub struct Part {
    /// What the sign is called in the sentence (the gloss as written, or a letter).
    pub gloss: String,
    /// The word this part belongs to: parts of one fingerspelled word share it.
    pub word: usize,
    /// The sign's animation, as its notation wrote it (from rest, back to rest).
    pub body: Node,
}

/// Where each sign of a composed sentence plays.
#[derive(Clone, Debug, PartialEq)]
pub struct Timing {
    pub gloss: String,
    pub word: usize,
    /// From the start of the approach to the sign …
    pub start: f64,
    /// … to the end of its last hold (the next sign's approach starts here).
    pub end: f64,
    /// The approach: the first goals, from the previous sign's end (or from rest).
    pub approach: f64,
}

/// The name of a composed sentence's action.
pub const SENTENCE: &str = "(sentence)";

/// Seconds a node takes.
pub fn duration(n: &Node) -> f64 {
    match n {
        Node::Seq(b) => b.children.iter().map(duration).sum(),
        Node::Par(b) => b.children.iter().map(duration).fold(0.0, f64::max),
        Node::Action(a) => a.duration,
    }
}

fn is_rest_reach(n: &Node) -> Option<Hand> {
    match n {
        Node::Action(Action {
            kind: ActionKind::Reach(r),
            ..
        }) if r.place == Place::Rest => Some(r.hand),
        _ => None,
    }
}

/// Removes the sign's final return to rest (a block of rest reaches at its very end) and
/// returns those reaches.
pub fn strip_rest_return(n: &mut Node) -> Vec<Node> {
    match n {
        Node::Seq(b) => {
            let last_is_rest = b.children.last().is_some_and(|c| match c {
                Node::Par(p) => {
                    !p.children.is_empty() && p.children.iter().all(|c| is_rest_reach(c).is_some())
                }
                c => is_rest_reach(c).is_some(),
            });
            if last_is_rest {
                return match b.children.pop() {
                    Some(Node::Par(p)) => p.children,
                    Some(c) => vec![c],
                    None => Vec::new(),
                };
            }
            b.children
                .last_mut()
                .map(strip_rest_return)
                .unwrap_or_default()
        }
        Node::Par(b) => {
            let mut out = Vec::new();
            for c in &mut b.children {
                out.extend(strip_rest_return(c));
            }
            out
        }
        Node::Action(_) => Vec::new(),
    }
}

/// The hands a node's goals move.
pub fn hands_used(n: &Node, out: &mut Vec<Hand>) {
    match n {
        Node::Seq(b) | Node::Par(b) => b.children.iter().for_each(|c| hands_used(c, out)),
        Node::Action(a) => {
            let mut push = |h: Hand| {
                if !out.contains(&h) {
                    out.push(h);
                }
            };
            if let ActionKind::Constellation(c) = &a.kind {
                push(c.dominant);
                push(c.dominant.other());
            } else if let Some(h) = a.kind.hand() {
                push(h);
            }
        }
    }
}

/// The sign's approach: the first block of goals at its start (the reach, shape and
/// orientation of its first posture).
pub fn approach_mut(n: &mut Node) -> Option<&mut Block> {
    match n {
        Node::Seq(b) => b.children.first_mut().and_then(approach_mut),
        Node::Par(b) => {
            let all_goals = !b.children.is_empty()
                && b.children
                    .iter()
                    .all(|c| matches!(c, Node::Action(a) if a.kind.is_goal()));
            if all_goals {
                Some(b)
            } else {
                b.children.iter_mut().find_map(approach_mut)
            }
        }
        Node::Action(_) => None,
    }
}

fn approach_duration(n: &Node) -> f64 {
    let mut n = n.clone();
    approach_mut(&mut n).map_or(0.0, |b| b.children.iter().map(duration).fold(0.0, f64::max))
}

/// Composes the sentence.  `transitions[i]`: seconds for the approach to part `i` (`i ≥
/// 1`) from the end of part `i − 1`; `None` keeps the written approach.  Returns the score
/// (its start action plays the sentence; every part is also an action of its own) and
/// where each part plays.
pub fn compose(
    parts: &[Part],
    transitions: Option<&[f64]>,
    source_name: &str,
) -> (Score, Vec<Timing>) {
    let span = Span::new(0, 1, 1);
    let n = parts.len();
    let mut used: Vec<Vec<Hand>> = Vec::with_capacity(n);
    for p in parts {
        let mut h = Vec::new();
        hands_used(&p.body, &mut h);
        used.push(h);
    }
    let mut children = Vec::with_capacity(n);
    let mut timings = Vec::with_capacity(n);
    let mut clock = 0.0;
    let mut pending_rest: Vec<Node> = Vec::new();
    for (i, p) in parts.iter().enumerate() {
        let mut body = p.body.clone();
        if i > 0 {
            if let Some(d) = transitions.and_then(|t| t.get(i)).copied() {
                if let Some(b) = approach_mut(&mut body) {
                    let written = b.children.iter().map(duration).fold(0.0, f64::max);
                    if written > 0.0 && d.is_finite() && d > 0.0 {
                        let k = d / written;
                        for c in &mut b.children {
                            if let Node::Action(a) = c {
                                a.duration *= k;
                            }
                        }
                    }
                }
            }
        }
        let approach = approach_duration(&body);
        let mut rest = if i + 1 < n {
            strip_rest_return(&mut body)
        } else {
            let mut probe = body.clone();
            strip_rest_return(&mut probe);
            timings.push(Timing {
                gloss: p.gloss.clone(),
                word: p.word,
                start: clock,
                end: clock + duration(&probe),
                approach,
            });
            Vec::new()
        };
        let len = duration(&body);
        if i + 1 < n {
            timings.push(Timing {
                gloss: p.gloss.clone(),
                word: p.word,
                start: clock,
                end: clock + len,
                approach,
            });
        }
        clock += len;
        // Hands of the previous sign that this one does not use go back to rest as it
        // begins.
        let node = if pending_rest.is_empty() {
            body
        } else {
            let mut v = std::mem::take(&mut pending_rest);
            v.push(body);
            Node::Par(Block { children: v, span })
        };
        children.push(node);
        if i + 1 < n {
            rest.retain(|r| is_rest_reach(r).is_some_and(|h| !used[i + 1].contains(&h)));
            pending_rest = rest;
        }
    }
    let mut actions: Vec<NamedAction> = parts
        .iter()
        .map(|p| NamedAction {
            name: Some(p.gloss.clone()),
            body: p.body.clone(),
            span,
        })
        .collect();
    actions.push(NamedAction {
        name: Some(SENTENCE.to_string()),
        body: Node::Seq(Block { children, span }),
        span,
    });
    let start = (0, actions.len() - 1);
    (
        Score {
            source_name: source_name.to_string(),
            notation: "sentence",
            world: None,
            libraries: vec![Library {
                name: None,
                actions,
                span,
            }],
            start,
            warnings: Vec::new(),
        },
        timings,
    )
}
