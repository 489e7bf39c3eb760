// How a body's surface reflects the light it receives (`reflectance.rs`): Lambert's law, or
// the Moon's regolith (Lommel–Seeliger with Hapke's opposition surge and a Henyey–Greenstein
// particle phase function, fitted to the Moon's phase curve).

/// P(α)(1 + B(α)): HG of asymmetry LUNAR_PHASE_G at scattering angle π − α, and the surge
/// B₀/(1 + tan(α/2)/h) (`reflectance::lunar_phase`).
fn lunar_phase(alpha: f32) -> f32 {
    let g = LUNAR_PHASE_G;
    let cos_theta = -cos(alpha);
    let p = (1.0 - g * g) / pow(1.0 + g * g - 2.0 * g * cos_theta, 1.5);
    let b = LUNAR_SURGE_AMPLITUDE / (1.0 + tan(0.5 * alpha) / LUNAR_SURGE_WIDTH);
    return p * (1.0 + b);
}

/// r(μ₀, μ, α) per unit beam irradiance (`Reflectance::reflectance`). units: sr⁻¹.
fn surface_reflectance(kind: u32, albedo: Spectrum, mu_0: f32, mu: f32, alpha: f32) -> Spectrum {
    if (mu_0 <= 0.0) {
        return Spectrum(0.0);
    }
    if (kind == REFLECTANCE_LUNAR) {
        if (mu <= 0.0) {
            return Spectrum(0.0);
        }
        return albedo * (lunar_phase(alpha) / (4.0 * PI) * mu_0 / (mu_0 + mu));
    }
    return albedo * (mu_0 / PI);
}
