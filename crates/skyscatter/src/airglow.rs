//! Airglow: the upper atmosphere's own light, which sets how dark a dark site's night is.
//!
//! Oxygen, sodium and hydroxyl recombine at night in the mesopause, 85–100 km up, and glow:
//! the green O(¹S) line at 557.7 nm, the sodium D lines at 589 nm and a pseudo-continuum of many
//! faint bands (Roach & Gordon 1973, *The Light of the Night Sky*, ch. 5; Leinert et al. 1998,
//! *A&AS* 127, 1, §9). Intensities are given as a column seen at the zenith, in rayleighs:
//! 1 R is 10¹⁰/(4π) photons s⁻¹ m⁻² sr⁻¹ (Hunten, Roach & Chamberlain 1956).
//!
//! The layer is a tent in height (`DensityProfile::Tent`'s shape), normalised so that its
//! column is the zenith intensity. A view ray gathers ∫ η(h(s)) T(s) ds with η = L_z ρ(h) / ∫ρ:
//! the layer's slant path makes the sky brighter toward the horizon by the van Rhijn factor
//! (`van_rhijn_factor`, the thin-layer limit) and the air below dims it, both by the same march
//! as the scattered light (`Context::in_scattering`). The ray's path through the layer is
//! integrated exactly per march step (`Airglow::path_emission`): the tent is linear in r, so
//! Gauss–Legendre between the points where the ray crosses its bottom, peak and top radii is
//! exact to 10⁻⁸, whatever the step, which at the horizon is longer than the layer. What it
//! leaves out: the air's scattering of the airglow (a few per cent at the zenith, more near the
//! horizon) and the red O(¹D) line at 630 nm, which glows at 250 km, above the shell.

use crate::units::{Direction, Length, Position, Spectrum};
use crate::Error;
use serde::{Deserialize, Serialize};

/// Photons per second per square metre per steradian in one rayleigh of a column's emission.
pub const RAYLEIGH_PHOTON_RADIANCE: f64 = 1e10 / (4.0 * std::f64::consts::PI);
/// Planck's constant times the speed of light. units: J nm.
const HC_J_NM: f64 = 6.626_070_15e-34 * 299_792_458.0 * 1e9;

/// One emission line.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AirglowLine {
    /// units: nm. domain: [360, 830].
    pub wavelength_nm: f64,
    /// The column seen at the zenith above the air. units: R. domain: ≥ 0.
    pub zenith_rayleigh: f64,
}

/// The emitting layer of an atmosphere.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Airglow {
    /// The tent's bottom, peak and top heights. units: m.
    pub bottom_m: Length,
    pub peak_m: Length,
    pub top_m: Length,
    #[serde(default)]
    pub lines: Vec<AirglowLine>,
    /// The pseudo-continuum, flat in photons per nm over the visible. units: R nm⁻¹. domain: ≥ 0.
    #[serde(default)]
    pub continuum_rayleigh_per_nm: f64,
    /// The layer's radiance at the zenith above the air per channel, resolved from the lines and
    /// the continuum for the scene's channels (`resolve`). units: W m⁻² sr⁻¹ nm⁻¹.
    #[serde(skip)]
    pub zenith_radiance: Spectrum,
}

/// The energy radiance of `rayleigh` rayleighs of photons at `wavelength_nm`. units: W m⁻² sr⁻¹
/// (per nm where `rayleigh` is per nm).
pub fn rayleigh_radiance(rayleigh: f64, wavelength_nm: f64) -> f64 {
    rayleigh * RAYLEIGH_PHOTON_RADIANCE * HC_J_NM / wavelength_nm
}

/// The van Rhijn factor: how much longer than the vertical a line of sight from radius `r` at
/// zenith angle `z` crosses a thin layer at radius `r_layer` > r, 1/√(1 − (r/r_layer)² sin² z).
pub fn van_rhijn_factor(r: Length, r_layer: Length, z: f64) -> f64 {
    let s = r / r_layer * z.sin();
    1.0 / (1.0 - s * s).sqrt()
}

/// The bands each channel stands for in a three-channel picture: the visible range split at
/// the midpoints between the channels' wavelengths, outer edges at its ends.
pub fn channel_bands(channels_nm: [f64; 3]) -> [(f64, f64); 3] {
    use crate::spectrum::{MAX_WAVELENGTH_NM, MIN_WAVELENGTH_NM};
    std::array::from_fn(|c| {
        let l = channels_nm[c];
        let below = channels_nm.iter().copied().filter(|&x| x < l).fold(MIN_WAVELENGTH_NM, |a, x| a.max(0.5 * (x + l)));
        let above = channels_nm.iter().copied().filter(|&x| x > l).fold(MAX_WAVELENGTH_NM, |a, x| a.min(0.5 * (x + l)));
        (below, above)
    })
}

