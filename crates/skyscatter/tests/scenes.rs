//! Scenes with a known answer, rendered through the public API.

use skyscatter::render::{CameraRig, Renderer};
use skyscatter::scene::{CameraModel, MultipleScatteringMode, RenderPath};
use skyscatter::units::{Direction, Position, Spectrum};
use skyscatter::{presets, Context, Scene};
use std::sync::atomic::AtomicBool;

fn render(scene: Scene) -> (Vec<[f32; 3]>, u32, u32) {
    let ctx = Context::new(scene).unwrap();
    let rig = CameraRig::from_scene(&ctx.scene);
    let r = Renderer::new(&ctx, rig).unwrap();
    (r.render_rows(0, rig.height, &AtomicBool::new(false)).unwrap(), rig.width, rig.height)
}

fn small(mut scene: Scene, w: u32, h: u32) -> Scene {
    scene.camera.width = w;
    scene.camera.height = h;
    scene
}

#[test]
fn zero_density_gives_a_black_sky_and_unit_transmittance() {
    let mut scene = small(presets::scene("earth").unwrap(), 48, 27);
    for c in &mut scene.bodies[0].atmosphere.as_mut().unwrap().constituents {
        c.scattering = Spectrum::ZERO;
        c.absorption = Spectrum::ZERO;
    }
    scene.render.sun_disc = false;
    scene.camera.view_elevation_deg = 45.0;
    let ctx = Context::new(scene).unwrap();
    let up = ctx.radiance(Position::new(0.0, 0.0, 6_360_002.0), Direction::new(0.3, 0.1, 0.9).normalize());
    assert_eq!(up.diffuse, Spectrum::ZERO);
    assert_eq!(up.transmittance, Spectrum::ONE);
    for path in [RenderPath::March, RenderPath::SkyView] {
        let mut s = ctx.scene.clone();
        s.render.path = path;
        s.camera.view_elevation_deg = 45.0;
        let (img, _, _) = render(s);
        // Looking 45° up with a 60° field, no pixel sees the ground: all must be exactly black.
        assert!(img.iter().all(|p| *p == [0.0; 3]), "{path:?}: a lit pixel in an empty sky");
    }
}

#[test]
fn symmetric_scene_renders_mirror_symmetric() {
    // Looking straight toward the sun's azimuth, the scene is symmetric about the vertical plane
    // through the sun: column i must equal column w−1−i. The march is deterministic and the
    // two rays of a mirrored pair differ only by reflected round-off, so 1e-6 relative.
    let mut scene = small(presets::scene("earth").unwrap(), 64, 36);
    scene.render.path = RenderPath::March;
    let (img, w, h) = render(scene);
    for j in 0..h as usize {
        for i in 0..w as usize / 2 {
            let a = img[j * w as usize + i];
            let b = img[j * w as usize + (w as usize - 1 - i)];
            for c in 0..3 {
                assert!((a[c] - b[c]).abs() <= 1e-6 * a[c].abs().max(1e-12), "({i},{j}) {a:?} vs {b:?}");
            }
        }
    }
}

/// Radiance seen from the ground of `preset` with the sun at `sun_elevation`, along a look
/// direction at `view_elevation` and `view_azimuth` from the sun.
fn sky(preset: &str, sun_elevation: f64, view_elevation: f64, view_azimuth: f64) -> Spectrum {
    let mut scene = presets::scene(preset).unwrap();
    scene.suns[0].elevation_deg = sun_elevation;
    scene.render.sun_disc = false;
    let ctx = Context::new(scene).unwrap();
    let sun_az = ctx.lights[0].direction.x.atan2(ctx.lights[0].direction.y);
    let d = Scene::direction_from_elevation_azimuth(view_elevation.to_radians(), sun_az + view_azimuth.to_radians());
    ctx.radiance(ctx.scene.observer_position(), d).diffuse
}

