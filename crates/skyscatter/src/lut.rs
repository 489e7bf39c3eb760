//! Look-up-table parameterisations shared by the CPU renderer and the GPU shaders.
//!
//! Each mapping is named as the pair it inverts (Bruneton 2017, `functions.glsl`): for example
//! `transmittance_uv_from_r_mu` / `r_mu_from_transmittance_uv`. Texel centres sit at
//! (i + ½)/N, so a value exactly on a grid parameter is reproduced without interpolation error.

use crate::units::{Length, Number};

/// Transmittance LUT size (Hillaire 2020: 256 × 64). Shared with WGSL (`gpu` crate generates
/// its constants from these).
pub const TRANSMITTANCE_LUT_WIDTH: usize = 256;
pub const TRANSMITTANCE_LUT_HEIGHT: usize = 64;
/// Multiple-scattering LUT size: μ_s across, r down. Hillaire 2020 uses 32 × 32; 64 texels of
/// μ_s keep the twilight sky, which falls about e-fold per degree of the sun's depression,
/// within 5 % of the reference path tracer down to 9° below the horizon (`tests/twilight.rs`).
pub const MULTIPLE_SCATTERING_LUT_WIDTH: usize = 64;
pub const MULTIPLE_SCATTERING_LUT_HEIGHT: usize = 32;
/// Sky-view LUT size (Hillaire 2020: 192 × 108).
pub const SKY_VIEW_LUT_WIDTH: usize = 192;
pub const SKY_VIEW_LUT_HEIGHT: usize = 108;
/// Ground irradiance table: entries over μ_s ∈ [−1, 1] (0.9° apart near the horizon, for the
/// twilight falloff; see `MULTIPLE_SCATTERING_LUT_WIDTH`).
pub const GROUND_IRRADIANCE_SIZE: usize = 128;

/// Map x ∈ [0, 1] to a texture coordinate whose ends are texel centres.
#[inline]
pub fn texture_coord_from_unit_range(x: Number, texture_size: usize) -> Number {
    0.5 / texture_size as f64 + x * (1.0 - 1.0 / texture_size as f64)
}

/// Inverse of `texture_coord_from_unit_range`.
#[inline]
pub fn unit_range_from_texture_coord(u: Number, texture_size: usize) -> Number {
    (u - 0.5 / texture_size as f64) / (1.0 - 1.0 / texture_size as f64)
}

/// Distance from radius `r` along a ray of zenith cosine `mu` to the top of the atmosphere.
#[inline]
pub fn distance_to_top_atmosphere_boundary(top_radius: Length, r: Length, mu: Number) -> Length {
    let discriminant = r * r * (mu * mu - 1.0) + top_radius * top_radius;
    (-r * mu + discriminant.max(0.0).sqrt()).max(0.0)
}

/// Distance from radius `r` along a ray of zenith cosine `mu` to the ground (valid when the ray
/// hits it).
#[inline]
pub fn distance_to_bottom_atmosphere_boundary(bottom_radius: Length, r: Length, mu: Number) -> Length {
    let discriminant = r * r * (mu * mu - 1.0) + bottom_radius * bottom_radius;
    (-r * mu - discriminant.max(0.0).sqrt()).max(0.0)
}

/// Whether the ray (r, mu) hits the ground.
#[inline]
pub fn ray_intersects_ground(bottom_radius: Length, r: Length, mu: Number) -> bool {
    crate::geometry::ray_hits_sphere(bottom_radius, r, mu)
}

/// Bruneton 2017 §"Transmittance": (r, μ) → (u, v) for rays that do not hit the ground. x_μ is
/// the distance to the top boundary normalised between its minimum (straight up) and maximum
/// (horizon); x_r = ρ/H with ρ the distance to the horizon. Both spread texels where the
/// transmittance changes fastest, near the horizon.
pub fn transmittance_uv_from_r_mu(
    bottom_radius: Length,
    top_radius: Length,
    r: Length,
    mu: Number,
) -> (Number, Number) {
    let h = (top_radius * top_radius - bottom_radius * bottom_radius).sqrt();
    let rho = (r * r - bottom_radius * bottom_radius).max(0.0).sqrt();
    let d = distance_to_top_atmosphere_boundary(top_radius, r, mu);
    let d_min = top_radius - r;
    let d_max = rho + h;
    let x_mu = if d_max > d_min { (d - d_min) / (d_max - d_min) } else { 0.0 };
    let x_r = rho / h;
    (
        texture_coord_from_unit_range(x_mu, TRANSMITTANCE_LUT_WIDTH),
        texture_coord_from_unit_range(x_r, TRANSMITTANCE_LUT_HEIGHT),
    )
}

