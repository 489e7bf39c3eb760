//! An atmosphere: a spherical shell of constituents (writeup §3; Bruneton 2017's
//! `AtmosphereParameters`).
//!
//! Each constituent has a density profile, sea-level scattering and absorption coefficients per
//! channel and a phase function. The writeup's user controls are kept: a constituent's
//! `strength` scales its scattering coefficients (the "Rayleigh strength" and "Mie strength"),
//! and its `scattering` spectrum is the "scattering colour".

use crate::density::DensityProfile;
use crate::phase::PhaseFunction;
use crate::units::{Length, Number, ScatteringSpectrum, Spectrum};
use crate::Error;
use serde::{Deserialize, Serialize};

/// One scattering and/or absorbing species: air molecules, aerosols, ozone, dust.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Constituent {
    /// A label for messages and the viewer (`rayleigh`, `mie`, `ozone`, …).
    pub name: String,
    pub density: DensityProfile,
    /// Scattering coefficient σ_s at relative density 1, per channel (the writeup's scattering
    /// colour). units: m⁻¹. domain: ≥ 0.
    #[serde(default)]
    pub scattering: ScatteringSpectrum,
    /// Absorption coefficient σ_a at relative density 1, per channel. units: m⁻¹. domain: ≥ 0.
    #[serde(default)]
    pub absorption: ScatteringSpectrum,
    #[serde(default = "default_phase")]
    pub phase: PhaseFunction,
    /// The writeup's user strength: multiplies `scattering`. units: 1. domain: ≥ 0.
    #[serde(default = "one")]
    pub strength: Number,
    /// How the coefficients vary with wavelength, for spectral rendering (`spectrum.rs`). The
    /// three channel values above are used otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spectral: Option<crate::spectrum::SpectralModel>,
    /// The amount of this constituent as a vertical optical depth of its extinction at 550 nm
    /// (the aerosol optical depth of sun photometers and satellites): loading the scene scales
    /// `scattering`, `absorption` and the spectral model by one factor to reach it, so the
    /// single-scattering albedo, the phase function and the spectral law (an Ångström exponent)
    /// stay as given, and `strength` still multiplies the scattering on top. Converted once at
    /// the boundary (`Scene::from_value`), after which it is `None` and the coefficients carry
    /// the amount. units: 1. domain: [0, 100].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub optical_depth_550nm: Option<Number>,
}

/// The wavelength of `Constituent::optical_depth_550nm`. units: nm.
pub const OPTICAL_DEPTH_WAVELENGTH_NM: f64 = 550.0;
/// The largest `optical_depth_550nm`: beyond the densest Martian dust storms (τ ≈ 10).
pub const MAX_OPTICAL_DEPTH: f64 = 100.0;

impl Constituent {
    /// Whether this is an aerosol: a forward-peaked phase function (Earth's haze, Mars' dust).
    /// `--aerosol-optical-depth` and the viewer's aerosol control act on the first of these.
    pub fn is_aerosol(&self) -> bool {
        matches!(self.phase, PhaseFunction::HenyeyGreenstein { .. } | PhaseFunction::CornetteShanks { .. })
    }

    /// Extinction σ_s + σ_a at relative density 1 at `lambda_nm`, at strength 1: from the
    /// spectral model where there is one (what spectral rendering uses), else from the channels
    /// at `channels_nm`, interpolated as a power law (log σ linear in log λ) between the two
    /// nearest channels. units: m⁻¹.
    pub fn extinction_at(&self, lambda_nm: f64, channels_nm: [f64; 3]) -> f64 {
        if let Some(model) = &self.spectral {
            let (s, a) = model.coefficients(lambda_nm);
            return s + a;
        }
        let sigma = (self.scattering + self.absorption).to_array();
        if let Some(c) = channels_nm.iter().position(|&l| l == lambda_nm) {
            return sigma[c];
        }
        let mut order = [0usize, 1, 2];
        order.sort_by(|&a, &b| (channels_nm[a] - lambda_nm).abs().total_cmp(&(channels_nm[b] - lambda_nm).abs()));
        let (i, j) = (order[0], order[1]);
        if channels_nm[i] == channels_nm[j] || sigma[i] <= 0.0 || sigma[j] <= 0.0 {
            return sigma[i];
        }
        let t = (lambda_nm / channels_nm[i]).ln() / (channels_nm[j] / channels_nm[i]).ln();
        sigma[i] * (sigma[j] / sigma[i]).powf(t)
    }

