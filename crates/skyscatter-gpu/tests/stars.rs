//! The scene's stars on the GPU (`point_splats.rs`, `draw_point_splats.wgsl`) against the CPU
//! reference (`render::PointSplats`): the same stars (both take them from the core's
//! `stars_seen_in`, in f64), drawn by the GPU from f32 directions into a float texture by the
//! blend unit, in f32 on a device that blends it (lavapipe does), else in half floats.
//!
//! What is compared, and the bounds:
//! - The picture's energy Σ L Ω (Ω each pixel's exact solid angle, `CameraRig::
//!   pixel_solid_angle`) within 10⁻³ relative per channel. The tent weights of a star sum to 1
//!   wherever f32 puts it (a 10⁻⁵-pixel shift moves energy between pixels, not out of the
//!   picture, but at its edge), the GPU's solid angles are the CPU's to 10⁻⁶
//!   (`camera_pixel_solid_angle`), and each blend rounds a texel to 2⁻²⁴ in f32; in half floats
//!   to 11 bits, which lavapipe truncates (3.5·10⁻⁴ lost on average per blend, and a texel of
//!   the 160 × 90 picture takes one or two): the same bound holds for the half-float fallback.
//!   Measured on lavapipe: 2·10⁻⁷ (f32), 4·10⁻⁴ (half floats).
//! - Per pixel, by the comparison helpers: mean relative error ≤ 10⁻³ over the pixels above 1 %
//!   of the brightest. A 10⁻⁵-pixel shift changes a share of tent weight w by 10⁻⁵/w relative,
//!   10⁻³ for the smallest shares that reach the 1 % floor; half floats add their roundings.
//!   PSNR ≥ 60 dB with the exposure set for the stars, where one level's difference on a
//!   tenth of the star pixels would be 58 dB.
//!
//! The scene is the `earth` preset at 22:00 UT on 24 December 2026 over Paris: the Sun 57°
//! below the horizon (the sky 10⁻¹⁷ of the stars' light), no Moon. The night sky's background
//! (`StarSky::background_s10`; tests/night_sky.rs) is set to 0: these tests measure the stars.

mod common;

use common::{assert_close, cpu_reference, harness};
use glam::DVec3;
use skyscatter::render::CameraRig;
use skyscatter::scene::{CameraModel, StarSky};
use skyscatter::{presets, Scene};
use skyscatter_gpu::headless::{display_texture, read_rgba8, tone_map_buffer, DISPLAY_FORMAT};

const TIME: &str = "2026-12-24T22:00:00Z";
const LATITUDE_DEG: f64 = 48.85;
const LONGITUDE_DEG: f64 = 2.35;

const MAX_ENERGY_ERROR: f64 = 1e-3;
const MIN_PSNR_DB: f64 = 60.0;
const MAX_MEAN_RELATIVE_ERROR: f64 = 1e-3;

fn starry_night(width: u32, height: u32, model: CameraModel) -> Scene {
    let mut s = presets::scene("earth").unwrap();
    s.stars = Some(StarSky {
        time: TIME.into(),
        latitude_deg: LATITUDE_DEG,
        longitude_deg: LONGITUDE_DEG,
        limiting_magnitude: 6.5,
        background_s10: 0.0,
    });
    s.observer.moon = false;
    skyscatter::solar_position::place_by_date(&mut s, TIME, LATITUDE_DEG, LONGITUDE_DEG).unwrap();
    (s.camera.width, s.camera.height) = (width, height);
    s.camera.model = model;
    s.camera.view_elevation_deg = 40.0;
    s
}

/// Σ L Ω over the picture, per channel. units: W m⁻² nm⁻¹.
fn energy(pixels: &[[f32; 3]], rig: &CameraRig) -> DVec3 {
    let mut sum = DVec3::ZERO;
    for j in 0..rig.height {
        for i in 0..rig.width {
            let Some(omega) = rig.pixel_solid_angle(i, j) else { continue };
            let p = pixels[(j * rig.width + i) as usize];
            sum += DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64) * omega;
        }
    }
    sum
}

fn sci(v: DVec3) -> String {
    format!("({:.6e}, {:.6e}, {:.6e})", v.x, v.y, v.z)
}

