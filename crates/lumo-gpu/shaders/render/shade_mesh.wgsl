// render/shade_mesh.wgsl: the shading pipeline's triangle meshes (glTF
// models), composed after render/shade.wgsl and render/shade_reference.wgsl,
// whose Globals, bindings and estimators it uses. The twin of lumo-cpu's
// shade.rs for a mesh hit and of its trace.rs visibility rules:
//
// - rasterised with the spheres' depth pre-pass and one shading per covered
//   pixel; perspective-correct interpolation of the vertex attributes at
//   the pixel's (jittered) sample is the barycentric interpolation at the
//   camera ray's hit, what lumo-cpu computes;
// - a single-sided surface seen from behind is not there (glTF back-face
//   culling, decided in the fragment stage by the winding, so mirrored
//   transforms need no special case); alphaMode MASK is a hole below the
//   cutoff, BLEND a surface present with probability α (stochastic
//   transparency: a hash of the pixel, the frame and the fragment's depth,
//   so pre-pass and shading decide alike and progressive frames average
//   to α); alpha is read at level 0, as lumo-cpu's tracer does;
// - textures at the footprint's level of detail: the distance × the
//   pixel's angle / |n_g·v| × √(uv area / world area) of the triangle, the
//   last from the screen-space derivatives of uv and position (the ratio of
//   an affine map's Jacobians), lumo-cpu's formula; the reference reads
//   level 0;
// - the estimators as lumo-cpu's pixel.rs applies them: occlusion scales
//   the environment's terms of mc and prefiltered, emission adds; the
//   reference adds emission to its (sphere-)visibility-traced estimate.

// One glTF material record per scene material (host:
// lumo_gpu::material_textures::GpuMaterialTextures).
@group(0) @binding(SHADE_BINDING_MATERIAL_TEXTURES) var<storage, read> material_textures: array<MaterialTextures>;

struct MeshOut {
    // Invariant, as SphereOut's: the pre-pass and the shading pass compute
    // the same depth bit for bit.
    @builtin(position) @invariant clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv0: vec2<f32>,
    @location(3) uv1: vec2<f32>,
    @location(4) tangent: vec3<f32>,
    // The bitangent sign of the triangle's first vertex (0: the mesh has no
    // tangents), as TriangleMesh::surface takes it.
    @location(5) @interpolate(flat) tangent_w: f32,
    @location(6) @interpolate(flat) material: u32,
}

@vertex
fn mesh_vs(
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv0: vec2<f32>,
    @location(3) uv1: vec2<f32>,
    @location(4) tangent: vec4<f32>,
    @location(5) material: u32,
) -> MeshOut {
    var clip = globals.view_proj * vec4<f32>(position, 1.0);
    // The frame's jitter, as sphere_vs applies it.
    clip.x -= globals.jitter.x * (2.0 / globals.camera.width) * clip.w;
    clip.y += globals.jitter.y * (2.0 / globals.camera.height) * clip.w;
    return MeshOut(clip, position, normal, uv0, uv1, tangent.xyz, tangent.w, material);
}

// Tracer::accept for the camera ray's hit: is the surface there?
fn shade_mesh_present(in: MeshOut, front: bool) -> bool {
    let m = material_textures[in.material];
    if m.double_sided == 0u && !front {
        return false;
    }
    if m.alpha_mode == ALPHA_MODE_OPAQUE {
        return true;
    }
    var alpha = m.alpha;
    if material_textures_has(m, MATERIAL_SLOT_BASE_COLOR) {
        let tc = TexCoords(in.uv0, in.uv1, vec2<f32>(0.0));
        alpha *= material_textures_slot_sample(m.slots[MATERIAL_SLOT_BASE_COLOR], tc).w;
    }
    if m.alpha_mode == ALPHA_MODE_MASK {
        return alpha >= m.alpha_cutoff;
    }
    // A new coin per frame: the seed changes per progressive frame, the
    // plan's sample index per frame of lumo-cpu's plan (whose seed stays).
    let px = vec2<u32>(in.clip.xy);
    let frame = sampling_pcg_hash(globals.seed ^ sampling_pcg_hash(globals.plan_index));
    let h = sampling_pcg_hash(px.x ^ sampling_pcg_hash(px.y ^ sampling_pcg_hash(frame ^ bitcast<u32>(in.clip.z))));
    return sampling_u32_to_unit(h) < alpha;
}

