//! The Sun's position from a date and a place, for `--time/--latitude/--longitude`: the
//! topocentric direction of `ephemeris` (Meeus' solar theory, ΔT from Espenak & Meeus),
//! converted to the observer-frame angles skyscatter uses.

use crate::ephemeris::{geocentric_sun_m, seen_by, Instant, Observer};
use crate::Error;

/// Sun elevation above the horizon (geometric: the renderer refracts it) and compass azimuth
/// (clockwise from north), in degrees, at `time` (RFC 3339, e.g. `2026-06-21T12:00:00Z`) seen
/// from `latitude`, `longitude` (degrees) at sea level.
pub fn sun_elevation_azimuth(time: &str, latitude: f64, longitude: f64) -> Result<(f64, f64), Error> {
    let t = Instant::parse(time, "--time")?;
    let sun = seen_by(&t, &Observer::new(latitude, longitude, 0.0)?, geocentric_sun_m(&t));
    Ok((sun.elevation_deg, sun.azimuth_deg))
}

#[cfg(test)]
mod tests {
    #[test]
    fn equinox_noon_at_the_equator_is_near_zenith() {
        // At the March equinox the subsolar point is on the equator; at 12:07 UTC (equation of
        // time) the Sun is within about 1° of the zenith at 0° N 0° E.
        let (elevation, _) = super::sun_elevation_azimuth("2026-03-20T12:07:00Z", 0.0, 0.0).unwrap();
        assert!(elevation > 88.5, "{elevation}");
        let (elevation, azimuth) = super::sun_elevation_azimuth("2026-06-21T12:00:00Z", 51.48, 0.0).unwrap();
        // Greenwich at the June solstice noon: 90 − 51.48 + 23.44 = 61.96° up, due south.
        assert!((elevation - 61.96).abs() < 0.5 && (azimuth - 180.0).abs() < 3.0, "{elevation} {azimuth}");
    }
}
