//! The WGSL library: one file per lumo-core module (shaders/ mirrors
//! crates/lumo-core/src), functions named as their Rust twins prefixed by
//! module (`brdf_d_ggx` ↔ `brdf::distribution::d_ggx`, `sampling_hammersley`
//! ↔ `sampling::hammersley`, `material_eval` ↔ `SurfacePoint::eval`).
//!
//! WGSL has no includes, so a program is composed by concatenation: the
//! [`prelude`] of constants (generated here from the Rust values, never
//! copied), then the modules a pipeline needs with everything they depend
//! on, always in the canonical order of [`Module::ALL`] — the order of
//! lumo-core's own layering (math, colour, the BRDF terms, sampling,
//! environments, materials, lights, the bakes' lookups, estimators, then
//! the display's tone map). WGSL itself does not care about declaration
//! order; the fixed order keeps compositions reproducible and naga's error
//! locations stable.
//!
//! Adding a shader module touches: the `.wgsl` file, [`Module`] (variant,
//! `ALL`, `path`, `source`, `deps`), and, for a function with a Rust twin,
//! its parity test (tests/parity_<concept>.rs, harness in tests/common).

use lumo_core::bake::roughness::RoughnessMapping;
use lumo_core::bake::sh;
use lumo_core::brdf::{Diffuse, Distribution, Shadowing, MIN_ALPHA, MIN_DOT};
use lumo_core::color::LUMINANCE_WEIGHTS;
use lumo_core::environment::cube;
use lumo_core::material::COAT_LOBE;
use lumo_core::tonemap::{self, Tonemap};
use std::f32::consts::{FRAC_1_PI, FRAC_PI_2, PI, TAU};
use std::fmt::Write;

use crate::material_textures as mt;
use crate::prefiltered;
use crate::types::{self, roughness_mapping_tag};
use crate::types::{diffuse_tag, distribution_tag, light_kind_tag, shadowing_tag, tonemap_tag, LightKind};
use lumo_core::estimate::Mode;
use lumo_core::material::AlphaMode;
use lumo_core::sampling::dim;
use lumo_core::scene::RAY_T_MIN;
use lumo_core::texture::Wrap;

/// One WGSL file of the library.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Module {
    Math,
    Color,
    BrdfFresnel,
    BrdfDistribution,
    BrdfShadowing,
    BrdfDiffuse,
    BrdfModel,
    Sampling,
    Camera,
    Scene,
    Mask,
    Texture,
    EnvironmentEquirect,
    EnvironmentCube,
    Environment,
    EnvironmentImportance,
    Material,
    MaterialTextures,
    Light,
    BakeDfg,
    BakeSh,
    BakePrefilter,
    Estimate,
    Mc,
    Reference,
    Caps,
    Prefiltered,
    Tonemap,
}

impl Module {
    /// Every module, in composition order.
    pub const ALL: [Module; 28] = [
        Module::Math,
        Module::Color,
        Module::BrdfFresnel,
        Module::BrdfDistribution,
        Module::BrdfShadowing,
        Module::BrdfDiffuse,
        Module::BrdfModel,
        Module::Sampling,
        Module::Camera,
        Module::Scene,
        Module::Mask,
        Module::Texture,
        Module::EnvironmentEquirect,
        Module::EnvironmentCube,
        Module::Environment,
        Module::EnvironmentImportance,
        Module::Material,
        Module::MaterialTextures,
        Module::Light,
        Module::BakeDfg,
        Module::BakeSh,
        Module::BakePrefilter,
        Module::Estimate,
        Module::Mc,
        Module::Reference,
        Module::Caps,
        Module::Prefiltered,
        Module::Tonemap,
    ];

