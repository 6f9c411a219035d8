//! The physical camera (EV100, exposure, metering) and the tone mappers,
//! each held against its published definition, re-derived here in f64.

use lumo_core::glam::Vec3;
use lumo_core::sensor::{
    ev100_from_average_luminance, exposure_from_ev100, Exposure, PhysicalCamera, LUMINOUS_EFFICACY,
    METER_CALIBRATION_K, SATURATION_FACTOR,
};
use lumo_core::tonemap::{aces_fit, agx, agx_contrast, pbr_neutral, Tonemap};

fn cam(n: f32, t: f32, s: f32) -> PhysicalCamera {
    PhysicalCamera::new(n, t, s).unwrap()
}

fn close(a: f64, b: f64, tol: f64, what: &str) {
    assert!((a - b).abs() <= tol, "{what}: {a} vs {b} (tolerance {tol})");
}

fn close_rel(a: f64, b: f64, rel: f64, what: &str) {
    assert!(
        (a - b).abs() <= rel * b.abs(),
        "{what}: {a} vs {b} (relative tolerance {rel})"
    );
}

// ---------------------------------------------------------------------------
// EV100 and exposure
// ---------------------------------------------------------------------------

#[test]
fn ev100_definition_points() {
    // EV 0 is defined as f/1, 1 s (at ISO 100).
    close(cam(1.0, 1.0, 100.0).ev100() as f64, 0.0, 1e-7, "f/1 1s ISO100");
    // "Sunny 16": f/16 at 1/ISO s, ISO 100 -> log2(16² · 100) = log2(25600).
    close(cam(16.0, 0.01, 100.0).ev100() as f64, 25600f64.log2(), 1e-5, "sunny 16");
    close(25600f64.log2(), 14.643856189774725, 1e-12, "log2 25600");
    // f/2.8, 1/60 s, ISO 400: log2(2.8² · 60 · 100/400) = log2(117.6).
    close(
        cam(2.8, 1.0 / 60.0, 400.0).ev100() as f64,
        117.6f64.log2(),
        1e-5,
        "f/2.8 1/60 ISO400",
    );
    close(117.6f64.log2(), 6.877744249949002, 1e-12, "log2 117.6");
    // The ISO term: at ISO 100 the EV100 is log2(N²/t) itself.
    close(
        cam(8.0, 1.0 / 250.0, 100.0).ev100() as f64,
        (64.0f64 * 250.0).log2(),
        1e-5,
        "f/8 1/250",
    );
}

/// The standard exposure-value table (ISO 100; e.g. the EV table in Ray,
/// *The Manual of Photography*, and Wikipedia's "Exposure value"): nominal
/// f-numbers and shutter speeds are rounded powers of √2 and 2, so the exact
/// log2(N²/t) lies within a third of a stop of the tabulated integer.
#[test]
fn ev100_matches_the_published_exposure_table() {
    let table: [(f32, f32, f64); 12] = [
        (1.0, 1.0, 0.0),
        (1.4, 1.0, 1.0),
        (2.0, 1.0 / 2.0, 3.0),
        (2.8, 1.0 / 60.0, 9.0),
        (4.0, 1.0 / 15.0, 8.0),
        (5.6, 1.0 / 30.0, 10.0),
        (8.0, 1.0 / 125.0, 13.0),
        (8.0, 1.0 / 250.0, 14.0),
        (11.0, 1.0 / 500.0, 16.0),
        (16.0, 1.0 / 125.0, 15.0), // "bright sun, distinct shadows": EV 15
        (22.0, 1.0 / 1000.0, 19.0),
        (2.0, 30.0, -3.0),
    ];
    for (n, t, ev) in table {
        let got = cam(n, t, 100.0).ev100() as f64;
        close(got, ev, 0.2, &format!("f/{n} {t} s"));
        // And exactly the formula, computed independently.
        close(
            got,
            ((n as f64).powi(2) / t as f64).log2(),
            1e-5,
            &format!("f/{n} {t} s exact"),
        );
    }
    // The nominal table at ISO 400 is two stops lower: f/2.8 1/60 -> EV100 7.
    close(
        cam(2.8, 1.0 / 60.0, 400.0).ev100() as f64,
        7.0,
        0.2,
        "f/2.8 1/60 ISO400 nominal",
    );
}

