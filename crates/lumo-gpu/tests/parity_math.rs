//! GPU/CPU parity of the numeric kernels (shaders/math.wgsl) and colour
//! (shaders/color.wgsl): each WGSL function with a Rust twin is
//! evaluated in a compute shader on a grid of 4096 inputs covering its
//! domain and compared with lumo-core (relative error < 1e-4 with
//! max(|a|, |b|, 1e-6) in the denominator; directions and texture
//! coordinates as vectors; integer hashes, tags and exact conversions bit
//! for bit). The harness is tests/common; run with `--nocapture` to see the
//! worst error of each function.

#![allow(clippy::manual_is_multiple_of)]

mod common;

use common::{bits, check, f, fv, no_skip, rel, rng, v3, Rec, N};
use lumo_core::{color, math};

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

/// math_bilinear_taps_wrap_u + math_bilinear_blend (the image masks' and the
/// reference equirect's lookups) against BilinearTaps::wrap_u / blend:
/// indices bit for bit, weights and blends relative.
#[test]
fn bilinear_taps_kernels() {
    let mut r = rng(9);
    let sizes = [(1u32, 1u32), (2, 1), (37, 19), (64, 32), (1024, 512)];
    let recs: Vec<Rec> = (0..N)
        .map(|i| {
            let (w, h) = sizes[i % sizes.len()];
            let u = 1.02 * r.next_f32() - 0.01;
            let v = 1.2 * r.next_f32() - 0.1;
            vec![
                f([u, v, f32::from_bits(w), f32::from_bits(h)]),
                f([r.next_f32(), r.next_f32(), r.next_f32(), r.next_f32()]),
            ]
        })
        .collect();
    let body = "let a = argf(0u); let c = argf(1u);
        let t = math_bilinear_taps_wrap_u(a.x, a.y, bitcast<u32>(a.z), bitcast<u32>(a.w));
        putu(0u, t.index);
        let b = math_bilinear_blend(t, vec3<f32>(c.x), vec3<f32>(c.y), vec3<f32>(c.z), vec3<f32>(c.w));
        putf(1u, vec4<f32>(t.t, b.x, 0.0));";
    check(
        "bilinear taps",
        body,
        &recs,
        2,
        &[],
        &[
            bits("math_bilinear_taps_wrap_u index", 0, 0, 4),
            rel("math_bilinear_taps_wrap_u weights", 1, 0, 2),
            rel("math_bilinear_blend", 1, 2, 1),
        ],
        |rec| {
            let a = fv(rec, 0);
            let c = fv(rec, 1);
            let t = math::BilinearTaps::wrap_u(a[0], a[1], a[2].to_bits() as usize, a[3].to_bits() as usize);
            vec![
                common::u(t.index.map(|i| i as u32)),
                f([t.tx, t.ty, t.blend(c[0], c[1], c[2], c[3]), 0.0]),
            ]
        },
        no_skip,
    );
}
