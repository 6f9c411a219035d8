// render/mc.wgsl: the headless renderer's passes (lumo_gpu::render), composed
// after the library (prelude + estimate/mc.wgsl and what it needs +
// environment/environment.wgsl).
//
// - Background: a full-screen triangle; each pixel's camera ray through its
//   centre (lumo-core's CameraRays::direction), the environment at cube lod 0.
// - Spheres: instanced unit spheres; per fragment the lecture's mc estimator
//   (N_d diffuse + N_s specular Hammersley samples, per-pixel
//   Cranley-Patterson rotations of dims 1 and 2 as lumo-cpu's) plus the
//   coat's mirror.

struct Globals {
    view_proj: mat4x4<f32>,
    cam_pos: vec3<f32>,
    width: f32,
    cam_forward: vec3<f32>,
    height: f32,
    cam_right: vec3<f32>,
    tan_half_v: f32,
    cam_up: vec3<f32>,
    aspect: f32,
    cos_rot: f32,
    sin_rot: f32,
    intensity: f32,
    // Solid angle of a level-0 cube texel.
    omega_p: f32,
    diffuse_samples: u32,
    specular_samples: u32,
    cosine: u32,
    filtered: u32,
    seed: u32,
    // This frame's sub-pixel offset from the pixel centre, in pixels
    // (progressive accumulation: a new position each frame, box filter).
    jitter: vec2<f32>,
    // Weight of this frame in the running mean, 1/(k + 1) for frame k.
    acc_weight: f32,
    // Punctual lights in `lights` (the buffer holds at least one element).
    light_count: u32,
    // Scale of the unit UV-sphere mesh that makes it circumscribe the
    // sphere (mesh::circumscribe_scale): every pixel the sphere covers is
    // rasterised, and the fragment shader decides coverage by ray.
    mesh_scale: f32,
    // SHADING_MC or SHADING_REFERENCE (render/reference.wgsl).
    shading: u32,
    // The reference mode's equirect and importance tables in env_tables.
    env_width: u32,
    env_height: u32,
    env_uv_scale: f32,
    env_texels_offset: u32,
    env_weights_offset: u32,
    env_conditional_offset: u32,
    env_marginal_offset: u32,
    _pad5: u32,
}

// Globals.shading (lumo_gpu::renderer::Shading).
const SHADING_MC: u32 = 0u;
const SHADING_REFERENCE: u32 = 1u;
const SHADING_PREFILTERED: u32 = 2u;

// The prefiltered mode's resources (estimate/prefiltered.wgsl; host
// lumo_gpu::prefiltered::GpuPrefiltered, a 1-texel stand-in otherwise).
@group(0) @binding(8) var<uniform> prefiltered: PrefilteredParams;
@group(0) @binding(9) var<storage, read> dfg_texels: array<vec4<f32>>;
@group(0) @binding(10) var prefiltered_cube: texture_cube<f32>;
@group(0) @binding(11) var prefiltered_sampler: sampler;

// estimate::prefiltered::shade through the bindings: the fetch sequence of
// estimate/prefiltered.wgsl's header.
fn render_prefiltered_shade(sp: SurfacePoint, sf: ShadingFrame) -> vec3<f32> {
    let r = prefiltered_lookup_dir(prefiltered, sf);
    let taps = prefiltered_dfg_taps(prefiltered.dfg, sp, sf);
    var fetch: PrefilteredFetch;
    fetch.specular = textureSampleLevel(prefiltered_cube, prefiltered_sampler, r,
        prefiltered_lod(prefiltered.mapping, sp.roughness)).xyz * prefiltered.intensity;
    if sp.clearcoat > 0.0 {
        fetch.coat = textureSampleLevel(prefiltered_cube, prefiltered_sampler, r,
            prefiltered_lod(prefiltered.mapping, 0.0)).xyz * prefiltered.intensity;
    }
    fetch.irradiance = prefiltered_irradiance(prefiltered, sf.frame.n);
    fetch.dfg = dfg_lookup(taps, dfg_texels[taps.i00].xyz, dfg_texels[taps.i10].xyz,
        dfg_texels[taps.i01].xyz, dfg_texels[taps.i11].xyz);
    return prefiltered_shade(sp, sf, fetch, prefiltered.multiscatter != 0u);
}

