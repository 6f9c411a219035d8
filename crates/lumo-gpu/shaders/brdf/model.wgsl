// brdf/model.wgsl: twin of lumo-core/src/brdf/model.rs. A BRDF model is a
// choice of distribution, shadowing and diffuse lobe; the u32 tags
// (DISTRIBUTION_*, SHADOWING_*, DIFFUSE_*, BRDF_MODEL_*) are generated from
// the Rust enums in the prelude (src/shaders.rs).

// max(x, MIN_DOT): the lecture's clamp for dot products in denominators (brdf/mod.rs).
fn brdf_clamp_dot(x: f32) -> f32 {
    return max(x, MIN_DOT);
}

fn brdf_model_distribution(model: u32) -> u32 {
    switch model {
        case BRDF_MODEL_TRI_ACE: {
            return DISTRIBUTION_BLINN_PHONG;
        }
        default: {
            return DISTRIBUTION_GGX;
        }
    }
}

fn brdf_model_shadowing(model: u32) -> u32 {
    switch model {
        case BRDF_MODEL_UE4: {
            return SHADOWING_SCHLICK_GGX;
        }
        case BRDF_MODEL_FROSTBITE: {
            return SHADOWING_SMITH_CORRELATED;
        }
        case BRDF_MODEL_TRI_ACE: {
            return SHADOWING_TRI_ACE;
        }
        default: {
            return SHADOWING_COOK_TORRANCE;
        }
    }
}

fn brdf_model_diffuse(model: u32) -> u32 {
    switch model {
        case BRDF_MODEL_FROSTBITE: {
            return DIFFUSE_DISNEY_RENORMALIZED;
        }
        default: {
            return DIFFUSE_LAMBERT;
        }
    }
}
