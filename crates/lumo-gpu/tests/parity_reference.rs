//! GPU/CPU parity of the reference estimator's two strategies: environment
//! importance sampling and the full-resolution equirect lookup
//! (shaders/environment/importance.wgsl ↔ lumo-core's `EnvSampler::sample`,
//! `EnvSampler::pdf`, `Equirect::bilinear`) and BRDF sampling
//! (shaders/estimate/reference.wgsl ↔ `reference::brdf_pdf`,
//! `reference::brdf_sample_with`, a rough coat's lobe in the mixture), and
//! the base-3 radical inverse its lobe
//! choice is stratified with. Grids of 4096 inputs, relative error < 1e-4
//! (max(|a|, |b|, 1e-6) in the denominator), directions as vectors; the
//! environment tables are the renderer's own upload (`reference_tables`).

#![allow(clippy::manual_is_multiple_of)]

mod common;

use common::{
    compare, compare_with, ctx, f, fv, rel, rng, run_kernel, run_kernel_with, sample_f32_limited, surface_points, u,
    unit, upper, v3, v4, vector, Extra, Rec, N,
};
use glam::{Vec2, Vec3};
use lumo_core::brdf::Distribution;
use lumo_core::environment::builtin::builtin_image;
use lumo_core::environment::equirect;
use lumo_core::environment::Environment;
use lumo_core::estimate::reference;
use lumo_core::sampling::{self as smp, radical_inverse, Frame};
use lumo_gpu::bindings::index::shade;
use lumo_gpu::renderer::scene_data::reference_tables;
use lumo_gpu::shaders::Module;
use lumo_gpu::GpuSurfacePoint;
use wgpu::util::DeviceExt;

/// Whether `x · n` lies within 1e-3 of an integer: a texel index that the
/// last ulp of a fast atan2/acos (twins within 1e-4, not bit-exact) may
/// move to the neighbour, with that neighbour's density.
fn near_texel_edge(x: f32, n: usize) -> bool {
    let t = x * n as f32;
    (t - t.round()).abs() < 1e-3
}

#[test]
fn importance_kernels() {
    // The built-in sky: a sun 10⁴ times the sky, a ground, every row different.
    let env = Environment::from_equirect(builtin_image("sky").unwrap(), 0.0, 1.0);
    let (w, h) = (env.equirect.width(), env.equirect.height());
    let (data, t) = reference_tables(&env, u64::MAX).expect("tables fit");
    let buffer = ctx().device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("parity env tables"),
        contents: bytemuck::cast_slice(&data),
        usage: wgpu::BufferUsages::STORAGE,
    });
    let extra = Extra {
        decls: Module::EnvironmentImportance.source(),
        layout: vec![lumo_gpu::bindings::storage_entry_in(
            shade::ENV_TABLES,
            true,
            wgpu::ShaderStages::COMPUTE,
        )],
        binds: vec![wgpu::BindGroupEntry {
            binding: shade::ENV_TABLES,
            resource: buffer.as_entire_binding(),
        }],
    };
    let mut r = rng(31);
    let recs: Vec<Rec> = (0..N)
        .map(|i| {
            // Uniforms (a few at 0 and just below 1), directions, uvs.
            let uu = match i % 97 {
                0 => Vec2::ZERO,
                1 => Vec2::splat(1.0 - f32::EPSILON),
                _ => r.next_vec2(),
            };
            let d = unit(&mut r);
            let uv = Vec2::new(1.2 * r.next_f32() - 0.1, r.next_f32());
            vec![
                f([uu.x, uu.y, uv.x, uv.y]),
                f(v4(d, 0.0)),
                u([t.width, t.height, t.uv_scale.to_bits(), t.texels_offset]),
                u([t.nodes_offset, t.conditional_offset, t.marginal_offset, 0]),
            ]
        })
        .collect();
    let body = "let a = argf(0u); let d = argf(1u).xyz; let t0 = argu(2u); let t1 = argu(3u);
        let t = EnvTables(t0.x, t0.y, bitcast<f32>(t0.z), t0.w, t1.x, t1.y, t1.z, 0u);
        let s = importance_sample(t, a.xy);
        putf(0u, vec4<f32>(s.dir, s.pdf));
        putf(1u, vec4<f32>(importance_pdf(t, d), 0.0, 0.0, 0.0));
        putf(2u, vec4<f32>(importance_equirect_bilinear(t, a.zw), 0.0));";
    let checks = [
        vector("importance_sample", 0, 0, 3),
        rel("importance_sample pdf", 0, 3, 1),
        rel("importance_pdf", 1, 0, 1),
        rel("importance_equirect_bilinear", 2, 0, 3),
    ];
    let cpu = |rec: &Rec| {
        let a = fv(rec, 0);
        let s = env.sampler.sample(Vec2::new(a[0], a[1]));
        vec![
            f(v4(s.dir, s.pdf)),
            f([env.sampler.pdf(v3(rec, 1)), 0.0, 0.0, 0.0]),
            f(v4(env.equirect.bilinear(Vec2::new(a[2], a[3])), 0.0)),
        ]
    };
    let expected: Vec<Vec<[u32; 4]>> = recs.iter().map(cpu).collect();
    let gpu = run_kernel_with("importance", body, &recs, 3, &[], &extra);
    compare("importance", &checks, &recs, &gpu, &expected, |i, c| {
        let uv = equirect::dir_to_uv(v3(&recs[i], 1));
        c.slot == 1 && (near_texel_edge(uv.x, w) || near_texel_edge(uv.y, h))
    });
}

