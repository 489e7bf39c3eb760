// Pass: the transmittance LUT of every body with an atmosphere (layer = body index), exact
// optical depth to the top at each texel's (r, μ) (`build_transmittance_lut`), and the forward
// peaks' share of that optical depth (layer MAX_BODIES + body index,
// `build_forward_peak_share_lut`), both from one optical depth τ.

@compute @workgroup_size(WORKGROUP_SIZE_2D, WORKGROUP_SIZE_2D, 1)
fn build_transmittance_lut(@builtin(global_invocation_id) id: vec3<u32>) {
    let layer = id.z;
    if (id.x >= TRANSMITTANCE_LUT_WIDTH || id.y >= TRANSMITTANCE_LUT_HEIGHT || layer >= scene.body_count) {
        return;
    }
    if (scene.bodies[layer].has_atmosphere == 0u) {
        return;
    }
    let a = &scene.bodies[layer].atmosphere;
    let u = (f32(id.x) + 0.5) / f32(TRANSMITTANCE_LUT_WIDTH);
    let v = (f32(id.y) + 0.5) / f32(TRANSMITTANCE_LUT_HEIGHT);
    let r_mu = r_mu_from_transmittance_uv(a.bottom_radius, a.top_radius, u, v);
    let x = Position(0.0, 0.0, r_mu.x);
    let mu = r_mu.y;
    let omega = Direction(sqrt(max((1.0 - mu) * (1.0 + mu), 0.0)), 0.0, mu);
    let s = ray_sphere_intersections(x, omega, Position(0.0), a.top_radius);
    var tau = Spectrum(0.0);
    var peak_share = Spectrum(0.0);
    if (s.hit) {
        tau = optical_depth(layer, x, omega, 0.0, max(s.t_far, 0.0), LIGHT_PATH_SEGMENTS);
        air_less_forward_peaks = true;
        let tau_less_peaks = optical_depth(layer, x, omega, 0.0, max(s.t_far, 0.0), LIGHT_PATH_SEGMENTS);
        peak_share = select(Spectrum(0.0), clamp((tau - tau_less_peaks) / max(tau, Spectrum(1e-30)), Spectrum(0.0), Spectrum(1.0)), tau > Spectrum(0.0));
    }
    textureStore(transmittance_lut_out, id.xy, layer, vec4<f32>(beer_lambert(tau), 1.0));
    textureStore(transmittance_lut_out, id.xy, MAX_BODIES + layer, vec4<f32>(peak_share, 1.0));
}
