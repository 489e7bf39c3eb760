//! The scene's stars on the GPU (the twin of the CPU's `render::PointSplats`): which stars the
//! camera sees and how bright, computed on the host in f64 by the core
//! (`skyscatter::stars::stars_seen_in`, refraction and the air included) and uploaded as one
//! instance each (`uniforms::Star`); where each falls in the picture, drawn every frame by a
//! render pass (`draw_point_splats.wgsl`) into a star radiance texture that the picture passes
//! add to their pixels (`point_splats.wgsl`), in f32 where the device blends it, else in half
//! floats (`bindings::star_radiance_format`).
//!
//! The host's list depends on the stars section, the bodies (their air dims and bends the
//! light; the Moon may hide a star), the channel wavelengths and the camera's position, not on
//! where the camera looks: a turning camera costs the GPU pass alone. The last few lists are
//! kept by those inputs (`SEEN_STARS_KEPT`), so a spectral frame, which prepares one scene per
//! three wavelengths every frame, traces each of its batches' lists once.

use crate::bindings::{star_radiance_format, Resource};
use crate::constants::STAR_RADIANCE_PEAK_LOG2;
use crate::shape::SceneShape;
use crate::uniforms::Star;
use glam::DVec3;
use skyscatter::render::CameraRig;
use skyscatter::scene::{Body, CameraModel, Scene, StarSky};
use skyscatter::Error;
use std::collections::HashMap;
use std::sync::Arc;

/// The module of the point-splat pass.
pub const POINT_SPLATS_MODULE: &str = "draw_point_splats";

/// How many star lists are kept by their inputs: the batches of a spectral frame (three
/// wavelengths each; 16 batches are 48 wavelengths) with the camera still. Each is 9,000 stars of
/// 32 bytes.
pub const SEEN_STARS_KEPT: usize = 16;

/// Everything `stars_seen_in` reads of a scene and its camera (the whole stars section: a field
/// it does not read, such as the background's brightness, costs a retrace at worst).
#[derive(Clone, Debug, PartialEq)]
struct SeenStarsKey {
    stars: StarSky,
    bodies: Vec<Body>,
    wavelengths_nm: [f64; 3],
    /// Scene frame. units: m.
    camera: DVec3,
}

/// One list of seen stars, ready to upload.
struct SeenStars {
    instances: Vec<Star>,
    /// The largest channel of the stars' summed irradiance: the most one pixel's tent shares
    /// can add up to. units: W m⁻² nm⁻¹.
    irradiance_sum: f64,
}

/// The point-splat pass and its resources.
pub(super) struct PointSplats {
    module: wgpu::ShaderModule,
    layout: wgpu::BindGroupLayout,
    pipeline_layout: wgpu::PipelineLayout,
    /// One pipeline per camera model (the only shape constant the pass reads).
    pipelines: HashMap<u32, wgpu::RenderPipeline>,
    /// Recent lists by their inputs, the newest last.
    seen: Vec<(SeenStarsKey, Arc<SeenStars>)>,
    /// How many lists were traced (`stars_seen_in` calls), for tests of the reuse.
    pub(super) traced: usize,
    /// The inputs of the list `instances` holds.
    uploaded: Option<SeenStarsKey>,
    instances: wgpu::Buffer,
    /// Stars in `instances` for the prepared frame; 0: the frame draws none.
    pub(super) count: u32,
    /// The star radiance texture of the prepared frame's picture size, while a frame has stars.
    radiance: Option<(wgpu::Texture, wgpu::TextureView)>,
    /// Bound in its place by a frame without stars, whose passes never read it.
    placeholder: wgpu::TextureView,
    /// The texture's format: the most precise one the device blends (`star_radiance_format`).
    pub(super) format: wgpu::TextureFormat,
}

fn instance_buffer(device: &wgpu::Device, stars: usize) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("stars"),
        // A storage binding of array<Star> holds at least one element.
        size: (stars.max(1) * std::mem::size_of::<Star>()) as u64,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

fn radiance_texture(
    device: &wgpu::Device,
    label: &str,
    format: wgpu::TextureFormat,
    width: u32,
    height: u32,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        // COPY_SRC: tests read the shares back.
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    })
}

