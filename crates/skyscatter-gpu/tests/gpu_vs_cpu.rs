//! The GPU pictures against the CPU reference renderer (the core's double-precision march).
//!
//! Thresholds, as the issue sets them, and why they are reachable and meaningful:
//! - PSNR of the 8-bit sRGB pictures ≥ 40 dB: an RMS difference of 2.5 of 255 levels, below
//!   what is visible side by side, yet a misplaced horizon, a wrong shadow or a missing term
//!   costs far more (a 1 % sky-wide bias alone is ~45 dB, a one-pixel shift of the limb ~35).
//! - Mean relative error of linear radiance ≤ 1 % over pixels brighter than 1 % of the image's
//!   maximum: the GPU evaluates the same integrals in f32 (≈1e-6 relative per operation, ~1e-4
//!   after the exponentials of long paths) and, on the LUT path, interpolates a 192 × 108
//!   sky-view table, which the CPU twin of that table keeps within 0.3 % of the march on these
//!   scenes; 1 % leaves room for both while catching any physics slip (a phase function, a
//!   missing multiple-scattering term or a wrong transmittance is several percent). The 1 %
//!   brightness floor keeps a mostly dark frame (the eclipse, the night side) from passing on
//!   its darkness.
//!
//! The sun disc is left out of the compared pictures: it is ~10⁵ times brighter than the sky,
//! so the "bright" pixels would be the disc alone, and whether a pixel centre on its rim falls
//! inside is decided by f32 round-off of a cosine within 1e-7 of 1.
//!
//! Small pictures (160 × 90, 128 × 64) keep the CPU reference and lavapipe's software Vulkan
//! fast.

mod common;

use common::{assert_close, cpu_reference, harness};
use skyscatter::scene::{CameraModel, RenderPath};
use skyscatter::{presets, Scene};
use skyscatter_gpu::Path;

const MIN_PSNR_DB: f64 = 40.0;
const MAX_MEAN_RELATIVE_ERROR: f64 = 0.01;

fn scene(preset: &str, width: u32, height: u32) -> Scene {
    let mut s = presets::scene(preset).unwrap();
    s.camera.width = width;
    s.camera.height = height;
    s.render.sun_disc = false;
    s
}

fn check(name: &str, scene: &Scene, expected_path: Path) {
    let Some(h) = harness(name) else { return };
    let gpu = h.render(scene);
    assert_eq!(gpu.path, expected_path, "{name}: path");
    let cpu = cpu_reference(scene);
    assert_close(name, scene, &gpu.pixels, &cpu, MIN_PSNR_DB, MAX_MEAN_RELATIVE_ERROR);
}

#[test]
fn earth_noon() {
    let mut s = scene("earth", 160, 90);
    s.suns[0].elevation_deg = 60.0;
    check("earth-noon", &s, Path::Lut);
}

#[test]
fn earth_sunset() {
    let mut s = scene("earth", 160, 90);
    s.suns[0].elevation_deg = 1.0;
    check("earth-sunset", &s, Path::Lut);
}

/// Deep twilight, the sun 9° below the horizon: the sky is 10⁻⁵ of the day's, below what half
/// floats hold at full precision, which the sky-view table's scaling by its own peak restores
/// (`sky_view_encode.wgsl`). 12 stops up, so the PSNR sees the sky.
#[test]
fn earth_deep_twilight() {
    let mut s = scene("earth", 160, 90);
    s.suns[0].elevation_deg = -9.0;
    s.camera.view_elevation_deg = 10.0;
    s.camera.exposure_ev = 12.0;
    check("earth-deep-twilight", &s, Path::Lut);
}

/// The largest |a − b| / b over the channels of two pictures, b floored at 10⁻³ of `b`'s peak
/// (the darkest pixels' round-off is not a relative error); a black `b` fails (`name`).
fn largest_relative_difference(a: &skyscatter_gpu::Image, b: &skyscatter_gpu::Image, name: &str) -> f64 {
    let peak = b.pixels.iter().flatten().fold(0.0f32, |m, &v| m.max(v));
    assert!(peak > 0.0, "{name}: black picture");
    a.pixels
        .iter()
        .flatten()
        .zip(b.pixels.iter().flatten())
        .map(|(&x, &y)| f64::from((x - y).abs() / y.max(1e-3 * peak)))
        .fold(0.0, f64::max)
}

