//! Do the IBL estimators compute the right numbers?
//!
//! Every check compares an estimator against a value known independently
//! (a closed form, an exact identity, a deterministic quadrature, or another
//! unbiased estimator) with a tolerance derived in the comment next to it.
//! Statistical tolerances are ≥ 4 standard errors measured from the samples
//! themselves; deterministic ones come from a bound stated there.

use lumo_core::brdf::fresnel::f_schlick;
use lumo_core::brdf::BrdfModel;
use lumo_core::color::luminance;
use lumo_core::environment::builtin::{builtin_image, rasterize, sun_direction};
use lumo_core::environment::Environment;
use lumo_core::estimate::reference::{brdf_pdf, brdf_sample};
use lumo_core::estimate::{mc, reference, ShadingFrame};
use lumo_core::furnace::directional_albedo;
use lumo_core::glam::{DVec3, Vec2, Vec3};
use lumo_core::image::Image;
use lumo_core::mask::Mask;
use lumo_core::material::{Material, Preset, SurfacePoint};
use lumo_core::sampling::{reflect, spherical_dir, uniform_hemisphere, Frame, Rng};
use std::f64::consts::PI;
use std::sync::OnceLock;

// ---------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------

/// f32 unit roundoff. Summing n f32 terms of one sign in sequence has a
/// relative error of at most (n − 1)·U (Higham, "Accuracy and Stability of
/// Numerical Algorithms", §4.2): the deterministic slack of f32 sums below.
const U: f64 = 1.0 / 16_777_216.0;

/// Running mean and standard error of the mean, per channel, in f64.
#[derive(Clone, Copy, Default)]
struct Acc {
    n: f64,
    sum: DVec3,
    sum2: DVec3,
}

impl Acc {
    fn add(&mut self, x: Vec3) {
        let x = x.as_dvec3();
        self.n += 1.0;
        self.sum += x;
        self.sum2 += x * x;
    }
    fn mean(&self) -> DVec3 {
        self.sum / self.n
    }
    /// Standard error of the mean, from the sample variance.
    fn se(&self) -> DVec3 {
        let m = self.mean();
        let var = (self.sum2 / self.n - m * m).max(DVec3::ZERO) * (self.n / (self.n - 1.0));
        (var / self.n).map(f64::sqrt)
    }
}

fn env_from(img: Image) -> Environment {
    Environment::from_equirect(img, 0.0, 1.0)
}

fn white_env() -> &'static Environment {
    static E: OnceLock<Environment> = OnceLock::new();
    E.get_or_init(|| env_from(builtin_image("white").unwrap()))
}

fn sky_env() -> &'static Environment {
    static E: OnceLock<Environment> = OnceLock::new();
    E.get_or_init(|| env_from(builtin_image("sky").unwrap()))
}

fn axes_env() -> &'static Environment {
    static E: OnceLock<Environment> = OnceLock::new();
    E.get_or_init(|| env_from(builtin_image("axes").unwrap()))
}

/// L(d) = max(0, d.y), 1024×512, 4×4 supersampled texels.
fn clamped_cos_env() -> &'static Environment {
    static E: OnceLock<Environment> = OnceLock::new();
    E.get_or_init(|| env_from(rasterize(1024, 4, |d| Vec3::splat(d.y.max(0.0)))))
}

/// A pure Lambertian surface point of albedo `rho` (specular strength 0).
fn lambert(rho: Vec3, model: BrdfModel) -> SurfacePoint {
    Material {
        base_color: rho,
        metallic: 0.0,
        specular: 0.0,
        ..Material::default()
    }
    .at(Vec2::ZERO, model)
}

/// The models whose diffuse lobe is Lambert (Frostbite uses Disney's).
const LAMBERT_MODELS: [BrdfModel; 3] = [BrdfModel::CookTorrance, BrdfModel::Ue4, BrdfModel::TriAce];

/// A shading frame at normal `n` with n·v = `mu`, view azimuth `az` about n.
fn frame_mu(n: Vec3, mu: f32, az: f32) -> ShadingFrame {
    let f = Frame::new(n.normalize());
    let s = (1.0 - mu * mu).max(0.0).sqrt();
    let wo = f.n * mu + (f.t * az.cos() + f.b * az.sin()) * s;
    ShadingFrame::new(f.n, wo.normalize())
}

/// Assorted unit normals, including the poles and the frame's singular −z.
fn normals() -> Vec<Vec3> {
    vec![
        Vec3::Y,
        -Vec3::Y,
        Vec3::Z,
        -Vec3::Z,
        Vec3::X,
        Vec3::new(0.3, -0.5, 0.8).normalize(),
        Vec3::new(-0.7, 0.2, -0.4).normalize(),
    ]
}

const MUS: [f32; 7] = [0.01, 0.1, 0.3, 0.5, 0.7, 0.9, 1.0];

fn mc_opts(n: u32, cosine: bool, filtered: bool) -> mc::McOptions {
    mc::McOptions {
        diffuse_samples: n,
        specular_samples: n,
        cosine_diffuse: cosine,
        filtered,
    }
}

/// Mean of `r` mc estimates with independent random Cranley-Patterson
/// rotations (each rotation's estimate is unbiased: every rotated point is
/// marginally uniform, so their spread gives an honest standard error).
fn mc_rotations(env: &Environment, sp: &SurfacePoint, sf: &ShadingFrame, o: &mc::McOptions, r: u32, seed: u64) -> Acc {
    let mut rng = Rng::new(seed, 77);
    let mut acc = Acc::default();
    for _ in 0..r {
        let (rd, rs) = (rng.next_vec2(), rng.next_vec2());
        acc.add(mc::shade(env, sp, sf, o, rd, rs));
    }
    acc
}

fn reference_mean(env: &Environment, sp: &SurfacePoint, sf: &ShadingFrame, n: u32, seed: u64) -> Acc {
    let mut rng = Rng::new(seed, 0xbeef);
    let mut acc = Acc::default();
    for _ in 0..n {
        acc.add(reference::sample(env, sp, sf, &mut rng));
    }
    acc
}

