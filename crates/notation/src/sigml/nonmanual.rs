//! The `sign_nonmanual` tiers: mouthing, facial expression (brows, lids, gaze, nose),
//! head, shoulders, body, eye gaze and extra tiers.

use super::gsign::{NonManualItem, Tier};
use super::tree::Element;

fn item(e: &Element<'_>) -> Option<NonManualItem> {
    let kind: &'static str = super::schema::rule(e.name)?.name;
    let code = e
        .value("movement")
        .or_else(|| e.value("picture"))
        .or_else(|| e.value("direction"))
        .unwrap_or("")
        .to_string();
    Some(NonManualItem {
        span: e.span,
        kind,
        code,
        amount: e.value("amount").and_then(|v| v.trim().parse().ok()),
        speed: e.value("speed").and_then(|v| v.trim().parse().ok()),
    })
}

/// Reads the tiers of a `sign_nonmanual`.
pub fn read(e: &Element<'_>) -> Vec<Tier> {
    let mut tiers = Vec::new();
    for t in &e.children {
        let Some(rule) = super::schema::rule(t.name) else {
            continue;
        };
        let mut steps = Vec::new();
        for c in &t.children {
            if c.name.ends_with("_par") {
                steps.push(c.children.iter().filter_map(item).collect());
            } else if let Some(i) = item(c) {
                steps.push(vec![i]);
            }
        }
        tiers.push(Tier {
            span: t.span,
            name: rule.name,
            steps,
        });
    }
    tiers
}
