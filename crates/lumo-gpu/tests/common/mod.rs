//! The parity harness: run a WGSL kernel body over records of vec4 inputs in
//! a compute shader (the whole library composed in), read the outputs back,
//! and compare them with the Rust values lane by lane.

// Each test binary uses some of these helpers; `i % k == 0` picks grid
// cases (is_multiple_of needs Rust 1.87, the workspace once said 1.80).
#![allow(dead_code, clippy::manual_is_multiple_of)]

pub mod cube_lookup;

use glam::{Vec2, Vec3};
use lumo_core::brdf::{Diffuse, Distribution, Shadowing, MIN_ALPHA, MIN_DOT};
use lumo_core::environment::Environment;
use lumo_core::image::Image;
use lumo_core::material::SurfacePoint;
use lumo_core::sampling::{self as smp, Rng};
use lumo_gpu::shaders;
use lumo_gpu::{Adapter, GpuContext, GpuSurfacePoint};
use std::sync::OnceLock;
use wgpu::util::DeviceExt;

/// One device for the whole test binary (hardware if present, else lavapipe).
pub fn ctx() -> &'static GpuContext {
    static CTX: OnceLock<GpuContext> = OnceLock::new();
    CTX.get_or_init(|| {
        let c = GpuContext::new(Adapter::Auto).unwrap_or_else(|e| panic!("no GPU device for the parity tests: {e}"));
        eprintln!("parity device: {}", c.describe());
        c
    })
}

/// A record's lanes as raw bits: f32 values go in with `f`, u32 with `u`.
pub type Rec = Vec<[u32; 4]>;

pub fn f(v: [f32; 4]) -> [u32; 4] {
    v.map(f32::to_bits)
}

pub fn u(v: [u32; 4]) -> [u32; 4] {
    v
}

/// Run `body` (WGSL statements; `rec` is the record index, `argf(k)` /
/// `argu(k)` read input vec4 k, `putf(k, v)` / `putu(k, v)` write output vec4
/// k, `parity_sp[i]` the surface points) on every record.
pub fn run_kernel(
    name: &str,
    body: &str,
    records: &[Rec],
    out_stride: usize,
    surface_points: &[GpuSurfacePoint],
) -> Vec<Vec<[u32; 4]>> {
    run_kernel_with(name, body, records, out_stride, surface_points, &Extra::default())
}

/// More bindings of group 0 for a kernel (after the harness's 0..2): their
/// WGSL declarations and the matching layout and bind-group entries.
#[derive(Default)]
pub struct Extra<'a> {
    pub decls: &'a str,
    pub layout: Vec<wgpu::BindGroupLayoutEntry>,
    pub binds: Vec<wgpu::BindGroupEntry<'a>>,
}

