//! Units and dimensional aliases.
//!
//! Following Bruneton's `definitions.glsl`, every quantity carries its unit in its type alias, and
//! values are written with unit constants (`6360.0 * KM`). All lengths are in metres internally;
//! conversion from the scene file happens once, at the boundary (`scene.rs`).

use glam::DVec3;

/// A length. units: m.
pub type Length = f64;
/// A dimensionless number.
pub type Number = f64;
/// An angle. units: rad.
pub type Angle = f64;
/// A position or direction in a body-centred or scene frame. units: m (positions) or 1 (directions).
pub type Position = DVec3;
/// A unit vector.
pub type Direction = DVec3;

/// Per-channel values, one per wavelength channel (three channels per pass; spectral rendering
/// runs several passes). Channels are independent in everything the model does, which is what
/// lets spectral rendering batch wavelengths three at a time.
pub type Spectrum = DVec3;
/// Scattering or absorption coefficient per channel. units: m⁻¹.
pub type ScatteringSpectrum = DVec3;
/// Spectral irradiance per channel. units: W m⁻² nm⁻¹ (or relative, where a scene says so).
pub type IrradianceSpectrum = DVec3;
/// Spectral radiance per channel. units: W m⁻² sr⁻¹ nm⁻¹ (irradiance units per steradian).
pub type RadianceSpectrum = DVec3;

pub const M: Length = 1.0;
pub const KM: Length = 1000.0;
pub const DEG: Angle = std::f64::consts::PI / 180.0;
pub const PI: f64 = std::f64::consts::PI;
