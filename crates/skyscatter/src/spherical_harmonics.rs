//! Real spherical harmonics to l = 2: the sky's radiance as nine coefficients per channel, and the
//! irradiance they give on a surface of any orientation (Ramamoorthi & Hanrahan 2001, "An
//! Efficient Representation for Irradiance Environment Maps").
//!
//! The basis is the real orthonormal one, ∫ Y_lm Y_l'm' dω = δ δ, in the order
//! (l, m) = (0,0), (1,−1), (1,0), (1,1), (2,−2), (2,−1), (2,0), (2,1), (2,2), with no Condon–
//! Shortley phase (every leading constant positive), for a unit direction (x, y, z):
//!
//! ```text
//!   Y00 = 0.282095                    Y2−2 = 1.092548 x y
//!   Y1−1 = 0.488603 y                 Y2−1 = 1.092548 y z
//!   Y10 = 0.488603 z                  Y20  = 0.315392 (3 z² − 1)
//!   Y11 = 0.488603 x                  Y21  = 1.092548 x z
//!                                     Y22  = 0.546274 (x² − y²)
//! ```
//!
//! Projecting radiance, L_lm = ∫ L(ω) Y_lm(ω) dω. Irradiance is radiance convolved with the
//! clamped cosine max(0, n·ω), whose zonal coefficients (Funk–Hecke) are Â_l = π, 2π/3, π/4 for
//! l = 0, 1, 2 (0 for odd l > 1), so
//!
//! ```text
//!   E(n) = Σ_lm Â_l L_lm Y_lm(n).
//! ```
//!
//! The truncation error is bounded for every sky: E(n) − E₂(n) = ∫ (L − L₂) (K − K₂) dω with K the
//! clamped cosine and K₂ its l ≤ 2 part, so by Cauchy–Schwarz |E − E₂| ≤ ‖L − L₂‖ · ‖K − K₂‖, and
//! ‖K − K₂‖² = ‖K‖² − Σ_l≤2 (2l+1)/(4π) Â_l² = 2π/3 − (π/4 + π/3 + 5π/64) = π/192
//! ([`COSINE_LOBE_TRUNCATION_NORM`]).

use crate::units::{Direction, Spectrum, PI};

/// Coefficients for l ≤ 2.
pub const SH_COEFFICIENTS: usize = 9;

/// The zonal coefficients Â_l of the clamped cosine max(0, cos θ), per coefficient of the l ≤ 2
/// basis: multiplying L_lm by these gives the irradiance's coefficients E_lm.
pub const COSINE_LOBE: [f64; SH_COEFFICIENTS] =
    [PI, 2.0 * PI / 3.0, 2.0 * PI / 3.0, 2.0 * PI / 3.0, PI / 4.0, PI / 4.0, PI / 4.0, PI / 4.0, PI / 4.0];

/// ‖K − K₂‖ over the sphere for the clamped cosine K: √(π/192). units: sr^½.
pub const COSINE_LOBE_TRUNCATION_NORM: f64 = 0.127_915_838_493_311_06;

/// The nine basis functions at a unit direction.
pub fn sh_basis(d: Direction) -> [f64; SH_COEFFICIENTS] {
    let (x, y, z) = (d.x, d.y, d.z);
    [
        0.282_094_791_773_878_14,
        0.488_602_511_902_919_9 * y,
        0.488_602_511_902_919_9 * z,
        0.488_602_511_902_919_9 * x,
        1.092_548_430_592_079_2 * x * y,
        1.092_548_430_592_079_2 * y * z,
        0.315_391_565_252_520_05 * (3.0 * z * z - 1.0),
        1.092_548_430_592_079_2 * x * z,
        0.546_274_215_296_039_6 * (x * x - y * y),
    ]
}

/// Radiance projected on the l ≤ 2 basis, per channel. units: those of the radiance (the basis
/// is dimensionless per steradian^½, so L_lm is radiance × sr^½).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ShRadiance {
    pub coefficients: [Spectrum; SH_COEFFICIENTS],
}

impl ShRadiance {
    /// The projection of radiance samples `(direction, radiance, solid angle)` covering the
    /// sphere once: L_lm ≈ Σ L Y_lm ΔΩ.
    pub fn project(samples: impl IntoIterator<Item = (Direction, Spectrum, f64)>) -> Self {
        let mut coefficients = [Spectrum::ZERO; SH_COEFFICIENTS];
        for (d, l, omega) in samples {
            for (c, y) in coefficients.iter_mut().zip(sh_basis(d)) {
                *c += l * (y * omega);
            }
        }
        Self { coefficients }
    }

