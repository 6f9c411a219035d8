//! The window and everything drawn into it, made once the event loop runs:
//! the winit window, its wgpu surface and a device that can present to it
//! (on the adapter `--adapter` asks for), the renderer and the display
//! pass, egui's context, input state and renderer — and the egui pass that
//! both the window's frames and the window capture draw.

use super::{new_renderer, App};
use crate::config::SOFTWARE_SAMPLES_PER_FRAME;
use lumo_gpu::display::Display;
use lumo_gpu::environment::GpuEnvironment;
use lumo_gpu::renderer::Renderer;
use lumo_gpu::{GpuContext, GpuError};
use std::sync::Arc;
use winit::dpi::PhysicalSize;
#[cfg(not(target_arch = "wasm32"))]
use winit::event_loop::ActiveEventLoop;
use winit::window::Window;

/// The tone-mapped image egui shows: egui's user textures hold
/// sRGB-encoded values in a plain Rgba8Unorm texture.
const VIEW_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
/// Panel width plus its frame, physical pixels at scale 1, for sizing the window.
#[cfg(not(target_arch = "wasm32"))]
const PANEL_PX: u32 = 340;
/// The window's background behind the panel and the image.
const BACKGROUND: wgpu::Color = wgpu::Color {
    r: 0.02,
    g: 0.02,
    b: 0.02,
    a: 1.0,
};

/// GPU and window resources, made once the event loop runs.
pub(super) struct Gfx {
    pub window: Arc<Window>,
    pub surface: wgpu::Surface<'static>,
    pub surface_config: wgpu::SurfaceConfiguration,
    pub ctx: GpuContext,
    pub renderer: Renderer,
    /// The renderer counts fragment invocations per pixel.
    pub counting: bool,
    pub genv: GpuEnvironment,
    pub display: Display,
    pub view: ViewTexture,
    pub egui_ctx: egui::Context,
    pub egui_state: egui_winit::State,
    pub egui_renderer: egui_wgpu::Renderer,
    /// The last frame's egui output, for a window capture.
    pub last_paint: Option<(Vec<egui::ClippedPrimitive>, egui_wgpu::ScreenDescriptor)>,
    /// egui textures to free once the next frame has been painted.
    pub pending_free: Vec<egui::TextureId>,
}

/// The tone-mapped image as an egui texture.
pub(super) struct ViewTexture {
    _texture: wgpu::Texture,
    pub view: wgpu::TextureView,
    pub id: egui::TextureId,
    pub size: (u32, u32),
}

pub(super) use lumo_gpu::readback::render_target;

/// The image texture egui shows, at the renderer's size.
fn view_texture(device: &wgpu::Device, (w, h): (u32, u32)) -> (wgpu::Texture, wgpu::TextureView) {
    let size = (w.max(1), h.max(1));
    render_target(
        device,
        "lumo view image",
        size,
        VIEW_FORMAT,
        wgpu::TextureUsages::TEXTURE_BINDING,
    )
}

impl Gfx {
    /// Follow the renderer's image size: a new texture under the same
    /// egui id. True when it was replaced.
    pub fn resize_view(&mut self) -> bool {
        let size = self.renderer.size();
        if size == self.view.size {
            return false;
        }
        let (texture, view) = view_texture(&self.ctx.device, size);
        self.egui_renderer.update_egui_texture_from_wgpu_texture(
            &self.ctx.device,
            &view,
            wgpu::FilterMode::Linear,
            self.view.id,
        );
        self.view = ViewTexture {
            _texture: texture,
            view,
            id: self.view.id,
            size,
        };
        true
    }

    /// The surface's next texture, or `Ok(None)` when this frame cannot be
    /// shown (occluded, outdated, lost: a redraw is requested) and so is
    /// not drawn; Err: a line for the log.
    pub fn acquire(&mut self) -> Result<Option<wgpu::SurfaceTexture>, String> {
        match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(f) => Ok(Some(f)),
            wgpu::CurrentSurfaceTexture::Suboptimal(f) => {
                self.surface.configure(&self.ctx.device, &self.surface_config);
                Ok(Some(f))
            }
            wgpu::CurrentSurfaceTexture::Timeout | wgpu::CurrentSurfaceTexture::Occluded => {
                self.window.request_redraw();
                Ok(None)
            }
            wgpu::CurrentSurfaceTexture::Outdated => {
                self.surface.configure(&self.ctx.device, &self.surface_config);
                self.window.request_redraw();
                Ok(None)
            }
            wgpu::CurrentSurfaceTexture::Lost => {
                self.window.request_redraw();
                let s = self
                    .ctx
                    .instance
                    .create_surface(self.window.clone())
                    .map_err(|e| format!("window surface lost: {e}"))?;
                s.configure(&self.ctx.device, &self.surface_config);
                self.surface = s;
                Ok(None)
            }
            wgpu::CurrentSurfaceTexture::Validation => Err("window surface: validation error acquiring a frame".into()),
        }
    }
}

