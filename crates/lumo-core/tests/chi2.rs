//! Statistical goodness-of-fit tests of every sampler in lumo-core (after
//! Mitsuba 3's chi2 tests and pbrt-v3's `bsdfs_test`), plus small exact tests
//! of the sample patterns and frames.
//!
//! Each χ² test draws N = 10⁶ directions from a sampler with a fixed seed,
//! histograms them over a (θ, φ) grid and compares the counts with the
//! sampler's own pdf integrated over each cell (`common::chi2`). The p-value must
//! exceed 0.01 after a Šidák correction over all [`CHI2_TESTS`] tests, and
//! the pdf must integrate to 1 (within 1e-3) over its domain. Grids are
//! focused (denser bins) around each lobe so that narrow lobes still spread
//! over many cells; the polar axis is chosen so the pdf is smooth in each
//! cell or its discontinuities lie on known θ/φ lines (given to the
//! quadrature as breakpoints).

mod common;

use common::chi2::{self, focused_edges, gamma_q, lift, pearson_chi2, uniform_edges, Chi2Test, Grid, PdfAgreement};
use lumo_core::brdf::distribution::{d_beckmann, d_blinn_phong};
use lumo_core::brdf::BrdfModel;
use lumo_core::environment::Environment;
use lumo_core::estimate::reference::{brdf_pdf, brdf_sample};
use lumo_core::glam::{DVec3, Vec2, Vec3};
use lumo_core::image::Image;
use lumo_core::material::Preset;
use lumo_core::sampling::{
    beckmann_sample_half, blinn_phong_sample_half, cosine_hemisphere, cosine_hemisphere_pdf, ggx_half_pdf,
    ggx_sample_half, ggx_vndf_pdf, ggx_vndf_sample, half_to_light_pdf, hammersley, radical_inverse,
    radical_inverse_base2, reflect, uniform_hemisphere, uniform_sphere, DirSample, Frame, Rng,
};
use std::f64::consts::PI;

/// Samples per χ² test.
const N: usize = 1_000_000;
/// Microfacet alphas (= roughness²) of the half-vector and VNDF tests.
const ALPHAS: [f32; 4] = [0.05, 0.2, 0.5, 1.0];
/// View angles θ_v of the VNDF and reflection tests: normal, 45°, 80°.
const VIEWS_DEG: [f32; 3] = [0.0, 45.0, 80.0];
/// Azimuth of every view direction (radians; off the axes on purpose).
const VIEW_AZIMUTH: f32 = 0.7;
/// Surface points of the reference estimator's BRDF mixture.
const REF_POINTS: [(Preset, f32, BrdfModel); 6] = [
    (Preset::RedPlastic, 0.3, BrdfModel::CookTorrance),
    (Preset::RedPlastic, 0.7, BrdfModel::CookTorrance),
    (Preset::Gold, 0.2, BrdfModel::CookTorrance),
    (Preset::RedPlastic, 0.3, BrdfModel::TriAce),
    (Preset::RedPlastic, 0.7, BrdfModel::TriAce),
    (Preset::Gold, 0.2, BrdfModel::TriAce),
];
const REF_VIEWS_DEG: [f32; 2] = [30.0, 75.0];
/// Environment rotations (degrees).
const ENV_ROTATIONS: [f32; 2] = [0.0, 37.0];

/// Number of χ² tests in this file (for the Šidák correction):
/// uniform/cosine (3), three half-vector samplers × alphas, VNDF half vectors,
/// GGX reflection and VNDF reflection × views × alphas, the reference
/// mixture × points × views, and the environment × rotations.
const CHI2_TESTS: usize = 3
    + 3 * ALPHAS.len()
    + 3 * VIEWS_DEG.len() * ALPHAS.len()
    + REF_POINTS.len() * REF_VIEWS_DEG.len()
    + ENV_ROTATIONS.len();

const HEMI_THETA: usize = 16;
const HEMI_PHI: usize = 32;
const SPHERE_THETA: usize = 24;
const SPHERE_PHI: usize = 48;

fn test<'a>(name: String, grid: &'a Grid, seed: u64) -> Chi2Test<'a> {
    Chi2Test {
        name,
        grid,
        samples: N,
        seed,
        may_lose: false,
        tests: CHI2_TESTS,
    }
}

/// Local view direction at polar angle `deg` and azimuth [`VIEW_AZIMUTH`].
fn view(deg: f32) -> Vec3 {
    let t = deg.to_radians();
    Vec3::new(t.sin() * VIEW_AZIMUTH.cos(), t.sin() * VIEW_AZIMUTH.sin(), t.cos())
}

