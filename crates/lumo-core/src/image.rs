//! A linear-radiance RGB image: the one currency between loaders, renderers
//! and writers. Values are scene-referred radiance in W/(m²·sr) per channel
//! (or whatever the source file holds for environment maps); rows top first.

use glam::Vec3;

/// Row-major linear RGB image, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    pub width: usize,
    pub height: usize,
    pub pixels: Vec<Vec3>,
}

impl Image {
    /// A `width`×`height` image filled with `value`.
    pub fn filled(width: usize, height: usize, value: Vec3) -> Self {
        Self {
            width,
            height,
            pixels: vec![value; width * height],
        }
    }

    /// Wrap existing pixels; `None` when the count does not match.
    pub fn from_pixels(width: usize, height: usize, pixels: Vec<Vec3>) -> Option<Self> {
        (pixels.len() == width * height).then_some(Self { width, height, pixels })
    }

    #[inline]
    pub fn get(&self, x: usize, y: usize) -> Vec3 {
        self.pixels[y * self.width + x]
    }

    #[inline]
    pub fn set(&mut self, x: usize, y: usize, v: Vec3) {
        self.pixels[y * self.width + x] = v;
    }

    /// Replace NaN, ±Inf and negative channel values by 0 and return how many
    /// texels had at least one such channel (the loaders warn with this count).
    pub fn sanitize(&mut self) -> usize {
        let mut bad = 0;
        for p in &mut self.pixels {
            let ok = |c: f32| c.is_finite() && c >= 0.0;
            if !(ok(p.x) && ok(p.y) && ok(p.z)) {
                bad += 1;
                let fix = |c: f32| if c.is_finite() && c > 0.0 { c } else { 0.0 };
                *p = Vec3::new(fix(p.x), fix(p.y), fix(p.z));
            }
        }
        bad
    }
}
