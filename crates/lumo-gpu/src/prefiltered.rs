//! The `prefiltered` estimator's data on the GPU: lumo-core's
//! [`PrefilteredIbl`] (the split sum of Karis 2013) uploaded for
//! shaders/estimate/prefiltered.wgsl.
//!
//! - The specular chain L_pref as an Rgba16Float cube texture with every
//!   mip copied from lumo-core (not rebuilt: mip m holds the GGX-prefiltered
//!   radiance of the roughness the [`RoughnessMapping`] gives it), a
//!   trilinear sampler ([`GpuEnvironment::upload_cube`]).
//! - One storage buffer of every DFG table's texels concatenated, a vec4
//!   per texel ([A, B, D_disney, 0]); texel 0 is the split sum's no-table
//!   value [1, 0, 1] (`shade`'s fallback), tables follow from texel 1.
//! - A uniform [`GpuPrefilteredParams`]: the radiance SH9 (Ramamoorthi &
//!   Hanrahan 2001), the roughness mapping (at most [`MAX_MIPS`] table
//!   entries), the environment rotation as cos/sin (the renderer's
//!   `Globals` convention), the intensity, the multiple-scattering flag
//!   (Fdez-Agüera 2019), and the DFG tables' headers (at most
//!   [`MAX_DFG_TABLES`]; every (distribution, shadowing) pair is 15). A
//!   rough (glTF) clear coat reads a second table, that of
//!   [`lumo_core::material::COAT_LOBE`] (the prelude's `COAT_LOBE_*`),
//!   whatever the base's pair: the IBL must hold it when a material has a
//!   rough coat — lumo-cpu's `bake::dfg_tables` adds it — or the coat's
//!   split sum takes the no-table value, as lumo-core's does.
//!
//! The WGSL file's header lists the bindings a pipeline declares and the
//! fetch sequence; [`GpuPrefiltered::layout_entries`] and
//! [`GpuPrefiltered::bind_entries`] give the matching wgpu entries.

use crate::environment::{GpuEnvironment, MipSource};
use crate::types::{distribution_tag, roughness_mapping_tag, shadowing_tag};
use crate::{GpuContext, GpuError};
use bytemuck::{Pod, Zeroable};
use lumo_core::bake::dfg::DfgLut;
use lumo_core::bake::roughness::RoughnessMapping;
use lumo_core::bake::sh::Sh9;
use lumo_core::brdf::{Distribution, Shadowing};
use lumo_core::estimate::caps::CapLight;
use lumo_core::estimate::prefiltered::PrefilteredIbl;
use wgpu::util::DeviceExt;

/// Most entries of a table roughness mapping (a 32768² chain has 16 mips).
pub const MAX_MIPS: usize = 16;

/// Most DFG tables (3 distributions × 5 shadowing functions = 15 pairs).
pub const MAX_DFG_TABLES: usize = 16;

/// Most extracted cap lights (lumo-core's `ExtractOptions` default budget).
pub const MAX_CAPS: usize = 16;

/// `CapLight` of shaders/estimate/caps.wgsl (environment space, the map's
/// units: the shader turns the shading frame into the environment and
/// scales by the intensity, as lumo-core's `shade_sample`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuCapLight {
    pub direction: [f32; 3],
    pub one_minus_cos: f32,
    pub radiance: [f32; 3],
    pub _pad: f32,
}

impl From<&CapLight> for GpuCapLight {
    fn from(c: &CapLight) -> Self {
        GpuCapLight {
            direction: c.direction.to_array(),
            one_minus_cos: c.one_minus_cos,
            radiance: c.radiance.to_array(),
            _pad: 0.0,
        }
    }
}

/// The split sum's value where a material's pair has no table
/// ([A, B, D_disney] = [1, 0, 1]: a Fresnel-free mirror, Lambert albedo),
/// texel 0 of the texel buffer.
pub const NO_TABLE_TEXEL: [f32; 4] = [1.0, 0.0, 1.0, 0.0];

/// `Sh9` of shaders/bake/sh.wgsl: nine RGB coefficients, vec4-padded.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuSh9 {
    pub coeffs: [[f32; 4]; 9],
}

impl From<&Sh9> for GpuSh9 {
    fn from(sh: &Sh9) -> Self {
        GpuSh9 {
            coeffs: sh.coeffs.map(|c| [c.x, c.y, c.z, 0.0]),
        }
    }
}

