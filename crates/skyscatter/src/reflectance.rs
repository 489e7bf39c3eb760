//! How a body's surface reflects the light it receives: Lambert's law, or the Moon's regolith.
//!
//! A surface lit by a beam of irradiance E (normal to the beam) from incidence cosine μ₀, seen
//! at emission cosine μ and phase angle α (light–surface–viewer), has radiance
//! L = E · r(μ₀, μ, α), r the bidirectional reflectance (sr⁻¹):
//!
//! ```text
//!   Lambert:  r = (a/π) μ₀
//!   lunar:    r = (w/4π) μ₀/(μ₀ + μ) · P(α) · (1 + B(α)),   B(α) = B₀ / (1 + tan(α/2)/h)
//! ```
//!
//! The lunar law is Lommel–Seeliger's single scattering in a particulate surface (the μ₀/(μ₀+μ)
//! that makes the full Moon's disc as bright at its limb as at its centre), with a
//! Henyey–Greenstein particle phase function P of asymmetry g at scattering angle π − α and
//! Hapke's shadow-hiding opposition surge B (Hapke 1981, 1986; Hapke, *Theory of Reflectance and
//! Emittance Spectroscopy*, 2012). The Moon's disc-integrated brightness then has a closed form,
//! the Lommel–Seeliger phase integral D(α) = ½[1 − sin(α/2) tan(α/2) ln cot(α/4)] times
//! P(α)(1 + B(α)) (`lunar_disc_brightness`).
//!
//! The parameters are fitted to the Moon's measured phase curve, the law of Allen's
//! *Astrophysical Quantities* and Krisciunas & Schaefer (1991, PASP 103, 1033):
//! V(α) = −12.73 + 0.026|α| + 4·10⁻⁹ α⁴ (α in degrees, at the mean distance), which holds from
//! about 7° to 120° and leaves out the opposition surge. With h = 0.06 and B₀ = 0.93
//! (Hapke's lunar values are h ≈ 0.05–0.07, B₀ ≈ 0.8–1: Helfenstein & Veverka 1987), the fit
//! gives w = 0.254 and g = −0.28 (back-scattering grains), and follows the law within 7.4 %
//! from 10° to 120°. Below 10° the surge brightens the disc by up to 23 % over the law's
//! extrapolation to α = 0 (the full Moon of an exact opposition, which only an eclipse gives;
//! measured: 20–40 %, Buratti et al. 1996, Whitaker 1969). The geometric albedo is 0.15, the
//! Bond-like "normal albedo" of the maria and highlands 0.07–0.16.
//!
//! The same law is in `reflectance.wgsl`.

use crate::units::{Number, Spectrum, PI};
use serde::{Deserialize, Serialize};

/// A surface's reflectance law. The body's `albedo` is the Lambertian albedo a, or the lunar
/// law's single-scattering albedo w, per channel.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Reflectance {
    /// r = (a/π) μ₀.
    #[default]
    Lambert,
    /// Lommel–Seeliger with Hapke's opposition surge and a Henyey–Greenstein phase function,
    /// fitted to the Moon's phase curve (module docs). Airless bodies only: the law is for the
    /// direct beam, and an airless body's sky is black.
    Lunar,
}

/// The lunar law's particle phase function asymmetry (back-scattering).
pub const LUNAR_PHASE_G: Number = -0.28;
/// Hapke's opposition surge amplitude B₀ and angular width h.
pub const LUNAR_SURGE_AMPLITUDE: Number = 0.93;
pub const LUNAR_SURGE_WIDTH: Number = 0.06;
/// The single-scattering albedo w the fit gives for V (550 nm).
pub const LUNAR_SINGLE_SCATTERING_ALBEDO_V: Number = 0.254;
/// The Moon's w against wavelength (nm): V's, reddened as the Moon's B−V of 0.92 against the
/// Sun's 0.65 says (×0.78 at 440 nm), the same linear slope carried on to 680 nm (×1.25). The
/// `full-moon` and `earth-moonlit` presets' albedo.
pub const LUNAR_SINGLE_SCATTERING_ALBEDO: [(Number, Number); 3] =
    [(440.0, 0.198), (550.0, LUNAR_SINGLE_SCATTERING_ALBEDO_V), (680.0, 0.317)];

impl Reflectance {
    /// r(μ₀, μ, α) for a surface of albedo `albedo` (module docs). Zero where the light or the
    /// viewer is below the surface's horizon. units: sr⁻¹.
    pub fn reflectance(self, albedo: Spectrum, mu_0: Number, mu: Number, alpha: Number) -> Spectrum {
        if mu_0 <= 0.0 {
            return Spectrum::ZERO;
        }
        match self {
            Reflectance::Lambert => albedo * (mu_0 / PI),
            Reflectance::Lunar => {
                if mu <= 0.0 {
                    return Spectrum::ZERO;
                }
                albedo * (lunar_phase(alpha) / (4.0 * PI) * mu_0 / (mu_0 + mu))
            }
        }
    }
}

/// P(α)(1 + B(α)), the lunar law's phase part: HG at scattering angle π − α and the surge.
pub fn lunar_phase(alpha: Number) -> Number {
    let g = LUNAR_PHASE_G;
    // cos θ = −cos α; P normalised to 1 over the sphere times 4π (P = 1 for isotropic grains).
    let cos_theta = -alpha.cos();
    let p = (1.0 - g * g) / (1.0 + g * g - 2.0 * g * cos_theta).powf(1.5);
    let b = LUNAR_SURGE_AMPLITUDE / (1.0 + (0.5 * alpha).tan() / LUNAR_SURGE_WIDTH);
    p * (1.0 + b)
}

