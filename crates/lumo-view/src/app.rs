//! The winit application: one window, its wgpu surface, lumo-gpu's
//! [`Renderer`] and [`Display`], and egui.
//!
//! A frame: finished environment loads are uploaded; the panel runs
//! ([`crate::ui`]) and edits the [`ViewerState`]; the state's changes go to
//! the renderer (a refusal is undone and reported); the renderer adds a
//! frame to its running mean if the mode wants one (progressive: until the
//! target sample count; mc: once per change, every frame being the same
//! image); the display pass tone maps the mean into an Rgba8Unorm texture
//! (sRGB-encoded values, as egui's user textures are); egui draws the panel
//! and that texture onto the surface. When nothing changes and nothing
//! accumulates, the loop waits for input instead of spinning.
//!
//! A scripted run ([`Script`]) drives the same loop: it draws a given
//! number of renderer frames, optionally loads an environment part way
//! (through the panel's path), optionally times every mode (the
//! benchmark), writes the screenshot (and a capture of the whole window)
//! and closes the window.

use crate::envload;
use crate::screenshot::{self, ShotKind};
use crate::settings::{ViewMode, ViewSettings};
use crate::shading::ShadingData;
use crate::state::ViewerState;
use crate::ui::{self, FrameInfo, UiOutput};
use lumo_core::environment::Environment;
use lumo_core::scene::{EnvSource, Scene};
use lumo_gpu::display::Display;
use lumo_gpu::environment::GpuEnvironment;
use lumo_gpu::renderer::Renderer;
use lumo_gpu::{DevicePreference, GpuContext, GpuError};
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use winit::application::ApplicationHandler;
use winit::dpi::PhysicalSize;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::window::{Window, WindowId};

/// The tone-mapped image egui shows: egui's user textures hold
/// sRGB-encoded values in a plain Rgba8Unorm texture.
const VIEW_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
/// Panel width plus its frame, physical pixels at scale 1, for sizing the window.
const PANEL_PX: u32 = 340;
/// How often the panel's GPU statistics are read back (each read waits
/// for the GPU, so not every frame).
const STATS_INTERVAL: Duration = Duration::from_millis(250);
/// Samples per lobe per frame on a software adapter when none were asked
/// for: lavapipe draws 1280×720 at 64 + 64 in seconds, which no window can
/// be driven at; 8 + 8 keeps a frame near a second there (a hardware GPU
/// keeps the settings', 64 + 64).
pub const SOFTWARE_SAMPLES_PER_FRAME: u32 = 8;
/// Benchmark frames drawn before the clock starts (pipeline warm-up).
const BENCH_WARMUP: u32 = 3;

/// What to run.
pub struct ViewConfig {
    /// The scene (its environment spec names the initial environment).
    pub scene: Scene,
    pub settings: ViewSettings,
    /// Render at the window's image-area size instead of the scene's.
    pub follow_viewport: bool,
    pub device: DevicePreference,
    /// A sphere selected from the start (its material in the panel).
    pub select: Option<usize>,
    /// The sample counts were not given: on a software adapter, start at
    /// [`SOFTWARE_SAMPLES_PER_FRAME`] per lobe instead of the settings'.
    pub auto_samples: bool,
    pub script: Option<Script>,
}

/// A scripted run: the real window, driven without input, then closed.
#[derive(Clone, Debug, Default)]
pub struct Script {
    /// Renderer frames to draw (per mode when benchmarking).
    pub frames: u32,
    /// The rendered image after the run (.png tone mapped, .exr linear).
    pub screenshot: Option<PathBuf>,
    /// The whole window (panel included) as a PNG.
    pub capture_window: Option<PathBuf>,
    /// After this many frames, load this environment through the panel's path.
    pub load: Option<(u32, EnvSource)>,
    /// Time `frames` frames in every mode the GPU renderer draws.
    pub bench: bool,
}

/// One mode's benchmark.
#[derive(Clone, Debug, PartialEq)]
pub struct BenchResult {
    pub mode: ViewMode,
    pub width: u32,
    pub height: u32,
    pub frames: u32,
    pub seconds: f64,
    pub samples_per_frame: u32,
    /// GPU time of the last frame, where timestamp queries exist.
    pub gpu_ms: Option<f64>,
    pub overdraw: Option<f64>,
}

impl BenchResult {
    pub fn fps(&self) -> f64 {
        self.frames as f64 / self.seconds.max(1e-9)
    }
}

/// What a run did.
#[derive(Clone, Debug, Default)]
pub struct Report {
    pub adapter: String,
    pub present_mode: String,
    /// Errors shown in the panel (a failed load among them).
    pub errors: Vec<String>,
    /// Errors the GPU reported outside any request (validation errors).
    pub gpu_errors: Vec<String>,
    pub frames: u32,
    pub samples_per_pixel: u64,
    pub bench: Vec<BenchResult>,
}

