//! Random valid scenes on the GPU renderer (the core's strategy, `random_scene.rs`): every
//! pixel of both paths finite and ≥ 0, with the scene-shape specialisation on or off. Software
//! Vulkan takes seconds per case (tables, pipelines for a new shape), so the pictures are at most
//! 16 × 8 and the cases few; `PROPTEST_CASES` runs more.

mod common;
#[path = "../../skyscatter/tests/common/random_scene.rs"]
mod random_scene;

use common::harness;
use proptest::test_runner::{TestCaseError, TestRunner};
use random_scene::{check_pixels, config, error_is_one_line_naming_a_field, scene_spec, Counts, Limits};
use skyscatter::scene::RenderPath;
use skyscatter_gpu::headless::render_image;
use std::time::Instant;

#[test]
fn gpu_scenes() {
    let Some(h) = harness("gpu_scenes") else { return };
    let counts = Counts::default();
    // The GPU has no reference mode (`validate_for_gpu` refuses it).
    let limits = Limits { max_width: 16, max_height: 8, reference: false, max_view_steps: 64 };
    let mut runner = TestRunner::new(config("gpu_scenes", 8));
    let strategy = (scene_spec(limits), proptest::bool::weighted(0.8));
    let result = runner.run(&strategy, |(spec, specialise)| {
        counts.case();
        let start = Instant::now();
        let mut scene = match spec.scene() {
            Ok(s) => s,
            Err(e) => {
                counts.refused();
                return error_is_one_line_naming_a_field(&e).map_err(TestCaseError::fail);
            }
        };
        for path in [RenderPath::Auto, RenderPath::March] {
            scene.render.path = path;
            let mut renderer = h.renderer.lock().unwrap_or_else(|e| e.into_inner());
            renderer.set_specialise(specialise);
            let image = render_image(&h.gpu, &mut renderer, &scene);
            renderer.set_specialise(true);
            drop(renderer);
            let image = image.map_err(|e| TestCaseError::fail(e.to_string()))?;
            check_pixels(&image.pixels, image.width)
                .map_err(|e| TestCaseError::fail(format!("{path:?} ({}): {e}", image.path.name())))?;
        }
        counts.time(start, &(&spec, specialise));
        Ok(())
    });
    counts.finish("gpu_scenes", "scenes", result);
}

/// A 1 m atmosphere: the host's ground-return sum for the uniforms kept its sample points 1 m
/// inside the shell with `clamp(rb + 1, rt − 1)`, which panics for a shell under 2 m, and the
/// multiple-scattering and ground-irradiance passes put theirs outside such a shell.
#[test]
fn a_one_metre_atmosphere_renders_finite() {
    let Some(h) = harness("a_one_metre_atmosphere_renders_finite") else { return };
    for (radius, top) in [(1000.0, 1001.0), (6_360_000.0, 6_360_001.0)] {
        let mut scene = skyscatter::presets::scene("earth").unwrap();
        scene.bodies[0].radius_m = radius;
        scene.bodies[0].atmosphere.as_mut().unwrap().bottom_radius = radius;
        scene.bodies[0].atmosphere.as_mut().unwrap().top_radius = top;
        scene.observer.altitude_m = 0.0;
        scene.suns[0].elevation_deg = 30.0;
        scene.camera.width = 4;
        scene.camera.height = 2;
        for path in [RenderPath::Auto, RenderPath::March] {
            scene.render.path = path;
            let image = h.render(&scene);
            check_pixels(&image.pixels, image.width).unwrap_or_else(|e| panic!("radius {radius} {path:?}: {e}"));
        }
    }
}
