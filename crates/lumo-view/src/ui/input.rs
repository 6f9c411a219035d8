//! The image in the central area and the input on it: mouse drags orbit
//! and pan the camera, the wheel zooms, a click picks a sphere
//! ([`crate::pick`]); keys orbit, pan, zoom, reset, take screenshots and
//! deselect (when no text field has focus).

use super::{FrameInfo, UiOutput};
use crate::orbit::KEY_ORBIT_RADIANS;
use crate::pick;
use crate::state::ViewerState;
use egui::Color32;
use lumo_app::output::OutputKind;
use lumo_core::glam::Vec2;

/// The image, fitted to the central area with its aspect kept, and the
/// mouse on it.
pub(super) fn image_view(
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
    let rect = image_rect(avail, (w, h), ppp);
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

pub(super) fn keys(ui: &mut egui::Ui, state: &mut ViewerState, out: &mut UiOutput) {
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
                out.screenshot = Some(OutputKind::Png);
                continue;
            }
            (Key::X, _) => {
                out.screenshot = Some(OutputKind::Exr);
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

/// Where the image of `w × h` pixels goes in `avail` (points, `ppp`
/// pixels per point): as large as fits, centred — and, where that is its
/// own size give or take the rounding of the viewport to whole pixels (the
/// image follows the viewport), exactly one texel per screen pixel from a
/// whole-pixel corner. Otherwise the bilinear lookup of egui's image would
/// blur every edge by the fraction of a pixel the centring left (a page's
/// canvas read back against `lumo render` showed it).
fn image_rect(avail: egui::Rect, (w, h): (f32, f32), ppp: f32) -> egui::Rect {
    let one = 1.0 / ppp;
    let mut scale = (avail.width() / w).min(avail.height() / h);
    // One to one if that overflows the area by at most a pixel (the
    // viewport's size was rounded to whole pixels) and leaves at most 2 %.
    let overflow = (w * one - avail.width()).max(h * one - avail.height());
    if overflow <= one && scale < one * 1.02 {
        scale = one;
    }
    let size = egui::vec2(w * scale, h * scale);
    let min = avail.center() - size / 2.0;
    let snapped = egui::pos2((min.x * ppp).round() / ppp, (min.y * ppp).round() / ppp);
    egui::Rect::from_min_size(snapped, size)
}

#[cfg(test)]
mod tests {
    use super::image_rect;

    #[test]
    fn an_image_that_fits_is_drawn_one_texel_per_pixel_from_a_whole_pixel() {
        let avail = egui::Rect::from_min_size(egui::pos2(0.0, 0.0), egui::vec2(580.4, 388.0));
        for ppp in [1.0f32, 1.5, 2.0] {
            let (w, h) = ((580.4 * ppp).round(), 388.0 * ppp);
            let r = image_rect(avail, (w, h), ppp);
            assert!(
                (r.width() * ppp - w).abs() < 1e-3 && (r.height() * ppp - h).abs() < 1e-3,
                "{ppp}: {r:?}"
            );
            let px = r.min * ppp;
            assert!(
                (px.x - px.x.round()).abs() < 1e-3 && (px.y - px.y.round()).abs() < 1e-3,
                "{ppp}: {r:?}"
            );
        }
        // A small image in a large area is scaled up to fit, centred (to
        // the whole pixel).
        let r = image_rect(avail, (100.0, 50.0), 1.0);
        assert!(
            (r.width() - 580.4).abs() < 1e-3 && (r.center().y - 194.0).abs() <= 0.5,
            "{r:?}"
        );
    }
}
