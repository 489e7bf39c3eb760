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
use crate::units::{Angle, Direction, Position, Spectrum};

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
    // 2 asin(|a − b|/2): the angle between unit vectors without acos' loss near 1.
    let theta = 2.0 * (0.5 * (to_centre - omega_s).length()).min(1.0).asin();
    limb_darkening.covered_fraction(alpha_s, alpha_b, theta)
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
    let mut t = Spectrum::ONE;
    for (i, body) in bodies.iter().enumerate() {
        if Some(i) == skip || Some(i) == light.emitter {
            continue;
        }
        let table = tables.get(i).and_then(|t| t.as_ref());
        t *= body_light_transmittance(body, table, x, omega_s, light.angular_radius, &light.limb_darkening);
        if t == Spectrum::ZERO {
            break;
        }
    }
    t
}
