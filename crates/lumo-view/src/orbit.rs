//! The orbit camera: the viewer's camera as a point on a sphere around a
//! target — yaw about the scene's up axis, pitch above the horizontal
//! plane, distance — so that dragging turns the scene, panning slides the
//! target in the image plane and zooming scales the distance. Pure maths;
//! it produces a lumo-core [`Camera`], the one every renderer reads.
//!
//! The frame: `up` is the scene camera's up (normalised), `axis_z` the
//! direction from the target to the starting position with its `up`
//! component removed, `axis_x = up × axis_z`. A (yaw, pitch) pair places the
//! camera at `target + distance · (cos pitch (sin yaw x + cos yaw z) + sin pitch up)`,
//! so (0, pitch₀) is the scene's own camera.

use lumo_core::camera::Camera;
use lumo_core::glam::Vec3;

/// Pitch stays this far (radians, ~0.57°) from the poles, so the view
/// direction never becomes parallel to `up` (`Camera::validate` refuses that).
const POLE_MARGIN: f32 = 0.01;
/// Radians of orbit per pixel of drag.
pub const ORBIT_RADIANS_PER_PIXEL: f32 = 0.006;
/// Distance factor per zoom step (a mouse-wheel notch or a key press).
pub const ZOOM_STEP: f32 = 0.9;
/// Radians per orbit key press.
pub const KEY_ORBIT_RADIANS: f32 = 0.05;
const MIN_DISTANCE: f32 = 1e-3;
const MAX_DISTANCE: f32 = 1e6;

/// A camera orbiting a target.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orbit {
    pub target: Vec3,
    pub distance: f32,
    /// Radians about `up`, 0 at the starting view.
    pub yaw: f32,
    /// Radians above the plane normal to `up`.
    pub pitch: f32,
    pub vfov_deg: f32,
    up: Vec3,
    axis_x: Vec3,
    axis_z: Vec3,
}

impl Orbit {
    /// The orbit that reproduces `camera` exactly (position, target, vfov).
    /// `camera` must be valid (`Camera::validate`): position ≠ target and
    /// up not parallel to the view.
    pub fn from_camera(camera: &Camera) -> Orbit {
        let up = camera.up.try_normalize().unwrap_or(Vec3::Y);
        let offset = camera.position - camera.target;
        let distance = offset.length().clamp(MIN_DISTANCE, MAX_DISTANCE);
        let dir = offset / offset.length().max(f32::MIN_POSITIVE);
        let horizontal = dir - up * dir.dot(up);
        // A view straight along `up` has no horizontal part: any axis
        // normal to `up` will do.
        let axis_z = horizontal
            .try_normalize()
            .unwrap_or_else(|| up.any_orthonormal_vector());
        let axis_x = up.cross(axis_z);
        let pitch = dir.dot(up).clamp(-1.0, 1.0).asin();
        let max = std::f32::consts::FRAC_PI_2 - POLE_MARGIN;
        Orbit {
            target: camera.target,
            distance,
            yaw: 0.0,
            pitch: pitch.clamp(-max, max),
            vfov_deg: camera.vfov_deg,
            up,
            axis_x,
            axis_z,
        }
    }

