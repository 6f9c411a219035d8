//! The reference mode as a path tracer, against closed forms and against
//! itself: emission and bounces inside a closed emissive shell, a sphere's
//! shadow on a plane, the one-bounce render equal to the visibility-free
//! estimator where nothing is occluded, and a tessellated sphere equal to
//! the analytic one.

use lumo_core::camera::Camera;
use lumo_core::environment::builtin::builtin_image;
use lumo_core::environment::Environment;
use lumo_core::estimate::{reference, Mode, ShadingFrame};
use lumo_core::geometry::mesh::{icosphere, TriangleMesh};
use lumo_core::glam::{Vec2, Vec3};
use lumo_core::image::Image;
use lumo_core::light::Light;
use lumo_core::material::Material;
use lumo_core::metrics::compare;
use lumo_core::sampling::{
    cranley_patterson, dim, permute, pixel_hash, pixel_rotation, radical_inverse, radical_inverse_base2, sobol_dim2,
};
use lumo_core::scene::{Scene, Sphere};
use lumo_cpu::{render, RenderSettings};

fn empty_scene(w: usize, h: usize) -> Scene {
    let mut s = Scene::spheres();
    s.spheres.clear();
    s.materials.clear();
    s.width = w;
    s.height = h;
    s
}

fn reference(spp: u32, bounces: u32) -> RenderSettings {
    RenderSettings {
        mode: Mode::Reference,
        reference_spp: spp,
        bounces,
        ..RenderSettings::default()
    }
}

fn black_env() -> Environment {
    Environment::from_equirect(Image::filled(16, 8, Vec3::ZERO), 0.0, 1.0)
}

fn lambert(albedo: f32) -> Material {
    Material {
        base_color: Vec3::splat(albedo),
        specular: 0.0,
        metallic: 0.0,
        ..Material::default()
    }
}

fn mean(img: &Image) -> Vec3 {
    img.pixels.iter().copied().sum::<Vec3>() / img.pixels.len() as f32
}

/// Inside a closed shell of albedo ρ that emits L_e, with no other light,
/// the radiance after N scattering events is L_e (1 + ρ + … + ρ^N): every
/// ray from the wall hits the wall, so L_N = L_e + ρ L_{N−1}. Holds
/// emission on meshes, double-sided back faces, bounces and visibility.
#[test]
fn a_closed_emissive_shell_gives_the_geometric_series() {
    let mut scene = empty_scene(24, 24);
    scene.materials.push((
        "wall".into(),
        Material {
            emission: Vec3::ONE,
            double_sided: true,
            ..lambert(0.5)
        },
    ));
    let mut shell: TriangleMesh = icosphere(3);
    for p in &mut shell.positions {
        *p *= 10.0;
    }
    scene.meshes.push(shell);
    scene.camera = Camera {
        position: Vec3::new(0.3, -0.2, 0.1),
        target: Vec3::new(0.3, -0.2, -1.0),
        up: Vec3::Y,
        vfov_deg: 60.0,
    };
    let env = black_env();
    for (bounces, want) in [(1, 1.5f32), (2, 1.75), (3, 1.875)] {
        let img = render(&scene, &env, &reference(64, bounces), &|_| {});
        let m = mean(&img);
        // The only noise is the wall's: the path's random walk hits the
        // wall everywhere with the same radiance, so the estimate is exact
        // up to the facets' normals (a 1280-face shell: < 0.5 %).
        assert!(
            (m - Vec3::splat(want)).abs().max_element() < 0.005 * want,
            "{bounces} bounces: {m} vs {want}"
        );
    }
}