/// The exposure (EV above the scene's tone map) that puts the brightest pixel of `pixels` at
/// the curve's input 4 (white), so that stars 1 % as bright show at a fifth of full scale.
fn exposure_for_stars(pixels: &[[f32; 3]]) -> f64 {
    let peak = pixels.iter().flatten().fold(0.0f32, |m, &v| m.max(v)) as f64;
    assert!(peak > 0.0, "no stars in the picture");
    (4.0 / (skyscatter::render::EXPOSURE_AT_0_EV * peak)).log2()
}

/// The GPU picture against the CPU's march: energy and per-pixel agreement.
fn check(name: &str, scene: Scene) {
    let Some(h) = harness(name) else { return };
    let gpu = h.render(&scene);
    let drawn = h.renderer.lock().unwrap().stars_drawn();
    compare(name, scene, &gpu.pixels, drawn);
}

fn compare(name: &str, mut scene: Scene, gpu: &[[f32; 3]], drawn: u32) {
    let cpu = cpu_reference(&scene);
    let rig = CameraRig::from_scene(&scene);
    let (e_gpu, e_cpu) = (energy(gpu, &rig), energy(&cpu, &rig));
    let error = ((e_gpu - e_cpu) / e_cpu).abs().max_element();
    let lit = cpu.iter().filter(|p| p.iter().any(|&c| c > 0.0)).count();
    eprintln!(
        "{name}: {drawn} stars, {lit} lit pixels; energy GPU {}, CPU {} W m^-2 nm^-1, relative {error:.2e}",
        sci(e_gpu),
        sci(e_cpu)
    );
    assert!(drawn > 0 && lit > 100, "{name}: too few stars to compare ({drawn} stars, {lit} pixels)");
    assert!(error <= MAX_ENERGY_ERROR, "{name}: energy differs by {error:e} (bound {MAX_ENERGY_ERROR:e})");
    scene.camera.exposure_ev = exposure_for_stars(&cpu);
    assert_close(name, &scene, gpu, &cpu, MIN_PSNR_DB, MAX_MEAN_RELATIVE_ERROR);
}

#[test]
fn starry_night_perspective_matches_the_cpu() {
    check("stars-perspective", starry_night(160, 90, CameraModel::Perspective));
}

/// A device that cannot blend f32 (WebGPU without `float32-blendable`) adds the stars in half
/// floats, scaled into their range by `star_radiance_scale`: the same bounds (see the module
/// docs).
#[test]
fn starry_night_in_half_floats_matches_the_cpu() {
    let Some(h) = harness("stars-half-floats") else { return };
    let (device, queue) = pollster::block_on(h.gpu.adapter.request_device(&wgpu::DeviceDescriptor::default()))
        .expect("a device without optional features");
    assert!(!device.features().contains(wgpu::Features::FLOAT32_BLENDABLE));
    let gpu = skyscatter_gpu::Gpu {
        instance: h.gpu.instance.clone(),
        adapter: h.gpu.adapter.clone(),
        device,
        queue,
        timestamps: false,
    };
    let mut renderer = skyscatter_gpu::SkyRenderer::new(&gpu.device, &gpu.queue, wgpu::TextureFormat::Rgba32Float);
    assert_eq!(renderer.star_radiance_format(), wgpu::TextureFormat::Rgba16Float);
    let scene = starry_night(160, 90, CameraModel::Perspective);
    let image = skyscatter_gpu::headless::render_image(&gpu, &mut renderer, &scene).unwrap();
    compare("stars-half-floats", scene, &image.pixels, renderer.stars_drawn());
}

/// The whole sky: the columns wrap, the zenith row keeps the shares beyond it, each row's band
/// has its own solid angle, and the stars low in the east and west come through the most air.
#[test]
fn starry_night_equirect_matches_the_cpu() {
    let mut s = starry_night(128, 64, CameraModel::Equirect);
    s.camera.view_elevation_deg = 0.0;
    check("stars-equirect", s);
}

/// An all-sky fisheye looking up: the GPU's closed-form Jacobian against the CPU's central
/// differences, and the circle's rim.
#[test]
fn starry_night_fisheye_matches_the_cpu() {
    let mut s = starry_night(96, 96, CameraModel::Fisheye);
    s.camera.view_elevation_deg = 90.0;
    check("stars-fisheye", s);
}

