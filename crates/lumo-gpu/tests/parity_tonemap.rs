//! GPU/CPU parity of the tone maps (shaders/tonemap.wgsl ↔
//! lumo-core/src/tonemap.rs): the ACES fit, PBR Neutral, AgX and its
//! sigmoid, and `Tonemap::apply` for every curve by its tag, on 4096
//! colours from 0 to 10⁵ (log grid, greys, saturated and negative channels,
//! each curve's breakpoints). Relative error < 1e-4 (harness: tests/common);
//! run with `--nocapture` for the worst errors.

#![allow(clippy::manual_is_multiple_of)]

mod common;

use common::{compare, compare_with, f, fv, no_skip, rel, rng, run_kernel, v3, v4, vector, Rec, N};
use glam::Vec3;
use lumo_core::tonemap::{self, Tonemap};
use lumo_gpu::types::tonemap_tag;

/// A channel value: the curves' breakpoints first, then log-uniform over
/// 10⁻⁶..10⁵ with some zeros and negatives.
fn channel(i: usize, r: &mut lumo_core::sampling::Rng) -> f32 {
    const SPECIAL: [f32; 16] = [
        0.0,
        1e-6,
        0.003_130_8,
        0.04,
        0.08,
        0.18,
        0.5,
        0.76,
        0.8,
        1.0,
        2.0,
        7.24,
        16.0,
        1e4,
        2e4,
        1e5,
    ];
    match i % 16 {
        0 if i < 16 * SPECIAL.len() => SPECIAL[i / 16],
        1 => 0.0,
        2 => -r.next_f32(),
        _ => 10f32.powf(11.0 * r.next_f32() - 6.0),
    }
}

