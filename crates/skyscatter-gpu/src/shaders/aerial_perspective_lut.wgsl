// Pass: aerial-perspective froxels (Hillaire 2020 §5.4): in-scattered radiance and
// transmittance from the camera to the far side of each slice, over the camera's image.
// Slice k ends at distance D ((k + 1)/N)², quadratic so that near slices are thin where
// geometry is dense; the march conserves energy per step (`integrate_step`), like
// `in_scattering`, with AERIAL_PERSPECTIVE_STEPS_PER_SLICE steps per slice.

@compute @workgroup_size(WORKGROUP_SIZE_2D, WORKGROUP_SIZE_2D, 1)
fn build_aerial_perspective_lut(@builtin(global_invocation_id) id: vec3<u32>) {
    let n = AERIAL_PERSPECTIVE_SIZE;
    if (id.x >= n || id.y >= n) {
        return;
    }
    let ray = camera_ray_uv((f32(id.x) + 0.5) / f32(n), (f32(id.y) + 0.5) / f32(n));
    let dir = ray.xyz;
    let body = &scene.bodies[0];
    let rel0 = -body.centre.xyz;
    var t_begin = 0.0;
    var t_end = 0.0;
    let seg = ray_sphere_segment(rel0, dir, Position(0.0), body.atmosphere.top_radius);
    if (seg.hit && ray.w > 0.0) {
        let ground = ray_sphere_first_hit(rel0, dir, Position(0.0), body.atmosphere.bottom_radius);
        t_begin = seg.t_near;
        t_end = select(seg.t_far, min(seg.t_far, ground.t_near), ground.hit);
    }
    set_view_ray_phases(0u, dir);
    let max_distance = scene.depth.aerial_perspective_distance;
    var radiance = Spectrum(0.0);
    var throughput = Spectrum(1.0);
    var previous = 0.0;
    for (var k = 0u; k < n; k++) {
        let x = f32(k + 1u) / f32(n);
        let d = max_distance * x * x;
        let a = clamp(previous, t_begin, t_end);
        let b = clamp(d, t_begin, t_end);
        let dt = (b - a) / f32(AERIAL_PERSPECTIVE_STEPS_PER_SLICE);
        if (dt > 0.0) {
            for (var s = 0u; s < AERIAL_PERSPECTIVE_STEPS_PER_SLICE; s++) {
                let t = a + (f32(s) + 0.5) * dt;
                let src = step_source(0u, rel0 + dir * t, dir);
                let step_transmittance = beer_lambert(src.sigma_t * dt);
                radiance += throughput * integrate_step(src.source, src.sigma_t, step_transmittance, dt);
                throughput *= step_transmittance;
            }
        }
        previous = d;
        textureStore(aerial_inscattering_out, vec3<u32>(id.xy, k), vec4<f32>(radiance, 1.0));
        textureStore(aerial_transmittance_out, vec3<u32>(id.xy, k), vec4<f32>(throughput, 1.0));
    }
}