#[test]
fn ev100_steps_by_whole_stops() {
    let base = cam(4.0, 1.0 / 30.0, 200.0);
    let ev = base.ev100() as f64;
    close(cam(4.0, 1.0 / 30.0, 400.0).ev100() as f64, ev - 1.0, 1e-5, "double ISO");
    close(
        cam(4.0, 1.0 / 60.0, 200.0).ev100() as f64,
        ev + 1.0,
        1e-5,
        "halve shutter",
    );
    close(
        cam(8.0, 1.0 / 30.0, 200.0).ev100() as f64,
        ev + 2.0,
        1e-5,
        "double f-number",
    );
    // Equivalent exposures (reciprocity): same N²/t · 1/S, same EV100.
    close(
        cam(5.6, 1.0 / 60.0, 100.0).ev100() as f64,
        cam(2.8, 1.0 / 240.0, 100.0).ev100() as f64,
        1e-5,
        "reciprocity",
    );
}

#[test]
fn exposure_is_the_saturation_based_scale() {
    close(SATURATION_FACTOR as f64, 1.2, 1e-6, "78 / (100 · 0.65)");
    // f/1, 1 s, ISO 100: EV100 = 0, exposure = 1/1.2.
    close_rel(cam(1.0, 1.0, 100.0).exposure() as f64, 1.0 / 1.2, 1e-6, "EV 0");
    // Sunny 16: 1/(1.2 · 25600) = 3.2552e-5.
    close_rel(
        cam(16.0, 0.01, 100.0).exposure() as f64,
        1.0 / (1.2 * 25600.0),
        1e-5,
        "sunny 16",
    );
    close_rel(1.0 / (1.2 * 25600.0), 3.255208333333333e-5, 1e-12, "sunny 16 literal");
    // ISO 12232 directly: L_max = 78 / (S q) · N²/t, q = 0.65, exposure = 1/L_max,
    // for cameras away from ISO 100.
    for (n, t, s) in [
        (2.8f64, 1.0 / 60.0, 400.0),
        (1.4, 1.0 / 8.0, 3200.0),
        (11.0, 1.0 / 1000.0, 50.0),
    ] {
        let l_max = 78.0 / (s * 0.65) * n * n / t;
        let c = cam(n as f32, t as f32, s as f32);
        close_rel(c.saturation_luminance() as f64, l_max, 1e-5, "L_max");
        close_rel(c.exposure() as f64, 1.0 / l_max, 1e-5, "exposure");
        close_rel(
            exposure_from_ev100(c.ev100()) as f64,
            1.0 / l_max,
            1e-5,
            "exposure_from_ev100",
        );
    }
    // One stop more EV halves the exposure.
    close_rel(
        exposure_from_ev100(5.0) as f64,
        2.0 * exposure_from_ev100(6.0) as f64,
        1e-6,
        "stop",
    );
}

