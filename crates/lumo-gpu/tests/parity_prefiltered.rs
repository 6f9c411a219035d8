//! GPU/CPU parity of the `prefiltered` estimator (the split sum, Karis
//! 2013): shaders/bake/sh.wgsl, shaders/bake/dfg.wgsl and
//! shaders/estimate/prefiltered.wgsl against lumo-core's `Sh9::irradiance`,
//! `DfgLut::lookup`, `RoughnessMapping::lod` and `estimate::prefiltered`,
//! and lumo_gpu::prefiltered's upload against `PrefilteredIbl`.
//!
//! - Pure functions on grids of 4096 inputs (tests/common's harness):
//!   relative error < 1e-4 with max(|a|, |b|, 1e-6) in the denominator.
//!   SH irradiance is a sum of signed terms: where it cancels (condition
//!   number Σ|terms| / |Σ terms| above [`MAX_CONDITION`]) f32 itself does
//!   not fix the result to 1e-4, so those records are reported apart.
//! - Through the uploaded resources, bound as prefiltered.wgsl's header
//!   says (group 0, bindings 7..10): DFG lookups from the texel buffer and
//!   the irradiance from the uniform to 1e-4; cube lookups and the whole
//!   shade (the header's fetch sequence) to half-float precision, away
//!   from cube face edges, as tests/environment.rs does.
//! - Rough (glTF) clear coats (tests/common's fourth set of surface points,
//!   coat normals along the base's and tilted): their second DFG lookup
//!   (lumo-core's COAT_LOBE table, in both fixtures) and their cube lookup
//!   about the coat's reflection at the coat's roughness.

#![allow(clippy::manual_is_multiple_of)]

mod common;

use common::assert_layout;

use common::{
    compare, compare_with, ctx, dot_at, f, fv, rel, rng, run_kernel, run_kernel_with, surface_points, u, unit, v3, v4,
    Extra, Rec, N,
};
use glam::Vec3;
use lumo_core::bake::dfg::{self, DfgLut};
use lumo_core::bake::roughness::RoughnessMapping;
use lumo_core::bake::sh::{self, Sh9};
use lumo_core::brdf::{Distribution, Shadowing, MIN_DOT};
use lumo_core::environment::builtin::builtin_image;
use lumo_core::environment::cube::{dir_to_face, CubeMap};
use lumo_core::environment::equirect::Equirect;
use lumo_core::environment::YRotation;
use lumo_core::estimate::prefiltered::{dominant_direction, shade, PrefilteredIbl};
use lumo_core::estimate::ShadingFrame;
use lumo_core::material::{SurfacePoint, COAT_LOBE};
use lumo_core::sampling::reflect;
use lumo_gpu::prefiltered::{
    GpuDfgTable, GpuDfgTables, GpuPrefiltered, GpuPrefilteredParams, GpuRoughnessMapping, GpuSh9,
};
use lumo_gpu::shaders::{self, Module};
use lumo_gpu::GpuSurfacePoint;
use std::mem::{offset_of, size_of};
use std::sync::OnceLock;

/// Above this condition number an SH sum is f32-limited (50 × 9 terms ×
/// 6e-8 ≈ 3e-5 worst-case rounding, under the 1e-4 bound).
const MAX_CONDITION: f32 = 50.0;

/// Half-float tolerance of cube lookups, as tests/environment.rs: the
/// difference over (max channel + 1e-2), 11-bit texels and 8-bit filter
/// weights.
const HALF_TOLERANCE: f32 = 1.5e-3;

// ---------------------------------------------------------------------------
// Fixtures: two IBLs of the built-in sky.
// ---------------------------------------------------------------------------

struct Fixture {
    ibl: PrefilteredIbl,
    rotation_deg: f32,
}

/// The DFG tables: sizes 16, 7, 5 and 1 (the degenerate one-texel table)
/// for four of the fifteen (distribution, shadowing) pairs; the other
/// pairs take the no-table path. Few samples: the parity needs tables,
/// not accurate ones.
fn tables() -> Vec<((Distribution, Shadowing), DfgLut)> {
    [
        (Distribution::Ggx, Shadowing::SmithCorrelated, 16, 64),
        (Distribution::Beckmann, Shadowing::CookTorrance, 7, 64),
        (Distribution::Ggx, Shadowing::SchlickGgx, 5, 64),
        (Distribution::BlinnPhong, Shadowing::TriAce, 1, 16),
    ]
    .into_iter()
    .map(|(d, g, size, samples)| ((d, g), dfg::build(size, samples, d, g)))
    .collect()
}

