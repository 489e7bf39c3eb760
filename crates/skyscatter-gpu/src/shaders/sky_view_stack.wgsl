// Pass: the sky-view stack (`Pass::SkyViewStack`): the sky-view table of a sky lit by one
// distant sun, at each of `SKY_VIEW_STACK_SLICES` elevations of the sun, for the camera's
// position. It depends on nothing a moving sun changes (the table is in the sun's azimuth
// frame), so while only the sun moves each frame's table is read from it
// (`sky_view_from_stack.wgsl`), not marched.
//
// Texel (column + g · SKY_VIEW_STACK_WIDTH, row) of layer s holds, for part g < MAX_CONSTITUENTS,
// constituent g's single-scattered light before its phase value, and for g = MAX_CONSTITUENTS
// the rest (the higher orders, the ground, the background), all through the air in front.
// Rows are the sky-view table's own (`mu_phi_from_sky_view_uv`); columns span its half azimuth.

/// (columns, rows) of one part of a slice. A module constant: naga's override pass rejects a
/// function's `let` of constants alone.
const SKY_VIEW_STACK_SIZE: vec2<u32> = vec2<u32>(SKY_VIEW_STACK_WIDTH, SKY_VIEW_LUT_HEIGHT);

@compute @workgroup_size(WORKGROUP_SIZE_2D, WORKGROUP_SIZE_2D, 1)
fn build_sky_view_stack(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = SKY_VIEW_STACK_SIZE;
    if (id.x >= size.x || id.y >= size.y || id.z >= SKY_VIEW_STACK_SLICES) {
        return;
    }
    let frame = &scene.sky_view;
    let up = frame.up.xyz;
    let body = &scene.bodies[0];
    let rel = -body.centre.xyz;
    let dir = sky_view_texel_direction(id.xy, size, false, frame.horizon.xy, up, frame.light_horizontal.xyz, frame.light_side.xyz);
    let e = sky_view_stack_elevation(id.z);
    let omega_s = normalize(up * sin(e) + frame.light_horizontal.xyz * cos(e));
    var parts: InScatteringParts;
    let seg = ray_sphere_segment(rel, dir, Position(0.0), body.atmosphere.top_radius);
    if (seg.hit) {
        let ground = ray_sphere_first_hit(rel, dir, Position(0.0), body.atmosphere.bottom_radius);
        let on_ground = ground.hit && ground.t_near < seg.t_far;
        let t_end = select(seg.t_far, ground.t_near, on_ground);
        parts = in_scattering_parts(0u, dir * seg.t_near, dir, t_end - seg.t_near, SKY_VIEW_STEPS, omega_s);
        // As `build_sky_view_lut`: the ground below the horizon, the background above.
        if (on_ground) {
            let q = lifted_surface_point(0u, dir * ground.t_near);
            parts.rest += parts.transmittance * surface_light(0u, q, -dir, 0u, omega_s);
        } else {
            parts.rest += parts.transmittance * scene.sky_background.xyz;
        }
    }
    for (var c = 0u; c < MAX_CONSTITUENTS; c++) {
        textureStore(sky_view_stack_out, vec2<u32>(id.x + c * size.x, id.y), id.z, vec4<f32>(parts.single[c], 1.0));
    }
    textureStore(sky_view_stack_out, vec2<u32>(id.x + MAX_CONSTITUENTS * size.x, id.y), id.z, vec4<f32>(parts.rest, 1.0));
}