/// [`run_kernel`] with `extra` bindings.
pub fn run_kernel_with(
    name: &str,
    body: &str,
    records: &[Rec],
    out_stride: usize,
    surface_points: &[GpuSurfacePoint],
    extra: &Extra,
) -> Vec<Vec<[u32; 4]>> {
    let ctx = ctx();
    let in_stride = records[0].len();
    assert!(records.iter().all(|r| r.len() == in_stride));
    let n = records.len();
    let src = format!(
        "{lib}
// ---- parity kernel `{name}` ----
@group(0) @binding(0) var<storage, read> parity_in: array<vec4<u32>>;
@group(0) @binding(1) var<storage, read_write> parity_out: array<vec4<u32>>;
@group(0) @binding(2) var<storage, read> parity_sp: array<SurfacePoint>;
{decls}
const IN_STRIDE: u32 = {in_stride}u;
const OUT_STRIDE: u32 = {out_stride}u;
const N_RECORDS: u32 = {n}u;
var<private> rec: u32;
fn argu(k: u32) -> vec4<u32> {{ return parity_in[rec * IN_STRIDE + k]; }}
fn argf(k: u32) -> vec4<f32> {{ return bitcast<vec4<f32>>(parity_in[rec * IN_STRIDE + k]); }}
fn putu(k: u32, v: vec4<u32>) {{ parity_out[rec * OUT_STRIDE + k] = v; }}
fn putf(k: u32, v: vec4<f32>) {{ parity_out[rec * OUT_STRIDE + k] = bitcast<vec4<u32>>(v); }}
fn b2f(b: bool) -> f32 {{ return select(0.0, 1.0, b); }}
@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {{
    rec = gid.x;
    if rec >= N_RECORDS {{ return; }}
    {body}
}}
",
        lib = shaders::library(),
        decls = extra.decls
    );
    if let Err(e) = shaders::validate(&src) {
        panic!("kernel {name} does not validate:\n{e}");
    }
    let device = &ctx.device;
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(name),
        source: wgpu::ShaderSource::Wgsl(src.into()),
    });
    let storage = |binding: u32, read_only: bool| {
        lumo_gpu::bindings::storage_entry_in(binding, read_only, wgpu::ShaderStages::COMPUTE)
    };
    let bgl = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(name),
        entries: &[storage(0, true), storage(1, false), storage(2, true)]
            .into_iter()
            .chain(extra.layout.iter().cloned())
            .collect::<Vec<_>>(),
    });
    let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(name),
        bind_group_layouts: &[Some(&bgl)],
        immediate_size: 0,
    });
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(name),
        layout: Some(&layout),
        module: &module,
        entry_point: Some("main"),
        compilation_options: Default::default(),
        cache: None,
    });
    let input: Vec<[u32; 4]> = records.iter().flatten().copied().collect();
    let in_buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("parity in"),
        contents: bytemuck::cast_slice(&input),
        usage: wgpu::BufferUsages::STORAGE,
    });
    let sps: Vec<GpuSurfacePoint> = if surface_points.is_empty() {
        vec![GpuSurfacePoint::default()]
    } else {
        surface_points.to_vec()
    };
    let sp_buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("parity surface points"),
        contents: bytemuck::cast_slice(&sps),
        usage: wgpu::BufferUsages::STORAGE,
    });
    let out_size = (n * out_stride * 16) as u64;
    let out_buf = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("parity out"),
        size: out_size,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(name),
        layout: &bgl,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: in_buf.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: out_buf.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 2,
                resource: sp_buf.as_entire_binding(),
            },
        ]
        .into_iter()
        .chain(extra.binds.iter().cloned())
        .collect::<Vec<_>>(),
    });
    let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some(name) });
    {
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some(name),
            timestamp_writes: None,
        });
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &bind, &[]);
        pass.dispatch_workgroups(n.div_ceil(64) as u32, 1, 1);
    }
    ctx.queue.submit([enc.finish()]);
    let bytes = lumo_gpu::readback::read_storage(ctx, &out_buf, out_size).unwrap_or_else(|e| panic!("{name}: {e}"));
    let data: Vec<[u32; 4]> = bytemuck::pod_collect_to_vec(&bytes);
    data.chunks(out_stride).map(|c| c.to_vec()).collect()
}

/// How a named output compares.
#[derive(Clone, Copy, Debug)]
pub enum Kind {
    /// Each lane: |a − b| / max(|a|, |b|, 1e-6) < 1e-4.
    Rel,
    /// The lanes as one vector (a direction or texture coordinate):
    /// |a − b| / max(|a|, |b|, 1e-6) < 1e-4 — a lane near 0 of a unit vector
    /// is meaningful only relative to the vector's length.
    Vector,
    /// Bit-exact (integers, hashes, tags, exact conversions).
    Bits,
}

/// A named output: vec4 `slot`, lanes `first..first + count`.
#[derive(Clone, Copy, Debug)]
pub struct Check {
    pub name: &'static str,
    pub slot: usize,
    pub first: usize,
    pub count: usize,
    pub kind: Kind,
}

pub const fn rel(name: &'static str, slot: usize, first: usize, count: usize) -> Check {
    Check {
        name,
        slot,
        first,
        count,
        kind: Kind::Rel,
    }
}
pub const fn vector(name: &'static str, slot: usize, first: usize, count: usize) -> Check {
    Check {
        name,
        slot,
        first,
        count,
        kind: Kind::Vector,
    }
}
pub const fn bits(name: &'static str, slot: usize, first: usize, count: usize) -> Check {
    Check {
        name,
        slot,
        first,
        count,
        kind: Kind::Bits,
    }
}

pub const TOLERANCE: f32 = 1e-4;

fn rel_err(a: f32, b: f32) -> f32 {
    if a == b || (a.is_nan() && b.is_nan()) {
        return 0.0;
    }
    if !a.is_finite() || !b.is_finite() {
        return f32::INFINITY;
    }
    (a - b).abs() / a.abs().max(b.abs()).max(1e-6)
}

