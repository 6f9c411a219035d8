//! `lumo bench --mesh-triangles N`: the geometry side of the CPU renderer
//! on a model of about N triangles (an icosphere with uvs and tangents,
//! written as a `.glb`): the file's load time, the BVH build, and primary
//! rays per second — closest hit alone, and hit + shading (the material
//! at the hit, normal map frame included) — on the chosen threads.

use lumo_core::camera::Camera;
use lumo_core::geometry::mesh::{icosphere, TriangleMesh};
use lumo_core::glam::{Vec2, Vec3, Vec4};
use lumo_core::scene::Scene;
use lumo_cpu::accel::BuildQuality;
use lumo_cpu::shade::shade;
use lumo_cpu::trace::Tracer;
use rayon::prelude::*;
use std::time::Instant;

/// An icosphere of at least `triangles` triangles (20·4ᵏ) with spherical
/// uvs and tangents, so that loading reads every attribute a textured
/// model has.
fn model(triangles: usize) -> TriangleMesh {
    let mut k = 0;
    while 20usize << (2 * k) < triangles && k < 11 {
        k += 1;
    }
    let mut m = icosphere(k);
    m.uv0 = m
        .positions
        .iter()
        .map(|p| {
            Vec2::new(
                0.5 + p.x.atan2(p.z) / std::f32::consts::TAU,
                p.y.clamp(-1.0, 1.0).acos() / std::f32::consts::PI,
            )
        })
        .collect();
    m.tangents = m
        .positions
        .iter()
        .map(|p| Vec3::Y.cross(*p).normalize_or(Vec3::X).extend(1.0))
        .collect::<Vec<Vec4>>();
    m
}

fn best_of(runs: u32, mut f: impl FnMut() -> f64) -> (f64, f64) {
    let times: Vec<f64> = (0..runs.max(1)).map(|_| f()).collect();
    let best = times.iter().copied().fold(f64::INFINITY, f64::min);
    (best, times.iter().sum::<f64>() / times.len() as f64)
}

pub fn run(
    triangles: usize,
    width: usize,
    height: usize,
    runs: u32,
    pool: &lumo_app::pool::Pool,
) -> Result<(), String> {
    let mesh = model(triangles);
    let dir = std::env::temp_dir().join(format!("lumo-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let path = dir.join("icosphere.glb");
    lumo_io::gltf::write::write_glb(&path, &mesh, Default::default()).map_err(|e| e.to_string())?;
    let bytes = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
    crate::outln!(
        "lumo bench: geometry — icosphere of {} triangles, {} vertices ({:.1} MB .glb), {}x{} primary rays, {} threads",
        mesh.triangle_count(),
        mesh.positions.len(),
        bytes as f64 / 1e6,
        width,
        height,
        pool.current_num_threads()
    );
    let mut loaded = None;
    let (best, mean) = best_of(runs, || {
        let t = Instant::now();
        loaded = Some(lumo_io::gltf::read_model(&path, lumo_core::glam::Mat4::IDENTITY));
        t.elapsed().as_secs_f64()
    });
    let _ = std::fs::remove_dir_all(&dir);
    let model = loaded.ok_or("no load ran")?.map_err(|e| e.to_string())?;
    crate::outln!("{:<28} best {best:.3} s, mean {mean:.3} s", ".glb load (parse, decode)");
    let mut scene = Scene {
        meshes: model.meshes,
        materials: model.materials,
        spheres: Vec::new(),
        lights: Vec::new(),
        width,
        height,
        camera: Camera {
            position: Vec3::new(0.0, 0.0, 3.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            vfov_deg: 45.0,
        },
        ..Scene::spheres()
    };
    scene.lens = None;
    let rays = scene.camera.rays(width, height);
    let o = rays.origin();
    let n = (width * height) as f64;
    // Both of obvhs's candidate presets: build time against traversal speed.
    for quality in [BuildQuality::Fast, BuildQuality::Medium] {
        let mut tracer = None;
        let (best, mean) = best_of(runs, || {
            let t = Instant::now();
            tracer = Some(pool.install(|| Tracer::with_quality(&scene, quality)));
            t.elapsed().as_secs_f64()
        });
        crate::outln!(
            "{:<28} best {best:.3} s, mean {mean:.3} s ({:.2} M triangles/s)",
            format!("BVH build ({quality:?})"),
            mesh.triangle_count() as f64 / best / 1e6
        );
        let tracer = tracer.ok_or("no build ran")?;
        for shading in [false, true] {
            let (best, mean) = best_of(runs, || {
                let t = Instant::now();
                let hits: usize = pool.install(|| {
                    (0..height)
                        .into_par_iter()
                        .map(|y| {
                            let mut count = 0;
                            for x in 0..width {
                                let d = rays.direction(x as f32 + 0.5, y as f32 + 0.5);
                                if let Some(h) = tracer.hit(o, d, 0) {
                                    count += 1;
                                    if shading {
                                        std::hint::black_box(shade(&scene, &h, -d, 0.0, scene.brdf));
                                    }
                                }
                            }
                            count
                        })
                        .sum()
                });
                std::hint::black_box(hits);
                t.elapsed().as_secs_f64()
            });
            let label = if shading {
                "  primary rays + shading"
            } else {
                "  primary rays (closest hit)"
            };
            crate::outln!(
                "{label:<28} best {best:.3} s, mean {mean:.3} s; {:.2} M rays/s (best)",
                n / best / 1e6
            );
        }
    }
    Ok(())
}