/// Inverse of `transmittance_uv_from_r_mu`.
pub fn r_mu_from_transmittance_uv(bottom_radius: Length, top_radius: Length, u: Number, v: Number) -> (Length, Number) {
    let x_mu = unit_range_from_texture_coord(u, TRANSMITTANCE_LUT_WIDTH);
    let x_r = unit_range_from_texture_coord(v, TRANSMITTANCE_LUT_HEIGHT);
    let h = (top_radius * top_radius - bottom_radius * bottom_radius).sqrt();
    let rho = h * x_r;
    let r = (rho * rho + bottom_radius * bottom_radius).sqrt();
    let d_min = top_radius - r;
    let d_max = rho + h;
    let d = d_min + x_mu * (d_max - d_min);
    let mu = if d == 0.0 { 1.0 } else { ((h * h - rho * rho - d * d) / (2.0 * r * d)).clamp(-1.0, 1.0) };
    (r, mu)
}

/// Hillaire 2020 multiple-scattering LUT: u = μ_s mapped from [−1, 1], v = normalised altitude.
pub fn multiple_scattering_uv_from_r_mu_s(
    bottom_radius: Length,
    top_radius: Length,
    r: Length,
    mu_s: Number,
) -> (Number, Number) {
    let x_mu_s = (0.5 + 0.5 * mu_s).clamp(0.0, 1.0);
    let x_r = ((r - bottom_radius) / (top_radius - bottom_radius)).clamp(0.0, 1.0);
    (
        texture_coord_from_unit_range(x_mu_s, MULTIPLE_SCATTERING_LUT_WIDTH),
        texture_coord_from_unit_range(x_r, MULTIPLE_SCATTERING_LUT_HEIGHT),
    )
}

/// Inverse of `multiple_scattering_uv_from_r_mu_s`.
pub fn r_mu_s_from_multiple_scattering_uv(
    bottom_radius: Length,
    top_radius: Length,
    u: Number,
    v: Number,
) -> (Length, Number) {
    let x_mu_s = unit_range_from_texture_coord(u, MULTIPLE_SCATTERING_LUT_WIDTH);
    let x_r = unit_range_from_texture_coord(v, MULTIPLE_SCATTERING_LUT_HEIGHT);
    (bottom_radius + x_r * (top_radius - bottom_radius), 2.0 * x_mu_s - 1.0)
}

/// The azimuths a sky-view table covers, measured from its reference light.
///
/// With one light and one body the sky is mirror-symmetric about the light's vertical plane, so
/// Hillaire's table keeps φ ∈ [0, π] (`Half`). A second light or another body (the Moon, its
/// shadow) breaks the symmetry: `Full` keeps φ ∈ (−π, π], the reference light at the middle
/// column, in a table twice as wide, so each side has the half table's resolution.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SkyViewAzimuth {
    Half,
    Full,
}

impl SkyViewAzimuth {
    /// The table's width in texels for a half table `half_width` wide.
    pub fn width(self, half_width: usize) -> usize {
        match self {
            SkyViewAzimuth::Half => half_width,
            SkyViewAzimuth::Full => 2 * half_width,
        }
    }
}

/// The view zenith angles Hillaire 2020's sky-view mapping splits at, for a camera at radius r
/// inside the atmosphere: the horizon's zenith angle π − β and its dip β = acos(√(r² − r_b²)/r)
/// below the horizontal. They are the frame's, not the pixel's: the GPU takes them from the
/// frame's uniforms (`SkyViewFrame::horizon`) where it computed an acos per pixel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SkyViewHorizon {
    /// π − β. units: rad.
    pub zenith_angle: Number,
    /// β. units: rad. domain: [0, π/2].
    pub dip: Number,
}

