//! The interactive viewer (Fourie 2006, §4.4: a 3D canvas where the user rotates, translates
//! and zooms the signing avatar).  It draws with wgpu (4× multisampling, the CPU
//! renderer's lighting) where an adapter exists — a GPU, or Mesa's software Vulkan
//! (lavapipe) or GL (llvmpipe) drivers — and otherwise presents the CPU renderer's frames
//! through `softbuffer`, so it runs on every machine ([`Renderer`] chooses).
//!
//! Mouse: left-drag orbits, right- or middle-drag pans, the wheel zooms.  Keys: Space
//! play/pause, ←/→ step 0.1 s, Home to the start, L loop on/off, +/− speed (0.25×–2×),
//! 1–7 camera presets (signing, signing-3q, front, left, right, three-quarter, top), R
//! reload, W lists or collapses the warnings, H shows the keys, Q or Esc quit; click or drag
//! the timeline bar to scrub.  A heads-up display along the bottom ([`hud`]) shows the
//! timeline with each sign's span, the time, play state, speed and sign name, and the
//! warnings' count.  The script and avatar reload when their files change on disk; while a
//! reload fails the last good animation stays on screen under a red panel with the error
//! written in it (and in the title).

use animator::Timeline;
use avatar::Avatar;
use hanim::{Affine3A, Vec3};
use render::{Camera, Image, Posed, Raster, Style};
use std::num::NonZeroU32;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Instant, SystemTime};
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{Key, NamedKey};
use winit::window::{Window, WindowId};

mod gpu;
pub mod hud;
pub use gpu::Renderer;
pub use hud::SignSpan;

/// What the viewer shows: produced by the caller's loader, again on every reload.
pub struct Scene {
    pub avatar: Avatar,
    pub timeline: Timeline,
    /// Warnings to show (first one in the title).
    pub messages: Vec<String>,
    /// The signs (or their parts) on the clock, for the timeline bar.
    pub spans: Vec<SignSpan>,
}

/// Loads (or reloads) the scene; `Err` is the message to show.
pub type Loader = Box<dyn FnMut() -> Result<Scene, String>>;

/// How the viewer starts.
pub struct Options {
    pub title: String,
    /// Files whose change on disk triggers a reload.
    pub watch: Vec<PathBuf>,
    pub size: (u32, u32),
    /// For automated tests: after this many presented frames, save the last one here as a
    /// PNG and quit.
    pub screenshot: Option<(PathBuf, u32)>,
    /// GPU (wgpu), CPU (softbuffer), or GPU with the CPU as fallback.
    pub renderer: Renderer,
    /// Start paused at this time (seconds) instead of playing from 0.
    pub paused_at: Option<f32>,
}

struct Orbit {
    target: Vec3,
    yaw: f32,
    pitch: f32,
    distance: f32,
    fov_y: f32,
}

impl Orbit {
    fn from_camera(c: &Camera) -> Self {
        let d = c.eye - c.target;
        let distance = d.length().max(0.1);
        Orbit {
            target: c.target,
            yaw: d.x.atan2(d.z),
            pitch: (d.y / distance).clamp(-1.0, 1.0).asin(),
            distance,
            fov_y: c.fov_y,
        }
    }

    fn camera(&self) -> Camera {
        let dir = Vec3::new(
            self.pitch.cos() * self.yaw.sin(),
            self.pitch.sin(),
            self.pitch.cos() * self.yaw.cos(),
        );
        Camera {
            eye: self.target + dir * self.distance,
            target: self.target,
            up: Vec3::Y,
            fov_y: self.fov_y,
        }
    }
}

