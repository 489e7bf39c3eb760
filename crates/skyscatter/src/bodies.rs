//! Several bodies: light filtered through every atmosphere on its way (writeup
//! `filterLightThroughAtmospheres`), shadows with a limb-darkened penumbra, refraction, and
//! Lambertian surfaces.

use crate::atmosphere::Atmosphere;
use crate::geometry::ray_sphere_segment;
use crate::multiple_scattering::AtmosphereTables;
use crate::refraction::refracted_light_transmittance;
use crate::scattering::LightSource;
use crate::scene::Body;
use crate::solar_disc::LimbDarkening;
use crate::transmittance::{
    atmosphere_light_transmittance, beer_lambert, integrate_dense_at_start, optical_depth, planet_blocks_ray,
    LIGHT_PATH_SEGMENTS,
};
use crate::units::{Angle, Direction, Length, Position, Spectrum, PI};

/// Transmittance of one body (its solid sphere and its atmosphere) for light travelling from the
/// sun (direction `omega_s`, angular radius `alpha_s`, limb darkening `limb_darkening`) to `x`
/// (scene frame), as a fraction of the sun's light above every atmosphere.
///
/// * A body without an atmosphere hides the limb-darkened part of the sun's disc its own disc
///   covers (penumbra by disc overlap).
/// * A body whose atmosphere refracts bends the light: the traced refraction of `refraction.rs`,
///   over the sun's disc, inside the shell and outside it (the Moon in Earth's shadow).
/// * Otherwise Algorithm 1 along the straight ray to the sun's centre; where the planet's limb
///   cuts the disc, the visible fraction of the disc times the straight-path transmittance of
///   its visible part (the centre ray, or the ray grazing the limb once the centre is hidden),
///   so the shadow edge is soft, not a step.
///
/// `tables` accelerates the straight case inside the shell, unblocked, with the transmittance
/// LUT; `None` marches every path exactly.
pub fn body_light_transmittance(
    body: &Body,
    tables: Option<&AtmosphereTables>,
    x: Position,
    omega_s: Direction,
    alpha_s: Angle,
    limb_darkening: &LimbDarkening,
) -> Spectrum {
    let rel = x - body.centre_m;
    let d = rel.length();
    let Some(atmosphere) = &body.atmosphere else {
        return Spectrum::ONE - blocked_fraction(body.radius_m, rel, d, omega_s, alpha_s, limb_darkening);
    };
    if let Some(table) = atmosphere.refraction_table() {
        return refracted_light_transmittance(table, limb_darkening, rel, omega_s, alpha_s);
    }
    if ray_sphere_segment(rel, omega_s, Position::ZERO, atmosphere.top_radius).is_none() {
        return Spectrum::ONE;
    }
    if let Some(t) = tables {
        if d <= atmosphere.top_radius && !planet_blocks_ray(atmosphere.bottom_radius, rel, omega_s) {
            return t.transmittance_to_top(d, rel.dot(omega_s) / d);
        }
    }
    let f = blocked_fraction(atmosphere.bottom_radius, rel, d, omega_s, alpha_s, limb_darkening);
    if f.max_element() <= 0.0 {
        return atmosphere_light_transmittance(atmosphere, rel, omega_s);
    }
    if f.min_element() >= 1.0 {
        return Spectrum::ZERO;
    }
    let visible_ray = if planet_blocks_ray(atmosphere.bottom_radius, rel, omega_s) {
        limb_direction(rel, omega_s, atmosphere.bottom_radius)
    } else {
        omega_s
    };
    straight_transmittance(atmosphere, rel, visible_ray) * (Spectrum::ONE - f)
}

/// e^(−τ) along a straight ray from `rel` to the top of the shell (no blocking test).
fn straight_transmittance(atmosphere: &Atmosphere, rel: Position, omega: Direction) -> Spectrum {
    match ray_sphere_segment(rel, omega, Position::ZERO, atmosphere.top_radius) {
        Some((t0, t1)) => beer_lambert(optical_depth(atmosphere, rel, omega, t0, t1, LIGHT_PATH_SEGMENTS)),
        None => Spectrum::ONE,
    }
}

