//! The LUT path drawn by the render pass into a display target (`SkyRenderer::record_display`,
//! the web viewer's canvas) against the compute pass (`record`) tone-mapped by the core's
//! `ToneMap::apply`: the same picture to within one 8-bit level. The two evaluate the same
//! `sky_view_radiance` per pixel; they differ in where the tone curve runs (f32 `exp` and `pow`
//! on the GPU against f64 on the host) and, for a perspective camera, in the ray's rounding (the
//! rasteriser's interpolation against `camera_ray`), each of which moves a value across a
//! rounding boundary by at most one level; except at the horizon, where that rounding can move a
//! pixel centre from the sky's side to the ground's.

mod common;

use skyscatter::presets;
use skyscatter::render::CameraRig;
use skyscatter_gpu::headless::{display_texture, read_rgba8, tone_map_buffer, DISPLAY_FORMAT};

#[test]
fn the_display_pass_draws_the_compute_pass_picture() {
    let Some(h) = common::harness("the_display_pass_draws_the_compute_pass_picture") else { return };
    // Daylight with the sun in view, a low sun (the disc's reach test and the refracted disc),
    // both drawn over their rectangles (`CameraRig::pixels_within`), the sun off the view's
    // axis; a view down from an aircraft away from the sun (the ground baked into the table);
    // and the cameras whose rays the fragments compute themselves (a perspective camera's are
    // interpolated from the vertex stage's): a fisheye up at the sky and a panorama.
    use skyscatter::scene::CameraModel::{Equirect, Fisheye, Perspective};
    for (name, model, sun_deg, view_deg, view_azimuth_deg, altitude_m) in [
        ("noon", Perspective, 40.0, 30.0, 12.0, 2.0),
        ("sunset", Perspective, 1.0, 5.0, -7.0, 2.0),
        ("aircraft", Perspective, 20.0, -20.0, 180.0, 10_000.0),
        ("fisheye", Fisheye, 40.0, 90.0, 0.0, 2.0),
        ("panorama", Equirect, 30.0, 0.0, 0.0, 2.0),
    ] {
        let mut scene = presets::scene("earth").unwrap();
        scene.camera.model = model;
        if model == Fisheye {
            scene.camera.fov_deg = Some(180.0);
        }
        scene.suns[0].elevation_deg = sun_deg;
        scene.suns[0].azimuth_deg = 180.0;
        scene.camera.view_azimuth_deg = view_azimuth_deg;
        scene.camera.view_elevation_deg = view_deg;
        scene.observer.altitude_m = altitude_m;
        (scene.camera.width, scene.camera.height) = (160, 90);
        let compute = h.render(&scene);
        // The sun's disc, 10⁴ times the sky's radiance, is in the first two pictures.
        let mut luminance: Vec<f64> = compute.pixels.iter().map(|l| f64::from(l[0].max(l[1]).max(l[2]))).collect();
        luminance.sort_by(f64::total_cmp);
        let sun_in_view = luminance[luminance.len() - 1] > 100.0 * luminance[luminance.len() / 2];
        // The fisheye's and the panorama's pixels (1.1° and 2.25° at this size) are several
        // times the disc, which their centre rays miss: they test the table's pixels.
        if model == Perspective {
            assert_eq!(sun_in_view, view_azimuth_deg.abs() < 90.0, "{name}: the sun in view");
        }
        let tone = common::tone_map(&scene);
        let expected: Vec<[u8; 3]> = compute.pixels.iter().map(|&l| tone.apply(l)).collect();

        let mut renderer = h.renderer.lock().unwrap_or_else(|e| e.into_inner());
        renderer.add_display_format(DISPLAY_FORMAT);
        renderer.update(&scene).unwrap();
        let texture = display_texture(&h.gpu.device, 160, 90);
        let view = texture.create_view(&Default::default());
        let tone_buffer = tone_map_buffer(&h.gpu.device, &tone);
        let mut encoder = h.gpu.device.create_command_encoder(&Default::default());
        assert!(renderer.record_display(&mut encoder, &view, DISPLAY_FORMAT, &tone_buffer, true), "{name}: not drawn");
        h.gpu.queue.submit([encoder.finish()]);
        let drawn = read_rgba8(&h.gpu, &texture, 160, 90);
        drop(renderer);

        // A pixel centre within a rounding of the horizon meets the sky in one pass and the
        // ground in the other (f32's ground test, r sin θ ≤ r_b at r ≈ 6.4e6 m, resolves the
        // horizon to about 0.003°): those pixels are left out, 0.01° either side of it.
        let rig = CameraRig::from_scene(&scene);
        let r_b = scene.bodies[0].radius_m;
        let horizon_deg = -(r_b / (r_b + altitude_m)).acos().to_degrees();
        let near_horizon = |k: usize| {
            let ray = rig.ray((k % 160) as u32, (k / 160) as u32);
            ray.is_some_and(|d| (d.z.clamp(-1.0, 1.0).asin().to_degrees() - horizon_deg).abs() < 0.01)
        };
        let mut worst = 0;
        for (k, (a, e)) in drawn.iter().zip(&expected).enumerate() {
            if near_horizon(k) {
                continue;
            }
            for c in 0..3 {
                worst = worst.max((i32::from(a[c]) - i32::from(e[c])).abs());
            }
        }
        let mean: f64 = expected.iter().map(|p| f64::from(p[0]) + f64::from(p[1]) + f64::from(p[2])).sum::<f64>()
            / (3.0 * expected.len() as f64);
        eprintln!("{name}: largest difference {worst} of 255, mean level {mean:.1}");
        assert!(mean > 20.0, "{name}: a dark picture proves nothing (mean level {mean})");
        assert!(worst <= 1, "{name}: the display pass differs from the compute pass by {worst} levels");
    }
}

