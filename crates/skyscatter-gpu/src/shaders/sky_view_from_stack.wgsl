// Pass: the sky-view table from the sky-view stack (`Pass::SkyViewFromStack`), for the sun's
// elevation of the frame: each part interpolated over the slices in its logarithm (sunlight
// through the air falls off about exponentially with the air mass of its path and the sun's
// depression), linearly between the stack's columns, then weighed by each constituent's phase
// value for the sun's direction, as `in_scattering` weighs them.

/// Part g of the stack at fractional column x, row y, slice s.
fn stack_part(g: u32, x: f32, y: u32, s: u32) -> Spectrum {
    let x0 = u32(floor(x));
    let x1 = min(x0 + 1u, SKY_VIEW_STACK_WIDTH - 1u);
    let f = x - f32(x0);
    let a = textureLoad(sky_view_stack, vec2<u32>(x0 + g * SKY_VIEW_STACK_WIDTH, y), s, 0).xyz;
    let b = textureLoad(sky_view_stack, vec2<u32>(x1 + g * SKY_VIEW_STACK_WIDTH, y), s, 0).xyz;
    return mix(a, b, f);
}

/// Part g at fractional slice s: through the three slices round it (the nearest one and its
/// neighbours), quadratically in the logarithm, since twilight's light falls off faster the
/// deeper the sun (a straight line in the logarithm between two slices was off by 0.5 % there,
/// where the slices are half a degree apart); linearly between the two round s where any of
/// the three is not positive (a part in the planet's shadow is 0 exactly).
fn stack_part_at(g: u32, x: f32, y: u32, s: f32) -> Spectrum {
    let c = clamp(u32(round(s)), 1u, SKY_VIEW_STACK_SLICES - 2u);
    let t = s - f32(c);
    let below = stack_part(g, x, y, c - 1u);
    let centre = stack_part(g, x, y, c);
    let above = stack_part(g, x, y, c + 1u);
    let positive = (below > Spectrum(0.0)) & (centre > Spectrum(0.0)) & (above > Spectrum(0.0));
    let least = Spectrum(1e-37);
    let quadratic = exp(
        log(max(below, least)) * (0.5 * t * (t - 1.0)) + log(max(centre, least)) * (1.0 - t * t)
            + log(max(above, least)) * (0.5 * t * (t + 1.0))
    );
    let linear = select(mix(centre, above, t), mix(below, centre, t + 1.0), t < 0.0);
    return select(linear, quadratic, positive);
}

@compute @workgroup_size(WORKGROUP_SIZE_2D, WORKGROUP_SIZE_2D, 1)
fn sky_view_from_stack(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = sky_view_size(false);
    if (id.x >= size.x || id.y >= size.y) {
        return;
    }
    let frame = &scene.sky_view;
    let up = frame.up.xyz;
    let dir = sky_view_texel_direction(id.xy, size, false, frame.horizon.xy, up, frame.light_horizontal.xyz, frame.light_side.xyz);
    let omega_s = scene.lights[0].direction.xyz;
    // The column's place in the stack: both span the half azimuth in the same unit coordinate,
    // texel i of n at i/(n − 1) (`unit_range_from_texture_coord`).
    let x = f32(id.x) / f32(size.x - 1u) * f32(SKY_VIEW_STACK_WIDTH - 1u);
    let s = sky_view_stack_slice(asin(clamp(dot(up, omega_s), -1.0, 1.0)));
    set_ray_phase_values(0u, 0u, dot(dir, omega_s));
    var l = stack_part_at(MAX_CONSTITUENTS, x, id.y, s);
    for (var c = 0u; c < scene.bodies[0].atmosphere.constituent_count; c++) {
        l += ray_phase_values[0][c] * stack_part_at(c, x, id.y, s);
    }
    textureStore(sky_view_radiance_out, id.xy, vec4<f32>(l, 1.0));
}