#[test]
fn reference_brdf_kernels() {
    let sps = surface_points();
    let gpu_sps: Vec<GpuSurfacePoint> = sps.iter().map(GpuSurfacePoint::from).collect();
    let mut r = rng(32);
    let recs: Vec<Rec> = (0..N)
        .map(|i| {
            let k = i % sps.len();
            let v = upper(i, &mut r);
            let sp = &sps[k];
            // Uniform directions, some below, and for a rough coat some in its lobe.
            let l = match i % 5 {
                0 => unit(&mut r),
                1 if sp.coat_is_rough() => {
                    let cf = Frame::new(sp.coat_normal);
                    let vc = cf.to_local(v);
                    cf.to_world(smp::reflect(
                        vc,
                        smp::ggx_vndf_sample(r.next_vec2(), vc, sp.clearcoat_alpha).dir,
                    ))
                }
                _ => upper(i + 3, &mut r),
            };
            let uu = r.next_vec2();
            let choose = r.next_f32();
            vec![
                f(v4(v, choose)),
                f(v4(l, 0.0)),
                f([uu.x, uu.y, 0.0, 0.0]),
                u([k as u32, i as u32, 0, 0]),
            ]
        })
        .collect();
    let body = "let sp = parity_sp[argu(3u).x]; let a = argf(0u); let v = a.xyz; let l = argf(1u).xyz;
        let uu = argf(2u).xy;
        putf(0u, vec4<f32>(reference_brdf_pdf(sp, v, l), reference_specular_probability(sp, v.z),
            sampling_radical_inverse3(argu(3u).y), 0.0));
        let s = reference_brdf_sample(sp, v, a.w, uu);
        putf(1u, vec4<f32>(s, select(0.0, 1.0, s.z > 0.0)));
        putf(2u, vec4<f32>(reference_coat_probability(sp, v), reference_coat_pdf(sp, v, l), 0.0, 0.0));";
    let checks = [
        rel("reference_brdf_pdf", 0, 0, 1),
        rel("reference_specular_probability", 0, 1, 1),
        rel("sampling_radical_inverse3", 0, 2, 1),
        vector("reference_brdf_sample", 1, 0, 3),
        rel("reference_coat_probability", 2, 0, 1),
        rel("reference_coat_pdf", 2, 1, 1),
    ];
    let cpu = |rec: &Rec| {
        let sp = &sps[rec[3][0] as usize];
        let a = fv(rec, 0);
        let v = Vec3::new(a[0], a[1], a[2]);
        let uu = Vec2::new(fv(rec, 2)[0], fv(rec, 2)[1]);
        let ps = {
            let (d, s) = sp.lobe_weights(v.z);
            if d + s <= 0.0 {
                0.5
            } else {
                s / (d + s)
            }
        };
        let s = reference::brdf_sample_with(sp, v, a[3], uu);
        let l = s.unwrap_or(Vec3::ZERO);
        // reference.rs's private coat_probability and coat_pdf, step by
        // step (brdf_pdf above holds their composition).
        let pc = match sp.coat_lobe_weight(v) {
            c if c <= 0.0 => 0.0,
            c => {
                let (d, s) = sp.lobe_weights(v.z);
                c / (c + d + s)
            }
        };
        let coat_pdf = {
            let cf = Frame::new(sp.coat_normal);
            let (vc, lc) = (cf.to_local(v), cf.to_local(v3(rec, 1)));
            let h = (vc + lc).normalize();
            if vc.z <= 0.0 || lc.z <= 0.0 || vc.dot(h) <= 0.0 {
                0.0
            } else {
                smp::half_to_light_pdf(smp::ggx_vndf_pdf(vc, h, sp.clearcoat_alpha), vc.dot(h))
            }
        };
        vec![
            f([
                reference::brdf_pdf(sp, v, v3(rec, 1)),
                ps,
                radical_inverse::<3>(rec[3][1]),
                0.0,
            ]),
            f(v4(l, s.is_some() as u32 as f32)),
            f([pc, coat_pdf, 0.0, 0.0]),
        ]
    };
    let expected: Vec<Vec<[u32; 4]>> = recs.iter().map(cpu).collect();
    let gpu = run_kernel("reference brdf", body, &recs, 3, &gpu_sps);
    // A sample the CPU drops (below the horizon) is compared as "none"; the
    // specular half-vector samples that f32 cannot determine to 1e-4
    // (sample_f32_limited, see tests/common) are reported apart.
    let limited: Vec<bool> = recs
        .iter()
        .map(|rec| {
            let sp = &sps[rec[3][0] as usize];
            let uu = Vec2::new(fv(rec, 2)[0], fv(rec, 2)[1]);
            sp.distribution != Distribution::Ggx && sample_f32_limited(sp.distribution, uu, sp.alpha)
        })
        .collect();
    let none = |i: usize| expected[i][1][3] == 0f32.to_bits();
    compare("reference brdf", &checks, &recs, &gpu, &expected, |i, c| {
        c.slot == 1 && (limited[i] || none(i))
    });
    compare_with(
        "reference brdf, f32-limited half-vector samples (reported)",
        &checks[3..4],
        &recs,
        &gpu,
        &expected,
        |i, _| !limited[i] || none(i),
        false,
    );
    let coated = |i: usize| sps[recs[i][3][0] as usize].coat_is_rough();
    let in_lobe = (0..recs.len())
        .filter(|&i| coated(i) && expected[i][2][1] != 0f32.to_bits())
        .count();
    let coat_drawn = (0..recs.len())
        .filter(|&i| coated(i) && fv(&recs[i], 0)[3] < f32::from_bits(expected[i][2][0]) && !none(i))
        .count();
    eprintln!("rough coats: {in_lobe} directions with a coat pdf > 0, {coat_drawn} coat samples drawn");
    assert!(in_lobe > 300 && coat_drawn > 30, "{in_lobe} {coat_drawn}");
}
