//! Spectral frames on the GPU: the renderer draws each batch of three wavelengths into its own
//! radiance texture, and the accumulation pass (`spectral.wgsl`) adds it, weighted into CIE XYZ,
//! to a per-pixel sum; the last batch converts the sum to linear sRGB in cd m⁻² in the display's
//! radiance texture. The host's `render_spectral` (skyscatter-gpu) sums the same way on the CPU.

use crate::display::{radiance_texture, RADIANCE_FORMAT};
use crate::spectral_wgsl::{self, WORKGROUP_SIZE};
use bytemuck::{Pod, Zeroable};
use skyscatter::spectrum::SpectralSampling;
use skyscatter::Scene;
use wgpu::util::DeviceExt;

/// `Batch` of `spectral.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct BatchUniforms {
    xyz_from_channels: [[f32; 4]; 3],
    size: [u32; 4],
}

/// The XYZ weight of each channel of `batch`; a wavelength that repeats the one before it (the
/// padding of the last batch) weighs nothing, so that every wavelength counts once.
fn channel_weights(sampling: &SpectralSampling, batch: [usize; 3]) -> [[f32; 4]; 3] {
    let weights = sampling.xyz_weights();
    std::array::from_fn(|k| {
        if k > 0 && batch[k] == batch[k - 1] {
            [0.0; 4]
        } else {
            let w = weights[batch[k]];
            [w.x as f32, w.y as f32, w.z as f32, 0.0]
        }
    })
}

/// What a spectral frame draws: one scene and one accumulation per batch.
struct Prepared {
    scenes: Vec<Scene>,
    groups: Vec<wgpu::BindGroup>,
    /// Kept alive for the bind groups.
    _uniforms: Vec<wgpu::Buffer>,
    size: (u32, u32),
}

pub struct Spectral {
    pipeline: wgpu::ComputePipeline,
    layout: wgpu::BindGroupLayout,
    /// The renderer's output for one batch, the XYZ sum, and their size.
    targets: Option<(wgpu::Texture, wgpu::TextureView, wgpu::Buffer)>,
    prepared: Option<Prepared>,
}

impl Spectral {
    pub fn new(device: &wgpu::Device) -> Self {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("spectral.wgsl"),
            source: wgpu::ShaderSource::Wgsl(spectral_wgsl::source().into()),
        });
        let entry = |binding, ty| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty,
            count: None,
        };
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("spectral"),
            entries: &[
                entry(
                    0,
                    wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: false },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                ),
                entry(
                    1,
                    wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Storage { read_only: false },
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                ),
                entry(
                    2,
                    wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                ),
                entry(
                    3,
                    wgpu::BindingType::StorageTexture {
                        access: wgpu::StorageTextureAccess::WriteOnly,
                        format: RADIANCE_FORMAT,
                        view_dimension: wgpu::TextureViewDimension::D2,
                    },
                ),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("spectral"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("spectral accumulate"),
            layout: Some(&pipeline_layout),
            module: &module,
            entry_point: Some("accumulate"),
            compilation_options: Default::default(),
            cache: None,
        });
        Self { pipeline, layout, targets: None, prepared: None }
    }

    /// Get ready to draw `scenes` (one per batch of `sampling`, as `state::spectral_batches`
    /// makes them) at `width × height`, ending in `srgb` (the display's radiance texture).
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        sampling: &SpectralSampling,
        scenes: Vec<Scene>,
        srgb: &wgpu::TextureView,
        (width, height): (u32, u32),
    ) {
        let size = wgpu::Extent3d { width, height, depth_or_array_layers: 1 };
        if self.targets.as_ref().is_none_or(|(t, _, _)| t.size() != size) {
            let (texture, view) = radiance_texture(device, "spectral batch radiance", size);
            let sum = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("spectral xyz sum"),
                size: 16 * width as u64 * height as u64,
                usage: wgpu::BufferUsages::STORAGE,
                mapped_at_creation: false,
            });
            self.targets = Some((texture, view, sum));
        }
        let (_, view, sum) = self.targets.as_ref().expect("made above");
        let batches = sampling.batches();
        let last = batches.len() - 1;
        let mut uniforms = Vec::new();
        let mut groups = Vec::new();
        for (k, batch) in batches.iter().enumerate() {
            let u = BatchUniforms {
                xyz_from_channels: channel_weights(sampling, *batch),
                size: [width, height, u32::from(k == 0), u32::from(k == last)],
            };
            // Its own buffer per batch: written once here, never between the frame's submissions.
            let buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("spectral batch"),
                contents: bytemuck::bytes_of(&u),
                usage: wgpu::BufferUsages::UNIFORM,
            });
            groups.push(device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("spectral"),
                layout: &self.layout,
                entries: &[
                    wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::TextureView(view) },
                    wgpu::BindGroupEntry { binding: 1, resource: sum.as_entire_binding() },
                    wgpu::BindGroupEntry { binding: 2, resource: buffer.as_entire_binding() },
                    wgpu::BindGroupEntry { binding: 3, resource: wgpu::BindingResource::TextureView(srgb) },
                ],
            }));
            uniforms.push(buffer);
        }
        self.prepared = Some(Prepared { scenes, groups, _uniforms: uniforms, size: (width, height) });
    }

    /// Spectral rendering off: the next frames draw the scene's own channels.
    pub fn clear(&mut self) {
        self.prepared = None;
    }

    /// The batches' scenes of the prepared frame, or `None` when spectral rendering is off.
    pub fn scenes(&self) -> Option<&[Scene]> {
        self.prepared.as_ref().map(|p| p.scenes.as_slice())
    }

    /// Where the renderer draws each batch.
    pub fn batch_target(&self) -> Option<&wgpu::TextureView> {
        self.targets.as_ref().map(|(_, v, _)| v)
    }

    /// Add batch `k`, just drawn into `batch_target`, to the sum (and write sRGB after the last).
    pub fn record(&self, encoder: &mut wgpu::CommandEncoder, k: usize) {
        let Some(p) = &self.prepared else { return };
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("spectral accumulate"),
            timestamp_writes: None,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &p.groups[k], &[]);
        pass.dispatch_workgroups(p.size.0.div_ceil(WORKGROUP_SIZE), p.size.1.div_ceil(WORKGROUP_SIZE), 1);
    }
}