/// φ (in [−π, π)) of the mirror direction of a view at azimuth VIEW_AZIMUTH.
fn mirror_azimuth() -> f64 {
    let p = VIEW_AZIMUTH as f64 + PI;
    if p >= PI {
        p - 2.0 * PI
    } else {
        p
    }
}

/// θ edges over [0, θ_max] dense around the pole with scale `s` (a lobe
/// around the normal), uniform φ edges.
fn pole_grid(theta_max: f64, n_theta: usize, n_phi: usize, s: f64) -> Grid {
    Grid::new(
        focused_edges(0.0, theta_max, n_theta, 0.0, s),
        uniform_edges(-PI, PI, n_phi),
    )
}

/// φ scale matching an angular lobe width `s` at polar angle `theta`.
fn phi_scale(s: f64, theta: f64) -> f64 {
    s / theta.sin().max(0.05)
}

/// Check a returned pdf against the pdf function (relative 1e-3), counting
/// mismatches for the final assertion.
fn assert_agreement(name: &str, agreement: &PdfAgreement) {
    assert!(
        agreement.mismatches == 0,
        "{name}: returned pdf differs from the pdf function by more than 1e-3 (relative) for {} of {} samples; \
         worst {:e} at {:?}",
        agreement.mismatches,
        agreement.checked,
        agreement.worst_rel,
        agreement.example
    );
}

// ---------------------------------------------------------------------------
// Uniform and cosine warps.

#[test]
fn uniform_hemisphere_chi2() {
    let grid = Grid::hemisphere(HEMI_THETA, HEMI_PHI);
    let mut agree = PdfAgreement::default();
    let pdf = |d: Vec3| if d.z >= 0.0 { 1.0 / (2.0 * PI) } else { 0.0 };
    test("uniform_hemisphere".into(), &grid, 1).run(
        |rng| {
            let s = uniform_hemisphere(rng.next_vec2());
            agree.check(s.dir, s.pdf, pdf(s.dir), 1e-6);
            Some(s.dir)
        },
        &lift(&pdf),
    );
    assert_agreement("uniform_hemisphere", &agree);
}

#[test]
fn uniform_sphere_chi2() {
    let grid = Grid::sphere(SPHERE_THETA, SPHERE_PHI);
    let mut agree = PdfAgreement::default();
    let pdf = |_: Vec3| 1.0 / (4.0 * PI);
    test("uniform_sphere".into(), &grid, 2).run(
        |rng| {
            let s = uniform_sphere(rng.next_vec2());
            agree.check(s.dir, s.pdf, pdf(s.dir), 1e-6);
            Some(s.dir)
        },
        &lift(&pdf),
    );
    assert_agreement("uniform_sphere", &agree);
}

#[test]
fn cosine_hemisphere_chi2() {
    let grid = Grid::hemisphere(HEMI_THETA, HEMI_PHI);
    let mut agree = PdfAgreement::default();
    let pdf = |d: Vec3| cosine_hemisphere_pdf(d.z) as f64;
    test("cosine_hemisphere".into(), &grid, 3).run(
        |rng| {
            let s = cosine_hemisphere(rng.next_vec2());
            agree.check(s.dir, s.pdf, pdf(s.dir), 1e-5);
            Some(s.dir)
        },
        &lift(&pdf),
    );
    assert_agreement("cosine_hemisphere", &agree);
}

// ---------------------------------------------------------------------------
// Half-vector samplers (pdf over half vectors: D(h)(n·h)).

fn half_vector_chi2(name: &str, seed: u64, sample: fn(Vec2, f32) -> DirSample, pdf: fn(Vec3, f32) -> f64) {
    for (k, &alpha) in ALPHAS.iter().enumerate() {
        let grid = pole_grid(PI / 2.0, HEMI_THETA, HEMI_PHI, 1.5 * alpha as f64);
        let name = format!("{name} α={alpha}");
        let mut agree = PdfAgreement::default();
        let pdf_a = |h: Vec3| pdf(h, alpha);
        test(name.clone(), &grid, seed * 100 + k as u64).run(
            |rng| {
                let s = sample(rng.next_vec2(), alpha);
                agree.check(s.dir, s.pdf, pdf_a(s.dir), 1e-3);
                Some(s.dir)
            },
            &lift(&pdf_a),
        );
        assert_agreement(&name, &agree);
    }
}

#[test]
fn ggx_half_chi2() {
    half_vector_chi2("ggx_sample_half", 4, ggx_sample_half, |h, a| {
        ggx_half_pdf(h.z, a) as f64
    });
}

#[test]
fn beckmann_half_chi2() {
    half_vector_chi2("beckmann_sample_half", 5, beckmann_sample_half, |h, a| {
        (d_beckmann(h.z, a) * h.z.max(0.0)) as f64
    });
}