/// A 128² GGX-prefiltered chain of the sky (8 mips, linear mapping, 64
/// taps per texel), its SH9, rotation 30°, intensity 1.7, single scattering.
fn linear() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        let src = CubeMap::from_equirect(&Equirect::new(builtin_image("sky").unwrap()), 128);
        let specular = lumo_cpu::bake::prefilter_cube(&src, 128, 8, &|_| 64, &|_| {});
        let irradiance = sh::project_cube(&src.levels[0]);
        Fixture {
            ibl: PrefilteredIbl::new(specular, irradiance, tables(), 30.0, 1.7),
            rotation_deg: 30.0,
        }
    })
}

/// The same chain read through a quadratic table mapping (mip m holds
/// (m/7)²), rotation −75°, intensity 0.6, multiple scattering on, and the
/// SH9 of one bright direction over a dim ambient, whose irradiance rings
/// negative (the clamp to 0 is exercised).
fn table() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        let l = linear();
        let sun = Vec3::new(0.3, 0.8, -0.52).normalize();
        let y = sh::basis(sun);
        let irradiance = Sh9 {
            coeffs: std::array::from_fn(|i| {
                Vec3::new(40.0, 35.0, 30.0) * y[i] + if i == 0 { Vec3::splat(0.05) } else { Vec3::ZERO }
            }),
        };
        let mut ibl = PrefilteredIbl::new(l.ibl.specular.clone(), irradiance, tables(), -75.0, 0.6);
        ibl.mapping = RoughnessMapping::from_table((0..8).map(|m| (m as f32 / 7.0).powi(2)).collect(), 8).unwrap();
        ibl.multiscatter = true;
        Fixture {
            ibl,
            rotation_deg: -75.0,
        }
    })
}

fn fixtures() -> [&'static Fixture; 2] {
    [linear(), table()]
}

fn upload(fx: &Fixture) -> GpuPrefiltered {
    GpuPrefiltered::upload(ctx(), &fx.ibl, fx.rotation_deg).expect("upload")
}

/// [A, B, D_disney] as `shade` reads them.
fn cpu_dfg(ibl: &PrefilteredIbl, sp: &SurfacePoint, n_dot_v: f32) -> Vec3 {
    let t = ibl
        .dfg_for(sp)
        .map(|lut| lut.lookup(n_dot_v, sp.roughness))
        .unwrap_or([1.0, 0.0, 1.0]);
    Vec3::from_array(t)
}

/// The coat's lookup as `shade` makes it: the world direction about the
/// coat's normal, the perceptual roughness (0: lumo's mirror coat), and
/// COAT_LOBE's [A, B, D] at the coat's n·v for a rough coat ([1, 0, 1]
/// without the table, and for coats that read none).
fn cpu_coat(ibl: &PrefilteredIbl, sp: &SurfacePoint, sf: &ShadingFrame) -> (Vec3, f32, Vec3) {
    let dir = sf.frame.to_world(reflect(sf.v, sp.coat_normal));
    if !sp.coat_is_rough() {
        return (dir, 0.0, Vec3::new(1.0, 0.0, 1.0));
    }
    let roughness = sp.clearcoat_alpha.sqrt();
    let nv_c = sp.coat_n_dot_v(sf.v).clamp(MIN_DOT, 1.0);
    let t = ibl
        .dfg_of(COAT_LOBE)
        .map(|lut| lut.lookup(nv_c, roughness))
        .unwrap_or([1.0, 0.0, 1.0]);
    (dir, roughness, Vec3::from_array(t))
}

/// Condition number of E(n) = Σ Â_l L_lm Y_lm(n), worst channel.
fn sh_condition(sh: &Sh9, n: Vec3) -> f32 {
    let y = sh::basis(n);
    let band = [0, 1, 1, 1, 2, 2, 2, 2, 2];
    let (mut abs, mut sum) = (Vec3::ZERO, Vec3::ZERO);
    for i in 0..9 {
        let t = sh.coeffs[i] * (sh::A_HAT[band[i]] * y[i]);
        abs += t.abs();
        sum += t;
    }
    (abs / sum.abs().max(Vec3::splat(1e-30))).max_element()
}

/// Distance in texels of the level `ceil(lod)` from the nearest face edge
/// (tests/environment.rs): within ~1.5 texels Vulkan's seamless filter
/// blends the neighbour face, lumo-core re-projects.
fn texels_from_edge(d: Vec3, size: usize, lod: f32) -> f32 {
    let n = (size >> (lod.ceil() as usize).min(31)).max(1) as f32;
    let (_, st) = dir_to_face(d);
    st.x.min(st.y).min(1.0 - st.x).min(1.0 - st.y) * n
}

fn half_err(g: Vec3, want: Vec3) -> f32 {
    (g - want).abs().max_element() / (want.max_element() + 1e-2)
}

