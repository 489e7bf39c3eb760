//! Refraction and the solar disc on the GPU against the CPU: the sunlight through the traced
//! refraction table at sunset and across Earth's shadow at the Moon, and the sun disc drawn at
//! its refracted position.
//!
//! Both evaluate the same host-traced table, the GPU in f32; what is compared is everything the
//! shaders compute from it (the disc integrals, the root finding across the limb, the lookups).

mod common;

use common::harness;
use glam::DVec3;
use skyscatter::lit_bodies::scene_lights;
use skyscatter::units::KM;
use skyscatter::{presets, Context, Scene};
use skyscatter_gpu::headless::radiance;

/// GPU and CPU radiance along `rays` of `scene`, lit by the scene's own suns.
fn both(scene: &Scene, rays: &[(DVec3, DVec3)]) -> Option<(Vec<[f32; 3]>, Vec<DVec3>)> {
    let h = harness("refraction")?;
    let lights = scene_lights(scene);
    let mut renderer = h.renderer.lock().unwrap_or_else(|e| e.into_inner());
    let gpu = radiance(&h.gpu, &mut renderer, scene, &lights, rays).expect("GPU radiance");
    let ctx = Context::new(scene.clone()).unwrap();
    let cpu = rays.iter().map(|&(o, d)| ctx.radiance(ctx.snap_to_surface(o), d).diffuse).collect();
    Some((gpu, cpu))
}

fn relative(a: [f32; 3], b: DVec3, floor: f64) -> f64 {
    (0..3).map(|c| (f64::from(a[c]) - b[c]).abs() / b[c].abs().max(floor)).fold(0.0, f64::max)
}

#[test]
fn earth_shadow_at_the_moon_matches_the_cpu() {
    // The Moon moved across the shadow; a ray from just in front of its Earth-facing point onto
    // it: its radiance is albedo/π × the sunlight there. Penumbra and outside: 1e-3 relative
    // (f32 through the disc integrals). Umbra: the refracted light, 1e-5–1e-3 of full sunlight
    // in red and green, is a sum over 96 bent images each found by root finding in f32: 2 %.
    // Blue in the umbra (1e-7 of full sunlight) is compared to 1e-6 of the full Moon.
    let base = presets::scene("lunar-eclipse").unwrap();
    let d = 384_400.0 * KM;
    let moon = 1737.4 * KM;
    let mut worst_penumbra: f64 = 0.0;
    let mut worst_umbra: f64 = 0.0;
    for b_km in [0.0, 1500.0, 3000.0, 4500.0, 5500.0, 6500.0, 7500.0, 9000.0] {
        let b = b_km * KM;
        let mut scene = base.clone();
        scene.bodies[1].centre_m = DVec3::new(-d, b, 0.0);
        let rays = [(DVec3::new(-d + moon + 1000.0 * KM, b, 0.0), DVec3::new(-1.0, 0.0, 0.0))];
        let Some((gpu, cpu)) = both(&scene, &rays) else { return };
        let full = scene.bodies[1].albedo.x / std::f64::consts::PI * scene.suns[0].irradiance.max_element();
        let e = relative(gpu[0], cpu[0], 1e-6 * full);
        eprintln!("b = {b_km} km: GPU {:?} CPU {:?} (relative {e:.1e})", gpu[0], cpu[0]);
        if b_km < 4500.0 {
            worst_umbra = worst_umbra.max(e);
        } else {
            worst_penumbra = worst_penumbra.max(e);
        }
    }
    assert!(worst_penumbra < 1e-3, "penumbra: GPU vs CPU {worst_penumbra:e}");
    assert!(worst_umbra < 2e-2, "umbra: GPU vs CPU {worst_umbra:e}");
}

#[test]
fn refracted_sunset_matches_the_cpu() {
    // The sky toward the sun from the ground as the sun sets through the refracted horizon: 1 %
    // (the GPU tests' bound on radiance, `gpu_vs_cpu.rs`); f32 through the table gives ~1e-3.
    let mut worst: f64 = 0.0;
    for elevation in [2.0, 0.3, -0.3, -0.6, -0.9, -3.0] {
        let mut scene = presets::scene("earth").unwrap();
        scene.suns[0].elevation_deg = elevation;
        scene.suns[0].azimuth_deg = 90.0;
        let o = scene.observer_position();
        let rays: Vec<(DVec3, DVec3)> = [1.0f64, 5.0, 20.0]
            .iter()
            .map(|e| (o, DVec3::new(e.to_radians().cos(), 0.0, e.to_radians().sin())))
            .collect();
        let Some((gpu, cpu)) = both(&scene, &rays) else { return };
        for (g, c) in gpu.iter().zip(&cpu) {
            let e = relative(*g, *c, 1e-3 * c.max_element().max(1e-12));
            eprintln!("sun {elevation}°: GPU {g:?} CPU {c:?} ({e:.1e})");
            worst = worst.max(e);
        }
    }
    assert!(worst < 1e-2, "GPU vs CPU at sunset: {worst:e}");
}

#[test]
fn the_setting_sun_is_drawn_refracted_and_limb_darkened_as_on_the_cpu() {
    // The sun's centre 0.3° below the geometric horizon, seen through a 2° field centred 0.2°
    // above it: both renderers draw the disc where refraction puts it, flattened and limb
    // darkened. The disc's light (pixels above 1 % of the brightest) and its centroid must agree:
    // 1 % in light (f32 through the bending and the disc's rim pixels) and 0.5 pixel.
    let Some(h) = harness("refraction-disc") else { return };
    let mut scene = presets::scene("earth").unwrap();
    scene.suns[0].elevation_deg = -0.3;
    scene.camera.width = 64;
    scene.camera.height = 64;
    scene.camera.fov_deg = Some(2.0);
    scene.camera.view_elevation_deg = 0.2;
    scene.render.sun_disc = true;
    // Both by the march: the disc is seen through the view ray's transmittance, which the LUT
    // path reads from its table, 10 % off this close to the horizon (not what is tested here).
    scene.render.path = skyscatter::scene::RenderPath::March;
    let gpu = h.render(&scene);
    let cpu = common::cpu_reference(&scene);
    let peak = cpu.iter().map(|p| p[1]).fold(0.0f32, f32::max);
    let disc = |pixels: &[[f32; 3]]| {
        let (mut light, mut cx, mut cy) = (0.0f64, 0.0f64, 0.0f64);
        for (k, p) in pixels.iter().enumerate() {
            if p[1] > 0.01 * peak {
                let v = f64::from(p[1]);
                light += v;
                cx += v * (k % 64) as f64;
                cy += v * (k / 64) as f64;
            }
        }
        (light, cx / light, cy / light)
    };
    let (lg, xg, yg) = disc(&gpu.pixels);
    let (lc, xc, yc) = disc(&cpu);
    eprintln!("disc light GPU {lg:.4e} CPU {lc:.4e}; centroid GPU ({xg:.2}, {yg:.2}) CPU ({xc:.2}, {yc:.2})");
    assert!(lc > 0.0, "no disc drawn on the CPU");
    assert!((lg / lc - 1.0).abs() < 0.01, "disc light: GPU {lg} CPU {lc}");
    assert!((xg - xc).abs() < 0.5 && (yg - yc).abs() < 0.5, "centroid: GPU ({xg}, {yg}) CPU ({xc}, {yc})");
}
