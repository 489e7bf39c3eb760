//! The ephemeris against the Besselian elements of every solar eclipse from 1900 to 2100
//! (Espenak & Meeus, *Five Millennium Canon of Solar Eclipses*, NASA/TP-2006-214141, computed
//! from VSOP87 and ELP2000-82; `data/eclipse_besselian_1900_2100.csv`).
//!
//! At the instant t0 the elements give the shadow's axis, the line through the Sun and the
//! Moon: its declination d and Greenwich hour angle μ, and where it crosses the fundamental
//! plane (through the Earth's centre, normal to the axis) in Earth radii, (x, y). So
//! - the direction of the axis is the Sun's direction from the Moon (the Sun's position);
//! - (x, y) is the Moon's offset from the Earth's centre across the axis (the Moon's position);
//! - an observer on the axis sees the centres of the Sun and the Moon coincide (the topocentric
//!   positions: the Moon's parallax is up to 1°, the sidereal time, the WGS-84 observer).
//!
//! Each is held to the 0.05°, the largest error found is printed.

use skyscatter::ephemeris::{
    earth_fixed_from_equatorial, geocentric_equatorial_m, greenwich_sidereal_time, separation, sun_and_moon, Instant,
    Observer, WGS84_EQUATORIAL_RADIUS_M, WGS84_FLATTENING,
};
use skyscatter::units::{Direction, Position};

const CANON: &str = include_str!("../data/eclipse_besselian_1900_2100.csv");

/// The accuracy the ephemeris promises, 1900–2100. units: degrees.
const BOUND_DEG: f64 = 0.05;

struct Elements {
    date: String,
    jd_tt: f64,
    delta_t_s: f64,
    x: f64,
    y: f64,
    d_deg: f64,
    mu_deg: f64,
}

fn canon() -> Vec<Elements> {
    CANON
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("year"))
        .map(|l| {
            let f: Vec<f64> = l.split(',').map(|v| v.parse().unwrap()).collect();
            // t0 is the whole hour nearest greatest eclipse (JD f[3]), on the next day when
            // that falls just before midnight.
            let jd_tt = ((f[3] - 0.5 - f[4] / 24.0).round() + 0.5) + f[4] / 24.0;
            Elements {
                date: format!("{}-{:02}-{:02} {:.0}h TT", f[0], f[1], f[2], f[4]),
                jd_tt,
                delta_t_s: f[5],
                x: f[6],
                y: f[7],
                d_deg: f[8],
                mu_deg: f[9],
            }
        })
        .collect()
}

/// The fundamental plane's axes in the equatorial frame of date at `t`: the axis k at
/// (a, d), i toward the east, j toward the north. The canon's μ is the hour angle from the
/// ephemeris meridian, which turns with TT: 1.002738 × 15″ per second of ΔT east of
/// Greenwich (the canon's H = μ − λ − 0.00417807 ΔT), so a = θ_G(UT) + 0.00417807° ΔT − μ.
fn fundamental_frame(e: &Elements, t: &Instant) -> [Direction; 3] {
    let a = greenwich_sidereal_time(t) + (0.004_178_07 * e.delta_t_s).to_radians() - e.mu_deg.to_radians();
    let d = e.d_deg.to_radians();
    [
        Direction::new(-a.sin(), a.cos(), 0.0),
        Direction::new(-d.sin() * a.cos(), -d.sin() * a.sin(), d.cos()),
        Direction::new(d.cos() * a.cos(), d.cos() * a.sin(), d.sin()),
    ]
}

/// Geodetic latitude, longitude (degrees) and height (m) of an Earth-fixed point (Bowring's
/// iteration, converged to well under a millimetre in five steps at these heights).
fn geodetic(p: Position) -> (f64, f64, f64) {
    let e2 = WGS84_FLATTENING * (2.0 - WGS84_FLATTENING);
    let rho = (p.x * p.x + p.y * p.y).sqrt();
    let mut phi = p.z.atan2(rho * (1.0 - e2));
    let mut h = 0.0;
    for _ in 0..5 {
        let n = WGS84_EQUATORIAL_RADIUS_M / (1.0 - e2 * phi.sin().powi(2)).sqrt();
        h = rho / phi.cos() - n;
        phi = p.z.atan2(rho * (1.0 - e2 * n / (n + h)));
    }
    (phi.to_degrees(), p.y.atan2(p.x).to_degrees(), h)
}