    /// Vertical optical depth τ(550 nm) of this constituent's extinction through a shell of
    /// `thickness`, at strength 1.
    pub fn optical_depth_550nm(&self, thickness: Length, channels_nm: [f64; 3]) -> Number {
        self.extinction_at(OPTICAL_DEPTH_WAVELENGTH_NM, channels_nm) * self.density.vertical_column(thickness)
    }

    /// Multiply the amount of this constituent by `k`: every coefficient, channel and spectral.
    pub fn scale_amount(&mut self, k: Number) {
        self.scattering *= k;
        self.absorption *= k;
        match &mut self.spectral {
            Some(crate::spectrum::SpectralModel::PowerLaw { scattering, absorption, .. }) => {
                *scattering *= k;
                *absorption *= k;
            }
            Some(crate::spectrum::SpectralModel::Ozone { number_density_m3 }) => *number_density_m3 *= k,
            None => {}
        }
    }

    /// Scale the amount so that `optical_depth_550nm(thickness)` is `tau`. `field` names this
    /// constituent in errors (`tau` out of range, or nothing at 550 nm to scale).
    pub fn set_optical_depth_550nm(
        &mut self,
        tau: Number,
        thickness: Length,
        channels_nm: [f64; 3],
        field: &str,
    ) -> Result<(), Error> {
        if !(0.0..=MAX_OPTICAL_DEPTH).contains(&tau) {
            return Err(Error::invalid(
                format!("{field}.optical_depth_550nm"),
                tau,
                format!("an optical depth in [0, {MAX_OPTICAL_DEPTH}]"),
            ));
        }
        // A bad profile is reported as itself rather than as an optical depth it cannot give.
        self.density.validate(&format!("{field}.density"))?;
        let k = self.optical_depth_scale(tau, thickness, channels_nm).ok_or_else(|| nothing_to_scale(field, tau))?;
        self.scale_amount(k);
        Ok(())
    }

    /// The factor that takes this constituent to optical depth `tau`, or `None` where no factor
    /// can: `tau` out of range, a shell or profile that is not valid, or no extinction at 550 nm.
    fn optical_depth_scale(&self, tau: Number, thickness: Length, channels_nm: [f64; 3]) -> Option<Number> {
        if !((0.0..=MAX_OPTICAL_DEPTH).contains(&tau) && thickness > 0.0 && thickness.is_finite())
            || self.density.validate("").is_err()
        {
            return None;
        }
        let current = self.optical_depth_550nm(thickness, channels_nm);
        (current > 0.0 && current.is_finite()).then(|| tau / current)
    }
}

/// The error of an optical depth given to a constituent that has nothing at 550 nm to scale.
fn nothing_to_scale(field: &str, tau: Number) -> Error {
    Error::invalid(
        format!("{field}.optical_depth_550nm"),
        tau,
        format!("a constituent with extinction at {OPTICAL_DEPTH_WAVELENGTH_NM} nm to scale"),
    )
}

fn default_phase() -> PhaseFunction {
    PhaseFunction::Isotropic
}
fn one() -> f64 {
    1.0
}

/// Refraction by the air (`refraction.rs`): a refractivity that follows the density.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Refraction {
    /// Refractivity N₀ = n − 1 of the air at the ground, at one wavelength for every channel
    /// (dispersion, 1–2 % across the visible, is left out). units: 1. domain: [0, H/(R − H)):
    /// a steeper refractivity would bend grazing rays round the planet for good (ducting).
    /// Earth: 2.82e-4, dry air at 550 nm, 10 °C and 1010 hPa (Ciddor 1996), the conditions of
    /// Bennett's (1982) refraction formula; it gives 34′ of refraction at the horizon.
    pub refractivity_at_ground: Number,
    /// Scale height of the refractivity, that of the air's density. units: m. domain: > 0.
    pub scale_height_m: Length,
}