/// `PrefilteredMapping` of shaders/estimate/prefiltered.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuRoughnessMapping {
    /// [`roughness_mapping_tag`] (`ROUGHNESS_MAPPING_*`).
    pub kind: u32,
    pub mip_count: u32,
    /// Table entries (0 for Linear).
    pub table_len: u32,
    pub _pad: u32,
    /// Entry m at `table[m / 4][m % 4]`.
    pub table: [[f32; 4]; MAX_MIPS / 4],
}

impl GpuRoughnessMapping {
    /// `mapping` of a `mip_count`-level chain; a table of more than
    /// [`MAX_MIPS`] entries is refused.
    pub fn new(mapping: &RoughnessMapping, mip_count: usize) -> Result<Self, GpuError> {
        let mut m = GpuRoughnessMapping {
            kind: roughness_mapping_tag(mapping),
            mip_count: mip_count as u32,
            ..Default::default()
        };
        if let RoughnessMapping::Table(t) = mapping {
            if t.len() > MAX_MIPS {
                return Err(GpuError::Render(format!(
                    "roughness table of {} entries: the GPU prefiltered mode takes at most {MAX_MIPS}",
                    t.len()
                )));
            }
            m.table_len = t.len() as u32;
            for (i, &r) in t.iter().enumerate() {
                m.table[i / 4][i % 4] = r;
            }
        }
        Ok(m)
    }
}

/// `DfgTable` of shaders/bake/dfg.wgsl: one table's header.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuDfgTable {
    /// [`distribution_tag`].
    pub distribution: u32,
    /// [`shadowing_tag`].
    pub shadowing: u32,
    /// First texel in the texel buffer.
    pub offset: u32,
    /// Texels per side.
    pub size: u32,
}

/// `PrefilteredDfgTables` of shaders/estimate/prefiltered.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuDfgTables {
    pub count: u32,
    pub _pad0: u32,
    pub _pad1: u32,
    pub _pad2: u32,
    pub tables: [GpuDfgTable; MAX_DFG_TABLES],
}

/// `PrefilteredParams` of shaders/estimate/prefiltered.wgsl (1040 bytes, a
/// valid uniform layout: every array element and struct 16-byte aligned).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuPrefilteredParams {
    pub sh: GpuSh9,
    pub mapping: GpuRoughnessMapping,
    pub cos_rot: f32,
    pub sin_rot: f32,
    pub intensity: f32,
    /// 1: multiple-scattering energy compensation.
    pub multiscatter: u32,
    pub dfg: GpuDfgTables,
    /// Caps in `caps` (`PrefilteredIbl::lights`).
    pub cap_count: u32,
    /// 1: the specular lookup in the lobe's dominant direction.
    pub dominant_direction: u32,
    /// 1: the chain's mip 0 holds the lights (`PrefilteredIbl::lights_in_mip0`).
    pub lights_in_mip0: u32,
    pub _pad1: u32,
    pub caps: [GpuCapLight; MAX_CAPS],
}

impl GpuPrefilteredParams {
    /// The parameters of `ibl` under an environment rotation of
    /// `rotation_deg` (see [`GpuPrefiltered::upload`]), with the headers of
    /// `dfg` (from [`dfg_texels`]).
    pub fn new(ibl: &PrefilteredIbl, rotation_deg: f32, dfg: GpuDfgTables) -> Result<Self, GpuError> {
        // As lumo_core::environment::YRotation::from_degrees (and
        // render::globals): the same f32 cos/sin.
        let r = rotation_deg.to_radians();
        if ibl.lights.len() > MAX_CAPS {
            return Err(GpuError::Render(format!(
                "{} extracted lights: the GPU prefiltered mode takes at most {MAX_CAPS}",
                ibl.lights.len()
            )));
        }
        let mut caps = [GpuCapLight::default(); MAX_CAPS];
        for (g, c) in caps.iter_mut().zip(&ibl.lights) {
            *g = GpuCapLight::from(c);
        }
        Ok(GpuPrefilteredParams {
            sh: GpuSh9::from(&ibl.irradiance),
            mapping: GpuRoughnessMapping::new(&ibl.mapping, ibl.specular.mip_count())?,
            cos_rot: r.cos(),
            sin_rot: r.sin(),
            intensity: ibl.intensity,
            multiscatter: ibl.multiscatter as u32,
            dfg,
            cap_count: ibl.lights.len() as u32,
            dominant_direction: ibl.dominant_direction as u32,
            lights_in_mip0: ibl.lights_in_mip0 as u32,
            _pad1: 0,
            caps,
        })
    }
}