// ---------------------------------------------------------------------------
// A kernel runner with the prefiltered bindings (the renderer's protocol).
// ---------------------------------------------------------------------------

/// Run `body` (tests/common's conventions: `rec`, `argf`, `argu`, `putf`,
/// `parity_sp`) with the uploaded `gpu` bound at group 0, bindings 7..10
/// under the names of prefiltered.wgsl's header.
fn run_ibl_kernel(
    name: &str,
    gpu: &GpuPrefiltered,
    body: &str,
    records: &[Rec],
    out_stride: usize,
    sps: &[GpuSurfacePoint],
) -> Vec<Vec<[u32; 4]>> {
    let extra = Extra {
        decls: "@group(0) @binding(7) var<uniform> prefiltered: PrefilteredParams;
@group(0) @binding(8) var<storage, read> dfg_texels: array<vec4<f32>>;
@group(0) @binding(9) var prefiltered_cube: texture_cube<f32>;
@group(0) @binding(10) var prefiltered_sampler: sampler;",
        layout: GpuPrefiltered::layout_entries(7, wgpu::ShaderStages::COMPUTE).to_vec(),
        binds: gpu.bind_entries(7).to_vec(),
    };
    run_kernel_with(name, body, records, out_stride, sps, &extra)
}

// ---------------------------------------------------------------------------
// Layouts.
// ---------------------------------------------------------------------------

/// (name, offset) of every member of WGSL struct `name`, and its size.

#[test]
fn prefiltered_layouts_match_naga() {
    // Declared as the renderer will (a uniform): naga also checks the
    // uniform address space's alignment rules.
    let src = format!(
        "{}\n@group(0) @binding(7) var<uniform> prefiltered: PrefilteredParams;\n\
         @compute @workgroup_size(1) fn main() {{ let p = prefiltered; }}\n",
        shaders::compose(&[Module::Prefiltered])
    );
    let (module, _) = shaders::validate(&src).unwrap_or_else(|e| panic!("{e}"));
    assert_layout(
        &module,
        "Sh9",
        &[("coeffs", offset_of!(GpuSh9, coeffs))],
        size_of::<GpuSh9>(),
    );
    assert_layout(
        &module,
        "PrefilteredMapping",
        &[
            ("kind", offset_of!(GpuRoughnessMapping, kind)),
            ("mip_count", offset_of!(GpuRoughnessMapping, mip_count)),
            ("table_len", offset_of!(GpuRoughnessMapping, table_len)),
            ("_pad", offset_of!(GpuRoughnessMapping, _pad)),
            ("table", offset_of!(GpuRoughnessMapping, table)),
        ],
        size_of::<GpuRoughnessMapping>(),
    );
    assert_layout(
        &module,
        "DfgTable",
        &[
            ("distribution", offset_of!(GpuDfgTable, distribution)),
            ("shadowing", offset_of!(GpuDfgTable, shadowing)),
            ("offset", offset_of!(GpuDfgTable, offset)),
            ("size", offset_of!(GpuDfgTable, size)),
        ],
        size_of::<GpuDfgTable>(),
    );
    assert_layout(
        &module,
        "PrefilteredDfgTables",
        &[
            ("count", offset_of!(GpuDfgTables, count)),
            ("_pad0", offset_of!(GpuDfgTables, _pad0)),
            ("_pad1", offset_of!(GpuDfgTables, _pad1)),
            ("_pad2", offset_of!(GpuDfgTables, _pad2)),
            ("tables", offset_of!(GpuDfgTables, tables)),
        ],
        size_of::<GpuDfgTables>(),
    );
    assert_layout(
        &module,
        "PrefilteredParams",
        &[
            ("sh", offset_of!(GpuPrefilteredParams, sh)),
            ("mapping", offset_of!(GpuPrefilteredParams, mapping)),
            ("cos_rot", offset_of!(GpuPrefilteredParams, cos_rot)),
            ("sin_rot", offset_of!(GpuPrefilteredParams, sin_rot)),
            ("intensity", offset_of!(GpuPrefilteredParams, intensity)),
            ("multiscatter", offset_of!(GpuPrefilteredParams, multiscatter)),
            ("dfg", offset_of!(GpuPrefilteredParams, dfg)),
            ("cap_count", offset_of!(GpuPrefilteredParams, cap_count)),
            (
                "dominant_direction",
                offset_of!(GpuPrefilteredParams, dominant_direction),
            ),
            ("lights_in_mip0", offset_of!(GpuPrefilteredParams, lights_in_mip0)),
            ("_pad1", offset_of!(GpuPrefilteredParams, _pad1)),
            ("caps", offset_of!(GpuPrefilteredParams, caps)),
        ],
        size_of::<GpuPrefilteredParams>(),
    );
    assert_eq!(size_of::<GpuPrefilteredParams>(), 1040);
}