// Rotation dimension ids, as lumo-cpu's.
const DIM_DIFFUSE: u32 = 1u;
const DIM_SPECULAR: u32 = 2u;

@group(0) @binding(0) var<uniform> globals: Globals;
@group(0) @binding(1) var env_cube: texture_cube<f32>;
@group(0) @binding(2) var env_sampler: sampler;
@group(0) @binding(3) var<storage, read> materials: array<SurfacePoint>;
@group(0) @binding(4) var<storage, read> masks: array<MaterialMasks>;
// Image masks: per image a header (width, height as u32 bits) then its
// values row by row; MaterialMasks' *_param holds the header's index.
@group(0) @binding(5) var<storage, read> mask_texels: array<f32>;
// The scene's punctual lights (light.wgsl), host twin lumo_gpu::GpuLight.
@group(0) @binding(6) var<storage, read> lights: array<Light>;

// A material's masks (lumo-core's Mask, procedural kinds only) and the
// unmasked values they scale; host twin lumo_gpu::render::GpuMaterialMasks.
struct MaterialMasks {
    // Perceptual roughness before the roughness mask.
    roughness: f32,
    // White-layer opacity where the coat mask is 1.
    clearcoat_white: f32,
    roughness_kind: u32,
    // Stripes/checker count, or the constant.
    roughness_param: f32,
    coat_kind: u32,
    coat_param: f32,
    _pad0: u32,
    _pad1: u32,
}

const MASK_NONE: u32 = 0u;
const MASK_CONSTANT: u32 = 1u;
const MASK_STRIPES: u32 = 2u;
const MASK_CHECKER: u32 = 3u;
const MASK_GRADIENT: u32 = 4u;
const MASK_IMAGE: u32 = 5u;

