// Render pass: the LUT path's picture drawn straight into a display target (`SkyRenderer::
// record_display`): each fragment is `render_sky_view`'s pixel, tone-mapped. No full-resolution
// radiance texture is written by one pass and read again by another.

// One triangle covering the target.
@vertex
fn display_sky_view_vertex(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let xy = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u)) * 2.0 - 1.0;
    return vec4<f32>(xy, 0.0, 1.0);
}

@fragment
fn display_sky_view_fragment(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    // Fragment centres sit at pixel + ½, the pixel `camera_ray` takes.
    let ray = camera_ray(u32(position.x), u32(position.y));
    var l = Spectrum(0.0);
    if (ray.w > 0.0) {
        l = sky_view_radiance(ray.xyz);
    }
    return vec4<f32>(tone_mapped(l, tone_map.white_point.xyz, tone_map.exposure.x), 1.0);
}
