//! The viewer's lit sphere (`sphere.wgsl`): the light of the current sky on a small sphere, from
//! the renderer's own environment (`SkyRenderer::record_environment`, refreshed when the sky
//! changes) and the sun's beam at the camera (the core's `filter_light_through_atmospheres`, as
//! `skyscatter light` reports it).

use crate::state::SphereMaterial;
use skyscatter::bodies::filter_light_through_atmospheres;
use skyscatter::environment_map::{mip_count, CubeUp};
use skyscatter::render::CameraRig;
use skyscatter::scattering::LightSource;
use skyscatter::units::{Direction, Position, Spectrum};
use skyscatter::{Error, Scene};
use skyscatter_gpu::headless::{environment_cube, environment_sh_buffer};
use skyscatter_gpu::renderer::{EnvironmentStep, EnvironmentTarget};
use skyscatter_gpu::SkyRenderer;
use wgpu::util::DeviceExt;

/// Face size of the sphere's environment: a 32² cube resolves what a sphere a tenth of the
/// picture high shows, and its update costs a fraction of the sky's.
const ENVIRONMENT_SIZE: u32 = 32;

/// `sphere.wgsl` with the modules it calls (`SPHERE_MODULES`).
pub fn sphere_source() -> String {
    let mut s = crate::SPHERE_PRELUDE.to_string();
    for name in crate::SPHERE_MODULES {
        s.push_str(skyscatter_gpu::shaders::module(name).source);
        s.push('\n');
    }
    s + crate::SPHERE_WGSL
}

pub struct LitSphere {
    pipeline: wgpu::RenderPipeline,
    cube: wgpu::Texture,
    cube_view: wgpu::TextureView,
    sh: wgpu::Buffer,
    sampler: wgpu::Sampler,
    /// The sky the cube and `sun` were made for.
    sky: Option<String>,
    /// The first sun's direction and its beam's irradiance at the camera.
    sun: (Direction, Spectrum),
}

impl LitSphere {
    pub fn new(device: &wgpu::Device, canvas_format: wgpu::TextureFormat) -> Self {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("sphere.wgsl"),
            source: wgpu::ShaderSource::Wgsl(sphere_source().into()),
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("lit sphere"),
            layout: None,
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("full_screen_triangle"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("lit_sphere_fragment"),
                compilation_options: Default::default(),
                targets: &[Some(canvas_format.into())],
            }),
            primitive: Default::default(),
            depth_stencil: None,
            multisample: Default::default(),
            multiview_mask: None,
            cache: None,
        });
        let cube = environment_cube(device, ENVIRONMENT_SIZE, mip_count(ENVIRONMENT_SIZE as usize) as u32);
        let cube_view = cube.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::Cube),
            ..Default::default()
        });
        let sampler = skyscatter_gpu::headless::trilinear_sampler(device, "lit sphere trilinear");
        Self {
            pipeline,
            cube,
            cube_view,
            sh: environment_sh_buffer(device),
            sampler,
            sky: None,
            sun: (Direction::Z, Spectrum::ZERO),
        }
    }

    /// Draw the sphere over `view` (the canvas, after the sky of `scene`'s frame was recorded
    /// into `encoder`), tone-mapped by `tone_map` (the display's `uniforms::ToneMap` buffer).
    #[allow(clippy::too_many_arguments)]
    pub fn record(
        &mut self,
        device: &wgpu::Device,
        renderer: &mut SkyRenderer,
        encoder: &mut wgpu::CommandEncoder,
        view: &wgpu::TextureView,
        tone_map: &wgpu::Buffer,
        scene: &Scene,
        material: SphereMaterial,
    ) -> Result<(), Error> {
        let rig = CameraRig::from_scene(scene);
        // The environment depends on where the camera is and on the sky, not on where it looks.
        let sky = format!("{:?}{:?}{:?}{:?}", rig.position, scene.suns, scene.bodies, scene.render.multiple_scattering);
        if self.sky.as_ref() != Some(&sky) {
            let target = EnvironmentTarget { cube: &self.cube, sh: &self.sh, up: CubeUp::Z };
            renderer.record_environment(encoder, &target, &EnvironmentStep::schedule(&self.cube))?;
            self.sun = sun_beam(scene, rig.position);
            self.sky = Some(sky);
        }
        let (direction, irradiance) = self.sun;
        let (w, h) = (scene.camera.width as f64, scene.camera.height as f64);
        let radius = 0.1 * w.min(h);
        let v4 = |v: Direction, w: f64| [v.x as f32, v.y as f32, v.z as f32, w as f32];
        let uniforms: [[f32; 4]; 7] = [
            v4(rig.right, 0.0),
            v4(rig.up, 0.0),
            v4(rig.forward, 0.0),
            [
                (w - 1.3 * radius) as f32,
                (h - 1.3 * radius) as f32,
                radius as f32,
                if material == SphereMaterial::Metal { 1.0 } else { 0.0 },
            ],
            v4(direction, 0.0),
            v4(irradiance, 0.0),
            [self.cube.mip_level_count() as f32, 0.0, 0.0, 0.0],
        ];
        let buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("lit sphere"),
            contents: bytemuck::cast_slice(&uniforms),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("lit sphere"),
            layout: &self.pipeline.get_bind_group_layout(0),
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: buffer.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: self.sh.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::TextureView(&self.cube_view) },
                wgpu::BindGroupEntry { binding: 3, resource: wgpu::BindingResource::Sampler(&self.sampler) },
                wgpu::BindGroupEntry { binding: 4, resource: tone_map.as_entire_binding() },
            ],
        });
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("lit sphere"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations { load: wgpu::LoadOp::Load, store: wgpu::StoreOp::Store },
            })],
            ..Default::default()
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &group, &[]);
        pass.draw(0..3, 0..1);
        Ok(())
    }
}

/// The first sun's direction and beam at `camera`, through every atmosphere on the way by the
/// exact paths (`filter_light_through_atmospheres` without tables: the core's tables would cost
/// a build on the CPU for each new sky).
fn sun_beam(scene: &Scene, camera: Position) -> (Direction, Spectrum) {
    match scene.resolved_suns().into_iter().next() {
        Some(s) => {
            let light = LightSource::from_resolved(&s, scene.wavelengths_nm);
            let x = skyscatter_gpu::renderer::lift_off_surfaces(scene, camera);
            let t = filter_light_through_atmospheres(&scene.bodies, &[], x, s.direction, &light, None);
            (s.direction, s.sun.irradiance * t)
        }
        None => (Direction::Z, Spectrum::ZERO),
    }
}
