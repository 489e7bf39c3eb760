//! Every resource a pass binds, with its binding index, WGSL name and type, and wgpu layout
//! entry, in one table: the shaders' `@group(0) @binding(n) var …` lines and the host's bind
//! group layouts are both generated from it, so an index or a type cannot drift apart.

/// A bindable resource. Reading and writing the same table are two resources (`…Out` is the
/// storage view that a pass writes), so no pass can bind one texture both ways.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Resource {
    Scene,
    TransmittanceLut,
    TransmittanceLutOut,
    MultipleScatteringLut,
    MultipleScatteringLutOut,
    GroundIrradiance,
    GroundIrradianceOut,
    /// Each scattering order's light and ground irradiance while the tables are built
    /// (`scattering_orders.wgsl`).
    ScatteringOrders,
    /// The sky-view table in the shader's hands: f32 radiance as the build pass writes it, read
    /// by the pass that encodes it into `SkyViewLut` (`sky_view_encode.wgsl`).
    SkyViewRadiance,
    SkyViewRadianceOut,
    SkyViewLut,
    SkyViewLutOut,
    /// The sky-view table over the sun's elevation (`sky_view_stack.wgsl`).
    SkyViewStack,
    SkyViewStackOut,
    AerialInscattering,
    AerialInscatteringOut,
    AerialTransmittance,
    AerialTransmittanceOut,
    /// The picture a render pass writes (the caller's target in the library API).
    Output,
    Rays,
    RadianceOut,
    ColorIn,
    DepthIn,
    ColorOut,
    /// The traced refraction of each body's atmosphere (`skyscatter::refraction`), computed on
    /// the host and uploaded: one layer per body.
    RefractionLut,
    /// The display's tone map (`uniforms::ToneMap`), the caller's buffer.
    ToneMap,
    /// The same buffer written by automatic exposure (`exposure_meter.wgsl`): a storage binding
    /// of a buffer made with `STORAGE` usage besides `UNIFORM`.
    ToneMapOut,
    /// Bilinear, clamp-to-edge: the hardware filtering of the tables stored in a filterable
    /// format (`sky_view_lut_format`).
    LinearSampler,
    /// One step of `record_environment` (`uniforms::EnvironmentParams`).
    EnvironmentParams,
    /// The source cube of `record_environment` as six layers (every level, or the one read).
    EnvironmentIn,
    /// The source cube as a cube, trilinear through `CubeSampler`.
    EnvironmentCube,
    /// Trilinear (mipmaps linear), for reading the source cube between its levels.
    CubeSampler,
    /// A level of a cube being written (the source's, or the caller's specular cube).
    EnvironmentOut,
    /// The caller's nine spherical-harmonic coefficients (vec4 each, w unused).
    ShOut,
    /// The scene's stars as the camera sees them (`uniforms::Star`, computed on the host by
    /// `skyscatter::stars::stars_seen_in`), read by the vertex stage of the point-splat pass.
    Stars,
    /// The stars' radiance per pixel of the picture (`draw_point_splats.wgsl` adds each star's
    /// four tent shares into it), × `Camera::star_radiance_scale`: read by the picture passes.
    StarRadiance,
    /// The rod image's scotopic luminance, blurred (`rod_blur.wgsl`): read by the next blur
    /// pass and by the display passes.
    RodImage,
    RodImageOut,
    /// The workgroup counts of the blur passes and the display's draw arguments, written by the
    /// meter (`exposure_meter.wgsl`) and read by `dispatch_workgroups_indirect` and
    /// `draw_indirect` (`ROD_DISPATCH_WORDS`).
    RodDispatchOut,
}

/// The words of `Resource::RodDispatchOut`: the blur passes' workgroup counts (0–2, word 3
/// unused) and the display's three draws' arguments (4–7, 8–11, 12–15; `display_sky_view.wgsl`).
pub const ROD_DISPATCH_WORDS: usize = 16;

/// The rod image's texel format: one scalar, storage-capable on every WebGPU device.
pub const ROD_IMAGE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Float;