@fragment
fn mesh_depth_fs(in: MeshOut, @builtin(front_facing) front: bool) {
    if !shade_mesh_present(in, front) {
        discard;
    }
}

@fragment
fn mesh_fs(in: MeshOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    // Derivatives first, in uniform control flow.
    let dp = cross(dpdx(in.world), dpdy(in.world));
    let duv_x = dpdx(in.uv0);
    let duv_y = dpdy(in.uv0);
    if !shade_mesh_present(in, front) {
        discard;
    }
    let d = shade_ray_direction(in.clip.xy);
    let wo = -d;
    let p = in.world;
    // The geometric normal towards the viewer, and the shading normal on
    // the viewer's side of a back face (shade.rs's flip).
    var ng = normalize(dp);
    if dot(ng, wo) < 0.0 {
        ng = -ng;
    }
    let flip = select(1.0, -1.0, !front);
    var n = in.normal;
    if dot(n, n) > 0.0 {
        n = normalize(n) * flip;
    } else {
        n = ng;
    }
    // The footprint (lumo-cpu pixel.rs, shade.rs); the reference reads level 0.
    var rho = 0.0;
    if globals.estimator != ESTIMATOR_REFERENCE {
        let pixel_angle = 2.0 * globals.camera.tan_half_v / globals.camera.height;
        let world_area = length(dp);
        var ratio = 0.0;
        if world_area > 0.0 {
            ratio = abs(duv_x.x * duv_y.y - duv_x.y * duv_y.x) / world_area;
        }
        let cos = max(abs(dot(ng, wo)), 1e-3);
        rho = length(p - globals.cam_pos) * pixel_angle / cos * sqrt(ratio);
    }
    let tc = TexCoords(in.uv0, in.uv1, vec2<f32>(rho));
    var tp = material_at_textured(materials[in.material], material_textures[in.material], tc);
    let has_tangent = in.tangent_w != 0.0;
    var t = vec4<f32>(1.0, 0.0, 0.0, select(1.0, -1.0, in.tangent_w < 0.0));
    if has_tangent && dot(in.tangent, in.tangent) > 0.0 {
        t = vec4<f32>(normalize(in.tangent), t.w);
    }
    let n_geometric_shading = n;
    if tp.has_normal && has_tangent {
        n = material_textures_perturb_normal(n, t, tp.normal_ts);
    }
    let sf = estimate_shading_frame(n, wo);
    // The coat's normal: its own map's, else the interpolated normal (a
    // base normal map does not bend the coat), in the shading frame.
    if tp.sp.clearcoat > 0.0 {
        var nc = n_geometric_shading;
        if tp.has_coat_normal && has_tangent {
            nc = material_textures_perturb_normal(n_geometric_shading, t, tp.coat_normal_ts);
        }
        if any(nc != n) {
            let l = sampling_frame_to_local(sf.frame, nc);
            if dot(l, l) > 0.0 {
                tp.sp.coat_normal = normalize(l);
            }
        }
    }
    let sp = tp.sp;
    let px = vec2<u32>(in.clip.xy);
    if globals.estimator == ESTIMATOR_REFERENCE {
        return vec4<f32>(shade_reference(sp, sf, px, p, ng) + shade_punctual_shadowed(sp, sf, p, ng) + tp.emission, 1.0);
    }
    var ibl: vec3<f32>;
    if globals.estimator == ESTIMATOR_PREFILTERED {
        ibl = shade_prefiltered(sp, sf, px);
    } else {
        ibl = shade_mc(sp, sf, px);
    }
    var c = ibl * tp.occlusion + tp.emission;
    for (var i = 0u; i < globals.light_count; i++) {
        c += estimate_punctual_one(lights[i], sp, sf, p);
    }
    return vec4<f32>(c, 1.0);
}
