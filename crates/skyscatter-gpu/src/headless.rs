//! Headless use: a device of its own, pictures and ray queries read back to the host.

use crate::renderer::{Path, SkyRenderer};
use crate::uniforms::Ray;
use glam::DVec3;
use skyscatter::scattering::LightSource;
use skyscatter::Error;
use skyscatter::Scene;

/// The one line a user sees when no adapter is found.
pub const NO_ADAPTER: &str = if cfg!(target_os = "macos") || cfg!(target_os = "ios") {
    "no GPU adapter found: this needs Metal (macOS 10.13 or later)"
} else if cfg!(windows) {
    "no GPU adapter found: this needs a DirectX 12 or Vulkan driver"
} else {
    "no GPU adapter found: install a Vulkan driver (Debian: mesa-vulkan-drivers)"
};

/// A device and queue of its own, for headless rendering.
pub struct Gpu {
    pub instance: wgpu::Instance,
    pub adapter: wgpu::Adapter,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    /// Whether the device was created with timestamp queries.
    pub timestamps: bool,
}

impl Gpu {
    /// The best adapter of the platform's primary backends (Vulkan, Metal, DX12, or the
    /// browser's WebGPU); a typed error naming the missing driver when there is none.
    /// `WGPU_BACKEND` (wgpu's own variable, e.g. `vulkan` or `dx12`) narrows the choice.
    pub fn new() -> Result<Self, Error> {
        Self::without_features(wgpu::Features::empty())
    }

    /// `new` with none of `excluded` on the device, whatever the adapter has: the paths a device
    /// without them takes (e.g. the half-float sky-view table of a device that cannot filter
    /// f32, `bindings::sky_view_lut_format`), drawn on one that has them.
    pub fn without_features(excluded: wgpu::Features) -> Result<Self, Error> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        if std::env::var_os("WGPU_BACKEND").is_none() {
            desc.backends = wgpu::Backends::PRIMARY;
        }
        let instance = wgpu::Instance::new(desc);
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            ..Default::default()
        }))
        .map_err(|_| Error::Output(NO_ADAPTER.into()))?;
        // Each where the adapter has it: timestamps for the benchmark; the stars add up in f32
        // where the device blends it (`bindings::star_radiance_format`); the sky-view table in
        // f32 where the device filters it (`bindings::sky_view_lut_format`).
        let wanted =
            wgpu::Features::TIMESTAMP_QUERY | wgpu::Features::FLOAT32_BLENDABLE | wgpu::Features::FLOAT32_FILTERABLE;
        let required_features = adapter.features() & wanted & !excluded;
        let timestamps = required_features.contains(wgpu::Features::TIMESTAMP_QUERY);
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("skyscatter"),
            required_features,
            required_limits: wgpu::Limits::default(),
            ..Default::default()
        }))
        .map_err(|e| Error::Output(format!("GPU device request failed on {}: {e}", adapter.get_info().name)))?;
        Ok(Self { instance, adapter, device, queue, timestamps })
    }

    /// "name (backend, driver)".
    pub fn adapter_name(&self) -> String {
        let i = self.adapter.get_info();
        let driver =
            if i.driver_info.is_empty() { i.driver.clone() } else { format!("{} {}", i.driver, i.driver_info) };
        format!("{} ({:?}, {})", i.name, i.backend, driver.trim())
    }

    /// Block until the queue is idle.
    pub fn wait(&self) {
        let _ = self.device.poll(wgpu::PollType::Wait { submission_index: None, timeout: None });
    }
}

/// A picture read back: linear radiance, rows top to bottom.
pub struct Image {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<[f32; 3]>,
    /// A spectral picture's scotopic luminance per pixel, in `pixels`' order (scotopic cd m⁻²,
    /// CIE 1951 V′: the EXR's `Y_scotopic` channel); None for a three-channel frame.
    pub scotopic: Option<Vec<f32>>,
    pub path: Path,
}

/// A 2-D texture of `width × height`, one level, one sample.
fn texture_2d(
    device: &wgpu::Device,
    label: &str,
    (width, height): (u32, u32),
    format: wgpu::TextureFormat,
    usage: wgpu::TextureUsages,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    })
}

