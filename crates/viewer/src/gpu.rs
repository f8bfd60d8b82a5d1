//! The viewer's GPU path (wgpu): the posed avatar's triangles drawn with 4× multisampling
//! and the CPU renderer's lighting (`avatar.wgsl`), the background gradient, and the error
//! and warning panels as an overlay texture.  Vertices are posed on the CPU
//! (`render::Posed`: rigid segments and linear-blend skins, tens of microseconds) and
//! uploaded each frame; the index buffer is built once per loaded scene.
//!
//! Any failure to find an adapter or to set up the surface is returned as a message, and
//! the viewer falls back to presenting the CPU renderer's frames.

use render::{Camera, DrawMesh, Image, Style};
use std::sync::{Arc, Mutex};
use winit::window::Window;

const SAMPLES: u32 = 4;
const DEPTH: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Vertex {
    position: [f32; 3],
    normal: [f32; 3],
    colour: [f32; 3],
    material: [f32; 2],
    /// Texture coordinates, and the texture's place in the atlas (x, y, width, height in
    /// texels; width 0: untextured).
    uv: [f32; 2],
    rect: [f32; 4],
}

/// Every texture of the scene packed into one image (rows of textures, left to right).
struct Atlas {
    scene: u64,
    view: wgpu::TextureView,
    /// Texture (by address in the draw list's avatar) → its rectangle.
    rects: Vec<(*const avatar::Texture, [f32; 4])>,
}

/// Places textures in rows no wider than `width`: (x, y) of each, and the atlas size.
fn pack(sizes: &[(u32, u32)], width: u32) -> (Vec<(u32, u32)>, (u32, u32)) {
    let (mut x, mut y, mut row_h, mut w_used) = (0u32, 0u32, 0u32, 1u32);
    let mut at = Vec::with_capacity(sizes.len());
    for &(w, h) in sizes {
        if x > 0 && x + w > width {
            x = 0;
            y += row_h + 1;
            row_h = 0;
        }
        at.push((x, y));
        x += w + 1;
        row_h = row_h.max(h);
        w_used = w_used.max(x);
    }
    (at, (w_used.max(1), (y + row_h).max(1)))
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Uniforms {
    view_proj: [[f32; 4]; 4],
    light_dir: [[f32; 4]; 3],
    light_half: [[f32; 4]; 3],
    toward_viewer: [f32; 4],
    bg_top: [f32; 4],
    bg_bottom: [f32; 4],
}

/// Index ranges of one scene: single-sided triangles (back faces culled), then
/// double-sided ones.
struct Geometry {
    index: wgpu::Buffer,
    vertex: wgpu::Buffer,
    vertices: usize,
    culled: u32,
    both: u32,
}

pub(crate) struct Gpu {
    /// Kept to make the surface again when it is lost.
    instance: wgpu::Instance,
    window: Arc<Window>,
    /// The format the frame is drawn in (the surface's, as sRGB).
    view_format: wgpu::TextureFormat,
    surface: wgpu::Surface<'static>,
    /// The last texture was suboptimal: configure the surface before the next frame.
    reconfigure: bool,
    device: wgpu::Device,
    queue: wgpu::Queue,
    config: wgpu::SurfaceConfiguration,
    /// The adapter, for the title ("llvmpipe", a GPU's name).
    pub name: String,
    layout: wgpu::BindGroupLayout,
    pipelines: Pipelines,
    /// The pipelines again for the off-screen screenshot target (RGBA, sRGB).
    shot_pipelines: Pipelines,
    uniforms: wgpu::Buffer,
    targets: Option<Targets>,
    geometry: Option<(u64, Geometry)>,
    atlas: Option<Atlas>,
    staging: Vec<Vertex>,
    failure: Arc<Mutex<Option<String>>>,
}

struct Pipelines {
    culled: wgpu::RenderPipeline,
    both: wgpu::RenderPipeline,
    background: wgpu::RenderPipeline,
    overlay: wgpu::RenderPipeline,
}

/// Size-dependent resources: multisampled colour and depth, the overlay texture.
struct Targets {
    size: (u32, u32),
    msaa: wgpu::TextureView,
    depth: wgpu::TextureView,
    overlay: wgpu::Texture,
    bind: wgpu::BindGroup,
}

/// One frame to draw.
pub(crate) struct FrameInput<'a> {
    pub meshes: &'a [DrawMesh<'a>],
    /// Changes whenever the scene (and so the triangle lists) changes.
    pub scene_id: u64,
    pub camera: Option<Camera>,
    pub style: &'a Style,
    /// The overlay: error and warning panels on transparent pixels (`None`: nothing).
    pub overlay: Option<&'a Image>,
}

