//! The viewer in a browser page (wasm32; crates/lumo-web is the page's
//! entry point). The same [`App`] as the desktop's window — panel, state
//! machine, renderer, display pass, egui — with three differences a page
//! imposes:
//!
//! - the window is the page's `<canvas>` (winit's web backend), and the
//!   event loop is handed to the browser (`spawn_app`) instead of run;
//! - the device is asked for asynchronously (a browser answers
//!   `requestAdapter`/`requestDevice` with promises and nothing may block):
//!   the future fills a slot and wakes the loop, and [`App::web_poll`]
//!   finishes the same `init_with` the desktop runs;
//! - files arrive as bytes (the page's file picker or a drop, through
//!   [`give_file`]) instead of paths.
//!
//! The page reads the viewer's progress from `data-*` attributes on the
//! canvas ([`App::web_publish`]): `data-state` (`starting`, `running`,
//! `failed`), `data-frames`, `data-spp`, `data-width`/`data-height` (the
//! image, drawn 1:1 from the canvas' top-left corner), `data-environment`,
//! `data-spheres`/`data-meshes` (the scene's),
//! `data-busy` (1 while a load or a bake is still to arrive),
//! `data-converged` (1 once the estimator wants no more frames: the image
//! is final),
//! `data-errors` (how many error lines so far), `data-error` (the last
//! one) and `data-export` (a bake for an engine: `running T F` with the
//! fraction done, then `downloaded NAME.zip (… MB)` or `failed: …`). A
//! headless browser's test waits on them.

use super::App;
use crate::config::ViewConfig;
use lumo_gpu::GpuContext;
use std::cell::RefCell;
use std::rc::Rc;
use std::sync::Arc;
use web_sys::HtmlCanvasElement;
use winit::event_loop::{ActiveEventLoop, EventLoop};
use winit::platform::web::{EventLoopExtWebSys, WindowAttributesExtWebSys};
use winit::window::Window;