impl SkyViewHorizon {
    /// The horizon of a camera at radius `r` above a ground sphere of `bottom_radius`.
    pub fn at(bottom_radius: Length, r: Length) -> Self {
        let v_horizon = (r * r - bottom_radius * bottom_radius).max(0.0).sqrt();
        let dip = (v_horizon / r).clamp(-1.0, 1.0).acos();
        Self { zenith_angle: std::f64::consts::PI - dip, dip }
    }
}

/// Hillaire 2020 sky-view LUT for a camera with horizon `horizon`: view zenith cosine `mu` and
/// the azimuth from the reference light (cos φ, sin φ) → (u, v). The latitude is non-linear
/// (square-root crowding toward the horizon, which sits exactly at v = ½: v = ½ ∓ ½ √(|θ − θ_h| /
/// the side's span), θ_h = π − β, the span θ_h above and β below) and the azimuth crowds toward
/// the light: x = sin(φ/2), from the light (x = 0) to the opposite azimuth (x = 1); a `Full`
/// table puts −π … π on ½ − x/2 … ½ + x/2. `size` is the table's (width, height) in texels.
pub fn sky_view_uv_from_mu_phi(
    horizon: SkyViewHorizon,
    mu: Number,
    (cos_phi, sin_phi): (Number, Number),
    azimuth: SkyViewAzimuth,
    size: (usize, usize),
) -> (Number, Number) {
    let theta = mu.clamp(-1.0, 1.0).acos();
    let above = theta < horizon.zenith_angle;
    let span = if above { horizon.zenith_angle } else { horizon.dip.max(1e-12) };
    let c = ((theta - horizon.zenith_angle).abs() / span).clamp(0.0, 1.0).sqrt();
    let y = 0.5 + 0.5 * if above { -c } else { c };
    let half = (0.5 - 0.5 * cos_phi).clamp(0.0, 1.0).sqrt();
    let x = match azimuth {
        SkyViewAzimuth::Half => half,
        SkyViewAzimuth::Full => 0.5 + 0.5 * half.copysign(sin_phi),
    };
    (texture_coord_from_unit_range(x, size.0), texture_coord_from_unit_range(y, size.1))
}

/// Inverse of `sky_view_uv_from_mu_phi`: (u, v) → (μ, cos φ, sin φ); sin φ ≥ 0 in a `Half`
/// table.
pub fn mu_phi_from_sky_view_uv(
    horizon: SkyViewHorizon,
    u: Number,
    v: Number,
    azimuth: SkyViewAzimuth,
    size: (usize, usize),
) -> (Number, Number, Number) {
    let x = unit_range_from_texture_coord(u, size.0).clamp(0.0, 1.0);
    let y = unit_range_from_texture_coord(v, size.1).clamp(0.0, 1.0);
    let theta = if y < 0.5 {
        let c = 1.0 - 2.0 * y;
        horizon.zenith_angle * (1.0 - c * c)
    } else {
        let c = 2.0 * y - 1.0;
        horizon.zenith_angle + horizon.dip * c * c
    };
    let signed = match azimuth {
        SkyViewAzimuth::Half => x,
        SkyViewAzimuth::Full => 2.0 * x - 1.0,
    };
    let cos_phi = 1.0 - 2.0 * signed * signed;
    let sin_phi = (1.0 - cos_phi * cos_phi).max(0.0).sqrt().copysign(signed);
    (theta.cos(), cos_phi, sin_phi)
}

/// A 2-D table of per-channel values with bilinear, clamp-to-edge sampling at texture coordinates.
#[derive(Clone, Debug)]
pub struct Table2 {
    pub width: usize,
    pub height: usize,
    pub data: Vec<crate::units::Spectrum>,
}

impl Table2 {
    pub fn new(width: usize, height: usize) -> Self {
        Self { width, height, data: vec![crate::units::Spectrum::ZERO; width * height] }
    }