    /// Path under shaders/, and the lumo-core module it mirrors.
    pub fn path(self) -> &'static str {
        match self {
            Module::Math => "math.wgsl",
            Module::Color => "color.wgsl",
            Module::BrdfFresnel => "brdf/fresnel.wgsl",
            Module::BrdfDistribution => "brdf/distribution.wgsl",
            Module::BrdfShadowing => "brdf/shadowing.wgsl",
            Module::BrdfDiffuse => "brdf/diffuse.wgsl",
            Module::BrdfModel => "brdf/model.wgsl",
            Module::Sampling => "sampling.wgsl",
            Module::Camera => "camera.wgsl",
            Module::Scene => "scene.wgsl",
            Module::Mask => "mask.wgsl",
            Module::Texture => "texture.wgsl",
            Module::EnvironmentEquirect => "environment/equirect.wgsl",
            Module::EnvironmentCube => "environment/cube.wgsl",
            Module::Environment => "environment/environment.wgsl",
            Module::EnvironmentImportance => "environment/importance.wgsl",
            Module::Material => "material.wgsl",
            Module::MaterialTextures => "material/textures.wgsl",
            Module::Light => "light.wgsl",
            Module::Estimate => "estimate/estimate.wgsl",
            Module::BakeDfg => "bake/dfg.wgsl",
            Module::BakeSh => "bake/sh.wgsl",
            Module::BakePrefilter => "bake/prefilter.wgsl",
            Module::Mc => "estimate/mc.wgsl",
            Module::Reference => "estimate/reference.wgsl",
            Module::Caps => "estimate/caps.wgsl",
            Module::Prefiltered => "estimate/prefiltered.wgsl",
            Module::Tonemap => "tonemap.wgsl",
        }
    }

    /// The file's text.
    pub fn source(self) -> &'static str {
        match self {
            Module::Math => include_str!("../shaders/math.wgsl"),
            Module::Color => include_str!("../shaders/color.wgsl"),
            Module::BrdfFresnel => include_str!("../shaders/brdf/fresnel.wgsl"),
            Module::BrdfDistribution => include_str!("../shaders/brdf/distribution.wgsl"),
            Module::BrdfShadowing => include_str!("../shaders/brdf/shadowing.wgsl"),
            Module::BrdfDiffuse => include_str!("../shaders/brdf/diffuse.wgsl"),
            Module::BrdfModel => include_str!("../shaders/brdf/model.wgsl"),
            Module::Sampling => include_str!("../shaders/sampling.wgsl"),
            Module::Camera => include_str!("../shaders/camera.wgsl"),
            Module::Scene => include_str!("../shaders/scene.wgsl"),
            Module::Mask => include_str!("../shaders/mask.wgsl"),
            Module::Texture => include_str!("../shaders/texture.wgsl"),
            Module::EnvironmentEquirect => include_str!("../shaders/environment/equirect.wgsl"),
            Module::EnvironmentCube => include_str!("../shaders/environment/cube.wgsl"),
            Module::Environment => include_str!("../shaders/environment/environment.wgsl"),
            Module::EnvironmentImportance => include_str!("../shaders/environment/importance.wgsl"),
            Module::Material => include_str!("../shaders/material.wgsl"),
            Module::MaterialTextures => include_str!("../shaders/material/textures.wgsl"),
            Module::Light => include_str!("../shaders/light.wgsl"),
            Module::Estimate => include_str!("../shaders/estimate/estimate.wgsl"),
            Module::BakeDfg => include_str!("../shaders/bake/dfg.wgsl"),
            Module::BakeSh => include_str!("../shaders/bake/sh.wgsl"),
            Module::BakePrefilter => include_str!("../shaders/bake/prefilter.wgsl"),
            Module::Mc => include_str!("../shaders/estimate/mc.wgsl"),
            Module::Reference => include_str!("../shaders/estimate/reference.wgsl"),
            Module::Caps => include_str!("../shaders/estimate/caps.wgsl"),
            Module::Prefiltered => include_str!("../shaders/estimate/prefiltered.wgsl"),
            Module::Tonemap => include_str!("../shaders/tonemap.wgsl"),
        }
    }

    /// The modules whose functions this one calls (the prelude is implied).
    pub fn deps(self) -> &'static [Module] {
        use Module::*;
        match self {
            Math | Color | BrdfModel | EnvironmentCube | Light | Tonemap | BakeDfg | BakeSh | Camera | Mask
            | Texture => &[],
            BrdfFresnel | BrdfDistribution | BrdfDiffuse | EnvironmentEquirect | Environment | Scene => &[Math],
            EnvironmentImportance => &[Math, EnvironmentEquirect],
            BrdfShadowing => &[BrdfDistribution],
            Sampling => &[Math, BrdfDistribution, BrdfShadowing],
            Material => &[
                Color,
                BrdfFresnel,
                BrdfDistribution,
                BrdfShadowing,
                BrdfDiffuse,
                BrdfModel,
                Sampling,
            ],
            MaterialTextures => &[Texture, Sampling, Material],
            Estimate => &[Sampling, Material, Light],
            Mc => &[Sampling, Material, Estimate],
            Reference => &[Sampling, Material],
            Caps => &[Sampling, Material, Estimate, Reference],
            Prefiltered => &[Environment, Material, BakeDfg, BakeSh, Estimate, Caps],
            BakePrefilter => &[EnvironmentCube, Sampling],
        }
    }
}