/// Asserts |got − want| ≤ tol per channel.
#[track_caller]
fn assert_close(got: DVec3, want: DVec3, tol: DVec3, what: &str) {
    let err = (got - want).abs();
    assert!(
        err.cmple(tol).all(),
        "{what}: got {got:.6}, want {want:.6}, |err| {:.3e} {:.3e} {:.3e} > tol {:.3e} {:.3e} {:.3e}",
        err.x,
        err.y,
        err.z,
        tol.x,
        tol.y,
        tol.z
    );
}

/// Least-squares slope of ln y against ln x.
fn log_slope(pts: &[(f64, f64)]) -> f64 {
    let n = pts.len() as f64;
    let (lx, ly): (Vec<f64>, Vec<f64>) = pts.iter().map(|&(x, y)| (x.ln(), y.ln())).unzip();
    let mx = lx.iter().sum::<f64>() / n;
    let my = ly.iter().sum::<f64>() / n;
    let sxy: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = lx.iter().map(|x| (x - mx) * (x - mx)).sum();
    sxy / sxx
}

/// ∫ f(v, l) L(l) (n·l) dl over the hemisphere by the midpoint rule in
/// (μ = n·l, φ) — dl = dμ dφ — on an `nm`×`2nm` grid, Richardson-extrapolated
/// from `nm/2` (the midpoint rule's error is O(h²) for this smooth integrand).
/// Luminance; deterministic, for smooth environments only.
fn quadrature(env: &Environment, sp: &SurfacePoint, sf: &ShadingFrame, nm: usize) -> f64 {
    let grid = |nm: usize| {
        let np = 2 * nm;
        let mut acc = 0.0f64;
        for i in 0..nm {
            let mu = (i as f64 + 0.5) / nm as f64;
            let mut row = 0.0f64;
            for j in 0..np {
                let phi = (j as f64 + 0.5) / np as f64 * 2.0 * PI;
                let l = spherical_dir(mu as f32, phi as f32);
                row += luminance(sp.eval(sf.v, l) * env.radiance(sf.frame.to_world(l))) as f64;
            }
            acc += row * mu;
        }
        acc * 2.0 * PI / (nm * np) as f64
    };
    let fine = grid(nm);
    let coarse = grid(nm / 2);
    fine + (fine - coarse) / 3.0
}

// ---------------------------------------------------------------------------
// 1. White furnace
// ---------------------------------------------------------------------------

/// Cosine-weighted diffuse sampling of a white Lambertian under L = 1: every
/// sample's weight f·(n·l)/pdf = (1/π)·cosθ/(cosθ/π) is exactly 1, so the
/// estimate is 1 whatever the rotation, n·v, normal, or mip level (a box-filtered
/// mip of a constant map is that constant). Tolerance: f32 roundoff only —
/// a few ulps per sample, summed over N = 64 samples: 64·4·U ≈ 1.5e-5.
#[test]
fn white_furnace_lambert_mc_cosine_is_exactly_one() {
    let env = white_env();
    let mut rng = Rng::new(1, 1);
    let tol = DVec3::splat(64.0 * 4.0 * U);
    for model in LAMBERT_MODELS {
        let sp = lambert(Vec3::ONE, model);
        for n in normals() {
            for &mu in &MUS {
                let sf = frame_mu(n, mu, 0.7);
                for filtered in [false, true] {
                    for _ in 0..8 {
                        let x = mc::shade(
                            env,
                            &sp,
                            &sf,
                            &mc_opts(64, true, filtered),
                            rng.next_vec2(),
                            rng.next_vec2(),
                        );
                        let what = format!("{model} n={n} mu={mu} filtered={filtered}");
                        assert_close(x.as_dvec3(), DVec3::ONE, tol, &what);
                    }
                }
            }
        }
    }
}

/// Uniform hemisphere sampling (the lecture's): the weight is
/// f·(n·l)/pdf = 2 cosθ with cosθ = u₂. For N a power of two the Hammersley
/// u₂ are {k/N}, and after a Cranley-Patterson shift they are
/// {(k + f)/N} for some f ∈ [0, 1), so the estimate is exactly
/// 1 + (2f − 1)/N: never further than 1/N from 1, and 1 on average over
/// rotations. (So "exactly 1" holds only in expectation for this sampler.)
/// Tolerances: 1/N + f32 roundoff per estimate; 4σ for the mean.
#[test]
fn white_furnace_lambert_mc_uniform_is_one_on_average() {
    let env = white_env();
    for model in LAMBERT_MODELS {
        let sp = lambert(Vec3::ONE, model);
        for n_samples in [16u32, 64, 256] {
            let bound = DVec3::splat(1.0 / n_samples as f64 + 4.0 * n_samples as f64 * U);
            let mut all = Acc::default();
            // One generator for the whole sweep: every estimate gets its own
            // independent rotation, so the pooled standard error is honest.
            let mut rng = Rng::new(n_samples as u64, 3);
            for n in normals() {
                for &mu in &MUS {
                    let sf = frame_mu(n, mu, -1.3);
                    for filtered in [false, true] {
                        let o = mc_opts(n_samples, false, filtered);
                        for _ in 0..16 {
                            let x = mc::shade(env, &sp, &sf, &o, rng.next_vec2(), rng.next_vec2());
                            let what = format!("{model} N={n_samples} n={n} mu={mu} filtered={filtered}");
                            assert_close(x.as_dvec3(), DVec3::ONE, bound, &what);
                            all.add(x);
                        }
                    }
                }
            }
            let what = format!("{model} N={n_samples}: mean over rotations");
            assert_close(all.mean(), DVec3::ONE, 4.0 * all.se() + 1e-6, &what);
        }
    }
}

