// Lookup in the transmittance LUT (`AtmosphereTables::transmittance_to_top`). `tables` is the
// body index, which is also the table's layer; layer MAX_BODIES + `tables` holds the forward
// peaks' share of the same body's optical depths (`AtmosphereTables::peak_share`).

/// T(r, μ) to the top boundary; 0 for rays that hit the ground. r is clamped into the shell.
fn transmittance_to_top(tables: u32, r: Length, mu: Number) -> Spectrum {
    let a = &scene.bodies[tables].atmosphere;
    let rc = clamp(r, a.bottom_radius, a.top_radius);
    if (ray_intersects_ground(a.bottom_radius, rc, mu)) {
        return Spectrum(0.0);
    }
    let uv = transmittance_uv_from_r_mu(a.bottom_radius, a.top_radius, rc, mu);
    let t = sample_table(transmittance_lut, tables, uv, vec2<u32>(TRANSMITTANCE_LUT_WIDTH, TRANSMITTANCE_LUT_HEIGHT), 0u, TRANSMITTANCE_LUT_HEIGHT - 1u);
    if (forward_peaks_in_beam) {
        // The beam with the light its forward peaks keep in it (`peak_transmittance_to_top`).
        return t + forward_peak_light(tables, t, r, mu);
    }
    return t;
}

/// The forward peaks' share of the extinction along the beam to (r, μ), f τ_s / τ_t, the
/// horizon's below it (`AtmosphereTables::forward_peak_share`).
fn forward_peak_share(tables: u32, r: Length, mu: Number) -> Spectrum {
    let a = &scene.bodies[tables].atmosphere;
    let rc = clamp(r, a.bottom_radius, a.top_radius);
    let ratio = a.bottom_radius / rc;
    let mu_horizon = -sqrt(max(1.0 - ratio * ratio, 0.0));
    let uv = transmittance_uv_from_r_mu(a.bottom_radius, a.top_radius, rc, max(mu, mu_horizon));
    let size = vec2<u32>(TRANSMITTANCE_LUT_WIDTH, TRANSMITTANCE_LUT_HEIGHT);
    return sample_table(transmittance_lut, MAX_BODIES + tables, uv, size, 0u, TRANSMITTANCE_LUT_HEIGHT - 1u);
}

/// The light the forward peaks keep in a beam of transmittance `t` at (r, μ): t s ln(1/t)
/// (`AtmosphereTables::forward_peak_light`).
fn forward_peak_light(tables: u32, t: Spectrum, r: Length, mu: Number) -> Spectrum {
    let s = forward_peak_share(tables, r, mu);
    let tc = clamp(t, Spectrum(1e-37), Spectrum(1.0));
    return select(Spectrum(0.0), t * s * -log(tc), (t > Spectrum(0.0)) & (s > Spectrum(0.0)));
}