// ---------------------------------------------------------------------------
// Pure functions (tests/common's harness).
// ---------------------------------------------------------------------------

#[test]
fn sh_irradiance_kernel() {
    // SH9 of real maps (sky with its sun, the smooth axes map, white), a
    // delta light (rings negative), and random signed sets.
    let mut shs: Vec<Sh9> = ["sky", "axes", "white"]
        .iter()
        .map(|name| {
            let cube = CubeMap::from_equirect(&Equirect::new(builtin_image(name).unwrap()), 32);
            sh::project_cube(&cube.levels[0])
        })
        .collect();
    shs.push(table().ibl.irradiance);
    let mut r = rng(40);
    for _ in 0..4 {
        shs.push(Sh9 {
            coeffs: std::array::from_fn(|_| Vec3::new(r.next_f32(), r.next_f32(), r.next_f32()) * 2.0 - Vec3::ONE),
        });
    }
    let recs: Vec<Rec> = (0..N)
        .map(|i| {
            let s = &shs[i % shs.len()];
            // The axes and poles first, then uniform directions.
            let n = match i / shs.len() {
                0 => Vec3::X,
                1 => Vec3::Y,
                2 => Vec3::Z,
                3 => -Vec3::Y,
                _ => unit(&mut r),
            };
            let mut rec: Rec = s.coeffs.iter().map(|&c| f(v4(c, 0.0))).collect();
            rec.push(f(v4(n, 0.0)));
            rec
        })
        .collect();
    let body = "var sh: Sh9;
        for (var i = 0u; i < 9u; i++) { sh.coeffs[i] = argf(i); }
        let n = argf(9u).xyz;
        putf(0u, vec4<f32>(sh_irradiance(sh, n), 0.0));
        let y = sh_basis(n);
        putf(1u, vec4<f32>(y[0], y[1], y[2], y[3]));
        putf(2u, vec4<f32>(y[4], y[5], y[6], y[7]));
        putf(3u, vec4<f32>(y[8], 0.0, 0.0, 0.0));";
    let sh_of = |rec: &Rec| Sh9 {
        coeffs: std::array::from_fn(|i| v3(rec, i)),
    };
    let cpu = |rec: &Rec| {
        let n = v3(rec, 9);
        let y = sh::basis(n);
        vec![
            f(v4(sh_of(rec).irradiance(n), 0.0)),
            f([y[0], y[1], y[2], y[3]]),
            f([y[4], y[5], y[6], y[7]]),
            f([y[8], 0.0, 0.0, 0.0]),
        ]
    };
    let gpu = run_kernel("sh", body, &recs, 4, &[]);
    let expected: Vec<Vec<[u32; 4]>> = recs.iter().map(cpu).collect();
    let ill: Vec<bool> = recs
        .iter()
        .map(|rec| sh_condition(&sh_of(rec), v3(rec, 9)) > MAX_CONDITION)
        .collect();
    let checks = [
        rel("sh_irradiance", 0, 0, 3),
        rel("sh_basis 0..3", 1, 0, 4),
        rel("sh_basis 4..7", 2, 0, 4),
        rel("sh_basis 8", 3, 0, 1),
    ];
    compare("sh", &checks, &recs, &gpu, &expected, |rec, c| c.slot == 0 && ill[rec]);
    compare_with(
        "sh, f32-limited (cancelling) sums (reported)",
        &checks[..1],
        &recs,
        &gpu,
        &expected,
        |rec, _| !ill[rec],
        false,
    );
}