/// The reference estimator (MIS of cosine BRDF sampling and the white map's
/// importance sampler) averages to 1. Tolerance 4σ of its own samples, plus
/// f64 roundoff (negligible).
#[test]
fn white_furnace_lambert_reference_mean_is_one() {
    let env = white_env();
    let sp = lambert(Vec3::ONE, BrdfModel::CookTorrance);
    for (i, n) in normals().into_iter().enumerate() {
        for &mu in &MUS {
            let sf = frame_mu(n, mu, 2.1);
            let acc = reference_mean(env, &sp, &sf, 1 << 14, i as u64);
            let what = format!("reference n={n} mu={mu}");
            assert_close(acc.mean(), DVec3::ONE, 4.0 * acc.se() + 1e-9, &what);
        }
    }
}

/// Roughness columns for the furnace sweeps: 0, 0.05, …, 0.5 and 1.
fn furnace_roughness() -> Vec<f32> {
    (0..=10).map(|i| i as f32 * 0.05).chain([1.0]).collect()
}

const FURNACE_MUS: [f32; 9] = [0.01, 0.05, 0.1, 0.2, 0.35, 0.5, 0.7, 0.85, 1.0];

/// Directional albedo over presets × roughness × models × μ: the largest E
/// (any channel), the largest z = (E − 1)/σ where σ > 0, and the list of
/// (E − 1 > tolerance) violations.
fn furnace_sweep(presets: &[Preset], min_mu: f32) -> (f32, f64, Vec<String>) {
    // Two independent seeds of 4096 samples each, combined in f64.
    // Tolerance: 4σ (σ = the estimator's standard error) plus the f32
    // summation bound 4096·U ≈ 2.4e-4 (relative to E ≤ ~1) — needed where
    // σ = 0: a roughness-0 gold's red channel has F ≡ 1 and E = 1 − O(α²).
    let mut violations = Vec::new();
    let mut max_e = 0.0f32;
    let mut max_z = f64::MIN;
    for &p in presets {
        for r in furnace_roughness() {
            for model in BrdfModel::ALL {
                let sp = p.material(r).at(Vec2::ZERO, model);
                for &mu in FURNACE_MUS.iter().filter(|&&m| m >= min_mu) {
                    let a = directional_albedo(&sp, mu, 4096, 11);
                    let b = directional_albedo(&sp, mu, 4096, 12);
                    let mean = (a.mean.as_dvec3() + b.mean.as_dvec3()) * 0.5;
                    let se = (a.std_error.as_dvec3().powf(2.0) + b.std_error.as_dvec3().powf(2.0)).map(f64::sqrt) * 0.5;
                    max_e = max_e.max(mean.max_element() as f32);
                    for c in 0..3 {
                        if se[c] > 0.0 {
                            max_z = max_z.max((mean[c] - 1.0) / se[c]);
                        }
                    }
                    let tol = 4.0 * se + 4096.0 * U;
                    if !(mean - 1.0).cmple(tol).all() {
                        violations.push(format!("{} r={r} {model} mu={mu}: E={mean:.4} ± {se:.4}", p.name()));
                    }
                }
            }
        }
    }
    (max_e, max_z, violations)
}

/// Energy conservation of the metals: every metal preset × roughness ×
/// model reflects at most all of a white furnace, at every μ.
#[test]
fn furnace_metals_reflect_at_most_one() {
    let metals = [
        Preset::Iron,
        Preset::Copper,
        Preset::Gold,
        Preset::Aluminium,
        Preset::Silver,
    ];
    let (max_e, max_z, violations) = furnace_sweep(&metals, 0.0);
    eprintln!("metals: max directional albedo {max_e}, max (E − 1)/σ {max_z:.2}");
    assert!(violations.is_empty(), "E > 1:\n{}", violations.join("\n"));
}

/// Energy of the dielectrics. lumo's dielectric BRDF is glTF 2.0's
/// (KHR_materials_specular's fresnel_mix): the diffuse is weighted per light
/// direction by 1 − s·max F(v·h). That mix is glTF's definition, kept so lumo
/// agrees with glTF renderers, and it is not exactly energy-conserving at
/// grazing view: there the specular lobe reflects ~F(n·v) → 1 while the
/// diffuse directions have large v·h and keep most of their albedo
/// (measured: smooth red plastic E(0.2) ≈ 1.12, E(0.1) ≈ 1.36, E(0.01) ≈
/// 1.7). This test holds what remains true, with margin: every
/// dielectric reflects at most all of the light for n·v ≥ 0.35, and the
/// disk average over a sphere (what a furnace image shows) is ≤ 1.
#[test]
fn furnace_dielectrics_reflect_at_most_one() {
    let plastics = [Preset::RedPlastic, Preset::GreenPlastic, Preset::BluePlastic];
    let (max_e, max_z, violations) = furnace_sweep(&plastics, 0.35);
    eprintln!("plastics, n·v >= 0.35: max directional albedo {max_e}, max (E − 1)/σ {max_z:.2}");
    assert!(
        violations.is_empty(),
        "{} cases with E > 1:\n{}",
        violations.len(),
        violations.join("\n")
    );
    // Disk averages: 8 Gauss-Legendre nodes, 4096 samples each; σ < 2e-3.
    for p in plastics {
        for r in furnace_roughness() {
            for model in BrdfModel::ALL {
                let a = lumo_core::furnace::disk_albedo(&p.material(r).at(Vec2::ZERO, model), 4096, 5);
                let (m, se) = (a.mean.max_element(), a.std_error.max_element());
                assert!(
                    m <= 1.0 + 4.0 * se,
                    "{} r={r} {model}: disk albedo {m} ± {se}",
                    p.name()
                );
            }
        }
    }
}

