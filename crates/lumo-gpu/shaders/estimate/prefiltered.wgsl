// estimate/prefiltered.wgsl: twin of lumo-core/src/estimate/prefiltered.rs,
// the real-time split-sum estimator (Karis 2013, "Real Shading in Unreal
// Engine 4") from precomputed data, no sampling at shading time:
//
//   specular ≈ L_pref(r, roughness) · (F0·A + B) · [1 + F0 (1/(A+B) − 1)]
//   diffuse  ≈ (1 − metallic)(1 − s·max F_d(n·v)) · C/π · E_SH(n) · D_disney
//   coat     = c F_c(n_c·v) L_pref(r_c, 0)                (lumo's mirror coat)
//            = c (F0_c A_c + B_c) L_pref(r_c, √α_c)        (a rough glTF coat)
//   base × (1 − c F_c(n_c·v))
//
// L_pref the GGX-prefiltered cube (n = v = r assumption), (A, B) the DFG
// table's scale and bias (bake/dfg.wgsl) — for a rough coat (A_c, B_c) of
// lumo-core's COAT_LOBE table (GGX, Smith height-correlated: the prelude's
// COAT_LOBE_*) at n_c·v and the coat's roughness √α_c —, n_c the coat's
// normal and r_c = reflect(v, n_c) (r itself unless a glTF coat normal map
// bends n_c), the bracket the optional
// multiple-scattering energy compensation (Fdez-Agüera 2019, "A
// Multiple-Scattering Microfacet Model for Real-Time Image-based Lighting";
// Filament's formulation), E_SH the nine-coefficient irradiance (Ramamoorthi
// & Hanrahan 2001, bake/sh.wgsl), D_disney the table's Disney albedo for the
// renormalised Disney diffuse (1 for Lambert). The white layer m and the
// coat wrap it as in material.wgsl:
//   L = ((specular + diffuse)(1 − m) + m/π E) (1 − c F_c(n_c·v)) + coat.
//
// WGSL cannot pass textures or runtime-sized arrays to functions, so the
// caller (the renderer's entry file) declares the bindings and fetches; the
// functions here take the fetched values. Bindings the caller declares (host
// resources: lumo_gpu::prefiltered::GpuPrefiltered; four consecutive binding
// numbers, the shading pass's SHADE_BINDING_PREFILTERED_PARAMS.. — see
// shaders/render/shade.wgsl):
//
//   var<uniform> prefiltered: PrefilteredParams;          // GpuPrefiltered::params_buffer
//   var<storage, read> dfg_texels: array<vec4<f32>>;      // GpuPrefiltered::dfg_buffer
//   var prefiltered_cube: texture_cube<f32>;              // GpuPrefiltered::view
//   var prefiltered_sampler: sampler;                     // GpuPrefiltered::sampler
//
// and shades a point (unit world normal n, unit direction to the viewer wo,
// material sp) as:
//
//   let sf = estimate_shading_frame(n, wo);
//   let r = prefiltered_lookup_dir(prefiltered, sp, sf);   // environment frame
//   let taps = prefiltered_dfg_taps(prefiltered.dfg, sp, sf);
//   var fetch: PrefilteredFetch;
//   fetch.specular = textureSampleLevel(prefiltered_cube, prefiltered_sampler, r,
//       prefiltered_lod(prefiltered.mapping, sp.roughness)).xyz * prefiltered.intensity;
//   let rc = prefiltered_coat_lookup_dir(prefiltered, sp, sf);
//   fetch.coat = textureSampleLevel(prefiltered_cube, prefiltered_sampler, rc,
//       prefiltered_lod(prefiltered.mapping, prefiltered_coat_roughness(sp))).xyz * prefiltered.intensity;
//   let ct = prefiltered_coat_dfg_taps(prefiltered.dfg, sp, sf);
//   fetch.coat_dfg = dfg_lookup(ct, dfg_texels[ct.i00].xyz, dfg_texels[ct.i10].xyz,
//                                   dfg_texels[ct.i01].xyz, dfg_texels[ct.i11].xyz);
//   fetch.irradiance = prefiltered_irradiance(prefiltered, sf.frame.n);
//   fetch.dfg = dfg_lookup(taps, dfg_texels[taps.i00].xyz, dfg_texels[taps.i10].xyz,
//                                dfg_texels[taps.i01].xyz, dfg_texels[taps.i11].xyz);
//   let radiance = prefiltered_shade(sp, sf, fetch, prefiltered.multiscatter != 0u);
//
// (fetch.coat is read only when sp.clearcoat > 0 and fetch.coat_dfg only
// for a rough coat, material_coat_is_rough: the caller may skip those
// fetches; textureSampleLevel has an explicit lod, so it is allowed in
// non-uniform control flow and in compute shaders. The host uploads the
// COAT_LOBE table when a material has a rough coat — lumo-cpu's
// bake::dfg_tables adds it to PrefilteredIbl::dfg; without it the lookup
// gives the no-table [1, 0, 1], as PrefilteredIbl::dfg_of's None.)