struct App {
    loader: Loader,
    opts: Options,
    scene: Option<Scene>,
    error: Option<String>,
    window: Option<Arc<Window>>,
    surface: Option<softbuffer::Surface<Arc<Window>, Arc<Window>>>,
    gpu: Option<gpu::Gpu>,
    /// Which path draws, for the title.
    drawing_with: String,
    /// Counts successful loads: the GPU rebuilds its index buffer on a new scene.
    scene_id: u64,
    orbit: Option<Orbit>,
    t: f64,
    playing: bool,
    looping: bool,
    speed: f32,
    last: Instant,
    last_poll: Instant,
    stamps: Vec<Option<SystemTime>>,
    drag: Option<(MouseButton, (f64, f64))>,
    cursor: (f64, f64),
    raster: Raster,
    posed: Posed,
    frames: u32,
    exit_error: Option<String>,
    /// Warnings listed in full (otherwise one line with their count).
    show_warnings: bool,
    help: bool,
    /// The pointer is dragging on the timeline.
    scrubbing: bool,
    /// Movement start and end times of the loaded timeline (the bar's ticks).
    ticks: Vec<f32>,
}

fn stamps(paths: &[PathBuf]) -> Vec<Option<SystemTime>> {
    paths
        .iter()
        .map(|p| std::fs::metadata(p).and_then(|m| m.modified()).ok())
        .collect()
}

/// Camera preset `name` for `scene`, grown where the hands would leave it (a hand raised
/// above the head), as `gebaar render` frames a sign ([`render::Camera::keep_in_view`]).
fn framed(name: &str, scene: &Scene, aspect: f32) -> Option<Camera> {
    let cam = Camera::preset(name, &scene.avatar, aspect)?;
    let (sk, tl) = (&scene.avatar.skeleton, &scene.timeline);
    let fps = tl.pose_rate(30.0, render::DWELLING_POSES);
    let mut d = render::HandsDwelling::new(sk, 1.0 / fps);
    tl.each_world_pose(sk, fps, |w| d.push(w));
    Some(cam.keep_in_view(&d.finish(), aspect))
}

impl App {
    fn reload(&mut self) {
        match (self.loader)() {
            Ok(s) => {
                if self.orbit.is_none() {
                    let (w, h) = self.opts.size;
                    self.orbit =
                        framed("signing", &s, w as f32 / h as f32).map(|c| Orbit::from_camera(&c));
                }
                self.t = self.t.min(s.timeline.duration());
                self.ticks = ticks(&s.timeline);
                self.scene = Some(s);
                self.scene_id += 1;
                self.error = None;
            }
            Err(e) => self.error = Some(e),
        }
        self.update_title();
    }

    fn update_title(&self) {
        let Some(w) = &self.window else { return };
        let mut title = self.opts.title.clone();
        if let Some(s) = &self.scene {
            title.push_str(&format!(
                " — {:.2}/{:.2} s ×{} {}{}",
                self.t,
                s.timeline.duration(),
                self.speed,
                if self.playing { "playing" } else { "paused" },
                if self.looping { " loop" } else { "" }
            ));
            if let Some(m) = s.messages.first() {
                title.push_str(&format!(" — {} warning(s): {m}", s.messages.len()));
            }
        }
        if let Some(e) = &self.error {
            title.push_str(&format!(" — ERROR: {}", e.lines().next().unwrap_or("")));
        }
        title.push_str(&format!(" [{}]", self.drawing_with));
        w.set_title(&title);
    }

    fn preset(&mut self, name: &str) {
        if let (Some(s), Some(w)) = (&self.scene, &self.window) {
            let size = w.inner_size();
            if let Some(c) = framed(name, s, size.width as f32 / size.height.max(1) as f32) {
                self.orbit = Some(Orbit::from_camera(&c));
            }
        }
    }