/// The fraction of the sun's light (limb darkened, per channel) hidden by a sphere of `radius`
/// at distance `d` (`rel` from its centre to the observer).
fn blocked_fraction(
    radius: f64,
    rel: Position,
    d: f64,
    omega_s: Direction,
    alpha_s: Angle,
    limb_darkening: &LimbDarkening,
) -> Spectrum {
    match occulter_angles(radius, rel, d, omega_s) {
        Some((alpha_b, theta)) => limb_darkening.covered_fraction(alpha_s, alpha_b, theta),
        None => Spectrum::ONE,
    }
}

/// A sphere of `radius` at distance `d` (`rel` from its centre to the observer) seen against
/// the light along `omega_s`: its angular radius α_b and its centre's angle θ from the light's;
/// `None` from inside it. θ as 2 asin(|a − b|/2), without acos' loss near 1.
fn occulter_angles(radius: f64, rel: Position, d: f64, omega_s: Direction) -> Option<(Angle, Angle)> {
    if d <= radius {
        return None;
    }
    let theta = 2.0 * (0.5 * (-rel / d - omega_s).length()).min(1.0).asin();
    Some(((radius / d).asin(), theta))
}

/// Offsets of `ShadowSpread`'s nodes, in units of its length ℓ: the middle of the near bin
/// [0, ℓ], then the geometric middles of the bins [4^(k−1) ℓ, 4^k ℓ], k = 1..4. The last, at
/// 128 ℓ (630 km in `earth`'s air), reaches where a total eclipse's penumbra lets a sixth of the
/// Sun through.
pub const SHADOW_SPREAD_OFFSETS: [f64; 5] = [0.5, 2.0, 8.0, 32.0, 128.0];
/// The share of the light without extinction each bin of `SHADOW_SPREAD_OFFSETS` holds, up to
/// one factor: π/4 for the near bin, where the share grows as δ, and ln(4)/2 for each bin four
/// times wider than the last, where it falls as dδ/(2δ) (`ShadowSpread`).
pub const SHADOW_SPREAD_BIN_SHARES: [f64; 5] = [PI / 4.0, LN_4 / 2.0, LN_4 / 2.0, LN_4 / 2.0, LN_4 / 2.0];
const LN_4: f64 = 2.0 * std::f64::consts::LN_2;
/// The one fitted constant of `ShadowSpread`: the share of the air's transport optical depth
/// that the spread light meets per mean scattering height it travels. Fitted to the `reference`
/// path tracer on `solar-eclipse` (its brightness at 550 nm in ten directions within a factor
/// 1.9, RMS 0.16 in log₁₀; 0.6 and 0.7 give about 0.19 and 0.25) and checked on a lower sun and a
/// smaller umbra (`tests/solar_eclipse.rs`). Below 1: the plane-parallel argument's slant path
/// overstates the air a diffuse light crosses, which also reaches round the shadow's sides.
pub const SHADOW_SPREAD_DEPTH_SHARE: f64 = 0.5;
/// Segments of `spread_optical_depth_above` (4 Gauss–Legendre nodes each): within 1 % of the
/// closed form for a 1.2 km exponential profile in a 100 km shell with 8.
pub const SHADOW_SPREAD_SEGMENTS: usize = 8;

