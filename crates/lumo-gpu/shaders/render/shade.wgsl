// render/shade.wgsl: the renderer's shading pipeline (lumo_gpu::renderer),
// composed after the library (prelude + every module the estimators need)
// and before render/shade_reference.wgsl. Its uniforms, bindings and entry
// points; the estimators themselves are library modules.
//
// - Background: a full-screen triangle; each pixel's camera ray (through
//   the pixel centre + the frame's jitter), the environment at cube lod 0
//   (the reference's full-resolution equirect in the reference mode).
// - Spheres: instanced circumscribing meshes; per fragment the pixel's ray
//   against the true sphere (scene_sphere_intersect), then the estimator
//   `globals.estimator` selects: the lecture's mc estimator (N_d diffuse
//   + N_s specular Hammersley samples, per-pixel Cranley-Patterson
//   rotations of lumo-core's sampling dimensions; a rough coat's lobe
//   sampled with the specular points), the MIS reference, or the split
//   sum — plus lumo's mirror coat and the punctual lights. The
//   reference traces visibility against every sphere (shadow rays for
//   its samples, the coat's mirror and the lights: lumo-cpu's path tracer
//   at one bounce); the real-time modes shade without it.
//
// Every @binding and tag below is a prelude constant generated from Rust
// (lumo_gpu::bindings, lumo_gpu::types), never a literal.

struct Globals {
    view_proj: mat4x4<f32>,
    camera: CameraRays,
    cam_pos: vec3<f32>,
    cos_rot: f32,
    sin_rot: f32,
    intensity: f32,
    // Solid angle of a level-0 cube texel.
    omega_p: f32,
    // ESTIMATOR_MC, ESTIMATOR_REFERENCE or ESTIMATOR_PREFILTERED.
    estimator: u32,
    // mc: per-frame diffuse and specular samples.
    diffuse_samples: u32,
    specular_samples: u32,
    // reference: per-frame environment and BRDF samples.
    env_samples: u32,
    brdf_samples: u32,
    cosine: u32,
    filtered: u32,
    seed: u32,
    // Punctual lights in `lights` (the buffer holds at least one element).
    light_count: u32,
    // This frame's sub-pixel offset from the pixel centre, in pixels
    // (progressive accumulation: a new position each frame, box filter).
    jitter: vec2<f32>,
    // Weight of this frame in the running mean, 1/(k + 1) for frame k.
    acc_weight: f32,
    // Scale of the unit UV-sphere mesh that makes it circumscribe the
    // sphere (mesh::circumscribe_scale): every pixel the sphere covers is
    // rasterised, and the fragment shader decides coverage by ray.
    mesh_scale: f32,
    // Spheres in `spheres` (the reference mode's shadow rays).
    sphere_count: u32,
    // lumo-cpu's mc sample plan: this frame shades sample plan_index of
    // plan_count (0: the whole sets every frame).
    plan_index: u32,
    plan_count: u32,
    // A uniform struct member starts on 16 bytes.
    _pad0: u32,
    // The reference mode's equirect and importance tables in env_tables
    // (environment/importance.wgsl).
    env: EnvTables,
}

@group(0) @binding(SHADE_BINDING_GLOBALS) var<uniform> globals: Globals;
@group(0) @binding(SHADE_BINDING_ENV_CUBE) var env_cube: texture_cube<f32>;
@group(0) @binding(SHADE_BINDING_ENV_SAMPLER) var env_sampler: sampler;
@group(0) @binding(SHADE_BINDING_MATERIALS) var<storage, read> materials: array<SurfacePoint>;
@group(0) @binding(SHADE_BINDING_MASKS) var<storage, read> masks: array<MaterialMasks>;
// Image masks: per image a header (width, height as u32 bits) then its
// values row by row; MaterialMasks' *_param holds the header's index.
@group(0) @binding(SHADE_BINDING_MASK_TEXELS) var<storage, read> mask_texels: array<f32>;
// The scene's punctual lights (light.wgsl), host twin lumo_gpu::GpuLight.
@group(0) @binding(SHADE_BINDING_LIGHTS) var<storage, read> lights: array<Light>;
// The scene's spheres as (centre, radius), in scene order, for the
// reference mode's shadow rays (the buffer holds at least one element).
@group(0) @binding(SHADE_BINDING_SPHERES) var<storage, read> spheres: array<vec4<f32>>;
// The prefiltered mode's resources (estimate/prefiltered.wgsl; host
// lumo_gpu::prefiltered::GpuPrefiltered, a 1-texel stand-in otherwise).
@group(0) @binding(SHADE_BINDING_PREFILTERED_PARAMS) var<uniform> prefiltered: PrefilteredParams;
@group(0) @binding(SHADE_BINDING_DFG_TEXELS) var<storage, read> dfg_texels: array<vec4<f32>>;
@group(0) @binding(SHADE_BINDING_PREFILTERED_CUBE) var prefiltered_cube: texture_cube<f32>;
@group(0) @binding(SHADE_BINDING_PREFILTERED_SAMPLER) var prefiltered_sampler: sampler;