/// The display pass (`record_display`, the web viewer's canvas) draws the stars the compute
/// pass draws: both add the same texel of the star radiance texture; they differ only in where
/// the tone curve runs (f32 on the GPU, f64 on the host), at most one 8-bit level.
#[test]
fn the_display_pass_draws_the_stars() {
    let Some(h) = harness("the_display_pass_draws_the_stars") else { return };
    let mut scene = starry_night(160, 90, CameraModel::Perspective);
    // The stars as they are, not as the dark-adapted eye would see them (tests/display.rs).
    scene.camera.night_vision = skyscatter::night_vision::NightVision::Off;
    let compute = h.render(&scene);
    assert_eq!(compute.path, skyscatter_gpu::Path::Lut, "the display pass draws the LUT path");
    scene.camera.exposure_ev = exposure_for_stars(&compute.pixels);
    let tone = common::tone_map(&scene);
    let expected: Vec<[u8; 3]> = compute.pixels.iter().map(|&l| tone.apply(l)).collect();

    let mut renderer = h.renderer.lock().unwrap_or_else(|e| e.into_inner());
    renderer.add_display_format(DISPLAY_FORMAT);
    renderer.update(&scene).unwrap();
    let texture = display_texture(&h.gpu.device, 160, 90);
    let view = texture.create_view(&Default::default());
    let tone_buffer = tone_map_buffer(&h.gpu.device, &tone);
    let mut encoder = h.gpu.device.create_command_encoder(&Default::default());
    assert!(renderer.record_display(&mut encoder, &view, DISPLAY_FORMAT, &tone_buffer, true), "not drawn");
    h.gpu.queue.submit([encoder.finish()]);
    let drawn = read_rgba8(&h.gpu, &texture, 160, 90);
    drop(renderer);

    let worst = drawn
        .iter()
        .zip(&expected)
        .flat_map(|(a, e)| (0..3).map(move |c| (i32::from(a[c]) - i32::from(e[c])).abs()))
        .max()
        .unwrap();
    let lit = expected.iter().filter(|p| p.iter().any(|&c| c > 20)).count();
    eprintln!("display: {lit} star pixels above level 20, largest difference {worst} of 255");
    assert!(lit > 50, "a dark picture proves nothing ({lit} star pixels)");
    assert!(worst <= 1, "the display pass differs from the compute pass by {worst} levels");

    // Automatic exposure meters the pixels the display draws, stars included, as the core
    // meters the picture (`ToneMap::metered`): the same samples of the same values, within f32
    // logarithms. Without the stars the meter would see only the sky, 10⁻¹⁷ as bright.
    scene.camera.auto_exposure = true;
    let tone = tone.with_auto_exposure(true);
    let (w, h_px) = (scene.camera.width, scene.camera.height);
    let expected = tone.metered(&compute.pixels, w, h_px).exposure;
    let mut starless = scene.clone();
    starless.stars = None;
    let without_stars = tone.metered(&h.render(&starless).pixels, w, h_px).exposure;
    let mut renderer = h.renderer.lock().unwrap_or_else(|e| e.into_inner());
    renderer.update(&scene).unwrap();
    let tone_buffer = tone_map_buffer(&h.gpu.device, &tone);
    let mut encoder = h.gpu.device.create_command_encoder(&Default::default());
    // Every table recorded again: the renderer is shared with the other tests of this file,
    // which run beside this one, and one of them (the spectral stars) leaves tables of other
    // channels behind it.
    assert!(renderer.record_display(&mut encoder, &view, DISPLAY_FORMAT, &tone_buffer, true), "not drawn");
    h.gpu.queue.submit([encoder.finish()]);
    drop(renderer);
    let bytes = skyscatter_gpu::headless::copy_buffer_to_host(&h.gpu, &tone_buffer);
    let metered = f64::from(bytemuck::cast_slice::<u8, f32>(&bytes)[4]);
    eprintln!("display: metered {metered:.5e}, core {expected:.5e}, without stars {without_stars:.5e}");
    assert!((metered / expected - 1.0).abs() < 1e-3, "GPU metered {metered}, the core {expected}");
    assert!((without_stars / expected - 1.0).abs() > 0.01, "the stars did not count in the metering");
}