#[test]
fn roughness_lod_kernel() {
    let quadratic = |m: usize| -> Vec<f32> { (0..m).map(|k| (k as f32 / (m - 1) as f32).powi(2)).collect() };
    let filament = |m: usize| -> Vec<f32> {
        (0..m)
            .map(|k| 1.0 - (1.0 - k as f32 / (m - 1) as f32).max(0.0).sqrt())
            .collect()
    };
    let lin = |m: usize| -> Vec<f32> { (0..m).map(|k| k as f32 / (m - 1) as f32).collect() };
    // (mapping, mip count): both kinds, 1..16 mips, tables longer and
    // shorter than the chain, a table that does not start at 0.
    let mappings: Vec<(RoughnessMapping, usize)> = vec![
        (RoughnessMapping::Linear, 1),
        (RoughnessMapping::Linear, 2),
        (RoughnessMapping::Linear, 8),
        (RoughnessMapping::Linear, 16),
        (RoughnessMapping::Table(vec![0.0]), 1),
        (RoughnessMapping::Table(vec![0.0, 0.0625, 0.25, 0.5625, 1.0]), 5),
        (RoughnessMapping::Table(quadratic(8)), 8),
        (RoughnessMapping::Table(filament(9)), 9),
        (RoughnessMapping::Table(filament(16)), 16),
        (RoughnessMapping::Table(lin(9)), 9),
        (RoughnessMapping::Table(quadratic(9)), 5),
        (RoughnessMapping::Table(quadratic(4)), 7),
        (RoughnessMapping::Table(vec![0.1, 0.3, 0.6, 0.95]), 4),
    ];
    let gpu_maps: Vec<GpuRoughnessMapping> = mappings
        .iter()
        .map(|(m, n)| GpuRoughnessMapping::new(m, *n).unwrap())
        .collect();
    let mut r = rng(41);
    let recs: Vec<Rec> = (0..N)
        .map(|i| {
            let k = i % mappings.len();
            let j = i / mappings.len();
            // Every table entry exactly, the ends and beyond, then uniform.
            let entries: Vec<f32> = match &mappings[k].0 {
                RoughnessMapping::Table(t) => t.clone(),
                RoughnessMapping::Linear => lin(mappings[k].1.max(2)),
            };
            let special = [-0.25, 0.0, 1.0, 1.5, 1e-6, 0.999_999];
            let rough = if j < entries.len() {
                entries[j]
            } else if j < entries.len() + special.len() {
                special[j - entries.len()]
            } else {
                r.next_f32() * 1.1 - 0.05
            };
            let g = &gpu_maps[k];
            let mut rec = vec![u([g.kind, g.mip_count, g.table_len, k as u32])];
            rec.extend(g.table.iter().map(|&q| f(q)));
            rec.push(f([rough, 0.0, 0.0, 0.0]));
            rec
        })
        .collect();
    let body = "let h = argu(0u);
        let m = PrefilteredMapping(h.x, h.y, h.z, 0u, array<vec4<f32>, 4>(argf(1u), argf(2u), argf(3u), argf(4u)));
        putf(0u, vec4<f32>(prefiltered_lod(m, argf(5u).x), 0.0, 0.0, 0.0));";
    let cpu = |rec: &Rec| {
        let (m, n) = &mappings[rec[0][3] as usize];
        vec![f([m.lod(fv(rec, 5)[0], *n), 0.0, 0.0, 0.0])]
    };
    common::check(
        "roughness lod",
        body,
        &recs,
        1,
        &[],
        &[rel("prefiltered_lod", 0, 0, 1)],
        cpu,
        common::no_skip,
    );
}

#[test]
fn prefiltered_shade_kernel() {
    // Fetched values from Rust (the ibls' own lookups), the frame given
    // exactly: prefiltered_shade alone against estimate::prefiltered::shade.
    let sps = surface_points();
    let gpu_sps: Vec<GpuSurfacePoint> = sps.iter().map(GpuSurfacePoint::from).collect();
    let fx = fixtures();
    let mut r = rng(42);
    let recs: Vec<Rec> = (0..N)
        .map(|i| {
            let k = i % sps.len();
            let which = (i / sps.len()) % 2;
            let ibl = &fx[which].ibl;
            let sp = &sps[k];
            let n = unit(&mut r);
            let wo = if i % 10 == 0 {
                unit(&mut r)
            } else {
                (n + unit(&mut r) * 0.9).normalize()
            };
            let sf = ShadingFrame::new(n, wo);
            // The specular fetch where `shade` reads it: the lobe's dominant direction.
            let rdir = dominant_direction(sf.frame.n, sf.frame.to_world(reflect(sf.v, Vec3::Z)), sp.alpha);
            let n_dot_v = sf.v.z.clamp(MIN_DOT, 1.0);
            let (cdir, croughness, cdfg) = cpu_coat(ibl, sp, &sf);
            vec![
                f(v4(sf.frame.t, 0.0)),
                f(v4(sf.frame.b, 0.0)),
                f(v4(sf.frame.n, 0.0)),
                f(v4(sf.v, 0.0)),
                f(v4(ibl.specular_radiance(rdir, sp.roughness), 0.0)),
                f(v4(ibl.specular_radiance(cdir, croughness), 0.0)),
                f(v4(ibl.irradiance(sf.frame.n), 0.0)),
                f(v4(cpu_dfg(ibl, sp, n_dot_v), 0.0)),
                f(v4(cdfg, 0.0)),
                u([k as u32, which as u32, ibl.multiscatter as u32, 0]),
            ]
        })
        .collect();
    let body = "let sp = parity_sp[argu(9u).x];
        let sf = ShadingFrame(Frame(argf(0u).xyz, argf(1u).xyz, argf(2u).xyz), argf(3u).xyz);
        let fetch = PrefilteredFetch(argf(4u).xyz, argf(5u).xyz, argf(6u).xyz, argf(7u).xyz, argf(8u).xyz);
        putf(0u, vec4<f32>(prefiltered_shade(sp, sf, fetch, argu(9u).z != 0u), 0.0));
        putf(1u, vec4<f32>(prefiltered_n_dot_v(sf), prefiltered_coat_n_dot_v(sp, sf),
            prefiltered_coat_roughness(sp), 0.0));";
    let cpu = |rec: &Rec| {
        let sp = &sps[rec[9][0] as usize];
        let ibl = &fx[rec[9][1] as usize].ibl;
        let sf = ShadingFrame {
            frame: lumo_core::sampling::Frame {
                t: v3(rec, 0),
                b: v3(rec, 1),
                n: v3(rec, 2),
            },
            v: v3(rec, 3),
        };
        vec![
            f(v4(shade(ibl, sp, &sf), 0.0)),
            f([
                sf.v.z.clamp(MIN_DOT, 1.0),
                sp.coat_n_dot_v(sf.v).clamp(MIN_DOT, 1.0),
                cpu_coat(ibl, sp, &sf).1,
                0.0,
            ]),
        ]
    };
    common::check(
        "prefiltered shade (fetched values given)",
        body,
        &recs,
        2,
        &gpu_sps,
        &[
            rel("prefiltered_shade", 0, 0, 3),
            rel("prefiltered_n_dot_v", 1, 0, 1),
            rel("prefiltered_coat_n_dot_v", 1, 1, 1),
            rel("prefiltered_coat_roughness", 1, 2, 1),
        ],
        cpu,
        common::no_skip,
    );
}