impl Module {
    /// Whether the module declares a resource binding (environment/
    /// importance.wgsl's `env_tables`, texture.wgsl's `material_texels`)
    /// or depends on one that does: such a module belongs only in the
    /// pipelines that bind it, not in [`library`].
    pub fn declares_bindings(self) -> bool {
        matches!(
            self,
            Module::EnvironmentImportance | Module::Texture | Module::MaterialTextures
        )
    }
}

/// A pipeline's shader program: library modules (with everything they
/// depend on) and the pipeline's own entry files, after the prelude.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Program {
    /// The renderer's shading pass (background, depth pre-pass, spheres).
    Shade,
    /// The renderer's running mean.
    Accumulate,
    /// Exposure, tone map, sRGB encode into a colour target.
    Display,
    /// The bake's per-mip prefilter kernel.
    Prefilter,
    /// The environment upload's 2×2 box mips.
    Mips,
}

impl Program {
    pub const ALL: [Program; 5] = [
        Program::Shade,
        Program::Accumulate,
        Program::Display,
        Program::Prefilter,
        Program::Mips,
    ];

    /// The library modules the entry files call.
    pub fn modules(self) -> &'static [Module] {
        match self {
            Program::Shade => &[
                Module::Camera,
                Module::Scene,
                Module::Mask,
                Module::MaterialTextures,
                Module::Environment,
                Module::EnvironmentEquirect,
                Module::EnvironmentImportance,
                Module::Mc,
                Module::Reference,
                Module::Caps,
                Module::Prefiltered,
            ],
            Program::Accumulate | Program::Mips => &[],
            Program::Display => &[Module::Tonemap, Module::Color],
            Program::Prefilter => &[Module::BakePrefilter],
        }
    }

    /// The entry files (path under shaders/, text), in composition order.
    pub fn files(self) -> &'static [(&'static str, &'static str)] {
        match self {
            Program::Shade => &[
                ("render/shade.wgsl", include_str!("../shaders/render/shade.wgsl")),
                (
                    "render/shade_reference.wgsl",
                    include_str!("../shaders/render/shade_reference.wgsl"),
                ),
                (
                    "render/shade_mesh.wgsl",
                    include_str!("../shaders/render/shade_mesh.wgsl"),
                ),
            ],
            Program::Accumulate => &[(
                "render/accumulate.wgsl",
                include_str!("../shaders/render/accumulate.wgsl"),
            )],
            Program::Display => &[("render/display.wgsl", include_str!("../shaders/render/display.wgsl"))],
            Program::Prefilter => &[(
                "bake/prefilter_kernel.wgsl",
                include_str!("../shaders/bake/prefilter_kernel.wgsl"),
            )],
            Program::Mips => &[(
                "environment/mips_kernel.wgsl",
                include_str!("../shaders/environment/mips_kernel.wgsl"),
            )],
        }
    }

    /// The whole program text.
    pub fn source(self) -> String {
        let mut s = compose(self.modules());
        for (path, text) in self.files() {
            let _ = write!(s, "\n// ---- shaders/{path} ----\n{text}");
        }
        s
    }
}

/// `text` with the one occurrence of `from` replaced by `to`, or an error
/// naming the marker: a shader variant made by replacement must not
/// silently come out unchanged when the WGSL is reformatted.
pub fn replace_once(text: &str, from: &str, to: &str) -> Result<String, String> {
    match text.matches(from).count() {
        1 => Ok(text.replacen(from, to, 1)),
        n => Err(format!("shader variant: expected one {from:?} in the WGSL, found {n}")),
    }
}

/// A constant shared by Rust and WGSL.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ConstValue {
    F32(f32),
    U32(u32),
    Vec3([f32; 3]),
}

