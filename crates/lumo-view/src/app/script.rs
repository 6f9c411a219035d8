//! Scripted runs ([`Script`]) and the benchmark: the same window and loop
//! as an interactive session, driven without input. A run draws its
//! renderer frames, loads an environment after a given frame through the
//! panel's own path (the naming rule and the loader a typed name meets),
//! and, benchmarking, switches through every estimator the panel offers,
//! timing each after a warm-up. When it is done, the next window frame
//! writes the screenshot and the window capture and closes the window.

use super::App;
use crate::config::{BenchResult, Script};
use crate::settings::Estimator;
use lumo_gpu::renderer::Renderer;
use lumo_gpu::GpuContext;
use web_time::Instant;
use winit::event_loop::ActiveEventLoop;

/// Benchmark frames drawn before the clock starts (pipeline warm-up).
const BENCH_WARMUP: u32 = 3;

/// Progress of a scripted run.
pub(super) struct ScriptRun {
    script: Script,
    /// Renderer frames drawn by this run.
    drawn: u32,
    bench: Option<BenchRun>,
}

struct BenchRun {
    estimators: Vec<Estimator>,
    index: usize,
    in_estimator: u32,
    start: Option<Instant>,
}

impl ScriptRun {
    pub fn new(script: Script) -> ScriptRun {
        ScriptRun {
            bench: script.bench.then(|| BenchRun {
                estimators: Estimator::ALL.to_vec(),
                index: 0,
                in_estimator: 0,
                start: None,
            }),
            script,
            drawn: 0,
        }
    }

    pub fn benchmarking(&self) -> bool {
        self.bench.is_some()
    }

    /// Whether the next window frame draws a renderer frame: until every
    /// estimator is timed, or until the renderer holds the frames asked for.
    pub fn wants_frame(&self, renderer: &Renderer) -> bool {
        match &self.bench {
            Some(b) => b.index < b.estimators.len(),
            None => !self.has_frames(renderer),
        }
    }

    /// The renderer holds the frames asked for and no load is still due.
    fn has_frames(&self, renderer: &Renderer) -> bool {
        self.script.load.is_none() && renderer.frames() >= self.script.frames
    }
}

fn wait_idle(ctx: &GpuContext) {
    // A failed wait only makes a timing less exact.
    let _ = ctx.device.poll(wgpu::PollType::wait_indefinitely());
}

impl App {
    /// Whether the scripted run has done all it was asked.
    pub(super) fn script_done(&self) -> bool {
        let Some(s) = &self.script else { return false };
        match &s.bench {
            Some(b) => b.index >= b.estimators.len(),
            None => self.state.loading().is_none() && self.gfx.as_ref().is_some_and(|g| s.has_frames(&g.renderer)),
        }
    }

    /// Before the panel runs: a benchmark switches estimators here.
    pub(super) fn bench_step_begin(&mut self) {
        let Some(b) = self.script.as_mut().and_then(|s| s.bench.as_mut()) else {
            return;
        };
        if b.index < b.estimators.len()
            && b.in_estimator == 0
            && b.start.is_none()
            && self.state.settings.estimator() != b.estimators[b.index]
        {
            self.state.settings.set_estimator(b.estimators[b.index]);
            self.state.settings_changed();
        }
    }

    /// After a renderer frame of a scripted run.
    pub(super) fn script_step(&mut self) {
        let Some(s) = self.script.as_mut() else { return };
        s.drawn += 1;
        if s.script.load.as_ref().is_some_and(|(at, _)| s.drawn >= *at) {
            if let Some((_, name)) = s.script.load.take() {
                self.state.request_environment_named(&name);
            }
        }
        let frames = s.script.frames.max(1);
        if let Some(b) = s.bench.as_mut() {
            b.in_estimator += 1;
            if b.in_estimator == BENCH_WARMUP {
                if let Some(g) = self.gfx.as_ref() {
                    wait_idle(&g.ctx);
                }
                b.start = Some(Instant::now());
            } else if b.in_estimator == BENCH_WARMUP + frames {
                let Some(g) = self.gfx.as_mut() else { return };
                wait_idle(&g.ctx);
                let seconds = b.start.map_or(0.0, |t| t.elapsed().as_secs_f64());
                let stats = g.renderer.stats(&g.ctx);
                let (width, height) = g.renderer.size();
                self.report.bench.push(BenchResult {
                    estimator: b.estimators[b.index],
                    width,
                    height,
                    frames,
                    seconds,
                    samples_per_frame: self.state.settings.samples_per_frame(),
                    gpu_ms: stats.gpu_ms,
                    overdraw: stats.overdraw,
                });
                self.info.stats = stats;
                b.index += 1;
                b.in_estimator = 0;
                b.start = None;
            }
        }
        if self.script_done() {
            self.finishing = true;
        }
    }

    /// The run's last window frame: write what it asked for and close.
    pub(super) fn finish_script(&mut self, event_loop: &ActiveEventLoop) {
        let (shot, capture) = match &self.script {
            Some(s) => (s.script.screenshot.clone(), s.script.capture_window.clone()),
            None => (None, None),
        };
        if let Some(path) = shot {
            if !self.write_screenshot(&path) {
                self.fatal = Some(self.state.banner.clone().unwrap_or_else(|| "screenshot failed".into()));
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