// A material's masks (lumo-core's Mask) and the unmasked values they
// scale; host twin lumo_gpu::renderer::GpuMaterialMasks.
struct MaterialMasks {
    // Perceptual roughness before the roughness mask.
    roughness: f32,
    // White-layer opacity where the coat mask is 1.
    clearcoat_white: f32,
    roughness_kind: u32,
    // Stripes/checker count, the constant, or an image's header index (bits).
    roughness_param: f32,
    coat_kind: u32,
    coat_param: f32,
    _pad0: u32,
    _pad1: u32,
}

// MaskImage::bilinear of the image whose header is at `base`.
fn shade_mask_image(base: u32, u: f32, v: f32) -> f32 {
    let w = bitcast<u32>(mask_texels[base]);
    let h = bitcast<u32>(mask_texels[base + 1u]);
    if w == 0u || h == 0u {
        return 0.0;
    }
    let t = math_bilinear_taps_wrap_u(u, v, w, h);
    let o = base + 2u;
    return math_bilinear_blend(
        t,
        vec3<f32>(mask_texels[o + t.index.x]),
        vec3<f32>(mask_texels[o + t.index.y]),
        vec3<f32>(mask_texels[o + t.index.z]),
        vec3<f32>(mask_texels[o + t.index.w]),
    ).x;
}

// Mask::sample of any kind: the procedural ones (mask.wgsl) or an image.
fn shade_mask(kind: u32, param: f32, uv: vec2<f32>) -> f32 {
    if kind == MASK_IMAGE {
        return shade_mask_image(bitcast<u32>(param), uv.x, uv.y);
    }
    return mask_sample(kind, param, uv);
}

// Material::at: the material's surface point with its masks applied at uv.
fn shade_material_at(index: u32, n: vec3<f32>) -> SurfacePoint {
    var sp = materials[index];
    let m = masks[index];
    let has_rough = m.roughness_kind != MASK_NONE;
    let has_coat = m.coat_kind != MASK_NONE && sp.clearcoat > 0.0;
    if has_rough || has_coat {
        let uv = scene_sphere_uv(n);
        if has_rough {
            let r = clamp(m.roughness * shade_mask(m.roughness_kind, m.roughness_param, uv), 0.0, 1.0);
            sp.roughness = r;
            sp.alpha = max(r * r, MIN_ALPHA);
        }
        if has_coat {
            sp.white = clamp(m.clearcoat_white * shade_mask(m.coat_kind, m.coat_param, uv), 0.0, 1.0);
        }
    }
    return sp;
}

// Tracer::clear on a scene of spheres: nothing along o + t d for t in
// (SCENE_T_MIN, t_max) — every sphere tested (scenes the GPU draws hold
// tens of them; meshes go to the CPU renderer).
fn shade_clear(o: vec3<f32>, d: vec3<f32>, t_max: f32) -> bool {
    for (var i = 0u; i < globals.sphere_count; i++) {
        let s = spheres[i];
        let h = scene_sphere_intersect(o, d, s.xyz, s.w, SCENE_T_MIN);
        if h.valid && h.t < t_max {
            return false;
        }
    }
    return true;
}

// The reference mode's punctual lights at p (geometric normal n): each
// through a shadow ray, as lumo-cpu's path tracer (path.rs `lights`).
fn shade_punctual_shadowed(sp: SurfacePoint, sf: ShadingFrame, p: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    var c = vec3<f32>(0.0);
    for (var i = 0u; i < globals.light_count; i++) {
        let s = light_illuminate(lights[i], p);
        if s.valid && dot(s.l, n) > 0.0 {
            let o = scene_offset_origin(p, n, s.l);
            if shade_clear(o, s.l, light_distance(lights[i], o)) {
                c += estimate_punctual_one(lights[i], sp, sf, p);
            }
        }
    }
    return c;
}

