// bake/dfg.wgsl: twin of lumo-core/src/bake/dfg.rs (DfgLut::lookup). The
// split-sum DFG table (Karis 2013, "Real Shading in Unreal Engine 4";
// Lagarde & de Rousiers 2014 §4.9): texel (i, j) at n·v = (i + ½)/size,
// perceptual roughness (j + ½)/size holds [A, B, D_disney], with
//
//   E_spec(n·v, α; F0) = F0·A + B     (exact under Schlick's Fresnel)
//
// and D_disney the renormalised Disney diffuse albedo (Frostbite's third
// channel).
//
// Where the tables live: one storage buffer `array<vec4<f32>>` of every
// table's texels concatenated (rgb = [A, B, D_disney], w = 0), table t at
// texels offset_t .. offset_t + size_t², row-major (texel offset + j·size + i,
// roughness along rows), as lumo_gpu::prefiltered::GpuPrefiltered uploads
// it. WGSL cannot pass a storage array to a function (pointer parameters
// in the storage space need the unimplemented unrestricted_pointer_parameters
// extension), so the lookup is split in two: dfg_lookup_taps computes the
// four texel indices and the bilinear weights, the caller fetches the four
// texels from its own binding, and dfg_lookup blends them:
//
//   let taps = dfg_lookup_taps(table, n_dot_v, roughness);
//   let dfg = dfg_lookup(taps, texels[taps.i00].xyz, texels[taps.i10].xyz,
//                              texels[taps.i01].xyz, texels[taps.i11].xyz);
//
// A table of size 0 is "no table": its four taps all point at `offset` with
// weight 0, so the lookup returns that texel exactly (GpuPrefiltered keeps
// the split sum's no-table value [1, 0, 1] at texel 0 for this).

// One table's header. Host layout: lumo_gpu::prefiltered::GpuDfgTable.
struct DfgTable {
    // lumo_gpu::types::distribution_tag (DISTRIBUTION_*).
    distribution: u32,
    // lumo_gpu::types::shadowing_tag (SHADOWING_*).
    shadowing: u32,
    // First texel in the texel buffer.
    offset: u32,
    // Texels per side (0: no table, see above).
    size: u32,
}

// The four texels of a bilinear lookup (buffer indices; i10 is the next
// n·v texel, i01 the next roughness row) and the weights along n·v (tx)
// and roughness (ty).
struct DfgTaps {
    i00: u32,
    i10: u32,
    i01: u32,
    i11: u32,
    tx: f32,
    ty: f32,
}

// Texels and weights of the lookup at (n·v, perceptual roughness): texel
// centres at (i + ½)/size, clamped to the outermost centres (no
// extrapolation), as DfgLut::lookup.
fn dfg_lookup_taps(table: DfgTable, n_dot_v: f32, roughness: f32) -> DfgTaps {
    if table.size == 0u {
        return DfgTaps(table.offset, table.offset, table.offset, table.offset, 0.0, 0.0);
    }
    let n = table.size;
    let nf = f32(n);
    let max_i = f32(n - 1u);
    let fx = clamp(clamp(n_dot_v, 0.0, 1.0) * nf - 0.5, 0.0, max_i);
    let fy = clamp(clamp(roughness, 0.0, 1.0) * nf - 0.5, 0.0, max_i);
    let x0 = u32(fx);
    let y0 = u32(fy);
    let x1 = min(x0 + 1u, n - 1u);
    let y1 = min(y0 + 1u, n - 1u);
    let row0 = table.offset + y0 * n;
    let row1 = table.offset + y1 * n;
    return DfgTaps(row0 + x0, row0 + x1, row1 + x0, row1 + x1, fx - f32(x0), fy - f32(y0));
}

// The bilinear blend of the four fetched texels: [A, B, D_disney], in the
// Rust twin's order (along n·v first, then roughness).
fn dfg_lookup(taps: DfgTaps, t00: vec3<f32>, t10: vec3<f32>, t01: vec3<f32>, t11: vec3<f32>) -> vec3<f32> {
    let top = t00 + (t10 - t00) * taps.tx;
    let bottom = t01 + (t11 - t01) * taps.tx;
    return top + (bottom - top) * taps.ty;
}