/// The identity tested: a reflected-light meter sets EV100 = log2(L_avg · 100 / K),
/// so 2^EV100 = L_avg · 100 / K and
///     exposure · L_avg = L_avg / (1.2 · 2^EV100) = K / (1.2 · 100) = 12.5 / 120 = 0.10417
/// for every scene: metering puts the average at ~10 % of sensor saturation.
#[test]
fn metering_round_trip() {
    let target = 12.5 / 120.0;
    close(target, 0.10416666666666667, 1e-15, "K / 120");
    assert_eq!(METER_CALIBRATION_K, 12.5);
    for l in [1e-3f32, 0.125, 1.0, 100.0, 3200.0, 1e5, 1.6e9] {
        let ev = ev100_from_average_luminance(l).unwrap();
        close(ev as f64, (l as f64 * 100.0 / 12.5).log2(), 1e-5, "EV100 of L_avg");
        close_rel(
            exposure_from_ev100(ev) as f64 * l as f64,
            target,
            1e-5,
            "exposure · L_avg",
        );
        // A real camera at that EV100 (ISO 100, f/4, t = N²/2^EV) meters the same.
        let t = 16.0 / (ev as f64).exp2();
        let c = cam(4.0, t as f32, 100.0);
        close(c.ev100() as f64, ev as f64, 1e-4, "camera at metered EV");
        close_rel(c.exposure() as f64 * l as f64, target, 1e-4, "camera exposure · L_avg");
    }
    // EV 0 at ISO 100 is the scene of 0.125 cd/m² (= K / 100).
    close(
        ev100_from_average_luminance(0.125).unwrap() as f64,
        0.0,
        1e-7,
        "EV 0 scene",
    );
    // The sunny-16 camera meters an average of 25600 · 12.5 / 100 = 3200 cd/m².
    close(
        ev100_from_average_luminance(3200.0).unwrap() as f64,
        cam(16.0, 0.01, 100.0).ev100() as f64,
        1e-5,
        "sunny 16 meter",
    );
}

#[test]
fn bad_inputs_are_named() {
    let err = |r: Result<PhysicalCamera, String>| r.unwrap_err();
    assert!(err(PhysicalCamera::new(0.0, 0.01, 100.0)).contains("aperture"));
    assert!(err(PhysicalCamera::new(-2.8, 0.01, 100.0)).contains("aperture"));
    assert!(err(PhysicalCamera::new(f32::NAN, 0.01, 100.0)).contains("aperture"));
    assert!(err(PhysicalCamera::new(2.8, 0.0, 100.0)).contains("shutter"));
    assert!(err(PhysicalCamera::new(2.8, f32::INFINITY, 100.0)).contains("shutter"));
    assert!(err(PhysicalCamera::new(2.8, 0.01, -100.0)).contains("ISO"));
    assert!(err(PhysicalCamera::new(2.8, 0.01, f32::NAN)).contains("ISO"));
    let msg = err(PhysicalCamera::new(2.8, -0.5, 100.0));
    assert!(msg.contains("> 0") && msg.contains("-0.5"), "{msg}");
    assert!(PhysicalCamera {
        aperture: 2.8,
        shutter_s: 0.01,
        iso: 0.0
    }
    .validate()
    .is_err());
    assert!(PhysicalCamera::default().validate().is_ok());
    for l in [0.0, -1.0, f32::NAN, f32::INFINITY] {
        assert!(
            ev100_from_average_luminance(l)
                .unwrap_err()
                .contains("average luminance"),
            "{l}"
        );
    }
    assert!(Exposure::manual(f32::NAN).unwrap_err().contains("exposure"));
    assert!(Exposure::manual(f32::INFINITY).is_err());
    assert!(Exposure::physical(PhysicalCamera::default(), f32::NAN)
        .unwrap_err()
        .contains("compensation"));
    let bad_cam = PhysicalCamera {
        aperture: 0.0,
        shutter_s: 0.01,
        iso: 100.0,
    };
    assert!(Exposure::physical(bad_cam, 0.0).unwrap_err().contains("aperture"));
    assert!(Exposure::Physical {
        camera: bad_cam,
        compensation: 0.0
    }
    .validate()
    .is_err());
    assert!(Exposure::Manual { ev: f32::NAN }.validate().is_err());
    assert!(Exposure::default().validate().is_ok());
}

