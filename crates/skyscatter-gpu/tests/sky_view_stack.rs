//! The sky-view stack (`SkyRenderer::set_sun_stack`): a frame whose sun moved takes its sky-view
//! table from the stack of tables over the sun's elevation; against the same frame's table
//! marched, at elevations between the stack's slices (the worst place for an interpolation),
//! from the high sun through sunset to deep twilight, over the whole sphere of directions.
//!
//! Bounds, and why: the picture must stay the march's to the eye while the sun moves. The mean
//! relative error of linear radiance over pixels brighter than 1 % of the peak is held to the
//! project's bar for a GPU picture against the CPU's (1 %, `gpu_vs_cpu.rs`), and the PSNR of the
//! 8-bit pictures to 50 dB, ten above that bar (an RMS of 0.8 of 255 levels), and any one
//! pixel to 10 % (`MAX_RELATIVE_ERROR`). Measured: a mean of 0.6 % at worst, in deep twilight,
//! and 60 dB; 0.1 % or less by day. A wrong phase, a slice's
//! elevation off by one, the parts summed without their phase values or the ground without its
//! light cost several percent (with two slices read linearly in the logarithm instead of three
//! quadratically, the twilight cases were at 0.55 %; with 48 slices, 1 % at a sun 1.3° up).

mod common;

use common::{assert_close, harness};
use skyscatter::presets;
use skyscatter::scene::CameraModel;
use skyscatter::Scene;
use skyscatter_gpu::headless::{output_texture, read_rgba32f, render_image};

const MIN_PSNR_DB: f64 = 50.0;
const MAX_MEAN_RELATIVE_ERROR: f64 = 0.01;
/// Any one pixel brighter than 1 % of the peak. Measured: 0.5 % by day; in twilight 4–7 % in a
/// few pixels within 5° above the horizon, where the sky is shaped by the planet's shadow across
/// the long grazing rays and the stack's 16 columns are coarse (32 columns took −4.3° from 4 %
/// to 0.9 %, and would double the stack's build; 128 slices instead of 96 changed nothing).
/// The picture stays at 59 dB or more.
const MAX_RELATIVE_ERROR: f64 = 0.1;

fn scene(preset: &str, sun_elevation_deg: f64) -> Scene {
    let mut s = presets::scene(preset).unwrap();
    s.camera.width = 128;
    s.camera.height = 64;
    s.camera.model = CameraModel::Equirect;
    s.camera.fov_deg = None;
    s.render.sun_disc = false;
    s.suns[0].elevation_deg = sun_elevation_deg;
    s
}

/// The picture of `preset` at `elevation_deg` from the stack (the frame before it had the sun
/// elsewhere) and marched, exposed `exposure_ev` (None: as the preset is).
fn check(preset: &str, elevation_deg: f64, exposure_ev: Option<f64>) {
    let name = format!("{preset} at {elevation_deg}°");
    let Some(h) = harness(&name) else { return };
    let mut renderer = h.renderer.lock().unwrap_or_else(|e| e.into_inner());
    let mut at = scene(preset, elevation_deg);
    at.camera.exposure_ev = exposure_ev.unwrap_or(at.camera.exposure_ev);
    let mut before = at.clone();
    before.suns[0].elevation_deg = elevation_deg + 3.7;
    renderer.set_sun_stack(true);
    render_image(&h.gpu, &mut renderer, &before).expect("GPU render");
    let stacked = render_image(&h.gpu, &mut renderer, &at).expect("GPU render");
    renderer.set_sun_stack(false);
    let marched = render_image(&h.gpu, &mut renderer, &at).expect("GPU render");
    assert!(
        stacked.pixels != marched.pixels,
        "{name}: the stack's picture is the march's to the bit: not from the stack"
    );
    assert_close(&name, &at, &stacked.pixels, &marched.pixels, MIN_PSNR_DB, MAX_MEAN_RELATIVE_ERROR);
    let worst = worst_relative_error(&stacked.pixels, &marched.pixels);
    eprintln!("{name}: worst relative error {:.2} %", worst * 100.0);
    assert!(worst <= MAX_RELATIVE_ERROR, "{name}: worst relative error {worst} (ceiling {MAX_RELATIVE_ERROR})");
}

/// The largest |a − b| / b over the pixels and channels, b floored at 1 % of the peak (the
/// pixels `assert_close` calls bright, and none in the dark below them).
fn worst_relative_error(actual: &[[f32; 3]], expected: &[[f32; 3]]) -> f64 {
    let peak = expected.iter().flatten().fold(0.0f32, |m, &v| m.max(v)) as f64;
    let floor = 0.01 * peak;
    actual
        .iter()
        .flatten()
        .zip(expected.iter().flatten())
        .map(|(&a, &b)| (a as f64 - b as f64).abs() / (b as f64).max(floor))
        .fold(0.0, f64::max)
}

#[test]
fn earth_high_and_low_sun() {
    for e in [52.3, 17.1, 4.6, 1.3, 0.3] {
        check("earth", e, Some(0.0));
    }
}

/// Sunset and twilight, each exposed so that the picture shows its sky (12 stops up at −9°,
/// as `gpu_vs_cpu.rs` does).
#[test]
fn earth_sunset_and_twilight() {
    for (e, ev) in [(-0.8, 4.0), (-4.3, 8.0), (-9.1, 12.0), (-14.2, 16.0)] {
        check("earth", e, Some(ev));
    }
}

/// Other air, the camera 10 km up (the table's rows follow its horizon), and a night whose
/// light is the airglow layer's and the sky's background (the stack's rest).
#[test]
fn mars_the_seed_an_aircraft_and_the_night() {
    for (preset, e) in [("mars", 33.3), ("mars", 2.9), ("seed", 11.4), ("aircraft", 3.3), ("aircraft", -2.2)] {
        check(preset, e, Some(0.0));
    }
    check("earth-night", -31.7, None);
}

/// Off again (Play paused), the next `record_view` marches the table the stack gave: the frame
/// is the march's to the bit.
#[test]
fn turned_off_the_stack_gives_way_to_the_march() {
    let Some(h) = harness("turned off") else { return };
    let mut renderer = h.renderer.lock().unwrap_or_else(|e| e.into_inner());
    let at = scene("earth", 7.7);
    let mut before = at.clone();
    before.suns[0].elevation_deg = 8.1;
    let view = |renderer: &skyscatter_gpu::SkyRenderer| {
        let texture = output_texture(&h.gpu.device, 128, 64);
        let mut encoder = h.gpu.device.create_command_encoder(&Default::default());
        renderer.record_view(&mut encoder, &texture.create_view(&Default::default()));
        h.gpu.queue.submit([encoder.finish()]);
        read_rgba32f(&h.gpu, &texture, 128, 64)
    };
    renderer.set_sun_stack(true);
    render_image(&h.gpu, &mut renderer, &before).expect("GPU render");
    renderer.update(&at).expect("update");
    let stacked = view(&renderer);
    renderer.set_sun_stack(false);
    let marched_again = view(&renderer);
    let marched = render_image(&h.gpu, &mut renderer, &at).expect("GPU render");
    assert!(stacked != marched.pixels, "the first frame was not from the stack");
    assert!(marched_again == marched.pixels, "the frame after the stack was turned off is not the march's");
}