impl Gpu {
    /// Sets up wgpu on `window`.  `WGPU_BACKEND` (vulkan, gl) and `WGPU_ADAPTER_NAME` pick
    /// the backend and adapter, as in every wgpu program.
    /// Without `software`, an adapter that is itself a CPU rasteriser (Mesa's lavapipe or
    /// llvmpipe) is refused: Gebaar's own CPU renderer draws the same picture faster
    /// (measured: 117 against 26 frames per second at 800×600 on two cores).
    pub(crate) fn new(
        window: Arc<Window>,
        display: winit::event_loop::OwnedDisplayHandle,
        software: bool,
    ) -> Result<Gpu, String> {
        let desc = wgpu::InstanceDescriptor::new_with_display_handle(Box::new(display)).with_env();
        let instance = wgpu::Instance::new(desc);
        let size = window.inner_size();
        let surface = instance
            .create_surface(window.clone())
            .map_err(|e| format!("no GPU surface for the window: {e}"))?;
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface: Some(&surface),
            ..Default::default()
        }))
        .map_err(|e| format!("no GPU adapter: {e}"))?;
        let info = adapter.get_info();
        if info.device_type == wgpu::DeviceType::Cpu && !software {
            return Err(format!(
                "the only GPU adapter is a software one ({}), slower than the CPU renderer",
                info.name
            ));
        }
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("gebaar viewer"),
            required_limits:
                wgpu::Limits::downlevel_webgl2_defaults().using_resolution(adapter.limits()),
            ..Default::default()
        }))
        .map_err(|e| format!("cannot open the GPU device ({}): {e}", info.name))?;
        // wgpu's default for an uncaptured error is a panic: keep the first one instead,
        // and end the viewer with it as an error message.
        let failure: Arc<Mutex<Option<String>>> = Arc::default();
        let sink = failure.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            let mut f = sink.lock().unwrap_or_else(|p| p.into_inner());
            f.get_or_insert_with(|| format!("the GPU reported an error: {e}"));
        }));
        let mut config = surface
            .get_default_config(&adapter, size.width.max(1), size.height.max(1))
            .ok_or_else(|| format!("the GPU ({}) cannot present to this window", info.name))?;
        // An sRGB view of the surface: the shaders write linear colour, as the CPU renderer
        // computes it.  Where the surface has no sRGB format, its plain format is viewed
        // as sRGB.
        let caps = surface.get_capabilities(&adapter);
        if let Some(f) = caps.formats.iter().find(|f| f.is_srgb()) {
            config.format = *f;
        }
        let view_format = config.format.add_srgb_suffix();
        if view_format != config.format {
            config.view_formats.push(view_format);
        }
        config.present_mode = wgpu::PresentMode::AutoVsync;
        surface.configure(&device, &config);

        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("avatar.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("avatar.wgsl").into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("frame"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: false },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: false },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
            ],
        });
        let pipelines = Pipelines::new(&device, &shader, &layout, view_format);
        let shot_pipelines = Pipelines::new(
            &device,
            &shader,
            &layout,
            wgpu::TextureFormat::Rgba8UnormSrgb,
        );
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("uniforms"),
            size: std::mem::size_of::<Uniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Ok(Gpu {
            instance,
            window,
            view_format,
            surface,
            reconfigure: false,
            device,
            queue,
            config,
            name: format!("{} ({:?})", info.name, info.backend),
            layout,
            pipelines,
            shot_pipelines,
            uniforms,
            targets: None,
            geometry: None,
            atlas: None,
            staging: Vec::new(),
            failure,
        })
    }

    /// Draws a frame into the window; with `screenshot`, draws it again off-screen and
    /// returns its pixels.
    pub(crate) fn draw(
        &mut self,
        size: (u32, u32),
        input: &FrameInput<'_>,
        screenshot: bool,
    ) -> Result<Option<Image>, String> {
        let (w, h) = (size.0.max(1), size.1.max(1));
        if (self.config.width, self.config.height) != (w, h) || self.reconfigure {
            self.config.width = w;
            self.config.height = h;
            self.surface.configure(&self.device, &self.config);
            self.reconfigure = false;
        }
        self.prepare(w, h, input);
        if let Some(frame) = self.acquire()? {
            let view = frame.texture.create_view(&wgpu::TextureViewDescriptor {
                format: Some(self.view_format),
                ..Default::default()
            });
            let mut enc = self.device.create_command_encoder(&Default::default());
            let msaa = &self.targets.as_ref().expect("targets were made").msaa;
            self.pass(&mut enc, (msaa, &view), &self.pipelines, input);
            self.queue.submit([enc.finish()]);
            self.queue.present(frame);
        }
        self.check()?;
        if !screenshot {
            return Ok(None);
        }
        // Off-screen, so a screenshot does not wait for a window that is hidden or whose
        // surface is busy.
        let img = self.screenshot(w, h, input)?;
        self.check()?;
        Ok(Some(img))
    }

    /// The window's next texture, or `None` when there is none this time (timeout,
    /// occluded, or the surface was reconfigured or made again).
    fn acquire(&mut self) -> Result<Option<wgpu::SurfaceTexture>, String> {
        Ok(match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(f) => Some(f),
            wgpu::CurrentSurfaceTexture::Suboptimal(f) => {
                // Draw this one; configure again before the next.
                self.reconfigure = true;
                Some(f)
            }
            wgpu::CurrentSurfaceTexture::Timeout | wgpu::CurrentSurfaceTexture::Occluded => None,
            wgpu::CurrentSurfaceTexture::Outdated => {
                self.surface.configure(&self.device, &self.config);
                None
            }
            wgpu::CurrentSurfaceTexture::Lost => {
                self.surface = self
                    .instance
                    .create_surface(self.window.clone())
                    .map_err(|e| {
                        format!("the GPU surface was lost and cannot be made again: {e}")
                    })?;
                self.surface.configure(&self.device, &self.config);
                None
            }
            wgpu::CurrentSurfaceTexture::Validation => {
                return Err("the GPU surface failed validation".into())
            }
        })
    }

    /// The first error the GPU reported, if any.
    fn check(&self) -> Result<(), String> {
        match self
            .failure
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .take()
        {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    /// Uploads the uniforms, the posed vertices, the index buffer (new scene) and the
    /// overlay, and (re)creates the size-dependent targets.
    /// Packs the scene's textures into the atlas when the scene is new.
    fn atlas_for(&mut self, input: &FrameInput<'_>) {
        if self
            .atlas
            .as_ref()
            .is_some_and(|a| a.scene == input.scene_id)
        {
            return;
        }
        let mut textures: Vec<&avatar::Texture> = Vec::new();
        for m in input.meshes {
            if let (Some(t), Some(_)) = (m.texture, m.uvs) {
                if !textures.iter().any(|x| std::ptr::eq(*x, t)) {
                    textures.push(t);
                }
            }
        }
        let max = self.device.limits().max_texture_dimension_2d;
        let sizes: Vec<(u32, u32)> = textures.iter().map(|t| (t.width, t.height)).collect();
        let widest = sizes.iter().map(|s| s.0).max().unwrap_or(1);
        let (at, (aw, ah)) = pack(&sizes, widest.max(2048).min(max));
        let mut rects = Vec::new();
        let (aw, ah) = (aw.min(max), ah.min(max));
        let texture = self.texture(
            "atlas",
            (aw, ah),
            wgpu::TextureFormat::Rgba8UnormSrgb,
            1,
            wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        );
        for (t, &(x, y)) in textures.iter().zip(&at) {
            // Textures that do not fit the largest texture the device takes stay plain.
            if x + t.width > aw
                || y + t.height > ah
                || t.rgba.len() < (t.width * t.height * 4) as usize
            {
                continue;
            }
            self.queue.write_texture(
                wgpu::TexelCopyTextureInfo {
                    texture: &texture,
                    mip_level: 0,
                    origin: wgpu::Origin3d { x, y, z: 0 },
                    aspect: wgpu::TextureAspect::All,
                },
                &t.rgba,
                wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(t.width * 4),
                    rows_per_image: Some(t.height),
                },
                wgpu::Extent3d {
                    width: t.width,
                    height: t.height,
                    depth_or_array_layers: 1,
                },
            );
            rects.push((
                *t as *const avatar::Texture,
                [x as f32, y as f32, t.width as f32, t.height as f32],
            ));
        }
        self.atlas = Some(Atlas {
            scene: input.scene_id,
            view: texture.create_view(&Default::default()),
            rects,
        });
        // The frame's bind group names the atlas: make it again.
        self.targets = None;
    }

    fn prepare(&mut self, w: u32, h: u32, input: &FrameInput<'_>) {
        self.atlas_for(input);
        if self.targets.as_ref().map(|t| t.size) != Some((w, h)) {
            self.targets = Some(self.targets_for(w, h));
        }
        let targets = self.targets.as_ref().expect("targets were just made");
        let lights = input.camera.map(|c| render::camera_lights(&c));
        let vp = input
            .camera
            .map(|c| c.projection(w as f32 / h as f32) * c.view())
            .unwrap_or_default();
        let bg = |c: [u8; 3]| {
            let l = c.map(render::srgb_to_linear);
            [l[0], l[1], l[2], 1.0]
        };
        let (dirs, halves, toward) = match lights {
            Some(l) => (
                l.lights.map(|(d, _, i)| [d.x, d.y, d.z, i]),
                l.lights.map(|(_, hv, _)| [hv.x, hv.y, hv.z, 0.0]),
                [
                    l.toward_viewer.x,
                    l.toward_viewer.y,
                    l.toward_viewer.z,
                    l.ambient,
                ],
            ),
            None => ([[0.0; 4]; 3], [[0.0; 4]; 3], [0.0, 0.0, 1.0, 0.0]),
        };
        let u = Uniforms {
            view_proj: vp.to_cols_array_2d(),
            light_dir: dirs,
            light_half: halves,
            toward_viewer: toward,
            bg_top: bg(input.style.background_top),
            bg_bottom: bg(input.style.background_bottom),
        };
        self.queue
            .write_buffer(&self.uniforms, 0, bytemuck::bytes_of(&u));
        if let Some(img) = input.overlay {
            if (img.width, img.height) == (w, h) {
                self.queue.write_texture(
                    targets.overlay.as_image_copy(),
                    &img.rgba,
                    wgpu::TexelCopyBufferLayout {
                        offset: 0,
                        bytes_per_row: Some(w * 4),
                        rows_per_image: Some(h),
                    },
                    wgpu::Extent3d {
                        width: w,
                        height: h,
                        depth_or_array_layers: 1,
                    },
                );
            }
        }
        // Vertices: single-sided meshes first, then double-sided ones, in draw-list order.
        self.staging.clear();
        let order = || {
            let single = input.meshes.iter().filter(|m| !m.double_sided);
            single.chain(input.meshes.iter().filter(|m| m.double_sided))
        };
        let rects = self
            .atlas
            .as_ref()
            .map(|a| a.rects.as_slice())
            .unwrap_or(&[]);
        for m in order() {
            let spec = 0.04 + m.specular;
            let exponent = 4.0 + m.shininess * 96.0;
            let rect = m
                .texture
                .and_then(|t| rects.iter().find(|(p, _)| std::ptr::eq(*p, t)))
                .filter(|_| m.uvs.is_some())
                .map_or([0.0; 4], |(_, r)| *r);
            for (i, (p, n)) in m.positions.iter().zip(m.normals).enumerate() {
                // Vertex colours are given like material colours (sRGB-ish): square to
                // linear, as the CPU renderer does.
                let colour = m.colors.map_or(m.colour, |c| c[i].map(|x| x * x));
                let uv = m.uvs.and_then(|u| u.get(i)).copied().unwrap_or([0.0; 2]);
                self.staging.push(Vertex {
                    position: p.to_array(),
                    normal: n.to_array(),
                    colour,
                    material: [spec, exponent],
                    uv,
                    rect,
                });
            }
        }
        let rebuild = match &self.geometry {
            Some((id, g)) => *id != input.scene_id || g.vertices != self.staging.len(),
            None => true,
        };
        if rebuild {
            let mut indices: Vec<u32> = Vec::new();
            let mut base = 0u32;
            let mut culled = 0;
            for (k, m) in order().enumerate() {
                if k == input.meshes.iter().filter(|m| !m.double_sided).count() {
                    culled = indices.len() as u32;
                }
                indices.extend(m.triangles.iter().flatten().map(|i| base + i));
                base += m.positions.len() as u32;
            }
            if input.meshes.iter().all(|m| !m.double_sided) {
                culled = indices.len() as u32;
            }
            let both = indices.len() as u32 - culled;
            let index = self.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("indices"),
                size: (indices.len().max(1) * 4) as u64,
                usage: wgpu::BufferUsages::INDEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            if !indices.is_empty() {
                self.queue
                    .write_buffer(&index, 0, bytemuck::cast_slice(&indices));
            }
            let vertex = self.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("vertices"),
                size: (self.staging.len().max(1) * std::mem::size_of::<Vertex>()) as u64,
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            self.geometry = Some((
                input.scene_id,
                Geometry {
                    index,
                    vertex,
                    vertices: self.staging.len(),
                    culled,
                    both,
                },
            ));
        }
        if let Some((_, g)) = &self.geometry {
            if !self.staging.is_empty() {
                self.queue
                    .write_buffer(&g.vertex, 0, bytemuck::cast_slice(&self.staging));
            }
        }
    }

    fn texture(
        &self,
        label: &str,
        (w, h): (u32, u32),
        format: wgpu::TextureFormat,
        samples: u32,
        usage: wgpu::TextureUsages,
    ) -> wgpu::Texture {
        self.device.create_texture(&wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: samples,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage,
            view_formats: &[],
        })
    }

    fn targets_for(&self, w: u32, h: u32) -> Targets {
        let texture =
            |label, format, samples, usage| self.texture(label, (w, h), format, samples, usage);
        let msaa = texture(
            "msaa",
            self.view_format,
            SAMPLES,
            wgpu::TextureUsages::RENDER_ATTACHMENT,
        );
        let depth = texture(
            "depth",
            DEPTH,
            SAMPLES,
            wgpu::TextureUsages::RENDER_ATTACHMENT,
        );
        let overlay = texture(
            "overlay",
            wgpu::TextureFormat::Rgba8UnormSrgb,
            1,
            wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        );
        let placeholder = texture(
            "no atlas",
            wgpu::TextureFormat::Rgba8UnormSrgb,
            1,
            wgpu::TextureUsages::TEXTURE_BINDING,
        )
        .create_view(&Default::default());
        let bind = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("frame"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: self.uniforms.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(
                        &overlay.create_view(&Default::default()),
                    ),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::TextureView(match &self.atlas {
                        Some(a) => &a.view,
                        None => &placeholder,
                    }),
                },
            ],
        });
        Targets {
            size: (w, h),
            msaa: msaa.create_view(&Default::default()),
            depth: depth.create_view(&Default::default()),
            overlay,
            bind,
        }
    }

    /// Background, avatar and overlay drawn into `msaa` and resolved into `target`.
    fn pass(
        &self,
        enc: &mut wgpu::CommandEncoder,
        (msaa, target): (&wgpu::TextureView, &wgpu::TextureView),
        pipelines: &Pipelines,
        input: &FrameInput<'_>,
    ) {
        let Some(t) = &self.targets else { return };
        let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("frame"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: msaa,
                depth_slice: None,
                resolve_target: Some(target),
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: wgpu::StoreOp::Discard,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &t.depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        self.record(&mut pass, pipelines, &t.bind, input);
    }

    fn record(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        p: &Pipelines,
        bind: &wgpu::BindGroup,
        input: &FrameInput<'_>,
    ) {
        pass.set_bind_group(0, bind, &[]);
        pass.set_pipeline(&p.background);
        pass.draw(0..3, 0..1);
        if let (Some((_, g)), Some(_)) = (&self.geometry, input.camera) {
            pass.set_vertex_buffer(0, g.vertex.slice(..));
            pass.set_index_buffer(g.index.slice(..), wgpu::IndexFormat::Uint32);
            if g.culled > 0 {
                pass.set_pipeline(&p.culled);
                pass.draw_indexed(0..g.culled, 0, 0..1);
            }
            if g.both > 0 {
                pass.set_pipeline(&p.both);
                pass.draw_indexed(g.culled..g.culled + g.both, 0, 0..1);
            }
        }
        if input.overlay.is_some() {
            pass.set_pipeline(&p.overlay);
            pass.draw(0..3, 0..1);
        }
    }

    /// The same frame drawn again into an RGBA texture and read back (the screenshot
    /// target has its own format, so its own multisampled buffer and pipelines).
    fn screenshot(&mut self, w: u32, h: u32, input: &FrameInput<'_>) -> Result<Image, String> {
        let rgba = wgpu::TextureFormat::Rgba8UnormSrgb;
        let texture = self.texture(
            "screenshot",
            (w, h),
            rgba,
            1,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        );
        let view = texture.create_view(&Default::default());
        let msaa = self
            .texture(
                "screenshot msaa",
                (w, h),
                rgba,
                SAMPLES,
                wgpu::TextureUsages::RENDER_ATTACHMENT,
            )
            .create_view(&Default::default());
        let row = (w * 4).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT)
            * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let buffer = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("screenshot read-back"),
            size: (row * h) as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let mut enc = self.device.create_command_encoder(&Default::default());
        self.pass(&mut enc, (&msaa, &view), &self.shot_pipelines, input);
        enc.copy_texture_to_buffer(
            texture.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(row),
                    rows_per_image: Some(h),
                },
            },
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
        self.queue.submit([enc.finish()]);
        let slice = buffer.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| format!("the GPU did not finish the screenshot: {e}"))?;
        rx.recv()
            .map_err(|e| format!("screenshot read-back: {e}"))?
            .map_err(|e| format!("screenshot read-back: {e}"))?;
        let data = slice
            .get_mapped_range()
            .map_err(|e| format!("screenshot read-back: {e}"))?;
        let mut img = Image::new(w, h);
        for y in 0..h as usize {
            let src = &data[y * row as usize..][..w as usize * 4];
            img.rgba[y * w as usize * 4..][..w as usize * 4].copy_from_slice(src);
        }
        Ok(img)
    }
}