// Roughness ↔ mip of the prefiltered chain (RoughnessMapping).
// Host layout: lumo_gpu::prefiltered::GpuRoughnessMapping (tests/layout.rs).
struct PrefilteredMapping {
    // ROUGHNESS_MAPPING_LINEAR (mip m of M holds m/(M − 1)) or
    // ROUGHNESS_MAPPING_TABLE (mip m holds table entry m).
    kind: u32,
    // Mips of the prefiltered cube.
    mip_count: u32,
    // Entries of the table (Table only; at most PREFILTERED_MAX_MIPS).
    table_len: u32,
    _pad: u32,
    // Entry m at table[m / 4][m % 4] (a uniform array needs 16-byte elements).
    table: array<vec4<f32>, 4>,
}

// The DFG tables' headers (PrefilteredIbl::dfg, one per (distribution,
// shadowing) pair). Host layout: lumo_gpu::prefiltered::GpuDfgTables.
struct PrefilteredDfgTables {
    count: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
    tables: array<DfgTable, PREFILTERED_MAX_DFG_TABLES>,
}

// Everything of a PrefilteredIbl except its textures and texels.
// Host layout: lumo_gpu::prefiltered::GpuPrefilteredParams (tests/layout.rs).
struct PrefilteredParams {
    // Radiance SH9 of the environment (environment frame, before intensity).
    sh: Sh9,
    mapping: PrefilteredMapping,
    // The environment rotation about +Y, as the renderer's Globals hold it.
    cos_rot: f32,
    sin_rot: f32,
    intensity: f32,
    // 1: multiple-scattering energy compensation on.
    multiscatter: u32,
    dfg: PrefilteredDfgTables,
    // The map's extracted bright sources (estimate/caps.wgsl), environment
    // space and the map's units; cap_count of them.
    cap_count: u32,
    // 1: the specular lookup in the lobe's dominant direction.
    dominant_direction: u32,
    // 1: the chain's mip 0 holds the whole map, caps included
    // (PrefilteredIbl::lights_in_mip0).
    lights_in_mip0: u32,
    _pad1: u32,
    caps: array<CapLight, PREFILTERED_MAX_CAPS>,
}

// The values prefiltered_shade needs that only the caller can fetch.
struct PrefilteredFetch {
    // L_pref(r, sp.roughness) × intensity: the cube at
    // prefiltered_lookup_dir, lod prefiltered_lod(mapping, sp.roughness).
    specular: vec3<f32>,
    // L_pref(r_c, prefiltered_coat_roughness(sp)) × intensity, r_c of
    // prefiltered_coat_lookup_dir (read when clearcoat > 0).
    coat: vec3<f32>,
    // prefiltered_irradiance(params, n): max(E_SH, 0) × intensity.
    irradiance: vec3<f32>,
    // dfg_lookup of prefiltered_dfg_taps: [A, B, D_disney] ([1, 0, 1]
    // when the material's pair has no table).
    dfg: vec3<f32>,
    // dfg_lookup of prefiltered_coat_dfg_taps: COAT_LOBE's [A_c, B_c, _]
    // (read for a rough coat; [1, 0, 1] without the table).
    coat_dfg: vec3<f32>,
}

// Fractional lod of perceptual roughness r (RoughnessMapping::lod): Linear
// r (M − 1); Table linear in roughness between the two mips that bracket
// it; clamped to the chain.
fn prefiltered_lod(m: PrefilteredMapping, r: f32) -> f32 {
    if m.kind == ROUGHNESS_MAPPING_TABLE {
        let n = min(m.table_len, m.mip_count);
        if n <= 1u {
            return 0.0;
        }
        // A local copy: WGSL indexes a value array dynamically only in a var.
        var t = m.table;
        if r <= t[0].x {
            return 0.0;
        }
        // First mip whose roughness is at least r (few mips: linear scan).
        var hi = n - 1u;
        for (var k = 1u; k < n; k++) {
            if t[k / 4u][k % 4u] >= r {
                hi = k;
                break;
            }
        }
        let a = t[(hi - 1u) / 4u][(hi - 1u) % 4u];
        let b = t[hi / 4u][hi % 4u];
        let f = clamp((r - a) / (b - a), 0.0, 1.0);
        return f32(hi - 1u) + f;
    }
    return clamp(r, 0.0, 1.0) * f32(max(m.mip_count, 1u) - 1u);
}