#[test]
fn blinn_phong_half_chi2() {
    half_vector_chi2("blinn_phong_sample_half", 6, blinn_phong_sample_half, |h, a| {
        (d_blinn_phong(h.z, a) * h.z.max(0.0)) as f64
    });
}

// ---------------------------------------------------------------------------
// GGX visible normals (Heitz 2018), half vectors.

#[test]
fn ggx_vndf_chi2() {
    for (i, &deg) in VIEWS_DEG.iter().enumerate() {
        let v = view(deg);
        for (k, &alpha) in ALPHAS.iter().enumerate() {
            let grid = pole_grid(PI / 2.0, HEMI_THETA, HEMI_PHI, 1.5 * alpha as f64);
            let name = format!("ggx_vndf_sample θv={deg}° α={alpha}");
            let mut agree = PdfAgreement::default();
            let pdf = |h: Vec3| ggx_vndf_pdf(v, h, alpha) as f64;
            test(name.clone(), &grid, 700 + 10 * i as u64 + k as u64).run(
                |rng| {
                    let s = ggx_vndf_sample(rng.next_vec2(), v, alpha);
                    agree.check(s.dir, s.pdf, pdf(s.dir), 1e-3);
                    Some(s.dir)
                },
                &lift(&pdf),
            );
            assert_agreement(&name, &agree);
        }
    }
}

// ---------------------------------------------------------------------------
// Light directions from half vectors, l = reflect(v, h), pdf_l = pdf_h/(4|v·h|),
// over the whole sphere (directions below the horizon included).

/// The upper-hemisphere half vector that reflects `v` into `l` (h and −h
/// give the same l); None for l = −v. In f64: near l = −v, where pdf_l
/// peaks, 1 + v·l cancels and f32 directions would lose h.
fn half_of(v: DVec3, l: DVec3) -> Option<DVec3> {
    let h = (v + l).try_normalize()?;
    Some(if h.z < 0.0 { -h } else { h })
}

/// The lecture's pipeline as the mc estimator runs it: h from D(h)(n·h)
/// (`ggx_sample_half`), l = reflect(v, h). The grid's polar axis is v itself:
/// pdf_l has an integrable 1/|v·h| peak at l = −v (where h ⟂ v), which the
/// sinθ of a pole at −v cancels, so the quadrature sees a smooth integrand.
#[test]
fn ggx_reflect_chi2() {
    for (i, &deg) in VIEWS_DEG.iter().enumerate() {
        let v = view(deg);
        let vd = v.as_dvec3().normalize();
        let e1 = (DVec3::Z - vd.z * vd).try_normalize().unwrap_or(DVec3::X);
        let e1 = (e1 - e1.dot(vd) * vd).normalize();
        let axes = [e1, vd.cross(e1), vd];
        let theta_r = 2.0 * (deg as f64).to_radians(); // angle between v and its mirror
        for (k, &alpha) in ALPHAS.iter().enumerate() {
            let s = 3.0 * alpha as f64;
            let grid = Grid::with_axes(
                axes,
                focused_edges(0.0, PI, SPHERE_THETA, theta_r, s),
                focused_edges(-PI, PI, SPHERE_PHI, 0.0, phi_scale(s, theta_r)),
            );
            let name = format!("ggx reflect(v, h) θv={deg}° α={alpha}");
            let mut agree = PdfAgreement::default();
            let pdf = |l: DVec3| match half_of(vd, l) {
                Some(h) => half_to_light_pdf(ggx_half_pdf(h.z as f32, alpha), vd.dot(h) as f32) as f64,
                None => 0.0,
            };
            test(name.clone(), &grid, 800 + 10 * i as u64 + k as u64).run(
                |rng| {
                    let hs = ggx_sample_half(rng.next_vec2(), alpha);
                    let l = reflect(v, hs.dir);
                    let v_dot_h = v.dot(hs.dir);
                    // Away from the l = −v peak, the estimator's pdf_l must be
                    // the density of l (reconstructing h there is ill-posed).
                    if v_dot_h.abs() > 0.05 {
                        agree.check(l, half_to_light_pdf(hs.pdf, v_dot_h), pdf(l.as_dvec3()), 1e-3);
                    }
                    Some(l)
                },
                &pdf,
            );
            assert_agreement(&name, &agree);
        }
    }
}

