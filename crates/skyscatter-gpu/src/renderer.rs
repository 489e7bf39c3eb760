//! `SkyRenderer`: the library API for other wgpu programs.
//!
//! Created from the caller's device and queue; `update` takes a `skyscatter::Scene` (its camera,
//! suns and bodies); `record` records every pass into the caller's encoder and writes the picture
//! (linear radiance, the scene's radiance unit) into the caller's storage texture;
//! `record_aerial_perspective` adds the atmosphere between the camera and the caller's own
//! geometry, from its colour and depth buffers.
//!
//! Two paths, chosen as the CPU renderer chooses (`SkyView::applies`):
//! - the LUT path (Hillaire 2020) wherever the camera is inside body 0's atmosphere and every
//!   other body is airless and outside it (the Moon): transmittance, ground irradiance,
//!   multiple-scattering, sky-view and aerial-perspective tables over every light, then one
//!   cheap lookup per pixel, with the discs and the airless bodies drawn over it;
//! - the ray-march path otherwise (space views, bodies with their own air): the tables of every
//!   body's atmosphere, then the full march per pixel.
//!
//! The tables that depend only on the bodies (transmittance, the scattering orders, the ground's
//! irradiance: `Pass::atmosphere_tables`) are rebuilt by `record` when the bytes those passes
//! read (the bodies' uniforms) differ from the last build's, so no change can leave them stale;
//! timed records (benchmarks) rebuild them always. On a software rasteriser they are seconds of
//! work (eight orders of 2,048 texels × 64 directions × 20 steps for Earth), and a camera or a
//! sun that moves does not change them. Every other table is rebuilt by every `record`.
//!
//! A scene's stars (`scene.stars`) are traced on the host by the core when what they depend on
//! changes (25 ms for the 9,000 stars of the catalogue) and drawn by a render pass into a star
//! radiance texture before each picture pass, which adds its pixel's texel (`point_splats.rs`).

use crate::bindings::{Resource, TexelFormats, LUT_FORMAT, ROD_IMAGE_FORMAT};
use crate::constants::*;
use crate::shaders::Pass;
use crate::shape::{SceneShape, Sunlight};
use crate::uniforms::{scene_uniforms, validate_for_gpu, DepthProjection, SceneUniforms};
use glam::DVec3;
use skyscatter::lut::SkyViewAzimuth;
use skyscatter::night_vision::NightVision;
use skyscatter::render::{CameraRig, PixelRect};
use skyscatter::scattering::LightSource;
use skyscatter::scene::{RenderPath, Scene};
use skyscatter::Error;
use std::collections::HashMap;

/// Which integrator draws the picture.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Path {
    /// Hillaire's tables with the sky-view LUT.
    Lut,
    /// Per-pixel ray march.
    RayMarch,
}

impl Path {
    /// As the CPU's `Renderer::path_name`.
    pub fn name(self) -> &'static str {
        match self {
            Path::Lut => "sky-view",
            Path::RayMarch => "march",
        }
    }
}

/// Whether the LUT path can draw the scene from `camera` (mirrors `SkyView::applies`; `validate_for_gpu`
/// refuses the reference mode).
pub fn lut_path_applies(scene: &Scene, lights: &[LightSource], camera: DVec3) -> bool {
    skyscatter::render::SkyView::fits(scene, lights, camera)
}

/// The sky-view table's width in texels for a frame: the full-azimuth width where the frame's
/// table covers φ ∈ (−π, π] (`SkyViewFrame::light_side.w`).
fn sky_view_width(uniforms: &SceneUniforms) -> u32 {
    let azimuth = if uniforms.sky_view.light_side[3] != 0.0 { SkyViewAzimuth::Full } else { SkyViewAzimuth::Half };
    azimuth.width(SKY_VIEW_LUT_WIDTH) as u32
}

/// The path `scene.render.path` asks for, with the CPU renderer's error when the sky view is
/// forced where it cannot apply.
pub fn choose_path(scene: &Scene, lights: &[LightSource], camera: DVec3) -> Result<Path, Error> {
    let applies = lut_path_applies(scene, lights, camera);
    match scene.render.path {
        RenderPath::Auto => Ok(if applies { Path::Lut } else { Path::RayMarch }),
        RenderPath::March => Ok(Path::RayMarch),
        RenderPath::SkyView if applies => Ok(Path::Lut),
        RenderPath::SkyView => Err(Error::invalid(
            "render.path",
            "sky-view",
            "march or auto for this scene: the sky-view LUT needs the camera inside body 0's atmosphere, a light, and every other body airless and outside that atmosphere",
        )),
    }
}

/// A camera on (or a hair above) a body's surface, put `SURFACE_LIFT_ULPS` f32 steps of the
/// radius above it (2 m on Earth). On the sphere itself every upward ray meets the surface at
/// t = 0; the f32 frame cannot hold the 1 mm lift the CPU's radiance command uses, and a
/// position's length in f32 is good to about one step, so four keep the camera outside.
pub const SURFACE_LIFT_ULPS: u32 = 4;

pub fn lift_off_surfaces(scene: &Scene, camera: DVec3) -> DVec3 {
    let mut p = camera;
    for b in &scene.bodies {
        let rel = p - b.centre_m;
        let r32 = b.radius_m as f32;
        let lifted = f32::from_bits(r32.to_bits() + SURFACE_LIFT_ULPS) as f64;
        let d = rel.length();
        if d > 0.0 && d >= b.radius_m - 1e-3 && d < lifted {
            p = b.centre_m + rel / d * lifted;
        }
    }
    p
}

/// Whether two frames have the same sky-view LUT: equal uniforms but for the camera's
/// orientation, picture size and star scale (the table is in the camera's local frame,
/// `SkyViewFrame`), and the same pipelines (the sky-view column split is one of the uniforms;
/// the stars are drawn over the picture, not into the table).
fn same_sky_view(a: &Frame, b: &Frame) -> bool {
    a.path == b.path
        && a.shape.any_stars() == b.shape.any_stars()
        && bytemuck::bytes_of(&uniforms_but_camera(a)) == bytemuck::bytes_of(&uniforms_but_camera(b))
}

/// The frame's uniforms with the camera's orientation, picture size and star scale zeroed:
/// what the sky-view table depends on.
fn uniforms_but_camera(frame: &Frame) -> SceneUniforms {
    let mut u = frame.uniforms;
    u.camera = bytemuck::Zeroable::zeroed();
    u
}

/// What the sky-view stack of `frame` depends on (`sky_view_stack.wgsl`), or None where the
/// frame has no stack: one distant sun and one body, on the LUT path. The uniforms but for the
/// camera's orientation and what the sun's direction sets (its direction, the table's azimuth
/// frame, the apparent discs, the sunlit columns), and the shape.
fn sky_view_stack_key(frame: &Frame) -> Option<(Vec<u8>, SceneShape)> {
    let u = &frame.uniforms;
    let one_sun = u.light_count == 1 && u.lights[0].disc_radiance[3] == 0.0 && u.sky_view.light_side[3] == 0.0;
    if frame.path != Path::Lut || u.body_count != 1 || !one_sun {
        return None;
    }
    let mut u = uniforms_but_camera(frame);
    u.sky_view.light_horizontal = [0.0; 4];
    u.sky_view.light_side = [0.0; 4];
    u.sky_view.discs = bytemuck::Zeroable::zeroed();
    u.sky_view_exact_from_column = 0;
    u.lights[0].direction = [0.0, 0.0, 0.0, u.lights[0].direction[3]];
    Some((bytemuck::bytes_of(&u).to_vec(), frame.shape.any_stars()))
}

struct Table {
    _texture: wgpu::Texture,
    view: wgpu::TextureView,
}

fn table(
    device: &wgpu::Device,
    label: &str,
    size: wgpu::Extent3d,
    dimension: wgpu::TextureDimension,
    view: wgpu::TextureViewDimension,
) -> Table {
    table_in(device, label, size, dimension, view, LUT_FORMAT)
}

fn table_in(
    device: &wgpu::Device,
    label: &str,
    size: wgpu::Extent3d,
    dimension: wgpu::TextureDimension,
    view: wgpu::TextureViewDimension,
    format: wgpu::TextureFormat,
) -> Table {
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size,
        mip_level_count: 1,
        sample_count: 1,
        dimension,
        format,
        usage: wgpu::TextureUsages::STORAGE_BINDING
            | wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    });
    let view = texture.create_view(&wgpu::TextureViewDescriptor { dimension: Some(view), ..Default::default() });
    Table { _texture: texture, view }
}