#[test]
fn exposure_modes_scale() {
    close(Exposure::default().scale() as f64, 1.0, 0.0, "manual 0");
    close(Exposure::manual(3.0).unwrap().scale() as f64, 8.0, 1e-6, "manual +3");
    close(
        Exposure::manual(-1.0).unwrap().radiance_scale() as f64,
        0.5,
        1e-7,
        "manual -1 on pixels",
    );
    let c = cam(16.0, 0.01, 100.0);
    let e0 = Exposure::physical(c, 0.0).unwrap();
    close_rel(
        e0.scale() as f64,
        c.exposure() as f64,
        1e-7,
        "physical, no compensation",
    );
    let e1 = Exposure::physical(c, 1.0).unwrap();
    close_rel(e1.scale() as f64, 2.0 * c.exposure() as f64, 1e-6, "+1 stop doubles");
    let em = Exposure::physical(c, -2.5).unwrap();
    close_rel(
        em.scale() as f64,
        c.exposure() as f64 * (-2.5f64).exp2(),
        1e-6,
        "-2.5 stops",
    );
    // On lumo's radiometric pixels the physical factor carries 683 lm/W.
    assert_eq!(LUMINOUS_EFFICACY, 683.0);
    close_rel(
        e1.radiance_scale() as f64,
        683.0 * e1.scale() as f64,
        1e-6,
        "radiance scale",
    );
    // A grey radiance whose luminance is exactly L_max reaches a signal of 1.
    let l_max = c.saturation_luminance();
    let radiance = Vec3::splat(l_max / 683.0); // W/(m²·sr) per channel; Y(grey) = grey
    let signal = radiance * e0.radiance_scale();
    close_rel(signal.x as f64, 1.0, 1e-5, "L_max -> 1");
}

// ---------------------------------------------------------------------------
// Tone mappers
// ---------------------------------------------------------------------------

fn grey(t: Tonemap, x: f32) -> f32 {
    t.apply(Vec3::splat(x)).x
}

/// Reinhard et al. 2002, eq. 3: L/(1 + L).
#[test]
fn reinhard_reference_values() {
    for (x, y) in [
        (0.0f64, 0.0f64),
        (0.18, 0.15254237288135594),
        (1.0, 0.5),
        (10.0, 0.9090909090909091),
    ] {
        close(
            grey(Tonemap::Reinhard, x as f32) as f64,
            y,
            1e-6,
            &format!("Reinhard {x}"),
        );
        close(y, x / (1.0 + x), 1e-15, "literal");
    }
}

/// Narkowicz 2015: x(2.51x + 0.03) / (x(2.43x + 0.59) + 0.14), clamped.
#[test]
fn aces_fit_reference_values() {
    let f = |x: f64| (x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14);
    // By hand: 0.18 -> 0.0867240/0.3249332 = 0.26690, 1 -> 2.54/3.16 = 0.80380,
    // 10 -> 251.3/249.04 = 1.00907 (clipped to 1).
    for (x, y) in [
        (0.0f64, 0.0f64),
        (0.18, 0.2668989203894968),
        (0.5, 0.6163069544364508),
        (1.0, 0.8037974683544302),
    ] {
        close(aces_fit(x as f32) as f64, y, 1e-6, &format!("ACES {x}"));
        close(y, f(x), 1e-15, "literal");
    }
    close(f(10.0), 1.00907484741407, 1e-12, "ACES 10 unclipped");
    assert_eq!(aces_fit(10.0), 1.0);
    // Past f32's x² overflow (x ≳ 1.8e19) and at ∞ the clamp still gives 1, not NaN.
    assert_eq!(aces_fit(1e30), 1.0);
    assert_eq!(aces_fit(f32::INFINITY), 1.0);
    assert_eq!(grey(Tonemap::Aces, 10.0), 1.0);
}

/// The Khronos PBR Neutral specification (KhronosGroup/ToneMapping,
/// PBR_Neutral/README.md), written from its equations: F90 = 0.04,
/// Ks = 0.8 − F90, Kd = 0.15, f the toe offset, p the peak, p_n the new peak,
/// g = 1/(Kd(p − p_n) + 1), c_out = (c − f)(p_n/p)g + p_n(1 − g) above Ks.
fn pbr_neutral_spec(c: [f64; 3]) -> [f64; 3] {
    let (f90, ks, kd) = (0.04, 0.8 - 0.04, 0.15);
    let x = c[0].min(c[1]).min(c[2]);
    let f = if x <= 2.0 * f90 { x - x * x / (4.0 * f90) } else { f90 };
    let d = c.map(|v| v - f);
    let p = d[0].max(d[1]).max(d[2]);
    if p <= ks {
        return d;
    }
    let pn = 1.0 - (1.0 - ks) * (1.0 - ks) / (p + 1.0 - 2.0 * ks);
    let g = 1.0 / (kd * (p - pn) + 1.0);
    d.map(|v| v * pn / p * g + pn * (1.0 - g))
}

