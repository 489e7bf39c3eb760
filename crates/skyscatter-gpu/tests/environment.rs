//! `SkyRenderer::record_environment` against the CPU's `skyscatter envmap` pipeline on the same
//! sky: mip 0 (the sky-view LUT or the march along each texel), every prefiltered mip, and the
//! nine SH coefficients. The GPU reads its sky from f16 tables and filters its source with the
//! hardware's seamless trilinear reads where the CPU reads each face bilinearly, so the bounds
//! are those of GPU against CPU pictures (1 %, `gpu_vs_cpu`) on the mean, with room for a few
//! texels at face edges and on the horizon's step in the maximum.

mod common;

use skyscatter::environment_map::{prefiltered_levels, sky_cube, Cube, CubeUp, GGX_SAMPLES};
use skyscatter::lighting::panorama_scene;
use skyscatter::render::{CameraRig, Renderer};
use skyscatter::spherical_harmonics::ShRadiance;
use skyscatter::units::Spectrum;
use skyscatter::{presets, Context, Scene};
use skyscatter_gpu::headless::{
    copy_buffer_to_host, environment_cube, environment_sh_buffer, read_environment_cube, render_image,
};
use skyscatter_gpu::renderer::{EnvironmentStep, EnvironmentTarget};

/// (mean, max) relative difference of two cube levels, per channel, over every texel, relative
/// to at least 1e-3 of the level's brightest texel: from orbit most of the sphere is black space
/// at 1e-7 of the lit limb, below what f16 holds to a few digits.
fn difference(a: &Cube, b: &Cube) -> (f64, f64) {
    let peak = b.faces.iter().flatten().fold(Spectrum::ZERO, |m, v| m.max(*v));
    let floor = peak * 1e-3;
    let (mut sum, mut max, mut n) = (0.0, 0.0f64, 0.0);
    for (fa, fb) in a.faces.iter().zip(&b.faces) {
        for (x, y) in fa.iter().zip(fb) {
            let d = ((*x - *y).abs() / y.max(floor).max(Spectrum::splat(1e-30))).max_element();
            sum += d;
            max = max.max(d);
            n += 1.0;
        }
    }
    (sum / n, max)
}

fn check(name: &str, scene: &Scene, size: u32, up: CubeUp, mips_checked: usize, (mean_bound, max_bound): (f64, f64)) {
    let Some(h) = common::harness(name) else { return };
    // The CPU: the same sky, light discs excluded, through the envmap pipeline.
    let ctx = Context::new(panorama_scene(scene, 4)).unwrap();
    let renderer = Renderer::new(&ctx, CameraRig::from_scene(&ctx.scene)).unwrap();
    let source = sky_cube(size as usize, up, |d| renderer.radiance_toward(d));
    let expected = prefiltered_levels(&source, GGX_SAMPLES);
    let expected_sh = ShRadiance::project(source.texels().map(|(c, l, w)| (up.world_from_cube(c), l, w)));

    let mut gpu_scene = scene.clone();
    gpu_scene.render.sun_disc = false;
    (gpu_scene.camera.width, gpu_scene.camera.height) = (16, 8);
    let mips = expected.len() as u32;
    let cube = environment_cube(&h.gpu.device, size, mips);
    let sh = environment_sh_buffer(&h.gpu.device);
    let target = EnvironmentTarget { cube: &cube, sh: &sh, up };
    // One lock for the frame and its environment: the tests share the renderer.
    let mut renderer = h.renderer.lock().unwrap_or_else(|e| e.into_inner());
    render_image(&h.gpu, &mut renderer, &gpu_scene).unwrap();
    let mut encoder = h.gpu.device.create_command_encoder(&Default::default());
    renderer.record_environment(&mut encoder, &target, &EnvironmentStep::schedule(&cube)).unwrap();
    h.gpu.queue.submit([encoder.finish()]);
    drop(renderer);
    let levels = read_environment_cube(&h.gpu, &cube);
    for (m, (got, want)) in levels.iter().zip(&expected).enumerate().take(mips_checked) {
        let (mean, max) = difference(got, want);
        eprintln!("{name}: mip {m} ({}²): GPU vs CPU mean {:.3} %, max {:.2} %", got.size, 100.0 * mean, 100.0 * max);
        assert!(mean <= mean_bound && max <= max_bound, "{name}: mip {m}: mean {mean}, max {max}");
    }
    let bytes = copy_buffer_to_host(&h.gpu, &sh);
    let values: &[f32] = bytemuck::cast_slice(&bytes);
    let scale = expected_sh.coefficients[0].abs().max_element();
    for k in 0..9 {
        let got = Spectrum::new(values[4 * k] as f64, values[4 * k + 1] as f64, values[4 * k + 2] as f64);
        let want = expected_sh.coefficients[k];
        assert!((got - want).abs().max_element() <= 1e-2 * scale, "{name}: L[{k}] GPU {got:?} CPU {want:?}");
    }
}

