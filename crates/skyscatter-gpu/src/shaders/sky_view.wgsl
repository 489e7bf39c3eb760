// Hillaire 2020 §5.3 sky-view LUT for body 0, read back per pixel (mirrors `SkyView::radiance`
// in render.rs). The camera is at the frame origin.

/// Bilinear in the sky-view LUT with the rows restricted to the sky's half, or the ground's
/// (`Table2::sample_clamped`), by the hardware: one filtered sample. The row coordinate is
/// clamped to the centres of the half's first and last rows, where the filter gives the row
/// beyond weight 0, so sky and ground rows never mix at the horizon (Hillaire's texel-aligned
/// split, v = ½ between them). `uv` is in the table's own `width` columns; the texture is
/// allocated at the full-azimuth width, so a half table fills its left half. Every texel holds
/// the table's one exponent in alpha (`sky_view_encode.wgsl`), which the filter so returns
/// unchanged (rounded against the filter's own round-off). The bounds are constant
/// expressions: a pixel computes none of them.
fn sample_sky_view(uv: vec2<f32>, width: u32, ground: bool) -> Spectrum {
    const h = f32(SKY_VIEW_LUT_HEIGHT);
    const half = f32(SKY_VIEW_LUT_HEIGHT / 2u);
    const sky_rows = vec2<f32>(0.5 / h, (half - 0.5) / h);
    const ground_rows = vec2<f32>((half + 0.5) / h, (h - 0.5) / h);
    let rows = select(sky_rows, ground_rows, ground);
    let v = clamp(uv.y, rows.x, rows.y);
    let u = uv.x * (f32(width) / f32(2u * SKY_VIEW_LUT_WIDTH));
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
    return sky_view_table_radiance_in_frame(sky_view_frame_of(dir));
}

/// `v` in the table's frame (`SkyViewFrame`): its components along light_horizontal (φ = 0),
/// light_side (φ = +90°) and up, so that for a direction they are (sin θ cos φ, sin θ sin φ,
/// μ). Linear in `v`: a display pass's vertex stage takes it of the corners' camera rays and
/// the rasteriser interpolates it to each fragment (`display_sky_vertex`).
fn sky_view_frame_of(v: vec3<f32>) -> vec3<f32> {
    let f = &scene.sky_view;
    return vec3<f32>(dot(v, f.light_horizontal.xyz), dot(v, f.light_side.xyz), dot(v, f.up.xyz));
}

/// `sky_view_table_radiance` of the direction whose `sky_view_frame_of` is `ray` (any length).
fn sky_view_table_radiance_in_frame(ray: vec3<f32>) -> Spectrum {
    let r = scene.sky_view.up.w;
    let rb = scene.bodies[0].atmosphere.bottom_radius;
    let d = normalize(ray);
    let mu = d.z;
    // |d.xy| = sin θ: light_horizontal, light_side and up are orthonormal.
    let hl = length(d.xy);
    var cos_phi = 1.0;
    var sin_phi = 0.0;
    if (hl > 1e-12) {
        cos_phi = clamp(d.x / hl, -1.0, 1.0);
        sin_phi = d.y / hl;
    }
    let full_azimuth = scene.sky_view.light_side.w != 0.0;
    let size = sky_view_size(full_azimuth);
    let uv = sky_view_uv_from_mu_phi(scene.sky_view.horizon.xy, mu, cos_phi, sin_phi, full_azimuth, size);
    return sample_sky_view(uv, size.x, ray_intersects_ground(rb, r, mu));
}
