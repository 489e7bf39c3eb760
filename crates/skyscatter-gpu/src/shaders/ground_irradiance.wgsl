// Pass: the ground's sky irradiance E_sky(μ_s)/E_sun (`build_ground_irradiance`), one workgroup
// per table entry and layer, one invocation per hemisphere direction, from the black-ground Ψ_ms,
// with every ground–sky return (`ground_sky_irradiance_with_returns`; see
// `AtmosphereTables::build`).

const GROUND_IRRADIANCE_DIRECTIONS: u32 = GROUND_IRRADIANCE_MU_SAMPLES * GROUND_IRRADIANCE_PHI_SAMPLES;

var<workgroup> partial_irradiance: array<vec3<f32>, GROUND_IRRADIANCE_DIRECTIONS>;

fn gather_ground_irradiance(k: u32, layer: u32, lid: u32) {
    let valid = layer < scene.body_count && scene.bodies[layer].has_atmosphere != 0u;
    if (valid) {
        let rb = scene.bodies[layer].atmosphere.bottom_radius;
        let x = Position(0.0, 0.0, inside_shell(rb, rb, scene.bodies[layer].atmosphere.top_radius));
        let mu_s = 2.0 * (f32(k) + 0.5) / f32(GROUND_IRRADIANCE_SIZE) - 1.0;
        let omega_s = Direction(sqrt(max((1.0 - mu_s) * (1.0 + mu_s), 0.0)), 0.0, mu_s);
        // Uniform in μ over (0, 1]: dω = dμ dφ; the azimuth half-range [0, π] is doubled by the
        // solar-plane symmetry.
        let d_mu = 1.0 / f32(GROUND_IRRADIANCE_MU_SAMPLES);
        let d_phi = PI / f32(GROUND_IRRADIANCE_PHI_SAMPLES);
        let i = lid / GROUND_IRRADIANCE_PHI_SAMPLES;
        let j = lid % GROUND_IRRADIANCE_PHI_SAMPLES;
        let mu = (f32(i) + 0.5) * d_mu;
        let sin_theta = sqrt((1.0 - mu) * (1.0 + mu));
        let phi = (f32(j) + 0.5) * d_phi;
        let omega = Direction(sin_theta * cos(phi), sin_theta * sin(phi), mu);
        set_ray_phase_values(layer, 0u, dot(omega, omega_s));
        let l = march_planet_ray(layer, x, omega, omega_s, true).radiance;
        partial_irradiance[lid] = l * (mu * d_mu * d_phi * 2.0);
    }
    workgroupBarrier();
    if (valid && lid == 0u) {
        // In a fixed order, so a rebuild gives the same bits.
        var e = Spectrum(0.0);
        for (var n = 0u; n < GROUND_IRRADIANCE_DIRECTIONS; n++) {
            e += partial_irradiance[n];
        }
        // E_g = (T_sun μ_s⁺ + E_atm)/(1 − a S̄); the table keeps E_g − T_sun μ_s⁺.
        let body = &scene.bodies[layer];
        let mu_s = 2.0 * (f32(k) + 0.5) / f32(GROUND_IRRADIANCE_SIZE) - 1.0;
        let direct = transmittance_to_top(layer, body.atmosphere.bottom_radius, mu_s) * max(mu_s, 0.0);
        let returns = Spectrum(1.0) / max(Spectrum(1.0) - body.albedo.xyz * body.atmosphere.ground_return.xyz, Spectrum(1e-3));
        ground_irradiance_out[layer * GROUND_IRRADIANCE_SIZE + k] = vec4<f32>((direct + e) * returns - direct, 0.0);
    }
}

@compute @workgroup_size(GROUND_IRRADIANCE_DIRECTIONS, 1, 1)
fn build_ground_irradiance(@builtin(workgroup_id) group: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    gather_ground_irradiance(group.x, group.y, lid);
}