/// A lower bound on every pixel's solid angle in `rig`'s picture, as the GPU computes them
/// (`camera_pixel_solid_angle`). units: sr.
///
/// Perspective: a pixel of the image plane sees ∫ (1 + x² + y²)^(−3/2) dx dy, which falls away
/// from the axis, so a corner pixel is the smallest. Equirect: the zenith and nadir rows' bands.
/// Fisheye: (θ_max/half)² sin θ / θ falls with θ = ρ θ_max, and a pixel has a solid angle only
/// where its centre ± a quarter pixel is inside the circle, so ρ ≤ 1 − 0.25/(√2 half).
pub fn min_pixel_solid_angle(rig: &CameraRig) -> f64 {
    match rig.model {
        CameraModel::Perspective | CameraModel::Equirect => rig.pixel_solid_angle(0, 0).unwrap_or(0.0),
        CameraModel::Fisheye => {
            let half = 0.5 * f64::from(rig.width.min(rig.height));
            let theta_max = 0.5 * rig.fov;
            let theta = theta_max * (1.0 - 0.25 / (std::f64::consts::SQRT_2 * half));
            let sinc = if theta > 0.0 { theta.sin() / theta } else { 1.0 };
            (theta_max / half).powi(2) * sinc
        }
    }
}

/// The star radiance texture's scale for stars of summed irradiance `irradiance_sum` in `rig`'s
/// picture: the power of two that puts the fullest texel possible, that sum over the smallest
/// pixel, at most at 2^STAR_RADIANCE_PEAK_LOG2 (constants.rs says why). It depends on the
/// lens and the picture size, not the view direction, so a turning camera keeps its stars' bits.
pub fn star_radiance_scale(irradiance_sum: f64, rig: &CameraRig) -> f32 {
    let peak = irradiance_sum / min_pixel_solid_angle(rig);
    if !(peak.is_finite() && peak > 0.0) {
        return 1.0;
    }
    // f32's normal powers of two, so that the shaders' division is exact.
    let e = (f64::from(STAR_RADIANCE_PEAK_LOG2) - peak.log2()).floor().clamp(-126.0, 127.0);
    2f32.powi(e as i32)
}

