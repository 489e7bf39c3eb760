// Single scattering by ray marching with the multiple-scattering source terms (mirrors
// scattering.rs), over scenes of several bodies. Positions are frame-relative (camera at 0).

/// `LightSource::direction_from`: toward the sun from x.
fn light_direction_from(light: u32, x: Position) -> Direction {
    let l = &scene.lights[light];
    if (l.disc_radiance.w != 0.0) {
        return normalize(l.position.xyz - x);
    }
    return l.direction.xyz;
}

/// What a ray gathered (`RaySample`).
struct RaySample {
    diffuse: Spectrum,
    sun: Spectrum,
    transmittance: Spectrum,
}

/// In-scattered radiance and transmittance of a march (`Context::in_scattering` returns both).
struct InScattering {
    radiance: Spectrum,
    transmittance: Spectrum,
}

/// The source term of one march step at `rel` (relative to body i's centre) of a view ray along
/// `dir`, and its σ_t:
/// Σ_suns E [σ_s P T_light + multiple scattering]. `ray_phase_values` must hold this ray's
/// phase values. xyz of `source` in radiance per metre.
struct StepSource {
    source: Spectrum,
    sigma_t: Spectrum,
}

fn step_source(i: u32, rel: Position, dir: Direction) -> StepSource {
    let body = &scene.bodies[i];
    let altitude = length(rel) - body.atmosphere.bottom_radius;
    let p = body.centre.xyz + rel;
    var out = StepSource(Spectrum(0.0), Spectrum(0.0));
    for (var l = 0u; l < scene.light_count; l++) {
        let medium = sample_medium(i, altitude, l);
        out.sigma_t = medium.sigma_t;
        let part = light_step(i, l, rel, dir, light_direction_from(l, p), medium);
        out.source += (medium.sigma_s_phase * part.beam + part.rest) * scene.lights[l].irradiance.xyz;
    }
    if (scene.light_count == 0u) {
        out.sigma_t = extinction(i, altitude);
    }
    return out;
}

/// One light's share of a march step's source, per unit irradiance: σ_s P · `beam` + `rest`.
/// `beam` is the light that reaches the point along ω_s (with what the forward peaks kept in
/// the beam), which each constituent scatters by its phase function; `rest` is what no phase
/// value of the view ray weighs (the higher orders, the ground's light), so that the sky-view
/// stack can keep the two apart (`in_scattering_parts`).
struct LightStep {
    beam: Spectrum,
    rest: Spectrum,
}

fn light_step(i: u32, l: u32, rel: Position, dir: Direction, omega_s: Direction, medium: MediumSample) -> LightStep {
    let body = &scene.bodies[i];
    let a = &body.atmosphere;
    let light = &scene.lights[l];
    let p = body.centre.xyz + rel;
    let r = length(rel);
    let altitude = r - a.bottom_radius;
    let use_tables = scene.exact_transmittance == 0u;
    let own = body_light_transmittance(i, use_tables, p, omega_s, light.direction.w, light.limb_darkening);
    var others = Spectrum(1.0);
    if (SEVERAL_BODIES && scene.body_count != 1u) {
        others = filter_light_through_atmospheres(use_tables, p, omega_s, l, i);
    }
    var out = LightStep(own * others, Spectrum(0.0));
    // The higher orders see another body's shadow spread over the air round p.
    var spread_others = Spectrum(1.0);
    if (SEVERAL_BODIES && scene.body_count != 1u && MULTIPLE_SCATTERING_MODE != MULTIPLE_SCATTERING_NONE) {
        spread_others = filter_spread_light_through_atmospheres(use_tables, p, omega_s, l, i, altitude);
    }
    if (MULTIPLE_SCATTERING_MODE == MULTIPLE_SCATTERING_APPROX) {
        out.rest += approximate_multiple_scattering(a.approximate_multiple_scattering, i, altitude, medium.sigma_s, own * spread_others);
        // The ground straight below: its sun and sky light, and the air between.
        let mu_s = dot(rel, omega_s) / r;
        let direct = transmittance_to_top(i, a.bottom_radius, mu_s) * max(mu_s, 0.0);
        let e_ground = direct + ground_sky_irradiance(i, mu_s);
        let below = transmittance_to_top(i, a.bottom_radius, 1.0) / max(transmittance_to_top(i, r, 1.0), Spectrum(1e-30));
        out.rest += approximate_ground_light(medium.sigma_s, body.albedo.xyz, e_ground, min(below, Spectrum(1.0))) * spread_others;
    } else if (MULTIPLE_SCATTERING_MODE == MULTIPLE_SCATTERING_LUT) {
        // The light the forward peaks kept in the beam, scattered as the beam
        // (`ScatteringOrders`), and the orders.
        out.beam += forward_peak_light(i, own, r, dot(rel, omega_s) / r) * others;
        out.rest += multiple_scattering_source(i, rel, dir, omega_s, medium) * spread_others;
    }
    return out;
}

