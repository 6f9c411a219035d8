//! One pixel of the CPU renderer: the mean over its sub-pixel samples (a
//! box filter over the pixel's footprint), each a camera ray through its
//! own stratified position — the Halton (3, 5) points, Cranley-Patterson
//! rotated per pixel — shaded by the estimator of the render's mode.
//!
//! - **mc** and **prefiltered** shade the first surface a camera ray meets
//!   with no visibility beyond it (the lecture's real-time IBL: the
//!   environment and the lights reach every point); a glTF material's
//!   ambient occlusion scales the environment's terms, its emission adds.
//! - **reference** traces paths ([`crate::path`]): visibility, shadows and
//!   `bounces` scattering events.
//!
//! Spheres-only scenes find their camera-ray hits among the tile's
//! candidate spheres ([`crate::cull`]); scenes with meshes (and every
//! reference render's secondary rays) through the BVH of [`crate::trace`].

use crate::path::{FirstSample, PathContext};
use crate::shade::{shade, Shade};
use crate::trace::Tracer;
use crate::{cull, dim, subpixel, wrap01, RenderSettings};
use lumo_core::camera::CameraRays;
use lumo_core::environment::Environment;
use lumo_core::estimate::caps::CapSample;
use lumo_core::estimate::prefiltered::{self, PrefilteredIbl};
use lumo_core::estimate::{coat_mirror, mc, punctual, reference, Mode};
use lumo_core::glam::{Vec2, Vec3};
use lumo_core::sampling::{
    cranley_patterson, hammersley, pcg_hash, permute, pixel_hash, pixel_rotation, radical_inverse,
    radical_inverse_base2, sobol_dim2, Rng,
};
use lumo_core::scene::{HitObject, Scene};

/// What every pixel of a render shares.
pub struct PixelContext<'a> {
    pub scene: &'a Scene,
    pub env: &'a Environment,
    pub ibl: Option<&'a PrefilteredIbl>,
    pub settings: &'a RenderSettings,
    pub rays: CameraRays,
    /// The scene's BVH: for scenes with meshes, and the reference's paths.
    pub tracer: Option<&'a Tracer<'a>>,
    /// One pixel's angle at the image centre (radians), for texture footprints.
    pub pixel_angle: f32,
}

impl<'a> PixelContext<'a> {
    pub fn new(
        scene: &'a Scene,
        env: &'a Environment,
        ibl: Option<&'a PrefilteredIbl>,
        settings: &'a RenderSettings,
        tracer: Option<&'a Tracer<'a>>,
    ) -> PixelContext<'a> {
        PixelContext {
            scene,
            env,
            ibl,
            settings,
            rays: scene.camera.rays(scene.width, scene.height),
            tracer,
            pixel_angle: 2.0 * scene.camera.tan_half_vfov() / scene.height as f32,
        }
    }
}

/// A camera sample's first surface, or the background it sees.
#[derive(Clone, Copy)]
enum Primary {
    Surface(Shade, bool),
    Background(Vec3),
}