/// Reflection of VNDF half vectors (the reference estimator's specular
/// lobe before its horizon test). pdf_l = G1(v) D(h)/(4 n·v) is bounded but
/// jumps to 0 where h reaches the horizon, i.e. at l·n = −v·n: a θ line of
/// the normal-axis grid, given to the quadrature as a breakpoint.
#[test]
fn ggx_vndf_reflect_chi2() {
    for (i, &deg) in VIEWS_DEG.iter().enumerate() {
        let v = view(deg);
        let theta_v = (deg as f64).to_radians();
        for (k, &alpha) in ALPHAS.iter().enumerate() {
            let s = 3.0 * alpha as f64;
            let mut grid = Grid::new(
                focused_edges(0.0, PI, SPHERE_THETA, theta_v, s),
                focused_edges(-PI, PI, SPHERE_PHI, mirror_azimuth(), phi_scale(s, theta_v)),
            );
            grid.theta_breaks = vec![PI / 2.0, PI - theta_v];
            let name = format!("ggx_vndf reflect(v, h) θv={deg}° α={alpha}");
            let mut agree = PdfAgreement::default();
            let pdf = |l: DVec3| match (v.as_dvec3() + l).try_normalize() {
                Some(h) if h.z > 0.0 => {
                    let h = h.as_vec3();
                    half_to_light_pdf(ggx_vndf_pdf(v, h, alpha), v.dot(h)) as f64
                }
                _ => 0.0,
            };
            test(name.clone(), &grid, 900 + 10 * i as u64 + k as u64).run(
                |rng| {
                    let hs = ggx_vndf_sample(rng.next_vec2(), v, alpha);
                    let l = reflect(v, hs.dir);
                    let v_dot_h = v.dot(hs.dir);
                    if v_dot_h > 0.05 && hs.dir.z > 1e-3 {
                        agree.check(l, half_to_light_pdf(hs.pdf, v_dot_h), pdf(l.as_dvec3()), 1e-3);
                    }
                    Some(l)
                },
                &pdf,
            );
            assert_agreement(&name, &agree);
        }
    }
}

// ---------------------------------------------------------------------------
// The reference estimator's BRDF mixture (cosine lobe + specular lobe);
// below-horizon samples are lost, with expected mass 1 − ∫_Ω+ brdf_pdf.

#[test]
fn reference_brdf_mixture_chi2() {
    for (i, &(preset, roughness, model)) in REF_POINTS.iter().enumerate() {
        let sp = preset.material(roughness).at(Vec2::ZERO, model);
        for (j, &deg) in REF_VIEWS_DEG.iter().enumerate() {
            let v = view(deg);
            let theta_v = (deg as f64).to_radians();
            let s = 3.0 * sp.alpha as f64;
            let grid = Grid::new(
                focused_edges(0.0, PI / 2.0, HEMI_THETA, theta_v, s),
                focused_edges(-PI, PI, HEMI_PHI, mirror_azimuth(), phi_scale(s, theta_v)),
            );
            let name = format!(
                "reference brdf_sample {} r={roughness} {model} θv={deg}°",
                preset.name()
            );
            let pdf = |l: Vec3| if l.z > 0.0 { brdf_pdf(&sp, v, l) as f64 } else { 0.0 };
            let mut t = test(name, &grid, 1000 + 10 * i as u64 + j as u64);
            t.may_lose = true;
            t.run(|rng| brdf_sample(&sp, v, rng), &lift(&pdf));
        }
    }
}

// ---------------------------------------------------------------------------
// Environment importance sampling.

const ENV_W: usize = 64;
const ENV_H: usize = 32;

/// A 64×32 map: a smooth gradient plus a few bright texels (one on the u
/// seam, one in the top row, one in the bottom row).
fn synthetic_env_image() -> Image {
    let mut px = Vec::with_capacity(ENV_W * ENV_H);
    for y in 0..ENV_H {
        for x in 0..ENV_W {
            let gy = y as f32 / (ENV_H - 1) as f32;
            let gx = x as f32 / (ENV_W - 1) as f32;
            px.push(Vec3::new(0.05 + 0.5 * gy, 0.1 + 0.3 * gx, 0.05 + 0.2 * gx * gy));
        }
    }
    let mut img = Image::from_pixels(ENV_W, ENV_H, px).unwrap();
    img.set(10, 8, Vec3::new(200.0, 180.0, 150.0));
    img.set(41, 20, Vec3::new(40.0, 60.0, 80.0));
    img.set(63, 12, Vec3::new(80.0, 80.0, 80.0));
    img.set(30, 0, Vec3::new(50.0, 50.0, 50.0));
    img.set(5, ENV_H - 1, Vec3::new(30.0, 30.0, 30.0));
    img
}

/// Equirect (u, v) of an environment-space direction, in f64 (the documented
/// convention: u = ½ + atan2(x, −z)/2π, v = acos(y)/π).
fn exact_uv(d: DVec3) -> (f64, f64) {
    (0.5 + d.x.atan2(-d.z) / (2.0 * PI), d.y.clamp(-1.0, 1.0).acos() / PI)
}

