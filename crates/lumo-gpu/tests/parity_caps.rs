//! GPU/CPU parity of the extracted bright sources' shading
//! (shaders/estimate/caps.wgsl ↔ lumo-core's `estimate::caps`) and of the
//! prefiltered lookup's dominant direction (estimate/prefiltered.wgsl ↔
//! `prefiltered::dominant_direction`): 4096 inputs — surface points of every
//! distribution, caps from a sun's 10⁻⁵ sr to 0.3 sr centred near the
//! mirror direction so that both strategies land in them, per-pixel sample
//! plans of several seeds — relative error < 1e-4 (the harness's, see
//! tests/common). A cap sample's shading is compared where the lobe is
//! wider than α = 0.02 and the BRDF strategy's direction is not within
//! 10⁻⁵ of the cap's rim (there the two twins' last-ulp differences in the
//! direction decide inside/outside, or move a near-delta lobe's value).

#![allow(clippy::manual_is_multiple_of)]

mod common;

use common::{
    compare, f, fv, rel, rng, run_kernel, sample_f32_limited, surface_points, u, unit, v3, v4, vector, Rec, N,
};
use glam::Vec3;
use lumo_core::brdf::Distribution;
use lumo_core::estimate::caps::{self, CapLight, CapSample, LobeWeights};
use lumo_core::estimate::prefiltered::dominant_direction;
use lumo_core::estimate::ShadingFrame;
use lumo_core::sampling as smp;
use lumo_gpu::GpuSurfacePoint;