/// The prepared frame: what `update` computed.
#[derive(Clone, Copy)]
struct Frame {
    uniforms: SceneUniforms,
    path: Path,
    /// The scene's shape with every light path; passes proved sunlit use `shape.sunlit()`.
    shape: SceneShape,
    sunlight: Option<Sunlight>,
    /// The scattering orders the tables sum (`scene_scattering_orders`).
    scattering_orders: usize,
    /// Whether the display meters the picture: its exposure (`Camera::auto_exposure`) or the
    /// eye's adaptation and acuity (any `NightVision` but `Off`).
    meters: bool,
    /// On the LUT path, the rectangles of the picture that hold the lights' discs and the other
    /// bodies (`disc_rects`), which `record_display` draws over its table-only pixels.
    disc_rects: [Option<PixelRect>; MAX_LIGHTS + MAX_BODIES],
    /// Whether the eye's night vision is drawn (on or automatic): the rods' blur passes are
    /// recorded, dispatched by the counts the meter writes (`rod_blur.wgsl`), and the display
    /// pass mixes in the rod image.
    blurs: bool,
    /// Whether the sky-view table is read from the sky-view stack (`set_sun_stack`): the frame
    /// before had the same stack, so only the sun moved.
    from_stack: bool,
}

/// The night-vision blur's textures at the picture's size (`rod_blur.wgsl`): the LUT path's
/// radiance drawn for it (the display pass draws the rest straight into its target), the blur
/// along rows, and the blurred rod image the display passes read. 1 × 1 until a frame blurs.
struct RodImages {
    size: (u32, u32),
    picture: Table,
    rows: Table,
    blurred: Table,
}

impl RodImages {
    fn new(device: &wgpu::Device, output_format: wgpu::TextureFormat, (width, height): (u32, u32)) -> Self {
        let size = wgpu::Extent3d { width, height, depth_or_array_layers: 1 };
        let (d2, view) = (wgpu::TextureDimension::D2, wgpu::TextureViewDimension::D2);
        Self {
            size: (width, height),
            picture: table_in(device, "night vision: picture", size, d2, view, output_format),
            rows: table_in(device, "night vision: rods along rows", size, d2, view, ROD_IMAGE_FORMAT),
            blurred: table_in(device, "night vision: rods blurred", size, d2, view, ROD_IMAGE_FORMAT),
        }
    }
}

/// The rectangles of `rig`'s picture that hold what `sky_view_radiance` draws over the sky-view
/// table (`sky_view.wgsl`), from the uniforms the shader tests: each light's disc (the cone of
/// chord² `centre_radiance.w` about its apparent centre) where the scene draws discs, and each
/// body but the first (its angular radius about its centre) where there are several.
fn disc_rects(u: &SceneUniforms, rig: &CameraRig) -> [Option<PixelRect>; MAX_LIGHTS + MAX_BODIES] {
    let mut rects = [None; MAX_LIGHTS + MAX_BODIES];
    let v3 = |v: [f32; 4]| glam::DVec3::new(f64::from(v[0]), f64::from(v[1]), f64::from(v[2]));
    if u.sun_disc != 0 {
        for (rect, disc) in rects.iter_mut().zip(&u.sky_view.discs).take(u.light_count as usize) {
            let chord2 = f64::from(disc.centre_radiance[3]);
            if chord2 > 0.0 {
                // f32's round-off in the shader's test, 10⁻⁷ of the chord, is far inside the
                // rectangle's margins.
                *rect = rig.pixels_within(v3(disc.centre), 2.0 * (0.5 * chord2.sqrt()).min(1.0).asin());
            }
        }
    }
    for (rect, body) in rects[MAX_LIGHTS..].iter_mut().zip(&u.bodies).take(u.body_count as usize).skip(1) {
        let (centre, radius) = (v3(body.centre), f64::from(body.centre[3]));
        let d = centre.length();
        *rect = if d > radius { rig.pixels_within(centre / d, (radius / d).asin()) } else { Some(rig.full_frame()) };
    }
    rects
}

/// The orders every atmosphere's tables sum on the GPU: the most any of the scene's needs
/// (`multiple_scattering::scattering_orders`), since one dispatch builds every body's layer.
/// An atmosphere that needs fewer gets a few more orders than on the CPU: its series has
/// settled by then, so they change its tables by less than 10⁻⁴.
fn scene_scattering_orders(scene: &Scene) -> usize {
    scene
        .bodies
        .iter()
        .filter_map(|b| b.atmosphere.as_ref())
        .map(skyscatter::multiple_scattering::scattering_orders)
        .max()
        .unwrap_or(skyscatter::multiple_scattering::MIN_SCATTERING_ORDERS)
}

/// What the atmosphere tables' passes read of a frame, as bytes: the scattering orders summed,
/// the body count and each body's radius, albedo and atmosphere (`scene.bodies` and
/// `scene.body_count` are all that those shaders read of the scene; not its centre, which moves
/// with the frame's origin).
fn atmosphere_tables_key(frame: &Frame) -> Vec<u8> {
    let u = &frame.uniforms;
    let mut key = (frame.scattering_orders as u64).to_le_bytes().to_vec();
    key.extend_from_slice(bytemuck::bytes_of(&u.body_count));
    for b in u.bodies.iter().take(u.body_count as usize) {
        key.extend_from_slice(bytemuck::bytes_of(&b.centre[3]));
        key.extend_from_slice(bytemuck::bytes_of(&b.albedo));
        key.extend_from_slice(bytemuck::bytes_of(&b.has_atmosphere));
        key.extend_from_slice(bytemuck::bytes_of(&b.atmosphere));
    }
    key
}

/// The LUT path drawn by a render pass straight into a display target (`display_sky_view.wgsl`).
struct DisplayPass {
    module: wgpu::ShaderModule,
    layout: wgpu::BindGroupLayout,
    pipeline_layout: wgpu::PipelineLayout,
    formats: Vec<wgpu::TextureFormat>,
    /// By target format, scene shape, what the eye sees (`Sight`) and what is drawn (`Layer`).
    pipelines: HashMap<(wgpu::TextureFormat, SceneShape, Sight, Layer), wgpu::RenderPipeline>,
}

/// What a display draw covers (`display_sky_view.wgsl`): the sky-view table over the whole
/// target, or the whole pixel (the lights' discs and the other bodies besides) over the
/// rectangles that hold those (`Frame::disc_rects`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Layer {
    Sky,
    Discs,
}

/// What a display frame shows of night vision (`display_sky_view.wgsl`'s entry points): the
/// meter picks one on the GPU, by the draw arguments it writes (`ROD_DISPATCH_WORDS`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Sight {
    Photopic,
    Rods,
    RodsBlurred,
}

impl Sight {
    /// In the meter's order of draws.
    const ALL: [Sight; 3] = [Sight::Photopic, Sight::Rods, Sight::RodsBlurred];
}

/// One render pass that clears `target` and draws `pipeline` (whose vertex stage is
/// `full_screen_triangle`, full_screen.wgsl) over all of it with bind group 0 `group`.
pub fn draw_full_screen(
    encoder: &mut wgpu::CommandEncoder,
    label: &str,
    target: &wgpu::TextureView,
    pipeline: &wgpu::RenderPipeline,
    group: &wgpu::BindGroup,
) {
    let mut pass = begin_full_screen(encoder, label, target);
    pass.set_pipeline(pipeline);
    pass.set_bind_group(0, group, &[]);
    pass.draw(0..3, 0..1);
}

/// A render pass that clears `target`, for full-screen draws.
fn begin_full_screen<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    label: &str,
    target: &wgpu::TextureView,
) -> wgpu::RenderPass<'e> {
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: target,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations { load: wgpu::LoadOp::Clear(wgpu::Color::BLACK), store: wgpu::StoreOp::Store },
        })],
        depth_stencil_attachment: None,
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    })
}

/// The module `record_display` draws with.
pub const DISPLAY_MODULE: &str = "display_sky_view";