/// Set `ray_phase_values` for a view ray along `dir` in body i's atmosphere.
fn set_view_ray_phases(i: u32, dir: Direction) {
    for (var l = 0u; l < scene.light_count; l++) {
        set_ray_phase_values(i, l, dot(dir, scene.lights[l].direction.xyz));
    }
}

/// March the view ray from `start` for `length` inside body i's atmosphere in `steps` steps
/// (`Context::in_scattering`, with `lights` = the scene's).
fn in_scattering(i: u32, start: Position, dir: Direction, length: Length, steps: u32) -> InScattering {
    let centre = scene.bodies[i].centre.xyz;
    set_view_ray_phases(i, dir);
    let rel0 = start - centre;
    var radiance = Spectrum(0.0);
    var throughput = Spectrum(1.0);
    let n = steps;
    for (var k = 0u; k < n; k++) {
        let step = march_step(rel0, dir, length, n, k);
        let dt = step.y;
        let s = step_source(i, rel0 + dir * step.x, dir);
        let step_transmittance = beer_lambert(s.sigma_t * dt);
        radiance += throughput * integrate_step(s.source, s.sigma_t, step_transmittance, dt);
        // The airglow layer's light on this step, exact however long the step (airglow.wgsl),
        // where the CPU adds it: a mean source emitted / dt over the step, integrated as the
        // step's source, i.e. emitted × (1 − T)/(σ_t Δ). Apart from the scattered light's
        // integral (the same sum, the integral being linear in the source) for two reasons: at
        // 84–100 km a step's optical depth is 10⁻⁶, where f32's 1 − T keeps one digit
        // (`mean_step_transmittance`), and a scene without airglow keeps its bits (`AIRGLOW`
        // off: shape.rs).
        radiance += throughput * step_airglow(i, rel0, dir, step, s.sigma_t, step_transmittance);
        throughput *= step_transmittance;
    }
    return InScattering(radiance, throughput);
}

/// The airglow layer's light on march step `step` (midpoint, length) of a ray from `rel0`, as
/// `in_scattering` adds it (zero without airglow).
fn step_airglow(i: u32, rel0: Position, dir: Direction, step: vec2<f32>, sigma_t: Spectrum, step_transmittance: Spectrum) -> Spectrum {
    let dt = step.y;
    var emitted = Spectrum(0.0);
    if (AIRGLOW && dt > 0.0 && scene.bodies[i].airglow.heights.w > 0.0) {
        let bottom_radius = scene.bodies[i].atmosphere.bottom_radius;
        emitted = airglow_path_emission(i, bottom_radius, rel0, dir, step.x - 0.5 * dt, step.x + 0.5 * dt) * mean_step_transmittance(sigma_t * dt, step_transmittance);
    }
    return emitted;
}

/// What `in_scattering_parts` gathered: each constituent's single-scattered light before its
/// phase value (Σ_c P_c single[c] + rest is `in_scattering`'s radiance), the rest, and T.
struct InScatteringParts {
    single: array<Spectrum, MAX_CONSTITUENTS>,
    rest: Spectrum,
    transmittance: Spectrum,
}

/// `in_scattering` for light 0 alone, shining along `omega_s` from a distance, with each
/// constituent's phase value left out: the sky-view stack (`sky_view_stack.wgsl`) holds these
/// over the sun's elevation and weighs them by the phase of the sun's direction of the moment,
/// whose forward peak no table over the elevation could follow.
fn in_scattering_parts(i: u32, start: Position, dir: Direction, t_length: Length, steps: u32, omega_s: Direction) -> InScatteringParts {
    let body = &scene.bodies[i];
    let n = body.atmosphere.constituent_count;
    let shell = thickness(i);
    let irradiance = scene.lights[0].irradiance.xyz;
    let rel0 = start - body.centre.xyz;
    var out: InScatteringParts;
    out.rest = Spectrum(0.0);
    out.transmittance = Spectrum(1.0);
    for (var k = 0u; k < steps; k++) {
        let step = march_step(rel0, dir, t_length, steps, k);
        let rel = rel0 + dir * step.x;
        let altitude = length(rel) - body.atmosphere.bottom_radius;
        let medium = sample_medium(i, altitude, 0u);
        let part = light_step(i, 0u, rel, dir, omega_s, medium);
        let step_transmittance = beer_lambert(medium.sigma_t * step.y);
        // `integrate_step` is linear in the source: its factor once, for every part.
        let weight = out.transmittance * integrate_step(irradiance, medium.sigma_t, step_transmittance, step.y);
        for (var c = 0u; c < n; c++) {
            let constituent = &body.atmosphere.constituents[c];
            let sigma_s = constituent.scattering.xyz * density(constituent.density, altitude, shell);
            out.single[c] += weight * sigma_s * part.beam;
        }
        out.rest += weight * part.rest + out.transmittance * step_airglow(i, rel0, dir, step, medium.sigma_t, step_transmittance);
        out.transmittance *= step_transmittance;
    }
    return out;
}