/// The LUTs' texel format: half floats cannot hold the 1e-4 transmittances of long paths.
pub const LUT_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;

/// The sky-view LUT's texel format on a device with `features`, which every pixel reads with one
/// hardware-filtered sample: Rgba32Float where the device filters it (`FLOAT32_FILTERABLE`,
/// optional in WebGPU; SwiftShader, lavapipe and desktop GPUs have it), else Rgba16Float, which
/// every WebGPU device filters. The sky's radiance runs from 10 (a sunlit aureole) to 10⁻⁸
/// W m⁻² sr⁻¹ nm⁻¹ (a moonlit night), where half floats keep only subnormals or zero, so the
/// table is stored scaled by a power of two that puts its brightest texel near 2¹²
/// (`sky_view_encode.wgsl`), the exponent in alpha; in half floats it then keeps 11-bit
/// significands (5e-4 relative), within the GPU's bound against the CPU. In f32 the scaling is
/// exact and the filter converts no half floats: on SwiftShader the static viewer frame took
/// 76–81 ms against 81–126 ms in half floats (three interleaved runs of 60 frames each).
pub fn sky_view_lut_format(features: wgpu::Features) -> wgpu::TextureFormat {
    if features.contains(wgpu::Features::FLOAT32_FILTERABLE) {
        wgpu::TextureFormat::Rgba32Float
    } else {
        wgpu::TextureFormat::Rgba16Float
    }
}

/// The texel formats a renderer's shaders and bind group layouts are made for: the picture's
/// (and the aerial-perspective output's), given by the caller, and the sky-view table's, which
/// the device decides (`sky_view_lut_format`), as it decides whether the multiple-scattering
/// table (`LUT_FORMAT`) is read through the sampler.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TexelFormats {
    pub output: wgpu::TextureFormat,
    pub sky_view_lut: wgpu::TextureFormat,
    /// The device filters `LUT_FORMAT` (`FLOAT32_FILTERABLE`): the multiple-scattering table is
    /// bound filterable and sampled by the hardware (`multiple_scattering_moments.wgsl`).
    pub filterable_lut: bool,
}

impl TexelFormats {
    /// Pictures in `output` on a device with `features`.
    pub fn new(output: wgpu::TextureFormat, features: wgpu::Features) -> Self {
        Self {
            output,
            sky_view_lut: sky_view_lut_format(features),
            filterable_lut: features.contains(wgpu::Features::FLOAT32_FILTERABLE),
        }
    }
}

pub const ALL_RESOURCES: &[Resource] = &[
    Resource::Scene,
    Resource::TransmittanceLut,
    Resource::TransmittanceLutOut,
    Resource::MultipleScatteringLut,
    Resource::MultipleScatteringLutOut,
    Resource::GroundIrradiance,
    Resource::GroundIrradianceOut,
    Resource::ScatteringOrders,
    Resource::SkyViewRadiance,
    Resource::SkyViewRadianceOut,
    Resource::SkyViewLut,
    Resource::SkyViewLutOut,
    Resource::SkyViewStack,
    Resource::SkyViewStackOut,
    Resource::AerialInscattering,
    Resource::AerialInscatteringOut,
    Resource::AerialTransmittance,
    Resource::AerialTransmittanceOut,
    Resource::Output,
    Resource::Rays,
    Resource::RadianceOut,
    Resource::ColorIn,
    Resource::DepthIn,
    Resource::ColorOut,
    Resource::RefractionLut,
    Resource::ToneMap,
    Resource::ToneMapOut,
    Resource::LinearSampler,
    Resource::EnvironmentParams,
    Resource::EnvironmentIn,
    Resource::EnvironmentCube,
    Resource::CubeSampler,
    Resource::EnvironmentOut,
    Resource::ShOut,
    Resource::Stars,
    Resource::StarRadiance,
    Resource::RodImage,
    Resource::RodImageOut,
    Resource::RodDispatchOut,
];

