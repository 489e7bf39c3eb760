// Lookup in the ground's sky-irradiance table (`AtmosphereTables::ground_sky_irradiance`).

/// E_sky(μ_s)/E_sun on the ground, linearly interpolated between entries at texel centres.
fn ground_sky_irradiance(tables: u32, mu_s: Number) -> Spectrum {
    let n = GROUND_IRRADIANCE_SIZE;
    let x = clamp((0.5 + 0.5 * mu_s) * f32(n) - 0.5, 0.0, f32(n - 1u));
    let i = u32(floor(x));
    let j = min(i + 1u, n - 1u);
    let f = x - f32(i);
    let base = tables * n;
    return ground_irradiance[base + i].xyz * (1.0 - f) + ground_irradiance[base + j].xyz * f;
}