/// The grid's polar axis is the map's +Y, so texel rows are θ lines and
/// texel columns φ lines (shifted by the rotation): the pdf × sinθ is
/// bilinear in (θ, φ) between the sampler's nodes — texel centres, and the
/// poles — so Gauss-Legendre between those breakpoints integrates it exactly.
fn env_grid(env: &Environment) -> Grid {
    let mut grid = Grid::with_axes(
        [DVec3::X, DVec3::NEG_Z, DVec3::Y],
        uniform_edges(0.0, PI, SPHERE_THETA),
        uniform_edges(-PI, PI, SPHERE_PHI),
    );
    grid.sub = 4;
    grid.theta_breaks = (0..ENV_H).map(|k| (k as f64 + 0.5) * PI / ENV_H as f64).collect();
    grid.phi_breaks = (0..ENV_W)
        .map(|k| {
            let phi = ((k as f64 + 0.5) / ENV_W as f64 - 0.5) * 2.0 * PI;
            let d_env = Vec3::new(phi.sin() as f32, 0.0, -phi.cos() as f32);
            grid.angles(env.to_world(d_env)).1
        })
        .collect();
    grid
}

#[test]
fn environment_sampler_chi2() {
    let image = synthetic_env_image();
    for (i, &rot) in ENV_ROTATIONS.iter().enumerate() {
        let env = Environment::from_equirect(image.clone(), rot, 1.0);
        assert!(env.sampler.is_valid());
        let grid = env_grid(&env);
        let name = format!("environment sample, rotation {rot}°");
        let pdf = |d: Vec3| env.pdf(d) as f64;
        // The returned pdf against the sampler's density at the direction's
        // exact (f64) uv: equal but for f32 rounding of the uv, which the bilinear
        // density's slope next to a bright texel amplifies (relative 1e-3), away from
        // the poles. (env.pdf's fast atan2/acos, 1e-5 rad, moves the uv by
        // ~1e-4 texel: next to a bright texel the bilinear density's slope
        // turns that into a relative change of up to a few 10⁻³, which
        // MIS tolerates — both strategies weight with env.pdf — and the χ²
        // test's cell integrals of env.pdf average out.)
        let mut agree = PdfAgreement::default();
        let mut polar = 0usize;
        let mut hard: Vec<(Vec3, f32, f64)> = Vec::new();
        test(name.clone(), &grid, 1100 + i as u64).run(
            |rng| {
                let (d, p) = env.sample(rng.next_vec2());
                let (u, vv) = exact_uv(env.to_env(d).as_dvec3());
                let sin_theta = (vv * PI).sin();
                let exact = env.sampler.pdf_uv(lumo_core::glam::Vec2::new(u as f32, vv as f32)) as f64
                    / (2.0 * PI * PI * sin_theta);
                if !agree.check(d, p, exact, 1e-3) {
                    if sin_theta < 0.02 {
                        polar += 1;
                    } else if hard.len() < 5 {
                        hard.push((d, p, exact));
                    }
                }
                Some(d)
            },
            &lift(&pdf),
        );
        let hard_count = agree.mismatches - polar;
        assert!(
            hard_count == 0,
            "{name}: sample's pdf ≠ the density at its exact uv (relative 1e-3) for {hard_count} directions \
             away from the poles, e.g. (dir, returned, exact) = {hard:?}"
        );
        assert!(
            (polar as f64) < 1e-3 * N as f64,
            "{name}: {polar} pdf mismatches near the poles, more than 0.1% of samples"
        );
        println!(
            "{name}: pdf agreement: {} mismatches near the poles of {}",
            polar, agree.checked
        );
    }
}

// ---------------------------------------------------------------------------
// The χ² machinery itself, and a negative control.