/// (1 − e^(−τ))/τ per channel, the step's mean transmittance: `integrate_step` of a source S is
/// S Δ times this. `step_transmittance` is e^(−τ). f32 holds 1 − e^(−τ) only to 2⁻²⁴, one
/// digit at τ = 10⁻⁶, so below τ = 0.1 the series, whose first neglected term τ⁵/720 is under
/// 2·10⁻⁸ there; above it the quotient is good to 10⁻⁶.
fn mean_step_transmittance(tau: Spectrum, step_transmittance: Spectrum) -> Spectrum {
    let series = 1.0 - tau * (1.0 / 2.0 - tau * (1.0 / 6.0 - tau * (1.0 / 24.0 - tau / 120.0)));
    let quotient = (Spectrum(1.0) - step_transmittance) / max(tau, Spectrum(1e-30));
    return select(quotient, series, tau < Spectrum(0.1));
}

/// Radiance of body i at surface point q toward a viewer along `toward_viewer`, by the body's
/// reflectance law (`Context::surface_radiance`).
fn surface_radiance(i: u32, q_in: Position, toward_viewer: Direction) -> Spectrum {
    let q = lifted_surface_point(i, q_in);
    var l = Spectrum(0.0);
    for (var k = 0u; k < scene.light_count; k++) {
        l += surface_light(i, q, toward_viewer, k, light_direction_from(k, q));
    }
    return l;
}

/// A point of body i's surface lifted off the sphere, so that its own surface does not shadow
/// it by round-off; the CPU lifts 1 mm, which f32 cannot hold at planet radii, so here 2e-7 of
/// the radius (1.3 m on Earth).
fn lifted_surface_point(i: u32, q_in: Position) -> Position {
    let body = &scene.bodies[i];
    return body.centre.xyz + normalize(q_in - body.centre.xyz) * (body.centre.w * (1.0 + 2e-7));
}

/// Light k's share of `surface_radiance` at the lifted point q, the light along ω_s.
fn surface_light(i: u32, q: Position, toward_viewer: Direction, k: u32, omega_s: Direction) -> Spectrum {
    let body = &scene.bodies[i];
    let light = &scene.lights[k];
    let n = normalize(q - body.centre.xyz);
    let use_tables = scene.exact_transmittance == 0u;
    let mu = dot(n, toward_viewer);
    let cos_s = dot(n, omega_s);
    var others = Spectrum(1.0);
    if (SEVERAL_BODIES && scene.body_count != 1u) {
        others = filter_light_through_atmospheres(use_tables, q, omega_s, k, i);
    }
    var reflected = Spectrum(0.0);
    if (cos_s > 0.0) {
        let own = body_light_transmittance(i, use_tables, q, omega_s, light.direction.w, light.limb_darkening);
        let alpha = acos(clamp(dot(omega_s, toward_viewer), -1.0, 1.0));
        reflected += own * surface_reflectance(body.reflectance, body.albedo.xyz, cos_s, mu, alpha);
    }
    reflected *= others;
    if (body.has_atmosphere != 0u && scene.ground_sky_irradiance != 0u) {
        // The sky's light, scattered round q, sees another body's shadow spread.
        var spread_others = Spectrum(1.0);
        if (SEVERAL_BODIES && scene.body_count != 1u) {
            spread_others = filter_spread_light_through_atmospheres(use_tables, q, omega_s, k, i, length(q - body.centre.xyz) - body.atmosphere.bottom_radius);
        }
        reflected += body.albedo.xyz / PI * ground_sky_irradiance(i, cos_s) * spread_others;
    }
    return reflected * light.irradiance.xyz;
}

