//! The `prefiltered` mode (split sum from baked data) against the truths it
//! approximates: white furnaces and the reference estimator.

use lumo_core::environment::builtin::builtin_image;
use lumo_core::environment::Environment;
use lumo_core::estimate::Mode;
use lumo_core::glam::Vec3;
use lumo_core::material::{Material, Preset};
use lumo_core::scene::Scene;
use lumo_cpu::{bake::bake_ibl, render, render_with, RenderSettings};

fn one_sphere(material: Material, w: usize) -> Scene {
    Scene::single_sphere(material, w)
}

/// Pixels well inside the sphere's disc (away from the silhouette).
#[test]
fn white_furnace_in_prefiltered_mode() {
    let env = Environment::from_equirect(builtin_image("white").unwrap(), 0.0, 1.0);
    let settings = RenderSettings {
        mode: Mode::Prefiltered,
        subpixel_samples: 4,
        ..RenderSettings::default()
    };
    // White Lambert: SH9 of a constant map is exact, E = π, L = 1.
    let lambert = one_sphere(
        Material {
            base_color: Vec3::ONE,
            specular: 0.0,
            ..Material::default()
        },
        32,
    );
    let img = render(&lambert, &env, &settings, &|_| {});
    for (x, y) in lambert.pixels_facing(0.35) {
        assert!(
            (img.get(x, y) - Vec3::ONE).abs().max_element() < 2e-3,
            "lambert {}",
            img.get(x, y)
        );
    }
    // A rough white metal (F0 = 1) with multiple-scattering compensation
    // reflects all of the light (Fdez-Agüera 2019): within the DFG table's
    // bilinear error, 1 %.
    let metal = one_sphere(
        Material {
            base_color: Vec3::ONE,
            metallic: 1.0,
            roughness: 0.8,
            ..Material::default()
        },
        32,
    );
    let mut ibl = bake_ibl(&metal, &env, &|_| {});
    ibl.multiscatter = true;
    let img = render_with(&metal, &env, Some(&ibl), &settings, &|_| {});
    for (x, y) in metal.pixels_facing(0.35) {
        assert!(
            (img.get(x, y) - Vec3::ONE).abs().max_element() < 0.01,
            "metal {}",
            img.get(x, y)
        );
    }
}

#[test]
fn prefiltered_approximates_the_reference_on_a_smooth_map() {
    // The split sum's errors (n = v = r, the Fresnel of the diffuse at n·v)
    // are smallest on smooth lighting; on `axes` (L = ½ + ½d) the mean
    // relative error over a sphere's interior is a few percent. Measured
    // 0.9 % (silver 0.15), 1.5 % (red plastic 0.3), 3.9 % (gold 0.5, where
    // n = v = r is worst); bound 6 %, the reference at 512 spp adding ~0.5 %.
    // A glTF rough clear coat (c = 1, roughness 0.3) over the red plastic:
    // its split sum, c (F0 A + B) × the prefiltered radiance about the
    // coat's reflection, has the same kind of error.
    let env = Environment::from_equirect(builtin_image("axes").unwrap(), 0.0, 1.0);
    let mut coated = Preset::RedPlastic.material(0.3);
    coated.clearcoat = 1.0;
    coated.clearcoat_roughness = 0.3;
    let cases = [
        ("gold 0.5", Preset::Gold.material(0.5)),
        ("red plastic 0.3", Preset::RedPlastic.material(0.3)),
        ("silver 0.15", Preset::Silver.material(0.15)),
        ("red plastic 0.3, rough coat 0.3", coated),
    ];
    for (name, material) in cases {
        let scene = one_sphere(material, 48);
        let pre = render(
            &scene,
            &env,
            &RenderSettings {
                mode: Mode::Prefiltered,
                subpixel_samples: 4,
                ..Default::default()
            },
            &|_| {},
        );
        let refr = render(
            &scene,
            &env,
            &RenderSettings {
                mode: Mode::Reference,
                reference_spp: 512,
                ..Default::default()
            },
            &|_| {},
        );
        let px = scene.pixels_facing(0.35);
        let mean_rel = px
            .iter()
            .map(|&(x, y)| {
                let (a, b) = (pre.get(x, y), refr.get(x, y));
                ((a - b).abs().max_element() / b.max_element().max(1e-3)) as f64
            })
            .sum::<f64>()
            / px.len() as f64;
        eprintln!(
            "{name}: prefiltered vs reference mean relative error {:.2} %",
            100.0 * mean_rel
        );
        assert!(mean_rel < 0.06, "{name}: {mean_rel}");
    }
}

/// A browser page's worker bakes the map part (`bake_map`) and sends it
/// back as f32s: read back, it is the same chain, SH and lights to the bit,
/// and the image the page renders from it is `bake_ibl`'s.
#[test]
fn the_baked_map_travels_as_f32s_exactly() {
    use lumo_cpu::bake::{bake_map, BakedMap};
    let mut img = builtin_image("sky").unwrap();
    // A small bright patch: the extraction finds a light to carry.
    for y in 10..13 {
        for x in 40..43 {
            let w = img.width;
            img.pixels[y * w + x] = Vec3::splat(5000.0);
        }
    }
    let env = Environment::from_equirect(img, 0.0, 1.0);
    let opts = lumo_core::environment::extract::ExtractOptions::default();
    let map = bake_map(&env, Some(&opts), &|_| {});
    assert!(!map.lights.is_empty(), "the patch is extracted");
    let wire = map.to_f32s();
    let back = BakedMap::from_f32s(&wire).unwrap();
    assert_eq!(
        back.to_f32s().iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        wire.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    );
    let scene = one_sphere(Preset::Gold.material(0.3), 24);
    let settings = RenderSettings {
        mode: Mode::Prefiltered,
        ..RenderSettings::default()
    };
    let direct = render_with(&scene, &env, Some(&bake_ibl(&scene, &env, &|_| {})), &settings, &|_| {});
    let via = render_with(
        &scene,
        &env,
        Some(&back.into_ibl(&scene, env.rotation_deg(), env.intensity)),
        &settings,
        &|_| {},
    );
    assert_eq!(direct.pixels, via.pixels);
    for bad in [&wire[..wire.len() - 1], &[3.5][..], &[]] {
        assert!(BakedMap::from_f32s(bad).is_err());
    }
}
