//! The reference mode as a path tracer: the ground truth of the scene's
//! light transport, visibility included — objects shadow and light each
//! other, meshes shadow themselves — up to `bounces` scattering events
//! (1: direct lighting only, as Mitsuba's `max_depth = 2`).
//!
//! At every surface vertex:
//! - the emission of a glTF emissive surface the path arrives at;
//! - every punctual light through a shadow ray (next-event estimation);
//! - the clear coat's mirror (a delta lobe): at the first vertex traced
//!   deterministically with weight c·F_c(n·v) — lumo's exact coat term —,
//!   at later ones chosen with that probability (its weight then 1);
//! - one direction from the mixture of environment importance sampling
//!   and BRDF sampling, weighted f (n·l) / (c_env p_env + (1 − c_env) p_brdf)
//!   (one-sample MIS with the balance heuristic, Veach 1997 §9.2.4; c_env =
//!   ½ where the map can be sampled, 0 for a near-delta lobe alone —
//!   `reference::env_fraction`): a ray that escapes picks up the
//!   environment's radiance, one that hits a surface carries the weight on
//!   to the next vertex.
//!
//! The first vertex's strategy and uniforms come from the pixel's
//! stratified sequence (lumo-cpu's (0, 2)-sequence per strategy); later
//! vertices draw from a PCG stream of (seed, pixel, sample). A direction
//! below the geometric surface carries nothing (light does not come through
//! a surface from behind its shading normal). Rays leave a surface from an
//! origin moved off it (`trace::offset_origin`).
//!
//! On a single sphere nothing is occluded and every term is the arithmetic
//! of `lumo_core::estimate::reference::sample_strategy`: a one-bounce
//! render of such a scene equals the estimator without visibility but for
//! the order of the sums (tests/path.rs).

use crate::shade::{shade, Shade};
use crate::trace::Tracer;
use lumo_core::environment::Environment;
use lumo_core::estimate::reference::{brdf_pdf, brdf_sample_with, env_fraction};
use lumo_core::estimate::{coat_mirror, ShadingFrame};
use lumo_core::glam::{Vec2, Vec3};
use lumo_core::sampling::{reflect, Rng};
use lumo_core::scene::{offset_origin, HitObject};

/// What a path needs of the scene.
pub struct PathContext<'a> {
    pub tracer: &'a Tracer<'a>,
    pub env: &'a Environment,
    pub bounces: u32,
}

/// The first vertex's direction sample: its strategy, the environment
/// strategy's share, the lobe choice and the direction's uniforms.
#[derive(Clone, Copy, Debug)]
pub struct FirstSample {
    pub use_env: bool,
    pub c_env: f32,
    pub lobe: f32,
    pub u: Vec2,
}