impl Airglow {
    /// The layer's zenith spectral radiance averaged over the band [lo, hi]: the continuum's at
    /// the band's centre and each line inside the band spread over it; at one wavelength
    /// (lo = hi) the continuum alone. units: W m⁻² sr⁻¹ nm⁻¹.
    pub fn band_radiance(&self, lo_nm: f64, hi_nm: f64) -> f64 {
        let centre = 0.5 * (lo_nm + hi_nm);
        let width = hi_nm - lo_nm;
        let continuum = rayleigh_radiance(self.continuum_rayleigh_per_nm, centre);
        if width <= 0.0 {
            return continuum;
        }
        let lines: f64 = self
            .lines
            .iter()
            .filter(|l| l.wavelength_nm >= lo_nm && l.wavelength_nm < hi_nm)
            .map(|l| rayleigh_radiance(l.zenith_rayleigh, l.wavelength_nm))
            .sum();
        continuum + lines / width
    }

    /// Fill `zenith_radiance` for channels standing for the bands `bands_nm`.
    pub fn resolve(&mut self, bands_nm: [(f64, f64); 3]) {
        self.zenith_radiance = Spectrum::from_array(bands_nm.map(|(lo, hi)| self.band_radiance(lo, hi)));
    }

    /// ∫ρ over height: the tent's column, for normalising. units: m.
    fn column(&self) -> Length {
        0.5 * (self.top_m - self.bottom_m)
    }

    /// The layer's relative emission at height `h` (the tent, peak 1).
    fn shape(&self, h: Length) -> f64 {
        if h <= self.bottom_m || h >= self.top_m {
            0.0
        } else if h < self.peak_m {
            (h - self.bottom_m) / (self.peak_m - self.bottom_m)
        } else {
            (self.top_m - h) / (self.top_m - self.peak_m)
        }
    }

    /// ∫ η ds over [t0, t1] along the ray x + s ω (x relative to the planet's centre, radius
    /// `bottom_radius` at the ground) without the air's extinction: the light the layer puts on
    /// that piece of the ray. units: W m⁻² sr⁻¹ nm⁻¹ per channel.
    pub fn path_emission(&self, bottom_radius: Length, x: Position, omega: Direction, t0: f64, t1: f64) -> Spectrum {
        let b = x.dot(omega);
        let c2 = x.length_squared() - b * b;
        let radius_at = |s: f64| (c2 + (s + b) * (s + b)).max(0.0).sqrt();
        let (r_lo, r_hi) = (bottom_radius + self.bottom_m, bottom_radius + self.top_m);
        // Quick rejection: the segment's radii span [min, max] of its ends and its lowest point.
        let s_ca = (-b).clamp(t0, t1);
        let (r0, r1, r_ca) = (radius_at(t0), radius_at(t1), radius_at(s_ca));
        if r0.min(r1).min(r_ca) >= r_hi || r0.max(r1) <= r_lo || t1 <= t0 {
            return Spectrum::ZERO;
        }
        // Where r(s) crosses the tent's bottom, peak and top: s = −b ± √(R² − c²).
        let mut breaks = vec![t0, t1, s_ca];
        for h in [self.bottom_m, self.peak_m, self.top_m] {
            let big_r = bottom_radius + h;
            let d = big_r * big_r - c2;
            if d > 0.0 {
                for s in [-b - d.sqrt(), -b + d.sqrt()] {
                    if s > t0 && s < t1 {
                        breaks.push(s);
                    }
                }
            }
        }
        breaks.sort_by(f64::total_cmp);
        let mut column = 0.0;
        for w in breaks.windows(2) {
            let (a, e) = (w[0], w[1]);
            if e <= a {
                continue;
            }
            let (mid, half) = (0.5 * (a + e), 0.5 * (e - a));
            for (node, weight) in crate::transmittance::GAUSS_LEGENDRE_4 {
                column += weight * half * self.shape(radius_at(mid + half * node) - bottom_radius);
            }
        }
        self.zenith_radiance * (column / self.column())
    }