#[test]
fn the_environment_from_the_sky_view_lut_matches_the_cpu() {
    let mut scene = presets::scene("earth").unwrap();
    scene.suns[0].elevation_deg = 10.0;
    check("earth, sun 10°, y up", &scene, 32, CubeUp::Y, 6, (0.01, 0.05));
    let mut aircraft = presets::scene("aircraft").unwrap();
    aircraft.suns[0].elevation_deg = 35.0;
    check("aircraft, z up", &aircraft, 16, CubeUp::Z, 5, (0.01, 0.05));
}

#[test]
fn the_environment_by_ray_march_matches_the_cpu() {
    // From orbit the frame takes the march: the sky's cube marches each texel. The lit arc is a
    // few texels thick along the limb, where a ray grazing the solid Earth in f32 and in f64 can
    // end on either side of it: the mean stays within 0.2 % (measured), single texels there
    // differ by up to 11 %. Only mip 0 and the SH are compared: the prefilter is the LUT path's
    // (checked above), and on a 16² source of a one-texel arc the GPU's seamless trilinear reads
    // and the CPU's per-face ones spread the arc differently in the coarse levels.
    check("earth-orbit", &presets::scene("earth-orbit").unwrap(), 16, CubeUp::Y, 1, (0.02, 0.25));
}

/// Time slicing: the schedule recorded a few steps per submission gives the same cube, bit for
/// bit, as all of it in one.
#[test]
fn a_time_sliced_update_equals_a_whole_one() {
    let Some(h) = common::harness("a_time_sliced_update_equals_a_whole_one") else { return };
    let mut scene = presets::scene("earth").unwrap();
    scene.suns[0].elevation_deg = 20.0;
    (scene.camera.width, scene.camera.height) = (16, 8);
    let mut renderer = h.renderer.lock().unwrap_or_else(|e| e.into_inner());
    render_image(&h.gpu, &mut renderer, &scene).unwrap();
    let run = |renderer: &mut skyscatter_gpu::SkyRenderer, chunk: usize| {
        let cube = environment_cube(&h.gpu.device, 64, 7);
        let sh = environment_sh_buffer(&h.gpu.device);
        let target = EnvironmentTarget { cube: &cube, sh: &sh, up: CubeUp::Y };
        let schedule = EnvironmentStep::schedule(&cube);
        for steps in schedule.chunks(chunk) {
            let mut encoder = h.gpu.device.create_command_encoder(&Default::default());
            renderer.record_environment(&mut encoder, &target, steps).unwrap();
            h.gpu.queue.submit([encoder.finish()]);
        }
        (read_environment_cube(&h.gpu, &cube), copy_buffer_to_host(&h.gpu, &sh))
    };
    let whole = run(&mut renderer, usize::MAX);
    let sliced = run(&mut renderer, 3);
    assert!(whole.0 == sliced.0 && whole.1 == sliced.1, "a sliced update differs from a whole one");
}
