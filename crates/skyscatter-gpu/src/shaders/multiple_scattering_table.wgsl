// Lookup in the multiple-scattering LUT (`AtmosphereTables::multiple_scattering`).

/// Ψ_ms(r, μ_s). units: sr⁻¹.
fn multiple_scattering(tables: u32, r: Length, mu_s: Number) -> Spectrum {
    let a = scene.bodies[tables].atmosphere;
    let uv = multiple_scattering_uv_from_r_mu_s(a.bottom_radius, a.top_radius, r, mu_s);
    return sample_table(multiple_scattering_lut, tables, uv, vec2<u32>(MULTIPLE_SCATTERING_LUT_SIZE), 0u, MULTIPLE_SCATTERING_LUT_SIZE - 1u);
}