/// egui's tessellated output drawn over `target` cleared to the
/// background: its buffers uploaded through `encoder`, then one render
/// pass. The window's frames and the window capture draw exactly this.
/// Returns the command buffers egui's paint callbacks made, to be
/// submitted before `encoder`.
pub(super) fn egui_pass(
    ctx: &GpuContext,
    renderer: &mut egui_wgpu::Renderer,
    encoder: &mut wgpu::CommandEncoder,
    target: &wgpu::TextureView,
    jobs: &[egui::ClippedPrimitive],
    screen: &egui_wgpu::ScreenDescriptor,
) -> Vec<wgpu::CommandBuffer> {
    let extra = renderer.update_buffers(&ctx.device, &ctx.queue, encoder, jobs, screen);
    let mut pass = encoder
        .begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("lumo view egui"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(BACKGROUND),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        })
        .forget_lifetime();
    renderer.render(&mut pass, jobs, screen);
    extra
}

impl App {
    /// Window, surface, device, renderer, display and egui.
    #[cfg(not(target_arch = "wasm32"))]
    pub(super) fn init(&mut self, event_loop: &ActiveEventLoop) -> Result<Gfx, String> {
        let window = Arc::new(
            event_loop
                .create_window(
                    Window::default_attributes()
                        .with_title("lumo view")
                        .with_inner_size(self.window_size(event_loop)),
                )
                .map_err(|e| format!("cannot open a window: {e}"))?,
        );
        let instance = GpuContext::instance(Some(Box::new(event_loop.owned_display_handle())));
        let surface = instance
            .create_surface(window.clone())
            .map_err(|e| GpuError::Surface(e.to_string()).to_string())?;
        let ctx = GpuContext::for_surface(instance, &surface, self.adapter).map_err(|e| e.to_string())?;
        self.init_with(window, surface, ctx)
    }

    /// Everything after the device: the desktop's [`App::init`] and the
    /// browser page's (whose device arrives asynchronously) share it.
    pub(super) fn init_with(
        &mut self,
        window: Arc<Window>,
        surface: wgpu::Surface<'static>,
        ctx: GpuContext,
    ) -> Result<Gfx, String> {
        // A validation error would otherwise abort the process: log it
        // (and fail a scripted run) instead.
        let errors = self.gpu_errors.clone();
        ctx.device.on_uncaptured_error(Arc::new(move |e| {
            eprintln!("lumo view: GPU error: {e}");
            if let Ok(mut v) = errors.lock() {
                v.push(e.to_string());
            }
        }));
        let surface_config = self.surface_config(&ctx, &surface, window.inner_size())?;
        surface.configure(&ctx.device, &surface_config);
        if self.auto_samples && ctx.is_software() {
            let mut s = self.state.settings;
            s.set_samples_per_lobe(SOFTWARE_SAMPLES_PER_FRAME);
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
        let mut egui_renderer = egui_wgpu::Renderer::new(
            &ctx.device,
            surface_config.format,
            egui_wgpu::RendererOptions::default(),
        );
        let vsize = renderer.size();
        let (texture, view) = view_texture(&ctx.device, vsize);
        let id = egui_renderer.register_native_texture(&ctx.device, &view, wgpu::FilterMode::Linear);
        self.info.adapter = ctx.describe();
        self.report.adapter = ctx.describe();
        self.report.present_mode = format!("{:?}", surface_config.present_mode);
        self.state.info(format!(
            "rendering on {} ({}x{} window, {:?}, {:?})",
            ctx.describe(),
            surface_config.width,
            surface_config.height,
            surface_config.format,
            surface_config.present_mode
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

    /// The image at the scene's size beside the panel; an interactive
    /// window fits the screen (the image scales to it), a scripted one
    /// keeps the exact size.
    #[cfg(not(target_arch = "wasm32"))]
    fn window_size(&self, event_loop: &ActiveEventLoop) -> PhysicalSize<u32> {
        let (w, h) = (self.state.scene.width as u32, self.state.scene.height as u32);
        let mut size = PhysicalSize::new(w + PANEL_PX, h);
        if self.script.is_none() {
            if let Some(m) = event_loop.primary_monitor() {
                let max = m.size();
                size.width = size.width.min(max.width * 9 / 10).max(640);
                size.height = size.height.min(max.height * 9 / 10).max(400);
            }
        }
        size
    }

    fn surface_config(
        &self,
        ctx: &GpuContext,
        surface: &wgpu::Surface,
        inner: PhysicalSize<u32>,
    ) -> Result<wgpu::SurfaceConfiguration, String> {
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
        Ok(wgpu::SurfaceConfiguration {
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
        })
    }
}
