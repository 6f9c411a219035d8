//! GPU/CPU parity: every WGSL function with a Rust twin is evaluated in a
//! compute shader on a grid of 4096 inputs covering its domain and compared
//! with lumo-core (relative error < 1e-4 with max(|a|, |b|, 1e-6) in the
//! denominator; directions and texture coordinates as vectors; integer
//! hashes, tags and exact conversions bit for bit). Run with `--nocapture`
//! to see the worst error of each function.

// `i % k == 0` picks grid cases; is_multiple_of needs Rust 1.87 (the workspace says 1.80).
#![allow(clippy::manual_is_multiple_of)]

mod common;

use common::{bits, compare, compare_with, f, rel, run_kernel, u, vector, Rec};
use glam::{Vec2, Vec3};
use lumo_core::brdf::{diffuse, distribution as dist, fresnel, shadowing as shad};
use lumo_core::brdf::{BrdfModel, Diffuse, Distribution, Shadowing, MIN_ALPHA, MIN_DOT};
use lumo_core::environment::{cube, equirect, Environment};
use lumo_core::estimate::mc::{diffuse_sample, specular_sample, McOptions};
use lumo_core::estimate::{coat_mirror, ShadingFrame};
use lumo_core::image::Image;
use lumo_core::material::SurfacePoint;
use lumo_core::sampling::{self as smp, Frame, Rng};
use lumo_core::{color, math};
use lumo_gpu::types::brdf_model_tag;
use lumo_gpu::GpuSurfacePoint;

const N: usize = 4096;

fn rng(stream: u64) -> Rng {
    Rng::new(0x5eed, stream)
}

/// Alpha on a log grid from MIN_ALPHA to 1, both ends included.
fn alpha_at(i: usize) -> f32 {
    let t = (i % 64) as f32 / 63.0;
    if i % 64 == 63 {
        return 1.0;
    }
    MIN_ALPHA * (1.0 / MIN_ALPHA).powf(t)
}

/// A dot product in [0, 1]: the clamps and ends first, then uniform.
fn dot_at(i: usize, r: &mut Rng) -> f32 {
    const SPECIAL: [f32; 9] = [
        0.0,
        MIN_DOT * 0.5,
        MIN_DOT,
        MIN_DOT * 2.0,
        0.01,
        0.5,
        0.99,
        0.999_9,
        1.0,
    ];
    if i < SPECIAL.len() * 8 {
        SPECIAL[(i / 8 + i) % SPECIAL.len()]
    } else {
        r.next_f32()
    }
}

fn unit(r: &mut Rng) -> Vec3 {
    smp::uniform_sphere(r.next_vec2()).dir
}

/// A unit vector of the upper hemisphere, with some grazing ones.
fn upper(i: usize, r: &mut Rng) -> Vec3 {
    let d = smp::uniform_hemisphere(r.next_vec2()).dir;
    if i % 97 == 0 {
        Vec3::new(d.x, d.y, MIN_DOT).normalize()
    } else {
        d
    }
}

fn v4(v: Vec3, w: f32) -> [f32; 4] {
    [v.x, v.y, v.z, w]
}

fn fv(r: &Rec, k: usize) -> [f32; 4] {
    r[k].map(f32::from_bits)
}

fn v3(r: &Rec, k: usize) -> Vec3 {
    let a = fv(r, k);
    Vec3::new(a[0], a[1], a[2])
}

/// Whether lumo-core's half-vector sampler gives sample `u` to better than
/// 1e-5 in f32. The lecture's formulas go through cos θ, then
/// sin θ = sqrt(1 − cos²θ), and GGX's denominator 1 + (α² − 1)u₂ cancels as
/// u₂ → 1: near the normal and near u₂ = 1 one rounding (an ulp, 6e-8) is a
/// large part of sin²θ, so the f32 result is not determined to 1e-4 by the
/// formula itself, and CPU and GPU differ where one rounds the other way (a
/// fused multiply-add, a 2.5-ulp division, exp vs powf). This probe
/// evaluates the same formulas in f64 (sin²θ without cancellation) and calls
/// a sample f32-limited when the Rust f32 value is off by more than 1e-6 in
/// direction or pdf, or when one ulp of its cos θ moves the pdf by more than
/// 1e-5; those are compared and reported apart, not held to 1e-4.
fn sample_f32_limited(sp_dist: Distribution, uu: Vec2, alpha: f32) -> bool {
    use std::f64::consts::PI as PI64;
    let (ux, uy, a) = (uu.x as f64, uu.y as f64, alpha as f64);
    let a2 = a * a;
    let (cos2, sin2, d) = match sp_dist {
        Distribution::Ggx => {
            let den = 1.0 + (a2 - 1.0) * uy;
            let cos2 = ((1.0 - uy) / den).clamp(0.0, 1.0);
            let sin2 = (a2 * uy / den).clamp(0.0, 1.0);
            let dd = cos2 * a2 + sin2;
            (cos2, sin2, a2 / (PI64 * dd * dd))
        }
        Distribution::Beckmann => {
            let tan2 = -a2 * (1.0 - uy).max(1e-30).ln();
            let cos2 = 1.0 / (1.0 + tan2);
            (
                cos2,
                tan2 / (1.0 + tan2),
                (-tan2 / a2).exp() / (PI64 * a2 * cos2 * cos2),
            )
        }
        Distribution::BlinnPhong => {
            let n = (2.0 / a2 - 2.0).max(0.0);
            let l = 2.0 * (1.0 - uy).ln() / (n + 2.0);
            let cos2 = l.exp();
            (cos2, -l.exp_m1(), (n + 2.0) / (2.0 * PI64) * cos2.powf(0.5 * n))
        }
    };
    let (c, sn, phi) = (cos2.sqrt(), sin2.sqrt(), 2.0 * PI64 * ux);
    let h64 = [sn * phi.cos(), sn * phi.sin(), c];
    let pdf64 = d * c;
    let s = match sp_dist {
        Distribution::Ggx => smp::ggx_sample_half(uu, alpha),
        Distribution::Beckmann => smp::beckmann_sample_half(uu, alpha),
        Distribution::BlinnPhong => smp::blinn_phong_sample_half(uu, alpha),
    };
    let dh =
        ((s.dir.x as f64 - h64[0]).powi(2) + (s.dir.y as f64 - h64[1]).powi(2) + (s.dir.z as f64 - h64[2]).powi(2))
            .sqrt();
    let dp = (s.pdf as f64 - pdf64).abs() / (s.pdf as f64).abs().max(pdf64.abs()).max(1e-6);
    // Sensitivity to one ulp (of 1.0) of cos θ, the f32 intermediate every
    // path rounds: the pdf as a function of cos θ, in f64.
    let pdf_of_cos = |c: f64| {
        let (c2, s2) = (c * c, (1.0 - c * c).max(0.0));
        let d = match sp_dist {
            Distribution::Ggx => {
                let dd = c2 * a2 + s2;
                a2 / (PI64 * dd * dd)
            }
            Distribution::Beckmann => (-(s2 / c2) / a2).exp() / (PI64 * a2 * c2 * c2),
            Distribution::BlinnPhong => {
                let n = (2.0 / a2 - 2.0).max(0.0);
                (n + 2.0) / (2.0 * PI64) * c.powf(n)
            }
        };
        d * c
    };
    let ulp = f32::EPSILON as f64 / 2.0;
    let c0 = (s.dir.z as f64).min(1.0 - ulp);
    let p0 = pdf_of_cos(c0);
    let sens = (pdf_of_cos(c0 - ulp) - p0).abs() / p0.abs().max(1e-6);
    !(dh <= 1e-6 && dp <= 2e-6 && sens <= 1e-5)
}

