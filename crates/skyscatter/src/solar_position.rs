//! The Sun's position from a date and a place, for `--time/--latitude/--longitude`.
//!
//! Delegates to the `spa` crate (the PSA algorithm of Blanco-Muriel et al. 2001, accurate to
//! 0.5′ from 1999 on); this module only converts to the observer-frame angles skyscatter uses.

use crate::Error;

/// Sun elevation above the horizon and compass azimuth (clockwise from north), in degrees, at
/// `time` (RFC 3339, e.g. `2026-06-21T12:00:00Z`) seen from `latitude`, `longitude` (degrees).
pub fn sun_elevation_azimuth(time: &str, latitude: f64, longitude: f64) -> Result<(f64, f64), Error> {
    let t = chrono::DateTime::parse_from_rfc3339(time)
        .map_err(|e| {
            Error::invalid("--time", time, format!("an RFC 3339 date-time such as 2026-06-21T12:00:00Z ({e})"))
        })?
        .with_timezone(&chrono::Utc);
    if !(-90.0..=90.0).contains(&latitude) {
        return Err(Error::invalid("--latitude", latitude, "a latitude in [−90, 90] degrees"));
    }
    if !(-180.0..=180.0).contains(&longitude) {
        return Err(Error::invalid("--longitude", longitude, "a longitude in [−180, 180] degrees"));
    }
    let p = spa::solar_position::<spa::StdFloatOps>(t, latitude, longitude)
        .map_err(|_| Error::invalid("--latitude/--longitude", format!("{latitude}, {longitude}"), "a valid place"))?;
    Ok((90.0 - p.zenith_angle, p.azimuth))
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
