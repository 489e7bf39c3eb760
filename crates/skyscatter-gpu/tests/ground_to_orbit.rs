//! Moving the camera from the ground to orbit must not pop: the LUT path below the top of the
//! atmosphere and the ray-march path above it must meet, and neither may jump on the way.
//!
//! Altitudes run from 0 m to 1000 km: 0, then 1 m × 1.25^k. The test checks that no step
//! changes the image's mean linear radiance by more than three times the median step change.
//! The median is taken over the steps around each one (a window of nine), not over all of
//! them: over six decades the mean radiance is nearly constant below 100 m (the air above
//! changes by 1e-5) and changes by percents per step between 10 and 1000 km, so a global median
//! would sit among the flat decades and flag the smooth climb itself; a pop still stands out
//! against its neighbours by far more than 3×.
//!
//! The view looks 30° down toward the sun's azimuth with a 90° field: at every altitude it holds
//! ground and atmosphere, and above ~500 km the limb and space.

mod common;

use common::harness;
use skyscatter::{presets, Scene};
use skyscatter_gpu::Path;

fn view_at(altitude: f64) -> Scene {
    let mut s = presets::scene("earth").unwrap();
    (s.camera.width, s.camera.height) = (64, 36);
    s.camera.view_elevation_deg = -30.0;
    s.camera.fov_deg = Some(90.0);
    s.suns[0].elevation_deg = 30.0;
    s.render.sun_disc = false;
    s.observer.altitude_m = altitude;
    s
}

fn mean_radiance(pixels: &[[f32; 3]]) -> f64 {
    pixels.iter().map(|p| (p[0] as f64 + p[1] as f64 + p[2] as f64) / 3.0).sum::<f64>() / pixels.len() as f64
}

/// The geometric steps near the top of the atmosphere are 25 % apart, so they could hide a
/// jump of a few percent where the LUT path hands over to the ray march. Here the camera moves
/// 20 m across the top: the two paths must agree to 1 %, the accuracy both are held to against
/// the CPU reference.
#[test]
fn lut_and_ray_march_meet_at_the_top_of_the_atmosphere() {
    let Some(h) = harness("lut_and_ray_march_meet_at_the_top_of_the_atmosphere") else { return };
    let top = 100_000.0;
    let below = h.render(&view_at(top - 10.0));
    let above = h.render(&view_at(top + 10.0));
    assert_eq!((below.path, above.path), (Path::Lut, Path::RayMarch));
    let (a, b) = (mean_radiance(&below.pixels), mean_radiance(&above.pixels));
    eprintln!(
        "mean radiance 10 m below the top {a:.6e} (LUT path), 10 m above {b:.6e} (ray march): {:.3} %",
        (b / a - 1.0) * 100.0
    );
    assert!((b / a - 1.0).abs() <= 0.01, "LUT path {a:.6e} vs ray march {b:.6e} across the top of the atmosphere");
}

#[test]
fn ground_to_orbit_has_no_pop() {
    let Some(h) = harness("ground_to_orbit_has_no_pop") else { return };
    let mut altitudes = vec![0.0];
    let mut a = 1.0f64;
    while a <= 1.0e6 * 1.000_001 {
        altitudes.push(a);
        a *= 1.25;
    }
    altitudes.push(1.0e6);
    let mut means = Vec::new();
    let mut paths = Vec::new();
    for &altitude in &altitudes {
        let image = h.render(&view_at(altitude));
        means.push(mean_radiance(&image.pixels));
        paths.push(image.path);
    }
    assert_eq!(paths.first(), Some(&Path::Lut));
    assert_eq!(paths.last(), Some(&Path::RayMarch));
    let steps: Vec<f64> = means.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
    let mut worst = (0.0, 0usize);
    for k in 0..steps.len() {
        let lo = k.saturating_sub(4);
        let hi = (k + 5).min(steps.len());
        let mut window: Vec<f64> = steps[lo..hi].to_vec();
        window.sort_by(f64::total_cmp);
        let median = window[window.len() / 2];
        let ratio = steps[k] / median.max(1e-12 * means[k].abs());
        if ratio > worst.0 {
            worst = (ratio, k);
        }
        assert!(
            steps[k] <= 3.0 * median,
            "step {} → {} m ({:?} → {:?}) changes the mean radiance by {:.3e}, {ratio:.1}× the local median step {median:.3e}; means {means:?}",
            altitudes[k],
            altitudes[k + 1],
            paths[k],
            paths[k + 1],
            steps[k]
        );
    }
    eprintln!(
        "{} altitudes; largest step / local median = {:.2} (at {:.0} → {:.0} m)",
        altitudes.len(),
        worst.0,
        altitudes[worst.1],
        altitudes[worst.1 + 1]
    );
}