    /// Advances the clock and poses the avatar: `None` when nothing is loaded.
    fn advance(&mut self) -> Option<Camera> {
        let now = Instant::now();
        let dt = (now - self.last).as_secs_f32().min(0.25);
        self.last = now;
        let (Some(s), Some(orbit)) = (&self.scene, &self.orbit) else {
            return None;
        };
        if self.playing {
            self.t += f64::from(dt * self.speed);
            let d = s.timeline.duration();
            if self.t > d {
                if self.looping && d > 0.0 {
                    self.t %= d;
                } else {
                    self.t = d;
                    self.playing = false;
                }
            }
        }
        let sk = &s.avatar.skeleton;
        let mut pose = sk.neutral_pose();
        s.timeline.sample(self.t, &mut pose);
        let mut world = vec![Affine3A::IDENTITY; sk.len()];
        sk.world_transforms(&pose, &mut world);
        self.posed.update(&s.avatar, &world);
        Some(orbit.camera())
    }

    /// Draws the HUD (and error panel) into `img`.
    fn hud(&self, img: &mut Image) {
        let empty: &[String] = &[];
        let (duration, spans, warnings) = match &self.scene {
            Some(s) => (
                s.timeline.duration(),
                s.spans.as_slice(),
                s.messages.as_slice(),
            ),
            None => (0.0, &[][..], empty),
        };
        hud::draw(
            img,
            &hud::Hud {
                t: self.t as f32,
                duration: duration as f32,
                playing: self.playing,
                speed: self.speed,
                looping: self.looping,
                spans,
                ticks: &self.ticks,
                warnings,
                warnings_open: self.show_warnings,
                help: self.help,
                error: self.error.as_deref(),
            },
        );
    }

    /// Moves the clock to the time under the pointer when it is on the timeline bar.
    fn scrub(&mut self, x: f64, y: f64, start: bool) -> bool {
        let (Some(w), Some(s)) = (&self.window, &self.scene) else {
            return false;
        };
        let size = w.inner_size();
        let at = hud::time_at(size.width, size.height, x, y, s.timeline.duration() as f32);
        match at {
            Some(t) if start || self.scrubbing => {
                self.t = f64::from(t);
                self.playing = false;
                self.scrubbing = true;
                self.update_title();
                true
            }
            _ => false,
        }
    }

    fn draw(&mut self) {
        let Some(window) = self.window.clone() else {
            return;
        };
        let size = window.inner_size();
        if size.width == 0 || size.height == 0 {
            return;
        }
        let camera = self.advance();
        let shot_due = self
            .opts
            .screenshot
            .as_ref()
            .is_some_and(|(_, after)| self.frames + 1 >= *after);
        let img = if self.gpu.is_some() {
            match self.draw_gpu((size.width, size.height), camera, shot_due) {
                Ok(img) => img,
                Err(e) => {
                    self.exit_error = Some(e);
                    self.window = None;
                    return;
                }
            }
        } else {
            self.draw_cpu((size.width, size.height), camera)
        };
        self.frames += 1;
        if let (Some((path, after)), Some(img)) = (&self.opts.screenshot, img) {
            if self.frames >= *after {
                if let Err(e) = render::write::png(path, &img) {
                    self.exit_error = Some(format!("cannot write {}: {e}", path.display()));
                }
                self.window = None;
            }
        }
    }

    /// The GPU path; returns the frame's pixels when `screenshot` asks for them.
    fn draw_gpu(
        &mut self,
        size: (u32, u32),
        camera: Option<Camera>,
        screenshot: bool,
    ) -> Result<Option<Image>, String> {
        let style = Style::default();
        // The HUD is drawn on transparent pixels and blended over the frame.
        let overlay = {
            let mut img = Image {
                width: size.0,
                height: size.1,
                rgba: vec![0; (size.0 * size.1 * 4) as usize],
            };
            self.hud(&mut img);
            Some(img)
        };
        let meshes = match &self.scene {
            Some(s) => self.posed.draw_list(&s.avatar),
            None => Vec::new(),
        };
        let input = gpu::FrameInput {
            meshes: &meshes,
            scene_id: self.scene_id,
            camera: camera.filter(|_| self.scene.is_some()),
            style: &style,
            overlay: overlay.as_ref(),
        };
        let gpu = self.gpu.as_mut().expect("the GPU path draws with a GPU");
        gpu.draw(size, &input, screenshot)
    }

