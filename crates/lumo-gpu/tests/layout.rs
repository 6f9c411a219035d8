//! Host structs have the layout naga computes for their WGSL twins.

mod common;

use common::{assert_layout, wgsl_layout};

use lumo_gpu::bake::{GpuPrefilterBright, GpuPrefilterParams, GpuPrefilterTap};
use lumo_gpu::display::DisplayParams;
use lumo_gpu::shaders::{self, Module};
use lumo_gpu::types::GpuLight;
use lumo_gpu::GpuSurfacePoint;
use std::mem::{offset_of, size_of};

#[test]
fn surface_point_layout_matches_naga() {
    let (module, _) = shaders::validate(&shaders::compose(&[Module::Material])).unwrap();
    let (members, size) = wgsl_layout(&module, "SurfacePoint");
    let rust: Vec<(&str, usize)> = vec![
        ("base_color", offset_of!(GpuSurfacePoint, base_color)),
        ("metallic", offset_of!(GpuSurfacePoint, metallic)),
        ("f0", offset_of!(GpuSurfacePoint, f0)),
        ("roughness", offset_of!(GpuSurfacePoint, roughness)),
        ("alpha", offset_of!(GpuSurfacePoint, alpha)),
        ("specular", offset_of!(GpuSurfacePoint, specular)),
        ("clearcoat", offset_of!(GpuSurfacePoint, clearcoat)),
        ("clearcoat_f0", offset_of!(GpuSurfacePoint, clearcoat_f0)),
        ("white", offset_of!(GpuSurfacePoint, white)),
        ("distribution", offset_of!(GpuSurfacePoint, distribution)),
        ("shadowing", offset_of!(GpuSurfacePoint, shadowing)),
        ("diffuse", offset_of!(GpuSurfacePoint, diffuse)),
        ("coat_normal", offset_of!(GpuSurfacePoint, coat_normal)),
        ("clearcoat_alpha", offset_of!(GpuSurfacePoint, clearcoat_alpha)),
    ];
    assert_eq!(members.len(), rust.len(), "member count");
    for ((wname, woff), (rname, roff)) in members.iter().zip(&rust) {
        assert_eq!(wname, rname, "member order");
        assert_eq!(*woff as usize, *roff, "offset of {wname}");
    }
    assert_eq!(size as usize, size_of::<GpuSurfacePoint>(), "size");
    // The rough coat's fields appended after the twelve scalars: the vec3
    // on its 16-byte boundary, α in its tail, an array stride of 80.
    assert_eq!(offset_of!(GpuSurfacePoint, coat_normal), 64);
    assert_eq!(offset_of!(GpuSurfacePoint, clearcoat_alpha), 76);
    assert_eq!(size_of::<GpuSurfacePoint>(), 80);
}

#[test]
fn light_layout_matches_naga() {
    let (module, _) = shaders::validate(&shaders::compose(&[Module::Light])).unwrap();
    assert_layout(
        &module,
        "Light",
        &[
            ("position", offset_of!(GpuLight, position)),
            ("kind", offset_of!(GpuLight, kind)),
            ("direction", offset_of!(GpuLight, direction)),
            ("cos_inner", offset_of!(GpuLight, cos_inner)),
            ("intensity", offset_of!(GpuLight, intensity)),
            ("cos_outer", offset_of!(GpuLight, cos_outer)),
        ],
        size_of::<GpuLight>(),
    );
    // An array<Light> in a storage buffer packs them at the struct's size.
    assert_eq!(size_of::<GpuLight>() % 16, 0);
}

#[test]
fn display_params_layout_matches_naga() {
    let (module, _) = shaders::validate(&lumo_gpu::shaders::Program::Display.source()).unwrap();
    assert_layout(
        &module,
        "DisplayParams",
        &[
            ("radiance_scale", offset_of!(DisplayParams, radiance_scale)),
            ("tonemap", offset_of!(DisplayParams, tonemap)),
            ("encode_srgb", offset_of!(DisplayParams, encode_srgb)),
            ("_pad", offset_of!(DisplayParams, _pad)),
            ("target_size", offset_of!(DisplayParams, target_size)),
        ],
        size_of::<DisplayParams>(),
    );
}

