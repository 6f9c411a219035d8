// math.wgsl: twin of lumo-core/src/math.rs (small numeric kernels), plus the
// few std f32 functions WGSL lacks (copysign, ln_1p, powi(5)), each written so
// that it agrees with Rust's to a few ulps (tests/parity.rs holds them).

// f32::copysign: the magnitude of x with the sign bit of s.
fn math_copysign(x: f32, s: f32) -> f32 {
    return bitcast<f32>((bitcast<u32>(x) & 0x7fffffffu) | (bitcast<u32>(s) & 0x80000000u));
}

// f32::is_sign_negative (true for −0.0 too).
fn math_is_sign_negative(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x80000000u) != 0u;
}

// f32::NEG_INFINITY. WGSL's constant expressions reject infinities, and
// Chrome's compiler (Tint) evaluates bitcast<f32>(0xff800000u) as one and
// refuses the shader: the bits come from a variable, so the value is made
// at run time.
fn math_neg_infinity() -> f32 {
    var bits = 0xff800000u;
    return bitcast<f32>(bits);
}

// f32::powi(x, 5) as LLVM expands it: x · (x²)².
fn math_pow5(x: f32) -> f32 {
    let x2 = x * x;
    return x * (x2 * x2);
}

// f32::ln_1p for x > −1. log(1 + x) would lose the low bits of a small x when
// 1 + x rounds (the near-mirror Blinn-Phong lobe needs them), so small |x|
// uses ln(1 + x) = 2 atanh(z) = 2 (z + z³/3 + z⁵/5 + …), z = x/(2 + x):
// |z| < 1/7 for |x| < 1/4, and the terms past z¹³ are below 1e-13 relative.
fn math_ln_1p(x: f32) -> f32 {
    if abs(x) < 0.25 {
        let z = x / (2.0 + x);
        let z2 = z * z;
        let s = 1.0 + z2 * (1.0 / 3.0 + z2 * (0.2 + z2 * (1.0 / 7.0 + z2 * (1.0 / 9.0 + z2 * (1.0 / 11.0 + z2 * (1.0 / 13.0))))));
        return 2.0 * z * s;
    }
    return log(1.0 + x);
}

// f32::powf(x, y) for x >= 0, accurate where WGSL's pow (exp2(y log2 x),
// whose log2 has an absolute error bound near x = 1) is not: large y with x
// near 1, as (n·h)^n of a near-mirror Blinn-Phong lobe. x − 1 is exact for
// x in [½, 2] (Sterbenz), so ln x = ln_1p(x − 1) keeps its relative accuracy.
fn math_powf(x: f32, y: f32) -> f32 {
    if y == 0.0 {
        return 1.0;
    }
    if abs(x - 1.0) <= 0.5 {
        return exp(y * math_ln_1p(x - 1.0));
    }
    return exp(y * log(x));
}

// floor for finite values of moderate size (|x| < 2²³): truncate, step down
// for negatives (the Rust twin avoids a libm call; the same rule here keeps
// the two bit-identical).
fn math_floor_fast(x: f32) -> f32 {
    let t = f32(i32(x));
    if t > x {
        return t - 1.0;
    }
    return t;
}

// atan on [−1, 1]: odd minimax polynomial of degree 11, max error 1.0e-5 rad.
fn math_atan_unit(x: f32) -> f32 {
    let x2 = x * x;
    return x * (0.99997726f
        + x2 * (-0.33262347f + x2 * (0.19354346f + x2 * (-0.11643287f + x2 * (0.05265332f + x2 * -0.0117212f)))));
}

// atan2(y, x) to 1e-5 rad with f32::atan2's quadrant conventions
// (atan2(±0, +0) = ±0, atan2(±0, −0) = ±π).
fn math_atan2_fast(y: f32, x: f32) -> f32 {
    let ax = abs(x);
    let ay = abs(y);
    if ax == 0.0 && ay == 0.0 {
        if math_is_sign_negative(x) {
            return math_copysign(PI, y);
        }
        return math_copysign(0.0, y);
    }
    var r: f32;
    if ay <= ax {
        r = math_atan_unit(ay / ax);
    } else {
        r = FRAC_PI_2 - math_atan_unit(ax / ay);
    }
    if x < 0.0 {
        r = PI - r;
    }
    return math_copysign(r, y);
}

// acos(x) for x in [−1, 1] as atan2(√(1 − x²), x), to 1e-5 rad.
fn math_acos_fast(x: f32) -> f32 {
    let c = clamp(x, -1.0, 1.0);
    return math_atan2_fast(sqrt(max(1.0 - c * c, 0.0)), c);
}

// log₂(x) for finite x > 0 to 2e-4: the exponent bits plus a least-squares
// quartic for log₂(1 + t) on the mantissa t ∈ [0, 1); −∞ for x <= 0 or NaN.
fn math_log2_fast(x: f32) -> f32 {
    if !(x > 0.0) {
        return math_neg_infinity();
    }
    let bits = bitcast<u32>(x);
    let e = i32((bits >> 23u) & 0xffu) - 127;
    let m = bitcast<f32>((bits & 0x007fffffu) | 0x3f800000u); // [1, 2)
    let t = m - 1.0;
    let p = t * (1.4385476f + t * (-0.6780875f + t * (0.3236423f + t * -0.0842923f)));
    return f32(e) + p;
}

// The four texels and weights of a bilinear lookup in a W×H lat-long grid,
// texel (x, y) at ((x + ½)/W, (y + ½)/H), u wrapping and v clamped: twin
// of math::BilinearTaps::wrap_u. `index` holds the row-major indices of
// (x0, y0), (x1, y0), (x0, y1), (x1, y1); `t` the weights (tx, ty).
struct BilinearTaps {
    index: vec4<u32>,
    t: vec2<f32>,
}

fn math_bilinear_taps_wrap_u(u: f32, v: f32, w: u32, h: u32) -> BilinearTaps {
    let fx = u * f32(w) - 0.5;
    let fy = clamp(v * f32(h) - 0.5, 0.0, f32(h - 1u));
    let x0 = math_floor_fast(fx);
    let y0 = math_floor_fast(fy);
    let xi = i32(x0);
    var xi0: u32;
    if xi < 0 {
        xi0 = u32(((xi % i32(w)) + i32(w)) % i32(w));
    } else {
        xi0 = u32(xi) % w;
    }
    let xi1 = select(xi0 + 1u, 0u, xi0 + 1u == w);
    let yi0 = u32(y0);
    let yi1 = min(yi0 + 1u, h - 1u);
    return BilinearTaps(
        vec4<u32>(yi0 * w + xi0, yi0 * w + xi1, yi1 * w + xi0, yi1 * w + xi1),
        vec2<f32>(fx - x0, fy - y0),
    );
}

// BilinearTaps::blend: (a, b, c, d) the texels at `index`.
fn math_bilinear_blend(t: BilinearTaps, a: vec3<f32>, b: vec3<f32>, c: vec3<f32>, d: vec3<f32>) -> vec3<f32> {
    let top = a + (b - a) * t.t.x;
    let bottom = c + (d - c) * t.t.x;
    return top + (bottom - top) * t.t.y;
}
