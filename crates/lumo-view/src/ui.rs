//! The egui panel and the image view. Every control edits
//! [`ViewerState`] through its methods, which record what changed (scene,
//! environment parameters, renderer options, display only) and check the
//! values; the app sends the changes to the renderer after the panel ran.
//!
//! Mouse on the image: left-drag orbits, right- or middle-drag (or
//! shift + left-drag) pans, the wheel zooms, a click selects the sphere
//! under the cursor. Keys (when no text field has focus): arrows orbit,
//! shift + arrows pan, + / − or Page Up / Down zoom, R or Home resets the
//! camera, P or F12 writes a PNG screenshot, X an EXR, Esc deselects.

use crate::envload;
use crate::orbit::KEY_ORBIT_RADIANS;
use crate::pick;
use crate::screenshot::ShotKind;
use crate::settings::{ViewMode, MAX_SAMPLES_PER_FRAME, PREFILTERED_FRAMES};
use crate::state::{Level, ViewerState};
use egui::{Color32, RichText};
use lumo_core::brdf::BrdfModel;
use lumo_core::glam::{Vec2, Vec3};
use lumo_core::mask::Mask;
use lumo_core::scene::EnvSource;
use lumo_core::tonemap::Tonemap;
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
}

/// What the panel asks of the app beyond state changes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct UiOutput {
    pub screenshot: Option<ShotKind>,
    /// The image area in physical pixels (for rendering at window size).
    pub viewport_px: Option<(usize, usize)>,
    pub restart: bool,
}

/// Width of the panel in points.
pub const PANEL_WIDTH: f32 = 320.0;

/// The whole window: the panel on the right, the image in the rest.
pub fn show(ui: &mut egui::Ui, state: &mut ViewerState, info: &FrameInfo, image: Option<egui::TextureId>) -> UiOutput {
    let mut out = UiOutput::default();
    egui::Panel::right("lumo-controls")
        .resizable(true)
        .default_size(PANEL_WIDTH)
        .show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| panel(ui, state, info, &mut out));
        });
    egui::CentralPanel::no_frame().show(ui, |ui| image_view(ui, state, info, image, &mut out));
    keys(ui, state, &mut out);
    out
}

fn panel(ui: &mut egui::Ui, state: &mut ViewerState, info: &FrameInfo, out: &mut UiOutput) {
    ui.heading("lumo view");
    ui.label(RichText::new(&info.adapter).small());
    if let Some(b) = state.banner.clone() {
        ui.horizontal_wrapped(|ui| {
            ui.colored_label(Color32::from_rgb(255, 110, 110), format!("error: {b}"));
            if ui.small_button("dismiss").clicked() {
                state.banner = None;
            }
        });
    }
    status(ui, state, info);
    ui.separator();
    // The material of the clicked sphere comes first: it is what a click asks for.
    egui::CollapsingHeader::new("Material")
        .default_open(true)
        .show(ui, |ui| material(ui, state));
    egui::CollapsingHeader::new("Environment")
        .default_open(true)
        .show(ui, |ui| environment(ui, state));
    egui::CollapsingHeader::new("Estimator")
        .default_open(true)
        .show(ui, |ui| estimator(ui, state, out));
    egui::CollapsingHeader::new("Exposure and tone map")
        .default_open(true)
        .show(ui, |ui| display(ui, state));
    egui::CollapsingHeader::new("Camera")
        .default_open(false)
        .show(ui, |ui| camera(ui, state, info));
    egui::CollapsingHeader::new("Screenshot")
        .default_open(false)
        .show(ui, |ui| {
            ui.horizontal(|ui| {
                if ui.button("PNG (P)").on_hover_text("tone mapped, as shown").clicked() {
                    out.screenshot = Some(ShotKind::Png);
                }
                if ui.button("EXR (X)").on_hover_text("linear radiance").clicked() {
                    out.screenshot = Some(ShotKind::Exr);
                }
            });
            if let Some(p) = &info.last_screenshot {
                ui.label(RichText::new(format!("wrote {p}")).small());
            }
        });
    egui::CollapsingHeader::new("Log").default_open(false).show(ui, |ui| {
        for m in state.messages().iter().rev().take(40) {
            let color = match m.level {
                Level::Info => ui.visuals().text_color(),
                Level::Warning => Color32::from_rgb(230, 200, 90),
                Level::Error => Color32::from_rgb(255, 110, 110),
            };
            ui.label(RichText::new(&m.text).small().color(color));
        }
    });
}