/// The empirically tuned coefficients of `approximate_multiple_scattering` (writeup
/// Algorithm 3). Defaults documented on each field.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ApproximateMultipleScattering {
    /// Below this σ_s (m⁻¹, channel mean) the step scatters too little: no glow. Default 1e-9.
    pub min_scattering: f64,
    /// Below this sun transmittance (channel mean) no light is left to redistribute. Default 1e-4.
    pub min_light_transmittance: f64,
    /// Overall gain of the ambient term (see `approximate_multiple_scattering`). Default 1.6:
    /// tuned on the reference atmosphere at sun zenith 30°, where it puts the zenith radiance at
    /// 440 nm within a few percent of Hillaire's LUT method.
    pub gain: f64,
    /// Exponent of the height weight (1 − h)^p that favours the lower atmosphere. Default 2.
    pub height_exponent: f64,
    /// How much the term is tinted toward the transmitted sunlight's colour (0 = grey, 1 = the
    /// transmitted colour). Default 1.
    pub light_tint: f64,
}

impl Default for ApproximateMultipleScattering {
    fn default() -> Self {
        Self { min_scattering: 1e-9, min_light_transmittance: 1e-4, gain: 1.6, height_exponent: 2.0, light_tint: 1.0 }
    }
}

/// A planet's atmosphere: the shell between `bottom_radius` and `top_radius`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Atmosphere {
    /// Planet radius R_p. units: m. domain: > 0. (Filled from the body's radius.)
    #[serde(skip)]
    pub bottom_radius: Length,
    /// Outer radius R_a of the shell. units: m. domain: > bottom_radius.
    #[serde(rename = "top_radius_m")]
    pub top_radius: Length,
    pub constituents: Vec<Constituent>,
    /// The refracted-light approximation; `None` turns it off (straight rays only).
    #[serde(default)]
    pub refraction: Option<Refraction>,
    /// The refraction traced through this atmosphere, built on first use.
    #[serde(skip)]
    pub refraction_table: crate::refraction::RefractionCache,
    #[serde(default)]
    pub approximate_multiple_scattering: ApproximateMultipleScattering,
    /// The upper atmosphere's own light (`airglow.rs`); none by default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub airglow: Option<crate::airglow::Airglow>,
}

/// Optical properties at one point of the shell.
#[derive(Clone, Copy, Debug, Default)]
pub struct MediumSample {
    /// Total scattering coefficient. units: m⁻¹.
    pub sigma_s: ScatteringSpectrum,
    /// Extinction coefficient σ_t = σ_s + σ_a. units: m⁻¹.
    pub sigma_t: ScatteringSpectrum,
    /// Σ_c σ_s,c · P_c(ν) for the phase values given. units: m⁻¹ sr⁻¹.
    pub sigma_s_phase: Spectrum,
    /// Σ_c σ_s,c ḡ_c, ḡ the phase function's mean cosine (`PhaseFunction::mean_cosine`): how
    /// much of a vertical dipole in the light around the point its scattering passes on
    /// (`multiple_scattering`). units: m⁻¹.
    pub sigma_s_mean_cosine: ScatteringSpectrum,
    /// Σ_c σ_s,c λ₂,c over the phase functions that pass on the quadrupole of the light
    /// around the point (`PhaseFunction::quadrupole_transfer`: Rayleigh's). units: m⁻¹.
    pub sigma_s_quadrupole: ScatteringSpectrum,
}

impl Atmosphere {
    /// The refraction traced through this atmosphere (`refraction.rs`), built on first use;
    /// `None` without refraction.
    pub fn refraction_table(&self) -> Option<&crate::refraction::RefractionTable> {
        self.refraction.as_ref()?;
        self.refraction_table.get_or_build(self)
    }

    /// R_a − R_p. units: m.
    pub fn thickness(&self) -> Length {
        self.top_radius - self.bottom_radius
    }