impl PointSplats {
    pub(super) fn new(device: &wgpu::Device, formats: crate::bindings::TexelFormats) -> Self {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(POINT_SPLATS_MODULE),
            source: wgpu::ShaderSource::Wgsl(crate::shaders::assemble(POINT_SPLATS_MODULE, &[], formats).into()),
        });
        let entries: Vec<_> = crate::shaders::resources(POINT_SPLATS_MODULE, &[])
            .iter()
            .map(|r| r.layout_entry_in(formats, wgpu::ShaderStages::VERTEX))
            .collect();
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("point splats"),
            entries: &entries,
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("point splats"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let format = star_radiance_format(device.features());
        let placeholder =
            radiance_texture(device, "star radiance placeholder", format, 1, 1).create_view(&Default::default());
        Self {
            module,
            layout,
            pipeline_layout,
            pipelines: HashMap::new(),
            seen: Vec::new(),
            traced: 0,
            uploaded: None,
            instances: instance_buffer(device, 1),
            count: 0,
            radiance: None,
            placeholder,
            format,
        }
    }

    /// The seen stars of `scene` from `camera` (scene frame), from the kept lists or traced now.
    fn seen_stars(&mut self, key: SeenStarsKey, scene: &Scene) -> Result<Arc<SeenStars>, Error> {
        if let Some(k) = self.seen.iter().position(|(s, _)| *s == key) {
            let entry = self.seen.remove(k);
            let stars = entry.1.clone();
            self.seen.push(entry);
            return Ok(stars);
        }
        // No tables: every path is marched exactly, or read from the refraction table inside a
        // refracting atmosphere, as the CPU renderer reads it there too.
        let seen = skyscatter::stars::stars_seen_in(scene, &[], key.camera)?;
        self.traced += 1;
        let sum = seen.iter().fold(DVec3::ZERO, |s, star| s + star.irradiance);
        let stars =
            Arc::new(SeenStars { instances: seen.iter().map(Star::from).collect(), irradiance_sum: sum.max_element() });
        if self.seen.len() == SEEN_STARS_KEPT {
            self.seen.remove(0);
        }
        self.seen.push((key, stars.clone()));
        Ok(stars)
    }

    /// Prepare the stars of a frame of `scene` seen by `rig` (its position unlifted: the host
    /// computes in f64, where the core's own surface rule holds): upload them if they are not
    /// the ones uploaded, size the radiance texture to the picture, compile the pass for the
    /// camera model. Returns the radiance scale, or None where the frame draws no star.
    pub(super) fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
        rig: &CameraRig,
        shape: SceneShape,
    ) -> Result<Option<f32>, Error> {
        let Some(stars) = &scene.stars else {
            self.count = 0;
            self.radiance = None;
            return Ok(None);
        };
        let key = SeenStarsKey {
            stars: stars.clone(),
            bodies: scene.bodies.clone(),
            wavelengths_nm: scene.wavelengths_nm,
            camera: rig.position,
        };
        let seen = self.seen_stars(key.clone(), scene)?;
        if self.uploaded.as_ref() != Some(&key) {
            let bytes = std::mem::size_of_val(seen.instances.as_slice()) as u64;
            if self.instances.size() < bytes {
                self.instances = instance_buffer(device, seen.instances.len());
            }
            if bytes > 0 {
                queue.write_buffer(&self.instances, 0, bytemuck::cast_slice(&seen.instances));
            }
            self.uploaded = Some(key);
        }
        self.count = seen.instances.len() as u32;
        if self.count == 0 {
            self.radiance = None;
            return Ok(None);
        }
        if self.radiance.as_ref().is_none_or(|(t, _)| (t.width(), t.height()) != (rig.width, rig.height)) {
            let texture = radiance_texture(device, "star radiance", self.format, rig.width, rig.height);
            let view = texture.create_view(&Default::default());
            self.radiance = Some((texture, view));
        }
        self.prepare_pipeline(device, shape.camera_model);
        Ok(Some(star_radiance_scale(seen.irradiance_sum, rig)))
    }

    fn prepare_pipeline(&mut self, device: &wgpu::Device, camera_model: u32) {
        if self.pipelines.contains_key(&camera_model) {
            return;
        }
        let shape = SceneShape { camera_model, ..SceneShape::GENERAL };
        let constants = shape.constants();
        let options = wgpu::PipelineCompilationOptions { constants: &constants, ..Default::default() };
        // Shares add up in the texture: One × source + One × destination.
        let add = wgpu::BlendComponent {
            src_factor: wgpu::BlendFactor::One,
            dst_factor: wgpu::BlendFactor::One,
            operation: wgpu::BlendOperation::Add,
        };
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("point splats"),
            layout: Some(&self.pipeline_layout),
            vertex: wgpu::VertexState {
                module: &self.module,
                entry_point: Some("point_splat_vertex"),
                compilation_options: options.clone(),
                buffers: &[],
            },
            fragment: Some(wgpu::FragmentState {
                module: &self.module,
                entry_point: Some("point_splat_fragment"),
                compilation_options: options,
                targets: &[Some(wgpu::ColorTargetState {
                    format: self.format,
                    blend: Some(wgpu::BlendState { color: add, alpha: add }),
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            primitive: wgpu::PrimitiveState { topology: wgpu::PrimitiveTopology::PointList, ..Default::default() },
            depth_stencil: None,
            multisample: Default::default(),
            multiview_mask: None,
            cache: None,
        });
        self.pipelines.insert(camera_model, pipeline);
    }

    /// The texture the picture passes read (`Resource::StarRadiance`).
    pub(super) fn radiance_view(&self) -> &wgpu::TextureView {
        self.radiance.as_ref().map_or(&self.placeholder, |(_, v)| v)
    }

    /// The star radiance texture of the prepared frame, if it draws stars.
    pub(super) fn radiance_texture(&self) -> Option<&wgpu::Texture> {
        self.radiance.as_ref().map(|(t, _)| t)
    }

    /// Clear the star radiance texture and draw the prepared frame's stars into it; nothing
    /// for a frame without stars. `scene` is the renderer's uniform buffer.
    pub(super) fn record(
        &self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        scene: &wgpu::Buffer,
        camera_model: u32,
    ) {
        let Some((_, target)) = self.radiance.as_ref().filter(|_| self.count > 0) else { return };
        let entries: Vec<wgpu::BindGroupEntry> = crate::shaders::resources(POINT_SPLATS_MODULE, &[])
            .into_iter()
            .map(|r| wgpu::BindGroupEntry {
                binding: r.binding(),
                resource: match r {
                    Resource::Scene => scene.as_entire_binding(),
                    Resource::Stars => self.instances.as_entire_binding(),
                    other => unreachable!("the point-splat pass binds {other:?}"),
                },
            })
            .collect();
        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("point splats"),
            layout: &self.layout,
            entries: &entries,
        });
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("point splats"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&self.pipelines[&camera_model]);
        pass.set_bind_group(0, &group, &[]);
        // Four vertices per star, one per tent corner.
        pass.draw(0..4, 0..self.count);
    }
}