fn status(ui: &mut egui::Ui, state: &ViewerState, info: &FrameInfo) {
    let s = &state.settings;
    egui::Grid::new("lumo-status").num_columns(2).show(ui, |ui| {
        ui.label("image");
        ui.label(format!("{}×{}", info.render_size.0, info.render_size.1));
        ui.end_row();
        ui.label("samples");
        if s.mode == ViewMode::Prefiltered {
            ui.label(format!("{} / {PREFILTERED_FRAMES} sub-pixel frames", info.frames))
                .on_hover_text("the split sum samples nothing: frames only move the position inside the pixel");
        } else {
            let target = if s.mode != ViewMode::Mc && s.target_spp > 0 {
                format!(" / {}", s.target_spp)
            } else {
                String::new()
            };
            ui.label(format!("{} spp{target} ({} frames)", info.spp, info.frames))
                .on_hover_text("accumulated samples per pixel (both lobes)");
        }
        ui.end_row();
        ui.label("frame time");
        ui.label(match info.frame_ms {
            Some(ms) if info.accumulating => format!("{ms:.1} ms ({:.1} fps)", 1000.0 / ms.max(1e-3)),
            Some(ms) => format!("{ms:.1} ms (idle: converged or unchanged)"),
            None => "–".into(),
        });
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

fn environment(ui: &mut egui::Ui, state: &mut ViewerState) {
    ui.label(format!("showing {}", state.env_label));
    ui.horizontal(|ui| {
        let r = ui.add(
            egui::TextEdit::singleline(&mut state.env_text)
                .hint_text("path to .hdr / .exr / .ktx2")
                .desired_width(200.0),
        );
        let enter = r.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
        if ui.button("Open").clicked() || enter {
            state.request_environment_text();
        }
    });
    ui.horizontal(|ui| {
        ui.label("built-in:");
        for name in lumo_core::environment::builtin::BUILTIN_NAMES {
            if ui.button(name).clicked() {
                state.env_text = name.to_string();
                state.request_environment(EnvSource::Builtin(name.to_string()));
            }
        }
    });
    ui.label(
        RichText::new(format!(
            "or drop a .{} file on the window",
            envload::ENV_EXTENSIONS.join(" / .")
        ))
        .small(),
    );
    let env = &mut state.scene.environment;
    let mut changed = ui
        .add(egui::Slider::new(&mut env.rotation_deg, -180.0..=180.0).text("rotation °"))
        .changed();
    changed |= ui
        .add(
            egui::Slider::new(&mut env.intensity, 1e-3..=1e3)
                .logarithmic(true)
                .text("intensity"),
        )
        .changed();
    if changed {
        state.environment_params_changed();
    }
}

fn estimator(ui: &mut egui::Ui, state: &mut ViewerState, out: &mut UiOutput) {
    let s = &mut state.settings;
    let mut changed = false;
    for m in ViewMode::ALL {
        if ui.radio(s.mode == m, m.label()).clicked() && s.mode != m {
            s.mode = m;
            changed = true;
        }
    }
    if let Some((first, second)) = s.mode.sample_labels() {
        egui::Grid::new("lumo-spp").num_columns(2).show(ui, |ui| {
            ui.label(first);
            changed |= ui
                .add(egui::DragValue::new(&mut s.mc.diffuse_samples).range(0..=MAX_SAMPLES_PER_FRAME))
                .changed();
            ui.end_row();
            ui.label(second);
            changed |= ui
                .add(egui::DragValue::new(&mut s.mc.specular_samples).range(0..=MAX_SAMPLES_PER_FRAME))
                .changed();
            ui.end_row();
        });
    }
    let mc = s.mode == ViewMode::Mc;
    changed |= ui
        .add_enabled(mc, egui::Checkbox::new(&mut s.mc.filtered, "filtered mip lookups"))
        .on_hover_text("filtered importance sampling (Křivánek & Colbert 2008): less noise, some bias")
        .on_disabled_hover_text("the accumulating modes read lod 0, so that they converge to the reference")
        .changed();
    if matches!(s.mode, ViewMode::Mc | ViewMode::Progressive) {
        changed |= ui
            .checkbox(&mut s.mc.cosine_diffuse, "cosine-weighted diffuse")
            .on_hover_text("instead of the lecture's uniform hemisphere")
            .changed();
    }
    if s.mode == ViewMode::Prefiltered {
        changed |= ui
            .checkbox(&mut s.multiscatter, "multiple-scattering compensation")
            .on_hover_text("Fdez-Agüera 2019 energy compensation of the split sum")
            .changed();
    }
    changed |= ui
        .checkbox(&mut s.prepass, "depth pre-pass")
        .on_hover_text("shade each covered pixel once (overdraw 1)")
        .changed();
    changed |= ui
        .checkbox(&mut s.count_overdraw, "count overdraw exactly (slower)")
        .on_hover_text(
            "per-pixel atomic counters in the shading pass; otherwise the adapter's \
             pipeline statistics, which llvmpipe takes before the depth test",
        )
        .changed();
    ui.horizontal(|ui| {
        ui.label("seed");
        changed |= ui.add(egui::DragValue::new(&mut s.seed)).changed();
    });
    let mut display_changed = false;
    if matches!(s.mode, ViewMode::Progressive | ViewMode::Reference) {
        ui.horizontal(|ui| {
            ui.label("stop at");
            display_changed |= ui
                .add(
                    egui::DragValue::new(&mut s.target_spp)
                        .range(0..=u64::MAX)
                        .suffix(" spp"),
                )
                .on_hover_text("0: never stop")
                .changed();
        });
    }
    let mut brdf = state.scene.brdf;
    egui::ComboBox::from_label("BRDF model")
        .selected_text(brdf.name())
        .show_ui(ui, |ui| {
            for m in BrdfModel::ALL {
                ui.selectable_value(&mut brdf, m, m.name());
            }
        });
    if brdf != state.scene.brdf {
        state.scene.brdf = brdf;
        state.changes.scene = true;
    }
    if ui.button("Restart accumulation").clicked() {
        out.restart = true;
    }
    if changed {
        state.settings_changed();
    }
    if display_changed {
        state.display_changed();
    }
}

fn display(ui: &mut egui::Ui, state: &mut ViewerState) {
    let s = &mut state.settings;
    let mut changed = false;
    ui.horizontal(|ui| {
        changed |= ui.radio_value(&mut s.exposure.physical, false, "manual EV").changed();
        changed |= ui
            .radio_value(&mut s.exposure.physical, true, "physical camera")
            .changed();
    });
    let e = &mut s.exposure;
    if e.physical {
        let c = &mut e.camera;
        changed |= ui
            .add(
                egui::Slider::new(&mut c.aperture, 1.0..=32.0)
                    .logarithmic(true)
                    .text("f-number"),
            )
            .changed();
        let mut inv = 1.0 / c.shutter_s.max(1e-6);
        if ui
            .add(
                egui::Slider::new(&mut inv, 1.0 / 30.0..=8000.0)
                    .logarithmic(true)
                    .text("1/shutter (1/s)"),
            )
            .changed()
        {
            c.shutter_s = 1.0 / inv.max(1e-6);
            changed = true;
        }
        changed |= ui
            .add(
                egui::Slider::new(&mut c.iso, 50.0..=12800.0)
                    .logarithmic(true)
                    .text("ISO"),
            )
            .changed();
        ui.label(format!("EV100 {:.2}", c.ev100()));
        changed |= ui
            .add(egui::Slider::new(&mut e.ev, -8.0..=8.0).text("compensation (stops)"))
            .changed();
    } else {
        changed |= ui
            .add(egui::Slider::new(&mut e.ev, -16.0..=16.0).text("exposure (EV)"))
            .changed();
    }
    egui::ComboBox::from_label("tone map")
        .selected_text(s.tonemap.name())
        .show_ui(ui, |ui| {
            for t in Tonemap::ALL {
                changed |= ui.selectable_value(&mut s.tonemap, t, t.name()).changed();
            }
        });
    if changed {
        state.display_changed();
    }
}

fn camera(ui: &mut egui::Ui, state: &mut ViewerState, info: &FrameInfo) {
    let mut moved = ui
        .add(egui::Slider::new(&mut state.orbit.vfov_deg, 5.0..=120.0).text("vertical fov °"))
        .changed();
    ui.horizontal(|ui| {
        if ui.button("Reset (R)").clicked() {
            state.orbit = state.home;
            moved = true;
        }
        ui.checkbox(&mut state.follow_viewport, "render at window size");
    });
    if moved {
        state.camera_moved();
    }
    let p = state.orbit.position();
    ui.label(format!(
        "position ({:.2}, {:.2}, {:.2}), distance {:.2}",
        p.x, p.y, p.z, state.orbit.distance
    ));
    ui.label(format!("image {}×{}", info.render_size.0, info.render_size.1));
    ui.label(RichText::new("drag: orbit · right/middle-drag or shift: pan · wheel: zoom · click: select").small());
}

fn material(ui: &mut egui::Ui, state: &mut ViewerState) {
    let Some((index, shared)) = state.selected_material() else {
        ui.label("click a sphere to edit its material");
        return;
    };
    let (name, m) = &mut state.scene.materials[index];
    ui.label(RichText::new(name.as_str()).strong());
    if shared > 1 {
        ui.label(RichText::new(format!("shared by {shared} spheres")).small());
    }
    let mut changed = false;
    ui.horizontal(|ui| {
        let mut rgb = m.base_color.to_array();
        if ui.color_edit_button_rgb(&mut rgb).changed() {
            m.base_color = Vec3::from_array(rgb).clamp(Vec3::ZERO, Vec3::ONE);
            changed = true;
        }
        ui.label(format!(
            "base colour (linear) {:.3} {:.3} {:.3}",
            m.base_color.x, m.base_color.y, m.base_color.z
        ));
    });
    changed |= ui
        .add(egui::Slider::new(&mut m.metallic, 0.0..=1.0).text("metallic"))
        .changed();
    changed |= ui
        .add(egui::Slider::new(&mut m.roughness, 0.0..=1.0).text("roughness"))
        .changed();
    let mut alpha = m.roughness * m.roughness;
    if ui
        .add(egui::Slider::new(&mut alpha, 0.0..=1.0).text("α = roughness²"))
        .changed()
    {
        m.roughness = alpha.max(0.0).sqrt();
        changed = true;
    }
    ui.horizontal(|ui| {
        ui.label("dielectric F0");
        for c in 0..3 {
            changed |= ui
                .add(egui::DragValue::new(&mut m.f0[c]).range(0.0..=1.0).speed(0.002))
                .changed();
        }
    });
    changed |= ui
        .add(egui::Slider::new(&mut m.specular, 0.0..=1.0).text("specular strength"))
        .changed();
    changed |= mask_editor(ui, "roughness mask", &mut m.roughness_mask);
    ui.separator();
    changed |= ui
        .add(egui::Slider::new(&mut m.clearcoat, 0.0..=1.0).text("clear coat"))
        .changed();
    changed |= ui
        .add(egui::Slider::new(&mut m.clearcoat_f0, 0.0..=0.2).text("coat F0"))
        .changed();
    changed |= ui
        .add(egui::Slider::new(&mut m.clearcoat_white, 0.0..=1.0).text("white layer opacity"))
        .changed();
    changed |= mask_editor(ui, "white layer mask", &mut m.clearcoat_mask);
    if ui.button("Deselect (Esc)").clicked() {
        state.selected = None;
    }
    if changed {
        state.changes.scene = true;
    }
}

/// The kinds of mask the panel offers.
#[derive(Clone, Copy, PartialEq, Eq)]
enum MaskKind {
    None,
    Constant,
    Stripes,
    Checker,
    Gradient,
    Image,
}

fn mask_kind(m: &Option<Mask>) -> MaskKind {
    match m {
        None => MaskKind::None,
        Some(Mask::Constant(_)) => MaskKind::Constant,
        Some(Mask::Stripes { .. }) => MaskKind::Stripes,
        Some(Mask::Checker { .. }) => MaskKind::Checker,
        Some(Mask::Gradient) => MaskKind::Gradient,
        Some(Mask::Image(_)) => MaskKind::Image,
    }
}

/// A mask chooser; true when the mask changed. An image mask (from a scene
/// file) can be kept or replaced, not created here.
fn mask_editor(ui: &mut egui::Ui, label: &str, mask: &mut Option<Mask>) -> bool {
    let kind = mask_kind(mask);
    let mut chosen = kind;
    let names = [
        (MaskKind::None, "none"),
        (MaskKind::Constant, "constant"),
        (MaskKind::Stripes, "stripes"),
        (MaskKind::Checker, "checker"),
        (MaskKind::Gradient, "gradient"),
    ];
    let shown = names.iter().find(|(k, _)| *k == kind).map_or("image", |(_, n)| n);
    egui::ComboBox::from_label(label)
        .selected_text(shown)
        .show_ui(ui, |ui| {
            for (k, n) in names {
                ui.selectable_value(&mut chosen, k, n);
            }
            if kind == MaskKind::Image {
                ui.selectable_value(&mut chosen, MaskKind::Image, "image (scene file)");
            }
        });
    let mut changed = false;
    if chosen != kind {
        *mask = match chosen {
            MaskKind::None => None,
            MaskKind::Constant => Some(Mask::Constant(0.5)),
            MaskKind::Stripes => Some(Mask::Stripes { count: 8 }),
            MaskKind::Checker => Some(Mask::Checker { count: 8 }),
            MaskKind::Gradient => Some(Mask::Gradient),
            MaskKind::Image => mask.take(),
        };
        changed = true;
    }
    match mask {
        Some(Mask::Constant(v)) => {
            changed |= ui.add(egui::Slider::new(v, 0.0..=1.0).text("value")).changed();
        }
        Some(Mask::Stripes { count }) | Some(Mask::Checker { count }) => {
            changed |= ui
                .add(egui::DragValue::new(count).range(1..=4096).prefix("count "))
                .changed();
        }
        _ => {}
    }
    changed
}

/// The image, fitted to the central area with its aspect kept, and the
/// mouse on it.
fn image_view(
    ui: &mut egui::Ui,
    state: &mut ViewerState,
    info: &FrameInfo,
    image: Option<egui::TextureId>,
    out: &mut UiOutput,
) {
    let avail = ui.available_rect_before_wrap();
    let ppp = ui.ctx().pixels_per_point();
    out.viewport_px = Some((
        (avail.width() * ppp).round().max(1.0) as usize,
        (avail.height() * ppp).round().max(1.0) as usize,
    ));
    let (w, h) = (info.render_size.0.max(1) as f32, info.render_size.1.max(1) as f32);
    let scale = (avail.width() / w).min(avail.height() / h);
    let size = egui::vec2(w * scale, h * scale);
    let rect = egui::Rect::from_center_size(avail.center(), size);
    let response = ui.allocate_rect(rect, egui::Sense::click_and_drag());
    if let Some(id) = image {
        ui.painter().image(
            id,
            rect,
            egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0)),
            Color32::WHITE,
        );
    }
    if let Some((c, r)) = state.selected.and_then(|i| pick::sphere_outline(&state.scene, i)) {
        // Image pixels to screen points.
        let k = rect.width() / state.scene.width.max(1) as f32;
        let centre = rect.min + egui::vec2(c.x, c.y) * k;
        ui.painter().with_clip_rect(rect).circle_stroke(
            centre,
            r * k + 2.0,
            egui::Stroke::new(1.5, Color32::from_rgb(255, 200, 60)),
        );
    }
    let shift = ui.input(|i| i.modifiers.shift);
    // The pointer's motion this frame, also on the frame the button comes
    // up: a slow frame (a software adapter) may hold the last motion and
    // the release together, and that motion is part of the drag.
    let d = ui.input(|i| i.pointer.delta());
    let by = |b| response.dragged_by(b) || response.drag_stopped_by(b);
    if d != egui::Vec2::ZERO {
        use egui::PointerButton::{Middle, Primary, Secondary};
        if by(Secondary) || by(Middle) || (shift && by(Primary)) {
            state.orbit.pan(d.x, d.y, rect.height());
            state.camera_moved();
        } else if by(Primary) {
            state.orbit.orbit(d.x, d.y);
            state.camera_moved();
        }
    }
    if response.hovered() {
        let scroll = ui.input(|i| i.smooth_scroll_delta.y);
        if scroll != 0.0 {
            // A wheel notch is about 50 points of smooth scroll.
            state.orbit.zoom(scroll / 50.0);
            state.camera_moved();
        }
    }
    if response.clicked() {
        if let Some(pos) = response.interact_pointer_pos() {
            let px = pick::to_image_pixel(
                Vec2::new(pos.x, pos.y),
                Vec2::new(rect.min.x, rect.min.y),
                Vec2::new(rect.width(), rect.height()),
                state.scene.width,
                state.scene.height,
            );
            select(state, px.and_then(|p| pick::pick_sphere(&state.scene, p)));
        }
    }
}

fn select(state: &mut ViewerState, sphere: Option<usize>) {
    state.selected = sphere;
    if let Some((m, _)) = state.selected_material() {
        let name = state.scene.materials[m].0.clone();
        state.info(format!("selected sphere {} ({name})", sphere.unwrap_or(0)));
    }
}

fn keys(ui: &mut egui::Ui, state: &mut ViewerState, out: &mut UiOutput) {
    if ui.ctx().egui_wants_keyboard_input() {
        return;
    }
    use egui::Key;
    let (pressed, shift) = ui.input(|i| {
        let keys = [
            Key::ArrowLeft,
            Key::ArrowRight,
            Key::ArrowUp,
            Key::ArrowDown,
            Key::Plus,
            Key::Equals,
            Key::Minus,
            Key::PageUp,
            Key::PageDown,
            Key::R,
            Key::Home,
            Key::P,
            Key::F12,
            Key::X,
            Key::Escape,
        ];
        (
            keys.into_iter().filter(|&k| i.key_pressed(k)).collect::<Vec<_>>(),
            i.modifiers.shift,
        )
    });
    let mut moved = false;
    for k in pressed {
        let a = KEY_ORBIT_RADIANS;
        match (k, shift) {
            (Key::ArrowLeft, false) => state.orbit.orbit_radians(a, 0.0),
            (Key::ArrowRight, false) => state.orbit.orbit_radians(-a, 0.0),
            (Key::ArrowUp, false) => state.orbit.orbit_radians(0.0, a),
            (Key::ArrowDown, false) => state.orbit.orbit_radians(0.0, -a),
            (Key::ArrowLeft, true) => state.orbit.pan(-20.0, 0.0, 720.0),
            (Key::ArrowRight, true) => state.orbit.pan(20.0, 0.0, 720.0),
            (Key::ArrowUp, true) => state.orbit.pan(0.0, -20.0, 720.0),
            (Key::ArrowDown, true) => state.orbit.pan(0.0, 20.0, 720.0),
            (Key::Plus | Key::Equals | Key::PageUp, _) => state.orbit.zoom(1.0),
            (Key::Minus | Key::PageDown, _) => state.orbit.zoom(-1.0),
            (Key::R | Key::Home, _) => state.orbit = state.home,
            (Key::P | Key::F12, _) => {
                out.screenshot = Some(ShotKind::Png);
                continue;
            }
            (Key::X, _) => {
                out.screenshot = Some(ShotKind::Exr);
                continue;
            }
            (Key::Escape, _) => {
                state.selected = None;
                continue;
            }
            _ => continue,
        }
        moved = true;
    }
    if moved {
        state.camera_moved();
    }
}