fn no_skip(_: usize, _: &common::Check) -> bool {
    false
}

#[allow(clippy::too_many_arguments)]
fn check(
    group: &str,
    body: &str,
    recs: &[Rec],
    out_stride: usize,
    sps: &[GpuSurfacePoint],
    checks: &[common::Check],
    cpu: impl Fn(&Rec) -> Vec<[u32; 4]>,
    skip: impl Fn(usize, &common::Check) -> bool,
) {
    let gpu = run_kernel(group, body, recs, out_stride, sps);
    let expected: Vec<Vec<[u32; 4]>> = recs.iter().map(cpu).collect();
    assert!(expected.iter().all(|e| e.len() == out_stride));
    compare(group, checks, recs, &gpu, &expected, skip);
}

#[test]
fn math_kernels() {
    let mut r = rng(1);
    let recs: Vec<Rec> = (0..N)
        .map(|i| {
            let (mut y, mut x) = (6.0 * r.next_f32() - 3.0, 6.0 * r.next_f32() - 3.0);
            match i % 64 {
                0 => y = 0.0,
                1 => x = 0.0,
                2 => (y, x) = (0.0, 0.0),
                3 => (y, x) = (0.0, -1.0),
                _ => {}
            }
            let acos_in = if i < 3 {
                [-1.0, 0.0, 1.0][i]
            } else {
                2.0 * r.next_f32() - 1.0
            };
            let log2_in = if i == 0 {
                0.0
            } else {
                10f32.powf(60.0 * r.next_f32() - 30.0)
            };
            let floor_in = if i % 7 == 0 {
                (i as f32) - 2000.0
            } else {
                2000.0 * r.next_f32() - 1000.0
            };
            let ln1p_in = match i % 3 {
                0 => -(10f32.powf(-9.0 * r.next_f32())) * 0.999,
                1 => 10f32.powf(-9.0 * r.next_f32()),
                _ => 5.0 * r.next_f32() - 0.99,
            };
            vec![f([y, x, acos_in, log2_in]), f([floor_in, ln1p_in, r.next_f32(), 0.0])]
        })
        .collect();
    let body = "let a = argf(0u); let b = argf(1u);
        putf(0u, vec4<f32>(math_atan2_fast(a.x, a.y), math_acos_fast(a.z), math_log2_fast(a.w), math_floor_fast(b.x)));
        putf(1u, vec4<f32>(math_ln_1p(b.y), math_pow5(b.z), 0.0, 0.0));";
    check(
        "math",
        body,
        &recs,
        2,
        &[],
        &[
            rel("math_atan2_fast", 0, 0, 1),
            rel("math_acos_fast", 0, 1, 1),
            rel("math_log2_fast", 0, 2, 1),
            bits("math_floor_fast", 0, 3, 1),
            rel("math_ln_1p (f32::ln_1p)", 1, 0, 1),
            rel("math_pow5 (f32::powi(5))", 1, 1, 1),
        ],
        |rec| {
            let a = fv(rec, 0);
            let b = fv(rec, 1);
            vec![
                f([
                    math::atan2_fast(a[0], a[1]),
                    math::acos_fast(a[2]),
                    math::log2_fast(a[3]),
                    math::floor_fast(b[0]),
                ]),
                f([b[1].ln_1p(), b[2].powi(5), 0.0, 0.0]),
            ]
        },
        no_skip,
    );
}

#[test]
fn color_kernels() {
    let mut r = rng(2);
    let recs: Vec<Rec> = (0..N)
        .map(|i| {
            let x = if i < 4 {
                [0.0, 0.003_130_8, 0.040_45, 1.0][i]
            } else {
                1.2 * r.next_f32() - 0.1
            };
            vec![
                f([x, x, 0.0, 0.0]),
                f([r.next_f32(), 2.0 * r.next_f32(), r.next_f32(), 0.0]),
            ]
        })
        .collect();
    check(
        "color",
        "let a = argf(0u); let c = argf(1u).xyz;
        putf(0u, vec4<f32>(color_srgb_encode(a.x), color_srgb_decode(a.y), color_luminance(c), 0.0));",
        &recs,
        1,
        &[],
        &[
            rel("color_srgb_encode", 0, 0, 1),
            rel("color_srgb_decode", 0, 1, 1),
            rel("color_luminance", 0, 2, 1),
        ],
        |rec| {
            let a = fv(rec, 0);
            vec![f([
                color::srgb_encode(a[0]),
                color::srgb_decode(a[1]),
                color::luminance(v3(rec, 1)),
                0.0,
            ])]
        },
        no_skip,
    );
}

