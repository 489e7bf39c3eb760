// Phase functions (mirrors phase.rs), normalised over the sphere. nu = cos θ between the view
// direction and the direction toward the light. units: sr⁻¹.

/// P_R(θ) = 3/(16π) (1 + cos²θ), writeup §2.1.
fn rayleigh_phase(nu: Number) -> Number {
    return 3.0 / (16.0 * PI) * (1.0 + nu * nu);
}

/// P_HG(θ) = (1 − g²) / (4π (1 + g² − 2g cos θ)^{3/2}), writeup §2.2. domain: g ∈ (−1, 1).
fn henyey_greenstein_phase(g: Number, nu: Number) -> Number {
    let denom = 1.0 + g * g - 2.0 * g * nu;
    return (1.0 - g * g) / (4.0 * PI * denom * sqrt(denom));
}

/// Cornette–Shanks 1992 eq. 8. domain: g ∈ (−1, 1).
fn cornette_shanks_phase(g: Number, nu: Number) -> Number {
    let k = 3.0 / (8.0 * PI) * (1.0 - g * g) / (2.0 + g * g);
    let denom = 1.0 + g * g - 2.0 * g * nu;
    return k * (1.0 + nu * nu) / (denom * sqrt(denom));
}

/// `PhaseFunction::evaluate`: the value per channel.
fn evaluate_phase(phase: PhaseFunction, nu: Number) -> Spectrum {
    switch phase.kind {
        case PHASE_RAYLEIGH: {
            return Spectrum(rayleigh_phase(nu));
        }
        case PHASE_HENYEY_GREENSTEIN: {
            return Spectrum(
                henyey_greenstein_phase(phase.g.x, nu),
                henyey_greenstein_phase(phase.g.y, nu),
                henyey_greenstein_phase(phase.g.z, nu),
            );
        }
        case PHASE_CORNETTE_SHANKS: {
            return Spectrum(
                cornette_shanks_phase(phase.g.x, nu),
                cornette_shanks_phase(phase.g.y, nu),
                cornette_shanks_phase(phase.g.z, nu),
            );
        }
        default: {
            return Spectrum(1.0 / (4.0 * PI));
        }
    }
}