/// An Rgba32Float storage texture of `width × height` with copy-out.
pub fn output_texture(device: &wgpu::Device, width: u32, height: u32) -> wgpu::Texture {
    use wgpu::TextureUsages as U;
    let usage = U::STORAGE_BINDING | U::COPY_SRC | U::TEXTURE_BINDING;
    texture_2d(device, "picture", (width, height), wgpu::TextureFormat::Rgba32Float, usage)
}

/// Read a buffer back (it must have MAP_READ usage).
pub fn read_buffer(gpu: &Gpu, buffer: &wgpu::Buffer) -> Vec<u8> {
    let slice = buffer.slice(..);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    gpu.wait();
    rx.recv().expect("map callback").expect("buffer mapping");
    let bytes = slice.get_mapped_range().expect("mapped range").to_vec();
    buffer.unmap();
    bytes
}

/// Copy a texture of `texel_bytes` per texel to the host: `height` rows of `width` texels each,
/// unpadded.
fn read_texels(gpu: &Gpu, texture: &wgpu::Texture, width: u32, height: u32, texel_bytes: u32) -> Vec<u8> {
    read_level(gpu, texture, 0, 1, (width, height), texel_bytes)
}

/// Level `mip` of `layers` layers of `size` texels, unpadded, layer after layer.
fn read_level(
    gpu: &Gpu,
    texture: &wgpu::Texture,
    mip: u32,
    layers: u32,
    (width, height): (u32, u32),
    texel_bytes: u32,
) -> Vec<u8> {
    let row = width * texel_bytes;
    let padded = row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let buffer = gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size: padded as u64 * height as u64 * layers as u64,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut encoder = gpu.device.create_command_encoder(&Default::default());
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: mip,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded),
                rows_per_image: Some(height),
            },
        },
        wgpu::Extent3d { width, height, depth_or_array_layers: layers },
    );
    gpu.queue.submit([encoder.finish()]);
    let bytes = read_buffer(gpu, &buffer);
    (0..(height * layers) as usize)
        .flat_map(|j| bytes[j * padded as usize..j * padded as usize + row as usize].to_vec())
        .collect()
}

/// A cube for `SkyRenderer::record_environment` with copy-out: `size`² faces, `mips` levels.
pub fn environment_cube(device: &wgpu::Device, size: u32, mips: u32) -> wgpu::Texture {
    use wgpu::TextureUsages as U;
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some("environment cube"),
        size: wgpu::Extent3d { width: size, height: size, depth_or_array_layers: 6 },
        mip_level_count: mips,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: crate::bindings::ENVIRONMENT_FORMAT,
        usage: U::STORAGE_BINDING | U::TEXTURE_BINDING | U::COPY_SRC,
        view_formats: &[],
    })
}

/// The nine SH coefficients' buffer for `record_environment`, with copy-out.
pub fn environment_sh_buffer(device: &wgpu::Device) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("environment SH"),
        size: 144,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    })
}

/// Every level of an environment cube as the core's `Cube`s (finest first).
pub fn read_environment_cube(gpu: &Gpu, texture: &wgpu::Texture) -> Vec<skyscatter::environment_map::Cube> {
    (0..texture.mip_level_count())
        .map(|mip| {
            let n = (texture.width() >> mip).max(1);
            let bytes = read_level(gpu, texture, mip, 6, (n, n), 8);
            let halves: Vec<f32> =
                bytes.chunks_exact(2).map(|b| half::f16::from_le_bytes([b[0], b[1]]).to_f32()).collect();
            let texels: Vec<DVec3> =
                halves.chunks_exact(4).map(|p| DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64)).collect();
            let face = (n * n) as usize;
            skyscatter::environment_map::Cube {
                size: n as usize,
                faces: std::array::from_fn(|f| texels[f * face..(f + 1) * face].to_vec()),
            }
        })
        .collect()
}