    /// The radiance the nine coefficients give along `d`.
    pub fn radiance(&self, d: Direction) -> Spectrum {
        self.coefficients.iter().zip(sh_basis(d)).map(|(c, y)| *c * y).sum()
    }

    /// Irradiance on a surface facing `n` (a unit normal): Σ Â_l L_lm Y_lm(n).
    pub fn irradiance(&self, n: Direction) -> Spectrum {
        self.coefficients.iter().zip(sh_basis(n)).zip(COSINE_LOBE).map(|((c, y), a)| *c * (a * y)).sum()
    }

    /// The coefficients with each channel transformed by `f` (a colour-space change is linear,
    /// so it commutes with the projection).
    pub fn map(&self, f: impl Fn(Spectrum) -> Spectrum) -> Self {
        Self { coefficients: self.coefficients.map(f) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An equal-area quadrature of the sphere: bands uniform in z (equal solid angle) × azimuths.
    fn sphere(n: usize) -> Vec<(Direction, f64)> {
        let mut out = Vec::new();
        for i in 0..n {
            let z = -1.0 + 2.0 * (i as f64 + 0.5) / n as f64;
            for j in 0..2 * n {
                let phi = PI * (j as f64 + 0.5) / n as f64;
                let s = (1.0 - z * z).sqrt();
                out.push((Direction::new(s * phi.cos(), s * phi.sin(), z), 4.0 * PI / (2 * n * n) as f64));
            }
        }
        out
    }

    #[test]
    fn the_basis_is_orthonormal() {
        let q = sphere(200);
        for a in 0..SH_COEFFICIENTS {
            for b in 0..SH_COEFFICIENTS {
                let s: f64 = q.iter().map(|(d, w)| sh_basis(*d)[a] * sh_basis(*d)[b] * w).sum();
                let expected = if a == b { 1.0 } else { 0.0 };
                // The midpoint rule in z with 200 bands: error ~ (2/200)² on degree-4 polynomials.
                assert!((s - expected).abs() < 2e-4, "<Y{a}, Y{b}> = {s}");
            }
        }
    }

    #[test]
    fn the_truncation_norm_is_root_pi_over_192() {
        assert!((COSINE_LOBE_TRUNCATION_NORM - (PI / 192.0).sqrt()).abs() < 1e-15);
        // ‖K‖² = ∫ max(0, cos θ)² dω = 2π/3, and Parseval over l ≤ 2 leaves π/192.
        let q = sphere(400);
        let k2: f64 = q.iter().map(|(d, w)| d.z.max(0.0).powi(2) * w).sum();
        let projected: f64 = (0..SH_COEFFICIENTS)
            .map(|i| q.iter().map(|(d, w)| d.z.max(0.0) * sh_basis(*d)[i] * w).sum::<f64>().powi(2))
            .sum();
        assert!((k2 - projected - PI / 192.0).abs() < 1e-4, "{}", k2 - projected);
    }

    /// A constant sky L gives E = πL everywhere; a sky L(ω) = max(0, z) (a cosine lobe) has an
    /// irradiance known in closed form at the zenith (2π/3) and the nadir (0), which l ≤ 2
    /// captures to the truncation bound.
    #[test]
    fn irradiance_of_known_skies() {
        let q = sphere(200);
        let constant = ShRadiance::project(q.iter().map(|(d, w)| (*d, Spectrum::ONE, *w)));
        for n in [Direction::Z, Direction::X, -Direction::Y, Direction::new(1.0, 1.0, 1.0).normalize()] {
            // The midpoint rule in z leaves Y20's integral ~1e-5 from 0.
            assert!((constant.irradiance(n) - Spectrum::splat(PI)).abs().max_element() < 1e-4);
        }
        let lobe = ShRadiance::project(q.iter().map(|(d, w)| (*d, Spectrum::splat(d.z.max(0.0)), *w)));
        // ‖L − L₂‖ for the lobe is ‖K − K₂‖ itself, so the bound is π/192 ≈ 0.0164.
        let bound = PI / 192.0 + 1e-4;
        assert!((lobe.irradiance(Direction::Z).x - 2.0 * PI / 3.0).abs() < bound);
        assert!(lobe.irradiance(-Direction::Z).x.abs() < bound);
    }
}
