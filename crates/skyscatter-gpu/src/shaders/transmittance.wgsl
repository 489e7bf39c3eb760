// Beer–Lambert transmittance (mirrors transmittance.rs; writeup Algorithm 1). Positions are
// relative to the planet's centre.

/// 4-point Gauss–Legendre nodes (x) and weights (y) on [−1, 1].
const GAUSS_LEGENDRE_4 = array<vec2<f32>, 4>(
    vec2<f32>(-0.8611363115940526, 0.3478548451374538),
    vec2<f32>(-0.3399810435848563, 0.6521451548625461),
    vec2<f32>(0.3399810435848563, 0.6521451548625461),
    vec2<f32>(0.8611363115940526, 0.3478548451374538),
);

/// σ_t at distance t along x + t ω.
fn extinction_along(atmosphere: u32, x: Position, omega: Direction, t: Length) -> Spectrum {
    return extinction(atmosphere, length(x + omega * t) - scene.bodies[atmosphere].atmosphere.bottom_radius);
}

/// τ = ∫ σ_t ds along x + t ω for t in [t0, t1], in `segments` Gauss–Legendre segments crowded
/// quadratically toward the line's lowest point (clamped to the segment), where the densest air
/// is, each side by `dense_node`.
fn optical_depth(atmosphere: u32, x: Position, omega: Direction, t0: Length, t1: Length, segments: u32) -> Spectrum {
    if (t1 <= t0) {
        return Spectrum(0.0);
    }
    let t_ca = closest_approach(x, omega, Position(0.0)).x;
    let t_m = clamp(t_ca, t0, t1);
    let total = t1 - t0;
    let n_before = min(u32(floor(f32(segments) * (t_m - t0) / total + 0.5)), segments);
    let n_after = segments - n_before;
    var tau = Spectrum(0.0);
    if (t_m > t0) {
        // Mirrored: from t_m backwards, so the dense end comes first.
        let n = max(n_before, 1u);
        for (var i = 0u; i < 4u * n; i++) {
            let q = dense_node(i, n, t_m - t0);
            tau += extinction_along(atmosphere, x, omega, t_m - q.x) * q.y;
        }
    }
    if (t1 > t_m) {
        let n = max(n_after, 1u);
        for (var i = 0u; i < 4u * n; i++) {
            let q = dense_node(i, n, t1 - t_m);
            tau += extinction_along(atmosphere, x, omega, t_m + q.x) * q.y;
        }
    }
    return tau;
}

/// Node i of the 4 n Gauss–Legendre nodes of `integrate_dense_at_start` over [0, len]: n
/// segments crowded quadratically toward 0, 4 nodes each. (position, weight).
fn dense_node(i: u32, n: u32, len: f32) -> vec2<f32> {
    let segment = i / 4u;
    let u0 = f32(segment) / f32(n);
    let u1 = f32(segment + 1u) / f32(n);
    let s0 = len * u0 * u0;
    let s1 = len * u1 * u1;
    let half = 0.5 * (s1 - s0);
    let node = GAUSS_LEGENDRE_4[i % 4u];
    return vec2<f32>(0.5 * (s0 + s1) + half * node.x, node.y * half);
}

/// T = e^(−τ) per channel.
fn beer_lambert(tau: Spectrum) -> Spectrum {
    return exp(-tau);
}

/// The planet's solid sphere blocks the straight ray from x along ω.
fn planet_blocks_ray(bottom_radius: Length, x: Position, omega: Direction) -> bool {
    let ca = closest_approach(x, omega, Position(0.0));
    return ca.x > 0.0 && ca.y < bottom_radius;
}

/// The writeup's `getAtmosphereLightTransmittance` (Algorithm 1) for straight rays: 1 for a ray
/// that misses the shell, 0 for one the planet blocks, else e^(−τ) along it. Atmospheres with
/// refraction bend their light instead (refraction.wgsl; bodies.wgsl chooses).
fn atmosphere_light_transmittance(atmosphere: u32, x: Position, omega_s: Direction) -> Spectrum {
    let a = &scene.bodies[atmosphere].atmosphere;
    let seg = ray_sphere_segment(x, omega_s, Position(0.0), a.top_radius);
    if (!seg.hit) {
        return Spectrum(1.0);
    }
    if (planet_blocks_ray(a.bottom_radius, x, omega_s)) {
        return Spectrum(0.0);
    }
    return beer_lambert(optical_depth(atmosphere, x, omega_s, seg.t_near, seg.t_far, LIGHT_PATH_SEGMENTS));
}