    /// The CPU path: the CPU renderer's frame presented through softbuffer.
    fn draw_cpu(&mut self, size: (u32, u32), camera: Option<Camera>) -> Option<Image> {
        let (w, h) = (NonZeroU32::new(size.0)?, NonZeroU32::new(size.1)?);
        self.surface.as_mut()?.resize(w, h).ok()?;
        let mut img = Image::new(w.get(), h.get());
        match (&self.scene, camera) {
            (Some(s), Some(cam)) => {
                // Interactive: one sample per pixel.
                let style = Style {
                    supersample: 1,
                    ..Style::default()
                };
                let list = self.posed.draw_list(&s.avatar);
                self.raster.render(&list, &cam, &style, &mut img);
            }
            _ => {
                // Nothing loaded yet: a plain grey canvas under the error.
                for px in img.rgba.chunks_exact_mut(4) {
                    px.copy_from_slice(&[70, 70, 74, 255]);
                }
            }
        }
        self.hud(&mut img);
        let mut buf = self.surface.as_mut()?.buffer_mut().ok()?;
        for (dst, px) in buf.iter_mut().zip(img.rgba.chunks_exact(4)) {
            *dst = (px[0] as u32) << 16 | (px[1] as u32) << 8 | px[2] as u32;
        }
        buf.present().ok()?;
        Some(img)
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.window.is_some() {
            return;
        }
        let attrs = Window::default_attributes()
            .with_title(self.opts.title.clone())
            .with_inner_size(winit::dpi::PhysicalSize::new(
                self.opts.size.0,
                self.opts.size.1,
            ));
        let window = match event_loop.create_window(attrs) {
            Ok(w) => Arc::new(w),
            Err(e) => {
                self.exit_error = Some(format!("cannot open a window: {e}"));
                event_loop.exit();
                return;
            }
        };
        if self.opts.renderer != Renderer::Cpu {
            let software = self.opts.renderer == Renderer::Gpu;
            match gpu::Gpu::new(window.clone(), event_loop.owned_display_handle(), software) {
                Ok(g) => {
                    self.drawing_with = format!("GPU: {}", g.name);
                    self.gpu = Some(g);
                }
                Err(e) if self.opts.renderer == Renderer::Gpu => {
                    self.exit_error = Some(e);
                    event_loop.exit();
                    return;
                }
                Err(e) => {
                    eprintln!("gebaar view: {e}; drawing with the CPU renderer");
                }
            }
        }
        if self.gpu.is_none() {
            let surface = softbuffer::Context::new(window.clone())
                .and_then(|c| softbuffer::Surface::new(&c, window.clone()));
            match surface {
                Ok(s) => self.surface = Some(s),
                Err(e) => {
                    self.exit_error = Some(format!("cannot draw into the window: {e}"));
                    event_loop.exit();
                    return;
                }
            }
            self.drawing_with = "CPU".into();
        }
        self.window = Some(window);
        self.update_title();
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::RedrawRequested => {
                self.draw();
                if self.window.is_none() {
                    event_loop.exit();
                }
            }
            WindowEvent::MouseInput { state, button, .. } => {
                let pressed = state == ElementState::Pressed;
                if !pressed {
                    self.scrubbing = false;
                }
                if pressed
                    && button == MouseButton::Left
                    && self.scrub(self.cursor.0, self.cursor.1, true)
                {
                    self.drag = None;
                    return;
                }
                self.drag = pressed.then_some((button, self.cursor));
            }
            WindowEvent::CursorMoved { position, .. } => {
                let (x, y) = (position.x, position.y);
                if self.scrubbing {
                    self.cursor = (x, y);
                    let _ = self.scrub(x, y, false);
                    return;
                }
                if let (Some((button, (px, py))), Some(o)) = (self.drag, self.orbit.as_mut()) {
                    let (dx, dy) = ((x - px) as f32, (y - py) as f32);
                    match button {
                        MouseButton::Left => {
                            o.yaw -= dx * 0.01;
                            o.pitch = (o.pitch + dy * 0.01).clamp(-1.5, 1.5);
                        }
                        MouseButton::Right | MouseButton::Middle => {
                            let cam = o.camera();
                            let fwd = (cam.target - cam.eye).normalize();
                            let right = fwd.cross(Vec3::Y).normalize_or(Vec3::X);
                            let up = right.cross(fwd);
                            let k = o.distance * 0.0015;
                            o.target += (-right * dx + up * dy) * k;
                        }
                        _ => {}
                    }
                    self.drag = Some((button, (x, y)));
                }
                self.cursor = (x, y);
            }
            WindowEvent::MouseWheel { delta, .. } => {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
                };
                if let Some(o) = self.orbit.as_mut() {
                    o.distance = (o.distance * 0.9f32.powf(lines)).clamp(0.2, 50.0);
                }
            }
            WindowEvent::KeyboardInput { event, .. } if event.state == ElementState::Pressed => {
                let d = self.scene.as_ref().map_or(0.0, |s| s.timeline.duration());
                match event.logical_key.as_ref() {
                    Key::Named(NamedKey::Space) => {
                        if !self.playing && self.t >= d {
                            self.t = 0.0;
                        }
                        self.playing = !self.playing;
                    }
                    Key::Named(NamedKey::ArrowRight) => self.t = (self.t + 0.1).min(d),
                    Key::Named(NamedKey::ArrowLeft) => self.t = (self.t - 0.1).max(0.0),
                    Key::Named(NamedKey::Home) => self.t = 0.0,
                    Key::Named(NamedKey::Escape) => event_loop.exit(),
                    Key::Character(c) => match c {
                        "q" | "Q" => event_loop.exit(),
                        "l" | "L" => self.looping = !self.looping,
                        "+" | "=" => self.speed = (self.speed * 2.0).min(2.0),
                        "-" | "_" => self.speed = (self.speed / 2.0).max(0.25),
                        "r" | "R" => self.reload(),
                        "w" | "W" => self.show_warnings = !self.show_warnings,
                        "h" | "H" | "?" => self.help = !self.help,
                        "1" => self.preset("signing"),
                        "2" => self.preset("signing-3q"),
                        "3" => self.preset("front"),
                        "4" => self.preset("left"),
                        "5" => self.preset("right"),
                        "6" => self.preset("three-quarter"),
                        "7" => self.preset("top"),
                        _ => {}
                    },
                    _ => {}
                }
                self.update_title();
            }
            _ => {}
        }
    }

    fn about_to_wait(&mut self, _event_loop: &ActiveEventLoop) {
        if self.last_poll.elapsed().as_millis() >= 500 {
            self.last_poll = Instant::now();
            let now = stamps(&self.opts.watch);
            if now != self.stamps {
                self.stamps = now;
                self.reload();
            }
            self.update_title();
        }
        if let Some(w) = &self.window {
            w.request_redraw();
        }
    }
}