// ---------------------------------------------------------------------------
// Through the uploaded resources.
// ---------------------------------------------------------------------------

#[test]
fn dfg_lookup_from_the_texel_buffer() {
    let sps = surface_points();
    let gpu_sps: Vec<GpuSurfacePoint> = sps.iter().map(GpuSurfacePoint::from).collect();
    let fx = linear();
    let gpu = upload(fx);
    let mut r = rng(43);
    let recs: Vec<Rec> = (0..N)
        .map(|i| {
            let k = i % sps.len();
            let n_dot_v = if i % 13 == 0 {
                r.next_f32() * 1.4 - 0.2
            } else {
                dot_at(i, &mut r)
            };
            let rough = match (i / sps.len()) % 5 {
                0 => sps[k].roughness,
                1 => [0.0, 1.0, -0.1, 1.1, 0.5][(i / 7) % 5],
                _ => r.next_f32(),
            };
            vec![f([n_dot_v, rough, 0.0, 0.0]), u([k as u32, 0, 0, 0])]
        })
        .collect();
    let body = "var sp = parity_sp[argu(1u).x];
        let a = argf(0u);
        sp.roughness = a.y;
        let taps = dfg_lookup_taps(prefiltered_dfg_for(prefiltered.dfg, sp), a.x, a.y);
        let t = dfg_lookup(taps, dfg_texels[taps.i00].xyz, dfg_texels[taps.i10].xyz,
                                 dfg_texels[taps.i01].xyz, dfg_texels[taps.i11].xyz);
        putf(0u, vec4<f32>(t, 0.0));";
    let out = run_ibl_kernel("dfg lookup", &gpu, body, &recs, 1, &gpu_sps);
    let expected: Vec<Vec<[u32; 4]>> = recs
        .iter()
        .map(|rec| {
            let mut sp = sps[rec[1][0] as usize];
            let a = fv(rec, 0);
            sp.roughness = a[1];
            vec![f(v4(cpu_dfg(&fx.ibl, &sp, a[0]), 0.0))]
        })
        .collect();
    let with_table = recs
        .iter()
        .filter(|rec| fx.ibl.dfg_for(&sps[rec[1][0] as usize]).is_some())
        .count();
    assert!(
        with_table > N / 5 && with_table < N,
        "{with_table} lookups with a table"
    );
    compare(
        "dfg lookup (texel buffer)",
        &[rel("dfg_lookup", 0, 0, 3)],
        &recs,
        &out,
        &expected,
        common::no_skip,
    );
}

