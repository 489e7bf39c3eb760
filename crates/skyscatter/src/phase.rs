//! Phase functions (writeup §2.1–2.2), normalised so that ∫ P dΩ = 1 over the sphere.
//!
//! Arguments are `nu = cos θ`, the cosine of the angle between the view ray direction ω_view
//! (from the camera into the scene) and the direction toward the light ω_sun, so forward
//! scattering (the Mie aureole round the sun) is at `nu = 1`.

use crate::units::{Number, Spectrum, PI};
use serde::{Deserialize, Serialize};

/// Rayleigh phase function, writeup §2.1: P_R(θ) = 3/(16π) (1 + cos²θ). units: sr⁻¹.
pub fn rayleigh_phase(nu: Number) -> Number {
    3.0 / (16.0 * PI) * (1.0 + nu * nu)
}

/// Henyey–Greenstein phase function, writeup §2.2:
/// P_HG(θ) = (1 − g²) / (4π (1 + g² − 2g cos θ)^{3/2}). units: sr⁻¹. domain: g ∈ (−1, 1).
pub fn henyey_greenstein_phase(g: Number, nu: Number) -> Number {
    let denom = 1.0 + g * g - 2.0 * g * nu;
    (1.0 - g * g) / (4.0 * PI * denom * denom.sqrt())
}

/// Cornette–Shanks phase function (Cornette & Shanks 1992, eq. 8), a Henyey–Greenstein variant
/// whose 1 + cos²θ factor gives it a Rayleigh-like limit at g = 0; Bruneton 2008 uses it for
/// aerosols. units: sr⁻¹. domain: g ∈ (−1, 1).
pub fn cornette_shanks_phase(g: Number, nu: Number) -> Number {
    let k = 3.0 / (8.0 * PI) * (1.0 - g * g) / (2.0 + g * g);
    let denom = 1.0 + g * g - 2.0 * g * nu;
    k * (1.0 + nu * nu) / (denom * denom.sqrt())
}

/// The phase function of one constituent.
///
/// `g` is per channel so that a dust whose forward peak narrows with wavelength (Mars' blue
/// sunset halo) can be modelled; Earth presets use the same `g` in every channel.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "kebab-case", deny_unknown_fields)]
pub enum PhaseFunction {
    /// 1/(4π).
    Isotropic,
    /// (3/16π)(1 + cos²θ).
    Rayleigh,
    /// Henyey–Greenstein. domain: each g ∈ (−1, 1).
    HenyeyGreenstein { g: Spectrum },
    /// Cornette–Shanks. domain: each g ∈ (−1, 1).
    CornetteShanks { g: Spectrum },
}

impl PhaseFunction {
    /// The phase function value per channel at `nu = cos θ`. units: sr⁻¹.
    pub fn evaluate(&self, nu: Number) -> Spectrum {
        match self {
            PhaseFunction::Isotropic => Spectrum::splat(1.0 / (4.0 * PI)),
            PhaseFunction::Rayleigh => Spectrum::splat(rayleigh_phase(nu)),
            PhaseFunction::HenyeyGreenstein { g } => Spectrum::new(
                henyey_greenstein_phase(g.x, nu),
                henyey_greenstein_phase(g.y, nu),
                henyey_greenstein_phase(g.z, nu),
            ),
            PhaseFunction::CornetteShanks { g } => Spectrum::new(
                cornette_shanks_phase(g.x, nu),
                cornette_shanks_phase(g.y, nu),
                cornette_shanks_phase(g.z, nu),
            ),
        }
    }

    /// The mean cosine of the scattering angle, ḡ = ∫ P(ν) ν dω, per channel: the share of a
    /// dipole (a + b·μ) in the incident light that survives one scattering. 0 for the
    /// symmetric phases; g for Henyey–Greenstein; 3g(4 + g²)/(5(2 + g²)) for Cornette–Shanks
    /// (its moments, Cornette & Shanks 1992). units: 1.
    pub fn mean_cosine(&self) -> Spectrum {
        let cornette_shanks = |g: f64| 3.0 * g * (4.0 + g * g) / (5.0 * (2.0 + g * g));
        match self {
            PhaseFunction::Isotropic | PhaseFunction::Rayleigh => Spectrum::ZERO,
            PhaseFunction::HenyeyGreenstein { g } => *g,
            PhaseFunction::CornetteShanks { g } => {
                Spectrum::new(cornette_shanks(g.x), cornette_shanks(g.y), cornette_shanks(g.z))
            }
        }
    }

