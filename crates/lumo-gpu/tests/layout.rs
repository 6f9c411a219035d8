//! Host structs have the layout naga computes for their WGSL twins.

mod common;

use common::{assert_layout, wgsl_layout};

use lumo_gpu::display::{self, DisplayParams};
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
    ];
    assert_eq!(members.len(), rust.len(), "member count");
    for ((wname, woff), (rname, roff)) in members.iter().zip(&rust) {
        assert_eq!(wname, rname, "member order");
        assert_eq!(*woff as usize, *roff, "offset of {wname}");
    }
    assert_eq!(size as usize, size_of::<GpuSurfacePoint>(), "size");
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
    let (module, _) = shaders::validate(&display::shader_source()).unwrap();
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