// n·v of the split sum: the shading frame's, clamped to [MIN_DOT, 1].
fn prefiltered_n_dot_v(sf: ShadingFrame) -> f32 {
    return clamp(sf.v.z, MIN_DOT, 1.0);
}

// The coat's n_c·v of the split sum, clamped to [MIN_DOT, 1] (the shading
// frame's n·v unless a glTF coat normal map bends n_c).
fn prefiltered_coat_n_dot_v(sp: SurfacePoint, sf: ShadingFrame) -> f32 {
    return clamp(material_coat_n_dot_v(sp, sf.v), MIN_DOT, 1.0);
}

// Perceptual roughness of the coat's lookups: 0 for lumo's mirror coat,
// √α_c for a rough one (α = roughness²).
fn prefiltered_coat_roughness(sp: SurfacePoint) -> f32 {
    if material_coat_is_rough(sp) {
        return sqrt(sp.clearcoat_alpha);
    }
    return 0.0;
}

// Environment-frame direction of the specular lookup: the mirror direction
// r = reflect(v, n) (the split sum's n = v = r), rotated into the
// environment.
fn prefiltered_lookup_dir(p: PrefilteredParams, sp: SurfacePoint, sf: ShadingFrame) -> vec3<f32> {
    var r = sampling_frame_to_world(sf.frame, sampling_reflect(sf.v, vec3<f32>(0.0, 0.0, 1.0)));
    if p.dominant_direction != 0u {
        r = prefiltered_dominant_direction(sf.frame.n, r, sp.alpha);
    }
    return environment_to_env(r, p.cos_rot, p.sin_rot);
}

// dominant_direction: lerp(n, r, s(√s + α)), s = 1 − α (Lagarde & de
// Rousiers 2014, §4.9.3): the lobe's off-specular peak.
fn prefiltered_dominant_direction(n: vec3<f32>, r: vec3<f32>, alpha: f32) -> vec3<f32> {
    let s = clamp(1.0 - alpha, 0.0, 1.0);
    let t = s * (sqrt(s) + alpha);
    return normalize(n + (r - n) * t);
}

// PrefilteredIbl::lobe_weights: min(λ, 1) of the chain's lod at the base's
// and the coat's roughness when mip 0 holds the lights, else 1.
fn prefiltered_lobe_weights(p: PrefilteredParams, sp: SurfacePoint) -> CapLobeWeights {
    var w: CapLobeWeights;
    w.specular = 1.0;
    w.coat = 1.0;
    if p.lights_in_mip0 != 0u {
        w.specular = clamp(prefiltered_lod(p.mapping, sp.roughness), 0.0, 1.0);
        w.coat = clamp(prefiltered_lod(p.mapping, prefiltered_coat_roughness(sp)), 0.0, 1.0);
    }
    return w;
}

// PrefilteredIbl::to_env_frame: the shading frame turned into the
// environment's space (the caps' space), the local view unchanged.
fn prefiltered_env_frame(p: PrefilteredParams, sf: ShadingFrame) -> ShadingFrame {
    var e = sf;
    e.frame.t = environment_to_env(sf.frame.t, p.cos_rot, p.sin_rot);
    e.frame.b = environment_to_env(sf.frame.b, p.cos_rot, p.sin_rot);
    e.frame.n = environment_to_env(sf.frame.n, p.cos_rot, p.sin_rot);
    return e;
}

// Environment-frame direction of the coat's lookup: r_c = reflect(v, n_c)
// about the coat's normal (r itself when n_c = n), rotated.
fn prefiltered_coat_lookup_dir(p: PrefilteredParams, sp: SurfacePoint, sf: ShadingFrame) -> vec3<f32> {
    return environment_to_env(estimate_coat_mirror_dir(sp, sf), p.cos_rot, p.sin_rot);
}

// The table of the material's (distribution, shadowing) pair
// (PrefilteredIbl::dfg_for); a size-0 header at texel 0 (the no-table value
// [1, 0, 1]) when there is none.
fn prefiltered_dfg_for(d: PrefilteredDfgTables, sp: SurfacePoint) -> DfgTable {
    return prefiltered_dfg_of(d, sp.distribution, sp.shadowing);
}

// The table of a (distribution, shadowing) pair (PrefilteredIbl::dfg_of),
// the first that matches; the no-table header otherwise.
fn prefiltered_dfg_of(d: PrefilteredDfgTables, distribution: u32, shadowing: u32) -> DfgTable {
    var tables = d.tables;
    for (var i = 0u; i < min(d.count, PREFILTERED_MAX_DFG_TABLES); i++) {
        if tables[i].distribution == distribution && tables[i].shadowing == shadowing {
            return tables[i];
        }
    }
    return DfgTable(0u, 0u, 0u, 0u);
}

