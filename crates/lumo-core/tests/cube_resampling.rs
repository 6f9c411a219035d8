//! `CubeMap::from_equirect` computes its taps' equirect coordinates for two
//! faces and reuses them by symmetry: it must equal resampling every face
//! through its own directions (the straightforward definition, below).

use lumo_core::environment::cube::{face_dir, CubeLevel, CubeMap, EQUIRECT_TO_CUBE_SUBSAMPLES};
use lumo_core::environment::equirect::Equirect;
use lumo_core::glam::Vec3;
use lumo_core::image::Image;
use lumo_core::sampling::{pcg_hash, texel_box_mean};

fn per_face_level0(eq: &Equirect, size: usize) -> CubeLevel {
    let k = EQUIRECT_TO_CUBE_SUBSAMPLES;
    let face = |f: usize| -> Vec<Vec3> {
        let mut out = Vec::with_capacity(size * size);
        for y in 0..size {
            for x in 0..size {
                out.push(texel_box_mean(x, y, size, size, k, |s, t| {
                    eq.lookup(face_dir(f, 2.0 * s - 1.0, 2.0 * t - 1.0).normalize())
                }));
            }
        }
        out
    };
    CubeLevel::new(size, [face(0), face(1), face(2), face(3), face(4), face(5)])
}

#[test]
fn symmetric_resampling_equals_per_face_resampling() {
    // Detail everywhere, across the u seam and at the poles: hashed texels
    // with a 255:1 range per channel and a bright channel.
    let (w, h) = (64, 32);
    let pixels = (0..w * h)
        .map(|i| {
            let r = pcg_hash(i as u32);
            Vec3::new(
                (r & 0xff) as f32 / 255.0,
                ((r >> 8) & 0xff) as f32 / 255.0 + 0.1,
                ((r >> 16) & 0xff) as f32 * 40.0,
            )
        })
        .collect();
    let eq = Equirect::new(Image::from_pixels(w, h, pixels).unwrap());
    for size in [1, 3, 16, 32] {
        let fast = CubeMap::from_equirect(&eq, size);
        let slow = per_face_level0(&eq, size);
        let mut worst = 0.0f32;
        for f in 0..6 {
            for (a, b) in fast.levels[0].faces[f].iter().zip(&slow.faces[f]) {
                worst = worst.max((*a - *b).abs().max_element() / b.abs().max_element().max(1e-3));
            }
        }
        eprintln!("size {size}: worst relative difference {worst:.2e}");
        // A few ulps of u and v move bilinear weights by ~1e-6 of a texel
        // step; neighbouring texels differ by up to 255×.
        assert!(worst < 1e-4, "size {size}: {worst}");
    }
}