/// Spectral frames (one scene per three wavelengths, summed in XYZ) carry each batch's stars at
/// its wavelengths: the GPU's against the CPU's `SpectralRenderer`, the luminance's energy and
/// the picture, with the bounds above.
#[test]
fn spectral_stars_match_the_cpu() {
    use skyscatter::render::{RowSource, SpectralRenderer, ToneMap};
    use skyscatter::spectrum::SpectralSampling;
    let Some(h) = harness("spectral_stars_match_the_cpu") else { return };
    let s = starry_night(128, 72, CameraModel::Perspective);
    let sampling = SpectralSampling::even(6).unwrap();
    let gpu = {
        let mut renderer = h.renderer.lock().unwrap_or_else(|e| e.into_inner());
        skyscatter_gpu::headless::render_spectral(&h.gpu, &mut renderer, &s, &sampling).unwrap()
    };
    let mut reference = s.clone();
    reference.render.path = skyscatter::scene::RenderPath::March;
    let contexts: Vec<skyscatter::Context> = sampling
        .batches()
        .iter()
        .map(|b| skyscatter::Context::new(sampling.batch_scene(&reference, *b).unwrap()).unwrap())
        .collect();
    let cpu = SpectralRenderer::new(&contexts, &sampling).unwrap();
    let expected = cpu.render_rows(0, 72, &std::sync::atomic::AtomicBool::new(false)).unwrap();
    let rig = CameraRig::from_scene(&s);
    let (e_gpu, e_cpu) = (energy(&gpu.pixels, &rig), energy(&expected, &rig));
    let error = ((e_gpu - e_cpu) / e_cpu).abs().max_element();
    eprintln!(
        "spectral stars: energy GPU {}, CPU {} (linear sRGB, cd m^-2 sr), relative {error:.2e}",
        sci(e_gpu),
        sci(e_cpu)
    );
    assert!(error <= MAX_ENERGY_ERROR, "spectral: energy differs by {error:e}");
    let peak = expected.iter().flatten().fold(0.0f32, |m, &v| m.max(v)) as f64;
    // The photometric curve's input is L / (1.2 · 2^EV100): the brightest pixel at 4.
    let tone = ToneMap::photometric((peak / 4.8).log2(), 0.0);
    let d = skyscatter::compare::compare_images(&gpu.pixels, &expected, tone, 0.01);
    eprintln!("spectral stars: PSNR {:.1} dB, mean relative error {:.3e}", d.psnr_db, d.mean_relative_error);
    assert!(d.psnr_db >= MIN_PSNR_DB && d.mean_relative_error <= MAX_MEAN_RELATIVE_ERROR, "{d:?}");
}

/// The host traces the stars (9,000 paths through the air, `stars_seen_in`) only when what they
/// depend on changes: a camera that turns traces none; one that moves, or other wavelengths,
/// trace again; the batches of a spectral frame are kept, so its next frame traces none.
#[test]
fn the_stars_are_traced_only_when_their_inputs_change() {
    let Some(h) = harness("the_stars_are_traced_only_when_their_inputs_change") else { return };
    let mut renderer = h.renderer.lock().unwrap_or_else(|e| e.into_inner());
    let mut s = starry_night(64, 36, CameraModel::Perspective);
    renderer.update(&s).unwrap();
    let traced = renderer.star_lists_traced();
    let stars = renderer.stars_drawn();
    assert!(stars > 1000, "{stars} stars above the horizon");
    for azimuth in [30.0, 90.0, 200.0] {
        s.camera.view_azimuth_deg = azimuth;
        s.camera.view_elevation_deg = 70.0;
        renderer.update(&s).unwrap();
    }
    assert_eq!(renderer.star_lists_traced(), traced, "a turning camera retraced the stars");
    assert_eq!(renderer.stars_drawn(), stars);
    s.observer.altitude_m += 1000.0;
    renderer.update(&s).unwrap();
    assert_eq!(renderer.star_lists_traced(), traced + 1, "a camera 1 km higher sees other stars' light");
    let sampling = skyscatter::spectrum::SpectralSampling::even(9).unwrap();
    skyscatter_gpu::headless::render_spectral(&h.gpu, &mut renderer, &s, &sampling).unwrap();
    let after_one = renderer.star_lists_traced();
    assert_eq!(after_one, traced + 1 + sampling.batches().len(), "one list per batch");
    skyscatter_gpu::headless::render_spectral(&h.gpu, &mut renderer, &s, &sampling).unwrap();
    assert_eq!(renderer.star_lists_traced(), after_one, "the second spectral frame retraced its batches");
}

