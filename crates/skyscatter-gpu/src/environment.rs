//! `SkyRenderer::record_environment`: the sky of the prepared frame as a caller's cube map with
//! its GGX mip chain and nine spherical-harmonic coefficients, from the frame's own tables (the
//! GPU twin of `skyscatter envmap` and `light`'s SH; conventions in the core's
//! `environment_map.rs`).
//!
//! The work is a list of small steps (`EnvironmentStep`): the six faces of the sky, the source's
//! box-filtered levels, the SH, then each face of each specular level. A caller records all of
//! them when the sky changed, or a few per frame (time slicing), so a moving sun costs a bounded
//! slice of every frame: the steps only read the sky-view LUT and the source cube, which the
//! frame's `record` or `record_view` keeps current.

use super::{Path, SkyRenderer};
use crate::bindings::{Resource, ENVIRONMENT_FORMAT};
use crate::constants::{PREFILTER_BAND_ROWS, WORKGROUP_SIZE_2D};
use crate::shaders::Pass;
use crate::uniforms::EnvironmentParams;
use skyscatter::environment_map::{
    mip_count, mip_roughness, CubeUp, BROAD_LOBE_ROUGHNESS, BROAD_LOBE_SOURCE_SIZE, GGX_SAMPLES,
};
use skyscatter::Error;
use wgpu::util::DeviceExt;

/// Where `record_environment` writes.
pub struct EnvironmentTarget<'a> {
    /// The specular cube: `ENVIRONMENT_FORMAT` (Rgba16Float), 6 layers, square faces of a power
    /// of two, any number of mips (mip m holds roughness m / (mips − 1)), with
    /// `STORAGE_BINDING` usage.
    pub cube: &'a wgpu::Texture,
    /// Nine vec4<f32> (144 bytes, `STORAGE` usage): the sky's l ≤ 2 coefficients (xyz), in the
    /// order and frame of `skyscatter light`'s `sky.sh`.
    pub sh: &'a wgpu::Buffer,
    /// Which world axis the cube's +Y is.
    pub up: CubeUp,
}

/// One slice of the work.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EnvironmentStep {
    /// One face of the source: the sky along each texel's direction, light discs excluded.
    Sky { face: u32 },
    /// Source level `level` from level − 1 (all faces).
    Downsample { level: u32 },
    /// The nine coefficients, from the source's 32² level.
    Sh,
    /// Rows [row, row + PREFILTER_BAND_ROWS) of one face of the caller's mip.
    Prefilter { mip: u32, face: u32, row: u32 },
}

impl EnvironmentStep {
    /// Every step of a full update of `target`, in the order they must run.
    pub fn schedule(target: &wgpu::Texture) -> Vec<EnvironmentStep> {
        let size = target.width();
        let mut steps: Vec<_> = (0..6).map(|face| EnvironmentStep::Sky { face }).collect();
        steps.extend((1..mip_count(size as usize) as u32).map(|level| EnvironmentStep::Downsample { level }));
        steps.push(EnvironmentStep::Sh);
        for mip in 0..target.mip_level_count() {
            let rows = (size >> mip).max(1);
            for face in 0..6 {
                steps.extend((0..rows).step_by(PREFILTER_BAND_ROWS as usize).map(|row| EnvironmentStep::Prefilter {
                    mip,
                    face,
                    row,
                }));
            }
        }
        steps
    }
}

/// The source cube: the sky at the target's size with its box-filtered levels.
pub(super) struct EnvironmentSource {
    size: u32,
    _texture: wgpu::Texture,
    /// Every level, as six layers and as a cube.
    layers: wgpu::TextureView,
    cube: wgpu::TextureView,
    /// One view per level (six layers), for writing it and for reading it alone.
    levels: Vec<wgpu::TextureView>,
    sampler: wgpu::Sampler,
}

impl EnvironmentSource {
    fn new(device: &wgpu::Device, size: u32) -> Self {
        let levels = mip_count(size as usize) as u32;
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("environment source"),
            size: wgpu::Extent3d { width: size, height: size, depth_or_array_layers: 6 },
            mip_level_count: levels,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: ENVIRONMENT_FORMAT,
            usage: wgpu::TextureUsages::STORAGE_BINDING | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let view = |dimension, base: u32, count: Option<u32>| {
            texture.create_view(&wgpu::TextureViewDescriptor {
                dimension: Some(dimension),
                base_mip_level: base,
                mip_level_count: count,
                ..Default::default()
            })
        };
        let array = wgpu::TextureViewDimension::D2Array;
        let sampler = crate::headless::trilinear_sampler(device, "environment trilinear");
        Self {
            size,
            layers: view(array, 0, None),
            cube: view(wgpu::TextureViewDimension::Cube, 0, None),
            levels: (0..levels).map(|m| view(array, m, Some(1))).collect(),
            _texture: texture,
            sampler,
        }
    }

    /// The level whose faces are `BROAD_LOBE_SOURCE_SIZE`² (or level 0 where smaller).
    fn broad_level(&self) -> u32 {
        let mut level = 0;
        while (self.size >> level) > BROAD_LOBE_SOURCE_SIZE as u32 {
            level += 1;
        }
        level
    }
}