/// Every constant of the prelude, with the Rust value it is generated from.
pub fn constants() -> Vec<(&'static str, ConstValue)> {
    use ConstValue::*;
    let mut c = vec![
        ("PI", F32(PI)),
        ("TAU", F32(TAU)),
        ("FRAC_1_PI", F32(FRAC_1_PI)),
        ("FRAC_PI_2", F32(FRAC_PI_2)),
        ("MIN_DOT", F32(MIN_DOT)),
        ("MIN_ALPHA", F32(MIN_ALPHA)),
        (
            "NEAR_DELTA_ALPHA",
            F32(lumo_core::estimate::reference::NEAR_DELTA_ALPHA),
        ),
        ("LUMINANCE_WEIGHTS", Vec3(LUMINANCE_WEIGHTS.to_array())),
        ("DISTRIBUTION_GGX", U32(distribution_tag(Distribution::Ggx))),
        ("DISTRIBUTION_BECKMANN", U32(distribution_tag(Distribution::Beckmann))),
        (
            "DISTRIBUTION_BLINN_PHONG",
            U32(distribution_tag(Distribution::BlinnPhong)),
        ),
        ("DIFFUSE_LAMBERT", U32(diffuse_tag(Diffuse::Lambert))),
        (
            "DIFFUSE_DISNEY_RENORMALIZED",
            U32(diffuse_tag(Diffuse::DisneyRenormalized)),
        ),
        ("CUBE_FACE_POS_X", U32(cube::FACE_POS_X as u32)),
        ("CUBE_FACE_NEG_X", U32(cube::FACE_NEG_X as u32)),
        ("CUBE_FACE_POS_Y", U32(cube::FACE_POS_Y as u32)),
        ("CUBE_FACE_NEG_Y", U32(cube::FACE_NEG_Y as u32)),
        ("CUBE_FACE_POS_Z", U32(cube::FACE_POS_Z as u32)),
        ("CUBE_FACE_NEG_Z", U32(cube::FACE_NEG_Z as u32)),
    ];
    for s in Shadowing::ALL {
        c.push((shadowing_const_name(s), U32(shadowing_tag(s))));
    }
    for k in LightKind::ALL {
        c.push((light_kind_const_name(k), U32(light_kind_tag(k))));
    }
    for t in Tonemap::ALL {
        c.push((tonemap_const_name(t), U32(tonemap_tag(t))));
    }
    // bake/sh.wgsl's basis constants and clamped-cosine band weights
    // (Ramamoorthi & Hanrahan 2001, eqs. 3 and 7), prefiltered.wgsl's tags,
    // fixed array sizes and the coat lobe's table.
    c.extend([
        ("SH_Y00", F32(sh::Y00)),
        ("SH_Y1", F32(sh::Y1)),
        ("SH_Y2_OFF", F32(sh::Y2_OFF)),
        ("SH_Y20", F32(sh::Y20)),
        ("SH_Y22", F32(sh::Y22)),
        ("SH_A_HAT_0", F32(sh::A_HAT[0])),
        ("SH_A_HAT_1", F32(sh::A_HAT[1])),
        ("SH_A_HAT_2", F32(sh::A_HAT[2])),
        (
            "ROUGHNESS_MAPPING_LINEAR",
            U32(roughness_mapping_tag(&RoughnessMapping::Linear)),
        ),
        (
            "ROUGHNESS_MAPPING_TABLE",
            U32(roughness_mapping_tag(&RoughnessMapping::Table(Vec::new()))),
        ),
        ("PREFILTERED_MAX_MIPS", U32(prefiltered::MAX_MIPS as u32)),
        ("PREFILTERED_MAX_DFG_TABLES", U32(prefiltered::MAX_DFG_TABLES as u32)),
        ("PREFILTERED_MAX_CAPS", U32(prefiltered::MAX_CAPS as u32)),
        // The rough clear coat's (distribution, shadowing), whose DFG table
        // the split sum's coat term reads (lumo-core's material::COAT_LOBE).
        ("COAT_LOBE_DISTRIBUTION", U32(distribution_tag(COAT_LOBE.0))),
        ("COAT_LOBE_SHADOWING", U32(shadowing_tag(COAT_LOBE.1))),
    ]);
    // The estimator and mask tags of the shading pass, the sampling
    // dimensions of the per-pixel rotations (lumo-cpu's, so one GPU frame
    // reproduces the CPU's sample pattern), the ray's t_min.
    for m in [Mode::Mc, Mode::Reference, Mode::Prefiltered] {
        c.push((estimator_const_name(m), U32(types::estimator_tag(m))));
    }
    c.extend([
        ("MASK_NONE", U32(types::MASK_NONE)),
        ("MASK_CONSTANT", U32(types::MASK_CONSTANT)),
        ("MASK_STRIPES", U32(types::MASK_STRIPES)),
        ("MASK_CHECKER", U32(types::MASK_CHECKER)),
        ("MASK_GRADIENT", U32(types::MASK_GRADIENT)),
        ("MASK_IMAGE", U32(types::MASK_IMAGE)),
        ("SAMPLING_DIM_DIFFUSE", U32(dim::DIFFUSE)),
        ("SAMPLING_DIM_SPECULAR", U32(dim::SPECULAR)),
        ("SAMPLING_DIM_ENV_DIR", U32(dim::ENV_DIR)),
        ("SAMPLING_DIM_BRDF_DIR", U32(dim::BRDF_DIR)),
        ("SAMPLING_DIM_LOBE", U32(dim::LOBE)),
        ("SAMPLING_DIM_CAP_DIR", U32(dim::CAP_DIR)),
        ("SAMPLING_DIM_CAP_BRDF", U32(dim::CAP_BRDF)),
        ("SAMPLING_DIM_CAP_LOBE", U32(dim::CAP_LOBE)),
        ("SAMPLING_DIM_ENV_ORDER", U32(dim::ENV_ORDER)),
        ("SAMPLING_DIM_BRDF_ORDER", U32(dim::BRDF_ORDER)),
        ("SCENE_T_MIN", F32(RAY_T_MIN)),
        ("LIGHT_DISTANCE_FAR", F32(lumo_core::light::DISTANCE_FAR)),
        ("TEXTURE_WRAP_REPEAT", U32(mt::wrap_tag(Wrap::Repeat))),
        ("TEXTURE_WRAP_CLAMP_TO_EDGE", U32(mt::wrap_tag(Wrap::ClampToEdge))),
        ("TEXTURE_WRAP_MIRRORED_REPEAT", U32(mt::wrap_tag(Wrap::MirroredRepeat))),
        ("TEXTURE_NONE", U32(mt::TEXTURE_NONE)),
        ("TEXTURE_MAX_LEVELS", U32(mt::MAX_LEVELS as u32)),
        ("MATERIAL_SLOT_COUNT", U32(mt::SLOT_COUNT as u32)),
        ("ALPHA_MODE_OPAQUE", U32(mt::alpha_mode_tag(&AlphaMode::Opaque))),
        (
            "ALPHA_MODE_MASK",
            U32(mt::alpha_mode_tag(&AlphaMode::Mask { cutoff: 0.5 })),
        ),
        ("ALPHA_MODE_BLEND", U32(mt::alpha_mode_tag(&AlphaMode::Blend))),
    ]);
    for (i, name) in mt::slot_names().into_iter().enumerate() {
        c.push((name, U32(i as u32)));
    }
    for (name, index) in crate::bindings::constants() {
        c.push((name, U32(index)));
    }
    c.push(("AGX_MIN_EV", F32(tonemap::AGX_MIN_EV)));
    c.push(("AGX_MAX_EV", F32(tonemap::AGX_MAX_EV)));
    // The AgX matrices, column by column (`NAME_C0..C2`).
    let agx = [
        (
            [
                "AGX_SRGB_TO_REC2020_C0",
                "AGX_SRGB_TO_REC2020_C1",
                "AGX_SRGB_TO_REC2020_C2",
            ],
            tonemap::AGX_SRGB_TO_REC2020,
        ),
        (
            [
                "AGX_REC2020_TO_SRGB_C0",
                "AGX_REC2020_TO_SRGB_C1",
                "AGX_REC2020_TO_SRGB_C2",
            ],
            tonemap::AGX_REC2020_TO_SRGB,
        ),
        (["AGX_INSET_C0", "AGX_INSET_C1", "AGX_INSET_C2"], tonemap::AGX_INSET),
        (["AGX_OUTSET_C0", "AGX_OUTSET_C1", "AGX_OUTSET_C2"], tonemap::AGX_OUTSET),
    ];
    for (names, m) in agx {
        for (col, name) in names.into_iter().enumerate() {
            c.push((name, Vec3(mat3_column(m, col))));
        }
    }
    c
}