impl PathContext<'_> {
    /// Punctual lights at `s`, each through a shadow ray.
    fn lights(&self, s: &Shade, seed: u32) -> Vec3 {
        let mut sum = Vec3::ZERO;
        for light in &self.tracer.scene.lights {
            if let Some(ls) = light.illuminate(s.position) {
                let l = s.sf.frame.to_local(ls.l);
                if l.z > 0.0 && ls.l.dot(s.geometric_normal) > 0.0 {
                    let o = offset_origin(s.position, s.geometric_normal, ls.l);
                    let dist = light.distance(o);
                    if self.tracer.clear(o, ls.l, dist, seed) {
                        sum += s.sp.eval(s.sf.v, l) * ls.irradiance * l.z;
                    }
                }
            }
        }
        sum
    }

    /// Radiance arriving along direction `d` from origin `o`, with
    /// `depth` scattering events still allowed.
    fn incoming(&self, o: Vec3, d: Vec3, depth: u32, rng: &mut Rng) -> Vec3 {
        match self.tracer.hit(o, d, rng.next_u32()) {
            None => self.env.radiance(d),
            Some(hit) => {
                let model = self.tracer.scene.brdf;
                let s = shade(self.tracer.scene, &hit, -d, 0.0, model);
                if depth == 0 {
                    s.emission
                } else {
                    s.emission + self.vertex(&s, matches!(hit.object, HitObject::Triangle { .. }), depth, rng)
                }
            }
        }
    }

    /// The light a later vertex scatters towards the path (punctual lights,
    /// the coat's mirror or one mixture sample), `depth` ≥ 1 events left
    /// including this one.
    fn vertex(&self, s: &Shade, mesh: bool, depth: u32, rng: &mut Rng) -> Vec3 {
        let mut sum = self.lights(s, rng.next_u32());
        let coat = if s.sp.coat_is_mirror() {
            s.sp.coat_reflectance(s.sp.coat_n_dot_v(s.sf.v))
        } else {
            0.0
        };
        if coat > 0.0 && rng.next_f32() < coat {
            let r = s.sf.frame.to_world(reflect(s.sf.v, s.sp.coat_normal));
            if !mesh || r.dot(s.geometric_normal) > 0.0 {
                let o = offset_origin(s.position, s.geometric_normal, r);
                sum += self.incoming(o, r, depth - 1, rng);
            }
            return sum;
        }
        let c_env = env_fraction(self.env, &s.sp, s.sf.v.z);
        let use_env = rng.next_f32() < c_env;
        let lobe = rng.next_f32();
        let u = rng.next_vec2();
        let scatter = self.scatter(s, mesh, use_env, c_env, lobe, u, depth, rng);
        // The mirror was not taken: the rest of the BRDF, weighted by 1/(1 − c F_c).
        sum + scatter / (1.0 - coat)
    }

    /// One mixture sample's contribution f L (n·l) / p_mix (without the
    /// coat's mirror).
    #[allow(clippy::too_many_arguments)]
    fn scatter(
        &self,
        s: &Shade,
        mesh: bool,
        use_env: bool,
        c_env: f32,
        lobe: f32,
        u: Vec2,
        depth: u32,
        rng: &mut Rng,
    ) -> Vec3 {
        let sf: &ShadingFrame = &s.sf;
        let (l_world, l_local) = if use_env {
            let (d, _) = self.env.sample(u);
            (d, sf.frame.to_local(d))
        } else {
            match brdf_sample_with(&s.sp, sf.v, lobe, u) {
                Some(l) => (sf.frame.to_world(l), l),
                None => return Vec3::ZERO,
            }
        };
        if l_local.z <= 0.0 || (mesh && l_world.dot(s.geometric_normal) <= 0.0) {
            return Vec3::ZERO;
        }
        let f = s.sp.eval(sf.v, l_local);
        if f == Vec3::ZERO {
            return Vec3::ZERO;
        }
        let pdf = (1.0 - c_env) * brdf_pdf(&s.sp, sf.v, l_local) + c_env * self.env.pdf(l_world);
        if pdf <= 0.0 {
            return Vec3::ZERO;
        }
        let o = offset_origin(s.position, s.geometric_normal, l_world);
        f * self.incoming(o, l_world, depth - 1, rng) * (l_local.z / pdf)
    }

    /// A camera sample's radiance at its first hit `s` (its emission, the
    /// lights, the exact coat mirror and the first direction `first`), then
    /// the rest of the path from `rng`.
    pub fn first_vertex(&self, s: &Shade, mesh: bool, first: FirstSample, rng: &mut Rng) -> Vec3 {
        let mut acc = s.emission + self.lights(s, rng.next_u32());
        // The coat's mirror, traced: lumo's exact term where it escapes (a
        // rough glTF coat is a lobe of `eval`, sampled with the rest).
        if s.sp.coat_is_mirror() {
            let r = s.sf.frame.to_world(reflect(s.sf.v, s.sp.coat_normal));
            let o = offset_origin(s.position, s.geometric_normal, r);
            match self.tracer.hit(o, r, rng.next_u32()) {
                None => acc += coat_mirror(self.env, &s.sp, &s.sf),
                Some(_) if self.bounces > 1 && (!mesh || r.dot(s.geometric_normal) > 0.0) => {
                    acc +=
                        self.incoming(o, r, self.bounces - 1, rng) * s.sp.coat_reflectance(s.sp.coat_n_dot_v(s.sf.v));
                }
                Some(_) => {}
            }
        }
        acc + self.scatter(
            s,
            mesh,
            first.use_env,
            first.c_env,
            first.lobe,
            first.u,
            self.bounces,
            rng,
        )
    }
}