#[test]
fn pbr_neutral_reference_values() {
    // The spec's guarantee: c_out = c_in − 0.04 for every channel in [0.08, 0.8].
    for c in [
        [0.5, 0.3, 0.2],
        [0.08, 0.08, 0.08],
        [0.8, 0.08, 0.4],
        [0.18, 0.18, 0.18],
    ] {
        let out = pbr_neutral(Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32));
        for (k, o) in out.to_array().into_iter().enumerate() {
            close(o as f64, c[k] - 0.04, 1e-6, &format!("identity band {c:?}"));
        }
    }
    // Hand-computed: toe, grey 0.04 -> f = 0.04 − 0.04²/0.16 = 0.03 -> 0.01;
    // grey 1 -> p = 0.96, p_n = 1 − 0.0576/0.44 = 0.8690909;
    // grey 10 -> p = 9.96, p_n = 1 − 0.0576/9.44 = 0.9938983.
    for (x, y) in [
        (0.0f32, 0.0f64),
        (0.04, 0.01),
        (1.0, 1.0 - 0.0576 / 0.44),
        (10.0, 1.0 - 0.0576 / 9.44),
    ] {
        close(
            grey(Tonemap::PbrNeutral, x) as f64,
            y,
            1e-6,
            &format!("PBR Neutral grey {x}"),
        );
    }
    close(1.0 - 0.0576 / 0.44, 0.8690909090909091, 1e-12, "literal");
    // Colours across both branches, against the spec's equations.
    let colours = [
        [2.0, 0.5, 0.1],
        [0.9, 0.2, 0.05],
        [5.0, 5.0, 0.0],
        [0.02, 0.3, 1.5],
        [100.0, 20.0, 1.0],
        [0.7, 0.75, 0.01],
    ];
    for c in colours {
        let want = pbr_neutral_spec(c);
        let got = Tonemap::PbrNeutral.apply(Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32));
        for k in 0..3 {
            close(got[k] as f64, want[k], 2e-6, &format!("PBR Neutral {c:?}"));
        }
        // No hue shift: the output's chroma vector (minus its mean) is a
        // non-negative multiple of the input's.
        let mean = |v: [f64; 3]| (v[0] + v[1] + v[2]) / 3.0;
        let (mi, mo) = (mean(c), mean(want));
        let a = c.map(|v| v - mi);
        let b = want.map(|v| v - mo);
        let cross = [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ];
        let dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        assert!(cross.iter().all(|v| v.abs() < 1e-9) && dot >= 0.0, "hue shift at {c:?}");
    }
    // The asymptote is 1.
    assert!(grey(Tonemap::PbrNeutral, 1e6) > 0.99999);
}

// --- AgX, re-implemented from three.js's AgXToneMapping in f64 -------------

/// GLSL-style column-major 3×3 (`cols[j]` is column j), as three.js writes it.
type Cols = [[f64; 3]; 3];

fn mul(m: &Cols, v: [f64; 3]) -> [f64; 3] {
    let mut out = [0.0; 3];
    for (j, col) in m.iter().enumerate() {
        for i in 0..3 {
            out[i] += col[i] * v[j];
        }
    }
    out
}