/// furnace::directional_albedo agrees with an independent brute-force
/// estimate (uniform hemisphere sampling, f64 sums) of ∫ f (n·l) dl + c F_c.
/// Tolerance: 4σ of the two estimates combined, plus the f32 summation bound
/// of directional_albedo (8192·U relative).
#[test]
fn directional_albedo_matches_brute_force() {
    let cases = [
        (Preset::RedPlastic, 0.5, BrdfModel::CookTorrance, 0.1f32),
        (Preset::RedPlastic, 0.5, BrdfModel::CookTorrance, 0.6),
        (Preset::GreenPlastic, 0.3, BrdfModel::Ue4, 0.05),
        (Preset::BluePlastic, 0.2, BrdfModel::Frostbite, 0.2),
        (Preset::Gold, 0.4, BrdfModel::CookTorrance, 0.3),
        (Preset::Copper, 0.7, BrdfModel::TriAce, 0.8),
    ];
    let mut rng = Rng::new(2024, 9);
    for (p, r, model, mu) in cases {
        let mut mat = p.material(r);
        mat.clearcoat = 0.5;
        let sp = mat.at(Vec2::ZERO, model);
        let v = Vec3::new((1.0 - mu * mu).sqrt(), 0.0, mu);
        let mut brute = Acc::default();
        for _ in 0..(1 << 19) {
            let s = uniform_hemisphere(rng.next_vec2());
            brute.add(sp.eval(v, s.dir) * (s.dir.z / s.pdf));
        }
        let e_brute = brute.mean() + sp.coat_reflectance(mu) as f64;
        let a = directional_albedo(&sp, mu, 8192, 3);
        let tol = 4.0 * (brute.se().powf(2.0) + a.std_error.as_dvec3().powf(2.0)).map(f64::sqrt) + 8192.0 * U * e_brute;
        let what = format!("{} r={r} {model} mu={mu}", p.name());
        eprintln!(
            "{what}: directional_albedo {:.4} brute {e_brute:.4} (max |Δ|/tol {:.2})",
            a.mean,
            ((a.mean.as_dvec3() - e_brute).abs() / tol).max_element()
        );
        assert_close(a.mean.as_dvec3(), e_brute, tol, &what);
    }
}

/// Metals have no diffuse lobe: diffuse_sample is exactly zero for every
/// metal, model, sample, view, sampler and filter setting, even under the
/// sun.
#[test]
fn metals_have_no_diffuse() {
    let metals = [
        Preset::Gold,
        Preset::Iron,
        Preset::Copper,
        Preset::Aluminium,
        Preset::Silver,
    ];
    for env in [white_env(), sky_env()] {
        for p in metals {
            for model in BrdfModel::ALL {
                let sp = p.material(0.3).at(Vec2::ZERO, model);
                for n in normals() {
                    for &mu in &MUS {
                        let sf = frame_mu(n, mu, 0.4);
                        for cosine in [false, true] {
                            for filtered in [false, true] {
                                let o = mc_opts(64, cosine, filtered);
                                for i in 0..64 {
                                    let u = lumo_core::sampling::hammersley(i, 64);
                                    let x = mc::diffuse_sample(env, &sp, &sf, u, &o);
                                    assert_eq!(x, Vec3::ZERO, "{} {model} n={n} mu={mu}", p.name());
                                }
                            }
                        }
                    }
                }
            }
        }
    }
}

// ---------------------------------------------------------------------------
// 2. Closed forms
// ---------------------------------------------------------------------------

/// Under constant radiance c a Lambertian of albedo ρ returns ρ·c — through
/// the texel values and through the environment's intensity.
/// Tolerances: cosine sampling is exact per sample (f32 roundoff, 64·4·U
/// relative); uniform sampling deviates by at most 1/N relative (see the
/// furnace test) and averages out (4σ); the reference: 4σ.
#[test]
fn constant_radiance_lambert_returns_albedo_times_radiance() {
    let c = Vec3::new(0.3, 1.7, 2.5);
    let rho = Vec3::new(0.2, 0.5, 0.9);
    let want = (rho * c).as_dvec3();
    let by_texels = env_from(Image::filled(64, 32, c));
    // The same radiance as half the texel values times intensity 2.
    let scaled = Environment::from_equirect(Image::filled(64, 32, c * 0.5), 0.0, 2.0);
    for env in [&by_texels, &scaled] {
        for model in LAMBERT_MODELS {
            let sp = lambert(rho, model);
            for n in normals() {
                for &mu in &[0.05f32, 0.5, 1.0] {
                    let sf = frame_mu(n, mu, 0.2);
                    for filtered in [false, true] {
                        let what = format!("{model} n={n} mu={mu} filtered={filtered}");
                        let cos = mc_rotations(env, &sp, &sf, &mc_opts(64, true, filtered), 4, 5);
                        assert_close(cos.mean(), want, want * 64.0 * 4.0 * U, &format!("cosine {what}"));
                        let uni = mc_rotations(env, &sp, &sf, &mc_opts(64, false, filtered), 64, 6);
                        assert_close(
                            uni.mean(),
                            want,
                            4.0 * uni.se() + want * 1e-6,
                            &format!("uniform {what}"),
                        );
                    }
                    let r = reference_mean(env, &sp, &sf, 1 << 13, 8);
                    assert_close(
                        r.mean(),
                        want,
                        4.0 * r.se() + want * 1e-9,
                        &format!("reference {model} n={n}"),
                    );
                }
            }
        }
    }
}

/// Irradiance of a surface with normal n (at angle θ from +Y) under
/// L(l) = max(0, l·y):
///
/// ```text
///   E(θ) = ∫ max(0, l·y) max(0, l·n) dl = (2/3) [ (π − θ) cos θ + sin θ ]
/// ```
///
/// Derivation: let w ⟂ y, n and measure l by its angle β from w and its
/// azimuth α in the (y, n) plane from y: l·y = sin β cos α,
/// l·n = sin β cos(α − θ), dl = sin β dβ dα. The β integral is
/// ∫₀^π sin³β dβ = 4/3; both cosines are positive for α ∈ [θ − π/2, π/2], an
/// interval of length π − θ, where ∫ cos α cos(α − θ) dα
/// = ½ [(π − θ) cos θ + sin θ]. Checks: θ = 0 gives ∫_hemisphere cos² = 2π/3,
/// θ = π/2 gives 2/3, θ = π gives 0. (π(1 + n_y)²/4 would give π at n = +Y:
/// not this integral.)
fn clamped_cos_irradiance(theta: f64) -> f64 {
    2.0 / 3.0 * ((PI - theta) * theta.cos() + theta.sin())
}