    /// Unit vector from the target to the camera.
    pub fn direction(&self) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        (self.axis_x * sy + self.axis_z * cy) * cp + self.up * sp
    }

    pub fn position(&self) -> Vec3 {
        self.target + self.direction() * self.distance
    }

    /// The camera this orbit describes.
    pub fn camera(&self) -> Camera {
        Camera {
            position: self.position(),
            target: self.target,
            up: self.up,
            vfov_deg: self.vfov_deg,
        }
    }

    /// Turn by a drag of (dx, dy) pixels: dragging right turns the scene to
    /// the right (the camera moves left), dragging down tilts the scene
    /// towards the viewer (the camera rises).
    pub fn orbit(&mut self, dx: f32, dy: f32) {
        self.orbit_radians(-dx * ORBIT_RADIANS_PER_PIXEL, dy * ORBIT_RADIANS_PER_PIXEL);
    }

    /// Add `d_yaw`, `d_pitch` radians; pitch stays short of the poles and
    /// yaw is kept in (−π, π] so it never loses precision.
    pub fn orbit_radians(&mut self, d_yaw: f32, d_pitch: f32) {
        if !(d_yaw.is_finite() && d_pitch.is_finite()) {
            return;
        }
        let tau = std::f32::consts::TAU;
        self.yaw = (self.yaw + d_yaw + std::f32::consts::PI).rem_euclid(tau) - std::f32::consts::PI;
        let max = std::f32::consts::FRAC_PI_2 - POLE_MARGIN;
        self.pitch = (self.pitch + d_pitch).clamp(-max, max);
    }

    /// Slide the target by a drag of (dx, dy) pixels in an image
    /// `viewport_height` pixels tall, so that the point under the cursor at
    /// the target's depth follows the cursor: one pixel is
    /// 2 d tan(vfov/2) / H world units there.
    pub fn pan(&mut self, dx: f32, dy: f32, viewport_height: f32) {
        if !(dx.is_finite() && dy.is_finite()) || viewport_height < 1.0 {
            return;
        }
        let world_per_pixel = 2.0 * self.distance * (self.vfov_deg.to_radians() * 0.5).tan() / viewport_height;
        let forward = -self.direction();
        let right = forward.cross(self.up).normalize();
        let up = right.cross(forward);
        self.target += (-right * dx + up * dy) * world_per_pixel;
    }

    /// Move closer (steps > 0) or farther (steps < 0) by [`ZOOM_STEP`] per step.
    pub fn zoom(&mut self, steps: f32) {
        if !steps.is_finite() {
            return;
        }
        self.distance = (self.distance * ZOOM_STEP.powf(steps)).clamp(MIN_DISTANCE, MAX_DISTANCE);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Vec3, b: Vec3, tol: f32) -> bool {
        (a - b).length() <= tol * (1.0 + b.length())
    }

    fn spheres_camera() -> Camera {
        lumo_core::scene::Scene::spheres().camera
    }

    #[test]
    fn starts_at_the_scene_camera() {
        for cam in [
            spheres_camera(),
            Camera {
                position: Vec3::new(3.0, 2.0, -1.0),
                target: Vec3::new(0.5, -0.5, 0.25),
                up: Vec3::Y,
                vfov_deg: 45.0,
            },
            // A tilted up vector: the frame follows it.
            Camera {
                position: Vec3::new(0.0, 0.0, 5.0),
                target: Vec3::ZERO,
                up: Vec3::new(1.0, 1.0, 0.0),
                vfov_deg: 20.0,
            },
        ] {
            let o = Orbit::from_camera(&cam);
            let c = o.camera();
            assert!(
                close(c.position, cam.position, 1e-5),
                "{:?} vs {:?}",
                c.position,
                cam.position
            );
            assert_eq!(c.target, cam.target);
            assert_eq!(c.vfov_deg, cam.vfov_deg);
            assert!(c.validate().is_ok());
        }
    }

    #[test]
    fn orbiting_keeps_distance_and_a_full_turn_returns() {
        let cam = spheres_camera();
        let mut o = Orbit::from_camera(&cam);
        o.orbit_radians(0.7, 0.3);
        assert!((o.position() - o.target).length() - 16.5 < 1e-4);
        // Dragging right by a quarter turn's pixels puts the camera at -X
        // (the scene turned right).
        let mut q = Orbit::from_camera(&cam);
        q.orbit(std::f32::consts::FRAC_PI_2 / ORBIT_RADIANS_PER_PIXEL, 0.0);
        assert!(
            close(q.position(), Vec3::new(-16.5, 0.0, 0.0), 1e-4),
            "{:?}",
            q.position()
        );
        // Four quarter turns: back home.
        for _ in 0..3 {
            q.orbit_radians(-std::f32::consts::FRAC_PI_2, 0.0);
        }
        assert!(close(q.position(), cam.position, 1e-4), "{:?}", q.position());
        assert!(q.yaw.abs() <= std::f32::consts::PI);
    }

    #[test]
    fn pitch_stops_short_of_the_poles() {
        let mut o = Orbit::from_camera(&spheres_camera());
        o.orbit(0.0, 1e6);
        let c = o.camera();
        assert!(c.validate().is_ok(), "{:?}", c.validate());
        assert!(c.position.y > 16.4, "dragging down raises the camera: {:?}", c.position);
        o.orbit(0.0, -1e7);
        assert!(o.camera().validate().is_ok());
        assert!(o.camera().position.y < -16.4);
        // Non-finite input (a broken event) changes nothing.
        let before = o;
        o.orbit(f32::NAN, 1.0);
        o.pan(f32::INFINITY, 0.0, 100.0);
        o.zoom(f32::NAN);
        assert_eq!(o, before);
    }

    #[test]
    fn panning_moves_the_target_in_the_image_plane_by_the_pixel_footprint() {
        let cam = spheres_camera();
        let mut o = Orbit::from_camera(&cam);
        // 100 px of a 1000 px tall view at distance 16.5, vfov 30°:
        // 100 · 2 · 16.5 · tan 15° / 1000 = 0.8842 world units.
        o.pan(100.0, 0.0, 1000.0);
        let expect = 100.0 * 2.0 * 16.5 * 15f32.to_radians().tan() / 1000.0;
        // Dragging right moves the scene right: the target moves left (-X).
        assert!(close(o.target, Vec3::new(-expect, 0.0, 0.0), 1e-5), "{:?}", o.target);
        assert!(close(o.position() - o.target, cam.position - cam.target, 1e-5));
        let mut v = Orbit::from_camera(&cam);
        v.pan(0.0, 50.0, 1000.0);
        assert!(
            close(v.target, Vec3::new(0.0, expect * 0.5, 0.0), 1e-5),
            "{:?}",
            v.target
        );
    }

    #[test]
    fn zoom_scales_distance_within_bounds() {
        let mut o = Orbit::from_camera(&spheres_camera());
        o.zoom(1.0);
        assert!((o.distance - 16.5 * ZOOM_STEP).abs() < 1e-4);
        o.zoom(-2.0);
        assert!((o.distance - 16.5 / ZOOM_STEP).abs() < 1e-3);
        o.zoom(1e6);
        assert_eq!(o.distance, MIN_DISTANCE);
        assert!(o.camera().validate().is_ok());
        o.zoom(-1e6);
        assert_eq!(o.distance, MAX_DISTANCE);
    }

    #[test]
    fn looking_straight_down_still_gives_a_valid_frame() {
        let cam = Camera {
            position: Vec3::new(0.0, 10.0, 0.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            vfov_deg: 30.0,
        };
        let o = Orbit::from_camera(&cam);
        assert!(o.camera().validate().is_ok());
        assert!(o.position().y > 9.99);
    }
}