#[test]
fn fresnel_kernels() {
    let mut r = rng(3);
    let recs: Vec<Rec> = (0..N)
        .map(|i| {
            let f0 = Vec3::new(r.next_f32(), r.next_f32(), r.next_f32());
            let vdh = if i % 5 == 0 {
                1.2 * r.next_f32() - 0.1
            } else {
                dot_at(i, &mut r)
            };
            vec![f(v4(f0, vdh)), f([r.next_f32(), 1.0 + 2.0 * r.next_f32(), 0.0, 0.0])]
        })
        .collect();
    check(
        "fresnel",
        "let a = argf(0u); let b = argf(1u);
        putf(0u, vec4<f32>(brdf_f_schlick(a.xyz, a.w), brdf_f_schlick_scalar(b.x, a.w)));
        putf(1u, vec4<f32>(brdf_f0_from_ior(b.y), 0.0, 0.0, 0.0));",
        &recs,
        2,
        &[],
        &[
            rel("brdf_f_schlick", 0, 0, 3),
            rel("brdf_f_schlick_scalar", 0, 3, 1),
            rel("brdf_f0_from_ior", 1, 0, 1),
        ],
        |rec| {
            let a = fv(rec, 0);
            let b = fv(rec, 1);
            vec![
                f(v4(
                    fresnel::f_schlick(v3(rec, 0), a[3]),
                    fresnel::f_schlick_scalar(b[0], a[3]),
                )),
                f([fresnel::f0_from_ior(b[1]), 0.0, 0.0, 0.0]),
            ]
        },
        no_skip,
    );
}

#[test]
fn distribution_kernels() {
    let mut r = rng(4);
    let recs: Vec<Rec> = (0..N)
        .map(|i| {
            let alpha = alpha_at(i);
            let n_dot_h = if i % 11 == 0 { -r.next_f32() } else { dot_at(i, &mut r) };
            // Half vectors from each lobe (where the values matter) and uniform ones.
            let h = match i % 4 {
                0 | 1 => smp::ggx_sample_half(r.next_vec2(), alpha).dir,
                2 => smp::beckmann_sample_half(r.next_vec2(), alpha).dir,
                _ => unit(&mut r),
            };
            let alpha_l = alpha_at(i / 64 + i);
            vec![f([n_dot_h, alpha, h.z * h.z, h.x * h.x + h.y * h.y]), f(v4(h, alpha_l))]
        })
        .collect();
    check(
        "distribution",
        "let a = argf(0u); let b = argf(1u);
        putf(0u, vec4<f32>(brdf_d_ggx(a.x, a.y), brdf_d_beckmann(a.x, a.y), brdf_d_blinn_phong(a.x, a.y), brdf_lambda_ggx(a.x, a.y)));
        putf(1u, vec4<f32>(brdf_d_ggx_local(b.xyz, b.w), brdf_d_beckmann_local(b.xyz, b.w), brdf_d_blinn_phong_local(b.xyz, b.w), brdf_blinn_phong_exponent(a.y)));
        putf(2u, vec4<f32>(brdf_d_ggx_cs(a.z, a.w, b.w), brdf_d_ggx_local(b.xyz, a.y), brdf_d_blinn_phong_local(b.xyz, a.y), 0.0));",
        &recs,
        3,
        &[],
        &[
            rel("brdf_d_ggx", 0, 0, 1),
            rel("brdf_d_beckmann", 0, 1, 1),
            rel("brdf_d_blinn_phong", 0, 2, 1),
            rel("brdf_lambda_ggx", 0, 3, 1),
            rel("brdf_d_ggx_local", 1, 0, 1),
            rel("brdf_d_beckmann_local", 1, 1, 1),
            rel("brdf_d_blinn_phong_local", 1, 2, 1),
            rel("brdf_blinn_phong_exponent", 1, 3, 1),
            rel("brdf_d_ggx_cs", 2, 0, 1),
            rel("brdf_d_ggx_local (lobe's own alpha)", 2, 1, 1),
            rel("brdf_d_blinn_phong_local (lobe's alpha)", 2, 2, 1),
        ],
        |rec| {
            let a = fv(rec, 0);
            let h = v3(rec, 1);
            let al = fv(rec, 1)[3];
            vec![
                f([dist::d_ggx(a[0], a[1]), dist::d_beckmann(a[0], a[1]), dist::d_blinn_phong(a[0], a[1]), dist::lambda_ggx(a[0], a[1])]),
                f([
                    dist::d_ggx_local(h, al),
                    dist::d_beckmann_local(h, al),
                    dist::d_blinn_phong_local(h, al),
                    dist::blinn_phong_exponent(a[1]),
                ]),
                f([dist::d_ggx_cs(a[2], a[3], al), dist::d_ggx_local(h, a[1]), dist::d_blinn_phong_local(h, a[1]), 0.0]),
            ]
        },
        no_skip,
    );
}

#[test]
fn shadowing_kernels() {
    let mut r = rng(5);
    let recs: Vec<Rec> = (0..N)
        .map(|i| {
            let d = [
                dot_at(i, &mut r),
                dot_at(i + 3, &mut r),
                dot_at(i + 5, &mut r),
                dot_at(i + 7, &mut r),
            ];
            vec![f(d), f([alpha_at(i), dot_at(i / 3, &mut r), 0.0, 0.0])]
        })
        .collect();
    check(
        "shadowing",
        "let d = argf(0u); let b = argf(1u);
        putf(0u, vec4<f32>(brdf_g_cook_torrance(d.x, d.y, d.z, d.w), brdf_g_smith_separable(d.y, d.z, b.x),
            brdf_g_smith_correlated(d.y, d.z, b.x), brdf_g_schlick_ggx(d.y, d.z, b.x)));
        putf(1u, vec4<f32>(brdf_g_tri_ace(d.y, d.z), brdf_g1_smith_ggx(b.y, b.x), brdf_clamp_dot(d.x), 0.0));",
        &recs,
        2,
        &[],
        &[
            rel("brdf_g_cook_torrance", 0, 0, 1),
            rel("brdf_g_smith_separable", 0, 1, 1),
            rel("brdf_g_smith_correlated", 0, 2, 1),
            rel("brdf_g_schlick_ggx", 0, 3, 1),
            rel("brdf_g_tri_ace", 1, 0, 1),
            rel("brdf_g1_smith_ggx", 1, 1, 1),
            bits("brdf_clamp_dot", 1, 2, 1),
        ],
        |rec| {
            let d = fv(rec, 0);
            let b = fv(rec, 1);
            vec![
                f([
                    shad::g_cook_torrance(d[0], d[1], d[2], d[3]),
                    shad::g_smith_separable(d[1], d[2], b[0]),
                    shad::g_smith_correlated(d[1], d[2], b[0]),
                    shad::g_schlick_ggx(d[1], d[2], b[0]),
                ]),
                f([
                    shad::g_tri_ace(d[1], d[2]),
                    shad::g1_smith_ggx(b[1], b[0]),
                    lumo_core::brdf::clamp_dot(d[0]),
                    0.0,
                ]),
            ]
        },
        no_skip,
    );
}