/// The exposure the GPU meters (`exposure_meter.wgsl`, read back from the tone map buffer it
/// writes), against the core's `ToneMap::metered` of the CPU's picture: the same samples of the
/// same picture, within the GPU's 0.2 % of the CPU radiance and f32 logarithms (1 % bound). On
/// the LUT path `record_display` meters the sky-view table's pixels; on the march the caller's
/// picture (`record_picture_meter`). Moonlight, 2.5 millionths of sunlight, is metered as
/// brightly as the day.
#[test]
fn the_gpu_meters_the_exposure_the_cpu_meters() {
    let Some(h) = common::harness("the_gpu_meters_the_exposure_the_cpu_meters") else { return };
    let read_exposure = |buffer: &wgpu::Buffer| -> f32 {
        let bytes = skyscatter_gpu::headless::copy_buffer_to_host(&h.gpu, buffer);
        bytemuck::cast_slice::<u8, f32>(&bytes)[4]
    };
    for (name, march) in [("earth-moonlit", false), ("earth", false), ("solar-eclipse", true)] {
        let mut scene = presets::scene(name).unwrap();
        (scene.camera.width, scene.camera.height) = if march { (128, 64) } else { (160, 90) };
        scene.camera.auto_exposure = true;
        if march {
            scene.render.path = skyscatter::scene::RenderPath::March;
        }
        let (w, h_px) = (scene.camera.width, scene.camera.height);
        let tone = common::tone_map(&scene).with_auto_exposure(true);
        let expected = tone.metered(&common::cpu_reference(&scene), w, h_px).exposure;

        let mut renderer = h.renderer.lock().unwrap_or_else(|e| e.into_inner());
        renderer.add_display_format(DISPLAY_FORMAT);
        renderer.update(&scene).unwrap();
        let tone_buffer = tone_map_buffer(&h.gpu.device, &tone);
        let mut encoder = h.gpu.device.create_command_encoder(&Default::default());
        if march {
            let picture = skyscatter_gpu::headless::output_texture(&h.gpu.device, w, h_px);
            let view = picture.create_view(&Default::default());
            renderer.record(&mut encoder, &view);
            renderer.record_picture_meter(&mut encoder, &tone_buffer, &view);
        } else {
            let texture = display_texture(&h.gpu.device, w, h_px);
            let view = texture.create_view(&Default::default());
            assert!(renderer.record_display(&mut encoder, &view, DISPLAY_FORMAT, &tone_buffer, true), "{name}");
        }
        h.gpu.queue.submit([encoder.finish()]);
        drop(renderer);
        let metered = f64::from(read_exposure(&tone_buffer));
        eprintln!("{name}: GPU {metered:.5e}, CPU {expected:.5e}, fixed {:.5e}", tone.exposure);
        assert!((metered / expected - 1.0).abs() < 0.01, "{name}: GPU metered {metered}, CPU {expected}");
        assert!((metered / tone.exposure - 1.0).abs() > 0.01 || name == "earth", "{name}: nothing metered");
    }
}

