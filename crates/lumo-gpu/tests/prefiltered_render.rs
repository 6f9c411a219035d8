//! The renderer's prefiltered mode (split sum from a baked IBL, the built-in
//! sky's sun extracted as a cap light) against lumo-core's
//! `estimate::prefiltered::shade_sample` at every pixel centre's ray
//! hit: the same estimator through the GPU's half-float cube — the built-in
//! scenes, and the spheres under glTF rough clear coats (the coat's second
//! DFG table, COAT_LOBE's, and its lookup at the coat's roughness).

use lumo_core::environment::builtin::builtin_image;
use lumo_core::environment::Environment;
use lumo_core::estimate::caps::CapSample;
use lumo_core::estimate::prefiltered::shade_sample;
use lumo_core::estimate::Mode;
use lumo_core::estimate::ShadingFrame;
use lumo_core::glam::Vec2;
use lumo_core::material::COAT_LOBE;
use lumo_core::scene::Scene;
use lumo_gpu::environment::GpuEnvironment;
use lumo_gpu::renderer::{RenderOptions, Renderer};
use lumo_gpu::{Adapter, GpuContext};

#[test]
fn prefiltered_mode_matches_lumo_core_split_sum() {
    let ctx = GpuContext::new(Adapter::Auto).expect("a GPU device (lavapipe in CI)");
    for (scene_name, multiscatter) in [("spheres", false), ("layered", true), ("rough-coat", false)] {
        let mut s = Scene::builtin(if scene_name == "layered" { "layered" } else { "spheres" }).unwrap();
        if scene_name == "rough-coat" {
            // Every preset and roughness under a coat of roughness 0.3.
            for (_, m) in &mut s.materials {
                m.clearcoat = 1.0;
                m.clearcoat_roughness = 0.3;
            }
        }
        s.width = 192;
        s.height = 192;
        let rotation = 40.0;
        let env = Environment::from_equirect(builtin_image("sky").unwrap(), rotation, 1.5);
        let genv = GpuEnvironment::upload(&ctx, &env);
        let mut ibl = lumo_cpu::bake::bake_ibl(&s, &env, &|_| {});
        ibl.multiscatter = multiscatter;
        assert_eq!(ibl.lights.len(), 1, "the sky's sun is extracted");
        // The bake adds the coat lobe's table where a rough coat needs it.
        if s.materials.iter().any(|(_, m)| m.has_rough_coat()) {
            assert!(ibl.dfg_of(COAT_LOBE).is_some(), "{scene_name}: no COAT_LOBE table");
        }
        let mut r = Renderer::new(&ctx, &s, &genv, RenderOptions::default()).unwrap();
        r.set_prefiltered(&ctx, Some((&ibl, rotation))).unwrap();
        assert_eq!(r.mode(), Mode::Prefiltered);
        r.render_frame(&ctx);
        let img = r.read_image(&ctx).unwrap();

        let rays = s.camera.rays(s.width, s.height);
        let (mut num, mut den, mut worst, mut n, mut off) = (0.0f64, 0.0f64, 0.0f32, 0, 0);
        // How far the image is from the same materials without their coats.
        let mut uncoated = 0.0f64;
        for y in 0..s.height {
            for x in 0..s.width {
                let d = rays.direction(x as f32 + 0.5, y as f32 + 0.5);
                let Some(h) = s.intersect(rays.origin(), d) else {
                    continue;
                };
                // Away from silhouettes (grazing n·v) and mask edges, where
                // one pixel centre's tiny shift flips the value.
                if h.normal.dot(-d) < 0.3 {
                    continue;
                }
                let m = &s.materials[h.material].1;
                let uv = if m.needs_uv() { h.uv() } else { Vec2::ZERO };
                let sp = m.at(uv, s.brdf);
                let sf = ShadingFrame::new(h.normal, -d);
                // The split sum of the map's remainder plus the extracted
                // sun's sample 0 of this pixel (frame 0 of seed 0's plan).
                let cs = CapSample::at_pixel(0, x as u32, y as u32, 0);
                let want = shade_sample(&ibl, &sp, &sf, cs);
                let got = img.get(x, y);
                let bare = lumo_core::material::SurfacePoint { clearcoat: 0.0, ..sp };
                uncoated += (got - shade_sample(&ibl, &bare, &sf, cs)).abs().element_sum() as f64;
                num += (got - want).abs().element_sum() as f64;
                den += want.abs().element_sum() as f64;
                if !m.needs_uv() {
                    let rel = (got - want).abs().max_element() / (want.max_element() + 0.01);
                    worst = worst.max(rel);
                    off += (rel > 0.01) as usize;
                }
                n += 1;
            }
        }
        let mean = num / den;
        let uncoated = uncoated / den;
        eprintln!(
            "{scene_name} (multiscatter {multiscatter}): {n} pixels, mean |Δ|/mean {mean:.2e}, worst unmasked rel \
             {worst:.2e}, {off} pixels > 1 % off; uncoated {uncoated:.2e}"
        );
        if scene_name == "rough-coat" {
            // Measured on lavapipe: 5.6e-2, 190× the error.
            assert!(
                uncoated > 30.0 * mean,
                "the rough coats change little: {uncoated} vs {mean}"
            );
        }
        assert!(n > 3000, "{n}");
        // Half-float cube texels (4.9e-4) and the filtering hardware's
        // fixed-point weights (tests/parity_prefiltered.rs: 4e-4 per lookup)
        // on average; a few mirror pixels next to the sun's disc (contrast
        // 10⁴ within a texel, where 8-bit filter weights move the value by
        // ~3 %) are the worst (measured on lavapipe: 3.2 %, 0.17 % of pixels
        // beyond 1 %).
        assert!(mean < 2e-3, "{scene_name}: {mean}");
        assert!(worst < 0.1, "{scene_name}: {worst}");
        assert!(off * 200 <= n, "{scene_name}: {off} of {n} beyond 1 %");
    }
}

/// Leaving the prefiltered mode restores mc exactly.
#[test]
fn prefiltered_mode_switches_back() {
    let ctx = GpuContext::new(Adapter::Auto).expect("a GPU device (lavapipe in CI)");
    let mut s = Scene::spheres();
    s.width = 64;
    s.height = 64;
    let env = Environment::from_equirect(builtin_image("axes").unwrap(), 0.0, 1.0);
    let genv = GpuEnvironment::upload(&ctx, &env);
    let ibl = lumo_cpu::bake::bake_ibl(&s, &env, &|_| {});
    let mut r = Renderer::new(&ctx, &s, &genv, RenderOptions::default()).unwrap();
    r.render_frame(&ctx);
    let mc = r.read_image(&ctx).unwrap();
    r.set_prefiltered(&ctx, Some((&ibl, 0.0))).unwrap();
    r.render_frame(&ctx);
    assert_eq!(r.samples_per_pixel(), 1, "the split sum samples nothing");
    let pre = r.read_image(&ctx).unwrap();
    assert_ne!(pre.pixels, mc.pixels);
    r.set_prefiltered(&ctx, None).unwrap();
    assert_eq!(r.mode(), Mode::Mc);
    r.render_frame(&ctx);
    assert_eq!(r.read_image(&ctx).unwrap().pixels, mc.pixels);
}