    /// The aerosol (`Constituent::is_aerosol`): the first forward-scattering constituent.
    pub fn aerosol_index(&self) -> Option<usize> {
        self.constituents.iter().position(Constituent::is_aerosol)
    }

    /// Turn every `optical_depth_550nm` into coefficients (`Constituent::set_optical_depth_550nm`)
    /// and clear it. One that cannot be reached (a bad value, shell or profile, nothing at
    /// 550 nm) is left for `validate`, which reports the shell or profile first.
    pub fn apply_optical_depths(&mut self, channels_nm: [f64; 3]) {
        let thickness = self.thickness();
        for c in &mut self.constituents {
            if let Some(k) = c.optical_depth_550nm.and_then(|tau| c.optical_depth_scale(tau, thickness, channels_nm)) {
                c.scale_amount(k);
                c.optical_depth_550nm = None;
            }
        }
    }

    /// Effective σ_s of constituent `c` at relative density 1 (strength applied). units: m⁻¹.
    #[inline]
    pub fn constituent_scattering(c: &Constituent) -> ScatteringSpectrum {
        c.scattering * c.strength
    }

    /// Extinction coefficient σ_t at `altitude`. units: m⁻¹.
    #[inline]
    pub fn extinction(&self, altitude: Length) -> ScatteringSpectrum {
        let thickness = self.thickness();
        let mut sigma_t = Spectrum::ZERO;
        for c in &self.constituents {
            let rho = c.density.density(altitude, thickness);
            if rho > 0.0 {
                sigma_t += (Self::constituent_scattering(c) + c.absorption) * rho;
            }
        }
        sigma_t
    }

    /// σ_s, σ_t and Σ σ_s,c P_c at `altitude`, given each constituent's phase value for this
    /// ray (`phase_values[c]`, computed once per ray since ν is constant along it).
    #[inline]
    pub fn sample(&self, altitude: Length, phase_values: &[Spectrum]) -> MediumSample {
        let thickness = self.thickness();
        let mut s = MediumSample::default();
        for (c, p) in self.constituents.iter().zip(phase_values) {
            let rho = c.density.density(altitude, thickness);
            if rho > 0.0 {
                let sigma_s = Self::constituent_scattering(c) * rho;
                s.sigma_s += sigma_s;
                s.sigma_t += sigma_s + c.absorption * rho;
                s.sigma_s_phase += sigma_s * *p;
                s.sigma_s_mean_cosine += sigma_s * c.phase.mean_cosine();
                s.sigma_s_quadrupole += sigma_s * c.phase.quadrupole_transfer();
            }
        }
        s
    }

    /// The atmosphere the sun's beam crosses when it carries its forward peaks
    /// (`PhaseFunction::forward_peak`): each constituent's scattering less its peak's share f,
    /// σ_t′ = σ_t − f σ_s, since light scattered into the peak goes on with the beam. The
    /// peaks' share of a path's optical depth, (τ − τ′)/τ, is `AtmosphereTables::peak_share`.
    pub fn with_forward_peaks_in_the_beam(&self) -> Atmosphere {
        let mut beam = self.clone();
        for c in &mut beam.constituents {
            c.scattering *= Spectrum::ONE - c.phase.forward_peak();
        }
        beam
    }

    /// Whether any constituent has a forward peak (`PhaseFunction::forward_peak`).
    pub fn has_forward_peak(&self) -> bool {
        self.constituents.iter().any(|c| c.phase.forward_peak().max_element() > 0.0)
    }

    /// Vertical scattering optical depth of the whole shell, τ_s = Σ_c β_c ∫ρ_c dh, in closed
    /// form per channel.
    pub fn vertical_scattering_optical_depth(&self) -> Spectrum {
        let thickness = self.thickness();
        self.constituents.iter().map(|c| Self::constituent_scattering(c) * c.density.vertical_column(thickness)).sum()
    }

