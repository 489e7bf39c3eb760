// Several bodies (mirrors bodies.rs): light filtered through every atmosphere on its way
// (`filterLightThroughAtmospheres`), shadows with a limb-darkened penumbra, refraction. `x` is
// frame-relative (camera at 0); each function subtracts the body's centre itself.

/// Transmittance of body `body` for light from the sun (direction ω_s, angular radius α_s, limb
/// darkening `limb_darkening`) to x. `use_tables` stands for the Rust
/// `Option<&AtmosphereTables>`: the transmittance LUT serves straight rays inside the shell.
fn body_light_transmittance(body: u32, use_tables: bool, x: Position, omega_s: Direction, alpha_s: Angle, limb_darkening: LimbDarkening) -> Spectrum {
    let b = &scene.bodies[body];
    let rel = x - b.centre.xyz;
    let d = length(rel);
    // The specialised and the general cases are the two sides of one `if`, not an early
    // return: a software GPU skips a block that no lane of a SIMD group enters, but runs the
    // code after a return with the returned lanes masked (the browser's shader compiler does not
    // remove it for a pipeline constant), so the general case would cost every sunlit point.
    var t = Spectrum(0.0);
    if (!EXACT_LIGHT_PATHS) {
        // The host proved (shape.rs) that every point of this frame is inside the shell and,
        // without refraction, sees the sun above its horizon: the branches below that serve it.
        if (b.atmosphere.has_refraction != 0u) {
            t = refracted_sunlight_inside(body, limb_darkening, d, dot(rel, omega_s) / d, alpha_s);
        } else {
            t = transmittance_to_top(body, d, dot(rel, omega_s) / d);
        }
    } else {
        t = general_body_light_transmittance(body, use_tables, rel, d, omega_s, alpha_s, limb_darkening);
    }
    return t;
}

/// `body_light_transmittance` at `rel` (relative to the body's centre, at distance d) with every
/// light path: no atmosphere, refraction, outside the shell, shadow and penumbra.
fn general_body_light_transmittance(body: u32, use_tables: bool, rel: Position, d: Length, omega_s: Direction, alpha_s: Angle, limb_darkening: LimbDarkening) -> Spectrum {
    let b = &scene.bodies[body];
    if (b.has_atmosphere == 0u) {
        return Spectrum(1.0) - blocked_fraction(b.centre.w, rel, d, omega_s, alpha_s, limb_darkening);
    }
    let a = &b.atmosphere;
    if (a.has_refraction != 0u) {
        return refracted_light_transmittance(body, limb_darkening, rel, omega_s, alpha_s);
    }
    if (!ray_sphere_segment(rel, omega_s, Position(0.0), a.top_radius).hit) {
        return Spectrum(1.0);
    }
    if (use_tables) {
        if (d <= a.top_radius && !planet_blocks_ray(a.bottom_radius, rel, omega_s)) {
            return transmittance_to_top(body, d, dot(rel, omega_s) / d);
        }
    }
    let f = blocked_fraction(a.bottom_radius, rel, d, omega_s, alpha_s, limb_darkening);
    if (all(f <= Spectrum(0.0))) {
        return atmosphere_light_transmittance(body, rel, omega_s);
    }
    if (all(f >= Spectrum(1.0))) {
        return Spectrum(0.0);
    }
    var visible_ray = omega_s;
    if (planet_blocks_ray(a.bottom_radius, rel, omega_s)) {
        visible_ray = limb_direction(rel, omega_s, a.bottom_radius);
    }
    return straight_transmittance(body, rel, visible_ray) * (Spectrum(1.0) - f);
}

/// e^(−τ) along a straight ray from `rel` to the top of the shell (no blocking test).
fn straight_transmittance(atmosphere: u32, rel: Position, omega: Direction) -> Spectrum {
    let seg = ray_sphere_segment(rel, omega, Position(0.0), scene.bodies[atmosphere].atmosphere.top_radius);
    if (!seg.hit) {
        return Spectrum(1.0);
    }
    return beer_lambert(optical_depth(atmosphere, rel, omega, seg.t_near, seg.t_far, LIGHT_PATH_SEGMENTS));
}