/// D(α) = ½[1 − sin(α/2) tan(α/2) ln cot(α/4)]: ∫ μ₀μ/(μ₀+μ) dA over the lit, visible half of
/// a sphere, over its projected area πR² (Lommel–Seeliger's phase integral).
pub fn lommel_seeliger_disc_integral(alpha: Number) -> Number {
    let half = 0.5 * alpha;
    if half <= 0.0 {
        return 0.5;
    }
    if alpha >= PI {
        return 0.0;
    }
    0.5 * (1.0 - half.sin() * half.tan() * (1.0 / (0.25 * alpha).tan()).ln())
}

/// The irradiance a sphere of radius R with the lunar law sends to a distant viewer at distance
/// d, per unit irradiance at the sphere: ∫ r μ dA/d² = (R/d)² (w/4) D(α) P(α)(1 + B(α)).
pub fn lunar_disc_brightness(albedo: Number, alpha: Number, radius_over_distance: Number) -> Number {
    radius_over_distance.powi(2) * albedo / 4.0 * lommel_seeliger_disc_integral(alpha) * lunar_phase(alpha)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ∫ μ₀μ/(μ₀+μ) dA/(πR²) over the visible lit hemisphere by a midpoint rule.
    fn disc_integral_numerically(alpha: f64) -> f64 {
        let n = 600;
        let mut sum = 0.0;
        for i in 0..n {
            let theta = (i as f64 + 0.5) / n as f64 * 0.5 * PI;
            for j in 0..2 * n {
                let phi = (j as f64 + 0.5) / (2 * n) as f64 * 2.0 * PI;
                let (nx, nz) = (theta.sin() * phi.cos(), theta.cos());
                let (mu, mu_0) = (nz, nx * alpha.sin() + nz * alpha.cos());
                if mu_0 > 0.0 {
                    sum += mu_0 * mu / (mu_0 + mu) * theta.sin();
                }
            }
        }
        sum * (0.5 * PI / n as f64) * (PI / n as f64) / PI
    }

    #[test]
    fn the_phase_integral_is_the_closed_form() {
        // 600 × 1200 midpoints: 1e-5 of quadrature error at the terminator's kink.
        for alpha_deg in [0.0, 10.0, 30.0, 60.0, 90.0, 120.0, 150.0] {
            let a = alpha_deg * PI / 180.0;
            let (closed, numeric) = (lommel_seeliger_disc_integral(a), disc_integral_numerically(a));
            assert!((closed - numeric).abs() < 2e-5, "α {alpha_deg}°: {closed} vs {numeric}");
        }
    }

    #[test]
    fn the_moon_follows_its_phase_curve() {
        // Krisciunas & Schaefer (1991) / Allen: V(α) = −12.73 + 0.026 α + 4e-9 α⁴ at the mean
        // distance (384 400 km; R = 1737.4 km), against the Sun's V = −26.74 at 1 AU (the Moon is
        // at 1 AU from the Sun). The ratio of magnitudes is the ratio of irradiances in V: 10 %
        // from 10° to 120°, the issue's bound (the fit's residual is 7.4 %).
        let k = 1737.4 / 384_400.0;
        let mut worst: f64 = 0.0;
        for alpha_deg in (10..=120).step_by(5) {
            let a = f64::from(alpha_deg);
            let law = 10f64.powf(-0.4 * (-12.73 + 0.026 * a + 4e-9 * a.powi(4) + 26.74));
            let model = lunar_disc_brightness(LUNAR_SINGLE_SCATTERING_ALBEDO_V, a * PI / 180.0, k);
            let e = model / law - 1.0;
            assert!(e.abs() < 0.10, "α {alpha_deg}°: {model:e} against the law's {law:e} ({e:+.3})");
            worst = worst.max(e.abs());
        }
        eprintln!("lunar phase curve, 10–120°: within {:.1} % of Krisciunas & Schaefer", 100.0 * worst);
        // The surge: brighter toward opposition than the law's extrapolation, by 10–35 %.
        let at_zero = lunar_disc_brightness(LUNAR_SINGLE_SCATTERING_ALBEDO_V, 0.0, k);
        let law_zero = 10f64.powf(-0.4 * (-12.73 + 26.74));
        assert!((1.1..1.35).contains(&(at_zero / law_zero)), "{}", at_zero / law_zero);
    }

    #[test]
    fn lambert_and_lunar_limbs() {
        let a = Spectrum::splat(0.3);
        // Lambert darkens toward the terminator; the full Moon's limb is as bright as its centre.
        assert!((Reflectance::Lambert.reflectance(a, 0.5, 1.0, 0.3).x - 0.15 / PI).abs() < 1e-15);
        let centre = Reflectance::Lunar.reflectance(a, 1.0, 1.0, 0.0);
        let limb = Reflectance::Lunar.reflectance(a, 0.05, 0.05, 0.0);
        assert!((centre.x / limb.x - 1.0).abs() < 1e-12);
        assert_eq!(Reflectance::Lunar.reflectance(a, 0.5, -0.1, 1.0), Spectrum::ZERO);
        assert_eq!(Reflectance::Lambert.reflectance(a, -0.1, 0.5, 1.0), Spectrum::ZERO);
    }
}