fn check_target(target: &EnvironmentTarget) -> Result<(), Error> {
    let t = target.cube;
    let size = t.width();
    if t.format() != ENVIRONMENT_FORMAT
        || t.depth_or_array_layers() != 6
        || t.height() != size
        || !size.is_power_of_two()
        || !t.usage().contains(wgpu::TextureUsages::STORAGE_BINDING)
    {
        return Err(Error::invalid(
            "EnvironmentTarget.cube",
            format!("{:?} {}×{}×{} {:?}", t.format(), t.width(), t.height(), t.depth_or_array_layers(), t.usage()),
            "an Rgba16Float texture of 6 square layers, a power of two wide, with STORAGE_BINDING usage",
        ));
    }
    if target.sh.size() < 144 || !target.sh.usage().contains(wgpu::BufferUsages::STORAGE) {
        return Err(Error::invalid(
            "EnvironmentTarget.sh",
            format!("{} bytes, {:?}", target.sh.size(), target.sh.usage()),
            "a STORAGE buffer of at least 144 bytes (nine vec4<f32>)",
        ));
    }
    Ok(())
}

impl SkyRenderer {
    /// Record `steps` (from `EnvironmentStep::schedule`, in its order; all of them, or the next
    /// few of a time-sliced update) for the prepared frame into `encoder`. Call it after the
    /// frame's `record` or `record_view`: it reads the sky-view LUT they build (on the ray-march
    /// path it marches each texel of the sky instead). The frame's camera is where the sky is
    /// seen from.
    pub fn record_environment(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        target: &EnvironmentTarget,
        steps: &[EnvironmentStep],
    ) -> Result<(), Error> {
        check_target(target)?;
        let size = target.cube.width();
        if self.environment.as_ref().is_none_or(|e| e.size != size) {
            self.environment = Some(EnvironmentSource::new(&self.device, size));
        }
        let frame = self.frame.as_ref().ok_or_else(|| {
            Error::invalid("record_environment", "before update", "a frame prepared by SkyRenderer::update")
        })?;
        let (path, shape) = (frame.path, frame.shape);
        let sky_pass = if path == Path::Lut { Pass::EnvironmentSky } else { Pass::EnvironmentSkyMarch };
        self.prepare_pipelines(
            shape,
            &[sky_pass, Pass::EnvironmentDownsample, Pass::EnvironmentPrefilter, Pass::EnvironmentSh],
        );
        let source = self.environment.as_ref().expect("made above");
        let mips = target.cube.mip_level_count();
        let up_z = u32::from(target.up == CubeUp::Z);
        let broad_level = source.broad_level();
        let base = EnvironmentParams {
            source_size: size,
            source_levels: source.levels.len() as u32,
            samples: GGX_SAMPLES,
            up_z,
            broad_alpha: (BROAD_LOBE_ROUGHNESS * BROAD_LOBE_ROUGHNESS) as f32,
            broad_level,
            ..Default::default()
        };
        let g = WORKGROUP_SIZE_2D;
        for &step in steps {
            let (pass, params, groups_z) = match step {
                EnvironmentStep::Sky { face } => (sky_pass, EnvironmentParams { size, face, ..base }, 1),
                EnvironmentStep::Downsample { level } => {
                    (Pass::EnvironmentDownsample, EnvironmentParams { size: (size >> level).max(1), ..base }, 6)
                }
                EnvironmentStep::Sh => (Pass::EnvironmentSh, base, 1),
                EnvironmentStep::Prefilter { mip, face, row } => {
                    let r = mip_roughness(mip as usize, mips as usize);
                    let params =
                        EnvironmentParams { size: (size >> mip).max(1), face, alpha: (r * r) as f32, row, ..base };
                    (Pass::EnvironmentPrefilter, params, 1)
                }
            };
            let params_buffer = self.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("environment step"),
                contents: bytemuck::bytes_of(&params),
                usage: wgpu::BufferUsages::UNIFORM,
            });
            let target_view;
            let mut external: Vec<(Resource, wgpu::BindingResource)> = vec![
                (Resource::EnvironmentParams, params_buffer.as_entire_binding()),
                (Resource::CubeSampler, wgpu::BindingResource::Sampler(&source.sampler)),
                (Resource::EnvironmentCube, wgpu::BindingResource::TextureView(&source.cube)),
                (Resource::ShOut, target.sh.as_entire_binding()),
            ];
            match step {
                EnvironmentStep::Sky { .. } => {
                    external.push((Resource::EnvironmentOut, wgpu::BindingResource::TextureView(&source.levels[0])));
                }
                EnvironmentStep::Downsample { level } => {
                    let (from, to) = (&source.levels[level as usize - 1], &source.levels[level as usize]);
                    external.push((Resource::EnvironmentIn, wgpu::BindingResource::TextureView(from)));
                    external.push((Resource::EnvironmentOut, wgpu::BindingResource::TextureView(to)));
                }
                EnvironmentStep::Sh => {
                    external.push((Resource::EnvironmentIn, wgpu::BindingResource::TextureView(&source.layers)));
                }
                EnvironmentStep::Prefilter { mip, .. } => {
                    target_view = target.cube.create_view(&wgpu::TextureViewDescriptor {
                        dimension: Some(wgpu::TextureViewDimension::D2Array),
                        base_mip_level: mip,
                        mip_level_count: Some(1),
                        ..Default::default()
                    });
                    external.push((Resource::EnvironmentIn, wgpu::BindingResource::TextureView(&source.layers)));
                    external.push((Resource::EnvironmentOut, wgpu::BindingResource::TextureView(&target_view)));
                }
            }
            let group = self.bind_group(pass, &external);
            let workgroups = match step {
                EnvironmentStep::Sh => (1, 1, 1),
                EnvironmentStep::Prefilter { .. } => {
                    (params.size.div_ceil(g), params.size.min(PREFILTER_BAND_ROWS).div_ceil(g), 1)
                }
                _ => (params.size.div_ceil(g), params.size.div_ceil(g), groups_z),
            };
            self.dispatch_shapes(encoder, pass, &group, &[(shape, workgroups)], None);
        }
        Ok(())
    }
}