    /// The second Legendre moment λ₂ = ∫ P₂(ν) p(ν) dω: how much of a quadrupole in the light
    /// around the point its scattering passes on (Funk–Hecke: a field term of degree l leaves a
    /// phase function scaled by λ_l). 0 isotropic; 1/10 Rayleigh (p = (1 + P₂/2)/4π);
    /// g² Henyey–Greenstein; for Cornette–Shanks, p = (2 + P₂) p_HG/(2 + g²) and P₂² =
    /// (18/35)P₄ + (2/7)P₂ + 1/5 give ((16/7)g² + (18/35)g⁴ + 1/5)/(2 + g²). units: 1.
    pub fn second_moment(&self) -> Spectrum {
        let cornette_shanks = |g: f64| {
            let g2 = g * g;
            (16.0 / 7.0 * g2 + 18.0 / 35.0 * g2 * g2 + 0.2) / (2.0 + g2)
        };
        match self {
            PhaseFunction::Isotropic => Spectrum::ZERO,
            PhaseFunction::Rayleigh => Spectrum::splat(0.1),
            PhaseFunction::HenyeyGreenstein { g } => *g * *g,
            PhaseFunction::CornetteShanks { g } => {
                Spectrum::new(cornette_shanks(g.x), cornette_shanks(g.y), cornette_shanks(g.z))
            }
        }
    }

    /// The λ₂ with which the scattering orders pass on the quadrupole of the light around a
    /// point (`multiple_scattering::moments_source`): the phase's own (`second_moment`) for the
    /// phases whose Legendre series ends at P₂ (isotropic, Rayleigh), for which the field's mean
    /// and quadrupole are all the phase sees of it, so that their scattering of the orders' light
    /// is exact in its angular shape; 0 for the forward-peaked phases, whose series goes on as
    /// g^l and whose l = 1 and l ≥ 3 terms of the air's light the orders do not keep either (see
    /// `ScatteringOrders`). Measured against the reference path tracer's twilight zenith at 9°
    /// below the horizon: with g² for the aerosol as well the sky came out 14–21 % dark in red
    /// and green; with the aerosol's left out, within 12 %, as at every depression to 12°.
    pub fn quadrupole_transfer(&self) -> Spectrum {
        match self {
            PhaseFunction::Isotropic | PhaseFunction::Rayleigh => self.second_moment(),
            PhaseFunction::HenyeyGreenstein { .. } | PhaseFunction::CornetteShanks { .. } => Spectrum::ZERO,
        }
    }

    /// The forward peak of a forward-peaked phase function, the share f of its scattering the
    /// scattering orders send on with the sun's beam (`ScatteringOrders`): f = λ₂
    /// (`second_moment`; g² for Henyey–Greenstein), the δ-M truncation's share (Wiscombe 1977).
    /// 0 for the symmetric phases, which have none, and in channels where the phase leans
    /// backward (ḡ ≤ 0: its peak, if any, is not along the beam). units: 1.
    pub fn forward_peak(&self) -> Spectrum {
        match self {
            PhaseFunction::Isotropic | PhaseFunction::Rayleigh => Spectrum::ZERO,
            PhaseFunction::HenyeyGreenstein { .. } | PhaseFunction::CornetteShanks { .. } => {
                let (lambda_2, g) = (self.second_moment(), self.mean_cosine());
                Spectrum::new(
                    if g.x > 0.0 { lambda_2.x } else { 0.0 },
                    if g.y > 0.0 { lambda_2.y } else { 0.0 },
                    if g.z > 0.0 { lambda_2.z } else { 0.0 },
                )
            }
        }
    }

