// One triangle covering a render target (clip space −1…3 in x and y), the vertex stage of the
// full-screen render passes (the web viewer's display and lit-sphere passes); `record_display`'s
// vertex stage (`display_sky_vertex`) takes its corners and adds the camera's rays.

@vertex
fn full_screen_triangle(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    return full_screen_corner(i);
}

/// Corner `i` of the triangle, for a vertex stage that passes more than the position.
fn full_screen_corner(i: u32) -> vec4<f32> {
    let xy = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u)) * 2.0 - 1.0;
    return vec4<f32>(xy, 0.0, 1.0);
}
