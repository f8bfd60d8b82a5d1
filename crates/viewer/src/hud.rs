//! The viewer's heads-up display, drawn with `render::text` into the frame (CPU) or into
//! a transparent image blended over it (GPU):
//!
//! * along the bottom, a timeline bar with each sign's span (click or drag to scrub), the
//!   time and duration, play state, speed and loop, the current sign's name, and the
//!   warnings collapsed to one line with their count (`W` expands them at the top);
//! * `H` shows a panel of the keys in the middle of the frame;
//! * a failed reload's error in a red panel along the top.
//!
//! Nothing but the bottom band (about 7 % of the frame) is covered while the signer signs.

use render::text::{self, Edge};
use render::Image;

/// A named part of the animation on its clock (a sign, or a part of one).
#[derive(Clone, Debug, PartialEq)]
pub struct SignSpan {
    pub name: String,
    pub start: f32,
    pub end: f32,
}

/// What the HUD shows.
pub struct Hud<'a> {
    pub t: f32,
    pub duration: f32,
    pub playing: bool,
    pub speed: f32,
    pub looping: bool,
    pub spans: &'a [SignSpan],
    /// Times at which joints start or stop moving (ticks on the bar).
    pub ticks: &'a [f32],
    pub warnings: &'a [String],
    pub warnings_open: bool,
    pub help: bool,
    pub error: Option<&'a str>,
}

pub const KEYS: &str = "Space  play / pause\n\
Left/Right  step 0.1 s     Home  to the start\n\
+ / -  speed (0.25x to 2x)     L  loop on/off\n\
1 signing  2 signing-3q  3 front  4 left\n\
5 right  6 three-quarter  7 top\n\
Mouse: left-drag orbit, right-drag pan, wheel zoom\n\
Click or drag the timeline to scrub\n\
W  warnings     R  reload     H  this help\n\
Q / Esc  quit";

/// The layout of the bottom band for a frame of this size: (band top, bar left, bar top,
/// bar width, bar height, text scale).
pub fn layout(width: u32, height: u32) -> (u32, u32, u32, u32, u32) {
    let s = if width >= 640 { 2 } else { 1 };
    let band = (text::LINE_H * s + 10 * s).min(height);
    let top = height - band;
    let margin = 6 * s;
    let bar_h = 5 * s;
    (
        top,
        margin,
        height - margin / 2 - bar_h - s,
        width.saturating_sub(2 * margin),
        bar_h,
    )
}

/// The time under the pointer at (`x`, `y`) when it is on the timeline bar (or on the band
/// just around it).
pub fn time_at(width: u32, height: u32, x: f64, y: f64, duration: f32) -> Option<f32> {
    let (top, left, _, w, _) = layout(width, height);
    if y < top as f64 || w == 0 {
        return None;
    }
    let f = ((x - left as f64) / w as f64).clamp(0.0, 1.0) as f32;
    Some(f * duration.max(0.0))
}

fn fill(img: &mut Image, x0: u32, y0: u32, w: u32, h: u32, c: [u8; 3], alpha: u8) {
    for y in y0..(y0 + h).min(img.height) {
        for x in x0..(x0 + w).min(img.width) {
            let i = ((y * img.width + x) * 4) as usize;
            let a = img.rgba[i + 3];
            if a == 0 {
                // Transparent overlay pixel: take the colour with this opacity.
                img.rgba[i..i + 3].copy_from_slice(&c);
                img.rgba[i + 3] = alpha;
            } else {
                let k = alpha as u32;
                for (dst, &src) in img.rgba[i..i + 3].iter_mut().zip(&c) {
                    *dst = ((*dst as u32 * (255 - k) + src as u32 * k) / 255) as u8;
                }
                img.rgba[i + 3] = a.max(alpha);
            }
        }
    }
}