/// Open the window and run until it closes (or the script ends).
pub fn run(config: ViewConfig) -> Result<Report, String> {
    // The first environment loads before the window opens: a bad one on
    // the command line is the command's error, not a blank window.
    let (environment, bad) = envload::load(&config.scene.environment)?;
    let event_loop = EventLoop::new().map_err(|e| {
        format!("cannot open a window: {e} (no display: set DISPLAY or WAYLAND_DISPLAY, or run under Xvfb)")
    })?;
    let mut app = App::new(config, environment);
    if bad > 0 {
        app.state.push(
            crate::state::Level::Warning,
            format!("{bad} texel(s) with NaN, Inf or negative values set to 0"),
        );
    }
    event_loop
        .run_app(&mut app)
        .map_err(|e| format!("window event loop: {e}"))?;
    app.finish()
}

/// GPU and window resources, made once the event loop runs.
struct Gfx {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    surface_config: wgpu::SurfaceConfiguration,
    ctx: GpuContext,
    renderer: Renderer,
    /// The renderer counts fragment invocations per pixel.
    counting: bool,
    genv: GpuEnvironment,
    display: Display,
    view: ViewTexture,
    egui_ctx: egui::Context,
    egui_state: egui_winit::State,
    egui_renderer: egui_wgpu::Renderer,
    /// The last frame's egui output, for a window capture.
    last_paint: Option<(Vec<egui::ClippedPrimitive>, egui_wgpu::ScreenDescriptor)>,
    /// egui textures to free once the next frame has been painted.
    pending_free: Vec<egui::TextureId>,
}

/// The tone-mapped image as an egui texture.
struct ViewTexture {
    _texture: wgpu::Texture,
    view: wgpu::TextureView,
    id: egui::TextureId,
    size: (u32, u32),
}

impl ViewTexture {
    fn create(device: &wgpu::Device, size: (u32, u32)) -> (wgpu::Texture, wgpu::TextureView) {
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("lumo view image"),
            size: wgpu::Extent3d {
                width: size.0.max(1),
                height: size.1.max(1),
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: VIEW_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        (texture, view)
    }
}

/// Progress of a scripted run.
struct ScriptRun {
    script: Script,
    /// Renderer frames drawn by this run.
    drawn: u32,
    bench: Option<BenchRun>,
}

struct BenchRun {
    modes: Vec<ViewMode>,
    index: usize,
    in_mode: u32,
    start: Option<Instant>,
}

struct App {
    state: ViewerState,
    device: DevicePreference,
    /// The lumo-core environment and the estimators' data made from it.
    shade: ShadingData,
    /// The renderer's shading must be brought in line with the mode.
    shading_dirty: bool,
    /// The BRDF model the renderer last drew (the IBL's DFG tables follow it).
    drawn_brdf: lumo_core::brdf::BrdfModel,
    auto_samples: bool,
    gfx: Option<Gfx>,
    fatal: Option<String>,
    script: Option<ScriptRun>,
    info: FrameInfo,
    last_present: Option<Instant>,
    last_stats: Option<Instant>,
    /// The display texture is stale (a new frame, exposure or tone map).
    display_dirty: bool,
    /// Display settings the texture was last drawn with.
    shown: Option<(f32, lumo_core::tonemap::Tonemap)>,
    next_repaint: Option<Instant>,
    gpu_errors: Arc<Mutex<Vec<String>>>,
    report: Report,
    screenshot_dir: PathBuf,
    /// The script is done: the next window frame is its last.
    finishing: bool,
    /// The window was closed or destroyed: no more frames.
    closed: bool,
}

impl App {
    fn new(config: ViewConfig, environment: Environment) -> App {
        let mut state = ViewerState::new(config.scene, config.settings);
        state.follow_viewport = config.follow_viewport;
        state.selected = config.select.filter(|&i| i < state.scene.spheres.len());
        let script = config.script.map(|script| ScriptRun {
            bench: script.bench.then(|| BenchRun {
                modes: ViewMode::ALL.to_vec(),
                index: 0,
                in_mode: 0,
                start: None,
            }),
            script,
            drawn: 0,
        });
        App {
            state,
            device: config.device,
            shade: ShadingData::new(environment),
            shading_dirty: true,
            drawn_brdf: lumo_core::brdf::BrdfModel::default(),
            auto_samples: config.auto_samples,
            gfx: None,
            fatal: None,
            script,
            info: FrameInfo::default(),
            last_present: None,
            last_stats: None,
            display_dirty: true,
            shown: None,
            next_repaint: None,
            gpu_errors: Arc::new(Mutex::new(Vec::new())),
            report: Report::default(),
            screenshot_dir: std::env::current_dir().unwrap_or_else(|_| PathBuf::from(".")),
            finishing: false,
            closed: false,
        }
    }

