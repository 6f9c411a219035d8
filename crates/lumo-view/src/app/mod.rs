//! The winit application: one window, its wgpu surface, lumo-gpu's
//! [`Renderer`] and [`Display`](lumo_gpu::display::Display), and egui.
//!
//! A frame ([`frame`]): finished environment loads are uploaded; the panel
//! runs ([`crate::ui`]) and edits the [`ViewerState`]; the state's changes
//! go to the renderer (a refusal is undone and reported); the renderer adds
//! a frame to its running mean if the estimator wants one (accumulating:
//! until the target sample count; single mc: once per change, every frame
//! being the same image); the display pass tone maps the mean into an
//! Rgba8Unorm texture (sRGB-encoded values, as egui's user textures are);
//! egui draws the panel and that texture onto the surface. When nothing
//! changes and nothing accumulates, the loop waits for input instead of
//! spinning.
//!
//! - [`gfx`]: the window, surface, device, renderer and egui, made once
//!   the event loop runs, and the egui pass;
//! - [`frame`]: one window frame (the redraw) and the hand-over of the
//!   state's changes to the renderer;
//! - [`script`]: scripted runs and the benchmark, driving the same loop —
//!   a given number of renderer frames, optionally an environment loaded
//!   part way (through the panel's path), optionally every estimator timed;
//! - [`capture`]: screenshots of the image and captures of the window;
//! - [`export`]: the panel's bake for an engine, started and followed.

mod capture;
mod export;
mod frame;
mod gfx;
mod script;
#[cfg(target_arch = "wasm32")]
mod web;

#[cfg(target_arch = "wasm32")]
pub use web::{ask_export, give_file, run_web};

use crate::config::{Report, ViewConfig};
use crate::shading::ShadingData;
use crate::state::ViewerState;
use crate::ui::FrameInfo;
use gfx::Gfx;
use lumo_app::device::Adapter;
use lumo_core::environment::Environment;
use lumo_core::scene::Scene;
use lumo_gpu::environment::GpuEnvironment;
use lumo_gpu::renderer::Renderer;
use lumo_gpu::{GpuContext, GpuError};
use script::ScriptRun;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use web_time::Instant;
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow};
use winit::window::WindowId;

/// Open the window and run until it closes (or the script ends).
#[cfg(not(target_arch = "wasm32"))]
pub fn run(config: ViewConfig) -> Result<Report, String> {
    // The first environment loads before the window opens: a bad one on
    // the command line is the command's error, not a blank window.
    let mut app = App::load(config)?;
    let event_loop = winit::event_loop::EventLoop::new().map_err(|e| {
        format!("cannot open a window: {e} (no display: set DISPLAY or WAYLAND_DISPLAY, or run under Xvfb)")
    })?;
    event_loop
        .run_app(&mut app)
        .map_err(|e| format!("window event loop: {e}"))?;
    app.finish()
}

struct App {
    state: ViewerState,
    adapter: Adapter,
    /// The lumo-core environment and the estimators' data made from it.
    shade: ShadingData,
    /// The renderer's estimator must be brought in line with the settings.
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
    /// Screenshots and (desktop) bakes for an engine go here.
    screenshot_dir: PathBuf,
    /// A bake for an engine under way.
    export: Option<crate::export::Export>,
    /// The script is done: the next window frame is its last.
    finishing: bool,
    /// The window was closed or destroyed: no more frames.
    closed: bool,
    /// In a browser page: the canvas, the device on its way, the page's
    /// progress attributes.
    #[cfg(target_arch = "wasm32")]
    web: Option<web::Web>,
}

impl App {
    /// The app with its first environment loaded (replaced texels a
    /// warning in the log): what the window and the page both start from.
    fn load(config: ViewConfig) -> Result<App, String> {
        let loaded = lumo_app::environment::load(&config.scene.environment)?;
        let source = config.scene.environment.source.clone();
        let mut app = App::new(config, loaded.env);
        if loaded.bad_texels > 0 {
            app.state.push(
                crate::state::Level::Warning,
                lumo_app::environment::bad_texels_message(&source, loaded.bad_texels),
            );
        }
        Ok(app)
    }

    fn new(config: ViewConfig, environment: Environment) -> App {
        let mut state = ViewerState::new(config.scene, config.settings);
        state.follow_viewport = config.follow_viewport;
        state.selected = config.select.filter(|&i| i < state.scene.spheres.len());
        App {
            state,
            adapter: config.adapter,
            shade: ShadingData::new(environment),
            shading_dirty: true,
            drawn_brdf: lumo_core::brdf::BrdfModel::default(),
            auto_samples: config.auto_samples,
            gfx: None,
            fatal: None,
            script: config.script.map(ScriptRun::new),
            info: FrameInfo::default(),
            last_present: None,
            last_stats: None,
            display_dirty: true,
            shown: None,
            next_repaint: None,
            gpu_errors: Arc::new(Mutex::new(Vec::new())),
            report: Report::default(),
            screenshot_dir: std::env::current_dir().unwrap_or_else(|_| PathBuf::from(".")),
            export: None,
            finishing: false,
            closed: false,
            #[cfg(target_arch = "wasm32")]
            web: None,
        }
    }

    #[cfg(not(target_arch = "wasm32"))]
    fn finish(mut self) -> Result<Report, String> {
        if let Some(e) = self.fatal.take() {
            return Err(e);
        }
        if self.script.is_some() && !self.script_done() {
            return Err("the window closed before the scripted run finished".into());
        }
        self.report.errors = self.state.errors().map(str::to_string).collect();
        self.report.gpu_errors = self.gpu_errors.lock().map(|v| v.clone()).unwrap_or_default();
        if let Some(g) = &self.gfx {
            self.report.frames = g.renderer.frames();
            self.report.samples_per_pixel = g.renderer.samples_per_pixel();
        }
        Ok(self.report)
    }
}

/// A renderer for `scene` under `genv` with `settings`' options, counting
/// fragment invocations if asked.
fn new_renderer(
    ctx: &GpuContext,
    scene: &Scene,
    genv: &GpuEnvironment,
    settings: &crate::settings::ViewSettings,
) -> Result<Renderer, GpuError> {
    if settings.count_overdraw {
        Renderer::new_counting(ctx, scene, genv, settings.render_options())
    } else {
        Renderer::new(ctx, scene, genv, settings.render_options())
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gfx.is_some() || self.fatal.is_some() {
            return;
        }
        #[cfg(target_arch = "wasm32")]
        self.web_resumed(event_loop);
        #[cfg(not(target_arch = "wasm32"))]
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
        #[cfg(target_arch = "wasm32")]
        self.web_poll();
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
        #[cfg(target_arch = "wasm32")]
        self.web_poll();
        if self.closed {
            return;
        }
        let Some(g) = self.gfx.as_ref() else { return };
        let busy = self.script.is_some()
            || self.state.loading().is_some()
            || self.shade.baking()
            || self.export.is_some()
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
