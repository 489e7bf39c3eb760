//! Twilight: the reference path tracer must converge where only light scattered high in the
//! sunlit air reaches the ground, and the LUT path is measured against it there.

use skyscatter::scene::MultipleScatteringMode;
use skyscatter::units::{Direction, Position, Spectrum, DEG};
use skyscatter::{presets, Context, Scene};

/// `earth` (refraction off, so that only scattering is compared) with a unit sun at `elevation_deg`.
fn twilight_scene(elevation_deg: f64, mode: MultipleScatteringMode) -> Scene {
    let mut scene = presets::scene("earth").unwrap();
    scene.bodies[0].atmosphere.as_mut().unwrap().refraction = None;
    let e = elevation_deg * DEG;
    scene.suns[0].direction = Some(Direction::new(e.cos(), 0.0, e.sin()));
    scene.suns[0].irradiance = Spectrum::ONE;
    scene.render.sun_disc = false;
    scene.render.multiple_scattering = mode;
    scene
}

fn zenith(ctx: &Context, altitude_m: f64) -> Spectrum {
    let r = ctx.scene.bodies[0].radius_m + altitude_m;
    ctx.radiance(ctx.snap_to_surface(Position::new(0.0, 0.0, r)), Direction::Z).diffuse
}

/// At a sun 9° below the horizon the old stopping rule accepted a run of paths that had all
/// found no light (zero sample variance) and returned 0 or 4.6·10⁻⁷ sr⁻¹ at 550 nm for origins
/// 1 m apart. Now both must carry light and agree within their noise: with the march from
/// shadowed vertices the standard error at the path cap is 4–10 % there (measured: the two
/// origins agree to 2–10 %), so 25 % is a bound the old estimator failed by a factor of 8.
#[test]
fn the_reference_converges_in_deep_twilight() {
    let ctx = Context::new(twilight_scene(-9.0, MultipleScatteringMode::Reference)).unwrap();
    let (a, b) = (zenith(&ctx, 0.0), zenith(&ctx, 1.0));
    eprintln!("reference zenith at −9°: 0 m {a:?}, 1 m {b:?}");
    for c in 0..3 {
        assert!(a[c] > 0.0 && b[c] > 0.0, "channel {c}: {a:?} {b:?}");
        assert!((a[c] / b[c] - 1.0).abs() < 0.25, "channel {c}: {a:?} vs {b:?}");
    }
}

/// The LUT path's zenith at the ground against the reference path tracer's, from sunset into
/// deep twilight: within 10 % from the horizon to 6° below it and within 25 % at 12° below.
/// Measured (lut / reference at 680, 550, 440 nm): 0° 1.002 0.973 0.950; −3° 0.99 0.97 0.94;
/// −6° 1.008 1.012 0.936; −12° 1.195 1.061 0.896. Before the orders kept the quadrupole that
/// Rayleigh scattering sees (`ScatteringOrders`) −12° was 1.46 1.28 1.06, and with the series
/// of isotropic orders 2.1–2.9. The reference's own noise is a few percent at −12° (see
/// `the_reference_converges_in_deep_twilight`), inside what the bounds leave.
#[test]
fn lut_twilight_zenith_follows_the_reference() {
    for (elevation, bound) in [(0.0, 0.10), (-3.0, 0.10), (-6.0, 0.10), (-12.0, 0.25)] {
        let lut = zenith(&Context::new(twilight_scene(elevation, MultipleScatteringMode::Lut)).unwrap(), 0.0);
        let reference =
            zenith(&Context::new(twilight_scene(elevation, MultipleScatteringMode::Reference)).unwrap(), 0.0);
        let ratio = lut / reference;
        eprintln!("sun {elevation:>5}°: zenith lut / reference {:.3} {:.3} {:.3}", ratio.x, ratio.y, ratio.z);
        for c in 0..3 {
            assert!((ratio[c] - 1.0).abs() <= bound, "sun {elevation}°, channel {c}: lut / reference {ratio:?}");
        }
    }
}

/// The figures of the LUT path against the reference through twilight: zenith radiance at the
/// ground per unit solar irradiance, at more depressions than the test above. Minutes on two
/// cores, so run on request (`-- --ignored`). Measured (lut / reference at 680, 550, 440 nm):
/// 0° 1.002 0.973 0.950; −2° 0.992 0.969 0.940; −4° 0.990 0.980 0.942; −6° 1.008 1.012 0.936;
/// −9° 1.121 1.064 0.941; −12° 1.195 1.061 0.896. The reference must at least find light at
/// every angle (the old one returned 0 at −12°).
#[test]
#[ignore]
fn twilight_figures() {
    for elevation in [0.0, -2.0, -4.0, -6.0, -9.0, -12.0] {
        let lut = zenith(&Context::new(twilight_scene(elevation, MultipleScatteringMode::Lut)).unwrap(), 0.0);
        let reference =
            zenith(&Context::new(twilight_scene(elevation, MultipleScatteringMode::Reference)).unwrap(), 0.0);
        assert!(reference.min_element() > 0.0 && reference.is_finite(), "sun {elevation}°: {reference:?}");
        eprintln!(
            "sun {elevation:>5}°: zenith lut {:.4e} reference {:.4e} ratio {:.3} {:.3} {:.3}",
            lut.y,
            reference.y,
            lut.x / reference.x,
            lut.y / reference.y,
            lut.z / reference.z
        );
    }
}

