//! Offsets of movement paths from where the hand started (body frame, arm lengths ×
//! the arm), and the easing of goals.

use hanim::{Quat, Vec3};
use notation::target::{PathKind, WristMotion};

/// Progress of a goal at fraction `f` of its time: eased in and out, or (with `halt`)
/// eased in and stopped abruptly.
#[inline]
pub fn progress(f: f32, halt: bool) -> f32 {
    let f = f.clamp(0.0, 1.0);
    if halt {
        // Starts gently, arrives at speed.
        f * f * (2.0 - f) * 0.5 + f * 0.5
    } else {
        f * f * (3.0 - 2.0 * f)
    }
}

fn perpendicular(dir: Vec3) -> Vec3 {
    let up = Vec3::Y - dir * dir.y;
    if up.length_squared() > 1e-3 {
        up.normalize()
    } else {
        (Vec3::X - dir * dir.x).normalize_or(Vec3::Z)
    }
}

fn ellipse_point(axis: Vec3, start: Vec3, theta: f32, ellipse: Option<(Vec3, f32)>) -> Vec3 {
    let q = start * theta.cos() + axis.cross(start) * theta.sin();
    match ellipse {
        Some((long, ratio)) => {
            let short = axis.cross(long);
            long * q.dot(long) + short * (q.dot(short) * ratio)
        }
        None => q,
    }
}

/// The offset (body frame, metres) of a straight or circular path at fraction `f` of its
/// time, for an arm of length `arm`.  Wrist motions and finger play move no location.
pub fn offset(kind: &PathKind, phase: f32, halt: bool, f: f32, arm: f32) -> Vec3 {
    let e = progress(f, halt);
    match kind {
        PathKind::Straight {
            direction,
            length,
            arc,
            wave,
        } => {
            let len = length * arm;
            let mut v = *direction * (len * e);
            if let Some(a) = arc {
                v += a.toward * (a.size * len * (std::f32::consts::PI * e).sin());
            }
            if let Some(w) = wave {
                let side = arc
                    .map(|a| a.toward)
                    .unwrap_or_else(|| perpendicular(*direction));
                let x = w.cycles * e;
                let s = if w.zigzag {
                    // A triangle wave.
                    let p = x.fract();
                    if p < 0.25 {
                        4.0 * p
                    } else if p < 0.75 {
                        2.0 - 4.0 * p
                    } else {
                        4.0 * p - 4.0
                    }
                } else {
                    (std::f32::consts::TAU * x).sin()
                };
                v += side * (w.amplitude * arm * s);
            }
            v
        }
        PathKind::Circle {
            axis,
            radius,
            start,
            sweep,
            ellipse,
            ..
        } => {
            let r = radius * arm;
            let th0 = phase * std::f32::consts::TAU;
            (ellipse_point(*axis, *start, th0 + sweep * e, *ellipse)
                - ellipse_point(*axis, *start, th0, *ellipse))
                * r
        }
        PathKind::Wrist { .. } | PathKind::FingerPlay { .. } => Vec3::ZERO,
    }
}

/// Where a circle made out of phase (`phase` of a turn ahead) has its hand at its start,
/// from the point at which the circle would start in phase (body frame, metres): the two
/// hands of an out-of-phase circle are on one (mirrored) circle each, half a turn apart,
/// so the hand that is ahead starts away from its written place.  Zero for other paths.
pub fn phase_lead(kind: &PathKind, phase: f32, arm: f32) -> Vec3 {
    match kind {
        PathKind::Circle {
            axis,
            radius,
            start,
            ellipse,
            ..
        } if phase != 0.0 => {
            let th0 = phase * std::f32::consts::TAU;
            (ellipse_point(*axis, *start, th0, *ellipse)
                - ellipse_point(*axis, *start, 0.0, *ellipse))
                * (radius * arm)
        }
        _ => Vec3::ZERO,
    }
}

/// The wrist's oscillation at fraction `f`: a rotation in the hand's own neutral frame
/// (`finger`, `palm`, `radial` axes).
pub fn wrist_turn(
    motion: WristMotion,
    amplitude: f32,
    cycles: f32,
    phase: f32,
    f: f32,
    axes: (Vec3, Vec3, Vec3),
) -> Quat {
    let (finger, palm, radial) = axes;
    let f = f.clamp(0.0, 1.0);
    // Fade in and out over the first and last tenth so the hand starts and ends still.
    let envelope = (f / 0.1).min(1.0) * ((1.0 - f) / 0.1).min(1.0);
    let x = std::f32::consts::TAU * (cycles * f + phase);
    let a = amplitude * envelope;
    match motion {
        WristMotion::Nodding => Quat::from_axis_angle(radial, a * x.sin()),
        WristMotion::Swinging => Quat::from_axis_angle(palm, a * x.sin()),
        WristMotion::Twisting => Quat::from_axis_angle(finger, a * x.sin()),
        WristMotion::StirCw | WristMotion::StirCcw => {
            let s = if motion == WristMotion::StirCw {
                1.0
            } else {
                -1.0
            };
            Quat::from_axis_angle(radial, a * x.sin())
                * Quat::from_axis_angle(palm, s * a * x.cos())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use notation::target::PathKind;

    #[test]
    fn straight_reaches_its_length() {
        let k = PathKind::Straight {
            direction: Vec3::Z,
            length: 0.23,
            arc: None,
            wave: None,
        };
        let end = offset(&k, 0.0, false, 1.0, 0.6);
        assert!((end.length() - 0.138).abs() < 1e-5);
        assert_eq!(offset(&k, 0.0, false, 0.0, 0.6), Vec3::ZERO);
    }

    #[test]
    fn circle_returns_and_keeps_its_radius() {
        let k = PathKind::Circle {
            axis: Vec3::Z,
            radius: 0.1,
            start: Vec3::NEG_Y,
            sweep: std::f32::consts::TAU,
            ellipse: None,
            start_free: false,
        };
        assert!(offset(&k, 0.0, false, 1.0, 0.6).length() < 1e-5);
        // Half way round the hand is a diameter away.
        let mid = offset(&k, 0.0, false, 0.5, 0.6);
        assert!((mid.length() - 0.12).abs() < 1e-4, "{mid}");
    }
}
