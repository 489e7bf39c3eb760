// Hillaire 2020 §5.3 sky-view LUT for body 0 and light 0, read back per pixel (mirrors
// `SkyView::radiance` in render.rs). The camera is at the frame origin.

/// Bilinear in the sky-view LUT with the rows restricted to [row0, row1] (`Table2::
/// sample_clamped`), by the hardware: one filtered sample. The row coordinate is clamped to the
/// centres of rows row0 and row1, where the filter gives the row beyond weight 0, so sky and
/// ground rows never mix at the horizon (Hillaire's texel-aligned split, v = ½ between them).
fn sample_sky_view(uv: vec2<f32>, row0: u32, row1: u32) -> Spectrum {
    let h = f32(SKY_VIEW_LUT_HEIGHT);
    let v = clamp(uv.y, (f32(row0) + 0.5) / h, (f32(row1) + 0.5) / h);
    return textureSampleLevel(sky_view_lut, linear_sampler, vec2<f32>(uv.x, v), 0.0).xyz;
}

/// `SkyView::radiance`: the table (in-scattering, and the ground through the air in front of
/// it), and above the horizon the sun disc (`ApparentDisc`) through T(camera → top): the total
/// radiance, as the per-pixel pass draws it (no transmittance returned: the table reads are
/// what a pixel costs).
fn sky_view_radiance(dir: Direction) -> Spectrum {
    var l = sky_view_table_radiance(dir);
    let up = scene.sky_view.up.xyz;
    let r = scene.sky_view.up.w;
    let mu = dot(dir, up);
    // Only near the disc: a branch every lane of a SIMD group skips costs nothing, and away
    // from the sun all do (the transmittance and the disc are two thirds of a pixel's cost).
    let to_disc = dir - scene.sky_view.disc.centre.xyz;
    if (!ray_intersects_ground(scene.bodies[0].atmosphere.bottom_radius, r, mu) && scene.sun_disc != 0u
        && dot(to_disc, to_disc) < scene.sky_view.disc.centre_radiance.w) {
        l += transmittance_to_top(0u, r, mu) * sky_view_disc_radiance(dir);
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
    if (hl > 1e-12) {
        cos_phi = clamp(dot(horizontal, scene.sky_view.sun_horizontal.xyz) / hl, -1.0, 1.0);
    }
    let size = sky_view_size();
    let uv = sky_view_uv_from_mu_cos_phi(rb, r, mu, cos_phi, size);
    let ground = ray_intersects_ground(rb, r, mu);
    let half = size.y / 2u;
    var rows = vec2<u32>(0u, half - 1u);
    if (ground) {
        rows = vec2<u32>(half, size.y - 1u);
    }
    return sample_sky_view(uv, rows.x, rows.y);
}
