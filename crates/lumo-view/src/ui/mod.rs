//! The egui panel and the image view. Every control edits
//! [`ViewerState`] through its methods, which record what changed (scene,
//! environment parameters, renderer options, display only) and check the
//! values; the app sends the changes to the renderer after the panel ran.
//!
//! - this module: the window's layout, the status lines and the log;
//! - [`controls`]: environment, estimator, exposure and tone map, camera;
//! - [`material`]: the selected sphere's material and its masks;
//! - [`input`]: the image and the mouse and keys on it — left-drag orbits,
//!   right- or middle-drag (or shift + left-drag) pans, the wheel zooms, a
//!   click selects the sphere under the cursor; keys (when no text field
//!   has focus): arrows orbit, shift + arrows pan, + / − or Page Up / Down
//!   zoom, R or Home resets the camera, P or F12 writes a PNG screenshot, X
//!   an EXR, Esc deselects.

mod controls;
mod input;
mod material;

use crate::settings::PREFILTERED_FRAMES;
use crate::state::{Level, ViewerState};
use egui::{Color32, RichText};
use lumo_app::output::OutputKind;
use lumo_app::target::Target;
use lumo_core::estimate::Mode;
use lumo_gpu::renderer::FrameStats;

/// What the panel shows about the running renderer.
#[derive(Clone, Debug, Default)]
pub struct FrameInfo {
    pub adapter: String,
    pub frames: u32,
    pub spp: u64,
    /// Wall-clock time per drawn frame (running mean), ms.
    pub frame_ms: Option<f64>,
    pub stats: FrameStats,
    pub render_size: (u32, u32),
    pub accumulating: bool,
    /// The prefiltered IBL is being baked.
    pub baking: bool,
    pub last_screenshot: Option<String>,
    /// A bake for an engine under way: its target and the fraction done.
    pub export: Option<(Target, f32)>,
    /// What the last one wrote or downloaded, or why it failed.
    pub last_export: Option<String>,
}

/// What the panel asks of the app beyond state changes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct UiOutput {
    /// A screenshot of this kind (PNG or EXR) to write.
    pub screenshot: Option<OutputKind>,
    /// Bake the environment for this engine ([`crate::export`]).
    pub export: Option<Target>,
    /// The image area in physical pixels (for rendering at window size).
    pub viewport_px: Option<(usize, usize)>,
    pub restart: bool,
}

/// Width of the panel in points.
pub const PANEL_WIDTH: f32 = 320.0;

/// Colour of error lines (the banner, the log).
const ERROR_COLOR: Color32 = Color32::from_rgb(255, 110, 110);

/// The whole window: the panel on the right, the image in the rest.
pub fn show(ui: &mut egui::Ui, state: &mut ViewerState, info: &FrameInfo, image: Option<egui::TextureId>) -> UiOutput {
    let mut out = UiOutput::default();
    egui::Panel::right("lumo-controls")
        .resizable(true)
        .default_size(PANEL_WIDTH)
        .show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| panel(ui, state, info, &mut out));
        });
    egui::CentralPanel::no_frame().show(ui, |ui| input::image_view(ui, state, info, image, &mut out));
    input::keys(ui, state, &mut out);
    out
}

/// A collapsible section of the panel.
fn section(ui: &mut egui::Ui, title: &str, open: bool, body: impl FnOnce(&mut egui::Ui)) {
    egui::CollapsingHeader::new(title).default_open(open).show(ui, body);
}

fn panel(ui: &mut egui::Ui, state: &mut ViewerState, info: &FrameInfo, out: &mut UiOutput) {
    ui.heading("lumo view");
    ui.label(RichText::new(&info.adapter).small());
    if let Some(b) = state.banner.clone() {
        ui.horizontal_wrapped(|ui| {
            ui.colored_label(ERROR_COLOR, format!("error: {b}"));
            if ui.small_button("dismiss").clicked() {
                state.banner = None;
            }
        });
    }
    status(ui, state, info);
    ui.separator();
    // The material of the clicked sphere comes first: it is what a click asks for.
    section(ui, "Material", true, |ui| material::material(ui, state));
    section(ui, "Environment", true, |ui| controls::environment(ui, state));
    section(ui, "Estimator", true, |ui| controls::estimator(ui, state, out));
    section(ui, "Exposure and tone map", true, |ui| controls::display(ui, state));
    section(ui, "Camera", false, |ui| controls::camera(ui, state, info));
    section(ui, "Screenshot", false, |ui| {
        ui.horizontal(|ui| {
            if ui.button("PNG (P)").on_hover_text("tone mapped, as shown").clicked() {
                out.screenshot = Some(OutputKind::Png);
            }
            if ui.button("EXR (X)").on_hover_text("linear radiance").clicked() {
                out.screenshot = Some(OutputKind::Exr);
            }
        });
        if let Some(p) = &info.last_screenshot {
            ui.label(RichText::new(format!("wrote {p}")).small());
        }
    });
    section(ui, "Bake for an engine", false, |ui| bake(ui, info, out));
    section(ui, "Log", false, |ui| {
        for m in state.messages().iter().rev().take(40) {
            let color = match m.level {
                Level::Info => ui.visuals().text_color(),
                Level::Warning => Color32::from_rgb(230, 200, 90),
                Level::Error => ERROR_COLOR,
            };
            ui.label(RichText::new(&m.text).small().color(color));
        }
    });
}

