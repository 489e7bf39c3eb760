// The multiple-scattering table's six parts at one point (`multiple_scattering_moments`), by
// hand: the variant for devices that do not filter Rgba32Float (WebGPU's `float32-filterable` is
// optional; `TexelFormats::filterable_lut`). The other is multiple_scattering_moments.wgsl.

/// The parts at `uv` in a part's own coordinates, each bilinear within its part. The parts share
/// a layout: one footprint, offset by a part's height, reads them all (as the CPU's
/// `Table2::footprint`). Unrolled with literal indices, so that the parts stay in registers.
fn multiple_scattering_moments(tables: u32, uv: vec2<f32>) -> array<Spectrum, ORDER_MOMENTS> {
    const_assert ORDER_MOMENTS == 6u;
    let h = MULTIPLE_SCATTERING_LUT_HEIGHT;
    let t = bilinear_taps(uv, vec2<u32>(MULTIPLE_SCATTERING_LUT_WIDTH, h), 0u, h - 1u);
    var m: array<Spectrum, ORDER_MOMENTS>;
    m[0] = stacked_table_tap(multiple_scattering_lut, tables, t, 0u);
    m[1] = stacked_table_tap(multiple_scattering_lut, tables, t, h);
    m[2] = stacked_table_tap(multiple_scattering_lut, tables, t, 2u * h);
    m[3] = stacked_table_tap(multiple_scattering_lut, tables, t, 3u * h);
    m[4] = stacked_table_tap(multiple_scattering_lut, tables, t, 4u * h);
    m[5] = stacked_table_tap(multiple_scattering_lut, tables, t, 5u * h);
    return m;
}

/// The bilinear sample at footprint `t` of the part of a stacked table whose rows begin at
/// `row0` (`Table2::at`).
fn stacked_table_tap(table: texture_2d_array<f32>, layer: u32, t: BilinearTaps, row0: u32) -> Spectrum {
    let a = textureLoad(table, vec2<u32>(t.lo.x, row0 + t.lo.y), layer, 0).xyz;
    let b = textureLoad(table, vec2<u32>(t.hi.x, row0 + t.lo.y), layer, 0).xyz;
    let c = textureLoad(table, vec2<u32>(t.lo.x, row0 + t.hi.y), layer, 0).xyz;
    let d = textureLoad(table, vec2<u32>(t.hi.x, row0 + t.hi.y), layer, 0).xyz;
    return bilinear_mix(a, b, c, d, t.f);
}