/// The sunlit pipelines (shape.rs) leave out only code the frame never runs, so they draw what
/// the general ones draw. A sun 3° up gives both kinds in one frame: the sky-view columns toward
/// the sun are sunlit, the ones away from it reach the Earth's shadow low over the anti-solar
/// horizon, which the camera faces. Bound: the two pipelines differ only in how the compiler
/// schedules the same f32 operations, a few ulps per operation; 1e-4 relative per pixel is far
/// below what a wrongly sunlit column costs (the shadow is missed there: several percent).
#[test]
fn sunlit_specialisation_draws_the_general_picture() {
    let Some(h) = harness("sunlit-specialisation") else { return };
    let mut cases = Vec::new();
    for elevation_deg in [3.0, 40.0] {
        let mut s = scene("earth", 160, 90);
        s.suns[0].elevation_deg = elevation_deg;
        s.camera.view_azimuth_deg = 0.0; // away from the sun
        cases.push((format!("sun {elevation_deg}°"), s));
    }
    // Several lights, and another body clear of them: `earth-moonlit`'s Moon (a body and a
    // light, 150° from the Sun below the horizon) and `binary-sunset`'s two suns. Their tables
    // leave out the other bodies' filters and the exact light paths (shape.rs); the picture,
    // the Moon's surface included, is the general one's to the same bound.
    for name in ["earth-moonlit", "binary-sunset"] {
        cases.push((name.to_string(), scene(name, 160, 90)));
    }
    for (name, s) in cases {
        let specialised = h.render_specialised(&s, true);
        let general = h.render_specialised(&s, false);
        let worst = largest_relative_difference(&specialised, &general, &name);
        assert!(worst <= 1e-4, "{name}: specialised differs from general by {worst:e} (relative)");
    }
}

/// A device that cannot filter f32 reads the sky-view table in half floats
/// (`bindings::sky_view_lut_format`) and the multiple-scattering table by hand, four loads and
/// exact weights (`TexelFormats::filterable_lut`), where the other samples it by the hardware:
/// its pictures are the f32 table's to half floats' rounding. Each texel keeps an 11-bit significand after the table's scaling (2⁻¹¹ = 4.9·10⁻⁴
/// relative per channel; measured: 9.0·10⁻⁴ at worst in `earth` on lavapipe, the filter's weights
/// rounding too); 2·10⁻³ per pixel admits that and nothing like a wrong scale (a factor
/// 2 at least) or an unscaled night (all subnormal: 100 %). The moonlit night is 10⁻⁶ of the
/// day, where unscaled half floats keep no digit.
#[test]
fn a_device_that_filters_no_f32_draws_the_f32_picture() {
    let Some(h) = harness("half-float-sky-view") else { return };
    if !h.gpu.device.features().contains(wgpu::Features::FLOAT32_FILTERABLE) {
        eprintln!("{}: filters no f32, so every test draws with the half-float table", h.gpu.adapter_name());
        return;
    }
    let half = skyscatter_gpu::Gpu::without_features(wgpu::Features::FLOAT32_FILTERABLE).unwrap();
    let mut renderer = skyscatter_gpu::SkyRenderer::new(&half.device, &half.queue, wgpu::TextureFormat::Rgba32Float);
    for name in ["earth", "earth-moonlit"] {
        let s = scene(name, 160, 90);
        let f32_picture = h.render(&s);
        let half_picture = skyscatter_gpu::headless::render_image(&half, &mut renderer, &s).unwrap();
        assert_eq!(half_picture.path, Path::Lut, "{name}");
        let worst = largest_relative_difference(&half_picture, &f32_picture, name);
        eprintln!("{name}: without f32 filtering {worst:.2e} from the picture with it (relative, largest)");
        assert!(worst <= 2e-3, "{name}: half-float table differs from f32 by {worst:e} (relative)");
    }
}