/// The fraction of the sun's light (limb darkened, per channel) hidden by a sphere of `radius`
/// at distance d.
fn blocked_fraction(radius: Length, rel: Position, d: Length, omega_s: Direction, alpha_s: Angle, limb_darkening: LimbDarkening) -> Spectrum {
    if (d <= radius) {
        return Spectrum(1.0);
    }
    let angles = occulter_angles(radius, rel, d, omega_s);
    return covered_fraction(limb_darkening, alpha_s, angles.x, angles.y);
}

/// `occulter_angles` outside the sphere (d > radius): (α_b, θ), its angular radius and its
/// centre's angle from the light's direction.
fn occulter_angles(radius: Length, rel: Position, d: Length, omega_s: Direction) -> vec2<f32> {
    return vec2<f32>(asin(radius / d), 2.0 * asin(min(0.5 * length(-rel / d - omega_s), 1.0)));
}

/// The direction from `rel` grazing the sphere of `radius`, in the plane of ω and the centre.
fn limb_direction(rel: Position, omega: Direction, radius: Length) -> Direction {
    let d = length(rel);
    let u = -rel / d;
    var v = omega - u * dot(omega, u);
    let lv = length(v);
    v = select(Direction(0.0), v / lv, lv > 0.0);
    let sin_a = min(radius / d, 1.0);
    return normalize(u * sqrt(1.0 - sin_a * sin_a) + v * sin_a);
}

/// The writeup's `filterLightThroughAtmospheres`: the sunlight reaching x after crossing every
/// body on its way; the transmittances multiply. `skip` leaves one body out (a value ≥
/// MAX_BODIES skips none), and the light's own body (`light_emitter`) is never in its way;
/// `use_tables` as in `body_light_transmittance`.
fn filter_light_through_atmospheres(use_tables: bool, x: Position, omega_s: Direction, light: u32, skip: u32) -> Spectrum {
    return filter_light_through_bodies(use_tables, x, omega_s, light, skip, false, 0.0);
}

/// Both filters: where `spread_shadows`, an airless body's shadow spread by the kernel at
/// `altitude` in body `skip`'s air, computed once and only for a point in a penumbra (outside
/// it no node is shadowed either).
fn filter_light_through_bodies(use_tables: bool, x: Position, omega_s: Direction, light: u32, skip: u32, spread_shadows: bool, altitude: Length) -> Spectrum {
    let sun_angular_radius = scene.lights[light].direction.w;
    let limb_darkening = scene.lights[light].limb_darkening;
    let emitter = light_emitter(light);
    var t = Spectrum(1.0);
    var kernel: ShadowSpread;
    var have_kernel = false;
    for (var i = 0u; i < scene.body_count; i++) {
        if (i == skip || i == emitter) {
            continue;
        }
        let b = &scene.bodies[i];
        if (spread_shadows && b.has_atmosphere == 0u) {
            let rel = x - b.centre.xyz;
            let d = length(rel);
            if (d <= b.centre.w) {
                t = Spectrum(0.0);
            } else {
                let angles = occulter_angles(b.centre.w, rel, d, omega_s);
                if (angles.y < sun_angular_radius + angles.x) {
                    if (!have_kernel) {
                        kernel = shadow_spread_at(skip, altitude);
                        have_kernel = true;
                    }
                    t *= spread_visible_fraction(kernel, d, angles.y, angles.x, sun_angular_radius, limb_darkening);
                }
            }
        } else {
            t *= body_light_transmittance(i, use_tables, x, omega_s, sun_angular_radius, limb_darkening);
        }
        if (all(t == Spectrum(0.0))) {
            break;
        }
    }
    return t;
}

/// `bodies::ShadowSpread`: where the light that a point scatters a second time was scattered the
/// first time, as nodes at horizontal distances `offsets` (m) with weights per channel.
struct ShadowSpread {
    offsets: array<f32, 5>,
    weights: array<Spectrum, 5>,
}

