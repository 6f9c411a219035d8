// color.wgsl: twin of lumo-core/src/color.rs. Linear Rec.709 RGB throughout;
// the exact piecewise sRGB transfer function (IEC 61966-2-1) only at the end.

// Relative luminance Y of a linear Rec.709 colour.
fn color_luminance(c: vec3<f32>) -> f32 {
    return dot(c, LUMINANCE_WEIGHTS);
}

// sRGB encode of one linear channel: 12.92·x below 0.0031308, else
// 1.055·x^(1/2.4) − 0.055. Input clamped to [0, 1].
fn color_srgb_encode(linear: f32) -> f32 {
    let x = clamp(linear, 0.0, 1.0);
    if x <= 0.0031308f {
        return 12.92 * x;
    }
    return 1.055 * pow(x, 1.0 / 2.4) - 0.055;
}

// sRGB decode, the exact inverse of color_srgb_encode (threshold 0.04045).
fn color_srgb_decode(encoded: f32) -> f32 {
    let x = clamp(encoded, 0.0, 1.0);
    if x <= 0.04045f {
        return x / 12.92;
    }
    return pow((x + 0.055) / 1.055, 2.4);
}