/// Gauss–Jordan inverse (a different method from the library's cofactors).
fn invert(m: &Cols) -> Cols {
    // Work row-major: a[i][j] = m[j][i].
    let mut a = [[0.0f64; 6]; 3];
    for i in 0..3 {
        for j in 0..3 {
            a[i][j] = m[j][i];
        }
        a[i][3 + i] = 1.0;
    }
    for c in 0..3 {
        let p = (c..3).max_by(|&x, &y| a[x][c].abs().total_cmp(&a[y][c].abs())).unwrap();
        a.swap(c, p);
        let piv = a[c][c];
        for v in a[c].iter_mut() {
            *v /= piv;
        }
        for r in 0..3 {
            if r != c {
                let k = a[r][c];
                let row_c = a[c];
                for (v, w) in a[r].iter_mut().zip(row_c) {
                    *v -= k * w;
                }
            }
        }
    }
    let mut out = [[0.0; 3]; 3];
    for (i, row) in a.iter().enumerate() {
        for j in 0..3 {
            out[j][i] = row[3 + j];
        }
    }
    out
}

fn agx_reference(c: [f64; 3]) -> [f64; 3] {
    // three.js: LINEAR_REC2020_TO_LINEAR_SRGB = transpose(mat3(rows...)), so
    // its columns are these (BT.2407 rows, read as columns of the transpose).
    let rec2020_to_srgb: Cols = [
        [1.6605, -0.1246, -0.0182],
        [-0.5876, 1.1329, -0.1006],
        [-0.0728, -0.0083, 1.1187],
    ];
    let srgb_to_rec2020 = invert(&rec2020_to_srgb);
    let inset: Cols = [
        [0.856627153315983, 0.137318972929847, 0.11189821299995],
        [0.0951212405381588, 0.761241990602591, 0.0767994186031903],
        [0.0482516061458583, 0.101439036467562, 0.811302368396859],
    ];
    let outset_inv: Cols = [
        [0.899796955911611, 0.11142098895748, 0.11142098895748],
        [0.0871996192028351, 0.875575586156966, 0.0871996192028349],
        [0.013003424885555, 0.0130034248855548, 0.801379391839686],
    ];
    let outset = invert(&outset_inv);
    let (min_ev, max_ev) = (-12.47393, 4.026069);
    let poly = |x: f64| {
        15.5 * x.powi(6) - 40.14 * x.powi(5) + 31.96 * x.powi(4) - 6.868 * x.powi(3) + 0.4298 * x * x + 0.1191 * x
            - 0.00232
    };
    let v = mul(&srgb_to_rec2020, c).map(|x| x.max(0.0));
    let v = mul(&inset, v).map(|x| ((x.max(1e-10).log2() - min_ev) / (max_ev - min_ev)).clamp(0.0, 1.0));
    let v = v.map(poly);
    let v = mul(&outset, v).map(|x| x.max(0.0).powf(2.2));
    mul(&rec2020_to_srgb, v).map(|x| x.clamp(0.0, 1.0))
}

#[test]
fn agx_matches_the_reference_formula() {
    let inputs = [
        [0.0, 0.0, 0.0],
        [0.001, 0.001, 0.001],
        [0.01, 0.01, 0.01],
        [0.18, 0.18, 0.18],
        [1.0, 1.0, 1.0],
        [10.0, 10.0, 10.0],
        [100.0, 100.0, 100.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.8, 0.2, 0.05],
        [0.1, 0.5, 2.0],
        [5.0, 3.0, 0.2],
        [0.02, 0.3, 0.04],
        [50.0, 1.0, 1.0],
    ];
    for c in inputs {
        let want = agx_reference(c);
        let got = Tonemap::Agx.apply(Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32));
        for k in 0..3 {
            close(got[k] as f64, want[k], 1e-4, &format!("AgX {c:?} channel {k}"));
        }
    }
}

