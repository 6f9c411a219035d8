// render/shade_reference.wgsl: the reference estimator's sample loop in the
// shading pipeline (composed after render/shade.wgsl, whose Globals it
// reads). Twin of lumo-core's estimate::reference — multi-sample MIS with
// the balance heuristic (Veach 1997, eq. 9.12) of environment importance
// sampling (environment/importance.wgsl) and BRDF sampling
// (estimate/reference.wgsl), with the ground-truth radiance of
// Environment::radiance (the bilinear full-resolution equirect). Per frame
// each pixel draws N_e = env_samples environment samples and N_b =
// brdf_samples BRDF samples (in lumo-cpu's plan sample plan_index of
// each), each weighted
//   f L (n·l) / (N_e p_env + N_b p_brdf),
// so the sum over both sets is unbiased; progressive frames (new rotations)
// average to the converged reference.

// Environment::radiance: world direction → ground-truth radiance.
fn shade_reference_radiance(d: vec3<f32>) -> vec3<f32> {
    let e = environment_to_env(d, globals.cos_rot, globals.sin_rot);
    return importance_equirect_bilinear(globals.env, environment_dir_to_uv(e)) * globals.intensity;
}

// One direction's MIS-weighted term f L (n·l) / (N_e p_env + N_b p_brdf),
// L the environment's where the direction escapes from p (geometric normal
// n) and 0 where a sphere blocks it: one bounce, as lumo-cpu's path tracer.
fn shade_reference_term(sp: SurfacePoint, sf: ShadingFrame, l_world: vec3<f32>, n_env: f32, n_brdf: f32, p: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    let l = sampling_frame_to_local(sf.frame, l_world);
    if l.z <= 0.0 {
        return vec3<f32>(0.0);
    }
    let f = material_eval(sp, sf.v, l);
    if all(f == vec3<f32>(0.0)) {
        return vec3<f32>(0.0);
    }
    let p_env = importance_pdf(globals.env, environment_to_env(l_world, globals.cos_rot, globals.sin_rot));
    let pdf = n_brdf * reference_brdf_pdf(sp, sf.v, l) + n_env * p_env;
    if pdf <= 0.0 || !shade_clear(scene_offset_origin(p, n, l_world), l_world, LIGHT_DISTANCE_FAR) {
        return vec3<f32>(0.0);
    }
    return f * shade_reference_radiance(l_world) * (l.z / pdf);
}

// Point i of a strategy's n samples: Hammersley for whole sets, the
// (0, 2)-sequence in lumo-cpu's plan.
fn shade_reference_point(i: u32, n: u32) -> vec2<f32> {
    if globals.plan_count > 0u {
        return vec2<f32>(sampling_radical_inverse_base2(i), sampling_sobol_dim2(i));
    }
    return sampling_hammersley(i, n);
}

// The frame's reference estimate at surface point p (geometric normal n),
// lumo's mirror coat's exact term included once where it escapes.
fn shade_reference(sp: SurfacePoint, sf: ShadingFrame, px: vec2<u32>, p: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    // A black map cannot be importance-sampled: BRDF samples only (c_env = 0).
    var ne = globals.env_samples;
    if globals.env.uv_scale <= 0.0 {
        ne = 0u;
    }
    var nb = globals.brdf_samples;
    // reference::env_fraction: a near-delta lobe alone (no diffuse, no rough
    // coat, α ≤ NEAR_DELTA_ALPHA) gains nothing from environment samples —
    // all N_e + N_b draw from the BRDF, in lumo-cpu's plan the sequence's
    // points 2j and 2j + 1 at frame j (the pair's two samples).
    let near_delta = ne > 0u && sp.alpha <= NEAR_DELTA_ALPHA && !material_coat_is_rough(sp)
        && material_lobe_weights(sp, sf.v.z).x <= 0.0;
    let n_all = ne + nb;
    if near_delta {
        nb = n_all;
        ne = 0u;
    }
    let n_env = f32(ne);
    let n_brdf = f32(nb);
    let rot_e = sampling_pixel_rotation(globals.seed, px.x, px.y, SAMPLING_DIM_ENV_DIR);
    let rot_b = sampling_pixel_rotation(globals.seed, px.x, px.y, SAMPLING_DIM_BRDF_DIR);
    let rot_l = sampling_pixel_rotation(globals.seed, px.x, px.y, SAMPLING_DIM_LOBE).x;
    // The whole sets per frame (Hammersley points of N_e and N_b: stratified
    // for any N), or lumo-cpu's plan: frame j of P = max(N_e, N_b) draws
    // sample j of each set that has one, weighted P, taking the j-th point
    // of the (0, 2)-sequence (Φ₂(j), Sobol₂(j)) as lumo-cpu's reference
    // (pixel.rs) — the mean over the P frames is the CPU's sum. The lobe
    // choice is Φ₃(j) in both.
    var first = 0u;
    var first_b = 0u;
    var count_e = ne;
    var count_b = nb;
    var w = 1.0;
    if globals.plan_count > 0u {
        first = globals.plan_index;
        first_b = first;
        count_e = select(0u, 1u, first < ne);
        count_b = select(0u, 1u, first < nb);
        if near_delta {
            first_b = 2u * first;
            count_b = select(0u, 1u, first_b < n_all) + select(0u, 1u, first_b + 1u < n_all);
        }
        w = f32(globals.plan_count);
    }
    // lumo-cpu's plan pads the strategies: the j-th sample takes point
    // π(j) of its strategy's points, π a per-pixel permutation of their
    // count (sampling_permute; pixel.rs).
    let o_e = sampling_pixel_hash(globals.seed, px.x, px.y, SAMPLING_DIM_ENV_ORDER);
    let o_b = sampling_pixel_hash(globals.seed, px.x, px.y, SAMPLING_DIM_BRDF_ORDER);
    let plan = globals.plan_count > 0u;
    var sum = vec3<f32>(0.0);
    for (var k = first; k < first + count_e; k++) {
        let i = select(k, sampling_permute(k, ne, o_e), plan);
        let q = shade_reference_point(i, ne);
        let s = importance_sample(globals.env, sampling_cranley_patterson(q, rot_e));
        let d = environment_to_world(s.dir, globals.cos_rot, globals.sin_rot);
        sum += shade_reference_term(sp, sf, d, n_env, n_brdf, p, n);
    }
    for (var k = first_b; k < first_b + count_b; k++) {
        let i = select(k, sampling_permute(k, nb, o_b), plan);
        let q = shade_reference_point(i, nb);
        let choose = sampling_wrap_unit(sampling_radical_inverse3(i) + rot_l);
        let l = reference_brdf_sample(sp, sf.v, choose, sampling_cranley_patterson(q, rot_b));
        if l.z > 0.0 {
            sum += shade_reference_term(sp, sf, sampling_frame_to_world(sf.frame, l), n_env, n_brdf, p, n);
        }
    }
    sum *= w;
    // lumo's mirror coat, traced (a rough coat is a lobe of material_eval,
    // sampled above with the rest).
    if !material_coat_is_mirror(sp) {
        return sum;
    }
    let r = estimate_coat_mirror_dir(sp, sf);
    var lr = vec3<f32>(0.0);
    if shade_clear(scene_offset_origin(p, n, r), r, LIGHT_DISTANCE_FAR) {
        lr = shade_reference_radiance(r);
    }
    return sum + estimate_coat_mirror(sp, sf, lr);
}
