//! Scalar masks on a surface's UVs: roughness masks and clear-coat masks.
//! Masks are data, not colour: values in [0, 1], never sRGB-decoded.
//!
//! UVs of a sphere, of its object-space normal n: u = 0.5 + atan2(n.x, n.z)/(2π),
//! v = acos(n.y)/π (v = 0 at the top; u = ½ faces +Z, the seam is at −Z).

use glam::Vec2;
use std::sync::Arc;

/// A mask: a procedural pattern or an image (bilinear, wrapping in u,
/// clamped in v — the same texel convention as environment maps).
#[derive(Clone, Debug, PartialEq)]
pub enum Mask {
    /// The same value everywhere.
    Constant(f32),
    /// `count` vertical stripes in u, alternately 1 and 0 (a stripe starts at u = 0 with 1).
    Stripes { count: u32 },
    /// A checkerboard of `count` × `count/2` cells, 1 in the cell at (0, 0).
    Checker { count: u32 },
    /// A linear ramp in u from 0 to 1.
    Gradient,
    /// An image, row 0 at v = 0.
    Image(Arc<MaskImage>),
}

#[derive(Debug, PartialEq)]
pub struct MaskImage {
    pub width: usize,
    pub height: usize,
    pub values: Vec<f32>,
}

impl Mask {
    /// Parse a built-in mask name: `stripes`, `stripes:N`, `checker`,
    /// `checker:N`, `gradient`, or a number in [0, 1]. `None` if not built in
    /// (then the caller treats it as an image path).
    pub fn builtin(name: &str) -> Option<Result<Mask, String>> {
        let (head, arg) = match name.split_once(':') {
            Some((h, a)) => (h, Some(a)),
            None => (name, None),
        };
        let count = |default: u32| -> Result<u32, String> {
            match arg {
                None => Ok(default),
                Some(a) => a
                    .parse::<u32>()
                    .ok()
                    .filter(|&n| (1..=4096).contains(&n))
                    .ok_or_else(|| format!("bad mask count '{a}' in '{name}' (expected 1..4096)")),
            }
        };
        match head {
            "stripes" => Some(count(8).map(|count| Mask::Stripes { count })),
            "checker" => Some(count(8).map(|count| Mask::Checker { count })),
            "gradient" => Some(Ok(Mask::Gradient)),
            _ => name.parse::<f32>().ok().map(|v| {
                if (0.0..=1.0).contains(&v) {
                    Ok(Mask::Constant(v))
                } else {
                    Err(format!("mask value {v} outside [0, 1]"))
                }
            }),
        }
    }

    /// The mask's value at `uv`, in [0, 1].
    pub fn sample(&self, uv: Vec2) -> f32 {
        let u = uv.x - uv.x.floor();
        let v = uv.y.clamp(0.0, 1.0);
        match self {
            Mask::Constant(c) => *c,
            Mask::Stripes { count } => {
                let k = (u * *count as f32).floor() as u32;
                if k.is_multiple_of(2) {
                    1.0
                } else {
                    0.0
                }
            }
            Mask::Checker { count } => {
                let rows = (*count / 2).max(1);
                let i = (u * *count as f32).floor() as u32;
                let j = ((v * rows as f32).floor() as u32).min(rows - 1);
                if (i + j).is_multiple_of(2) {
                    1.0
                } else {
                    0.0
                }
            }
            Mask::Gradient => u,
            Mask::Image(img) => img.bilinear(u, v),
        }
    }
}

impl MaskImage {
    /// Bilinear lookup with texel (x, y) at ((x + 0.5)/W, (y + 0.5)/H),
    /// wrapping in u and clamping in v.
    pub fn bilinear(&self, u: f32, v: f32) -> f32 {
        if self.width == 0 || self.height == 0 {
            return 0.0;
        }
        let t = crate::math::BilinearTaps::wrap_u(u, v, self.width, self.height);
        let [a, b, c, d] = t.index.map(|i| self.values[i]);
        t.blend(a, b, c, d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn builtin_masks() {
        let s = Mask::builtin("stripes:4").unwrap().unwrap();
        assert_eq!(s.sample(Vec2::new(0.1, 0.5)), 1.0);
        assert_eq!(s.sample(Vec2::new(0.3, 0.5)), 0.0);
        let c = Mask::builtin("checker").unwrap().unwrap();
        assert_eq!(c.sample(Vec2::new(0.01, 0.01)), 1.0);
        assert_eq!(c.sample(Vec2::new(0.13, 0.01)), 0.0);
        assert!(Mask::builtin("stripes:0").unwrap().is_err());
        assert!(Mask::builtin("mask.png").is_none());
        assert_eq!(Mask::builtin("0.25").unwrap().unwrap(), Mask::Constant(0.25));
    }
    #[test]
    fn image_mask_wraps_in_u() {
        let img = MaskImage {
            width: 2,
            height: 1,
            values: vec![0.0, 1.0],
        };
        // u = 0 lies halfway between texel 1 (wrapped) and texel 0.
        assert!((img.bilinear(0.0, 0.5) - 0.5).abs() < 1e-6);
        assert!((img.bilinear(0.75, 0.5) - 1.0).abs() < 1e-6);
    }
}