    fn finish(mut self) -> Result<Report, String> {
        if let Some(e) = self.fatal.take() {
            return Err(e);
        }
        if let Some(s) = &self.script {
            if !self.script_done(s) {
                return Err("the window closed before the scripted run finished".into());
            }
        }
        self.report.errors = self.state.errors().map(str::to_string).collect();
        self.report.gpu_errors = self.gpu_errors.lock().map(|v| v.clone()).unwrap_or_default();
        if let Some(g) = &self.gfx {
            self.report.frames = g.renderer.frames();
            self.report.samples_per_pixel = g.renderer.samples_per_pixel();
        }
        Ok(self.report)
    }

    fn script_done(&self, s: &ScriptRun) -> bool {
        match &s.bench {
            Some(b) => b.index >= b.modes.len(),
            None => {
                s.script.load.is_none()
                    && self.state.loading().is_none()
                    && self
                        .gfx
                        .as_ref()
                        .is_some_and(|g| g.renderer.frames() >= s.script.frames)
            }
        }
    }

    /// Window, surface, device, renderer, display and egui.
    fn init(&mut self, event_loop: &ActiveEventLoop) -> Result<Gfx, String> {
        let (w, h) = (self.state.scene.width as u32, self.state.scene.height as u32);
        let mut size = PhysicalSize::new(w + PANEL_PX, h);
        if self.script.is_none() {
            // An interactive window fits the screen; the image scales to it.
            if let Some(m) = event_loop.primary_monitor() {
                let max = m.size();
                size.width = size.width.min(max.width * 9 / 10).max(640);
                size.height = size.height.min(max.height * 9 / 10).max(400);
            }
        }
        let window = Arc::new(
            event_loop
                .create_window(
                    Window::default_attributes()
                        .with_title("lumo view")
                        .with_inner_size(size),
                )
                .map_err(|e| format!("cannot open a window: {e}"))?,
        );
        let instance = GpuContext::instance(Some(Box::new(event_loop.owned_display_handle())));
        let surface = instance
            .create_surface(window.clone())
            .map_err(|e| GpuError::Surface(e.to_string()).to_string())?;
        let ctx = GpuContext::for_surface(instance, &surface, self.device).map_err(|e| e.to_string())?;
        // A validation error would otherwise abort the process: log it
        // (and fail a scripted run) instead.
        let errors = self.gpu_errors.clone();
        ctx.device.on_uncaptured_error(Arc::new(move |e| {
            eprintln!("lumo view: GPU error: {e}");
            if let Ok(mut v) = errors.lock() {
                v.push(e.to_string());
            }
        }));
        let caps = surface.get_capabilities(&ctx.adapter);
        // egui blends in sRGB-encoded values: a plain (non-sRGB) format.
        let format = caps
            .formats
            .iter()
            .copied()
            .find(|f| !f.is_srgb())
            .or(caps.formats.first().copied())
            .ok_or_else(|| GpuError::Surface("the surface offers no formats".into()).to_string())?;
        // Scripted runs and benchmarks draw as fast as they can; the
        // interactive window waits for vertical blank.
        let present_mode = if self.script.is_some() {
            [wgpu::PresentMode::Immediate, wgpu::PresentMode::Mailbox]
                .into_iter()
                .find(|m| caps.present_modes.contains(m))
                .unwrap_or(wgpu::PresentMode::Fifo)
        } else {
            wgpu::PresentMode::Fifo
        };
        let inner = window.inner_size();
        let surface_config = wgpu::SurfaceConfiguration {
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            format,
            width: inner.width.max(1),
            height: inner.height.max(1),
            present_mode,
            desired_maximum_frame_latency: 2,
            alpha_mode: caps
                .alpha_modes
                .first()
                .copied()
                .unwrap_or(wgpu::CompositeAlphaMode::Auto),
            view_formats: vec![],
            // The display pass encodes sRGB itself: an SDR sRGB surface.
            color_space: wgpu::SurfaceColorSpace::Auto,
        };
        surface.configure(&ctx.device, &surface_config);
        if self.auto_samples && ctx.is_software() {
            let mut s = self.state.settings;
            s.mc.diffuse_samples = SOFTWARE_SAMPLES_PER_FRAME;
            s.mc.specular_samples = SOFTWARE_SAMPLES_PER_FRAME;
            self.state.set_initial_settings(s);
            self.state.info(format!(
                "software adapter: {n} + {n} samples per pixel per frame (raise them in the panel)",
                n = SOFTWARE_SAMPLES_PER_FRAME
            ));
        }
        let genv = GpuEnvironment::upload(&ctx, self.shade.environment());
        let counting = self.state.settings.count_overdraw;
        let renderer =
            new_renderer(&ctx, &self.state.scene, &genv, &self.state.settings).map_err(|e| format!("{e}"))?;
        self.drawn_brdf = self.state.scene.brdf;
        let display = Display::new(&ctx, VIEW_FORMAT).map_err(|e| e.to_string())?;
        let egui_ctx = egui::Context::default();
        egui_ctx.set_fonts(crate::fonts::definitions());
        let egui_state = egui_winit::State::new(
            egui_ctx.clone(),
            egui::ViewportId::ROOT,
            &*window,
            Some(window.scale_factor() as f32),
            None,
            Some(ctx.device.limits().max_texture_dimension_2d as usize),
        );
        let mut egui_renderer = egui_wgpu::Renderer::new(&ctx.device, format, egui_wgpu::RendererOptions::default());
        let vsize = renderer.size();
        let (texture, view) = ViewTexture::create(&ctx.device, vsize);
        let id = egui_renderer.register_native_texture(&ctx.device, &view, wgpu::FilterMode::Linear);
        self.info.adapter = ctx.describe();
        self.report.adapter = ctx.describe();
        self.report.present_mode = format!("{present_mode:?}");
        self.state.info(format!(
            "rendering on {} ({}x{} window, {format:?}, {present_mode:?})",
            ctx.describe(),
            inner.width,
            inner.height
        ));
        Ok(Gfx {
            window,
            surface,
            surface_config,
            ctx,
            renderer,
            counting,
            genv,
            display,
            view: ViewTexture {
                _texture: texture,
                view,
                id,
                size: vsize,
            },
            egui_ctx,
            egui_state,
            egui_renderer,
            last_paint: None,
            pending_free: Vec::new(),
        })
    }