/// Where the light that a point scatters a second time was scattered the first time, as a
/// kernel over horizontal distance δ: a shadow smaller than its reach (the Moon's umbra, 200 km
/// across) darkens the multiply scattered light inside it less than the sunlight, since part of
/// that light was scattered outside the shadow. The tables' higher orders assume every point
/// round the one they serve is lit as it is; this kernel spreads a body's shadow for them.
///
/// In a plane-parallel atmosphere, the light scattered toward a point from the ring at
/// horizontal distance δ is ∫ σ_s(z) T / (4π s²) dz over the ring's heights (s the distance).
/// Without extinction it grows as δ dδ within the air's depth, and falls as dδ/δ beyond it
/// (every column, seen from afar, as its whole vertical optical depth over δ²): the kernel
/// takes both with the length ℓ = H̄, the mean height of scattering
/// (`Atmosphere::mean_scattering_height`). On its way the light from afar meets, along the
/// level, X = τ δ/H̄ of optical depth (τ the vertical depth above the point), and from the
/// height z above, where the air is thinner by e^(−z/H̄) and the slant path's depth τ δ/z, at
/// best (z = √(τ δ H̄)) e^(−2√X): the kernel's extinction is the larger of e^(−X) and e^(−2√X),
/// with X scaled by `SHADOW_SPREAD_DEPTH_SHARE`. τ is a transport depth: scattering moves the
/// diffuse light rather than removing it (its mean over the channels sets the reach, and an
/// aerosol's forward peak counts as unscattered: σ_s (1 − ḡ)), absorption removes it per
/// channel (the ozone above tints the spread light blue, as in twilight).
#[derive(Clone, Copy, Debug)]
pub struct ShadowSpread {
    /// The nodes' horizontal distances. units: m.
    pub offsets_m: [Length; 5],
    /// Each node's weight per channel; they sum to 1.
    pub weights: [Spectrum; 5],
}

impl ShadowSpread {
    /// The kernel at `altitude` in `atmosphere` (of mean scattering height
    /// `mean_scattering_height`).
    pub fn at(atmosphere: &Atmosphere, mean_scattering_height: Length, altitude: Length) -> Self {
        let length = mean_scattering_height.max(1.0);
        let tau = spread_optical_depth_above(atmosphere, altitude);
        let mut offsets_m = [0.0; 5];
        let mut weights = [Spectrum::ZERO; 5];
        let mut total = Spectrum::ZERO;
        for k in 0..5 {
            offsets_m[k] = SHADOW_SPREAD_OFFSETS[k] * length;
            let x = tau * (SHADOW_SPREAD_DEPTH_SHARE * SHADOW_SPREAD_OFFSETS[k]);
            let along_the_level = beer_lambert(x);
            let from_above = beer_lambert(x.map(f64::sqrt) * 2.0);
            weights[k] = along_the_level.max(from_above) * SHADOW_SPREAD_BIN_SHARES[k];
            total += weights[k];
        }
        // The near bin keeps e^(−τ/4) ≥ e^(−1) of its share in any air thinner than τ = 4
        // overhead; the floor only guards a sum that underflows in an opaque one.
        for w in &mut weights {
            *w /= total.max(Spectrum::splat(1e-300));
        }
        Self { offsets_m, weights }
    }

    /// The sun's light reaching the air round `rel` (from the centre of an airless body of
    /// `radius`) past that body: `blocked_fraction` at every node, a ring of points δ from `rel`
    /// across the light (each ring's mean taken at its points' mean distance from the shadow's
    /// axis, √(θ² + (δ/d)²) in angle: exact on the axis, where the shadow is deepest).
    /// The kernel, `ShadowSpread::at`, is asked of `kernel` only where the point is in the
    /// body's penumbra (outside it no node is shadowed either: each is farther from the axis).
    fn visible_fraction(
        kernel: &dyn Fn() -> Self,
        radius: f64,
        rel: Position,
        omega_s: Direction,
        alpha_s: Angle,
        limb_darkening: &LimbDarkening,
    ) -> Spectrum {
        let d = rel.length();
        let Some((alpha_b, theta)) = occulter_angles(radius, rel, d, omega_s) else {
            return Spectrum::ZERO;
        };
        if theta >= alpha_s + alpha_b {
            return Spectrum::ONE;
        }
        let kernel = kernel();
        let mut visible = Spectrum::ZERO;
        for (delta, w) in kernel.offsets_m.iter().zip(&kernel.weights) {
            let spread = theta.hypot(delta / d);
            visible += *w * (Spectrum::ONE - limb_darkening.covered_fraction(alpha_s, alpha_b, spread));
        }
        visible
    }
}