/// `scene` drawn by `record_display` with `tone`: its RGB bytes (rows in order), and the tone
/// map as the GPU's meter left it.
fn drawn_in_display(
    h: &common::Harness,
    scene: &skyscatter::Scene,
    tone: &skyscatter::render::ToneMap,
) -> (Vec<u8>, skyscatter_gpu::uniforms::ToneMap) {
    let (w, h_px) = (scene.camera.width, scene.camera.height);
    let mut renderer = h.renderer.lock().unwrap_or_else(|e| e.into_inner());
    renderer.add_display_format(DISPLAY_FORMAT);
    renderer.update(scene).unwrap();
    let texture = display_texture(&h.gpu.device, w, h_px);
    let view = texture.create_view(&Default::default());
    let tone_buffer = tone_map_buffer(&h.gpu.device, tone);
    let mut encoder = h.gpu.device.create_command_encoder(&Default::default());
    assert!(renderer.record_display(&mut encoder, &view, DISPLAY_FORMAT, &tone_buffer, true), "not drawn");
    h.gpu.queue.submit([encoder.finish()]);
    let drawn = read_rgba8(&h.gpu, &texture, w, h_px).iter().flat_map(|p| p[..3].to_vec()).collect();
    drop(renderer);
    let bytes = skyscatter_gpu::headless::copy_buffer_to_host(&h.gpu, &tone_buffer);
    (drawn, *bytemuck::from_bytes(&bytes))
}

/// The largest difference between two pictures' bytes.
fn largest_difference(a: &[u8], b: &[u8]) -> i32 {
    a.iter().zip(b).map(|(&x, &y)| (i32::from(x) - i32::from(y)).abs()).max().unwrap()
}