#[test]
fn chi2_machinery() {
    // Q(1, x) = e^(−x); Q(½, x) = erfc(√x).
    for x in [0.01, 0.5, 1.0, 3.0, 10.0, 40.0] {
        let q = gamma_q(1.0, x);
        assert!((q - (-x).exp()).abs() <= 1e-11 * (-x).exp(), "Q(1, {x}) = {q:e}");
    }
    assert!((gamma_q(0.5, 1.0) - 0.157_299_207_050_285_1).abs() < 1e-12);
    // χ² critical values: P(χ²₁ ≥ 3.841459) = 0.05, P(χ²₁₀ ≥ 18.307038) = 0.05,
    // P(χ²₁₀₀ ≥ 124.342113) = 0.05, P(χ²₂ ≥ 9.210340) = 0.01.
    for (x, dof, p) in [
        (3.841_458_820_694_124, 1, 0.05),
        (18.307_038_053_275_146, 10, 0.05),
        (124.342_113_404_004_07, 100, 0.05),
        (9.210_340_371_976_184, 2, 0.01),
    ] {
        let q = chi2::chi2_sf(x, dof);
        assert!((q - p).abs() < 1e-9, "chi2_sf({x}, {dof}) = {q}, expected {p}");
    }
    // Even dof have a closed form: Q(k, y) = e^(−y) Σ_{j<k} y^j / j!.
    for dof in [2usize, 4, 10, 50, 200, 1000] {
        for x in [0.1, 1.0, 5.0, 30.0, 100.0, 250.0, 1000.0, 1200.0] {
            let (y, k) = (0.5 * x, dof / 2);
            let (mut sum, mut term) = (0.0f64, 1.0f64);
            let mut log_scale = -y;
            for j in 0..k {
                sum += term;
                term *= y / (j + 1) as f64;
                if term > 1e200 {
                    sum *= 1e-200;
                    term *= 1e-200;
                    log_scale += 200.0 * 10f64.ln();
                }
            }
            let exact = (sum.ln() + log_scale).exp();
            let q = chi2::chi2_sf(x, dof);
            assert!(
                (q - exact).abs() <= 1e-10 * exact.max(1e-290) + 1e-300,
                "chi2_sf({x}, {dof}) = {q:e}, closed form {exact:e}"
            );
        }
    }
    // Median of χ²₁₀₀₀ is about 999.33.
    assert!((chi2::chi2_sf(999.333_4, 1000) - 0.5).abs() < 1e-4);
    // Pooling: the three tiny cells become one cell; dof = 3 − 1.
    let r = pearson_chi2(&[100.0, 100.0, 1.0, 2.0, 3.0], &[100.0, 100.0, 1.0, 2.0, 3.0]).unwrap();
    assert_eq!((r.dof, r.pooled), (2, 3));
    assert!(r.stat.abs() < 1e-12 && (r.p_value - 1.0).abs() < 1e-12);
    // A sample in a cell of zero expected mass is a failure.
    assert!(pearson_chi2(&[10.0, 1.0], &[11.0, 0.0]).is_err());
}

/// The test must be able to fail: cosine samples against the uniform pdf,
/// and GGX α = 0.2 half vectors against the α = 0.21 pdf.
#[test]
fn chi2_rejects_wrong_pdfs() {
    let grid = Grid::hemisphere(HEMI_THETA, HEMI_PHI);
    let uniform = |d: Vec3| if d.z >= 0.0 { 1.0 / (2.0 * PI) } else { 0.0 };
    let mut rng = Rng::new(77, 1);
    let mut obs = vec![0.0; grid.cells()];
    for _ in 0..N / 10 {
        obs[grid.cell(cosine_hemisphere(rng.next_vec2()).dir)] += 1.0;
    }
    let exp: Vec<f64> = grid
        .integrate(&lift(&uniform))
        .iter()
        .map(|m| m * (N / 10) as f64)
        .collect();
    let r = pearson_chi2(&obs, &exp).unwrap();
    assert!(r.p_value < 1e-100, "cosine vs uniform not rejected: p = {}", r.p_value);

    let grid = pole_grid(PI / 2.0, HEMI_THETA, HEMI_PHI, 0.3);
    let wrong = |h: Vec3| ggx_half_pdf(h.z, 0.21) as f64;
    let mut obs = vec![0.0; grid.cells()];
    for _ in 0..N {
        obs[grid.cell(ggx_sample_half(rng.next_vec2(), 0.2).dir)] += 1.0;
    }
    let masses = grid.integrate(&lift(&wrong));
    assert!((masses.iter().sum::<f64>() - 1.0).abs() < 1e-4);
    let exp: Vec<f64> = masses.iter().map(|m| m * N as f64).collect();
    let r = pearson_chi2(&obs, &exp).unwrap();
    println!("negative control: GGX α=0.2 samples vs α=0.21 pdf: p = {:e}", r.p_value);
    assert!(
        r.p_value < chi2::sidak_threshold(CHI2_TESTS),
        "GGX α=0.2 vs α=0.21 pdf not rejected: p = {}",
        r.p_value
    );

    // An environment rotated by 37° sampled, its pdf read 2° off.
    let env = Environment::from_equirect(synthetic_env_image(), 37.0, 1.0);
    let off = Environment::from_equirect(synthetic_env_image(), 39.0, 1.0);
    let grid = env_grid(&off);
    let mut obs = vec![0.0; grid.cells()];
    for _ in 0..N {
        obs[grid.cell(env.sample(rng.next_vec2()).0)] += 1.0;
    }
    let exp: Vec<f64> = grid
        .integrate(&|d| off.pdf(d.as_vec3()) as f64)
        .iter()
        .map(|m| m * N as f64)
        .collect();
    let r = pearson_chi2(&obs, &exp).unwrap();
    println!(
        "negative control: environment rotated 37° vs pdf at 39°: p = {:e}",
        r.p_value
    );
    assert!(
        r.p_value < chi2::sidak_threshold(CHI2_TESTS),
        "2° rotation error not rejected: p = {}",
        r.p_value
    );
}

