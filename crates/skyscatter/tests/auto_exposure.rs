//! Automatic exposure (`Camera::auto_exposure`, `ToneMap::metered`): a picture's log-average
//! luminance over the metering grid set to `AUTO_EXPOSURE_KEY`.

use skyscatter::render::{CameraRig, Renderer, ToneMap, AUTO_EXPOSURE_KEY};
use skyscatter::{presets, Context, Scene};

fn picture(name: &str, width: u32, height: u32) -> (Scene, ToneMap, Vec<[f32; 3]>) {
    let mut scene = presets::scene(name).unwrap();
    scene.camera.width = width;
    scene.camera.height = height;
    let ctx = Context::new(scene.clone()).unwrap();
    let pixels = Renderer::new(&ctx, CameraRig::from_scene(&scene))
        .unwrap()
        .render_rows(0, height, &Default::default())
        .unwrap();
    let tone_map = ToneMap::new(ctx.lights[0].irradiance, scene.camera.exposure_ev);
    (scene, tone_map, pixels)
}

/// The key is the default scene's own: metered, `earth` keeps its fixed exposure within a
/// tenth of a stop (the key is written to two digits; the metering grid samples a 320 × 180
/// picture as it would a larger one).
#[test]
fn the_default_scene_keeps_its_exposure() {
    let (_, fixed, pixels) = picture("earth", 320, 180);
    let metered = fixed.metered(&pixels, 320, 180);
    let stops = (metered.exposure / fixed.exposure).log2();
    assert!(stops.abs() < 0.1, "metered {} against fixed {}: {stops:.3} stops", metered.exposure, fixed.exposure);
}

/// A camera's automatic exposure answers the light's level, not the scene: the moonlit night
/// made 2^20 times darker or brighter gives the same picture, byte for byte but for rounding at
/// a level's edge.
#[test]
fn a_metered_picture_does_not_depend_on_the_light_s_level() {
    let (_, tone_map, pixels) = picture("earth-moonlit", 160, 90);
    let encode = |scale: f32| -> Vec<u8> {
        let scaled: Vec<[f32; 3]> = pixels.iter().map(|p| p.map(|c| c * scale)).collect();
        let t = tone_map.metered(&scaled, 160, 90);
        scaled.iter().flat_map(|&p| t.apply(p)).collect()
    };
    let base = encode(1.0);
    for scale in [2f32.powi(-20), 2f32.powi(20)] {
        let other = encode(scale);
        let differing = base.iter().zip(&other).filter(|(a, b)| a != b).count();
        let largest = base.iter().zip(&other).map(|(a, b)| a.abs_diff(*b)).max().unwrap();
        assert!(
            largest <= 1 && differing * 1000 <= base.len(),
            "×{scale}: {differing} levels differ, by up to {largest}"
        );
    }
    // And the metered log-average sits at the key.
    let t = tone_map.metered(&pixels, 160, 90);
    let y = t.log_average_luminance(&pixels, 160, 90).unwrap() * t.exposure;
    assert!((y / AUTO_EXPOSURE_KEY - 1.0).abs() < 1e-12, "{y}");
}

/// Black samples (space round a planet) are left out of the average: the lit limb is exposed as
/// a lit sky, whatever share of the frame is black. An all-black frame keeps the fixed exposure.
#[test]
fn black_samples_are_left_out() {
    let (_, tone_map, pixels) = picture("earth", 160, 90);
    let lit = tone_map.metered(&pixels, 160, 90).exposure;
    // Black out the left half: the right half's own average.
    let half: Vec<[f32; 3]> =
        pixels.iter().enumerate().map(|(k, &p)| if k % 160 < 80 { [0.0; 3] } else { p }).collect();
    let metered_half = tone_map.metered(&half, 160, 90).exposure;
    assert!(metered_half.is_finite() && metered_half > 0.0);
    // The earth frame is lit evenly enough across that either half meters within a stop.
    assert!((metered_half / lit).log2().abs() < 1.0, "{metered_half} against {lit}");
    let black = vec![[0.0f32; 3]; 160 * 90];
    assert_eq!(tone_map.metered(&black, 160, 90).exposure, tone_map.exposure);
}
