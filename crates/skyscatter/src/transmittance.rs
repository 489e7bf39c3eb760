//! Beer–Lambert transmittance (writeup §3, "Beer–Lambert Extinction" and Algorithm 1).
//!
//! T = e^(−τ), τ = ∫ σ_t(s) ds along the ray, integrated by marching. Positions here are relative
//! to the planet's centre.

use crate::atmosphere::Atmosphere;
use crate::geometry::{closest_approach, ray_sphere_segment};
use crate::units::{Direction, Length, Position, Spectrum};

/// 4-point Gauss–Legendre nodes and weights on [−1, 1]: exact for polynomials of degree 7, so a
/// few dozen segments integrate the smooth exponential profiles to ~1e-9 relative.
pub(crate) const GAUSS_LEGENDRE_4: [(f64, f64); 4] = [
    (-0.861_136_311_594_052_6, 0.347_854_845_137_453_8),
    (-0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
    (0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
    (0.861_136_311_594_052_6, 0.347_854_845_137_453_8),
];

/// Segments per light path in `atmosphere_light_transmittance`: converged to < 1e-5 in τ for
/// every Earth-like path (see the direct-beam test, which uses this value).
pub const LIGHT_PATH_SEGMENTS: usize = 24;

/// ∫ f(t) dt over [a, b] in `n` Gauss–Legendre segments whose widths grow quadratically away from
/// `a` (dense at `a`, where the caller puts the densest air).
pub(crate) fn integrate_dense_at_start(a: f64, b: f64, n: usize, f: &mut impl FnMut(f64) -> Spectrum) -> Spectrum {
    let mut sum = Spectrum::ZERO;
    if n == 0 || a == b {
        return sum;
    }
    let len = b - a;
    for i in 0..n {
        let u0 = i as f64 / n as f64;
        let u1 = (i + 1) as f64 / n as f64;
        let s0 = a + len * u0 * u0;
        let s1 = a + len * u1 * u1;
        let half = 0.5 * (s1 - s0);
        let mid = 0.5 * (s0 + s1);
        for (x, w) in GAUSS_LEGENDRE_4 {
            sum += f(mid + half * x) * (w * half);
        }
    }
    sum
}

/// Optical depth τ = ∫ σ_t ds of the atmosphere along `x + t ω` for t in [t0, t1], computed by
/// marching (Gauss–Legendre, `segments` in all). The samples crowd toward the line's point of
/// lowest altitude (its closest approach to the centre, clamped to the segment), since that is
/// where a straight line meets the densest air. units: 1 (per channel).
pub fn optical_depth(
    atmosphere: &Atmosphere,
    x: Position,
    omega: Direction,
    t0: Length,
    t1: Length,
    segments: usize,
) -> Spectrum {
    if t1 <= t0 {
        return Spectrum::ZERO;
    }
    let (t_ca, _) = closest_approach(x, omega, Position::ZERO);
    let t_m = t_ca.clamp(t0, t1);
    let r_p = atmosphere.bottom_radius;
    let mut sigma_t = |t: f64| atmosphere.extinction((x + omega * t).length() - r_p);
    let total = t1 - t0;
    let n_before = ((segments as f64 * (t_m - t0) / total).round() as usize).min(segments);
    let n_after = segments - n_before;
    let mut tau = Spectrum::ZERO;
    if t_m > t0 {
        // Mirror: integrate from t_m backwards so the dense end comes first.
        tau += integrate_dense_at_start(0.0, t_m - t0, n_before.max(1), &mut |s| sigma_t(t_m - s));
    }
    if t1 > t_m {
        tau += integrate_dense_at_start(t_m, t1, n_after.max(1), &mut sigma_t);
    }
    tau
}

/// Beer–Lambert: T = e^(−τ) per channel.
#[inline]
pub fn beer_lambert(tau: Spectrum) -> Spectrum {
    Spectrum::new((-tau.x).exp(), (-tau.y).exp(), (-tau.z).exp())
}

/// True when the planet's solid sphere blocks the straight ray from `x` along `omega`: its line
/// passes below the surface ahead of `x`. (An `x` on the surface looking up is not blocked.)
#[inline]
pub fn planet_blocks_ray(bottom_radius: Length, x: Position, omega: Direction) -> bool {
    let (t_ca, b) = closest_approach(x, omega, Position::ZERO);
    t_ca > 0.0 && b < bottom_radius
}

/// The writeup's `getAtmosphereLightTransmittance` (Algorithm 1) for straight rays: how much
/// sunlight is left after travelling from the top of the atmosphere to `x` (relative to the
/// planet's centre) along `omega_s` (toward the sun).
///
/// 1. A ray that never meets the shell gives 1.
/// 2. A ray the planet blocks gives 0.
/// 3. Otherwise march τ over the ray's segment in the shell and return e^(−τ).
///
/// An atmosphere with refraction bends its light instead (`refraction.rs`, which replaces the
/// writeup's Algorithm 2 fallback for blocked rays); `bodies::body_light_transmittance` chooses.
pub fn atmosphere_light_transmittance(atmosphere: &Atmosphere, x: Position, omega_s: Direction) -> Spectrum {
    let Some((t0, t1)) = ray_sphere_segment(x, omega_s, Position::ZERO, atmosphere.top_radius) else {
        return Spectrum::ONE;
    };
    if planet_blocks_ray(atmosphere.bottom_radius, x, omega_s) {
        return Spectrum::ZERO;
    }
    beer_lambert(optical_depth(atmosphere, x, omega_s, t0, t1, LIGHT_PATH_SEGMENTS))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::phase::PhaseFunction;
    use crate::units::{DEG, KM};

    fn exponential_atmosphere(h: f64, beta: f64) -> Atmosphere {
        crate::atmosphere::test_support::exponential(h, beta, 0.0, PhaseFunction::Rayleigh)
    }

    #[test]
    fn vertical_optical_depth_matches_closed_form() {
        let atm = exponential_atmosphere(8.0 * KM, 13.558e-6);
        let x = Position::new(0.0, 0.0, atm.bottom_radius);
        let tau = optical_depth(&atm, x, Direction::Z, 0.0, 100.0 * KM, LIGHT_PATH_SEGMENTS).x;
        let exact = 13.558e-6 * 8.0 * KM * (1.0 - (-12.5f64).exp());
        // GL4 on 24 quadratic segments: < 1e-9 relative for an exponential; 1e-8 leaves margin.
        assert!((tau - exact).abs() < 1e-8 * exact, "{tau} vs {exact}");
    }

    /// Chapman's grazing-incidence function for an exponential atmosphere of infinite extent at
    /// zenith angle 90°: Ch(x, 90°) = sqrt(π x / 2) · (1 + 3/(8x) − 15/(128x²) + …), x = r/H
    /// (Chapman 1931; the asymptotic series as given by Huestis 2001, eq. 4). The horizontal
    /// optical depth from the ground to space is τ_v · Ch.
    #[test]
    fn horizontal_slant_optical_depth_matches_chapman() {
        let h = 8.0 * KM;
        let mut atm = exponential_atmosphere(h, 1e-5);
        // A shell tall enough (60 H) that the truncated tail is below 1e-20.
        atm.top_radius = atm.bottom_radius + 60.0 * h;
        let x = Position::new(0.0, 0.0, atm.bottom_radius);
        let (_, t1) = ray_sphere_segment(x, Direction::X, Position::ZERO, atm.top_radius).unwrap();
        let tau = optical_depth(&atm, x, Direction::X, 0.0, t1, 64).x;
        let xr = atm.bottom_radius / h;
        let chapman = (std::f64::consts::PI * xr / 2.0).sqrt() * (1.0 + 3.0 / (8.0 * xr) - 15.0 / (128.0 * xr * xr));
        let expected = 1e-5 * h * chapman;
        // The asymptotic series' next term is ~1e-7 relative at x = 795; quadrature adds ~1e-9.
        assert!((tau - expected).abs() < 1e-6 * expected, "τ {tau} vs Chapman {expected}");
    }

    #[test]
    fn zero_density_gives_unit_transmittance() {
        let atm = exponential_atmosphere(8.0 * KM, 0.0);
        let x = Position::new(0.0, 0.0, atm.bottom_radius + 1.0);
        let t = atmosphere_light_transmittance(&atm, x, Direction::new(1.0, 0.0, 0.1).normalize());
        assert_eq!(t, Spectrum::ONE);
    }

    #[test]
    fn sun_below_opaque_horizon_without_refraction_gives_no_light() {
        let atm = exponential_atmosphere(8.0 * KM, 13.558e-6);
        let x = Position::new(0.0, 0.0, atm.bottom_radius + 2.0);
        let below = Direction::new((1.0 * DEG).cos(), 0.0, -(1.0 * DEG).sin());
        assert_eq!(atmosphere_light_transmittance(&atm, x, below), Spectrum::ZERO);
    }
}
