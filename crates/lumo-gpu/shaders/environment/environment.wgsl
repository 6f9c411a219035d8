// environment/environment.wgsl: twin of lumo-core/src/environment/mod.rs.
// Rotation about +Y by the environment's angle (cos_rot, sin_rot), and the
// filtered-importance-sampling level of detail.

// World direction → environment direction: R_y(−rotation)·d.
fn environment_to_env(d: vec3<f32>, cos_rot: f32, sin_rot: f32) -> vec3<f32> {
    return vec3<f32>(cos_rot * d.x - sin_rot * d.z, d.y, sin_rot * d.x + cos_rot * d.z);
}

// Environment direction → world direction: R_y(rotation)·d.
fn environment_to_world(d: vec3<f32>, cos_rot: f32, sin_rot: f32) -> vec3<f32> {
    return vec3<f32>(cos_rot * d.x + sin_rot * d.z, d.y, -sin_rot * d.x + cos_rot * d.z);
}

// Level of detail for a sample of solid-angle density `pdf` among `n`
// (Křivánek & Colbert 2008, eq. 13, with their +1 bias):
// lod = ½ log₂(Ω_s/Ω_p) + 1 = 1 − ½ log₂(n · pdf · Ω_p), Ω_p = `omega_p` the
// level-0 cube texel's solid angle.
fn environment_filtered_lod(pdf: f32, n: u32, omega_p: f32) -> f32 {
    if pdf <= 0.0 || n == 0u {
        return 0.0;
    }
    return max(1.0 - 0.5 * math_log2_fast(f32(n) * pdf * omega_p), 0.0);
}