    /// Send the state's changes to the renderer; refusals are undone.
    fn apply_changes(&mut self) {
        let wait = self.script.is_some();
        let Some(g) = self.gfx.as_mut() else { return };
        let st = &mut self.state;
        if self.shade.poll_bake(false) {
            self.shading_dirty = true;
        }
        if st.changes.env_params {
            g.genv.rotation_deg = st.scene.environment.rotation_deg;
            g.genv.intensity = st.scene.environment.intensity;
            g.renderer.set_environment(&g.ctx, &g.genv);
            st.changes.env_params = false;
            // The prefiltered IBL carries its own rotation and intensity.
            self.shading_dirty |= st.settings.mode == ViewMode::Prefiltered;
            self.display_dirty = true;
        }
        if st.changes.options && st.settings.count_overdraw != g.counting {
            // Counting is a property of the renderer's pipelines: a new one.
            match new_renderer(&g.ctx, &st.scene, &g.genv, &st.settings) {
                Ok(r) => {
                    g.renderer = r;
                    g.counting = st.settings.count_overdraw;
                    self.shade.renderer_replaced();
                    self.shading_dirty = true;
                }
                Err(e) => st.settings_refused(&e.to_string()),
            }
        }
        if st.changes.options {
            let result = g
                .renderer
                .set_options(&g.ctx, st.settings.render_options())
                .map_err(|e| e.to_string())
                .and_then(|()| self.shade.sync(&g.ctx, &mut g.renderer, &st.scene, &st.settings, wait));
            match result {
                Ok(_) => st.settings_accepted(),
                Err(e) => {
                    st.settings_refused(&e);
                    // Back to what was drawn before; it was drawable then.
                    let _ = g.renderer.set_options(&g.ctx, st.settings.render_options());
                    let _ = self.shade.sync(&g.ctx, &mut g.renderer, &st.scene, &st.settings, wait);
                }
            }
            self.shading_dirty = false;
            self.display_dirty = true;
        }
        if st.changes.scene {
            match g.renderer.set_scene(&g.ctx, &st.scene) {
                Ok(()) => st.scene_accepted(),
                Err(e) => {
                    st.scene_refused(&e.to_string());
                    if st.changes.scene {
                        // The undone scene with the kept camera.
                        match g.renderer.set_scene(&g.ctx, &st.scene) {
                            Ok(()) => st.scene_accepted(),
                            Err(e) => st.scene_refused(&e.to_string()),
                        }
                    }
                }
            }
            if st.scene.brdf != self.drawn_brdf {
                self.drawn_brdf = st.scene.brdf;
                self.shading_dirty |= st.settings.mode == ViewMode::Prefiltered;
            }
            self.display_dirty = true;
        }
        if self.shading_dirty {
            self.shading_dirty = false;
            if let Err(e) = self.shade.sync(&g.ctx, &mut g.renderer, &st.scene, &st.settings, wait) {
                // Nothing is refused here that was drawable before but for
                // a new environment too large for the mode: fall back to mc.
                st.error(format!("{e}; showing the mc estimator"));
                st.settings.mode = ViewMode::Mc;
                st.settings_changed();
            }
            self.display_dirty = true;
        }
        let size = g.renderer.size();
        if size != g.view.size {
            let (texture, view) = ViewTexture::create(&g.ctx.device, size);
            g.egui_renderer.update_egui_texture_from_wgpu_texture(
                &g.ctx.device,
                &view,
                wgpu::FilterMode::Linear,
                g.view.id,
            );
            g.view = ViewTexture {
                _texture: texture,
                view,
                id: g.view.id,
                size,
            };
            self.display_dirty = true;
        }
    }