/// Column `col` of a row-major f64 matrix of lumo-core's tonemap, rounded to
/// f32 entry by entry as lumo-core's own `to_mat3` builds its glam `Mat3`
/// (so WGSL's `mat3x3(c0, c1, c2)` equals the matrix Rust multiplies by).
fn mat3_column(m: [[f64; 3]; 3], col: usize) -> [f32; 3] {
    [m[0][col] as f32, m[1][col] as f32, m[2][col] as f32]
}

fn estimator_const_name(m: Mode) -> &'static str {
    match m {
        Mode::Mc => "ESTIMATOR_MC",
        Mode::Reference => "ESTIMATOR_REFERENCE",
        Mode::Prefiltered => "ESTIMATOR_PREFILTERED",
    }
}

fn light_kind_const_name(k: LightKind) -> &'static str {
    match k {
        LightKind::Directional => "LIGHT_DIRECTIONAL",
        LightKind::Point => "LIGHT_POINT",
        LightKind::Spot => "LIGHT_SPOT",
    }
}

fn tonemap_const_name(t: Tonemap) -> &'static str {
    match t {
        Tonemap::Clamp => "TONEMAP_CLAMP",
        Tonemap::Reinhard => "TONEMAP_REINHARD",
        Tonemap::Aces => "TONEMAP_ACES",
        Tonemap::Agx => "TONEMAP_AGX",
        Tonemap::PbrNeutral => "TONEMAP_PBR_NEUTRAL",
    }
}