/// The texel buffer's contents and the headers of `tables`: texel 0
/// [`NO_TABLE_TEXEL`], then each table's size² texels row-major in the
/// order given (the first table of a pair wins, as `dfg_for`). More than
/// [`MAX_DFG_TABLES`] tables, or a table whose data is not size² texels,
/// is refused.
pub fn dfg_texels(tables: &[((Distribution, Shadowing), DfgLut)]) -> Result<(Vec<[f32; 4]>, GpuDfgTables), GpuError> {
    if tables.len() > MAX_DFG_TABLES {
        return Err(GpuError::Render(format!(
            "{} DFG tables: the GPU prefiltered mode takes at most {MAX_DFG_TABLES}",
            tables.len()
        )));
    }
    let mut texels = vec![NO_TABLE_TEXEL];
    let mut headers = GpuDfgTables {
        count: tables.len() as u32,
        ..Default::default()
    };
    for (h, ((d, s), lut)) in headers.tables.iter_mut().zip(tables) {
        if lut.size == 0 || lut.data.len() != lut.size * lut.size {
            return Err(GpuError::Render(format!(
                "DFG table of size {} with {} texels",
                lut.size,
                lut.data.len()
            )));
        }
        *h = GpuDfgTable {
            distribution: distribution_tag(*d),
            shadowing: shadowing_tag(*s),
            offset: texels.len() as u32,
            size: lut.size as u32,
        };
        texels.extend(lut.data.iter().map(|t| [t[0], t[1], t[2], 0.0]));
    }
    Ok((texels, headers))
}

/// An uploaded [`PrefilteredIbl`].
pub struct GpuPrefiltered {
    /// The specular chain, Rgba16Float, all of the chain's mips.
    pub texture: wgpu::Texture,
    /// Cube view over all mips.
    pub view: wgpu::TextureView,
    /// Trilinear, clamped (Vulkan cube sampling is seamless across faces).
    pub sampler: wgpu::Sampler,
    pub size: u32,
    pub mip_count: u32,
    /// The DFG texels (`array<vec4<f32>>`, storage).
    pub dfg_buffer: wgpu::Buffer,
    /// [`GpuPrefilteredParams`] (uniform, copy destination).
    pub params_buffer: wgpu::Buffer,
    /// What `params_buffer` holds.
    pub params: GpuPrefilteredParams,
}

