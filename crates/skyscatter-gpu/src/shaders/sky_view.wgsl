// Hillaire 2020 §5.3 sky-view LUT for body 0, read back per pixel (mirrors `SkyView::radiance`
// in render.rs). The camera is at the frame origin.

/// Bilinear in the sky-view LUT with the rows restricted to [row0, row1] (`Table2::
/// sample_clamped`), by the hardware: one filtered sample. The row coordinate is clamped to the
/// centres of rows row0 and row1, where the filter gives the row beyond weight 0, so sky and
/// ground rows never mix at the horizon (Hillaire's texel-aligned split, v = ½ between them).
/// `uv` is in the table's own `width` columns; the texture is allocated at the full-azimuth
/// width, so a half table fills its left half. Every texel holds the table's one exponent in
/// alpha (`sky_view_encode.wgsl`), which the filter so returns unchanged (rounded against the
/// filter's own round-off).
fn sample_sky_view(uv: vec2<f32>, width: u32, row0: u32, row1: u32) -> Spectrum {
    let h = f32(SKY_VIEW_LUT_HEIGHT);
    let v = clamp(uv.y, (f32(row0) + 0.5) / h, (f32(row1) + 0.5) / h);
    let u = uv.x * f32(width) / f32(2u * SKY_VIEW_LUT_WIDTH);
    let stored = textureSampleLevel(sky_view_lut, linear_sampler, vec2<f32>(u, v), 0.0);
    return stored.xyz * exp2(round(stored.w));
}

/// `SkyView::radiance`: the table (in-scattering, and the ground through the air in front of
/// it), and above the horizon, through T(camera → top), the nearest airless body the ray meets
/// in space or else the suns' discs (`ApparentDisc`): the total radiance, as the per-pixel pass
/// draws it (no transmittance returned: the table reads are what a pixel costs).
fn sky_view_radiance(dir: Direction) -> Spectrum {
    var l = sky_view_table_radiance(dir);
    let up = scene.sky_view.up.xyz;
    let r = scene.sky_view.up.w;
    let mu = dot(dir, up);
    let sky = !ray_intersects_ground(scene.bodies[0].atmosphere.bottom_radius, r, mu);
    // Other bodies only where the scene has them (a pipeline constant): a single-body frame's
    // pipeline does not contain this block.
    if (SEVERAL_BODIES && scene.body_count > 1u && sky) {
        var hit_t = 3.0e38;
        var hit_body = MAX_BODIES;
        for (var i = 1u; i < scene.body_count; i++) {
            let h = ray_sphere_first_hit(Position(0.0), dir, scene.bodies[i].centre.xyz, scene.bodies[i].centre.w);
            if (h.hit && h.t_near < hit_t) {
                hit_t = h.t_near;
                hit_body = i;
            }
        }
        if (hit_body < MAX_BODIES) {
            return l + transmittance_to_top(0u, r, mu) * surface_radiance(hit_body, dir * hit_t, -dir);
        }
    }
    // Only near a disc: a branch every lane of a SIMD group skips costs nothing, and away from
    // the suns all do (the transmittance and the disc are two thirds of a pixel's cost). The
    // whole test sits in the condition, not behind early returns, which software GPUs run
    // masked. Unrolled over MAX_LIGHTS (3) with literal indices, the second and third discs
    // only in a several-light pipeline (a pipeline constant): software GPUs ran a loop over the
    // lights, and the blocks of lights a frame does not have, for every pixel (SwiftShader's
    // frame at 1280×720: 201 ms against 119 ms).
    let draw = sky && scene.sun_disc != 0u;
    let c0 = dir - scene.sky_view.discs[0].centre.xyz;
    if (draw && dot(c0, c0) < scene.sky_view.discs[0].centre_radiance.w) {
        l += transmittance_to_top(0u, r, mu) * sky_view_disc_radiance(0u, dir);
    }
    if (SEVERAL_LIGHTS && scene.light_count > 1u) {
        let c1 = dir - scene.sky_view.discs[1].centre.xyz;
        if (draw && dot(c1, c1) < scene.sky_view.discs[1].centre_radiance.w) {
            l += transmittance_to_top(0u, r, mu) * sky_view_disc_radiance(1u, dir);
        }
    }
    if (SEVERAL_LIGHTS && scene.light_count > 2u) {
        let c2 = dir - scene.sky_view.discs[2].centre.xyz;
        if (draw && dot(c2, c2) < scene.sky_view.discs[2].centre_radiance.w) {
            l += transmittance_to_top(0u, r, mu) * sky_view_disc_radiance(2u, dir);
        }
    }
    return l;
}

/// The table alone (in-scattering, and the ground through the air in front of it): the sky's
/// radiance without the light discs, for the environment maps.
fn sky_view_table_radiance(dir: Direction) -> Spectrum {
    let up = scene.sky_view.up.xyz;
    let r = scene.sky_view.up.w;
    let rb = scene.bodies[0].atmosphere.bottom_radius;
    let mu = dot(dir, up);
    let horizontal = dir - up * mu;
    let hl = length(horizontal);
    var cos_phi = 1.0;
    var sin_phi = 0.0;
    if (hl > 1e-12) {
        cos_phi = clamp(dot(horizontal, scene.sky_view.light_horizontal.xyz) / hl, -1.0, 1.0);
        sin_phi = dot(horizontal, scene.sky_view.light_side.xyz) / hl;
    }
    let full_azimuth = scene.sky_view.light_side.w != 0.0;
    let size = sky_view_size(full_azimuth);
    let uv = sky_view_uv_from_mu_phi(scene.sky_view.horizon.xy, mu, cos_phi, sin_phi, full_azimuth, size);
    let ground = ray_intersects_ground(rb, r, mu);
    let half = size.y / 2u;
    var rows = vec2<u32>(0u, half - 1u);
    if (ground) {
        rows = vec2<u32>(half, size.y - 1u);
    }
    return sample_sky_view(uv, size.x, rows.x, rows.y);
}