#[test]
fn caps_kernels() {
    let sps = surface_points();
    let gpu_sps: Vec<GpuSurfacePoint> = sps.iter().map(GpuSurfacePoint::from).collect();
    let mut r = rng(41);
    let recs: Vec<Rec> = (0..N)
        .map(|i| {
            let k = i % sps.len();
            let n = unit(&mut r);
            let wo = (n + unit(&mut r) * 0.9).normalize();
            let sf = ShadingFrame::new(n, wo);
            let mirror = sf.frame.to_world(smp::reflect(sf.v, Vec3::Z));
            // Solid angles on a log grid from 1e-5 to 0.3 sr.
            let omega = 1e-5f32 * (3e4f32).powf((i % 61) as f32 / 60.0);
            let spread = (omega / std::f32::consts::PI).sqrt();
            let dir = (mirror + unit(&mut r) * spread * r.next_f32()).normalize();
            let cap = CapLight::new(dir, omega, Vec3::new(3.0, 2.0, 1.0) * (1.0 + i as f32 % 7.0));
            let test = (dir + unit(&mut r) * spread * 1.2).normalize();
            vec![
                f(v4(n, cap.one_minus_cos)),
                f(v4(wo, 0.0)),
                f(v4(cap.direction, 0.0)),
                f(v4(cap.radiance, 0.0)),
                u([k as u32, (i % 5) as u32, (i * 7 % 97) as u32, (i * 13 % 89) as u32]),
                // The lobes' weights: all, none, or between.
                u([
                    (i % 37) as u32,
                    [1.0f32, 0.0, r.next_f32()][i % 3].to_bits(),
                    [1.0f32, r.next_f32(), 0.0][i / 3 % 3].to_bits(),
                    0,
                ]),
                f(v4(test, 0.0)),
            ]
        })
        .collect();
    let body = "let sp = parity_sp[argu(4u).x];
        let a0 = argf(0u); let n = a0.xyz; let wo = argf(1u).xyz;
        var c: CapLight;
        c.direction = argf(2u).xyz; c.one_minus_cos = a0.w; c.radiance = argf(3u).xyz; c._pad = 0.0;
        let q = argu(4u); let a5 = argu(5u); let k = a5.x;
        let w = CapLobeWeights(bitcast<f32>(a5.y), bitcast<f32>(a5.z));
        let s = caps_sample_at_pixel(q.y, q.z, q.w, k);
        putf(0u, vec4<f32>(s.u_cap, s.u_brdf));
        putf(1u, vec4<f32>(s.lobe, caps_pdf(c), b2f(caps_contains(c, argf(6u).xyz)), 0.0));
        putf(2u, vec4<f32>(caps_sample(c, s.u_cap), 0.0));
        let sf = estimate_shading_frame(n, wo);
        let b = caps_brdf_draw(sp, sf, s);
        putf(3u, vec4<f32>(caps_shade_one(c, sp, sf, s, b, w), 0.0));
        putf(4u, vec4<f32>(b.l_world, b2f(b.l.z > 0.0)));
        let r = sampling_frame_to_world(sf.frame, sampling_reflect(sf.v, vec3<f32>(0.0, 0.0, 1.0)));
        putf(5u, vec4<f32>(prefiltered_dominant_direction(n, r, sp.alpha), 0.0));";
    let checks = [
        rel("caps_sample_at_pixel", 0, 0, 4),
        rel("caps_sample_at_pixel lobe", 1, 0, 1),
        rel("caps_pdf", 1, 1, 1),
        rel("caps_contains", 1, 2, 1),
        vector("caps_sample", 2, 0, 3),
        rel("caps_shade_one", 3, 0, 3),
        vector("caps_brdf_draw", 4, 0, 3),
        vector("prefiltered_dominant_direction", 5, 0, 3),
    ];
    let cap_of = |rec: &Rec| CapLight {
        direction: v3(rec, 2),
        one_minus_cos: fv(rec, 0)[3],
        radiance: v3(rec, 3),
    };
    let cpu = |rec: &Rec| {
        let q = rec[4];
        let sp = &sps[q[0] as usize];
        let cap = cap_of(rec);
        let s = CapSample::at_pixel(q[1], q[2], q[3], rec[5][0]);
        let sf = ShadingFrame::new(v3(rec, 0), v3(rec, 1));
        let b = caps::brdf_draw(sp, &sf, &s);
        let w = LobeWeights {
            specular: f32::from_bits(rec[5][1]),
            coat: f32::from_bits(rec[5][2]),
        };
        let r = sf.frame.to_world(smp::reflect(sf.v, Vec3::Z));
        vec![
            f([s.u_cap.x, s.u_cap.y, s.u_brdf.x, s.u_brdf.y]),
            f([s.lobe, cap.pdf(), cap.contains(v3(rec, 6)) as u32 as f32, 0.0]),
            f(v4(cap.sample(s.u_cap), 0.0)),
            f(v4(caps::shade_one(&cap, sp, &sf, &s, &b, &w), 0.0)),
            f(v4(b.l_world, b.l.is_some() as u32 as f32)),
            f(v4(dominant_direction(sf.frame.n, r, sp.alpha), 0.0)),
        ]
    };
    let expected: Vec<Vec<[u32; 4]>> = recs.iter().map(cpu).collect();
    // Per record: whether the CPU's BRDF direction or the test direction
    // lies within 1e-5 of the cap's rim, and whether its lobe is near-delta.
    let fragile: Vec<(bool, bool, bool)> = recs
        .iter()
        .zip(&expected)
        .map(|(rec, e)| {
            let cap = cap_of(rec);
            let rim = |d: Vec3| (1.0 - d.dot(cap.direction) - cap.one_minus_cos).abs() < 1e-5;
            let sp = &sps[rec[4][0] as usize];
            let lw = Vec3::new(
                f32::from_bits(e[4][0]),
                f32::from_bits(e[4][1]),
                f32::from_bits(e[4][2]),
            );
            let sf = ShadingFrame::new(v3(rec, 0), v3(rec, 1));
            let coat = sf.frame.to_world(smp::reflect(sf.v, sp.coat_normal));
            (
                rim(lw) || (sp.coat_is_mirror() && rim(coat)),
                rim(v3(rec, 6)),
                sp.alpha < 0.02 || sp.clearcoat_alpha < 0.02 && sp.clearcoat > 0.0,
            )
        })
        .collect();
    // Beckmann/Blinn-Phong half vectors f32 cannot give to 1e-4
    // (tests/common's sample_f32_limited, as parity_reference.rs).
    let limited: Vec<bool> = recs
        .iter()
        .zip(&expected)
        .map(|(rec, e)| {
            let sp = &sps[rec[4][0] as usize];
            let uu = lumo_core::glam::Vec2::new(f32::from_bits(e[0][2]), f32::from_bits(e[0][3]));
            sp.distribution != Distribution::Ggx && sample_f32_limited(sp.distribution, uu, sp.alpha)
        })
        .collect();
    let gpu = run_kernel("caps", body, &recs, 6, &gpu_sps);
    compare("caps", &checks, &recs, &gpu, &expected, |i, c| {
        let (brdf_rim, test_rim, sharp) = fragile[i];
        let no_brdf = f32::from_bits(expected[i][4][3]) == 0.0;
        (c.slot == 1 && c.first == 2 && test_rim)
            || (c.slot == 3 && (brdf_rim || sharp || limited[i]))
            || (c.slot == 4 && (no_brdf || limited[i]))
    });
}