impl Pipelines {
    fn new(
        device: &wgpu::Device,
        shader: &wgpu::ShaderModule,
        layout: &wgpu::BindGroupLayout,
        format: wgpu::TextureFormat,
    ) -> Pipelines {
        let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("frame"),
            bind_group_layouts: &[Some(layout)],
            immediate_size: 0,
        });
        let attributes = wgpu::vertex_attr_array![
            0 => Float32x3, 1 => Float32x3, 2 => Float32x3, 3 => Float32x2, 4 => Float32x2,
            5 => Float32x4
        ];
        let vertex_layout = wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<Vertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &attributes,
        };
        let make = |label,
                    vs: &str,
                    fs: &str,
                    buffers: &[Option<wgpu::VertexBufferLayout<'_>>],
                    cull: Option<wgpu::Face>,
                    depth_write: bool,
                    blend: Option<wgpu::BlendState>| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&pl),
                vertex: wgpu::VertexState {
                    module: shader,
                    entry_point: Some(vs),
                    compilation_options: Default::default(),
                    buffers,
                },
                primitive: wgpu::PrimitiveState {
                    topology: wgpu::PrimitiveTopology::TriangleList,
                    front_face: wgpu::FrontFace::Ccw,
                    cull_mode: cull,
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH,
                    depth_write_enabled: Some(depth_write),
                    depth_compare: Some(if depth_write {
                        wgpu::CompareFunction::Less
                    } else {
                        wgpu::CompareFunction::Always
                    }),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: wgpu::MultisampleState {
                    count: SAMPLES,
                    ..Default::default()
                },
                fragment: Some(wgpu::FragmentState {
                    module: shader,
                    entry_point: Some(fs),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format,
                        blend,
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        Pipelines {
            culled: make(
                "avatar",
                "vs_avatar",
                "fs_avatar",
                &[Some(vertex_layout.clone())],
                Some(wgpu::Face::Back),
                true,
                None,
            ),
            both: make(
                "avatar, double-sided",
                "vs_avatar",
                "fs_avatar",
                &[Some(vertex_layout)],
                None,
                true,
                None,
            ),
            background: make(
                "background",
                "vs_background",
                "fs_background",
                &[],
                None,
                false,
                None,
            ),
            overlay: make(
                "overlay",
                "vs_overlay",
                "fs_overlay",
                &[],
                None,
                false,
                Some(wgpu::BlendState::ALPHA_BLENDING),
            ),
        }
    }
}

/// Whether the GPU path should be tried: `Auto` tries it and falls back to the CPU.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Renderer {
    Auto,
    Gpu,
    Cpu,
}

impl std::str::FromStr for Renderer {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "auto" => Ok(Renderer::Auto),
            "gpu" => Ok(Renderer::Gpu),
            "cpu" => Ok(Renderer::Cpu),
            _ => Err(format!(
                "unknown renderer `{s}` (expected auto, gpu or cpu)"
            )),
        }
    }
}
