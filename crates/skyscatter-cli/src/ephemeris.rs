//! `skyscatter ephemeris`: where the Sun and the Moon are seen from a place at an instant.

use crate::cli::EphemerisArgs;
use serde_json::json;
use skyscatter::ephemeris::{
    apparent_elevation_deg, moon_illuminance_lx, sun_and_moon, v_magnitude, Instant, Observer, Topocentric,
};
use skyscatter::presets::{self, DEFAULT_PRESET};
use skyscatter::Error;

pub fn run(a: EphemerisArgs) -> Result<(), Error> {
    let t = Instant::parse(&a.time, "--time")?;
    let observer = Observer::new(a.latitude, a.longitude, a.altitude)?;
    let seen = sun_and_moon(&t, &observer);
    // The apparent elevations through the default Earth's own refraction: where `render` draws
    // the discs.
    let scene = presets::scene(DEFAULT_PRESET)?;
    let atmosphere = scene.bodies[0].atmosphere.as_ref().expect("the default preset's Earth has air");
    let apparent = |b: &Topocentric| apparent_elevation_deg(atmosphere, a.altitude, b.elevation_deg);
    let body = |b: &Topocentric| {
        json!({
            "azimuth_deg": b.azimuth_deg,
            "elevation_deg": b.elevation_deg,
            "apparent_elevation_deg": apparent(b),
            "distance_m": b.distance_m,
        })
    };
    let mut moon = body(&seen.moon);
    moon["phase_angle_deg"] = json!(seen.moon_phase_angle_deg);
    moon["illuminated_fraction"] = json!(seen.moon_illuminated_fraction);
    // Outside the atmosphere, by the lunar law (`reflectance.rs`); no eclipse shadow.
    let moon_lx = moon_illuminance_lx(&seen);
    moon["illuminance_lx"] = json!(moon_lx);
    moon["magnitude_v"] = json!(v_magnitude(moon_lx));
    if a.json {
        let out = json!({ "delta_t_s": t.delta_t_s, "sun": body(&seen.sun), "moon": moon });
        println!("{}", serde_json::to_string_pretty(&out).expect("JSON values serialise"));
    } else {
        println!("ΔT = {:.1} s", t.delta_t_s);
        println!("{:5} {:>12} {:>12} {:>12} {:>16}", "", "azimuth °", "elevation °", "apparent °", "distance km");
        for (name, b) in [("sun", &seen.sun), ("moon", &seen.moon)] {
            println!(
                "{name:5} {:12.4} {:12.4} {:12.4} {:16.1}",
                b.azimuth_deg,
                b.elevation_deg,
                apparent(b),
                b.distance_m / 1e3
            );
        }
        println!(
            "moon phase angle {:.2}°, illuminated fraction {:.4}, {:.3e} lx outside the atmosphere (V {:.2})",
            seen.moon_phase_angle_deg,
            seen.moon_illuminated_fraction,
            moon_lx,
            v_magnitude(moon_lx)
        );
    }
    Ok(())
}