impl DisplayPass {
    fn new(device: &wgpu::Device, formats: TexelFormats) -> Self {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(DISPLAY_MODULE),
            source: wgpu::ShaderSource::Wgsl(crate::shaders::assemble(DISPLAY_MODULE, &[], formats).into()),
        });
        let entries: Vec<_> = crate::shaders::resources(DISPLAY_MODULE, &[])
            .iter()
            .map(|r| {
                // The vertex stage reads the scene's camera and sky-view frame (`display_sky_vertex`).
                let stages = match r {
                    Resource::Scene => wgpu::ShaderStages::VERTEX_FRAGMENT,
                    _ => wgpu::ShaderStages::FRAGMENT,
                };
                r.layout_entry_in(formats, stages)
            })
            .collect();
        let layout = device
            .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some("display"), entries: &entries });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("display"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        Self { module, layout, pipeline_layout, formats: Vec::new(), pipelines: HashMap::new() }
    }

    /// The fragment entry point for a frame of `shape` (its stars or none), `sight` and `layer`
    /// (display_sky_view.wgsl: each reads only what its frame draws).
    fn entry_point(shape: SceneShape, sight: Sight, layer: Layer) -> &'static str {
        match (layer, shape.stars, sight) {
            (Layer::Sky, false, Sight::Photopic) => "display_sky_fragment",
            (Layer::Sky, false, Sight::Rods) => "display_sky_rods_fragment",
            (Layer::Sky, false, Sight::RodsBlurred) => "display_sky_rods_blurred_fragment",
            (Layer::Sky, true, Sight::Photopic) => "display_sky_stars_fragment",
            (Layer::Sky, true, Sight::Rods) => "display_sky_stars_rods_fragment",
            (Layer::Sky, true, Sight::RodsBlurred) => "display_sky_stars_rods_blurred_fragment",
            (Layer::Discs, false, Sight::Photopic) => "display_discs_fragment",
            (Layer::Discs, false, Sight::Rods) => "display_discs_rods_fragment",
            (Layer::Discs, false, Sight::RodsBlurred) => "display_discs_rods_blurred_fragment",
            (Layer::Discs, true, Sight::Photopic) => "display_discs_stars_fragment",
            (Layer::Discs, true, Sight::Rods) => "display_discs_stars_rods_fragment",
            (Layer::Discs, true, Sight::RodsBlurred) => "display_discs_stars_rods_blurred_fragment",
        }
    }

    fn prepare(&mut self, device: &wgpu::Device, shape: SceneShape, sight: Sight, layer: Layer) {
        for &format in &self.formats {
            if self.pipelines.contains_key(&(format, shape, sight, layer)) {
                continue;
            }
            let constants = shape.constants();
            let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("display sky view"),
                layout: Some(&self.pipeline_layout),
                vertex: wgpu::VertexState {
                    module: &self.module,
                    entry_point: Some("display_sky_vertex"),
                    compilation_options: wgpu::PipelineCompilationOptions {
                        constants: &constants,
                        ..Default::default()
                    },
                    buffers: &[],
                },
                fragment: Some(wgpu::FragmentState {
                    module: &self.module,
                    entry_point: Some(Self::entry_point(shape, sight, layer)),
                    compilation_options: wgpu::PipelineCompilationOptions {
                        constants: &constants,
                        ..Default::default()
                    },
                    targets: &[Some(format.into())],
                }),
                primitive: Default::default(),
                depth_stencil: None,
                multisample: Default::default(),
                multiview_mask: None,
                cache: None,
            });
            self.pipelines.insert((format, shape, sight, layer), pipeline);
        }
    }
}

/// The vec4s per body of the scattering orders' storage: two slots of an order (ln A, the
/// dipole's and the quadrupole's ratios per MS LUT texel: `ORDER_MOMENTS`), the sums of the
/// moments, two slots of a ground order, and its sum (the layout `scattering_orders.wgsl`
/// states).
fn scattering_orders_stride() -> usize {
    3 * ORDER_MOMENTS * MULTIPLE_SCATTERING_LUT_WIDTH * MULTIPLE_SCATTERING_LUT_HEIGHT + 3 * GROUND_IRRADIANCE_SIZE
}

/// The GPU renderer. See the module docs.
pub struct SkyRenderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    output_format: wgpu::TextureFormat,
    layouts: HashMap<Pass, wgpu::BindGroupLayout>,
    pipeline_layouts: HashMap<Pass, wgpu::PipelineLayout>,
    modules: HashMap<&'static str, wgpu::ShaderModule>,
    /// Compiled on first use for each scene shape a frame needs (`prepare_pipelines`).
    pipelines: HashMap<(Pass, SceneShape), wgpu::ComputePipeline>,
    /// `record_display`: the render pass's module, layout, and a pipeline per target format
    /// (`add_display_format`) and scene shape, compiled in `update`.
    display: DisplayPass,
    scene_buffer: wgpu::Buffer,
    transmittance: Table,
    multiple_scattering: Table,
    /// Bound as the readable MS table in the scattering orders' passes, one of which writes the
    /// real one (`scattering_orders.wgsl`).
    multiple_scattering_placeholder: Table,
    ground_irradiance: wgpu::Buffer,
    /// The scattering orders' working storage (`scattering_orders.wgsl`).
    scattering_orders: wgpu::Buffer,
    sky_view: Table,
    /// The sky-view table in f32 before `Pass::SkyViewEncode` scales it into `sky_view`.
    sky_view_radiance: Table,
    /// The sky-view table over the sun's elevation (`sky_view_stack.wgsl`), and the
    /// `sky_view_stack_key` it was built for.
    sky_view_stack: Table,
    sky_view_stack_built: std::sync::Mutex<Option<(Vec<u8>, SceneShape)>>,
    /// Read the sky-view table from the stack while only the sun moves (`set_sun_stack`).
    sun_stack: bool,
    linear_sampler: wgpu::Sampler,
    aerial_inscattering: Table,
    aerial_transmittance: Table,
    /// The traced refraction of each body's atmosphere (`skyscatter::refraction`), written from
    /// the host; `refraction_uploaded[i]` is the atmosphere layer i holds, so a table is traced
    /// and uploaded again only when its atmosphere changed.
    refraction: Table,
    refraction_uploaded: Vec<Option<skyscatter::atmosphere::Atmosphere>>,
    /// Bind groups of the table passes, which bind only the renderer's own resources.
    table_groups: HashMap<Pass, wgpu::BindGroup>,
    depth: DepthProjection,
    /// Specialise the passes whose shaded points are proven sunlit (shape.rs); on by default.
    specialise: bool,
    frame: Option<Frame>,
    /// The sky-view LUT holds the prepared frame's table: it depends on the camera's position,
    /// the suns and the bodies, not on where the camera looks, so `record_view` skips it while
    /// only the view direction (or nothing) changed since it was built.
    sky_view_current: std::sync::atomic::AtomicBool,
    /// `atmosphere_tables_key` of the bodies whose atmosphere tables the last recorded build
    /// wrote (None: never built). A `record` whose encoder is dropped unsubmitted must be
    /// followed by `invalidate_tables`.
    atmosphere_tables_built: std::sync::Mutex<Option<Vec<u8>>>,
    /// `record_environment`'s source cube, made for the last target size.
    environment: Option<environment::EnvironmentSource>,
    /// The scene's stars: the host's list of seen stars, the pass that draws them and the
    /// texture the picture passes read them from (`point_splats.rs`).
    point_splats: point_splats::PointSplats,
    rod_images: RodImages,
    /// The blur passes' workgroup counts and the display's draw arguments, written by the meter
    /// (`Resource::RodDispatchOut`, `ROD_DISPATCH_WORDS`).
    rod_dispatch: wgpu::Buffer,
}

#[path = "environment.rs"]
mod environment;
pub use environment::{EnvironmentStep, EnvironmentTarget};

#[path = "point_splats.rs"]
mod point_splats;
pub use point_splats::{min_pixel_solid_angle, star_radiance_scale, POINT_SPLATS_MODULE, SEEN_STARS_KEPT};

