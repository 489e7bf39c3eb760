// Look-up-table parameterisations (mirrors lut.rs), each named as the pair it inverts. Texel
// centres sit at (i + ½)/N.
//
// f32 note: differences of squared planet radii (r² − R², ~1e13 m² each) are taken in factored
// form, (r − R)(r + R), and 1 − μ² as (1 − μ)(1 + μ): the plain forms lose up to 16 % of
// r² − R² for a camera 2 m above the ground.

fn texture_coord_from_unit_range(x: Number, texture_size: u32) -> Number {
    return 0.5 / f32(texture_size) + x * (1.0 - 1.0 / f32(texture_size));
}

fn unit_range_from_texture_coord(u: Number, texture_size: u32) -> Number {
    return (u - 0.5 / f32(texture_size)) / (1.0 - 1.0 / f32(texture_size));
}

/// r·sin θ for a ray of zenith cosine `mu` at radius `r`: the impact parameter of its line.
fn impact_parameter(r: Length, mu: Number) -> Length {
    return r * sqrt(max((1.0 - mu) * (1.0 + mu), 0.0));
}

fn distance_to_top_atmosphere_boundary(top_radius: Length, r: Length, mu: Number) -> Length {
    let b = impact_parameter(r, mu);
    let discriminant = (top_radius - b) * (top_radius + b);
    return max(-r * mu + sqrt(max(discriminant, 0.0)), 0.0);
}

fn distance_to_bottom_atmosphere_boundary(bottom_radius: Length, r: Length, mu: Number) -> Length {
    let b = impact_parameter(r, mu);
    let discriminant = (bottom_radius - b) * (bottom_radius + b);
    return max(-r * mu - sqrt(max(discriminant, 0.0)), 0.0);
}

fn ray_intersects_ground(bottom_radius: Length, r: Length, mu: Number) -> bool {
    return ray_hits_sphere(bottom_radius, r, mu);
}

/// Bruneton 2017 transmittance mapping, (r, μ) → (u, v).
fn transmittance_uv_from_r_mu(bottom_radius: Length, top_radius: Length, r: Length, mu: Number) -> vec2<f32> {
    let h = sqrt((top_radius - bottom_radius) * (top_radius + bottom_radius));
    let rho = sqrt(max((r - bottom_radius) * (r + bottom_radius), 0.0));
    let d = distance_to_top_atmosphere_boundary(top_radius, r, mu);
    let d_min = top_radius - r;
    let d_max = rho + h;
    let x_mu = select(0.0, (d - d_min) / (d_max - d_min), d_max > d_min);
    let x_r = rho / h;
    return vec2<f32>(
        texture_coord_from_unit_range(x_mu, TRANSMITTANCE_LUT_WIDTH),
        texture_coord_from_unit_range(x_r, TRANSMITTANCE_LUT_HEIGHT),
    );
}

/// Inverse of `transmittance_uv_from_r_mu`: (u, v) → (r, μ).
fn r_mu_from_transmittance_uv(bottom_radius: Length, top_radius: Length, u: Number, v: Number) -> vec2<f32> {
    let x_mu = unit_range_from_texture_coord(u, TRANSMITTANCE_LUT_WIDTH);
    let x_r = unit_range_from_texture_coord(v, TRANSMITTANCE_LUT_HEIGHT);
    let h = sqrt((top_radius - bottom_radius) * (top_radius + bottom_radius));
    let rho = h * x_r;
    let r = sqrt(rho * rho + bottom_radius * bottom_radius);
    let d_min = top_radius - r;
    let d_max = rho + h;
    let d = d_min + x_mu * (d_max - d_min);
    var mu = 1.0;
    if (d != 0.0) {
        mu = clamp((h * h - rho * rho - d * d) / (2.0 * r * d), -1.0, 1.0);
    }
    return vec2<f32>(r, mu);
}

/// Hillaire 2020 multiple-scattering mapping, (r, μ_s) → (u, v).
fn multiple_scattering_uv_from_r_mu_s(bottom_radius: Length, top_radius: Length, r: Length, mu_s: Number) -> vec2<f32> {
    let x_mu_s = clamp(0.5 + 0.5 * mu_s, 0.0, 1.0);
    let x_r = clamp((r - bottom_radius) / (top_radius - bottom_radius), 0.0, 1.0);
    return vec2<f32>(
        texture_coord_from_unit_range(x_mu_s, MULTIPLE_SCATTERING_LUT_WIDTH),
        texture_coord_from_unit_range(x_r, MULTIPLE_SCATTERING_LUT_HEIGHT),
    );
}

