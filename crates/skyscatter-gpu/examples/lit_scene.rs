//! A scene lit by the sky it stands under: the application draws three spheres and the ground,
//! lit by the sun's beam at the camera (`skyscatter::lighting::beam_lights`, the `light`
//! command's), the sky's l ≤ 2 spherical harmonics for diffuse light and the GGX-prefiltered cube
//! map for reflections (both from `SkyRenderer::record_environment`, in the frame's own units),
//! then the sky and the aerial perspective from `SkyRenderer`, all in one encoder.
//!
//! Run: `cargo run --release -p skyscatter-gpu --example lit_scene -- out.png [sun elevation °]`

use skyscatter::environment_map::{mip_count, CubeUp};
use skyscatter::lighting::beam_lights;
use skyscatter::render::{CameraRig, ToneMap};
use skyscatter_gpu::headless::{environment_cube, environment_sh_buffer, output_texture, read_rgba32f};
use skyscatter_gpu::renderer::{EnvironmentStep, EnvironmentTarget};
use skyscatter_gpu::{DepthProjection, Gpu, SkyRenderer};
use wgpu::util::DeviceExt;

/// The application's pass: ray-cast spheres on a ground plane 2 m below the camera, in the
/// observer's frame (x east, y north, z up) with the camera at the origin. Reversed infinite
/// depth, near 0.1 m, as `DepthProjection::default`.
const GEOMETRY: &str = r#"
struct Lit {
    forward: vec4<f32>,
    right: vec4<f32>,
    up: vec4<f32>,
    // x: tan(fov/2), y: height / width, z: width, w: height.
    lens: vec4<f32>,
    sun_direction: vec4<f32>,
    sun_irradiance: vec4<f32>,
    // x: the specular cube's mip count.
    cube: vec4<f32>,
    // Centre (xyz) and radius (w) of each sphere.
    spheres: array<vec4<f32>, 3>,
}
@group(0) @binding(0) var<uniform> lit: Lit;
@group(0) @binding(1) var<storage, read> sh: array<vec4<f32>, 9>;
@group(0) @binding(2) var specular: texture_cube<f32>;
@group(0) @binding(3) var trilinear: sampler;

const PI: f32 = 3.14159265;

struct Out { @builtin(position) position: vec4<f32> }
@vertex fn vs(@builtin(vertex_index) i: u32) -> Out {
    let p = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u)) * 2.0 - 1.0;
    return Out(vec4<f32>(p, 0.0, 1.0));
}

struct Material { albedo: vec3<f32>, f0: vec3<f32>, roughness: f32, metal: f32 }
struct Hit { t: f32, n: vec3<f32>, m: Material }


fn material(k: u32) -> Material {
    switch k {
        // A white Lambertian sphere, albedo 0.8.
        case 0u: { return Material(vec3<f32>(0.8), vec3<f32>(0.04), 1.0, 0.0); }
        // Polished gold (F0 of Au).
        case 1u: { return Material(vec3<f32>(0.0), vec3<f32>(1.0, 0.78, 0.34), 0.2, 1.0); }
        // Glossy red plastic.
        case 2u: { return Material(vec3<f32>(0.5, 0.06, 0.04), vec3<f32>(0.04), 0.35, 0.0); }
        // The ground: albedo 0.1, as the scene's.
        default: { return Material(vec3<f32>(0.1), vec3<f32>(0.04), 1.0, 0.0); }
    }
}

fn sphere_t(o: vec3<f32>, d: vec3<f32>, s: vec4<f32>) -> f32 {
    let oc = o - s.xyz;
    let b = dot(oc, d);
    let c = dot(oc, oc) - s.w * s.w;
    let disc = b * b - c;
    if (disc < 0.0) { return -1.0; }
    let t = -b - sqrt(disc);
    return select(-1.0, t, t > 1e-3);
}

fn trace(o: vec3<f32>, d: vec3<f32>) -> Hit {
    var hit = Hit(-1.0, vec3<f32>(0.0), material(3u));
    for (var k = 0u; k < 3u; k++) {
        let t = sphere_t(o, d, lit.spheres[k]);
        if (t > 0.0 && (hit.t < 0.0 || t < hit.t)) {
            hit = Hit(t, normalize(o + d * t - lit.spheres[k].xyz), material(k));
        }
    }
    // The ground plane z = −2 m, out to 20 km (its drop below the planet's curve is 31 m there).
    if (d.z < 0.0) {
        let t = (-2.0 - o.z) / d.z;
        if (t > 1e-3 && t < 20000.0 && (hit.t < 0.0 || t < hit.t)) {
            hit = Hit(t, vec3<f32>(0.0, 0.0, 1.0), material(3u));
        }
    }
    return hit;
}