    /// The σ_s-weighted mean altitude of scattering, ∫ z σ̄_s(z) dz / ∫ σ̄_s(z) dz over the shell
    /// (σ̄_s the channels' mean): H for an exponential profile of scale height H. It sets the
    /// reach of the light a point scatters a second time (`bodies::ShadowSpread`). units: m.
    pub fn mean_scattering_height(&self) -> Length {
        let thickness = self.thickness();
        // x: the moment ∫ z σ̄_s dz, y: the column ∫ σ̄_s dz, by one quadrature (the renderer
        // uploads this with every frame's uniforms).
        let integrals =
            crate::transmittance::integrate_dense_at_start(0.0, thickness, MEAN_HEIGHT_SEGMENTS, &mut |z| {
                let sigma_s: f64 = self
                    .constituents
                    .iter()
                    .map(|c| Self::constituent_scattering(c).element_sum() / 3.0 * c.density.density(z, thickness))
                    .sum();
                Spectrum::new(z * sigma_s, sigma_s, 0.0)
            });
        if integrals.y > 0.0 {
            integrals.x / integrals.y
        } else {
            0.0
        }
    }

    /// Each constituent's phase function at ν = cos θ.
    pub fn phase_values(&self, nu: Number) -> Vec<Spectrum> {
        self.constituents.iter().map(|c| c.phase.evaluate(nu)).collect()
    }

