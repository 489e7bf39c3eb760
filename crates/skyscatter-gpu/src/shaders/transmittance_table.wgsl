// Lookup in the transmittance LUT (`AtmosphereTables::transmittance_to_top`). `tables` is the
// body index, which is also the table's layer.

/// T(r, μ) to the top boundary; 0 for rays that hit the ground. r is clamped into the shell.
fn transmittance_to_top(tables: u32, r: Length, mu: Number) -> Spectrum {
    let a = &scene.bodies[tables].atmosphere;
    let rc = clamp(r, a.bottom_radius, a.top_radius);
    if (ray_intersects_ground(a.bottom_radius, rc, mu)) {
        return Spectrum(0.0);
    }
    let uv = transmittance_uv_from_r_mu(a.bottom_radius, a.top_radius, rc, mu);
    return sample_table(transmittance_lut, tables, uv, vec2<u32>(TRANSMITTANCE_LUT_WIDTH, TRANSMITTANCE_LUT_HEIGHT), 0u, TRANSMITTANCE_LUT_HEIGHT - 1u);
}