/// Writes the error (red panel, top) and the warnings (amber panel, bottom) into a frame.
pub fn overlay(img: &mut Image, error: Option<&str>, warnings: Option<&[String]>) {
    if let Some(e) = error {
        render::text::panel(
            img,
            render::text::Edge::Top,
            [150, 20, 20],
            [255, 255, 255],
            e,
            8,
        );
    }
    if let Some(w) = warnings.filter(|w| !w.is_empty()) {
        // Each warning's first line (FILE:LINE:COL: warning: message), at most three.
        let heads: Vec<&str> = w.iter().map(|m| m.lines().next().unwrap_or("")).collect();
        let text = if heads.len() > 3 {
            format!(
                "{}\n... and {} more warnings (W hides)",
                heads[..2].join("\n"),
                heads.len() - 2
            )
        } else {
            heads.join("\n")
        };
        render::text::panel(
            img,
            render::text::Edge::Bottom,
            [235, 180, 40],
            [20, 20, 20],
            &text,
            8,
        );
    }
}

/// Where joints start or stop moving, for the timeline bar.
fn ticks(tl: &Timeline) -> Vec<f32> {
    let mut t: Vec<f32> = tl
        .schedule()
        .iter()
        .flat_map(|s| [s.start as f32, s.end as f32])
        .collect();
    t.sort_by(f32::total_cmp);
    t.dedup_by(|a, b| (*a - *b).abs() < 0.02);
    t
}