/// The direction from `rel` that grazes the sphere of `radius`, in the plane of `omega` and the
/// centre, on `omega`'s side.
fn limb_direction(rel: Position, omega: Direction, radius: f64) -> Direction {
    let d = rel.length();
    let u = -rel / d;
    let v = (omega - u * omega.dot(u)).normalize_or_zero();
    let sin_a = (radius / d).min(1.0);
    (u * (1.0 - sin_a * sin_a).sqrt() + v * sin_a).normalize()
}

/// The optical depth above `altitude` to the top that the spread light meets (`ShadowSpread`),
/// a transport depth: the scattering part ∫ σ_s (1 − ḡ) dz as its mean over the channels
/// (scattering moves diffuse light rather than removing it, and an aerosol's forward peak goes
/// on as if unscattered: the similarity relation), the absorption ∫ σ_a dz per channel.
/// Gauss–Legendre segments crowded quadratically toward the dense bottom of the column.
pub fn spread_optical_depth_above(atmosphere: &Atmosphere, altitude: Length) -> Spectrum {
    let thickness = atmosphere.thickness();
    let z0 = altitude.clamp(0.0, thickness);
    integrate_dense_at_start(z0, thickness, SHADOW_SPREAD_SEGMENTS, &mut |z| {
        let (mut scattering, mut absorption) = (Spectrum::ZERO, Spectrum::ZERO);
        for c in &atmosphere.constituents {
            let rho = c.density.density(z, thickness);
            scattering += Atmosphere::constituent_scattering(c) * (Spectrum::ONE - c.phase.mean_cosine()) * rho;
            absorption += c.absorption * rho;
        }
        Spectrum::splat(scattering.element_sum() / 3.0) + absorption
    })
}

/// `filter_light_through_atmospheres` for the light that `x` scatters a second time or more
/// (the tables' higher orders): each airless body's shadow spread by the kernel `spread` gives
/// where it is needed (`ShadowSpread::at`), every other body as in `body_light_transmittance`.
pub fn filter_spread_light_through_atmospheres(
    bodies: &[Body],
    tables: &[Option<AtmosphereTables>],
    x: Position,
    omega_s: Direction,
    light: &LightSource,
    skip: Option<usize>,
    spread: &dyn Fn() -> ShadowSpread,
) -> Spectrum {
    let kernel = std::cell::OnceCell::new();
    let once = || *kernel.get_or_init(spread);
    filter_light_through_bodies(bodies, tables, x, omega_s, light, skip, Some(&once))
}

/// The writeup's `filterLightThroughAtmospheres`: the sunlight reaching `x` (scene frame), as a
/// fraction of that at the top of every atmosphere, after crossing all bodies on its way. Optical
/// depths add, so the transmittances multiply; a body that blocks the straight path contributes
/// its refracted-light approximation or its penumbra. `skip` leaves one body out (the multiple-
/// scattering term accounts for its own planet's shadow separately); the body a lit body's
/// light comes from (`LightSource::emitter`) is never in its own way.
pub fn filter_light_through_atmospheres(
    bodies: &[Body],
    tables: &[Option<AtmosphereTables>],
    x: Position,
    omega_s: Direction,
    light: &LightSource,
    skip: Option<usize>,
) -> Spectrum {
    filter_light_through_bodies(bodies, tables, x, omega_s, light, skip, None)
}