/// The closed form itself, checked by a fine deterministic quadrature of the
/// analytic L (no map): midpoint rule in (cos, φ) over the sphere, 2000 ×
/// 4000; the integrand is Lipschitz with kinks on two great circles, so the
/// midpoint error is O(h) on the kink cells only: ≲ 1e-5 here.
#[test]
fn clamped_cosine_irradiance_formula_is_right() {
    assert!((clamped_cos_irradiance(0.0) - 2.0 * PI / 3.0).abs() < 1e-12);
    for deg in [0.0f64, 20.0, 45.0, 90.0, 110.0, 150.0, 180.0] {
        let th = deg.to_radians();
        let n = DVec3::new(th.sin(), th.cos(), 0.0);
        let (nc, np) = (2000usize, 4000usize);
        let mut acc = 0.0;
        for i in 0..nc {
            let c = -1.0 + 2.0 * (i as f64 + 0.5) / nc as f64;
            let s = (1.0 - c * c).sqrt();
            for j in 0..np {
                let phi = (j as f64 + 0.5) / np as f64 * 2.0 * PI;
                let l = DVec3::new(s * phi.cos(), c, s * phi.sin());
                acc += l.y.max(0.0) * l.dot(n).max(0.0);
            }
        }
        let e = acc * 4.0 * PI / (nc * np) as f64;
        let want = clamped_cos_irradiance(th);
        assert!((e - want).abs() < 1e-5, "θ={deg}: quadrature {e}, formula {want}");
    }
}

/// How far the rasterised, bilinear map of max(0, d.y) can move an irradiance:
/// texel averaging and bilinear interpolation smooth the kink at the
/// horizon. Bound: ΔE ≤ ∫|ΔL| max(0, l·n) dl ≤ max_band|ΔL|·Ω_band +
/// max_elsewhere|ΔL|·π, with the band the rows within 1.5 texels of the
/// horizon, both maxima measured on a dense grid of directions (4× the
/// texel density, plus a margin factor 2 for maxima between grid points).
fn clamped_cos_map_error_bound() -> f64 {
    let env = clamped_cos_env();
    let h = env.equirect.height() as f64;
    let band = 1.5 * PI / h; // half-width in θ
    let (mut dev_band, mut dev_out) = (0.0f64, 0.0f64);
    let (nv, nu) = (4 * h as usize, 8 * h as usize);
    for i in 0..nv {
        let theta = (i as f64 + 0.37) / nv as f64 * PI;
        for j in 0..nu {
            let phi = (j as f64 + 0.61) / nu as f64 * 2.0 * PI;
            let d = Vec3::new(
                (theta.sin() * phi.sin()) as f32,
                theta.cos() as f32,
                (-theta.sin() * phi.cos()) as f32,
            );
            let dev = (env.radiance(d).x as f64 - (d.y as f64).max(0.0)).abs();
            if (theta - PI / 2.0).abs() < band {
                dev_band = dev_band.max(dev);
            } else {
                dev_out = dev_out.max(dev);
            }
        }
    }
    let omega_band = 2.0 * PI * 2.0 * band.sin();
    let bound = 2.0 * (dev_band * omega_band + dev_out * PI);
    eprintln!(
        "clamped-cos map: max |ΔL| {dev_band:.2e} in the horizon band, {dev_out:.2e} elsewhere; ΔE ≤ {bound:.2e}"
    );
    bound
}

/// mc (unfiltered, both diffuse samplers) and the reference give ρE(n)/π
/// under L = max(0, d.y) for normals all around, grazing ones included.
/// Tolerance: 4σ of each estimator + ρ/π·ΔE_map (the map bound above) +
/// f32 roundoff.
#[test]
fn clamped_cosine_sky_lambert_closed_form() {
    let env = clamped_cos_env();
    let de_map = clamped_cos_map_error_bound();
    let rho = Vec3::new(0.7, 0.4, 0.9);
    let sp = lambert(rho, BrdfModel::CookTorrance);
    for (k, deg) in [0.0f32, 30.0, 60.0, 90.0, 120.0, 150.0, 180.0].into_iter().enumerate() {
        let th = deg.to_radians();
        let az = 0.9 * k as f32; // spin the normal around +Y too
        let n = Vec3::new(th.sin() * az.cos(), th.cos(), th.sin() * az.sin());
        let sf = frame_mu(n, 0.6, 1.0);
        let want = rho.as_dvec3() * clamped_cos_irradiance(th as f64) / PI;
        let slack = rho.as_dvec3() * (de_map / PI + 256.0 * 4.0 * U);
        for cosine in [false, true] {
            let acc = mc_rotations(env, &sp, &sf, &mc_opts(256, cosine, false), 128, k as u64);
            let what = format!("mc cosine={cosine} θ={deg}");
            eprintln!(
                "{what}: {:.6} ± {:.1e} want {want:.6}",
                acc.mean(),
                acc.se().max_element()
            );
            assert_close(acc.mean(), want, 4.0 * acc.se() + slack, &what);
        }
        let r = reference_mean(env, &sp, &sf, 1 << 16, k as u64);
        let what = format!("reference θ={deg}");
        eprintln!("{what}: {:.6} ± {:.1e}", r.mean(), r.se().max_element());
        assert_close(r.mean(), want, 4.0 * r.se() + slack, &what);
    }
}