// MaskImage::bilinear: texel (x, y) at ((x + ½)/W, (y + ½)/H), u wraps,
// v clamps (math::BilinearTaps::wrap_u).
fn render_mask_image(base: u32, u: f32, v: f32) -> f32 {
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

// Mask::sample at uv (u wraps, v clamps).
fn render_mask_sample(kind: u32, param: f32, uv: vec2<f32>) -> f32 {
    let u = uv.x - floor(uv.x);
    let v = clamp(uv.y, 0.0, 1.0);
    switch kind {
        case MASK_CONSTANT: {
            return param;
        }
        case MASK_STRIPES: {
            let k = u32(floor(u * param));
            return select(0.0, 1.0, k % 2u == 0u);
        }
        case MASK_CHECKER: {
            let count = u32(param);
            let rows = max(count / 2u, 1u);
            let i = u32(floor(u * f32(count)));
            let j = min(u32(floor(v * f32(rows))), rows - 1u);
            return select(0.0, 1.0, (i + j) % 2u == 0u);
        }
        case MASK_GRADIENT: {
            return u;
        }
        case MASK_IMAGE: {
            return render_mask_image(bitcast<u32>(param), uv.x, uv.y);
        }
        default: {
            return 1.0;
        }
    }
}

// Sphere::uv of an object-space unit normal.
fn render_sphere_uv(n: vec3<f32>) -> vec2<f32> {
    return vec2<f32>(0.5 + math_atan2_fast(n.x, n.z) / TAU, math_acos_fast(n.y) / PI);
}

// Material::at: the material's surface point with its masks applied at uv.
fn render_material_at(index: u32, n: vec3<f32>) -> SurfacePoint {
    var sp = materials[index];
    let m = masks[index];
    let has_rough = m.roughness_kind != MASK_NONE;
    let has_coat = m.coat_kind != MASK_NONE && sp.clearcoat > 0.0;
    if has_rough || has_coat {
        let uv = render_sphere_uv(n);
        if has_rough {
            let r = clamp(m.roughness * render_mask_sample(m.roughness_kind, m.roughness_param, uv), 0.0, 1.0);
            sp.roughness = r;
            sp.alpha = max(r * r, MIN_ALPHA);
        }
        if has_coat {
            sp.white = clamp(m.clearcoat_white * render_mask_sample(m.coat_kind, m.coat_param, uv), 0.0, 1.0);
        }
    }
    return sp;
}

// Radiance from world direction d at cube level `lod`, × intensity.
fn render_env_radiance(d: vec3<f32>, lod: f32) -> vec3<f32> {
    let e = environment_to_env(d, globals.cos_rot, globals.sin_rot);
    return textureSampleLevel(env_cube, env_sampler, e, lod).rgb * globals.intensity;
}

// CameraRays::direction at continuous pixel coordinates p.
fn render_camera_direction(p: vec2<f32>) -> vec3<f32> {
    let a = (p.x * (2.0 / globals.width) - 1.0) * (globals.tan_half_v * globals.aspect);
    let b = (1.0 - p.y * (2.0 / globals.height)) * globals.tan_half_v;
    return normalize(globals.cam_forward + globals.cam_right * a + globals.cam_up * b);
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
    // Fragment coordinates are pixel centres (x + ½, y + ½), y down; the
    // frame's jitter moves the sample inside the pixel. Alpha 0: background.
    let d = render_camera_direction(in.clip.xy + globals.jitter);
    if globals.shading == SHADING_REFERENCE {
        return vec4<f32>(reference_radiance(d), 0.0);
    }
    return vec4<f32>(render_env_radiance(d, 0.0), 0.0);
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
    clip.x -= globals.jitter.x * (2.0 / globals.width) * clip.w;
    clip.y += globals.jitter.y * (2.0 / globals.height) * clip.w;
    return SphereOut(clip, world, position, uv, material, center_radius);
}

struct SphereHit {
    valid: bool,
    p: vec3<f32>,
}

// The nearest hit of the ray o + t d (d unit) on a sphere, as lumo-core's
// Sphere::intersect (discriminant from the closest-approach distance, the
// stable quadratic roots); invalid where the ray misses — the circumscribed
// mesh's margin around the silhouette, discarded like lumo-cpu's miss.
fn render_sphere_hit(o: vec3<f32>, d: vec3<f32>, center: vec3<f32>, radius: f32) -> SphereHit {
    let oc = o - center;
    let b = dot(oc, d);
    let perp = oc - b * d;
    let disc = radius * radius - dot(perp, perp);
    if disc < 0.0 {
        return SphereHit(false, vec3<f32>(0.0));
    }
    let sq = sqrt(disc);
    let q = select(-b + sq, -b - sq, b > 0.0);
    let c = dot(oc, oc) - radius * radius;
    var t0 = q;
    var t1 = select(0.0, c / q, q != 0.0);
    if t0 > t1 {
        let t = t0;
        t0 = t1;
        t1 = t;
    }
    if t1 <= 1e-4 {
        return SphereHit(false, vec3<f32>(0.0));
    }
    let t = select(t1, t0, t0 > 1e-4);
    return SphereHit(true, o + d * t);
}

// The pixel's ray against the fragment's sphere (jittered as the geometry).
fn render_fragment_hit(in: SphereOut) -> SphereHit {
    let d = render_camera_direction(in.clip.xy + globals.jitter);
    return render_sphere_hit(globals.cam_pos, d, in.center_radius.xyz, in.center_radius.w);
}

// The depth pre-pass's fragment stage: only the coverage decision, so that
// depth is written exactly where the shading pass will shade.
@fragment
fn sphere_depth_fs(in: SphereOut) {
    if !render_fragment_hit(in).valid {
        discard;
    }
}

// The mc estimate at one surface point (lumo-core's estimate::mc::shade).
fn render_mc_shade(sp: SurfacePoint, sf: ShadingFrame, px: vec2<u32>) -> vec3<f32> {
    let nd = globals.diffuse_samples;
    let ns = globals.specular_samples;
    let cosine = globals.cosine != 0u;
    let filtered = globals.filtered != 0u;
    let rot_d = sampling_pixel_rotation(globals.seed, px.x, px.y, DIM_DIFFUSE);
    let rot_s = sampling_pixel_rotation(globals.seed, px.x, px.y, DIM_SPECULAR);
    var diffuse = vec3<f32>(0.0);
    for (var i = 0u; i < nd; i++) {
        let u = sampling_cranley_patterson(sampling_hammersley(i, nd), rot_d);
        let s = mc_diffuse_sample(sp, sf.v, u, cosine);
        if s.valid {
            var lod = 0.0;
            if filtered {
                lod = environment_filtered_lod(s.lod_pdf, nd, globals.omega_p);
            }
            diffuse += mc_contribution(s, render_env_radiance(sampling_frame_to_world(sf.frame, s.l), lod));
        }
    }
    var specular = vec3<f32>(0.0);
    for (var i = 0u; i < ns; i++) {
        let u = sampling_cranley_patterson(sampling_hammersley(i, ns), rot_s);
        let s = mc_specular_sample(sp, sf.v, u);
        if s.valid {
            var lod = 0.0;
            if filtered {
                lod = environment_filtered_lod(s.lod_pdf, ns, globals.omega_p);
            }
            specular += mc_contribution(s, render_env_radiance(sampling_frame_to_world(sf.frame, s.l), lod));
        }
    }
    let coat = estimate_coat_mirror(sp, sf, render_env_radiance(estimate_coat_mirror_dir(sf), 0.0));
    return diffuse / f32(max(nd, 1u)) + specular / f32(max(ns, 1u)) + coat;
}

// lumo_gpu::renderer composes this entry point with `@early_depth_test(force)`
// where the adapter has the feature, and, for the overdraw test, with an
// invocation counter at the marker line.
@fragment
fn sphere_fs(in: SphereOut) -> @location(0) vec4<f32> {
    // The pixel's camera ray against the true sphere (lumo-core's
    // Sphere::intersect): the circumscribed mesh only proposes pixels and
    // depth; coverage, hit point and normal are lumo-cpu's ray-traced ones,
    // so silhouettes match the CPU's exactly and the shading has no facets.
    // (Interpolated mesh normals were off by up to (1 − cos(π/segments))·tan θ
    // rad, 6·10⁻³ of a directional light's peak on a 64-segment sphere at
    // n·v = 0.3, tests/lights.rs.)
    let hit = render_fragment_hit(in);
    if !hit.valid {
        discard;
    }
    // @count-invocation
    let p = hit.p;
    let n = normalize((p - in.center_radius.xyz) / in.center_radius.w);
    let wo = normalize(globals.cam_pos - p);
    let sf = estimate_shading_frame(n, wo);
    let sp = render_material_at(in.material, n);
    let px = vec2<u32>(in.clip.xy);
    var c: vec3<f32>;
    if globals.shading == SHADING_REFERENCE {
        c = render_reference_shade(sp, sf, px);
    } else if globals.shading == SHADING_PREFILTERED {
        c = render_prefiltered_shade(sp, sf);
    } else {
        c = render_mc_shade(sp, sf, px);
    }
    // estimate::punctual, light 0 first as in Rust.
    for (var i = 0u; i < globals.light_count; i++) {
        c += estimate_punctual_one(lights[i], sp, sf, p);
    }
    return vec4<f32>(c, 1.0);
}