#[test]
fn uploaded_cube_samples_like_specular_radiance() {
    for (fx, roughnesses) in [(linear(), [0.0, 0.1, 0.25, 0.5]), (table(), [0.0, 0.1, 0.2, 0.3])] {
        let gpu = upload(fx);
        assert_eq!(gpu.mip_count as usize, fx.ibl.specular.mip_count());
        let rot = YRotation::from_degrees(fx.rotation_deg);
        let mut r = rng(44);
        let recs: Vec<Rec> = (0..N)
            .map(|i| {
                let d = unit(&mut r);
                vec![f(v4(d, roughnesses[i % 4]))]
            })
            .collect();
        let body = "let q = argf(0u);
            let lod = prefiltered_lod(prefiltered.mapping, q.w);
            let d = environment_to_env(q.xyz, prefiltered.cos_rot, prefiltered.sin_rot);
            let l = textureSampleLevel(prefiltered_cube, prefiltered_sampler, d, lod).xyz * prefiltered.intensity;
            putf(0u, vec4<f32>(l, lod));";
        let out = run_ibl_kernel("specular radiance", &gpu, body, &recs, 1, &[GpuSurfacePoint::default()]);
        let size = fx.ibl.specular.size();
        let (mut worst, mut compared) = ([0.0f32; 4], [0usize; 4]);
        for (i, (rec, g)) in recs.iter().zip(&out).enumerate() {
            let q = fv(rec, 0);
            let d = Vec3::new(q[0], q[1], q[2]);
            let lod = fx.ibl.mapping.lod(q[3], fx.ibl.specular.mip_count());
            let g = g[0].map(f32::from_bits);
            assert!((g[3] - lod).abs() <= 1e-4 * lod.max(1e-2), "lod {} vs {lod}", g[3]);
            if texels_from_edge(rot.to_env(d), size, lod) < 1.5 {
                continue;
            }
            let want = fx.ibl.specular_radiance(d, q[3]);
            let err = half_err(Vec3::new(g[0], g[1], g[2]), want);
            let k = i % 4;
            worst[k] = worst[k].max(err);
            compared[k] += 1;
            assert!(
                err < HALF_TOLERANCE,
                "{:?} r {}: dir {d} gpu {:?} cpu {want}",
                fx.ibl.mapping,
                q[3],
                &g[..3]
            );
        }
        // Levels of ≥ 8 texels: at least a third of the lookups are interior.
        assert!(compared.iter().all(|&c| c > 300), "{compared:?} interior lookups");
        eprintln!(
            "{} mapping, rotation {}°: cube vs specular_radiance, roughness {roughnesses:?}: {compared:?} lookups, worst {:.2e}",
            match fx.ibl.mapping {
                RoughnessMapping::Linear => "linear",
                RoughnessMapping::Table(_) => "table",
            },
            fx.rotation_deg,
            worst.iter().fold(0.0f32, |a, &b| a.max(b))
        );
        eprintln!("  per roughness: {:?}", worst.map(|w| format!("{w:.2e}")));
    }
}