#[test]
fn prefilter_program_layouts_match_naga() {
    let src = shaders::Program::Prefilter.source();
    let (module, _) = shaders::validate(&src).unwrap_or_else(|e| panic!("prefilter program:\n{e}"));
    // (WGSL struct, Rust (member, offset) list, Rust size).
    type Layout = (&'static str, Vec<(&'static str, usize)>, usize);
    let cases: [Layout; 3] = [
        (
            "PrefilterTap",
            vec![
                ("dir", offset_of!(GpuPrefilterTap, dir)),
                ("weight", offset_of!(GpuPrefilterTap, weight)),
                ("lod", offset_of!(GpuPrefilterTap, lod)),
            ],
            size_of::<GpuPrefilterTap>(),
        ),
        (
            "PrefilterBright",
            vec![
                ("dir", offset_of!(GpuPrefilterBright, dir)),
                ("power", offset_of!(GpuPrefilterBright, power)),
            ],
            size_of::<GpuPrefilterBright>(),
        ),
        (
            "PrefilterParams",
            vec![
                ("size", offset_of!(GpuPrefilterParams, size)),
                ("tap_count", offset_of!(GpuPrefilterParams, tap_count)),
                ("bright_count", offset_of!(GpuPrefilterParams, bright_count)),
                ("mirror", offset_of!(GpuPrefilterParams, mirror)),
                ("weight_sum", offset_of!(GpuPrefilterParams, weight_sum)),
                ("a2", offset_of!(GpuPrefilterParams, a2)),
                ("inv_w", offset_of!(GpuPrefilterParams, inv_w)),
                ("mirror_lod", offset_of!(GpuPrefilterParams, mirror_lod)),
            ],
            size_of::<GpuPrefilterParams>(),
        ),
    ];
    for (name, rust, rust_size) in cases {
        assert_layout(&module, name, &rust, rust_size);
    }
}

#[test]
fn shading_program_layouts_match_naga() {
    use lumo_gpu::renderer::{GpuCameraRays, GpuEnvTables, GpuMaterialMasks, RenderGlobals};
    let (module, _) = shaders::validate(&shaders::Program::Shade.source()).unwrap_or_else(|e| panic!("{e}"));
    assert_layout(
        &module,
        "Globals",
        &[
            ("view_proj", offset_of!(RenderGlobals, view_proj)),
            ("camera", offset_of!(RenderGlobals, camera)),
            ("cam_pos", offset_of!(RenderGlobals, cam_pos)),
            ("cos_rot", offset_of!(RenderGlobals, cos_rot)),
            ("sin_rot", offset_of!(RenderGlobals, sin_rot)),
            ("intensity", offset_of!(RenderGlobals, intensity)),
            ("omega_p", offset_of!(RenderGlobals, omega_p)),
            ("estimator", offset_of!(RenderGlobals, estimator)),
            ("diffuse_samples", offset_of!(RenderGlobals, diffuse_samples)),
            ("specular_samples", offset_of!(RenderGlobals, specular_samples)),
            ("env_samples", offset_of!(RenderGlobals, env_samples)),
            ("brdf_samples", offset_of!(RenderGlobals, brdf_samples)),
            ("cosine", offset_of!(RenderGlobals, cosine)),
            ("filtered", offset_of!(RenderGlobals, filtered)),
            ("seed", offset_of!(RenderGlobals, seed)),
            ("light_count", offset_of!(RenderGlobals, light_count)),
            ("jitter", offset_of!(RenderGlobals, jitter)),
            ("acc_weight", offset_of!(RenderGlobals, acc_weight)),
            ("mesh_scale", offset_of!(RenderGlobals, mesh_scale)),
            ("sphere_count", offset_of!(RenderGlobals, sphere_count)),
            ("plan_index", offset_of!(RenderGlobals, plan_index)),
            ("plan_count", offset_of!(RenderGlobals, plan_count)),
            ("_pad0", offset_of!(RenderGlobals, _pad)),
            ("env", offset_of!(RenderGlobals, env)),
        ],
        size_of::<RenderGlobals>(),
    );
    assert_layout(
        &module,
        "CameraRays",
        &[
            ("forward", offset_of!(GpuCameraRays, forward)),
            ("width", offset_of!(GpuCameraRays, width)),
            ("right", offset_of!(GpuCameraRays, right)),
            ("height", offset_of!(GpuCameraRays, height)),
            ("up", offset_of!(GpuCameraRays, up)),
            ("tan_half_v", offset_of!(GpuCameraRays, tan_half_v)),
            ("aspect", offset_of!(GpuCameraRays, aspect)),
            ("_pad0", offset_of!(GpuCameraRays, _pad)),
            ("_pad1", offset_of!(GpuCameraRays, _pad) + 4),
            ("_pad2", offset_of!(GpuCameraRays, _pad) + 8),
        ],
        size_of::<GpuCameraRays>(),
    );
    assert_layout(
        &module,
        "EnvTables",
        &[
            ("width", offset_of!(GpuEnvTables, width)),
            ("height", offset_of!(GpuEnvTables, height)),
            ("uv_scale", offset_of!(GpuEnvTables, uv_scale)),
            ("texels_offset", offset_of!(GpuEnvTables, texels_offset)),
            ("nodes_offset", offset_of!(GpuEnvTables, nodes_offset)),
            ("conditional_offset", offset_of!(GpuEnvTables, conditional_offset)),
            ("marginal_offset", offset_of!(GpuEnvTables, marginal_offset)),
            ("equirect_truth", offset_of!(GpuEnvTables, equirect_truth)),
        ],
        size_of::<GpuEnvTables>(),
    );
    assert_layout(
        &module,
        "MaterialMasks",
        &[
            ("roughness", offset_of!(GpuMaterialMasks, roughness)),
            ("clearcoat_white", offset_of!(GpuMaterialMasks, clearcoat_white)),
            ("roughness_kind", offset_of!(GpuMaterialMasks, roughness_kind)),
            ("roughness_param", offset_of!(GpuMaterialMasks, roughness_param)),
            ("coat_kind", offset_of!(GpuMaterialMasks, coat_kind)),
            ("coat_param", offset_of!(GpuMaterialMasks, coat_param)),
            ("_pad0", offset_of!(GpuMaterialMasks, _pad)),
            ("_pad1", offset_of!(GpuMaterialMasks, _pad) + 4),
        ],
        size_of::<GpuMaterialMasks>(),
    );
    use lumo_gpu::material_textures::{GpuMaterialTextures as M, GpuTextureSlot as T};
    assert_layout(
        &module,
        "TextureSlot",
        &[
            ("texture", offset_of!(T, texture)),
            ("tex_coord", offset_of!(T, tex_coord)),
            ("scale", offset_of!(T, scale)),
            ("rotation", offset_of!(T, rotation)),
            ("offset", offset_of!(T, offset)),
            ("uv_scale", offset_of!(T, uv_scale)),
        ],
        size_of::<T>(),
    );
    assert_layout(
        &module,
        "MaterialTextures",
        &[
            ("base_color", offset_of!(M, base_color)),
            ("metallic", offset_of!(M, metallic)),
            ("f0", offset_of!(M, f0)),
            ("roughness", offset_of!(M, roughness)),
            ("emission", offset_of!(M, emission)),
            ("alpha", offset_of!(M, alpha)),
            ("specular", offset_of!(M, specular)),
            ("clearcoat", offset_of!(M, clearcoat)),
            ("clearcoat_roughness", offset_of!(M, clearcoat_roughness)),
            ("alpha_mode", offset_of!(M, alpha_mode)),
            ("alpha_cutoff", offset_of!(M, alpha_cutoff)),
            ("double_sided", offset_of!(M, double_sided)),
            ("_pad0", offset_of!(M, _pad)),
            ("_pad1", offset_of!(M, _pad) + 4),
            ("slots", offset_of!(M, slots)),
        ],
        size_of::<M>(),
    );
}