/// A sphere over a Lambert plane under a directional light and no
/// environment: the plane is (ρ/π) E cos θ where it sees the light, 0 in the
/// sphere's shadow.
#[test]
fn a_sphere_shadows_a_plane() {
    let mut scene = empty_scene(32, 32);
    scene.materials.push(("floor".into(), lambert(0.8)));
    scene.materials.push(("ball".into(), lambert(0.8)));
    let s = 3.0;
    scene.meshes.push(TriangleMesh {
        positions: vec![
            Vec3::new(-s, 0.0, -s),
            Vec3::new(-s, 0.0, s),
            Vec3::new(s, 0.0, s),
            Vec3::new(s, 0.0, -s),
        ],
        normals: vec![Vec3::Y; 4],
        indices: vec![[0, 1, 2], [0, 2, 3]],
        material: 0,
        ..Default::default()
    });
    scene.spheres.push(Sphere {
        center: Vec3::new(0.0, 1.0, 0.0),
        radius: 0.5,
        material: 1,
    });
    // At 45°: the shadow is an ellipse around (1, 0, 0), beside the ball.
    let to_light = Vec3::new(-1.0, 1.0, 0.0).normalize();
    scene.lights.push(Light::Directional {
        direction: -to_light,
        irradiance: Vec3::splat(2.0),
    });
    scene.camera = Camera {
        position: Vec3::new(0.0, 8.0, 0.01),
        target: Vec3::ZERO,
        up: -Vec3::Z,
        vfov_deg: 40.0,
    };
    let img = render(&scene, &black_env(), &reference(4, 1), &|_| {});
    let lit = 0.8 / std::f32::consts::PI * 2.0 * to_light.y;
    let rays = scene.camera.rays(32, 32);
    let ball = scene.spheres[0];
    let in_shadow = |p: Vec3| ball.intersect(p, to_light, 1e-4).is_some();
    let (mut shadowed, mut open) = (0, 0);
    for y in 0..32 {
        for x in 0..32 {
            // The floor under the pixel's corners (a pixel spans 0.18 of
            // floor); pixels where the ball is in view are left out.
            let o = scene.camera.position;
            let corners: Vec<Option<Vec3>> = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)]
                .iter()
                .map(|&(a, b)| {
                    let d = rays.direction(x as f32 + a, y as f32 + b);
                    scene.intersect(o, d).is_none().then(|| o + d * (-o.y / d.y))
                })
                .collect();
            if corners
                .iter()
                .any(|c| c.is_none_or(|p| p.x.abs() > 2.5 || p.z.abs() > 2.5))
            {
                continue;
            }
            let shade: Vec<bool> = corners.iter().map(|c| in_shadow(c.unwrap())).collect();
            let v = img.get(x, y).x;
            if shade.iter().all(|&s| s) {
                assert!(v < 1e-6, "({x}, {y}) in the shadow: {v}");
                shadowed += 1;
            } else if shade.iter().all(|&s| !s) {
                assert!((v - lit).abs() < 1e-4 * lit, "({x}, {y}) in the open: {v} vs {lit}");
                open += 1;
            }
        }
    }
    assert!(shadowed > 4 && open > 100, "{shadowed} shadowed, {open} open pixels");
}