/// The environment baked as `lumo bake ENV --target T` bakes it: files
/// beside the screenshots, or a page's download.
fn bake(ui: &mut egui::Ui, info: &FrameInfo, out: &mut UiOutput) {
    let id = egui::Id::unique("lumo-bake-target");
    let mut target: Target = ui.data_mut(|d| d.get_temp(id)).unwrap_or(Target::Bevy);
    ui.horizontal(|ui| {
        egui::ComboBox::from_id_salt("lumo-bake-target")
            .selected_text(target.name())
            .show_ui(ui, |ui| {
                for t in Target::ALL {
                    ui.selectable_value(&mut target, t, t.name());
                }
            });
        let idle = info.export.is_none();
        let what = if cfg!(target_arch = "wasm32") {
            "Bake and download"
        } else {
            "Bake"
        };
        if ui
            .add_enabled(idle, egui::Button::new(what))
            .on_hover_text("the map as loaded, baked as `lumo bake MAP --target T` bakes it (rotation and intensity are the engine's)")
            .clicked()
        {
            out.export = Some(target);
        }
    });
    ui.data_mut(|d| d.insert_temp(id, target));
    if let Some((t, f)) = info.export {
        ui.add(egui::ProgressBar::new(f).show_percentage().text(format!(
            "baking for {}… {:.0} %",
            t.name(),
            100.0 * f
        )));
    }
    if let Some(m) = &info.last_export {
        ui.label(RichText::new(m).small());
    }
}

fn status(ui: &mut egui::Ui, state: &ViewerState, info: &FrameInfo) {
    let s = &state.settings;
    egui::Grid::new("lumo-status").num_columns(2).show(ui, |ui| {
        ui.label("image");
        ui.label(format!("{}×{}", info.render_size.0, info.render_size.1));
        ui.end_row();
        ui.label("samples");
        if s.mode == Mode::Prefiltered {
            ui.label(format!("{} / {PREFILTERED_FRAMES} sub-pixel frames", info.frames))
                .on_hover_text("the split sum samples nothing: frames only move the position inside the pixel");
        } else {
            let target = if s.accumulates() && s.target_spp > 0 {
                format!(" / {}", s.target_spp)
            } else {
                String::new()
            };
            ui.label(format!("{} spp{target} ({} frames)", info.spp, info.frames))
                .on_hover_text("accumulated samples per pixel (both lobes)");
        }
        ui.end_row();
        ui.label("frame time");
        // Short lines: the panel is as wide as its widest line, and the image
        // follows what the panel leaves — a longer line on convergence would
        // resize the image and restart the accumulation it just finished.
        ui.label(match info.frame_ms {
            Some(ms) if info.accumulating => format!("{ms:.1} ms ({:.1} fps)", 1000.0 / ms.max(1e-3)),
            Some(ms) => format!("{ms:.1} ms (idle)"),
            None => "–".into(),
        })
        .on_hover_text("idle: converged, or nothing changed since the last frame");
        ui.end_row();
        ui.label("GPU time");
        ui.label(
            info.stats
                .gpu_ms
                .map_or("n/a (no timestamp queries)".into(), |g| format!("{g:.2} ms")),
        );
        ui.end_row();
        ui.label("overdraw");
        let how = if s.count_overdraw {
            "counted"
        } else {
            "pipeline statistics"
        };
        ui.label(match (info.stats.overdraw, info.stats.fragment_invocations) {
            (Some(o), Some(n)) => format!("{o:.3} ({n} fragments, {how})"),
            (Some(o), None) => format!("{o:.3} ({how})"),
            _ => "n/a (no pipeline statistics)".into(),
        })
        .on_hover_text("fragment-shader invocations per covered pixel: 1 = each pixel shaded once");
        ui.end_row();
    });
    if info.baking {
        ui.horizontal(|ui| {
            ui.spinner();
            ui.label("baking the prefiltered IBL… (mc meanwhile)");
        });
    }
    if let Some(l) = state.loading() {
        ui.horizontal(|ui| {
            ui.spinner();
            ui.label(format!("loading {l}…"));
        });
    }
}