    /// Build by evaluating `f(u, v)` at every texel centre, in parallel over rows.
    pub fn from_fn(width: usize, height: usize, f: impl Fn(f64, f64) -> crate::units::Spectrum + Sync) -> Self {
        use rayon::prelude::*;
        let mut t = Self::new(width, height);
        t.data.par_chunks_mut(width).enumerate().for_each(|(j, row)| {
            let v = (j as f64 + 0.5) / height as f64;
            for (i, texel) in row.iter_mut().enumerate() {
                *texel = f((i as f64 + 0.5) / width as f64, v);
            }
        });
        t
    }

    /// Bilinear sample; texel i's centre is at (i + ½)/width. Coordinates clamp to the edge
    /// texels. `v_range` restricts the rows interpolated between (the sky-view LUT keeps the sky
    /// and ground halves apart so the horizon stays sharp).
    #[inline]
    pub fn sample_clamped(&self, u: f64, v: f64, v_rows: (usize, usize)) -> crate::units::Spectrum {
        self.at(&self.footprint(u, v, v_rows))
    }

    #[inline]
    pub fn sample(&self, u: f64, v: f64) -> crate::units::Spectrum {
        self.sample_clamped(u, v, (0, self.height - 1))
    }

    /// The four texels and weights of a bilinear sample (`sample_clamped`), to read several
    /// tables of this layout at one point for the price of one address computation.
    #[inline]
    pub fn footprint(&self, u: f64, v: f64, v_rows: (usize, usize)) -> Footprint {
        let x = (u * self.width as f64 - 0.5).clamp(0.0, (self.width - 1) as f64);
        let y = (v * self.height as f64 - 0.5).clamp(v_rows.0 as f64, v_rows.1 as f64);
        // Both are ≥ 0 after the clamps (NaN becomes 0 either way), so truncation is the floor:
        // `f64::floor` is a library call on baseline x86-64 and this is the precompute's
        // innermost loop.
        let (x0, y0) = (x as usize, y as usize);
        let (x1, y1) = ((x0 + 1).min(self.width - 1), (y0 + 1).min(v_rows.1));
        let (fx, fy) = (x - x0 as f64, y - y0 as f64);
        let w = self.width;
        Footprint {
            index: [y0 * w + x0, y0 * w + x1, y1 * w + x0, y1 * w + x1],
            weight: [(1.0 - fx) * (1.0 - fy), fx * (1.0 - fy), (1.0 - fx) * fy, fx * fy],
        }
    }

    /// The bilinear sample at a footprint of a table of this layout.
    #[inline]
    pub fn at(&self, f: &Footprint) -> crate::units::Spectrum {
        let d = &self.data;
        d[f.index[0]] * f.weight[0]
            + d[f.index[1]] * f.weight[1]
            + d[f.index[2]] * f.weight[2]
            + d[f.index[3]] * f.weight[3]
    }
}

/// A bilinear sample's four texels (row-major indices) and their weights (`Table2::footprint`).
#[derive(Clone, Copy, Debug)]
pub struct Footprint {
    pub index: [usize; 4],
    pub weight: [f64; 4],
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::KM;

    const RB: f64 = 6360.0 * KM;
    const RT: f64 = 6460.0 * KM;
    const SKY_VIEW: (usize, usize) = (SKY_VIEW_LUT_WIDTH, SKY_VIEW_LUT_HEIGHT);

    #[test]
    fn transmittance_mapping_round_trips() {
        // (At r = top every upward ray has length 0: the mapping is degenerate there by design.)
        for &(r, mu) in &[
            (RB, 0.0),
            (RB + 1.0, 1.0),
            (RB + 30.0 * KM, -0.05),
            (RT, -0.3),
            (RT - 1.0 * KM, 0.3),
            (RB + 5.0 * KM, 0.999),
        ] {
            let (u, v) = transmittance_uv_from_r_mu(RB, RT, r, mu);
            let (r2, mu2) = r_mu_from_transmittance_uv(RB, RT, u, v);
            // 1 mm and 1e-9: round-off of the square roots on 10⁷ m radii.
            assert!((r - r2).abs() < 1e-3, "r {r} → {r2}");
            assert!((mu - mu2).abs() < 1e-9, "mu {mu} → {mu2} at r {r}");
        }
        // The grid's first and last texel centres are the ends of the parameter ranges.
        let (u, v) = transmittance_uv_from_r_mu(RB, RT, RB, 0.0);
        assert!((u - (1.0 - 0.5 / TRANSMITTANCE_LUT_WIDTH as f64)).abs() < 1e-12);
        assert!((v - 0.5 / TRANSMITTANCE_LUT_HEIGHT as f64).abs() < 1e-12);
    }