// Environment::radiance_lod: radiance from world direction d at cube
// level `lod`, × intensity — at lod 0 the ground truth, as lumo-core: the
// full-resolution equirect (f32, bilinear) where it is the truth and on
// the GPU, else the cube's level 0.
fn shade_env_radiance(d: vec3<f32>, lod: f32) -> vec3<f32> {
    if lod <= 0.0 && globals.env.equirect_truth != 0u && globals.env.width > 0u {
        return shade_reference_radiance(d);
    }
    let e = environment_to_env(d, globals.cos_rot, globals.sin_rot);
    return textureSampleLevel(env_cube, env_sampler, e, lod).rgb * globals.intensity;
}

// The camera ray's direction through fragment coordinates `frag` (pixel
// centres x + ½, y + ½, y down) moved by the frame's jitter.
fn shade_ray_direction(frag: vec2<f32>) -> vec3<f32> {
    return camera_direction(globals.camera, frag + globals.jitter);
}

// estimate::prefiltered::shade_sample through the bindings: the fetch
// sequence of estimate/prefiltered.wgsl's header, then the extracted caps'
// sample of this frame (estimate/caps.wgsl; sample plan_index of the
// CPU's plan, as lumo-cpu's sub-pixel sample k).
fn shade_prefiltered(sp: SurfacePoint, sf: ShadingFrame, px: vec2<u32>) -> vec3<f32> {
    var c = shade_prefiltered_split_sum(sp, sf);
    if prefiltered.cap_count > 0u {
        let se = prefiltered_env_frame(prefiltered, sf);
        let s = caps_sample_at_pixel(globals.seed, px.x, px.y, globals.plan_index);
        let b = caps_brdf_draw(sp, se, s);
        let w = prefiltered_lobe_weights(prefiltered, sp);
        var lc = vec3<f32>(0.0);
        for (var i = 0u; i < min(prefiltered.cap_count, PREFILTERED_MAX_CAPS); i++) {
            lc += caps_shade_one(prefiltered.caps[i], sp, se, s, b, w);
        }
        c += lc * prefiltered.intensity;
    }
    return c;
}

// estimate::prefiltered::shade: the split sum of the map's remainder.
fn shade_prefiltered_split_sum(sp: SurfacePoint, sf: ShadingFrame) -> vec3<f32> {
    let r = prefiltered_lookup_dir(prefiltered, sp, sf);
    let taps = prefiltered_dfg_taps(prefiltered.dfg, sp, sf);
    var fetch: PrefilteredFetch;
    fetch.specular = textureSampleLevel(prefiltered_cube, prefiltered_sampler, r,
        prefiltered_lod(prefiltered.mapping, sp.roughness)).xyz * prefiltered.intensity;
    if sp.clearcoat > 0.0 {
        // The coat's lookup about its own normal, at its roughness (0: lumo's mirror).
        let rc = prefiltered_coat_lookup_dir(prefiltered, sp, sf);
        fetch.coat = textureSampleLevel(prefiltered_cube, prefiltered_sampler, rc,
            prefiltered_lod(prefiltered.mapping, prefiltered_coat_roughness(sp))).xyz * prefiltered.intensity;
    }
    if material_coat_is_rough(sp) {
        // A rough coat's split sum reads COAT_LOBE's table too.
        let ct = prefiltered_coat_dfg_taps(prefiltered.dfg, sp, sf);
        fetch.coat_dfg = dfg_lookup(ct, dfg_texels[ct.i00].xyz, dfg_texels[ct.i10].xyz,
            dfg_texels[ct.i01].xyz, dfg_texels[ct.i11].xyz);
    }
    fetch.irradiance = prefiltered_irradiance(prefiltered, sf.frame.n);
    fetch.dfg = dfg_lookup(taps, dfg_texels[taps.i00].xyz, dfg_texels[taps.i10].xyz,
        dfg_texels[taps.i01].xyz, dfg_texels[taps.i11].xyz);
    return prefiltered_shade(sp, sf, fetch, prefiltered.multiscatter != 0u);
}

