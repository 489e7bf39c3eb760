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
    atmosphere_light_transmittance, beer_lambert, optical_depth, planet_blocks_ray, LIGHT_PATH_SEGMENTS,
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
    if d <= radius {
        return Spectrum::ONE;
    }
    let to_centre = -rel / d;
    let alpha_b = (radius / d).asin();
    limb_darkening.covered_fraction(alpha_s, alpha_b, angle_between(to_centre, omega_s))
}

/// 2 asin(|a − b|/2): the angle between unit vectors without acos' loss near 1.
fn angle_between(a: Direction, b: Direction) -> Angle {
    2.0 * (0.5 * (a - b).length()).min(1.0).asin()
}

/// Offsets of `ShadowSpread`'s nodes, in units of its length ℓ: the middle of the near bin
/// [0, ℓ], then the geometric middles of the bins [4^(k−1) ℓ, 4^k ℓ], k = 1..4. The last, at
/// 128 ℓ (630 km in Earth's air), reaches the penumbra's light a third of the way out.
pub const SHADOW_SPREAD_OFFSETS: [f64; 5] = [0.5, 2.0, 8.0, 32.0, 128.0];
/// The share of the light without extinction each bin of `SHADOW_SPREAD_OFFSETS` holds, up to
/// one factor: π/4 for the near bin, where the share grows as δ, and ln(4)/2 for each bin four
/// times wider than the last, where it falls as dδ/(2δ) (`ShadowSpread`).
pub const SHADOW_SPREAD_BIN_SHARES: [f64; 5] = [PI / 4.0, LN_4 / 2.0, LN_4 / 2.0, LN_4 / 2.0, LN_4 / 2.0];
const LN_4: f64 = 2.0 * std::f64::consts::LN_2;
/// The one fitted constant of `ShadowSpread`: the share of the air's transport optical depth
/// that the spread light meets per mean scattering height it travels. Fitted to the `reference`
/// path tracer on `solar-eclipse` (its brightness at 550 nm in ten directions within a factor
/// 1.9, RMS 0.16 in log₁₀; 0.6 gives 0.19, 0.7 gives 0.25) and checked on a lower sun and a
/// smaller umbra (`tests/solar_eclipse.rs`). Below 1, as the path along a slant of the plane-parallel argument
/// overstates the air a diffuse light meets: it also reaches round the shadow's side.
pub const SHADOW_SPREAD_DEPTH_SHARE: f64 = 0.5;
/// Segments of `transport_optical_depth_above`: midpoints crowded toward the dense bottom of the
/// column, within 1 % of the closed form for an exponential profile with 16.
pub const SHADOW_SPREAD_SEGMENTS: usize = 16;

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
        let (scattering, absorption) = transport_optical_depth_above(atmosphere, altitude);
        let tau = Spectrum::splat(scattering.element_sum() / 3.0) + absorption;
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
        if d <= radius {
            return Spectrum::ZERO;
        }
        let alpha_b = (radius / d).asin();
        let theta = angle_between(-rel / d, omega_s);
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

/// The vertical transport optical depth above `altitude` to the top, in two parts:
/// (∫ σ_s (1 − ḡ) dz, ∫ σ_a dz). Light an aerosol scatters forward, within its peak, goes on as
/// if unscattered (the similarity relation of diffuse transport). Midpoints crowded
/// quadratically toward the dense bottom of the column.
pub fn transport_optical_depth_above(atmosphere: &Atmosphere, altitude: Length) -> (Spectrum, Spectrum) {
    let thickness = atmosphere.thickness();
    let z0 = altitude.clamp(0.0, thickness);
    let span = thickness - z0;
    let n = SHADOW_SPREAD_SEGMENTS;
    let (mut tau, mut tau_a) = (Spectrum::ZERO, Spectrum::ZERO);
    for k in 0..n {
        let (u0, u1) = (k as f64 / n as f64, (k + 1) as f64 / n as f64);
        let (s0, s1) = (span * u0 * u0, span * u1 * u1);
        let z = z0 + 0.5 * (s0 + s1);
        let (mut sigma, mut sa) = (Spectrum::ZERO, Spectrum::ZERO);
        for c in &atmosphere.constituents {
            let rho = c.density.density(z, thickness);
            let sigma_s = Atmosphere::constituent_scattering(c) * rho;
            sigma += sigma_s * (Spectrum::ONE - c.phase.mean_cosine());
            sa += c.absorption * rho;
        }
        tau += sigma * (s1 - s0);
        tau_a += sa * (s1 - s0);
    }
    (tau, tau_a)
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