impl GpuPrefiltered {
    /// Upload `ibl` as seen under an environment rotation of `rotation_deg`
    /// about +Y. The rotation is an argument because `PrefilteredIbl` keeps
    /// its own private (no accessor): pass the value `ibl` was built with
    /// (`PrefilteredIbl::new`'s `rotation_deg`, the environment's
    /// `rotation_deg()`). Refuses a roughness table of more than
    /// [`MAX_MIPS`] entries, more than [`MAX_DFG_TABLES`] DFG tables, and a
    /// chain whose level m is not max(1, size >> m) texels wide.
    pub fn upload(ctx: &GpuContext, ibl: &PrefilteredIbl, rotation_deg: f32) -> Result<GpuPrefiltered, GpuError> {
        let size = ibl.specular.size();
        for (m, l) in ibl.specular.levels.iter().enumerate() {
            if l.size != (size >> m).max(1) {
                return Err(GpuError::Render(format!(
                    "prefiltered chain level {m} is {}² texels, not {}²",
                    l.size,
                    (size >> m).max(1)
                )));
            }
        }
        let (texels, headers) = dfg_texels(&ibl.dfg)?;
        let params = GpuPrefilteredParams::new(ibl, rotation_deg, headers)?;
        let cube = GpuEnvironment::upload_cube(ctx, &ibl.specular, MipSource::Cpu);
        let dfg_buffer = ctx.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("lumo prefiltered DFG texels"),
            contents: bytemuck::cast_slice(&texels),
            usage: wgpu::BufferUsages::STORAGE,
        });
        let params_buffer = ctx.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("lumo prefiltered params"),
            contents: bytemuck::bytes_of(&params),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        Ok(GpuPrefiltered {
            texture: cube.texture,
            view: cube.view,
            sampler: cube.sampler,
            size: cube.size,
            mip_count: cube.mip_count,
            dfg_buffer,
            params_buffer,
            params,
        })
    }

    /// A new rotation, intensity or multiple-scattering choice without a
    /// new upload (written on the queue, seen by the next submission).
    pub fn set_view(&mut self, ctx: &GpuContext, rotation_deg: f32, intensity: f32, multiscatter: bool) {
        let r = rotation_deg.to_radians();
        self.params.cos_rot = r.cos();
        self.params.sin_rot = r.sin();
        self.params.intensity = intensity;
        self.params.multiscatter = multiscatter as u32;
        ctx.queue
            .write_buffer(&self.params_buffer, 0, bytemuck::bytes_of(&self.params));
    }

    /// Bind-group layout entries for the four bindings of
    /// prefiltered.wgsl's header, at `first`, `first + 1`, `first + 2`,
    /// `first + 3`: params (uniform), DFG texels (read-only storage), cube
    /// (filterable float), sampler (filtering).
    pub fn layout_entries(first: u32, visibility: wgpu::ShaderStages) -> [wgpu::BindGroupLayoutEntry; 4] {
        use crate::bindings::{cube_texture_entry, sampler_entry, storage_entry_in, uniform_entry};
        [
            uniform_entry(first, visibility),
            storage_entry_in(first + 1, true, visibility),
            cube_texture_entry(first + 2, visibility),
            sampler_entry(first + 3, visibility),
        ]
    }

    /// The bind-group entries matching [`Self::layout_entries`]`(first, _)`.
    pub fn bind_entries(&self, first: u32) -> [wgpu::BindGroupEntry<'_>; 4] {
        [
            wgpu::BindGroupEntry {
                binding: first,
                resource: self.params_buffer.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: first + 1,
                resource: self.dfg_buffer.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: first + 2,
                resource: wgpu::BindingResource::TextureView(&self.view),
            },
            wgpu::BindGroupEntry {
                binding: first + 3,
                resource: wgpu::BindingResource::Sampler(&self.sampler),
            },
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use lumo_core::bake::dfg;

    #[test]
    fn texels_follow_the_fallback_and_headers_point_at_them() {
        let a = dfg::build(2, 4, Distribution::Ggx, Shadowing::SmithCorrelated);
        let b = dfg::build(3, 4, Distribution::Beckmann, Shadowing::CookTorrance);
        let (texels, h) = dfg_texels(&[
            ((Distribution::Ggx, Shadowing::SmithCorrelated), a.clone()),
            ((Distribution::Beckmann, Shadowing::CookTorrance), b.clone()),
        ])
        .unwrap();
        assert_eq!(texels.len(), 1 + 4 + 9);
        assert_eq!(texels[0], NO_TABLE_TEXEL);
        assert_eq!(h.count, 2);
        assert_eq!((h.tables[0].offset, h.tables[0].size), (1, 2));
        assert_eq!((h.tables[1].offset, h.tables[1].size), (5, 3));
        assert_eq!(h.tables[1].distribution, distribution_tag(Distribution::Beckmann));
        assert_eq!(h.tables[1].shadowing, shadowing_tag(Shadowing::CookTorrance));
        let t = b.texel(2, 1);
        assert_eq!(texels[5 + 3 + 2], [t[0], t[1], t[2], 0.0]);
    }

    #[test]
    fn oversized_inputs_are_refused() {
        let t = dfg::build(1, 1, Distribution::Ggx, Shadowing::SmithCorrelated);
        let many = vec![((Distribution::Ggx, Shadowing::SmithCorrelated), t); MAX_DFG_TABLES + 1];
        assert!(dfg_texels(&many).is_err());
        assert!(dfg_texels(&many[..MAX_DFG_TABLES]).is_ok());
        let table = RoughnessMapping::Table((0..=MAX_MIPS).map(|m| m as f32 / MAX_MIPS as f32).collect());
        assert!(GpuRoughnessMapping::new(&table, MAX_MIPS + 1).is_err());
        let fits = RoughnessMapping::Table((0..MAX_MIPS).map(|m| m as f32 / (MAX_MIPS - 1) as f32).collect());
        let g = GpuRoughnessMapping::new(&fits, MAX_MIPS).unwrap();
        assert_eq!((g.kind, g.table_len), (1, MAX_MIPS as u32));
        assert_eq!(g.table[3][3], 1.0);
        assert_eq!(g.table[0][1], 1.0 / 15.0);
    }
}