/// E(n) = Σ Â_l L_lm Y_lm(n), Â = π, 2π/3, π/4 (Ramamoorthi & Hanrahan).
fn sh_irradiance(n: vec3<f32>) -> vec3<f32> {
    let y = array<f32, 9>(0.282095, 0.488603 * n.y, 0.488603 * n.z, 0.488603 * n.x, 1.092548 * n.x * n.y,
        1.092548 * n.y * n.z, 0.315392 * (3.0 * n.z * n.z - 1.0), 1.092548 * n.x * n.z, 0.546274 * (n.x * n.x - n.y * n.y));
    let a = array<f32, 9>(PI, 2.0 * PI / 3.0, 2.0 * PI / 3.0, 2.0 * PI / 3.0, PI / 4.0, PI / 4.0, PI / 4.0, PI / 4.0, PI / 4.0);
    var e = vec3<f32>(0.0);
    for (var i = 0u; i < 9u; i++) { e += sh[i].xyz * (a[i] * y[i]); }
    return max(e, vec3<f32>(0.0));
}

/// Karis' analytic fit of the split sum's (scale, bias) of F0 (Unreal Engine 4, mobile).
fn env_brdf(f0: vec3<f32>, roughness: f32, n_dot_v: f32) -> vec3<f32> {
    let c0 = vec4<f32>(-1.0, -0.0275, -0.572, 0.022);
    let c1 = vec4<f32>(1.0, 0.0425, 1.04, -0.04);
    let r = roughness * c0 + c1;
    let a004 = min(r.x * r.x, exp2(-9.28 * n_dot_v)) * r.x + r.y;
    let ab = vec2<f32>(-1.04, 1.04) * a004 + r.zw;
    return f0 * ab.x + ab.y;
}

fn shade(p: vec3<f32>, n: vec3<f32>, v: vec3<f32>, m: Material) -> vec3<f32> {
    let l = lit.sun_direction.xyz;
    let n_dot_v = max(dot(n, v), 1e-4);
    let n_dot_l = max(dot(n, l), 0.0);
    // The sun's beam, unless a sphere is in the way.
    var sun = lit.sun_irradiance.xyz * n_dot_l;
    if (n_dot_l > 0.0 && trace(p + n * 1e-3, l).t > 0.0) { sun = vec3<f32>(0.0); }
    let alpha = max(m.roughness * m.roughness, 1e-3);
    let h = normalize(l + v);
    let n_dot_h = max(dot(n, h), 0.0);
    let d = alpha * alpha / (PI * pow(n_dot_h * n_dot_h * (alpha * alpha - 1.0) + 1.0, 2.0));
    let vis = 0.5 / max(n_dot_l * sqrt(n_dot_v * n_dot_v * (1.0 - alpha * alpha) + alpha * alpha)
        + n_dot_v * sqrt(n_dot_l * n_dot_l * (1.0 - alpha * alpha) + alpha * alpha), 1e-6);
    let f = m.f0 + (1.0 - m.f0) * pow(1.0 - max(dot(h, v), 0.0), 5.0);
    let r = reflect(-v, n);
    let prefiltered = textureSampleLevel(specular, trilinear, r, m.roughness * (lit.cube.x - 1.0)).xyz;
    let specular_light = sun * d * vis * f + prefiltered * env_brdf(m.f0, m.roughness, n_dot_v);
    let diffuse = m.albedo / PI * (sun + sh_irradiance(n)) * (1.0 - m.metal);
    return diffuse * (1.0 - m.f0) + specular_light;
}