#[test]
fn diffuse_kernels() {
    let mut r = rng(6);
    let recs: Vec<Rec> = (0..N)
        .map(|i| {
            let albedo = Vec3::new(r.next_f32(), r.next_f32(), r.next_f32());
            let rough = if i % 13 == 0 { 0.0 } else { r.next_f32() };
            vec![
                f(v4(albedo, rough)),
                f([dot_at(i, &mut r), dot_at(i + 2, &mut r), dot_at(i + 4, &mut r), 0.0]),
            ]
        })
        .collect();
    check(
        "diffuse",
        "let a = argf(0u); let d = argf(1u);
        putf(0u, vec4<f32>(brdf_lambert(a.xyz), 0.0));
        putf(1u, vec4<f32>(brdf_disney_renormalized(a.xyz, d.x, d.y, d.z, a.w), 0.0));",
        &recs,
        2,
        &[],
        &[rel("brdf_lambert", 0, 0, 3), rel("brdf_disney_renormalized", 1, 0, 3)],
        |rec| {
            let a = fv(rec, 0);
            let d = fv(rec, 1);
            let c = v3(rec, 0);
            vec![
                f(v4(diffuse::lambert(c), 0.0)),
                f(v4(diffuse::disney_renormalized(c, d[0], d[1], d[2], a[3]), 0.0)),
            ]
        },
        no_skip,
    );
}

#[test]
fn model_kernels() {
    let recs: Vec<Rec> = BrdfModel::ALL
        .iter()
        .map(|&m| vec![u([brdf_model_tag(m), 0, 0, 0])])
        .collect();
    check(
        "model",
        "let m = argu(0u).x;
        putu(0u, vec4<u32>(brdf_model_distribution(m), brdf_model_shadowing(m), brdf_model_diffuse(m), 0u));",
        &recs,
        1,
        &[],
        &[bits("brdf_model_{distribution,shadowing,diffuse}", 0, 0, 3)],
        |rec| {
            let m = BrdfModel::ALL
                .into_iter()
                .find(|&m| brdf_model_tag(m) == rec[0][0])
                .unwrap();
            vec![u([
                m.distribution() as u32,
                m.shadowing() as u32,
                m.diffuse() as u32,
                0,
            ])]
        },
        no_skip,
    );
}

#[test]
fn sampling_sequences_and_hashes() {
    let mut r = rng(7);
    let recs: Vec<Rec> = (0..N)
        .map(|k| {
            let i = match k {
                0 => 0,
                1 => 1,
                2 => (1 << 25) - 1,
                3 => u32::MAX,
                4 => u32::MAX - 1,
                _ if k < 1024 => k as u32,
                _ => r.next_u32(),
            };
            let n = 1 + (r.next_u32() % 4096).max(i.min(4095));
            let p = Vec2::new(r.next_f32(), r.next_f32());
            let off = if k % 9 == 0 {
                Vec2::new(1.0 - p.x, 0.0)
            } else {
                r.next_vec2()
            };
            vec![
                u([i, n, r.next_u32(), k as u32 % 1920]),
                u([k as u32 / 1920, k as u32 % 7, r.next_u32(), 0]),
                f([p.x, p.y, off.x, off.y]),
            ]
        })
        .collect();
    check(
        "sampling sequences",
        "let a = argu(0u); let b = argu(1u); let c = argf(2u);
        putu(0u, vec4<u32>(sampling_pcg_hash(b.z), bitcast<u32>(sampling_radical_inverse_base2(a.x)),
            bitcast<u32>(sampling_sobol_dim2(a.x)), bitcast<u32>(sampling_u32_to_unit(b.z))));
        let pr = sampling_pixel_rotation(a.z, a.w, b.x, b.y);
        let hm = sampling_hammersley(a.x, a.y);
        putu(1u, vec4<u32>(bitcast<vec2<u32>>(pr), bitcast<vec2<u32>>(hm)));
        putf(2u, vec4<f32>(sampling_cranley_patterson(c.xy, c.zw), 0.0, 0.0));",
        &recs,
        3,
        &[],
        &[
            bits("sampling_pcg_hash", 0, 0, 1),
            bits("sampling_radical_inverse_base2", 0, 1, 1),
            bits("sampling_sobol_dim2", 0, 2, 1),
            bits("sampling_u32_to_unit", 0, 3, 1),
            bits("sampling_pixel_rotation", 1, 0, 2),
            rel("sampling_hammersley (i/n)", 1, 2, 1),
            bits("sampling_hammersley (radical inverse)", 1, 3, 1),
            bits("sampling_cranley_patterson", 2, 0, 2),
        ],
        |rec| {
            let [i, n, seed, x] = rec[0];
            let [y, dim, h, _] = rec[1];
            let c = fv(rec, 2);
            let pr = smp::pixel_rotation(seed, x, y, dim);
            let hm = smp::hammersley(i, n);
            let cp = smp::cranley_patterson(Vec2::new(c[0], c[1]), Vec2::new(c[2], c[3]));
            vec![
                u([
                    smp::pcg_hash(h),
                    smp::radical_inverse_base2(i).to_bits(),
                    smp::sobol_dim2(i).to_bits(),
                    smp::u32_to_unit(h).to_bits(),
                ]),
                u([pr.x.to_bits(), pr.y.to_bits(), hm.x.to_bits(), hm.y.to_bits()]),
                f([cp.x, cp.y, 0.0, 0.0]),
            ]
        },
        no_skip,
    );
}

