// Pass: Ψ_ms over (r, μ_s) with the ground lit by the sun and the sky
// (`build_multiple_scattering_lut`; Hillaire 2020 §5.5). One workgroup per texel and layer,
// one invocation per direction of the sphere integral. Run twice per rebuild: over a black
// ground, then with the ground lit by the sky irradiance computed from the first (see
// `AtmosphereTables::build`).
//
// `march_planet_ray` can add σ_s Ψ_ms; this pass never asks it to, and binds a placeholder at
// `multiple_scattering_lut` so the table it writes is not also bound for reading.

const MS_SPHERE_DIRECTIONS: u32 = MS_SPHERE_MU_SAMPLES * MS_SPHERE_PHI_SAMPLES;

var<workgroup> partial_radiance: array<vec3<f32>, MS_SPHERE_DIRECTIONS>;
var<workgroup> partial_transfer: array<vec3<f32>, MS_SPHERE_DIRECTIONS>;

fn gather_multiple_scattering(group: vec3<u32>, lid: u32, black_ground: bool) {
    let layer = group.z;
    let valid = layer < scene.body_count && scene.bodies[layer].has_atmosphere != 0u;
    if (valid) {
        let body = &scene.bodies[layer];
        let rb = body.atmosphere.bottom_radius;
        let rt = body.atmosphere.top_radius;
        let u = (f32(group.x) + 0.5) / f32(MULTIPLE_SCATTERING_LUT_WIDTH);
        let v = (f32(group.y) + 0.5) / f32(MULTIPLE_SCATTERING_LUT_HEIGHT);
        let r_mu_s = r_mu_s_from_multiple_scattering_uv(rb, rt, u, v);
        let x = Position(0.0, 0.0, inside_shell(r_mu_s.x, rb, rt));
        let mu_s = r_mu_s.y;
        let omega_s = Direction(sqrt(max((1.0 - mu_s) * (1.0 + mu_s), 0.0)), 0.0, mu_s);
        // φ over [0, π] with doubled weights: the sun lies in the xz plane.
        let d_omega = 4.0 * PI / f32(MS_SPHERE_MU_SAMPLES * 2u * MS_SPHERE_PHI_SAMPLES) * 2.0;
        let i = lid / MS_SPHERE_PHI_SAMPLES;
        let j = lid % MS_SPHERE_PHI_SAMPLES;
        let mu = 1.0 - 2.0 * (f32(i) + 0.5) / f32(MS_SPHERE_MU_SAMPLES);
        let sin_theta = sqrt(max((1.0 - mu) * (1.0 + mu), 0.0));
        let phi = PI * (f32(j) + 0.5) / f32(MS_SPHERE_PHI_SAMPLES);
        let omega = Direction(sin_theta * cos(phi), sin_theta * sin(phi), mu);
        set_isotropic_phase_values(layer, 0u);
        let ray = march_planet_ray(layer, x, omega, omega_s, false);
        var l = ray.radiance;
        if (ray.hits_ground && !black_ground) {
            let g = ray.ground;
            let mu_g = dot(g, omega_s) / length(g);
            let direct = transmittance_to_top(layer, rb, mu_g) * max(mu_g, 0.0);
            let e_ground = direct + ground_sky_irradiance(layer, mu_g);
            l += ray.throughput * e_ground * body.albedo.xyz / PI;
        }
        partial_radiance[lid] = l * (P_U * d_omega);
        partial_transfer[lid] = ray.transfer * (P_U * d_omega);
    }
    workgroupBarrier();
    if (valid && lid == 0u) {
        var l_2nd = Spectrum(0.0);
        var f_ms = Spectrum(0.0);
        for (var n = 0u; n < MS_SPHERE_DIRECTIONS; n++) {
            l_2nd += partial_radiance[n];
            f_ms += partial_transfer[n];
        }
        // Ψ_ms = L_2nd / (1 − f_ms), the geometric series of higher orders.
        let series = Spectrum(1.0) / (Spectrum(1.0) - min(f_ms, Spectrum(0.999)));
        textureStore(multiple_scattering_lut_out, group.xy, layer, vec4<f32>(log_for_table(l_2nd * series), 1.0));
    }
}

@compute @workgroup_size(MS_SPHERE_DIRECTIONS, 1, 1)
fn build_multiple_scattering_lut_black_ground(@builtin(workgroup_id) group: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    gather_multiple_scattering(group, lid, true);
}

@compute @workgroup_size(MS_SPHERE_DIRECTIONS, 1, 1)
fn build_multiple_scattering_lut(@builtin(workgroup_id) group: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    gather_multiple_scattering(group, lid, false);
}