/// A buffer copied to the host (any usage with COPY_SRC).
pub fn copy_buffer_to_host(gpu: &Gpu, buffer: &wgpu::Buffer) -> Vec<u8> {
    let staging = gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size: buffer.size(),
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut encoder = gpu.device.create_command_encoder(&Default::default());
    encoder.copy_buffer_to_buffer(buffer, 0, &staging, 0, buffer.size());
    gpu.queue.submit([encoder.finish()]);
    read_buffer(gpu, &staging)
}

/// Copy an Rgba32Float texture to the host as RGB rows.
pub fn read_rgba32f(gpu: &Gpu, texture: &wgpu::Texture, width: u32, height: u32) -> Vec<[f32; 3]> {
    let bytes = read_texels(gpu, texture, width, height, 16);
    bytemuck::cast_slice::<u8, f32>(&bytes).chunks_exact(4).map(|p| [p[0], p[1], p[2]]).collect()
}

/// Copy an Rgba16Float texture to the host as RGBA (the star radiance texture,
/// `SkyRenderer::star_radiance_texture`).
pub fn read_rgba16f(gpu: &Gpu, texture: &wgpu::Texture, width: u32, height: u32) -> Vec<[f32; 4]> {
    let bytes = read_texels(gpu, texture, width, height, 8);
    let halves: Vec<f32> = bytes.chunks_exact(2).map(|b| half::f16::from_le_bytes([b[0], b[1]]).to_f32()).collect();
    halves.chunks_exact(4).map(|p| [p[0], p[1], p[2], p[3]]).collect()
}

/// The format `display_texture` holds: 8-bit display values, as a canvas, the sRGB curve
/// applied as they are stored (`record_display`).
pub const DISPLAY_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// A `DISPLAY_FORMAT` render target of `width × height` with copy-out, for `record_display`.
pub fn display_texture(device: &wgpu::Device, width: u32, height: u32) -> wgpu::Texture {
    let usage = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC;
    texture_2d(device, "display picture", (width, height), DISPLAY_FORMAT, usage)
}

/// Copy a `DISPLAY_FORMAT` texture to the host as RGB rows of 8-bit values.
pub fn read_rgba8(gpu: &Gpu, texture: &wgpu::Texture, width: u32, height: u32) -> Vec<[u8; 3]> {
    read_texels(gpu, texture, width, height, 4).chunks_exact(4).map(|p| [p[0], p[1], p[2]]).collect()
}

/// A uniform buffer holding `tone` for `record_display`.
pub fn tone_map_buffer(device: &wgpu::Device, tone: &skyscatter::render::ToneMap) -> wgpu::Buffer {
    use wgpu::util::DeviceExt;
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("tone map"),
        contents: bytemuck::bytes_of(&crate::uniforms::ToneMap::from(tone)),
        // STORAGE for automatic exposure to write its exposure into, COPY_SRC to read it back.
        usage: wgpu::BufferUsages::UNIFORM
            | wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::COPY_DST
            | wgpu::BufferUsages::COPY_SRC,
    })
}

/// Render `scene` with its camera and read the picture back.
pub fn render_image(gpu: &Gpu, renderer: &mut SkyRenderer, scene: &Scene) -> Result<Image, Error> {
    let path = renderer.update(scene)?;
    let (width, height) = renderer.size().expect("prepared");
    let texture = output_texture(&gpu.device, width, height);
    let view = texture.create_view(&Default::default());
    let mut encoder = gpu.device.create_command_encoder(&Default::default());
    renderer.record(&mut encoder, &view);
    gpu.queue.submit([encoder.finish()]);
    let pixels = read_rgba32f(gpu, &texture, width, height);
    Ok(Image { width, height, pixels, scotopic: None, path })
}

/// Rays per dispatch: the 1-D dispatch limit (65535 workgroups of 64) rounded down.
const RAYS_PER_BATCH: usize = 1 << 21;