#[test]
fn sampling_warps_and_frames() {
    let mut r = rng(8);
    let recs: Vec<Rec> = (0..N)
        .map(|i| {
            let uu = if i < 16 {
                Vec2::new((i % 4) as f32 / 4.0, (i / 4) as f32 / 4.0)
            } else {
                r.next_vec2()
            };
            let alpha = alpha_at(i);
            let v = upper(i, &mut r);
            let n = match i % 500 {
                0 => Vec3::Z,
                1 => -Vec3::Z,
                2 => Vec3::new(1e-4, 0.0, -1.0).normalize(),
                _ => unit(&mut r),
            };
            let w = unit(&mut r) * (0.5 + r.next_f32());
            vec![
                f([uu.x, uu.y, alpha, 0.0]),
                f(v4(v, 0.0)),
                f(v4(n, 0.0)),
                f(v4(w, dot_at(i, &mut r))),
            ]
        })
        .collect();
    let body = "let a = argf(0u); let uu = a.xy; let alpha = a.y * 0.0 + a.z;
        let v = argf(1u).xyz; let n = argf(2u).xyz; let w4 = argf(3u); let w = w4.xyz; let c = w4.w;
        let s0 = sampling_uniform_hemisphere(uu); putf(0u, vec4<f32>(s0.dir, s0.pdf));
        let s1 = sampling_uniform_sphere(uu); putf(1u, vec4<f32>(s1.dir, s1.pdf));
        let s2 = sampling_cosine_hemisphere(uu); putf(2u, vec4<f32>(s2.dir, s2.pdf));
        let s3 = sampling_ggx_sample_half(uu, alpha); putf(3u, vec4<f32>(s3.dir, s3.pdf));
        let s4 = sampling_beckmann_sample_half(uu, alpha); putf(4u, vec4<f32>(s4.dir, s4.pdf));
        let s5 = sampling_blinn_phong_sample_half(uu, alpha); putf(5u, vec4<f32>(s5.dir, s5.pdf));
        let s6 = sampling_ggx_vndf_sample(uu, v, alpha); putf(6u, vec4<f32>(s6.dir, s6.pdf));
        let fr = sampling_frame_new(n);
        putf(7u, vec4<f32>(fr.t, sampling_cosine_hemisphere_pdf(c)));
        putf(8u, vec4<f32>(fr.b, sampling_ggx_half_pdf(c, alpha)));
        putf(9u, vec4<f32>(sampling_frame_to_world(fr, w), sampling_half_to_light_pdf(c * 7.0, v.x)));
        putf(10u, vec4<f32>(sampling_frame_to_local(fr, w), sampling_ggx_vndf_pdf(v, n, alpha)));
        putf(11u, vec4<f32>(sampling_reflect(v, n), 0.0));
        putf(12u, vec4<f32>(sampling_spherical_dir(c, TAU * uu.x), 0.0));";
    let mut checks = vec![];
    let names = [
        "sampling_uniform_hemisphere",
        "sampling_uniform_sphere",
        "sampling_cosine_hemisphere",
        "sampling_ggx_sample_half",
        "sampling_beckmann_sample_half",
        "sampling_blinn_phong_sample_half",
        "sampling_ggx_vndf_sample",
    ];
    let pdf_names = [
        "sampling_uniform_hemisphere pdf",
        "sampling_uniform_sphere pdf",
        "sampling_cosine_hemisphere pdf",
        "sampling_ggx_sample_half pdf",
        "sampling_beckmann_sample_half pdf",
        "sampling_blinn_phong_sample_half pdf",
        "sampling_ggx_vndf_sample pdf",
    ];
    for k in 0..7 {
        checks.push(vector(names[k], k, 0, 3));
        checks.push(rel(pdf_names[k], k, 3, 1));
    }
    checks.extend([
        vector("sampling_frame_new t", 7, 0, 3),
        rel("sampling_cosine_hemisphere_pdf", 7, 3, 1),
        vector("sampling_frame_new b", 8, 0, 3),
        rel("sampling_ggx_half_pdf", 8, 3, 1),
        vector("sampling_frame_to_world", 9, 0, 3),
        rel("sampling_half_to_light_pdf", 9, 3, 1),
        vector("sampling_frame_to_local", 10, 0, 3),
        rel("sampling_ggx_vndf_pdf", 10, 3, 1),
        vector("sampling_reflect", 11, 0, 3),
        vector("sampling_spherical_dir", 12, 0, 3),
    ]);
    let cpu = |rec: &Rec| {
        let a = fv(rec, 0);
        let uu = Vec2::new(a[0], a[1]);
        let alpha = a[2];
        let v = v3(rec, 1);
        let n = v3(rec, 2);
        let w = v3(rec, 3);
        let c = fv(rec, 3)[3];
        let s = [
            smp::uniform_hemisphere(uu),
            smp::uniform_sphere(uu),
            smp::cosine_hemisphere(uu),
            smp::ggx_sample_half(uu, alpha),
            smp::beckmann_sample_half(uu, alpha),
            smp::blinn_phong_sample_half(uu, alpha),
            smp::ggx_vndf_sample(uu, v, alpha),
        ];
        let fr = Frame::new(n);
        let mut out: Vec<[u32; 4]> = s.iter().map(|s| f(v4(s.dir, s.pdf))).collect();
        out.push(f(v4(fr.t, smp::cosine_hemisphere_pdf(c))));
        out.push(f(v4(fr.b, smp::ggx_half_pdf(c, alpha))));
        out.push(f(v4(fr.to_world(w), smp::half_to_light_pdf(c * 7.0, v.x))));
        out.push(f(v4(fr.to_local(w), smp::ggx_vndf_pdf(v, n, alpha))));
        out.push(f(v4(smp::reflect(v, n), 0.0)));
        out.push(f(v4(smp::spherical_dir(c, std::f32::consts::TAU * uu.x), 0.0)));
        out
    };
    let mut expected: Vec<Vec<[u32; 4]>> = recs.iter().map(cpu).collect();
    let gpu = run_kernel("sampling warps", body, &recs, 13, &[]);
    // The VNDF warp (Heitz 2018) turns a 4e-5 difference in its direction
    // (below) into 1e-4 in D at α ~ 1e-2; its pdf is therefore held to the
    // Rust pdf *of the direction the GPU returned* (ggx_vndf_pdf itself is
    // compared on given inputs further down, slot 10).
    for (r, (e, g)) in expected.iter_mut().zip(&gpu).enumerate() {
        let h = Vec3::from_slice(&g[6].map(f32::from_bits)[..3]);
        let a = fv(&recs[r], 0);
        e[6][3] = smp::ggx_vndf_pdf(v3(&recs[r], 1), h, a[2]).to_bits();
    }
    let dists = [Distribution::Ggx, Distribution::Beckmann, Distribution::BlinnPhong];
    let ill: Vec<[bool; 3]> = recs
        .iter()
        .map(|rec| {
            let a = fv(rec, 0);
            dists.map(|d| sample_f32_limited(d, Vec2::new(a[0], a[1]), a[2]))
        })
        .collect();
    let limited = |r: usize, c: &common::Check| (3..6).contains(&c.slot) && ill[r][c.slot - 3];
    compare("sampling warps", &checks, &recs, &gpu, &expected, limited);
    compare_with(
        "sampling warps, f32-limited half-vector samples (reported)",
        &checks[6..12],
        &recs,
        &gpu,
        &expected,
        |r, c| !limited(r, c),
        false,
    );
}

