// bake/prefilter.wgsl: twin of lumo-core/src/bake/prefilter.rs, the GPU
// path of `lumo bake` (lumo_gpu::bake::prefilter_cube_gpu). GGX-prefiltered
// radiance, the first term of Karis 2013's split sum ("Real Shading in
// Unreal Engine 4", p. 4), with n = v = R:
//
//   L_pref(R) = Σ_k L_rest(l_k) (n·l_k) / Σ_k (n·l_k)
//             + Σ_t L_t Ω_t D(h_t) (n·l_t) / W(α)
//
// The first sum is PrefilterKernel::apply: the kernel's taps (local
// direction l_k with z = R, weight n·l_k, and the filtered-importance-
// sampling lod ½ log₂(Ω_s/Ω_p) + 1 of Křivánek & Colbert 2008, GPU Gems 3
// ch. 20 eq. 13) are computed once per mip on the host by lumo-core and
// uploaded, not re-derived here, so the GPU adds exactly the CPU's terms;
// only the lookups differ (hardware seamless trilinear of an Rgba16Float
// cube against lumo-core's f32 CubeMap::trilinear). The second sum is
// BrightTexels::integrate: the source's brightest texels, split off by the
// host (BrightTexels::split) and zeroed in the cube the taps read, are
// integrated exactly — deterministic, so a sun of 10⁴× the sky leaves no
// fireflies — with W(α) = lobe_normalization(α) from the host.
//
// WGSL cannot pass a storage array to a function (pointer parameters in the
// storage space need the unimplemented unrestricted_pointer_parameters
// extension), so, as bake/dfg.wgsl, this module holds the per-tap and
// per-texel terms and the entry point (lumo_gpu::bake's PREFILTER_ENTRY)
// loops over its own bindings. Host layouts: lumo_gpu::bake::GpuPrefilterTap
// and GpuPrefilterBright (tested against naga in src/bake.rs).

// One KernelTap: direction in the local frame (z = R), weight n·l, lod.
struct PrefilterTap {
    dir: vec3<f32>,
    weight: f32,
    lod: f32,
}

// One bright texel: unit texel-centre direction and L_t Ω_t (radiance ×
// exact texel solid angle), as BrightTexels holds them.
struct PrefilterBright {
    dir: vec3<f32>,
    power: vec3<f32>,
}

// Centre direction (unit) of texel (x, y) of `face` in a `size`² face
// (prefilter::texel_dir).
fn prefilter_texel_dir(face: u32, x: u32, y: u32, size: u32) -> vec3<f32> {
    let n = f32(size);
    return normalize(cube_face_dir(face, (f32(x) + 0.5) / n * 2.0 - 1.0, (f32(y) + 0.5) / n * 2.0 - 1.0));
}

// One term of PrefilterKernel::apply: the source cube read trilinearly
// (seamless, as CubeMap::trilinear) at the tap's world direction and lod,
// times its weight n·l.
fn prefilter_tap(src: texture_cube<f32>, smp: sampler, frame: Frame, tap: PrefilterTap) -> vec3<f32> {
    let l = sampling_frame_to_world(frame, tap.dir);
    return textureSampleLevel(src, smp, l, tap.lod).rgb * tap.weight;
}

// D(h)(n·l) of a bright texel at μ = l·R, GGX α² = `a2`, n = v = R
// (BrightTexels::integrate): with cos²θ_h = (1 + μ)/2, sin²θ_h = (1 − μ)/2,
// D = α²/(π (cos²θ_h α² + sin²θ_h)²); zero below the horizon (μ ≤ 0).
fn prefilter_bright_weight(mu: f32, a2: f32) -> f32 {
    if mu <= 0.0 {
        return 0.0;
    }
    let q = 0.5 * ((1.0 + mu) * a2 + (1.0 - mu));
    return mu * a2 / (PI * q * q);
}
