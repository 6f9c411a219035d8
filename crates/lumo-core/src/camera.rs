//! Pinhole camera. Pixel (i, j): i to the right, j down; continuous pixel
//! coordinates (x, y) ∈ [0, W) × [0, H), pixel (i, j) covering
//! [i, i+1) × [j, j+1). The image's right is cross(forward, up).

use glam::Vec3;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub position: Vec3,
    pub target: Vec3,
    pub up: Vec3,
    /// Vertical field of view, degrees.
    pub vfov_deg: f32,
}

/// A camera prepared for one image size.
#[derive(Clone, Copy, Debug)]
pub struct CameraRays {
    origin: Vec3,
    forward: Vec3,
    right: Vec3,
    up: Vec3,
    tan_half_v: f32,
    aspect: f32,
    width: f32,
    height: f32,
}

impl Camera {
    /// Checks that position ≠ target, up not parallel to the view, 0 < vfov < 180.
    pub fn validate(&self) -> Result<(), String> {
        let f = self.target - self.position;
        if !f.is_finite() || f.length() < 1e-9 {
            return Err("camera position and target coincide".into());
        }
        if f.normalize().cross(self.up).length() < 1e-6 {
            return Err("camera up is parallel to the view direction".into());
        }
        if !(self.vfov_deg > 0.0 && self.vfov_deg < 180.0) {
            return Err(format!("camera vfov {} outside (0, 180) degrees", self.vfov_deg));
        }
        Ok(())
    }

    pub fn rays(&self, width: usize, height: usize) -> CameraRays {
        let forward = (self.target - self.position).normalize();
        let right = forward.cross(self.up).normalize();
        let up = right.cross(forward);
        CameraRays {
            origin: self.position,
            forward,
            right,
            up,
            tan_half_v: (self.vfov_deg.to_radians() * 0.5).tan(),
            aspect: width as f32 / height as f32,
            width: width as f32,
            height: height as f32,
        }
    }
}

impl CameraRays {
    pub fn origin(&self) -> Vec3 {
        self.origin
    }

    /// Unit direction through continuous pixel coordinates (x, y).
    #[inline]
    pub fn direction(&self, x: f32, y: f32) -> Vec3 {
        // Per ray: x·(2/W), y·(2/H) (the reciprocals folded by the compiler
        // only if we ask: they are per-camera constants).
        let a = (x * (2.0 / self.width) - 1.0) * (self.tan_half_v * self.aspect);
        let b = (1.0 - y * (2.0 / self.height)) * self.tan_half_v;
        (self.forward + self.right * a + self.up * b).normalize()
    }
}