    fn upload_loaded(&mut self) {
        let scripted = self.script.is_some();
        let loaded = if scripted {
            // A scripted run is deterministic: it waits for the load.
            self.state.wait_environment()
        } else {
            self.state.poll_environment()
        };
        let (Some(l), Some(g)) = (loaded, self.gfx.as_mut()) else {
            return;
        };
        let mut genv = GpuEnvironment::upload(&g.ctx, &l.environment);
        genv.rotation_deg = self.state.scene.environment.rotation_deg;
        genv.intensity = self.state.scene.environment.intensity;
        g.renderer.set_environment(&g.ctx, &genv);
        g.genv = genv;
        self.shade.set_environment(l.environment);
        self.shading_dirty = true;
        self.display_dirty = true;
    }

    /// One window frame.
    fn redraw(&mut self, event_loop: &ActiveEventLoop) {
        self.upload_loaded();
        self.bench_step_begin();
        let Some(g) = self.gfx.as_mut() else { return };
        // The panel.
        self.info.frames = g.renderer.frames();
        self.info.spp = g.renderer.samples_per_pixel();
        self.info.render_size = g.renderer.size();
        self.info.baking = self.shade.baking();
        let raw = g.egui_state.take_egui_input(&g.window);
        let info = self.info.clone();
        let view_id = g.view.id;
        let state = &mut self.state;
        let mut ui_out = UiOutput::default();
        let mut full = g.egui_ctx.run_ui(raw, |ui| {
            ui_out = ui::show(ui, state, &info, Some(view_id));
        });
        g.egui_state
            .handle_platform_output(&g.window, std::mem::take(&mut full.platform_output));
        // egui's texture changes are applied now, whether or not this
        // frame reaches the screen (its font atlas must not be lost).
        for (id, deltas) in full.textures_delta.set.drain() {
            for delta in &deltas {
                g.egui_renderer.update_texture(&g.ctx.device, &g.ctx.queue, id, delta);
            }
        }
        g.pending_free.extend(full.textures_delta.free.drain());
        self.next_repaint = full
            .viewport_output
            .get(&egui::ViewportId::ROOT)
            .map(|v| v.repaint_delay)
            .filter(|d| *d < Duration::from_secs(3600))
            .map(|d| Instant::now() + d);
        if ui_out.restart {
            g.renderer.reset();
        }
        if self.state.follow_viewport && self.script.is_none() {
            if let Some((w, h)) = ui_out.viewport_px {
                self.state.set_size(w, h);
            }
        }
        self.apply_changes();
        let Some(g) = self.gfx.as_mut() else { return };

        // Acquire the surface first: a frame that cannot be shown is not drawn.
        let frame = match g.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(f) => f,
            wgpu::CurrentSurfaceTexture::Suboptimal(f) => {
                g.surface.configure(&g.ctx.device, &g.surface_config);
                f
            }
            wgpu::CurrentSurfaceTexture::Timeout | wgpu::CurrentSurfaceTexture::Occluded => {
                g.window.request_redraw();
                return;
            }
            wgpu::CurrentSurfaceTexture::Outdated => {
                g.surface.configure(&g.ctx.device, &g.surface_config);
                g.window.request_redraw();
                return;
            }
            wgpu::CurrentSurfaceTexture::Lost => {
                match g.ctx.instance.create_surface(g.window.clone()) {
                    Ok(s) => {
                        s.configure(&g.ctx.device, &g.surface_config);
                        g.surface = s;
                    }
                    Err(e) => self.state.error(format!("window surface lost: {e}")),
                }
                g.window.request_redraw();
                return;
            }
            wgpu::CurrentSurfaceTexture::Validation => {
                self.state.error("window surface: validation error acquiring a frame");
                return;
            }
        };
        let target = frame.texture.create_view(&wgpu::TextureViewDescriptor::default());
        let mut encoder = g.ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("lumo view frame"),
        });
        // A scripted run draws exactly its frames (then one more window
        // frame without a new image, so the panel shows the final counts).
        let draw = match &self.script {
            Some(s) => match &s.bench {
                Some(b) => b.index < b.modes.len(),
                None => !s.script_finished_frames(&g.renderer),
            },
            None => self
                .state
                .settings
                .wants_frame(g.renderer.frames(), g.renderer.samples_per_pixel()),
        };
        if draw {
            g.renderer.encode_frame(&g.ctx, &mut encoder);
            self.display_dirty = true;
        }
        let display = (
            self.state.settings.exposure.radiance_scale(),
            self.state.settings.tonemap,
        );
        if self.display_dirty || self.shown != Some(display) {
            g.display.encode(
                &g.ctx,
                &mut encoder,
                g.renderer.output_view(),
                &g.view.view,
                display.0,
                display.1,
            );
            self.display_dirty = false;
            self.shown = Some(display);
        }
        // egui onto the surface.
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [g.surface_config.width, g.surface_config.height],
            pixels_per_point: full.pixels_per_point,
        };
        let jobs = g.egui_ctx.tessellate(full.shapes, full.pixels_per_point);
        let extra = g
            .egui_renderer
            .update_buffers(&g.ctx.device, &g.ctx.queue, &mut encoder, &jobs, &screen);
        {
            let mut pass = encoder
                .begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("lumo view egui"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view: &target,
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Clear(wgpu::Color {
                                r: 0.02,
                                g: 0.02,
                                b: 0.02,
                                a: 1.0,
                            }),
                            store: wgpu::StoreOp::Store,
                        },
                    })],
                    depth_stencil_attachment: None,
                    timestamp_writes: None,
                    occlusion_query_set: None,
                    multiview_mask: None,
                })
                .forget_lifetime();
            g.egui_renderer.render(&mut pass, &jobs, &screen);
        }
        g.ctx
            .queue
            .submit(extra.into_iter().chain(std::iter::once(encoder.finish())));
        g.window.pre_present_notify();
        g.ctx.queue.present(frame);
        for id in g.pending_free.drain(..) {
            g.egui_renderer.free_texture(&id);
        }
        g.last_paint = Some((jobs, screen));

        // Book-keeping after the frame.
        let now = Instant::now();
        if draw {
            if let Some(prev) = self.last_present {
                let ms = (now - prev).as_secs_f64() * 1e3;
                self.info.frame_ms = Some(match self.info.frame_ms {
                    Some(avg) if self.info.accumulating => avg * 0.9 + ms * 0.1,
                    _ => ms,
                });
            }
            self.last_present = Some(now);
            // Reading the statistics waits for the GPU: never inside a
            // benchmark's timed frames.
            let benchmarking = self.script.as_ref().is_some_and(|s| s.bench.is_some());
            if !benchmarking && self.last_stats.is_none_or(|t| now - t >= STATS_INTERVAL) {
                self.info.stats = g.renderer.stats(&g.ctx);
                self.last_stats = Some(now);
            }
        } else {
            self.last_present = None;
        }
        self.info.accumulating = draw;
        self.info.frames = g.renderer.frames();
        self.info.spp = g.renderer.samples_per_pixel();
        self.info.render_size = g.renderer.size();
        if let Some(kind) = ui_out.screenshot {
            let path = screenshot::next_free_path(&self.screenshot_dir, kind);
            self.write_screenshot(&path, kind);
        }
        self.pull_gpu_errors();
        if draw {
            self.script_step();
        } else if self.finishing {
            self.finish_script(event_loop);
        }
    }

    fn pull_gpu_errors(&mut self) {
        let new: Vec<String> = match self.gpu_errors.lock() {
            Ok(v) => v.iter().skip(self.report.gpu_errors.len()).cloned().collect(),
            Err(_) => Vec::new(),
        };
        for e in new {
            self.report.gpu_errors.push(e.clone());
            self.state.push(crate::state::Level::Error, format!("GPU: {e}"));
        }
    }

    fn write_screenshot(&mut self, path: &std::path::Path, kind: ShotKind) -> bool {
        let Some(g) = self.gfx.as_ref() else { return false };
        let result = g
            .renderer
            .read_image(&g.ctx)
            .map_err(|e| e.to_string())
            .and_then(|img| {
                screenshot::write(
                    &g.ctx,
                    path,
                    kind,
                    &img,
                    self.state.settings.exposure.radiance_scale(),
                    self.state.settings.tonemap,
                )
            });
        match result {
            Ok(()) => {
                self.state.info(format!(
                    "wrote {} ({} spp)",
                    path.display(),
                    g.renderer.samples_per_pixel()
                ));
                self.info.last_screenshot = Some(path.display().to_string());
                true
            }
            Err(e) => {
                self.state.error(format!("screenshot: {e}"));
                false
            }
        }
    }

    /// The whole window as the last frame drew it, as a PNG.
    fn capture_window(&mut self, path: &std::path::Path) -> Result<(), String> {
        let Some(g) = self.gfx.as_mut() else {
            return Err("no window".into());
        };
        let Some((jobs, screen)) = g.last_paint.as_ref() else {
            return Err("nothing drawn yet".into());
        };
        let (w, h) = (screen.size_in_pixels[0], screen.size_in_pixels[1]);
        let format = g.surface_config.format;
        let device = &g.ctx.device;
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("lumo view window capture"),
            size: wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("lumo view capture"),
        });
        let extra = g
            .egui_renderer
            .update_buffers(device, &g.ctx.queue, &mut encoder, jobs, screen);
        {
            let mut pass = encoder
                .begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("lumo view capture egui"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view: &view,
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Clear(wgpu::Color {
                                r: 0.02,
                                g: 0.02,
                                b: 0.02,
                                a: 1.0,
                            }),
                            store: wgpu::StoreOp::Store,
                        },
                    })],
                    depth_stencil_attachment: None,
                    timestamp_writes: None,
                    occlusion_query_set: None,
                    multiview_mask: None,
                })
                .forget_lifetime();
            g.egui_renderer.render(&mut pass, jobs, screen);
        }
        let bpp = format.block_copy_size(None).unwrap_or(4);
        if bpp != 4 {
            return Err(format!("cannot capture a {format:?} surface"));
        }
        let row = (w * 4).div_ceil(256) * 256;
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("lumo view capture readback"),
            size: row as u64 * h as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        encoder.copy_texture_to_buffer(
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
        g.ctx
            .queue
            .submit(extra.into_iter().chain(std::iter::once(encoder.finish())));
        let bytes = read_buffer(&g.ctx, &buffer)?;
        let bgra = matches!(
            format,
            wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb
        );
        let mut rgb = Vec::with_capacity((w * h * 3) as usize);
        for y in 0..h as usize {
            let line = &bytes[y * row as usize..][..w as usize * 4];
            for px in line.chunks_exact(4) {
                if bgra {
                    rgb.extend_from_slice(&[px[2], px[1], px[0]]);
                } else {
                    rgb.extend_from_slice(&px[..3]);
                }
            }
        }
        lumo_io::png::write_png_srgb8(path, w as usize, h as usize, &rgb).map_err(|e| e.to_string())
    }

    /// Before the panel runs: a benchmark switches modes here.
    fn bench_step_begin(&mut self) {
        let Some(b) = self.script.as_mut().and_then(|s| s.bench.as_mut()) else {
            return;
        };
        if b.index < b.modes.len()
            && b.in_mode == 0
            && b.start.is_none()
            && self.state.settings.mode != b.modes[b.index]
        {
            self.state.settings.mode = b.modes[b.index];
            self.state.settings_changed();
        }
    }

    /// After a renderer frame of a scripted run.
    fn script_step(&mut self) {
        let Some(s) = self.script.as_mut() else { return };
        s.drawn += 1;
        if let Some((at, _)) = &s.script.load {
            if s.drawn >= *at {
                if let Some((_, source)) = s.script.load.take() {
                    self.state.request_environment(source);
                }
            }
        }
        let frames = s.script.frames.max(1);
        if let Some(b) = s.bench.as_mut() {
            b.in_mode += 1;
            if b.in_mode == BENCH_WARMUP {
                if let Some(g) = self.gfx.as_ref() {
                    wait_idle(&g.ctx);
                }
                b.start = Some(Instant::now());
            } else if b.in_mode == BENCH_WARMUP + frames {
                let Some(g) = self.gfx.as_mut() else { return };
                wait_idle(&g.ctx);
                let seconds = b.start.map_or(0.0, |t| t.elapsed().as_secs_f64());
                let stats = g.renderer.stats(&g.ctx);
                let (width, height) = g.renderer.size();
                let mc = self.state.settings.mc;
                self.report.bench.push(BenchResult {
                    mode: b.modes[b.index],
                    width,
                    height,
                    frames,
                    seconds,
                    samples_per_frame: mc.diffuse_samples + mc.specular_samples,
                    gpu_ms: stats.gpu_ms,
                    overdraw: stats.overdraw,
                });
                self.info.stats = stats;
                b.index += 1;
                b.in_mode = 0;
                b.start = None;
            }
        }
        let done = match &self.script {
            Some(s) => self.script_done(s),
            None => false,
        };
        if done {
            self.finishing = true;
        }
    }

    fn finish_script(&mut self, event_loop: &ActiveEventLoop) {
        let (shot, capture) = match &self.script {
            Some(s) => (s.script.screenshot.clone(), s.script.capture_window.clone()),
            None => (None, None),
        };
        if let Some(path) = shot {
            match ShotKind::of_path(&path) {
                Ok(kind) => {
                    if !self.write_screenshot(&path, kind) {
                        self.fatal = Some(self.state.banner.clone().unwrap_or_else(|| "screenshot failed".into()));
                    }
                }
                Err(e) => self.fatal = Some(e),
            }
        }
        if let Some(path) = capture {
            match self.capture_window(&path) {
                Ok(()) => self.state.info(format!("wrote {} (window)", path.display())),
                Err(e) => self.fatal = Some(format!("{}: window capture: {e}", path.display())),
            }
        }
        event_loop.exit();
    }
}

