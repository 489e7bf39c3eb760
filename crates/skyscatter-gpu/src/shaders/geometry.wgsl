// Ray–sphere geometry (mirrors geometry.rs). Rays are `origin + t * direction`, unit direction,
// t in m.

/// Two distances where a ray's line meets a sphere, `t_near <= t_far`; `hit` false on a miss
/// (Rust: `Option<(Length, Length)>`).
struct RaySphere {
    t_near: Length,
    t_far: Length,
    hit: bool,
}

/// Stable form (Numerical Recipes §5.6) as in geometry.rs. In f32 the half chord is taken as
/// sqrt((R − b)(R + b)) rather than sqrt(R² − b²): R² of a planet is ~4e13 m², whose f32
/// spacing (4e6 m²) would swamp the chord of a ray grazing the ground.
fn ray_sphere_intersections(origin: Position, direction: Direction, centre: Position, radius: Length) -> RaySphere {
    let oc = origin - centre;
    let t_ca = -dot(oc, direction);
    let perp = oc + direction * t_ca;
    let b = length(perp);
    if (b > radius) {
        return RaySphere(0.0, 0.0, false);
    }
    let half_chord = sqrt((radius - b) * (radius + b));
    return RaySphere(t_ca - half_chord, t_ca + half_chord, true);
}

/// The segment inside a sphere, clipped to t >= 0.
fn ray_sphere_segment(origin: Position, direction: Direction, centre: Position, radius: Length) -> RaySphere {
    let s = ray_sphere_intersections(origin, direction, centre, radius);
    if (!s.hit || s.t_far < 0.0) {
        return RaySphere(0.0, 0.0, false);
    }
    return RaySphere(max(s.t_near, 0.0), s.t_far, true);
}

/// The one rule for "on the surface" (geometry.rs `ray_hits_sphere`): inside the sphere a ray
/// always meets it; within SURFACE_TOLERANCE of it, when it points below the horizon; outside,
/// when it points down with an impact parameter of at most the radius (Bruneton's
/// `RayIntersectsGround`). Decided from (r, μ), not from the sign of t_far: for an origin a metre
/// above a planet, t_far of a rising ray is −1 m in exact arithmetic but the difference of two
/// 4e6 m terms in f32, ±1 m, which would let the ground behind the camera "hit".
fn ray_hits_sphere(radius: Length, r: Length, mu: Number) -> bool {
    if (r < radius - SURFACE_TOLERANCE) {
        return true;
    }
    if (r <= radius + SURFACE_TOLERANCE) {
        return mu < 0.0;
    }
    return mu < 0.0 && r * sqrt(max((1.0 - mu) * (1.0 + mu), 0.0)) <= radius;
}

/// First hit of a solid sphere ahead (t >= 0), by the rule of `ray_hits_sphere`: an origin
/// inside the sphere, or on it looking down, is a hit at 0. The distance is `t_near`; `hit`
/// false when there is none.
fn ray_sphere_first_hit(origin: Position, direction: Direction, centre: Position, radius: Length) -> RaySphere {
    let oc = origin - centre;
    let r = length(oc);
    let mu = select(-1.0, dot(oc, direction) / r, r > 0.0);
    if (!ray_hits_sphere(radius, r, mu)) {
        return RaySphere(0.0, 0.0, false);
    }
    if (r <= radius + SURFACE_TOLERANCE) {
        return RaySphere(0.0, 0.0, true);
    }
    let b = r * sqrt(max((1.0 - mu) * (1.0 + mu), 0.0));
    let t = max(-r * mu - sqrt(max((radius - b) * (radius + b), 0.0)), 0.0);
    return RaySphere(t, t, true);
}

/// (t_ca, b): distance along the ray to the closest approach to `centre`, and the impact
/// parameter.
fn closest_approach(origin: Position, direction: Direction, centre: Position) -> vec2<f32> {
    let oc = origin - centre;
    let t_ca = -dot(oc, direction);
    return vec2<f32>(t_ca, length(oc + direction * t_ca));
}

/// The angle between two unit vectors. atan2 of the cross and dot products keeps precision for
/// the sub-degree angles of sun discs, where acos of a dot product near 1 loses half the digits
/// in f32.
fn angle_between(a: Direction, b: Direction) -> Angle {
    return atan2(length(cross(a, b)), dot(a, b));
}

/// Fraction of disc 1 (angular radius a1) covered by disc 2 (a2) with centres theta apart.
fn disc_overlap_fraction(a1: Angle, a2: Angle, theta: Angle) -> Number {
    if (a1 <= 0.0) {
        return select(0.0, 1.0, theta < a2);
    }
    if (theta >= a1 + a2) {
        return 0.0;
    }
    if (theta <= abs(a2 - a1)) {
        return select((a2 * a2) / (a1 * a1), 1.0, a2 >= a1);
    }
    let d = theta;
    let c1 = acos(clamp((d * d + a1 * a1 - a2 * a2) / (2.0 * d * a1), -1.0, 1.0));
    let c2 = acos(clamp((d * d + a2 * a2 - a1 * a1) / (2.0 * d * a2), -1.0, 1.0));
    let area = a1 * a1 * (c1 - sin(c1) * cos(c1)) + a2 * a2 * (c2 - sin(c2) * cos(c2));
    return clamp(area / (PI * a1 * a1), 0.0, 1.0);
}

/// Two unit vectors completing `n` to an orthonormal frame (`orthonormal_basis`; Duff et al.
/// 2017, branchless but for the sign).
fn orthonormal_basis(n: Direction) -> array<Direction, 2> {
    let sign = select(-1.0, 1.0, n.z >= 0.0);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    return array<Direction, 2>(
        Direction(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        Direction(b, sign + n.y * n.y * a, -n.y),
    );
}