/// A roughness-0 metal is a mirror: it returns F(n·v)·L(r), r = reflect(v, n),
/// F Schlick with F0 = base colour — for mc (filtered or not: the lobe's pdf
/// picks mip 0) and for the reference.
///
/// Tolerance: 4σ + the mirror's residual width. Roughness 0 is α = 1e-4 and
/// GGX half vectors have P(tan θ_h > t) = α²/(α² + t²), so E[tan θ_h] = απ/2.
/// A half vector tilted by θ_h moves l by ≤ 2θ_h (ΔL ≤ |∇L|·2θ_h), changes
/// v·h by ≤ sin θ_h (ΔF ≤ 5 sin θ_h, Schlick's slope) and the weight
/// G (v·h)/((n·h)(n·v)) by ≤ tan θ_v tan θ_h: in all
/// (2|∇L| + (5 + tan θ_v) L_max)·απ/2, with |∇L| ≤ 1, L_max ≤ 1 for these maps.
#[test]
fn mirror_metal_returns_fresnel_times_reflected_radiance() {
    let alpha = lumo_core::brdf::MIN_ALPHA as f64;
    for (ename, env) in [("axes", axes_env()), ("clamped-cos", clamped_cos_env())] {
        for p in [Preset::Gold, Preset::Silver, Preset::Copper] {
            let mat = p.material(0.0);
            for model in [BrdfModel::CookTorrance, BrdfModel::Ue4, BrdfModel::Frostbite] {
                let sp = mat.at(Vec2::ZERO, model);
                for (k, n) in normals().into_iter().enumerate() {
                    for &mu in &[0.3f32, 0.6, 0.95] {
                        let sf = frame_mu(n, mu, 0.5 + k as f32);
                        let wo = sf.frame.to_world(sf.v);
                        let r = reflect(wo, sf.frame.n);
                        let f = f_schlick(mat.base_color, sf.v.z);
                        let want = (f * env.radiance(r)).as_dvec3();
                        let tan_v = ((1.0 - sf.v.z * sf.v.z).sqrt() / sf.v.z) as f64;
                        let width = (2.0 + 5.0 + tan_v) * alpha * PI / 2.0;
                        let what = format!("{ename} {} {model} n={n} mu={mu}", p.name());
                        for filtered in [false, true] {
                            let acc = mc_rotations(env, &sp, &sf, &mc_opts(32, false, filtered), 16, k as u64);
                            let tol = 4.0 * acc.se() + width + 32.0 * 4.0 * U;
                            assert_close(acc.mean(), want, tol, &format!("mc filtered={filtered} {what}"));
                        }
                        let rf = reference_mean(env, &sp, &sf, 1 << 12, k as u64);
                        assert_close(rf.mean(), want, 4.0 * rf.se() + width, &format!("reference {what}"));
                    }
                }
            }
        }
    }
}

// ---------------------------------------------------------------------------
// 3. Convergence
// ---------------------------------------------------------------------------

/// A shading frame whose normal lies halfway between the sun and the
/// zenith and whose mirror direction is `delta` degrees from the sun (the
/// offset perpendicular to the plane of n and the sun).
fn sun_frame(delta_deg: f32) -> ShadingFrame {
    let sun = sun_direction();
    let n = (sun + Vec3::Y).normalize();
    let a = n.cross(sun).normalize();
    let d = delta_deg.to_radians();
    let r0 = sun * d.cos() + a * d.sin();
    let v = reflect(r0, n);
    ShadingFrame::new(n, v)
}

struct Curve {
    /// (N, RMS error, mean − truth, standard error of the mean)
    pts: Vec<(u32, f64, f64, f64)>,
}

const LEVELS: [u32; 4] = [16, 64, 256, 1024];

/// RMS error of mc (unfiltered) at each N over R(N) random rotations, R·N =
/// `budget`, against `truth` (luminance).
fn mc_curve(env: &Environment, sp: &SurfacePoint, sf: &ShadingFrame, cosine: bool, truth: f64, budget: u32) -> Curve {
    let mut rng = Rng::new(4242, 1);
    let pts = LEVELS
        .iter()
        .map(|&n| {
            let r = budget / n;
            let o = mc_opts(n, cosine, false);
            let (mut e2, mut s) = (0.0f64, 0.0f64);
            for _ in 0..r {
                let x = luminance(mc::shade(env, sp, sf, &o, rng.next_vec2(), rng.next_vec2())) as f64;
                e2 += (x - truth).powi(2);
                s += x;
            }
            let rms = (e2 / r as f64).sqrt();
            let bias = s / r as f64 - truth;
            (n, rms, bias, rms / (r as f64).sqrt())
        })
        .collect();
    Curve { pts }
}

/// RMS error of the reference estimator at each N over independent seeds.
fn reference_curve(env: &Environment, sp: &SurfacePoint, sf: &ShadingFrame, truth: f64, budget: u32) -> Curve {
    let pts = LEVELS
        .iter()
        .map(|&n| {
            let r = budget / n;
            let (mut e2, mut s) = (0.0f64, 0.0f64);
            for k in 0..r {
                let x = luminance(reference_mean(env, sp, sf, n, 1_000_000 + k as u64).mean().as_vec3()) as f64;
                e2 += (x - truth).powi(2);
                s += x;
            }
            let rms = (e2 / r as f64).sqrt();
            (n, rms, s / r as f64 - truth, rms / (r as f64).sqrt())
        })
        .collect();
    Curve { pts }
}