/// The star radiance texture's format (`Resource::StarRadiance`) on a device with `features`.
/// The point-splat pass adds the stars' shares into it by the blend unit, so it must be a format
/// the device blends: Rgba32Float where it can (`FLOAT32_BLENDABLE`, optional in WebGPU; lavapipe
/// and desktop GPUs have it), else Rgba16Float, which every WebGPU device blends. In half floats
/// each blend rounds the texel's sum to 11 bits: at most 2⁻¹² relative to nearest, and lavapipe
/// truncates (2⁻¹⁰ at most, 3.5·10⁻⁴ on average per blend), so a panorama whose texels each take a
/// few stars' shares loses 10⁻³ of its starlight; in f32 the rounding is 2⁻²⁴. The range of half
/// floats is set by `Camera::star_radiance_scale` (`STAR_RADIANCE_PEAK_LOG2`).
pub fn star_radiance_format(features: wgpu::Features) -> wgpu::TextureFormat {
    if features.contains(wgpu::Features::FLOAT32_BLENDABLE) {
        wgpu::TextureFormat::Rgba32Float
    } else {
        wgpu::TextureFormat::Rgba16Float
    }
}

/// The texel format of the environment cubes (the caller's and the source): what KTX2 files and
/// engines take, filterable and storage-capable on every WebGPU device.
pub const ENVIRONMENT_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

/// WGSL's name of a storage texel format.
pub fn wgsl_texel_format(format: wgpu::TextureFormat) -> &'static str {
    match format {
        wgpu::TextureFormat::Rgba16Float => "rgba16float",
        wgpu::TextureFormat::Rgba32Float => "rgba32float",
        wgpu::TextureFormat::R32Float => "r32float",
        other => panic!("unsupported storage format {other:?}: use Rgba16Float or Rgba32Float"),
    }
}

impl Resource {
    /// The binding index in group 0.
    pub fn binding(self) -> u32 {
        ALL_RESOURCES.iter().position(|r| *r == self).expect("listed") as u32
    }