/// What opening the device gave: the canvas' surface and the context.
type Opened = Result<(wgpu::Surface<'static>, GpuContext), String>;

/// The page's part of the [`App`].
pub(super) struct Web {
    canvas: HtmlCanvasElement,
    window: Option<Arc<Window>>,
    /// Filled by the device future; taken by [`App::web_poll`].
    opened: Rc<RefCell<Option<Opened>>>,
    /// What was last written to the canvas' attributes.
    published: Vec<(&'static str, String)>,
}

thread_local! {
    /// Files the page handed over, in order, not yet loaded.
    static INBOX: RefCell<Vec<(String, Vec<u8>)>> = const { RefCell::new(Vec::new()) };
    /// A bake the page asked for (`--target` name), not yet started.
    static ASKED: RefCell<Option<String>> = const { RefCell::new(None) };
    /// The window to wake when a file arrives.
    static WAKE: RefCell<Option<Arc<Window>>> = const { RefCell::new(None) };
}

/// Hand the viewer a file's bytes (`name` with its extension: .hdr, .exr,
/// .ktx2 load as the environment, .glb/.gltf open as the scene) on the next
/// frame, or its error line shows in the panel and in `data-error`.
pub fn give_file(name: String, bytes: Vec<u8>) {
    INBOX.with(|i| i.borrow_mut().push((name, bytes)));
    WAKE.with(|w| {
        if let Some(w) = &*w.borrow() {
            w.request_redraw();
        }
    });
}

/// Bake the environment on screen for the target named `target` (bevy,
/// gltf, filament, three, cesium, lumo) and download it, as the panel's
/// "Bake and download" does; progress and outcome in `data-export`.
pub fn ask_export(target: String) {
    ASKED.with(|a| *a.borrow_mut() = Some(target));
    WAKE.with(|w| {
        if let Some(w) = &*w.borrow() {
            w.request_redraw();
        }
    });
}

/// Start the viewer on `canvas` and return: the browser runs the loop.
/// Err: the first environment could not be loaded, or no event loop.
pub fn run_web(config: ViewConfig, canvas: HtmlCanvasElement) -> Result<(), String> {
    let mut app = App::load(config)?;
    let event_loop = EventLoop::new().map_err(|e| format!("cannot start the page's event loop: {e}"))?;
    let _ = canvas.set_attribute("data-state", "starting");
    app.web = Some(Web {
        canvas,
        window: None,
        opened: Rc::default(),
        published: Vec::new(),
    });
    event_loop.spawn_app(app);
    Ok(())
}

/// Why a page without WebGPU draws nothing: one line, naming what the
/// browser offered.
fn no_webgpu(offered: &str) -> String {
    format!(
        "this browser offers {offered}: lumo's renderer needs WebGPU (its estimators read the scene and \
         the environment from storage buffers, which WebGL2 lacks); open the page in a browser with \
         WebGPU enabled (Chrome, Edge; Firefox or Safari with WebGPU on)"
    )
}

/// The browser's device for `canvas`: WebGPU where the page has it, else
/// WebGL2 (lumo-gpu's `instance_for_web`), which is refused with the reason
/// rather than drawn blank.
async fn open(canvas: HtmlCanvasElement, pref: lumo_app::device::Adapter) -> Opened {
    let instance = GpuContext::instance_for_web().await;
    let webgpu = wgpu::util::is_browser_webgpu_supported().await;
    let surface = instance
        .create_surface(wgpu::SurfaceTarget::Canvas(canvas))
        .map_err(|e| format!("canvas surface: {e}"))?;
    let ctx = match GpuContext::for_surface_async(instance, &surface, pref).await {
        Ok(ctx) => ctx,
        // No adapter at all: the native message (drivers to install) would
        // mislead in a page.
        Err(_) if !webgpu => return Err(no_webgpu("no WebGPU adapter")),
        Err(e) => return Err(e.to_string()),
    };
    if ctx.info.backend == wgpu::Backend::Gl {
        return Err(no_webgpu(&format!("WebGL2 only ({})", ctx.describe())));
    }
    Ok((surface, ctx))
}

impl App {
    /// The canvas becomes the window; the device is asked for.
    pub(super) fn web_resumed(&mut self, event_loop: &ActiveEventLoop) {
        let Some(web) = self.web.as_mut() else { return };
        if web.window.is_some() {
            return;
        }
        let attrs = Window::default_attributes()
            .with_title("lumo view")
            .with_canvas(Some(web.canvas.clone()))
            .with_prevent_default(true)
            .with_focusable(true);
        let window = match event_loop.create_window(attrs) {
            Ok(w) => Arc::new(w),
            Err(e) => {
                self.fatal = Some(format!("cannot use the page's canvas: {e}"));
                self.web_publish();
                return;
            }
        };
        web.window = Some(window.clone());
        WAKE.with(|w| *w.borrow_mut() = Some(window.clone()));
        let slot = web.opened.clone();
        let canvas = web.canvas.clone();
        let pref = self.adapter;
        wasm_bindgen_futures::spawn_local(async move {
            let opened = open(canvas, pref).await;
            *slot.borrow_mut() = Some(opened);
            window.request_redraw();
        });
    }

    /// Before every frame: finish the start once the device has arrived,
    /// load the files the page handed over, and publish the progress.
    pub(super) fn web_poll(&mut self) {
        let Some(web) = self.web.as_mut() else { return };
        let opened = web.opened.borrow_mut().take();
        if let (Some(opened), Some(window)) = (opened, web.window.clone()) {
            match opened.and_then(|(surface, ctx)| self.init_with(window.clone(), surface, ctx)) {
                Ok(g) => {
                    g.window.request_redraw();
                    self.gfx = Some(g);
                }
                Err(e) => self.fatal = Some(e),
            }
        }
        if self.gfx.is_some() {
            for (name, bytes) in INBOX.with(|i| std::mem::take(&mut *i.borrow_mut())) {
                self.state.open_bytes(&name, &bytes);
            }
            if let Some(name) = ASKED.with(|a| a.borrow_mut().take()) {
                match lumo_app::target::Target::from_name(&name) {
                    Some(t) => self.start_export(t),
                    None => self.state.error(format!("unknown bake target '{name}'")),
                }
            }
            self.poll_export();
        }
        self.web_publish();
    }

    /// The progress as `data-*` attributes on the canvas (those that changed).
    pub(super) fn web_publish(&mut self) {
        let state = if self.fatal.is_some() {
            "failed"
        } else if self.gfx.is_some() {
            "running"
        } else {
            "starting"
        };
        let (frames, spp, (w, h)) = match &self.gfx {
            Some(g) => (g.renderer.frames(), g.renderer.samples_per_pixel(), g.renderer.size()),
            None => (0, 0, (0, 0)),
        };
        // A load or a bake still to arrive, or a change not yet drawn: the
        // image will change.
        let busy =
            self.state.loading().is_some() || self.shade.baking() || self.shading_dirty || self.state.changes.any();
        // The estimator has all the frames it wants: the image is final.
        let converged = self.gfx.is_some() && !busy && !self.state.settings.wants_frame(frames, spp);
        let errors: Vec<&str> = self.state.errors().collect();
        let last = self.fatal.as_deref().or(errors.last().copied()).unwrap_or("");
        let now: Vec<(&'static str, String)> = vec![
            ("data-state", state.to_string()),
            ("data-frames", frames.to_string()),
            ("data-spp", spp.to_string()),
            ("data-width", w.to_string()),
            ("data-height", h.to_string()),
            ("data-environment", self.state.env_label.clone()),
            ("data-spheres", self.state.scene.spheres.len().to_string()),
            ("data-meshes", self.state.scene.meshes.len().to_string()),
            ("data-busy", (busy as u8).to_string()),
            ("data-converged", (converged as u8).to_string()),
            (
                "data-errors",
                (errors.len() + self.fatal.is_some() as usize).to_string(),
            ),
            ("data-error", last.to_string()),
            (
                "data-export",
                match (&self.info.export, &self.info.last_export) {
                    (Some((t, f)), _) => format!("running {} {f:.3}", t.name()),
                    (None, Some(m)) => m.clone(),
                    (None, None) => String::new(),
                },
            ),
        ];
        let Some(web) = self.web.as_mut() else { return };
        for (k, v) in &now {
            if !web.published.iter().any(|(pk, pv)| pk == k && pv == v) {
                let _ = web.canvas.set_attribute(k, v);
            }
        }
        web.published = now;
    }
}