    #[test]
    fn multiple_scattering_mapping_round_trips() {
        for &(r, mu_s) in &[(RB, -1.0), (RT, 1.0), (RB + 12.0 * KM, 0.2)] {
            let (u, v) = multiple_scattering_uv_from_r_mu_s(RB, RT, r, mu_s);
            let (r2, mu_s2) = r_mu_s_from_multiple_scattering_uv(RB, RT, u, v);
            assert!((r - r2).abs() < 1e-6 && (mu_s - mu_s2).abs() < 1e-12);
        }
    }

    #[test]
    fn sky_view_mapping_round_trips_and_puts_horizon_at_half() {
        let r = RB + 2.0;
        let horizon = SkyViewHorizon::at(RB, r);
        let full = (SkyViewAzimuth::Full.width(SKY_VIEW_LUT_WIDTH), SKY_VIEW_LUT_HEIGHT);
        for &(mu, phi_deg) in &[(0.9, 0.0), (0.01, 180.0), (-0.3, 78.5), (-0.999, 45.6), (0.4, -30.0), (0.2, -179.0)] {
            let phi: f64 = phi_deg * std::f64::consts::PI / 180.0;
            let (cos_phi, sin_phi) = (phi.cos(), phi.sin());
            for (azimuth, size) in [(SkyViewAzimuth::Half, SKY_VIEW), (SkyViewAzimuth::Full, full)] {
                let (u, v) = sky_view_uv_from_mu_phi(horizon, mu, (cos_phi, sin_phi), azimuth, size);
                let (mu2, c2, s2) = mu_phi_from_sky_view_uv(horizon, u, v, azimuth, size);
                // A half table folds the azimuth onto [0, π].
                let s_expected = if azimuth == SkyViewAzimuth::Half { sin_phi.abs() } else { sin_phi };
                assert!(
                    (mu - mu2).abs() < 1e-9 && (cos_phi - c2).abs() < 1e-9 && (s_expected - s2).abs() < 1e-7,
                    "{azimuth:?} {mu},{phi_deg}° → {mu2},{c2},{s2}"
                );
            }
        }
        let horizon_mu = -((r * r - RB * RB).sqrt() / r);
        let (_, v) = sky_view_uv_from_mu_phi(horizon, horizon_mu, (0.0, 1.0), SkyViewAzimuth::Half, SKY_VIEW);
        assert!((unit_range_from_texture_coord(v, SKY_VIEW_LUT_HEIGHT) - 0.5).abs() < 1e-6);
        // A full table has the light at its middle, between two texel centres, and the
        // opposite azimuth on its edge columns' centres.
        let (u, _) = sky_view_uv_from_mu_phi(horizon, 0.5, (1.0, 0.0), SkyViewAzimuth::Full, full);
        assert!((u - 0.5).abs() < 1e-12);
        let (u, _) = sky_view_uv_from_mu_phi(horizon, 0.5, (-1.0, 1e-9), SkyViewAzimuth::Full, full);
        assert!((u - (1.0 - 0.5 / full.0 as f64)).abs() < 1e-9);
    }

    #[test]
    fn bilinear_reproduces_texel_centres_and_linear_functions() {
        let t = Table2::from_fn(8, 4, |u, v| crate::units::Spectrum::new(u, v, u + 2.0 * v));
        let s = t.sample(0.3, 0.6);
        assert!((s - crate::units::Spectrum::new(0.3, 0.6, 1.5)).length() < 1e-12);
    }
}