/// Draws the HUD into `img`.
pub fn draw(img: &mut Image, hud: &Hud<'_>) {
    let (w, h) = (img.width, img.height);
    if w < 32 || h < 32 {
        return;
    }
    let s = if w >= 640 { 2 } else { 1 };
    let (top, left, bar_y, bar_w, bar_h) = layout(w, h);
    fill(img, 0, top, w, h - top, [24, 26, 32], 215);
    // The bar: background, sign spans, movement ticks, played part, playhead.
    fill(img, left, bar_y, bar_w, bar_h, [70, 74, 84], 255);
    let x_of = |t: f32| {
        let f = if hud.duration > 0.0 {
            (t / hud.duration).clamp(0.0, 1.0)
        } else {
            0.0
        };
        left + (f * bar_w as f32) as u32
    };
    for (k, sp) in hud.spans.iter().enumerate() {
        let (a, b) = (x_of(sp.start), x_of(sp.end));
        let c = if k % 2 == 0 {
            [92, 110, 150]
        } else {
            [110, 92, 150]
        };
        fill(img, a, bar_y, (b - a).max(1), bar_h, c, 255);
    }
    for &t in hud.ticks {
        fill(img, x_of(t), bar_y, 1, bar_h, [150, 156, 170], 255);
    }
    let x = x_of(hud.t);
    fill(
        img,
        left,
        bar_y + bar_h / 2,
        x - left,
        bar_h.div_ceil(2),
        [240, 190, 60],
        255,
    );
    fill(
        img,
        x.saturating_sub(s),
        bar_y - 2 * s,
        2 * s + 1,
        bar_h + 4 * s,
        [250, 250, 250],
        255,
    );
    // The line of text above the bar.
    let current = hud
        .spans
        .iter()
        .rev()
        .find(|sp| hud.t >= sp.start - 1e-4 && hud.t <= sp.end + 1e-4)
        .map_or("", |sp| sp.name.as_str());
    let state = format!(
        "{:5.2} / {:.2} s  {}  x{}{}  {}",
        hud.t,
        hud.duration,
        if hud.playing { "playing" } else { "paused" },
        hud.speed,
        if hud.looping { "  loop" } else { "" },
        current
    );
    let ty = (top + 2 * s) as i32;
    text::draw(img, left as i32, ty, s, [235, 235, 240], &state);
    let right = if hud.warnings.is_empty() {
        "H: keys".to_string()
    } else {
        format!(
            "{} warning{} (W {})  H: keys",
            hud.warnings.len(),
            if hud.warnings.len() == 1 { "" } else { "s" },
            if hud.warnings_open { "hides" } else { "shows" }
        )
    };
    let rw = right.len() as u32 * text::CELL_W * s;
    let rx = w.saturating_sub(left + rw) as i32;
    let colour = if hud.warnings.is_empty() {
        [170, 175, 185]
    } else {
        [240, 190, 60]
    };
    if rx as u32 > left + state.len() as u32 * text::CELL_W * s {
        text::draw(img, rx, ty, s, colour, &right);
    }
    // Expanded warnings, along the top (the hands sign below the face, in the middle).
    if hud.warnings_open && !hud.warnings.is_empty() && hud.error.is_none() {
        let heads: Vec<&str> = hud
            .warnings
            .iter()
            .map(|m| m.lines().next().unwrap_or(""))
            .collect();
        text::panel(
            img,
            Edge::Top,
            [235, 180, 40],
            [20, 20, 20],
            &heads.join("\n"),
            6,
        );
    }
    if let Some(e) = hud.error {
        text::panel(img, Edge::Top, [150, 20, 20], [255, 255, 255], e, 8);
    }
    if hud.help {
        let lines: Vec<&str> = KEYS.lines().collect();
        let cols = lines.iter().map(|l| l.len()).max().unwrap_or(0) as u32;
        let pw = (cols * text::CELL_W * s + 16 * s).min(w);
        let ph = (lines.len() as u32 * text::LINE_H * s + 16 * s).min(top);
        let (px, py) = ((w - pw) / 2, top.saturating_sub(ph) / 2);
        fill(img, px, py, pw, ph, [24, 26, 32], 230);
        for (k, l) in lines.iter().enumerate() {
            let y = py + 8 * s + k as u32 * text::LINE_H * s;
            text::draw(img, (px + 8 * s) as i32, y as i32, s, [235, 235, 240], l);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bar_maps_clicks_to_times_and_stays_at_the_bottom() {
        let (w, h) = (640, 480);
        let (top, left, bar_y, bar_w, _) = layout(w, h);
        assert!(h - top <= h / 12, "band of {} px", h - top);
        assert_eq!(time_at(w, h, left as f64, bar_y as f64, 4.0), Some(0.0));
        let t = time_at(w, h, (left + bar_w * 3 / 4) as f64, bar_y as f64, 4.0).unwrap();
        assert!((t - 3.0).abs() < 0.01, "{t}");
        assert_eq!(time_at(w, h, 300.0, 100.0, 4.0), None);
    }

    #[test]
    fn the_hud_draws_only_in_its_band_unless_asked() {
        let mut img = Image {
            width: 640,
            height: 480,
            rgba: vec![0; 640 * 480 * 4],
        };
        let spans = [SignSpan {
            name: "home".into(),
            start: 0.0,
            end: 2.0,
        }];
        let warnings = vec!["a.xml:1:1: warning: one".to_string(); 5];
        let hud = Hud {
            t: 1.0,
            duration: 2.0,
            playing: false,
            speed: 1.0,
            looping: true,
            spans: &spans,
            ticks: &[0.5],
            warnings: &warnings,
            warnings_open: false,
            help: false,
            error: None,
        };
        draw(&mut img, &hud);
        let (top, ..) = layout(640, 480);
        let touched = |y0: u32, y1: u32| {
            (y0..y1).any(|y| (0..640).any(|x| img.rgba[((y * 640 + x) * 4 + 3) as usize] != 0))
        };
        assert!(!touched(0, top), "drawn above the band");
        assert!(touched(top, 480));
        let mut open = img.clone();
        draw(
            &mut open,
            &Hud {
                warnings_open: true,
                help: true,
                ..hud
            },
        );
        assert!((0..40).any(|y| (0..640).any(|x| open.rgba[((y * 640 + x) * 4) as usize] == 235)));
    }
}