/// Compare GPU outputs with CPU outputs (same shape, raw bits); print the
/// worst error per check and panic if any exceeds [`TOLERANCE`] (or, for
/// `Bits`, differs at all). `skip(rec, check)` leaves lanes out (e.g. the
/// direction of a sample both sides flagged invalid).
pub fn compare(
    group: &str,
    checks: &[Check],
    inputs: &[Rec],
    gpu: &[Vec<[u32; 4]>],
    cpu: &[Vec<[u32; 4]>],
    skip: impl Fn(usize, &Check) -> bool,
) {
    compare_with(group, checks, inputs, gpu, cpu, skip, true)
}

/// [`compare`], asserting only when `enforce` (else the errors are reported).
pub fn compare_with(
    group: &str,
    checks: &[Check],
    inputs: &[Rec],
    gpu: &[Vec<[u32; 4]>],
    cpu: &[Vec<[u32; 4]>],
    skip: impl Fn(usize, &Check) -> bool,
    enforce: bool,
) {
    assert_eq!(gpu.len(), cpu.len());
    let mut failures = Vec::new();
    let mut lines = Vec::new();
    for c in checks {
        let mut worst = 0.0f32;
        let mut worst_at = 0usize;
        let mut compared = 0usize;
        for (r, (g, e)) in gpu.iter().zip(cpu).enumerate() {
            if skip(r, c) {
                continue;
            }
            compared += 1;
            let gl = &g[c.slot][c.first..c.first + c.count];
            let el = &e[c.slot][c.first..c.first + c.count];
            let err = match c.kind {
                Kind::Bits => {
                    if gl == el {
                        0.0
                    } else {
                        f32::INFINITY
                    }
                }
                Kind::Rel => gl
                    .iter()
                    .zip(el)
                    .map(|(&a, &b)| rel_err(f32::from_bits(a), f32::from_bits(b)))
                    .fold(0.0, f32::max),
                Kind::Vector => {
                    let a: Vec<f32> = gl.iter().map(|&x| f32::from_bits(x)).collect();
                    let b: Vec<f32> = el.iter().map(|&x| f32::from_bits(x)).collect();
                    if a == b {
                        0.0
                    } else {
                        let norm = |v: &[f32]| v.iter().map(|x| x * x).sum::<f32>().sqrt();
                        let d: Vec<f32> = a.iter().zip(&b).map(|(x, y)| x - y).collect();
                        let e = norm(&d) / norm(&a).max(norm(&b)).max(1e-6);
                        if e.is_nan() {
                            f32::INFINITY
                        } else {
                            e
                        }
                    }
                }
            };
            if err > worst || (err.is_infinite() && worst.is_finite()) {
                worst = err;
                worst_at = r;
            }
        }
        let limit = match c.kind {
            Kind::Bits => 0.0,
            _ => TOLERANCE,
        };
        lines.push(format!(
            "  {:<40} {:>6} {:>10.3e}{}",
            c.name,
            compared,
            worst,
            if matches!(c.kind, Kind::Bits) { " (bits)" } else { "" }
        ));
        if enforce && worst > limit {
            let show = |v: &[[u32; 4]]| {
                v.iter()
                    .map(|q| format!("{:?}|{:?}", q.map(f32::from_bits), q))
                    .collect::<Vec<_>>()
                    .join(" ")
            };
            failures.push(format!(
                "{}: error {:e} at record {}\n  input {}\n  gpu   {}\n  cpu   {}",
                c.name,
                worst,
                worst_at,
                show(&inputs[worst_at]),
                show(&gpu[worst_at]),
                show(&cpu[worst_at])
            ));
        }
    }
    eprintln!(
        "parity {group}: name, records compared, max error\n{}",
        lines.join("\n")
    );
    assert!(failures.is_empty(), "parity {group} failed:\n{}", failures.join("\n"));
}

// ---------------------------------------------------------------------------
// Grids of inputs and the Rust side shared by the parity_*.rs suites.
// ---------------------------------------------------------------------------

/// Records per parity grid.
pub const N: usize = 4096;

pub fn rng(stream: u64) -> Rng {
    Rng::new(0x5eed, stream)
}

/// Alpha on a log grid from MIN_ALPHA to 1, both ends included.
pub fn alpha_at(i: usize) -> f32 {
    let t = (i % 64) as f32 / 63.0;
    if i % 64 == 63 {
        return 1.0;
    }
    MIN_ALPHA * (1.0 / MIN_ALPHA).powf(t)
}