#[test]
fn tonemap_kernels() {
    let mut r = rng(14);
    let recs: Vec<Rec> = (0..N)
        .map(|i| {
            let x = channel(i, &mut r);
            let c = match i % 5 {
                // Greys, and colours near a grey (the curves' main case).
                0 => Vec3::splat(x),
                1 => Vec3::new(x, x * (0.5 + r.next_f32()), x * (0.5 + r.next_f32())),
                // Independent channels: saturated, some zero or negative.
                _ => Vec3::new(x, channel(i + 7, &mut r), channel(i + 11, &mut r)),
            };
            // The sigmoid's own argument, over its domain [0, 1] and ends.
            let s = if i < 2 { i as f32 } else { r.next_f32() };
            vec![f(v4(c, s))]
        })
        .collect();
    let mut body = String::from(
        "let a = argf(0u); let c = a.xyz;
        putf(0u, vec4<f32>(tonemap_aces_fit(c.x), tonemap_aces_fit(c.y), tonemap_aces_fit(c.z), tonemap_agx_contrast(a.w)));
        putf(1u, vec4<f32>(tonemap_pbr_neutral(c), 0.0));
        putf(2u, vec4<f32>(tonemap_agx(c), 0.0));\n",
    );
    for (k, t) in Tonemap::ALL.iter().enumerate() {
        body += &format!(
            "putf({}u, vec4<f32>(tonemap_apply({}u, c), 0.0));\n",
            3 + k,
            tonemap_tag(*t)
        );
    }
    let names = [
        "tonemap_apply (clamp)",
        "tonemap_apply (reinhard)",
        "tonemap_apply (aces)",
        "tonemap_apply (agx)",
        "tonemap_apply (pbr-neutral)",
    ];
    let agx_slot = 3 + Tonemap::ALL.iter().position(|&t| t == Tonemap::Agx).unwrap();
    let mut checks = vec![
        rel("tonemap_aces_fit", 0, 0, 3),
        rel("tonemap_agx_contrast", 0, 3, 1),
        rel("tonemap_pbr_neutral", 1, 0, 3),
        vector("tonemap_agx (colour)", 2, 0, 3),
    ];
    for (k, t) in Tonemap::ALL.iter().enumerate() {
        assert_eq!(names[k], format!("tonemap_apply ({})", t.name()));
        if 3 + k == agx_slot {
            checks.push(vector("tonemap_apply (agx, colour)", 3 + k, 0, 3));
        } else {
            checks.push(rel(names[k], 3 + k, 0, 3));
        }
    }
    // AgX's channels one by one, where the f32 formula determines them.
    let per_channel = [
        rel("tonemap_agx r", 2, 0, 1),
        rel("tonemap_agx g", 2, 1, 1),
        rel("tonemap_agx b", 2, 2, 1),
        rel("tonemap_apply (agx) r", agx_slot, 0, 1),
        rel("tonemap_apply (agx) g", agx_slot, 1, 1),
        rel("tonemap_apply (agx) b", agx_slot, 2, 1),
    ];
    let cpu = |rec: &Rec| {
        let c = v3(rec, 0);
        let s = fv(rec, 0)[3];
        let mut out = vec![
            f([
                tonemap::aces_fit(c.x),
                tonemap::aces_fit(c.y),
                tonemap::aces_fit(c.z),
                tonemap::agx_contrast(s),
            ]),
            f(v4(tonemap::pbr_neutral(c), 0.0)),
            f(v4(tonemap::agx(c), 0.0)),
        ];
        out.extend(Tonemap::ALL.iter().map(|t| f(v4(t.apply(c), 0.0))));
        out
    };
    let gpu = run_kernel("tonemap", &body, &recs, 3 + Tonemap::ALL.len(), &[]);
    let expected: Vec<Vec<[u32; 4]>> = recs.iter().map(cpu).collect();
    compare("tonemap", &checks, &recs, &gpu, &expected, no_skip);
    // tonemap_agx sees c itself; Tonemap::apply clips negatives first.
    let ill: Vec<[[bool; 3]; 2]> = recs
        .iter()
        .map(|rec| {
            let c = v3(rec, 0);
            [agx_f32_limited(c), agx_f32_limited(c.max(Vec3::ZERO))]
        })
        .collect();
    let limited = |r: usize, c: &common::Check| ill[r][(c.slot == agx_slot) as usize][c.first];
    compare(
        "tonemap, AgX per channel",
        &per_channel,
        &recs,
        &gpu,
        &expected,
        limited,
    );
    compare_with(
        "tonemap, AgX per channel, f32-limited (cancelling; reported)",
        &per_channel,
        &recs,
        &gpu,
        &expected,
        |r, c| !limited(r, c),
        false,
    );
    let count = ill.iter().flatten().flatten().filter(|&&x| x).count();
    assert!(count < 6 * N / 20, "{count} AgX channels f32-limited");
}

/// Whether each channel of `agx(c)` is f32-limited: AgX ends with a
/// Rec.2020 → Rec.709 matrix whose negative entries make an output channel a
/// difference of terms, out_i = Σ_j M_ij w_j; its relative error is the
/// terms' own (about 1e-6 after log2, the polynomial and the power 2.2)
/// times Σ_j |M_ij w_j| / |out_i|, so where that ratio exceeds 10 the
/// channel is not determined to 1e-4 by the f32 formula, and a GPU rounding
/// differently (a fused multiply-add, another log2) differs. w is recovered
/// from the output by the exact inverse matrix, in f64. Such channels are
/// held as part of the colour (the `vector` checks) and reported apart.
fn agx_f32_limited(c: Vec3) -> [bool; 3] {
    let out = tonemap::agx(c).to_array().map(f64::from);
    let (m, inv) = (tonemap::AGX_REC2020_TO_SRGB, tonemap::AGX_SRGB_TO_REC2020);
    let w: [f64; 3] = std::array::from_fn(|j| (0..3).map(|k| inv[j][k] * out[k]).sum());
    std::array::from_fn(|i| {
        let terms: f64 = (0..3).map(|j| (m[i][j] * w[j]).abs()).sum();
        terms > 10.0 * out[i].abs().max(1e-6)
    })
}
