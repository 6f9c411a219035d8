// estimate/estimate.wgsl: twin of lumo-core/src/estimate/mod.rs. The shading
// frame at a hit and the clear coat's mirror term
//   L_o(v) = c F_c(n·v) L(r) + ∫ f(v, l) L(l)(n·l) dl,   r = reflect(v, n).

// Normal frame and the view direction in it (local, z = n).
struct ShadingFrame {
    frame: Frame,
    v: vec3<f32>,
}

// `n` unit normal, `wo` unit direction towards the viewer (world). A view
// below the horizon (interpolated normals) is pulled up to n·v = MIN_DOT.
fn estimate_shading_frame(n: vec3<f32>, wo: vec3<f32>) -> ShadingFrame {
    let frame = sampling_frame_new(n);
    var v = sampling_frame_to_local(frame, wo);
    if v.z < MIN_DOT {
        v.z = MIN_DOT;
        v = normalize(v);
    }
    return ShadingFrame(frame, v);
}

// World direction of the coat's mirror lookup: reflect(v, n).
fn estimate_coat_mirror_dir(sf: ShadingFrame) -> vec3<f32> {
    return sampling_frame_to_world(sf.frame, sampling_reflect(sf.v, vec3<f32>(0.0, 0.0, 1.0)));
}

// The coat's mirror term c F_c(n·v) L(r), `radiance` = L(estimate_coat_mirror_dir(sf)).
fn estimate_coat_mirror(sp: SurfacePoint, sf: ShadingFrame, radiance: vec3<f32>) -> vec3<f32> {
    if sp.clearcoat <= 0.0 {
        return vec3<f32>(0.0);
    }
    return radiance * material_coat_reflectance(sp, sf.v.z);
}