/// Ten times the `earth` preset's air: the tables sum the most scattering orders there
/// (`MAX_SCATTERING_ORDERS`, 24), where `earth` needs 8 and `mars` 9; the GPU's order passes
/// alternate two slots, and this and `mars` draw both parities of the finishing pass.
#[test]
fn thick_air_over_a_bright_ground() {
    let mut s = scene("earth", 160, 90);
    s.suns[0].elevation_deg = 20.0;
    s.bodies[0].albedo = skyscatter::units::Spectrum::splat(0.6);
    for c in &mut s.bodies[0].atmosphere.as_mut().unwrap().constituents {
        c.strength *= 10.0;
    }
    let orders = skyscatter::multiple_scattering::scattering_orders(s.bodies[0].atmosphere.as_ref().unwrap());
    assert_eq!(orders, skyscatter::multiple_scattering::MAX_SCATTERING_ORDERS);
    check("thick-air", &s, Path::Lut);
}

#[test]
fn earth_equirect() {
    let mut s = scene("earth", 128, 64);
    s.camera.model = CameraModel::Equirect;
    check("earth-equirect", &s, Path::Lut);
}

#[test]
fn seed() {
    check("seed", &scene("seed", 160, 90), Path::Lut);
}

#[test]
fn mars() {
    check("mars", &scene("mars", 160, 90), Path::Lut);
}

#[test]
fn earth_orbit() {
    check("earth-orbit", &scene("earth-orbit", 160, 90), Path::RayMarch);
}

#[test]
fn lunar_eclipse() {
    check("lunar-eclipse", &scene("lunar-eclipse", 160, 90), Path::RayMarch);
}

/// A moonlit night: the Moon is the scene's second light (`lit_bodies`), its light not blocked
/// by the Moon itself. The LUT path takes it (the full-azimuth sky-view table over both lights),
/// and the march still can; both against the CPU's march.
#[test]
fn earth_moonlit() {
    let mut s = scene("earth-moonlit", 160, 90);
    // Half the sky round, the Moon out of the frame: its disc, 10⁵ times the sky's radiance,
    // would leave only itself among the bright pixels of the mean relative error.
    s.camera.view_azimuth_deg = 351.0;
    check("earth-moonlit", &s, Path::Lut);
    s.render.path = RenderPath::March;
    check("earth-moonlit-march", &s, Path::RayMarch);
}

/// The Moon drawn over the sky-view table: its surface, lit by the sun through the shader's
/// `surface_radiance`, where a sky ray meets it in space. A 4° field puts the Moon's 0.52°
/// across 21 pixels; the bright pixels are then the Moon's (its rim's few pixels, where f32 and
/// f64 may disagree on a hit, are within the 1 % mean).
#[test]
fn earth_moonlit_toward_the_moon() {
    let mut s = scene("earth-moonlit", 160, 90);
    s.camera.fov_deg = Some(4.0);
    s.camera.view_elevation_deg = 40.0;
    s.camera.view_azimuth_deg = 171.0;
    check("earth-moonlit-moon", &s, Path::Lut);
}

/// Two suns at different azimuths (`binary-sunset`, the companion a black body): the
/// full-azimuth table, each sun's light, aureole and twilight in it, all round.
#[test]
fn binary_sunset() {
    let mut s = scene("binary-sunset", 128, 64);
    s.camera.model = CameraModel::Equirect;
    check("binary-sunset", &s, Path::Lut);
}

/// Three lights, as many as the GPU takes (`MAX_LIGHTS`): the binary sunset with a dated Moon
/// (a full Moon 50° up, 13° from opposition), looking at the Moon's side of the sky.
#[test]
fn three_lights() {
    let mut s = scene("binary-sunset", 160, 90);
    assert!(skyscatter::solar_position::add_the_moon(&mut s, "2026-12-24T22:00:00Z", 48.85, 2.35).unwrap());
    assert_eq!(skyscatter::lit_bodies::scene_lights(&s).len(), skyscatter_gpu::constants::MAX_LIGHTS);
    s.camera.view_azimuth_deg = 180.0;
    check("three-lights", &s, Path::Lut);
}

/// The ray-march path on a scene the LUT path would take: the two GPU paths agree with the same
/// reference.
#[test]
fn earth_ray_march_path() {
    let mut s = scene("earth", 160, 90);
    s.render.path = RenderPath::March;
    check("earth-march", &s, Path::RayMarch);
}

