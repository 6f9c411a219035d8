//! Host structs have the layout naga computes for their WGSL twins.

use lumo_gpu::shaders::{self, Module};
use lumo_gpu::GpuSurfacePoint;
use std::mem::{offset_of, size_of};

/// (offset, span) of every member of WGSL struct `name`, and its size.
fn wgsl_layout(module: &naga::Module, name: &str) -> (Vec<(String, u32)>, u32) {
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).expect("layouts");
    let (handle, ty) = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no WGSL struct {name}"));
    match &ty.inner {
        naga::TypeInner::Struct { members, span } => {
            assert_eq!(*span, layouter[handle].size);
            (
                members
                    .iter()
                    .map(|m| (m.name.clone().unwrap_or_default(), m.offset))
                    .collect(),
                *span,
            )
        }
        other => panic!("{name} is not a struct: {other:?}"),
    }
}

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