/// A dot product in [0, 1]: the clamps and ends first, then uniform.
pub fn dot_at(i: usize, r: &mut Rng) -> f32 {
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

pub fn unit(r: &mut Rng) -> Vec3 {
    smp::uniform_sphere(r.next_vec2()).dir
}

/// A unit vector of the upper hemisphere, with some grazing ones.
pub fn upper(i: usize, r: &mut Rng) -> Vec3 {
    let d = smp::uniform_hemisphere(r.next_vec2()).dir;
    if i % 97 == 0 {
        Vec3::new(d.x, d.y, MIN_DOT).normalize()
    } else {
        d
    }
}

pub fn v4(v: Vec3, w: f32) -> [f32; 4] {
    [v.x, v.y, v.z, w]
}

pub fn fv(r: &Rec, k: usize) -> [f32; 4] {
    r[k].map(f32::from_bits)
}

pub fn v3(r: &Rec, k: usize) -> Vec3 {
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
pub fn sample_f32_limited(sp_dist: Distribution, uu: Vec2, alpha: f32) -> bool {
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

/// How far a rough coat's lobe `sp.eval_coat_lobe(v, l)` may be from its
/// twin for reasons of f32 alone: the larger of |f32 − f64| (the same
/// formula in f64 from the same f32 inputs) and the f64 value's change when
/// n_c·h moves by one ulp of 1. n_c·h is the f32 intermediate both twins
/// round (a dot product after a normalisation, in the coat's tilted frame
/// too), and D is taken from cos²θ and 1 − cos²θ, which cancels near the
/// peak: GGX's ∂ln D/∂cos θ = 4 cos θ (1 − α²)/(cos²θ α² + sin²θ) is 4/α²
/// there, 4·10⁴ for α = 0.01, 2.4·10⁻³ per ulp. A record whose change
/// exceeds 2e-5 of the value is f32-limited: compared and reported apart.
pub fn coat_lobe_f32_change(sp: &SurfacePoint, v: Vec3, l: Vec3) -> f32 {
    use std::f64::consts::PI as PI64;
    if !sp.coat_is_rough() {
        return 0.0;
    }
    let d3 = |a: Vec3| [a.x as f64, a.y as f64, a.z as f64];
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let (n, vd, ld) = (d3(sp.coat_normal), d3(v), d3(l));
    let (nv, nl) = (dot(n, vd), dot(n, ld));
    if nv <= 0.0 || nl <= 0.0 || ld[2] <= 0.0 {
        return 0.0;
    }
    let s = [vd[0] + ld[0], vd[1] + ld[1], vd[2] + ld[2]];
    let len = dot(s, s).sqrt();
    let h = s.map(|x| x / len);
    let (nh, vh) = (dot(n, h).max(0.0), dot(vd, h).max(0.0));
    let a2 = (sp.clearcoat_alpha as f64).powi(2);
    let lambda = |x: f64| {
        let c2 = (x * x).max(1e-12);
        0.5 * (-1.0 + (1.0 + a2 * ((1.0 - c2) / c2).max(0.0)).sqrt())
    };
    let g = 1.0 / (1.0 + lambda(nv) + lambda(nl));
    let f0 = sp.clearcoat_f0 as f64;
    let fr = sp.clearcoat as f64 * (f0 + (1.0 - f0) * (1.0 - vh.clamp(0.0, 1.0)).powi(5));
    let min_dot = MIN_DOT as f64;
    let value = |nh: f64| {
        let c2 = nh * nh;
        let dd = c2 * a2 + (1.0 - c2).max(0.0);
        a2 / (PI64 * dd * dd) * fr * g / (4.0 * ld[2].max(min_dot) * nv.max(min_dot))
    };
    let exact = value(nh);
    let ulp = f32::EPSILON as f64 / 2.0;
    let moved = (value((nh - ulp).max(0.0)) - exact)
        .abs()
        .max((value((nh + ulp).min(1.0)) - exact).abs());
    (sp.eval_coat_lobe(v, l) as f64 - exact).abs().max(moved) as f32
}

pub fn no_skip(_: usize, _: &Check) -> bool {
    false
}

#[allow(clippy::too_many_arguments)]
pub fn check(
    group: &str,
    body: &str,
    recs: &[Rec],
    out_stride: usize,
    sps: &[GpuSurfacePoint],
    checks: &[Check],
    cpu: impl Fn(&Rec) -> Vec<[u32; 4]>,
    skip: impl Fn(usize, &Check) -> bool,
) {
    let gpu = run_kernel(group, body, recs, out_stride, sps);
    let expected: Vec<Vec<[u32; 4]>> = recs.iter().map(cpu).collect();
    assert!(expected.iter().all(|e| e.len() == out_stride));
    compare(group, checks, recs, &gpu, &expected, skip);
}

/// A constant environment: every lookup, filtered or not, is `L` exactly.
pub fn constant_env(l: Vec3) -> Environment {
    Environment::from_equirect(Image::from_pixels(8, 4, vec![l; 32]).unwrap(), 0.0, 1.0)
}

/// GGX α of the parity grids' rough (glTF) clear coats: coat roughness
/// 0.1, 0.3, 0.7.
pub const ROUGH_COAT_ALPHAS: [f32; 3] = [0.01, 0.09, 0.49];

/// A coat normal tilted 20° from the base's (a glTF clearcoatNormalTexture),
/// towards azimuth `phi`.
pub fn tilted_coat_normal(phi: f32) -> Vec3 {
    let t = 20f32.to_radians();
    Vec3::new(t.sin() * phi.cos(), t.sin() * phi.sin(), t.cos())
}

/// Surface points covering every distribution × shadowing × diffuse, with
/// metals, dielectrics, mixes, coats and white layers, alphas MIN_ALPHA..1:
/// three sets under lumo's mirror coat (or none), a fourth under glTF rough
/// coats (every α of [`ROUGH_COAT_ALPHAS`] with the base's normal and with
/// one tilted 20° in varying azimuths).
pub fn surface_points() -> Vec<SurfacePoint> {
    let mut r = rng(10);
    let mut out = Vec::new();
    let dists = [Distribution::Ggx, Distribution::Beckmann, Distribution::BlinnPhong];
    let diffs = [Diffuse::Lambert, Diffuse::DisneyRenormalized];
    for rep in 0..4 {
        for &distribution in &dists {
            for shadowing in Shadowing::ALL {
                for &diffuse in &diffs {
                    let k = out.len();
                    let roughness = [0.0, 0.05, 0.3, 0.7, 1.0, r.next_f32()][k % 6];
                    let metallic = [0.0, 1.0, 0.5, r.next_f32()][(k + rep) % 4];
                    let mut sp = SurfacePoint {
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
                        // lumo's mirror coat; the fourth set's rough coats below.
                        clearcoat_alpha: MIN_ALPHA,
                        coat_normal: Vec3::Z,
                    };
                    if rep == 3 {
                        let j = k % 30;
                        sp.clearcoat = [1.0, 0.3 + 0.7 * r.next_f32()][j % 2];
                        sp.clearcoat_alpha = ROUGH_COAT_ALPHAS[j % 3];
                        if (j / 3) % 2 == 1 {
                            sp.coat_normal = tilted_coat_normal(j as f32 * 2.4);
                        }
                    }
                    out.push(sp);
                }
            }
        }
    }
    out
}

/// (offset, span) of every member of WGSL struct `name`, and its size.
pub fn wgsl_layout(module: &naga::Module, name: &str) -> (Vec<(String, u32)>, u32) {
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).expect("layouts");
    let (handle, ty) = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no WGSL struct {name}"));
    match &ty.inner {
        naga::TypeInner::Struct { members, span } => {
            assert_eq!(*span, layouter[handle].size);
            (
                members
                    .iter()
                    .map(|m| (m.name.clone().unwrap_or_default(), m.offset))
                    .collect(),
                *span,
            )
        }
        other => panic!("{name} is not a struct: {other:?}"),
    }
}

/// Members of WGSL struct `name` in `module` have the Rust (name, offset)
/// list, in order, and the struct the Rust size.
pub fn assert_layout(module: &naga::Module, name: &str, rust: &[(&str, usize)], rust_size: usize) {
    let (members, size) = wgsl_layout(module, name);
    assert_eq!(members.len(), rust.len(), "{name}: member count");
    for ((wname, woff), (rname, roff)) in members.iter().zip(rust) {
        assert_eq!(wname, rname, "{name}: member order");
        assert_eq!(*woff as usize, *roff, "{name}: offset of {wname}");
    }
    assert_eq!(size as usize, rust_size, "{name}: size");
}
