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

/// Whether this invocation follows the sun's beam with the light its forward peaks keep in it
/// (the first scattering order, `ScatteringOrders`): `transmittance_to_top` gives that beam,
/// T + T s ln(1/T) (`forward_peak_light`), and `set_ray_phase_values` clips each phase at its peak
/// (`PhaseFunction::forward_peak_clip`). Every other pass sees the light as it is.
var<private> forward_peaks_in_beam: bool = false;

/// Whether `extinction` leaves out each constituent's forward peak, f σ_s
/// (`Atmosphere::with_forward_peaks_in_the_beam`): set by the pass that builds the table of that
/// air (`transmittance_lut`'s upper layers) and nowhere else.
var<private> air_less_forward_peaks: bool = false;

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
            let beam_scattering = select(Spectrum(1.0), 1.0 - constituent.forward_peak.xyz, air_less_forward_peaks);
            sigma_t += (constituent.scattering.xyz * beam_scattering + constituent.absorption.xyz) * rho;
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
        let constituent = &scene.bodies[atmosphere].atmosphere.constituents[c];
        let p = evaluate_phase(constituent.phase, nu);
        // Only the forward hemisphere, where the peak is (`clip_forward_peak`).
        ray_phase_values[light][c] = select(p, min(p, constituent.forward_peak_clip.xyz), forward_peaks_in_beam && nu > 0.0);
    }
}
