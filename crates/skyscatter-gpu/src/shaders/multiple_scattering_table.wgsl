// Lookup in the multiple-scattering LUT (`AtmosphereTables::multiple_scattering`).

// The table is ORDER_MOMENTS MULTIPLE_SCATTERING_LUT_HEIGHTs tall: rows [0, H) hold ln Ψ_ms
// (`AtmosphereTables::multiple_scattering`), the next 2H the vertical and the sunward dipole
// ratio, the last 3H the quadrupole's ratios [Q_zz, Q_xx, Q_xz]/A (`OrderTable`), each part
// interpolated within itself.

/// The higher orders' source at `rel` (from the body's centre) toward a viewer looking along
/// `view`, the sun along `omega_s` (`AtmosphereTables::multiple_scattering_source`).
/// units: m⁻¹ sr⁻¹.
fn multiple_scattering_source(tables: u32, rel: Position, view: Direction, omega_s: Direction, medium: MediumSample) -> Spectrum {
    let a = &scene.bodies[tables].atmosphere;
    let r = length(rel);
    let uv = multiple_scattering_uv_from_r_mu_s(a.bottom_radius, a.top_radius, r, dot(rel, omega_s) / r);
    let m = multiple_scattering_moments(tables, uv);
    return moments_source(m, view_cosines(rel, view, omega_s), medium);
}

/// Σ_c σ_s,c (A + ḡ_c B⃗·v + λ₂,c vᵀQv) for a field given as `OrderTable` holds it (ln A, then
/// B⃗ and Q over A), floored at 0 (`moments_source`).
fn moments_source(m: array<Spectrum, ORDER_MOMENTS>, cosines: vec2<f32>, medium: MediumSample) -> Spectrum {
    let mean = exp_from_log_table(m[0]);
    let vz = cosines.x;
    let vx = cosines.y;
    let vy2 = max(1.0 - vz * vz - vx * vx, 0.0);
    let dipole = m[1] * vz + m[2] * vx;
    let quadrupole = m[3] * (vz * vz - vy2) + m[4] * (vx * vx - vy2) + m[5] * (2.0 * vx * vz);
    return max(medium.sigma_s * mean + medium.sigma_s_mean_cosine * mean * dipole + medium.sigma_s_quadrupole * mean * quadrupole, Spectrum(0.0));
}

/// The cosines of `view` with the local vertical at `rel` and the horizontal direction toward
/// the sun there, 0 for a sun in the zenith or the nadir (`view_cosines`).
fn view_cosines(rel: Position, view: Direction, omega_s: Direction) -> vec2<f32> {
    let up = normalize(rel);
    let horizontal = omega_s - up * dot(omega_s, up);
    let l = length(horizontal);
    var sunward = 0.0;
    if (l > 1e-6) {
        sunward = dot(view, horizontal) / l;
    }
    return vec2<f32>(dot(view, up), sunward);
}

/// ln max(x, LOG_TABLE_FLOOR) per channel (`log_for_table`).
fn log_for_table(x: Spectrum) -> Spectrum {
    return log(max(x, Spectrum(LOG_TABLE_FLOOR)));
}

/// The inverse of `log_for_table`, with the floor mapped back to 0 (`exp_from_log_table`).
fn exp_from_log_table(x: Spectrum) -> Spectrum {
    return select(exp(x), Spectrum(0.0), x <= Spectrum(log(LOG_TABLE_FLOOR)));
}