#[test]
fn seed_zenith_is_blue_at_noon_and_sunset_is_red() {
    let zenith = sky("seed", 60.0, 90.0, 0.0);
    assert!(zenith.z > zenith.y && zenith.y > zenith.x, "seed zenith at sun 60°: {zenith:?}");
    let toward_sun = sky("seed", 0.5, 2.0, 0.0);
    assert!(toward_sun.x > toward_sun.y && toward_sun.y > toward_sun.z, "seed sunset toward the sun: {toward_sun:?}");
}

#[test]
fn every_multiple_scattering_mode_brightens_the_sky_in_order() {
    // None < LUT: higher orders add light. And all three stay within a factor 2 of each other
    // for a clear noon sky (multiple scattering is 10–45 % of it).
    let mut values = Vec::new();
    for mode in [MultipleScatteringMode::None, MultipleScatteringMode::Approx, MultipleScatteringMode::Lut] {
        let mut scene = presets::scene("earth").unwrap();
        scene.render.multiple_scattering = mode;
        scene.suns[0].elevation_deg = 45.0;
        let ctx = Context::new(scene).unwrap();
        values.push(ctx.radiance(ctx.scene.observer_position(), Direction::Z).diffuse);
    }
    assert!(values[0].z < values[2].z && values[0].z < values[1].z);
    assert!(values[2].z < 2.0 * values[0].z && values[1].z < 2.0 * values[0].z);
}

#[test]
fn sun_below_horizon_twilight_fades_through_red() {
    // With refraction on, sunlight still reaches the air just past geometric sunset, and the
    // sky toward the sun stays reddest; sun 3° below: still lit, but far dimmer than at 1° above.
    let above = sky("earth", 1.0, 3.0, 0.0);
    let below = sky("earth", -1.0, 3.0, 0.0);
    let deep = sky("earth", -6.0, 3.0, 0.0);
    assert!(below.x > 0.0 && below.x > below.z, "{below:?}");
    assert!(below.x < above.x && deep.x < below.x);
}

fn moon_disc_mean(preset: &str) -> Spectrum {
    let scene = small(presets::scene(preset).unwrap(), 160, 90);
    let (img, w, h) = render(scene);
    // The disc is the centred circle of radius h/4 (half the image height across); keep to 90 %
    // of its radius so no edge pixel half-covers space.
    let (cx, cy, r) = (w as f64 / 2.0, h as f64 / 2.0, 0.9 * h as f64 / 4.0);
    let mut sum = Spectrum::ZERO;
    let mut n = 0.0;
    for j in 0..h {
        for i in 0..w {
            let (dx, dy) = (i as f64 + 0.5 - cx, j as f64 + 0.5 - cy);
            if dx * dx + dy * dy < r * r {
                let p = img[(j * w + i) as usize];
                sum += Spectrum::new(p[0] as f64, p[1] as f64, p[2] as f64);
                n += 1.0;
            }
        }
    }
    sum / n
}

#[test]
fn eclipsed_moon_is_dim_and_red() {
    let full = moon_disc_mean("full-moon");
    let eclipsed = moon_disc_mean("lunar-eclipse");
    let ratio = full.element_sum() / eclipsed.element_sum();
    // Observed total eclipses are 10⁴–10⁶ times dimmer than the full Moon in V (Danjon scale
    // L = 0–4 spans ~ −2.5 to +4 mag below the full Moon's −12.7); the bound is 10²–10⁵.
    assert!((1e2..1e5).contains(&ratio), "full/eclipsed = {ratio:e} ({full:?} vs {eclipsed:?})");
    assert!(eclipsed.x > eclipsed.y && eclipsed.y > eclipsed.z, "eclipsed Moon not red: {eclipsed:?}");
    // The full Moon in white-ish sunlight is its regolith's colour: w 1.6× redder at 680 nm
    // than at 440 nm (the preset), the sunlight 0.77× (ASTM G-173): 1.2×, and no more than 1.6×.
    assert!(full.x > 0.0 && (1.0..1.6).contains(&(full.x / full.z)), "{full:?}");
}