/// A constant environment: every lookup, filtered or not, is `L` exactly.
fn constant_env(l: Vec3) -> Environment {
    Environment::from_equirect(Image::from_pixels(8, 4, vec![l; 32]).unwrap(), 0.0, 1.0)
}

#[test]
fn environment_kernels() {
    let env = constant_env(Vec3::ONE);
    let omega_p = env.cube.texel_solid_angle();
    let mut r = rng(9);
    let axes = [
        Vec3::X,
        -Vec3::X,
        Vec3::Y,
        -Vec3::Y,
        Vec3::Z,
        -Vec3::Z,
        Vec3::new(1.0, 1.0, 1.0).normalize(),
    ];
    let recs: Vec<Rec> = (0..N)
        .map(|i| {
            let d = if i < axes.len() { axes[i] } else { unit(&mut r) };
            let uv = r.next_vec2();
            let rot = r.next_f32() * std::f32::consts::TAU;
            let pdf = if i % 50 == 0 {
                0.0
            } else {
                10f32.powf(8.0 * r.next_f32() - 3.0)
            };
            let n = if i % 77 == 0 { 0 } else { 1 + r.next_u32() % 1024 };
            vec![
                f(v4(d, 0.0)),
                f([uv.x, uv.y, rot.cos(), rot.sin()]),
                f([pdf, omega_p, 0.0, 0.0]),
                u([n, 0, 0, 0]),
            ]
        })
        .collect();
    check(
        "environment",
        "let d = argf(0u).xyz; let b = argf(1u); let c = argf(2u); let n = argu(3u).x;
        putf(0u, vec4<f32>(environment_dir_to_uv(d), environment_filtered_lod(c.x, n, c.y), 0.0));
        putf(1u, vec4<f32>(environment_uv_to_dir(b.xy), 0.0));
        let cc = cube_dir_to_face(d);
        putu(2u, vec4<u32>(cc.face, 0u, 0u, 0u));
        putf(3u, vec4<f32>(cc.st, 0.0, 0.0));
        putf(4u, vec4<f32>(environment_to_env(d, b.z, b.w), 0.0));
        putf(5u, vec4<f32>(environment_to_world(d, b.z, b.w), 0.0));
        let fd = cube_face_dir(cc.face, 2.0 * cc.st.x - 1.0, 2.0 * cc.st.y - 1.0);
        putf(6u, vec4<f32>(fd, 0.0));",
        &recs,
        7,
        &[],
        &[
            vector("environment_dir_to_uv", 0, 0, 2),
            rel("environment_filtered_lod", 0, 2, 1),
            vector("environment_uv_to_dir", 1, 0, 3),
            bits("cube_dir_to_face (face)", 2, 0, 1),
            vector("cube_dir_to_face (s, t)", 3, 0, 2),
            vector("environment_to_env", 4, 0, 3),
            vector("environment_to_world", 5, 0, 3),
            vector("cube_face_dir", 6, 0, 3),
        ],
        |rec| {
            let d = v3(rec, 0);
            let b = fv(rec, 1);
            let c = fv(rec, 2);
            let n = rec[3][0];
            let uv = equirect::dir_to_uv(d);
            let (face, st) = cube::dir_to_face(d);
            // The rotation's own cos/sin, as Environment stores them.
            let (cr, sr) = (b[2], b[3]);
            let to_env = Vec3::new(cr * d.x - sr * d.z, d.y, sr * d.x + cr * d.z);
            let to_world = Vec3::new(cr * d.x + sr * d.z, d.y, -sr * d.x + cr * d.z);
            let fd = cube::face_dir(face, 2.0 * st.x - 1.0, 2.0 * st.y - 1.0);
            vec![
                f([uv.x, uv.y, env.filtered_lod(c[0], n), 0.0]),
                f(v4(equirect::uv_to_dir(Vec2::new(b[0], b[1])), 0.0)),
                u([face as u32, 0, 0, 0]),
                f([st.x, st.y, 0.0, 0.0]),
                f(v4(to_env, 0.0)),
                f(v4(to_world, 0.0)),
                f(v4(fd, 0.0)),
            ]
        },
        no_skip,
    );
    // Environment's own rotation agrees with the formulas used above.
    let e = Environment::from_equirect(Image::from_pixels(8, 4, vec![Vec3::ONE; 32]).unwrap(), 37.0, 1.0);
    let d = Vec3::new(0.3, -0.5, 0.8).normalize();
    let (s, c) = 37f32.to_radians().sin_cos();
    assert!((e.to_env(d) - Vec3::new(c * d.x - s * d.z, d.y, s * d.x + c * d.z)).length() < 1e-6);
    assert!((e.to_world(d) - Vec3::new(c * d.x + s * d.z, d.y, -s * d.x + c * d.z)).length() < 1e-6);
}