#[test]
fn shade_through_the_bindings_equals_rust() {
    // prefiltered.wgsl's header sequence, verbatim, against `shade`.
    let sps = surface_points();
    let gpu_sps: Vec<GpuSurfacePoint> = sps.iter().map(GpuSurfacePoint::from).collect();
    let body = "let sp = parity_sp[argu(2u).x];
        let sf = estimate_shading_frame(argf(0u).xyz, argf(1u).xyz);
        let r = prefiltered_lookup_dir(prefiltered, sp, sf);
        let taps = prefiltered_dfg_taps(prefiltered.dfg, sp, sf);
        var fetch: PrefilteredFetch;
        fetch.specular = textureSampleLevel(prefiltered_cube, prefiltered_sampler, r,
            prefiltered_lod(prefiltered.mapping, sp.roughness)).xyz * prefiltered.intensity;
        let rc = prefiltered_coat_lookup_dir(prefiltered, sp, sf);
        fetch.coat = textureSampleLevel(prefiltered_cube, prefiltered_sampler, rc,
            prefiltered_lod(prefiltered.mapping, prefiltered_coat_roughness(sp))).xyz * prefiltered.intensity;
        let ct = prefiltered_coat_dfg_taps(prefiltered.dfg, sp, sf);
        fetch.coat_dfg = dfg_lookup(ct, dfg_texels[ct.i00].xyz, dfg_texels[ct.i10].xyz,
                                        dfg_texels[ct.i01].xyz, dfg_texels[ct.i11].xyz);
        fetch.irradiance = prefiltered_irradiance(prefiltered, sf.frame.n);
        fetch.dfg = dfg_lookup(taps, dfg_texels[taps.i00].xyz, dfg_texels[taps.i10].xyz,
                                     dfg_texels[taps.i01].xyz, dfg_texels[taps.i11].xyz);
        let radiance = prefiltered_shade(sp, sf, fetch, prefiltered.multiscatter != 0u);
        putf(0u, vec4<f32>(radiance, 0.0));
        putf(1u, vec4<f32>(fetch.irradiance, 0.0));
        putf(2u, vec4<f32>(fetch.dfg, 0.0));
        putf(3u, vec4<f32>(fetch.coat_dfg, 0.0));
        putf(4u, vec4<f32>(rc, 0.0));";
    for fx in fixtures() {
        let gpu = upload(fx);
        let ibl = &fx.ibl;
        let rot = YRotation::from_degrees(fx.rotation_deg);
        let mut r = rng(45);
        let recs: Vec<Rec> = (0..N)
            .map(|i| {
                let n = unit(&mut r);
                let wo = (n + unit(&mut r) * 0.9).normalize();
                vec![f(v4(n, 0.0)), f(v4(wo, 0.0)), u([(i % sps.len()) as u32, 0, 0, 0])]
            })
            .collect();
        let out = run_ibl_kernel("shade", &gpu, body, &recs, 5, &gpu_sps);
        let frames: Vec<ShadingFrame> = recs
            .iter()
            .map(|rec| ShadingFrame::new(v3(rec, 0), v3(rec, 1)))
            .collect();
        let expected: Vec<Vec<[u32; 4]>> = recs
            .iter()
            .zip(&frames)
            .map(|(rec, sf)| {
                let sp = &sps[rec[2][0] as usize];
                let (cdir, _, cdfg) = cpu_coat(ibl, sp, sf);
                vec![
                    f(v4(shade(ibl, sp, sf), 0.0)),
                    f(v4(ibl.irradiance(sf.frame.n), 0.0)),
                    f(v4(cpu_dfg(ibl, sp, sf.v.z.clamp(MIN_DOT, 1.0)), 0.0)),
                    f(v4(cdfg, 0.0)),
                    f(v4(rot.to_env(cdir), 0.0)),
                ]
            })
            .collect();
        // Irradiance and DFG are f32 all the way: 1e-4, cancelling SH sums apart.
        let ill: Vec<bool> = frames
            .iter()
            .map(|sf| sh_condition(&ibl.irradiance, rot.to_env(sf.frame.n)) > MAX_CONDITION)
            .collect();
        let group = format!("prefiltered bindings ({:?} mapping)", ibl.mapping);
        compare(
            &group,
            &[
                rel("prefiltered_irradiance", 1, 0, 3),
                rel("dfg via prefiltered_dfg_taps", 2, 0, 3),
                rel("coat dfg via prefiltered_coat_dfg_taps", 3, 0, 3),
                common::vector("prefiltered_coat_lookup_dir", 4, 0, 3),
            ],
            &recs,
            &out,
            &expected,
            // The coat's table is read (and compared) for rough coats only.
            |rec, c| (c.slot == 1 && ill[rec]) || (c.slot == 3 && !sps[recs[rec][2][0] as usize].coat_is_rough()),
        );
        // The whole shade: half-float cube texels, away from face edges at
        // both lookups' levels.
        let (mut worst, mut compared, mut clamped) = (0.0f32, 0usize, 0usize);
        let (mut worst_rough, mut rough) = (0.0f32, 0usize);
        for ((rec, sf), (g, e)) in recs.iter().zip(&frames).zip(out.iter().zip(&expected)) {
            let sp = &sps[rec[2][0] as usize];
            let rdir = rot.to_env(dominant_direction(
                sf.frame.n,
                sf.frame.to_world(reflect(sf.v, Vec3::Z)),
                sp.alpha,
            ));
            let (cdir, croughness, _) = cpu_coat(ibl, sp, sf);
            let m = ibl.specular.mip_count();
            let size = ibl.specular.size();
            if texels_from_edge(rdir, size, ibl.mapping.lod(sp.roughness, m)) < 1.5
                || (sp.clearcoat > 0.0
                    && texels_from_edge(rot.to_env(cdir), size, ibl.mapping.lod(croughness, m)) < 1.5)
            {
                continue;
            }
            if ibl.irradiance(sf.frame.n) == Vec3::ZERO {
                clamped += 1;
            }
            let gv = Vec3::new(
                f32::from_bits(g[0][0]),
                f32::from_bits(g[0][1]),
                f32::from_bits(g[0][2]),
            );
            let ev = Vec3::new(
                f32::from_bits(e[0][0]),
                f32::from_bits(e[0][1]),
                f32::from_bits(e[0][2]),
            );
            let err = half_err(gv, ev);
            worst = worst.max(err);
            compared += 1;
            if sp.coat_is_rough() {
                worst_rough = worst_rough.max(err);
                rough += 1;
            }
            assert!(
                err < HALF_TOLERANCE,
                "{group}: sp {sp:?} n {} gpu {gv} cpu {ev}",
                sf.frame.n
            );
        }
        assert!(
            compared > N / 3 && rough > N / 20,
            "{group}: only {compared} interior records ({rough} rough coats)"
        );
        eprintln!("{group}: prefiltered_shade through the bindings, {compared} records ({clamped} with E clamped to 0), worst {worst:.2e}; {rough} under rough coats, worst {worst_rough:.2e}");
    }
}