/// Diffuse radiance along rays (scene frame, origin and unit direction), lit by `lights`
/// (`skyscatter radiance`'s unit-irradiance suns). Origins within 1 mm of a body's surface are
/// put just above it, as the CPU command does; in f32 "just above" is
/// `renderer::SURFACE_LIFT_ULPS` f32 steps of the radius (2 m on Earth), since 1 mm above
/// 6.36e6 m rounds back onto the sphere.
pub fn radiance(
    gpu: &Gpu,
    renderer: &mut SkyRenderer,
    scene: &Scene,
    lights: &[LightSource],
    rays: &[(DVec3, DVec3)],
) -> Result<Vec<[f32; 3]>, Error> {
    let mut out = Vec::with_capacity(rays.len());
    for batch in rays.chunks(RAYS_PER_BATCH) {
        let data: Vec<Ray> = batch
            .iter()
            .map(|&(o, d)| {
                let mut o = o;
                for b in &scene.bodies {
                    let rel = o - b.centre_m;
                    let h = rel.length() - b.radius_m;
                    if h.abs() <= 1e-3 {
                        let n = rel.normalize();
                        let r32 = b.radius_m as f32;
                        let lifted = f32::from_bits(r32.to_bits() + crate::renderer::SURFACE_LIFT_ULPS);
                        o = b.centre_m + n * lifted as f64;
                    }
                }
                Ray {
                    origin: [o.x as f32, o.y as f32, o.z as f32, 0.0],
                    direction: [d.x as f32, d.y as f32, d.z as f32, 0.0],
                }
            })
            .collect();
        renderer.update_for_rays(scene, lights, batch.len() as u32)?;
        use wgpu::util::DeviceExt;
        let rays_buffer = gpu.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("rays"),
            contents: bytemuck::cast_slice(&data),
            usage: wgpu::BufferUsages::STORAGE,
        });
        let size = (batch.len() * 16) as u64;
        let out_buffer = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("radiance"),
            size,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let readback = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("radiance readback"),
            size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        renderer.record_radiance_rays(&mut encoder, &rays_buffer, &out_buffer);
        encoder.copy_buffer_to_buffer(&out_buffer, 0, &readback, 0, size);
        gpu.queue.submit([encoder.finish()]);
        let bytes = read_buffer(gpu, &readback);
        let values: &[f32] = bytemuck::cast_slice(&bytes);
        out.extend(values.chunks_exact(4).map(|p| [p[0], p[1], p[2]]));
    }
    Ok(out)
}

/// A spectral picture: one three-wavelength frame per batch of `sampling`, added up in XYZ and
/// in scotopic luminance on the host with the weights of the CPU's `SpectralRenderer`, then
/// converted to linear sRGB in cd m⁻².
pub fn render_spectral(
    gpu: &Gpu,
    renderer: &mut SkyRenderer,
    scene: &Scene,
    sampling: &skyscatter::spectrum::SpectralSampling,
) -> Result<Image, Error> {
    let (mut xyz, mut scotopic): (Vec<DVec3>, Vec<f64>) = (Vec::new(), Vec::new());
    let mut last = None;
    let batches = sampling.batches();
    let weights = sampling.batch_xyz_weights().into_iter().zip(sampling.batch_scotopic_weights());
    for (&batch, (w, v)) in batches.iter().zip(weights) {
        // Each wavelength standing for its quadrature bin, as the CPU's spectral pictures take
        // them: an airglow line counts once, in its bin (`SpectralSampling::batch_scene`).
        let batch_scene = sampling.batch_scene(scene, batch)?;
        let frame = render_image(gpu, renderer, &batch_scene)?;
        if xyz.is_empty() {
            (xyz, scotopic) = (vec![DVec3::ZERO; frame.pixels.len()], vec![0.0; frame.pixels.len()]);
        }
        for ((acc, s), p) in xyz.iter_mut().zip(scotopic.iter_mut()).zip(&frame.pixels) {
            let p = p.map(f64::from);
            *acc += w[0] * p[0] + w[1] * p[1] + w[2] * p[2];
            *s += v[0] * p[0] + v[1] * p[1] + v[2] * p[2];
        }
        last = Some(frame);
    }
    let mut image = last.expect("a sampling has at least one batch");
    image.pixels = xyz
        .into_iter()
        .map(|v| {
            let c = skyscatter::spectrum::srgb_from_xyz(v);
            [c.x as f32, c.y as f32, c.z as f32]
        })
        .collect();
    image.scotopic = Some(scotopic.into_iter().map(|s| s as f32).collect());
    Ok(image)
}