/// Both filters: an airless body's shadow spread by `spread` where given.
fn filter_light_through_bodies(
    bodies: &[Body],
    tables: &[Option<AtmosphereTables>],
    x: Position,
    omega_s: Direction,
    light: &LightSource,
    skip: Option<usize>,
    spread: Option<&dyn Fn() -> ShadowSpread>,
) -> Spectrum {
    let mut t = Spectrum::ONE;
    for (i, body) in bodies.iter().enumerate() {
        if Some(i) == skip || Some(i) == light.emitter {
            continue;
        }
        t *= match (spread, &body.atmosphere) {
            (Some(spread), None) => ShadowSpread::visible_fraction(
                spread,
                body.radius_m,
                x - body.centre_m,
                omega_s,
                light.angular_radius,
                &light.limb_darkening,
            ),
            _ => {
                let table = tables.get(i).and_then(|t| t.as_ref());
                body_light_transmittance(body, table, x, omega_s, light.angular_radius, &light.limb_darkening)
            }
        };
        if t == Spectrum::ZERO {
            break;
        }
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::atmosphere::test_support::exponential;
    use crate::phase::PhaseFunction;
    use crate::units::KM;

    /// Against the closed form (σ_s (1 − g) + σ_a) H e^(−z/H) (1 − e^(−(top − z)/H)), an
    /// aerosol's forward peak taken out of its scattering, within 1 % from the ground to 30 km
    /// (`SHADOW_SPREAD_SEGMENTS`); and the mean scattering height of an exponential is H.
    #[test]
    fn spread_depth_and_mean_height_match_the_closed_forms() {
        let (h, beta, alpha, g) = (1200.0, 7.5e-5, 0.8e-5, 0.7);
        let a = exponential(h, beta, alpha, PhaseFunction::HenyeyGreenstein { g: Spectrum::splat(g) });
        for z in [0.0, 2.0 * KM, 10.0 * KM, 30.0 * KM] {
            let column = h * (-z / h).exp() * (1.0 - (-(a.thickness() - z) / h).exp());
            let (got, want) = (spread_optical_depth_above(&a, z).x, (beta * (1.0 - g) + alpha) * column);
            assert!((got / want - 1.0).abs() < 0.01, "at {z} m: {got} against {want}");
        }
        let air = exponential(8000.0, 1.36e-5, 0.0, PhaseFunction::Rayleigh);
        // The shell's top at 12.5 H trims the moment by 12.5 e^(−12.5) / (1 − e^(−12.5)) of H.
        assert!((air.mean_scattering_height() / 8000.0 - 1.0).abs() < 1e-3, "{}", air.mean_scattering_height());
    }

    /// The kernel's weights sum to 1 in every channel; a shadow far wider than the kernel's
    /// reach (a penumbra of the Sun behind a body 100 times the Moon's size) is spread into the
    /// point's own visibility within 1 %, and outside every penumbra nothing is shadowed.
    #[test]
    fn the_kernel_sums_to_one_and_leaves_wide_shadows_as_they_are() {
        let air = exponential(8000.0, 1.36e-5, 0.0, PhaseFunction::Rayleigh);
        let height = air.mean_scattering_height();
        let spread = ShadowSpread::at(&air, height, 1.0 * KM);
        let total: Spectrum = spread.weights.iter().copied().sum();
        assert!((total - Spectrum::ONE).abs().max_element() < 1e-12, "{total:?}");
        let ld = LimbDarkening::solar([680.0, 550.0, 440.0]);
        let (alpha_s, radius, d): (f64, f64, f64) = (0.2667f64.to_radians(), 1.737e8, 3.5e10);
        let alpha_b = (radius / d).asin();
        let omega_s = Direction::Z;
        for theta in [alpha_b - 0.5 * alpha_s, alpha_b, alpha_b + 0.5 * alpha_s, alpha_b + 2.0 * alpha_s] {
            // The body's centre `theta` from the sun as seen from the point.
            let to_body = Direction::new(theta.sin(), 0.0, theta.cos());
            let rel = -to_body * d;
            let local = Spectrum::ONE - ld.covered_fraction(alpha_s, alpha_b, theta);
            let spread_visible = ShadowSpread::visible_fraction(&|| spread, radius, rel, omega_s, alpha_s, &ld);
            assert!(
                (spread_visible - local).abs().max_element() < 0.01,
                "θ {theta}: {spread_visible:?} against {local:?}"
            );
        }
    }
}
