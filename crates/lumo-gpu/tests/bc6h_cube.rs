//! lumo's BC6H KTX2 cube maps as a wgpu consumer loads them (Bevy's ktx2
//! loader: the file's level data as it is, mip-major, into a
//! `Bc6hRgbUfloat` cube texture): every texel centre of every mip sampled
//! on the device — whose BC6H decoder is the driver's (Mesa's on lavapipe),
//! not lumo's — equals lumo-io's CPU decoding of the same file.

mod common;

use common::cube_lookup::sample_cube;
use lumo_core::environment::builtin::builtin_image;
use lumo_core::environment::cube::{texel_dir, CubeMap};
use lumo_core::environment::equirect::Equirect;
use lumo_gpu::{Adapter, GpuContext};
use lumo_io::ktx2::{decode_ktx2_cube, encode_ktx2_cube, Ktx2Format};
use wgpu::util::DeviceExt;

#[test]
fn bc6h_cube_reads_on_the_device_as_lumo_decodes_it() {
    let ctx = GpuContext::new(Adapter::Auto).expect("a GPU device (lavapipe in CI)");
    assert!(
        ctx.features.bc_compression,
        "{} has no TEXTURE_COMPRESSION_BC (lavapipe has)",
        ctx.describe()
    );
    // The sky with its sun (sharp blocks) and a smooth map, 32² down to 1²
    // (the mips below a block included).
    for name in ["sky", "axes"] {
        let eq = Equirect::new(builtin_image(name).unwrap());
        let cube = CubeMap::with_mips(CubeMap::from_equirect(&eq, 32).levels.swap_remove(0));
        let bytes = encode_ktx2_cube(&cube, Ktx2Format::Bc6hUfloat, &[]).unwrap();
        let (cpu, _) = decode_ktx2_cube(&bytes, std::path::Path::new("bc6h.ktx2")).unwrap();
        let reader = ktx2::Reader::new(&bytes[..]).unwrap();
        let data: Vec<u8> = reader.levels().flat_map(|l| l.data.to_vec()).collect();
        let levels = cpu.mip_count() as u32;
        let texture = ctx.device.create_texture_with_data(
            &ctx.queue,
            &wgpu::TextureDescriptor {
                label: Some("bc6h cube"),
                size: wgpu::Extent3d {
                    width: 32,
                    height: 32,
                    depth_or_array_layers: 6,
                },
                mip_level_count: levels,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::Bc6hRgbUfloat,
                usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            },
            wgpu::util::TextureDataOrder::MipMajor,
            &data,
        );
        let view = texture.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::Cube),
            ..Default::default()
        });
        // Nearest everything: a texel centre returns that texel alone.
        let sampler = ctx.device.create_sampler(&wgpu::SamplerDescriptor::default());
        let mut queries = Vec::new();
        let mut want = Vec::new();
        for (m, level) in cpu.levels.iter().enumerate() {
            let n = level.size;
            for f in 0..6 {
                for i in 0..n * n {
                    let d = texel_dir(f, i % n, i / n, n);
                    queries.push([d.x, d.y, d.z, m as f32]);
                    want.push(level.faces[f][i]);
                }
            }
        }
        let got = sample_cube(&ctx, &view, &sampler, &queries);
        let mut worst = 0.0f32;
        for (q, (g, w)) in queries.iter().zip(got.iter().zip(&want)) {
            for c in 0..3 {
                // Both decoders end in the same half float; allow one
                // half-ulp (2⁻¹¹) of rounding in the driver's path.
                let e = (g[c] - w[c]).abs() / (w[c].abs() + 1e-4);
                worst = worst.max(e);
                assert!(e <= 2f32.powi(-11), "{name} {q:?}: device {g:?}, lumo {w}");
            }
        }
        eprintln!(
            "{name}: {} texels over {levels} mips, worst relative difference {worst:.2e}",
            queries.len()
        );
    }
}