    /// The value p_c at which the phase is clipped to take out its forward peak: min(p, p_c) in
    /// the forward hemisphere (ν > 0; p behind it, `clip_forward_peak`) scatters 1 − f
    /// (`forward_peak`) and equals p at every angle wider than the peak, so the
    /// light it sends sideways and back is the phase's own. (δ-M's truncated Henyey–Greenstein
    /// phase of mean cosine (g − f)/(1 − f) sends 20–35 % more than p between 90° and 150° for
    /// g = 0.7, which made the twilight zenith's red 10 % brighter.) Found by bisection on
    /// ∫_{ν>μ_c} (p − p(μ_c)) dω = f. `f64::INFINITY` (no clip) where f = 0. units: sr⁻¹.
    pub fn forward_peak_clip(&self) -> Spectrum {
        let f = self.forward_peak();
        let mut clip = Spectrum::splat(f64::INFINITY);
        for c in 0..3 {
            if f[c] <= 0.0 {
                continue;
            }
            let p = |nu: f64| self.evaluate(nu)[c];
            // ∫ over ν ∈ [μ_c, 1] with ν = 1 − (1 − μ_c) u², nodes crowded toward the peak.
            let removed = |mu_c: f64| {
                let p_c = p(mu_c);
                (0..PEAK_CLIP_NODES)
                    .map(|i| {
                        let u = (i as f64 + 0.5) / PEAK_CLIP_NODES as f64;
                        let d_nu = 2.0 * (1.0 - mu_c) * u / PEAK_CLIP_NODES as f64;
                        (p(1.0 - (1.0 - mu_c) * u * u) - p_c).max(0.0) * 2.0 * PI * d_nu
                    })
                    .sum::<f64>()
            };
            // `removed` falls from 1 − 4π min p at μ_c = −1 to 0 at μ_c = 1.
            let (mut lo, mut hi) = (-1.0f64, 1.0f64);
            for _ in 0..PEAK_CLIP_BISECTIONS {
                let mid = 0.5 * (lo + hi);
                if removed(mid) > f[c] {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            clip[c] = p(0.5 * (lo + hi));
        }
        clip
    }

    /// The asymmetry parameters, if any, for validation.
    pub fn asymmetry(&self) -> Option<Spectrum> {
        match self {
            PhaseFunction::HenyeyGreenstein { g } | PhaseFunction::CornetteShanks { g } => Some(*g),
            _ => None,
        }
    }
}

/// A phase value `p` at ν = cos θ with its forward peak clipped at `clip`
/// (`PhaseFunction::forward_peak_clip`): only the forward hemisphere, where the peak is, so a
/// nearly symmetric phase keeps its backward lobe.
#[inline]
pub fn clip_forward_peak(p: Spectrum, clip: Spectrum, nu: Number) -> Spectrum {
    if nu > 0.0 {
        p.min(clip)
    } else {
        p
    }
}

/// Nodes of `forward_peak_clip`'s integral (its error is below 10⁻⁴ of f) and its bisection
/// steps (μ_c to 10⁻⁹).
const PEAK_CLIP_NODES: usize = 128;
const PEAK_CLIP_BISECTIONS: usize = 32;

#[cfg(test)]
mod tests {
    use super::*;

    /// ∫_{-1}^{1} f(μ) dμ by composite Simpson with n (even) panels.
    fn simpson(f: impl Fn(f64) -> f64, n: usize) -> f64 {
        let h = 2.0 / n as f64;
        let mut s = f(-1.0) + f(1.0);
        for i in 1..n {
            let x = -1.0 + i as f64 * h;
            s += if i % 2 == 1 { 4.0 } else { 2.0 } * f(x);
        }
        s * h / 3.0
    }

    #[test]
    fn rayleigh_integrates_to_one() {
        // Polynomial of degree 2: Simpson is exact; 1e-12 is round-off.
        let total = 2.0 * PI * simpson(rayleigh_phase, 2);
        assert!((total - 1.0).abs() < 1e-12, "{total}");
    }

    #[test]
    fn henyey_greenstein_integrates_to_one_and_has_mean_cosine_g() {
        for i in -9..=9 {
            let g = i as f64 / 10.0;
            // At |g| = 0.9 the peak is (1+g)/(1−g)³·… sharp; 200 000 Simpson panels give
            // ~1e-9 relative error, so 1e-7 leaves margin while catching any normalisation slip.
            let n = 200_000;
            let total = 2.0 * PI * simpson(|mu| henyey_greenstein_phase(g, mu), n);
            let mean = 2.0 * PI * simpson(|mu| mu * henyey_greenstein_phase(g, mu), n);
            assert!((total - 1.0).abs() < 1e-7, "g={g} ∫P={total}");
            assert!((mean - g).abs() < 1e-7, "g={g} <cos>={mean}");
        }
    }

    #[test]
    fn henyey_greenstein_at_g0_is_isotropic() {
        for mu in [-1.0, -0.3, 0.0, 0.7, 1.0] {
            assert!((henyey_greenstein_phase(0.0, mu) - 1.0 / (4.0 * PI)).abs() < 1e-15);
        }
    }

    #[test]
    fn cornette_shanks_integrates_to_one() {
        for g in [-0.8, 0.0, 0.5, 0.8] {
            let total = 2.0 * PI * simpson(|mu| cornette_shanks_phase(g, mu), 200_000);
            assert!((total - 1.0).abs() < 1e-7, "g={g} ∫P={total}");
        }
        // At g = 0 it is exactly the Rayleigh function.
        assert!((cornette_shanks_phase(0.0, 0.3) - rayleigh_phase(0.3)).abs() < 1e-15);
    }

    /// `moment(phase)` against 2π ∫ P_l(μ) p(μ) dμ by Simpson with 200 000 panels (1e-7 of
    /// round-off and truncation), for every kind of phase function.
    fn check_legendre_moment(name: &str, legendre: impl Fn(f64) -> f64, moment: impl Fn(&PhaseFunction) -> Spectrum) {
        for phase in [
            PhaseFunction::Isotropic,
            PhaseFunction::Rayleigh,
            PhaseFunction::HenyeyGreenstein { g: Spectrum::new(-0.4, 0.3, 0.8) },
            PhaseFunction::CornetteShanks { g: Spectrum::new(-0.4, 0.3, 0.8) },
        ] {
            let expected = moment(&phase);
            for c in 0..3 {
                let integral = 2.0 * PI * simpson(|mu| legendre(mu) * phase.evaluate(mu)[c], 200_000);
                assert!(
                    (integral - expected[c]).abs() < 1e-7,
                    "{phase:?} channel {c}: ∫P_l p dω = {integral}, {name} {}",
                    expected[c]
                );
            }
        }
    }

    #[test]
    fn mean_cosine_is_the_first_moment() {
        check_legendre_moment("mean_cosine", |mu| mu, PhaseFunction::mean_cosine);
    }

    #[test]
    fn second_moment_is_the_legendre_moment() {
        check_legendre_moment("second_moment", |mu| 0.5 * (3.0 * mu * mu - 1.0), PhaseFunction::second_moment);
    }

    #[test]
    fn the_clipped_phase_scatters_all_but_its_forward_peak() {
        // ∫ min(p, p_c) dω = 1 − f, by Simpson's rule on a grid fine enough for the clip's kink
        // (10⁻⁵), and the clipped phase is the phase itself from 90° on.
        let phases = [
            PhaseFunction::HenyeyGreenstein { g: Spectrum::new(0.63, 0.7, 0.8) },
            PhaseFunction::CornetteShanks { g: Spectrum::new(0.5, 0.76, 0.85) },
        ];
        for phase in phases {
            let (f, clip) = (phase.forward_peak(), phase.forward_peak_clip());
            for c in 0..3 {
                let kept = simpson(|mu| 2.0 * PI * clip_forward_peak(phase.evaluate(mu), clip, mu)[c], 20_000);
                assert!((kept - (1.0 - f[c])).abs() < 1e-4, "{phase:?} channel {c}: kept {kept}, f {}", f[c]);
                assert!(phase.evaluate(0.0)[c] < clip[c], "{phase:?} channel {c}: clipped at 90°");
            }
        }
        assert_eq!(PhaseFunction::Rayleigh.forward_peak(), Spectrum::ZERO);
        // A phase that leans backward has no forward peak to keep in the beam.
        let backward = PhaseFunction::HenyeyGreenstein { g: Spectrum::new(-0.5, 0.0, 0.5) };
        assert_eq!(backward.forward_peak(), Spectrum::new(0.0, 0.0, 0.25));
        assert_eq!(PhaseFunction::Rayleigh.forward_peak_clip(), Spectrum::splat(f64::INFINITY));
    }

    #[test]
    fn mie_peak_is_forward() {
        // ω_view · ω_sun = 1 looks at the sun: the HG peak must be there for g > 0.
        assert!(henyey_greenstein_phase(0.8, 1.0) > 100.0 * henyey_greenstein_phase(0.8, -1.0));
    }
}