    /// Check the layer and its lines; `field` names it in errors.
    pub fn validate(&self, field: &str) -> Result<(), Error> {
        let finite = [self.bottom_m, self.peak_m, self.top_m].iter().all(|h| h.is_finite());
        if !(finite && 0.0 <= self.bottom_m && self.bottom_m < self.peak_m && self.peak_m < self.top_m) {
            return Err(Error::invalid(
                format!("{field}.bottom_m, peak_m, top_m"),
                format!("{}, {}, {}", self.bottom_m, self.peak_m, self.top_m),
                "heights 0 ≤ bottom < peak < top in metres",
            ));
        }
        if !(self.continuum_rayleigh_per_nm >= 0.0 && self.continuum_rayleigh_per_nm < 1e6) {
            return Err(Error::invalid(
                format!("{field}.continuum_rayleigh_per_nm"),
                self.continuum_rayleigh_per_nm,
                "an intensity in [0, 10⁶) R nm⁻¹",
            ));
        }
        for (i, l) in self.lines.iter().enumerate() {
            if !(360.0..=830.0).contains(&l.wavelength_nm) {
                return Err(Error::invalid(
                    format!("{field}.lines[{i}].wavelength_nm"),
                    l.wavelength_nm,
                    "a wavelength in [360, 830] nm",
                ));
            }
            if !(l.zenith_rayleigh >= 0.0 && l.zenith_rayleigh < 1e9) {
                return Err(Error::invalid(
                    format!("{field}.lines[{i}].zenith_rayleigh"),
                    l.zenith_rayleigh,
                    "an intensity in [0, 10⁹) R",
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::KM;

    fn layer() -> Airglow {
        let mut a = Airglow {
            bottom_m: 84e3,
            peak_m: 92e3,
            top_m: 100e3,
            lines: vec![AirglowLine { wavelength_nm: 557.7, zenith_rayleigh: 250.0 }],
            continuum_rayleigh_per_nm: 0.0,
            zenith_radiance: Spectrum::ZERO,
        };
        a.resolve(channel_bands([680.0, 550.0, 440.0]));
        a
    }

    #[test]
    fn a_rayleigh_is_its_photons() {
        // 250 R of the green line: 250 · 10¹⁰/(4π) photons of hc/557.7 nm = 3.562e-19 J each.
        let l = rayleigh_radiance(250.0, 557.7);
        assert!((l / (250.0 * 1e10 / (4.0 * std::f64::consts::PI) * 3.5619e-19) - 1.0).abs() < 1e-4, "{l}");
        // The green line sits in the 550 nm channel's band (495–615 nm) and nowhere else.
        let a = layer();
        assert_eq!((a.zenith_radiance.x, a.zenith_radiance.z), (0.0, 0.0));
        assert!((a.zenith_radiance.y * 120.0 / l - 1.0).abs() < 1e-12);
    }

    #[test]
    fn the_layer_integrates_to_its_column_and_brightens_by_van_rhijn() {
        let a = layer();
        let rb = 6360.0 * KM;
        let x = Position::new(0.0, 0.0, rb + 2.0);
        // Straight up through the whole layer: the zenith column.
        let up = a.path_emission(rb, x, Direction::Z, 0.0, 200.0 * KM);
        assert!((up.y / a.zenith_radiance.y - 1.0).abs() < 1e-9, "{up:?}");
        // Split into pieces anywhere: the same light (exact per piece).
        let pieces: f64 = (0..7)
            .map(|k| a.path_emission(rb, x, Direction::Z, 80e3 + 3.1e3 * k as f64, 80e3 + 3.1e3 * (k + 1) as f64).y)
            .sum();
        assert!((pieces / a.zenith_radiance.y - 1.0).abs() < 1e-9);
        // Slant paths: the thin-layer van Rhijn factor at the peak's height, to the layer's
        // thickness (16 km of 6452: 10⁻³ to 60°, 2 % at the horizon, where a thick layer's
        // path is shorter than a thin one's).
        for (z_deg, bound) in [(30.0, 1e-3), (60.0, 1e-3), (80.0, 5e-3), (89.0, 0.02)] {
            let z: f64 = (z_deg as f64).to_radians();
            let dir = Direction::new(z.sin(), 0.0, z.cos());
            let l = a.path_emission(rb, x, dir, 0.0, 3000.0 * KM).y / a.zenith_radiance.y;
            let v = van_rhijn_factor(rb + 2.0, rb + a.peak_m, z);
            assert!((l / v - 1.0).abs() < bound, "{z_deg}°: {l} against van Rhijn {v}");
        }
        // A ray below the layer, or one that ends before it, sees none of it.
        assert_eq!(a.path_emission(rb, x, Direction::Z, 0.0, 50e3), Spectrum::ZERO);
    }
}