/// Surface points covering every distribution × shadowing × diffuse, with
/// metals, dielectrics, mixes, coats and white layers, alphas MIN_ALPHA..1.
fn surface_points() -> Vec<SurfacePoint> {
    let mut r = rng(10);
    let mut out = Vec::new();
    let dists = [Distribution::Ggx, Distribution::Beckmann, Distribution::BlinnPhong];
    let diffs = [Diffuse::Lambert, Diffuse::DisneyRenormalized];
    for rep in 0..3 {
        for &distribution in &dists {
            for shadowing in Shadowing::ALL {
                for &diffuse in &diffs {
                    let k = out.len();
                    let roughness = [0.0, 0.05, 0.3, 0.7, 1.0, r.next_f32()][k % 6];
                    let metallic = [0.0, 1.0, 0.5, r.next_f32()][(k + rep) % 4];
                    out.push(SurfacePoint {
                        base_color: Vec3::new(r.next_f32(), r.next_f32(), r.next_f32()),
                        metallic,
                        roughness,
                        alpha: (roughness * roughness).max(MIN_ALPHA),
                        f0: if k % 3 == 0 {
                            Vec3::splat(0.04)
                        } else {
                            Vec3::new(r.next_f32(), r.next_f32(), r.next_f32())
                        },
                        specular: [1.0, 0.0, r.next_f32()][(k / 2) % 3],
                        distribution,
                        shadowing,
                        diffuse,
                        clearcoat: [0.0, 1.0, r.next_f32()][(k / 3 + rep) % 3],
                        clearcoat_f0: 0.04,
                        white: [0.0, 0.0, r.next_f32(), 1.0][(k / 5 + rep) % 4],
                    });
                }
            }
        }
    }
    out
}

#[test]
fn material_kernels() {
    let sps = surface_points();
    let gpu_sps: Vec<GpuSurfacePoint> = sps.iter().map(GpuSurfacePoint::from).collect();
    let mut r = rng(11);
    let recs: Vec<Rec> = (0..N)
        .map(|i| {
            let k = i % sps.len();
            let sp = &sps[k];
            let v = upper(i, &mut r);
            let uu = r.next_vec2();
            // Light directions around the lobe's reflection, uniform ones, and a few below.
            let l = match i % 8 {
                0..=4 => smp::reflect(v, sp.sample_half(r.next_vec2()).dir),
                5 | 6 => upper(i + 1, &mut r),
                _ => unit(&mut r),
            };
            let h = (v + l).normalize();
            let vdh = v.dot(h).max(0.0);
            vec![
                f(v4(v, 0.0)),
                f(v4(l, vdh)),
                f(v4(h, 0.0)),
                f([uu.x, uu.y, 0.0, 0.0]),
                u([k as u32, 0, 0, 0]),
            ]
        })
        .collect();
    let body = "let sp = parity_sp[argu(4u).x];
        let v = argf(0u).xyz; let l4 = argf(1u); let l = l4.xyz; let vdh = l4.w; let h = argf(2u).xyz; let uu = argf(3u).xy;
        putf(0u, vec4<f32>(material_eval(sp, v, l), material_diffuse_scale(sp, vdh)));
        putf(1u, vec4<f32>(material_specular_fresnel(sp, vdh), material_d(sp, h)));
        putf(2u, vec4<f32>(material_diffuse_brdf(sp, v.z, l.z, vdh), material_g(sp, max(h.z, 0.0), v.z, l.z, vdh)));
        putf(3u, vec4<f32>(material_eval_diffuse_lobe(sp, v.z, l.z, vdh), material_half_pdf(sp, h)));
        putf(4u, vec4<f32>(material_eval_specular_lobe(sp, v.z, l.z, h, vdh), material_coat_reflectance(sp, v.z)));
        let s = material_sample_half(sp, uu);
        putf(5u, vec4<f32>(s.dir, s.pdf));
        putf(6u, vec4<f32>(material_lobe_weights(sp, v.z), material_coat_transmittance(sp, v.z), 0.0));";
    let checks = [
        rel("material_eval", 0, 0, 3),
        rel("material_diffuse_scale", 0, 3, 1),
        rel("material_specular_fresnel", 1, 0, 3),
        rel("material_d", 1, 3, 1),
        rel("material_diffuse_brdf", 2, 0, 3),
        rel("material_g", 2, 3, 1),
        rel("material_eval_diffuse_lobe", 3, 0, 3),
        rel("material_half_pdf", 3, 3, 1),
        rel("material_eval_specular_lobe", 4, 0, 3),
        rel("material_coat_reflectance", 4, 3, 1),
        vector("material_sample_half", 5, 0, 3),
        rel("material_sample_half pdf", 5, 3, 1),
        rel("material_lobe_weights", 6, 0, 2),
        rel("material_coat_transmittance", 6, 2, 1),
    ];
    let cpu = |rec: &Rec| {
        let sp = &sps[rec[4][0] as usize];
        let v = v3(rec, 0);
        let l = v3(rec, 1);
        let vdh = fv(rec, 1)[3];
        let h = v3(rec, 2);
        let uu = Vec2::new(fv(rec, 3)[0], fv(rec, 3)[1]);
        let s = sp.sample_half(uu);
        let (wd, ws) = sp.lobe_weights(v.z);
        vec![
            f(v4(sp.eval(v, l), sp.diffuse_scale(vdh))),
            f(v4(sp.specular_fresnel(vdh), sp.d(h))),
            f(v4(sp.diffuse_brdf(v.z, l.z, vdh), sp.g(h.z.max(0.0), v.z, l.z, vdh))),
            f(v4(sp.eval_diffuse_lobe(v.z, l.z, vdh), sp.half_pdf(h))),
            f(v4(sp.eval_specular_lobe(v.z, l.z, h, vdh), sp.coat_reflectance(v.z))),
            f(v4(s.dir, s.pdf)),
            f([wd, ws, sp.coat_transmittance(v.z), 0.0]),
        ]
    };
    let expected: Vec<Vec<[u32; 4]>> = recs.iter().map(cpu).collect();
    let gpu = run_kernel("material", body, &recs, 7, &gpu_sps);
    let ill: Vec<bool> = recs
        .iter()
        .zip(&expected)
        .map(|(rec, e)| {
            let _ = e;
            let sp = &sps[rec[4][0] as usize];
            sample_f32_limited(sp.distribution, Vec2::new(fv(rec, 3)[0], fv(rec, 3)[1]), sp.alpha)
        })
        .collect();
    compare("material", &checks, &recs, &gpu, &expected, |r, c| {
        c.slot == 5 && ill[r]
    });
    compare_with(
        "material, f32-limited half-vector samples (reported)",
        &checks[10..12],
        &recs,
        &gpu,
        &expected,
        |r, _| !ill[r],
        false,
    );
}