fn shadowing_const_name(s: Shadowing) -> &'static str {
    match s {
        Shadowing::CookTorrance => "SHADOWING_COOK_TORRANCE",
        Shadowing::SmithSeparable => "SHADOWING_SMITH_SEPARABLE",
        Shadowing::SmithCorrelated => "SHADOWING_SMITH_CORRELATED",
        Shadowing::SchlickGgx => "SHADOWING_SCHLICK_GGX",
        Shadowing::TriAce => "SHADOWING_TRI_ACE",
    }
}

/// A WGSL f32 literal that parses back to exactly `x` (Rust's shortest
/// round-trip decimal with the `f` suffix; tests/validate.rs checks the bits).
/// Where that decimal lies beyond `x` in magnitude and beyond the f32 range
/// (f32::MAX's shortest form, 3.4028235e38, is above f32::MAX), the exact
/// decimal of `x` instead: naga rounds such a literal to f32::MAX, but
/// Chrome's WGSL compiler (Tint) refuses it as "cannot be represented as
/// f32", which would break every shader in a browser page.
fn f32_literal(x: f32) -> String {
    let short = format!("{x:?}");
    match short.parse::<f64>() {
        Ok(d) if d.abs() > f32::MAX as f64 => format!("{:?}f", x as f64),
        _ => format!("{short}f"),
    }
}

/// The generated prelude: every [`constants`] entry as a WGSL `const`.
pub fn prelude() -> String {
    let mut s = String::from("// prelude: generated by lumo-gpu/src/shaders.rs from lumo-core's values.\n");
    for (name, value) in constants() {
        let _ = match value {
            ConstValue::F32(x) => writeln!(s, "const {name}: f32 = {};", f32_literal(x)),
            ConstValue::U32(x) => writeln!(s, "const {name}: u32 = {x}u;"),
            ConstValue::Vec3([x, y, z]) => writeln!(
                s,
                "const {name}: vec3<f32> = vec3<f32>({}, {}, {});",
                f32_literal(x),
                f32_literal(y),
                f32_literal(z)
            ),
        };
    }
    s
}

/// `modules` and everything they depend on, in canonical order.
pub fn closure(modules: &[Module]) -> Vec<Module> {
    let mut need = [false; Module::ALL.len()];
    let mut stack: Vec<Module> = modules.to_vec();
    while let Some(m) = stack.pop() {
        let i = m as usize; // Module::ALL lists the variants in declaration order (tested)
        if !need[i] {
            need[i] = true;
            stack.extend_from_slice(m.deps());
        }
    }
    Module::ALL
        .into_iter()
        .zip(need)
        .filter(|&(_, n)| n)
        .map(|(m, _)| m)
        .collect()
}

/// Prelude + the closure of `modules`, each file headed by its path.
pub fn compose(modules: &[Module]) -> String {
    let mut s = prelude();
    for m in closure(modules) {
        let _ = write!(s, "\n// ---- shaders/{} ----\n{}", m.path(), m.source());
    }
    s
}

/// The whole library: every module that declares no binding (the parity
/// harness composes it into its kernels).
pub fn library() -> String {
    let modules: Vec<Module> = Module::ALL.into_iter().filter(|m| !m.declares_bindings()).collect();
    compose(&modules)
}

/// Parse and validate WGSL with naga, as wgpu will; errors are rendered
/// with their source location.
pub fn validate(source: &str) -> Result<(naga::Module, naga::valid::ModuleInfo), String> {
    let module = naga::front::wgsl::parse_str(source).map_err(|e| e.emit_to_string(source))?;
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::default(),
    )
    .validate(&module)
    .map_err(|e| e.emit_to_string(source))?;
    Ok((module, info))
}
