// tonemap.wgsl: twin of lumo-core/src/tonemap.rs. Exposed linear radiance to
// display-linear [0, 1] (sRGB encoding follows, color_srgb_encode or the
// target's *Srgb format). `tonemap_apply` dispatches on the prelude's
// TONEMAP_* tags (lumo_gpu::types::tonemap_tag); the AgX matrices are
// prelude constants generated column by column from lumo-core's, as glam's
// Mat3 holds them (AGX_<NAME>_C0..C2).

// Narkowicz 2015, "ACES Filmic Tone Mapping Curve":
// (x(2.51x + 0.03)) / (x(2.43x + 0.59) + 0.14), clamped to [0, 1]. The
// rational exceeds 1 for every x above 7.24, so capping x at 1e4 changes
// nothing but keeps x² from overflowing to ∞/∞ = NaN.
fn tonemap_aces_fit(x_in: f32) -> f32 {
    let x = min(x_in, 1e4);
    return clamp((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
}

// Khronos PBR Neutral tone mapper (Khronos 3D Commerce, 2024 specification):
// identity minus a toe offset below START_COMPRESSION, then the peak channel
// compressed towards 1 and desaturated towards white.
fn tonemap_pbr_neutral(c_in: vec3<f32>) -> vec3<f32> {
    // The Rust twin's function-local constants, in the same f32 arithmetic.
    const START_COMPRESSION: f32 = 0.8f - 0.04f;
    const DESATURATION: f32 = 0.15f;
    let x = min(c_in.x, min(c_in.y, c_in.z));
    var offset = 0.04f;
    if x < 0.08 {
        offset = x - 6.25 * x * x;
    }
    let c = c_in - vec3<f32>(offset);
    let peak = max(c.x, max(c.y, c.z));
    if peak < START_COMPRESSION {
        return c;
    }
    let d = 1.0 - START_COMPRESSION;
    let new_peak = 1.0 - d * d / (peak + d - START_COMPRESSION);
    let cc = c * (new_peak / peak);
    let g = 1.0 - 1.0 / (DESATURATION * (peak - new_peak) + 1.0);
    return cc * (1.0 - g) + vec3<f32>(new_peak) * g;
}

// Wrensch's 6th-order polynomial fit of the AgX base sigmoid on the
// normalised log2 value x ∈ [0, 1] ("Minimal AgX Implementation", 2023);
// returns the display-encoded (power 2.2) value.
fn tonemap_agx_contrast(x: f32) -> f32 {
    let x2 = x * x;
    let x4 = x2 * x2;
    return 15.5 * x4 * x2 - 40.14 * x4 * x + 31.96 * x4 - 6.868 * x2 * x + 0.4298 * x2 + 0.1191 * x - 0.00232;
}

// One channel of AgX's curve: log2 between AGX_MIN_EV and AGX_MAX_EV
// normalised to [0, 1], then the sigmoid.
fn tonemap_agx_curve(x: f32) -> f32 {
    let range = AGX_MAX_EV - AGX_MIN_EV;
    return tonemap_agx_contrast(clamp((log2(x) - AGX_MIN_EV) / range, 0.0, 1.0));
}

// Troy Sobotka's AgX (Blender 4's Rec.2020 base, as three.js implements it),
// linear sRGB in → display-linear sRGB out, not clamped: Rec.709 → Rec.2020,
// clip negatives, inset, log2 window, sigmoid, outset, power 2.2,
// Rec.2020 → Rec.709.
fn tonemap_agx(c: vec3<f32>) -> vec3<f32> {
    let srgb_to_rec2020 = mat3x3<f32>(AGX_SRGB_TO_REC2020_C0, AGX_SRGB_TO_REC2020_C1, AGX_SRGB_TO_REC2020_C2);
    let rec2020_to_srgb = mat3x3<f32>(AGX_REC2020_TO_SRGB_C0, AGX_REC2020_TO_SRGB_C1, AGX_REC2020_TO_SRGB_C2);
    let inset = mat3x3<f32>(AGX_INSET_C0, AGX_INSET_C1, AGX_INSET_C2);
    let outset = mat3x3<f32>(AGX_OUTSET_C0, AGX_OUTSET_C1, AGX_OUTSET_C2);
    var v = max(srgb_to_rec2020 * c, vec3<f32>(0.0));
    v = max(inset * v, vec3<f32>(1e-10));
    v = vec3<f32>(tonemap_agx_curve(v.x), tonemap_agx_curve(v.y), tonemap_agx_curve(v.z));
    v = max(outset * v, vec3<f32>(0.0));
    v = pow(v, vec3<f32>(2.2));
    return rec2020_to_srgb * v;
}

// Tonemap::apply: exposed linear radiance (negatives clipped) to
// display-linear [0, 1] by the curve tagged `tonemap`.
fn tonemap_apply(tonemap: u32, c_in: vec3<f32>) -> vec3<f32> {
    let c = max(c_in, vec3<f32>(0.0));
    switch tonemap {
        case TONEMAP_CLAMP: {
            return min(c, vec3<f32>(1.0));
        }
        case TONEMAP_REINHARD: {
            // x / (1 + x) per channel (Reinhard et al. 2002, eq. 3).
            return c / (vec3<f32>(1.0) + c);
        }
        case TONEMAP_ACES: {
            return vec3<f32>(tonemap_aces_fit(c.x), tonemap_aces_fit(c.y), tonemap_aces_fit(c.z));
        }
        case TONEMAP_AGX: {
            return clamp(tonemap_agx(c), vec3<f32>(0.0), vec3<f32>(1.0));
        }
        // Tonemap's default curve, also for an unknown tag.
        case TONEMAP_PBR_NEUTRAL, default: {
            return clamp(tonemap_pbr_neutral(c), vec3<f32>(0.0), vec3<f32>(1.0));
        }
    }
}
