// Render pass: the LUT path's picture drawn straight into a display target (`SkyRenderer::
// record_display`): each fragment is `render_sky_view`'s pixel, tone-mapped. No full-resolution
// radiance texture is written by one pass and read again by another. The target is an sRGB
// format, which applies the sRGB curve as it stores the fragment (three powers per pixel that
// were a fifth of the pass on SwiftShader): the fragments are `tone_curve`'s linear values.
//
// One entry point per kind of frame: with or without stars, and photopic, the rods' image, or
// the rods' image blurred. A software GPU runs a branch not taken as it runs one taken, texture
// reads included, so each frame's fragments contain only what it draws: a frame without stars
// no star texel read (a fifth of the pass on SwiftShader), a photopic one nothing of the rods.
// Under night vision the meter picks the kind on the GPU (`rod_dispatch`'s draw arguments:
// three indirect draws, two of them of no vertices).
//
// Likewise the lights' discs and the other bodies: the `sky` entry points draw the table alone,
// every pixel; the `discs` ones the whole pixel (`sky_view_radiance`), over the rectangles the
// host found to hold each disc and body (`CameraRig::pixels_within`). Outside those the two
// agree (up to the perspective ray's rounding, `display_sky_vertex`), so the picture is
// `render_sky_view`'s; the disc tests and the transmittance toward a disc (two fifths of the
// pass on SwiftShader, where no pixel of the frame sees a disc) run only in the few hundred
// pixels round each.

/// What the vertex stage (`display_sky_vertex`) passes on: the position, and for a perspective
/// camera the corner's camera ray in the sky-view table's frame.
struct SkyVertex {
    @builtin(position) position: vec4<f32>,
    @location(0) frame_ray: vec3<f32>,
}

/// `full_screen_triangle`'s corners, and for a perspective camera each corner's camera ray in
/// the table's frame (`sky_view_frame_of`), which is linear in clip space: the rasteriser's
/// interpolation then gives every fragment its ray up to length, so the fragment neither
/// computes a camera ray nor reads the camera's uniforms and the frame's axes. Other cameras'
/// rays are not linear in clip space: their fragments take `camera_ray` of their pixel. The ray
/// differs from `camera_ray`'s by rounding, which at the horizon can move a pixel centre from
/// the sky's side to the ground's.
@vertex
fn display_sky_vertex(@builtin(vertex_index) i: u32) -> SkyVertex {
    let position = full_screen_corner(i);
    var frame_ray = vec3<f32>(0.0);
    if (CAMERA_MODEL == CAMERA_PERSPECTIVE) {
        frame_ray = sky_view_frame_of(perspective_ray_ndc(position.xy));
    }
    return SkyVertex(position, frame_ray);
}

/// The sky-view table's radiance of the fragment's camera ray, without the lights' discs and
/// the other bodies: `render_sky_view`'s pixel outside their rectangles.
fn sky_pixel(v: SkyVertex) -> Spectrum {
    if (CAMERA_MODEL == CAMERA_PERSPECTIVE) {
        return sky_view_table_radiance_in_frame(v.frame_ray);
    }
    // Fragment centres sit at pixel + ½, the pixel `camera_ray` takes.
    let ray = camera_ray(u32(v.position.x), u32(v.position.y));
    var l = Spectrum(0.0);
    if (ray.w > 0.0) {
        l = sky_view_table_radiance(ray.xyz);
    }
    return l;
}

/// `render_sky_view`'s pixel: the table, the lights' discs and the other bodies.
fn disc_pixel(position: vec4<f32>) -> Spectrum {
    let ray = camera_ray(u32(position.x), u32(position.y));
    var l = Spectrum(0.0);
    if (ray.w > 0.0) {
        l = sky_view_radiance(ray.xyz);
    }
    return l;
}

fn stars(position: vec4<f32>) -> Spectrum {
    return point_splats_radiance(vec2<u32>(position.xy));
}

fn photopic(l: Spectrum) -> vec4<f32> {
    return vec4<f32>(tone_curve(l, tone_map.white_point.xyz, tone_map.exposure.x), 1.0);
}

fn rods(l: Spectrum) -> vec4<f32> {
    return photopic(seen(l, tone_map));
}

fn rods_blurred(l: Spectrum, position: vec4<f32>) -> vec4<f32> {
    return photopic(seen_with_rods(l, tone_map, textureLoad(rod_image, vec2<u32>(position.xy), 0).x));
}

@fragment
fn display_sky_fragment(v: SkyVertex) -> @location(0) vec4<f32> {
    return photopic(sky_pixel(v));
}

@fragment
fn display_sky_rods_fragment(v: SkyVertex) -> @location(0) vec4<f32> {
    return rods(sky_pixel(v));
}

@fragment
fn display_sky_rods_blurred_fragment(v: SkyVertex) -> @location(0) vec4<f32> {
    return rods_blurred(sky_pixel(v), v.position);
}

@fragment
fn display_sky_stars_fragment(v: SkyVertex) -> @location(0) vec4<f32> {
    return photopic(sky_pixel(v) + stars(v.position));
}

@fragment
fn display_sky_stars_rods_fragment(v: SkyVertex) -> @location(0) vec4<f32> {
    return rods(sky_pixel(v) + stars(v.position));
}

@fragment
fn display_sky_stars_rods_blurred_fragment(v: SkyVertex) -> @location(0) vec4<f32> {
    return rods_blurred(sky_pixel(v) + stars(v.position), v.position);
}

@fragment
fn display_discs_fragment(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    return photopic(disc_pixel(position));
}

@fragment
fn display_discs_rods_fragment(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    return rods(disc_pixel(position));
}

@fragment
fn display_discs_rods_blurred_fragment(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    return rods_blurred(disc_pixel(position), position);
}

@fragment
fn display_discs_stars_fragment(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    return photopic(disc_pixel(position) + stars(position));
}

@fragment
fn display_discs_stars_rods_fragment(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    return rods(disc_pixel(position) + stars(position));
}

@fragment
fn display_discs_stars_rods_blurred_fragment(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    return rods_blurred(disc_pixel(position) + stars(position), position);
}