/// One pixel's value. `candidates`: the spheres its rays may hit
/// ([`cull::tile_candidates`]; unused where the BVH traces).
pub fn render_pixel(ctx: &PixelContext, candidates: &[usize], x: usize, y: usize) -> Vec3 {
    let (scene, env, settings, rays) = (ctx.scene, ctx.env, ctx.settings, &ctx.rays);
    let (xu, yu) = (x as u32, y as u32);
    let seed = settings.seed;
    let origin = rays.origin();
    let rot_lens = pixel_rotation(seed, xu, yu, dim::LENS);
    let reference = settings.mode == Mode::Reference;
    let use_bvh = !scene.meshes.is_empty();
    let pixel_seed = pcg_hash(seed ^ pcg_hash(xu ^ pcg_hash(yu)));
    let primary = |k: u32| -> Primary {
        let s = subpixel(k, seed);
        let (origin, d) = match &scene.lens {
            None => (origin, rays.direction(x as f32 + s.x, y as f32 + s.y)),
            Some(lens) => {
                let u = cranley_patterson(Vec2::new(radical_inverse::<7>(k), radical_inverse::<11>(k)), rot_lens);
                rays.lens_ray(x as f32 + s.x, y as f32 + s.y, lens, u)
            }
        };
        let hit = match (use_bvh, ctx.tracer) {
            (true, Some(t)) => t.hit(origin, d, pcg_hash(pixel_seed ^ k)),
            _ => cull::intersect(scene, candidates, origin, d),
        };
        match hit {
            None => Primary::Background(env.radiance(d)),
            Some(hit) => {
                // The reference filters textures with its sub-pixel samples
                // (lod 0); the real-time modes read the footprint's mip.
                let footprint = if reference { 0.0 } else { hit.t * ctx.pixel_angle };
                let mesh = matches!(hit.object, HitObject::Triangle { .. });
                Primary::Surface(shade(scene, &hit, -d, footprint, scene.brdf), mesh)
            }
        }
    };
    match settings.mode {
        Mode::Mc => {
            let o = &settings.mc;
            let (nd, ns) = (o.diffuse_samples, o.specular_samples);
            let k_total = nd.max(ns).max(1);
            let rot_d = pixel_rotation(seed, xu, yu, dim::DIFFUSE);
            let rot_s = pixel_rotation(seed, xu, yu, dim::SPECULAR);
            let (wd, ws) = (k_total as f32 / nd.max(1) as f32, k_total as f32 / ns.max(1) as f32);
            let mut acc = Vec3::ZERO;
            for k in 0..k_total {
                match primary(k) {
                    Primary::Background(bg) => acc += bg,
                    Primary::Surface(s, _) => {
                        let (sp, sf, p) = (&s.sp, &s.sf, s.position);
                        let mut ibl = coat_mirror(env, sp, sf);
                        if k < nd {
                            let u = cranley_patterson(hammersley(k, nd), rot_d);
                            ibl += mc::diffuse_sample(env, sp, sf, u, o) * wd;
                        }
                        if k < ns {
                            let u = cranley_patterson(hammersley(k, ns), rot_s);
                            // A rough coat's lobe samples with the specular points, as mc::shade.
                            ibl += (mc::specular_sample(env, sp, sf, u, o) + mc::coat_sample(env, sp, sf, u, o)) * ws;
                        }
                        // A glTF surface's occlusion scales the environment's
                        // terms, its emission adds (a sphere's are 1 and 0:
                        // exact in floats).
                        acc += punctual(&scene.lights, sp, sf, p);
                        acc += ibl * s.occlusion + s.emission;
                    }
                }
            }
            acc / k_total as f32
        }
        Mode::Prefiltered => {
            // No sampling in the shading: `subpixel_samples` sub-pixel positions
            // box-filter the pixel.
            let n = settings.subpixel_samples.max(1);
            let mut acc = Vec3::ZERO;
            for k in 0..n {
                match primary(k) {
                    Primary::Background(bg) => acc += bg,
                    Primary::Surface(s, _) => {
                        // Occlusion and emission as in mc (a sphere's 1 and 0: exact).
                        // The extracted lights' samples ride on the
                        // sub-pixel samples (estimate::caps).
                        if let Some(ibl) = ctx.ibl {
                            let cs = CapSample::at_pixel(seed, xu, yu, k);
                            acc += prefiltered::shade_sample(ibl, &s.sp, &s.sf, cs) * s.occlusion;
                        }
                        acc += punctual(&scene.lights, &s.sp, &s.sf, s.position);
                        acc += s.emission;
                    }
                }
            }
            acc / n as f32
        }
        Mode::Reference => {
            // Randomised quasi-Monte Carlo, multi-sample MIS at the first
            // vertex: even samples draw from the environment, odd ones from
            // the BRDF (balance heuristic with c_env = n_env/N) — both from
            // the BRDF where the hit's lobe is a near-delta one
            // (reference::env_fraction). Each strategy's j-th sample takes
            // its direction from point π(j) of the (0, 2)-sequence (Φ₂, Sobol₂)
            // and its lobe choice from Φ₃(π(j)), π a per-pixel random
            // permutation of the strategy's count (sampling::permute: the
            // points' set is unchanged, their pairing with the positions
            // decorrelated — with π the identity, the Halton positions' and
            // the base-2 directions' digits of one index correlate, and the
            // noise at equal samples was up to 3× the variance), all
            // Cranley-Patterson rotated per pixel and strategy: every sample
            // is uniformly distributed (unbiased) and each strategy's
            // samples are stratified. Sub-pixel positions: the Halton (3, 5)
            // points of j. Later vertices: crate::path.
            let n = settings.reference_spp.max(1);
            let env_ok = env.sampler.is_valid();
            let n_env = if env_ok { n.div_ceil(2) } else { 0 };
            let c_env = n_env as f32 / n as f32;
            let r_env = pixel_rotation(seed, xu, yu, dim::ENV_DIR);
            let r_brdf = pixel_rotation(seed, xu, yu, dim::BRDF_DIR);
            let r_lobe = pixel_rotation(seed, xu, yu, dim::LOBE).x;
            let (o_env, o_brdf) = (
                pixel_hash(seed, xu, yu, dim::ENV_ORDER),
                pixel_hash(seed, xu, yu, dim::BRDF_ORDER),
            );
            let tracer = ctx.tracer.expect("the reference mode traces with a BVH");
            let paths = PathContext {
                tracer,
                env,
                bounces: settings.bounces.max(1),
            };
            let pixel_index = (yu as u64) * scene.width as u64 + xu as u64;
            let mut acc = Vec3::ZERO;
            // Both strategies' j-th samples share sub-pixel point j (so each
            // strategy sees a whole stratified set of positions): its camera
            // ray is traced and shaded once for the pair.
            let mut shared: Option<(u32, Primary)> = None;
            for k in 0..n {
                let j = if env_ok { k / 2 } else { k };
                let hit = match shared {
                    Some((sj, h)) if sj == j => h,
                    _ => {
                        let h = primary(j);
                        shared = Some((j, h));
                        h
                    }
                };
                match hit {
                    Primary::Background(bg) => acc += bg,
                    Primary::Surface(s, mesh) => {
                        // Where the point's lobe gains nothing from the
                        // environment strategy (reference::env_fraction),
                        // both samples of the pair draw from the BRDF: the
                        // sequence's points 2j and 2j + 1.
                        let here_env = env_ok && reference::env_fraction(env, &s.sp, s.sf.v.z) > 0.0;
                        let use_env = here_env && k % 2 == 0;
                        let (c_env, i) = if here_env { (c_env, j) } else { (0.0, k) };
                        // Padding: each strategy's points in a per-pixel
                        // random order over the positions (sampling::permute).
                        let (m, key) = if !here_env {
                            (n, o_brdf)
                        } else if use_env {
                            (n_env, o_env)
                        } else {
                            (n - n_env, o_brdf)
                        };
                        let i = permute(i, m, key);
                        let p = Vec2::new(radical_inverse_base2(i), sobol_dim2(i));
                        let u = cranley_patterson(p, if use_env { r_env } else { r_brdf });
                        let lobe = wrap01(radical_inverse::<3>(i) + r_lobe);
                        let mut rng = Rng::new(seed as u64 ^ 0x9e37_79b9_7f4a_7c15, (pixel_index << 24) | k as u64);
                        let first = FirstSample {
                            use_env,
                            c_env,
                            lobe,
                            u,
                        };
                        acc += paths.first_vertex(&s, mesh, first, &mut rng);
                    }
                }
            }
            acc / n as f32
        }
    }
}