#[test]
fn shading_variants_are_made_and_validate() {
    // The renderer's variants: forced early depth test (needs naga's
    // EARLY_DEPTH_TEST capability, as wgpu grants it with the feature) and
    // the per-pixel invocation counter.
    use lumo_gpu::renderer::shading_shader_source;
    for (early, count) in [(false, false), (false, true), (true, false), (true, true)] {
        let src = shading_shader_source(early, count).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(src.contains("@fragment @early_depth_test(force)\nfn sphere_fs("), early);
        assert_eq!(src.contains("atomicAdd(&invocation_counts"), count);
        let module = naga::front::wgsl::parse_str(&src).unwrap_or_else(|e| panic!("{}", e.emit_to_string(&src)));
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::EARLY_DEPTH_TEST,
        )
        .validate(&module)
        .unwrap_or_else(|e| panic!("early {early}, count {count}: {}", e.emit_to_string(&src)));
    }
    // A marker that is not there is an error, not a silent no-op.
    assert!(shaders::replace_once("fn a() {}", "fn b(", "x").is_err());
    assert!(shaders::replace_once("a a", "a", "b").is_err());
    assert_eq!(shaders::replace_once("a b", "b", "c").as_deref(), Ok("a c"));
}

#[test]
fn cap_light_layout_matches_naga() {
    // PrefilteredParams, which holds them: tests/parity_prefiltered.rs.
    use lumo_gpu::prefiltered::GpuCapLight;
    let (module, _) = shaders::validate(&shaders::compose(&[Module::Prefiltered])).unwrap();
    assert_layout(
        &module,
        "CapLight",
        &[
            ("direction", offset_of!(GpuCapLight, direction)),
            ("one_minus_cos", offset_of!(GpuCapLight, one_minus_cos)),
            ("radiance", offset_of!(GpuCapLight, radiance)),
            ("_pad", offset_of!(GpuCapLight, _pad)),
        ],
        size_of::<GpuCapLight>(),
    );
}
