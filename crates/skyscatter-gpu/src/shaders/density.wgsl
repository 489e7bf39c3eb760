// Height-dependent density profiles (mirrors density.rs): the relative density ρ ∈ [0, 1] at an
// altitude (m above the surface) in a shell of `atmosphere_thickness` = R_a − R_p (m).

/// The writeup's normalised height h = (r − R_p)/(R_a − R_p), clamped to [0, 1].
fn normalised_height(altitude: Length, atmosphere_thickness: Length) -> Number {
    return clamp(altitude / atmosphere_thickness, 0.0, 1.0);
}

/// `DensityProfile::density`.
fn density(profile: DensityProfile, altitude: Length, atmosphere_thickness: Length) -> Number {
    let p = profile.params;
    switch profile.kind {
        case PROFILE_EXPONENTIAL: {
            return exp(-max(altitude, 0.0) / p.x);
        }
        case PROFILE_TENT: {
            if (altitude <= p.x || altitude >= p.z) {
                return 0.0;
            }
            if (altitude < p.y) {
                return (altitude - p.x) / (p.y - p.x);
            }
            return (p.z - altitude) / (p.z - p.y);
        }
        case PROFILE_NORMALISED_EXPONENTIAL: {
            return exp(-p.x * normalised_height(altitude, atmosphere_thickness));
        }
        case PROFILE_NORMALISED_MIE: {
            let h = normalised_height(altitude, atmosphere_thickness);
            let one_minus_h = 1.0 - h;
            return exp(-p.x * h) * one_minus_h * one_minus_h * one_minus_h;
        }
        default: {
            return 1.0;
        }
    }
}
