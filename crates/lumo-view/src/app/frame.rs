//! One window frame: upload a finished environment load, run the panel,
//! hand the state's changes to the renderer ([`App::apply_changes`]: a
//! refusal is undone and reported), draw a renderer frame if the
//! estimator wants one, tone map the mean for display when it or the
//! display settings changed, draw egui over it all and present.

use super::gfx::{egui_pass, Gfx};
use super::{new_renderer, App};
use crate::screenshot;
use crate::state::Level;
use crate::ui::{self, UiOutput};
use lumo_core::estimate::Mode;
use lumo_gpu::environment::GpuEnvironment;
use std::time::Duration;
use web_time::Instant;
use winit::event_loop::ActiveEventLoop;

/// How often the panel's GPU statistics are read back (each read waits
/// for the GPU, so not every frame).
const STATS_INTERVAL: Duration = Duration::from_millis(250);

impl App {
    /// One window frame.
    pub(super) fn redraw(&mut self, event_loop: &ActiveEventLoop) {
        self.upload_loaded();
        self.bench_step_begin();
        let Some((ui_out, full)) = self.run_panel() else { return };
        if ui_out.restart {
            if let Some(g) = self.gfx.as_mut() {
                g.renderer.reset();
            }
        }
        if self.state.follow_viewport && self.script.is_none() {
            if let Some((w, h)) = ui_out.viewport_px {
                self.state.set_size(w, h);
            }
        }
        self.apply_changes();
        let Some(g) = self.gfx.as_mut() else { return };
        // Acquire the surface first: a frame that cannot be shown is not drawn.
        let frame = match g.acquire() {
            Ok(Some(f)) => f,
            Ok(None) => return,
            Err(e) => {
                self.state.error(e);
                return;
            }
        };
        let draw = self.wants_draw();
        self.draw_and_present(frame, full, draw);
        self.after_frame(draw);
        if let Some(kind) = ui_out.screenshot {
            let path = screenshot::next_free_path(&self.screenshot_dir, kind);
            self.write_screenshot(&path);
        }
        if let Some(t) = ui_out.export {
            self.start_export(t);
        }
        self.pull_gpu_errors();
        if draw {
            self.script_step();
        } else if self.finishing {
            self.finish_script(event_loop);
        }
    }

    /// The panel over the current state: what it asks for, and egui's
    /// output to draw (its texture changes already applied).
    fn run_panel(&mut self) -> Option<(UiOutput, egui::FullOutput)> {
        self.poll_export();
        let g = self.gfx.as_mut()?;
        self.info.frames = g.renderer.frames();
        self.info.spp = g.renderer.samples_per_pixel();
        self.info.render_size = g.renderer.size();
        self.info.baking = self.shade.baking();
        let raw = g.egui_state.take_egui_input(&g.window);
        let info = &self.info;
        let view_id = g.view.id;
        let state = &mut self.state;
        let mut ui_out = UiOutput::default();
        let mut full = g.egui_ctx.run_ui(raw, |ui| {
            ui_out = ui::show(ui, state, info, Some(view_id));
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
        Some((ui_out, full))
    }

    /// Whether this window frame draws a renderer frame. A scripted run
    /// draws exactly its frames (then one more window frame without a new
    /// image, so the panel shows the final counts).
    fn wants_draw(&self) -> bool {
        let Some(g) = self.gfx.as_ref() else { return false };
        match &self.script {
            Some(s) => s.wants_frame(&g.renderer),
            None => self
                .state
                .settings
                .wants_frame(g.renderer.frames(), g.renderer.samples_per_pixel()),
        }
    }

    /// Encode the renderer frame (if `draw`), the display pass (if stale)
    /// and egui into the surface texture, submit and present.
    fn draw_and_present(&mut self, frame: wgpu::SurfaceTexture, full: egui::FullOutput, draw: bool) {
        let Some(g) = self.gfx.as_mut() else { return };
        let target = frame.texture.create_view(&wgpu::TextureViewDescriptor::default());
        let mut encoder = g.ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("lumo view frame"),
        });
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
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [g.surface_config.width, g.surface_config.height],
            pixels_per_point: full.pixels_per_point,
        };
        let jobs = g.egui_ctx.tessellate(full.shapes, full.pixels_per_point);
        let extra = egui_pass(&g.ctx, &mut g.egui_renderer, &mut encoder, &target, &jobs, &screen);
        g.ctx
            .queue
            .submit(extra.into_iter().chain(std::iter::once(encoder.finish())));
        g.window.pre_present_notify();
        g.ctx.queue.present(frame);
        for id in g.pending_free.drain(..) {
            g.egui_renderer.free_texture(&id);
        }
        g.last_paint = Some((jobs, screen));
    }

    /// Book-keeping after a frame: frame time, GPU statistics, counts.
    fn after_frame(&mut self, draw: bool) {
        let Some(g) = self.gfx.as_mut() else { return };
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
            let benchmarking = self.script.as_ref().is_some_and(|s| s.benchmarking());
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
    }

    /// A finished environment load to the GPU (a scripted run waits for it:
    /// it must be deterministic).
    fn upload_loaded(&mut self) {
        let loaded = if self.script.is_some() {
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
            self.shading_dirty |= st.settings.mode == Mode::Prefiltered;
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
            apply_scene(g, st);
            if st.scene.brdf != self.drawn_brdf {
                self.drawn_brdf = st.scene.brdf;
                self.shading_dirty |= st.settings.mode == Mode::Prefiltered;
            }
            self.display_dirty = true;
        }
        if self.shading_dirty {
            self.shading_dirty = false;
            if let Err(e) = self.shade.sync(&g.ctx, &mut g.renderer, &st.scene, &st.settings, wait) {
                // Nothing is refused here that was drawable before but for
                // a new environment too large for the mode: fall back to mc.
                st.error(format!("{e}; showing the mc estimator"));
                st.settings.mode = Mode::Mc;
                st.settings_changed();
            }
            self.display_dirty = true;
        }
        if g.resize_view() {
            self.display_dirty = true;
        }
    }

    /// Errors the GPU reported since the last frame, into the log.
    fn pull_gpu_errors(&mut self) {
        let new: Vec<String> = match self.gpu_errors.lock() {
            Ok(v) => v.iter().skip(self.report.gpu_errors.len()).cloned().collect(),
            Err(_) => Vec::new(),
        };
        for e in new {
            self.report.gpu_errors.push(e.clone());
            self.state.push(Level::Error, format!("GPU: {e}"));
        }
    }
}

/// The edited scene to the renderer; a refusal goes back to the last
/// accepted scene with the camera and size kept, and sends that.
fn apply_scene(g: &mut Gfx, st: &mut crate::state::ViewerState) {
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
}