/// Inverse of `multiple_scattering_uv_from_r_mu_s`: (u, v) → (r, μ_s).
fn r_mu_s_from_multiple_scattering_uv(bottom_radius: Length, top_radius: Length, u: Number, v: Number) -> vec2<f32> {
    let x_mu_s = unit_range_from_texture_coord(u, MULTIPLE_SCATTERING_LUT_WIDTH);
    let x_r = unit_range_from_texture_coord(v, MULTIPLE_SCATTERING_LUT_HEIGHT);
    return vec2<f32>(bottom_radius + x_r * (top_radius - bottom_radius), 2.0 * x_mu_s - 1.0);
}

/// The sky-view LUT's (width, height) in texels: a full-azimuth table (`SkyViewAzimuth::Full`)
/// is twice as wide. The texture is allocated at the full width.
fn sky_view_size(full_azimuth: bool) -> vec2<u32> {
    return vec2<u32>(select(SKY_VIEW_LUT_WIDTH, 2u * SKY_VIEW_LUT_WIDTH, full_azimuth), SKY_VIEW_LUT_HEIGHT);
}

/// Hillaire 2020 sky-view mapping (`sky_view_uv_from_mu_phi`): (μ, cos φ, sin φ) → (u, v),
/// horizon at v = ½, square-root crowding toward it and toward the reference light; a full
/// table puts φ ∈ (−π, π] on ½ ∓ sin(φ/2)/2. `horizon` is the frame's (π − β, β)
/// (`SkyViewFrame::horizon`); `size` is the table's (width, height). One square root for
/// either side of the horizon: a SIMD lane runs both sides of a branch.
fn sky_view_uv_from_mu_phi(horizon: vec2<f32>, mu: Number, cos_phi: Number, sin_phi: Number, full_azimuth: bool, size: vec2<u32>) -> vec2<f32> {
    let theta = acos(clamp(mu, -1.0, 1.0));
    let above = theta < horizon.x;
    let span = select(max(horizon.y, 1e-12), horizon.x, above);
    let c = sqrt(clamp(abs(theta - horizon.x) / span, 0.0, 1.0));
    let y = 0.5 + 0.5 * select(c, -c, above);
    let half = sqrt(clamp(0.5 - 0.5 * cos_phi, 0.0, 1.0));
    var x = half;
    if (full_azimuth) {
        x = 0.5 + 0.5 * select(half, -half, sin_phi < 0.0);
    }
    return vec2<f32>(texture_coord_from_unit_range(x, size.x), texture_coord_from_unit_range(y, size.y));
}

/// Inverse of `sky_view_uv_from_mu_phi`: (u, v) → (μ, cos φ, sin φ), sin φ ≥ 0 in a half table.
fn mu_phi_from_sky_view_uv(horizon: vec2<f32>, u: Number, v: Number, full_azimuth: bool, size: vec2<u32>) -> vec3<f32> {
    let x = clamp(unit_range_from_texture_coord(u, size.x), 0.0, 1.0);
    let y = clamp(unit_range_from_texture_coord(v, size.y), 0.0, 1.0);
    var theta: f32;
    if (y < 0.5) {
        let c = 1.0 - 2.0 * y;
        theta = horizon.x * (1.0 - c * c);
    } else {
        let c = 2.0 * y - 1.0;
        theta = horizon.x + horizon.y * c * c;
    }
    let signed = select(x, 2.0 * x - 1.0, full_azimuth);
    let cos_phi = 1.0 - 2.0 * signed * signed;
    let sin_phi = sqrt(max((1.0 - cos_phi) * (1.0 + cos_phi), 0.0));
    return vec3<f32>(cos(theta), cos_phi, select(sin_phi, -sin_phi, signed < 0.0));
}