/// Spectral rendering on the GPU: one frame per batch of three wavelengths, combined in XYZ on
/// the host, against the CPU's `SpectralRenderer` over the march. Same thresholds; the PSNR is
/// taken on the photometric tone map the spectral pictures use (EV100 13).
#[test]
fn spectral_earth_matches_cpu() {
    use skyscatter::compare::compare_images;
    use skyscatter::render::{SpectralRenderer, ToneMap};
    use skyscatter::spectrum::SpectralSampling;
    let Some(h) = harness("spectral_earth_matches_cpu") else { return };
    let mut s = scene("earth", 128, 72);
    s.suns[0].elevation_deg = 30.0;
    s.camera.view_elevation_deg = 20.0;
    let sampling = SpectralSampling::even(6).unwrap();
    let gpu = {
        let mut renderer = h.renderer.lock().unwrap_or_else(|e| e.into_inner());
        skyscatter_gpu::headless::render_spectral(&h.gpu, &mut renderer, &s, &sampling).unwrap()
    };
    let mut reference = s.clone();
    reference.render.path = RenderPath::March;
    let contexts: Vec<skyscatter::Context> = sampling
        .batches()
        .iter()
        .map(|b| skyscatter::Context::new(sampling.batch_scene(&reference, *b).unwrap()).unwrap())
        .collect();
    let cpu = SpectralRenderer::new(&contexts, &sampling).unwrap();
    let expected =
        skyscatter::render::RowSource::render_rows(&cpu, 0, 72, &std::sync::atomic::AtomicBool::new(false)).unwrap();
    let d = compare_images(&gpu.pixels, &expected, ToneMap::photometric(13.0, 0.0), 0.01);
    eprintln!("spectral earth: PSNR {:.1} dB, mean relative error {:.3} %", d.psnr_db, d.mean_relative_error * 100.0);
    assert!(d.psnr_db >= MIN_PSNR_DB && d.mean_relative_error <= MAX_MEAN_RELATIVE_ERROR, "{d:?}");
}

/// The GPU's spectral pictures carry each pixel's scotopic luminance (the EXR's `Y_scotopic`),
/// weighted as the CPU's `SpectralRenderer` weights it (`SpectralSampling::scotopic_weights`),
/// and it is the CPU's. Bound: the pictures' mean relative error of 1 %, over pixels brighter
/// than 1 % of the brightest. The scotopic luminance is a positive sum of the same
/// per-wavelength frames the colour is made of, so it inherits their f32 and sky-view-table
/// error: the three-channel pictures agree to 0.2–0.3 % in mean, the spectral colour of this
/// sky to 0.54 % (`spectral_earth_matches_cpu`; printed here beside it), its scotopic luminance
/// to 0.47 % (lavapipe). 1 % is twice that, while a batch left out or counted twice, or V
/// weighting in place of V′ (a blue sky's S/P is near 2), costs tens of percent.
#[test]
fn spectral_scotopic_luminance_matches_cpu() {
    use skyscatter::compare::compare_images;
    use skyscatter::render::{RowSource, SpectralRenderer, ToneMap};
    use skyscatter::spectrum::SpectralSampling;
    let Some(h) = harness("spectral_scotopic_luminance_matches_cpu") else { return };
    let mut s = scene("earth", 64, 36);
    s.suns[0].elevation_deg = 30.0;
    s.camera.view_elevation_deg = 20.0;
    let sampling = SpectralSampling::even(6).unwrap();
    let gpu = {
        let mut renderer = h.renderer.lock().unwrap_or_else(|e| e.into_inner());
        skyscatter_gpu::headless::render_spectral(&h.gpu, &mut renderer, &s, &sampling).unwrap()
    };
    assert!(gpu.has_scotopic(), "a GPU spectral picture without its scotopic luminance");
    let mut reference = s.clone();
    reference.render.path = RenderPath::March;
    let contexts: Vec<skyscatter::Context> = sampling
        .batches()
        .iter()
        .map(|b| skyscatter::Context::new(sampling.batch_scene(&reference, *b).unwrap()).unwrap())
        .collect();
    let cpu = SpectralRenderer::new(&contexts, &sampling).unwrap();
    let (expected_rgb, expected) =
        cpu.render_rows_with_scotopic(0, 36, &std::sync::atomic::AtomicBool::new(false)).unwrap();
    let expected = expected.expect("the CPU's spectral picture has a scotopic luminance");
    let (_, actual) = gpu.render_rows_with_scotopic(0, 36, &std::sync::atomic::AtomicBool::new(false)).unwrap();
    let actual = actual.unwrap();
    assert_eq!(actual.len(), expected.len());
    let floor = 0.01 * expected.iter().copied().fold(0.0, f32::max) as f64;
    let errors: Vec<f64> = actual
        .iter()
        .zip(&expected)
        .filter(|(_, &e)| e as f64 > floor)
        .map(|(&a, &e)| (a as f64 / e as f64 - 1.0).abs())
        .collect();
    let mean = errors.iter().sum::<f64>() / errors.len() as f64;
    let max = errors.iter().copied().fold(0.0, f64::max);
    let colour = compare_images(&gpu.pixels, &expected_rgb, ToneMap::photometric(13.0, 0.0), 0.01);
    eprintln!(
        "spectral scotopic luminance: mean relative error {:.3} %, max {:.3} % over {} pixels (colour: {:.3} %)",
        mean * 100.0,
        max * 100.0,
        errors.len(),
        colour.mean_relative_error * 100.0
    );
    assert!(errors.len() > actual.len() / 2, "{} bright pixels of {}", errors.len(), actual.len());
    assert!(mean <= MAX_MEAN_RELATIVE_ERROR, "mean relative error {mean}");
}

