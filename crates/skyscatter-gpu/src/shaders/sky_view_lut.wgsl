// Pass: the sky-view LUT (`SkyView::build`): radiance over view directions in the camera's
// local frame, azimuth from the reference light, summed over the lights, for body 0 with the
// camera inside its atmosphere; below the horizon the ground seen through the air is included,
// above it the sky's background through the air.

@compute @workgroup_size(WORKGROUP_SIZE_2D, WORKGROUP_SIZE_2D, 1)
fn build_sky_view_lut(@builtin(global_invocation_id) invocation: vec3<u32>) {
    let full_azimuth = scene.sky_view.light_side.w != 0.0;
    let size = sky_view_size(full_azimuth);
    // Two dispatches share the table (shape.rs): the sunlit pipeline draws the columns before
    // `sky_view_exact_from_column`, the exact one the columns from it on.
    let split = min(scene.sky_view_exact_from_column, size.x);
    var id = invocation;
    var end = split;
    if (EXACT_LIGHT_PATHS) {
        id.x += split;
        end = size.x;
    }
    if (id.x >= end || id.y >= size.y) {
        return;
    }
    let frame = &scene.sky_view;
    let up = frame.up.xyz;
    let body = &scene.bodies[0];
    let rb = body.atmosphere.bottom_radius;
    let rel = -body.centre.xyz;
    let dir = sky_view_texel_direction(id.xy, size, full_azimuth, frame.horizon.xy, up, frame.light_horizontal.xyz, frame.light_side.xyz);
    let seg = ray_sphere_segment(rel, dir, Position(0.0), body.atmosphere.top_radius);
    var l = Spectrum(0.0);
    if (seg.hit) {
        let ground = ray_sphere_first_hit(rel, dir, Position(0.0), rb);
        let on_ground = ground.hit && ground.t_near < seg.t_far;
        let t_end = select(seg.t_far, ground.t_near, on_ground);
        let m = in_scattering(0u, dir * seg.t_near, dir, t_end - seg.t_near, SKY_VIEW_STEPS);
        l = m.radiance;
        // The ground's radiance through the air in front of it, baked into the lower rows; a
        // sky texel's ray leaves into space, where it sees the sky's background.
        if (on_ground) {
            l += m.transmittance * surface_radiance(0u, dir * ground.t_near, -dir);
        } else {
            l += m.transmittance * scene.sky_background.xyz;
        }
    }
    textureStore(sky_view_radiance_out, id.xy, vec4<f32>(l, 1.0));
}