/// A scene without stars draws no star pass and reads no star texel (`SceneShape::stars` off):
/// after a starry frame, the starless picture is bit for bit what a fresh renderer draws, on
/// both paths.
#[test]
fn a_picture_without_stars_is_unchanged() {
    let Some(h) = harness("a_picture_without_stars_is_unchanged") else { return };
    let mut day = presets::scene("earth").unwrap();
    (day.camera.width, day.camera.height) = (48, 27);
    let mut march = day.clone();
    march.render.path = skyscatter::scene::RenderPath::March;
    let night = starry_night(48, 27, CameraModel::Perspective);
    let fresh = |s: &Scene| {
        let mut r = skyscatter_gpu::SkyRenderer::new(&h.gpu.device, &h.gpu.queue, wgpu::TextureFormat::Rgba32Float);
        skyscatter_gpu::headless::render_image(&h.gpu, &mut r, s).unwrap().pixels
    };
    for (name, scene) in [("sky view", &day), ("march", &march)] {
        let expected = fresh(scene);
        let starry = h.render(&night);
        assert!(starry.pixels.iter().flatten().any(|&v| v > 0.0), "{name}: no stars drawn");
        let after = h.render(scene);
        assert_eq!(h.renderer.lock().unwrap().stars_drawn(), 0);
        assert!(after.pixels == expected, "{name}: a starless picture changed after a starry frame");
    }
}

/// The star radiance scale rests on a lower bound of every pixel's solid angle
/// (`min_pixel_solid_angle`): no pixel is smaller (else a texel could overflow half floats), and
/// the smallest is within 10 % of it (else faint stars lose range for nothing; 7 % at the rim
/// of a 360° fisheye, where sin θ falls to 0 within the bound's quarter-pixel margin, 0.2 % for
/// a 180° one, exact for the other models). Host only.
#[test]
fn the_smallest_pixel_bounds_every_pixel() {
    use skyscatter_gpu::renderer::{min_pixel_solid_angle, star_radiance_scale};
    for (model, width, height, fov_deg) in [
        (CameraModel::Perspective, 160, 90, 60.0),
        (CameraModel::Perspective, 7, 3, 170.0),
        (CameraModel::Equirect, 128, 64, 60.0),
        (CameraModel::Equirect, 9, 5, 60.0),
        (CameraModel::Fisheye, 96, 96, 180.0),
        (CameraModel::Fisheye, 64, 40, 360.0),
        (CameraModel::Fisheye, 33, 17, 90.0),
    ] {
        let mut s = starry_night(width, height, model);
        s.camera.fov_deg = Some(fov_deg);
        let rig = CameraRig::from_scene(&s);
        let bound = min_pixel_solid_angle(&rig);
        let smallest = (0..height)
            .flat_map(|j| (0..width).map(move |i| (i, j)))
            .filter_map(|(i, j)| rig.pixel_solid_angle(i, j))
            .fold(f64::INFINITY, f64::min);
        eprintln!("{model:?} {width}×{height} {fov_deg}°: smallest pixel {smallest:.6e} sr, bound {bound:.6e}");
        assert!(bound > 0.0 && smallest >= bound * (1.0 - 1e-9), "{model:?}: a pixel of {smallest} sr below {bound}");
        assert!(smallest <= bound * 1.1, "{model:?}: the bound {bound} is loose against {smallest}");
        // The fullest texel possible, at the scale chosen for it, is within 2¹⁴ … 2¹⁵.
        let sum = 1e-9;
        let peak = sum / bound * f64::from(star_radiance_scale(sum, &rig));
        assert!((16384.0..=32768.0).contains(&peak), "{model:?}: the fullest texel at {peak}");
    }
}