/// A camera exactly on the ground (altitude 0): the GPU lifts it a few f32 steps (the CPU's rule
/// of `geometry::ray_hits_sphere` is below f32 resolution) and must draw the CPU's picture with
/// no black sky pixel, on the LUT path and in an equirect panorama.
#[test]
fn earth_at_0_m() {
    let mut s = scene("earth", 128, 64);
    s.observer.altitude_m = 0.0;
    s.suns[0].elevation_deg = 30.0;
    s.camera.model = CameraModel::Equirect;
    s.camera.view_elevation_deg = 0.0;
    let Some(h) = harness("earth-at-0-m") else { return };
    let gpu = h.render(&s);
    // Rows above the horizon row of a 2:1 equirect: the upper half, less one row for the horizon.
    let black = gpu.pixels[..(s.camera.width * (s.camera.height / 2 - 1)) as usize]
        .iter()
        .filter(|p| p.iter().any(|c| *c <= 0.0))
        .count();
    assert_eq!(black, 0, "{black} black sky pixels at 0 m");
    check("earth-at-0-m", &s, Path::Lut);
}

#[test]
fn the_atmosphere_tables_follow_the_bodies() {
    // `record` rebuilds the atmosphere tables only when the bodies changed (renderer.rs). One
    // renderer draws the ground at albedo 0.1, then at 0.6 (the ground's light is in the
    // scattering orders' tables), then 0.6 again (tables reused): each must be, bit for bit,
    // what a fresh renderer draws.
    use skyscatter::units::Spectrum;
    use skyscatter_gpu::headless::render_image;
    let Some(h) = harness("the_atmosphere_tables_follow_the_bodies") else { return };
    let dark = scene("earth", 48, 24);
    let mut bright = dark.clone();
    bright.bodies[0].albedo = Spectrum::splat(0.6);
    let fresh = |s: &Scene| {
        let mut r = skyscatter_gpu::SkyRenderer::new(&h.gpu.device, &h.gpu.queue, wgpu::TextureFormat::Rgba32Float);
        render_image(&h.gpu, &mut r, s).unwrap().pixels
    };
    let mut shared = h.renderer.lock().unwrap_or_else(|e| e.into_inner());
    let mut draw = |s: &Scene| render_image(&h.gpu, &mut shared, s).unwrap().pixels;
    let first = draw(&dark);
    let changed = draw(&bright);
    let again = draw(&bright);
    assert_eq!(first, fresh(&dark));
    assert_eq!(changed, fresh(&bright), "tables of the old ground reused after the albedo changed");
    assert_eq!(again, changed);
    assert_ne!(first, changed);
}

/// Totality (`solar-eclipse`) all round: the Moon's shadow on the sky-view table, the multiply
/// scattered light spread into the umbra from outside it (`ShadowSpread`), the horizon's glow.
#[test]
fn solar_eclipse() {
    let s = scene("solar-eclipse", 128, 64);
    check("solar-eclipse", &s, Path::Lut);
}

/// The same on the ray-march path, which evaluates the spread kernel at every step of every
/// pixel's ray.
#[test]
fn solar_eclipse_march() {
    let mut s = scene("solar-eclipse", 128, 64);
    s.render.path = RenderPath::March;
    check("solar-eclipse-march", &s, Path::RayMarch);
}
