// Lookup in the multiple-scattering LUT (`AtmosphereTables::multiple_scattering`).

// The table is twice MULTIPLE_SCATTERING_LUT_HEIGHT tall: rows [0, H) hold ln Ψ_ms
// (`AtmosphereTables::multiple_scattering`), rows [H, 2H) the dipole ratio Ψ_B/Ψ_ms
// (`AtmosphereTables::multiple_scattering_dipole`), each half interpolated within itself.

/// The higher orders' source toward a viewer along vertical cosine `mu_view`: σ_s Ψ_ms +
/// Σσ_s ḡ Ψ_B μ_view (`AtmosphereTables::multiple_scattering_source`). units: m⁻¹ sr⁻¹.
fn multiple_scattering_source(tables: u32, r: Length, mu_s: Number, mu_view: Number, sigma_s: Spectrum, sigma_s_mean_cosine: Spectrum) -> Spectrum {
    let a = &scene.bodies[tables].atmosphere;
    let uv = multiple_scattering_uv_from_r_mu_s(a.bottom_radius, a.top_radius, r, mu_s);
    let h = MULTIPLE_SCATTERING_LUT_HEIGHT;
    let size = vec2<u32>(MULTIPLE_SCATTERING_LUT_WIDTH, 2u * h);
    let psi = exp_from_log_table(sample_table(multiple_scattering_lut, tables, vec2<f32>(uv.x, 0.5 * uv.y), size, 0u, h - 1u));
    let ratio = sample_table(multiple_scattering_lut, tables, vec2<f32>(uv.x, 0.5 * (uv.y + 1.0)), size, h, 2u * h - 1u);
    return dipole_source(psi, ratio, mu_view, sigma_s, sigma_s_mean_cosine);
}

/// Σ_c σ_s,c (A + ḡ_c B μ_view) for a field of mean A and dipole B = ratio·A, floored at 0
/// (`dipole_source`).
fn dipole_source(mean: Spectrum, ratio: Spectrum, mu_view: Number, sigma_s: Spectrum, sigma_s_mean_cosine: Spectrum) -> Spectrum {
    return max(sigma_s * mean + sigma_s_mean_cosine * mean * ratio * mu_view, Spectrum(0.0));
}

/// ln max(x, LOG_TABLE_FLOOR) per channel (`log_for_table`).
fn log_for_table(x: Spectrum) -> Spectrum {
    return log(max(x, Spectrum(LOG_TABLE_FLOOR)));
}

/// The inverse of `log_for_table`, with the floor mapped back to 0 (`exp_from_log_table`).
fn exp_from_log_table(x: Spectrum) -> Spectrum {
    return select(exp(x), Spectrum(0.0), x <= Spectrum(log(LOG_TABLE_FLOOR)));
}
