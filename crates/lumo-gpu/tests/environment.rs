//! The uploaded environment samples like lumo-core's cube map: the same face
//! orientation (Vulkan/KTX2 table), the same texel centres, mip levels and
//! trilinear blend, to half-float precision.

use lumo_core::environment::builtin::builtin_image;
use lumo_core::environment::cube::dir_to_face;
use lumo_core::environment::equirect::uv_to_dir;
use lumo_core::environment::Environment;
use lumo_core::glam::{Vec2, Vec3};
use lumo_gpu::environment::{GpuEnvironment, MipSource};
use lumo_gpu::{Adapter, GpuContext};

mod common;
use common::cube_lookup::sample_cube;

/// Distance (in texels of `level`) from the nearest face edge.
fn texels_from_edge(d: Vec3, size: usize, lod: f32) -> f32 {
    let n = (size >> (lod.ceil() as usize).min(31)).max(1) as f32;
    let (_, st) = dir_to_face(d);
    let e = st.x.min(st.y).min(1.0 - st.x).min(1.0 - st.y);
    e * n
}

#[test]
fn gpu_cube_samples_like_the_cpu_cube() {
    let ctx = GpuContext::new(Adapter::Auto).expect("a GPU device (lavapipe in CI)");
    // A smooth map (every direction its own colour) and the sky with its sun.
    // Measured on lavapipe: 3.7e-4 (axes) and 3.8e-4 (sky); bound 4× that.
    for (name, rel_tol) in [("axes", 1.5e-3f32), ("sky", 1.5e-3)] {
        let env = Environment::from_equirect(builtin_image(name).unwrap(), 0.0, 1.0);
        let gpu = GpuEnvironment::upload_cube(&ctx, &env.cube, MipSource::Cpu);
        assert_eq!(gpu.mip_count as usize, env.cube.mip_count());
        let mut queries = Vec::new();
        for i in 0..4096u32 {
            let uv = Vec2::new((i as f32 * 0.618_034) % 1.0, (i as f32 + 0.5) / 4096.0);
            let d = uv_to_dir(uv);
            let lod = (i % 7) as f32 * 0.75;
            queries.push([d.x, d.y, d.z, lod]);
        }
        let got = sample_cube(&ctx, &gpu.view, &gpu.sampler, &queries);
        let (mut worst, mut compared) = (0.0f32, 0usize);
        for (q, g) in queries.iter().zip(&got) {
            let d = Vec3::new(q[0], q[1], q[2]);
            // Away from face edges: the two seamless schemes differ only
            // within a texel of an edge (Vulkan blends the neighbour face's
            // texels, lumo-core re-projects them).
            if texels_from_edge(d, env.cube.size(), q[3]) < 1.5 {
                continue;
            }
            let want = env.cube.trilinear(d, q[3]);
            let g = Vec3::new(g[0], g[1], g[2]);
            // Half floats: 2⁻¹¹ relative per texel; the GPU's fixed-point
            // filter weights (8 bits in Vulkan's minimum) add a fraction of
            // a texel step; plus an absolute floor for dark texels.
            let err = (g - want).abs().max_element() / (want.max_element() + 1e-2);
            worst = worst.max(err);
            compared += 1;
            assert!(err < rel_tol, "{name}: dir {d} lod {}: gpu {g} cpu {want}", q[3]);
        }
        assert!(compared > 3000, "{name}: only {compared} interior queries");
        eprintln!("{name}: {compared} lookups, worst relative difference {worst:.2e}");
    }
}

#[test]
fn mips_built_on_the_gpu_equal_lumo_cores() {
    let ctx = GpuContext::new(Adapter::Auto).expect("a GPU device (lavapipe in CI)");
    let env = Environment::from_equirect(builtin_image("sky").unwrap(), 0.0, 1.0);
    let gpu_mips = GpuEnvironment::upload_cube(&ctx, &env.cube, MipSource::Gpu);
    let cpu_mips = GpuEnvironment::upload_cube(&ctx, &env.cube, MipSource::Cpu);
    let mut queries = Vec::new();
    for i in 0..2048u32 {
        let d = uv_to_dir(Vec2::new((i as f32 * 0.618_034) % 1.0, (i as f32 + 0.5) / 2048.0));
        // Every level, including the 1×1 one (the sun averaged over the sphere).
        queries.push([d.x, d.y, d.z, (i % (gpu_mips.mip_count)) as f32]);
    }
    let a = sample_cube(&ctx, &gpu_mips.view, &gpu_mips.sampler, &queries);
    let b = sample_cube(&ctx, &cpu_mips.view, &cpu_mips.sampler, &queries);
    let mut worst = 0.0f32;
    for (x, y) in a.iter().zip(&b) {
        for c in 0..3 {
            // The GPU averages half floats and rounds each level to half;
            // lumo-core averages f32 and rounds once: up to one half-ulp
            // (2⁻¹¹ = 4.9e-4 relative) per level, 3.9e-3 after 8 levels.
            // Measured 2.9e-3.
            let e = (x[c] - y[c]).abs() / (y[c].abs() + 1e-3);
            worst = worst.max(e);
        }
    }
    eprintln!("GPU vs CPU mips: worst relative difference {worst:.2e}");
    assert!(worst < 5e-3, "{worst}");
}