// The DFG lookup's taps for this point: the material's table at
// (prefiltered_n_dot_v, sp.roughness).
fn prefiltered_dfg_taps(d: PrefilteredDfgTables, sp: SurfacePoint, sf: ShadingFrame) -> DfgTaps {
    return dfg_lookup_taps(prefiltered_dfg_for(d, sp), prefiltered_n_dot_v(sf), sp.roughness);
}

// The rough coat's DFG taps: COAT_LOBE's table (whatever the base's model)
// at (prefiltered_coat_n_dot_v, prefiltered_coat_roughness).
fn prefiltered_coat_dfg_taps(d: PrefilteredDfgTables, sp: SurfacePoint, sf: ShadingFrame) -> DfgTaps {
    let table = prefiltered_dfg_of(d, COAT_LOBE_DISTRIBUTION, COAT_LOBE_SHADOWING);
    return dfg_lookup_taps(table, prefiltered_coat_n_dot_v(sp, sf), prefiltered_coat_roughness(sp));
}

// Irradiance on a surface of world normal n (PrefilteredIbl::irradiance):
// the SH9 irradiance in the environment frame, clamped at 0 (the band-2
// truncation rings negative behind bright lobes), times the intensity.
fn prefiltered_irradiance(p: PrefilteredParams, n: vec3<f32>) -> vec3<f32> {
    let e = sh_irradiance(p.sh, environment_to_env(n, p.cos_rot, p.sin_rot));
    return max(e, vec3<f32>(0.0)) * p.intensity;
}

// Reflected radiance towards the viewer by the split sum
// (estimate::prefiltered::shade), term by term in the Rust order.
fn prefiltered_shade(sp: SurfacePoint, sf: ShadingFrame, fetch: PrefilteredFetch, multiscatter: bool) -> vec3<f32> {
    let n_dot_v = prefiltered_n_dot_v(sf);
    let a = fetch.dfg.x;
    let b = fetch.dfg.y;
    let disney = fetch.dfg.z;
    // The lobe's directional albedo F0·A + B (Karis 2013), weighted as
    // material_specular_fresnel: the dielectric part scaled by the specular
    // strength s (s = 0: no lobe at all), the metal's F0 its base colour.
    let e_dielectric = (sp.f0 * a + vec3<f32>(b)) * (sp.specular * (1.0 - sp.metallic));
    let e_metal = (sp.base_color * a + vec3<f32>(b)) * sp.metallic;
    var e_spec = e_dielectric + e_metal;
    if multiscatter && a + b > 0.0 {
        // Fdez-Agüera 2019 / Filament: 1 − E_ss = 1 − (A + B) is what a white
        // lobe loses to multiple bounces; restore it weighted by F0.
        let f0 = sp.f0 * sp.specular * (1.0 - sp.metallic) + sp.base_color * sp.metallic;
        e_spec = e_spec * (vec3<f32>(1.0) + f0 * (1.0 / (a + b) - 1.0));
    }
    let specular = fetch.specular * e_spec;
    // The diffuse lobe's Fresnel weight at n·v (no per-direction v·h in the
    // split sum).
    let fd = brdf_f_schlick(sp.f0, n_dot_v) * sp.specular;
    let diffuse_scale = (1.0 - sp.metallic) * (1.0 - max(max(fd.x, fd.y), fd.z));
    var diffuse_albedo = 1.0;
    if sp.diffuse == DIFFUSE_DISNEY_RENORMALIZED {
        diffuse_albedo = disney;
    }
    let e = fetch.irradiance;
    let diffuse = sp.base_color * (diffuse_scale * diffuse_albedo) * e * FRAC_1_PI;
    // The coat reflects about its own normal.
    let nv_c = prefiltered_coat_n_dot_v(sp, sf);
    let t = material_coat_transmittance(sp, nv_c);
    let white = e * (sp.white * FRAC_1_PI);
    var coat = vec3<f32>(0.0);
    if material_coat_is_mirror(sp) {
        coat = fetch.coat * material_coat_reflectance(sp, nv_c);
    } else if material_coat_is_rough(sp) {
        // A rough coat's split sum: its lobe's albedo c (F0_c A_c + B_c)
        // (Schlick, exact as the base's) × the radiance at its roughness.
        coat = fetch.coat * (sp.clearcoat * (sp.clearcoat_f0 * fetch.coat_dfg.x + fetch.coat_dfg.y));
    }
    return ((specular + diffuse) * (1.0 - sp.white) + white) * t + coat;
}