/// The sky-view path against the march over a whole picture of `scene`: the same model, the
/// sky-view table's interpolation being the only difference. The thresholds are those the GPU
/// must meet against the CPU (40 dB sRGB PSNR, 1 % mean relative error over pixels above 1 % of
/// the maximum), since the GPU's LUT path shares this approximation.
fn assert_sky_view_matches_the_march(scene: Scene, label: &str) {
    let mut fast = scene.clone();
    fast.render.path = RenderPath::SkyView;
    let mut reference = scene.clone();
    reference.render.path = RenderPath::March;
    let (a, w, h) = render(fast);
    let (e, _, _) = render(reference);
    let ctx = Context::new(scene).unwrap();
    let tm = skyscatter::render::ToneMap::new(ctx.lights[0].irradiance, ctx.scene.camera.exposure_ev);
    let d = skyscatter::compare::compare_images(&a, &e, tm, 0.01);
    eprintln!("  {label}: PSNR {:.1} dB, mean relative error {:.4}", d.psnr_db, d.mean_relative_error);
    if !(d.psnr_db >= 40.0 && d.mean_relative_error <= 0.01) {
        let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("test-failures");
        let written = skyscatter::compare::write_failure_images(&dir, &format!("sky-view-{label}"), w, h, &a, &e, tm);
        panic!("{label}: {d:?}; images: {written:?}");
    }
}

#[test]
fn sky_view_path_matches_the_march() {
    // The ground is baked into the table's lower rows, so the last cases look down on it from an
    // aircraft, once in daylight and once with the sun low enough that the far ground is in
    // twilight.
    for (sun, model, altitude_m, view_elevation_deg) in [
        (60.0, CameraModel::Perspective, 2.0, 20.0),
        (2.0, CameraModel::Perspective, 2.0, 20.0),
        (20.0, CameraModel::Equirect, 2.0, 20.0),
        (40.0, CameraModel::Perspective, 10_000.0, -30.0),
        (1.0, CameraModel::Equirect, 10_000.0, 0.0),
    ] {
        let mut scene = presets::scene("earth").unwrap();
        scene.suns[0].elevation_deg = sun;
        scene.observer.altitude_m = altitude_m;
        scene.camera.model = model;
        scene.camera.view_elevation_deg = view_elevation_deg;
        (scene.camera.width, scene.camera.height) = if model == CameraModel::Equirect { (128, 64) } else { (96, 54) };
        assert_sky_view_matches_the_march(scene, &format!("sun {sun}°, {model:?}, {altitude_m} m up"));
    }
}

#[test]
fn sky_view_path_matches_the_march_with_the_moon_and_two_suns() {
    // A second light or a second body takes the full-azimuth table; the Moon is drawn over it
    // per pixel. The moonlit night toward the Moon (its aureole at the reference light) and all
    // round; a daytime Moon (two lights, the sun's aureole at the reference); two suns at
    // different azimuths, the second's aureole away from the table's crowded columns.
    let moonlit = presets::scene("earth-moonlit").unwrap();
    // The Moon, a body outside the air and a second light, leaves the sky-view path the default.
    let ctx = Context::new(moonlit.clone()).unwrap();
    assert_eq!(Renderer::path_name_for(&ctx, &CameraRig::from_scene(&ctx.scene)).unwrap(), "sky-view");
    assert_sky_view_matches_the_march(small(moonlit.clone(), 96, 54), "moonlit, toward the Moon");
    let mut all_round = small(moonlit.clone(), 128, 64);
    all_round.camera.model = CameraModel::Equirect;
    assert_sky_view_matches_the_march(all_round, "moonlit, equirect");
    let mut daytime = small(moonlit, 96, 54);
    daytime.suns[0].elevation_deg = 30.0;
    daytime.camera.exposure_ev = 0.0;
    assert_sky_view_matches_the_march(daytime, "daytime Moon");
    let mut two_suns = small(presets::scene("earth").unwrap(), 128, 64);
    two_suns.camera.model = CameraModel::Equirect;
    two_suns.suns[0].elevation_deg = 3.0;
    let mut second = two_suns.suns[0].clone();
    (second.elevation_deg, second.azimuth_deg) = (8.0, 250.0);
    second.irradiance = Spectrum::new(1.2, 0.9, 0.5);
    two_suns.suns.push(second);
    assert_sky_view_matches_the_march(two_suns, "two suns");
}