#[test]
fn the_sun_and_the_moon_match_every_eclipse_from_1900_to_2100() {
    let elements = canon();
    assert_eq!(elements.len(), 454, "the canon lists 454 solar eclipses from 1900 to 2100");
    let (mut worst_axis, mut worst_moon, mut worst_seen) =
        ((0.0, String::new()), (0.0, String::new()), (0.0, String::new()));
    let mut on_axis = 0;
    for e in &elements {
        let t = Instant::from_jd_tt(e.jd_tt, e.delta_t_s);
        let (sun, moon) = geocentric_equatorial_m(&t);
        let [i, j, k] = fundamental_frame(e, &t);

        // The Sun's direction from the Moon against the axis.
        let axis_error = separation(sun - moon, k).to_degrees();
        // The Moon across the axis against (x, y), as an angle seen from the Earth's centre.
        let (x, y) = (moon.dot(i) / WGS84_EQUATORIAL_RADIUS_M, moon.dot(j) / WGS84_EQUATORIAL_RADIUS_M);
        let moon_error = ((x - e.x).hypot(y - e.y) * WGS84_EQUATORIAL_RADIUS_M / moon.length()).to_degrees();
        assert!(axis_error < BOUND_DEG, "{}: the Sun is {axis_error}° off the shadow's axis", e.date);
        assert!(moon_error < BOUND_DEG, "{}: the Moon is {moon_error}° off ({x}, {y}) vs ({}, {})", e.date, e.x, e.y);
        if axis_error > worst_axis.0 {
            worst_axis = (axis_error, e.date.clone());
        }
        if moon_error > worst_moon.0 {
            worst_moon = (moon_error, e.date.clone());
        }

        // An observer where the axis meets the unit sphere of the equatorial radius (on or up
        // to 21 km above the ellipsoid: any point of the axis will do).
        let r2 = e.x * e.x + e.y * e.y;
        if r2 > 0.95 {
            continue;
        }
        on_axis += 1;
        let p_eq = (i * e.x + j * e.y + k * (1.0 - r2).sqrt()) * WGS84_EQUATORIAL_RADIUS_M;
        let (lat, lon, h) = geodetic(earth_fixed_from_equatorial(&t, p_eq));
        let seen = sun_and_moon(&t, &Observer::new(lat, lon, h).unwrap());
        let apart = separation(seen.sun.enu_m, seen.moon.enu_m).to_degrees();
        assert!(
            apart < BOUND_DEG,
            "{}: seen from ({lat}, {lon}, {h} m) on the axis, the centres are {apart}° apart",
            e.date
        );
        // New Moon, seen edge-on from behind: the phase angle is 180° less the separation.
        assert!(seen.moon_phase_angle_deg > 179.0 && seen.moon_illuminated_fraction < 1e-4, "{}", e.date);
        if apart > worst_seen.0 {
            worst_seen = (apart, e.date.clone());
        }
    }
    assert!(on_axis > 250, "only {on_axis} eclipses have a central axis point");
    eprintln!(
        "ephemeris vs the canon, 1900-2100: Sun off the axis ≤ {:.4}° ({}), Moon ≤ {:.4}° ({}), \
         centres seen from the axis ≤ {:.4}° ({}, {on_axis} eclipses)",
        worst_axis.0, worst_axis.1, worst_moon.0, worst_moon.1, worst_seen.0, worst_seen.1
    );
}

#[test]
fn delta_t_matches_the_canon() {
    // The canon's ΔT: measured values up to its publication, Espenak & Meeus' polynomials
    // after. 1 s: the polynomials' fit to the measurements (our ΔT is taken at the month's
    // middle as theirs is, the difference within a month is below 0.1 s).
    let mut worst: f64 = 0.0;
    for e in canon() {
        let t = Instant::from_jd_ut(e.jd_tt - e.delta_t_s / 86_400.0);
        let d = (t.delta_t_s - e.delta_t_s).abs();
        assert!(d < 1.0, "{}: ΔT {} s, the canon's {} s", e.date, t.delta_t_s, e.delta_t_s);
        worst = worst.max(d);
    }
    eprintln!("ΔT vs the canon, 1900-2100: within {worst:.2} s");
}