/// The view direction of texel `id` of a sky-view table of `size` (its texel's centre), in the
/// frame with zenith `up`, φ = 0 along `light_horizontal`, φ = 90° along `light_side`, and the
/// horizon's angles `horizon` (`SkyViewFrame`).
fn sky_view_texel_direction(id: vec2<u32>, size: vec2<u32>, full_azimuth: bool, horizon: vec2<f32>, up: Direction, light_horizontal: Direction, light_side: Direction) -> Direction {
    let u = (f32(id.x) + 0.5) / f32(size.x);
    let v = (f32(id.y) + 0.5) / f32(size.y);
    let mu_phi = mu_phi_from_sky_view_uv(horizon, u, v, full_azimuth, size);
    let sin_theta = sqrt(max((1.0 - mu_phi.x) * (1.0 + mu_phi.x), 0.0));
    return normalize(up * mu_phi.x + (light_horizontal * mu_phi.y + light_side * mu_phi.z) * sin_theta);
}

/// The four texels and weights of `Table2::sample_clamped`: texel i's centre at (i + ½)/size,
/// clamp to the edge, rows restricted to [row0, row1].
struct BilinearTaps {
    lo: vec2<u32>,
    hi: vec2<u32>,
    f: vec2<f32>,
}

fn bilinear_taps(uv: vec2<f32>, size: vec2<u32>, row0: u32, row1: u32) -> BilinearTaps {
    let x = clamp(uv.x * f32(size.x) - 0.5, 0.0, f32(size.x - 1u));
    let y = clamp(uv.y * f32(size.y) - 0.5, f32(row0), f32(row1));
    let lo = vec2<u32>(u32(floor(x)), u32(floor(y)));
    let hi = vec2<u32>(min(lo.x + 1u, size.x - 1u), min(lo.y + 1u, row1));
    return BilinearTaps(lo, hi, vec2<f32>(x - f32(lo.x), y - f32(lo.y)));
}

/// Bilinear blend of the texels at (lo.x, lo.y), (hi.x, lo.y), (lo.x, hi.y), (hi.x, hi.y).
fn bilinear_mix(a: Spectrum, b: Spectrum, c: Spectrum, d: Spectrum, f: vec2<f32>) -> Spectrum {
    return (a * (1.0 - f.x) + b * f.x) * (1.0 - f.y) + (c * (1.0 - f.x) + d * f.x) * f.y;
}

/// `Table2::sample_clamped` on one layer of a 2-D table: bilinear by hand, with clamp-to-edge
/// and the rows interpolated between restricted to [row0, row1]. By hand rather than by the
/// sampler because Rgba32Float is not filterable everywhere (WebGPU's `float32-filterable` is
/// optional) and because hardware filtering keeps only 8 bits of the weights.
fn sample_table(table: texture_2d_array<f32>, layer: u32, uv: vec2<f32>, size: vec2<u32>, row0: u32, row1: u32) -> Spectrum {
    return table_at(table, layer, bilinear_taps(uv, size, row0, row1), 0u);
}

/// The bilinear sample at footprint `t`, its rows `row_offset` further down (`Table2::at`): a
/// part of a stacked table whose parts share one layout reads at one footprint.
fn table_at(table: texture_2d_array<f32>, layer: u32, t: BilinearTaps, row_offset: u32) -> Spectrum {
    let a = textureLoad(table, vec2<u32>(t.lo.x, row_offset + t.lo.y), layer, 0).xyz;
    let b = textureLoad(table, vec2<u32>(t.hi.x, row_offset + t.lo.y), layer, 0).xyz;
    let c = textureLoad(table, vec2<u32>(t.lo.x, row_offset + t.hi.y), layer, 0).xyz;
    let d = textureLoad(table, vec2<u32>(t.hi.x, row_offset + t.hi.y), layer, 0).xyz;
    return bilinear_mix(a, b, c, d, t.f);
}

/// The sun's elevation at slice s of the sky-view stack (`SKY_VIEW_STACK_SLICES`): x evenly
/// over [−1, 1], e = (π/2) sinh(k x)/sinh(k).
fn sky_view_stack_elevation(s: u32) -> Angle {
    let x = 2.0 * f32(s) / f32(SKY_VIEW_STACK_SLICES - 1u) - 1.0;
    return 0.5 * PI * sinh(SKY_VIEW_STACK_CROWDING * x) / sinh(SKY_VIEW_STACK_CROWDING);
}

/// The inverse: the stack's fractional slice index at the sun's elevation e.
fn sky_view_stack_slice(e: Angle) -> f32 {
    let k = SKY_VIEW_STACK_CROWDING;
    let x = asinh(clamp(e / (0.5 * PI), -1.0, 1.0) * sinh(k)) / k;
    return clamp(0.5 * (x + 1.0), 0.0, 1.0) * f32(SKY_VIEW_STACK_SLICES - 1u);
}