#[test]
fn reference_mode_is_deterministic() {
    // Seeded per ray: the same inputs give the same bits, run after run and thread after thread.
    let mut scene = presets::scene("earth-reference").unwrap();
    scene.render.multiple_scattering = MultipleScatteringMode::Reference;
    let mut ctx = Context::new(scene).unwrap();
    ctx.reference = skyscatter::reference::ReferenceSettings::for_pictures();
    let o = ctx.snap_to_surface(Position::new(0.0, 0.0, 6_360_000.0));
    let d = Direction::new(0.3, 0.2, 0.9).normalize();
    let a = ctx.radiance(o, d).diffuse;
    let b = std::thread::spawn(move || ctx.radiance(o, d).diffuse).join().unwrap();
    assert_eq!(a.to_array().map(f64::to_bits), b.to_array().map(f64::to_bits));
}

/// A camera exactly on the ground (altitude 0) sees the same sky on every path: round-off at
/// r = R once made about half the rising rays of the sky-view table "hit" the ground they start
/// on, and drew them black. Every upper-hemisphere pixel must be lit, and the sky-view path must
/// agree with the march there as it does 2 m up (`sky_view_path_matches_the_march`: 0.5 %, here
/// 2 % per pixel for the table's interpolation at the horizon rows).
#[test]
fn a_camera_at_0_m_sees_the_whole_sky_on_every_path() {
    for (model, width, height) in [(CameraModel::Equirect, 128, 64), (CameraModel::Perspective, 64, 36)] {
        let mut scene = small(presets::scene("earth").unwrap(), width, height);
        scene.observer.altitude_m = 0.0;
        scene.suns[0].elevation_deg = 30.0;
        scene.render.sun_disc = false;
        scene.camera.model = model;
        scene.camera.view_elevation_deg = if model == CameraModel::Equirect { 0.0 } else { 20.0 };
        let mut images = Vec::new();
        for path in [RenderPath::SkyView, RenderPath::March] {
            let mut s = scene.clone();
            s.render.path = path;
            let ctx = Context::new(s).unwrap();
            let rig = CameraRig::from_scene(&ctx.scene);
            let r = Renderer::new(&ctx, rig).unwrap();
            let img = r.render_rows(0, rig.height, &AtomicBool::new(false)).unwrap();
            let up = ctx.scene.observer_position().normalize();
            let (mut sky, mut black) = (0, 0);
            for j in 0..height {
                for i in 0..width {
                    let Some(d) = rig.ray(i, j) else { continue };
                    if d.dot(up) > 1e-3 {
                        sky += 1;
                        black += usize::from(img[(j * width + i) as usize].iter().any(|c| *c <= 0.0));
                    }
                }
            }
            assert!(sky > 0);
            assert_eq!(black, 0, "{model:?} {path:?}: {black} of {sky} sky pixels are black at 0 m");
            images.push((img, up, rig));
        }
        let (sv, march) = (&images[0].0, &images[1].0);
        let rig = images[0].2;
        for j in 0..height {
            for i in 0..width {
                let Some(d) = rig.ray(i, j) else { continue };
                if d.dot(images[0].1) > 0.02 {
                    let k = (j * width + i) as usize;
                    for c in 0..3 {
                        let rel = (sv[k][c] / march[k][c] - 1.0).abs();
                        assert!(
                            rel < 0.02,
                            "{model:?} ({i},{j}) channel {c}: sky view {} vs march {}",
                            sv[k][c],
                            march[k][c]
                        );
                    }
                }
            }
        }
    }
}