impl Curve {
    fn slope(&self) -> f64 {
        log_slope(
            &self
                .pts
                .iter()
                .map(|&(n, rms, _, _)| (n as f64, rms))
                .collect::<Vec<_>>(),
        )
    }
    /// The mean at every N is the truth within 4σ (σ² = SE² of the mean +
    /// the truth's own SE²).
    #[track_caller]
    fn assert_unbiased(&self, truth_se: f64, what: &str) {
        for &(n, _, bias, se) in &self.pts {
            let tol = 4.0 * (se * se + truth_se * truth_se).sqrt();
            assert!(
                bias.abs() <= tol,
                "{what} N={n}: mean − truth = {bias:.3e}, tol {tol:.3e}"
            );
        }
    }
    fn describe(&self) -> String {
        self.pts
            .iter()
            .map(|&(n, rms, bias, se)| format!("N={n}: {rms:.3e} (bias {:+.1}σ)", bias / se))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// Under the `sky` map (a sun 10⁴× brighter than the sky, 1° wide) mc's RMS
/// error is dominated by the rare samples that hit the sun. While the
/// expected number of sun hits N·p_sun stays below 1 (here: uniform
/// diffuse p ≈ 1.5e-4, the metal's lobe 45° off the sun p ≲ 1e-4, so
/// N·p ≤ 0.16 at N = 1024) stratification cannot help and the error falls
/// as sqrt(N p)/N ∝ N^(−1/2): slope in [−0.65, −0.35]. The truth is a
/// 2²¹-sample reference estimate (its SE, ~1e-3 of the value, enters the bias
/// tolerance; its effect on the RMS is < 1e-3 relative).
///
/// Under the smooth `axes` map the same mc is a randomised quasi-Monte Carlo
/// rule on a smooth integrand: Hammersley points have discrepancy
/// O(log N / N), so the error falls about as N^(−1), much faster than
/// N^(−1/2) — asserting [−0.65, −0.35] there would be false. We assert the
/// QMC rate, slope in [−1.3, −0.75], against a deterministic quadrature
/// truth (Richardson-extrapolated midpoint, error ≲ 1e-7 — the 2²¹-sample
/// reference's SE of 4e-5 would swamp mc's 1e-4 error at N = 1024).
#[test]
fn mc_converges_to_reference() {
    let plastic = Preset::RedPlastic.material(0.5).at(Vec2::ZERO, BrdfModel::CookTorrance);
    let gold = Preset::Gold.material(0.4).at(Vec2::ZERO, BrdfModel::CookTorrance);
    let sf = sun_frame(45.0);
    let sky = sky_env();
    for (name, sp, cosines) in [("plastic", &plastic, &[false, true][..]), ("gold", &gold, &[false][..])] {
        let truth = reference_mean(sky, sp, &sf, 1 << 21, 31);
        let (t, t_se) = (
            luminance(truth.mean().as_vec3()) as f64,
            luminance(truth.se().as_vec3()) as f64,
        );
        for &cosine in cosines {
            let c = mc_curve(sky, sp, &sf, cosine, t, 1 << 20);
            let s = c.slope();
            let what = format!("sky {name} cosine={cosine}");
            eprintln!("{what}: truth {t:.4} ± {t_se:.1e}; RMS {}; slope {s:.3}", c.describe());
            assert!((-0.65..=-0.35).contains(&s), "{what}: slope {s}");
            c.assert_unbiased(t_se, &what);
        }
    }
    // The sun 10° from a glossy metal's mirror direction: N·p_sun ≈ 1 at
    // N = 1024, stratification starts to resolve the sun and the error falls
    // faster — never slower — than N^(−1/2).
    let sf_lobe = sun_frame(10.0);
    let truth = reference_mean(sky, &gold, &sf_lobe, 1 << 21, 32);
    let (t, t_se) = (
        luminance(truth.mean().as_vec3()) as f64,
        luminance(truth.se().as_vec3()) as f64,
    );
    let c = mc_curve(sky, &gold, &sf_lobe, false, t, 1 << 20);
    let s = c.slope();
    eprintln!(
        "sky gold, sun in lobe: truth {t:.4} ± {t_se:.1e}; RMS {}; slope {s:.3}",
        c.describe()
    );
    assert!(s <= -0.35, "sun in lobe: slope {s}");
    c.assert_unbiased(t_se, "sky gold, sun in lobe");

    let axes = axes_env();
    for (name, sp) in [("plastic", &plastic), ("gold", &gold)] {
        let t = quadrature(axes, sp, &sf, 1024);
        let c = mc_curve(axes, sp, &sf, false, t, 1 << 19);
        let s = c.slope();
        eprintln!("axes {name}: truth {t:.7}; RMS {}; slope {s:.3}", c.describe());
        assert!((-1.3..=-0.75).contains(&s), "axes {name}: slope {s}");
        // Quadrature error ≲ 1e-7 (Richardson step below 1e-6 for both).
        c.assert_unbiased(1e-7, &format!("axes {name}"));
    }
}

/// The reference estimator uses independent random numbers: plain Monte
/// Carlo, error ∝ N^(−1/2) on any map (slope in [−0.65, −0.35]) and unbiased.
#[test]
fn reference_converges_like_inverse_sqrt_n() {
    let plastic = Preset::RedPlastic.material(0.5).at(Vec2::ZERO, BrdfModel::CookTorrance);
    let gold = Preset::Gold.material(0.4).at(Vec2::ZERO, BrdfModel::CookTorrance);
    let sf = sun_frame(45.0);
    for (name, sp) in [("plastic", &plastic), ("gold", &gold)] {
        let truth = reference_mean(sky_env(), sp, &sf, 1 << 21, 41);
        let (t, t_se) = (
            luminance(truth.mean().as_vec3()) as f64,
            luminance(truth.se().as_vec3()) as f64,
        );
        let c = reference_curve(sky_env(), sp, &sf, t, 1 << 18);
        let s = c.slope();
        eprintln!("reference sky {name}: RMS {}; slope {s:.3}", c.describe());
        assert!((-0.65..=-0.35).contains(&s), "reference sky {name}: slope {s}");
        c.assert_unbiased(t_se, &format!("reference sky {name}"));

        let t = quadrature(axes_env(), sp, &sf, 1024);
        let c = reference_curve(axes_env(), sp, &sf, t, 1 << 18);
        let s = c.slope();
        eprintln!("reference axes {name}: RMS {}; slope {s:.3}", c.describe());
        assert!((-0.65..=-0.35).contains(&s), "reference axes {name}: slope {s}");
        c.assert_unbiased(1e-7, &format!("reference axes {name}"));
    }
}

// ---------------------------------------------------------------------------
// 4. MIS sanity
// ---------------------------------------------------------------------------

/// The reference's one-sample MIS mean equals a pure BRDF-sampling estimate
/// (brdf_sample / brdf_pdf) and a pure environment-sampling estimate
/// (env.sample / env.pdf), each written here, on the `sky` map — for a rough
/// plastic (the environment strategy carries the sun) and a glossy metal with
/// the sun in its lobe (the BRDF strategy dominates). Tolerance: 4σ of the
/// difference, σ from each estimator's samples.
#[test]
fn reference_mis_matches_pure_strategies() {
    let env = sky_env();
    let cases = [
        ("plastic r=0.5", Preset::RedPlastic.material(0.5), sun_frame(30.0)),
        ("gold r=0.2, sun in lobe", Preset::Gold.material(0.2), sun_frame(3.0)),
        ("silver r=0.5", Preset::Silver.material(0.5), sun_frame(60.0)),
    ];
    let n = 1u32 << 20;
    for (i, (name, mat, sf)) in cases.into_iter().enumerate() {
        let sp = mat.at(Vec2::ZERO, BrdfModel::CookTorrance);
        let mis = reference_mean(env, &sp, &sf, n, 100 + i as u64);
        let mut rng = Rng::new(200 + i as u64, 3);
        let mut brdf = Acc::default();
        for _ in 0..n {
            let x = match brdf_sample(&sp, sf.v, &mut rng) {
                Some(l) => {
                    let pdf = brdf_pdf(&sp, sf.v, l);
                    if pdf > 0.0 {
                        sp.eval(sf.v, l) * env.radiance(sf.frame.to_world(l)) * (l.z / pdf)
                    } else {
                        Vec3::ZERO
                    }
                }
                None => Vec3::ZERO,
            };
            brdf.add(x);
        }
        let mut envs = Acc::default();
        for _ in 0..n {
            let (d, _) = env.sample(rng.next_vec2());
            let pdf = env.pdf(d);
            let l = sf.frame.to_local(d);
            let x = if l.z > 0.0 && pdf > 0.0 {
                sp.eval(sf.v, l) * env.radiance(d) * (l.z / pdf)
            } else {
                Vec3::ZERO
            };
            envs.add(x);
        }
        eprintln!(
            "{name}: MIS {:.4} ± {:.1e}, BRDF {:.4} ± {:.1e}, env {:.4} ± {:.1e}",
            mis.mean(),
            mis.se().max_element(),
            brdf.mean(),
            brdf.se().max_element(),
            envs.mean(),
            envs.se().max_element()
        );
        for (other, acc) in [("BRDF", &brdf), ("env", &envs)] {
            let tol = 4.0 * (mis.se().powf(2.0) + acc.se().powf(2.0)).map(f64::sqrt);
            assert_close(
                mis.mean(),
                acc.mean(),
                tol,
                &format!("{name}: MIS vs pure {other} sampling"),
            );
        }
    }
}

// ---------------------------------------------------------------------------
// 5. Layered coat energy
// ---------------------------------------------------------------------------

/// A clear coat (c = 1) over a white layer of opacity m (mask 1,
/// clearcoat_white = m) reflects, in a white furnace,
/// E = c F_c + (1 − c F_c)(m + (1 − m) E_base) (material.rs), with
/// E = 1 exactly for m = 1, and E ≤ 1 wherever E_base ≤ 1.
/// E and E_base by directional_albedo (independent seeds); E also by the
/// mc estimator under the white map. Tolerance: 4σ of the combination
/// (σ_E² + ((1 − cF_c)(1 − m))² σ_base²) plus f32 summation (4096·U).
#[test]
fn clear_coat_energy_follows_layering_formula() {
    let env = white_env();
    let bases = [
        ("red plastic", Preset::RedPlastic.material(0.4)),
        ("gold", Preset::Gold.material(0.3)),
        (
            "white lambert",
            Material {
                base_color: Vec3::ONE,
                specular: 0.0,
                ..Material::default()
            },
        ),
    ];
    for (name, base) in bases {
        for white in [0.5f32, 1.0] {
            let mut coated = base.clone();
            coated.clearcoat = 1.0;
            coated.clearcoat_white = white;
            coated.clearcoat_mask = Some(Mask::Constant(1.0));
            for model in BrdfModel::ALL {
                let sp_base = base.at(Vec2::ZERO, model);
                let sp = coated.at(Vec2::ZERO, model);
                assert_eq!(sp.white, white);
                for &mu in &[0.05f32, 0.2, 0.5, 0.8, 1.0] {
                    let eb = directional_albedo(&sp_base, mu, 4096, 1);
                    let e = directional_albedo(&sp, mu, 4096, 2);
                    let cf = sp.coat_reflectance(mu) as f64;
                    let m = white as f64;
                    let want = cf + (1.0 - cf) * (m + (1.0 - m) * eb.mean.as_dvec3());
                    let k = (1.0 - cf) * (1.0 - m);
                    let se =
                        (e.std_error.as_dvec3().powf(2.0) + (k * eb.std_error.as_dvec3()).powf(2.0)).map(f64::sqrt);
                    let tol = 4.0 * se + 4096.0 * U;
                    let what = format!("{name} m={white} {model} mu={mu}");
                    assert_close(e.mean.as_dvec3(), want, tol, &what);
                    if white == 1.0 {
                        assert_close(e.mean.as_dvec3(), DVec3::ONE, DVec3::splat(4096.0 * U), &what);
                    }
                    // Conservation, where the base conserves energy.
                    if (eb.mean.as_dvec3() + 4.0 * eb.std_error.as_dvec3())
                        .cmple(DVec3::ONE)
                        .all()
                    {
                        assert!((e.mean.as_dvec3() - 1.0).cmple(tol).all(), "{what}: E = {} > 1", e.mean);
                    }
                    // The mc estimator (cosine diffuse, unfiltered) in the furnace.
                    let sf = frame_mu(Vec3::Y, mu.max(0.05), 0.0);
                    let acc = mc_rotations(env, &sp, &sf, &mc_opts(64, true, false), 64, 3);
                    let tol_mc = 4.0 * (acc.se().powf(2.0) + se.powf(2.0)).map(f64::sqrt) + 4096.0 * U;
                    assert_close(acc.mean(), want, tol_mc, &format!("mc {what}"));
                }
            }
        }
    }
}