struct Frag { @location(0) color: vec4<f32>, @builtin(frag_depth) depth: f32 }
@fragment fn fs(in: Out) -> Frag {
    let x = 2.0 * in.position.x / lit.lens.z - 1.0;
    let y = 1.0 - 2.0 * in.position.y / lit.lens.w;
    let d = normalize(lit.forward.xyz + lit.right.xyz * (x * lit.lens.x) + lit.up.xyz * (y * lit.lens.x * lit.lens.y));
    let hit = trace(vec3<f32>(0.0), d);
    if (hit.t < 0.0) { discard; }
    let p = d * hit.t;
    let c = shade(p, hit.n, -d, hit.m);
    return Frag(vec4<f32>(c, 1.0), 0.1 / (hit.t * dot(d, lit.forward.xyz)));
}
"#;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let out = args.next().unwrap_or_else(|| "lit_scene.png".into());
    let sun_elevation: f64 = args.next().map(|s| s.parse()).transpose()?.unwrap_or(25.0);
    let gpu = Gpu::new()?;
    let (w, h) = (960u32, 540u32);
    let mut scene = skyscatter::presets::scene("earth")?;
    (scene.camera.width, scene.camera.height) = (w, h);
    scene.suns[0].elevation_deg = sun_elevation;
    scene.suns[0].azimuth_deg = 150.0;
    scene.camera.view_elevation_deg = -6.0;
    scene.camera.view_azimuth_deg = 140.0;
    scene.render.sun_disc = true;
    let rig = CameraRig::from_scene(&scene);

    // The sun's beam at the camera, after the air (what `skyscatter light` reports).
    let ctx = skyscatter::Context::new(scene.clone())?;
    let sun = beam_lights(&ctx, rig.position)[0].clone();

    let mut sky = SkyRenderer::new(&gpu.device, &gpu.queue, wgpu::TextureFormat::Rgba32Float);
    sky.set_depth_projection(DepthProjection { near: 0.1, far: f32::INFINITY, reversed: 1, ..Default::default() });
    sky.update(&scene)?;

    // The sky's light, from the frame's tables: a 128² cube in the observer's frame (z up, so
    // the application samples it with its own directions) and the SH.
    let cube = environment_cube(&gpu.device, 128, mip_count(128) as u32);
    let sh = environment_sh_buffer(&gpu.device);
    let target = EnvironmentTarget { cube: &cube, sh: &sh, up: CubeUp::Z };

    let v4 = |v: glam::DVec3, w: f64| [v.x as f32, v.y as f32, v.z as f32, w as f32];
    let tan_half = (0.5 * rig.fov).tan();
    // Three spheres of 1 m on the ground (2 m below the camera), 8–9.5 m ahead.
    let ahead = glam::DVec3::new(rig.forward.x, rig.forward.y, 0.0).normalize();
    let side = ahead.cross(glam::DVec3::Z);
    let sphere = |across: f64, along: f64| v4(ahead * along + side * across - glam::DVec3::Z, 1.0);
    let uniforms: [[f32; 4]; 10] = [
        v4(rig.forward, 0.0),
        v4(rig.right, 0.0),
        v4(rig.up, 0.0),
        [tan_half as f32, h as f32 / w as f32, w as f32, h as f32],
        v4(sun.direction, 0.0),
        v4(sun.irradiance, 0.0),
        [cube.mip_level_count() as f32, 0.0, 0.0, 0.0],
        sphere(-2.3, 8.0),
        sphere(0.0, 9.5),
        sphere(2.3, 8.0),
    ];
    let uniform_buffer = gpu.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("lit scene"),
        contents: bytemuck::cast_slice(&uniforms),
        usage: wgpu::BufferUsages::UNIFORM,
    });
    let module = gpu.device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("geometry"),
        source: wgpu::ShaderSource::Wgsl(GEOMETRY.into()),
    });
    let pipeline = skyscatter_gpu::headless::geometry_pipeline(&gpu.device, &module);
    let cube_view = cube.create_view(&wgpu::TextureViewDescriptor {
        dimension: Some(wgpu::TextureViewDimension::Cube),
        ..Default::default()
    });
    let trilinear = skyscatter_gpu::headless::trilinear_sampler(&gpu.device, "trilinear");
    let group = gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("lit scene"),
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[
            wgpu::BindGroupEntry { binding: 0, resource: uniform_buffer.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 1, resource: sh.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::TextureView(&cube_view) },
            wgpu::BindGroupEntry { binding: 3, resource: wgpu::BindingResource::Sampler(&trilinear) },
        ],
    });

    let (color, depth) = skyscatter_gpu::headless::geometry_targets(&gpu.device, (w, h));
    let (color_view, depth_view) = (color.create_view(&Default::default()), depth.create_view(&Default::default()));
    let sky_picture = output_texture(&gpu.device, w, h);
    let lit = output_texture(&gpu.device, w, h);

    // One encoder: the sky and its tables, the environment from them, the application's lit
    // geometry, and the aerial perspective over it.
    let mut encoder = gpu.device.create_command_encoder(&Default::default());
    sky.record(&mut encoder, &sky_picture.create_view(&Default::default()));
    sky.record_environment(&mut encoder, &target, &EnvironmentStep::schedule(&cube))?;
    skyscatter_gpu::headless::record_geometry(&mut encoder, &pipeline, Some(&group), &color_view, &depth_view);
    sky.record_aerial_perspective(
        &mut encoder,
        &color_view,
        &depth_view,
        &lit.create_view(&Default::default()),
        (w, h),
    );
    gpu.queue.submit([encoder.finish()]);

    // Composite on the host: the geometry where it was drawn (alpha 1), the sky elsewhere.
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