// The mc estimate at one surface point (lumo-core's estimate::mc::shade).
fn shade_mc(sp: SurfacePoint, sf: ShadingFrame, px: vec2<u32>) -> vec3<f32> {
    let nd = globals.diffuse_samples;
    let ns = globals.specular_samples;
    // The whole sets, or lumo-cpu's plan (pixel.rs): sample k of
    // K = max(N_d, N_s) is diffuse point k if k < N_d, weighted K/N_d, and
    // specular point k if k < N_s, weighted K/N_s; the mean over the K
    // frames is Σ diffuse/N_d + Σ specular/N_s.
    var first = 0u;
    var count_d = nd;
    var count_s = ns;
    var wd = 1.0 / f32(max(nd, 1u));
    var ws = 1.0 / f32(max(ns, 1u));
    if globals.plan_count > 0u {
        first = globals.plan_index;
        count_d = select(0u, 1u, first < nd);
        count_s = select(0u, 1u, first < ns);
        wd *= f32(globals.plan_count);
        ws *= f32(globals.plan_count);
    }
    let cosine = globals.cosine != 0u;
    let filtered = globals.filtered != 0u;
    let rot_d = sampling_pixel_rotation(globals.seed, px.x, px.y, SAMPLING_DIM_DIFFUSE);
    let rot_s = sampling_pixel_rotation(globals.seed, px.x, px.y, SAMPLING_DIM_SPECULAR);
    var diffuse = vec3<f32>(0.0);
    for (var i = first; i < first + count_d; i++) {
        let u = sampling_cranley_patterson(sampling_hammersley(i, nd), rot_d);
        let s = mc_diffuse_sample(sp, sf.v, u, cosine);
        if s.valid {
            var lod = 0.0;
            if filtered {
                lod = environment_filtered_lod(s.lod_pdf, nd, globals.omega_p);
            }
            diffuse += mc_contribution(s, shade_env_radiance(sampling_frame_to_world(sf.frame, s.l), lod));
        }
    }
    // A rough coat's lobe is sampled with the specular points (mc::shade:
    // each point's specular sample + coat sample).
    let rough_coat = material_coat_is_rough(sp);
    var specular = vec3<f32>(0.0);
    for (var i = first; i < first + count_s; i++) {
        let u = sampling_cranley_patterson(sampling_hammersley(i, ns), rot_s);
        var s = shade_mc_lookup(mc_specular_sample(sp, sf.v, u), sf, ns, filtered);
        if rough_coat {
            s += shade_mc_lookup(mc_coat_sample(sp, sf.v, u), sf, ns, filtered);
        }
        specular += s;
    }
    var coat = vec3<f32>(0.0);
    if material_coat_is_mirror(sp) {
        coat = estimate_coat_mirror(sp, sf, shade_env_radiance(estimate_coat_mirror_dir(sp, sf), 0.0));
    }
    return diffuse * wd + specular * ws + coat;
}

// One specular or coat sample's contribution through the environment cube
// (filtered: at the lod of its share of N samples).
fn shade_mc_lookup(s: McSample, sf: ShadingFrame, n: u32, filtered: bool) -> vec3<f32> {
    if !s.valid {
        return vec3<f32>(0.0);
    }
    var lod = 0.0;
    if filtered {
        lod = environment_filtered_lod(s.lod_pdf, n, globals.omega_p);
    }
    return mc_contribution(s, shade_env_radiance(sampling_frame_to_world(sf.frame, s.l), lod));
}

struct BackgroundOut {
    @builtin(position) clip: vec4<f32>,
}

@vertex
fn background_vs(@builtin(vertex_index) i: u32) -> BackgroundOut {
    // One triangle covering the viewport: (-1,-1), (3,-1), (-1,3).
    let x = f32((i << 1u) & 2u) * 2.0 - 1.0;
    let y = f32(i & 2u) * 2.0 - 1.0;
    // Depth 1: drawn after the spheres with compare Equal against the
    // cleared depth, so only uncovered pixels run background_fs.
    return BackgroundOut(vec4<f32>(x, y, 1.0, 1.0));
}