#[test]
fn mc_estimator_kernels() {
    let radiance = Vec3::new(0.75, 1.5, 3.0);
    let env = constant_env(radiance);
    let sps = surface_points();
    let gpu_sps: Vec<GpuSurfacePoint> = sps.iter().map(GpuSurfacePoint::from).collect();
    let mut r = rng(12);
    let recs: Vec<Rec> = (0..N)
        .map(|i| {
            let k = i % sps.len();
            let v = upper(i, &mut r);
            let cosine = (i / sps.len()) % 2;
            let uu = r.next_vec2();
            let n = unit(&mut r);
            let wo = if i % 10 == 0 {
                unit(&mut r)
            } else {
                (n + unit(&mut r) * 0.9).normalize()
            };
            vec![
                f(v4(v, cosine as f32)),
                f([uu.x, uu.y, 0.0, 0.0]),
                f(v4(n, 0.0)),
                f(v4(wo, 0.0)),
                u([k as u32, 0, 0, 0]),
            ]
        })
        .collect();
    let body = format!(
        "let sp = parity_sp[argu(4u).x];
        let v4_ = argf(0u); let v = v4_.xyz; let cosine = v4_.w > 0.5; let uu = argf(1u).xy;
        let n = argf(2u).xyz; let wo = argf(3u).xyz;
        let L = vec3<f32>({}f, {}f, {}f);
        let ds = mc_diffuse_sample(sp, v, uu, cosine);
        putf(0u, vec4<f32>(mc_diffuse_contribution(sp, v, uu, cosine, L), b2f(ds.valid)));
        putf(1u, vec4<f32>(ds.l, ds.lod_pdf));
        let ss = mc_specular_sample(sp, v, uu);
        putf(2u, vec4<f32>(mc_specular_contribution(sp, v, uu, L), b2f(ss.valid)));
        putf(3u, vec4<f32>(ss.l, ss.lod_pdf));
        let sf = estimate_shading_frame(n, wo);
        putf(4u, vec4<f32>(sf.v, 0.0));
        putf(5u, vec4<f32>(estimate_coat_mirror(sp, sf, L), 0.0));
        putf(6u, vec4<f32>(estimate_coat_mirror_dir(sf), 0.0));",
        radiance.x, radiance.y, radiance.z
    );
    // Per record: (diffuse valid, specular valid) on the CPU side, for skipping directions.
    let cpu = |rec: &Rec| {
        let sp = &sps[rec[4][0] as usize];
        let v = v3(rec, 0);
        let cosine = fv(rec, 0)[3] > 0.5;
        let uu = Vec2::new(fv(rec, 1)[0], fv(rec, 1)[1]);
        let n = v3(rec, 2);
        let wo = v3(rec, 3);
        let opts = McOptions {
            diffuse_samples: 64,
            specular_samples: 64,
            cosine_diffuse: cosine,
            filtered: false,
        };
        let local = ShadingFrame {
            frame: Frame::new(Vec3::Z),
            v,
        };
        let dc = diffuse_sample(&env, sp, &local, uu, &opts);
        let ds = if cosine {
            smp::cosine_hemisphere(uu)
        } else {
            smp::uniform_hemisphere(uu)
        };
        let d_valid = dc != Vec3::ZERO;
        let sc = specular_sample(&env, sp, &local, uu, &opts);
        let hs = sp.sample_half(uu);
        let sl = smp::reflect(v, hs.dir);
        let weight = (1.0 - sp.white) * sp.coat_transmittance(v.z);
        let s_valid = weight > 0.0 && sl.z > 0.0 && v.dot(hs.dir) > 0.0;
        let sf = ShadingFrame::new(n, wo);
        let mirror_dir = sf.frame.to_world(smp::reflect(sf.v, Vec3::Z));
        vec![
            f(v4(dc, d_valid as u32 as f32)),
            f(v4(ds.dir, ds.pdf)),
            f(v4(sc, s_valid as u32 as f32)),
            f(v4(sl, smp::half_to_light_pdf(hs.pdf, v.dot(hs.dir)))),
            f(v4(sf.v, 0.0)),
            f(v4(coat_mirror(&env, sp, &sf), 0.0)),
            f(v4(mirror_dir, 0.0)),
        ]
    };
    let expected: Vec<Vec<[u32; 4]>> = recs.iter().map(cpu).collect();
    let valid: Vec<(bool, bool)> = expected
        .iter()
        .map(|e| (f32::from_bits(e[0][3]) > 0.5, f32::from_bits(e[2][3]) > 0.5))
        .collect();
    let gpu = run_kernel("mc", &body, &recs, 7, &gpu_sps);
    let ill: Vec<bool> = recs
        .iter()
        .map(|rec| {
            let sp = &sps[rec[4][0] as usize];
            let uu = Vec2::new(fv(rec, 1)[0], fv(rec, 1)[1]);
            sample_f32_limited(sp.distribution, uu, sp.alpha)
        })
        .collect();
    let checks = [
        rel("mc_diffuse_contribution", 0, 0, 3),
        bits("mc_diffuse_sample valid", 0, 3, 1),
        vector("mc_diffuse_sample l", 1, 0, 3),
        rel("mc_diffuse_sample lod pdf", 1, 3, 1),
        rel("mc_specular_contribution", 2, 0, 3),
        bits("mc_specular_sample valid", 2, 3, 1),
        vector("mc_specular_sample l", 3, 0, 3),
        rel("mc_specular_sample lod pdf", 3, 3, 1),
        vector("estimate_shading_frame v", 4, 0, 3),
        rel("estimate_coat_mirror", 5, 0, 3),
        vector("estimate_coat_mirror_dir", 6, 0, 3),
    ];
    compare("mc estimator", &checks, &recs, &gpu, &expected, |rec, c| match c.slot {
        1 => !valid[rec].0,
        2 => ill[rec] && c.first == 0,
        3 => !valid[rec].1 || ill[rec],
        _ => false,
    });
    compare_with(
        "mc estimator, f32-limited half-vector samples (reported)",
        &[checks[4], checks[6], checks[7]],
        &recs,
        &gpu,
        &expected,
        |rec, c| !ill[rec] || (c.slot == 3 && !valid[rec].1),
        false,
    );
}