// ---------------------------------------------------------------------------
// Exact tests of patterns, frames and the lecture's mappings.

#[test]
fn hammersley_first_eight() {
    let phi2 = [0.0, 0.5, 0.25, 0.75, 0.125, 0.625, 0.375, 0.875];
    for (i, &p) in phi2.iter().enumerate() {
        assert_eq!(hammersley(i as u32, 8), Vec2::new(i as f32 / 8.0, p), "point {i}");
    }
}

#[test]
fn radical_inverses() {
    let phi2 = [0.0, 0.5, 0.25, 0.75, 0.125, 0.625, 0.375, 0.875, 0.0625];
    for (i, &p) in phi2.iter().enumerate() {
        assert_eq!(radical_inverse_base2(i as u32), p, "Φ₂({i})");
        assert_eq!(radical_inverse::<2>(i as u32), p, "Φ₂({i}) generic");
    }
    for i in 0..1u32 << 16 {
        assert_eq!(
            radical_inverse::<2>(i),
            radical_inverse_base2(i),
            "Φ₂({i}) generic vs bit reversal"
        );
    }
    let phi3 = [
        0.0,
        1.0 / 3.0,
        2.0 / 3.0,
        1.0 / 9.0,
        4.0 / 9.0,
        7.0 / 9.0,
        2.0 / 9.0,
        5.0 / 9.0,
        8.0 / 9.0,
    ];
    for (i, &p) in phi3.iter().enumerate() {
        assert!((radical_inverse::<3>(i as u32) as f64 - p).abs() < 1e-7, "Φ₃({i})");
    }
    let phi5 = [0.0, 0.2, 0.4, 0.6, 0.8, 0.04, 0.24, 0.44];
    for (i, &p) in phi5.iter().enumerate() {
        assert!((radical_inverse::<5>(i as u32) as f64 - p).abs() < 1e-7, "Φ₅({i})");
    }
    // The first 3⁶ points of Φ₃ are a permutation of j/3⁶.
    let mut v: Vec<f64> = (0..729).map(|i| radical_inverse::<3>(i) as f64).collect();
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    for (j, x) in v.iter().enumerate() {
        assert!((x - j as f64 / 729.0).abs() < 1e-6, "Φ₃ permutation at {j}");
    }
    for i in [u32::MAX, u32::MAX - 1, 1 << 31, (1 << 31) - 1] {
        assert!(radical_inverse_base2(i) < 1.0);
        assert!(radical_inverse::<2>(i) < 1.0);
        assert!(radical_inverse::<3>(i) < 1.0);
        assert!(radical_inverse::<7>(i) < 1.0);
    }
}

#[test]
fn frame_is_orthonormal() {
    let mut normals = vec![
        Vec3::Z,
        Vec3::NEG_Z,
        Vec3::X,
        Vec3::NEG_X,
        Vec3::Y,
        Vec3::NEG_Y,
        Vec3::new(1.0, 0.0, -0.0),
        Vec3::new(0.0, 1.0, -0.0),
        Vec3::new(1e-4, 0.0, -1.0).normalize(),
        Vec3::new(0.0, 1e-7, -1.0).normalize(),
        Vec3::new(-3e-4, 2e-4, -1.0).normalize(),
        Vec3::new(1e-4, 1e-4, 1.0).normalize(),
        Vec3::new(1.0, 1.0, 1.0).normalize(),
        Vec3::new(-1.0, 2.0, -1e-3).normalize(),
    ];
    let mut rng = Rng::new(5, 5);
    for _ in 0..100_000 {
        normals.push(uniform_sphere(rng.next_vec2()).dir.normalize());
    }
    for n in normals {
        let f = Frame::new(n);
        let ctx = format!("n = {n:?}: t = {:?}, b = {:?}", f.t, f.b);
        assert_eq!(f.n, n, "{ctx}");
        assert!((f.t.length() - 1.0).abs() < 1e-5, "|t| ≠ 1, {ctx}");
        assert!((f.b.length() - 1.0).abs() < 1e-5, "|b| ≠ 1, {ctx}");
        assert!(f.t.dot(f.b).abs() < 1e-5, "t·b ≠ 0, {ctx}");
        assert!(f.t.dot(n).abs() < 1e-5, "t·n ≠ 0, {ctx}");
        assert!(f.b.dot(n).abs() < 1e-5, "b·n ≠ 0, {ctx}");
        assert!((f.t.cross(f.b) - n).length() < 1e-5, "not right-handed, {ctx}");
        assert!((f.to_world(Vec3::Z) - n).length() < 1e-6, "{ctx}");
        let w = Vec3::new(0.3, -0.5, 0.8).normalize();
        assert!((f.to_world(f.to_local(w)) - w).length() < 1e-5, "round trip, {ctx}");
        assert!((f.to_local(f.to_world(w)) - w).length() < 1e-5, "round trip, {ctx}");
    }
}