/// Published anchor: AgX's sigmoid passes through middle grey's pivot — the
/// log2 window −10 … +6.5 stops around 0.18 puts 0.18 at x = 10/16.5 = 20/33,
/// and the exact (LUT-free) AgX base sigmoid is 1/2 there (bWFuanVzYWth/AgX,
/// analytic form of Sobotka's curve). Wrensch's polynomial, used by three.js
/// and here, gives 0.49673 (within its fit error), so AgX maps linear 0.18 to
/// display-linear 0.49673^2.2 = 0.21452 (0.4967 after a 2.2 encode): grey
/// stays grey.
#[test]
fn agx_middle_grey() {
    let x = 20.0f32 / 33.0;
    close(
        ((0.18f64.log2() - -12.47393) / 16.499999) - 20.0 / 33.0,
        0.0,
        1e-6,
        "0.18 sits at 20/33",
    );
    close(
        agx_contrast(x) as f64,
        0.5,
        0.005,
        "sigmoid at the pivot (exact AgX: 1/2)",
    );
    close(agx_contrast(x) as f64, 0.4967306399822298, 1e-6, "polynomial at 20/33");
    let out = Tonemap::Agx.apply(Vec3::splat(0.18));
    for k in 0..3 {
        close(out[k] as f64, 0.4967306399822298f64.powf(2.2), 2e-4, "AgX(0.18)");
        close((out[k] as f64).powf(1.0 / 2.2), 0.5, 0.005, "AgX(0.18) encoded");
    }
    // The top of the window: poly(1) = 0.99858 -> 0.99688 and no further.
    let top = 0.99858f64.powf(2.2);
    close(grey(Tonemap::Agx, 17.0) as f64, top, 2e-4, "AgX at +6.5 stops");
    close(grey(Tonemap::Agx, 1e6) as f64, top, 2e-4, "AgX far above");
    // The unclamped function agrees with the clamped one inside [0, 1].
    assert!((agx(Vec3::splat(0.18)) - out).abs().max_element() < 1e-7);
}

// --- Properties shared by every curve --------------------------------------

#[test]
fn every_curve_black_monotone_bounded() {
    for t in Tonemap::ALL {
        assert_eq!(t.apply(Vec3::ZERO), Vec3::ZERO, "{t:?}: black must map to 0");
        assert_eq!(t.apply(Vec3::splat(-3.0)), Vec3::ZERO, "{t:?}: negatives clip to black");
        // Grey ramp, log-spaced 1e-5 … 1e5.
        let mut prev = 0.0f32;
        for i in 0..=1000 {
            let x = 10f32.powf(-5.0 + i as f32 * 0.01);
            let y = grey(t, x);
            assert!((0.0..=1.0).contains(&y), "{t:?}: {x} -> {y}");
            assert!(y >= prev - 1e-6, "{t:?} not monotone at {x}: {prev} -> {y}");
            prev = y;
        }
        // Exposure ramps of coloured inputs: every channel bounded, luminance monotone.
        for c in [
            Vec3::new(1.0, 0.2, 0.05),
            Vec3::new(0.1, 0.4, 1.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(3.0, 3.0, 0.1),
        ] {
            let mut prev = 0.0f32;
            for i in 0..=800 {
                let k = 2f32.powf(-16.0 + i as f32 * 0.04);
                let out = t.apply(c * k);
                assert!(
                    out.cmpge(Vec3::ZERO).all() && out.cmple(Vec3::ONE).all(),
                    "{t:?}: {c} x{k} -> {out}"
                );
                let y = lumo_core::color::luminance(out);
                assert!(
                    y >= prev - 1e-5,
                    "{t:?}: luminance not monotone along {c} at x{k}: {prev} -> {y}"
                );
                prev = y;
            }
        }
        // Huge and non-finite-adjacent inputs stay bounded.
        let out = t.apply(Vec3::new(1e30, 1e-30, 3e5));
        assert!(
            out.is_finite() && out.cmpge(Vec3::ZERO).all() && out.cmple(Vec3::ONE).all(),
            "{t:?}: {out}"
        );
    }
}

#[test]
fn tone_map_names_parse() {
    assert_eq!("agx".parse::<Tonemap>(), Ok(Tonemap::Agx));
    for t in Tonemap::ALL {
        assert_eq!(t.name().parse::<Tonemap>(), Ok(t));
    }
    let err = "filmic".parse::<Tonemap>().unwrap_err();
    assert!(err.contains("filmic") && err.contains("agx"), "{err}");
}