/// Radiance arriving at `origin` seen looking along `dir` (`Context::radiance`).
fn radiance(origin: Position, dir: Direction) -> RaySample {
    var hit_t = 3.0e38;
    var hit_body = MAX_BODIES;
    for (var i = 0u; i < scene.body_count; i++) {
        let b = &scene.bodies[i];
        let h = ray_sphere_first_hit(origin, dir, b.centre.xyz, b.centre.w);
        if (h.hit && (hit_body == MAX_BODIES || h.t_near < hit_t)) {
            hit_t = h.t_near;
            hit_body = i;
        }
    }
    // Atmosphere segments before the hit, sorted by entry distance (insertion sort: a handful).
    var seg_t0: array<f32, MAX_BODIES>;
    var seg_t1: array<f32, MAX_BODIES>;
    var seg_body: array<u32, MAX_BODIES>;
    var count = 0u;
    for (var i = 0u; i < scene.body_count; i++) {
        let b = &scene.bodies[i];
        if (b.has_atmosphere == 0u) {
            continue;
        }
        let s = ray_sphere_segment(origin, dir, b.centre.xyz, b.atmosphere.top_radius);
        if (!s.hit || !(s.t_near < hit_t)) {
            continue;
        }
        var k = count;
        while (k > 0u && seg_t0[k - 1u] > s.t_near) {
            seg_t0[k] = seg_t0[k - 1u];
            seg_t1[k] = seg_t1[k - 1u];
            seg_body[k] = seg_body[k - 1u];
            k -= 1u;
        }
        seg_t0[k] = s.t_near;
        seg_t1[k] = min(s.t_far, hit_t);
        seg_body[k] = i;
        count += 1u;
    }
    var sample = RaySample(Spectrum(0.0), Spectrum(0.0), Spectrum(1.0));
    for (var k = 0u; k < count; k++) {
        let m = in_scattering(seg_body[k], origin + dir * seg_t0[k], dir, seg_t1[k] - seg_t0[k], scene.view_steps);
        sample.diffuse += sample.transmittance * m.radiance;
        sample.transmittance *= m.transmittance;
    }
    if (hit_body < MAX_BODIES) {
        sample.diffuse += sample.transmittance * surface_radiance(hit_body, origin + dir * hit_t, -dir);
    } else {
        if (scene.sun_disc != 0u) {
            sample.sun += sample.transmittance * sun_disc_radiance(origin, dir);
        }
        // Into space: the sky's uniform light beyond the air (zero without stars, which adds
        // exact zeros).
        sample.diffuse += sample.transmittance * scene.sky_background.xyz;
    }
    return sample;
}

/// The suns' discs seen along `dir` from `origin` (`Context::sun_disc_radiance`): where the ray,
/// bent by every refracting atmosphere it crosses, comes from in space; each disc limb darkened.
fn sun_disc_radiance(origin: Position, dir: Direction) -> Spectrum {
    // No bending exceeds the grazing ray's: a ray farther than that from every disc shows none.
    var bending = 0.0;
    for (var i = 0u; i < scene.body_count; i++) {
        if (scene.bodies[i].has_atmosphere != 0u && scene.bodies[i].atmosphere.has_refraction != 0u) {
            bending += max_bending(i);
        }
    }
    var near = false;
    for (var l = 0u; l < scene.light_count; l++) {
        let gamma = 2.0 * asin(min(0.5 * length(dir - light_direction_from(l, origin)), 1.0));
        near = near || gamma <= scene.lights[l].direction.w + bending;
    }
    if (!near) {
        return Spectrum(0.0);
    }
    var source = dir;
    for (var i = 0u; i < scene.body_count; i++) {
        let b = &scene.bodies[i];
        if (b.has_atmosphere == 0u || b.atmosphere.has_refraction == 0u) {
            continue;
        }
        let rel = origin - b.centre.xyz;
        if (ray_sphere_segment(rel, dir, Position(0.0), b.atmosphere.top_radius).hit) {
            source = geometric_from_apparent_direction(i, rel, source);
        }
    }
    var radiance = Spectrum(0.0);
    for (var l = 0u; l < scene.light_count; l++) {
        let light = &scene.lights[l];
        let gamma = 2.0 * asin(min(0.5 * length(source - light_direction_from(l, origin)), 1.0));
        if (gamma < light.direction.w) {
            radiance += light.disc_radiance.xyz * relative_radiance(light.limb_darkening, light.direction.w, gamma);
        }
    }
    return radiance;
}