/// Points of the unit square for the mapping tests: a Hammersley set plus
/// the corners and edges.
fn unit_square_points() -> Vec<Vec2> {
    let mut pts: Vec<Vec2> = (0..4096).map(|i| hammersley(i, 4096)).collect();
    let edge = 1.0 - f32::EPSILON / 2.0;
    for a in [0.0, 0.25, 0.5, edge] {
        for b in [0.0, 1e-7, 0.5, 0.999, edge] {
            pts.push(Vec2::new(a, b));
        }
    }
    pts
}

/// φ of a local direction in [0, 2π).
fn azimuth(d: Vec3) -> f64 {
    (d.y as f64).atan2(d.x as f64).rem_euclid(2.0 * PI)
}

/// Angular distance of two azimuths, modulo 2π.
fn azimuth_error(a: f64, b: f64) -> f64 {
    let e = (a - b).rem_euclid(2.0 * PI);
    e.min(2.0 * PI - e)
}

#[test]
fn uniform_hemisphere_is_the_lectures_mapping() {
    for u in unit_square_points() {
        let s = uniform_hemisphere(u);
        assert_eq!(s.dir.z, u.y, "cosθ = u₂ at {u:?}");
        assert!((s.dir.length() - 1.0).abs() < 1e-6, "unit at {u:?}");
        assert_eq!(s.pdf, 1.0 / std::f32::consts::TAU);
        if s.dir.z < 0.999 {
            let e = azimuth_error(azimuth(s.dir), 2.0 * PI * u.x as f64);
            assert!(e < 1e-5, "φ = 2πu₁ at {u:?}: off by {e}");
        }
    }
}

#[test]
fn other_warps_follow_their_formulas() {
    for u in unit_square_points() {
        let s = uniform_sphere(u);
        assert!(
            (s.dir.z - (1.0 - 2.0 * u.y)).abs() < 1e-6,
            "sphere cosθ = 1 − 2u₂ at {u:?}"
        );
        let c = cosine_hemisphere(u);
        assert!(
            (c.dir.z as f64 - (1.0 - u.y as f64).sqrt()).abs() < 1e-6,
            "Malley cosθ at {u:?}"
        );
        assert!((c.pdf - c.dir.z / std::f32::consts::PI).abs() < 1e-6);
    }
}

#[test]
fn ggx_sample_half_is_the_lectures_formula() {
    for alpha in [0.01f32, 0.05, 0.2, 0.3, 0.5, 1.0] {
        for u in unit_square_points() {
            let s = ggx_sample_half(u, alpha);
            let (a2, u2) = ((alpha as f64).powi(2), u.y as f64);
            let cos_theta = ((1.0 - u2) / (1.0 + (a2 - 1.0) * u2)).sqrt();
            // f32 evaluation: the denominator cancels for small α and u₂ → 1,
            // its rounding error ~ε/denominator.
            let denom = 1.0 + (a2 - 1.0) * u2;
            assert!(
                (s.dir.z as f64 - cos_theta).abs() < 1e-6 + 2.0 * f32::EPSILON as f64 / denom,
                "α = {alpha}, u = {u:?}: cosθ = {} vs the lecture's {cos_theta}",
                s.dir.z
            );
            assert!((s.dir.length() - 1.0).abs() < 1e-6);
            if s.dir.z < 0.999 {
                let e = azimuth_error(azimuth(s.dir), 2.0 * PI * u.x as f64);
                assert!(e < 1e-5, "φ = 2πu₁ at α = {alpha}, {u:?}: off by {e}");
            }
            // The pdf D(h)(n·h) in f64 from the same u: cos²θ and sin²θ =
            // α²u₂/(1 + (α² − 1)u₂) exactly, D = α²/(π(cos²θ α² + sin²θ)²).
            let c2 = cos_theta * cos_theta;
            let s2 = a2 * u2 / denom;
            let d = a2 / (std::f64::consts::PI * (c2 * a2 + s2).powi(2));
            let expected = d * cos_theta;
            assert!(
                (s.pdf as f64 - expected).abs() <= 1e-3 * expected.abs() + 1e-6,
                "pdf D(h)(n·h) at α = {alpha}, u = {u:?}: {} vs {expected}",
                s.pdf
            );
            // The n·h-only form agrees where f32 resolves cos θ well.
            if s.dir.z < 0.99 {
                let by_cos = ggx_half_pdf(s.dir.z, alpha);
                assert!((s.pdf - by_cos).abs() <= 1e-3 * by_cos.abs() + 1e-6);
            }
        }
    }
}