/// Opens the viewer and runs until the window closes.  When the first load fails the
/// window still opens, shows the error and waits for the files to be fixed.  An error is
/// returned when no window can be opened (no display), or when the window closes without
/// anything having loaded (so scripts see the failure in the exit status).
pub fn run(mut loader: Loader, opts: Options) -> Result<(), String> {
    let (first, first_error) = match loader() {
        Ok(s) => (Some(s), None),
        Err(e) => (None, Some(e)),
    };
    let event_loop =
        EventLoop::new().map_err(|e| format!("cannot open a window: {e} (is DISPLAY set?)"))?;
    event_loop.set_control_flow(ControlFlow::Poll);
    let (w, h) = opts.size;
    let orbit = first
        .as_ref()
        .and_then(|f| framed("signing", f, w as f32 / h as f32))
        .map(|c| Orbit::from_camera(&c));
    let stamps_now = stamps(&opts.watch);
    let paused_at = opts.paused_at;
    let mut app = App {
        loader,
        opts,
        scene: first,
        error: first_error,
        window: None,
        surface: None,
        gpu: None,
        drawing_with: String::new(),
        scene_id: 0,
        orbit,
        t: f64::from(paused_at.unwrap_or(0.0).max(0.0)),
        playing: paused_at.is_none(),
        looping: true,
        speed: 1.0,
        last: Instant::now(),
        last_poll: Instant::now(),
        stamps: stamps_now,
        drag: None,
        cursor: (0.0, 0.0),
        raster: Raster::default(),
        posed: Posed::default(),
        frames: 0,
        exit_error: None,
        show_warnings: false,
        help: false,
        scrubbing: false,
        ticks: Vec::new(),
    };
    app.ticks = app
        .scene
        .as_ref()
        .map(|s| ticks(&s.timeline))
        .unwrap_or_default();
    event_loop
        .run_app(&mut app)
        .map_err(|e| format!("the window failed: {e}"))?;
    match (app.exit_error, app.scene, app.error) {
        (Some(e), _, _) => Err(e),
        (None, None, Some(e)) => Err(e),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_and_warnings_are_written_into_the_frame() {
        let blank = Image {
            width: 320,
            height: 240,
            rgba: vec![90; 320 * 240 * 4],
        };
        let mut img = blank.clone();
        overlay(&mut img, None, None);
        assert_eq!(img.rgba, blank.rgba);
        overlay(
            &mut img,
            Some("home.signstep.xml:3:7: error: no joint named `l_elbw`"),
            Some(&["a warning".to_string()]),
        );
        let px = |x: u32, y: u32| &img.rgba[((y * 320 + x) * 4) as usize..][..3];
        assert_eq!(px(0, 0), [150, 20, 20]);
        assert_eq!(px(0, 239), [235, 180, 40]);
        // Text pixels inside both panels; the middle of the frame untouched.
        assert!((0..20).any(|y| (0..320).any(|x| px(x, y) == [255, 255, 255])));
        assert!((220..240).any(|y| (0..320).any(|x| px(x, y) == [20, 20, 20])));
        assert_eq!(px(160, 120), [90, 90, 90]);
    }
}