/// `spread_optical_depth_above`: the transport depth from `altitude` to the top of body
/// `atmosphere`'s shell, the scattering ∫ σ_s (1 − ḡ) dz as its channels' mean, the absorption
/// per channel; Gauss–Legendre segments crowded toward the bottom.
fn spread_optical_depth_above(atmosphere: u32, altitude: Length) -> Spectrum {
    let a = &scene.bodies[atmosphere].atmosphere;
    let thickness = thickness(atmosphere);
    let z0 = clamp(altitude, 0.0, thickness);
    var tau = Spectrum(0.0);
    for (var i = 0u; i < 4u * SHADOW_SPREAD_SEGMENTS; i++) {
        let q = dense_node(i, SHADOW_SPREAD_SEGMENTS, thickness - z0);
        var scattering = Spectrum(0.0);
        var absorption = Spectrum(0.0);
        for (var c = 0u; c < a.constituent_count; c++) {
            let constituent = &a.constituents[c];
            let rho = density(constituent.density, z0 + q.x, thickness);
            scattering += constituent.scattering.xyz * (Spectrum(1.0) - constituent.mean_cosine.xyz) * rho;
            absorption += constituent.absorption.xyz * rho;
        }
        tau += (Spectrum(dot(scattering, Spectrum(1.0 / 3.0))) + absorption) * q.y;
    }
    return tau;
}

/// `ShadowSpread::at` for a point at `altitude` in body `atmosphere`'s air.
fn shadow_spread_at(atmosphere: u32, altitude: Length) -> ShadowSpread {
    let spread_length = max(scene.bodies[atmosphere].atmosphere.vertical_scattering_optical_depth.w, 1.0);
    let tau = spread_optical_depth_above(atmosphere, altitude);
    var out: ShadowSpread;
    var total = Spectrum(0.0);
    for (var k = 0u; k < 5u; k++) {
        out.offsets[k] = SHADOW_SPREAD_NODES[k].x * spread_length;
        let x = tau * (SHADOW_SPREAD_DEPTH_SHARE * SHADOW_SPREAD_NODES[k].x);
        out.weights[k] = max(beer_lambert(x), beer_lambert(2.0 * sqrt(x))) * SHADOW_SPREAD_NODES[k].y;
        total += out.weights[k];
    }
    for (var k = 0u; k < 5u; k++) {
        out.weights[k] /= max(total, Spectrum(1e-30));
    }
    return out;
}

/// `ShadowSpread::visible_fraction`: the sun's light reaching the air round `rel` (from the
/// centre of an airless body of `radius`) at the kernel's nodes, each node's ring taken at its
/// mean angle from the axis; `theta` the point's own angle from it, α_b the body's radius.
fn spread_visible_fraction(spread: ShadowSpread, d: Length, theta: Angle, alpha_b: Angle, alpha_s: Angle, limb_darkening: LimbDarkening) -> Spectrum {
    var visible = Spectrum(0.0);
    for (var k = 0u; k < 5u; k++) {
        let delta = spread.offsets[k] / d;
        let spread_angle = sqrt(theta * theta + delta * delta);
        visible += spread.weights[k] * (Spectrum(1.0) - covered_fraction(limb_darkening, alpha_s, alpha_b, spread_angle));
    }
    return visible;
}

/// `filter_spread_light_through_atmospheres`: `filter_light_through_atmospheres` for the light a
/// point at `altitude` in body `skip`'s air scatters a second time or more, each airless body's
/// shadow spread by `shadow_spread_at`.
fn filter_spread_light_through_atmospheres(use_tables: bool, x: Position, omega_s: Direction, light: u32, skip: u32, altitude: Length) -> Spectrum {
    return filter_light_through_bodies(use_tables, x, omega_s, light, skip, true, altitude);
}

/// The body whose reflected sunlight light `l` is (`LightSource::emitter`); MAX_BODIES for a sun.
fn light_emitter(l: u32) -> u32 {
    return u32(scene.lights[l].position.w);
}
