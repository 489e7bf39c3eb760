//! `skyscatter light --gpu`: the sky's light integrated from the GPU's panorama against the CPU's.
//! Both integrate the same pixels' solid angles (`lighting::SkyLight::from_panorama`), so the
//! difference is the pictures' own: the GPU is within 1 % per pixel of the CPU march
//! (`gpu_vs_cpu`), and an integral over 8,192 pixels averages that down; 0.5 % of the largest
//! coefficient (or of the irradiance) bounds it with room for f32 round-off.

mod common;

use skyscatter::lighting::{cpu_panorama, LightProbe};
use skyscatter::presets;
use std::sync::atomic::AtomicBool;

#[test]
fn the_gpu_panorama_gives_the_cpu_light() {
    let Some(h) = common::harness("the_gpu_panorama_gives_the_cpu_light") else { return };
    let cancel = AtomicBool::new(false);
    for (preset, sun_deg) in [("earth", 10.0), ("earth", 60.0), ("aircraft", 20.0), ("mars", 30.0)] {
        let mut scene = presets::scene(preset).unwrap();
        scene.suns[0].elevation_deg = sun_deg;
        scene.suns[0].direction = None;
        let cpu = LightProbe::channels(&scene, 128, &mut |ctx| cpu_panorama(ctx, &cancel)).unwrap();
        let gpu = LightProbe::channels(&scene, 128, &mut |ctx| Ok(h.render(&ctx.scene).pixels)).unwrap();
        let scale = cpu.sky.sh.coefficients.iter().map(|c| c.abs().max_element()).fold(0.0, f64::max);
        for (k, (a, b)) in cpu.sky.sh.coefficients.iter().zip(&gpu.sky.sh.coefficients).enumerate() {
            let d = (*a - *b).abs().max_element();
            assert!(d <= 5e-3 * scale, "{preset} sun {sun_deg}°: L[{k}] CPU {a:?} GPU {b:?}");
        }
        let (a, b) = (cpu.sky.irradiance_horizontal, gpu.sky.irradiance_horizontal);
        assert!(((a - b).abs() / a).max_element() <= 5e-3, "{preset} sun {sun_deg}°: E CPU {a:?} GPU {b:?}");
        eprintln!("{preset} sun {sun_deg}°: horizontal irradiance CPU {a:?} GPU {b:?}");
    }
}