@fragment
fn background_fs(in: BackgroundOut) -> @location(0) vec4<f32> {
    // Alpha 0: background.
    let d = shade_ray_direction(in.clip.xy);
    if globals.estimator == ESTIMATOR_REFERENCE {
        return vec4<f32>(shade_reference_radiance(d), 0.0);
    }
    return vec4<f32>(shade_env_radiance(d, 0.0), 0.0);
}

struct SphereOut {
    // Invariant: the depth pre-pass and the shading pass compute the same
    // depth bit for bit, so the shading pass's Equal test passes exactly
    // on the visible surface.
    @builtin(position) @invariant clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) @interpolate(flat) material: u32,
    @location(4) @interpolate(flat) center_radius: vec4<f32>,
}

@vertex
fn sphere_vs(
    @location(0) position: vec3<f32>,
    @location(1) uv: vec2<f32>,
    @location(2) center_radius: vec4<f32>,
    @location(3) material: u32,
) -> SphereOut {
    let world = center_radius.xyz + position * (center_radius.w * globals.mesh_scale);
    var clip = globals.view_proj * vec4<f32>(world, 1.0);
    // The frame's sample sits at pixel centre + jitter. Moving the image by
    // −jitter (NDC spans 2/W per pixel, y up) brings what the ray through
    // centre + jitter sees onto the pixel centre, where the rasteriser
    // samples; the fragment and background shaders cast that same ray.
    clip.x -= globals.jitter.x * (2.0 / globals.camera.width) * clip.w;
    clip.y += globals.jitter.y * (2.0 / globals.camera.height) * clip.w;
    return SphereOut(clip, world, position, uv, material, center_radius);
}

// The pixel's ray against the fragment's sphere (jittered as the geometry):
// lumo-core's Sphere::intersect with lumo-cpu's t_min; a miss — the
// circumscribed mesh's margin around the silhouette — is discarded.
fn shade_fragment_hit(in: SphereOut) -> SphereHit {
    let d = shade_ray_direction(in.clip.xy);
    return scene_sphere_intersect(globals.cam_pos, d, in.center_radius.xyz, in.center_radius.w, SCENE_T_MIN);
}

// The depth pre-pass's fragment stage: only the coverage decision, so that
// depth is written exactly where the shading pass will shade.
@fragment
fn sphere_depth_fs(in: SphereOut) {
    if !shade_fragment_hit(in).valid {
        discard;
    }
}

// lumo_gpu::renderer composes this entry point with `@early_depth_test(force)`
// where the adapter has the feature, and, for the overdraw test, with an
// invocation counter at the marker line (both replacements asserted).
@fragment
fn sphere_fs(in: SphereOut) -> @location(0) vec4<f32> {
    // The pixel's camera ray against the true sphere: the circumscribed
    // mesh only proposes pixels and depth; coverage, hit point and normal
    // are lumo-cpu's ray-traced ones, so silhouettes match the CPU's
    // exactly and the shading has no facets. (Interpolated mesh normals
    // were off by up to (1 − cos(π/segments))·tan θ rad, 6·10⁻³ of a
    // directional light's peak on a 64-segment sphere at n·v = 0.3,
    // tests/lights.rs.)
    let hit = shade_fragment_hit(in);
    if !hit.valid {
        discard;
    }
    // @count-invocation
    let d = shade_ray_direction(in.clip.xy);
    let p = globals.cam_pos + d * hit.t;
    let n = normalize((p - in.center_radius.xyz) / in.center_radius.w);
    let wo = normalize(globals.cam_pos - p);
    let sf = estimate_shading_frame(n, wo);
    let sp = shade_material_at(in.material, n);
    let px = vec2<u32>(in.clip.xy);
    var c: vec3<f32>;
    if globals.estimator == ESTIMATOR_REFERENCE {
        // The ground truth: visibility included (lights and environment).
        return vec4<f32>(shade_reference(sp, sf, px, p, n) + shade_punctual_shadowed(sp, sf, p, n), 1.0);
    } else if globals.estimator == ESTIMATOR_PREFILTERED {
        c = shade_prefiltered(sp, sf, px);
    } else {
        c = shade_mc(sp, sf, px);
    }
    // estimate::punctual, light 0 first as in Rust; the real-time modes'
    // lights are unshadowed, like their environment lighting.
    for (var i = 0u; i < globals.light_count; i++) {
        c += estimate_punctual_one(lights[i], sp, sf, p);
    }
    return vec4<f32>(c, 1.0);
}