/// Where nothing is occluded (one sphere), one bounce is lumo-core's
/// visibility-free reference estimator term for term: the renders agree up
/// to the order of the sums.
#[test]
fn one_bounce_on_a_lone_sphere_is_the_estimator_without_visibility() {
    let mut scene = empty_scene(20, 20);
    scene.materials.push((
        "gold".into(),
        Material {
            clearcoat: 1.0,
            ..lumo_core::material::Preset::Gold.material(0.3)
        },
    ));
    scene.spheres.push(Sphere {
        center: Vec3::ZERO,
        radius: 1.0,
        material: 0,
    });
    scene.camera = Camera {
        position: Vec3::new(0.0, 0.0, 3.5),
        target: Vec3::ZERO,
        up: Vec3::Y,
        vfov_deg: 40.0,
    };
    let env = Environment::from_equirect(builtin_image("sky").unwrap(), 20.0, 1.0);
    let settings = reference(32, 1);
    let img = render(&scene, &env, &settings, &|_| {});
    // The estimator without visibility, at the same stratified samples.
    let rays = scene.camera.rays(20, 20);
    let sub = |k: u32| lumo_core::sampling::subpixel_offset(k, 0);
    let mut worst = 0.0f32;
    for y in 0..20u32 {
        for x in 0..20u32 {
            let n = settings.reference_spp;
            let (r_env, r_brdf) = (
                pixel_rotation(0, x, y, dim::ENV_DIR),
                pixel_rotation(0, x, y, dim::BRDF_DIR),
            );
            let r_lobe = pixel_rotation(0, x, y, dim::LOBE).x;
            let mut acc = Vec3::ZERO;
            for k in 0..n {
                let (use_env, j) = (k % 2 == 0, k / 2);
                let s = sub(j);
                let d = rays.direction(x as f32 + s.x, y as f32 + s.y);
                match scene.intersect(rays.origin(), d) {
                    None => acc += env.radiance(d),
                    Some(h) => {
                        let sp = scene.materials[0].1.at(Vec2::ZERO, scene.brdf);
                        let sf = ShadingFrame::new(h.normal, -d);
                        // Each strategy's points in the pixel's order (the
                        // material is not a near-delta lobe: n/2 of each).
                        let key = pixel_hash(0, x, y, if use_env { dim::ENV_ORDER } else { dim::BRDF_ORDER });
                        let i = permute(j, n / 2, key);
                        let u = cranley_patterson(
                            Vec2::new(radical_inverse_base2(i), sobol_dim2(i)),
                            if use_env { r_env } else { r_brdf },
                        );
                        let lobe = (radical_inverse::<3>(i) + r_lobe).fract();
                        acc += reference::sample_strategy(&env, &sp, &sf, use_env, 0.5, lobe, u);
                    }
                }
            }
            let want = acc / n as f32;
            let got = img.get(x as usize, y as usize);
            // Pixels that see only the sky take lumo-cpu's background
            // shortcut (fewer sub-pixel samples): compare where the pixel's
            // corners all see the sphere.
            let corners = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)];
            let inside = corners.iter().all(|&(a, b)| {
                scene
                    .intersect(rays.origin(), rays.direction(x as f32 + a, y as f32 + b))
                    .is_some()
            });
            if inside {
                worst = worst.max(((got - want).abs() / want.abs().max(Vec3::splat(1e-3))).max_element());
            }
        }
    }
    assert!(worst < 1e-4, "largest relative difference {worst}");
}

/// A finely tessellated unit sphere (an icosphere of 20 480 faces) renders
/// as the analytic one in the reference mode: a Lambert and a mirror under
/// the built-in sky, relative RMSE below 1 % (the facets move silhouettes
/// and normals by < 10⁻³; the two renders share their sample sequences).
#[test]
fn a_tessellated_sphere_matches_the_analytic_sphere() {
    let env = Environment::from_equirect(builtin_image("sky").unwrap(), 30.0, 1.0);
    for (name, m) in [
        ("lambert", lambert(0.8)),
        (
            "mirror",
            Material {
                base_color: Vec3::ONE,
                metallic: 1.0,
                roughness: 0.0,
                ..Material::default()
            },
        ),
    ] {
        let mut analytic = empty_scene(48, 48);
        analytic.camera = Camera {
            position: Vec3::new(0.0, 0.0, 3.5),
            target: Vec3::ZERO,
            up: Vec3::Y,
            vfov_deg: 40.0,
        };
        analytic.materials.push((name.into(), m));
        let mut mesh = analytic.clone();
        analytic.spheres.push(Sphere {
            center: Vec3::ZERO,
            radius: 1.0,
            material: 0,
        });
        mesh.meshes.push(icosphere(5));
        let settings = reference(256, 2);
        let a = render(&analytic, &env, &settings, &|_| {});
        let b = render(&mesh, &env, &settings, &|_| {});
        let e = compare(&b, &a).unwrap();
        assert!(e.relative_rmse < 0.01, "{name}: relative RMSE {:.4}", e.relative_rmse);
    }
}
