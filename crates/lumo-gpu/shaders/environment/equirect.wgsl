// environment/equirect.wgsl: twin of lumo-core/src/environment/equirect.rs.
// +Y up, right-handed: u = 0.5 + atan2(d.x, −d.z)/(2π), v = acos(d.y)/π,
// v = 0 the top row; (u, v) = (½, ½) is −Z.

// Direction → (u, v) in [0, 1]² (the fast atan2/acos, as the CPU path).
fn environment_dir_to_uv(d: vec3<f32>) -> vec2<f32> {
    let u = 0.5 + math_atan2_fast(d.x, -d.z) / TAU;
    let v = math_acos_fast(d.y) / PI;
    return vec2<f32>(u, v);
}

// (u, v) → unit direction, the inverse of environment_dir_to_uv.
fn environment_uv_to_dir(uv: vec2<f32>) -> vec3<f32> {
    let phi = (uv.x - 0.5) * TAU;
    let theta = uv.y * PI;
    let s = sin(theta);
    return vec3<f32>(s * sin(phi), cos(theta), -s * cos(phi));
}
