//! Using `SkyRenderer` from another wgpu program: the program draws its own geometry (here a
//! procedural mountain range) into its own colour and depth buffers, then records the sky and
//! the aerial perspective into the same encoder, and composites.
//!
//! Run: `cargo run --release -p skyscatter-gpu --example aerial_perspective -- out.png`

use skyscatter::render::ToneMap;
use skyscatter_gpu::headless::{output_texture, read_rgba32f};
use skyscatter_gpu::{DepthProjection, Gpu, SkyRenderer};

/// The application's own pass: mountains 20–60 km away, reversed infinite depth (near 0.1 m).
const GEOMETRY: &str = r#"
struct Out { @builtin(position) position: vec4<f32> }
@vertex fn vs(@builtin(vertex_index) i: u32) -> Out {
    let p = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u)) * 2.0 - 1.0;
    return Out(vec4<f32>(p, 0.0, 1.0));
}
struct Frag { @location(0) color: vec4<f32>, @builtin(frag_depth) depth: f32 }
@fragment fn fs(in: Out) -> Frag {
    let x = in.position.x / 640.0;
    let y = in.position.y / 360.0;
    let ridge = 0.52 - 0.04 * sin(x * 17.0) - 0.02 * sin(x * 41.0 + 1.3);
    if (y < ridge) { discard; }
    let distance = 20000.0 + 40000.0 * (1.0 - (y - ridge) / (1.0 - ridge));
    // Sunlit rock: albedo 0.15 under ~1.6 W m⁻² nm⁻¹, as radiance.
    return Frag(vec4<f32>(vec3<f32>(0.15 * 1.6 / 3.14159), 1.0), 0.1 / distance);
}
"#;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args().nth(1).unwrap_or_else(|| "aerial_perspective.png".into());
    let gpu = Gpu::new()?;
    let (w, h) = (640u32, 360u32);
    let mut scene = skyscatter::presets::scene("earth")?;
    (scene.camera.width, scene.camera.height) = (w, h);
    scene.camera.view_elevation_deg = 2.0;
    scene.camera.view_azimuth_deg = 40.0;

    // The renderer, from the application's device and queue.
    let mut sky = SkyRenderer::new(&gpu.device, &gpu.queue, wgpu::TextureFormat::Rgba32Float);
    sky.set_depth_projection(DepthProjection { near: 0.1, far: f32::INFINITY, reversed: 1, ..Default::default() });
    sky.update(&scene)?;

    // The application's buffers.
    let (color, depth) = skyscatter_gpu::headless::geometry_targets(&gpu.device, (w, h));
    let module = gpu.device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("geometry"),
        source: wgpu::ShaderSource::Wgsl(GEOMETRY.into()),
    });
    let pipeline = skyscatter_gpu::headless::geometry_pipeline(&gpu.device, &module);
    let color_view = color.create_view(&Default::default());
    let depth_view = depth.create_view(&Default::default());
    let sky_picture = output_texture(&gpu.device, w, h);
    let lit = output_texture(&gpu.device, w, h);
    let mut encoder = gpu.device.create_command_encoder(&Default::default());
    skyscatter_gpu::headless::record_geometry(&mut encoder, &pipeline, None, &color_view, &depth_view);
    // The sky (every table rebuilt) and then the aerial perspective over the application's
    // geometry, in the application's encoder.
    sky.record(&mut encoder, &sky_picture.create_view(&Default::default()));
    sky.record_aerial_perspective(
        &mut encoder,
        &color_view,
        &depth_view,
        &lit.create_view(&Default::default()),
        (w, h),
    );
    gpu.queue.submit([encoder.finish()]);

    // Composite on the host for the picture: geometry where it was drawn, sky elsewhere.
    let sky_pixels = read_rgba32f(&gpu, &sky_picture, w, h);
    let lit_pixels = read_rgba32f(&gpu, &lit, w, h);
    let tone = ToneMap::new(scene.suns[0].irradiance, 0.0);
    let bytes: Vec<u8> = lit_pixels
        .iter()
        .zip(&sky_pixels)
        .flat_map(|(g, s)| tone.apply(if g.iter().any(|c| *c > 0.0) { *g } else { *s }))
        .collect();
    image::save_buffer(&out, &bytes, w, h, image::ColorType::Rgb8)?;
    eprintln!("wrote {out} on {}", gpu.adapter_name());
    Ok(())
}