    pub fn wgsl_name(self) -> &'static str {
        match self {
            Resource::Scene => "scene",
            Resource::TransmittanceLut => "transmittance_lut",
            Resource::TransmittanceLutOut => "transmittance_lut_out",
            Resource::MultipleScatteringLut => "multiple_scattering_lut",
            Resource::MultipleScatteringLutOut => "multiple_scattering_lut_out",
            Resource::GroundIrradiance => "ground_irradiance",
            Resource::GroundIrradianceOut => "ground_irradiance_out",
            Resource::ScatteringOrders => "scattering_orders",
            Resource::SkyViewRadiance => "sky_view_radiance",
            Resource::SkyViewRadianceOut => "sky_view_radiance_out",
            Resource::SkyViewLut => "sky_view_lut",
            Resource::SkyViewLutOut => "sky_view_lut_out",
            Resource::SkyViewStack => "sky_view_stack",
            Resource::SkyViewStackOut => "sky_view_stack_out",
            Resource::AerialInscattering => "aerial_inscattering",
            Resource::AerialInscatteringOut => "aerial_inscattering_out",
            Resource::AerialTransmittance => "aerial_transmittance",
            Resource::AerialTransmittanceOut => "aerial_transmittance_out",
            Resource::Output => "output",
            Resource::Rays => "rays",
            Resource::RadianceOut => "radiance_out",
            Resource::ColorIn => "color_in",
            Resource::DepthIn => "depth_in",
            Resource::ColorOut => "color_out",
            Resource::RefractionLut => "refraction_lut",
            Resource::ToneMap => "tone_map",
            Resource::ToneMapOut => "tone_map_out",
            Resource::LinearSampler => "linear_sampler",
            Resource::EnvironmentParams => "environment_params",
            Resource::EnvironmentIn => "environment_in",
            Resource::EnvironmentCube => "environment_cube",
            Resource::CubeSampler => "cube_sampler",
            Resource::EnvironmentOut => "environment_out",
            Resource::ShOut => "sh_out",
            Resource::Stars => "stars",
            Resource::StarRadiance => "star_radiance",
            Resource::RodImage => "rod_image",
            Resource::RodImageOut => "rod_image_out",
            Resource::RodDispatchOut => "rod_dispatch",
        }
    }

    /// The declaration after `var`: address space, name and type, for textures of `formats`.
    pub fn wgsl_declaration(self, formats: TexelFormats) -> String {
        let lut = wgsl_texel_format(LUT_FORMAT);
        let sky_view = wgsl_texel_format(formats.sky_view_lut);
        let out = wgsl_texel_format(formats.output);
        let name = self.wgsl_name();
        match self {
            Resource::Scene => format!("<uniform> {name}: SceneUniforms"),
            Resource::TransmittanceLut
            | Resource::MultipleScatteringLut
            | Resource::RefractionLut
            | Resource::SkyViewStack => format!(" {name}: texture_2d_array<f32>"),
            Resource::TransmittanceLutOut | Resource::MultipleScatteringLutOut | Resource::SkyViewStackOut => {
                format!(" {name}: texture_storage_2d_array<{lut}, write>")
            }
            Resource::GroundIrradiance => format!("<storage, read> {name}: array<vec4<f32>>"),
            Resource::GroundIrradianceOut | Resource::ScatteringOrders => {
                format!("<storage, read_write> {name}: array<vec4<f32>>")
            }
            Resource::SkyViewLut
            | Resource::SkyViewRadiance
            | Resource::ColorIn
            | Resource::StarRadiance
            | Resource::RodImage => format!(" {name}: texture_2d<f32>"),
            Resource::RodImageOut => {
                format!(" {name}: texture_storage_2d<{}, write>", wgsl_texel_format(ROD_IMAGE_FORMAT))
            }
            Resource::RodDispatchOut => format!("<storage, read_write> {name}: array<u32, {ROD_DISPATCH_WORDS}>"),
            Resource::SkyViewRadianceOut => format!(" {name}: texture_storage_2d<{lut}, write>"),
            Resource::SkyViewLutOut => format!(" {name}: texture_storage_2d<{sky_view}, write>"),
            Resource::AerialInscattering | Resource::AerialTransmittance => format!(" {name}: texture_3d<f32>"),
            Resource::AerialInscatteringOut | Resource::AerialTransmittanceOut => {
                format!(" {name}: texture_storage_3d<{lut}, write>")
            }
            Resource::Output | Resource::ColorOut => format!(" {name}: texture_storage_2d<{out}, write>"),
            Resource::Rays => format!("<storage, read> {name}: array<Ray>"),
            Resource::Stars => format!("<storage, read> {name}: array<Star>"),
            Resource::RadianceOut => format!("<storage, read_write> {name}: array<vec4<f32>>"),
            Resource::DepthIn => format!(" {name}: texture_depth_2d"),
            Resource::ToneMap => format!("<uniform> {name}: ToneMap"),
            Resource::ToneMapOut => format!("<storage, read_write> {name}: ToneMap"),
            Resource::LinearSampler | Resource::CubeSampler => format!(" {name}: sampler"),
            Resource::EnvironmentParams => format!("<uniform> {name}: EnvironmentParams"),
            Resource::EnvironmentIn => format!(" {name}: texture_2d_array<f32>"),
            Resource::EnvironmentCube => format!(" {name}: texture_cube<f32>"),
            Resource::EnvironmentOut => {
                format!(" {name}: texture_storage_2d_array<{}, write>", wgsl_texel_format(ENVIRONMENT_FORMAT))
            }
            Resource::ShOut => format!("<storage, read_write> {name}: array<vec4<f32>, 9>"),
        }
    }

    /// `@group(0) @binding(n) var… ;`
    pub fn wgsl_binding(self, formats: TexelFormats) -> String {
        format!("@group(0) @binding({}) var{};\n", self.binding(), self.wgsl_declaration(formats))
    }

    pub fn layout_entry(self, formats: TexelFormats) -> wgpu::BindGroupLayoutEntry {
        self.layout_entry_in(formats, wgpu::ShaderStages::COMPUTE)
    }

    /// `layout_entry` for the shader stages `visibility` (a render pass's fragment stage).
    pub fn layout_entry_in(self, formats: TexelFormats, visibility: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
        use wgpu::{
            BindingType, BufferBindingType, SamplerBindingType, StorageTextureAccess, TextureSampleType,
            TextureViewDimension,
        };
        let texture = |view_dimension| BindingType::Texture {
            sample_type: TextureSampleType::Float { filterable: false },
            view_dimension,
            multisampled: false,
        };
        let storage_texture = |format, view_dimension| BindingType::StorageTexture {
            access: StorageTextureAccess::WriteOnly,
            format,
            view_dimension,
        };
        let buffer = |ty| BindingType::Buffer { ty, has_dynamic_offset: false, min_binding_size: None };
        let ty = match self {
            Resource::Scene | Resource::ToneMap | Resource::EnvironmentParams => buffer(BufferBindingType::Uniform),
            Resource::MultipleScatteringLut => BindingType::Texture {
                sample_type: TextureSampleType::Float { filterable: formats.filterable_lut },
                view_dimension: TextureViewDimension::D2Array,
                multisampled: false,
            },
            Resource::TransmittanceLut | Resource::RefractionLut | Resource::SkyViewStack => {
                texture(TextureViewDimension::D2Array)
            }
            Resource::TransmittanceLutOut | Resource::MultipleScatteringLutOut | Resource::SkyViewStackOut => {
                storage_texture(LUT_FORMAT, TextureViewDimension::D2Array)
            }
            Resource::GroundIrradiance | Resource::Rays | Resource::Stars => {
                buffer(BufferBindingType::Storage { read_only: true })
            }
            Resource::GroundIrradianceOut
            | Resource::RadianceOut
            | Resource::ScatteringOrders
            | Resource::ToneMapOut
            | Resource::RodDispatchOut => buffer(BufferBindingType::Storage { read_only: false }),
            Resource::SkyViewLut => BindingType::Texture {
                sample_type: TextureSampleType::Float { filterable: true },
                view_dimension: TextureViewDimension::D2,
                multisampled: false,
            },
            Resource::ColorIn | Resource::SkyViewRadiance | Resource::StarRadiance | Resource::RodImage => {
                texture(TextureViewDimension::D2)
            }
            Resource::RodImageOut => storage_texture(ROD_IMAGE_FORMAT, TextureViewDimension::D2),
            Resource::SkyViewRadianceOut => storage_texture(LUT_FORMAT, TextureViewDimension::D2),
            Resource::SkyViewLutOut => storage_texture(formats.sky_view_lut, TextureViewDimension::D2),
            Resource::AerialInscattering | Resource::AerialTransmittance => texture(TextureViewDimension::D3),
            Resource::AerialInscatteringOut | Resource::AerialTransmittanceOut => {
                storage_texture(LUT_FORMAT, TextureViewDimension::D3)
            }
            Resource::Output | Resource::ColorOut => storage_texture(formats.output, TextureViewDimension::D2),
            Resource::DepthIn => BindingType::Texture {
                sample_type: TextureSampleType::Depth,
                view_dimension: TextureViewDimension::D2,
                multisampled: false,
            },
            Resource::LinearSampler | Resource::CubeSampler => BindingType::Sampler(SamplerBindingType::Filtering),
            Resource::EnvironmentIn => BindingType::Texture {
                sample_type: TextureSampleType::Float { filterable: true },
                view_dimension: TextureViewDimension::D2Array,
                multisampled: false,
            },
            Resource::EnvironmentCube => BindingType::Texture {
                sample_type: TextureSampleType::Float { filterable: true },
                view_dimension: TextureViewDimension::Cube,
                multisampled: false,
            },
            Resource::EnvironmentOut => storage_texture(ENVIRONMENT_FORMAT, TextureViewDimension::D2Array),
            Resource::ShOut => buffer(BufferBindingType::Storage { read_only: false }),
        };
        wgpu::BindGroupLayoutEntry { binding: self.binding(), visibility, ty, count: None }
    }
}
