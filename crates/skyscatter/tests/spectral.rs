//! Spectral rendering: consistency with the three-channel model, and the photometric scale.

use skyscatter::spectrum::{spectral_scene, SpectralSampling};
use skyscatter::units::{Direction, Spectrum};
use skyscatter::{presets, Context};

/// Zenith radiance seen from the ground of `scene` at the wavelengths of `batch`, and the sun's
/// irradiance there.
fn zenith_and_sun(scene: &skyscatter::Scene, batch: [f64; 3]) -> (Spectrum, Spectrum) {
    let ctx = Context::new(spectral_scene(scene, batch).unwrap()).unwrap();
    (ctx.radiance(ctx.scene.observer_position(), Direction::Z).diffuse, ctx.lights[0].irradiance)
}

fn zenith(scene: &skyscatter::Scene, batch: [f64; 3]) -> Spectrum {
    zenith_and_sun(scene, batch).0
}

#[test]
fn spectral_at_the_channel_wavelengths_reproduces_the_channels() {
    let mut scene = presets::scene("earth").unwrap();
    scene.suns[0].elevation_deg = 40.0;
    let ctx = Context::new(scene.clone()).unwrap();
    // Per unit solar irradiance: the solar table has structure within 10 nm (the G band at
    // 430 nm) that the channels' bin averages do not sample the same way.
    let rgb = ctx.radiance(ctx.scene.observer_position(), Direction::Z).diffuse / ctx.lights[0].irradiance;
    let (l, e) = zenith_and_sun(&scene, [680.0, 550.0, 440.0]);
    let spectral = l / e;
    for c in 0..3 {
        // 0.5 %: the channel coefficients are rounded to four digits and the ozone table is
        // interpolated between 10 nm bin centres (ozone is ≤ 3 % of τ).
        assert!((spectral[c] / rgb[c] - 1.0).abs() < 5e-3, "channel {c}: {spectral:?} vs {rgb:?}");
    }
}

#[test]
fn clear_sky_zenith_luminance_is_that_of_a_clear_day() {
    // Preetham, Shirley & Smits 1999, "A Practical Analytic Model for Daylight" (SIGGRAPH),
    // eq. (A.2), fitted to the zenith luminance measurements of Karayel, Navvab, Ne'eman &
    // Selkowitz 1984 (Energy and Buildings 6): Y_z = (4.0453 T − 4.9710) tan χ − 0.2155 T + 2.4192
    // kcd/m², χ = (4/9 − T/120)(π − 2θ_s). With the sun 60° up, a pure-Rayleigh sky (T = 1)
    // gives 1.0 and a very clear one (T = 2) 5.9 kcd/m². The earth preset's aerosol (τ = 0.005
    // at 550 nm) is between the two.
    let preetham = |t: f64, theta_s: f64| {
        let chi = (4.0 / 9.0 - t / 120.0) * (std::f64::consts::PI - 2.0 * theta_s);
        ((4.0453 * t - 4.9710) * chi.tan() - 0.2155 * t + 2.4192) * 1000.0
    };
    let theta_s = 30f64.to_radians();
    let (lo, hi) = (preetham(1.0, theta_s), preetham(2.0, theta_s));
    let mut scene = presets::scene("earth").unwrap();
    scene.suns[0].elevation_deg = 60.0;
    let sampling = SpectralSampling::even(24).unwrap();
    let xyz_weights = sampling.xyz_weights();
    let mut y = 0.0;
    for batch in sampling.batches() {
        let l = zenith(&scene, batch.map(|i| sampling.wavelengths_nm[i]));
        for (k, &i) in batch.iter().enumerate() {
            if k == 0 || batch[k] != batch[k - 1] {
                y += l[k] * xyz_weights[i].y;
            }
        }
    }
    eprintln!("zenith luminance {y:.0} cd/m² (Preetham T=1: {lo:.0}, T=2: {hi:.0})");
    assert!(y > lo && y < hi, "zenith luminance {y} cd/m² outside [{lo}, {hi}]");
}

#[test]
fn spectral_sky_is_blue_overhead() {
    let mut scene = presets::scene("earth").unwrap();
    scene.suns[0].elevation_deg = 60.0;
    let blue = zenith(&scene, [450.0, 550.0, 650.0]);
    assert!(blue.x > blue.y && blue.y > blue.z, "{blue:?}");
}