impl SkyRenderer {
    /// Compile every pass for pictures in `output_format` (`Rgba16Float` or `Rgba32Float`,
    /// a storage-capable format for the targets given to `record`).
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue, output_format: wgpu::TextureFormat) -> Self {
        let _ = crate::bindings::wgsl_texel_format(output_format);
        let formats = TexelFormats::new(output_format, device.features());
        let mut layouts = HashMap::new();
        let mut pipeline_layouts = HashMap::new();
        let mut modules: HashMap<&'static str, wgpu::ShaderModule> = HashMap::new();
        for pass in Pass::ALL {
            let entries: Vec<_> = pass.resources().iter().map(|r| r.layout_entry(formats)).collect();
            let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some(pass.label()),
                entries: &entries,
            });
            modules.entry(pass.module()).or_insert_with(|| {
                device.create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some(pass.module()),
                    source: wgpu::ShaderSource::Wgsl(pass.source(formats).into()),
                })
            });
            let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(pass.label()),
                bind_group_layouts: &[Some(&layout)],
                immediate_size: 0,
            });
            layouts.insert(pass, layout);
            pipeline_layouts.insert(pass, pipeline_layout);
        }
        let scene_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("scene uniforms"),
            size: std::mem::size_of::<SceneUniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let layers = MAX_BODIES as u32;
        let d2 = wgpu::TextureDimension::D2;
        let array = wgpu::TextureViewDimension::D2Array;
        let extent =
            |w: usize, h: usize, d: u32| wgpu::Extent3d { width: w as u32, height: h as u32, depth_or_array_layers: d };
        let transmittance = table(
            device,
            "transmittance LUT",
            // Each body's, then each body's through its air less the forward peaks
            // (`transmittance_lut.wgsl`).
            extent(TRANSMITTANCE_LUT_WIDTH, TRANSMITTANCE_LUT_HEIGHT, 2 * layers),
            d2,
            array,
        );
        let multiple_scattering = table(
            device,
            "multiple-scattering LUT",
            // ln Ψ_ms, then the dipole's and the quadrupole's ratios, one above the other
            // (`multiple_scattering_table.wgsl`).
            extent(MULTIPLE_SCATTERING_LUT_WIDTH, ORDER_MOMENTS * MULTIPLE_SCATTERING_LUT_HEIGHT, layers),
            d2,
            array,
        );
        let multiple_scattering_placeholder =
            table(device, "multiple-scattering placeholder", extent(1, 1, layers), d2, array);
        // At the full-azimuth width; a half table fills the left half (`sky_view.wgsl`).
        let sky_view_size = extent(SkyViewAzimuth::Full.width(SKY_VIEW_LUT_WIDTH), SKY_VIEW_LUT_HEIGHT, 1);
        let sky_view =
            table_in(device, "sky-view LUT", sky_view_size, d2, wgpu::TextureViewDimension::D2, formats.sky_view_lut);
        let sky_view_radiance = table(device, "sky-view radiance", sky_view_size, d2, wgpu::TextureViewDimension::D2);
        // Each slice: every constituent's part and the rest, side by side (`sky_view_stack.wgsl`).
        let stack_width = SKY_VIEW_STACK_WIDTH * (MAX_CONSTITUENTS as u32 + 1);
        let sky_view_stack = table(
            device,
            "sky-view stack",
            extent(stack_width as usize, SKY_VIEW_LUT_HEIGHT, SKY_VIEW_STACK_SLICES),
            d2,
            array,
        );
        let linear_sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("linear, clamp to edge"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        let n = AERIAL_PERSPECTIVE_SIZE as usize;
        let d3 = wgpu::TextureDimension::D3;
        let aerial_inscattering =
            table(device, "aerial in-scattering", extent(n, n, n as u32), d3, wgpu::TextureViewDimension::D3);
        let aerial_transmittance =
            table(device, "aerial transmittance", extent(n, n, n as u32), d3, wgpu::TextureViewDimension::D3);
        let refraction = {
            let texture = device.create_texture(&wgpu::TextureDescriptor {
                label: Some("refraction LUT"),
                size: extent(REFRACTION_LUT_WIDTH, REFRACTION_LUT_HEIGHT, layers),
                mip_level_count: 1,
                sample_count: 1,
                dimension: d2,
                format: LUT_FORMAT,
                usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            });
            let view =
                texture.create_view(&wgpu::TextureViewDescriptor { dimension: Some(array), ..Default::default() });
            Table { _texture: texture, view }
        };
        let ground_irradiance = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("ground sky irradiance"),
            size: (MAX_BODIES * GROUND_IRRADIANCE_SIZE * 16) as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let scattering_orders = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("scattering orders"),
            size: (MAX_BODIES * scattering_orders_stride() * 16) as u64,
            usage: wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        });
        let mut renderer = Self {
            device: device.clone(),
            queue: queue.clone(),
            output_format,
            layouts,
            pipeline_layouts,
            modules,
            pipelines: HashMap::new(),
            display: DisplayPass::new(device, formats),
            point_splats: point_splats::PointSplats::new(device, formats),
            scene_buffer,
            transmittance,
            multiple_scattering,
            multiple_scattering_placeholder,
            ground_irradiance,
            scattering_orders,
            sky_view,
            sky_view_radiance,
            sky_view_stack,
            sky_view_stack_built: std::sync::Mutex::new(None),
            sun_stack: false,
            linear_sampler,
            aerial_inscattering,
            aerial_transmittance,
            refraction,
            refraction_uploaded: vec![None; MAX_BODIES],
            table_groups: HashMap::new(),
            depth: DepthProjection::default(),
            specialise: true,
            frame: None,
            sky_view_current: std::sync::atomic::AtomicBool::new(false),
            atmosphere_tables_built: std::sync::Mutex::new(None),
            environment: None,
            rod_images: RodImages::new(device, output_format, (1, 1)),
            rod_dispatch: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("night vision: blur dispatch"),
                size: (crate::bindings::ROD_DISPATCH_WORDS * 4) as u64,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::INDIRECT,
                mapped_at_creation: false,
            }),
        };
        for pass in Pass::TABLE_PASSES.into_iter().chain([
            Pass::SkyViewLut,
            Pass::SkyViewEncode,
            Pass::SkyViewStack,
            Pass::SkyViewFromStack,
            Pass::AerialPerspectiveLut,
        ]) {
            let group = renderer.bind_group(pass, &[]);
            renderer.table_groups.insert(pass, group);
        }
        renderer.prepare_pipelines(SceneShape::GENERAL, &Pass::TABLE_PASSES);
        renderer
    }

    /// The shape `pass` is compiled for in a frame of `shape`: the table passes never read the
    /// shape constants, so one general pipeline serves every frame; only the passes that write
    /// picture pixels read `STARS`, and only those that march view rays (`in_scattering`)
    /// read `AIRGLOW`.
    fn pipeline_shape(pass: Pass, shape: SceneShape) -> SceneShape {
        let shape = match pass {
            Pass::RenderSkyView | Pass::RenderMarch | Pass::MeterSkyView => shape,
            _ => shape.any_stars(),
        };
        let shape = match pass {
            Pass::SkyViewLut
            | Pass::SkyViewStack
            | Pass::RenderMarch
            | Pass::RadianceRays
            | Pass::EnvironmentSkyMarch => shape,
            _ => shape.any_airglow(),
        };
        match pass {
            _ if Pass::TABLE_PASSES.contains(&pass) => SceneShape::GENERAL,
            Pass::ApplyAerialPerspective => SceneShape::GENERAL,
            Pass::EnvironmentDownsample | Pass::EnvironmentPrefilter | Pass::EnvironmentSh => SceneShape::GENERAL,
            Pass::SkyViewLut | Pass::SkyViewStack | Pass::RadianceRays | Pass::EnvironmentSkyMarch => {
                shape.any_camera()
            }
            Pass::SkyViewEncode
            | Pass::SkyViewFromStack
            | Pass::MeterPicture
            | Pass::RodBlurRows
            | Pass::RodBlurColumns => SceneShape::GENERAL,
            _ => shape,
        }
    }

    /// Compile whichever of `passes` has no pipeline yet for `shape`.
    fn prepare_pipelines(&mut self, shape: SceneShape, passes: &[Pass]) {
        self.prepare_pipelines_for(&passes.iter().map(|&p| (p, shape)).collect::<Vec<_>>());
    }

    fn prepare_pipelines_for(&mut self, wanted: &[(Pass, SceneShape)]) {
        let mut missing: Vec<(Pass, SceneShape)> = Vec::new();
        for &(pass, shape) in wanted {
            let key = (pass, Self::pipeline_shape(pass, shape));
            if !self.pipelines.contains_key(&key) && !missing.contains(&key) {
                missing.push(key);
            }
        }
        let compile = |&(pass, shape): &(Pass, SceneShape)| {
            let constants = shape.constants();
            self.device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(pass.label()),
                layout: Some(&self.pipeline_layouts[&pass]),
                module: &self.modules[pass.module()],
                entry_point: Some(pass.entry_point()),
                compilation_options: wgpu::PipelineCompilationOptions { constants: &constants, ..Default::default() },
                cache: None,
            })
        };
        // A software driver compiles a pipeline on the thread that asks for it, and a renderer's
        // first frame asks for a dozen (on lavapipe about half of a small first picture's time):
        // natively they are compiled on every core. The web has one thread.
        #[cfg(not(target_arch = "wasm32"))]
        let compiled: Vec<wgpu::ComputePipeline> = {
            let threads = std::thread::available_parallelism().map_or(1, |n| n.get()).min(missing.len()).max(1);
            let chunk = missing.len().div_ceil(threads).max(1);
            std::thread::scope(|scope| {
                let workers: Vec<_> = missing
                    .chunks(chunk)
                    .map(|keys| scope.spawn(|| keys.iter().map(compile).collect::<Vec<_>>()))
                    .collect();
                // A worker's panic (wgpu's, on an invalid pipeline) goes on as it was.
                workers.into_iter().flat_map(|w| w.join().unwrap_or_else(|e| std::panic::resume_unwind(e))).collect()
            })
        };
        #[cfg(target_arch = "wasm32")]
        let compiled: Vec<wgpu::ComputePipeline> = missing.iter().map(compile).collect();
        self.pipelines.extend(missing.into_iter().zip(compiled));
    }

    /// The pipelines that draw `pass` of `frame`, each with its workgroup counts: one, or for
    /// the sky-view LUT the sunlit and the exact halves of its columns (shape.rs).
    fn dispatches(&self, pass: Pass, frame: &Frame) -> Vec<(SceneShape, (u32, u32, u32))> {
        let size = self.workgroups(pass, frame);
        let shape = frame.shape;
        let Some(sunlight) = frame.sunlight else { return vec![(shape, size)] };
        let g = WORKGROUP_SIZE_2D;
        match pass {
            Pass::SkyViewLut => {
                let split = frame.uniforms.sky_view_exact_from_column;
                let rest = sky_view_width(&frame.uniforms) - split;
                [(shape.sunlit(), split), (shape, rest)]
                    .into_iter()
                    .filter(|&(_, columns)| columns > 0)
                    .map(|(s, columns)| (s, (columns.div_ceil(g), size.1, size.2)))
                    .collect()
            }
            Pass::AerialPerspectiveLut
                if sunlight.froxels_sunlit(f64::from(frame.uniforms.depth.aerial_perspective_distance)) =>
            {
                vec![(shape.sunlit(), size)]
            }
            _ => vec![(shape, size)],
        }
    }

    pub fn device(&self) -> &wgpu::Device {
        &self.device
    }

    pub fn output_format(&self) -> wgpu::TextureFormat {
        self.output_format
    }

    /// The renderer's own resource behind `r` as bound in `pass`.
    fn own_resource(&self, r: Resource, pass: Pass) -> Option<wgpu::BindingResource<'_>> {
        Some(match r {
            Resource::Scene => self.scene_buffer.as_entire_binding(),
            Resource::TransmittanceLut | Resource::TransmittanceLutOut => {
                wgpu::BindingResource::TextureView(&self.transmittance.view)
            }
            Resource::MultipleScatteringLut if pass.is_scattering_order() => {
                wgpu::BindingResource::TextureView(&self.multiple_scattering_placeholder.view)
            }
            Resource::MultipleScatteringLut | Resource::MultipleScatteringLutOut => {
                wgpu::BindingResource::TextureView(&self.multiple_scattering.view)
            }
            Resource::GroundIrradiance | Resource::GroundIrradianceOut => self.ground_irradiance.as_entire_binding(),
            Resource::ScatteringOrders => self.scattering_orders.as_entire_binding(),
            Resource::SkyViewLut | Resource::SkyViewLutOut => wgpu::BindingResource::TextureView(&self.sky_view.view),
            Resource::SkyViewRadiance | Resource::SkyViewRadianceOut => {
                wgpu::BindingResource::TextureView(&self.sky_view_radiance.view)
            }
            Resource::SkyViewStack | Resource::SkyViewStackOut => {
                wgpu::BindingResource::TextureView(&self.sky_view_stack.view)
            }
            Resource::AerialInscattering | Resource::AerialInscatteringOut => {
                wgpu::BindingResource::TextureView(&self.aerial_inscattering.view)
            }
            Resource::AerialTransmittance | Resource::AerialTransmittanceOut => {
                wgpu::BindingResource::TextureView(&self.aerial_transmittance.view)
            }
            Resource::RefractionLut => wgpu::BindingResource::TextureView(&self.refraction.view),
            Resource::StarRadiance => wgpu::BindingResource::TextureView(self.point_splats.radiance_view()),
            // Along rows into `rows`, then along columns into `blurred`, which the display reads.
            Resource::RodImage if pass == Pass::RodBlurColumns => {
                wgpu::BindingResource::TextureView(&self.rod_images.rows.view)
            }
            Resource::RodImageOut if pass == Pass::RodBlurRows => {
                wgpu::BindingResource::TextureView(&self.rod_images.rows.view)
            }
            Resource::RodImage | Resource::RodImageOut => {
                wgpu::BindingResource::TextureView(&self.rod_images.blurred.view)
            }
            Resource::RodDispatchOut => self.rod_dispatch.as_entire_binding(),
            Resource::LinearSampler => wgpu::BindingResource::Sampler(&self.linear_sampler),
            _ => return None,
        })
    }

    fn bind_group(&self, pass: Pass, external: &[(Resource, wgpu::BindingResource<'_>)]) -> wgpu::BindGroup {
        let entries: Vec<wgpu::BindGroupEntry> = pass
            .resources()
            .into_iter()
            .map(|r| {
                let resource = self
                    .own_resource(r, pass)
                    .or_else(|| external.iter().find(|(e, _)| *e == r).map(|(_, b)| b.clone()))
                    .unwrap_or_else(|| panic!("pass {} needs {:?}", pass.label(), r));
                wgpu::BindGroupEntry { binding: r.binding(), resource }
            })
            .collect();
        self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(pass.label()),
            layout: &self.layouts[&pass],
            entries: &entries,
        })
    }

    /// Set how `record_aerial_perspective` reads depth values (default: reversed infinite
    /// depth, near plane 0.1 m). Takes effect at the next `update`.
    pub fn set_depth_projection(&mut self, depth: DepthProjection) {
        self.depth = depth;
    }

    /// Whether to compile sunlit passes without the light paths they provably never take
    /// (shape.rs; default on). Off, every pass runs the general shaders: the same picture, for
    /// benchmarks and tests. Takes effect at the next `update`.
    pub fn set_specialise(&mut self, on: bool) {
        self.specialise = on;
    }

    /// Whether a frame whose sky differs from the last one's only by the sun's direction reads
    /// its sky-view table from the sky-view stack instead of marching it (default off): one
    /// distant sun and one body on the LUT path. The first such frame builds the stack, the
    /// sky-view table at 96 elevations of the sun (`sky_view_stack.wgsl`); each after it costs a
    /// table read, within the bound `tests/sky_view_stack.rs` holds it to. For a sun that
    /// moves every frame (an interactive viewer's time-lapse). Takes effect at the next `update`.
    /// Turned off, a table read from the stack is marched again at the next frame.
    pub fn set_sun_stack(&mut self, on: bool) {
        self.sun_stack = on;
        if let Some(frame) = self.frame.as_mut().filter(|f| f.from_stack && !on) {
            frame.from_stack = false;
            self.sky_view_current.store(false, std::sync::atomic::Ordering::Relaxed);
            // A frame read from the stack compiled no march of its table: the next record,
            // with or without an `update`, marches it.
            let frame = *frame;
            let wanted: Vec<_> =
                self.dispatches(Pass::SkyViewLut, &frame).into_iter().map(|(s, _)| (Pass::SkyViewLut, s)).collect();
            self.prepare_pipelines_for(&wanted);
        }
    }

    /// Prepare a frame of `scene` seen by its own camera, lit by its suns.
    pub fn update(&mut self, scene: &Scene) -> Result<Path, Error> {
        let rig = CameraRig::from_scene(scene);
        // The lights `Context` takes too: the suns and the lit bodies.
        let lights = skyscatter::lit_bodies::scene_lights(scene);
        self.update_with(scene, &rig, &lights)
    }

    /// Prepare a frame of `scene` seen by `rig`, lit by `lights` (e.g. an application's own
    /// camera, or the unit-irradiance suns of a radiance query). A scene with stars has them
    /// traced from `rig`'s position unless a recent frame had the same (`star_lists_traced`).
    pub fn update_with(&mut self, scene: &Scene, rig: &CameraRig, lights: &[LightSource]) -> Result<Path, Error> {
        validate_for_gpu(scene, lights)?;
        let path = choose_path(scene, lights, rig.position)?;
        self.upload_refraction(scene);
        let mut rig = *rig;
        let rig_position = rig.position;
        rig.position = lift_off_surfaces(scene, rig.position);
        let mut uniforms = scene_uniforms(scene, &rig, lights, rig.position, self.depth);
        let sunlight =
            if path == Path::Lut && self.specialise { Sunlight::of(scene, lights, rig.position) } else { None };
        uniforms.sky_view_exact_from_column =
            sunlight.map_or(0, |s| s.sky_view_exact_from_column(sky_view_width(&uniforms)));
        let mut shape = SceneShape::of(scene, lights.len(), rig.model);
        // The caller's position, not the lifted one: the stars are traced on the host in f64,
        // where the core's own surface rule holds, so they are the CPU renderer's stars.
        let unlifted = CameraRig { position: rig_position, ..rig };
        if let Some(scale) = self.point_splats.prepare(&self.device, &self.queue, scene, &unlifted, shape)? {
            shape.stars = true;
            uniforms.camera.star_radiance_scale = scale;
        }
        let mut frame = Frame {
            uniforms,
            path,
            shape,
            sunlight,
            scattering_orders: scene_scattering_orders(scene),
            meters: scene.camera.auto_exposure || scene.camera.night_vision != NightVision::Off,
            blurs: scene.camera.night_vision != NightVision::Off,
            disc_rects: if path == Path::Lut { disc_rects(&uniforms, &rig) } else { [None; MAX_LIGHTS + MAX_BODIES] },
            from_stack: false,
        };
        if frame.blurs && self.rod_images.size != (rig.width, rig.height) {
            self.rod_images = RodImages::new(&self.device, self.output_format, (rig.width, rig.height));
        }
        self.queue.write_buffer(&self.scene_buffer, 0, bytemuck::bytes_of(&uniforms));
        if self.frame.as_ref().is_none_or(|old| !same_sky_view(old, &frame)) {
            self.sky_view_current.store(false, std::sync::atomic::Ordering::Relaxed);
            frame.from_stack = self.sun_stack
                && self.frame.as_ref().is_some_and(|old| {
                    let key = sky_view_stack_key(&frame);
                    key.is_some() && sky_view_stack_key(old) == key
                });
        } else {
            // The table is the one before, however it was made.
            frame.from_stack = self.sun_stack && self.frame.as_ref().is_some_and(|old| old.from_stack);
        }
        self.frame = Some(frame);
        let mut wanted: Vec<_> = self
            .passes()
            .into_iter()
            .flat_map(|p| self.dispatches(p, &frame).into_iter().map(move |(s, _)| (p, s)))
            .collect();
        if path == Path::Lut {
            wanted.push((Pass::ApplyAerialPerspective, SceneShape::GENERAL));
        }
        if frame.meters {
            wanted.push((Pass::MeterPicture, SceneShape::GENERAL));
            if path == Path::Lut {
                wanted.push((Pass::MeterSkyView, frame.shape));
            }
        }
        if frame.blurs {
            wanted.extend([(Pass::RodBlurRows, SceneShape::GENERAL), (Pass::RodBlurColumns, SceneShape::GENERAL)]);
        }
        self.prepare_pipelines_for(&wanted);
        if path == Path::Lut {
            // Under night vision each sight the meter may pick; else the photopic one alone.
            let sights: &[Sight] = if frame.blurs { &Sight::ALL } else { &[Sight::Photopic] };
            for &sight in sights {
                self.display.prepare(&self.device, frame.shape.any_airglow(), sight, Layer::Sky);
                if frame.disc_rects.iter().any(Option::is_some) {
                    self.display.prepare(&self.device, frame.shape.any_airglow(), sight, Layer::Discs);
                }
            }
        }
        Ok(path)
    }

    /// Let `record_display` draw into targets of `format`: a renderable sRGB format (e.g. the
    /// canvas's with `add_srgb_suffix`, as a view format of its textures), which applies the
    /// display's sRGB curve as it stores each pixel. Call before `update`; the pipelines are
    /// compiled there, per scene shape.
    ///
    /// # Panics
    /// Where `format` is not an sRGB format: the pass would show linear values.
    pub fn add_display_format(&mut self, format: wgpu::TextureFormat) {
        assert!(format.is_srgb(), "record_display draws into sRGB targets, not {format:?}");
        if !self.display.formats.contains(&format) {
            self.display.formats.push(format);
        }
    }

    /// The LUT path's picture drawn by one render pass straight into `target` (a `width ×
    /// height` view, the scene camera's size, in a format given to `add_display_format`),
    /// tone-mapped by `tone_map` (a uniform buffer holding `uniforms::ToneMap`): each
    /// fragment is `render_sky_view`'s pixel, with no radiance texture between two passes.
    /// `tables`: record the tables that depend only on the bodies too (as `record` does; the
    /// first frame and after any change to a body), else only what `record_view` would. Returns
    /// false, recording nothing, when the prepared frame is not on the LUT path (draw it with
    /// `record` into a storage texture instead).
    pub fn record_display(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        format: wgpu::TextureFormat,
        tone_map: &wgpu::Buffer,
        tables: bool,
    ) -> bool {
        let frame = self.frame();
        // The display pass draws from the sky-view table and marches no ray: no airglow code.
        let shape = frame.shape.any_airglow();
        if frame.path != Path::Lut
            || !self.display.pipelines.contains_key(&(format, shape, Sight::Photopic, Layer::Sky))
        {
            return false;
        }
        self.record_tables(encoder, tables);
        self.record_point_splats(encoder);
        if frame.meters {
            let group = self.bind_group(Pass::MeterSkyView, &[(Resource::ToneMapOut, tone_map.as_entire_binding())]);
            self.dispatch(encoder, Pass::MeterSkyView, &group, (1, 1, 1), None);
        }
        if frame.blurs {
            // The rods' blur needs the picture's neighbours: where the meter set one, the
            // picture is drawn for it first, by the compute pass the display pass mirrors.
            let picture = &self.rod_images.picture.view;
            let group = self
                .bind_group(Pass::RenderSkyView, &[(Resource::Output, wgpu::BindingResource::TextureView(picture))]);
            self.dispatch_indirect(encoder, Pass::RenderSkyView, &group, &self.rod_dispatch);
            self.record_rod_blur(encoder, tone_map, picture);
        }
        let entries: Vec<wgpu::BindGroupEntry> = crate::shaders::resources(DISPLAY_MODULE, &[])
            .into_iter()
            .map(|r| wgpu::BindGroupEntry {
                binding: r.binding(),
                resource: match r {
                    Resource::ToneMap => tone_map.as_entire_binding(),
                    _ => self.own_resource(r, Pass::RenderSkyView).expect("the renderer's own"),
                },
            })
            .collect();
        let group = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("display"),
            layout: &self.display.layout,
            entries: &entries,
        });
        let mut pass = begin_full_screen(encoder, "display sky view", target);
        pass.set_bind_group(0, &group, &[]);
        // The table over the whole target, then the whole pixel over each disc's rectangle.
        let rects = frame.disc_rects.iter().flatten();
        for (layer, rect) in std::iter::once((Layer::Sky, None)).chain(rects.map(|r| (Layer::Discs, Some(r)))) {
            if let Some(r) = rect {
                pass.set_scissor_rect(r.x0, r.y0, r.x1 - r.x0, r.y1 - r.y0);
            }
            if !frame.blurs {
                pass.set_pipeline(&self.display.pipelines[&(format, shape, Sight::Photopic, layer)]);
                pass.draw(0..3, 0..1);
                continue;
            }
            // The sight the meter picked: three draws by its arguments, two of them empty.
            for (d, sight) in Sight::ALL.into_iter().enumerate() {
                pass.set_pipeline(&self.display.pipelines[&(format, shape, sight, layer)]);
                pass.draw_indirect(&self.rod_dispatch, (16 + 16 * d) as u64);
            }
        }
        true
    }

    /// Where the prepared frame's camera meters its exposure (`Camera::auto_exposure`) or its
    /// eye's adaptation and acuity (any `NightVision` but `Off`), meter `picture` (a float texture of the frame's
    /// radiance: the march's, a spectral picture's) into `tone_map`, a `uniforms::ToneMap`
    /// buffer made with `STORAGE` usage whose flags say what to settle (`ToneMap::of_scene`),
    /// for the display pass recorded after it; `record_display` meters the LUT path's picture
    /// itself. A frame that meters nothing records nothing.
    pub fn record_picture_meter(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        tone_map: &wgpu::Buffer,
        picture: &wgpu::TextureView,
    ) {
        if !self.frame().meters {
            return;
        }
        let group = self.bind_group(
            Pass::MeterPicture,
            &[
                (Resource::ColorIn, wgpu::BindingResource::TextureView(picture)),
                (Resource::ToneMapOut, tone_map.as_entire_binding()),
            ],
        );
        self.dispatch(encoder, Pass::MeterPicture, &group, (1, 1, 1), None);
        if self.frame().blurs {
            self.record_rod_blur(encoder, tone_map, picture);
        }
    }

    /// The rods' blur of `picture` (`rod_blur.wgsl`) into the rod image the display passes read
    /// (`rod_image_view`), by the counts the meter just wrote: nothing runs where it set none.
    fn record_rod_blur(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        tone_map: &wgpu::Buffer,
        picture: &wgpu::TextureView,
    ) {
        for pass in [Pass::RodBlurRows, Pass::RodBlurColumns] {
            let group = self.bind_group(
                pass,
                &[
                    (Resource::ColorIn, wgpu::BindingResource::TextureView(picture)),
                    (Resource::ToneMap, tone_map.as_entire_binding()),
                ],
            );
            self.dispatch_indirect(encoder, pass, &group, &self.rod_dispatch);
        }
    }

    /// The blurred rod image (`Resource::RodImage`, `ROD_IMAGE_FORMAT`, the picture's size once a
    /// frame with night vision is prepared) for a display pass of the caller's (the web
    /// viewer's) to read where its tone map's night_vision.w is set.
    pub fn rod_image_view(&self) -> &wgpu::TextureView {
        &self.rod_images.blurred.view
    }

    /// Trace (on the host, `Atmosphere::refraction_table`) and upload the refraction table of
    /// every body whose atmosphere refracts and changed since its layer was written.
    fn upload_refraction(&mut self, scene: &Scene) {
        for (i, body) in scene.bodies.iter().enumerate().take(MAX_BODIES) {
            let Some(atmosphere) = body.atmosphere.as_ref().filter(|a| a.refraction.is_some()) else { continue };
            if self.refraction_uploaded[i].as_ref() == Some(atmosphere) {
                continue;
            }
            let Some(table) = atmosphere.refraction_table() else { continue };
            let texels = table.texels();
            self.queue.write_texture(
                wgpu::TexelCopyTextureInfo {
                    texture: &self.refraction._texture,
                    mip_level: 0,
                    origin: wgpu::Origin3d { x: 0, y: 0, z: i as u32 },
                    aspect: wgpu::TextureAspect::All,
                },
                bytemuck::cast_slice(&texels),
                wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some((REFRACTION_LUT_WIDTH * 16) as u32),
                    rows_per_image: Some(REFRACTION_LUT_HEIGHT as u32),
                },
                wgpu::Extent3d {
                    width: REFRACTION_LUT_WIDTH as u32,
                    height: REFRACTION_LUT_HEIGHT as u32,
                    depth_or_array_layers: 1,
                },
            );
            self.refraction_uploaded[i] = Some(atmosphere.clone());
        }
    }

    /// Prepare ray queries (`record_radiance_rays`) in the scene frame (origin at the scene's
    /// origin), with `ray_count` rays.
    pub(crate) fn update_for_rays(
        &mut self,
        scene: &Scene,
        lights: &[LightSource],
        ray_count: u32,
    ) -> Result<(), Error> {
        validate_for_gpu(scene, lights)?;
        self.upload_refraction(scene);
        let rig = CameraRig::from_scene(scene);
        let mut uniforms = scene_uniforms(scene, &rig, lights, DVec3::ZERO, self.depth);
        uniforms.ray_count = ray_count;
        let shape = SceneShape::of(scene, lights.len(), rig.model);
        self.queue.write_buffer(&self.scene_buffer, 0, bytemuck::bytes_of(&uniforms));
        self.frame = Some(Frame {
            uniforms,
            path: Path::RayMarch,
            shape,
            sunlight: None,
            scattering_orders: scene_scattering_orders(scene),
            meters: false,
            blurs: false,
            disc_rects: [None; MAX_LIGHTS + MAX_BODIES],
            from_stack: false,
        });
        self.sky_view_current.store(false, std::sync::atomic::Ordering::Relaxed);
        self.prepare_pipelines(shape, &[Pass::RadianceRays]);
        Ok(())
    }

    /// The path of the prepared frame.
    pub fn path(&self) -> Option<Path> {
        self.frame.map(|f| f.path)
    }

    /// The picture size of the prepared frame.
    pub fn size(&self) -> Option<(u32, u32)> {
        self.frame.map(|f| (f.uniforms.camera.width, f.uniforms.camera.height))
    }

    /// The passes `record` records for the prepared frame, in order.
    pub fn passes(&self) -> Vec<Pass> {
        let mut passes = Pass::atmosphere_tables(self.frame().scattering_orders);
        match self.path() {
            Some(Path::Lut) => {
                if self.frame().from_stack {
                    passes.extend([Pass::SkyViewStack, Pass::SkyViewFromStack]);
                } else {
                    passes.push(Pass::SkyViewLut);
                }
                passes.extend([Pass::SkyViewEncode, Pass::AerialPerspectiveLut, Pass::RenderSkyView])
            }
            _ => passes.push(Pass::RenderMarch),
        }
        passes
    }

    fn workgroups(&self, pass: Pass, frame: &Frame) -> (u32, u32, u32) {
        let g = WORKGROUP_SIZE_2D;
        let bodies = frame.uniforms.body_count.max(1);
        let (w, h) = (frame.uniforms.camera.width, frame.uniforms.camera.height);
        match pass {
            Pass::TransmittanceLut => {
                ((TRANSMITTANCE_LUT_WIDTH as u32).div_ceil(g), (TRANSMITTANCE_LUT_HEIGHT as u32).div_ceil(g), bodies)
            }
            Pass::FirstGroundOrder | Pass::GroundOrderEven | Pass::GroundOrderOdd => {
                (GROUND_IRRADIANCE_SIZE as u32, bodies, 1)
            }
            Pass::FirstScatteringOrder | Pass::ScatteringOrderEven | Pass::ScatteringOrderOdd => {
                (MULTIPLE_SCATTERING_LUT_WIDTH as u32, MULTIPLE_SCATTERING_LUT_HEIGHT as u32, bodies)
            }
            Pass::FinishScatteringOrdersEven | Pass::FinishScatteringOrdersOdd => {
                (1, MULTIPLE_SCATTERING_LUT_HEIGHT as u32, bodies)
            }
            Pass::SkyViewLut => {
                (sky_view_width(&frame.uniforms).div_ceil(g), (SKY_VIEW_LUT_HEIGHT as u32).div_ceil(g), 1)
            }
            Pass::SkyViewEncode => (1, 1, 1),
            Pass::SkyViewStack => {
                (SKY_VIEW_STACK_WIDTH.div_ceil(g), (SKY_VIEW_LUT_HEIGHT as u32).div_ceil(g), SKY_VIEW_STACK_SLICES)
            }
            Pass::SkyViewFromStack => {
                (sky_view_width(&frame.uniforms).div_ceil(g), (SKY_VIEW_LUT_HEIGHT as u32).div_ceil(g), 1)
            }
            Pass::AerialPerspectiveLut => (AERIAL_PERSPECTIVE_SIZE.div_ceil(g), AERIAL_PERSPECTIVE_SIZE.div_ceil(g), 1),
            Pass::RenderSkyView | Pass::RenderMarch => (w.div_ceil(g), h.div_ceil(g), 1),
            Pass::RadianceRays => (frame.uniforms.ray_count.div_ceil(WORKGROUP_SIZE_1D), 1, 1),
            Pass::ApplyAerialPerspective => unreachable!("sized by the caller's buffers"),
            // One workgroup sums every metering sample.
            Pass::MeterSkyView | Pass::MeterPicture => (1, 1, 1),
            Pass::RodBlurRows | Pass::RodBlurColumns => unreachable!("dispatched by the meter's counts"),
            Pass::EnvironmentSky
            | Pass::EnvironmentSkyMarch
            | Pass::EnvironmentDownsample
            | Pass::EnvironmentPrefilter
            | Pass::EnvironmentSh => unreachable!("sized by record_environment"),
        }
    }

    fn dispatch(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        pass: Pass,
        group: &wgpu::BindGroup,
        size: (u32, u32, u32),
        timing: Option<(&wgpu::QuerySet, u32)>,
    ) {
        self.dispatch_shapes(encoder, pass, group, &[(self.frame().shape, size)], timing);
    }

    /// One compute pass of `pass` running each of `dispatches` (pipeline shape, workgroups).
    fn dispatch_shapes(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        pass: Pass,
        group: &wgpu::BindGroup,
        dispatches: &[(SceneShape, (u32, u32, u32))],
        timing: Option<(&wgpu::QuerySet, u32)>,
    ) {
        let timestamp_writes = timing.map(|(query_set, index)| wgpu::ComputePassTimestampWrites {
            query_set,
            beginning_of_pass_write_index: Some(index),
            end_of_pass_write_index: Some(index + 1),
        });
        let mut cpass =
            encoder.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some(pass.label()), timestamp_writes });
        cpass.set_bind_group(0, group, &[]);
        for &(shape, size) in dispatches {
            cpass.set_pipeline(&self.pipelines[&(pass, Self::pipeline_shape(pass, shape))]);
            cpass.dispatch_workgroups(size.0, size.1, size.2);
        }
    }

    /// `pass` dispatched by the workgroup counts in `counts` (written on the GPU).
    fn dispatch_indirect(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        pass: Pass,
        group: &wgpu::BindGroup,
        counts: &wgpu::Buffer,
    ) {
        let mut cpass = encoder
            .begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some(pass.label()), timestamp_writes: None });
        cpass.set_bind_group(0, group, &[]);
        cpass.set_pipeline(&self.pipelines[&(pass, Self::pipeline_shape(pass, self.frame().shape))]);
        cpass.dispatch_workgroups_indirect(counts, 0);
    }

    fn frame(&self) -> &Frame {
        self.frame.as_ref().expect("SkyRenderer::update must be called before recording")
    }

    /// Record every pass of the prepared frame into `encoder` (the atmosphere tables only when
    /// the bodies changed since a `record` last built them: see the module docs and
    /// `invalidate_tables`); the picture goes to `target`, a view of a `width × height` texture
    /// (the scene camera's size) in the renderer's output format with `STORAGE_BINDING` usage.
    pub fn record(&self, encoder: &mut wgpu::CommandEncoder, target: &wgpu::TextureView) {
        self.record_timed(encoder, target, None);
    }

    /// `record` without the tables that depend only on the bodies and their atmospheres
    /// (transmittance, ground irradiance, multiple scattering: the last `record`'s are reused)
    /// and without the aerial-perspective froxels: for a caller whose camera and suns move every
    /// frame while its bodies stay, and that draws no geometry of its own (the web viewer). The
    /// caller calls `record` once after any change to a body's radius, albedo or atmosphere.
    ///
    /// The sky-view LUT is rebuilt only when what it depends on changed since the last `record`
    /// or `record_view` built it (the camera's position, the suns, the bodies, the settings): a
    /// camera that only turns costs the per-pixel lookup alone.
    pub fn record_view(&self, encoder: &mut wgpu::CommandEncoder, target: &wgpu::TextureView) {
        self.record_tables(encoder, false);
        for pass in self.passes().into_iter().filter(|p| p.draws_picture()) {
            self.record_pass_timed(encoder, pass, target, None);
        }
    }

    /// The prepared frame's stars into the star radiance texture, which its picture pass then
    /// reads (`point_splats.rs`); nothing for a frame without stars.
    fn record_point_splats(&self, encoder: &mut wgpu::CommandEncoder) {
        let frame = self.frame();
        if frame.shape.stars {
            self.point_splats.record(&self.device, encoder, &self.scene_buffer, frame.shape.camera_model);
        }
    }

    /// How many stars the prepared frame draws (the scene's `stars`, those the camera sees).
    pub fn stars_drawn(&self) -> u32 {
        if self.frame().shape.stars {
            self.point_splats.count
        } else {
            0
        }
    }

    /// How many lists of seen stars the renderer has traced on the host so far: a frame whose
    /// stars section, bodies, wavelengths and camera position were among the last
    /// `SEEN_STARS_KEPT` reuses its list (a camera that only turns traces none).
    pub fn star_lists_traced(&self) -> usize {
        self.point_splats.traced
    }

    /// The star radiance texture of the prepared frame (`star_radiance_format`, the picture's
    /// size, radiance × `uniforms::Camera::star_radiance_scale`), where it draws stars: for
    /// tests and debuggers.
    pub fn star_radiance_texture(&self) -> Option<&wgpu::Texture> {
        self.frame().shape.stars.then(|| self.point_splats.radiance_texture()).flatten()
    }

    /// The star radiance texture's format on this renderer's device
    /// (`bindings::star_radiance_format`: Rgba32Float where the device blends it).
    pub fn star_radiance_format(&self) -> wgpu::TextureFormat {
        self.point_splats.format
    }

    /// The prepared frame's uniforms (for tests: the star radiance scale, the camera).
    pub fn uniforms(&self) -> &SceneUniforms {
        &self.frame().uniforms
    }

    /// Forget which atmosphere tables the textures hold: the next `record` rebuilds them (after
    /// a recorded encoder was dropped without being submitted).
    pub fn invalidate_tables(&self) {
        *self.atmosphere_tables_built.lock().unwrap_or_else(|p| p.into_inner()) = None;
        *self.sky_view_stack_built.lock().unwrap_or_else(|p| p.into_inner()) = None;
    }

    /// Whether the atmosphere tables of the prepared frame must be recorded: they were never
    /// built, or built for other bodies. Marks them built (the caller records them).
    fn atmosphere_tables_stale(&self) -> bool {
        let key = atmosphere_tables_key(self.frame());
        let mut built = self.atmosphere_tables_built.lock().unwrap_or_else(|p| p.into_inner());
        let stale = built.as_ref() != Some(&key);
        *built = Some(key);
        stale
    }

    /// The prepared frame's table passes: with `all`, every one (as `record`); else only the
    /// sky-view LUT, and only when it is stale (as `record_view`).
    fn record_tables(&self, encoder: &mut wgpu::CommandEncoder, all: bool) {
        use std::sync::atomic::Ordering::Relaxed;
        if all {
            // Recorded below whatever the key says (the caller asked): the key is now theirs.
            self.atmosphere_tables_stale();
        }
        let passes = self.passes();
        // The swap runs for every frame with a sky-view LUT, so that it is marked current.
        let stale_sky_view = passes.iter().any(|p| p.builds_sky_view()) && !self.sky_view_current.swap(true, Relaxed);
        for pass in passes.into_iter().filter(|p| !p.draws_picture()) {
            let sky_view = pass.builds_sky_view() || matches!(pass, Pass::SkyViewEncode | Pass::SkyViewStack);
            if (all || (sky_view && stale_sky_view)) && (pass != Pass::SkyViewStack || self.record_stack(all)) {
                let dispatches = self.dispatches(pass, self.frame());
                self.dispatch_shapes(encoder, pass, &self.table_groups[&pass], &dispatches, None);
            }
        }
    }

    /// Record only `pass` of the prepared frame (the picture passes write to `target`): lets a
    /// benchmark time each pass by the host clock around its own submission, on drivers whose
    /// timestamps do not bracket the work.
    pub fn record_pass(&self, encoder: &mut wgpu::CommandEncoder, pass: Pass, target: &wgpu::TextureView) {
        self.record_pass_timed(encoder, pass, target, None);
    }

    fn record_pass_timed(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        pass: Pass,
        target: &wgpu::TextureView,
        timing: Option<(&wgpu::QuerySet, u32)>,
    ) {
        let dispatches = self.dispatches(pass, self.frame());
        if pass.draws_picture() {
            self.record_point_splats(encoder);
        }
        match self.table_groups.get(&pass) {
            Some(group) => self.dispatch_shapes(encoder, pass, group, &dispatches, timing),
            None => {
                let group = self.bind_group(pass, &[(Resource::Output, wgpu::BindingResource::TextureView(target))]);
                self.dispatch_shapes(encoder, pass, &group, &dispatches, timing);
            }
        }
    }

    /// `record`, writing each pass's begin and end timestamps into `timing`'s query set from
    /// its index on, two per pass in the order of `passes()`.
    pub fn record_timed(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        timing: Option<(&wgpu::QuerySet, u32)>,
    ) {
        let passes = self.passes();
        // Timed records measure every pass; else the atmosphere tables only when stale.
        let tables_stale = self.atmosphere_tables_stale() || timing.is_some();
        let atmosphere_tables = Pass::atmosphere_tables(self.frame().scattering_orders);
        for (k, &pass) in passes.iter().enumerate() {
            if !tables_stale && atmosphere_tables.contains(&pass) {
                continue;
            }
            if pass == Pass::SkyViewStack && !self.record_stack(timing.is_some()) {
                continue;
            }
            let t = timing.map(|(q, first)| (q, first + 2 * k as u32));
            self.record_pass_timed(encoder, pass, target, t);
        }
        self.sky_view_current.store(passes.iter().any(|p| p.builds_sky_view()), std::sync::atomic::Ordering::Relaxed);
    }

    /// Whether to record the sky-view stack: it was not built for the prepared frame's
    /// `sky_view_stack_key`, or `forced` (every table recorded, or a timed frame). Marks it
    /// built either way (the caller records it).
    fn record_stack(&self, forced: bool) -> bool {
        let key = sky_view_stack_key(self.frame());
        let mut built = self.sky_view_stack_built.lock().unwrap_or_else(|p| p.into_inner());
        let stale = *built != key;
        *built = key;
        stale || forced
    }

    /// Aerial perspective over the caller's geometry: `color_out = color_in · T + L` per pixel,
    /// with T and L the froxels' transmittance and in-scattering at the distance `depth` gives
    /// (see `set_depth_projection`); pixels at the far plane are copied unchanged. `color_in`
    /// is a float texture, `depth` a depth texture (its depth aspect), `color_out` a storage
    /// texture in the output format, all three of one size, the frame of the scene's camera.
    /// Needs a frame on the LUT path whose `record` (which builds the froxels) was recorded
    /// first.
    pub fn record_aerial_perspective(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        color_in: &wgpu::TextureView,
        depth: &wgpu::TextureView,
        color_out: &wgpu::TextureView,
        size: (u32, u32),
    ) {
        let group = self.bind_group(
            Pass::ApplyAerialPerspective,
            &[
                (Resource::ColorIn, wgpu::BindingResource::TextureView(color_in)),
                (Resource::DepthIn, wgpu::BindingResource::TextureView(depth)),
                (Resource::ColorOut, wgpu::BindingResource::TextureView(color_out)),
            ],
        );
        let g = WORKGROUP_SIZE_2D;
        self.dispatch(encoder, Pass::ApplyAerialPerspective, &group, (size.0.div_ceil(g), size.1.div_ceil(g), 1), None);
    }

    /// Record the tables and the radiance of `count` rays from `rays` (array of `uniforms::Ray`)
    /// into `out` (array of vec4<f32>).
    pub(crate) fn record_radiance_rays(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        rays: &wgpu::Buffer,
        out: &wgpu::Buffer,
    ) {
        let frame = *self.frame();
        if self.atmosphere_tables_stale() {
            for pass in Pass::atmosphere_tables(frame.scattering_orders) {
                self.dispatch(encoder, pass, &self.table_groups[&pass], self.workgroups(pass, &frame), None);
            }
        }
        let group = self.bind_group(
            Pass::RadianceRays,
            &[(Resource::Rays, rays.as_entire_binding()), (Resource::RadianceOut, out.as_entire_binding())],
        );
        self.dispatch(encoder, Pass::RadianceRays, &group, self.workgroups(Pass::RadianceRays, &frame), None);
    }
}
