// Lookup in the multiple-scattering LUT (`AtmosphereTables::multiple_scattering`).

// The table is three MULTIPLE_SCATTERING_LUT_HEIGHTs tall: rows [0, H) hold ln Ψ_ms
// (`AtmosphereTables::multiple_scattering`), rows [H, 2H) and [2H, 3H) the vertical and the
// sunward dipole ratio (`AtmosphereTables::multiple_scattering_dipole`), each part interpolated
// within itself.

/// The higher orders' source at `rel` (from the body's centre) toward a viewer looking along
/// `view`, the sun along `omega_s`: σ_s Ψ_ms + Σσ_s ḡ Ψ⃗_B · view
/// (`AtmosphereTables::multiple_scattering_source`). units: m⁻¹ sr⁻¹.
fn multiple_scattering_source(tables: u32, rel: Position, view: Direction, omega_s: Direction, medium: MediumSample) -> Spectrum {
    let a = &scene.bodies[tables].atmosphere;
    let r = length(rel);
    let uv = multiple_scattering_uv_from_r_mu_s(a.bottom_radius, a.top_radius, r, dot(rel, omega_s) / r);
    let h = MULTIPLE_SCATTERING_LUT_HEIGHT;
    let size = vec2<u32>(MULTIPLE_SCATTERING_LUT_WIDTH, 3u * h);
    let third = 1.0 / 3.0;
    let psi = exp_from_log_table(sample_table(multiple_scattering_lut, tables, vec2<f32>(uv.x, third * uv.y), size, 0u, h - 1u));
    let vertical = sample_table(multiple_scattering_lut, tables, vec2<f32>(uv.x, third * (uv.y + 1.0)), size, h, 2u * h - 1u);
    let sunward = sample_table(multiple_scattering_lut, tables, vec2<f32>(uv.x, third * (uv.y + 2.0)), size, 2u * h, 3u * h - 1u);
    return dipole_source(psi, vertical, sunward, view_cosines(rel, view, omega_s), medium);
}

/// Σ_c σ_s,c (A + ḡ_c B⃗·v) for a field of mean A and dipole B⃗ (its vertical and sunward
/// components over A), floored at 0 (`dipole_source`).
fn dipole_source(mean: Spectrum, vertical: Spectrum, sunward: Spectrum, cosines: vec2<f32>, medium: MediumSample) -> Spectrum {
    let dipole = vertical * cosines.x + sunward * cosines.y;
    return max(medium.sigma_s * mean + medium.sigma_s_mean_cosine * mean * dipole, Spectrum(0.0));
}

/// The cosines of `view` with the local vertical at `rel` and the horizontal direction toward
/// the sun there, 0 for a sun in the zenith or the nadir (`view_cosines`).
fn view_cosines(rel: Position, view: Direction, omega_s: Direction) -> vec2<f32> {
    let up = normalize(rel);
    let horizontal = omega_s - up * dot(omega_s, up);
    let l = length(horizontal);
    var sunward = 0.0;
    if (l > 1e-6) {
        sunward = dot(view, horizontal) / l;
    }
    return vec2<f32>(dot(view, up), sunward);
}

/// ln max(x, LOG_TABLE_FLOOR) per channel (`log_for_table`).
fn log_for_table(x: Spectrum) -> Spectrum {
    return log(max(x, Spectrum(LOG_TABLE_FLOOR)));
}

/// The inverse of `log_for_table`, with the floor mapped back to 0 (`exp_from_log_table`).
fn exp_from_log_table(x: Spectrum) -> Spectrum {
    return select(exp(x), Spectrum(0.0), x <= Spectrum(log(LOG_TABLE_FLOOR)));
}
