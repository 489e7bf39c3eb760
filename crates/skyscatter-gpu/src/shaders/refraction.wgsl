// The refracted-light approximation (mirrors refraction.rs; writeup Algorithm 2). Equation (1)
// of refraction.rs: b = ρ − L δ₀ e^(−h/H) maps the straight sun ray's impact parameter b to the
// tangent altitude h_t of a virtual grazing path.

/// Solve (1) for h_t by bisection (m). Returns −1 where no bent ray reaches (deep umbra): Rust
/// returns `None`.
fn virtual_tangent_altitude(bottom_radius: Length, b: Length, l: Length, refraction: Refraction) -> Length {
    let delta0 = refraction.deviation_at_ground;
    let h_scale = refraction.scale_height;
    // f(h) = R + h − L δ₀ e^(−h/H) − b, with R − b taken first: both are ~6e6 m and their
    // difference is what matters.
    let d = bottom_radius - b;
    if (d - l * delta0 > 0.0) {
        return -1.0;
    }
    var lo = 0.0;
    var hi = max(b - bottom_radius, 0.0) + l * delta0 + 1.0;
    for (var i = 0; i < 48; i++) {
        let mid = 0.5 * (lo + hi);
        if (d + mid - l * delta0 * exp(-mid / h_scale) > 0.0) {
            hi = mid;
        } else {
            lo = mid;
        }
        if (hi - lo < 1e-3) {
            break;
        }
    }
    return 0.5 * (lo + hi);
}

/// Transmittance, dilution included, of the bent light reaching a point whose straight sun ray
/// has impact parameter b and closest approach l ahead. w = 1 when valid, 0 in the deep shadow
/// (Rust: `Option<Spectrum>`).
fn refracted_transmittance_for_impact(atmosphere: u32, refraction: Refraction, b: Length, l: Length, sun_angular_radius: Angle) -> vec4<f32> {
    let a = scene.bodies[atmosphere].atmosphere;
    let r_p = a.bottom_radius;
    let h_t = virtual_tangent_altitude(r_p, b, l, refraction);
    if (h_t < 0.0) {
        return vec4<f32>(0.0);
    }
    let rho = r_p + h_t;
    if (rho >= a.top_radius) {
        return vec4<f32>(1.0);
    }
    let half_chord = sqrt((a.top_radius - rho) * (a.top_radius + rho));
    let start = Position(rho, -half_chord, 0.0);
    let end = half_chord + min(l, half_chord);
    let tau = optical_depth(atmosphere, start, Direction(0.0, 1.0, 0.0), 0.0, end, LIGHT_PATH_SEGMENTS);
    let delta = refraction.deviation_at_ground * exp(-h_t / refraction.scale_height);
    let b_smeared = max(max(b, l * sun_angular_radius), 1.0);
    let dilution = min((rho / b_smeared) / (1.0 + l * delta / refraction.scale_height), 1.0);
    return vec4<f32>(beer_lambert(tau) * dilution, 1.0);
}

/// The writeup's `getApproximateRefractedLightTransmittance` for a point x (relative to the
/// planet's centre) whose straight ray toward the sun is blocked; 0 with refraction off.
fn approximate_refracted_light_transmittance(atmosphere: u32, x: Position, omega_s: Direction, sun_angular_radius: Angle) -> Spectrum {
    let a = scene.bodies[atmosphere].atmosphere;
    if (a.has_refraction == 0u) {
        return Spectrum(0.0);
    }
    let ca = closest_approach(x, omega_s, Position(0.0));
    if (!(ca.x > 0.0 && ca.y < a.bottom_radius)) {
        return Spectrum(0.0);
    }
    return refracted_transmittance_for_impact(atmosphere, a.refraction, ca.y, ca.x, sun_angular_radius).xyz;
}
