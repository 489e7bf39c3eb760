//! Aerial perspective on a caller's geometry (`record_aerial_perspective`: colour · T + L from
//! the 32³ froxel volume at each pixel's depth) against the CPU march from the camera to the
//! same point (`Context::in_scattering`, 512 steps), at distances from 100 m to 100 km and
//! several sun angles. The geometry is a depth buffer written from the distances the test
//! chooses: each column of the picture one distance, log-spaced. Run twice, over black and over
//! white, the output gives L and T + L.

mod common;

use skyscatter::render::CameraRig;
use skyscatter::units::Spectrum;
use skyscatter::{presets, Context};
use skyscatter_gpu::headless::{output_texture, read_rgba32f, render_image};

const W: u32 = 48;
const H: u32 = 8;
const NEAR_M: f64 = 0.1;

/// The application's pass: colour `values[0]` and the depth `values[1 + pixel]` (reversed
/// infinite projection, as `DepthProjection::default`).
const GEOMETRY: &str = r#"
@group(0) @binding(0) var<storage, read> values: array<f32>;
struct Out { @builtin(position) position: vec4<f32> }
@vertex fn vs(@builtin(vertex_index) i: u32) -> Out {
    let p = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u)) * 2.0 - 1.0;
    return Out(vec4<f32>(p, 0.0, 1.0));
}
struct Frag { @location(0) color: vec4<f32>, @builtin(frag_depth) depth: f32 }
@fragment fn fs(in: Out) -> Frag {
    let k = u32(in.position.y) * WIDTHu + u32(in.position.x);
    return Frag(vec4<f32>(vec3<f32>(values[0]), 1.0), values[1u + k]);
}
"#;

/// Distance of column `i`: 100 m × 1000^(i/(W − 1)). units: m.
fn distance(i: u32) -> f64 {
    100.0 * 1000f64.powf(i as f64 / (W - 1) as f64)
}

#[test]
fn aerial_perspective_matches_the_cpu_march() {
    let Some(h) = common::harness("aerial_perspective_matches_the_cpu_march") else { return };
    let device = &h.gpu.device;
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("geometry"),
        source: wgpu::ShaderSource::Wgsl(GEOMETRY.replace("WIDTHu", &format!("{W}u")).into()),
    });
    let pipeline = skyscatter_gpu::headless::geometry_pipeline(device, &module);
    let (color, depth) = skyscatter_gpu::headless::geometry_targets(device, (W, H));
    let (color_view, depth_view) = (color.create_view(&Default::default()), depth.create_view(&Default::default()));
    let out = output_texture(device, W, H);
    let out_view = out.create_view(&Default::default());

    let mut worst: Vec<(f64, f64)> = vec![(0.0, 0.0); W as usize];
    for (sun_deg, view_azimuth_deg) in [(5.0, 90.0), (30.0, 0.0), (30.0, 150.0), (70.0, 60.0)] {
        let mut scene = presets::scene("earth").unwrap();
        scene.suns[0].elevation_deg = sun_deg;
        scene.render.sun_disc = false;
        (scene.camera.width, scene.camera.height) = (W, H);
        scene.camera.view_elevation_deg = 12.0;
        scene.camera.view_azimuth_deg = view_azimuth_deg;
        let rig = CameraRig::from_scene(&scene);
        let ctx = Context::new(scene.clone()).unwrap();

        // Depth values: z = distance · (dir · forward), depth = near / z.
        let mut values = vec![0.0f32];
        for j in 0..H {
            for i in 0..W {
                let dir = rig.ray(i, j).unwrap();
                values.push((NEAR_M / (distance(i) * dir.dot(rig.forward))) as f32);
            }
        }
        let mut radiance = Vec::new();
        let mut renderer = h.renderer.lock().unwrap_or_else(|e| e.into_inner());
        render_image(&h.gpu, &mut renderer, &scene).unwrap();
        for background in [0.0f32, 1.0] {
            values[0] = background;
            use wgpu::util::DeviceExt;
            let buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: None,
                contents: bytemuck::cast_slice(&values),
                usage: wgpu::BufferUsages::STORAGE,
            });
            let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: None,
                layout: &pipeline.get_bind_group_layout(0),
                entries: &[wgpu::BindGroupEntry { binding: 0, resource: buffer.as_entire_binding() }],
            });
            let mut encoder = device.create_command_encoder(&Default::default());
            skyscatter_gpu::headless::record_geometry(&mut encoder, &pipeline, Some(&group), &color_view, &depth_view);
            renderer.record_aerial_perspective(&mut encoder, &color_view, &depth_view, &out_view, (W, H));
            h.gpu.queue.submit([encoder.finish()]);
            radiance.push(read_rgba32f(&h.gpu, &out, W, H));
        }
        drop(renderer);
        for j in 0..H {
            for i in 0..W {
                let k = (j * W + i) as usize;
                let dir = rig.ray(i, j).unwrap();
                let (l, t) = ctx.in_scattering(0, rig.position, dir, distance(i), &ctx.lights, 512);
                let p0 = radiance[0][k];
                let p1 = radiance[1][k];
                let gpu_l = Spectrum::new(p0[0] as f64, p0[1] as f64, p0[2] as f64);
                let gpu_t = Spectrum::new(p1[0] as f64, p1[1] as f64, p1[2] as f64) - gpu_l;
                let el = ((gpu_l - l).abs() / l).max_element();
                let et = ((gpu_t - t).abs() / t).max_element();
                let w = &mut worst[i as usize];
                *w = (w.0.max(el), w.1.max(et));
            }
        }
    }
    for (i, (el, et)) in worst.iter().enumerate() {
        eprintln!(
            "{:>9.0} m: in-scattering {:.3} %, transmittance {:.3} %",
            distance(i as u32),
            100.0 * el,
            100.0 * et
        );
    }
    // What 32 quadratic slices over 128 km allow (measured on lavapipe: L within 1.19 % at
    // worst, T within 0.70 %, from 100 m to 100 km): the slices' own values agree with the march
    // to 0.06 % (at their ends), the rest is the source changing along a slab (the air thins as
    // the ray climbs), which the interpolation between slices takes as uniform. So 1 % holds for
    // T everywhere and for L at most distances; the bound on L is 1.5 %, with a margin for other
    // GPUs' f32.
    for (i, (el, et)) in worst.iter().enumerate() {
        let d = distance(i as u32);
        assert!(*el <= 0.015 && *et <= 0.01, "{d:.0} m: L {el}, T {et}");
    }
}