/// Night vision on the GPU's display (`tone_map.wgsl`'s `seen`, the meter's CIE 191 m) against
/// the core's (`ToneMap::adapted` and `picture` of the CPU's picture): the rod weight the GPU
/// meters within 1 % (f32 logarithms over the same samples of radiance within 0.2 %, and m's
/// slope b = 0.33 per decade), and the picture within one 8-bit level (the tone curve's f32
/// against f64, as above). A moonlit sky is mesopic, a moonless one scotopic; at these sizes
/// the rods still resolve the pixels, so neither picture is blurred.
#[test]
fn the_display_pass_sees_the_night_as_the_core_does() {
    let Some(h) = common::harness("the_display_pass_sees_the_night_as_the_core_does") else { return };
    for (name, (w, h_px)) in [("earth-moonlit", (160, 90)), ("earth-night", (96, 96))] {
        let mut scene = presets::scene(name).unwrap();
        (scene.camera.width, scene.camera.height) = (w, h_px);
        let compute = h.render(&scene);
        assert_eq!(compute.path, skyscatter_gpu::Path::Lut, "{name}: the display pass draws the LUT path");
        let tone = common::tone_map(&scene);
        assert_eq!(tone.night_vision, skyscatter::night_vision::NightVision::Auto, "{name}: the default");
        let core = tone.adapted(&compute.pixels, w, h_px);
        assert_eq!(core.rod_blur_px, 0.0, "{name}: no blur at this size");
        let expected = core.picture(&compute.pixels, w, h_px);
        let photopic: Vec<u8> = compute.pixels.iter().flat_map(|&l| tone.apply(l)).collect();
        let (drawn, metered) = drawn_in_display(&h, &scene, &tone);
        let rods = f64::from(metered.night_vision[0]);
        let (worst, from_photopic) = (largest_difference(&drawn, &expected), largest_difference(&drawn, &photopic));
        eprintln!(
            "{name}: rod weight GPU {rods:.4}, core {:.4}; largest difference {worst} (from the photopic picture {from_photopic})",
            core.rod_weight
        );
        assert!(core.rod_weight > 0.2, "{name}: the rods must take part ({})", core.rod_weight);
        assert!((rods - core.rod_weight).abs() < 0.01, "{name}: GPU rod weight {rods}, core {}", core.rod_weight);
        assert!(from_photopic > 5, "{name}: night vision changed nothing the test can see");
        assert!(worst <= 1, "{name}: the display pass differs from the core by {worst} levels");
    }
}

/// The loss of acuity on the GPU (`rod_blur.wgsl`, dispatched by the meter's counts) against the
/// core's (`ToneMap::adapted`, `picture`): a narrow view of the moonless night, whose stars the
/// rods blur over a few pixels. The σ the GPU meters within 1 % (its adaptation luminance within
/// 0.2 % and f32 logarithms; σ ∝ 1/R moves less than L_a), the picture within two 8-bit levels
/// (one for the tone curve's f32, one for the blur's f32 sums against the core's f64).
#[test]
fn the_display_pass_blurs_what_the_rods_cannot_resolve() {
    let Some(h) = common::harness("the_display_pass_blurs_what_the_rods_cannot_resolve") else { return };
    let mut scene = presets::scene("earth-night").unwrap();
    let (w, h_px) = (200, 120);
    (scene.camera.width, scene.camera.height) = (w, h_px);
    scene.camera.model = skyscatter::scene::CameraModel::Perspective;
    (scene.camera.fov_deg, scene.camera.view_elevation_deg, scene.camera.view_azimuth_deg) = (Some(10.0), 55.0, 30.0);
    let compute = h.render(&scene);
    assert_eq!(compute.path, skyscatter_gpu::Path::Lut);
    let tone = common::tone_map(&scene);
    let core = tone.adapted(&compute.pixels, w, h_px);
    let expected = core.picture(&compute.pixels, w, h_px);
    let sharp: Vec<u8> = compute.pixels.iter().flat_map(|&l| core.apply(l)).collect();
    let (drawn, metered) = drawn_in_display(&h, &scene, &tone);
    let sigma = f64::from(metered.night_vision[3]);
    let blurred_pixels = expected.chunks(3).zip(sharp.chunks(3)).filter(|(e, s)| largest_difference(e, s) > 5).count();
    let worst = largest_difference(&drawn, &expected);
    eprintln!(
        "rods' σ: GPU {sigma:.4} px, core {:.4} px; {blurred_pixels} pixels changed by the blur; largest difference {worst}",
        core.rod_blur_px
    );
    assert!(core.rod_weight == 1.0 && core.rod_blur_px > 1.0, "{} {}", core.rod_weight, core.rod_blur_px);
    assert!((sigma / core.rod_blur_px - 1.0).abs() < 0.01, "GPU σ {sigma}, core {}", core.rod_blur_px);
    assert!(blurred_pixels > 20, "no star the blur visibly spreads ({blurred_pixels} pixels)");
    assert!(worst <= 2, "the display pass differs from the core by {worst} levels");
}
