// Multiple scattering (mirrors multiple_scattering.rs): the writeup's heuristic (Algorithm 3)
// and the shared pieces of the scattering orders' integrals (`scattering_orders.wgsl`).

/// Isotropic phase function p_u = 1/(4π). units: sr⁻¹.
const P_U: f32 = 1.0 / (4.0 * PI);

/// The writeup's `getApproximateMultipleScattering` (Algorithm 3): the soft ambient glow of one
/// march step per unit sun irradiance. units: m⁻¹ sr⁻¹.
fn approximate_multiple_scattering(params: ApproximateMultipleScattering, atmosphere: u32, altitude: Length, sigma_s: Spectrum, light_transmittance: Spectrum) -> Spectrum {
    let density = (sigma_s.x + sigma_s.y + sigma_s.z) / 3.0;
    if (density < params.min_scattering) {
        return Spectrum(0.0);
    }
    let light = (light_transmittance.x + light_transmittance.y + light_transmittance.z) / 3.0;
    if (light < params.min_light_transmittance) {
        return Spectrum(0.0);
    }
    let h = normalised_height(altitude, thickness(atmosphere));
    let height_weight = pow(1.0 - h, params.height_exponent);
    let tinted = mix(Spectrum(light), light_transmittance, params.light_tint);
    // Saturates at the share of light scattered at all: bounded, unlike τ_s itself.
    let tau_s = scene.bodies[atmosphere].atmosphere.vertical_scattering_optical_depth.xyz;
    let scattered_share = Spectrum(1.0) - exp(-tau_s);
    return sigma_s * tinted * scattered_share * (params.gain * P_U * height_weight);
}

/// The `approx` mode's ground term (`approximate_ground_light`): the ground's reflected light,
/// a E_g/π, through the air below at the diffusivity factor's slant, into an isotropic phase
/// function. units: m⁻¹ sr⁻¹ per unit sun irradiance.
fn approximate_ground_light(sigma_s: Spectrum, albedo: Spectrum, ground_irradiance: Spectrum, transmittance_to_ground: Spectrum) -> Spectrum {
    let diffuse_transmittance = pow(max(transmittance_to_ground, Spectrum(0.0)), Spectrum(DIFFUSIVITY_FACTOR));
    return sigma_s * albedo * ground_irradiance * diffuse_transmittance / (2.0 * PI);
}

/// A radius a hair inside the shell [rb, rt]: 1 m in, or a quarter of the shell's thickness where
/// that is less.
fn inside_shell(r: Length, rb: Length, rt: Length) -> Length {
    let hair = min(0.25 * (rt - rb), 1.0);
    return min(max(r, rb + hair), rt - hair);
}

/// Step k of `march_steps`: (midpoint, length) of the k-th of n steps over [0, t_max] along a ray
/// from radius-vector x, crowded quadratically toward the line's lowest point. The Rust version
/// calls a closure per step; WGSL has none, so a loop asks for each step.
fn march_step(x: Position, omega: Direction, t_max: Length, n: u32, k: u32) -> vec2<f32> {
    let t_ca = clamp(-dot(x, omega), 0.0, t_max);
    var n_before = 0u;
    if (t_max > 0.0) {
        n_before = min(u32(floor(f32(n) * t_ca / t_max + 0.5)), n);
    }
    let n_after = n - n_before;
    if (k < n_before) {
        let i = n_before - 1u - k;
        let u0 = f32(i) / f32(n_before);
        let u1 = f32(i + 1u) / f32(n_before);
        let s0 = t_ca - t_ca * u1 * u1;
        let s1 = t_ca - t_ca * u0 * u0;
        return vec2<f32>(0.5 * (s0 + s1), s1 - s0);
    }
    let i = k - n_before;
    let rest = t_max - t_ca;
    let u0 = f32(i) / f32(n_after);
    let u1 = f32(i + 1u) / f32(n_after);
    let s0 = t_ca + rest * u0 * u0;
    let s1 = t_ca + rest * u1 * u1;
    return vec2<f32>(0.5 * (s0 + s1), s1 - s0);
}

/// ∫₀^Δ e^(−σ_t s) S ds = S (1 − e^(−σ_t Δ)) / σ_t, limit S Δ as σ_t → 0 (Hillaire 2020 §5.6.3).
fn integrate_step(source: Spectrum, sigma_t: Spectrum, step_transmittance: Spectrum, dt: Length) -> Spectrum {
    // 1e-12 m⁻¹ as in the CPU; in f32 the quotient is still accurate there, since 1 − e^(−σΔ)
    // is taken from the step transmittance computed once.
    let exact = source * (Spectrum(1.0) - step_transmittance) / max(sigma_t, Spectrum(1e-30));
    return select(source * dt, exact, sigma_t > Spectrum(1e-12));
}