impl ScriptRun {
    /// Whether the renderer has drawn the frames a (non-benchmark) script asks for.
    fn script_finished_frames(&self, renderer: &Renderer) -> bool {
        self.script.load.is_none() && renderer.frames() >= self.script.frames
    }
}

/// A renderer for `scene` under `genv` with `settings`' options, counting
/// fragment invocations if asked.
fn new_renderer(
    ctx: &GpuContext,
    scene: &Scene,
    genv: &GpuEnvironment,
    settings: &ViewSettings,
) -> Result<Renderer, GpuError> {
    if settings.count_overdraw {
        Renderer::new_counting(ctx, scene, genv, settings.render_options())
    } else {
        Renderer::new(ctx, scene, genv, settings.render_options())
    }
}

fn wait_idle(ctx: &GpuContext) {
    // A failed wait only makes a timing less exact.
    let _ = ctx.device.poll(wgpu::PollType::wait_indefinitely());
}

/// Map a MAP_READ buffer and copy it out (waits for the GPU).
fn read_buffer(ctx: &GpuContext, buf: &wgpu::Buffer) -> Result<Vec<u8>, String> {
    let (tx, rx) = std::sync::mpsc::channel();
    buf.map_async(wgpu::MapMode::Read, .., move |r| {
        let _ = tx.send(r);
    });
    ctx.device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| e.to_string())?;
    rx.recv()
        .map_err(|e| e.to_string())?
        .map_err(|e| format!("map a readback buffer: {e}"))?;
    let out = buf
        .get_mapped_range(..)
        .map(|d| d.to_vec())
        .map_err(|e| format!("read a mapped buffer: {e:?}"));
    buf.unmap();
    out
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gfx.is_some() || self.fatal.is_some() {
            return;
        }
        match self.init(event_loop) {
            Ok(g) => {
                g.window.request_redraw();
                self.gfx = Some(g);
            }
            Err(e) => {
                // Nothing can be drawn without a device: say why and close.
                self.fatal = Some(e);
                event_loop.exit();
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        if matches!(event, WindowEvent::Destroyed) {
            // Destroyed from outside (not closed): nothing may touch it now.
            self.closed = true;
            event_loop.exit();
        }
        if self.closed {
            return;
        }
        let Some(g) = self.gfx.as_mut() else { return };
        let response = g.egui_state.on_window_event(&g.window, &event);
        if response.repaint {
            g.window.request_redraw();
        }
        match event {
            WindowEvent::CloseRequested => {
                self.closed = true;
                event_loop.exit();
            }
            // A minimised window reports 0 × 0, which no surface takes.
            WindowEvent::Resized(size) if size.width > 0 && size.height > 0 => {
                g.surface_config.width = size.width;
                g.surface_config.height = size.height;
                g.surface.configure(&g.ctx.device, &g.surface_config);
                g.window.request_redraw();
            }
            WindowEvent::DroppedFile(path) => {
                self.state.dropped_file(path);
                g.window.request_redraw();
            }
            WindowEvent::RedrawRequested => self.redraw(event_loop),
            _ => {}
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        if self.closed {
            return;
        }
        let Some(g) = self.gfx.as_ref() else { return };
        let busy = self.script.is_some()
            || self.state.loading().is_some()
            || self.shade.baking()
            || self.shading_dirty
            || self.state.changes.any()
            || self
                .state
                .settings
                .wants_frame(g.renderer.frames(), g.renderer.samples_per_pixel());
        if busy {
            event_loop.set_control_flow(ControlFlow::Poll);
            g.window.request_redraw();
        } else if let Some(t) = self.next_repaint {
            if t <= Instant::now() {
                g.window.request_redraw();
                event_loop.set_control_flow(ControlFlow::Wait);
            } else {
                event_loop.set_control_flow(ControlFlow::WaitUntil(t));
            }
        } else {
            event_loop.set_control_flow(ControlFlow::Wait);
        }
    }
}