/// Horizontal illuminance at the ground (sun and sky) in lux, by spectral integration over
/// 360–830 nm with `n` wavelengths on the LUT path: E = π L_ground / a of a Lambertian ground,
/// which is the direct beam (refraction included) plus the sky-irradiance table.
fn horizontal_illuminance_lux(elevation_deg: f64, n: usize) -> f64 {
    use skyscatter::spectrum::{spectral_scene, SpectralSampling};
    let mut scene = presets::scene("earth").unwrap();
    scene.suns[0].elevation_deg = elevation_deg;
    scene.suns[0].direction = None;
    let sampling = SpectralSampling::even(n).unwrap();
    let weights = sampling.xyz_weights();
    let mut lux = 0.0;
    for batch in sampling.batches() {
        let w = batch.map(|k| sampling.wavelengths_nm[k]);
        let s = spectral_scene(&scene, w).unwrap();
        let albedo = s.bodies[0].albedo;
        let ctx = Context::new(s).unwrap();
        let ground = ctx.scene.bodies[0].centre_m + Position::Z * ctx.scene.bodies[0].radius_m;
        // Lambertian: the radiance is the same toward every viewer; seen from straight above.
        let e = ctx.surface_radiance(0, ground, Direction::Z) * std::f64::consts::PI / albedo;
        for (slot, k) in batch.iter().enumerate() {
            // A batch repeats its last wavelength to fill three channels: count each once.
            if batch[..slot].contains(k) {
                continue;
            }
            lux += e[slot] * weights[*k].y;
        }
    }
    lux
}

/// Twilight illuminance against what is measured: the AMS Glossary of Meteorology ("twilight")
/// gives 410–585 lx with the sun's centre on the horizon, 2–3.5 lx at −6° and about 0.008 lx at
/// −12° (of which about 10⁻³ lx is airglow and starlight, which the model does not have).
/// Measured here: 891 lx, 5.8 lx and 0.0147 lx (it was 1,114, 12.7 and 0.036 lx before the
/// refraction was traced along the bent path and the twilight tables interpolated in the
/// logarithm). The reference path tracer agrees with the LUT path to 9 % at 0° and −6° and
/// 15 % at −12° in the sky's irradiance (`twilight_sky_irradiance_figures`), so what remains,
/// 1.5–1.8× the measured upper ends, is the `earth` atmosphere rather than the solver. The bound, a factor 2
/// either side of the measured range, is one the old model failed at −6° and −12°.
#[test]
fn twilight_illuminance_against_measurements() {
    for (elevation, lo, hi) in [(0.0, 410.0, 585.0), (-6.0, 2.0, 3.5), (-12.0, 0.007, 0.008)] {
        let lux = horizontal_illuminance_lux(elevation, 24);
        eprintln!("twilight: sun {elevation:>5}°: {lux:.4} lx (measured {lo}–{hi} lx)");
        assert!(lux >= 0.5 * lo && lux <= 2.0 * hi, "sun {elevation}°: {lux} lx against {lo}–{hi} lx");
    }
}

/// The sky's horizontal irradiance at the ground (per unit solar irradiance), LUT table against
/// the reference path tracer integrated over the hemisphere (8 zenith bands uniform in μ × 8
/// azimuths over [0, π], doubled by symmetry). Minutes on two cores, so run on request.
#[test]
#[ignore]
fn twilight_sky_irradiance_figures() {
    use skyscatter::reference::ReferenceSettings;
    for elevation in [0.0, -3.0, -6.0, -12.0] {
        let lut_ctx = Context::new(twilight_scene(elevation, MultipleScatteringMode::Lut)).unwrap();
        let t = lut_ctx.tables[0].as_ref().unwrap();
        let mu_s = (elevation * DEG).sin();
        let lut = t.ground_sky_irradiance(mu_s);
        let mut ctx = Context::new(twilight_scene(elevation, MultipleScatteringMode::Reference)).unwrap();
        ctx.reference =
            ReferenceSettings { batch: 512, min_paths: 2048, max_paths: 1 << 16, tolerance: 5e-3, min_nonzero: 256 };
        let origin = ctx.snap_to_surface(Position::new(0.0, 0.0, ctx.scene.bodies[0].radius_m));
        let (n_mu, n_phi) = (8, 8);
        let mut e = Spectrum::ZERO;
        for i in 0..n_mu {
            let mu = (i as f64 + 0.5) / n_mu as f64;
            for j in 0..n_phi {
                let phi = std::f64::consts::PI * (j as f64 + 0.5) / n_phi as f64;
                let s = (1.0 - mu * mu).sqrt();
                let d = Direction::new(s * phi.cos(), s * phi.sin(), mu);
                e += ctx.radiance(origin, d).diffuse
                    * (mu * (1.0 / n_mu as f64) * (std::f64::consts::PI / n_phi as f64) * 2.0);
            }
        }
        assert!(e.min_element() > 0.0, "sun {elevation}°: {e:?}");
        eprintln!(
            "sun {elevation:>5}°: sky irradiance lut {:.4e} reference {:.4e} ratio {:.3} {:.3} {:.3}",
            lut.y,
            e.y,
            lut.x / e.x,
            lut.y / e.y,
            lut.z / e.z
        );
    }
}
