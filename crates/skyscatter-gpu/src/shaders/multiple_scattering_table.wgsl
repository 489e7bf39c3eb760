// Lookup in the multiple-scattering LUT (`AtmosphereTables::multiple_scattering`).

/// Ψ_ms(r, μ_s), the table holding ln Ψ_ms interpolated in the logarithm (see
/// `AtmosphereTables::multiple_scattering`). units: sr⁻¹.
fn multiple_scattering(tables: u32, r: Length, mu_s: Number) -> Spectrum {
    let a = &scene.bodies[tables].atmosphere;
    let uv = multiple_scattering_uv_from_r_mu_s(a.bottom_radius, a.top_radius, r, mu_s);
    return exp_from_log_table(sample_table(multiple_scattering_lut, tables, uv, vec2<u32>(MULTIPLE_SCATTERING_LUT_WIDTH, MULTIPLE_SCATTERING_LUT_HEIGHT), 0u, MULTIPLE_SCATTERING_LUT_HEIGHT - 1u));
}

/// ln max(x, LOG_TABLE_FLOOR) per channel (`log_for_table`).
fn log_for_table(x: Spectrum) -> Spectrum {
    return log(max(x, Spectrum(LOG_TABLE_FLOOR)));
}

/// The inverse of `log_for_table`, with the floor mapped back to 0 (`exp_from_log_table`).
fn exp_from_log_table(x: Spectrum) -> Spectrum {
    return select(exp(x), Spectrum(0.0), x <= Spectrum(log(LOG_TABLE_FLOOR)));
}