    /// Check every field; `field` is the dotted path of this atmosphere in the scene.
    pub fn validate(&self, field: &str) -> Result<(), Error> {
        if !(self.bottom_radius > 0.0 && self.bottom_radius.is_finite()) {
            return Err(Error::invalid(format!("{field}.radius_m"), self.bottom_radius, "a positive number of metres"));
        }
        if !(self.top_radius > self.bottom_radius && self.top_radius <= crate::scene::MAX_DISTANCE_M) {
            return Err(Error::invalid(
                format!("{field}.top_radius_m"),
                self.top_radius,
                format!(
                    "a radius above the planet's radius {} m, at most {:e} m",
                    self.bottom_radius,
                    crate::scene::MAX_DISTANCE_M
                ),
            ));
        }
        if let Some(glow) = &self.airglow {
            glow.validate(&format!("{field}.airglow"))?;
            if glow.top_m > self.thickness() {
                return Err(Error::invalid(
                    format!("{field}.airglow.top_m"),
                    glow.top_m,
                    format!("a height inside the shell, at most its thickness {} m", self.thickness()),
                ));
            }
        }
        let max = crate::multiple_scattering::MAX_CONSTITUENTS;
        if self.constituents.len() > max {
            return Err(Error::invalid(
                format!("{field}.constituents"),
                format!("{} entries", self.constituents.len()),
                format!("at most {max} constituents"),
            ));
        }
        for (i, c) in self.constituents.iter().enumerate() {
            let f = format!("{field}.constituents[{i}]");
            c.density.validate(&format!("{f}.density"))?;
            for (name, v) in [("scattering", c.scattering), ("absorption", c.absorption)] {
                for x in v.to_array() {
                    if !(x >= 0.0 && x.is_finite()) {
                        return Err(Error::invalid(format!("{f}.{name}"), x, "a coefficient ≥ 0 in m⁻¹"));
                    }
                }
            }
            if !(c.strength >= 0.0 && c.strength.is_finite()) {
                return Err(Error::invalid(format!("{f}.strength"), c.strength, "a strength ≥ 0"));
            }
            if let Some(g) = c.phase.asymmetry() {
                for x in g.to_array() {
                    if !(x > -1.0 && x < 1.0) {
                        return Err(Error::invalid(format!("{f}.phase.g"), x, "g in (−1, 1)"));
                    }
                }
            }
            // `Scene::from_value` converts every optical depth it can reach: one left over is
            // out of range or has nothing to scale.
            if let Some(tau) = c.optical_depth_550nm {
                if !(0.0..=MAX_OPTICAL_DEPTH).contains(&tau) {
                    return Err(Error::invalid(
                        format!("{f}.optical_depth_550nm"),
                        tau,
                        format!("an optical depth in [0, {MAX_OPTICAL_DEPTH}]"),
                    ));
                }
                return Err(nothing_to_scale(&f, tau));
            }
        }
        if let Some(r) = &self.refraction {
            crate::scene::check_length(&format!("{field}.refraction.scale_height_m"), r.scale_height_m, false)?;
            // k = dρ/dr = 1 + N (1 − r/H) > 0 at the ground, else rays are trapped (refraction.rs).
            let ducting = r.scale_height_m / (self.bottom_radius - r.scale_height_m).max(0.0);
            if !(r.refractivity_at_ground >= 0.0 && r.refractivity_at_ground < ducting) {
                return Err(Error::invalid(
                    format!("{field}.refraction.refractivity_at_ground"),
                    r.refractivity_at_ground,
                    format!("a refractivity n − 1 in [0, {ducting:.3e}) (H/(R − H): beyond it rays are trapped)"),
                ));
            }
        }
        let m = &self.approximate_multiple_scattering;
        let f = format!("{field}.approximate_multiple_scattering");
        for (name, v) in [
            ("min_scattering", m.min_scattering),
            ("min_light_transmittance", m.min_light_transmittance),
            ("gain", m.gain),
            ("height_exponent", m.height_exponent),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(Error::invalid(format!("{f}.{name}"), v, "a finite number ≥ 0"));
            }
        }
        // A tint outside [0, 1] extrapolates past the transmitted colour, to negative light.
        if !(0.0..=1.0).contains(&m.light_tint) {
            return Err(Error::invalid(format!("{f}.light_tint"), m.light_tint, "a weight in [0, 1]"));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectrum::SpectralModel;

    const CHANNELS: [f64; 3] = [680.0, 550.0, 440.0];

    /// An aerosol of the CDISORT atmosphere's kind, with an Ångström law of exponent 1.3.
    fn aerosol() -> Constituent {
        let f = |l: f64| (l / 550.0f64).powf(-1.3);
        let shape = Spectrum::new(f(680.0), 1.0, f(440.0));
        Constituent {
            name: "mie".into(),
            density: DensityProfile::Exponential { scale_height_m: 1200.0 },
            scattering: shape * 3.996e-6,
            absorption: shape * 0.444e-6,
            phase: PhaseFunction::HenyeyGreenstein { g: Spectrum::splat(0.7) },
            strength: 2.0,
            spectral: Some(SpectralModel::PowerLaw {
                reference_nm: 550.0,
                scattering: 3.996e-6,
                absorption: 0.444e-6,
                exponent: 1.3,
            }),
            optical_depth_550nm: None,
        }
    }

    #[test]
    fn optical_depth_sets_the_amount_and_keeps_albedo_phase_and_spectral_law() {
        let thickness = 100e3;
        let before = aerosol();
        // τ = σ_t H (1 − e^(−T/H)) in closed form, to 1e-12.
        let tau0 = 4.44e-6 * 1200.0 * (1.0 - (-thickness / 1200.0f64).exp());
        assert!((before.optical_depth_550nm(thickness, CHANNELS) / tau0 - 1.0).abs() < 1e-12);
        let mut after = before.clone();
        after.set_optical_depth_550nm(0.1, thickness, CHANNELS, "c").unwrap();
        assert!((after.optical_depth_550nm(thickness, CHANNELS) - 0.1).abs() < 1e-15);
        let ssa = |c: &Constituent| c.scattering / (c.scattering + c.absorption);
        for k in 0..3 {
            assert!((ssa(&after)[k] - ssa(&before)[k]).abs() < 1e-15, "single-scattering albedo, channel {k}");
        }
        assert_eq!(after.phase, before.phase);
        assert_eq!(after.strength, before.strength, "the strength still multiplies on top");
        let (m0, m1) = (before.spectral.as_ref().unwrap(), after.spectral.as_ref().unwrap());
        // The Ångström exponent: τ(440)/τ(680) is unchanged.
        let ratio = |m: &SpectralModel| m.coefficients(440.0).0 / m.coefficients(680.0).0;
        assert!((ratio(m1) / ratio(m0) - 1.0).abs() < 1e-12);
        assert!((m1.coefficients(550.0).0 / m0.coefficients(550.0).0 - 0.1 / tau0).abs() < 1e-9);
    }

    #[test]
    fn channel_extinction_at_550_nm_follows_a_power_law_between_channels() {
        // Without a spectral model and without a 550 nm channel, the channels are interpolated
        // as the power law they are.
        let mut c = aerosol();
        c.spectral = None;
        let f = |l: f64| (l / 550.0f64).powf(-1.3) * 4.44e-6;
        let channels = [700.0, 600.0, 450.0];
        c.scattering = Spectrum::new(f(700.0), f(600.0), f(450.0)) * 0.9;
        c.absorption = Spectrum::new(f(700.0), f(600.0), f(450.0)) * 0.1;
        assert!((c.extinction_at(550.0, channels) / 4.44e-6 - 1.0).abs() < 1e-12);
        assert!((c.extinction_at(500.0, channels) / f(500.0) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn optical_depth_errors_name_the_field_and_the_range() {
        let mut c = aerosol();
        let e = c.set_optical_depth_550nm(-1.0, 100e3, CHANNELS, "bodies[0].atmosphere.constituents[1]").unwrap_err();
        let text = e.to_string();
        assert!(text.contains("constituents[1].optical_depth_550nm") && text.contains("[0, 100]"), "{text}");
        c.scattering = Spectrum::ZERO;
        c.absorption = Spectrum::ZERO;
        c.spectral = None;
        let e = c.set_optical_depth_550nm(0.2, 100e3, CHANNELS, "x").unwrap_err().to_string();
        assert!(e.contains("x.optical_depth_550nm") && e.contains("extinction at 550 nm"), "{e}");
    }

    #[test]
    fn a_scene_file_converts_optical_depth_once_at_load() {
        let mut doc = crate::presets::document("earth-reference").unwrap();
        crate::scene::apply_override(&mut doc, "bodies[0].atmosphere.constituents[1].optical_depth_550nm=0.25")
            .unwrap();
        let scene = crate::Scene::from_value(doc, "test").unwrap();
        let a = scene.bodies[0].atmosphere.as_ref().unwrap();
        let c = &a.constituents[1];
        assert_eq!(c.optical_depth_550nm, None, "converted into coefficients");
        assert!((c.optical_depth_550nm(a.thickness(), scene.wavelengths_nm) - 0.25).abs() < 1e-12);
        // Written out and read back, the scene is the same.
        let again = crate::Scene::from_toml(&toml::to_string(&scene).unwrap(), "again").unwrap();
        assert_eq!(again, scene);
    }
}

/// Gauss–Legendre segments of `mean_scattering_height`, crowded toward the ground: within 10⁻⁴
/// of H for exponential profiles from a 1.2 km aerosol to 8 km air in a 100 km shell.
const MEAN_HEIGHT_SEGMENTS: usize = 16;

/// Atmospheres for the unit tests of the modules that integrate through one.
#[cfg(test)]
pub(crate) mod test_support {
    use super::{Atmosphere, Constituent};
    use crate::density::DensityProfile;
    use crate::phase::PhaseFunction;
    use crate::units::{Spectrum, KM};

    /// Earth's shell (6360–6460 km) holding one exponential constituent of scale height `h`,
    /// σ_s `beta` and σ_a `alpha` at the ground, with `phase`.
    pub fn exponential(h: f64, beta: f64, alpha: f64, phase: PhaseFunction) -> Atmosphere {
        Atmosphere {
            bottom_radius: 6360.0 * KM,
            top_radius: 6460.0 * KM,
            constituents: vec![Constituent {
                name: "air".into(),
                density: DensityProfile::Exponential { scale_height_m: h },
                scattering: Spectrum::splat(beta),
                absorption: Spectrum::splat(alpha),
                phase,
                strength: 1.0,
                spectral: None,
                optical_depth_550nm: None,
            }],
            refraction: None,
            refraction_table: Default::default(),
            approximate_multiple_scattering: Default::default(),
            airglow: None,
        }
    }
}
