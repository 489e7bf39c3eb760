// The multiple-scattering table's six parts at one point (`multiple_scattering_moments`), read
// by the hardware: where the device filters Rgba32Float (`TexelFormats::filterable_lut`), six
// filtered samples instead of 24 loads (a fifth of the sky-view table's build on SwiftShader).
// The hardware keeps 8 bits of a filter's weights: a part varies by at most a few hundredths of
// its range between neighbouring texels, so that is 10⁻⁴ of the field (gpu_vs_cpu holds both
// variants to the CPU's bounds, and `the_manual_and_the_hardware_table_reads_agree` to each other).
// The other variant is multiple_scattering_moments_taps.wgsl.

/// The parts (ln A, B_vertical/A, B_sunward/A, Q_zz/A, Q_xx/A, Q_xz/A, `OrderTable`) at `uv` in a
/// part's own coordinates, each bilinear within its part: the row coordinate is clamped to the
/// part's first and last texel centres, where the filter gives the neighbouring part weight 0.
fn multiple_scattering_moments(tables: u32, uv: vec2<f32>) -> array<Spectrum, ORDER_MOMENTS> {
    const_assert ORDER_MOMENTS == 6u;
    let h = f32(MULTIPLE_SCATTERING_LUT_HEIGHT);
    let total = f32(ORDER_MOMENTS) * h;
    let y = clamp(uv.y * h, 0.5, h - 0.5);
    // Unrolled with literal indices, so that the parts stay in registers.
    var m: array<Spectrum, ORDER_MOMENTS>;
    m[0] = textureSampleLevel(multiple_scattering_lut, linear_sampler, vec2<f32>(uv.x, y / total), tables, 0.0).xyz;
    m[1] = textureSampleLevel(multiple_scattering_lut, linear_sampler, vec2<f32>(uv.x, (y + h) / total), tables, 0.0).xyz;
    m[2] = textureSampleLevel(multiple_scattering_lut, linear_sampler, vec2<f32>(uv.x, (y + 2.0 * h) / total), tables, 0.0).xyz;
    m[3] = textureSampleLevel(multiple_scattering_lut, linear_sampler, vec2<f32>(uv.x, (y + 3.0 * h) / total), tables, 0.0).xyz;
    m[4] = textureSampleLevel(multiple_scattering_lut, linear_sampler, vec2<f32>(uv.x, (y + 4.0 * h) / total), tables, 0.0).xyz;
    m[5] = textureSampleLevel(multiple_scattering_lut, linear_sampler, vec2<f32>(uv.x, (y + 5.0 * h) / total), tables, 0.0).xyz;
    return m;
}
