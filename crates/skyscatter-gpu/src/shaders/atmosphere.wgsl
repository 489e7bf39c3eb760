// An atmosphere's optical properties at a point (mirrors atmosphere.rs). An atmosphere is named
// by the index of its body in `scene.bodies`.

/// Optical properties at one point (`MediumSample`). units: m⁻¹ (sr⁻¹ for sigma_s_phase).
struct MediumSample {
    sigma_s: Spectrum,
    sigma_t: Spectrum,
    sigma_s_phase: Spectrum,
    /// Σ_c σ_s,c ḡ_c (`MediumSample::sigma_s_mean_cosine`).
    sigma_s_mean_cosine: Spectrum,
    /// Σ_c σ_s,c λ₂,c (`MediumSample::sigma_s_quadrupole`).
    sigma_s_quadrupole: Spectrum,
}

/// R_a − R_p. units: m.
fn thickness(atmosphere: u32) -> Length {
    let a = &scene.bodies[atmosphere].atmosphere;
    return a.top_radius - a.bottom_radius;
}

/// Extinction σ_t at `altitude`. units: m⁻¹.
fn extinction(atmosphere: u32, altitude: Length) -> Spectrum {
    let n = scene.bodies[atmosphere].atmosphere.constituent_count;
    let thickness = thickness(atmosphere);
    var sigma_t = Spectrum(0.0);
    for (var c = 0u; c < n; c++) {
        let constituent = &scene.bodies[atmosphere].atmosphere.constituents[c];
        let rho = density(constituent.density, altitude, thickness);
        if (rho > 0.0) {
            sigma_t += (constituent.scattering.xyz + constituent.absorption.xyz) * rho;
        }
    }
    return sigma_t;
}

/// `Atmosphere::sample`: σ_s, σ_t and Σ σ_s,c P_c at `altitude`, with the phase values of the
/// ray being marched (`ray_phase_values[light]`, set by `set_ray_phase_values`).
fn sample_medium(atmosphere: u32, altitude: Length, light: u32) -> MediumSample {
    let n = scene.bodies[atmosphere].atmosphere.constituent_count;
    let thickness = thickness(atmosphere);
    var s = MediumSample(Spectrum(0.0), Spectrum(0.0), Spectrum(0.0), Spectrum(0.0), Spectrum(0.0));
    for (var c = 0u; c < n; c++) {
        let constituent = &scene.bodies[atmosphere].atmosphere.constituents[c];
        let rho = density(constituent.density, altitude, thickness);
        if (rho > 0.0) {
            let sigma_s = constituent.scattering.xyz * rho;
            s.sigma_s += sigma_s;
            s.sigma_t += sigma_s + constituent.absorption.xyz * rho;
            s.sigma_s_phase += sigma_s * ray_phase_values[light][c];
            s.sigma_s_mean_cosine += sigma_s * constituent.mean_cosine.xyz;
            s.sigma_s_quadrupole += sigma_s * constituent.quadrupole_transfer.xyz;
        }
    }
    return s;
}

/// Each constituent's phase value along the ray being marched, per light: ν is constant along
/// a ray, so they are computed once per ray (`Atmosphere::phase_values`).
var<private> ray_phase_values: array<array<Spectrum, MAX_CONSTITUENTS>, MAX_LIGHTS>;

/// Fill `ray_phase_values[light]` for ν = `nu`.
fn set_ray_phase_values(atmosphere: u32, light: u32, nu: Number) {
    let n = scene.bodies[atmosphere].atmosphere.constituent_count;
    for (var c = 0u; c < n; c++) {
        ray_phase_values[light][c] = evaluate_phase(scene.bodies[atmosphere].atmosphere.constituents[c].phase, nu);
    }
}