/// A read-back picture is a source of rows for the core's PNG and EXR writers; a spectral one
/// also of its scotopic luminance, which an EXR keeps as the `Y_scotopic` channel.
impl skyscatter::render::RowSource for Image {
    fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    fn render_rows(&self, y0: u32, y1: u32, _cancel: &std::sync::atomic::AtomicBool) -> Result<Vec<[f32; 3]>, Error> {
        let w = self.width as usize;
        Ok(self.pixels[y0 as usize * w..y1 as usize * w].to_vec())
    }

    fn has_scotopic(&self) -> bool {
        self.scotopic.is_some()
    }

    fn render_rows_with_scotopic(
        &self,
        y0: u32,
        y1: u32,
        cancel: &std::sync::atomic::AtomicBool,
    ) -> Result<skyscatter::render::RowsWithScotopic, Error> {
        let w = self.width as usize;
        let rows = y0 as usize * w..y1 as usize * w;
        Ok((self.render_rows(y0, y1, cancel)?, self.scotopic.as_ref().map(|v| v[rows].to_vec())))
    }
}

/// The render pipeline of an application pass that draws one full-screen triangle (entry points
/// `vs` and `fs` of `module`, bind groups from the shader) into an Rgba32Float colour target and
/// a Depth32Float depth buffer, writing every fragment's depth (`frag_depth`): the geometry that
/// the examples and tests put under the sky and the aerial perspective.
pub fn geometry_pipeline(device: &wgpu::Device, module: &wgpu::ShaderModule) -> wgpu::RenderPipeline {
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("geometry"),
        layout: None,
        vertex: wgpu::VertexState {
            module,
            entry_point: Some("vs"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some("fs"),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::TextureFormat::Rgba32Float.into())],
        }),
        primitive: Default::default(),
        depth_stencil: Some(wgpu::DepthStencilState {
            format: wgpu::TextureFormat::Depth32Float,
            depth_write_enabled: Some(true),
            depth_compare: Some(wgpu::CompareFunction::Always),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: Default::default(),
        multiview_mask: None,
        cache: None,
    })
}

/// The colour (Rgba32Float) and depth (Depth32Float) targets of `geometry_pipeline` at `size`,
/// readable by `SkyRenderer::record_aerial_perspective`.
pub fn geometry_targets(device: &wgpu::Device, size: (u32, u32)) -> (wgpu::Texture, wgpu::Texture) {
    let usage = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING;
    (
        texture_2d(device, "geometry colour", size, wgpu::TextureFormat::Rgba32Float, usage),
        texture_2d(device, "geometry depth", size, wgpu::TextureFormat::Depth32Float, usage),
    )
}

/// Record the geometry pass of `geometry_pipeline` into `encoder`: `color` cleared to
/// transparent black and `depth` to 0 (the far plane of a reversed projection), then the one
/// triangle with bind group 0 `group` where the shader binds one.
pub fn record_geometry(
    encoder: &mut wgpu::CommandEncoder,
    pipeline: &wgpu::RenderPipeline,
    group: Option<&wgpu::BindGroup>,
    color: &wgpu::TextureView,
    depth: &wgpu::TextureView,
) {
    let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("geometry"),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: color,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations { load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT), store: wgpu::StoreOp::Store },
        })],
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: depth,
            depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(0.0), store: wgpu::StoreOp::Store }),
            stencil_ops: None,
        }),
        ..Default::default()
    });
    pass.set_pipeline(pipeline);
    if let Some(group) = group {
        pass.set_bind_group(0, group, &[]);
    }
    pass.draw(0..3, 0..1);
}

/// Trilinear filtering (linear between texels and between mip levels), clamped to the edge: how
/// a cube map of prefiltered mips is read at a fractional roughness level.
pub fn trilinear_sampler(device: &wgpu::Device, label: &str) -> wgpu::Sampler {
    device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some(label),
        mag_filter: wgpu::FilterMode::Linear,
        min_filter: wgpu::FilterMode::Linear,
        mipmap_filter: wgpu::MipmapFilterMode::Linear,
        ..Default::default()
    })
}
