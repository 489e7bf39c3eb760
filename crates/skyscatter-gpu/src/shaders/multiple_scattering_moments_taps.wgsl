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
    m[0] = table_at(multiple_scattering_lut, tables, t, 0u);
    m[1] = table_at(multiple_scattering_lut, tables, t, h);
    m[2] = table_at(multiple_scattering_lut, tables, t, 2u * h);
    m[3] = table_at(multiple_scattering_lut, tables, t, 3u * h);
    m[4] = table_at(multiple_scattering_lut, tables, t, 4u * h);
    m[5] = table_at(multiple_scattering_lut, tables, t, 5u * h);
    return m;
}
